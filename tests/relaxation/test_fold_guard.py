"""The fold guard of the relaxation (no face folds in plan; the stop reason says when it held
back) and the exact sliding of boundary vertices on true curves (issue 11)."""

import numpy as np

from topofind.examples.british_museum import BM_A, BM_B, BM_C, BM_D, british_museum_domain, british_museum_grid
from topofind.geometry.embedding import folded_faces
from topofind.geometry.surfaces import WilliamsSurface
from topofind.relaxation import PolyMesh, relax


def _pulled_grid(n=8):
    """A grid whose interior is squeezed towards one corner: the area-weighted smoothing with a
    large damping overshoots and would fold faces there."""
    m = PolyMesh.grid(n, n)
    V = m.vertices.copy()
    inner = ~m.boundary_mask()
    V[inner, :2] = V[inner, :2] ** 3
    return m, V


def test_the_guard_keeps_every_face_unfolded_and_says_so():
    m, V = _pulled_grid()
    assert not folded_faces(V, m.faces).any()
    free = relax(V, m.faces, iterations=60, damping=1.9, fold_guard=False, corner_angle=30.0)
    guarded = relax(V, m.faces, iterations=60, damping=1.9, corner_angle=30.0)
    assert folded_faces(free.vertices, m.faces).any()  # the paper-era smoothing folds here
    assert not folded_faces(guarded.vertices, m.faces).any()
    assert guarded.held_back > 0 and "fold guard held back" in guarded.stop_reason
    assert guarded.summary()["held_back"] == guarded.held_back


def test_the_guard_is_silent_when_nothing_folds():
    m = PolyMesh.grid(4, 4)
    rng = np.random.default_rng(0)
    V = m.vertices.copy()
    inner = ~m.boundary_mask()
    V[inner, :2] += rng.uniform(-0.02, 0.02, (inner.sum(), 2))
    a = relax(V, m.faces, iterations=30)
    b = relax(V, m.faces, iterations=30, fold_guard=False)
    assert a.stop_reason == "iterations" and a.held_back == 0
    assert np.array_equal(a.vertices, b.vertices)


def test_boundary_vertices_slide_on_the_true_circle_and_rectangle():
    V, F = british_museum_grid(96, 8)
    curves = british_museum_domain().boundary_curves()
    res = relax(V, F, WilliamsSurface(), curves=curves, iterations=50)
    b = res.vertices[res.boundary]
    r = np.hypot(b[:, 0], b[:, 1])
    on_circle = np.abs(r - BM_A) < 0.5
    assert on_circle.sum() == 96
    assert np.abs(r[on_circle] - BM_A).max() < 1e-9  # on the circle, not on its 360-gon
    rest = b[~on_circle]
    d = np.minimum.reduce([np.abs(np.abs(rest[:, 0]) - BM_B), np.abs(rest[:, 1] - BM_C), np.abs(rest[:, 1] + BM_D)])
    assert d.max() < 1e-9


def test_polyline_curves_keep_todays_sliding():
    V, F = british_museum_grid(96, 8)
    polygons = [np.asarray(c) for c in british_museum_domain().boundary_curves()]
    res = relax(V, F, WilliamsSurface(), curves=polygons, iterations=50)
    b = res.vertices[res.boundary]
    r = np.hypot(b[:, 0], b[:, 1])
    chord = np.abs(r[r < BM_A + 0.5] - BM_A)
    assert chord.max() > 1e-5  # between the 360-gon's vertices, off the circle by up to 0.85 mm
    assert chord.max() < 1e-3
