"""The coarse mesh's attribute keys, named once, and the few reads every stage shares.

A `QuadMesh` carries JSON-valued extras: per vertex in ``mesh.vertex[key]`` (a dict), per mesh
in ``mesh.attributes``. The engine keeps them through rewrites and relabelling; the geometry
stages write them (decomposition, surface mapping, boundary refits), densification and the
patterns read them, and the file formats store them as they are (docs/formats.md). Every module
names a key through the constants here, so a key is spelled in one place.

Vertex attributes
-----------------
`XYZ`
    Plane position (always present).
`SURFACE_XYZ`
    The position mapped onto the design surface (after `topofind.geometry.surfaces`).
`FEATURE`
    True on a designer's point feature (a vertex rules treat as fixed).
`FEATURE_CURVE`
    The index of the feature curve a vertex lies on.

Mesh attributes
---------------
`NAME`
    The design's or domain's name.
`EDGE_POLYLINES`, `EDGE_POLYLINES_3D`
    ``"u-v"`` -> the plane (or surface) polyline a coarse edge follows, from u to v.
`FEATURE_CURVES`
    Curve index (a string) -> its chain of vertex keys.
`DECOMPOSITION`, `DECOMPOSITION_FIXES`
    What the medial-axis decomposition did (timings, rungs, guards).
`INVERTED_FACES`
    Faces whose orientation the decomposition had to flip.
`SEQUENCE`, `HISTORY`
    The rule sequence a mesh came from.

Examples
--------
>>> from topofind.engine.examples import grid
>>> m = grid(1, 1)
>>> on_surface(m), position(m, 0)
(False, (0.0, 0.0, 0.0))
>>> for k in m.vertices():
...     x, y, z = m.vertex[k][XYZ]
...     m.vertex[k][SURFACE_XYZ] = (x, y, 1.0)
>>> on_surface(m), position(m, 0), position(m, 0, surface=False)
(True, (0.0, 0.0, 1.0), (0.0, 0.0, 0.0))
>>> edge_polylines(m), edge_polylines(m, surface=True)
({}, {})
"""

from __future__ import annotations

__all__ = [
    "XYZ", "SURFACE_XYZ", "FEATURE", "FEATURE_CURVE", "NAME", "EDGE_POLYLINES", "EDGE_POLYLINES_3D",
    "FEATURE_CURVES", "DECOMPOSITION", "DECOMPOSITION_FIXES", "INVERTED_FACES", "SEQUENCE", "HISTORY",
    "POLYLINE_KEYS", "on_surface", "position", "edge_polylines",
]

# ---- per vertex (mesh.vertex[key][...])
XYZ = "xyz"
SURFACE_XYZ = "surface_xyz"
FEATURE = "feature"
FEATURE_CURVE = "feature_curve"

# ---- per mesh (mesh.attributes[...])
NAME = "name"
EDGE_POLYLINES = "edge_polylines"
EDGE_POLYLINES_3D = "edge_polylines_3d"
FEATURE_CURVES = "feature_curves"
DECOMPOSITION = "decomposition"
DECOMPOSITION_FIXES = "decomposition_fixes"
INVERTED_FACES = "inverted_faces"
SEQUENCE = "sequence"
HISTORY = "history"

POLYLINE_KEYS = (EDGE_POLYLINES, EDGE_POLYLINES_3D)
"""The mesh attributes keyed ``"u-v"`` by vertex (renumbered with the vertices)."""


def on_surface(mesh) -> bool:
    """True if the mesh has vertices and every one has a `SURFACE_XYZ`."""
    return bool(mesh.vertex) and all(SURFACE_XYZ in a for a in mesh.vertex.values())


def position(mesh, key: int, surface: bool = True) -> tuple:
    """A vertex's `SURFACE_XYZ` if it has one (and ``surface``), else its plane `XYZ`."""
    attr = mesh.vertex[key]
    return tuple((attr.get(SURFACE_XYZ) if surface else None) or attr[XYZ])


def edge_polylines(mesh, surface: bool = False) -> dict:
    """The ``"u-v"`` -> polyline map of the plane (`EDGE_POLYLINES`) or the surface
    (`EDGE_POLYLINES_3D`); empty when there is none."""
    return mesh.attributes.get(EDGE_POLYLINES_3D if surface else EDGE_POLYLINES) or {}
