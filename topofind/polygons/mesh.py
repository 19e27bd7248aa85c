"""`PolyMesh`: vertices and padded faces, with the topology the smoothers and solvers need.

A mesh here is nothing but ``vertices`` (n, 3) and ``faces``: a list of index sequences or a
padded (m, k) integer array with -1 in the unused slots. `PolyMesh` normalises both forms once,
and derives, vectorised: unique edges, face sizes, the vertex-face incidence (scipy.sparse),
boundary edges and ordered boundary loops, face and vertex areas. Its files (the JSON contract of
dense meshes and patterns) are read and written by `topofind.formats.polygons`.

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

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from topofind.errors import InputError

from .areas import face_areas, vertex_areas
from .connectivity import boundary_loops, half_edges, unique_edges
from .faces import pad_faces

__all__ = ["PolyMesh"]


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
        rows, _ = np.nonzero(mask)
        self._he_face = rows
        self._he_u, self._he_v = half_edges(F)
        self.edges, count, self._he_edge = unique_edges(F, return_inverse=True)
        self.edge_face_count = count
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
        return boundary_loops(self.boundary_edges(), self.n_vertices)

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
        raise InputError(f"{source}: vertex {i} has a coordinate of {big:.3g}: areas and lengths overflow "
                         f"beyond {MAX_COORDINATE:g}; scale the mesh down")
    extent = float(np.ptp(X, axis=0).max())
    total = float(face_areas(X, mesh).sum())
    if not total > 1e-12 * extent * extent or extent == 0.0:
        raise InputError(f"{source}: the mesh has no area: its {mesh.n_faces} faces are degenerate (all vertices "
                         "on one line or at one point)")
