"""Quality figures of a relaxed pattern: is it embedded in plan, and is it on its curves and surface?

`plan_quality` gives, for one design, the four figures its ``design.json`` and the report carry:
the number of faces folded in plan (non-positive signed area, or a quad crossing itself:
`topofind.geometry.embedding.folded_faces`; a folded pattern cannot be built)
and the smallest signed area, the largest distance of a boundary vertex to its boundary curve (the
true curve when the domain gives one, else its polygon), and the largest distance of an interior
vertex to the surface (vertical, on a height field).

Examples
--------
>>> import numpy as np
>>> from topofind.geometry.curves import CurveLoop, Segment
>>> from topofind.polygons import PolyMesh
>>> m = PolyMesh.grid(2, 2)
>>> sq = CurveLoop([Segment((0, 0), (1, 0)), Segment((1, 0), (1, 1)), Segment((1, 1), (0, 1)), Segment((0, 1), (0, 0))])
>>> q = plan_quality(m.vertices, m.faces, curves=[sq])
>>> q["inverted_faces"], q["min_signed_area"], q["max_boundary_distance"], q["max_surface_distance"]
(0, 0.25, 0.0, None)
"""

from __future__ import annotations

import numpy as np

from .embedding import face_signed_areas, folded_faces

__all__ = ["plan_quality", "boundary_distance", "surface_distance"]


def _boundary_vertices(n: int, faces) -> np.ndarray:
    from topofind.polygons import PolyMesh, pad_faces

    F = faces if isinstance(faces, np.ndarray) and faces.ndim == 2 else pad_faces(faces, n)
    return np.flatnonzero(PolyMesh(np.zeros((n, 3)), F).boundary_mask())


def boundary_distance(X: np.ndarray, idx: np.ndarray, curves) -> np.ndarray:
    """Distance of the plan points ``X[idx]`` to the nearest of ``curves`` (`CurveLoop` objects,
    or polygons ``(k, 2)``)."""
    from .curves import CurveLoop, Polyline

    P = np.asarray(X, float)[idx, :2]
    if not len(P) or not curves:
        return np.zeros(len(P))
    loops = []
    for c in curves:
        if not hasattr(c, "closest"):
            poly = np.asarray(c, float)[:, :2]
            c = CurveLoop([Polyline(np.vstack([poly, poly[:1]]))], exact=False)
        loops.append(c)
    return np.min([c.distance(P) for c in loops], axis=0)


def surface_distance(X: np.ndarray, idx: np.ndarray, surface) -> np.ndarray:
    """Vertical distance of the points ``X[idx]`` to a height-field ``surface`` (zero without one;
    NaN for a parametric surface, whose plan is not its domain)."""
    P = np.asarray(X, float)[idx]
    if surface is None:
        return np.zeros(len(P))
    if getattr(surface, "kind", None) == "nurbs":
        return np.full(len(P), np.nan)
    z = surface.height(P[:, :2]) if hasattr(surface, "height") else surface(P[:, 0], P[:, 1])
    return np.abs(P[:, 2] - np.asarray(z, float))


def plan_quality(X, faces, curves=None, surface=None, boundary=None) -> dict:
    """The quality figures of a pattern (see the module docstring).

    Parameters
    ----------
    X : (n, 3) relaxed positions
    faces : index lists, or an (m, k) array padded with -1
    curves : the domain's boundary loops (`CurveLoop` or polygons), optional
    surface : the height field the pattern lies on, optional
    boundary : boundary vertex indices (default: from the faces)

    Returns
    -------
    dict with ``inverted_faces``, ``min_signed_area``, ``max_boundary_distance`` and
    ``max_surface_distance`` (None when there is no curve, or no height field, to measure against)
    """
    X = np.asarray(X, float)
    area = face_signed_areas(X[:, :2], faces)
    bidx = _boundary_vertices(len(X), faces) if boundary is None else np.asarray(boundary, np.int64)
    interior = np.setdiff1d(np.arange(len(X)), bidx)
    bd = boundary_distance(X, bidx, curves) if curves else None
    sd = surface_distance(X, interior, surface) if surface is not None and X.shape[1] > 2 else None
    return {
        "inverted_faces": int(folded_faces(X[:, :2], faces).sum()),
        "min_signed_area": float(area.min()) if len(area) else 0.0,
        "max_boundary_distance": None if bd is None else float(bd.max(initial=0.0)),
        "max_surface_distance": None if sd is None or np.isnan(sd).any() else float(sd.max(initial=0.0)),
    }
