"""Remapping an edited coarse mesh onto its design: its boundary on the domain's, so that the dense
mesh of an edited British Museum topology keeps the Reading Room round."""

import numpy as np
import pytest

from topofind.dense.densify import densify
from topofind.engine.examples import grid, topology_0
from topofind.engine.library import builtin_library
from topofind.engine.relabel import relabel_like
from topofind.engine.runner import Runner
from topofind.examples.british_museum import british_museum_domain, british_museum_surface
from topofind.geometry.decomposition import decompose
from topofind.geometry.remap import fit_boundary

SQUARE = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)


def test_boundary_edges_follow_the_domain_loop():
    t = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    circle = np.column_stack([1 + 1.2 * np.cos(t), 1 + 1.2 * np.sin(t)])
    fitted = fit_boundary(grid(2, 2, size=1.0), [circle], tolerance=0.5)
    for key, points in fitted.attributes["edge_polylines"].items():
        p = np.asarray(points)
        u, v = (int(s) for s in key.split("-"))
        assert np.allclose(p[0], fitted.xyz(u)[:2]) and np.allclose(p[-1], fitted.xyz(v)[:2])
        assert np.allclose(np.hypot(p[:, 0] - 1, p[:, 1] - 1), 1.2, atol=1e-4)
        assert len(p) > 10  # a quarter circle, not a chord


def test_two_mesh_boundaries_on_one_domain_loop_are_not_fitted():
    m = grid(2, 2, size=1.0)
    out = fit_boundary(m, [SQUARE * 10, SQUARE * 10 + 100])  # the mesh is near neither... but one is nearer
    assert out.number_of_vertices() == m.number_of_vertices()


def _edited_british_museum(sequence):
    domain = british_museum_domain()
    start = relabel_like(decompose(domain, surface=british_museum_surface()).mesh, topology_0())
    mesh = start.copy()
    assert Runner(builtin_library()).run(mesh, sequence).stop_reason == "completed"
    return start, mesh, [np.asarray(loop, float) for loop in domain.loops()]


def test_collapsing_the_radial_strips_keeps_the_opening_round():
    """Topology 1 (K twice, then J on the radial strips): the opening keeps 4 coarse vertices,
    moved by the collapse, and its edges are chords of the Reading Room circle (no dense vertex on
    it); remapped, every boundary vertex of the dense mesh lies on the rectangle or the circle."""
    start, mesh, loops = _edited_british_museum("[K@(9,8)+K@(10,11)]-J@(8,10)-J@(11,9)")
    dense = densify(fit_boundary(mesh, loops), 5.0, curved=True, use_surface=False)
    b = dense.vertices[dense.boundary]
    r = np.hypot(b[:, 0], b[:, 1])
    on_circle = np.abs(r - 22.245) < 1e-3
    on_rectangle = (np.abs(np.abs(b[:, 0]) - 36.625) < 1e-6) | (np.abs(b[:, 1] - 46.025) < 1e-6) | (np.abs(b[:, 1] + 51.125) < 1e-6)
    assert (on_circle | on_rectangle).all()
    assert on_circle.sum() >= 20


def test_boundary_vertices_in_order_are_left_where_they_are():
    from topofind.geometry.remap import order_on_loop

    s = np.array([3.0, 2.0, 1.5, 0.2])  # the cycle runs against the loop
    out, direction = order_on_loop(s, 4.0, [3, 3, 3, 3], kinks=[0.0, 1.0, 2.0, 3.0])
    assert direction == -1 and out is s


@pytest.mark.parametrize("seed", range(20))
def test_coincident_and_crossed_boundary_vertices_come_out_in_order(seed):
    """Whatever the rules left, the cycle goes once round the loop, no two vertices at one
    point, and the most vertices that were in order stay put."""
    from topofind.geometry.remap import order_on_loop

    rng = np.random.default_rng(seed)
    n, perimeter = int(rng.integers(4, 12)), 10.0
    s = np.sort(rng.uniform(0, perimeter, n))
    s[rng.integers(1, n)] = s[0]  # a coincident copy
    i = int(rng.integers(1, n - 1))
    s[[i, i + 1]] = s[[i + 1, i]]  # two crossed
    valence = rng.integers(2, 6, n)
    out, direction = order_on_loop(s, perimeter, valence, kinks=[0.0, 5.0])
    assert direction == 1
    gaps = (np.roll(out, -1) - out) % perimeter
    assert np.isclose(gaps.sum(), perimeter) and (gaps > 1e-6 * perimeter).all()
    assert (out == s).sum() >= n - 3


def test_a_corner_goes_to_the_2_valent_copy():
    from topofind.geometry.remap import order_on_loop

    s = np.array([0.0, 0.0, 1.0, 2.0, 3.0])  # vertex 0 (3-valent) and its copy 1 (2-valent) at a corner
    out, _ = order_on_loop(s, 4.0, [3, 2, 3, 3, 3], kinks=[0.0])
    assert out[1] == 0.0 and 3.0 < out[0] < 4.0
