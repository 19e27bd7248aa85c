"""The medial-axis decomposition (docs/algorithms.md §4): topology 0 on the British Museum, and the census
a designer would expect on simple domains (each case says why)."""

from __future__ import annotations

import json
from pathlib import Path

import networkx as nx
import numpy as np
import pytest

from topofind.engine.examples import topology_0
from topofind.engine.strips import collect_strips
from topofind.engine.topology import boundary_loops, singularity_census
from topofind.examples.british_museum import british_museum_domain, british_museum_surface
from topofind.geometry.decomposition import decompose
from topofind.geometry.domain import Domain, load_domain

from support import assert_valid

DATA = Path(__file__).parents[1] / "data" / "domains"


def incidence_graph(mesh) -> nx.Graph:
    g = nx.Graph()
    for v in mesh.vertices():
        g.add_node(("v", v), kind="v")
    for f in mesh.faces():
        g.add_node(("f", f), kind="f")
        for v in mesh.face[f]:
            g.add_edge(("v", v), ("f", f))
    for u, v in mesh.edges():  # edges too, so that quads sharing two vertices are told apart
        g.add_node(("e", u, v), kind="e")
        g.add_edge(("e", u, v), ("v", u))
        g.add_edge(("e", u, v), ("v", v))
    return g


def strip_lengths(mesh):
    return sorted(len(s) for s in collect_strips(mesh))


# ---------------------------------------------------------------- British Museum


@pytest.fixture(scope="module")
def bm():
    return decompose(british_museum_domain(), surface=british_museum_surface())


def test_british_museum_is_topology_0(bm):
    m = bm.mesh
    assert (m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()) == (20, 32, 12)
    assert m.euler() == 0 and len(boundary_loops(m)) == 2
    assert all(m.face_kind(f) == "quad" for f in m.faces())
    assert singularity_census(m) == {"interior": {5: 4}, "boundary": {2: 4}}
    strips = collect_strips(m)
    assert strip_lengths(m) == [2, 2, 2, 2, 3, 3, 3, 3, 4]
    assert [len(s) for s in strips if s.closed] == [4]
    assert nx.is_isomorphic(incidence_graph(m), incidence_graph(topology_0()))
    assert_valid(m, bm.domain)


def test_british_museum_stages_match_grammar_table(bm):
    # docs/algorithms.md §4.8: 4 S and 4 C faces, 4 S-S kept and 4 S-C pruned, 12 grafts
    sk = bm.skeleton
    assert len(sk.s_nodes) == 4 and len(sk.c_points) == 4
    kinds = sorted(b.kind for b in sk.branches)
    assert kinds == ["S-C"] * 4 + ["S-S"] * 4
    assert sum(len(g) for g in sk.grafts.values()) == 12
    assert not sk.rungs and not bm.graph.fixes


@pytest.mark.parametrize("spacing", [0.4, 0.8, 2.5])
def test_british_museum_stable_over_spacing(spacing):
    m = decompose(british_museum_domain(), spacing=spacing).mesh
    assert nx.is_isomorphic(incidence_graph(m), incidence_graph(topology_0()))


def test_british_museum_surface_coordinates(bm):
    m = bm.mesh
    for v in m.vertices():
        x, y, z = m.vertex[v]["surface_xyz"]
        assert (x, y) == pytest.approx(m.vertex[v]["xyz"][:2])
        assert 19.70 <= z <= 27.7
    # outer boundary at the edge height, Reading Room ring at the centre height
    loops = boundary_loops(m)
    zs = [[m.vertex[v]["surface_xyz"][2] for v in lp] for lp in loops]
    assert sorted(round(min(z), 3) for z in zs) == [19.71, 20.955]


def test_faces_counter_clockwise(bm):
    m = bm.mesh
    for f in m.faces():
        p = np.array([m.vertex[v]["xyz"][:2] for v in m.face[f]])
        area = 0.5 * (np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(np.roll(p[:, 0], -1), p[:, 1]))
        assert area > 0


def test_deterministic():
    a = decompose(load_domain(DATA / "rectangle_5points.json")).mesh.state()
    b = decompose(load_domain(DATA / "rectangle_5points.json")).mesh.state()
    assert a == b


# ---------------------------------------------------------------- designer's census

CASES = {
    # A rectangle's medial axis is one S-S segment forking at each end into two corner spurs
    # (pruned): the 2 x 3 grid, regular everywhere but the 4 corners.
    "rectangle": dict(faces=6, poles=0, census={"interior": {}, "boundary": {2: 4}}, strips=[2, 2, 2, 3, 3]),
    # The elbow of the L is a node where the two arms' axes meet the reflex corner: one 5-valent
    # vertex (3 grafts + 2 branches) and the reflex corner grafted (3-valent, regular); 5 corners.
    "l_shape": dict(faces=9, poles=0, census={"interior": {5: 1}, "boundary": {2: 5}}),
    # A disc's medial axis is a single point: it becomes a 3-valent centre with three grafts and
    # three boundary corners between them (the tripod, index 1/4 + 3 x 1/4 = 1).
    "disc": dict(faces=3, poles=0, census={"interior": {3: 1}, "boundary": {2: 3}}, strips=[2, 2, 2]),
    # An annulus has a closed medial loop and no singularity: rungs every quarter turn (flip
    # guard) give a ring of 2 x 4 quads, all vertices regular.
    "disc_hole": dict(faces=8, poles=0, census={"interior": {}, "boundary": {}}, strips=[2, 2, 2, 2, 4, 4]),
    # Three holes: four medial nodes (three between the outer loop and two holes, one between the
    # three holes), each with 3 branches and 3 grafts: four 6-valent vertices, index 4 x -1/2 = -2.
    "disc_3holes": dict(poles=0, census={"interior": {6: 4}, "boundary": {}}),
    # A point feature acts as a hole shrunk to a point: like the British Museum, four 5-valent
    # nodes around it, and the four patches touching it are pseudo-quads with the pole there.
    "rectangle_1point": dict(faces=12, poles=1, pseudo=4, census={"interior": {5: 4}, "boundary": {2: 4}}),
    # Five point features: every one a full pole; the corners stay the only boundary singularities.
    "rectangle_5points": dict(poles=5, census_boundary={2: 4}),
    # The shallow dent is a concave kink no singular face reaches: the kink guard grafts a rung to
    # it, so it is a coarse vertex (regular, 3-valent) and the rectangle becomes a 2 x 4 grid.
    "dent": dict(faces=8, poles=0, census={"interior": {}, "boundary": {2: 4}}, strips=[2, 2, 2, 2, 4, 4]),
    # A cross: the four arms' axes meet at one node grafted to the four reflex corners: one
    # 8-valent centre (index -1) and 8 convex corners (+2).
    "cross": dict(faces=16, poles=0, census={"interior": {8: 1}, "boundary": {2: 8}}),
    # A T: one junction of three arms grafted to two reflex corners and the top side: 6-valent.
    "t_shape": dict(faces=12, poles=0, census={"interior": {6: 1}, "boundary": {2: 6}}),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_designer_census(name):
    exp = CASES[name]
    dom = load_domain(DATA / f"{name}.json")
    m = decompose(dom).mesh
    assert_valid(m, dom)
    if "faces" in exp:
        assert m.number_of_faces() == exp["faces"]
    assert len(m.poles()) == exp["poles"]
    for p in m.poles():
        assert m.is_full_pole(p) and not m.is_boundary_vertex(p)
    if "pseudo" in exp:
        assert len(m.face_pole) == exp["pseudo"]
    if "census" in exp:
        assert singularity_census(m) == exp["census"]
    if "census_boundary" in exp:
        assert singularity_census(m)["boundary"] == exp["census_boundary"]
    if "strips" in exp:
        assert strip_lengths(m) == exp["strips"]


@pytest.mark.parametrize("name", ["rectangle", "l_shape", "disc_hole", "rectangle_1point", "cross"])
@pytest.mark.parametrize("factor", [0.5, 2.0])
def test_census_stable_over_spacing(name, factor):
    dom = load_domain(DATA / f"{name}.json")
    ref = decompose(dom).mesh
    m = decompose(dom, spacing=dom.default_spacing() * factor).mesh
    assert singularity_census(m) == singularity_census(ref)
    assert m.number_of_faces() == ref.number_of_faces()


def test_square_co_circular_centre_is_one_node():
    # Four tangent points of a square's inscribed circle are co-circular: one 4-branch node, the
    # 2 x 2 grid, whatever diagonal Qhull chose.
    dom = Domain.from_dict({"outer": [[0, 0], [4, 0], [4, 4], [0, 4]]})
    for sp in (0.5, 0.25, 0.2):
        m = decompose(dom, spacing=sp).mesh
        assert m.number_of_faces() == 4 and strip_lengths(m) == [2, 2, 2, 2]
        assert singularity_census(m) == {"interior": {}, "boundary": {2: 4}}


def test_triangle_with_one_boundary_vertex_is_fixed():
    # here two singular faces share a boundary vertex (a triangle patch, case 1 of §4.6): the
    # vertex is duplicated along the boundary and the patch becomes a quad
    dom = load_domain(DATA / "rectangle_shared_b.json")
    dec = decompose(dom, spacing=0.5)
    assert dec.graph.fixes["triangle: boundary vertex duplicated"] == 2
    assert_valid(dec.mesh, dom)
    assert len(dec.mesh.poles()) == 3


def test_triangle_with_two_boundary_vertices_is_merged():
    from topofind.geometry.extraction import CoarseGraph

    # S at the top, B1 -> B2 a boundary piece, closed by two other pieces through a corner C
    g = CoarseGraph()
    S = g.add_vertex((1.0, 1.0), "S")
    b1 = g.add_vertex((0.0, 0.0), "B", 0, 0)
    b2 = g.add_vertex((2.0, 0.0), "B", 1, 0)
    c = g.add_vertex((1.0, -1.0), "C", 2, 0)
    e_piece = g.add_edge(b1, b2, np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), "boundary")
    e_g1 = g.add_edge(S, b1, np.array([[1.0, 1.0], [0.0, 0.0]]), "graft")
    e_g2 = g.add_edge(S, b2, np.array([[1.0, 1.0], [2.0, 0.0]]), "graft")
    e_p2 = g.add_edge(b2, c, np.array([[2.0, 0.0], [1.0, -1.0]]), "boundary")
    e_p3 = g.add_edge(c, b1, np.array([[1.0, -1.0], [0.0, 0.0]]), "boundary")
    g.rot[S] = [2 * e_g2, 2 * e_g1]
    g.rot[b1] = [2 * e_piece, 2 * e_g1 + 1, 2 * e_p3 + 1]
    g.rot[b2] = [2 * e_p2, 2 * e_g2 + 1, 2 * e_piece + 1]
    g.rot[c] = [2 * e_p3, 2 * e_p2 + 1]
    faces = g.trace()
    tri = [f for f in faces if len(f) == 3 and any(g.edges[h >> 1][3] == "graft" for h in f)]
    assert len(tri) == 1
    assert g.merge_boundary_pair(tri[0])
    assert np.allclose(g.pos[b2], (1.0, 0.0))
    assert g.fixes["triangle: two boundary vertices merged"] == 1


def test_snapped_point_feature_is_a_corner():
    # a point 0.05 outside a 10 x 5 rectangle (within the 1 % tolerance) snaps onto the side
    # and becomes a coarse vertex there
    dom = Domain.from_dict({"outer": [[0, 0], [10, 0], [10, 5], [0, 5]], "points": [[5.0, -0.05], [3, 2.5]]})
    assert len(dom.corners) == 1 and len(dom.points) == 1
    m = decompose(dom).mesh
    assert_valid(m, dom)
    at = [v for v in m.vertices() if np.allclose(m.vertex[v]["xyz"][:2], (5.0, 0.0))]
    assert at and m.vertex[at[0]].get("feature")
    assert len(m.poles()) == 1


def test_nurbs_patch_parameter_domain():
    # a curved bicubic patch over a 2 x 1 parameter rectangle decomposes like a rectangle (2 x 3
    # grid), with its vertices on the surface
    from topofind.geometry.surfaces import NurbsSurface

    nu, nv = 5, 4
    P = np.zeros((nu, nv, 3))
    for i in range(nu):
        for j in range(nv):
            P[i, j] = (4.0 * i / (nu - 1), 2.0 * j / (nv - 1), 1.5 * np.sin(np.pi * i / (nu - 1)) * np.sin(np.pi * j / (nv - 1)))
    ku = np.r_[[0.0] * 4, 0.5, [1.0] * 4] * 2.0
    kv = np.r_[[0.0] * 4, [1.0] * 4]
    srf = NurbsSurface(3, 3, ku, kv, P, np.ones((nu, nv)))
    dom = srf.parameter_domain()
    dec = decompose(dom, surface=srf)
    m = dec.mesh
    assert_valid(m, dom)
    assert m.number_of_faces() == 6
    assert singularity_census(m) == {"interior": {}, "boundary": {2: 4}}
    uv = np.array([m.vertex[v]["xyz"][:2] for v in m.vertices()])
    xyz = np.array([m.vertex[v]["surface_xyz"] for v in m.vertices()])
    assert np.allclose(xyz, srf.evaluate(uv))
    assert xyz[:, 2].max() > 0.5  # really curved


def test_domain_files_are_the_contract():
    for p in DATA.glob("*.json"):
        data = json.loads(p.read_text())
        assert "outer" in data
        Domain.from_dict(data)
