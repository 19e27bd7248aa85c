"""Pareto dominance, non-dominated sets and the exact hypervolume (every objective minimised).

The hypervolume of a set of points is the measure of the region they dominate and that dominates
the reference point. Two objectives: one sweep. More: slicing along the last objective, each
slice a hypervolume in one dimension fewer (exact; the fronts of a search are small).

Examples
--------
>>> pts = [(1.0, 3.0), (2.0, 2.0), (3.0, 1.0), (3.0, 3.0)]
>>> non_dominated(pts)
[0, 1, 2]
>>> hypervolume(pts, (4.0, 4.0))
6.0
>>> hypervolume([(1.0, 1.0, 1.0)], (2.0, 2.0, 2.0))
1.0
"""

from __future__ import annotations

import numpy as np

__all__ = ["dominates", "non_dominated", "hypervolume", "hypervolume_gains", "normaliser"]


def dominates(a, b) -> bool:
    """Whether ``a`` is no worse than ``b`` in every objective and better in one.

    >>> dominates((1, 2), (1, 3)), dominates((1, 2), (1, 2)), dominates((0, 3), (1, 2))
    (True, False, False)
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    return bool(np.all(a <= b) and np.any(a < b))


def non_dominated(points) -> list[int]:
    """Indices of the points that no other point dominates (of equal points, the first)."""
    P = np.asarray(points, float).reshape(len(points), -1) if len(points) else np.zeros((0, 0))
    # all pairs at once: le[i, j] says P[j] <= P[i] everywhere, lt[i, j] P[j] < P[i] somewhere
    le = np.all(P[None, :, :] <= P[:, None, :], axis=2)
    lt = np.any(P[None, :, :] < P[:, None, :], axis=2)
    dominated = np.any(le & lt, axis=1)
    repeated = np.any(np.tril(le & ~lt, -1), axis=1)  # equal to an earlier point (equal points share their fate)
    return np.flatnonzero(~dominated & ~repeated).tolist()


def _hv(P: np.ndarray, ref: np.ndarray) -> float:
    if len(P) == 0:
        return 0.0
    if P.shape[1] == 1:
        return float(ref[0] - P[:, 0].min())
    if P.shape[1] == 2:
        P = P[np.lexsort((P[:, 1], P[:, 0]))]
        # the sweep in x: a point adds the strip below the lowest y before it; summed in the
        # sweep's order (Python's sum), so that the value is the loop's to the last bit
        best = np.minimum.accumulate(np.concatenate([ref[1:2], P[:-1, 1]]))
        lower = P[:, 1] < best
        return float(sum(((ref[0] - P[lower, 0]) * (best[lower] - P[lower, 1])).tolist(), 0.0))
    # slice along the last objective: between consecutive levels, the points at or below a level
    # dominate a (d-1)-dimensional region of constant measure
    order = np.argsort(P[:, -1])
    P = P[order]
    levels = np.append(P[:, -1], ref[-1])
    total = 0.0
    for k in range(len(P)):
        depth = levels[k + 1] - levels[k]
        if depth > 0:
            total += depth * _hv(P[: k + 1, :-1], ref[:-1])
    return float(total)


def hypervolume(points, reference) -> float:
    """The exact hypervolume dominated by ``points`` and bounded by ``reference`` (points that do
    not dominate the reference add nothing)."""
    ref = np.asarray(reference, float)
    P = np.asarray(points, float).reshape(-1, len(ref))
    P = P[np.all(P < ref, axis=1)]
    if len(P) == 0:
        return 0.0
    return _hv(P[non_dominated(P)], ref)


def hypervolume_gains(candidates, front, reference) -> np.ndarray:
    """The hypervolume each of ``candidates`` would add to ``front``, one at a time.

    A candidate ``p`` adds its box ``[p, reference]`` less the part of it that the front already
    dominates, and that part is the hypervolume of the front's points raised to ``p``
    (``max(f, p)``). That set mostly collapses to a few non-dominated points, so this costs far
    less than the hypervolume of the front with ``p`` added, less the front's own (the same
    value up to rounding). A screened generation asks for thousands of these in three objectives.

    >>> hypervolume_gains([(1.0, 1.0), (3.0, 3.0), (0.5, 5.0)], [(2.0, 2.0)], (4.0, 4.0)).tolist()
    [5.0, 0.0, 0.0]
    """
    ref = np.asarray(reference, float)
    P = np.asarray(candidates, float).reshape(-1, len(ref))
    F = np.asarray(front, float).reshape(-1, len(ref))
    F = F[np.all(F < ref, axis=1)]
    gains = np.zeros(len(P))
    # a candidate that a front point dominates (or equals) adds exactly nothing
    covered = np.any(np.all(F[None, :, :] <= P[:, None, :], axis=2), axis=1)
    for i in np.flatnonzero(np.all(P < ref, axis=1) & ~covered):
        gains[i] = float(np.prod(ref - P[i])) - hypervolume(np.maximum(F, P[i]), ref)
    return np.maximum(gains, 0.0)


def normaliser(baseline, margin: float = 1.1):
    """Scale objectives by a baseline set's ranges; the reference point is ``margin`` times its
    worst, in the scaled units (the issue's measure: the 16 hand-picked designs' ranges, 1.1 x
    their worst). Returns ``(scale, reference)``, ``scale(points) -> (n, d) array``.

    >>> scale, ref = normaliser([(0.0, 10.0), (2.0, 20.0)])
    >>> scale([(1.0, 15.0)]).tolist(), ref.tolist()
    ([[0.5, 1.5]], [1.1, 2.2])
    """
    B = np.asarray(baseline, float)
    span = B.max(axis=0) - B.min(axis=0)
    span = np.where(span > 0, span, 1.0)

    def scale(points):
        return np.asarray(points, float).reshape(-1, B.shape[1]) / span

    return scale, margin * B.max(axis=0) / span
