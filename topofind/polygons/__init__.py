"""Polygon meshes as arrays: faces, connectivity, edges, boundary loops and areas.

The one array-mesh layer under the dense meshes (`topofind.dense.DenseMesh`), the patterns
(`topofind.patterns.Pattern`), the relaxation and form finding (`PolyMesh`) and the metrics.
Their files are `topofind.formats.polygons`.

* faces: `FaceList` (compressed), `pad_faces` (padded), `group_faces` / `FaceGroups` (by
  degree), `centroids`;
* connectivity: `Connectivity` (half-edges, twins, rings), `half_edges`, `unique_edges` (the one
  edge count), `boundary_loops`;
* `PolyMesh`: vertices + padded faces with edges, incidence, boundary and areas;
* areas: `vector_areas`, `face_areas`, `vertex_areas`.

Examples
--------
>>> m = PolyMesh.grid(2, 1)
>>> edges, count = unique_edges(m.faces)
>>> len(edges), int((count == 1).sum()), face_areas(m.vertices, m).tolist()
(7, 6, [0.5, 0.5])
"""

from .areas import face_areas, vector_areas, vertex_areas
from .connectivity import Connectivity, boundary_loops, half_edges, unique_edges
from .faces import FaceGroups, FaceList, centroids, group_faces, pad_faces
from .mesh import PolyMesh, check_measurable

__all__ = [
    "FaceList", "FaceGroups", "centroids", "group_faces", "pad_faces", "Connectivity", "boundary_loops",
    "half_edges", "unique_edges", "PolyMesh", "check_measurable", "face_areas", "vector_areas", "vertex_areas",
]
