"""Timing for the benchmarks: the best of several runs (the least disturbed by other work)."""

from __future__ import annotations

import time


def best_of(f, repeat: int = 3, clock=time.perf_counter):
    """``(seconds, result)`` of the fastest of ``repeat`` calls of ``f()``, by ``clock``
    (``time.process_time`` for CPU seconds, whose ratios hold on a machine shared with other work)."""
    best_t, best_out = float("inf"), None
    for _ in range(repeat):
        t0 = clock()
        out = f()
        t = clock() - t0
        if t < best_t:
            best_t, best_out = t, out
    return best_t, best_out


def best_time(f, repeat: int = 3) -> float:
    """Seconds of the fastest of ``repeat`` calls of ``f()``."""
    return best_of(f, repeat)[0]
