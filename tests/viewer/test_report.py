"""The interactive study report from a study's output folder (a small study run for it)."""

from __future__ import annotations

import json
import re

import pytest

from topofind.errors import InputError
from topofind.executors import SerialExecutor
from topofind.exploration.run import explore
from topofind.viewer.report import REPORT_NAME, SIZE_BUDGET, read_table_csv, write_interactive_report

from support import write_study


@pytest.fixture(scope="module")
def study_folder(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("study")
    study = write_study(tmp, designs=[("plain", ""), ("pole", "G@(0,1)"), ("wrong", "J@(0,99)")])
    outcome = explore(study, tmp / "out", SerialExecutor())
    return tmp / "out", outcome


def page_data(path):
    html = path.read_text()
    m = re.search(r'<script type="application/json" id="report-data">(.*?)</script>', html, re.S)
    return json.loads(m.group(1).replace("<\\/", "</")), html


def test_the_report_has_every_row_and_every_complete_design_in_3d(study_folder):
    out, _ = study_folder
    path = write_interactive_report(out)
    assert path == out / REPORT_NAME
    data, html = page_data(path)
    assert [r["design"] for r in data["rows"]] == ["plain", "pole", "wrong"]
    assert data["metrics"] == ["C", "S", "L", "M1", "M3"] and data["conditions"] == ["M1", "M3"]
    assert set(data["designs"]) == {"plain", "pole"}  # the design that failed has no pattern
    pole = data["designs"]["pole"]
    n = len(pole["xyz"])
    assert all(0 <= a < n and 0 <= b < n for a, b in pole["elements"])
    for c in ("M1", "M3"):
        frame = pole["frames"][c]
        assert len(frame["utilisation"]) == len(pole["elements"]) and max(frame["utilisation"]) > 0
        assert frame["supports"] and frame["D"] > 0
    assert len(pole["frames"]["M3"]["thrust"]) < len(pole["frames"]["M1"]["thrust"])  # corners vs boundary
    assert html.count("<img src=\"data:image/png;base64,") == 2  # gallery and map, for print
    assert "of a 15.0 MB budget" in html and path.stat().st_size < SIZE_BUDGET


def test_the_utilisation_is_the_frames_own(study_folder):
    """Per member, the largest utilisation over the ULS combinations sizing checked; the largest
    of them is the design's utilisation."""
    from topofind.analysis.model_io import design_problem, read_frame_file

    out, _ = study_folder
    data, _ = page_data(write_interactive_report(out))
    model, checks = read_frame_file(out / "designs" / "plain" / "frame-M1.json")
    problem = design_problem(model, checks)
    design = problem.evaluate(model.section.D, buckling=False)
    expected = problem.member_utilisation
    assert data["designs"]["plain"]["frames"]["M1"]["utilisation"] == pytest.approx(expected, abs=0.005)
    assert float(expected.max()) == pytest.approx(design.utilisation, rel=1e-12) and design.utilisation > 0


def test_a_folder_without_a_table_is_refused(tmp_path):
    with pytest.raises(InputError, match="cannot read the study table"):
        write_interactive_report(tmp_path)
    (tmp_path / "table.csv").write_text("a,b\n1,2\n")
    with pytest.raises(InputError, match="no 'design' column"):
        read_table_csv(tmp_path / "table.csv")
    assert not (tmp_path / REPORT_NAME).exists()


def test_a_study_result_and_meshes_show_inline_in_a_notebook(study_folder):
    from topofind.dense import densify
    from topofind.engine.examples import topology_0

    _, outcome = study_folder
    html = outcome._repr_html_()
    assert html.startswith("<iframe") and "report-data" in html
    assert "scene-data" in densify(topology_0(), density=2)._repr_html_()
