"""Boundary sampling of a domain (grammar.md §4.1 step 2, §4.2).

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

    @property
    def n(self) -> int:
        return len(self.xy)

    def n_boundary(self) -> int:
        return int((self.loop >= 0).sum())

    def split_edges(self, starts: np.ndarray) -> "Samples":
        """A copy with the loop edges ``s -> nxt[s]`` (for s in ``starts``) split at their midpoints."""
        mark = np.zeros(self.n, bool)
        mark[np.asarray(starts, dtype=int)] = True
        loops_xy, loops_vertex, loops_forced, loops_feature = [], [], [], []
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
        pts = self.loop < 0
        return _assemble(
            loops_xy, loops_vertex, loops_forced, loops_feature,
            self.xy[pts], self.feature[pts], self.spacing,
        )  # fmt: skip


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
    return _assemble(
        loops_xy, loops_vertex, loops_forced, loops_feature,
        domain.points, np.asarray(domain.point_index, dtype=np.int64), spacing,
    )  # fmt: skip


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
