"""Densification (docs/algorithms.md §5): densities, the Coons lattice, topological welding, poles."""

from pathlib import Path

import numpy as np
import pytest

from topofind.dense import MAX_FACES, densify, face_count, strip_densities, strip_lengths
from topofind.engine.examples import TOPOLOGY_0_CORNERS, TOPOLOGY_0_FIVE_VALENT, annulus, grid, topology_0
from topofind.engine.mesh import QuadMesh
from topofind.engine.strips import collect_strips
from topofind.engine.topology import singularities
from topofind.errors import InputError
from topofind.formats import read_mesh

DATA = Path(__file__).parents[1] / "data"


def t0_strip_roles(mesh):
    """Strip index of each role in topology 0, found from the faces each strip crosses."""
    roles = {
        "left": {0, 3, 5}, "right": {2, 4, 7}, "bottom": {0, 1, 2}, "top": {5, 6, 7},
        "radial_bottom": {1, 8}, "radial_top": {6, 10}, "radial_left": {3, 11}, "radial_right": {4, 9},
        "ring": {8, 9, 10, 11},
    }
    found = {}
    for i, s in enumerate(collect_strips(mesh)):
        (role,) = [r for r, fs in roles.items() if set(s.faces) == fs]
        found[role] = i
    return found


# The authors' densities at t = 0.5 (2, 2, 3, 3, 4, 7, 7, 8, 8), reasoned out from the face
# counts: F = bottom*(left + radial_bottom + right) + top*(...) + left*radial_left + right*radial_right
# + ring*(sum of the radial strips) = 218 in the symmetric assignment below (the only one, up to the
# 90 degree turn, where overriding an outer strip from 3 to 10 adds 77 faces).
AUTHORS = {
    "left": 2, "right": 2, "bottom": 3, "top": 3, "radial_bottom": 7, "radial_top": 7,
    "radial_left": 8, "radial_right": 8, "ring": 4,
}


def authors_densities(mesh):
    roles = t0_strip_roles(mesh)
    return {roles[r]: n for r, n in AUTHORS.items()}


def counts(d):
    return d.number_of_vertices(), d.number_of_edges(), d.number_of_faces()


# ------------------------------------------------------------------------------------ reference


def test_topology0_target_length_on_our_coordinates():
    m = topology_0()
    d = densify(m, target_length=0.5)
    roles = t0_strip_roles(m)
    got = {r: d.densities[i] for r, i in roles.items()}
    # our schematic coordinates (5 at (3.3, 3.3), ...) differ from the authors' ones
    assert got == {
        "left": 4, "right": 4, "bottom": 5, "top": 5, "radial_bottom": 5, "radial_top": 5,
        "radial_left": 7, "radial_right": 7, "ring": 2,
    }
    assert d.number_of_faces() == face_count(m, d.densities) == 234
    assert d.euler() == 0


def test_topology0_authors_densities_218_and_override_342_637_295():
    m = topology_0()
    dens = authors_densities(m)
    assert sorted(dens.values()) == [2, 2, 3, 3, 4, 7, 7, 8, 8]
    d = densify(m, overrides=dens)
    assert d.number_of_faces() == 218
    assert d.euler() == 0
    bottom = t0_strip_roles(m)["bottom"]
    d = densify(m, overrides={**dens, bottom: 10})
    assert counts(d) == (342, 637, 295)
    assert len(d.triangles) == 0
    # the same through an edge of the strip instead of its index
    assert counts(densify(m, overrides={**dens, (0, 4): 10})) == (342, 637, 295)


def test_topology0_dense_singularities_are_the_coarse_ones():
    m = topology_0()
    coarse = singularities(m)
    assert sorted(coarse) == sorted(TOPOLOGY_0_CORNERS + TOPOLOGY_0_FIVE_VALENT)
    for kw in ({"target_length": 0.5}, {"density": 1}, {"overrides": {**authors_densities(m), 1: 10}}):
        d = densify(m, **kw)
        inv = d.inverse_vertex_map()
        sing = d.singular_vertices()
        assert sorted(inv[v] for v in sing) == sorted(coarse)
        k = d.valence()
        for v in sing:
            where, valence = coarse[inv[v]]
            assert k[v] == valence and bool(d.boundary[v]) == (where == "boundary")
        assert np.flatnonzero(d.fixed).tolist() == sorted(d.coarse_vertex_map[c] for c in TOPOLOGY_0_CORNERS)


def test_pole_valence_is_the_sum_of_the_opposite_densities():
    m = read_mesh(DATA / "topology0_poles_compas1.json")  # poles at the 4 outer corners (G' x 4)
    strips = collect_strips(m)
    rng = np.random.default_rng(3)
    dens = {i: int(n) for i, n in enumerate(rng.integers(1, 6, len(strips)))}
    d = densify(m, overrides=dens)
    by_edge = {frozenset(r): i for i, s in enumerate(strips) for r in s.rungs if r[0] != r[1]}
    k = d.valence()
    assert len(d.poles) == 4
    for p in m.poles():
        opposite = [
            frozenset(v for v in m.face[f] if v != p) for f, pole in m.face_pole.items() if pole == p
        ]
        expected = sum(dens[by_edge[e]] for e in opposite) + (1 if m.is_boundary_vertex(p) else 0)
        assert k[d.coarse_vertex_map[p]] == expected
    # the fans: one triangle per unit of density of the opposite edges, each holding its pole
    assert len(d.triangles) == sum(dens[by_edge[frozenset(v for v in m.face[f] if v != p)]] for f, p in m.face_pole.items())
    assert all(p in tri for tri, p in zip(d.triangles.tolist(), d.triangle_pole.tolist()))
    assert set(d.triangle_pole.tolist()) == set(d.poles.tolist())
    assert d.fixed[d.poles].all()
    assert d.euler() == m.euler()
    sing = set(d.singular_vertices().tolist())
    inv = d.inverse_vertex_map()
    assert {inv[v] for v in sing} == set(singularities(m)) | set(m.poles())


def test_interior_pole_fan():
    # a square split into 4 pseudo-quads around an interior pole
    verts = {0: (0, 0), 1: (2, 0), 2: (2, 2), 3: (0, 2), 4: (1, 1)}
    faces = {0: [4, 0, 1], 1: [4, 1, 2], 2: [4, 2, 3], 3: [4, 3, 0]}
    m = QuadMesh.from_vertices_and_faces(verts, faces, poles={f: 4 for f in faces})
    strips = collect_strips(m)
    assert len(strips) == 5
    ring = [i for i, s in enumerate(strips) if s.closed][0]
    others = [i for i in range(5) if i != ring]
    dens = {ring: 3, **{i: n for i, n in zip(others, (1, 2, 3, 4))}}
    d = densify(m, overrides=dens)
    assert d.valence()[d.coarse_vertex_map[4]] == 1 + 2 + 3 + 4
    assert len(d.triangles) == 10 and len(d.quads) == 10 * 2
    assert d.euler() == 1


def test_face_strips_and_face_coarse():
    m = topology_0()
    d = densify(m, overrides=authors_densities(m))
    strips = collect_strips(m)
    for f in m.faces():
        rows = np.flatnonzero(d.face_coarse == f)
        a, b = d.face_strips[rows[0]]
        assert len(rows) == d.densities[a] * d.densities[b]
        assert (d.face_strips[rows] == (a, b)).all()
        assert f in strips[a].faces and f in strips[b].faces


# ------------------------------------------------------------------------------------ geometry


def test_straight_edges_give_the_bilinear_patch():
    verts = {0: (0, 0, 0), 1: (4, 0, 1), 2: (5, 3, 0), 3: (-1, 2, 2)}
    m = QuadMesh.from_vertices_and_faces(verts, [[0, 1, 2, 3]])
    n, k = 4, 3
    d = densify(m, overrides={(0, 1): n, (1, 2): k})  # n points along a-b, k along b-c
    a, b, c, e = (np.array(verts[i], float) for i in range(4))
    s = (np.arange(n + 1) / n)[:, None, None]
    t = (np.arange(k + 1) / k)[None, :, None]
    lattice = (a * (1 - s) * (1 - t) + b * s * (1 - t) + c * s * t + e * (1 - s) * t).reshape(-1, 3)
    assert len(d.vertices) == len(lattice) == 20
    dist = np.linalg.norm(d.vertices[:, None] - lattice[None], axis=2)
    assert dist.min(axis=1).max() < 1e-12 and dist.min(axis=0).max() < 1e-12
    assert len(d.coarse_edge_map[(0, 1)]) == n + 1 and len(d.coarse_edge_map[(1, 2)]) == k + 1
    # faces keep the coarse orientation (counter-clockwise in the plan)
    P = d.vertices[d.quads][..., :2]
    area = 0.5 * (P[..., 0] * np.roll(P[..., 1], -1, axis=1) - np.roll(P[..., 0], -1, axis=1) * P[..., 1]).sum(1)
    assert (area > 0).all()


def test_coincident_distinct_vertices_never_merge():
    # two squares side by side sharing positions along x = 1 but not vertices (a slit)
    verts = {0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1), 4: (1, 0), 5: (2, 0), 6: (2, 1), 7: (1, 1)}
    m = QuadMesh.from_vertices_and_faces(verts, [[0, 1, 2, 3], [4, 5, 6, 7]])
    d = densify(m, density=3)
    assert d.number_of_vertices() == 2 * 16
    assert d.euler() == 2
    assert d.boundary.sum() == 2 * 12
    # a tiny coarse edge (shorter than 1e-3) keeps its own vertices too
    verts = {0: (0, 0), 1: (1e-5, 0), 2: (1e-5, 1), 3: (0, 1)}
    d = densify(QuadMesh.from_vertices_and_faces(verts, [[0, 1, 2, 3]]), density=4)
    assert d.number_of_vertices() == 25


def test_shared_edges_are_welded_topologically():
    m = annulus(6, 2)
    d = densify(m, density=3)
    assert d.number_of_vertices() == 6 * 3 * (2 * 3 + 1)
    assert d.euler() == 0
    assert d.number_of_edges() == d.number_of_vertices() + d.number_of_faces()
    for (u, v), chain in d.coarse_edge_map.items():
        assert chain[0] == d.coarse_vertex_map[u] and chain[-1] == d.coarse_vertex_map[v]
        assert (d.coarse_edge_map[(v, u)] == chain[::-1]).all()


def test_curved_edges_are_resampled_by_arc_length():
    m = grid(1, 1, size=2.0)
    # edge 0-1 as a half circle below the x axis, from (0, 0) to (2, 0)
    t = np.linspace(np.pi, 2 * np.pi, 201)
    arc = np.column_stack([1 + np.cos(t), np.sin(t)])
    m.attributes["edge_polylines"] = {"0-1": arc.tolist()}
    d = densify(m, density=4, curved=True)
    chain = d.vertices[d.coarse_edge_map[(0, 1)]]
    r = np.linalg.norm(chain[:, :2] - [1, 0], axis=1)
    assert np.allclose(r, 1, atol=1e-4)
    gaps = np.linalg.norm(np.diff(chain, axis=0), axis=1)
    assert np.allclose(gaps, gaps[0], rtol=1e-3)
    assert d.attributes["curved_edges"] == 1
    # straight mode ignores the polylines; the opposite side stays straight in both
    assert np.allclose(densify(m, density=4).vertices[d.coarse_edge_map[(0, 1)]][:, 1], 0)
    # lengths for the target length follow the curve
    assert strip_lengths(m, curved=True).max() > strip_lengths(m).max()


def test_surface_positions_are_used_when_present():
    m = grid(2, 2)
    for k, a in m.vertex.items():
        x, y, _ = a["xyz"]
        a["surface_xyz"] = (x, y, x * y)
    d = densify(m, density=2)
    assert d.attributes["geometry"] == "surface_xyz"
    assert d.vertices[:, 2].max() == 4.0
    assert densify(m, density=2, use_surface=False).vertices[:, 2].max() == 0.0


def test_british_museum_curved_on_the_surface():
    from topofind.examples.british_museum import british_museum_domain, british_museum_surface
    from topofind.geometry.decomposition import decompose

    m = decompose(british_museum_domain(), surface=british_museum_surface()).mesh
    d = densify(m, target_length=2.0, curved=True)
    assert d.attributes["curved_edges"] == m.number_of_edges()
    assert d.euler() == 0
    assert len(d.singular_vertices()) == 8
    # the dense boundary points of the curved edges lie on the 3-D edge polylines
    polys = m.attributes["edge_polylines_3d"]
    for key, pl in list(polys.items())[:5]:
        u, v = map(int, key.split("-"))
        pts = d.vertices[d.coarse_edge_map[(u, v)]]
        pl = np.asarray(pl)
        seg_d = np.linalg.norm(pts[:, None] - pl[None], axis=2).min(axis=1)
        step = np.linalg.norm(np.diff(pl, axis=0), axis=1).max()
        assert seg_d.max() <= step


# ------------------------------------------------------------------------------------ setters


def test_density_setters():
    m = topology_0()
    assert set(strip_densities(m, density=3).values()) == {3}
    assert set(strip_densities(m, faces=12 * 49).values()) == {7}
    assert set(strip_densities(m, faces=1).values()) == {1}
    d = strip_densities(m, target_length=0.5, overrides={"0-1": 9, 2: 1})
    assert d[0] == 9 and d[2] == 1
    assert strip_densities(m, overrides={i: 2 for i in range(9)}) == {i: 2 for i in range(9)}
    # degenerate pole rungs are left out of the mean length
    pm = read_mesh(DATA / "topology0_poles_compas1.json")
    lengths = strip_lengths(pm)
    assert (lengths > 0).all()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"density": 0}, "at least 1"),
        ({"density": -2}, "at least 1"),
        ({"density": 2.5}, "whole number"),
        ({"target_length": 0}, "positive"),
        ({"target_length": -1.0}, "positive"),
        ({"target_length": float("nan")}, "positive"),
        ({"faces": 0}, "at least 1"),
        ({"density": 2, "overrides": {0: 0}}, "at least 1"),
        ({"density": 2, "overrides": {99: 2}}, "no such strip"),
        ({"density": 2, "overrides": {(0, 19): 2}}, "not an edge"),
        ({"density": 2, "overrides": {"x-y": 2}}, "strip index or an edge"),
        ({"overrides": {0: 2}}, "no density for strip"),
        ({}, "no density for strip"),
        ({"density": 2, "faces": 10}, "not density and faces"),
        ({"density": 1000}, "more than the maximum"),
        ({"density": 30, "max_faces": 1000}, "more than the maximum 1,000"),
    ],
)
def test_bad_densities(kwargs, message):
    with pytest.raises(InputError, match=message):
        densify(topology_0(), **kwargs)


def test_non_quad_input():
    m = QuadMesh.from_vertices_and_faces({0: (0, 0), 1: (1, 0), 2: (2, 1), 3: (1, 2), 4: (0, 1)}, [[0, 1, 2, 3, 4]])
    with pytest.raises(InputError, match="5-gon"):
        densify(m, density=2)
    m = QuadMesh.from_vertices_and_faces({0: (0, 0), 1: (1, 0), 2: (0, 1)}, [[0, 1, 2]])
    with pytest.raises(InputError, match="triangle without a pole"):
        densify(m, density=2)
    with pytest.raises(InputError, match="no faces"):
        densify(QuadMesh(), density=2)


def test_max_faces_default():
    assert MAX_FACES == 2_000_000
    m = grid(1, 1)
    with pytest.raises(InputError, match="2,000,000"):
        densify(m, density=1415)


def test_partial_pole_adds_the_edges_of_its_quads():
    # pole 1 on the boundary with two pseudo-quads (1, 4, 5), (1, 5, 0) and one quad (1, 2, 3, 4)
    verts = {0: (0, 0), 1: (1, 0), 2: (2, 0), 3: (2, 1), 4: (1, 1), 5: (0, 1)}
    m = QuadMesh.from_vertices_and_faces(verts, {0: [1, 2, 3, 4], 1: [1, 4, 5], 2: [1, 5, 0]}, poles={1: 1, 2: 1})
    assert not m.is_full_pole(1)
    d = densify(m, overrides={(4, 5): 3, (5, 0): 4, (0, 1): 2, (1, 2): 5})
    # fan spokes 3 + 4 + 1 (open fan on the boundary), plus the quad's edge along 1-2
    assert d.valence()[d.coarse_vertex_map[1]] == 3 + 4 + 1 + 1
    assert len(d.triangles) == 3 + 4 and d.euler() == 1


def test_boundary_vertices_on_the_true_curves():
    """With ``curves``, the dense vertices of coarse boundary edges lie on the true curves (the
    circle of the Reading Room, not chords nor its 360-gon)."""
    from topofind.engine.library import builtin_library
    from topofind.engine.relabel import relabel_like
    from topofind.engine.runner import Runner
    from topofind.examples.british_museum import BM_A, british_museum_domain
    from topofind.geometry.decomposition import decompose
    from topofind.geometry.remap import fit_boundary

    domain = british_museum_domain()
    mesh = relabel_like(decompose(domain).mesh, topology_0())
    Runner(builtin_library()).run(mesh, "[K@(9,8)+K@(10,11)]-J@(8,10)-J@(11,9)")  # 4 vertices on the circle
    curves = domain.boundary_curves()
    fitted = fit_boundary(mesh, curves)
    polyline = densify(fitted, 4.0, curved=True, use_surface=False)
    exact = densify(fitted, 4.0, curved=True, use_surface=False, curves=curves)
    for dense, worst in ((polyline, 1e-7), (exact, 1e-9)):
        b = dense.vertices[dense.boundary]
        r = np.hypot(b[:, 0], b[:, 1])
        near = r < BM_A + 1.0
        assert near.sum() > 20
        err = np.abs(r[near] - BM_A).max()
        assert (err < worst) if dense is exact else (err > worst)
