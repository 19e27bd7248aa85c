"""Conway operators (docs/algorithms.md §7): counts, orientation, boundary preservation, singular elements."""

from pathlib import Path

import numpy as np
import pytest

from topofind.dense import densify
from topofind.engine.examples import grid, topology_0
from topofind.errors import InputError
from topofind.formats import read_mesh
from topofind.patterns import (
    BASIC,
    COMPOSITES,
    OPERATORS,
    Pattern,
    ambo,
    apply_operator,
    as_pattern,
    bevel,
    dual,
    expand,
    gyro,
    join,
    kis,
    meta,
    needle,
    ortho,
    snub,
    triangulate,
    truncate,
    zip_,
)
from topofind.polygons import Connectivity, FaceList, centroids

DATA = Path(__file__).parents[1] / "data"


def signed_areas(p: Pattern) -> np.ndarray:
    f = p.faces
    x, y = p.vertices[f.indices, 0], p.vertices[f.indices, 1]
    nxt = np.arange(len(f.indices)) + 1
    nxt[f.offsets[1:] - 1] = f.offsets[:-1]
    return 0.5 * np.add.reduceat(x * y[nxt] - x[nxt] * y, f.offsets[:-1])


def point_segment_distance(P, S):
    """Distance of every point of P (n, 3) to the nearest segment of S (m, 2, 3)."""
    a, b = S[:, 0][None], S[:, 1][None]
    ab = b - a
    t = np.clip(np.einsum("nmk,nmk->nm", P[:, None] - a, ab) / np.maximum(np.einsum("nmk,nmk->nm", ab, ab), 1e-300), 0, 1)
    q = a + t[..., None] * ab
    return np.linalg.norm(P[:, None] - q, axis=2).min(axis=1)


def boundary_of(p: Pattern):
    e = p.boundary_edges()
    return p.vertices[e], p.vertices[np.unique(e)]


@pytest.fixture(scope="module")
def t0_dense():
    return densify(topology_0(), density=3)


@pytest.fixture(scope="module")
def pole_dense():
    return densify(read_mesh(DATA / "topology0_poles_compas1.json"), density=2)


# ------------------------------------------------------------------------------------ counts


@pytest.mark.parametrize("nx, ny", [(1, 1), (3, 2), (5, 4)])
def test_counts_on_grids(nx, ny):
    V0, E0, F0, Eb = (nx + 1) * (ny + 1), nx * (ny + 1) + ny * (nx + 1), nx * ny, 2 * (nx + ny)
    g = grid(nx, ny)
    expected = {
        "dual": (F0 + Eb + 4, V0),
        "ambo": (E0 + 4, F0 + V0),
        "join": (V0 + F0, E0),
        "kis": (V0 + F0, 4 * F0),
        "needle": (V0 + F0 + Eb, 2 * E0),
        "gyro": (V0 + 2 * E0 + F0, 4 * F0),
        "triangulate-ac": (V0, 2 * F0),
        "triangulate-bd": (V0, 2 * F0),
    }
    for name, (nv, nf) in expected.items():
        p = OPERATORS[name](g)
        assert (p.number_of_vertices(), p.number_of_faces()) == (nv, nf), name
    assert set(gyro(g).degrees().tolist()) == {5}
    assert set(kis(g).degrees().tolist()) == {3}
    # ambo of an n x m grid: quads from faces and interior vertices, triangles at the boundary
    a = ambo(g)
    assert (a.degrees() == 4).sum() == F0 + (nx - 1) * (ny - 1)
    assert (a.degrees() == 3).sum() == Eb


def test_kis_triples_the_faces_of_a_triangle_mesh():
    t = triangulate(grid(4, 3))
    k = kis(t)
    assert k.number_of_faces() == 3 * t.number_of_faces()
    assert k.number_of_vertices() == t.number_of_vertices() + t.number_of_faces()


def test_composites_are_the_compositions():
    g = as_pattern(grid(3, 3))
    pairs = {
        "truncate": dual(kis(dual(g))), "ortho": join(join(g)), "expand": ambo(ambo(g)),
        "snub": dual(gyro(dual(g))), "meta": kis(join(g)), "bevel": dual(kis(dual(ambo(g)))), "zip": dual(kis(g)),
    }
    for name, ref in pairs.items():
        p = OPERATORS[name](g)
        assert p.faces == ref.faces and np.allclose(p.vertices, ref.vertices), name
        assert (p.face_singular == ref.face_singular).all() and (p.vertex_singular == ref.vertex_singular).all()
        assert p.name == name
    assert set(COMPOSITES) == {"truncate", "ortho", "expand", "snub", "meta", "bevel", "zip"}
    assert {"dual", "join", "ambo", "kis", "needle", "gyro"} <= set(BASIC)
    assert zip_(g).name == "zip" and truncate(g).name == "truncate"
    assert apply_operator("dual,kis", g).name == "kis(dual)"
    assert expand(g).name == "expand" and meta(g).name == "meta" and ortho(g).name == "ortho"
    assert snub(g).name == "snub" and bevel(g).name == "bevel"


@pytest.mark.parametrize("name", list(OPERATORS))
def test_orientation_and_euler(name, t0_dense):
    g = grid(4, 3)
    p = OPERATORS[name](g)
    assert (signed_areas(p) > 0).all()
    assert p.euler() == 1
    q = OPERATORS[name](t0_dense)
    assert q.euler() == 0
    Connectivity(q.number_of_vertices(), q.faces)  # an oriented manifold again


# ------------------------------------------------------------------------------------ boundary


@pytest.mark.parametrize("name", list(OPERATORS))
def test_boundary_is_preserved(name, t0_dense, pole_dense):
    for base in (as_pattern(grid(3, 2)), as_pattern(t0_dense), as_pattern(pole_dense)):
        p = OPERATORS[name](base)
        S0, P0 = boundary_of(base)
        S1, P1 = boundary_of(p)
        assert point_segment_distance(P1, S0).max() < 1e-9, "pattern boundary leaves the outline"
        assert point_segment_distance(P0, S1).max() < 1e-9, "outline not covered by the pattern boundary"
        L0 = np.linalg.norm(S0[:, 1] - S0[:, 0], axis=1).sum()
        L1 = np.linalg.norm(S1[:, 1] - S1[:, 0], axis=1).sum()
        assert abs(L1 - L0) < 1e-9 * L0


def test_paper_era_dual_cuts_turning_boundary_vertices(t0_dense):
    p = dual(t0_dense, corner_tol=None)  # only 2-valent corners join their faces
    S0, _ = boundary_of(as_pattern(t0_dense))
    S1, _ = boundary_of(p)
    L0 = np.linalg.norm(S0[:, 1] - S0[:, 0], axis=1).sum()
    L1 = np.linalg.norm(S1[:, 1] - S1[:, 0], axis=1).sum()
    assert L1 < L0  # the 4 corners of the opening are cut off
    assert p.number_of_vertices() == dual(t0_dense).number_of_vertices() - 4


# ------------------------------------------------------------------------------------ singular


def nearest(points, targets):
    return np.linalg.norm(points[:, None] - targets[None], axis=2).argmin(axis=1)


def test_dual_of_topology0_dense_has_4_pentagons_and_the_boundary_ones(t0_dense):
    base = as_pattern(t0_dense)
    sing = np.flatnonzero(base.vertex_singular)
    assert len(sing) == 8
    p = dual(t0_dense)
    c = p.connectivity()
    interior_face = ~np.logical_or.reduceat(c.boundary_vertex[p.faces.indices], p.faces.offsets[:-1])
    deg = p.degrees()
    assert ((deg == 5) & interior_face).sum() == 4
    assert (p.face_singular == (interior_face & (deg != 4)) | (p.face_singular & ~interior_face)).all()
    assert p.face_singular.sum() == 8
    # each singular face surrounds one singular vertex of the dense mesh
    cen = centroids(p.vertices, p.faces)[p.face_singular]
    assert sorted(sing[nearest(cen, base.vertices[sing])].tolist()) == sorted(sing.tolist())
    # modal-degree test (docs/algorithms.md §7.3) on the interior faces
    assert ((deg[interior_face] != 4) == p.face_singular[interior_face]).all()


def test_singular_elements_of_each_operator(t0_dense):
    base = as_pattern(t0_dense)
    sing = np.flatnonzero(base.vertex_singular)
    interior = sing[~base.connectivity().boundary_vertex[sing]]
    corners = sing[base.connectivity().boundary_vertex[sing]]
    k0 = base.connectivity().valence
    assert set(k0[interior].tolist()) == {5} and set(k0[corners].tolist()) == {2}

    a = ambo(t0_dense)
    assert a.face_singular.sum() == 8 and (a.degrees()[a.face_singular] == 5).sum() == 4

    j = join(t0_dense)
    kj = j.connectivity().valence
    assert np.flatnonzero(j.vertex_singular).tolist() == sing.tolist()
    assert set(kj[interior].tolist()) == {5} and set(kj[corners].tolist()) == {3}
    assert not j.face_singular.any()

    k = kis(t0_dense)
    kk = k.connectivity().valence
    assert np.flatnonzero(k.vertex_singular).tolist() == sing.tolist()
    assert set(kk[interior].tolist()) == {10}
    regular_old = np.setdiff1d(np.flatnonzero(~k.connectivity().boundary_vertex[: base.number_of_vertices()]), sing)
    assert set(kk[regular_old].tolist()) == {8}

    g = gyro(t0_dense)
    kg = g.connectivity().valence
    assert set(kg[interior].tolist()) == {5}
    assert g.face_singular.sum() == 4 * 5 + 4 * 1
    fs = np.flatnonzero(g.face_singular)
    assert set(g.faces.indices[g.faces.offsets[fs]].tolist()) == set(sing.tolist())  # each pentagon starts at its vertex

    n = needle(t0_dense)
    assert n.face_singular.sum() == 4 * 5 + 4 * 2
    assert np.flatnonzero(n.vertex_singular).tolist() == sing.tolist()


def test_poles_are_singular(pole_dense):
    base = as_pattern(pole_dense)
    poles = pole_dense.poles
    assert base.vertex_singular[poles].all()
    assert base.face_singular.sum() == len(pole_dense.triangles)
    d = dual(pole_dense)
    cen = centroids(d.vertices, d.faces)
    # the dual face of each pole is singular, and so are the dual vertices of the pole triangles
    face_of_pole = nearest(base.vertices[poles], cen)
    assert d.face_singular[face_of_pole].all()
    assert d.vertex_singular[: pole_dense.number_of_faces()].sum() == len(pole_dense.triangles)


def test_singular_flags_follow_a_given_pattern():
    g = as_pattern(grid(2, 2))
    g.vertex_singular[:] = False
    g.vertex_singular[4] = True  # pretend the centre is singular
    d = dual(g)
    assert d.face_singular.sum() == 1 and d.degrees()[d.face_singular].tolist() == [4]


# ------------------------------------------------------------------------------------ input


def test_inputs_and_errors():
    V = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [2, 0], [2, 1]], float)
    p = as_pattern((V, [[0, 1, 2, 3], [1, 4, 5, 2]]))
    assert p.vertices.shape == (6, 3) and p.number_of_faces() == 2
    assert dual(p).number_of_faces() == 6
    assert as_pattern(p) is p
    with pytest.raises(InputError, match="traversed twice"):
        as_pattern((V, [[0, 1, 2, 3], [0, 1, 5, 4]]))  # inconsistent orientation
    with pytest.raises(InputError, match="non-manifold"):
        as_pattern((np.zeros((5, 3)), [[0, 1, 2], [0, 3, 4]]))  # a bow tie at vertex 0
    with pytest.raises(InputError, match="repeats"):
        as_pattern((V, [[0, 1, 1, 3]]))
    with pytest.raises(InputError, match="at least 3"):
        as_pattern((V, [[0, 1]]))
    with pytest.raises(InputError, match="outside"):
        as_pattern((V, [[0, 1, 9]]))
    with pytest.raises(InputError, match="known operators: dual"):
        apply_operator("frobnicate", p)
    with pytest.raises(InputError, match="diagonal"):
        triangulate(p, "xy")
    assert FaceList.from_lists([[0, 1, 2], [2, 3, 0, 1]]).tolist() == [[0, 1, 2], [2, 3, 0, 1]]


def test_large_mesh_is_fast_enough():
    import time

    d = densify(grid(1, 1), density=100)  # 10,000 quads
    t = time.perf_counter()
    for name in ("dual", "ambo", "gyro", "needle"):
        OPERATORS[name](d)
    assert time.perf_counter() - t < 2.0
