"""Structural patterns: Conway operators on the dense mesh, with their singular elements
(docs/algorithms.md §7).

* `Pattern`: vertices, faces of any degree (`topofind.polygons.FaceList`), per-face and per-vertex singular flags;
* `as_pattern`: the base pattern of a dense mesh, a coarse mesh or plain arrays;
* the boundary-preserving operators `dual`, `join`, `ambo`, `kis`, `needle`, `gyro`,
  `triangulate` and the composites `truncate`, `ortho`, `expand`, `snub`, `meta`, `bevel`, `zip_`
  (all in `OPERATORS` by name; `apply_operator`);
* its files (``topofind/pattern`` JSON, OBJ) are `topofind.formats.patterns`.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.dense import densify
>>> d = dual(densify(topology_0(), density=2))
>>> int(((d.degrees() == 5) & d.face_singular).sum())
4
"""

from .operators import (
    BASIC,
    COMPOSITES,
    CORNER_TOL,
    OPERATORS,
    ambo,
    apply_operator,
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
from .pattern import Pattern, as_pattern, singular_vertices

__all__ = [
    "BASIC", "COMPOSITES", "CORNER_TOL", "OPERATORS", "ambo",
    "apply_operator", "bevel", "dual", "expand", "gyro", "join", "kis", "meta", "needle", "ortho", "snub",
    "triangulate", "truncate", "zip_", "Pattern", "as_pattern", "singular_vertices",
]
