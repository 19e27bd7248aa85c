"""Strips (dual chords) and polyedges of a coarse quad mesh.

A *strip* is the chain of faces crossed by walking from an edge to the opposite edge of each face
(docs/algorithms.md §3.1). Its *rungs* are the edges it crosses, in order. A strip is open (both ends on
the boundary or at a pole) or closed, and may cross itself (a face then appears twice, once per
pair of opposite sides). In a pseudo-quad (a triangle with pole p), the two edges touching p are
opposite each other (the strip turns around the pole) and the edge away from p is opposite the
degenerate side (p, p), where the strip ends.

Examples
--------
>>> from topofind.engine.examples import grid
>>> m = grid(3, 2)
>>> s = strip_of_edge(m, 0, 1)
>>> len(s.faces), s.closed, s.ends
(2, False, ('boundary', 'boundary'))
>>> len(collect_strips(m))
5
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from .mesh import MeshError, QuadMesh

__all__ = ["Strip", "opposite_halfedge", "strip_of_edge", "collect_strips", "face_arrays", "polyedge"]


@dataclass(frozen=True)
class Strip:
    """A strip: rungs ``r0, r1, ...`` with ``faces[i]`` between ``rungs[i]`` and ``rungs[i + 1]``.

    Each rung (u, v) is oriented so that the face after it lies on its left. A rung ``(p, p)``
    is the degenerate side of a pseudo-quad: the strip ends at pole p. For a closed strip the
    last face leads back to the first rung, and ``len(faces) == len(rungs)``.
    """

    rungs: tuple[tuple[int, int], ...]
    faces: tuple[int, ...]
    closed: bool
    ends: tuple[str, str] | None  # ('boundary' | 'pole', ...) for open strips, None if closed

    @property
    def edges(self) -> frozenset[frozenset[int]]:
        """The rungs as unordered edges (degenerate pole rungs left out)."""
        return frozenset(frozenset(r) for r in self.rungs if r[0] != r[1])

    @property
    def self_crossing(self) -> bool:
        return len(set(self.faces)) != len(self.faces)

    def __len__(self) -> int:
        return len(self.faces)


def opposite_halfedge(mesh: QuadMesh, u: int, v: int) -> tuple[int, int] | None:
    """In the face traversing u -> v, the opposite side as the half-edge (x, w) of the next face.

    Returns the half-edge through which the strip leaves the face (oriented so that the next
    face is on its left), ``(p, p)`` if the strip ends at pole p, or None if u -> v has no face.

    Raises
    ------
    MeshError
        If the face is neither a quad nor a pseudo-quad.
    """
    f = mesh.halfedge[u][v]
    if f is None:
        return None
    cycle = mesh.face[f]
    n = len(cycle)
    i = cycle.index(u)
    pole = mesh.face_pole.get(f)
    if pole is None:
        if n != 4:
            raise MeshError(f"face {f} has {n} vertices: strips need quads and pseudo-quads")
        w, x = cycle[(i + 2) % 4], cycle[(i + 3) % 4]
        return (x, w)
    if n != 3:
        raise MeshError(f"pseudo-quad {f} has {n} vertices: expected a triangle")
    w = cycle[(i + 2) % 3]
    if u == pole:  # (p, v) is opposite (w, p): continue through (p, w)
        return (pole, w)
    if v == pole:  # (u, p) is opposite (p, w): continue through (w, p)
        return (w, pole)
    return (pole, pole)  # the edge away from the pole is opposite the degenerate side


def _walk(mesh: QuadMesh, u0: int, v0: int):
    rungs = [(u0, v0)]
    faces = []
    u, v = u0, v0
    limit = 2 * mesh.number_of_faces() + 2
    while True:
        f = mesh.halfedge[u][v]
        if f is None:
            return rungs, faces, "boundary"
        nxt = opposite_halfedge(mesh, u, v)
        faces.append(f)
        if nxt[0] == nxt[1]:
            rungs.append(nxt)
            return rungs, faces, "pole"
        if nxt == (u0, v0):
            return rungs, faces, "closed"
        rungs.append(nxt)
        u, v = nxt
        if len(faces) > limit:  # pragma: no cover - only on a corrupted half-edge map
            raise MeshError(f"strip walk from {u0}-{v0} does not terminate")


def strip_of_edge(mesh: QuadMesh, u: int, v: int) -> Strip:
    """The strip that crosses edge u-v (either orientation).

    Raises
    ------
    MeshError
        If u-v is not an edge, or the strip meets a face that is not a quad or pseudo-quad.
    """
    if not mesh.has_edge(u, v):
        raise MeshError(f"{u}-{v} is not an edge of the mesh")
    fwd, ffaces, fend = _walk(mesh, u, v)
    if fend == "closed":
        return Strip(tuple(fwd), tuple(ffaces), True, None)
    back, bfaces, bend = _walk(mesh, v, u)
    rungs = [(b, a) for (a, b) in reversed(back[1:])] + fwd
    faces = list(reversed(bfaces)) + ffaces
    return Strip(tuple(rungs), tuple(faces), False, (bend, fend))


def collect_strips(mesh: QuadMesh) -> list[Strip]:
    """Every strip once, in a deterministic order (by the smallest edge not yet assigned).

    That is `strip_of_edge` on the smallest edge (in `QuadMesh.edges` order) not yet in a strip,
    again and again; from ``VECTORISED_FROM`` faces on, the same strips are ranked on arrays
    instead (`_collect_vectorised`), several times faster on large meshes.

    Raises
    ------
    MeshError
        If a face is neither a quad nor a pseudo-quad.
    """
    if mesh.number_of_faces() >= VECTORISED_FROM:
        return _collect_vectorised(mesh)
    seen: set[frozenset[int]] = set()
    strips = []
    for u, v in mesh.edges():
        e = frozenset((u, v))
        if e in seen:
            continue
        s = strip_of_edge(mesh, u, v)
        seen.update(s.edges)
        strips.append(s)
    return strips


VECTORISED_FROM = 1000  # faces: numpy costs about 1 ms whatever the size; the two break even near 600 faces


def face_arrays(mesh: QuadMesh):
    """The quads as an (n, 4) array and the pseudo-quads rotated to (pole, x, y) as an (m, 3)
    array, with the face keys in that order (quads first).

    Raises
    ------
    MeshError
        If a face is neither a quad nor a pseudo-quad.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> Q, T, keys = face_arrays(grid(2, 1))
    >>> Q.tolist(), T.shape, keys
    ([[0, 1, 4, 3], [1, 2, 5, 4]], (0, 3), [0, 1])
    """
    import numpy as np

    keys, cycles = list(mesh.face), list(mesh.face.values())
    sizes = np.fromiter(map(len, cycles), np.int64, len(cycles))
    pq = mesh.face_pole
    is_pq = np.fromiter((f in pq for f in keys), bool, len(keys)) if pq else np.zeros(len(keys), bool)
    bad = np.flatnonzero(np.where(is_pq, sizes != 3, sizes != 4))
    if len(bad):
        f = keys[bad[0]]
        if f in pq:
            raise MeshError(f"pseudo-quad {f} has {len(mesh.face[f])} vertices: expected a triangle")
        raise MeshError(f"face {f} has {len(mesh.face[f])} vertices: strips need quads and pseudo-quads")
    flat = np.fromiter(itertools.chain.from_iterable(cycles), np.int64, int(sizes.sum()))
    at = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    Q = flat[at[~is_pq][:, None] + np.arange(4)].reshape(-1, 4)
    tkeys = [keys[i] for i in np.flatnonzero(is_pq)]
    tris = []
    for f in tkeys:
        c, k = mesh.face[f], mesh.face[f].index(pq[f])
        tris.append(c[k:] + c[:k])
    T = np.asarray(tris, np.int64).reshape(-1, 3)
    return Q, T, [keys[i] for i in np.flatnonzero(~is_pq)] + tkeys


def _directed_links(Q, T):
    """Directed edges and their strip links, as arrays.

    Edges are numbered in `QuadMesh.edges` order (sorted (u, v), u < v, every edge lies on a
    face); directed edge ``2e`` is u -> v and ``2e + 1`` is v -> u. Returns ``ends`` (E x 2),
    ``left`` (index of the face on the left of each directed edge, -1 on the boundary side),
    ``succ`` (the rung after it: the opposite side seen from the next face; -1 at the boundary or
    a pole) and ``pole`` (the pole where the strip ends after it, else -1).
    """
    import numpy as np

    nq, nt = len(Q), len(T)
    # side j of quad q, (Q[q, j], Q[q, j + 1]), is half-edge j*nq + q; its opposite side is j + 2
    hu = np.concatenate([Q.T.ravel(), T.T.ravel()])
    hv = np.concatenate([np.roll(Q, -1, axis=1).T.ravel(), np.roll(T, -1, axis=1).T.ravel()])
    face = np.concatenate([np.tile(np.arange(nq), 4), nq + np.tile(np.arange(nt), 3)])
    tri = 4 * nq + np.arange(nt)
    opp = np.concatenate([(np.arange(4 * nq) + 2 * nq) % max(4 * nq, 1),
                          tri + 2 * nt, np.full(nt, -1), tri])  # pseudo-quad: (p,x) <-> (y,p); (x,y) ends
    lo = int(hu.min(initial=0))
    span = int(hu.max(initial=0)) - lo + 1
    keys, eid = np.unique((np.minimum(hu, hv) - lo) * span + (np.maximum(hu, hv) - lo), return_inverse=True)
    d = 2 * eid.ravel() + (hu > hv)
    n2 = 2 * len(keys)
    left = np.full(n2, -1, np.int64)
    left[d] = face
    succ = np.full(n2, -1, np.int64)
    through = opp >= 0
    succ[d[through]] = d[opp[through]] ^ 1
    pole = np.full(n2, -1, np.int64)
    pole[d[~through]] = T[:, 0]
    ends = np.stack([keys // span + lo, keys % span + lo], 1)
    return ends, left, succ, pole


def _rank_strips(succ):
    """For every directed edge: its strip (numbered by smallest edge), whether it is listed (the
    orientation the strip is walked in), its position along the strip, and per strip closed."""
    import numpy as np
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n2 = len(succ)
    ids = np.arange(n2)
    has = succ >= 0
    # succ is one-to-one: its components are paths and cycles, one per strip and orientation
    graph = coo_matrix((np.ones(int(has.sum())), (ids[has], succ[has])), shape=(n2, n2))
    _, comp = connected_components(graph, directed=False)
    mate = np.empty(comp.max(initial=-1) + 1, np.int64)
    mate[comp] = comp[ids ^ 1]  # the same strip walked the other way
    key = np.minimum(comp, mate[comp])
    first = np.full(len(mate), n2, np.int64)
    np.minimum.at(first, key, ids >> 1)  # the strip's smallest edge
    start = 2 * first  # its walk starts u -> v on that edge
    listed = comp == comp[start[key]]
    pred = np.full(n2, -1, np.int64)
    pred[succ[has]] = ids[has]
    headed = np.zeros(len(mate), bool)
    headed[comp[pred < 0]] = True
    closed = ~headed[comp]
    pred[start[key[closed]]] = -1  # a closed strip is listed from its start
    pred[~listed] = -1  # positions only along the listed orientation
    up = np.where(pred >= 0, pred, ids)
    pos = (pred >= 0).astype(np.int64)
    while True:  # pointer jumping: position = distance to the head of the path
        nxt = up[up]
        if np.array_equal(nxt, up):
            break
        pos += pos[up]
        up = nxt
    used = np.unique(key[listed])
    rank = np.full(len(mate), -1, np.int64)
    rank[used[np.argsort(first[used])]] = np.arange(len(used))
    return rank[key], listed, pos, closed


def _collect_vectorised(mesh: QuadMesh) -> list[Strip]:
    """`collect_strips` for large meshes: the same strips, from array links and pointer jumping."""
    import numpy as np

    Q, T, fkeys = face_arrays(mesh)
    if not fkeys:
        return []
    ends, left, succ, pole = _directed_links(Q, T)
    strip, listed, pos, closed = _rank_strips(succ)
    ids = np.flatnonzero(listed)
    ids = ids[np.lexsort((pos[ids], strip[ids]))]
    bounds = np.flatnonzero(np.diff(strip[ids])) + 1
    e, flip = ids >> 1, ids & 1
    rungs = list(zip(ends[e, flip].tolist(), ends[e, 1 - flip].tolist()))
    fk = np.asarray(fkeys, np.int64)
    faces = np.where(left[ids] >= 0, fk[left[ids]], -1).tolist()
    lead, trail = left[ids ^ 1].tolist(), left[ids].tolist()
    poles, back_poles = pole[ids].tolist(), pole[ids ^ 1].tolist()
    out = []
    for a, b in zip([0, *bounds.tolist()], [*bounds.tolist(), len(ids)]):
        r, f = rungs[a:b], faces[a:b]
        if closed[ids[a]]:
            out.append(Strip(tuple(r), tuple(f), True, None))
            continue
        head = tail = "boundary"
        if lead[a] >= 0:  # the strip starts at a pole: its first face is the pseudo-quad behind
            p = back_poles[a]
            r.insert(0, (p, p))
            f.insert(0, fkeys[lead[a]])
            head = "pole"
        if trail[b - 1] >= 0:
            p = poles[b - 1]
            r.append((p, p))
            tail = "pole"
        else:
            f.pop()
        out.append(Strip(tuple(r), tuple(f), False, (head, tail)))
    return out


def polyedge(mesh: QuadMesh, u: int, v: int) -> list[int]:
    """The polyedge that leaves u through v and goes straight on through regular vertices.

    Straight on means: through an interior 4-valent vertex, the edge opposite the arrival edge
    (two faces away in the rotation); along the boundary, through 3-valent boundary vertices. The
    polyedge stops at a singular vertex, a pole, a corner, or when it closes.
    """
    path = [u, v]
    seen = {(u, v)}
    while True:
        a, b = path[-2], path[-1]
        if mesh.is_pole(b):
            break
        nxt = _straight_on(mesh, a, b)
        if nxt is None or (b, nxt) in seen:
            if nxt is not None:
                path.append(nxt)
            break
        seen.add((b, nxt))
        path.append(nxt)
        if nxt == path[0]:
            break
    return path


def _straight_on(mesh: QuadMesh, a: int, b: int) -> int | None:
    he = mesh.halfedge
    k = mesh.valence(b)
    if mesh.is_boundary_vertex(b):
        if k != 3 or not mesh.is_boundary_edge(a, b):
            return None
        for w in he[b]:
            if w != a and mesh.is_boundary_edge(b, w):
                return w
        return None
    if k != 4:
        return None
    # rotate twice around b, starting from the edge b-a
    f = he[a][b]
    w = a
    for _ in range(2):
        if f is None:
            return None
        cycle = mesh.face[f]
        if len(cycle) != 4:
            return None
        i = cycle.index(b)
        w = cycle[(i + 1) % 4]
        f = he[w][b]
    return w
