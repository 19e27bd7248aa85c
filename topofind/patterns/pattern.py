"""`Pattern`: a polygon mesh with per-element singularity flags, and conversions into it.

A pattern element is *singular* when it comes from a singular element of the quad mesh it was
made from (docs/algorithms.md §7.3): a vertex of valence other than 4 inside or 3 on the boundary, or a
pole. `as_pattern` turns a dense mesh, a coarse mesh or plain arrays into the base `Pattern`
the operators start from: there the singular vertices are found by that valence rule (and the
poles), and the singular faces are the pole triangles.

Examples
--------
>>> from topofind.engine.examples import grid
>>> p = as_pattern(grid(2, 2))
>>> p.number_of_vertices(), p.number_of_faces(), int(p.vertex_singular.sum())
(9, 4, 4)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from topofind.engine.attributes import NAME, SURFACE_XYZ, XYZ, on_surface
from topofind.errors import InputError
from topofind.polygons import Connectivity, FaceList

__all__ = ["Pattern", "as_pattern", "singular_vertices"]


@dataclass(eq=False)
class Pattern:
    """A structural pattern: vertices, faces of any degree and what is singular in it.

    Attributes
    ----------
    vertices : ndarray, shape (V, 3)
    faces : FaceList
        Faces of any degree, counter-clockwise (``faces[i]`` is an int array; ``faces.tolist()``
        gives lists).
    face_singular : ndarray, shape (F,), bool
    vertex_singular : ndarray, shape (V,), bool
    name : str
        The operators applied, innermost first (``"dense"``, ``"dual"``, ``"kis(dual)"``...).
    attributes : dict
        JSON-valued extras.
    """

    vertices: np.ndarray
    faces: FaceList
    face_singular: np.ndarray | None = None
    vertex_singular: np.ndarray | None = None
    name: str = ""
    attributes: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.vertices = np.asarray(self.vertices, float).reshape(-1, 3)
        if not isinstance(self.faces, FaceList):
            self.faces = FaceList.from_lists(self.faces)
        nf, nv = len(self.faces), len(self.vertices)
        self.face_singular = np.zeros(nf, bool) if self.face_singular is None else np.asarray(self.face_singular, bool).reshape(nf)
        self.vertex_singular = np.zeros(nv, bool) if self.vertex_singular is None else np.asarray(self.vertex_singular, bool).reshape(nv)
        self._conn = None

    def connectivity(self) -> Connectivity:
        """The half-edge connectivity (computed once)."""
        if self._conn is None:
            self._conn = Connectivity(len(self.vertices), self.faces)
        return self._conn

    def number_of_vertices(self) -> int:
        return len(self.vertices)

    def number_of_faces(self) -> int:
        return len(self.faces)

    def number_of_edges(self) -> int:
        return self.connectivity().n_edges

    def euler(self) -> int:
        return self.number_of_vertices() - self.number_of_edges() + self.number_of_faces()

    def degrees(self) -> np.ndarray:
        return self.faces.degrees()

    def boundary_edges(self) -> np.ndarray:
        """The boundary edges, ``(B, 2)``, oriented along their face."""
        c = self.connectivity()
        return c.edges[c.boundary_edge]

    def _repr_html_(self) -> str:
        """The interactive viewer inline in a notebook (`topofind.viewer.notebook`)."""
        from topofind.viewer.notebook import mesh_html

        return mesh_html(self)

    def __repr__(self) -> str:
        return (
            f"<Pattern {self.name or '?'}: V={self.number_of_vertices()} F={self.number_of_faces()}, "
            f"{int(self.face_singular.sum())} singular faces, {int(self.vertex_singular.sum())} singular vertices>"
        )


def singular_vertices(conn: Connectivity, poles=()) -> np.ndarray:
    """Boolean (V,): valence other than 4 inside or 3 on the boundary (vertices with edges), or
    a pole."""
    regular = np.where(conn.boundary_vertex, 3, 4)
    out = (conn.valence != regular) & (conn.valence > 0)
    poles = np.asarray(poles, np.int64).reshape(-1)
    out[poles] = True
    return out


def _base(vertices, faces: FaceList, poles, name: str, attributes=None) -> Pattern:
    p = Pattern(vertices, faces, name=name, attributes=dict(attributes or {}))
    conn = p.connectivity()
    p.vertex_singular = singular_vertices(conn, poles)
    poles = np.asarray(poles, np.int64).reshape(-1)
    if len(poles):
        is_pole = np.zeros(len(p.vertices), bool)
        is_pole[poles] = True
        tri = faces.degrees() == 3
        has_pole = np.logical_or.reduceat(is_pole[faces.indices], faces.offsets[:-1]) if len(faces) else np.zeros(0, bool)
        p.face_singular = tri & has_pole
    return p


def as_pattern(mesh, poles=(), use_surface: bool = True) -> Pattern:
    """The base pattern of a mesh: a `Pattern` (returned as is), a `DenseMesh`, a coarse
    `QuadMesh`, or a pair ``(vertices, faces)``.

    Parameters
    ----------
    mesh : Pattern, DenseMesh, QuadMesh or (vertices, faces)
    poles : vertex indices that are poles (for plain arrays; the meshes know theirs)
    use_surface : for a QuadMesh, use ``surface_xyz`` when every vertex has one

    Raises
    ------
    InputError
        On faces that do not form an oriented manifold polygon mesh.
    """
    from topofind.dense.mesh import DenseMesh
    from topofind.engine.mesh import QuadMesh

    if isinstance(mesh, Pattern):
        return mesh
    if isinstance(mesh, DenseMesh):
        idx, off = mesh.face_offsets()
        attrs = {"source": "dense mesh"}
        if NAME in mesh.attributes:
            attrs["mesh"] = mesh.attributes[NAME]
        return _base(mesh.vertices, FaceList(idx, off), mesh.poles, "dense", attrs)
    if isinstance(mesh, QuadMesh):
        keys = mesh.vertices()
        key = {k: i for i, k in enumerate(keys)}
        surf = use_surface and on_surface(mesh)
        V = np.array([mesh.vertex[k][SURFACE_XYZ if surf else XYZ] for k in keys], float).reshape(-1, 3)
        faces = FaceList.from_lists([[key[v] for v in mesh.face[f]] for f in mesh.faces()])
        p = _base(V, faces, [key[v] for v in mesh.poles()], "coarse", {"source": "coarse mesh", "vertex_keys": keys})
        return p
    if isinstance(mesh, tuple) and len(mesh) == 2:
        V, F = mesh
        V = np.asarray(V, float)
        if V.ndim != 2 or V.shape[1] not in (2, 3):
            raise InputError("vertices must be an (n, 3) or (n, 2) array")
        if V.shape[1] == 2:
            V = np.column_stack([V, np.zeros(len(V))])
        return _base(V, FaceList.from_lists(F), poles, "mesh")
    raise InputError(f"cannot make a pattern from {type(mesh).__name__}")
