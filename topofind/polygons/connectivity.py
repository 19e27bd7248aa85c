"""Connectivity of polygon meshes as arrays: half-edges, unique edges, boundaries.

`Connectivity` derives, with array operations only, the half-edges (one per face corner: corner
k of the flat list is the half-edge from ``indices[k]`` to the next corner of its face), their
twins, the undirected edges, the boundary, the valences and, for every vertex, its outgoing
half-edges in counter-clockwise order (found by list ranking, without a loop over vertices).
`unique_edges` is the one place undirected edges are counted, whatever the face layout;
`boundary_loops` orders boundary edges into loops.

Examples
--------
>>> from topofind.polygons import FaceList
>>> faces = FaceList.from_lists([[0, 1, 4, 3], [1, 2, 5, 4]])
>>> c = Connectivity(6, faces)
>>> c.n_edges, c.valence.tolist(), bool(c.boundary_vertex.all())
(7, [2, 3, 2, 2, 3, 2], True)
>>> [int(c.hv[h]) for h in c.ring(4)]  # counter-clockwise around vertex 4, from the boundary
[3, 1]
>>> e, count = unique_edges(faces)
>>> e.tolist()[:3], count.tolist()
([[0, 1], [0, 3], [1, 2]], [1, 1, 1, 2, 1, 1, 1])
"""

from __future__ import annotations

import numpy as np

from topofind.errors import InputError

from .faces import FaceGroups, FaceList

__all__ = ["Connectivity", "half_edges", "unique_edges", "boundary_loops"]


def half_edges(faces) -> tuple[np.ndarray, np.ndarray]:
    """The directed sides ``(u, v)`` of the faces, face after face, each face in its order.

    ``faces``: a `FaceList`, a `FaceGroups` (then group after group), an (m, k) int array (-1
    padding allowed, vertices first) or a list of index lists.
    """
    if isinstance(faces, FaceGroups):
        blocks = [f for _, f in faces.groups.values()]
        if not blocks:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        u = np.concatenate([f.ravel() for f in blocks])
        v = np.concatenate([np.roll(f, -1, axis=1).ravel() for f in blocks])
        return u, v
    if isinstance(faces, np.ndarray) and faces.ndim == 2 and faces.dtype != object:
        F = np.asarray(faces, np.int64)
        mask = F >= 0
        rows, cols = np.nonzero(mask)
        nxt = (cols + 1) % mask.sum(axis=1)[rows]
        return F[rows, cols], F[rows, nxt]
    faces = FaceList.from_lists(faces)
    idx, off = faces.indices, faces.offsets
    nxt = np.arange(len(idx)) + 1
    nxt[off[1:] - 1] = off[:-1]
    return idx, idx[nxt]


def unique_edges(faces, return_inverse: bool = False):
    """The undirected edges of the faces, as ``(E, 2)`` sorted pairs in lexicographic order, and
    the number of face sides on each (1 on the boundary, 2 inside).

    With ``return_inverse``, also the edge of every side of `half_edges` (same order).

    Examples
    --------
    >>> e, c = unique_edges(np.array([[0, 1, 2, 3]]))
    >>> e.tolist(), c.tolist()
    ([[0, 1], [0, 3], [1, 2], [2, 3]], [1, 1, 1, 1])
    >>> unique_edges([[0, 1, 2], [0, 2, 3]], return_inverse=True)[2].tolist()
    [0, 3, 1, 1, 4, 2]
    """
    u, v = half_edges(faces)
    if len(u) == 0:
        empty = (np.zeros((0, 2), np.int64), np.zeros(0, np.int64))
        return empty + (np.zeros(0, np.int64),) if return_inverse else empty
    n = np.int64(max(u.max(), v.max())) + 1
    key = np.minimum(u, v) * n + np.maximum(u, v)
    if return_inverse:
        keys, inverse, counts = np.unique(key, return_inverse=True, return_counts=True)
    else:
        key = np.sort(key)  # (np.unique's extra work is measurable on dense meshes)
        first = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
        keys, counts = key[first], np.diff(np.r_[first, len(key)])
    edges = np.column_stack([keys // n, keys % n]).astype(np.int64)
    return (edges, counts, inverse) if return_inverse else (edges, counts)


def boundary_loops(boundary_edges: np.ndarray, n_vertices: int) -> list[np.ndarray]:
    """Ordered boundary loops (first vertex not repeated) from boundary edges ``(b, 2)`` oriented
    as in their face; an inconsistently oriented boundary is walked undirected.

    Raises
    ------
    InputError
        A boundary vertex on more than two boundary edges (the boundary pinches there).

    Examples
    --------
    >>> [loop.tolist() for loop in boundary_loops(np.array([[0, 1], [1, 2], [2, 0]]), 3)]
    [[0, 1, 2]]
    """
    be = np.asarray(boundary_edges, np.int64).reshape(-1, 2)
    if not len(be):
        return []
    n = int(n_vertices)
    deg = np.bincount(be.ravel(), minlength=n)
    if (deg > 2).any():
        raise InputError(f"vertex {int(np.flatnonzero(deg > 2)[0])} is on more than two boundary edges")
    succ = np.full(n, -1, dtype=np.int64)
    succ[be[:, 0]] = be[:, 1]
    if (succ[be[:, 0]] != be[:, 1]).any() or (np.bincount(be[:, 0], minlength=n) > 1).any():
        # faces inconsistently oriented: walk the undirected boundary graph instead
        return _loops_undirected(be, n)
    seen = np.zeros(n, bool)
    loops = []
    for start in be[:, 0]:  # O(boundary), once
        if seen[start]:
            continue
        loop = [start]
        seen[start] = True
        v = succ[start]
        while v != start:
            if v < 0 or seen[v]:
                return _loops_undirected(be, n)
            loop.append(v)
            seen[v] = True
            v = succ[v]
        loops.append(np.asarray(loop, dtype=np.int64))
    return loops


def _loops_undirected(be: np.ndarray, n: int) -> list[np.ndarray]:
    nbr = [[] for _ in range(n)]
    for a, b in be.tolist():
        nbr[a].append(b)
        nbr[b].append(a)
    seen = np.zeros(n, bool)
    loops = []
    for start in np.unique(be.ravel()).tolist():
        if seen[start]:
            continue
        loop, prev, v = [start], -1, start
        seen[start] = True
        while True:
            cand = [w for w in nbr[v] if w != prev]
            if not cand:
                break
            w = cand[0]
            if w == start or seen[w]:
                break
            loop.append(w)
            seen[w] = True
            prev, v = v, w
        loops.append(np.asarray(loop, dtype=np.int64))
    return loops


class Connectivity:
    """Half-edge connectivity of an oriented manifold polygon mesh, as arrays.

    Attributes
    ----------
    hu, hv : (H,) int
        Half-edge h runs from ``hu[h]`` to ``hv[h]``; it is corner h of the face list.
    hf, hnext, hprev, twin : (H,) int
        Its face, the next and previous half-edges of that face, and the opposite half-edge
        (-1 on the boundary).
    edge_of : (H,) int
        Undirected edge id of every half-edge.
    edges : (E, 2) int
        Edge endpoints, oriented as the edge's half-edge ``edge_he`` (the one with a face, or the
        smaller one of an interior edge).
    edge_he : (E,) int
    boundary_edge : (E,) bool
    valence : (V,) int
        Number of distinct neighbours.
    boundary_vertex : (V,) bool
    ring_he, ring_offsets
        The outgoing half-edges of vertex v, counter-clockwise, are
        ``ring_he[ring_offsets[v]:ring_offsets[v + 1]]``; for a boundary vertex the first one lies
        on the boundary (its twin is -1) and the last one's previous half-edge too.

    Raises
    ------
    InputError
        On a face with a repeated vertex or fewer than 3 vertices, an index out of range, an edge
        traversed twice in the same direction (non-manifold or inconsistently oriented faces), or
        a non-manifold vertex.
    """

    def __init__(self, n_vertices: int, faces: FaceList) -> None:
        self.n_vertices = n = int(n_vertices)
        self.faces = faces
        idx = faces.indices
        deg = faces.degrees()
        H = len(idx)
        if len(deg) and deg.min() < 3:
            raise InputError(f"face {int(np.argmin(deg))} has {int(deg.min())} vertices; a face needs at least 3")
        if H and (idx.min() < 0 or idx.max() >= n):
            raise InputError(f"a face names a vertex index outside 0..{n - 1}")
        self.hf = faces.face_of_corner()
        ar = np.arange(H)
        self.hnext = ar + 1
        self.hnext[faces.offsets[1:] - 1] = faces.offsets[:-1]
        self.hprev = ar - 1
        self.hprev[faces.offsets[:-1]] = faces.offsets[1:] - 1
        self.hu = idx
        self.hv = idx[self.hnext]
        if (self.hu == self.hv).any():
            f = int(self.hf[np.flatnonzero(self.hu == self.hv)[0]])
            raise InputError(f"face {f} repeats a vertex")
        key = self.hu * n + self.hv
        order = np.argsort(key, kind="stable")
        sk = key[order]
        dup = np.flatnonzero(sk[1:] == sk[:-1])
        if len(dup):
            h = int(order[dup[0]])
            raise InputError(
                f"edge {int(self.hu[h])}-{int(self.hv[h])} is traversed twice in the same direction "
                "(non-manifold, or faces oriented inconsistently)"
            )
        tkey = self.hv * n + self.hu
        pos = np.searchsorted(sk, tkey)
        pos_c = np.minimum(pos, max(H - 1, 0))
        found = (pos < H) & (sk[pos_c] == tkey) if H else np.zeros(0, bool)
        self.twin = np.where(found, order[pos_c], -1)
        canon = (self.twin < 0) | (ar < self.twin)
        self.edge_he = np.flatnonzero(canon)
        eid = np.full(H, -1, np.int64)
        eid[self.edge_he] = np.arange(len(self.edge_he))
        has_twin = self.twin >= 0
        eid[~canon] = eid[self.twin[~canon]]
        self.edge_of = eid
        self.edges = np.column_stack([self.hu[self.edge_he], self.hv[self.edge_he]])
        self.n_edges = len(self.edge_he)
        self.boundary_edge = self.twin[self.edge_he] < 0
        self.valence = np.bincount(self.edges.ravel(), minlength=n)
        self.boundary_vertex = np.zeros(n, bool)
        self.boundary_vertex[self.edges[self.boundary_edge].ravel()] = True
        self._rings(has_twin)

    # ------------------------------------------------------------------ vertex rings

    def _rings(self, has_twin: np.ndarray) -> None:
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        H, n = len(self.hu), self.n_vertices
        ar = np.arange(H)
        # rot(h) = twin(prev(h)): the next outgoing half-edge of hu[h], counter-clockwise
        succ = np.where(has_twin[self.hprev], self.twin[self.hprev], -1) if H else np.zeros(0, np.int64)
        self.rot = succ.copy()
        pred = np.full(H, -1, np.int64)
        m = succ >= 0
        pred[succ[m]] = ar[m]
        if H:
            g = coo_matrix((np.ones(int(m.sum())), (ar[m], succ[m])), shape=(H, H))
            _, label = connected_components(g, directed=True, connection="weak")
        else:
            label = np.zeros(0, np.int64)
        n_comp = int(label.max()) + 1 if H else 0
        by_label = np.argsort(label, kind="stable")
        first = by_label[np.searchsorted(label[by_label], np.arange(n_comp))]  # smallest h per fan
        # one fan (chain or cycle) per vertex, else the vertex is non-manifold
        fans = np.bincount(self.hu[first], minlength=n)
        if (fans > 1).any():
            v = int(np.flatnonzero(fans > 1)[0])
            raise InputError(f"vertex {v} is non-manifold: its faces form {int(fans[v])} separate fans")
        starts = pred < 0
        comp_open = np.zeros(n_comp, bool)
        comp_open[label[starts]] = True
        cyc = np.flatnonzero(~comp_open)
        succ = succ.copy()
        succ[pred[first[cyc]]] = -1  # cut every cycle before its smallest half-edge
        # list ranking (pointer jumping): distance of every half-edge to the end of its chain
        dist = (succ >= 0).astype(np.int64)
        jump = succ.copy()
        while True:
            live = np.flatnonzero(jump >= 0)
            if len(live) == 0:
                break
            nxt = jump[live]
            dist[live] += dist[nxt]
            jump[live] = jump[nxt]
        order = np.lexsort((-dist, self.hu))
        self.ring_he = order
        self.ring_offsets = np.concatenate([[0], np.cumsum(np.bincount(self.hu, minlength=n))])

    def ring(self, v: int) -> np.ndarray:
        """The outgoing half-edges of vertex v, counter-clockwise (boundary: from the boundary)."""
        return self.ring_he[self.ring_offsets[v] : self.ring_offsets[v + 1]]

    def ring_items(self):
        """Every ring slot as ``(vertex, local position, half-edge)`` arrays."""
        h = self.ring_he
        owner = self.hu[h]
        local = np.arange(len(h)) - self.ring_offsets[owner]
        return owner, local, h

    def boundary_ends(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For every boundary vertex (that has faces): ``(v, first boundary edge, last boundary
        edge)``; the first is the edge of the first ring half-edge, the last the edge of the half-
        edge before the last ring half-edge (both counter-clockwise around v)."""
        count = np.diff(self.ring_offsets)
        v = np.flatnonzero(self.boundary_vertex & (count > 0))
        h0 = self.ring_he[self.ring_offsets[v]]
        hl = self.ring_he[self.ring_offsets[v + 1] - 1]
        return v, self.edge_of[h0], self.edge_of[self.hprev[hl]]
