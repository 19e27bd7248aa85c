"""Form finding: the force density method and a fixed-plan thrust network (docs/structural.md §6).

Functions work on plain arrays (vertices, edges, supports) or a `topofind.polygons.PolyMesh`.

Examples
--------
>>> from topofind.relaxation import PolyMesh
>>> from topofind.formfinding import thrust_network
>>> tn = thrust_network(PolyMesh.grid(4, 4, size=(8.0, 8.0)), target_height=2.0)
>>> round(float(tn.vertices[:, 2].max()), 6), tn.compression_only
(2.0, True)
"""

from .fdm import FDMResult, FormFindingError, connectivity_matrix, fdm, tributary_loads
from .tna import ThrustNetwork, horizontal_equilibrium, thrust_network

__all__ = [
    "fdm",
    "FDMResult",
    "FormFindingError",
    "connectivity_matrix",
    "tributary_loads",
    "thrust_network",
    "ThrustNetwork",
    "horizontal_equilibrium",
]
