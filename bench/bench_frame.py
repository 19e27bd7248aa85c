"""Frame analysis and sizing speed (topofind.analysis), on one core.

Run: ``.venv/bin/python bench/bench_frame.py [--check] [--n 70] [--sizing-n 50]``.

1. One full analysis of a 71×71-node grid shell on a dome (5,041 nodes, 9,940 beams, 28,560 free
   DOF): the seven load cases G, G', S0..S4 (one factorisation, seven right-hand sides), the ten
   SLS/ULS combinations, deflection, utilisation and the first buckling factor of all five ULS
   combinations. The setup (sparsity pattern, unit matrices, load vectors) is timed apart and
   included in the total. Beside it, if PyNite (pip ``PyNiteFEA``) is installed, PyNite's
   ``analyze_linear`` alone on the same frame with one load case, and the ratio.
2. Sizing one design for one support condition (S355) at a few thousand nodes: the paper's
   t = 40 mm with thrust along the whole boundary (M1) and at the 4 corners (M3), and t = 10 mm
   on M1, where buckling governs (the most expensive case: a root-find on the buckling factor).

``--check`` fails (exit 1) unless the full analysis takes < 1.5 s and each sizing < 10 s.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, before numpy loads its BLAS
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from topofind.analysis.sizing import DesignProblem, size_diameter, support_conditions  # noqa: E402
from topofind.examples.domes import dome_grid  # noqa: E402


def corners(n: int) -> list[int]:
    return [0, n, (n + 1) * n, (n + 1) ** 2 - 1]


def full_analysis(n: int, D: float = 0.3, repeat: int = 3):
    nodes, elements, faces, boundary = dome_grid(n, span=30.0, rise=6.0)
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        prob = DesignProblem(nodes, elements, faces, support_conditions(boundary), t=0.04)
        t1 = time.perf_counter()
        ev = prob.evaluate(D, buckling=True)
        t2 = time.perf_counter()
        prob._modes = None
        ev0 = prob.evaluate(D, buckling=True, combinations=[prob.uls[0]])
        t3 = time.perf_counter()
        prob._modes = None
        prob.evaluate(D, buckling=False)
        t4 = time.perf_counter()
        row = (t2 - t0, t1 - t0, t4 - t3, t2 - t1 - (t4 - t3), t1 - t0 + t3 - t2, ev, ev0)
        if best is None or row[0] < best[0]:
            best = row
    return nodes, elements, boundary, prob, best


def pynite_static(nodes, elements, boundary, D: float = 0.3, t: float = 0.04):
    try:
        from Pynite import FEModel3D
    except ImportError:
        return None
    from topofind.analysis.sections import CHS, S355

    s = CHS(D, t)
    fe = FEModel3D()
    for k, (x, y, z) in enumerate(nodes):
        fe.add_node(f"N{k}", float(x), float(y), float(z))
    fe.add_material("S355", S355.E, S355.G, S355.E / (2 * S355.G) - 1, S355.rho)
    fe.add_section("chs", float(s.A), float(s.I), float(s.I), float(s.J))
    for e, (i, j) in enumerate(elements):
        fe.add_member(f"M{e}", f"N{i}", f"N{j}", "S355", "chs")
    for k in np.flatnonzero(boundary):
        fe.def_support(f"N{k}", True, True, True, False, False, False)
    for k in np.flatnonzero(~boundary):
        fe.add_node_load(f"N{k}", "FZ", -1e4)
    t0 = time.perf_counter()
    fe.analyze_linear(check_stability=False)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--n", type=int, default=70, help="bays per side of the analysis model")
    ap.add_argument("--sizing-n", type=int, default=50, help="bays per side of the sizing model")
    ap.add_argument("--no-pynite", action="store_true")
    args = ap.parse_args(argv)
    ok = True

    nodes, elements, boundary, prob, (total, setup, static, buck, one, ev, ev0) = full_analysis(args.n)
    s = prob.system
    print(f"full analysis, {s.n_nodes} nodes, {s.n_elements} beams, {s.n_free} free DOF, D = 300 mm, t = 40 mm:")
    print(f"  total {total:.3f} s = setup {setup:.3f} + static (factor, 7 cases, 10 combinations, forces, "
          f"utilisation) {static:.3f} + buckling of 5 ULS combinations {buck:.3f}"
          f"   [target < 1.5 s]")
    print(f"  with ULS0 buckling only: {one:.3f} s")
    print(f"  deflection {ev.deflection * 1e3:.3f} mm, utilisation {ev.utilisation:.3f}, "
          f"buckling factor {ev.buckling_factor:.4f} (ULS0 {ev0.buckling_factor:.4f})")
    ok &= total < 1.5
    if not args.no_pynite:
        tp = pynite_static(nodes, elements, boundary)
        if tp is None:
            print("  PyNite not installed (pip install PyNiteFEA): no comparison")
        else:
            print(f"  PyNite analyze_linear alone, 1 load case: {tp:.2f} s; ratio PyNite static / our full "
                  f"analysis {tp / total:.1f}x, / our static {tp / (setup + static):.1f}x")

    n = args.sizing_n
    nodes, elements, faces, boundary = dome_grid(n, span=30.0, rise=6.0)
    cases = (("M1 (whole boundary), t = 40 mm", None, 0.04), ("M3 (4 corners), t = 40 mm", corners(n), 0.04),
             ("M1, t = 10 mm", None, 0.01))
    for label, tp, t in cases:
        t0 = time.perf_counter()
        prob = DesignProblem(nodes, elements, faces, support_conditions(boundary, tp), t=t)
        res = size_diameter(prob, D_max=2.0)
        dt = time.perf_counter() - t0
        e = res.evaluation
        what = (f"D = {res.D * 1e3:.2f} mm, governed by {res.governing}, mass {res.mass / 1e3:.1f} t"
                if res.feasible else f"infeasible: {res.violated}")
        print(f"sizing {label}, {len(nodes)} nodes, {len(elements)} beams: {dt:.2f} s, {res.evaluations} analyses"
              f"   [target < 10 s]\n  {what}; deflection {e.deflection * 1e3:.2f} mm, utilisation "
              f"{e.utilisation:.3f}, buckling factor {e.buckling_factor:.3f}")
        ok &= dt < 10
    if args.check and not ok:
        print("FAILED: a target was missed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
