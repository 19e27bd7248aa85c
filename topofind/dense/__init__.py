"""Densification: coarse quad mesh + strip densities -> dense quad mesh (docs/algorithms.md §5).

* `strip_densities`: one integer per strip (target length, uniform, target face count,
  per-strip overrides);
* `densify`: the discrete Coons patch of every coarse face, welded topologically;
* `DenseMesh`: the result as arrays, with maps back to the coarse mesh;
* its files (``topofind/dense-mesh`` JSON, OBJ) are `topofind.formats.dense`.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> d = densify(topology_0(), density=3)
>>> d.number_of_vertices(), d.number_of_edges(), d.number_of_faces()
(132, 240, 108)
"""

from .densify import MAX_FACES, densify, edge_strip_index, face_count, strip_densities, strip_lengths
from .mesh import DenseMesh

__all__ = [
    "MAX_FACES", "densify", "edge_strip_index", "face_count", "strip_densities", "strip_lengths",
    "DenseMesh",
]
