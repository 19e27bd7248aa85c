"""Relaxation: constrained, area-weighted smoothing of dense meshes on a surface (docs/algorithms.md §6).

Functions work on plain arrays (``vertices (n, 3)``, ``faces`` as index lists or a padded array);
`topofind.polygons.PolyMesh` (re-exported here, as `relax` takes it) is the small adapter that
derives edges, boundary loops and incidence matrices; its files are `topofind.formats.polygons`.

Examples
--------
>>> import numpy as np
>>> from topofind.relaxation import PolyMesh, relax
>>> from topofind.geometry.surfaces import WilliamsSurface
>>> m = PolyMesh.grid(8, 8, size=(20.0, 20.0), origin=(25.0, 0.0))
>>> r = relax(m, surface=WilliamsSurface(), iterations=5)
>>> r.iterations, r.stop_reason
(5, 'iterations')
"""

from topofind.polygons import PolyMesh

from .constraints import CurveConstraint, detect_corners, make_space, nurbs_closest_point, project_to_polylines
from .smoothing import AreaSmoother, CentroidSmoother, RelaxationError, RelaxResult, relax

__all__ = [
    "PolyMesh",
    "relax",
    "RelaxResult",
    "RelaxationError",
    "AreaSmoother",
    "CentroidSmoother",
    "CurveConstraint",
    "detect_corners",
    "make_space",
    "nurbs_closest_point",
    "project_to_polylines",
]
