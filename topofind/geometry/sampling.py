"""Boundary sampling of a domain (docs/algorithms.md §4.1 step 2, §4.2).

Every loop vertex is a sample (so kinks are always sampled), and each loop edge is divided into
``ceil(length / spacing)`` equal pieces. Point features are appended after the loop samples.
Samples are kept as flat arrays with loop connectivity (``nxt``/``prv``), so the triangulation
and the skeleton work with indices only.

Examples
--------
>>> from topofind.geometry.domain import Domain
>>> d = Domain.from_dict({"outer": [[0, 0], [4, 0], [4, 2], [0, 2]], "points": [[1, 1]]})
>>> s = sample_domain(d, 1.0)
>>> s.n, int((s.loop == 0).sum()), int((s.loop == -1).sum())
(13, 12, 1)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from topofind.errors import InputError

from .domain import Domain

__all__ = ["Samples", "sample_domain", "MAX_SAMPLES"]

MAX_SAMPLES = 1_000_000
"""Refuse a spacing that would need more boundary samples than this."""


@dataclass
class Samples:
    """Boundary samples and point features of a domain.

    Attributes
    ----------
    xy : (n, 2) float array
    loop : (n,) int: 0 outer, 1.. holes, -1 point feature
    nxt, prv : (n,) int: next / previous sample along the loop (domain on the left), -1 for points
    vertex : (n,) bool: the sample is a vertex of the input loop
    forced : (n,) bool: a point feature snapped onto the boundary (a forced corner)
    feature : (n,) int: the input index of a point feature (interior or snapped), else -1
    loops : list of index arrays, one per loop, in loop order
    spacing : float
    curve : (n,) int: the curve feature a sample lies on (its slit), else -1
    cid : (n,) int: the point identity; the copies of a curve point (one per side of the slit)
        share it, every other sample has its own. Only identities, never coordinates, tell
        copies apart or together (the triangulation is built on one copy, then unwelded).
    curve_t : (n,) float: the position along the curve (curve-vertex index + fraction), else -1
    curve_end : (n,) bool: a free end of a curve (interior, a single copy: a pole)
    n_loops : int: the loops of the domain (outer + holes); loops after them are slits of
        interior curves (a curve touching a loop is spliced into that loop)
    """

    xy: np.ndarray
    loop: np.ndarray
    nxt: np.ndarray
    prv: np.ndarray
    vertex: np.ndarray
    forced: np.ndarray
    feature: np.ndarray
    loops: list
    spacing: float
    curve: np.ndarray = None
    cid: np.ndarray = None
    curve_t: np.ndarray = None
    curve_end: np.ndarray = None
    n_loops: int = 0

    def __post_init__(self) -> None:
        n = len(self.xy)
        if self.curve is None:
            self.curve = np.full(n, -1, dtype=np.int64)
        if self.cid is None:
            self.cid = np.arange(n, dtype=np.int64)
        if self.curve_t is None:
            self.curve_t = np.full(n, -1.0)
        if self.curve_end is None:
            self.curve_end = np.zeros(n, bool)
        if not self.n_loops:
            self.n_loops = len(self.loops)

    def rep(self) -> np.ndarray:
        """For every sample, the canonical copy of its point (the first sample with its cid)."""
        _, first, inv = np.unique(self.cid, return_index=True, return_inverse=True)
        return first[inv.reshape(-1)]

    def twins(self) -> dict:
        """Curve sample -> the other copies of its point (empty for a free end)."""
        idx = np.flatnonzero(self.curve >= 0)
        groups: dict = {}
        for v in idx.tolist():
            groups.setdefault(int(self.cid[v]), []).append(v)
        return {v: [w for w in g if w != v] for g in groups.values() for v in g}

    @property
    def n(self) -> int:
        return len(self.xy)

    def n_boundary(self) -> int:
        return int((self.loop >= 0).sum())

    def split_edges(self, starts: np.ndarray) -> "Samples":
        """A copy with the loop edges ``s -> nxt[s]`` (for s in ``starts``) split at their midpoints."""
        mark = np.zeros(self.n, bool)
        mark[np.asarray(starts, dtype=int)] = True
        N = self.n
        lp = np.flatnonzero(self.loop >= 0)
        on_slit = (self.curve[lp] >= 0) & (self.curve[self.nxt[lp]] >= 0)
        if on_slit.any():
            # a slit edge is split on both sides (its twin runs between the same identities)
            se = lp[on_slit]
            key = {(int(self.cid[a]), int(self.cid[b])): int(a) for a, b in zip(se, self.nxt[se])}
            for a in se[mark[se]].tolist():
                t = key.get((int(self.cid[self.nxt[a]]), int(self.cid[a])))
                if t is not None:
                    mark[t] = True
        loops_xy, loops_vertex, loops_forced, loops_feature = [], [], [], []
        loops_extra = []
        for ids in self.loops:
            m = mark[ids]
            reps = np.where(m, 2, 1)
            new_ids = np.repeat(ids, reps)
            xy = self.xy[new_ids].copy()
            is_mid = np.zeros(len(new_ids), bool)
            pos = np.cumsum(reps) - 1  # index of the midpoint slot (or the sample itself)
            mid_slots = pos[m]
            nxt_xy = self.xy[self.nxt[ids[m]]]
            xy[mid_slots] = 0.5 * (self.xy[ids[m]] + nxt_xy)
            is_mid[mid_slots] = True
            loops_xy.append(xy)
            loops_vertex.append(np.where(is_mid, False, self.vertex[new_ids]))
            loops_forced.append(np.where(is_mid, False, self.forced[new_ids]))
            loops_feature.append(np.where(is_mid, -1, self.feature[new_ids]))
            a_ = new_ids
            b_ = self.nxt[new_ids]
            lo = np.minimum(self.cid[a_], self.cid[b_])
            hi = np.maximum(self.cid[a_], self.cid[b_])
            both = (self.curve[a_] >= 0) & (self.curve[b_] >= 0)
            label = np.where(is_mid, N + lo * N + hi, self.cid[a_])
            label = np.where(is_mid & ~both, -1 - np.arange(len(a_)) - 2 * N * N, label)
            cur = np.where(is_mid, np.where(both, self.curve[a_], -1), self.curve[a_])
            ta, tb = self.curve_t[a_], self.curve_t[b_]
            ct = np.where(is_mid, np.where(both, 0.5 * (ta + tb), -1.0), ta)
            ce = np.where(is_mid, False, self.curve_end[a_])
            loops_extra.append((label, cur, ct, ce))
        pts = self.loop < 0
        out = _assemble(
            loops_xy, loops_vertex, loops_forced, loops_feature,
            self.xy[pts], self.feature[pts], self.spacing,
        )  # fmt: skip
        label = np.concatenate([e[0] for e in loops_extra] + [self.cid[pts]])
        # unique labels for non-curve midpoints and points (offset so they never collide)
        _, inv = np.unique(label, return_inverse=True)
        out.cid = inv.reshape(-1).astype(np.int64)
        out.curve = np.concatenate([e[1] for e in loops_extra] + [self.curve[pts]]).astype(np.int64)
        out.curve_t = np.concatenate([e[2] for e in loops_extra] + [self.curve_t[pts]])
        out.curve_end = np.concatenate([e[3] for e in loops_extra] + [self.curve_end[pts]])
        out.n_loops = self.n_loops
        return out


def _loop_samples(loop: np.ndarray, spacing: float):
    seg = np.roll(loop, -1, axis=0) - loop
    length = np.linalg.norm(seg, axis=1)
    k = np.maximum(1, np.ceil(length / spacing - 1e-9).astype(np.int64))
    edge = np.repeat(np.arange(len(loop)), k)
    start = np.cumsum(k) - k
    j = np.arange(int(k.sum())) - start[edge]
    t = j / k[edge]
    xy = loop[edge] + t[:, None] * seg[edge]
    return xy, j == 0


def estimate_count(domain: Domain, spacing: float) -> int:
    total = 0
    for c in domain.curves:
        length = np.linalg.norm(np.diff(c, axis=0), axis=1)
        total += 2 * int(np.maximum(1, np.ceil(length / spacing - 1e-9)).sum())
    for loop in domain.loops():
        length = np.linalg.norm(np.roll(loop, -1, axis=0) - loop, axis=1)
        total += int(np.maximum(1, np.ceil(length / spacing - 1e-9)).sum())
    return total + len(domain.points)


def sample_domain(domain: Domain, spacing: float | None = None, max_samples: int = MAX_SAMPLES) -> Samples:
    """Sample the domain's loops at ``spacing`` (default `Domain.default_spacing`).

    Raises
    ------
    InputError
        If the spacing is not a positive finite number, or would need more than ``max_samples``.
    """
    if spacing is None:
        spacing = domain.default_spacing()
    try:
        spacing = float(spacing)
    except (TypeError, ValueError):
        raise InputError(f"spacing: expected a number, got {spacing!r}") from None
    if not math.isfinite(spacing) or spacing <= 0:
        raise InputError(f"spacing: must be a positive finite length, got {spacing!r}")
    count = estimate_count(domain, spacing)
    if count > max_samples:
        raise InputError(
            f"spacing {spacing:g} too small: it needs {count} boundary samples (maximum {max_samples}); "
            f"use a spacing of at least {spacing * count / max_samples:.4g}"
        )
    corners = domain.corners
    loops_xy, loops_vertex, loops_forced, loops_feature = [], [], [], []
    for loop in domain.loops():
        xy, is_vertex = _loop_samples(loop, spacing)
        forced = np.zeros(len(xy), bool)
        feature = np.full(len(xy), -1, dtype=np.int64)
        for ci, c in zip(domain.corner_index, corners):
            d = np.linalg.norm(xy - c, axis=1)
            i = int(d.argmin())
            if d[i] <= 1e-9 * max(1.0, float(np.abs(c).max())):
                forced[i] = True
                feature[i] = ci
        loops_xy.append(xy)
        loops_vertex.append(is_vertex)
        loops_forced.append(forced)
        loops_feature.append(feature)
    if not domain.curves:
        return _assemble(
            loops_xy, loops_vertex, loops_forced, loops_feature,
            domain.points, np.asarray(domain.point_index, dtype=np.int64), spacing,
        )  # fmt: skip
    # curve features: each side of a slit is a run of loop samples; the two copies of a curve
    # point share a label (its identity), a free end has one copy
    counter = [0]

    def fresh(k: int) -> np.ndarray:
        out = np.arange(counter[0], counter[0] + k)
        counter[0] += k
        return out

    extra = []  # per loop: label, curve, curve_t, curve_end
    for xy in loops_xy:
        extra.append([fresh(len(xy)), np.full(len(xy), -1), np.full(len(xy), -1.0), np.zeros(len(xy), bool)])
    n_loops = len(loops_xy)
    for ci, (cc, touch) in enumerate(zip(domain.curves, domain.curve_touch)):
        pxy, pvert, pt = _polyline_samples(cc, spacing)
        m = len(pxy) - 1
        lab = fresh(m + 1)
        fwd = np.arange(1, m + 1)  # 1 .. m (side A and the far end)
        back = np.arange(m - 1, 0, -1)  # m-1 .. 1 (side B)
        if touch < 0:
            order = np.concatenate([[0], fwd, back])
            end = np.zeros(len(order), bool)
            end[0] = True
            end[m] = True
            loops_xy.append(pxy[order])
            loops_vertex.append(pvert[order])
            loops_forced.append(np.zeros(len(order), bool))
            loops_feature.append(np.full(len(order), -1, dtype=np.int64))
            extra.append([lab[order], np.full(len(order), ci), pt[order], end])
            continue
        # spliced into loop `touch` after its sample at the curve's first point:
        # ... p -> o -> (side A) -> far end -> (side B) -> o' -> n ...
        xy = loops_xy[touch]
        k = int(np.flatnonzero(np.all(xy == cc[0], axis=1))[0])
        order = np.concatenate([fwd, back, [0]])
        ins = k + 1
        end = np.zeros(len(order), bool)
        end[m - 1] = True
        loops_xy[touch] = np.insert(xy, ins, pxy[order], axis=0)
        loops_vertex[touch] = np.insert(loops_vertex[touch], ins, pvert[order])
        loops_forced[touch] = np.insert(loops_forced[touch], ins, np.zeros(len(order), bool))
        loops_feature[touch] = np.insert(loops_feature[touch], ins, np.full(len(order), -1))
        e = extra[touch]
        e[0] = np.insert(e[0], ins, lab[order])
        e[0][k] = lab[0]  # o and o' are the two copies of the curve's first point
        e[1] = np.insert(e[1], ins, np.full(len(order), ci))
        e[1][k] = ci
        e[2] = np.insert(e[2], ins, pt[order])
        e[2][k] = 0.0
        e[3] = np.insert(e[3], ins, end)
    out = _assemble(
        loops_xy, loops_vertex, loops_forced, loops_feature,
        domain.points, np.asarray(domain.point_index, dtype=np.int64), spacing,
    )  # fmt: skip
    npts = len(domain.points)
    label = np.concatenate([e[0] for e in extra] + [fresh(npts)])
    _, inv = np.unique(label, return_inverse=True)
    out.cid = inv.reshape(-1).astype(np.int64)
    out.curve = np.concatenate([e[1] for e in extra] + [np.full(npts, -1)]).astype(np.int64)
    out.curve_t = np.concatenate([e[2] for e in extra] + [np.full(npts, -1.0)])
    out.curve_end = np.concatenate([e[3] for e in extra] + [np.zeros(npts, bool)])
    out.n_loops = n_loops
    return out


def _polyline_samples(cc: np.ndarray, spacing: float):
    """Samples of an open polyline (its vertices included), their vertex flags and positions."""
    seg = np.diff(cc, axis=0)
    length = np.linalg.norm(seg, axis=1)
    k = np.maximum(1, np.ceil(length / spacing - 1e-9).astype(np.int64))
    edge = np.repeat(np.arange(len(seg)), k)
    start = np.cumsum(k) - k
    j = np.arange(int(k.sum())) - start[edge]
    t = j / k[edge]
    xy = np.vstack([cc[edge] + t[:, None] * seg[edge], cc[-1:]])
    vert = np.concatenate([j == 0, [True]])
    pos = np.concatenate([edge + t, [float(len(seg))]])
    return xy, vert, pos


def _assemble(loops_xy, loops_vertex, loops_forced, loops_feature, pts, pts_feature, spacing) -> Samples:
    counts = [len(x) for x in loops_xy]
    n_loop = sum(counts)
    xy = np.concatenate(loops_xy + [np.asarray(pts, float).reshape(-1, 2)])
    n = len(xy)
    loop = np.full(n, -1, dtype=np.int64)
    nxt = np.full(n, -1, dtype=np.int64)
    prv = np.full(n, -1, dtype=np.int64)
    loops = []
    off = 0
    for li, c in enumerate(counts):
        ids = np.arange(off, off + c)
        loop[ids] = li
        nxt[ids] = np.roll(ids, -1)
        prv[ids] = np.roll(ids, 1)
        loops.append(ids)
        off += c
    vertex = np.zeros(n, bool)
    forced = np.zeros(n, bool)
    feature = np.full(n, -1, dtype=np.int64)
    if counts:
        vertex[:n_loop] = np.concatenate(loops_vertex)
        forced[:n_loop] = np.concatenate(loops_forced)
        feature[:n_loop] = np.concatenate(loops_feature)
    feature[n_loop:] = np.asarray(pts_feature, dtype=np.int64).reshape(-1)
    return Samples(xy, loop, nxt, prv, vertex, forced, feature, loops, float(spacing))
