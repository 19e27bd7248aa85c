"""The topological skeleton of a trimmed Delaunay triangulation, phase by phase (docs/algorithms.md §4.3-4.4, §4.6).

`build_skeleton` runs six phases, each a function from one value to the next, so that each can
be tested (and drawn) on its own:

1. `classify` (`Triangulation` -> `ClusterGraph`): adjacent triangles co-circular within a
   tolerance are merged into one *cluster* (one Voronoi vertex, whatever diagonal Qhull picked);
   the *exits* are the directed interior edges between clusters. A cluster's degree is its number
   of exits: >= 3 a singular node S, 1 a corner face C, 2 a piece of a branch.
2. `trace_branches` (`ClusterGraph` -> list of `Branch`): branches between node clusters, walked
   by vectorised pointer jumping over the directed exits.
3. `prune` (branches -> `Growth`): in a component with an S node only the S-S branches are kept;
   in one without, the loops and C-C branches.
4. `guard_flips` (`Growth` -> `Growth`): *rungs* (a chain cluster promoted to a node) on kept
   branches that turn above the flip limit, on loops, on S-less C-C branches (a lens) and on
   parallel S-S branches.
5. `graft` (`Growth` -> `Growth`): each S node and rung is linked to its B points, each C face
   gives its C point; a lone cluster without exits (a disc) gets a tripod.
6. `guard_boundary` (`Growth` -> `Growth`): forced corners, unmarked kinks, curve ends, loops
   with fewer than three splits and the copies of split curve points get rungs too.
7. `close` (`Growth` -> `Skeleton`): the pass-2 branches between nodes (rungs included).

`Growth` is the one value the later phases refine: the kept exits, the rungs, grafts and splits.

Examples
--------
>>> from topofind.geometry.domain import Domain
>>> from topofind.geometry.sampling import sample_domain
>>> from topofind.geometry.triangulation import triangulate
>>> d = Domain.from_dict({"outer": [[0, 0], [6, 0], [6, 3], [0, 3]]})
>>> g = classify(triangulate(d, sample_domain(d, 0.5)))
>>> sorted(set(g.degree.tolist()))
[1, 2, 3]
>>> branches = trace_branches(g, g.degree != 2)
>>> sorted(b.kind for b in branches)
['S-C', 'S-C', 'S-C', 'S-C', 'S-S']
>>> growth = graft(guard_flips(prune(g, branches)))
>>> len(growth.s_nodes), len(growth.c_points), len(growth.b_points)
(2, 4, 6)
>>> sk = close(guard_boundary(growth))
>>> len(sk.graph_branches), sum(b.kept for b in sk.branches)
(1, 1)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from topofind.errors import InputError

from .triangulation import Triangulation

__all__ = [
    "FLIP_LIMIT", "KINK_LIMIT", "DecompositionError", "Branch", "ClusterGraph", "Growth", "Skeleton",
    "classify", "trace_branches", "prune", "guard_flips", "graft", "guard_boundary", "close", "build_skeleton",
]

FLIP_LIMIT = math.pi / 2
KINK_LIMIT = math.pi / 8


class DecompositionError(InputError):
    """The decomposition cannot produce a valid coarse quad mesh for this domain and spacing."""


# ====================================================================== values


@dataclass
class Branch:
    """A medial branch between two node clusters (or a closed loop of chain clusters)."""

    start: int  # start cluster
    end: int  # end cluster
    exits: np.ndarray  # directed exit ids, in order
    polyline: np.ndarray  # (k, 2) cluster centres from start to end
    kind: str  # "S-S", "S-C", "C-C", "loop"
    kept: bool
    turning: float
    length: float


@dataclass
class ClusterGraph:
    """Phase 1: the clusters of co-circular triangles and the directed exits between them.

    Exit h leaves cluster ``src[h]`` through edge ``ex_k[h]`` of triangle ``ex_t[h]`` into
    triangle ``ex_n[h]`` of cluster ``dst[h]``; ``twin[h]`` is the exit back.
    """

    tr: Triangulation
    comp: np.ndarray  # triangle -> cluster
    n_clusters: int
    centre: np.ndarray  # cluster -> (x, y)
    degree: np.ndarray  # cluster -> number of exits
    ex_t: np.ndarray  # exit -> triangle
    ex_k: np.ndarray  # exit -> local edge
    ex_n: np.ndarray  # exit -> neighbour triangle
    twin: np.ndarray
    src: np.ndarray
    dst: np.ndarray

    @cached_property
    def exit_lookup(self) -> dict:
        """(triangle, local edge) -> exit id."""
        return {(int(t), int(k)): h for h, (t, k) in enumerate(zip(self.ex_t.tolist(), self.ex_k.tolist()))}

    def successors(self, is_node: np.ndarray) -> np.ndarray:
        """The next exit along a branch after each exit (-1 when it enters a node)."""
        src, ncl = self.src, self.n_clusters
        order = np.argsort(src, kind="stable")
        first = np.full(ncl, -1, np.int64)
        second = np.full(ncl, -1, np.int64)
        starts = np.searchsorted(src[order], np.arange(ncl))
        two = self.degree == 2
        first[two] = order[starts[two]]
        second[two] = order[starts[two] + 1]
        X = self.dst
        s = np.where(first[X] == self.twin, second[X], first[X])
        return np.where(is_node[X], -1, s)


@dataclass
class Growth:
    """Phases 3-6: what is kept of the medial graph and how it reaches the boundary.

    Pruning makes it; the guards and grafting refine it in place (each phase returns it).
    """

    graph: ClusterGraph
    branches: list  # pass-1 branches
    kept_exit: np.ndarray  # exit -> on a kept branch
    rungs: dict = field(default_factory=dict)  # cluster -> exit id (grafts go to that edge's ends)
    reason: dict = field(default_factory=dict)  # cluster -> "flip" | "kink" | "boundary" | "lens" | ...
    notes: list = field(default_factory=list)
    polygons: dict = field(default_factory=dict)  # cluster -> (verts, edges (t, k))
    grafts: dict = field(default_factory=dict)  # cluster -> list of (polygon position, sample)
    splits: dict = field(default_factory=dict)  # sample -> set of reasons
    s_nodes: list = field(default_factory=list)
    c_points: list = field(default_factory=list)
    disc_node: int | None = None
    disc_grafts: list = field(default_factory=list)
    flip_limit: float = FLIP_LIMIT
    kink_limit: float = KINK_LIMIT
    _exit_branch: dict = field(default_factory=dict, repr=False)

    @property
    def b_points(self) -> list:
        return sorted({v for gl in self.grafts.values() for _, v in gl})

    # ---------------------------------------------------------------- kept exits and rungs

    def keep(self, exits: np.ndarray) -> None:
        self.kept_exit[exits] = True
        self.kept_exit[self.graph.twin[exits]] = True

    def interior(self, br: Branch):
        """(cluster, out exit, arc position, total length) of the chain clusters along a branch."""
        ex_ = br.exits
        dst = self.graph.dst
        if br.kind == "loop":
            cl = dst[ex_]
            outs = np.roll(ex_, -1)
        else:
            cl = dst[ex_[:-1]]
            outs = ex_[1:]
        seg = np.hypot(*np.diff(br.polyline, axis=0).T)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        arc = s[1 : 1 + len(cl)]
        return cl, outs, arc, s[-1]

    def add_rungs(self, br: Branch, fracs, why: str) -> list:
        """Rungs at the chain clusters nearest the given fractions of the branch's length."""
        cl, outs, arc, total = self.interior(br)
        if len(cl) == 0:
            return []
        chosen = []
        for f in fracs:
            j = int(np.argmin(np.abs(arc - f * total)))
            c = int(cl[j])
            if c in self.rungs or self.graph.degree[c] != 2:
                continue
            self.rungs[c] = int(outs[j])
            self.reason[c] = why
            chosen.append(j)
        return chosen

    # ---------------------------------------------------------------- cluster polygons, splits

    @cached_property
    def _members(self) -> tuple[np.ndarray, np.ndarray]:
        comp = self.graph.comp
        order = np.argsort(comp, kind="stable")
        return order, np.searchsorted(comp[order], np.arange(self.graph.n_clusters + 1))

    def polygon(self, c: int):
        """The boundary of cluster c: its vertices and edges (t, k), counter-clockwise."""
        if c in self.polygons:
            return self.polygons[c]
        g = self.graph
        tri, nbr, comp = g.tr.tri, g.tr.nbr, g.comp
        members_order, members_start = self._members
        tris = members_order[members_start[c] : members_start[c + 1]]
        nxt_of: dict[int, tuple[int, int, int]] = {}
        for t in tris.tolist():
            for k in range(3):
                o = nbr[t, k]
                if o < 0 or comp[o] != c:
                    a_, b_ = int(tri[t, (k + 1) % 3]), int(tri[t, (k + 2) % 3])
                    nxt_of[a_] = (b_, t, k)
        v0 = min(nxt_of)
        verts, edges = [v0], []
        v = v0
        while True:
            b_, t, k = nxt_of[v]
            edges.append((t, k))
            if b_ == v0:
                break
            verts.append(b_)
            v = b_
            if len(verts) > len(nxt_of):
                raise DecompositionError(f"cluster {c} is not a disc")
        if len(edges) != len(nxt_of):
            raise DecompositionError(f"cluster {c} has a hole (co-circular tolerance too large?)")
        self.polygons[c] = (verts, edges)
        return self.polygons[c]

    def exit_positions(self, c: int) -> list[tuple[int, int]]:
        verts, edges = self.polygon(c)
        lookup = self.graph.exit_lookup
        return [(j, lookup[e]) for j, e in enumerate(edges) if e in lookup]

    def split(self, v: int, why: str) -> None:
        self.splits.setdefault(int(v), set()).add(why)

    def rung_grafts(self, c: int) -> None:
        """Graft rung c to both ends of its exit edge."""
        g = self.graph
        h = self.rungs[c]
        verts, edges = self.polygon(c)
        j = edges.index((int(g.ex_t[h]), int(g.ex_k[h])))
        jn = (j + 1) % len(verts)
        self.grafts[c] = [(j, verts[j]), (jn, verts[jn])]
        for _, v in self.grafts[c]:
            self.split(v, "B")

    # ---------------------------------------------------------------- rungs through a sample

    @cached_property
    def _fans(self) -> tuple[np.ndarray, np.ndarray]:
        tri = self.graph.tr.tri
        vt_order = np.argsort(tri.ravel(), kind="stable")
        return vt_order, np.searchsorted(tri.ravel()[vt_order], np.arange(self.graph.tr.samples.n + 1))

    def fan(self, v: int) -> np.ndarray:
        """The kept triangles at sample v."""
        vt_order, vt_start = self._fans
        return vt_order[vt_start[v] : vt_start[v + 1]] // 3

    def fan_angle(self, v: int, tris: np.ndarray) -> np.ndarray:
        smp = self.graph.tr.samples
        xy = smp.xy
        cen = xy[self.graph.tr.tri[tris]].mean(axis=1) - xy[v]
        ang = np.arctan2(cen[:, 1], cen[:, 0])
        if smp.loop[v] >= 0:
            d0 = xy[smp.nxt[v]] - xy[v]
            ang = ang - math.atan2(d0[1], d0[0])
        return np.mod(ang, 2 * np.pi)

    def regrow(self, h: int, c: int) -> bool:
        """Keep the part of a pruned S-C branch from its S node to cluster c (through exit h)."""
        g = self.graph
        if not self._exit_branch:
            for bi, br in enumerate(self.branches):
                for e in br.exits.tolist():
                    self._exit_branch[e] = bi
                    self._exit_branch[int(g.twin[e])] = bi
        bi = self._exit_branch.get(h)
        if bi is None or self.branches[bi].kind != "S-C":
            return False
        br = self.branches[bi]
        ex_ = br.exits
        along = [int(g.src[ex_[0]])] + g.dst[ex_].tolist()
        if c not in along:
            return False
        j = along.index(c)
        part = ex_[:j] if g.degree[br.start] >= 3 else ex_[j:]
        if not len(part):
            return False
        self.keep(part)
        return True

    def rung_at(self, v: int, why: str, regrow_pruned: bool = False) -> bool:
        """Promote a chain cluster of v's fan, on a kept branch, to a rung through v.

        With ``regrow_pruned``, a chain cluster on a pruned S-C branch is taken when no kept one
        is at hand, and the branch is kept from its S node to the rung.
        """
        g = self.graph
        tri = g.tr.tri
        tris = self.fan(v)
        if not len(tris):
            return False
        order = np.argsort(self.fan_angle(v, tris))
        cands, pruned = [], []
        for t in tris[order].tolist():
            c = int(g.comp[t])
            if g.degree[c] != 2 or c in self.rungs:
                continue
            for k in range(3):
                h = g.exit_lookup.get((t, k))
                if h is None:
                    continue
                if v in (tri[t, (k + 1) % 3], tri[t, (k + 2) % 3]):
                    (cands if self.kept_exit[h] else pruned).append((c, h))
        if not cands and regrow_pruned:
            for c, h in pruned[len(pruned) // 2 :] + pruned[: len(pruned) // 2]:
                if self.regrow(h, c):
                    cands = [(c, h)]
                    break
        if not cands:
            return False
        c, h = cands[len(cands) // 2]
        self.rungs[c] = h
        self.reason[c] = why
        self.rung_grafts(c)
        return True


@dataclass
class Skeleton:
    """Everything between the triangulation and the coarse graph (arrays for drawing)."""

    tr: Triangulation
    comp: np.ndarray  # triangle -> cluster
    n_clusters: int
    centre: np.ndarray  # cluster -> (x, y)
    degree: np.ndarray  # cluster -> number of exits
    ex_t: np.ndarray  # exit -> triangle
    ex_k: np.ndarray  # exit -> local edge
    ex_n: np.ndarray  # exit -> neighbour triangle
    twin: np.ndarray
    src: np.ndarray
    dst: np.ndarray
    branches: list  # pass-1 branches (skeleton, before the guards)
    kept_exit: np.ndarray  # exit -> on a kept branch
    rungs: dict  # cluster -> exit id (grafts go to the endpoints of that exit's edge)
    rung_reason: dict  # cluster -> "flip" | "kink" | "boundary" | "lens" | "corner"
    graph_branches: list  # pass-2 kept branches (between nodes, rungs included)
    s_nodes: list  # clusters of degree >= 3
    c_points: list  # sample ids of C points
    disc_node: int | None = None
    disc_grafts: list = field(default_factory=list)
    polygons: dict = field(default_factory=dict)  # cluster -> (verts, edges (t, k))
    grafts: dict = field(default_factory=dict)  # cluster -> list of (polygon position, sample)
    splits: dict = field(default_factory=dict)  # sample -> set of reasons
    notes: list = field(default_factory=list)

    @property
    def b_points(self) -> list:
        return sorted({v for gl in self.grafts.values() for _, v in gl})


# ====================================================================== phase 1: classify


def classify(tr: Triangulation, cocircular_tol: float | None = None, node_merge: float = 0.25) -> ClusterGraph:
    """Clusters of co-circular adjacent triangles and the directed exits between them.

    Circumcentres closer than ``node_merge`` spacings merge too, between singular triangles only
    (one Voronoi vertex at this resolution: a short S-S branch collapses into one node).

    Raises
    ------
    DecompositionError
        On an empty triangulation.
    """
    smp = tr.samples
    xy = smp.xy
    tri, nbr, cc, rad = tr.tri, tr.nbr, tr.cc, tr.radius
    m = len(tri)
    if m == 0:
        raise DecompositionError("the triangulation is empty (is the domain degenerate?)")
    tol = 1e-2 * smp.spacing if cocircular_tol is None else float(cocircular_tol)
    t_all, k_all = np.nonzero(nbr >= 0)
    n_all = nbr[t_all, k_all]
    once = t_all < n_all
    ta, ka, na = t_all[once], k_all[once], n_all[once]
    kk = np.argmax(nbr[na] == ta[:, None], axis=1)
    qa = tri[ta, ka]
    qn = tri[na, kk]
    dev1 = np.abs(np.hypot(*(xy[qn] - cc[ta]).T) - rad[ta])
    dev2 = np.abs(np.hypot(*(xy[qa] - cc[na]).T) - rad[na])
    merge = np.maximum(dev1, dev2) <= tol
    singular = (nbr >= 0).all(axis=1)
    close_ = np.hypot(*(cc[ta] - cc[na]).T) <= node_merge * smp.spacing
    merge |= close_ & singular[ta] & singular[na]
    g = coo_matrix((np.ones(int(merge.sum())), (ta[merge], na[merge])), shape=(m, m))
    ncl, comp = connected_components(g, directed=False)
    comp = comp.astype(np.int64)
    cnt = np.bincount(comp, minlength=ncl)
    centre = np.column_stack([np.bincount(comp, cc[:, 0], ncl), np.bincount(comp, cc[:, 1], ncl)]) / cnt[:, None]
    # directed exits between clusters
    ex = comp[t_all] != comp[n_all]
    ex_t, ex_k, ex_n = t_all[ex], k_all[ex], n_all[ex]
    key = ex_t * m + ex_n
    tkey = ex_n * m + ex_t
    korder = np.argsort(key)
    twin = korder[np.searchsorted(key[korder], tkey)]
    src, dst = comp[ex_t], comp[ex_n]
    degree = np.bincount(src, minlength=ncl)
    return ClusterGraph(tr, comp, ncl, centre, degree, ex_t, ex_k, ex_n, twin, src, dst)


# ====================================================================== phase 2: branches


def _rank(succ: np.ndarray):
    """Pointer jumping: terminal and distance for each element of a set of chains."""
    H = len(succ)
    ar = np.arange(H)
    ptr = np.where(succ >= 0, succ, ar)
    d = (succ >= 0).astype(np.int64)
    for _ in range(max(1, int(math.ceil(math.log2(max(H, 2))))) + 1):
        d = d + d[ptr]
        ptr = ptr[ptr]
    return ptr, d


def _paths(succ: np.ndarray, twin: np.ndarray):
    """Split directed exits into maximal paths; cycles are broken at their smallest exit.

    Returns a list of (exit array in order, is_cycle), one per direction kept (the direction whose
    smallest exit is smaller than the smallest twin).
    """
    H = len(succ)
    if H == 0:
        return []
    ptr, d = _rank(succ)
    cyc = succ[ptr] >= 0
    succ2 = succ.copy()
    cyc_ids = np.zeros(H, bool)
    if cyc.any():
        mn = np.where(cyc, np.arange(H), H)
        p = np.where(cyc, succ, np.arange(H))
        for _ in range(max(1, int(math.ceil(math.log2(max(H, 2))))) + 1):
            mn = np.minimum(mn, mn[p])
            p = p[p]
        breaks = np.flatnonzero(cyc & (mn == np.arange(H)))
        succ2[breaks] = -1
        cyc_ids = cyc
        ptr, d = _rank(succ2)
    order = np.lexsort((-d, ptr))
    term = ptr[order]
    cuts = np.flatnonzero(np.diff(term)) + 1
    groups = np.split(order, cuts)
    out = []
    for g in groups:
        if g.min() < twin[g].min():
            out.append((g, bool(cyc_ids[g[0]])))
    return out


def _turning(poly: np.ndarray) -> tuple[float, float]:
    seg = np.diff(poly, axis=0)
    ln = np.hypot(seg[:, 0], seg[:, 1])
    seg = seg[ln > 1e-12 * max(1.0, float(ln.max(initial=0.0)))]
    if len(seg) < 2:
        return 0.0, float(ln.sum())
    ang = np.arctan2(seg[:, 1], seg[:, 0])
    dif = np.diff(ang)
    dif = (dif + np.pi) % (2 * np.pi) - np.pi
    return float(dif.sum()), float(ln.sum())


def trace_branches(g: ClusterGraph, is_node: np.ndarray) -> list[Branch]:
    """The branches between the clusters flagged ``is_node`` (closed loops where there is none).

    A branch's kind names its ends by degree, the higher first ("S-S", "S-C", "C-C"; "R" for a
    rung, a node of degree 2), or "loop". No branch is kept yet.
    """
    out = []
    degree, src, dst, centre = g.degree, g.src, g.dst, g.centre
    for exits, is_cyc in _paths(g.successors(is_node), g.twin):
        a = int(src[exits[0]])
        b = int(dst[exits[-1]])
        poly = np.vstack([centre[a][None, :], centre[dst[exits]]])
        turn, length = _turning(np.vstack([poly, poly[1:2]]) if is_cyc else poly)
        if is_cyc:
            kind = "loop"
        else:
            ends = sorted(("S" if degree[c] >= 3 else "C" if degree[c] == 1 else "R") for c in (a, b))
            kind = "-".join(ends[::-1]) if ends != ["C", "S"] else "S-C"
        out.append(Branch(a, b, exits, poly, kind, False, turn, length))
    return out


# ====================================================================== phase 3: prune


def prune(
    g: ClusterGraph, branches: list[Branch], flip_limit: float = FLIP_LIMIT, kink_limit: float = KINK_LIMIT
) -> Growth:
    """Keep the S-S branches of components with an S node, the loops and C-C branches of the others.

    Sets ``kept`` on the branches; the limits are stored for the guards.
    """
    H = len(g.ex_t)
    if H:
        gc = coo_matrix((np.ones(H), (g.src, g.dst)), shape=(g.n_clusters, g.n_clusters))
        _, ccomp = connected_components(gc, directed=False)
    else:
        ccomp = np.arange(g.n_clusters)
    has_s = np.zeros(ccomp.max() + 1, bool)
    has_s[ccomp[g.degree >= 3]] = True
    growth = Growth(g, branches, np.zeros(H, bool), flip_limit=flip_limit, kink_limit=kink_limit)
    for br in branches:
        if has_s[ccomp[br.start]]:
            br.kept = br.kind == "S-S"
        elif br.kind in ("loop", "C-C"):
            br.kept = True
        if br.kept:
            growth.keep(br.exits)
    return growth


# ====================================================================== phase 4: flip guard


def _lens(growth: Growth, br: Branch) -> None:
    """An S-less C-C branch: two rungs at its quarters, the branch kept between them only."""
    cl, outs, arc, total = growth.interior(br)
    if len(cl) < 2:
        raise DecompositionError("a medial branch without singularity is too short for the spacing")
    js = growth.add_rungs(br, (0.25, 0.75), "lens")
    if len(js) != 2:
        raise DecompositionError("cannot place the two lens rungs on a short medial branch")
    twin = growth.graph.twin
    growth.kept_exit[br.exits] = False
    growth.kept_exit[twin[br.exits]] = False
    lo, hi = sorted(js)
    # exits between the two rung clusters: those leaving cluster lo+... : exits[lo+1 .. hi]
    growth.keep(br.exits[lo + 1 : hi + 1])
    growth.notes.append("S-less medial branch: lens of 4 quads")


def _flip_fractions(br: Branch) -> list[float]:
    """Where the rungs of a flipped branch or a loop go, as fractions of its length."""
    if br.kind == "loop":
        # a closed loop: one rung per quarter turn, the first point kept (no +1: the loop's
        # first point already is one of the n evenly spaced points)
        n = max(int(math.floor(abs(br.turning) / (math.pi / 2) + 1e-6)), 3)
        return [i / n for i in range(n)]
    n = max(int(math.floor(abs(br.turning) / (math.pi / 2) + 1e-9)) + 1, 1)
    return [(i + 1) / (n + 1) for i in range(n)]


def guard_flips(growth: Growth) -> Growth:
    """Rungs on kept branches that turn too far, on loops, self-loops, lenses and parallel branches."""
    for br in growth.branches:
        if not br.kept:
            continue
        if br.kind == "C-C":
            _lens(growth, br)
            continue
        if abs(br.turning) > growth.flip_limit or (br.kind == "S-S" and br.start == br.end) or br.kind == "loop":
            growth.add_rungs(br, _flip_fractions(br), "flip")
    # parallel kept S-S branches between the same two nodes: a rung on each extra one
    seen_pairs: dict = {}
    for br in growth.branches:
        if br.kept and br.kind == "S-S" and br.start != br.end:
            pair = (min(br.start, br.end), max(br.start, br.end))
            if pair in seen_pairs and not any(int(c) in growth.rungs for c in growth.interior(br)[0]):
                growth.add_rungs(br, (0.5,), "flip")
            seen_pairs[pair] = True
    return growth


# ====================================================================== phase 5: graft


def _disc(growth: Growth) -> None:
    """A single cluster without exits (all samples co-circular): a tripod of 3 quads."""
    g = growth.graph
    zero = np.flatnonzero(g.degree == 0)
    if not len(zero):
        return
    if g.n_clusters != 1 or len(g.tr.samples.loops) != 1:
        raise DecompositionError("a part of the domain has no medial branch (disconnected triangulation)")
    c = int(zero[0])
    verts, edges = growth.polygon(c)
    mlen = len(verts)
    if mlen < 6:
        raise DecompositionError("the disc has too few samples; use a smaller spacing")
    gl = [(round(i * mlen / 3) % mlen, verts[round(i * mlen / 3) % mlen]) for i in range(3)]
    growth.grafts[c] = gl
    growth.disc_node = c
    for _, v in gl:
        growth.split(v, "B")
    for i in range(3):
        j = round((i + 0.5) * mlen / 3) % mlen
        growth.split(verts[j], "C")
        growth.disc_grafts.append(verts[j])
    growth.notes.append("disc: medial axis is one point; tripod of 3 quads")


def graft(growth: Growth) -> Growth:
    """Link every S node and rung to its B points, find the C points, and the disc's tripod.

    An S node's B points are the middle vertices of its polygon between consecutive exits; a C
    face's C point is the middle vertex of its polygon opposite its exit.
    """
    g = growth.graph
    smp = g.tr.samples
    growth.s_nodes = [int(c) for c in np.flatnonzero(g.degree >= 3)]
    for c in np.flatnonzero(g.degree == 1).tolist() + growth.s_nodes:
        verts, edges = growth.polygon(c)
        mlen = len(verts)
        pos = [j for j, _ in growth.exit_positions(c)]
        gl = []
        for i, p in enumerate(pos):
            q = pos[(i + 1) % len(pos)]
            length = (q - p) % mlen or mlen
            j = (p + 1 + (length - 1) // 2) % mlen
            gl.append((j, verts[j]))
        if g.degree[c] == 1:
            v = gl[0][1]
            growth.c_points.append(v)
            if smp.loop[v] >= 0:
                growth.split(v, "C")
        else:
            growth.grafts[c] = gl
            for _, v in gl:
                growth.split(v, "B")
    for c in list(growth.rungs):
        growth.rung_grafts(c)
    _disc(growth)
    return growth


# ====================================================================== phase 6: boundary guards


def _guard_corners_and_kinks(growth: Growth) -> None:
    """Forced corners (snapped point features) are splits; so are unmarked boundary kinks."""
    g = growth.graph
    smp = g.tr.samples
    xy = smp.xy
    for v in np.flatnonzero(smp.forced).tolist():
        if v not in growth.splits and not growth.rung_at(v, "corner"):
            raise DecompositionError(
                f"point {smp.feature[v]}: snapped onto the boundary but no medial branch reaches it"
            )
        growth.split(v, "forced")
    lp = np.flatnonzero(smp.loop >= 0)
    if not len(lp):
        return
    a = xy[lp] - xy[smp.prv[lp]]
    b = xy[smp.nxt[lp]] - xy[lp]
    theta = np.zeros(smp.n)
    theta[lp] = np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], (a * b).sum(1))
    at = np.abs(theta)
    rel = at[lp] - 0.5 * (at[smp.prv[lp]] + at[smp.nxt[lp]])
    for v in lp[rel > growth.kink_limit].tolist():
        if v in growth.splits:
            continue
        if np.any(g.degree[g.comp[growth.fan(v)]] >= 3):
            continue
        if growth.rung_at(v, "kink"):
            growth.notes.append(f"kink guard at loop {smp.loop[v]} ({xy[v, 0]:.4g}, {xy[v, 1]:.4g})")


def _guard_curve_ends(growth: Growth, twins: dict) -> None:
    """The ends of a curve feature and its touching points are coarse vertices."""
    smp = growth.graph.tr.samples
    for v in sorted(twins):
        if not (smp.curve_end[v] or smp.curve_t[v] == 0.0):
            continue
        if v not in growth.splits and not growth.rung_at(v, "curve", regrow_pruned=True):
            raise DecompositionError(f"curve {smp.curve[v]}: no medial branch reaches its end")
        growth.split(v, "curve")


def _wanted_splits(sp: list[int], nl: int) -> list[int]:
    """Loop positions to split so that a loop of ``nl`` samples split at ``sp`` gets 3 splits."""
    if len(sp) == 0:
        return [0, nl // 3, (2 * nl) // 3]
    if len(sp) == 1:
        return [(sp[0] - (2 * nl) // 3) % nl, (sp[0] - nl // 3) % nl]
    i, j = sp
    if (j - i) >= nl - (j - i):
        return [(i + (j - i) // 2) % nl]
    return [(j + (nl - (j - i)) // 2) % nl]


def _rung_near(growth: Growth, ids: np.ndarray, w: int) -> bool:
    """A boundary rung at loop position w, or the nearest free position within a sixth of the loop."""
    nl = len(ids)
    for off in range(0, max(1, nl // 6)):
        for cand in ((w + off) % nl, (w - off) % nl):
            v = int(ids[cand])
            if v in growth.splits:
                continue
            if growth.rung_at(v, "boundary"):
                return True
    return False


def _guard_collapsed(growth: Growth) -> None:
    """Every loop needs at least 3 splits (a slit 2: it is one coarse edge once welded)."""
    smp = growth.graph.tr.samples
    for _ in range(4 * len(smp.loops) + 4):
        changed = False
        for li, ids in enumerate(smp.loops):
            sp = sorted(int(np.searchsorted(ids, v)) for v in growth.splits if smp.loop[v] == li)
            if len(sp) >= 3 or (li >= smp.n_loops and len(sp) >= 2):
                continue
            for w in _wanted_splits(sp, len(ids)):
                if not _rung_near(growth, ids, w):
                    raise DecompositionError(f"loop {li}: fewer than 3 splits and no medial branch to graft from")
                changed = True
            growth.notes.append(f"collapsed-boundary guard on loop {li}")
        if not changed:
            break


def _guard_curve_twins(growth: Growth, twins: dict) -> None:
    """Both copies of a split curve point are split (they are welded back into one coarse
    vertex); the missing copy gets a rung from the branch along its side."""
    smp = growth.graph.tr.samples
    for _ in range(64):
        todo = [w for v in sorted(growth.splits) for w in twins.get(v, ()) if w not in growth.splits]
        if not todo:
            return
        for w in todo:
            if w in growth.splits:
                continue
            if not growth.rung_at(w, "curve", regrow_pruned=True):
                where = smp.xy[w]
                raise DecompositionError(
                    f"curve {smp.curve[w]}: no medial branch along its side near "
                    f"({where[0]:.4g}, {where[1]:.4g}) to mirror a split; try another spacing"
                )
            growth.split(w, "curve")
    raise DecompositionError("curve features: the splits of the two sides do not settle")


def guard_boundary(growth: Growth) -> Growth:
    """Rungs through forced corners, kinks, curve ends, thin loops and the copies of curve splits."""
    smp = growth.graph.tr.samples
    _guard_corners_and_kinks(growth)
    twins = smp.twins() if (smp.curve >= 0).any() else {}
    _guard_curve_ends(growth, twins)
    _guard_collapsed(growth)
    if twins:
        _guard_curve_twins(growth, twins)
    return growth


# ====================================================================== phase 7: close


def close(growth: Growth) -> Skeleton:
    """Pass 2: the kept branches between nodes, rungs included, and the finished `Skeleton`."""
    g = growth.graph
    is_node = g.degree != 2
    for c in growth.rungs:
        is_node[c] = True
    graph_branches = [b for b in trace_branches(g, is_node) if growth.kept_exit[b.exits[0]]]
    for b in graph_branches:
        b.kept = True
    return Skeleton(
        tr=g.tr, comp=g.comp, n_clusters=g.n_clusters, centre=g.centre, degree=g.degree,
        ex_t=g.ex_t, ex_k=g.ex_k, ex_n=g.ex_n, twin=g.twin, src=g.src, dst=g.dst,
        branches=growth.branches, kept_exit=growth.kept_exit, rungs=growth.rungs, rung_reason=growth.reason,
        graph_branches=graph_branches, s_nodes=growth.s_nodes, c_points=growth.c_points,
        disc_node=growth.disc_node, disc_grafts=growth.disc_grafts, polygons=growth.polygons,
        grafts=growth.grafts, splits=growth.splits, notes=growth.notes,
    )  # fmt: skip


def build_skeleton(
    tr: Triangulation,
    cocircular_tol: float | None = None,
    flip_limit: float = FLIP_LIMIT,
    kink_limit: float = KINK_LIMIT,
    node_merge: float = 0.25,
) -> Skeleton:
    """Clusters, branches, pruning, grafting, closing and the §4.6 guards (the phases in order)."""
    g = classify(tr, cocircular_tol, node_merge)
    growth = prune(g, trace_branches(g, g.degree != 2), flip_limit, kink_limit)
    return close(guard_boundary(graft(guard_flips(growth))))
