"""Decomposition speed: boundary samples -> coarse mesh, beside scipy's Delaunay alone.

Run: ``.venv/bin/python bench/bench_decompose.py [--check]``. The British Museum domain is sampled
at about 1k, 10k and 100k boundary samples; each line gives the best of a few runs of the whole
decomposition, of the Delaunay triangulation of the same samples alone (with the same seeded
jitter as the pipeline: Qhull is ~20x slower on exactly collinear/co-circular samples), and their
ratio.
``--check`` fails (exit 1) unless 10k samples take < 0.5 s with a ratio < 10.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from _timing import best_time  # noqa: E402 - bench/ is the script's folder
from scipy.spatial import Delaunay

from topofind.examples.british_museum import british_museum_domain
from topofind.geometry.decomposition import decompose
from topofind.geometry.medial_axis import delaunay_input


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--sizes", default="1000,10000,100000")
    args = ap.parse_args(argv)
    dom = british_museum_domain()
    per = dom.perimeter()
    rows = []
    print(f"{'samples':>8} {'triangles':>9} {'decompose s':>12} {'delaunay s':>11} {'ratio':>6}  mesh")
    for n in [int(s) for s in args.sizes.split(",")]:
        spacing = per / n
        repeat = 5 if n <= 20000 else 2
        dec = decompose(dom, spacing=spacing)
        t_dec = best_time(lambda: decompose(dom, spacing=spacing), repeat)
        xy = dec.samples.xy
        t_del = best_time(lambda: Delaunay(delaunay_input(xy)), repeat)  # as the pipeline calls it
        m = dec.mesh
        rows.append((dec.samples.n, t_dec, t_del))
        print(
            f"{dec.samples.n:>8} {len(dec.triangulation.tri):>9} {t_dec:>12.4f} {t_del:>11.4f} {t_dec / t_del:>6.2f}  "
            f"V={m.number_of_vertices()} E={m.number_of_edges()} F={m.number_of_faces()}"
        )
    if len(rows) >= 2:
        (n0, a, _), (n1, b, _) = rows[0], rows[-1]
        print(f"scaling {n0} -> {n1}: time x{b / a:.1f} for samples x{n1 / n0:.1f} "
              f"(n log n predicts x{(n1 * np.log(n1)) / (n0 * np.log(n0)):.1f})")
    if args.check:
        ten = [r for r in rows if 8000 <= r[0] <= 12000]
        if not ten or ten[0][1] >= 0.5 or ten[0][1] / ten[0][2] >= 10:
            print("FAIL: 10k samples must decompose in < 0.5 s at < 10 x the Delaunay alone")
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
