"""Surfaces: the Williams roof against its check table, gridded heights, NURBS via NdBSpline."""

from __future__ import annotations

import json

import numpy as np
import pytest

from topofind.errors import InputError
from topofind.examples.british_museum import BM_A, BM_B, BM_C, BM_D
from topofind.geometry.surfaces import (
    GriddedHeight,
    NurbsSurface,
    WilliamsSurface,
    apply_surface,
    load_surface,
    surface_from_dict,
)

EPS = 1e-9
CHECKS = [
    ((0, BM_A + EPS), 20.955),
    ((BM_B - EPS, 0), 19.71),
    ((0, BM_C - EPS), 19.71),
    ((0, -BM_D + EPS), 19.71),
    ((30, 0), 22.588),
    ((0, 35), 24.688),
    ((0, -35), 27.568),
    ((25, 30), 24.786),
    ((-25, -30), 25.731),
]


def test_williams_check_table():
    s = WilliamsSurface()
    pts = np.array([p for p, _ in CHECKS], float)
    z = s.height(pts)
    assert np.allclose(z, [v for _, v in CHECKS], atol=1e-3)


def test_williams_range_over_the_domain():
    s = WilliamsSurface()
    x, y = np.meshgrid(np.linspace(-BM_B, BM_B, 121), np.linspace(-BM_D, BM_C, 161))
    keep = np.hypot(x, y) >= BM_A
    z = s.height(np.column_stack([x[keep], y[keep]]))
    assert np.isfinite(z).all()
    assert z.min() == pytest.approx(19.71, abs=1e-6) and 27.4 < z.max() < 27.8


def test_gridded_height_linear_is_exact_on_a_plane():
    x = np.linspace(0, 10, 11)
    y = np.linspace(0, 5, 6)
    z = 2 * x[:, None] + 3 * y[None, :]
    s = GriddedHeight(x, y, z)
    q = np.array([[1.25, 2.5], [9.9, 0.1]])
    assert np.allclose(s.evaluate(q)[:, 2], 2 * q[:, 0] + 3 * q[:, 1])
    assert np.isnan(s.height([[11, 1]])[0])


def test_gridded_height_bad_shape():
    with pytest.raises(InputError, match="'z' must be 3 rows of 2 values"):
        surface_from_dict({"type": "height-grid", "x": [0, 1, 2], "y": [0, 1], "z": [[0, 1, 2]]})


def quarter_cylinder():
    # degree 2 x 1 rational patch: a quarter of the unit circle extruded along z
    w = np.sqrt(0.5)
    P = np.array([[[1, 0, 0], [1, 0, 2]], [[1, 1, 0], [1, 1, 2]], [[0, 1, 0], [0, 1, 2]]], float)
    W = np.array([[1, 1], [w, w], [1, 1]])
    return NurbsSurface(2, 1, [0, 0, 0, 1, 1, 1], [0, 0, 1, 1], P, W)


def test_nurbs_rational_circle():
    s = quarter_cylinder()
    uv = np.column_stack([np.linspace(0, 1, 50), np.linspace(0, 1, 50)])
    p = s.evaluate(uv)
    assert np.allclose(np.hypot(p[:, 0], p[:, 1]), 1.0, atol=1e-12)
    assert np.allclose(p[:, 2], 2 * uv[:, 1])
    assert np.isnan(s.evaluate([[1.5, 0.5]])).all()


def test_nurbs_rhino_knots_padded():
    s = NurbsSurface(2, 1, [0, 0, 1, 1], [0, 1], quarter_cylinder().points, quarter_cylinder().weights)
    assert np.allclose(s.evaluate([[0.3, 0.4]]), quarter_cylinder().evaluate([[0.3, 0.4]]))


@pytest.mark.parametrize(
    "data, message",
    [
        ({"type": "nurbs", "degree_u": 2}, "missing 'degree_v'"),
        ({"type": "nurbs", "degree_u": 1, "degree_v": 1, "knots_u": [0, 0, 1], "knots_v": [0, 0, 1, 1],
          "control_points": [[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]]}, "'knots_u' needs 4 knots"),
        ({"type": "nurbs", "degree_u": 1, "degree_v": 1, "knots_u": [0, 0, 1, 1], "knots_v": [0, 0, 1, 1],
          "control_points": [[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]], "weights": [[1, 0], [1, 1]]},
         "weights must be positive"),
        ({"type": "cone"}, "unknown surface type 'cone'"),
    ],
)
def test_bad_surfaces(data, message):
    with pytest.raises(InputError, match=message):
        surface_from_dict(data)


def test_surface_evaluation_failure_names_the_vertex(tmp_path):
    from topofind.engine.examples import grid

    m = grid(2, 2, size=3.0)  # vertices up to (6, 6)
    s = GriddedHeight([0, 1, 2], [0, 1, 2], np.zeros((3, 3)))
    with pytest.raises(InputError, match=r"evaluation fails at vertex 1, point \(x, y\) = \(3, 0\) \(8 vertices in all\)"):
        apply_surface(m, s)


def test_load_surface_file(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(json.dumps({"type": "williams"}))
    assert isinstance(load_surface(p), WilliamsSurface)
    with pytest.raises(InputError, match="no such file"):
        load_surface(tmp_path / "x.json")
