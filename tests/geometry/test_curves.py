"""Curve features (docs/algorithms.md §4.2 "Curve features", §4.4-4.7): a curve is an internal slit for
the medial axis, then welded back, so the coarse mesh has a polyedge along it (interior edges,
its vertices fixed features marked ``feature_curve``) and keeps the domain's chi and boundaries."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from topofind.engine.topology import boundary_loops, singularity_census
from topofind.errors import InputError
from topofind.examples.british_museum import british_museum_domain
from topofind.geometry.decomposition import decompose
from topofind.geometry.domain import Domain, load_domain

from support import assert_valid

DATA = Path(__file__).parents[1] / "data" / "domains"
RECT = [[0, 0], [12, 0], [12, 8], [0, 8]]


def assert_valid_with_curves(mesh, domain):
    assert_valid(mesh, domain)
    polys = mesh.attributes["edge_polylines"]
    chains = mesh.attributes["feature_curves"]
    assert sorted(chains) == [str(i) for i in range(len(domain.curves))]
    for ci, chain in chains.items():
        cc = domain.curves[int(ci)]
        # the chain runs from the curve's first point to its last, along coarse edges
        assert np.allclose(mesh.vertex[chain[0]]["xyz"][:2], cc[0])
        assert np.allclose(mesh.vertex[chain[-1]]["xyz"][:2], cc[-1])
        for u, v in zip(chain, chain[1:]):
            assert mesh.has_edge(u, v)
            assert not mesh.is_boundary_edge(u, v)  # inside the mesh, not a hole
            pl = np.asarray(polys[f"{min(u, v)}-{max(u, v)}"])
            # the edge keeps the curve's polyline: its points lie on the curve
            from shapely.geometry import LineString, Point

            line = LineString(cc)
            assert max(line.distance(Point(p)) for p in pl) < 1e-9
        for v in chain:
            assert mesh.vertex[v]["feature_curve"] == int(ci) and mesh.vertex[v]["feature"]
        # free (interior) ends are poles; an end on the boundary is a boundary vertex
        for end, pt in ((chain[0], cc[0]), (chain[-1], cc[-1])):
            on_boundary = domain.polygon().boundary.distance(__import__("shapely").Point(pt)) < 1e-9
            assert mesh.is_boundary_vertex(end) == on_boundary
            assert mesh.is_pole(end) == (not on_boundary)
    assert sum(1 for v in mesh.vertices() if "feature_curve" in mesh.vertex[v]) == sum(len(c) for c in chains.values())


@pytest.mark.parametrize("factor", [1.0, 0.5, 2.0])
def test_slit_in_the_middle_of_a_rectangle(factor):
    # Cut along the slit, the rectangle is an annulus with a zero-width hole, and its medial axis
    # a loop around the slit (the British Museum's): four S nodes, each equidistant from two
    # sides and a slit end, so each end gets two grafts and nothing else reaches the slit.
    # Closing gives the slit loop two pieces (end to end, one per side); welded back, they are
    # one coarse edge. Census: the 12 patches of topology 0, of which the two between the two
    # nodes at each end are triangles at the slit end: pseudo-quads with their pole there.
    # V = 4 S + 8 B + 4 corners + 2 ends = 18, F = 12 (10 quads + 2 pseudo-quads), E = 29,
    # chi = 1, one boundary; the four S nodes 5-valent (-1/4 each), the four corners 2-valent
    # (+1/4 each), the two ends 3-valent poles with one pseudo-quad ((4 - 3 + 1)/4 = +1/2 each).
    dom = load_domain(DATA / "rectangle_slit.json")
    m = decompose(dom, spacing=dom.default_spacing() * factor).mesh
    assert_valid_with_curves(m, dom)
    assert (m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()) == (18, 29, 12)
    assert m.euler() == 1 and len(boundary_loops(m)) == 1
    assert len(m.face_pole) == 2 and len(m.poles()) == 2
    assert singularity_census(m) == {"interior": {5: 4}, "boundary": {2: 4}}
    chain = m.attributes["feature_curves"]["0"]
    assert len(chain) == 2 and [m.valence(v) for v in chain] == [3, 3]
    assert all(m.vertex[v]["role"] == "curve_end" for v in chain)


def test_slit_touching_the_outer_boundary():
    # A slit from the middle of the bottom side up to the centre: the slit is spliced into the
    # outer loop (its point on the side has two copies, its free end one), so the domain stays a
    # disc. Welded back: a polyedge from a boundary vertex (3-valent) to a free end (a pole),
    # through one interior vertex where a graft reached one side of the slit (mirrored on the
    # other by a rung, so that the two copies weld).
    dom = load_domain(DATA / "rectangle_slit_touching.json")
    assert dom.curve_touch == [0] and dom.curves[0][0].tolist() == [6.0, 0.0]
    assert [6.0, 0.0] in dom.outer.tolist()
    m = decompose(dom).mesh
    assert_valid_with_curves(m, dom)
    assert m.euler() == 1 and len(boundary_loops(m)) == 1
    chain = m.attributes["feature_curves"]["0"]
    assert m.is_boundary_vertex(chain[0]) and not any(m.is_boundary_vertex(v) for v in chain[1:])
    assert m.poles() == [chain[-1]]
    assert singularity_census(m)["boundary"] == {2: 4}


@pytest.mark.parametrize("spacing", [None, 0.8, 2.5])
def test_british_museum_with_a_radial_curve(spacing):
    # a radial line from the Reading Room outward (east): the court stays an annulus (chi 0, two
    # boundaries); the curve is a polyedge from the ring to a pole in the court
    data = british_museum_domain().to_dict()
    data["curves"] = [[[22.245, 0.0], [32.0, 0.0]]]
    dom = Domain.from_dict(data)
    assert dom.curve_touch == [1]
    m = decompose(dom, spacing=spacing).mesh
    assert_valid_with_curves(m, dom)
    assert m.euler() == 0 and len(boundary_loops(m)) == 2
    chain = m.attributes["feature_curves"]["0"]
    ring = [lp for lp in boundary_loops(m) if chain[0] in lp]
    assert len(ring) == 1 and len(ring[0]) < m.number_of_vertices()
    assert m.is_full_pole(chain[-1]) or len(m.vertex_faces(chain[-1])) == m.valence(chain[-1])
    # the four corners of the court stay the only boundary singularities
    assert singularity_census(m)["boundary"] == {2: 4}


def test_two_curves_and_a_bent_one():
    dom = Domain.from_dict(
        {"outer": [[0, 0], [20, 0], [20, 10], [0, 10]],
         "curves": [[[3, 5], [6, 5], [8, 7]], [[14, 0], [14, 4]]]}
    )  # fmt: skip
    m = decompose(dom).mesh
    assert_valid_with_curves(m, dom)


@pytest.mark.parametrize(
    "curves, message",
    [
        ([[[6, 4], [6, -2]]], "curve 0: crosses or touches the outer loop"),
        ([[[6, -2], [6, 10]]], "curve 0: crosses or touches the outer loop"),
        ([[[20, 4], [30, 4]]], "curve 0: lies outside the domain"),
        ([[[2, 4], [10, 4]], [[6, 2], [6, 6]]], "curves 0 and 1: cross"),
        ([[[2, 2], [6, 6], [6, 2], [2, 6]]], "curve 0: self-intersecting"),
        ([[[2, 2]]], "curve 0: needs at least 2 points"),
        ([[[2, 2], [2, 2], [3, 3]]], "curve 0: duplicate consecutive points 0 and 1"),
        ([[[2, 2], [float("nan"), 3]]], "curve 0: point 1 is not finite"),
        ([[[0, 4], [12, 4]]], "curve 0: both ends on the boundary"),
        ([[[2, 2], [4, 2], [4, 4], [2, 2]]], "curve 0: closed curves are not supported"),
        ([[[2, 4], [4, 4]], [[6, 4], [6, -2]]], "curve 1: crosses or touches the outer loop"),
        ([[[1, 4], [5, 4], [5, 0.05], [8, 0.05], [8, 4]]], "curve 0: comes within"),
    ],
)
def test_bad_curves_refused(curves, message):
    with pytest.raises(InputError) as exc:
        Domain.from_dict({"outer": RECT, "curves": curves})
    assert message in str(exc.value)


def test_curve_crossing_a_hole_refused():
    hole = [[[5, 3], [7, 3], [7, 5], [5, 5]]]
    with pytest.raises(InputError, match="curve 0: crosses or touches hole 0"):
        Domain.from_dict({"outer": RECT, "holes": hole, "curves": [[[2, 4], [10, 4]]]})
    with pytest.raises(InputError, match="curve 0: lies outside the domain"):
        Domain.from_dict({"outer": RECT, "holes": hole, "curves": [[[5.5, 4], [6.5, 4]]]})


def test_curve_samples_are_copies_by_identity():
    from topofind.geometry.sampling import sample_domain

    s = sample_domain(load_domain(DATA / "rectangle_slit.json"), 1.0)
    i = np.flatnonzero(s.curve >= 0)
    # slit loop: end, 3 samples on one side, end, the same 3 on the other side
    assert s.cid[i].tolist()[1:4] == s.cid[i].tolist()[5:8][::-1]
    assert s.curve_end[i].tolist() == [True, False, False, False, True, False, False, False]
    assert len(set(s.cid[i].tolist())) == 5


def test_a_rational_nurbs_circle_or_arc_is_recognised_and_nothing_else():
    from topofind.geometry.curves import Nurbs, as_circle

    h = np.sqrt(0.5)
    square = [[3, 0], [3, 2], [1, 2], [-1, 2], [-1, 0], [-1, -2], [1, -2], [3, -2], [3, 0]]
    circle = Nurbs(2, [0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], square, [1, h, 1, h, 1, h, 1, h, 1])
    out = as_circle(circle)
    assert out.kind == "circle" and np.allclose(out.c, (1, 0), atol=1e-12) and abs(out.r - 2) < 1e-12
    P = np.array([[5.0, 1.0], [1.0, -0.5]])
    assert np.allclose(out.closest(P), circle.closest(P), atol=1e-9)
    cw = as_circle(Nurbs(2, [0, 0, 0, 1, 1, 1], [[0, 2], [2, 2], [2, 0]], [1, h, 1]))  # clockwise quarter
    assert cw.kind == "arc" and not cw.ccw and np.allclose(cw.p0, (0, 2)) and np.allclose(cw.p1, (2, 0))
    assert abs(abs(cw.sweep) - np.pi / 2) < 1e-9
    ellipse = Nurbs(2, [0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], [[3 * x, y] for x, y in square], [1, h, 1, h, 1, h, 1, h, 1])
    assert as_circle(ellipse) is ellipse
    approx = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[1, 0], [1, 0.5523], [0.5523, 1], [0, 1]])  # the cubic Bezier quarter
    assert as_circle(approx) is approx
