"""Two-colourings of a coarse quad mesh (Oval et al., "Two-colour topology finding", CAD 2019).

* **Strips** are two-colourable when no two strips of one colour cross and no strip crosses
  itself: the *strip graph* (a node per strip, an edge per face joining its two strips, a
  self-loop for a self-crossing) is bipartite. That is what continuous beam families need.
* **Polyedges** (maximal straight chains of edges through regular vertices) are two-colourable
  when the graph joining the two polyedges that cross at every regular interior vertex is
  bipartite.
* **Vertices** are two-colourable when the edge graph is bipartite.

Every check is a full breadth-first bipartiteness test over all components (an empty graph is
two-colourable; a self-loop is not), in O(V + E).

`two_colour_projection` finds the smallest sets of strip deletions (up to k strips, each deleted
with `topofind.engine.deletion`, keeping the boundaries) after which the mesh is strip
two-colourable, deduplicated up to isomorphism.

Examples
--------
>>> from topofind.engine.examples import grid, topology_0
>>> strip_two_colouring(grid(3, 3)) is not None
True
>>> strip_two_colouring(topology_0()) is None   # an odd cycle: ring, radial, side, side, radial
True
>>> vertex_two_colouring(topology_0()) is not None
True
"""

from __future__ import annotations

import itertools
from collections import deque
from dataclasses import dataclass

from .mesh import QuadMesh
from .strips import Strip, collect_strips, face_arrays, polyedge

__all__ = [
    "strip_graph",
    "strip_two_colouring",
    "polyedges",
    "polyedge_two_colouring",
    "vertex_two_colouring",
    "two_colourable",
    "Projection",
    "two_colour_projection",
    "strips_to_delete",
]


def _bipartite(nodes, adjacency) -> dict | None:
    """A 0/1 colouring of every node, or None if some component has an odd cycle or a self-loop."""
    colour: dict = {}
    for s in nodes:
        if s in colour:
            continue
        colour[s] = 0
        queue = deque([s])
        while queue:
            x = queue.popleft()
            for y in adjacency.get(x, ()):
                if y == x:
                    return None
                if y not in colour:
                    colour[y] = 1 - colour[x]
                    queue.append(y)
                elif colour[y] == colour[x]:
                    return None
    return colour


def _edge_strip(strips: list[Strip]) -> dict[frozenset, int]:
    return {e: i for i, s in enumerate(strips) for e in s.edges}


def strip_graph(mesh: QuadMesh, strips: list[Strip] | None = None) -> dict[int, list[int]]:
    """The strip graph as adjacency lists (strip index -> crossing strips, with repeats;
    a self-crossing strip lists itself). Strip indices follow `collect_strips`."""
    strips = collect_strips(mesh) if strips is None else strips
    owner = _edge_strip(strips)
    adj: dict[int, list[int]] = {i: [] for i in range(len(strips))}
    for f, cycle in mesh.face.items():
        pole = mesh.face_pole.get(f)
        if pole is None:
            a = owner[frozenset((cycle[0], cycle[1]))]
            b = owner[frozenset((cycle[1], cycle[2]))]
        else:  # a pseudo-quad: the strip round the pole and the strip ending at it
            k = cycle.index(pole)
            x, y = cycle[(k + 1) % 3], cycle[(k + 2) % 3]
            a, b = owner[frozenset((pole, x))], owner[frozenset((x, y))]
        adj[a].append(b)
        if a != b:
            adj[b].append(a)
    return adj


def _strip_pairs(mesh: QuadMesh):
    """(number of strips, per face the pair of its strips), strips numbered as `collect_strips`
    lists them (by their smallest edge), computed with one connected-components pass."""
    import numpy as np
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    Q, T, _ = face_arrays(mesh)
    # the sides of every face: quads (a,b) (b,c) (c,d) (d,a); pseudo-quads (p,x) (x,y) (y,p)
    u = np.concatenate([Q.ravel(), T.ravel()])
    v = np.concatenate([np.roll(Q, -1, axis=1).ravel(), np.roll(T, -1, axis=1).ravel()])
    lo = int(u.min(initial=0))
    span = int(u.max(initial=0)) - lo + 1
    key = (np.minimum(u, v) - lo) * span + (np.maximum(u, v) - lo)
    _, eid = np.unique(key, return_inverse=True)  # edge ids in `QuadMesh.edges` order
    eid = eid.ravel()
    n = int(eid.max(initial=-1)) + 1
    q, t = eid[: Q.size].reshape(-1, 4), eid[Q.size:].reshape(-1, 3)
    rows = np.concatenate([q[:, 0], q[:, 1], t[:, 0]])  # opposite sides are in one strip
    cols = np.concatenate([q[:, 2], q[:, 3], t[:, 2]])
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    k, label = connected_components(graph, directed=False)
    first = np.full(k, n, np.int64)  # the smallest edge of each strip
    np.minimum.at(first, label, np.arange(n))
    rank = np.empty(k, np.int64)
    rank[np.argsort(first)] = np.arange(k)
    pairs = np.concatenate([q[:, :2], t[:, :2]])  # a quad: (a,b), (b,c); a pseudo-quad: (p,x), (x,y)
    return k, rank[label[pairs]]


def strip_two_colouring(mesh: QuadMesh) -> dict[int, int] | None:
    """Strip index -> colour 0/1 (crossing strips differ), or None if not two-colourable.

    Strip indices follow `collect_strips`. Vectorised: one connected-components pass for the
    strips, then a breadth-first search on the strip graph.
    """
    import numpy as np

    k, pairs = _strip_pairs(mesh)
    adj: dict[int, list[int]] = {}
    for a, b in np.unique(pairs, axis=0).tolist():
        adj.setdefault(a, []).append(b)
        if a != b:
            adj.setdefault(b, []).append(a)
    return _bipartite(range(k), adj)


def polyedges(mesh: QuadMesh) -> list[tuple[int, ...]]:
    """Every maximal straight polyedge once (they partition the edges), in a deterministic order."""
    seen: set[frozenset] = set()
    out = []
    for u, v in mesh.edges():
        if frozenset((u, v)) in seen:
            continue
        fwd = polyedge(mesh, u, v)
        if len(fwd) > 2 and fwd[0] == fwd[-1]:
            chain = fwd
        else:
            back = polyedge(mesh, v, u)
            chain = list(reversed(back)) + fwd[2:]
        seen.update(frozenset(e) for e in zip(chain, chain[1:]))
        out.append(tuple(chain))
    return out


def polyedge_two_colouring(mesh: QuadMesh) -> tuple[list[tuple[int, ...]], dict[int, int] | None]:
    """The polyedges and a colouring (index -> 0/1) in which the two polyedges crossing at each
    regular interior vertex differ; None if there is none."""
    chains = polyedges(mesh)
    owner = {frozenset(e): i for i, c in enumerate(chains) for e in zip(c, c[1:])}
    adj: dict[int, list[int]] = {}
    for v in mesh.vertex:
        if mesh.is_boundary_vertex(v) or mesh.valence(v) != 4 or mesh.is_pole(v):
            continue
        through = sorted({owner[frozenset((v, w))] for w in mesh.halfedge[v]})
        if len(through) == 2:
            a, b = through
            adj.setdefault(a, []).append(b)
            adj.setdefault(b, []).append(a)
        elif len(through) == 1:  # one polyedge crossing itself
            adj.setdefault(through[0], []).append(through[0])
    return chains, _bipartite(range(len(chains)), adj)


def vertex_two_colouring(mesh: QuadMesh) -> dict[int, int] | None:
    """Vertex key -> 0/1 with the ends of every edge different, or None."""
    return _bipartite(sorted(mesh.vertex), {v: list(n) for v, n in mesh.halfedge.items()})


def two_colourable(mesh: QuadMesh) -> bool:
    """Whether the strips are two-colourable (the study metric ``two_colourable``)."""
    return strip_two_colouring(mesh) is not None


# ---------------------------------------------------------------------------- projection


@dataclass(frozen=True)
class Projection:
    """A set of strips whose deletion makes the mesh two-colourable, and the result."""

    strips: tuple[int, ...]  # strip indices of the original mesh (as in `collect_strips`)
    rungs: tuple[tuple[int, int], ...]  # an edge of each deleted strip, in the original mesh
    mesh: QuadMesh


def _delete_strips(mesh: QuadMesh, rungs) -> QuadMesh | None:
    """Delete strips one after the other (keeping boundaries) on a copy; None if one is refused."""
    from topofind.errors import RewriteError

    from .collapse import rung_components
    from .deletion import collapse_strip_keeping_boundaries
    from .strips import strip_of_edge

    work = mesh.copy()
    rename: dict[int, int] = {}
    try:
        with work.transaction():
            for a, b in rungs:
                a, b = rename.get(a, a), rename.get(b, b)
                if a == b or not work.has_edge(a, b):
                    return None  # collateral: already gone with an earlier strip
                strip = strip_of_edge(work, a, b)
                groups = rung_components(strip)
                collapse_strip_keeping_boundaries(work, a, b)
                for g in groups:
                    for x in g:
                        rename[x] = g[0]
                for k, x in list(rename.items()):
                    rename[k] = rename.get(x, x)
    except RewriteError:
        return None
    return work


def two_colour_projection(mesh: QuadMesh, kmax: int = 2, max_results: int = 50) -> list[Projection]:
    """The minimal sets of strip deletions (at most ``kmax`` strips) that make the mesh strip
    two-colourable, one per isomorphism class of the result, smallest first.

    Minimal: no superset of a set that works is tried (as the authors' projection). An empty list
    if the mesh is already two-colourable, or if no set of up to ``kmax`` strips works. A candidate set is first
    screened on the strip graph (the graph minus the set must be bipartite), then deleted on a copy
    with boundary preservation, and the result is checked exactly.

    Examples
    --------
    >>> from topofind.engine.examples import topology_0
    >>> [len(p.strips) for p in two_colour_projection(topology_0(), kmax=2)]
    [1, 2, 2, 2]
    """
    from .isomorphism import TopologySet

    if two_colourable(mesh):
        return []
    strips = collect_strips(mesh)
    adj = strip_graph(mesh, strips)
    chi = mesh.euler()
    found = TopologySet()
    out: list[Projection] = []
    works: list[set] = []
    for k in range(1, kmax + 1):
        for subset in itertools.combinations(range(len(strips)), k):
            gone = set(subset)
            if any(w <= gone for w in works):
                continue
            rest = {i: [j for j in adj[i] if j not in gone] for i in adj if i not in gone}
            if _bipartite(rest.keys(), rest) is None:
                continue
            rungs = tuple(next(r for r in strips[i].rungs if r[0] != r[1]) for i in subset)
            result = _delete_strips(mesh, rungs)
            if result is None or result.euler() != chi or not two_colourable(result):
                continue
            works.append(gone)
            if found.add(result):
                out.append(Projection(subset, rungs, result))
                if len(out) >= max_results:
                    return out
    return out


def strips_to_delete(mesh: QuadMesh, kmax: int = 2) -> int | None:
    """The study metric ``strips_to_delete``: the fewest strip deletions that make the mesh
    two-colourable (0 if it is), or None if more than ``kmax`` are needed."""
    if two_colourable(mesh):
        return 0
    found = two_colour_projection(mesh, kmax=kmax, max_results=1)
    return len(found[0].strips) if found else None
