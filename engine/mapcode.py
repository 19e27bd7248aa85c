"""Canonical codes of oriented maps: certificates of coarse meshes without a graph tool.

A coarse mesh is an oriented map: its darts are the half-edges (those of the faces, and one
per boundary side, running along the boundary loop), with two permutations, ``next`` (the next
dart of the same face or boundary loop) and ``twin`` (the other half of the edge). Two meshes
are the same topology, up to relabelling and reflection, exactly when there is a bijection of
darts that keeps both permutations and every dart's colour, between one mesh and the other or
its mirror image (every face cycle reversed).

The canonical code of a start dart is the breadth-first numbering from it, following ``next``
before ``twin``: the code lists, dart by dart in that order, its colour and the numbers of its
``next`` and ``twin``. Two starts give equal codes exactly when a colour-keeping isomorphism
maps one onto the other. The mesh's code is the smallest over the starts of one class of darts
(the smallest class of a few rounds of colour refinement, a class that any isomorphism maps to
its counterpart), in both orientations. The starts that reach the smallest code are the
automorphisms: as many as the group's order, with the orientation they keep or reverse. A
certificate alone (``group=False``) codes fewer starts: two equal codes give a symmetry, and the
starts a symmetry maps onto a start already coded share its code (a grid: 3 of its 8 corners).

Each breadth-first numbering runs in C (``scipy.sparse.csgraph.breadth_first_order``, which
visits a node's neighbours in their stored order: the tests check it against a Python walk),
and the rest is numpy over dart arrays, so a 10,000-face mesh costs milliseconds per start.

Dart colours carry what the incidence-graph equivalence of `canonical` sees: the number of sides
of the dart's face (0 for a boundary side), the pole's place in a pseudo-quad (origin, end or
neither), and, on request, feature vertices. `map_code` returns None when the code does not
apply or would be slow: a mesh that is not connected, a vertex where two boundary loops touch,
a face that repeats a vertex, or a start class larger than ``max_starts`` (meshes of large
symmetry, such as closed grids). The caller then falls back to a graph tool; the reasons are
invariants of the topology, so isomorphic meshes always take the same path.

Examples
--------
>>> from topofind.engine.examples import grid, topology_0
>>> code = map_code(grid(3, 2))
>>> code.group_order, code.digest == map_code(grid(2, 3)).digest
(4, True)
>>> map_code(grid(3, 2)).digest == map_code(grid(6, 1)).digest
False
>>> map_code(topology_0()).group_order
8
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order

from .mesh import QuadMesh

__all__ = ["Darts", "MapCode", "darts", "mirror", "map_code", "refine", "MAX_STARTS"]

MAX_STARTS = 64  # starts of one orientation beyond which a graph tool is the faster


@dataclass(frozen=True)
class Darts:
    """The dart arrays of one orientation of a mesh (boundary darts after the face darts)."""

    origin: np.ndarray  # vertex index (into ``vertices``) each dart leaves from
    next: np.ndarray  # the next dart of its face or boundary loop
    twin: np.ndarray  # the dart of the other side of its edge
    colour: np.ndarray  # its colour (sides of its face, pole place, feature), small ints
    vertices: np.ndarray  # vertex keys


@dataclass(frozen=True)
class MapCode:
    """A mesh's canonical code, its automorphisms and a key-independent order of its vertices."""

    digest: str  # SHA-256 (hex) of the smallest code
    automorphisms: tuple[tuple[dict[int, int], bool], ...]  # (vertex map, orientation kept), identity left out
    group_order: int
    rank: dict[int, int]  # vertex key -> position of its first dart in the canonical numbering


def darts(mesh: QuadMesh, features: bool = False) -> Darts | None:
    """The darts of the mesh, or None if it is not a plain map.

    None for a face that repeats a vertex, an edge met twice in one direction, or a vertex where
    two boundary loops touch (the boundary's ``next`` would not be a function of the dart).
    """
    faces = mesh.face
    if not faces:
        return None
    cycles = list(faces.values())
    lengths = np.fromiter(map(len, cycles), dtype=np.int64, count=len(cycles))
    flat = np.fromiter(itertools.chain.from_iterable(cycles), dtype=np.int64, count=int(lengths.sum()))
    he = mesh.halfedge
    nv = len(he)
    if mesh._next_vertex == nv:  # keys 0..nv-1: they are their own ranks
        if not all(he.values()):
            return None  # a vertex on no face (an empty row)
        keys, src = np.arange(nv), flat
    else:
        keys, src = _ranks(flat)
        if len(keys) != nv:
            return None  # a vertex on no face
    n = len(flat)
    ends = np.cumsum(lengths)
    nxt = np.arange(1, n + 1)
    nxt[ends - 1] = ends - lengths  # the last dart of a face continues at its first
    dst = src[nxt]
    colour = np.where(lengths <= 4, lengths, 5)
    colour = np.repeat(colour, lengths)
    if mesh.face_pole:
        pole_of_face = np.fromiter((mesh.face_pole.get(f, -1) for f in faces), dtype=np.int64, count=len(cycles))
        pole = np.repeat(np.where(pole_of_face >= 0, np.searchsorted(keys, pole_of_face), -1), lengths)
        colour = np.where(pole >= 0, np.where(src == pole, 6, np.where(dst == pole, 7, 8)), colour)
    # twins of the face darts, by one sort of the undirected edges: a twin pair is a run of two
    # (opposite directions); the darts left alone are on the boundary
    low, high = np.minimum(src, dst), np.maximum(src, dst)
    order = np.argsort(low * nv + high, kind="stable")
    edge = (low * nv + high)[order]
    same = edge[1:] == edge[:-1]
    if n > 2 and np.any(same[1:] & same[:-1]):
        return None  # an edge met three times or more
    first = np.flatnonzero(same)
    a, b = order[first], order[first + 1]
    if np.any(src[a] == src[b]):
        return None  # an edge met twice in one direction
    twin = np.full(n, -1, dtype=np.int64)
    twin[a], twin[b] = b, a
    found = twin >= 0
    open_ = np.flatnonzero(~found)  # face dart u->v on the boundary: its boundary dart is v->u
    nb = len(open_)
    if nb:
        b_origin = dst[open_]
        by_origin = np.full(nv, -1, dtype=np.int64)
        by_origin[b_origin] = np.arange(nb)
        if np.count_nonzero(by_origin >= 0) != nb:
            return None  # two boundary loops touch at a vertex
        b_next = n + by_origin[src[open_]]  # the boundary dart v->u continues at u
        twin[open_] = n + np.arange(nb)
        src = np.concatenate([src, b_origin])
        nxt = np.concatenate([nxt, b_next])
        twin = np.concatenate([twin, open_])
        colour = np.concatenate([colour, np.zeros(nb, dtype=colour.dtype)])
    if features:
        feature = np.fromiter((bool(mesh.vertex[k].get("feature")) for k in keys.tolist()), dtype=bool, count=nv)
        colour = colour + 16 * feature[src]
    return Darts(src, nxt, twin, colour.astype(np.int64, copy=False), keys)


def mirror(d: Darts) -> Darts:
    """The darts of the mirror image (every face and boundary loop reversed), index for index.

    Dart i of the mirror is dart i run backwards: it leaves from where dart i ends, its ``next``
    is dart i's previous, its twin is the same, and a pole's place swaps origin and end.
    """
    previous = np.empty_like(d.next)
    previous[d.next] = np.arange(len(d.next))
    flags, colour = d.colour >> 4, _SWAP_POLE_PLACE[d.colour & 15]
    origin = d.origin[d.next]
    if flags.any():  # feature colours belong to the origin vertex
        feature = np.zeros(len(d.vertices), dtype=np.int64)
        feature[d.origin] = flags
        flags = feature[origin]
    return Darts(origin, previous, d.twin, colour + 16 * flags, d.vertices)


_SWAP_POLE_PLACE = np.array([0, 1, 2, 3, 4, 5, 7, 6, *range(8, 16)], dtype=np.int64)  # origin 6 <-> end 7


def _ranks(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(values, return_inverse=True)`` for non-negative integers; by a table instead of
    a sort when their range is small (vertex keys, refinement classes: the common case)."""
    top = int(values.max()) + 1 if len(values) else 0
    if top > 8 * len(values) + 64:
        return np.unique(values, return_inverse=True)
    present = np.zeros(top, dtype=bool)
    present[values] = True
    rank = np.cumsum(present) - 1
    return np.flatnonzero(present), rank[values]


def refine(d: Darts, rounds: int = 8) -> np.ndarray:
    """Colour classes of the darts after up to ``rounds`` rounds of refinement by next and twin.

    Each round gives every dart the rank of (its class, its next's class, its twin's class); the
    ranks depend on the topology only, so the classes correspond between isomorphic meshes.
    Stops early once a round splits no class, or when two rounds in a row leave the smallest class
    as large as it was: it is the start class, and more rounds cost more than they save.
    """
    _, c = _ranks(d.colour)
    classes = int(c.max()) + 1
    smallest, steady = len(c), 0
    for _ in range(rounds):
        k = classes
        if k ** 3 <= 8 * len(c) + 64:  # one table of the triples
            _, c2 = _ranks((c * k + c[d.next]) * k + c[d.twin])
        elif k ** 2 < 2 ** 62:  # two tables, (class, next's) then (that, twin's): the same ranks, no sort
            _, pair = _ranks(c * k + c[d.next])
            _, c2 = _ranks(pair * k + c[d.twin])
        else:  # pragma: no cover - beyond 2 billion classes
            _, c2 = np.unique(np.stack([c, c[d.next], c[d.twin]], axis=1), axis=0, return_inverse=True)
        c2 = c2.ravel()
        new = int(c2.max()) + 1
        c = c2
        if new == classes:
            break
        classes = new
        least = int(np.bincount(c).min())
        steady = steady + 1 if least == smallest else 0
        smallest = least
        if steady == 2:
            break
    return c


def _graph(d: Darts) -> csr_matrix:
    """The walk graph: dart i leads to ``next[i]`` first, then to the twin through a helper node.

    Dart i's helper node is ``n + i``, whose one neighbour is ``twin[i]``. Every dart's
    neighbours are then ``next`` (an index below n) before its helper (n or above), in the stored
    order and in index order alike, so the numbering does not depend on whether the traversal
    sorts neighbours.
    """
    n = len(d.next)
    helpers, indptr, data = _walk_frame(n)
    indices = np.empty(3 * n, dtype=np.int32)
    indices[0:2 * n:2] = d.next
    indices[1:2 * n:2] = helpers
    indices[2 * n:] = d.twin
    graph = csr_matrix((data, indices, indptr), shape=(2 * n, 2 * n))
    graph.has_sorted_indices = True
    return graph


@lru_cache(maxsize=2)
def _walk_frame(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What a walk graph of n darts has whatever the map: the helper nodes, the row starts, the
    weights (read only; the two orientations of a mesh, and meshes of one size, share them; two
    sizes kept, a few MB at most)."""
    frame = (n + np.arange(n, dtype=np.int32),
             np.concatenate([np.arange(0, 2 * n, 2), 2 * n + np.arange(n + 1)]).astype(np.int32),
             np.ones(3 * n))
    for a in frame:
        a.flags.writeable = False
    return frame


def _code(d: Darts, graph: csr_matrix, start: int) -> tuple[bytes, np.ndarray] | None:
    order = breadth_first_order(graph, start, directed=True, return_predecessors=False)
    n = len(d.next)
    order = order[order < n]
    if len(order) != n:
        return None  # not connected
    rank = np.empty(n, dtype=np.int32)
    rank[order] = np.arange(n, dtype=np.int32)
    code = np.empty((n, 3), dtype=">i4")
    code[:, 0] = d.colour[order]
    code[:, 1] = rank[d.next[order]]
    code[:, 2] = rank[d.twin[order]]
    return code.tobytes(), order


def map_code(mesh: QuadMesh, features: bool = False, group: bool = True, max_starts: int = MAX_STARTS,
             ranks: bool = True) -> MapCode | None:
    """The canonical code of the mesh as an oriented map, up to reflection; None if it does not apply.

    Parameters
    ----------
    mesh : QuadMesh
    features : bool
        Colour feature vertices too.
    group : bool
        Also list the automorphisms (vertex maps).
    max_starts : int
        Give up (None) when the start class of one orientation is larger: a graph tool is faster.
    ranks : bool
        Also rank the vertices (False: ``rank`` is empty; a certificate does not need it).
    """
    a = darts(mesh, features=features)
    if a is None:
        return None
    b = mirror(a)
    # refine the two orientations as one map, so that mirror darts share their classes
    n = len(a.next)
    union = Darts(np.concatenate([a.origin, b.origin]), np.concatenate([a.next, n + b.next]),
                  np.concatenate([a.twin, n + b.twin]), np.concatenate([a.colour, b.colour]), a.vertices)
    c = refine(union)
    counts = np.bincount(c)
    chosen = int(np.argmin(counts))  # the smallest class, the first of equal ones
    if counts[chosen] > 2 * max_starts:
        return None
    starts = np.flatnonzero(c == chosen)
    sides = [(a, _graph(a)), (b, _graph(b))] if group else _Sides(a, b)
    if group:
        codes = _every_code(sides, starts, n)
    else:
        codes = _least_codes(sides, starts, n)
    if codes is None:
        return None
    best = min(c for c, _, _ in codes)
    hits = [(o, order) for c, o, order in codes if c == best]
    o0, order0 = hits[0]
    d0 = sides[o0][0]
    keys = d0.vertices
    origin0 = d0.origin[order0]
    rank = {}
    if ranks:
        vertex, first_seen = np.unique(origin0, return_index=True)  # every vertex: the position of its first dart
        rank = dict(zip(keys[vertex].tolist(), first_seen.tolist()))
    automorphisms = []
    if group:
        for o, order in hits[1:]:
            image = np.empty(len(keys), dtype=np.int64)
            image[origin0] = sides[o][0].origin[order]
            automorphisms.append((dict(zip(keys.tolist(), keys[image].tolist())), o == o0))
    return MapCode(hashlib.sha256(best).hexdigest(), tuple(automorphisms), len(hits) if group else 1, rank)


class _Sides:
    """The two orientations' (darts, walk graph), each graph built on first use."""

    def __init__(self, a: Darts, b: Darts) -> None:
        self.darts, self.graphs = (a, b), [None, None]

    def __getitem__(self, o: int):
        if self.graphs[o] is None:
            self.graphs[o] = _graph(self.darts[o])
        return self.darts[o], self.graphs[o]


def _every_code(sides, starts: np.ndarray, n: int):
    """``(code, orientation, order)`` from every start (union numbering: orientation * n + dart)."""
    codes = []
    for s in starts.tolist():
        o, x = divmod(s, n)
        got = _code(sides[o][0], sides[o][1], x)
        if got is None:
            return None
        codes.append((got[0], o, got[1]))
    return codes


def _least_codes(sides, starts: np.ndarray, n: int):
    """`_every_code` without the starts that a symmetry found on the way maps onto a start done.

    Two starts with the same code give a symmetry of the map (dart ``order0[i]`` to ``order[i]``,
    in both orientations at once: a dart map that keeps or swaps the orientations does so on the
    mirror too), and a symmetry maps the start class onto itself. Starts so shown to be images of
    a start already coded have its code: the smallest code is the one of `_every_code`, from as
    many starts as the symmetry group has orbits on the class, plus one per generator (a grid: 3
    of its 8 corner darts). Only the smallest code and one start reaching it are returned.
    """
    root = {s: s for s in starts.tolist()}
    done = set()  # roots of the classes of starts with a known code

    def find(x):
        while root[x] != x:
            root[x] = root[root[x]]
            x = root[x]
        return x

    best = None
    for s in list(root):
        if find(s) in done:
            continue
        o, x = divmod(s, n)
        got = _code(sides[o][0], sides[o][1], x)
        if got is None:
            return None
        code, order = got
        if best is None or code < best[0]:
            best = (code, o, order)
            position = np.empty(n, dtype=np.int64)  # dart -> its place in the best start's order
            position[order] = np.arange(n)
        elif code == best[0]:
            o0 = best[1]
            for t in list(root):  # t's image: the dart at t's place in this start's order
                ot, y = divmod(t, n)
                u = (o if ot == o0 else 1 - o) * n + int(order[position[y]])
                if u in root:
                    rt, ru = find(t), find(u)
                    if rt != ru:
                        root[rt] = ru
                        if rt in done:
                            done.discard(rt)
                            done.add(ru)
        done.add(find(s))
    return [best]
