"""Inverted faces over the 1,680 orders of rule I at the 8 boundary B points of topology 0 (issue 11).

The rewrite core measured that rule I applied at four of the eight boundary B points of topology 0
(the rectangle's 3-valent boundary vertices), in every order, gives 1,680 sequences. Each is run
here through the pipeline of a design at the British Museum study's quick density (target length
5 m, 100 relaxation iterations, the Tutte embedding and the fold guard), and the faces inverted in
plan after densification and relaxation are counted. Not a timing: a count, run by hand (``make
bench`` does not run it; CI keeps a derandomised subset in tests/geometry/test_embedding.py).

Run: ``.venv/bin/python bench/count_folds_orders_of_I.py [--step N] [--target-length L] [--iterations K]``
(``--step 210`` runs the 8 orders CI runs). Prints one line per order with a fold, and the totals.
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time

from topofind.engine import apply_rule
from topofind.engine.library import builtin_library
from topofind.errors import RewriteError, RuleRefused
from topofind.exploration.pipeline import geometry_task_for_tests, run_geometry
from topofind.exploration.run import start_topology
from topofind.exploration.study import british_museum_study
from topofind.formats.topofind_json import mesh_to_dict


def b_points(mesh) -> list[int]:
    """The 8 boundary B points of topology 0: the rectangle's 3-valent boundary vertices."""
    return [k for k in sorted(mesh.vertex) if mesh.is_boundary_vertex(k) and mesh.valence(k) == 3
            and sum(c * c for c in mesh.xyz(k)[:2]) > 30.0**2]


def apply_I(mesh, b, rule) -> None:
    """I at B point ``b``: its site is the edge to its interior neighbour at that moment."""
    inner = sorted(w for w in mesh.neighbours(b) if not mesh.is_boundary_edge(b, w))
    apply_rule(mesh, rule, (b, inner[0]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=int, default=1, help="run every STEP-th order (default: all 1,680)")
    ap.add_argument("--target-length", type=float, default=5.0, help="densification target length (the study's quick 5 m)")
    ap.add_argument("--iterations", type=int, default=100, help="relaxation iterations (the study's 100)")
    args = ap.parse_args(argv)

    study = british_museum_study()
    start = start_topology(study)[0]
    rule = builtin_library()["I"]
    points = b_points(start)
    orders = list(itertools.permutations(range(len(points)), 4))
    print(f"B points {points}; {len(orders):,} orders of I at 4 of them; running every {args.step}: "
          f"target length {args.target_length} m, {args.iterations} iterations", flush=True)
    run = refused = folded_designs = inverted = 0
    worst = 0.0
    t0 = time.perf_counter()
    for order in orders[:: args.step]:
        mesh = start.copy()
        try:
            for i in order:
                apply_I(mesh, points[i], rule)
        except (RewriteError, RuleRefused):
            refused += 1
            continue
        task = geometry_task_for_tests(mesh_to_dict(mesh), source={"example": "british-museum"},
                                       target_length=args.target_length, relax_iterations=args.iterations)
        counts = run_geometry(task).counts
        run += 1
        worst = max(worst, counts["max_boundary_distance"])
        if counts["inverted_faces"]:
            folded_designs += 1
            inverted += counts["inverted_faces"]
            print(f"order {[points[i] for i in order]}: {counts['inverted_faces']} inverted faces", flush=True)
        if (run + refused) % 100 == 0:
            print(f"  {run + refused} orders: {folded_designs} with a fold, {inverted} inverted faces "
                  f"({time.perf_counter() - t0:.0f} s)", flush=True)
    print(f"{run:,} orders run ({refused} refused: a strip would cross itself), {folded_designs} with a fold, "
          f"{inverted} inverted faces in all; boundary vertices within {worst:.2g} m of their curve; "
          f"{time.perf_counter() - t0:.0f} s", flush=True)
    return 1 if inverted else 0


if __name__ == "__main__":
    sys.exit(main())
