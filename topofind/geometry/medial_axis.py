"""The medial axis of a domain: its triangulation and topological skeleton (docs/algorithms.md §4.2-4.4, §4.6).

The two stages live in their own modules, re-exported here; each keeps its stages in arrays so
that `topofind.geometry.draw` can show them:

1. `topofind.geometry.triangulation`: the conforming Delaunay triangulation of the boundary
   samples and point features (Qhull, seeded jitter), refined until every boundary edge is in
   it and not encroached, trimmed to the domain by centroid, unwelded along curve features.
2. `topofind.geometry.skeleton`: `build_skeleton` in phases (classify -> trace_branches ->
   prune -> guard_flips -> graft -> guard_boundary -> close): co-circular triangles merge into
   clusters (one Voronoi vertex each), clusters of degree >= 3 are S nodes, 1 C corners, 2 pieces
   of a branch; pruning keeps S-S branches; grafting links each S to its B points; the guards of
   §4.6 add *rungs* (chain clusters promoted to nodes) on flipped branches, unmarked kinks,
   boundaries with fewer than three splits, forced corners and S-less components (an annulus,
   an ellipse, a disc get rungs, a lens or a tripod).

Examples
--------
>>> from topofind.geometry.domain import Domain
>>> from topofind.geometry.sampling import sample_domain
>>> from topofind.geometry.medial_axis import build_skeleton, triangulate
>>> d = Domain.from_dict({"outer": [[0, 0], [6, 0], [6, 3], [0, 3]]})
>>> sk = build_skeleton(triangulate(d, sample_domain(d, 0.5)))
>>> len(sk.s_nodes), len(sk.c_points), sum(b.kept for b in sk.branches)
(2, 4, 1)
"""

from .skeleton import FLIP_LIMIT, KINK_LIMIT, Branch, DecompositionError, Skeleton, build_skeleton
from .triangulation import Triangulation, delaunay_input, triangulate

__all__ = [
    "delaunay_input", "Triangulation", "Skeleton", "Branch", "triangulate", "build_skeleton", "DecompositionError",
    "FLIP_LIMIT", "KINK_LIMIT",
]
