"""Boundaries as true curves (topofind.geometry.curves): exact closest points, the loops of the
domain format, and the refusal of bad curves (each message names the loop and piece)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from topofind.cli import main
from topofind.errors import InputError
from topofind.examples.british_museum import BM_A, british_museum_domain
from topofind.geometry.curves import Arc, Circle, CurveLoop, Nurbs, Segment, parse_loop
from topofind.geometry.decomposition import decompose
from topofind.geometry.domain import Domain

SQUARE = [{"type": "line", "points": [[0, 0], [10, 0]]}, {"type": "line", "points": [[10, 0], [10, 10]]},
          {"type": "arc", "center": [5, 10], "from": [10, 10], "to": [0, 10]},
          {"type": "line", "points": [[0, 10], [0, 0]]}]


def _quarter_nurbs(r=1.0):
    """A rational quadratic quarter circle of radius r (weights 1, sqrt(2)/2, 1)."""
    return Nurbs(2, [0, 0, 0, 1, 1, 1], [[r, 0], [r, r], [0, r]], [1, math.sqrt(0.5), 1])


@given(st.floats(-50, 50), st.floats(-50, 50))
def test_circle_projection_is_exact(x, y):
    c = Circle((1.0, -2.0), 7.5)
    q = c.closest(np.array([[x, y]]))[0]
    assert abs(math.hypot(q[0] - 1.0, q[1] + 2.0) - 7.5) <= 1e-12
    if math.hypot(x - 1, y + 2) > 1e-9:  # on the ray from the centre through the point
        v, w = np.array([x - 1, y + 2]), q - (1, -2)
        assert abs(v[0] * w[1] - v[1] * w[0]) <= 1e-9 * max(1.0, np.linalg.norm(v))


def test_arc_projection_clamps_to_its_ends():
    a = Arc((0, 0), (1, 0), (0, 1))  # a quarter, counter-clockwise
    q = a.closest(np.array([[2.0, 2.0], [-1.0, -0.1], [0.5, -3.0]]))
    assert np.allclose(q[0], [math.sqrt(0.5)] * 2) and np.allclose(q[1], [0, 1]) and np.allclose(q[2], [1, 0])
    cw = Arc((0, 0), (1, 0), (0, 1), ccw=False)  # three quarters the other way round
    assert abs(cw.sweep + 1.5 * math.pi) < 1e-12
    assert np.allclose(cw.closest(np.array([[-2.0, -2.0]])), [[-math.sqrt(0.5)] * 2])


def test_nurbs_newton_finds_the_circle():
    n = _quarter_nurbs(3.0)
    rng = np.random.default_rng(1)
    t = rng.uniform(0.05, 0.5 * math.pi - 0.05, 500)
    P = np.column_stack([np.cos(t), np.sin(t)]) * rng.uniform(1.0, 5.0, (500, 1))
    Q = n.closest(P)
    assert np.abs(np.hypot(Q[:, 0], Q[:, 1]) - 3.0).max() < 1e-10
    assert np.abs(np.arctan2(Q[:, 1], Q[:, 0]) - t).max() < 1e-8


def test_loop_polygon_vertices_lie_on_the_curves():
    loop = parse_loop(SQUARE, "outer loop")
    assert loop.distance(loop.polygon).max() < 1e-12
    arc_pts = loop.polygon[np.hypot(loop.polygon[:, 0] - 5, loop.polygon[:, 1] - 10) < 5 + 1e-9]
    assert len(arc_pts) >= 180  # one vertex per degree


def test_british_museum_is_the_rectangle_and_the_exact_circle():
    d = british_museum_domain()
    outer, hole = d.boundary_curves()
    assert [p.kind for p in outer.pieces] == ["line"] * 4 and hole.pieces[0].kind == "circle"
    assert hole.pieces[0].r == BM_A
    assert len(d.holes[0]) == 360  # the polygon the medial axis samples is the one of old
    legacy = british_museum_domain(exact=False)
    assert np.array_equal(d.holes[0], legacy.holes[0]) and np.array_equal(d.outer, legacy.outer)


def test_domain_with_true_curves_round_trips_and_decomposes():
    data = {"outer": SQUARE, "holes": [{"type": "circle", "center": [5, 5], "radius": 2}]}
    d = Domain.from_dict(data)
    assert d.is_exact() and d.euler() == 0
    again = Domain.from_dict(json.loads(json.dumps(d.to_dict())))
    assert np.array_equal(again.outer, d.outer) and [p.kind for p in again.loop_curves[1].pieces] == ["circle"]
    mesh = decompose(d).mesh
    assert mesh.euler() == 0


def test_polyline_domains_keep_their_polygons():
    d = Domain.from_dict({"outer": [[0, 0], [4, 0], [4, 2], [0, 2]]})
    assert not d.is_exact() and d.loop_curves == []
    (loop,) = d.boundary_curves()
    assert not loop.exact and np.array_equal(loop.polygon, d.outer)


BAD = [
    ({"type": "arc", "center": [0, 0], "from": [0, 0], "to": [1, 0]}, "zero radius"),
    ({"type": "arc", "center": [0, 0], "from": [1, 0], "to": [0, 2]}, "not at one distance from its centre"),
    ({"type": "circle", "center": [0, 0], "radius": 0}, "positive length"),
    ({"type": "nurbs", "degree": 2, "knots": [0, 0, 1, 1, 1], "control_points": [[0, 0], [1, 1], [2, 0]]}, "bad knots"),
    ({"type": "nurbs", "degree": 2, "knots": [0, 0, 0, 1, 0.5, 1], "control_points": [[0, 0], [1, 1], [2, 0]]}, "bad knots"),
    ({"type": "nurbs", "degree": 2, "knots": [0, 0, 0, 1, 1, 1], "control_points": [[0, 0], [1, 1], [2, 0]],
      "weights": [1, 0, 1]}, "weights"),
    ([{"type": "line", "points": [[0, 0], [4, 0]]}, {"type": "line", "points": [[4, 0], [4, 4]]},
      {"type": "line", "points": [[4, 4], [0, 0.01]]}], "does not close"),
    ([{"type": "line", "points": [[0, 0], [4, 4]]}, {"type": "line", "points": [[4, 4], [4, 0]]},
      {"type": "line", "points": [[4, 0], [0, 4]]}, {"type": "line", "points": [[0, 4], [0, 0]]}], "self-intersecting"),
    ({"type": "spline"}, "unknown piece type"),
]


@pytest.mark.parametrize("loop, message", BAD)
def test_bad_curves_are_refused(loop, message):
    with pytest.raises(InputError, match=message):
        Domain.from_dict({"outer": loop if not isinstance(loop, dict) or loop["type"] != "arc" else
                          [loop, {"type": "line", "points": [loop["to"], loop["from"]]}]})


@pytest.mark.parametrize("loop, message", BAD)
def test_decompose_refuses_bad_curves_with_exit_2_and_writes_nothing(tmp_path, capsys, loop, message):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps({"outer": [[-10, -10], [10, -10], [10, 10], [-10, 10]], "holes": [loop]}))
    out = tmp_path / "out.json"
    assert main(["decompose", str(p), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "bad.json" in err and "hole 0" in err and message in err
    assert not out.exists()


def test_segment_and_square_distance():
    sq = CurveLoop([Segment((0, 0), (1, 0)), Segment((1, 0), (1, 1)), Segment((1, 1), (0, 1)), Segment((0, 1), (0, 0))])
    d = sq.distance(np.array([[0.5, 0.5], [2.0, 0.5], [0.5, 0.1]]))
    assert np.allclose(d, [0.5, 1.0, 0.1])
