"""The exploration's speed targets (issue 5), on the shipped British Museum study.

1. One design at the default density: the geometry stage, then sizing for each support condition
   (target: under 10 s each), in this process.
2. The ``--quick`` study: one process against a pool of 2 workers (ratio), and the re-run from the
   cache (ratio to the first run); target: under 1 minute on 2 cores.
3. With ``--full``: the whole default study on 2 workers (target: under 10 minutes).

Run: ``python bench/bench_explore.py [--full]`` (``make bench`` runs parts 1 and 2).
"""

from __future__ import annotations

import sys
import tempfile
import time

from topofind.executors import SerialExecutor, open_executor
from topofind.exploration.pipeline import GeometryTask, SizingTask, Structure, run_geometry, run_sizing
from topofind.exploration.run import explore, start_topology
from topofind.exploration.study import british_museum_study
from topofind.formats.topofind_json import mesh_to_dict


def one_design(study) -> bool:
    start, _ = start_topology(study)
    task = GeometryTask(start=mesh_to_dict(start), source=study.source, target_length=study.target_length,
                        pattern=study.pattern, relax_iterations=study.relax_iterations, damping=study.damping,
                        planarity=study.planarity)
    structure = Structure(study.thickness, study.deflection_limit, study.utilisation, study.D_max)
    t0 = time.perf_counter()
    geo = run_geometry(task)
    tg = time.perf_counter() - t0
    n = geo.counts
    print(f"design 0 at {study.target_length} m: {n['dense_vertices']} nodes, {n['beams']} beams; geometry {tg:.2f} s")
    ok = True
    for c in study.condition_names:
        t0 = time.perf_counter()
        out = run_sizing(SizingTask(c, study.conditions[c], geo, structure))
        dt = time.perf_counter() - t0
        ok &= dt < 10
        print(f"  sizing {c}: {dt:5.2f} s ({out.evaluations} analyses, {out.governing}, "
              f"D = {out.D * 1e3:.0f} mm, {out.mass:.0f} t)   target < 10 s: {'met' if dt < 10 else 'MISSED'}")
    return ok


def quick_study(study) -> bool:
    with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
        t0 = time.perf_counter()
        explore(study, a, SerialExecutor(), quick=True, report=False)
        serial = time.perf_counter() - t0
        with open_executor("process", 2) as (pool, _):
            t0 = time.perf_counter()
            explore(study, b, pool, quick=True, report=False)
            pooled = time.perf_counter() - t0
            t0 = time.perf_counter()
            again = explore(study, b, pool, quick=True, report=False)
            cached = time.perf_counter() - t0
            t0 = time.perf_counter()
            explore(study, b, pool, quick=True)
            report = time.perf_counter() - t0 - cached
    total = pooled + report
    print(f"--quick study, {len(study.designs)} designs: 1 process {serial:.1f} s, 2 workers {pooled:.1f} s, "
          f"ratio {serial / pooled:.2f}; the report {report:.1f} s more; target < 60 s: "
          f"{'met' if total < 60 else 'MISSED'} ({total:.1f} s)")
    print(f"  re-run from the cache: {cached:.1f} s ({again.computed} stages computed, {again.cached} cached), "
          f"ratio to the first run {cached / pooled:.2f}")
    return total < 60


def full_study(study) -> bool:
    with tempfile.TemporaryDirectory() as folder, open_executor("process", 2) as (pool, _):
        t0 = time.perf_counter()
        outcome = explore(study, folder, pool)
        dt = time.perf_counter() - t0
    ok = len(outcome.records) - len(outcome.failed)
    print(f"full study, {len(study.designs)} designs x {len(study.metric_names)} metrics on 2 workers: {dt:.0f} s "
          f"({ok} complete); target < 600 s: {'met' if dt < 600 else 'MISSED'}")
    return dt < 600


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    study = british_museum_study()
    ok = one_design(study) & quick_study(study)
    if "--full" in argv:
        ok &= full_study(study)
    if not ok:
        print("FAILED: a target was missed")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
