"""The search's measured goal on the British Museum (issue 14), at the quick density.

For each objective set: the 16 Table 1 designs are explored first (the baseline, timed, and
their stage results cached), then `topofind.search` runs with the budget in the same folder (the
study's designs seed it, from the cache). Printed: the normalised hypervolume of the 16 and of
the found front (normalised by the 16 designs' ranges, reference 1.1 x their worst), their
ratio (goal >= 1.3), the front's designs isomorphic to none of the 16 (goal >= 3), the wall time
(goal < 10 min on 2 cores) and its ratio to the 16 designs' explore in the same run, the load.

``--compare`` runs Optuna's NSGA-II and pymoo's NSGA-II on the same genome, evaluator, seeds
and budget, and prints the hypervolume each reaches and the libraries' own time per trial.

    python bench/bench_search.py                      # (S, M2), 200 evaluations
    python bench/bench_search.py --objectives C,S,M1 --budget 200
    python bench/bench_search.py --compare --budget 60
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from topofind.executors import open_executor
from topofind.exploration.run import explore
from topofind.exploration.study import british_museum_study
from topofind.search.config import SearchConfig
from topofind.search.loop import prepare, search
from topofind.search.pareto import hypervolume, non_dominated, normaliser


def table1_points(records, objectives) -> list:
    """The 16 designs' objective values (every design whose objectives were computed, folded or not)."""
    return [[r.value(o) for o in objectives] for r in records if all(r.value(o) is not None for o in objectives)]


def hv_of(points, baseline) -> float:
    scale, ref = normaliser(baseline)
    return hypervolume(scale(points), ref)


def baseline_run(study, objectives, folder, executor):
    import dataclasses

    from topofind.search.evaluate import objective_conditions

    sub = dataclasses.replace(study, conditions=objective_conditions(study, objectives))
    t0 = time.perf_counter()
    out = explore(sub, folder, executor, quick=True, report=False)
    return time.perf_counter() - t0, table1_points(out.records, objectives)


def goal(objectives, budget, workers, seed, folder, max_steps=6, population=20, alphabet=None):
    study = british_museum_study()
    config = SearchConfig(objectives=tuple(objectives), max_steps=max_steps, population=population,
                          alphabet=tuple(alphabet) if alphabet else None)
    load0 = os.getloadavg()[0]
    with open_executor("process", workers) as (executor, where):
        t_base, base = baseline_run(study, objectives, folder, executor)
        t0 = time.perf_counter()
        plan = prepare(study, config, sampler="nsga2", seed=seed, budget=budget, quick=True)
        outcome = search(plan, folder, executor)
        t_search = time.perf_counter() - t0
    front = [t["values"] for t in outcome.front_trials]
    hv_base, hv_front = hv_of(base, base), hv_of(front, base)
    new = [t for t in outcome.front_trials if t["origin"] == "search"]
    print(f"({', '.join(objectives)}), {budget} evaluations, alphabet {','.join(plan.alphabet)}, max_steps {max_steps}, "
          f"population {population}, seed {seed}, "
          f"{where}, load average {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end")
    print(f"  the 16 Table 1 designs: hypervolume {hv_base:.4f} ({len(base)} with these objectives), explored in {t_base:.1f} s")
    print(f"  the search's front:     hypervolume {hv_front:.4f}, {len(front)} designs, {len(new)} isomorphic to none of the 16")
    print(f"  ratio {hv_front / hv_base:.3f} (goal >= 1.3); search {t_search:.0f} s = {t_search / 60:.1f} min (goal < 10), "
          f"{t_search / t_base:.1f} x the 16 designs' explore; stages {outcome.stages}")
    searched = [t for t in outcome.trials if t["origin"] == "search"]
    fates = {}
    for t in searched:
        kind = "duplicate" if t.get("duplicate_of") else "ok" if t["status"] == "ok" else \
            "folded" if "folded" in t["status"] else "no step applied" if not t["sequence"] else "other violation"
        fates[kind] = fates.get(kind, 0) + 1
    print(f"  the {len(searched)} searched trials: {fates}")
    ideal = np.min(np.asarray(base, float), axis=0)
    ok = np.asarray([t["values"] for t in outcome.trials if t["values"] is not None and t["status"] == "ok"], float)
    print(f"  ceiling: one design at the 16's best of every objective at once ({', '.join(f'{v:.4g}' for v in ideal)}) "
          f"would give {hv_of([ideal], base) / hv_base:.3f} x; the trials' best per objective: "
          + ", ".join(f"{o} {v:.4g}" for o, v in zip(objectives, ok.min(axis=0))))
    for t in outcome.front_trials:
        print(f"    {t['name']:>10} " + " ".join(f"{o}={v:.4g}" for o, v in zip(objectives, t["values"])) + f"  {t['sequence']}")
    return hv_front / hv_base


# ------------------------------------------------------------------------- the comparison


def run_pymoo(plan, folder, executor, population):
    """pymoo's NSGA-II by ask and tell on the same genome (rule and scope genes as numbers in [0, 1))."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.core.termination import NoTermination

    from topofind.search.evaluate import Evaluator
    from topofind.search.genome import OFF, SiteMemo, decode, genome_of_sequence
    from topofind.search.loop import _candidate

    k, alphabet = plan.config.max_steps, [OFF, *plan.alphabet]
    problem = Problem(n_var=3 * k, n_obj=len(plan.config.objectives), n_ieq_constr=1, xl=0.0, xu=1.0 - 1e-9)
    memo = SiteMemo()
    evaluator = Evaluator(plan.study, plan.config.objectives, folder, executor, quick=True, start=plan.start)
    seeds, x0 = [], []
    for name, sequence, mesh in plan.seeds:
        seeds.append(_candidate(plan, f"study-{name}", sequence, mesh, "study"))
        g = genome_of_sequence(plan.start, sequence, plan.library, k, memo)
        if g is not None:
            x0.append([v for r, u, scope in g
                       for v in ((alphabet.index(r) + 0.5) / len(alphabet), u, 0.75 if scope == "orbit" else 0.25)])
    trials = evaluator.evaluate(seeds)
    while len(x0) < population:
        x0.append(np.random.default_rng(len(x0) + plan.seed).random(3 * k))
    algorithm = NSGA2(pop_size=population, sampling=np.array(x0[:population]))
    algorithm.setup(problem, termination=NoTermination(), seed=plan.seed, verbose=False)
    library_time = 0.0
    n = 0
    while len(trials) < plan.budget:
        t0 = time.perf_counter()
        pop = algorithm.ask()
        library_time += time.perf_counter() - t0
        X = pop.get("X")[: plan.budget - len(trials)]
        cands = []
        for x in X:
            genome = [(alphabet[min(int(x[3 * i] * len(alphabet)), len(alphabet) - 1)], float(x[3 * i + 1]),
                       "orbit" if x[3 * i + 2] >= 0.5 else "site") for i in range(k)]
            d = decode(plan.start, genome, plan.library, memo)
            cands.append(_candidate(plan, f"p{n:04d}", d.sequence, d.mesh, "search", genome, d.steps))
            n += 1
        recs = evaluator.evaluate(cands)
        trials += recs
        F = np.array([r["values"] if r["values"] is not None else [1e12] * problem.n_obj for r in recs])
        G = np.array([[r["violation"] if r["values"] is not None else 1.0] for r in recs])
        if len(recs) < len(pop):
            break
        t0 = time.perf_counter()
        pop.set("F", F, "G", G)
        algorithm.tell(infills=pop)
        library_time += time.perf_counter() - t0
    return trials, library_time


def compare(budget, workers, seed, folder, population=10, objectives=("S", "M2")):
    study = british_museum_study()
    config = SearchConfig(objectives=tuple(objectives), population=population)
    rows = []
    with open_executor("process", workers) as (executor, where):
        t_base, base = baseline_run(study, objectives, folder, executor)
        for lib in ("optuna", "pymoo"):
            plan = prepare(study, config, sampler="nsga2", seed=seed, budget=budget, quick=True)
            t0 = time.perf_counter()
            if lib == "optuna":
                sub = folder / "optuna"
                shutil.copytree(folder / ".cache", sub / ".cache", dirs_exist_ok=True)
                trials = search(plan, sub, executor).trials
                lib_t = _optuna_seconds(plan, population) * len(trials)
            else:
                sub = folder / "pymoo"
                shutil.copytree(folder / ".cache", sub / ".cache", dirs_exist_ok=True)
                trials, lib_t = run_pymoo(plan, sub, executor, population)
            wall = time.perf_counter() - t0
            ok = [t["values"] for t in trials if t["values"] is not None and t["status"] == "ok"]
            front = [ok[i] for i in non_dominated(ok)]
            rows.append((lib, hv_of(front, base) / hv_of(base, base), len(front), wall, lib_t / max(1, len(trials))))
    print(f"Optuna against pymoo, NSGA-II, ({', '.join(objectives)}), {budget} evaluations (16 of them the Table 1 "
          f"designs), population {population}, {where}, load average {os.getloadavg()[0]:.1f}")
    for lib, ratio, nf, wall, per in rows:
        print(f"  {lib:>6}: hypervolume {ratio:.3f} x the 16 designs', front of {nf}, {wall:.0f} s, "
              f"library {per * 1e3:.1f} ms per trial")


def _optuna_seconds(plan, population, trials=200):
    """Optuna's own seconds per trial (ask + tell into the journal file, the search's default)."""
    from profile_search import optuna_seconds  # bench/ is the script's folder

    from topofind.search.samplers import journal_storage

    with tempfile.TemporaryDirectory() as tmp:
        return optuna_seconds(plan, journal_storage(f"{tmp}/x.journal"), trials, population)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--objectives", default="S,M2")
    p.add_argument("--budget", type=int, default=200)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-steps", type=int, default=6)
    p.add_argument("--population", type=int, default=20)
    p.add_argument("--alphabet", help="the rules a step may use, A,B,... (default: every rule of the study)")
    p.add_argument("--compare", action="store_true")
    p.add_argument("-o", "--output", help="keep the run's folder here (default: a temporary folder)")
    args = p.parse_args(argv)
    folder = Path(args.output or tempfile.mkdtemp(prefix="bench-search-"))
    try:
        if args.compare:
            compare(args.budget, args.workers, args.seed, folder, objectives=tuple(args.objectives.split(",")))
        else:
            goal(args.objectives.split(","), args.budget, args.workers, args.seed, folder, args.max_steps, args.population,
                 args.alphabet.split(",") if args.alphabet else None)
    finally:
        if not args.output:
            shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
