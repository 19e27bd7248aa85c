"""Fabrication metrics (topofind.metrics): planarity C, skewness S, edge-length regularity L."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.optimize import minimize

from topofind.metrics import (
    FabricationMetrics,
    edge_lengths,
    equiangle,
    fabrication_metrics,
    face_planarity,
    face_skewness,
    mesh_metrics,
    panel_areas,
)
from topofind.polygons import group_faces

SQ3 = math.sqrt(3.0)


def grid(nx: int, ny: int, dx: float = 1.0, dy: float = 1.0):
    """A planar nx x ny grid of rectangles in z = 0, counter-clockwise quads."""
    x, y = np.meshgrid(np.arange(nx + 1) * dx, np.arange(ny + 1) * dy, indexing="ij")
    v = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    k = (i * (ny + 1) + j).ravel()
    quads = np.column_stack([k, k + ny + 1, k + ny + 2, k + 1])
    return v, quads


def rigid(v, seed=0, offset=(1e3, -2e3, 5e2)):
    """A random rotation and a large translation (metrics are invariant)."""
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return v @ q.T + np.asarray(offset)


# ---- planar regular grid ------------------------------------------------------------------


@pytest.mark.parametrize("planarity", ["segments", "lines"])
def test_planar_regular_grid_is_perfect(planarity):
    v, q = grid(7, 5)
    m = fabrication_metrics(rigid(v), q, planarity=planarity)
    assert isinstance(m, FabricationMetrics)
    assert m.C == pytest.approx(0, abs=1e-12)
    assert m.S == pytest.approx(0, abs=1e-9)
    assert m.L == pytest.approx(0, abs=1e-9)
    assert m.L_relative == pytest.approx(0, abs=1e-12)
    assert m.per_face_C.shape == m.per_face_S.shape == (35,)
    assert m.edge_lengths.shape == (7 * 6 + 5 * 8,)
    assert np.allclose(m.edge_lengths, 1.0)
    assert m.face_areas == pytest.approx(np.ones(35))
    assert (m.edge_length_min, m.edge_length_max) == pytest.approx((1.0, 1.0))


def test_rectangles_have_no_skew_but_edge_spread():
    v, q = grid(3, 2, dx=1.0, dy=2.0)
    m = fabrication_metrics(v, q)
    assert m.C == 0 and m.S == pytest.approx(0, abs=1e-12)
    lengths = np.r_[np.ones(3 * 3), 2 * np.ones(2 * 4)]  # 9 x-edges of 1, 8 y-edges of 2
    assert m.L == pytest.approx(lengths.std())
    assert m.L_relative == pytest.approx(lengths.std() / lengths.mean())
    assert m.edge_length_mean == pytest.approx(lengths.mean())


# ---- planarity ------------------------------------------------------------------------------


@pytest.mark.parametrize("h", [0.05, 0.3, 1.0])
@pytest.mark.parametrize("planarity", ["segments", "lines"])
def test_twisted_quad_symmetric(h, planarity):
    # Diagonal a-c lies in z = 0, b-d in z = h; they cross in plan at (0.5, 0.5): d = h.
    v = np.array([[0, 0, 0], [1, 0, h], [1, 1, 0], [0, 1, h]], float)
    c = face_planarity(rigid(v, 3), [[0, 1, 2, 3]], planarity=planarity)
    assert c[0] == pytest.approx(h / math.sqrt(2))


def test_twisted_quad_hand_calculation():
    # a = 0, b = (1,0,0), c = (1,1,0), d = (0,1,1/2).  p = c - a = (1,1,0), q = d - b = (-1,1,1/2).
    # n = p x q = (1/2, -1/2, 2), |n| = sqrt(4.5); distance = |(b - a) . n| / |n| = 0.5 / sqrt(4.5).
    # The closest points lie inside both diagonals, so segments and lines agree.
    # Mean diagonal = (sqrt 2 + 1.5) / 2.
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.5]], float)
    expected = (0.5 / math.sqrt(4.5)) / ((math.sqrt(2) + 1.5) / 2)
    for planarity in ("segments", "lines"):
        m = fabrication_metrics(v, np.array([[0, 1, 2, 3]]), planarity=planarity)
        assert m.C == pytest.approx(expected, rel=1e-12)
        assert m.per_face_C[0] == pytest.approx(0.161760, abs=1e-6)


def test_planar_dart_segments_versus_lines():
    # Non-convex planar quad, reflex at c. The diagonal b-d is the line x + y = 2; the diagonal a-c
    # ends at (0.5, 0.5), at 1/sqrt(2) from it (foot (1, 1) inside b-d). Mean diagonal = (sqrt(1/2)
    # + sqrt(8)) / 2, so C = 0.4 with segments; the lines cross: C = 0.
    v = np.array([[0, 0, 0], [2, 0, 0], [0.5, 0.5, 0], [0, 2, 0]], float)
    f = [[0, 1, 2, 3]]
    assert face_planarity(v, f, planarity="segments")[0] == pytest.approx(0.4)
    assert face_planarity(v, f, planarity="lines")[0] == pytest.approx(0.0, abs=1e-12)
    # its true area is 1 (shoelace), the other split would overlap
    assert panel_areas(v, f)[0] == pytest.approx(1.0)
    # interior angles 90, 18.43, 233.13, 18.43: S = (233.13 - 90) / 90
    reflex = 360 - math.degrees(math.acos(-0.6))
    assert face_skewness(v, f)[0] == pytest.approx((reflex - 90) / 90)


def test_skewed_quad_segments_exceed_lines():
    # A strongly skewed lifted quad whose diagonal lines meet outside the segments.
    v = np.array([[0, 0, 0], [3, 0, 0], [3.2, 0.3, 0.4], [2.9, 0.2, 0.0]], float)
    seg = face_planarity(v, [[0, 1, 2, 3]], planarity="segments")[0]
    lin = face_planarity(v, [[0, 1, 2, 3]], planarity="lines")[0]
    assert seg > lin + 1e-3


def _brute_segment_distance(p0, p1, q0, q1):
    def f(st):
        return float(np.sum((p0 + st[0] * (p1 - p0) - q0 - st[1] * (q1 - q0)) ** 2))
    s = np.linspace(0, 1, 41)
    S, T = np.meshgrid(s, s, indexing="ij")
    pts = p0 + S[..., None] * (p1 - p0) - q0 - T[..., None] * (q1 - q0)
    k = np.unravel_index(np.argmin((pts ** 2).sum(-1)), S.shape)
    res = minimize(f, [S[k], T[k]], bounds=[(0, 1), (0, 1)], method="L-BFGS-B",
                   options={"ftol": 1e-15, "gtol": 1e-12})
    return math.sqrt(min(res.fun, f([S[k], T[k]])))


def test_segment_distance_against_brute_force():
    rng = np.random.default_rng(7)
    v = rng.normal(size=(400, 3))
    quads = np.arange(400).reshape(100, 4)
    c = face_planarity(v, quads, planarity="segments")
    for k, (a, b, cc, d) in enumerate(quads):
        mean_diag = 0.5 * (np.linalg.norm(v[cc] - v[a]) + np.linalg.norm(v[d] - v[b]))
        expected = _brute_segment_distance(v[a], v[cc], v[b], v[d]) / mean_diag
        assert c[k] == pytest.approx(expected, abs=1e-6), k
    lines = face_planarity(v, quads, planarity="lines")
    assert np.all(lines <= c + 1e-12)  # lines are never farther apart than segments


# ---- skewness -------------------------------------------------------------------------------


@pytest.mark.parametrize("alpha", [30.0, 60.0, 75.0, 89.0])
def test_rhombus_skewness(alpha):
    a = math.radians(alpha)
    v = np.array([[0, 0, 0], [1, 0, 0], [1 + math.cos(a), math.sin(a), 0], [math.cos(a), math.sin(a), 0]])
    theta_max = 180.0 - alpha
    expected = (theta_max - 90.0) / 90.0  # = (90 - theta_min) / 90
    assert face_skewness(rigid(v), [[0, 1, 2, 3]])[0] == pytest.approx(expected)
    # orientation and starting vertex do not matter
    assert face_skewness(v, [[2, 1, 0, 3]])[0] == pytest.approx(expected)
    assert face_skewness(v, [[1, 2, 3, 0]])[0] == pytest.approx(expected)


def test_skewness_of_triangles_uses_60():
    h = SQ3 / 2
    v = np.array([[0, 0, 0], [1, 0, 0], [0.5, h, 0], [0, 1, 0]], float)
    s = face_skewness(v, [[0, 1, 2], [0, 1, 3]])
    assert s[0] == pytest.approx(0, abs=1e-12)  # equilateral
    # right isosceles: 90, 45, 45 -> max((90-60)/120, (60-45)/60) = 0.25
    assert s[1] == pytest.approx(0.25)


def test_pentagons_use_108():
    assert equiangle(5) == 108.0
    t = np.linspace(0, 2 * np.pi, 6)[:-1]
    regular = np.column_stack([np.cos(t), np.sin(t), np.zeros(5)])
    # "house": angles 90, 90, 135, 90, 135 -> max((135-108)/72, (108-90)/108) = 0.375
    house = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [1, 2, 0], [0, 1, 0]], float)
    v = np.vstack([regular, house + [5, 0, 0]])
    faces = [np.arange(5), np.arange(5, 10)]
    m = fabrication_metrics(v, faces)
    assert m.per_face_S == pytest.approx([0.0, 0.375], abs=1e-12)
    assert np.isnan(m.per_face_C).all()  # no planarity for pentagons
    assert np.isnan(m.C)  # and nothing enters C
    area_regular = 2.5 * math.sin(2 * math.pi / 5)
    assert m.face_areas == pytest.approx([area_regular, 3.0])
    assert m.S == pytest.approx(0.375 * 3.0 / (3.0 + area_regular))
    assert m.as_dict()["C"] is None


def test_hexagon_fan_and_general_ngons():
    for n in (6, 7, 9):
        t = np.linspace(0, 2 * np.pi, n + 1)[:-1]
        v = np.column_stack([np.cos(t), np.sin(t), np.zeros(n)])
        assert face_skewness(v, [np.arange(n)])[0] == pytest.approx(0, abs=1e-9)
        assert panel_areas(v, [np.arange(n)])[0] == pytest.approx(0.5 * n * math.sin(2 * math.pi / n))


# ---- area weighting -------------------------------------------------------------------------


def test_area_weighting_two_faces():
    # A unit square (S = 0) and a 60-degree rhombus of side 2 (S = 1/3, area 4 sin 60).
    c, s = 0.5, SQ3 / 2
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                  [3, 0, 0], [5, 0, 0], [5 + 2 * c, 2 * s, 0], [3 + 2 * c, 2 * s, 0]], float)
    m = fabrication_metrics(v, np.array([[0, 1, 2, 3], [4, 5, 6, 7]]))
    a2 = 4 * s
    assert m.face_areas == pytest.approx([1.0, a2])
    assert m.per_face_S == pytest.approx([0.0, 1 / 3])
    assert m.S == pytest.approx((1 / 3) * a2 / (1 + a2))
    assert m.S_mean == pytest.approx(1 / 6)  # unweighted
    assert (m.S_min, m.S_max) == pytest.approx((0.0, 1 / 3))


def test_area_weighting_planarity():
    # Two symmetric twisted quads: unit (C = h/sqrt2) and scaled by 3 with twist 3k (same shape,
    # C = k/sqrt2) -> weights 1 and ~9.
    h, k = 0.2, 0.05
    q1 = np.array([[0, 0, 0], [1, 0, h], [1, 1, 0], [0, 1, h]], float)
    q2 = 3 * np.array([[0, 0, 0], [1, 0, k], [1, 1, 0], [0, 1, k]], float) + [5, 0, 0]
    v = np.vstack([q1, q2])
    m = fabrication_metrics(v, [[0, 1, 2, 3], [4, 5, 6, 7]])
    a1, a2 = m.face_areas
    # each twisted quad splits into two congruent triangles
    t1 = 0.5 * np.linalg.norm(np.cross(q1[1] - q1[0], q1[2] - q1[0]))
    assert a1 == pytest.approx(2 * t1)
    assert a2 == pytest.approx(9 * 2 * 0.5 * np.linalg.norm(np.cross([1, 0, k], [1, 1, 0])))
    c1, c2 = h / math.sqrt(2), k / math.sqrt(2)
    assert m.per_face_C == pytest.approx([c1, c2])
    assert m.C == pytest.approx((a1 * c1 + a2 * c2) / (a1 + a2))
    assert m.C_mean == pytest.approx((c1 + c2) / 2)
    assert (m.C_min, m.C_max) == pytest.approx((c2, c1))


def test_non_planar_quad_area_is_two_triangles_and_relabel_invariant():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(4, 3))
    a, b, c, d = v
    t = lambda x, y, z: 0.5 * np.linalg.norm(np.cross(y - x, z - x))  # noqa: E731
    expected = min(t(a, b, c) + t(a, c, d), t(b, c, d) + t(b, d, a))
    for f in ([0, 1, 2, 3], [1, 2, 3, 0], [3, 2, 1, 0], [2, 3, 0, 1]):
        assert panel_areas(v, [f])[0] == pytest.approx(expected)


# ---- triangles at poles ---------------------------------------------------------------------


def fan_with_ring(h=0.1):
    """A square pole fan (4 right isosceles triangles around the origin) inside a ring of
    4 twisted quads of the same symmetric shape."""
    inner = np.array([[1, -1, 0], [1, 1, 0], [-1, 1, 0], [-1, -1, 0]], float)
    outer = 2 * inner
    outer[:, 2] = [h, -h, h, -h]
    v = np.vstack([[0, 0, 0], inner, outer])
    triangles = np.array([[0, 1 + i, 1 + (i + 1) % 4] for i in range(4)])
    quads = np.array([[1 + i, 5 + i, 5 + (i + 1) % 4, 1 + (i + 1) % 4] for i in range(4)])
    return v, quads, triangles


def test_triangle_fan_alone():
    v, _, tri = fan_with_ring()
    m = fabrication_metrics(v, tri)
    assert m.per_face_C == pytest.approx(np.zeros(4))
    assert m.C == 0.0
    assert m.per_face_S == pytest.approx(np.full(4, 0.25))  # 90/45/45 with theta_e = 60
    assert m.S == pytest.approx(0.25)
    assert m.face_areas == pytest.approx(np.ones(4))
    assert m.edge_lengths.size == 8


def test_triangle_fan_in_the_weighting():
    v, quads, tri = fan_with_ring()
    incl = fabrication_metrics(v, quads, triangles=tri)
    excl = fabrication_metrics(v, quads, triangles=tri, triangles_in_C=False)
    assert incl.face_sizes.tolist() == [4] * 4 + [3] * 4
    assert incl.triangles_in_C and not excl.triangles_in_C
    aq, at = incl.face_areas[:4], incl.face_areas[4:]
    cq = incl.per_face_C[:4]
    assert cq.min() > 0 and np.allclose(incl.per_face_C[4:], 0)
    assert incl.C == pytest.approx((aq * cq).sum() / (aq.sum() + at.sum()))
    assert excl.C == pytest.approx((aq * cq).sum() / aq.sum())
    assert excl.C > incl.C
    # unweighted C statistics follow the same selection
    assert incl.C_min == 0.0 and excl.C_min == pytest.approx(cq.min())
    # S and L do not depend on the choice; S counts the triangles with theta_e = 60
    assert incl.S == excl.S and incl.L == excl.L
    a = incl.face_areas
    assert incl.S == pytest.approx((a * incl.per_face_S).sum() / a.sum())
    assert incl.per_face_S[4:] == pytest.approx(np.full(4, 0.25))


def test_input_forms_agree():
    v, quads, tri = fan_with_ring()
    a = fabrication_metrics(v, quads, triangles=tri)
    b = fabrication_metrics(v, [*quads, *tri])
    c = fabrication_metrics(v, [list(f) for f in quads] + [tuple(f) for f in tri])
    for x in (b, c):
        assert x.C == a.C and x.S == a.S and x.L == a.L
        assert np.array_equal(x.per_face_S, a.per_face_S)
    # faces of mixed sizes keep their input order
    mixed = [tri[0], quads[0], tri[1], quads[1]]
    m = fabrication_metrics(v, mixed)
    assert m.face_sizes.tolist() == [3, 4, 3, 4]
    assert m.per_face_C[[0, 2]].tolist() == [0.0, 0.0]
    assert m.per_face_C[1] == pytest.approx(a.per_face_C[0])
    g = group_faces(mixed)
    assert g.groups[3][0].tolist() == [0, 2] and g.groups[4][0].tolist() == [1, 3]


def test_edges_are_unique_and_2d_vertices_accepted():
    v, q = grid(2, 2)
    assert edge_lengths(v[:, :2], q).size == 12
    m = fabrication_metrics(v[:, :2], q)
    assert m.number_of_edges == 12 and m.number_of_faces == 4


def test_errors():
    v, q = grid(1, 1)
    with pytest.raises(ValueError):
        fabrication_metrics(v, q, planarity="plane")
    with pytest.raises(ValueError):
        fabrication_metrics(v, [[0, 1]])
    with pytest.raises(ValueError):
        fabrication_metrics(v, [[0, 1, 99]])
    with pytest.raises(ValueError):
        fabrication_metrics(v[:, :1], q)


def test_empty_mesh():
    m = fabrication_metrics(np.zeros((0, 3)), np.zeros((0, 4), int))
    assert m.number_of_faces == 0 and np.isnan(m.C) and np.isnan(m.S) and np.isnan(m.L)


def test_as_dict_is_json():
    v, quads, tri = fan_with_ring()
    m = fabrication_metrics(v, quads, triangles=tri)
    d = m.as_dict()
    assert set(FabricationMetrics.SCALARS) <= set(d)
    assert d["number_of_faces"] == 8 and d["number_of_edges"] == 16
    full = json.loads(json.dumps(m.as_dict(arrays=True)))
    assert len(full["per_face_C"]) == 8 and len(full["edge_lengths"]) == 16
    assert m.vector().tolist() == [m.C, m.S, m.L]
    assert m.vector(("L_relative",)).tolist() == [m.L_relative]


# ---- against a naive per-face loop ----------------------------------------------------------


def naive(vertices, faces):
    """Per-face Python reference: interior angles from acos, areas by fan / shoelace in plane."""
    per_c, per_s, areas, edges = [], [], [], set()
    for f in faces:
        P = [np.asarray(vertices[i], float) for i in f]
        n = len(P)
        angles = []
        normal = np.zeros(3)
        cen = sum(P) / n
        for i in range(n):
            normal += 0.5 * np.cross(P[i] - cen, P[(i + 1) % n] - cen)
        for i in range(n):
            u, w = P[i - 1] - P[i], P[(i + 1) % n] - P[i]
            ang = math.degrees(math.acos(max(-1.0, min(1.0, u @ w / (np.linalg.norm(u) * np.linalg.norm(w))))))
            if np.cross(w, u) @ normal < 0:
                ang = 360 - ang
            angles.append(ang)
            edges.add((min(f[i], f[(i + 1) % n]), max(f[i], f[(i + 1) % n])))
        te = 180.0 * (n - 2) / n
        per_s.append(max((max(angles) - te) / (180 - te), (te - min(angles)) / te))
        if n == 4:
            a, b, c, d = P
            tri = lambda x, y, z: 0.5 * np.linalg.norm(np.cross(y - x, z - x))  # noqa: E731
            areas.append(min(tri(a, b, c) + tri(a, c, d), tri(b, c, d) + tri(b, d, a)))
            per_c.append(_brute_segment_distance(a, c, b, d) / (0.5 * (np.linalg.norm(c - a) + np.linalg.norm(d - b))))
        elif n == 3:
            areas.append(0.5 * np.linalg.norm(np.cross(P[1] - P[0], P[2] - P[0])))
            per_c.append(0.0)
        else:
            areas.append(float(np.linalg.norm(normal)))
            per_c.append(float("nan"))
    lengths = np.array([np.linalg.norm(vertices[i] - vertices[j]) for i, j in sorted(edges)])
    return np.array(per_c), np.array(per_s), np.array(areas), lengths


def test_random_perturbed_mesh_matches_naive_loop():
    rng = np.random.default_rng(11)
    v, q = grid(6, 5, dx=1.3, dy=0.8)
    v = v + rng.normal(scale=[0.15, 0.15, 0.3], size=v.shape)
    tri = np.array([[0, 1, 7]])  # a redundant-ish extra triangle over a corner
    faces = [*q, *tri, np.array([40, 41, 35, 34, 33])]
    m = fabrication_metrics(v, faces)
    c, s, a, lengths = naive(v, faces)
    assert np.allclose(m.per_face_S, s, atol=1e-9)
    assert np.allclose(m.face_areas, a)
    assert np.allclose(m.per_face_C, c, atol=1e-6, equal_nan=True)
    assert np.allclose(np.sort(m.edge_lengths), np.sort(lengths))
    assert m.L == pytest.approx(lengths.std())
    keep = ~np.isnan(c)
    assert m.C == pytest.approx((a[keep] * c[keep]).sum() / a[keep].sum(), abs=1e-7)
    assert m.S == pytest.approx((a * s).sum() / a.sum())


def test_dense_mesh_object():
    from topofind.dense import densify
    from topofind.engine.examples import grid as coarse_grid

    d = densify(coarse_grid(2, 2), density=3)
    m = mesh_metrics(d)
    assert m.number_of_faces == len(d.quads) + len(d.triangles)
    assert m.C == pytest.approx(0, abs=1e-12) and m.S == pytest.approx(0, abs=1e-9)

    class Faces:
        vertices = d.vertices
        faces = [list(f) for f in d.quads]

    assert mesh_metrics(Faces()).S == pytest.approx(m.S)


def test_padded_faces_and_pseudo_quads():
    v, quads, tri = fan_with_ring()
    ref = fabrication_metrics(v, quads, triangles=tri)
    padded = np.vstack([quads, np.column_stack([tri, -np.ones(len(tri), int)])])
    m = fabrication_metrics(v, padded)
    assert m.face_sizes.tolist() == [4] * 4 + [3] * 4
    assert np.array_equal(m.per_face_S, ref.per_face_S) and m.C == ref.C and m.L == ref.L
    # 2018-style pseudo-quads [p, p, a, b] (and a closing repeat) are the triangles they are
    pseudo = [*quads, *[[t[0], t[0], t[1], t[2]] for t in tri[:2]], *[[t[0], t[1], t[2], t[0]] for t in tri[2:]]]
    p = fabrication_metrics(v, pseudo)
    assert p.face_sizes.tolist() == [4] * 4 + [3] * 4
    assert np.allclose(p.per_face_S, ref.per_face_S) and p.C == pytest.approx(ref.C)
    with pytest.raises(ValueError):
        fabrication_metrics(v, np.array([[0, -1, 1, 2]]))  # padding must come last
    with pytest.raises(ValueError):
        fabrication_metrics(v, [[1, 1, 2, 2]])  # two distinct vertices


def test_relaxation_polymesh():
    relaxation = pytest.importorskip("topofind.relaxation")
    pm = relaxation.PolyMesh.grid(4, 3, size=(4.0, 3.0))
    m = mesh_metrics(pm)
    assert m.number_of_faces == 12 and m.C == 0 and m.S == pytest.approx(0, abs=1e-9)
