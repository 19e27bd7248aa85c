"""Plain-array polygon meshes for relaxation and form finding.

A mesh here is nothing but ``vertices`` (n, 3) and ``faces``: a list of index sequences or a
padded (m, k) integer array with -1 in the unused slots. `PolyMesh` normalises both forms once,
and derives what the smoothers and solvers need, vectorised: unique edges, face sizes, the
vertex-face incidence (scipy.sparse), boundary edges and ordered boundary loops.

The JSON contract shared by dense meshes and patterns is read by `read_mesh_json`: a top-level
``vertices`` (list of [x, y, z], or [x, y] with z = 0) and ``faces`` (lists of vertex indices);
every other key (``fixed``, ``format``, maps back to a coarse mesh...) is kept in
`PolyMesh.extra` and written back unchanged by `write_mesh_json`.

Examples
--------
>>> import numpy as np
>>> m = PolyMesh.grid(3, 2)                     # 3 x 2 quads, 4 x 3 vertices
>>> m.n_vertices, m.n_faces, len(m.edges)
(12, 6, 17)
>>> [len(loop) for loop in m.boundary_loops()]
[10]
>>> PolyMesh(np.zeros((3, 3)), [[0, 1, 2]]).face_sizes.tolist()
[3]
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from topofind.errors import InputError

__all__ = ["PolyMesh", "pad_faces", "read_mesh_json", "write_mesh_json", "face_areas", "vertex_areas"]


def pad_faces(faces, n_vertices: int | None = None) -> np.ndarray:
    """Faces as a padded (m, k) int array (-1 fills), valid indices first in every row.

    Consecutive repeated vertices (a 2018-style pseudo-quad ``[p, p, a, b]``) and a last vertex
    equal to the first are removed, so a collapsed face becomes the polygon it really is.

    Parameters
    ----------
    faces : sequence of int sequences, or (m, k) int array with -1 padding
    n_vertices : int, optional
        When given, indices must lie in ``[0, n_vertices)``.

    Returns
    -------
    (m, k) int64 array

    Raises
    ------
    InputError
        A face with fewer than 3 distinct vertices, or an index out of range.

    Examples
    --------
    >>> pad_faces([[0, 1, 2, 3], [3, 3, 2, 4]]).tolist()
    [[0, 1, 2, 3], [3, 2, 4, -1]]
    """
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        F = np.asarray(faces, dtype=np.int64)
    else:
        rows = [np.asarray(f, dtype=np.int64).reshape(-1) for f in faces]
        k = max((len(r) for r in rows), default=3)
        F = np.full((len(rows), k), -1, dtype=np.int64)
        for i, r in enumerate(rows):  # once, at construction
            F[i, : len(r)] = r
    if F.size == 0:
        return F.reshape(0, max(F.shape[1] if F.ndim == 2 else 3, 3))
    valid = F >= 0
    # compact valid entries to the front (stable), then drop consecutive duplicates
    order = np.argsort(~valid, axis=1, kind="stable")
    F = np.take_along_axis(F, order, axis=1)
    valid = F >= 0
    size = valid.sum(axis=1)
    prev = np.roll(F, 1, axis=1)
    # previous of column 0 is the last valid entry of the row
    prev[:, 0] = F[np.arange(len(F)), np.maximum(size - 1, 0)]
    dup = valid & (F == prev)
    dup[size <= 1, :] = False
    if dup.any():
        F = np.where(dup, -1, F)
        order = np.argsort(F < 0, axis=1, kind="stable")
        F = np.take_along_axis(F, order, axis=1)
        valid = F >= 0
        size = valid.sum(axis=1)
    k = int(size.max()) if len(size) else 3
    F = F[:, : max(k, 3)]
    if (size < 3).any():
        i = int(np.flatnonzero(size < 3)[0])
        raise InputError(f"face {i} has fewer than 3 distinct vertices")
    if n_vertices is not None and len(F):
        bad = (F >= n_vertices) | (F < -1)
        if bad.any():
            i = int(np.flatnonzero(bad.any(axis=1))[0])
            raise InputError(f"face {i} names a vertex outside 0..{n_vertices - 1}")
    return F


@dataclass
class PolyMesh:
    """Vertices (n, 3) and padded faces (m, k); topology derived once, vectorised.

    Parameters
    ----------
    vertices : (n, 3) or (n, 2) array-like of float
    faces : list of index sequences, or (m, k) int array padded with -1
    extra : dict, optional
        Other JSON keys, kept for writing back.

    Attributes
    ----------
    vertices : (n, 3) float array
    faces : (m, k) int array, -1 padded
    face_sizes : (m,) int array
    edges : (e, 2) int array, unique undirected edges (i < j)
    edge_face_count : (e,) int array, 1 on the boundary
    """

    vertices: np.ndarray
    faces: np.ndarray
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        V = np.asarray(self.vertices, dtype=float)
        if V.ndim != 2 or V.shape[1] not in (2, 3):
            raise InputError(f"vertices must be an (n, 3) array, got shape {V.shape}")
        if V.shape[1] == 2:
            V = np.column_stack([V, np.zeros(len(V))])
        if not np.isfinite(V).all():
            i = int(np.flatnonzero(~np.isfinite(V).all(axis=1))[0])
            raise InputError(f"vertex {i} has a coordinate that is not finite")
        self.vertices = V
        self.faces = pad_faces(self.faces, len(V))
        F = self.faces
        mask = F >= 0
        self.face_sizes = mask.sum(axis=1)
        # half-edges (u -> v) in face order
        rows, cols = np.nonzero(mask)
        nxt = (cols + 1) % self.face_sizes[rows]
        self._he_face = rows
        self._he_u = F[rows, cols]
        self._he_v = F[rows, nxt]
        n = len(V)
        lo = np.minimum(self._he_u, self._he_v)
        hi = np.maximum(self._he_u, self._he_v)
        key = lo * n + hi
        ukey, inv, count = np.unique(key, return_inverse=True, return_counts=True)
        self.edges = np.column_stack([ukey // n, ukey % n]).astype(np.int64)
        self.edge_face_count = count
        self._he_edge = inv
        if (count > 2).any():
            e = self.edges[int(np.flatnonzero(count > 2)[0])]
            raise InputError(f"edge ({e[0]}, {e[1]}) is shared by more than two faces (non-manifold)")

    # ------------------------------------------------------------------ construction

    @classmethod
    def grid(cls, nx: int, ny: int, size=(1.0, 1.0), origin=(0.0, 0.0)) -> "PolyMesh":
        """A regular ``nx`` x ``ny`` quad grid in the plane z = 0 (vertex ``j * (nx+1) + i``).

        Examples
        --------
        >>> PolyMesh.grid(2, 2).vertices[4].tolist()
        [0.5, 0.5, 0.0]
        """
        x = np.linspace(origin[0], origin[0] + size[0], nx + 1)
        y = np.linspace(origin[1], origin[1] + size[1], ny + 1)
        X, Y = np.meshgrid(x, y)
        V = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
        i, j = np.meshgrid(np.arange(nx), np.arange(ny))
        a = (j * (nx + 1) + i).ravel()
        F = np.column_stack([a, a + 1, a + nx + 2, a + nx + 1])
        return cls(V, F)

    # ------------------------------------------------------------------ queries

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    def face_list(self) -> list[list[int]]:
        """Faces as lists of indices (no padding)."""
        return [row[row >= 0].tolist() for row in self.faces]

    def incidence(self) -> sp.csr_matrix:
        """Vertex-face incidence (n, m): 1 where the vertex is a corner of the face."""
        F = self.faces
        rows, cols = np.nonzero(F >= 0)
        return sp.csr_matrix(
            (np.ones(len(rows)), (F[rows, cols], rows)), shape=(self.n_vertices, self.n_faces)
        )

    def adjacency(self) -> sp.csr_matrix:
        """Symmetric vertex adjacency (n, n) from the unique edges."""
        e = self.edges
        n = self.n_vertices
        data = np.ones(2 * len(e))
        return sp.csr_matrix((data, (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])), shape=(n, n))

    def boundary_edges(self) -> np.ndarray:
        """Boundary edges (b, 2), oriented as in their face."""
        on = self.edge_face_count[self._he_edge] == 1
        return np.column_stack([self._he_u[on], self._he_v[on]])

    def boundary_mask(self) -> np.ndarray:
        """(n,) bool: vertices on a boundary edge."""
        mask = np.zeros(self.n_vertices, bool)
        mask[self.boundary_edges().ravel()] = True
        return mask

    def boundary_loops(self) -> list[np.ndarray]:
        """Ordered boundary loops (first vertex not repeated), following the face orientation.

        Raises
        ------
        InputError
            A boundary vertex on more than two boundary edges (the boundary pinches there).
        """
        be = self.boundary_edges()
        if not len(be):
            return []
        n = self.n_vertices
        deg = np.bincount(be.ravel(), minlength=n)
        if (deg > 2).any():
            raise InputError(f"vertex {int(np.flatnonzero(deg > 2)[0])} is on more than two boundary edges")
        succ = np.full(n, -1, dtype=np.int64)
        succ[be[:, 0]] = be[:, 1]
        if (succ[be[:, 0]] != be[:, 1]).any() or (np.bincount(be[:, 0], minlength=n) > 1).any():
            # faces inconsistently oriented: walk the undirected boundary graph instead
            return self._loops_undirected(be)
        seen = np.zeros(n, bool)
        loops = []
        for start in be[:, 0]:  # O(boundary), once
            if seen[start]:
                continue
            loop = [start]
            seen[start] = True
            v = succ[start]
            while v != start:
                if v < 0 or seen[v]:
                    return self._loops_undirected(be)
                loop.append(v)
                seen[v] = True
                v = succ[v]
            loops.append(np.asarray(loop, dtype=np.int64))
        return loops

    def _loops_undirected(self, be) -> list[np.ndarray]:
        n = self.n_vertices
        nbr = [[] for _ in range(n)]
        for a, b in be.tolist():
            nbr[a].append(b)
            nbr[b].append(a)
        seen = np.zeros(n, bool)
        loops = []
        for start in np.unique(be.ravel()).tolist():
            if seen[start]:
                continue
            loop, prev, v = [start], -1, start
            seen[start] = True
            while True:
                cand = [w for w in nbr[v] if w != prev]
                if not cand:
                    break
                w = cand[0]
                if w == start or seen[w]:
                    break
                loop.append(w)
                seen[w] = True
                prev, v = v, w
            loops.append(np.asarray(loop, dtype=np.int64))
        return loops

    def face_areas(self, X=None) -> np.ndarray:
        """Face areas (norm of the vector area) at positions ``X`` (default: the vertices)."""
        return face_areas(self.vertices if X is None else X, self)

    def vertex_areas(self, X=None) -> np.ndarray:
        """Tributary area per vertex: each face's area shared equally by its corners."""
        return vertex_areas(self.vertices if X is None else X, self)

    def size_groups(self) -> list[np.ndarray]:
        """Face index arrays grouped by face size (so each group is a dense (m_s, s) block)."""
        return [np.flatnonzero(self.face_sizes == s) for s in np.unique(self.face_sizes)]

    def to_dict(self, vertices=None) -> dict:
        """The JSON contract: ``extra`` keys, then ``vertices`` and ``faces``."""
        V = self.vertices if vertices is None else np.asarray(vertices, float)
        out = dict(self.extra)
        out["vertices"] = V.tolist()
        out["faces"] = self.face_list()
        return out


def _vector_areas(X, mesh: PolyMesh) -> np.ndarray:
    """(m, 3) vector areas (half the sum of fan cross products) for every face."""
    out = np.empty((mesh.n_faces, 3))
    for idx in mesh.size_groups():  # a handful of face sizes, not a loop over vertices
        s = int(mesh.face_sizes[idx[0]])
        P = X[mesh.faces[idx, :s]]
        if s == 4:
            out[idx] = 0.5 * np.cross(P[:, 2] - P[:, 0], P[:, 3] - P[:, 1])
        else:
            d = P[:, 1:] - P[:, :1]
            out[idx] = 0.5 * np.cross(d[:, :-1], d[:, 1:]).sum(axis=1)
    return out


def face_areas(X, mesh: PolyMesh) -> np.ndarray:
    """Face areas: the norm of each face's vector area (exact for planar polygons).

    Examples
    --------
    >>> face_areas(PolyMesh.grid(2, 1).vertices, PolyMesh.grid(2, 1)).tolist()
    [0.5, 0.5]
    """
    return np.linalg.norm(_vector_areas(np.asarray(X, float), mesh), axis=1)


def vertex_areas(X, mesh: PolyMesh) -> np.ndarray:
    """Tributary area of each vertex: every face gives ``area / size`` to each of its corners.

    Examples
    --------
    >>> m = PolyMesh.grid(2, 2)
    >>> vertex_areas(m.vertices, m).reshape(3, 3).tolist()[1]
    [0.125, 0.25, 0.125]
    """
    A = face_areas(X, mesh)
    return mesh.incidence() @ (A / mesh.face_sizes)


# ---------------------------------------------------------------------- JSON


#: the largest coordinate a measured mesh may have: squares and products of coordinates (areas,
#: lengths, normals) stay finite in float64 below it
MAX_COORDINATE = 1e150


def check_measurable(mesh: PolyMesh, source: str = "mesh") -> None:
    """Refuse geometry whose areas cannot be measured: a coordinate beyond `MAX_COORDINATE`, or
    a mesh whose faces have no area at all (every vertex on one line or at one point).

    Metrics, relaxation and form finding weight by areas; this is their input check.

    Raises
    ------
    InputError
        Naming ``source`` and what is degenerate.

    Examples
    --------
    >>> check_measurable(PolyMesh.grid(2, 2))
    >>> check_measurable(PolyMesh([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], [[0, 1, 2, 3]]), "line.json")
    Traceback (most recent call last):
    ...
    topofind.errors.InputError: line.json: the mesh has no area: its 1 faces are degenerate (all vertices on one line or at one point)
    """
    X = mesh.vertices
    big = float(np.abs(X).max())
    if big > MAX_COORDINATE:
        i = int(np.argmax(np.abs(X).max(axis=1)))
        _fail(source, f"vertex {i} has a coordinate of {big:.3g}: areas and lengths overflow beyond "
                      f"{MAX_COORDINATE:g}; scale the mesh down")
    extent = float(np.ptp(X, axis=0).max())
    total = float(face_areas(X, mesh).sum())
    if not total > 1e-12 * extent * extent or extent == 0.0:
        _fail(source, f"the mesh has no area: its {mesh.n_faces} faces are degenerate (all vertices on one "
                      "line or at one point)")


def _fail(source, msg):
    raise InputError(f"{source}: {msg}")


def mesh_from_dict(data, source: str = "mesh") -> PolyMesh:
    """A `PolyMesh` from the JSON contract (``vertices`` + ``faces``, other keys kept).

    ``vertices`` may also be a mapping ``{"key": [x, y, z] | {"xyz": [x, y, z]}}`` (topofind coarse
    JSON); keys are then renumbered 0..n-1 in their sorted order and ``extra["vertex_keys"]`` keeps
    them.
    """
    if not isinstance(data, dict):
        _fail(source, "a mesh is a JSON object with 'vertices' and 'faces'")
    for k in ("vertices", "faces"):
        if k not in data:
            _fail(source, f"missing '{k}'")
    verts, faces = data["vertices"], data["faces"]
    extra = {k: v for k, v in data.items() if k not in ("vertices", "faces")}
    keymap = None
    if isinstance(verts, dict):
        keys = sorted(verts, key=lambda s: (len(str(s)), str(s)))
        keymap = {str(k): i for i, k in enumerate(keys)}
        verts = [verts[k]["xyz"] if isinstance(verts[k], dict) else verts[k] for k in keys]
        extra["vertex_keys"] = keys
    if isinstance(faces, dict):
        faces = [faces[k] for k in sorted(faces, key=lambda s: (len(str(s)), str(s)))]
    if not isinstance(verts, list) or not isinstance(faces, list):
        _fail(source, "'vertices' and 'faces' must be lists")
    try:
        V = np.asarray(verts, dtype=float)
    except (TypeError, ValueError):
        _fail(source, "'vertices' must be a list of [x, y, z] numbers")
    if V.ndim != 2 or V.shape[1] not in (2, 3) or len(V) == 0:
        _fail(source, f"'vertices' must be a non-empty list of [x, y, z], got shape {V.shape}")
    rows = []
    for i, f in enumerate(faces):
        if not isinstance(f, list) or not all(isinstance(v, (int, str)) and not isinstance(v, bool) for v in f):
            _fail(source, f"face {i} must be a list of vertex indices")
        try:
            rows.append([keymap[str(v)] if keymap is not None else int(v) for v in f])
        except (KeyError, ValueError):
            _fail(source, f"face {i} names an unknown vertex")
        if any(v < 0 or v >= len(V) for v in rows[-1]):
            _fail(source, f"face {i} names a vertex outside 0..{len(V) - 1}")
    if not rows:
        _fail(source, "'faces' is empty")
    try:
        return PolyMesh(V, rows, extra)
    except InputError as exc:
        _fail(source, str(exc))


def read_mesh_json(path: str | os.PathLike) -> PolyMesh:
    """Read a mesh JSON file (dense mesh, pattern, or anything with ``vertices`` + ``faces``).

    Raises
    ------
    InputError
        Missing file, invalid JSON, wrong structure, NaN coordinates, bad indices.
    """
    from topofind.formats.readers import load_json

    name = os.fspath(path)
    return mesh_from_dict(load_json(path), source=name)


def index_list(mesh: PolyMesh, key: str, source: str = "mesh") -> np.ndarray:
    """An index list stored under ``extra[key]`` (e.g. ``"fixed"``), validated; empty if absent."""
    val = mesh.extra.get(key)
    if val is None:
        return np.zeros(0, dtype=np.int64)
    if isinstance(val, dict):
        val = list(val.values()) if all(isinstance(v, int) for v in val.values()) else list(val)
    try:
        arr = np.asarray(val, dtype=np.int64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{source}: '{key}' must be a list of vertex indices") from None
    if ((arr < 0) | (arr >= mesh.n_vertices)).any():
        raise InputError(f"{source}: '{key}' names a vertex outside 0..{mesh.n_vertices - 1}")
    return arr


def write_mesh_json(path: str | os.PathLike, data: dict) -> None:
    """Write a JSON dict atomically, compact on one line as dense meshes and patterns are (no
    partial file on error)."""
    from topofind.formats.atomic import write_json_atomic

    try:
        write_json_atomic(path, data)
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
