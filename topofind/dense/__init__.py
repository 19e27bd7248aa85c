"""Densification: coarse quad mesh + strip densities -> dense quad mesh (grammar.md §5).

* `strip_densities`: one integer per strip (target length, uniform, target face count,
  per-strip overrides);
* `densify`: the discrete Coons patch of every coarse face, welded topologically;
* `DenseMesh`: the result as arrays, with maps back to the coarse mesh;
* `write_dense_json`, `read_dense_json`, `write_dense_obj`, `write_dense`: files
  (``topofind/dense-mesh`` JSON, OBJ), written atomically.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> d = densify(topology_0(), density=3)
>>> d.number_of_vertices(), d.number_of_edges(), d.number_of_faces()
(132, 240, 108)
"""

from .densify import MAX_FACES, densify, edge_strip_index, face_count, strip_densities, strip_lengths
from .io import FORMAT, VERSION, dense_from_dict, dense_to_dict, read_dense_json, write_dense, write_dense_json, write_dense_obj
from .mesh import DenseMesh

__all__ = [
    "MAX_FACES", "densify", "edge_strip_index", "face_count", "strip_densities", "strip_lengths",
    "FORMAT", "VERSION", "dense_from_dict", "dense_to_dict", "read_dense_json", "write_dense",
    "write_dense_json", "write_dense_obj", "DenseMesh",
]
