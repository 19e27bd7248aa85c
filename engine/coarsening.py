"""Coarsening: recover the coarse quad mesh of a dense quad mesh (the inverse of densification).

The dense mesh is cut along its *decomposition polyedges*: every boundary edge, and the straight
chains of edges that leave every singular vertex (interior valence not 4, boundary valence not 3,
a pole) in every direction, until they meet another singular vertex or the boundary. A boundary
loop that the chains split in fewer than three places gets extra chains from its vertices
(compas_quad's rule: none split: at 0, n/3 and 2n/3; one split at i: i - 2n/3 and i - n/3; two:
the middle of the longer arc), so that every patch has corners.

* The coarse vertices are the chain ends (singular vertices and where chains meet the boundary
  or each other); they **keep their dense keys**.
* Every patch of dense faces bounded by the chains becomes a coarse face: a quad with four
  corners, or a pseudo-quad with three when a pole is one of them.
* The density of each coarse strip is the number of dense edges along its rungs (all rungs of a
  strip must agree); it is recorded in ``mesh.attributes["strip_densities"]`` as ``{"u-v": n}``
  for one rung u-v of each strip, so `topofind densify` with those densities gives back the same
  dense topology.

Dense poles follow the pseudo-quad convention: triangles with their pole. A densified
pseudo-quad is a fan of triangles at its pole, and the edges between them are inside it, as its
degenerate side (p, p) is: chains leave a pole only along the sides of its fans (edges with a quad
or another pole's triangle beside them), and along an edge inside a fan only when the straight
line from the pole first meets the other chains at a corner (the fan then holds two
pseudo-quads); a fan all round its pole is split in three places at least, as a boundary loop.
So the coarse mesh is the minimal one, whatever the density (a pole with every edge a chain would
give one pseudo-quad per dense triangle).

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.dense.densify import densify
>>> dense = densify(topology_0(), density=3)
>>> coarse = coarsen_faces(dense.vertices, dense.quads, dense.triangles, dense.triangle_pole)
>>> coarse.number_of_vertices(), coarse.number_of_edges(), coarse.number_of_faces()
(20, 32, 12)
>>> sorted(set(coarse.attributes["strip_densities"].values()))
[3]
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from topofind.errors import InputError

from .mesh import QuadMesh

__all__ = ["CoarseningError", "coarsen_faces"]


class CoarseningError(InputError):
    """The dense mesh cannot be coarsened (not all quads or pseudo-quads, a patch without four corners, ...)."""


class _Dense:
    """Half-edge arrays of a dense mesh of quads and pole triangles (built with numpy)."""

    def __init__(self, n_vertices, quads, triangles):
        quads = np.asarray(quads, np.int64).reshape(-1, 4)
        triangles = np.asarray(triangles, np.int64).reshape(-1, 3)
        sizes = np.concatenate([np.full(len(quads), 4), np.full(len(triangles), 3)])
        offsets = np.concatenate([[0], np.cumsum(sizes)])
        tail = np.concatenate([quads.ravel(), triangles.ravel()])
        face = np.repeat(np.arange(len(sizes)), sizes)
        local = np.arange(len(tail)) - offsets[face]
        nxt = offsets[face] + (local + 1) % sizes[face]
        head = tail[nxt]
        self.n = n_vertices
        self.tail, self.head, self.face, self.next = tail, head, face, nxt
        self.prev = np.empty_like(nxt)
        self.prev[nxt] = np.arange(len(nxt))
        key = tail * n_vertices + head
        order = np.argsort(key)
        skey = key[order]
        if np.any(skey[1:] == skey[:-1]):
            i = order[np.nonzero(skey[1:] == skey[:-1])[0][0]]
            raise CoarseningError(f"the dense mesh is not manifold: edge {tail[i]}-{head[i]} has two faces on one side")
        rkey = head * n_vertices + tail
        pos = np.searchsorted(skey, rkey)
        pos = np.minimum(pos, len(skey) - 1)
        found = skey[pos] == rkey
        self.twin = np.where(found, order[pos], -1)
        self.n_faces = len(sizes)
        self.sizes = sizes
        # one outgoing half-edge per vertex, and valences (distinct neighbours)
        boundary_he = self.twin < 0
        # distinct neighbours: the half-edges leaving v, plus the boundary half-edges reaching it
        self.valence = np.bincount(tail, minlength=n_vertices) + np.bincount(head[boundary_he], minlength=n_vertices)
        self.boundary = np.zeros(n_vertices, bool)
        self.boundary[tail[boundary_he]] = True
        self.boundary[head[boundary_he]] = True
        self.used = np.zeros(n_vertices, bool)
        self.used[tail] = True
        # the boundary successor of a vertex: the boundary half-edge leaving it, reversed (the
        # exterior walk); out_boundary[v] = the half-edge v -> w whose twin is missing, as b -> a
        self.bnext = np.full(n_vertices, -1, np.int64)
        bh = np.nonzero(boundary_he)[0]
        # the exterior loop runs head -> tail of each boundary half-edge
        self.bnext[head[bh]] = tail[bh]
        self.bhe = np.full(n_vertices, -1, np.int64)
        self.bhe[tail[bh]] = bh
        self.out = np.full(n_vertices, -1, np.int64)
        self.out[tail] = np.arange(len(tail))


def _half_edge(d: _Dense, u: int, v: int, lookup: dict) -> int:
    return lookup[(u, v)]


def coarsen_faces(vertices, quads, triangles=(), triangle_pole=()) -> QuadMesh:
    """The coarse quad mesh of a dense mesh given as arrays (see the module docstring).

    Parameters
    ----------
    vertices : array (V, 3)
    quads : array (Q, 4) of vertex indices, counter-clockwise
    triangles : array (T, 3), optional
        Pole triangles; ``triangle_pole[i]`` is the pole of triangle i (a vertex of it).

    Raises
    ------
    CoarseningError
        If a triangle has no pole, the mesh is not manifold, or a patch does not have four
        corners (three with a pole).
    """
    vertices = np.asarray(vertices, float).reshape(-1, 3)
    quads = np.asarray(quads, np.int64).reshape(-1, 4)
    triangles = np.asarray(triangles, np.int64).reshape(-1, 3)
    triangle_pole = np.asarray(triangle_pole, np.int64).reshape(-1)
    if len(triangles) != len(triangle_pole) or (len(triangles) and np.any(np.all(triangles != triangle_pole[:, None], axis=1))):
        bad = next((i for i in range(len(triangles)) if i >= len(triangle_pole) or triangle_pole[i] not in triangles[i]), 0)
        raise CoarseningError(
            f"dense face {len(quads) + bad} is a triangle without a pole: a dense mesh to coarsen has "
            f"quads and pseudo-quads (triangles at a pole) only"
        )
    if len(quads) + len(triangles) == 0:
        raise CoarseningError("the dense mesh has no faces")
    d = _Dense(len(vertices), quads, triangles)
    poles = set(int(p) for p in np.unique(triangle_pole)) if len(triangle_pole) else set()
    cut = _decomposition(d, poles, np.concatenate([np.full(len(quads), -1), triangle_pole]))
    return _build(d, vertices, cut, poles, triangle_pole, len(quads))


def _singular_mask(d: _Dense, poles) -> np.ndarray:
    """Singular dense vertices: interior valence not 4, boundary valence not 3, and the poles."""
    mask = d.valence != np.where(d.boundary, 3, 4)
    if poles:
        mask[np.fromiter(poles, np.int64)] = True
    return mask & d.used


def _opposite(d: _Dense, h: int) -> int:
    """At the head v of half-edge h = u -> v (v interior and 4-valent): the half-edge v -> x
    straight on (two faces round v)."""
    t = d.twin[d.next[h]]  # w -> v
    return d.next[t]  # v -> x


def _trace(d: _Dense, h: int, stop, cut: np.ndarray) -> None:
    """Mark the chain of edges from half-edge h straight on until a stop vertex or the boundary."""
    seen = 0
    limit = len(d.tail)
    while True:
        cut[h] = True
        if d.twin[h] >= 0:
            cut[d.twin[h]] = True
        v = d.head[h]
        if stop(v) or d.boundary[v]:
            return
        h = _opposite(d, h)
        if cut[h]:
            return
        seen += 1
        if seen > limit:  # pragma: no cover - only on a corrupted mesh
            return


def _decomposition(d: _Dense, poles, face_pole) -> np.ndarray:
    cut = d.twin < 0  # every boundary half-edge
    singular = _singular_mask(d, poles)
    stop = lambda v: singular[v]  # noqa: E731
    # in_fan[h]: h leaves a pole between two of that pole's own triangles
    pole_of = face_pole[d.face]
    in_fan = (pole_of == d.tail) & (d.twin >= 0) & (pole_of[np.maximum(d.twin, 0)] == d.tail)
    # chains leave every singular vertex along every edge that is not a boundary edge; a pole only
    # along the sides of its pseudo-quads (an edge between two of its triangles is inside one, as
    # the degenerate side (p, p) of a pseudo-quad is: the pseudo-quad convention), see _pole_fans
    for h in np.nonzero(singular[d.tail])[0]:
        if d.twin[h] >= 0 and not cut[h] and not in_fan[h]:
            _trace(d, int(h), stop, cut)
    # boundary loops split in fewer than three places get extra chains
    for _ in range(3):
        loops = _boundary_loops(d)
        added = False
        for loop in loops:
            marks = [i for i, v in enumerate(loop) if singular[v] or _has_inner_cut(d, v, cut)]
            added |= _split_loop(d, loop, marks, lambda v: _inner_edge(d, v), stop, cut)
        if not added:
            break
    if poles:
        _pole_fans(d, poles, singular, stop, cut, in_fan)
    return cut


def _split_loop(d: _Dense, items, marks, edge_at, stop, cut) -> bool:
    """compas_quad's rule for a loop split in fewer than three places (none: at 0, n/3 and 2n/3;
    one at i: i - 2n/3 and i - n/3; two: the middle of the longer arc): trace chains there."""
    n = len(items)
    if len(marks) >= 3:
        return False
    if not marks:
        starts = [0, n // 3, 2 * n // 3]
    elif len(marks) == 1:
        i = marks[0]
        starts = [(i - 2 * n // 3) % n, (i - n // 3) % n]
    else:
        a, b = marks
        arc1, arc2 = (b - a) % n, (a - b) % n
        starts = [(a + arc1 // 2) % n] if arc1 >= arc2 else [(b + arc2 // 2) % n]
    added = False
    for s in starts:
        h = edge_at(items[s])
        if h is not None and not cut[h]:
            _trace(d, h, stop, cut)
            added = True
    return added


def _cut_degree(d: _Dense, v: int, cut) -> int:
    """The number of chain and boundary edges at v (the boundary edge arriving at v included)."""
    return sum(1 for h in _outgoing(d, v) if cut[h]) + int(d.boundary[v])


def _pole_fans(d: _Dense, poles, singular, stop, cut, in_fan) -> None:
    """Split the triangle fans of the poles only where the coarse mesh needs it.

    An edge between two triangles of a pole is a chain only if the straight line along it from
    the pole first meets the other chains at a corner (a singular vertex, or where chains meet):
    then the triangles on either side belong to two pseudo-quads. Repeated until nothing changes
    (each chain may make new corners). A fan of triangles all round its pole (a full pole) is
    then split in at least three places, as a boundary loop is.
    """
    for _ in range(len(d.tail)):
        added = False
        for p in sorted(poles):
            for h in _outgoing(d, p):
                if not cut[h] and in_fan[h] and _meets_a_corner(d, h, singular, cut):
                    _trace(d, h, stop, cut)
                    added = True
        if not added:
            break
    for p in sorted(poles):
        fan = _outgoing(d, p)
        if all(in_fan[h] for h in fan):
            marks = [i for i, h in enumerate(fan) if cut[h]]
            _split_loop(d, fan, marks, lambda h: h, stop, cut)


def _meets_a_corner(d: _Dense, h: int, singular, cut) -> bool:
    """Whether the straight line from half-edge h (leaving a pole) first meets a chain, the
    boundary or a singular vertex at a corner of the patch it runs in."""
    for _ in range(len(d.tail)):
        v = int(d.head[h])
        degree = _cut_degree(d, v, cut)
        if singular[v] or d.boundary[v] or degree:
            return bool(singular[v]) or degree not in (0, 2)
        h = _opposite(d, h)
    return False  # pragma: no cover - a straight line that never ends: only on a corrupted mesh


def _boundary_loops(d: _Dense) -> list[list[int]]:
    loops, seen = [], set()
    for v in np.nonzero(d.bnext >= 0)[0]:
        v = int(v)
        if v in seen:
            continue
        loop = [v]
        seen.add(v)
        w = int(d.bnext[v])
        while w != v and w not in seen:
            loop.append(w)
            seen.add(w)
            w = int(d.bnext[w])
        loops.append(loop)
    return loops


def _outgoing(d: _Dense, v: int) -> list[int]:
    """The half-edges leaving v, in rotation order (from the boundary one if any)."""
    start = d.bhe[v] if d.bhe[v] >= 0 else d.out[v]
    out = [int(start)]
    h = int(start)
    while True:
        t = d.twin[d.prev[h]]  # the previous half-edge into v, reversed: the next one leaving v
        if t < 0:
            break
        h = int(t)
        if h == start:
            break
        out.append(h)
    return out


def _has_inner_cut(d: _Dense, v: int, cut) -> bool:
    return any(cut[h] and d.twin[h] >= 0 for h in _outgoing(d, v))


def _inner_edge(d: _Dense, v: int) -> int | None:
    inner = [h for h in _outgoing(d, v) if d.twin[h] >= 0]
    return inner[len(inner) // 2] if inner else None


def _build(d: _Dense, vertices, cut, poles, triangle_pole, n_quads) -> QuadMesh:
    # patches: faces joined across half-edges that are not cut
    keep = (~cut) & (d.twin >= 0)
    a, b = d.face[keep], d.face[d.twin[keep]]
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(d.n_faces, d.n_faces))
    n_patches, label = connected_components(graph, directed=False)
    # coarse vertices: decomposition degree != 2, singular, or poles
    cut_und = cut & ((d.twin < 0) | (np.arange(len(cut)) < np.maximum(d.twin, 0)) | (d.twin < 0))
    ends = np.concatenate([d.tail[cut_und], d.head[cut_und]])
    degree = np.bincount(ends, minlength=d.n)
    singular = _singular_mask(d, poles)
    corner = (degree > 0) & ((degree != 2) | singular)
    # each patch's boundary: its cut half-edges form loops; walk the one through its first corner
    patch_he: dict[int, list[int]] = {}
    for h in np.nonzero(cut)[0]:
        patch_he.setdefault(int(label[d.face[h]]), []).append(int(h))
    coarse = QuadMesh()
    coarse_vertices = sorted(int(v) for v in np.nonzero(corner)[0])
    for v in coarse_vertices:
        coarse.add_vertex(vertices[v], key=v)
    edge_len: dict[frozenset, int] = {}
    pole_faces = {}
    for p in range(n_patches):
        hs = patch_he.get(p)
        if not hs:
            raise CoarseningError("the dense mesh has a closed patch without boundary (a closed surface)")
        succ = {}
        for h in hs:
            succ[int(d.tail[h])] = h
        start = next((int(d.tail[h]) for h in hs if corner[d.tail[h]]), None)
        if start is None:
            raise CoarseningError(f"a patch of {int(np.sum(label == p))} dense faces has no corner (a closed strip with no chain across it)")
        cycle, lengths, count = [start], [], 0
        v = start
        steps = 0
        while True:
            h = succ.get(v)
            if h is None:
                raise CoarseningError(f"the patch through dense vertex {start} is not bounded by one loop")
            v = int(d.head[h])
            count += 1
            steps += 1
            if corner[v]:
                lengths.append(count)
                count = 0
                if v == start:
                    break
                cycle.append(v)
            if steps > len(d.tail):  # pragma: no cover
                raise CoarseningError("a patch boundary does not close")
        faces_in = np.nonzero(label == p)[0]
        tri = faces_in[faces_in >= n_quads] - n_quads
        has_tri = len(tri) > 0
        patch_poles = [c for c in cycle if c in set(int(x) for x in np.unique(triangle_pole[tri]))] if has_tri else []
        if len(cycle) == 4 and not has_tri:
            f = coarse.add_face(cycle)
        elif len(cycle) == 3 and has_tri and len(patch_poles) == 1:
            f = coarse.add_face(cycle, pole=patch_poles[0])
            pole_faces[f] = patch_poles[0]
        else:
            raise CoarseningError(
                f"the patch of {len(faces_in)} dense faces with corners {cycle} is not a quad or a pseudo-quad "
                f"({len(cycle)} corners): the dense mesh is not a structured quad mesh"
            )
        for i, n in enumerate(lengths):
            edge_len[frozenset((cycle[i], cycle[(i + 1) % len(cycle)]))] = n
    coarse.attributes["strip_densities"] = _densities(coarse, edge_len)
    return coarse


def _densities(coarse: QuadMesh, edge_len) -> dict[str, int]:
    from .strips import collect_strips

    out = {}
    for s in collect_strips(coarse):
        rungs = [r for r in s.rungs if r[0] != r[1]]
        values = {edge_len[frozenset(r)] for r in rungs}
        if len(values) != 1:
            raise CoarseningError(
                f"the rungs of the coarse strip through {rungs[0][0]}-{rungs[0][1]} have different dense lengths "
                f"{sorted(values)}: the dense mesh is not a densified coarse mesh"
            )
        u, v = min(tuple(sorted(r)) for r in rungs)
        out[f"{u}-{v}"] = values.pop()
    return out
