"""The view page in headless Chromium: it loads cleanly, shows every key, hovering and clicking
half-edges picks sites, the 3-D view draws."""

from __future__ import annotations

import pytest

from topofind.dense import densify
from topofind.engine.examples import topology_0
from topofind.engine.library import builtin_library
from topofind.viewer import build_view, write_view


@pytest.fixture(scope="module")
def t0_page(tmp_path_factory):
    view = build_view(topology_0(), builtin_library(), sequence="[K@(9,8)+K@(10,11)]-J@(8,10)")
    return write_view(tmp_path_factory.mktemp("view") / "t0.html", view.scenes, "topology 0", titles=view.titles)


def test_the_page_loads_with_no_console_error_and_no_request_outside_the_file(open_page, t0_page):
    p = open_page(t0_page)
    assert p.errors == [] and p.outside_requests() == []


def test_every_vertex_key_of_topology_0_is_shown(open_page, t0_page):
    p = open_page(t0_page)
    keys = p.page.locator("#plan-0 text.vkey")
    assert sorted(int(k) for k in keys.all_text_contents()) == list(range(20))
    assert keys.first.is_visible()


def test_hovering_a_half_edge_shows_its_site_faces_and_strip(open_page, t0_page):
    p = open_page(t0_page)
    p.page.hover('#plan-0 polygon.he[data-site="(0,1)"]')
    text = p.page.inner_text("#info")
    assert "half-edge (0,1)" in text and "face 0 on its left" in text and "the boundary" in text
    assert "strip " in text
    p.page.hover('#plan-0 polygon.he[data-site="(1,5)"]')
    assert "half-edge (1,5)" in p.page.inner_text("#info")
    assert p.page.locator("#plan-0 polygon.face.in-strip").count() > 0  # the strip is highlighted
    p.page.hover('#plan-1 polygon.he[data-site="(1,5)"]')  # in the result: its own strip, there only
    assert p.page.locator("#plan-1 polygon.face.in-strip").count() > 0
    assert p.page.locator("#plan-0 polygon.face.in-strip").count() == 0


def test_clicking_a_site_of_the_chosen_rule_puts_it_in_the_sequence_box(open_page, t0_page):
    p = open_page(t0_page)
    p.page.click('#rules li[data-rule="G"]')
    assert p.page.locator("#plan-0 polygon.he.is-site").count() == 48
    p.page.click('#plan-0 polygon.he[data-site="(0,1)"]')
    assert p.page.input_value("#sequence") == "G@(0,1)"
    p.page.click('#rules li[data-rule="J"]')
    p.page.click('#plan-0 polygon.he[data-site="(5,1)"]')  # J sees the edge: either side is the site (1,5)
    assert p.page.input_value("#sequence") == "G@(0,1)-J@(1,5)"


def test_the_result_is_shown_next_to_the_input_with_its_new_vertices(open_page, t0_page):
    p = open_page(t0_page)
    new = p.page.locator("#plan-1 text.vkey.new").all_text_contents()
    assert sorted(int(k) for k in new) == [20, 21, 22, 23, 24, 25]


def test_the_3d_views_draw_on_their_canvas(open_page, t0_page, coloured):
    p = open_page(t0_page)
    for i in (0, 1):
        canvas = p.page.locator(f"#view3d-{i} canvas")
        assert coloured(canvas.screenshot()) > 0.05
    before = p.page.locator("#view3d-0 canvas").screenshot()
    box = p.page.locator("#view3d-0 canvas").bounding_box()
    p.page.mouse.move(box["x"] + 100, box["y"] + 100)
    p.page.mouse.down()
    p.page.mouse.move(box["x"] + 250, box["y"] + 160, steps=5)
    p.page.mouse.up()
    assert p.page.locator("#view3d-0 canvas").screenshot() != before  # dragging turns the view


def test_a_dense_mesh_page_draws_its_plan_and_3d(open_page, tmp_path, coloured):
    d = densify(topology_0(), density=6)
    view = build_view(d)
    p = open_page(write_view(tmp_path / "d.html", view.scenes, "dense", titles=view.titles))
    assert p.errors == [] and p.outside_requests() == []
    assert p.page.locator("#plan-0 path.dense").count() == 1
    assert coloured(p.page.locator("#view3d-0 canvas").screenshot()) > 0.05
