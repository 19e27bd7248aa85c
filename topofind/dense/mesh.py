"""`DenseMesh`: the dense quad mesh as arrays, with maps back to the coarse mesh.

Faces are stored as two integer arrays, ``quads`` (Q, 4) and ``triangles`` (T, 3), both
counter-clockwise like the coarse faces. A *dense face index* runs over the quads first, then
the triangles: face ``i < Q`` is ``quads[i]``, face ``Q + k`` is ``triangles[k]``. Every per-face
array (``face_coarse``, ``face_strips``) follows that order, and so does the ``faces`` list of the
JSON file. Triangles only occur at poles (the fans of the pseudo-quads); ``triangle_pole[k]`` is
the dense pole vertex of triangle k.

Examples
--------
>>> from topofind.engine.examples import grid
>>> from topofind.dense import densify
>>> d = densify(grid(2, 1), density=2)
>>> d.number_of_vertices(), d.number_of_edges(), d.number_of_faces()
(15, 22, 8)
>>> d.quads.shape, d.triangles.shape, d.euler()
((8, 4), (0, 3), 1)
>>> d.coarse_edge_map[(0, 1)].tolist(), d.coarse_edge_map[(1, 0)].tolist()
([0, 6, 1], [1, 6, 0])
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from topofind.polygons import FaceList, unique_edges

__all__ = ["DenseMesh"]


@dataclass
class DenseMesh:
    """A dense quad mesh (quads + pole triangles) and its correspondence with the coarse mesh.

    Attributes
    ----------
    vertices : ndarray, shape (V, 3), float
        Positions.
    quads : ndarray, shape (Q, 4), int
        Quad faces, counter-clockwise.
    triangles : ndarray, shape (T, 3), int
        Pole triangles, counter-clockwise; dense faces ``Q .. Q + T - 1``.
    face_coarse : ndarray, shape (Q + T,), int
        The coarse face key each dense face comes from.
    face_strips : ndarray, shape (Q + T, 2), int
        The two strips of that coarse face: for a quad (a, b, c, d), the strips of ab and bc; for
        a pseudo-quad (p, x, y) with pole p, the strip ending at p (through xy), then the strip
        turning around p (through px).
    coarse_vertex_map : dict[int, int]
        Coarse vertex key -> dense vertex.
    coarse_edge_map : dict[tuple[int, int], ndarray]
        Coarse edge (u, v), in both orientations -> its dense polyedge from u to v.
    densities : dict[int, int]
        Strip index (order of `topofind.engine.strips.collect_strips`) -> number of subdivisions.
    boundary : ndarray, shape (V,), bool
        Dense vertex on the boundary.
    fixed : ndarray, shape (V,), bool
        Dense vertex at a coarse convex corner (boundary valence 2), a pole or a point feature.
    triangle_pole : ndarray, shape (T,), int
        The dense pole vertex of each triangle.
    poles : ndarray, shape (P,), int
        Dense vertices of the coarse poles, sorted.
    attributes : dict
        JSON-valued extras (name, source, how the densities were set, ...).
    """

    vertices: np.ndarray
    quads: np.ndarray
    triangles: np.ndarray
    face_coarse: np.ndarray
    face_strips: np.ndarray
    coarse_vertex_map: dict = field(default_factory=dict)
    coarse_edge_map: dict = field(default_factory=dict)
    densities: dict = field(default_factory=dict)
    boundary: np.ndarray | None = None
    fixed: np.ndarray | None = None
    triangle_pole: np.ndarray | None = None
    poles: np.ndarray | None = None
    attributes: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.vertices = np.asarray(self.vertices, float).reshape(-1, 3)
        self.quads = np.asarray(self.quads, np.int64).reshape(-1, 4)
        self.triangles = np.asarray(self.triangles, np.int64).reshape(-1, 3)
        nf = len(self.quads) + len(self.triangles)
        self.face_coarse = np.asarray(self.face_coarse, np.int64).reshape(nf)
        self.face_strips = np.asarray(self.face_strips, np.int64).reshape(nf, 2)
        nv = len(self.vertices)
        if self.boundary is None:
            edges, counts = unique_edges(self.face_list())
            self.boundary = np.zeros(nv, bool)
            self.boundary[edges[counts == 1].ravel()] = True
        self.boundary = np.asarray(self.boundary, bool).reshape(nv)
        self.fixed = np.zeros(nv, bool) if self.fixed is None else np.asarray(self.fixed, bool).reshape(nv)
        if self.triangle_pole is None:
            self.triangle_pole = np.full(len(self.triangles), -1, np.int64)
        self.triangle_pole = np.asarray(self.triangle_pole, np.int64).reshape(len(self.triangles))
        if self.poles is None:
            self.poles = np.unique(self.triangle_pole[self.triangle_pole >= 0])
        self.poles = np.asarray(self.poles, np.int64).reshape(-1)

    # ------------------------------------------------------------------ counts

    def number_of_vertices(self) -> int:
        return len(self.vertices)

    def number_of_faces(self) -> int:
        return len(self.quads) + len(self.triangles)

    def number_of_edges(self) -> int:
        return len(self.edges())

    def euler(self) -> int:
        """V - E + F."""
        return self.number_of_vertices() - self.number_of_edges() + self.number_of_faces()

    # ------------------------------------------------------------------ connectivity

    @property
    def faces(self) -> list[list[int]]:
        """Every face as a list of vertex indices: the quads, then the triangles."""
        return self.quads.tolist() + self.triangles.tolist()

    def face_list(self) -> FaceList:
        """The faces as a `topofind.polygons.FaceList`: the quads, then the triangles."""
        return FaceList.from_blocks(self.quads, self.triangles)

    def face_offsets(self) -> tuple[np.ndarray, np.ndarray]:
        """The faces in compressed form: ``(indices, offsets)``; face i is
        ``indices[offsets[i]:offsets[i + 1]]``."""
        q, t = len(self.quads), len(self.triangles)
        offsets = np.concatenate([np.arange(q + 1) * 4, 4 * q + np.arange(1, t + 1) * 3])
        return np.concatenate([self.quads.ravel(), self.triangles.ravel()]), offsets

    def edges(self) -> np.ndarray:
        """The undirected edges, ``(E, 2)``, each sorted, in lexicographic order."""
        return unique_edges(self.face_list())[0]

    def valence(self) -> np.ndarray:
        """Number of distinct neighbours of every vertex, ``(V,)``."""
        return np.bincount(self.edges().ravel(), minlength=len(self.vertices))

    def singular_vertices(self) -> np.ndarray:
        """Vertices of irregular valence (not 4 inside, not 3 on the boundary) or poles, sorted.

        Examples
        --------
        >>> from topofind.engine.examples import topology_0
        >>> from topofind.dense import densify
        >>> d = densify(topology_0(), density=2)
        >>> [d.inverse_vertex_map()[v] for v in d.singular_vertices()]
        [0, 3, 5, 6, 13, 14, 16, 19]
        """
        return np.flatnonzero(self.vertex_singular())

    def vertex_singular(self) -> np.ndarray:
        """Boolean ``(V,)``: irregular valence, or a pole."""
        k = self.valence()
        regular = np.where(self.boundary, 3, 4)
        out = (k != regular) & (k > 0)
        out[self.poles] = True
        return out

    def inverse_vertex_map(self) -> dict[int, int]:
        """Dense vertex -> coarse vertex key, for the dense vertices at coarse vertices."""
        return {d: c for c, d in self.coarse_vertex_map.items()}

    def _repr_html_(self) -> str:
        """The interactive viewer inline in a notebook (`topofind.viewer.notebook`)."""
        from topofind.viewer.notebook import mesh_html

        return mesh_html(self)

    def __repr__(self) -> str:
        return (
            f"<DenseMesh V={self.number_of_vertices()} F={self.number_of_faces()} "
            f"({len(self.quads)} quads, {len(self.triangles)} triangles), {len(self.densities)} strips>"
        )
