"""Form-finding speed: sparse FDM on ~5,000 nodes, beside a dense numpy solve of the same system.

Run: ``.venv/bin/python bench/bench_formfind.py [--check]``.

compas 2.x has no force density solver (``compas.numerical`` is gone; FDM lives in the separate
compas_fd package), so the in-run baseline is a dense ``numpy.linalg.solve`` (LAPACK) of the same
D_n X_n = P_n - D_f X_f system, assembled sparse. Timings cover assembly, factorisation and the three solves (best
of several runs); the fixed-plan thrust network on the same mesh is printed too.

``--check`` fails (exit 1) unless the sparse FDM takes < 50 ms.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from _timing import best_of  # noqa: E402 - bench/ is the script's folder

from topofind.formfinding import connectivity_matrix, fdm, thrust_network, tributary_loads
from topofind.relaxation import PolyMesh


def dense_fdm(X, E, fixed, q, P):
    """The same system, assembled sparse and solved dense (numpy.linalg.solve, LAPACK gesv)."""
    import scipy.sparse as sp

    n = len(X)
    C = connectivity_matrix(E, n)
    free = np.flatnonzero(~fixed)
    fix = np.flatnonzero(fixed)
    Cn, Cf = C[:, free], C[:, fix]
    CtQ = Cn.T @ sp.diags(q)
    Dn = (CtQ @ Cn).toarray()
    Df = CtQ @ Cf
    out = X.copy()
    out[free] = np.linalg.solve(Dn, P[free] - Df @ X[fix])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--n", type=int, default=70, help="grid of n x n quads ((n+1)² nodes; 70 -> 5,041)")
    args = ap.parse_args(argv)
    m = PolyMesh.grid(args.n, args.n, size=(30.0, 30.0))
    X, E, fixed = m.vertices, m.edges, m.boundary_mask()
    P = np.column_stack([np.zeros((len(X), 2)), tributary_loads(X, m, 1.0)])
    q = np.full(len(E), -1.0)
    t_sp, res = best_of(lambda: fdm(X, E, fixed, q=q, loads=P), 20)
    t_dn, Xd = best_of(lambda: dense_fdm(X, E, fixed, q, P), 2)
    diff = np.abs(Xd - res.vertices).max()
    print(f"ours   sparse FDM, {len(X):,} nodes, {len(E):,} edges: {t_sp * 1e3:.1f} ms "
          f"(z max {res.vertices[:, 2].max():.4f} m, residual {res.residual:.1e})")  # fmt: skip
    print(f"dense  numpy.linalg.solve of the same system: {t_dn * 1e3:.0f} ms -> ratio {t_dn / t_sp:.0f}x "
          f"(max |difference| {diff:.1e})")  # fmt: skip
    t_tna, tn = best_of(lambda: thrust_network(m, load=1.0, target_height=6.0), 3)
    print(f"ours   thrust network (fixed plan, target 6 m, {tn.iterations} self-weight iterations): "
          f"{t_tna * 1e3:.0f} ms (horizontal residual {tn.residual_h:.1e} kN)")  # fmt: skip
    if args.check:
        ok = t_sp < 0.05
        print("check:", "ok" if ok else "FAILED")
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
