"""Conway operators on polygon meshes, boundary-preserving (docs/algorithms.md §7.1, §7.2).

Basic operators, in the in-place versions of the paper era that keep the boundary:

* `dual`: a vertex per face centroid, a face per old vertex (its faces' centroids in order). A
  boundary vertex's face also takes the midpoints of its two boundary edges at both ends, and the
  vertex itself where the boundary turns (2-valent corners always): the outline is kept.
* `join`: old vertices + centroids; a quad (u, right centroid, v, left centroid) per interior edge,
  a triangle (u, v, centroid) per boundary edge.
* `ambo`: a vertex per edge midpoint; a face per old face (its edge midpoints) and per old vertex
  (the midpoints of its edges, plus the vertex itself where the boundary turns); interior
  2-valent vertices give no face.
* `kis`: a centroid per face and a triangle (u, v, centroid) per face side.
* `needle`: per edge (u, v), triangles (v, c1, c2) and (u, c2, c1) between the centroids c1, c2
  of its faces; on the boundary the edge midpoint stands in for the missing centroid.
* `gyro`: points at 1/3 and 2/3 of every edge, the face centroids, and a pentagon per face
  corner x: (x, next, centroid, the point two before x, the point before x).
* `triangulate`: every quad split along the diagonal ``"ac"`` or ``"bd"``.

Composites, composed from the basic ones (``f∘g`` applies g first): truncate = dual∘kis∘dual,
ortho = join∘join, expand = ambo∘ambo, snub = dual∘gyro∘dual, meta = kis∘join,
bevel = truncate∘ambo, zip = dual∘kis.

Singular elements (docs/algorithms.md §7.3): every new element comes from one element of the input (a
vertex, an edge, a face, or a face corner, which counts as its vertex); it is singular iff that
element is. Elements from edges are regular. Starting from a quad mesh whose singular vertices
are those of irregular valence and the poles, the dual's singular faces are the k-gons of the
k-valent vertices, kis's singular vertices have valence 2k, and so on.

Every operator is vectorised: faces are assembled from index arrays, never by walking vertices
one by one in Python.

Examples
--------
>>> from topofind.engine.examples import grid
>>> p = as_pattern(grid(3, 2))
>>> [(name, OPERATORS[name](p).number_of_faces()) for name in ("dual", "ambo", "kis", "gyro")]
[('dual', 12), ('ambo', 18), ('kis', 24), ('gyro', 24)]
>>> d = dual(p)
>>> d.name, d.number_of_vertices(), int(d.face_singular.sum())
('dual', 20, 4)
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from topofind.errors import InputError
from topofind.polygons import FaceList, centroids

from .pattern import Pattern, as_pattern

__all__ = [
    "dual", "join", "ambo", "kis", "needle", "gyro", "triangulate",
    "truncate", "ortho", "expand", "snub", "meta", "bevel", "zip_",
    "OPERATORS", "BASIC", "COMPOSITES", "apply_operator", "CORNER_TOL",
]

CORNER_TOL = 1e-6  # a boundary vertex is kept where 1 + cos(angle between its boundary edges) > this


def _named(inner: Pattern, op: str) -> str:
    return op if inner.name in ("", "dense", "coarse", "mesh") else f"{op}({inner.name})"


def _kept_corners(p: Pattern, conn, corner_tol: float | None):
    """Boundary vertices that go into their own dual / ambo face, with their first and last
    boundary edges: ``(v, first edge, last edge, keep mask)``."""
    v, e0, e1 = conn.boundary_ends()
    keep = conn.valence[v] == 2
    if corner_tol is not None and len(v):
        a = np.where(conn.edges[e0, 0] == v, conn.edges[e0, 1], conn.edges[e0, 0])
        b = np.where(conn.edges[e1, 0] == v, conn.edges[e1, 1], conn.edges[e1, 0])
        da, db = p.vertices[a] - p.vertices[v], p.vertices[b] - p.vertices[v]
        na, nb = np.linalg.norm(da, axis=1), np.linalg.norm(db, axis=1)
        cos = np.einsum("ij,ij->i", da, db) / np.maximum(na * nb, 1e-300)
        keep |= (1.0 + cos) > corner_tol
    return v, e0, e1, keep


# ------------------------------------------------------------------------------------ basic


def dual(mesh, corner_tol: float | None = CORNER_TOL) -> Pattern:
    """Boundary-preserving dual.

    Parameters
    ----------
    mesh : Pattern, DenseMesh, QuadMesh or (vertices, faces)
    corner_tol : float or None
        A boundary vertex joins its own face where the boundary turns there (1 + cos of the angle
        between its two boundary edges above ``corner_tol``) or where it is 2-valent. None: only
        2-valent corners, as the paper-era code did (the outline is then cut at other turns).

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> d = dual(grid(2, 2))
    >>> d.number_of_faces(), sorted(set(d.degrees().tolist()))
    (9, [4])
    """
    p = as_pattern(mesh)
    c = p.connectivity()
    F, n = len(p.faces), len(p.vertices)
    C = centroids(p.vertices, p.faces)
    bedges = np.flatnonzero(c.boundary_edge)
    mid_id = np.full(c.n_edges, -1, np.int64)
    mid_id[bedges] = F + np.arange(len(bedges))
    M = p.vertices[c.edges[bedges]].mean(axis=1)
    bv, e0, e1, keep = _kept_corners(p, c, corner_tol)
    kv = bv[keep]
    kept_id = F + len(bedges) + np.arange(len(kv))
    owner, local, h = c.ring_items()
    deg = np.diff(c.ring_offsets)
    own = [owner, bv, bv, kv]
    pos = [local + 1, np.zeros(len(bv), np.int64), deg[bv] + 1, deg[kv] + 2]
    val = [c.hf[h], mid_id[e0], mid_id[e1], kept_id]
    faces, src = FaceList.from_items(np.concatenate(own), np.concatenate(pos), np.concatenate(val), n)
    V = np.concatenate([C, M, p.vertices[kv]]) if F else np.zeros((0, 3))
    vs = np.concatenate([p.face_singular, np.zeros(len(bedges), bool), p.vertex_singular[kv]])
    return Pattern(V, faces, p.vertex_singular[src], vs, _named(p, "dual"))


def join(mesh) -> Pattern:
    """Join (the diagonal mesh): a quad per interior edge, a triangle per boundary edge.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> j = join(grid(2, 2))
    >>> j.number_of_vertices(), j.number_of_faces(), sorted(set(j.degrees().tolist()))
    (13, 12, [3, 4])
    """
    p = as_pattern(mesh)
    c = p.connectivity()
    n = len(p.vertices)
    C = centroids(p.vertices, p.faces)
    h = c.edge_he
    tw = c.twin[h]
    inner, outer = h[tw >= 0], h[tw < 0]
    quads = np.column_stack([c.hu[inner], n + c.hf[c.twin[inner]], c.hv[inner], n + c.hf[inner]])
    tris = np.column_stack([c.hu[outer], c.hv[outer], n + c.hf[outer]])
    faces = FaceList.from_blocks(quads.reshape(-1, 4), tris.reshape(-1, 3))
    V = np.concatenate([p.vertices, C])
    vs = np.concatenate([p.vertex_singular, p.face_singular])
    return Pattern(V, faces, np.zeros(len(faces), bool), vs, _named(p, "join"))


def ambo(mesh, corner_tol: float | None = CORNER_TOL) -> Pattern:
    """Ambo (the dual of the diagonal mesh), boundary-preserving; see `dual` for ``corner_tol``.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> a = ambo(grid(2, 2))
    >>> a.number_of_vertices(), a.number_of_faces()
    (16, 13)
    """
    p = as_pattern(mesh)
    c = p.connectivity()
    n, E = len(p.vertices), c.n_edges
    M = p.vertices[c.edges].mean(axis=1)
    bv, e0, e1, keep = _kept_corners(p, c, corner_tol)
    kv = bv[keep]
    kept_id = E + np.arange(len(kv))
    # faces from faces: the midpoints of their sides, in order
    from_faces = FaceList(c.edge_of, p.faces.offsets)
    # faces from vertices: the midpoints of their edges counter-clockwise (+ last boundary edge, + vertex)
    owner, local, h = c.ring_items()
    deg = np.diff(c.ring_offsets)
    own = [owner, bv, kv]
    pos = [local, deg[bv], deg[kv] + 1]
    val = [c.edge_of[h], e1, kept_id]
    from_verts, src = FaceList.from_items(np.concatenate(own), np.concatenate(pos), np.concatenate(val), n)
    faces = FaceList(
        np.concatenate([from_faces.indices, from_verts.indices]),
        np.concatenate([from_faces.offsets, from_faces.offsets[-1] + from_verts.offsets[1:]]),
    )
    fs = np.concatenate([p.face_singular, p.vertex_singular[src]])
    V = np.concatenate([M, p.vertices[kv]])
    vs = np.concatenate([np.zeros(E, bool), p.vertex_singular[kv]])
    return Pattern(V, faces, fs, vs, _named(p, "ambo"))


def kis(mesh) -> Pattern:
    """Kis: a triangle (u, v, centroid) per face side.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> k = kis(grid(2, 2))
    >>> k.number_of_vertices(), k.number_of_faces()
    (13, 16)
    """
    p = as_pattern(mesh)
    c = p.connectivity()
    n = len(p.vertices)
    C = centroids(p.vertices, p.faces)
    tris = np.column_stack([c.hu, c.hv, n + c.hf])
    faces = FaceList.from_blocks(tris)
    V = np.concatenate([p.vertices, C])
    vs = np.concatenate([p.vertex_singular, p.face_singular])
    return Pattern(V, faces, p.face_singular[c.hf], vs, _named(p, "kis"))


def needle(mesh) -> Pattern:
    """Needle (kis of the dual), boundary-preserving: two triangles per edge.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> t = needle(grid(2, 2))
    >>> t.number_of_vertices(), t.number_of_faces()
    (21, 24)
    """
    p = as_pattern(mesh)
    c = p.connectivity()
    n, F = len(p.vertices), len(p.faces)
    C = centroids(p.vertices, p.faces)
    h = c.edge_he
    tw = c.twin[h]
    bmask = tw < 0
    nb = int(bmask.sum())
    mid = np.full(len(h), -1, np.int64)
    mid[bmask] = n + F + np.arange(nb)
    c1 = n + c.hf[h]
    c2 = np.where(bmask, mid, n + c.hf[np.maximum(tw, 0)])
    u, v = c.hu[h], c.hv[h]
    tris = np.stack([np.column_stack([v, c1, c2]), np.column_stack([u, c2, c1])], axis=1).reshape(-1, 3)
    src = np.column_stack([v, u]).reshape(-1)
    M = p.vertices[c.edges[bmask]].mean(axis=1)
    V = np.concatenate([p.vertices, C, M])
    vs = np.concatenate([p.vertex_singular, p.face_singular, np.zeros(nb, bool)])
    return Pattern(V, FaceList.from_blocks(tris), p.vertex_singular[src], vs, _named(p, "needle"))


def gyro(mesh) -> Pattern:
    """Gyro (the Cairo pentagonal pattern, left orientation): a pentagon per face corner.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> g = gyro(grid(2, 2))
    >>> g.number_of_vertices(), g.number_of_faces(), sorted(set(g.degrees().tolist()))
    (37, 16, [5])
    """
    p = as_pattern(mesh)
    c = p.connectivity()
    n, E = len(p.vertices), c.n_edges
    C = centroids(p.vertices, p.faces)
    a, b = p.vertices[c.edges[:, 0]], p.vertices[c.edges[:, 1]]
    T = np.stack([a + (b - a) / 3.0, a + 2.0 * (b - a) / 3.0], axis=1).reshape(-1, 3)
    e = c.edge_of
    forward = c.hu == c.edges[e, 0]
    p13 = n + 2 * e + np.where(forward, 0, 1)  # the point at 1/3 from hu along each half-edge
    p23 = n + 2 * e + np.where(forward, 1, 0)
    hin = c.hprev
    pent = np.column_stack([c.hu, p13, n + 2 * E + c.hf, p13[hin], p23[hin]])
    V = np.concatenate([p.vertices, T, C])
    vs = np.concatenate([p.vertex_singular, np.zeros(2 * E, bool), p.face_singular])
    return Pattern(V, FaceList.from_blocks(pent), p.vertex_singular[c.hu], vs, _named(p, "gyro"))


def triangulate(mesh, diagonal: str = "ac") -> Pattern:
    """Split every quad (a, b, c, d) along ``"ac"`` (abc, acd) or ``"bd"`` (abd, bcd); other
    faces are kept (first, in their order; the triangles of the quads follow).

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> t = triangulate(grid(2, 1), "bd")
    >>> t.faces.tolist()
    [[0, 1, 3], [1, 4, 3], [1, 2, 4], [2, 5, 4]]
    """
    if diagonal not in ("ac", "bd"):
        raise InputError(f"diagonal must be 'ac' or 'bd', got {diagonal!r}")
    p = as_pattern(mesh)
    deg = p.faces.degrees()
    quad = np.flatnonzero(deg == 4)
    other = np.flatnonzero(deg != 4)
    q = p.faces.indices[p.faces.offsets[quad][:, None] + np.arange(4)]
    if diagonal == "ac":
        tris = np.stack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]], axis=1).reshape(-1, 3)
    else:
        tris = np.stack([q[:, [0, 1, 3]], q[:, [1, 2, 3]]], axis=1).reshape(-1, 3)
    keep_idx = np.concatenate([p.faces[i] for i in other]) if len(other) else np.zeros(0, np.int64)
    keep_off = np.concatenate([[0], np.cumsum(deg[other])])
    faces = FaceList(
        np.concatenate([keep_idx, tris.ravel()]),
        np.concatenate([keep_off, keep_off[-1] + 3 * np.arange(1, len(tris) + 1)]),
    )
    fs = np.concatenate([p.face_singular[other], np.repeat(p.face_singular[quad], 2)])
    return Pattern(p.vertices, faces, fs, p.vertex_singular.copy(), _named(p, f"triangulate-{diagonal}"))


# ------------------------------------------------------------------------------------ composites


def _compose(mesh, name: str, *ops) -> Pattern:
    base = as_pattern(mesh)
    p = base
    for op in reversed(ops):  # the innermost operator is written last
        p = op(p)
    p.name = _named(base, name)
    return p


def truncate(mesh) -> Pattern:
    """dual∘kis∘dual."""
    return _compose(mesh, "truncate", dual, kis, dual)


def ortho(mesh) -> Pattern:
    """join∘join."""
    return _compose(mesh, "ortho", join, join)


def expand(mesh) -> Pattern:
    """ambo∘ambo."""
    return _compose(mesh, "expand", ambo, ambo)


def snub(mesh) -> Pattern:
    """dual∘gyro∘dual."""
    return _compose(mesh, "snub", dual, gyro, dual)


def meta(mesh) -> Pattern:
    """kis∘join."""
    return _compose(mesh, "meta", kis, join)


def bevel(mesh) -> Pattern:
    """truncate∘ambo."""
    return _compose(mesh, "bevel", truncate, ambo)


def zip_(mesh) -> Pattern:
    """dual∘kis (``zip`` in `OPERATORS`)."""
    return _compose(mesh, "zip", dual, kis)


BASIC: dict[str, Callable] = {
    "dual": dual, "join": join, "ambo": ambo, "kis": kis, "needle": needle, "gyro": gyro,
    "triangulate-ac": lambda m: triangulate(m, "ac"), "triangulate-bd": lambda m: triangulate(m, "bd"),
}
COMPOSITES: dict[str, Callable] = {
    "truncate": truncate, "ortho": ortho, "expand": expand, "snub": snub, "meta": meta,
    "bevel": bevel, "zip": zip_,
}
OPERATORS: dict[str, Callable] = {**BASIC, **COMPOSITES}


def apply_operator(name: str, mesh) -> Pattern:
    """Apply the operator called ``name`` (a key of `OPERATORS`; ``"a,b"`` applies a, then b).

    Raises
    ------
    InputError
        On an unknown operator, listing the known ones.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> apply_operator("dual,kis", grid(2, 2)).name
    'kis(dual)'
    """
    names = [s.strip() for s in str(name).split(",")]
    unknown = [s for s in names if s not in OPERATORS]
    if unknown or not names:
        raise InputError(f"unknown operator {unknown[0] if unknown else name!r}; known operators: {', '.join(OPERATORS)}")
    p = mesh
    for s in names:
        p = OPERATORS[s](p)
    return p
