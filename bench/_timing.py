"""Timing for the benchmarks: the best of several runs (the least disturbed by other work)."""

from __future__ import annotations

import time


def best_of(f, repeat: int = 3):
    """``(seconds, result)`` of the fastest of ``repeat`` calls of ``f()``."""
    best_t, best_out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        t = time.perf_counter() - t0
        if t < best_t:
            best_t, best_out = t, out
    return best_t, best_out


def best_time(f, repeat: int = 3) -> float:
    """Seconds of the fastest of ``repeat`` calls of ``f()``."""
    return best_of(f, repeat)[0]
