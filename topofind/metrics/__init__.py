"""Fabrication metrics of polygon meshes (Oval et al. 2018, §5.1, eqs. 1-4).

Planarity ``C`` (diagonal distance over mean diagonal length), skewness ``S`` (equiangle skewness
from the interior angles), both area-weighted over the mesh, and edge-length regularity ``L``
(population standard deviation of the edge lengths). See `topofind.metrics.fabrication` for the
conventions (segment or line distance, triangles at poles, areas of non-planar quads).

Examples
--------
>>> import numpy as np
>>> from topofind.metrics import fabrication_metrics
>>> v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
>>> fabrication_metrics(v, np.array([[0, 1, 2, 3]])).as_dict()["S"]
0.0
"""

from .fabrication import (  # noqa: F401 - __all__: one list of names, kept in fabrication
    PLANARITY_METHODS,
    FabricationMetrics,
    __all__,
    edge_lengths,
    equiangle,
    fabrication_metrics,
    face_planarity,
    face_skewness,
    mesh_metrics,
    panel_areas,
)
