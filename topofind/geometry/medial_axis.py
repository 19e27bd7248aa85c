"""Delaunay triangulation of the boundary samples and the topological skeleton (docs/algorithms.md §4.2-4.4, §4.6).

Stages, each kept in arrays so that `topofind.geometry.draw` can show them:

1. `triangulate`: scipy's Delaunay (Qhull) of the samples and point features, with a seeded
   1e-10 jitter (deterministic).
   A boundary edge missing from the triangulation or encroached from inside (its opposite angle
   obtuse) is split at its midpoint and the samples are triangulated again; on such a
   Gabriel-conforming triangulation every kept triangle has its circumcentre inside the domain
   (the trimming-by-circumcentre criterion), so trimming reads the centroid, which is never
   ambiguous at right angles. Zero-area triangles are dropped. Curve features: the copies of a
   curve point (one per side of its slit) are one Delaunay vertex; the kept triangles are then
   unwelded (`_unweld`), each taking the copy of its side, so a curve is an internal slit.
2. `build_skeleton`: adjacent triangles that are co-circular within a tolerance are merged into
   one *cluster* (one Voronoi vertex: co-circular sample sets give one node, deterministically,
   whatever diagonal Qhull picked). A cluster's *degree* is its number of interior exit edges:
   degree >= 3 is a singular node S (its gap vertices between exits are the B points), degree 1
   a corner face C (its middle vertex is the C point), degree 2 a piece of a branch. Branches
   are walked by vectorised pointer jumping over the directed exits. Pruning keeps S-S branches;
   grafting links each S to its B points; closing splits the loops at B and C points. The guards
   of §4.6 add *rungs* (a chain cluster on a kept branch promoted to a node, grafted to both
   endpoints of one of its exit edges): flipped branches (turning above pi/2), unmarked boundary
   kinks, boundaries with fewer than three splits, forced corners; components without any S node
   (an annulus, an ellipse, a disc) get rungs, a lens or a tripod.

Examples
--------
>>> from topofind.geometry.domain import Domain
>>> from topofind.geometry.sampling import sample_domain
>>> d = Domain.from_dict({"outer": [[0, 0], [6, 0], [6, 3], [0, 3]]})
>>> sk = build_skeleton(triangulate(d, sample_domain(d, 0.5)))
>>> len(sk.s_nodes), len(sk.c_points), sum(b.kept for b in sk.branches)
(2, 4, 1)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import Delaunay

from topofind.errors import InputError

from .domain import Domain
from .sampling import Samples

__all__ = ["delaunay_input", "Triangulation", "Skeleton", "Branch", "triangulate", "build_skeleton", "DecompositionError"]

FLIP_LIMIT = math.pi / 2
KINK_LIMIT = math.pi / 8


class DecompositionError(InputError):
    """The decomposition cannot produce a valid coarse quad mesh for this domain and spacing."""


# ====================================================================== triangulation


@dataclass
class Triangulation:
    """The trimmed Delaunay triangulation (triangles counter-clockwise).

    ``nbr[t, k]`` is the kept triangle across the edge opposite vertex k (-1 if none); the edge
    opposite vertex k runs ``tri[t, (k + 1) % 3] -> tri[t, (k + 2) % 3]``.
    """

    domain: Domain
    samples: Samples
    tri: np.ndarray
    nbr: np.ndarray
    cc: np.ndarray
    radius: np.ndarray
    n_delaunay: int
    refinement_rounds: int
    delaunay_seconds: float = 0.0


def _circumcentres(xy: np.ndarray, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = xy[tri[:, 0]]
    b = xy[tri[:, 1]] - a
    c = xy[tri[:, 2]] - a
    d = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    b2 = (b * b).sum(1)
    c2 = (c * c).sum(1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (c[:, 1] * b2 - b[:, 1] * c2) / d
        uy = (b[:, 0] * c2 - c[:, 0] * b2) / d
    return a + np.column_stack([ux, uy]), np.hypot(ux, uy)


def delaunay_input(xy: np.ndarray, seed: int = 0, jitter_rel: float = 1e-10) -> np.ndarray:
    """The points given to Qhull: centred, with a seeded jitter of ``jitter_rel`` of the extent."""
    c = xy - xy.mean(axis=0)
    scale = float(np.abs(c).max()) or 1.0
    return c + np.random.default_rng(seed).uniform(-1.0, 1.0, xy.shape) * (jitter_rel * scale)


def triangulate(
    domain: Domain,
    samples: Samples,
    max_rounds: int = 16,
    max_samples: int | None = None,
    seed: int = 0,
    jitter_rel: float = 1e-10,
) -> Triangulation:
    """Conforming Delaunay triangulation of the samples, trimmed to the domain.

    Raises
    ------
    InputError
        If samples coincide, or a boundary edge stays out of the triangulation after refinement.
    """
    import time

    poly = domain.polygon()
    shapely.prepare(poly)
    limit = max_samples or max(4 * samples.n, 1000)
    t_del = 0.0
    for rnd in range(max_rounds):
        xy = samples.xy
        n = len(xy)
        # the copies of a curve point (one per side of its slit) are one Delaunay vertex
        rep = samples.rep()
        uniq = np.flatnonzero(rep == np.arange(n))
        t0 = time.perf_counter()
        # Qhull is slow on perfectly structured samples (collinear sides, co-circular arcs): a
        # seeded, deterministic jitter of 1e-10 of the extent goes into the triangulation only
        # (as the authors' +-1e-12 jitter); positions and circumcentres use the exact samples,
        # and the co-circular clustering absorbs whichever diagonal results.
        try:
            dt = Delaunay(delaunay_input(xy[uniq], seed, jitter_rel))
        except Exception as exc:  # Qhull errors on degenerate input
            raise InputError(f"triangulation failed: {exc}".splitlines()[0]) from None
        t_del = time.perf_counter() - t0
        if len(dt.coplanar):
            i = int(uniq[dt.coplanar[0, 0]])
            where = f"loop {samples.loop[i]}" if samples.loop[i] >= 0 else f"point {samples.feature[i]}"
            raise InputError(
                f"{where}: sample at ({xy[i, 0]:.6g}, {xy[i, 1]:.6g}) coincides with another sample "
                "(a point feature on a loop, or loops too close for the spacing)"
            )
        T = uniq[dt.simplices.astype(np.int64)]
        NB = dt.neighbors.astype(np.int64)
        p0, p1, p2 = xy[T[:, 0]], xy[T[:, 1]], xy[T[:, 2]]
        area2 = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0])
        neg = area2 < 0
        T[neg] = T[neg][:, [0, 2, 1]]
        NB[neg] = NB[neg][:, [0, 2, 1]]
        area2 = np.abs(area2)
        keys = np.stack([T[:, (k + 1) % 3] * n + T[:, (k + 2) % 3] for k in range(3)], axis=1).ravel()
        order = np.argsort(keys)
        skeys = keys[order]
        b = np.flatnonzero(samples.loop >= 0)
        bkey = rep[b] * n + rep[samples.nxt[b]]
        pos = np.minimum(np.searchsorted(skeys, bkey), len(skeys) - 1)
        found = skeys[pos] == bkey
        flat = order[pos]
        t, k = flat // 3, flat % 3
        c = T[t, k]
        va = xy[b] - xy[c]  # (c is a canonical copy: same point)
        vb = xy[samples.nxt[b]] - xy[c]
        dot = (va * vb).sum(1)
        obtuse = found & (dot < -1e-9 * np.linalg.norm(va, axis=1) * np.linalg.norm(vb, axis=1))
        bad = ~found | obtuse
        if not bad.any():
            break
        if rnd == max_rounds - 1 or samples.n + int(bad.sum()) > limit:
            if (~found).any():
                i = int(b[~found][0])
                raise InputError(
                    f"loop {samples.loop[i]}: the boundary edge at ({xy[i, 0]:.6g}, {xy[i, 1]:.6g}) "
                    "cannot be recovered in the triangulation; use a smaller spacing"
                )
            break  # only encroached edges left: accept
        samples = samples.split_edges(b[bad])
    cen = (p0 + p1 + p2) / 3.0
    keep = shapely.contains_xy(poly, cen[:, 0], cen[:, 1])
    keep &= area2 > 1e-12 * samples.spacing**2
    idx = np.flatnonzero(keep)
    remap = np.full(len(T), -1, dtype=np.int64)
    remap[idx] = np.arange(len(idx))
    tri = T[idx]
    nb = NB[idx]
    nbr = np.where(nb >= 0, remap[np.maximum(nb, 0)], -1)
    if (samples.curve >= 0).any():
        tri, nbr = _unweld(samples, tri)
    cc, r = _circumcentres(samples.xy, tri)
    return Triangulation(domain, samples, tri, nbr, cc, r, len(T), rnd, t_del)


def _unweld(samples: Samples, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cut the triangulation along the curve slits (docs/algorithms.md §4.2, "Curve features").

    Every triangle at a curve point takes the copy of the point whose side it lies on: the copy
    whose wedge (from its next loop sample counter-clockwise to its previous one, the domain on
    the left) holds the triangle. Neighbours are then re-read from shared directed edges, so no
    triangle is a neighbour across a slit.
    """
    xy = samples.xy
    n = samples.n
    copies: dict[int, list[int]] = {}
    for v in np.flatnonzero(samples.curve >= 0).tolist():
        copies.setdefault(int(samples.cid[v]), []).append(v)
    rep = samples.rep()
    tri = tri.copy()
    cen = xy[tri].mean(axis=1)
    multi = {rep[g[0]]: g for g in copies.values() if len(g) > 1}
    if multi:
        ts, ks = np.nonzero(np.isin(tri, np.fromiter(multi, dtype=np.int64)))
        for t, k in zip(ts.tolist(), ks.tolist()):
            g = multi[int(tri[t, k])]
            p = xy[g[0]]
            d = cen[t] - p
            th = math.atan2(d[1], d[0])
            best = None
            for c in g:
                a = xy[samples.nxt[c]] - p
                b = xy[samples.prv[c]] - p
                a0 = math.atan2(a[1], a[0])
                span = (math.atan2(b[1], b[0]) - a0) % (2 * math.pi) or 2 * math.pi
                off = (th - a0) % (2 * math.pi)
                if off < span:
                    best = c
                    break
            if best is None:
                best = g[0]
            tri[t, k] = best
    m = len(tri)
    a = tri[:, [1, 2, 0]].ravel()
    b = tri[:, [2, 0, 1]].ravel()
    key = a * n + b
    order = np.argsort(key)
    sk = key[order]
    want = b * n + a
    pos = np.minimum(np.searchsorted(sk, want), len(sk) - 1)
    hit = sk[pos] == want
    nbr = np.where(hit, order[pos] // 3, -1).reshape(m, 3)
    return tri, nbr


# ====================================================================== skeleton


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


def build_skeleton(
    tr: Triangulation,
    cocircular_tol: float | None = None,
    flip_limit: float = FLIP_LIMIT,
    kink_limit: float = KINK_LIMIT,
    node_merge: float = 0.25,
) -> Skeleton:
    """Clusters, branches, pruning, grafting, closing and the §4.6 guards."""
    smp = tr.samples
    xy = smp.xy
    tri, nbr, cc, rad = tr.tri, tr.nbr, tr.cc, tr.radius
    m = len(tri)
    if m == 0:
        raise DecompositionError("the triangulation is empty (is the domain degenerate?)")
    tol = 1e-2 * smp.spacing if cocircular_tol is None else float(cocircular_tol)

    # ---- clusters of co-circular adjacent triangles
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
    # circumcentres closer than a fraction of the spacing: one Voronoi vertex at this resolution
    # (only between singular faces: a short S-S branch collapses into one node)
    singular = (nbr >= 0).all(axis=1)
    close = np.hypot(*(cc[ta] - cc[na]).T) <= node_merge * smp.spacing
    merge |= close & singular[ta] & singular[na]
    g = coo_matrix((np.ones(int(merge.sum())), (ta[merge], na[merge])), shape=(m, m))
    ncl, comp = connected_components(g, directed=False)
    comp = comp.astype(np.int64)
    cnt = np.bincount(comp, minlength=ncl)
    centre = np.column_stack([np.bincount(comp, cc[:, 0], ncl), np.bincount(comp, cc[:, 1], ncl)]) / cnt[:, None]

    # ---- directed exits between clusters
    ex = comp[t_all] != comp[n_all]
    ex_t, ex_k, ex_n = t_all[ex], k_all[ex], n_all[ex]
    H = len(ex_t)
    key = ex_t * m + ex_n
    tkey = ex_n * m + ex_t
    korder = np.argsort(key)
    twin = korder[np.searchsorted(key[korder], tkey)]
    src, dst = comp[ex_t], comp[ex_n]
    degree = np.bincount(src, minlength=ncl)

    def successors(is_node: np.ndarray) -> np.ndarray:
        order = np.argsort(src, kind="stable")
        first = np.full(ncl, -1, np.int64)
        second = np.full(ncl, -1, np.int64)
        starts = np.searchsorted(src[order], np.arange(ncl))
        two = degree == 2
        first[two] = order[starts[two]]
        second[two] = order[starts[two] + 1]
        X = dst
        s = np.where(first[X] == twin, second[X], first[X])
        return np.where(is_node[X], -1, s)

    def make_branches(is_node: np.ndarray) -> list:
        out = []
        for exits, is_cyc in _paths(successors(is_node), twin):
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

    is_node1 = degree != 2
    branches = make_branches(is_node1)

    # ---- components and pruning
    if H:
        gc = coo_matrix((np.ones(H), (src, dst)), shape=(ncl, ncl))
        _, ccomp = connected_components(gc, directed=False)
    else:
        ccomp = np.arange(ncl)
    has_s = np.zeros(ccomp.max() + 1, bool)
    has_s[ccomp[degree >= 3]] = True
    kept_exit = np.zeros(H, bool)
    rungs: dict[int, int] = {}
    reason: dict[int, str] = {}
    notes: list[str] = []

    def keep(br: Branch, exits: np.ndarray) -> None:
        kept_exit[exits] = True
        kept_exit[twin[exits]] = True

    def interior(br: Branch):
        """(cluster, out exit, arc position) of the chain clusters along a branch."""
        ex_ = br.exits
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

    def add_rungs(br: Branch, fracs, why: str) -> list:
        cl, outs, arc, total = interior(br)
        if len(cl) == 0:
            return []
        chosen = []
        for f in fracs:
            j = int(np.argmin(np.abs(arc - f * total)))
            c = int(cl[j])
            if c in rungs or degree[c] != 2:
                continue
            rungs[c] = int(outs[j])
            reason[c] = why
            chosen.append(j)
        return chosen

    for br in branches:
        comp_id = ccomp[br.start]
        if has_s[comp_id]:
            br.kept = br.kind == "S-S"
        elif br.kind in ("loop", "C-C"):
            br.kept = True
        if br.kept:
            keep(br, br.exits)

    # ---- flip guard and S-less components
    for br in branches:
        if not br.kept:
            continue
        if br.kind == "C-C":
            cl, outs, arc, total = interior(br)
            if len(cl) < 2:
                raise DecompositionError("a medial branch without singularity is too short for the spacing")
            js = add_rungs(br, (0.25, 0.75), "lens")
            if len(js) != 2:
                raise DecompositionError("cannot place the two lens rungs on a short medial branch")
            kept_exit[br.exits] = False
            kept_exit[twin[br.exits]] = False
            lo, hi = sorted(js)
            # exits between the two rung clusters: those leaving cluster lo+... : exits[lo+1 .. hi]
            keep(br, br.exits[lo + 1 : hi + 1])
            notes.append("S-less medial branch: lens of 4 quads")
            continue
        if abs(br.turning) > flip_limit or (br.kind == "S-S" and br.start == br.end) or br.kind == "loop":
            n = int(math.floor(abs(br.turning) / (math.pi / 2) + 1e-9)) + 1
            if br.kind == "loop":
                # a closed loop: one rung per quarter turn, the first point kept (no +1: the
                # loop's first point already is one of the n evenly spaced points)
                n = max(int(math.floor(abs(br.turning) / (math.pi / 2) + 1e-6)), 3)
                fracs = [i / n for i in range(n)]
            else:
                n = max(n, 1)
                fracs = [(i + 1) / (n + 1) for i in range(n)]
            add_rungs(br, fracs, "flip")
    # parallel kept S-S branches between the same two nodes: a rung on each extra one
    seen_pairs: dict = {}
    for br in branches:
        if br.kept and br.kind == "S-S" and br.start != br.end:
            pair = (min(br.start, br.end), max(br.start, br.end))
            if pair in seen_pairs and not any(int(c) in rungs for c in interior(br)[0]):
                add_rungs(br, (0.5,), "flip")
            seen_pairs[pair] = True

    # ---- cluster polygons (for nodes, rungs, corners)
    polygons: dict = {}
    members_order = np.argsort(comp, kind="stable")
    members_start = np.searchsorted(comp[members_order], np.arange(ncl + 1))

    def polygon(c: int):
        if c in polygons:
            return polygons[c]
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
        polygons[c] = (verts, edges)
        return polygons[c]

    exit_lookup = {(int(t), int(k)): h for h, (t, k) in enumerate(zip(ex_t.tolist(), ex_k.tolist()))}

    def exit_positions(c: int) -> list[tuple[int, int]]:
        verts, edges = polygon(c)
        return [(j, exit_lookup[e]) for j, e in enumerate(edges) if e in exit_lookup]

    grafts: dict[int, list] = {}
    splits: dict[int, set] = {}

    def split(v: int, why: str) -> None:
        splits.setdefault(int(v), set()).add(why)

    s_nodes = [int(c) for c in np.flatnonzero(degree >= 3)]
    c_points = []
    for c in np.flatnonzero(degree == 1).tolist() + s_nodes:
        verts, edges = polygon(c)
        mlen = len(verts)
        pos = [j for j, _ in exit_positions(c)]
        gl = []
        for i, p in enumerate(pos):
            q = pos[(i + 1) % len(pos)]
            length = (q - p) % mlen or mlen
            j = (p + 1 + (length - 1) // 2) % mlen
            gl.append((j, verts[j]))
        if degree[c] == 1:
            v = gl[0][1]
            c_points.append(v)
            if smp.loop[v] >= 0:
                split(v, "C")
        else:
            grafts[c] = gl
            for _, v in gl:
                split(v, "B")

    def rung_grafts(c: int) -> None:
        h = rungs[c]
        verts, edges = polygon(c)
        j = edges.index((int(ex_t[h]), int(ex_k[h])))
        jn = (j + 1) % len(verts)
        grafts[c] = [(j, verts[j]), (jn, verts[jn])]
        for _, v in grafts[c]:
            split(v, "B")

    for c in list(rungs):
        rung_grafts(c)

    # ---- disc: a single cluster without exits (all samples co-circular)
    disc_node = None
    disc_grafts = []
    zero = np.flatnonzero(degree == 0)
    if len(zero):
        if ncl != 1 or len(smp.loops) != 1:
            raise DecompositionError("a part of the domain has no medial branch (disconnected triangulation)")
        c = int(zero[0])
        verts, edges = polygon(c)
        mlen = len(verts)
        if mlen < 6:
            raise DecompositionError("the disc has too few samples; use a smaller spacing")
        gl = [(round(i * mlen / 3) % mlen, verts[round(i * mlen / 3) % mlen]) for i in range(3)]
        grafts[c] = gl
        disc_node = c
        for _, v in gl:
            split(v, "B")
        for i in range(3):
            j = round((i + 0.5) * mlen / 3) % mlen
            split(verts[j], "C")
            disc_grafts.append(verts[j])
        notes.append("disc: medial axis is one point; tripod of 3 quads")

    # ---- vertex -> kept triangles (fan) incidence
    vt_order = np.argsort(tri.ravel(), kind="stable")
    vt_start = np.searchsorted(tri.ravel()[vt_order], np.arange(smp.n + 1))

    def fan(v: int) -> np.ndarray:
        return vt_order[vt_start[v] : vt_start[v + 1]] // 3

    def fan_angle(v: int, tris: np.ndarray) -> np.ndarray:
        cen = xy[tri[tris]].mean(axis=1) - xy[v]
        ang = np.arctan2(cen[:, 1], cen[:, 0])
        if smp.loop[v] >= 0:
            d0 = xy[smp.nxt[v]] - xy[v]
            ang = ang - math.atan2(d0[1], d0[0])
        return np.mod(ang, 2 * np.pi)

    exit_branch: dict[int, int] = {}

    def regrow(h: int, c: int) -> bool:
        """Keep the part of a pruned S-C branch from its S node to cluster c (through exit h)."""
        if not exit_branch:
            for bi, br in enumerate(branches):
                for e in br.exits.tolist():
                    exit_branch[e] = bi
                    exit_branch[int(twin[e])] = bi
        bi = exit_branch.get(h)
        if bi is None or branches[bi].kind != "S-C":
            return False
        br = branches[bi]
        ex_ = br.exits
        along = [int(src[ex_[0]])] + dst[ex_].tolist()
        if c not in along:
            return False
        j = along.index(c)
        part = ex_[:j] if degree[br.start] >= 3 else ex_[j:]
        if not len(part):
            return False
        keep(br, part)
        return True

    def rung_at(v: int, why: str, regrow_pruned: bool = False) -> bool:
        """Promote a chain cluster of v's fan, on a kept branch, to a rung through v.

        With ``regrow_pruned``, a chain cluster on a pruned S-C branch is taken when no kept one
        is at hand, and the branch is kept from its S node to the rung.
        """
        tris = fan(v)
        if not len(tris):
            return False
        order = np.argsort(fan_angle(v, tris))
        cands, pruned = [], []
        for t in tris[order].tolist():
            c = int(comp[t])
            if degree[c] != 2 or c in rungs:
                continue
            for k in range(3):
                h = exit_lookup.get((t, k))
                if h is None:
                    continue
                if v in (tri[t, (k + 1) % 3], tri[t, (k + 2) % 3]):
                    (cands if kept_exit[h] else pruned).append((c, h))
        if not cands and regrow_pruned:
            for c, h in pruned[len(pruned) // 2 :] + pruned[: len(pruned) // 2]:
                if regrow(h, c):
                    cands = [(c, h)]
                    break
        if not cands:
            return False
        c, h = cands[len(cands) // 2]
        rungs[c] = h
        reason[c] = why
        rung_grafts(c)
        return True

    # ---- forced corners (snapped point features) and the kink guard
    for v in np.flatnonzero(smp.forced).tolist():
        if v not in splits and not rung_at(v, "corner"):
            raise DecompositionError(
                f"point {smp.feature[v]}: snapped onto the boundary but no medial branch reaches it"
            )
        split(v, "forced")
    lp = np.flatnonzero(smp.loop >= 0)
    if len(lp):
        a = xy[lp] - xy[smp.prv[lp]]
        b = xy[smp.nxt[lp]] - xy[lp]
        theta = np.zeros(smp.n)
        theta[lp] = np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], (a * b).sum(1))
        at = np.abs(theta)
        rel = at[lp] - 0.5 * (at[smp.prv[lp]] + at[smp.nxt[lp]])
        for v in lp[rel > kink_limit].tolist():
            if v in splits:
                continue
            if np.any(degree[comp[fan(v)]] >= 3):
                continue
            if rung_at(v, "kink"):
                notes.append(f"kink guard at loop {smp.loop[v]} ({xy[v, 0]:.4g}, {xy[v, 1]:.4g})")

    # ---- curve features: the ends and the touching points are coarse vertices
    twins = smp.twins() if (smp.curve >= 0).any() else {}
    for v in sorted(twins):
        if not (smp.curve_end[v] or smp.curve_t[v] == 0.0):
            continue
        if v not in splits and not rung_at(v, "curve", regrow_pruned=True):
            raise DecompositionError(f"curve {smp.curve[v]}: no medial branch reaches its end")
        split(v, "curve")

    # ---- collapsed boundaries: every loop needs at least 3 splits
    for _ in range(4 * len(smp.loops) + 4):
        changed = False
        for li, ids in enumerate(smp.loops):
            nl = len(ids)
            sp = sorted(int(np.searchsorted(ids, v)) for v in splits if smp.loop[v] == li)
            if len(sp) >= 3 or (li >= smp.n_loops and len(sp) >= 2):
                # a slit split at its two ends is one coarse edge once welded
                continue
            if len(sp) == 0:
                want = [0, nl // 3, (2 * nl) // 3]
            elif len(sp) == 1:
                want = [(sp[0] - (2 * nl) // 3) % nl, (sp[0] - nl // 3) % nl]
            else:
                i, j = sp
                if (j - i) >= nl - (j - i):
                    want = [(i + (j - i) // 2) % nl]
                else:
                    want = [(j + (nl - (j - i)) // 2) % nl]
            for w in want:
                done = False
                for off in range(0, max(1, nl // 6)):
                    for cand in ((w + off) % nl, (w - off) % nl):
                        v = int(ids[cand])
                        if v in splits:
                            continue
                        if rung_at(v, "boundary"):
                            done = True
                            break
                    if done:
                        break
                if not done:
                    raise DecompositionError(f"loop {li}: fewer than 3 splits and no medial branch to graft from")
                changed = True
            notes.append(f"collapsed-boundary guard on loop {li}")
        if not changed:
            break

    # ---- curve features: both copies of a split curve point are split (they are welded back
    # into one coarse vertex); the missing copy gets a rung from the branch along its side
    if twins:
        for _ in range(64):
            todo = [w for v in sorted(splits) for w in twins.get(v, ()) if w not in splits]
            if not todo:
                break
            for w in todo:
                if w in splits:
                    continue
                if not rung_at(w, "curve", regrow_pruned=True):
                    where = xy[w]
                    raise DecompositionError(
                        f"curve {smp.curve[w]}: no medial branch along its side near "
                        f"({where[0]:.4g}, {where[1]:.4g}) to mirror a split; try another spacing"
                    )
                split(w, "curve")
        else:
            raise DecompositionError("curve features: the splits of the two sides do not settle")

    # ---- pass 2: branches between nodes (rungs included), kept ones only
    is_node2 = is_node1.copy()
    for c in rungs:
        is_node2[c] = True
    graph_branches = [b for b in make_branches(is_node2) if kept_exit[b.exits[0]]]
    for b in graph_branches:
        b.kept = True

    return Skeleton(
        tr=tr, comp=comp, n_clusters=ncl, centre=centre, degree=degree,
        ex_t=ex_t, ex_k=ex_k, ex_n=ex_n, twin=twin, src=src, dst=dst,
        branches=branches, kept_exit=kept_exit, rungs=rungs, rung_reason=reason,
        graph_branches=graph_branches, s_nodes=s_nodes, c_points=c_points,
        disc_node=disc_node, disc_grafts=disc_grafts, polygons=polygons, grafts=grafts,
        splits=splits, notes=notes,
    )  # fmt: skip
