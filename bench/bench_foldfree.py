"""Fold-free designs on exact boundaries (issue 11): the embedding, the fold guard, exact projection.

Run: ``.venv/bin/python bench/bench_foldfree.py [--check]``. Every figure is the best of a few
runs in CPU time of the process, beside a baseline measured in the same run (the load of the
machine varies):

* **embedding**: `topofind.geometry.embedding.embed` of a 1,024-face coarse quad mesh (a 32 x 32
  grid, interior vertices thrown at random, as a tangle of rules might leave them), against the
  boundary remap `fit_boundary` the pipeline runs just before it. Target: under 50 ms.
* **fold guard**: 100 iterations of the relaxation of the ~100,000-vertex British Museum grid on
  the Williams surface, with the guard (the default) and without (the paper-era smoothing): the
  ratio per iteration. Target: at most 1.3.
* **exact projection**: closest points of 1,000,000 random plan points on the British Museum's
  true loops (four segments, one circle), and on a NURBS quarter circle (Newton on the curve
  parameter), against the sliding-window polyline projection of the relaxation for as many points
  on the 360-gon. Target: at least 1M points/s on the loops.

``--check`` fails (exit 1) unless the three targets are met.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import _timing  # noqa: E402 - bench/ is on the path when a benchmark runs
import numpy as np

from topofind.engine.examples import grid
from topofind.examples.british_museum import british_museum_domain, british_museum_grid, british_museum_surface
from topofind.geometry.curves import Nurbs
from topofind.geometry.embedding import embed, plan_folds
from topofind.geometry.remap import fit_boundary
from topofind.relaxation import PolyMesh, relax
from topofind.relaxation.constraints import CurveConstraint


def best_of(f, repeat: int = 3):
    """``(CPU seconds, result)`` of the fastest of ``repeat`` calls: CPU time of this process
    (all its threads), so that the ratios hold on a machine shared with other work."""
    return _timing.best_of(f, repeat, clock=time.process_time)


def bench_embedding(repeat):
    m = grid(32, 32, size=1.0)
    rng = np.random.default_rng(0)
    for k in m.vertex:
        if not m.is_boundary_vertex(k):
            m.vertex[k]["xyz"] = (*rng.uniform(0, 32, 2), 0.0)
    square = np.array([[0, 0], [32, 0], [32, 32], [0, 32]], float)
    t_fit, fitted = best_of(lambda: fit_boundary(m, [square]), repeat)
    t_emb, (out, report) = best_of(lambda: embed(fitted), repeat)
    print(f"embed  {m.number_of_faces():,} coarse faces: {t_emb * 1e3:.1f} ms (target < 50 ms), "
          f"{report.moved} vertices re-placed, folds {plan_folds(fitted)[0]} -> {plan_folds(out)[0]}; "
          f"fit_boundary of the same mesh {t_fit * 1e3:.1f} ms, ratio {t_emb / t_fit:.2f}")
    return t_emb < 0.050


def bench_guard(repeat):
    surface = british_museum_surface()
    V, F = british_museum_grid(632, 158)
    mesh = PolyMesh(V, F)
    t_off, r_off = best_of(lambda: relax(mesh, surface=surface, iterations=100, fold_guard=False), repeat)
    t_on, r_on = best_of(lambda: relax(mesh, surface=surface, iterations=100), repeat)
    ratio = t_on / t_off
    print(f"relax  V={mesh.n_vertices:,}, 100 it on Williams: guard {t_on * 10:.1f} ms/it, "
          f"no guard {t_off * 10:.1f} ms/it (CPU), ratio {ratio:.2f} (target <= 1.3); held back {r_on.held_back}")
    return ratio <= 1.3


def bench_projection(repeat):
    rng = np.random.default_rng(1)
    n = 1_000_000
    P = rng.uniform([-40, -55], [40, 50], (n, 2))
    loops = british_museum_domain().boundary_curves()

    def exact():
        return [loop.closest(P) for loop in loops]

    t_exact, Q = best_of(exact, repeat)
    err = np.abs(np.hypot(Q[1][:, 0], Q[1][:, 1]) - 22.245).max()
    polygon = np.asarray(loops[1])
    closed = np.vstack([polygon, polygon[:1]])
    cc = CurveConstraint(closed[:-1], closed[1:], np.arange(n), np.zeros(n, int), np.full(n, 359),
                         np.ones(n, bool), rng.integers(0, 360, n))
    t_poly, _ = best_of(lambda: cc.project(P), repeat)
    nurbs = Nurbs(2, [0, 0, 0, 1, 1, 1], [[22.245, 0], [22.245, 22.245], [0, 22.245]], [1, math.sqrt(0.5), 1])
    m = 200_000
    t_nurbs, Qn = best_of(lambda: nurbs.closest(P[:m]), repeat)
    err_n = np.abs(np.hypot(Qn[:, 0], Qn[:, 1]) - 22.245).max()
    rate = 2 * n / t_exact
    print(f"curves exact closest points: {rate / 1e6:.1f} M points/s over the two true loops (target >= 1 M/s; "
          f"circle error {err:.1e} m); polyline window projection {n / t_poly / 1e6:.1f} M points/s, "
          f"ratio {(n / t_poly) / (rate):.2f}; NURBS Newton {m / t_nurbs / 1e6:.2f} M points/s (error {err_n:.1e} m)")
    return rate >= 1e6


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    ok = [bench_embedding(args.repeat), bench_projection(args.repeat), bench_guard(args.repeat)]
    if args.check and not all(ok):
        print("a target is not met")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
