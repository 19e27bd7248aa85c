"""Relaxation speed: area-weighted smoothing with surface constraints, beside compas' smooth_area.

Run: ``.venv/bin/python bench/bench_relax.py [--check]``.

* **ours, 100k vertices**: 100 iterations of the constrained area-weighted relaxation of a
  ~100,000-vertex quad grid of the British Museum Great Court (632 x 158 vertices from the
  Reading Room circle to the rectangle, corners on samples) on the Williams surface: corners
  fixed, boundaries sliding on their polylines, every other vertex projected vertically on the
  surface after every iteration. Best of a few runs.
* **peer, 5k vertices**: `compas.datastructures.Mesh.smooth_area(fixed=boundary, kmax=100)`
  (compas 2.15.1, pure Python) on a 200 x 25 grid of the same court in plan, against ours on the
  same mesh and task (boundary fixed, no surface: the results agree to ~1e-12), and against ours
  with all the surface constraints.

``--check`` fails (exit 1) unless ours at 100k < 2 s and the ratio to compas >= 50.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from _timing import best_of  # noqa: E402 - bench/ is the script's folder

from topofind.examples.british_museum import british_museum_grid, british_museum_surface
from topofind.relaxation import PolyMesh, relax


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    surface = british_museum_surface()

    V, F = british_museum_grid(632, 158)
    mesh = PolyMesh(V, F)
    t_big, res = best_of(lambda: relax(mesh, surface=surface, iterations=100), args.repeat)
    err = np.abs(res.vertices[:, 2] - surface.height(res.vertices[:, :2])).max()
    print(f"ours   relax 100 it, V={mesh.n_vertices:,} on Williams: {t_big:.3f} s "
          f"({t_big / 100 * 1e3:.1f} ms/it; iterations only {res.seconds:.3f} s; height error {err:.1e} m; "
          f"fixed {len(res.fixed)}, sliding {len(res.boundary)})")  # fmt: skip

    from compas.datastructures import Mesh

    V5, F5 = british_museum_grid(200, 25)
    m5 = PolyMesh(V5, F5)
    bnd = np.flatnonzero(m5.boundary_mask())
    t_ours, r5 = best_of(lambda: relax(m5, boundary="fixed", corner_angle=None, iterations=100), args.repeat)
    t_ours_c, _ = best_of(lambda: relax(m5, surface=surface, iterations=100), args.repeat)

    def peer():
        cm = Mesh.from_vertices_and_faces(V5.tolist(), F5.tolist())
        t0 = time.perf_counter()
        cm.smooth_area(fixed=bnd.tolist(), kmax=100)
        return time.perf_counter() - t0, cm

    t_peer, cm = peer()
    Xc = np.array([cm.vertex_coordinates(v) for v in range(len(V5))])
    diff = np.abs(Xc - r5.vertices).max()
    ratio = t_peer / t_ours
    print(f"compas smooth_area 100 it, V={len(V5):,}: {t_peer:.3f} s")
    print(f"ours   same task (boundary fixed, no surface): {t_ours * 1e3:.1f} ms -> ratio {ratio:.0f}x "
          f"(max |difference| {diff:.1e})")  # fmt: skip
    print(f"ours   with surface projection and sliding boundaries: {t_ours_c * 1e3:.1f} ms "
          f"-> ratio {t_peer / t_ours_c:.0f}x")  # fmt: skip
    if args.check:
        ok = t_big < 2.0 and ratio >= 50
        print("check:", "ok" if ok else "FAILED")
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
