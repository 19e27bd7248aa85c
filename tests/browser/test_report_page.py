"""The interactive study report in headless Chromium: it loads cleanly, the table sorts, the 3-D
view draws, the scatter marks the non-dominated designs."""

from __future__ import annotations

import pytest

from topofind.executors import SerialExecutor
from topofind.exploration.run import explore
from topofind.viewer.report import write_interactive_report

from support import write_study


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("study")
    study = write_study(tmp, designs=[("plain", ""), ("pole", "G@(0,1)"), ("split", "K@(0,1)"),
                                      ("wrong", "J@(0,99)")])
    explore(study, tmp / "out", SerialExecutor())
    return write_interactive_report(tmp / "out")


@pytest.fixture(scope="module")
def page(load_page, report):
    p = load_page(report)
    yield p
    p.page.close()


def column(page, name):
    values = page.page.locator(f'#table tbody td:nth-child({page.index[name]})').evaluate_all(
        "cells => cells.map(c => c.dataset.value)")
    return [float(v) if v else None for v in values]


def test_the_report_loads_with_no_console_error_and_no_request_outside_the_file(page):
    assert page.errors == [] and page.outside_requests() == []


def test_the_table_sorts_by_a_metric_both_ways(page):
    heads = page.page.locator("#table thead th").all_inner_texts()
    page.index = {h.split(" ")[0]: i + 1 for i, h in enumerate(heads)}
    page.page.click('#table th[data-column="M1"]')
    up = column(page, "M1")
    present = [v for v in up if v is not None]
    assert len(present) == 3 and present == sorted(present) and up[-1] is None  # missing last
    page.page.click('#table th[data-column="M1"]')
    down = [v for v in column(page, "M1") if v is not None]
    assert down == sorted(present, reverse=True)
    ranks = page.page.locator('#table tbody td:nth-child(%d)' % page.index["M1"]).all_inner_texts()
    assert any(r.endswith("(1)") for r in ranks) and any(r.endswith("(3)") for r in ranks)


def test_a_design_in_3d_draws_coloured_members(page, coloured):
    page.page.wait_for_selector('#view3d[data-drawn="plain/M1/utilisation"]', state="attached")
    assert coloured(page.page.locator("#view3d").screenshot()) > 0.005
    page.page.select_option("#design", "pole")
    page.page.select_option("#condition", "M3")
    page.page.wait_for_selector('#view3d[data-drawn="pole/M3/utilisation"]', state="attached")
    assert "thrust points" in page.page.inner_text("#frame-info")
    assert coloured(page.page.locator("#view3d").screenshot()) > 0.005


def test_the_scatter_marks_the_non_dominated_designs(page):
    front = page.page.locator("#scatter").get_attribute("data-front").split(",")
    assert front and set(front) <= {"plain", "pole", "split"}
    assert page.page.locator("#parcoords .parcoords").count() + page.page.locator("#parcoords svg").count() > 0


@pytest.fixture(scope="module")
def family_report(tmp_path_factory):
    """Topology 0 (flat, density 2): a plain design and the family of every strip collapse J."""
    import shutil
    from pathlib import Path

    from topofind.exploration.study import load_study

    tmp = tmp_path_factory.mktemp("family")
    shutil.copy(Path(__file__).parents[1] / "data" / "topology0_compas1.json", tmp / "start.json")
    (tmp / "study.toml").write_text('[study]\nstart = "start.json"\nsurface = "flat"\n[densify]\ndensity = 2\n'
                                    '[structure.conditions]\nM1 = "boundary"\n[[design]]\nname = "base"\n'
                                    '[[design]]\nsequence = "J"\nenumerate = "all"\n')
    explore(load_study(tmp / "study.toml"), tmp / "out", SerialExecutor())
    return write_interactive_report(tmp / "out")


def test_a_familys_members_show_their_family_in_the_table_and_the_design_list(open_page, family_report, coloured):
    page = open_page(family_report)
    assert page.errors == []
    assert page.page.locator("#table thead th").all_inner_texts()[:3] == ["design", "family", "C"]
    assert page.page.locator("#table tbody td:nth-child(2)").all_inner_texts() == ["", "j", "j", "j"]
    groups = page.page.locator("#design optgroup").evaluate_all(
        "gs => gs.map(g => [g.label, [...g.children].map(o => o.value)])")
    assert groups == [["family j", ["j-0000", "j-0001", "j-0002"]]]
    page.page.select_option("#design", "j-0001")
    page.page.wait_for_selector('#view3d[data-drawn="j-0001/M1/utilisation"]', state="attached")
    assert coloured(page.page.locator("#view3d").screenshot()) > 0.005
