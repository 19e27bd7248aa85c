"""Polygon meshes as arrays: a compressed face list and its half-edge connectivity.

`FaceList` stores faces of any degree in compressed form (``indices`` and ``offsets``: face i is
``indices[offsets[i]:offsets[i + 1]]``); it behaves like a read-only list of integer arrays.
`Connectivity` derives, with array operations only, the half-edges (one per face corner: corner
k of the flat list is the half-edge from ``indices[k]`` to the next corner of its face), their
twins, the undirected edges, the boundary, the valences and, for every vertex, its outgoing
half-edges in counter-clockwise order (found by list ranking, without a loop over vertices).

Examples
--------
>>> faces = FaceList.from_lists([[0, 1, 4, 3], [1, 2, 5, 4]])
>>> len(faces), faces[1].tolist(), faces.degrees().tolist()
(2, [1, 2, 5, 4], [4, 4])
>>> c = Connectivity(6, faces)
>>> c.n_edges, c.valence.tolist(), bool(c.boundary_vertex.all())
(7, [2, 3, 2, 2, 3, 2], True)
>>> [int(c.hv[h]) for h in c.ring(4)]  # counter-clockwise around vertex 4, from the boundary
[3, 1]
"""

from __future__ import annotations

from typing import Iterator, Sequence

import numpy as np

from topofind.errors import InputError

__all__ = ["FaceList", "Connectivity", "centroids"]


class FaceList:
    """Faces of any degree in compressed form; ``faces[i]`` is an int array.

    Parameters
    ----------
    indices : (H,) int array
        The vertex indices of all faces, one face after the other.
    offsets : (F + 1,) int array
        Face i is ``indices[offsets[i]:offsets[i + 1]]``; ``offsets[0] == 0``.
    """

    __slots__ = ("indices", "offsets")

    def __init__(self, indices, offsets) -> None:
        self.indices = np.ascontiguousarray(indices, dtype=np.int64).reshape(-1)
        self.offsets = np.ascontiguousarray(offsets, dtype=np.int64).reshape(-1)
        if len(self.offsets) == 0 or self.offsets[0] != 0 or self.offsets[-1] != len(self.indices):
            raise ValueError("offsets must start at 0 and end at len(indices)")
        if (np.diff(self.offsets) < 0).any():
            raise ValueError("offsets must not decrease")

    @classmethod
    def from_lists(cls, faces: Sequence[Sequence[int]]) -> "FaceList":
        """From a list of vertex lists (or a 2-D array of equal-degree faces)."""
        if isinstance(faces, FaceList):
            return faces
        if hasattr(faces, "indices") and hasattr(faces, "offsets"):
            return cls(faces.indices, faces.offsets)
        if isinstance(faces, np.ndarray) and faces.ndim == 2:
            f = faces.astype(np.int64)
            return cls(f.ravel(), np.arange(len(f) + 1) * f.shape[1])
        sizes = np.fromiter((len(f) for f in faces), np.int64, count=len(faces))
        flat = np.fromiter((int(v) for f in faces for v in f), np.int64, count=int(sizes.sum()))
        return cls(flat, np.concatenate([[0], np.cumsum(sizes)]))

    @classmethod
    def from_blocks(cls, *blocks: np.ndarray) -> "FaceList":
        """Concatenate 2-D arrays of faces (one degree per block), in order."""
        blocks = [np.asarray(b, np.int64) for b in blocks if len(b)]
        if not blocks:
            return cls(np.zeros(0, np.int64), np.zeros(1, np.int64))
        sizes = np.concatenate([np.full(len(b), b.shape[1], np.int64) for b in blocks])
        return cls(np.concatenate([b.ravel() for b in blocks]), np.concatenate([[0], np.cumsum(sizes)]))

    @classmethod
    def from_items(cls, owner: np.ndarray, position: np.ndarray, value: np.ndarray, n_owners: int, min_degree: int = 3):
        """Faces assembled from scattered items: face ``o`` lists the values of the items with
        ``owner == o``, sorted by ``position``. Owners with fewer than ``min_degree`` items are
        dropped. Returns ``(faces, owners kept)``."""
        order = np.lexsort((position, owner))
        owner, value = owner[order], value[order]
        count = np.bincount(owner, minlength=n_owners)
        keep = count >= min_degree
        mask = keep[owner]
        kept = np.flatnonzero(keep)
        return cls(value[mask], np.concatenate([[0], np.cumsum(count[kept])])), kept

    def __len__(self) -> int:
        return len(self.offsets) - 1

    def __getitem__(self, i: int) -> np.ndarray:
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError(i)
        return self.indices[self.offsets[i] : self.offsets[i + 1]]

    def __iter__(self) -> Iterator[np.ndarray]:
        for i in range(len(self)):
            yield self.indices[self.offsets[i] : self.offsets[i + 1]]

    def __eq__(self, other) -> bool:
        if not (hasattr(other, "indices") and hasattr(other, "offsets")):
            return NotImplemented
        return np.array_equal(self.indices, other.indices) and np.array_equal(self.offsets, other.offsets)

    def degrees(self) -> np.ndarray:
        return np.diff(self.offsets)

    def face_of_corner(self) -> np.ndarray:
        """The face of every entry of ``indices``."""
        return np.repeat(np.arange(len(self)), self.degrees())

    def tolist(self) -> list[list[int]]:
        flat = self.indices.tolist()
        o = self.offsets.tolist()
        return [flat[o[i] : o[i + 1]] for i in range(len(o) - 1)]

    def __repr__(self) -> str:
        return f"<FaceList {len(self)} faces, degrees {sorted(set(self.degrees().tolist()))}>"


def centroids(vertices: np.ndarray, faces: FaceList) -> np.ndarray:
    """The mean of every face's vertices, (F, 3)."""
    if len(faces) == 0:
        return np.zeros((0, vertices.shape[1]))
    sums = np.add.reduceat(vertices[faces.indices], faces.offsets[:-1], axis=0)
    return sums / faces.degrees()[:, None]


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
