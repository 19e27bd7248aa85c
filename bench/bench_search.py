"""The search's measured goal on the British Museum (issue 14), at the quick density.

For each objective set: the 16 Table 1 designs are explored first (the baseline, timed, and
their stage results cached), then `topofind.search` runs with the budget in the same folder (the
study's designs seed it, from the cache). Printed: the normalised hypervolume of the 16 and of
the found front (normalised by the 16 designs' ranges, reference 1.1 x their worst), their
ratio (goal >= 1.3), the front's designs isomorphic to none of the 16 (goal >= 3), the wall time
(goal < 10 min on 2 cores) and its ratio to the 16 designs' explore in the same run, the load.

``--compare`` runs Optuna's NSGA-II and pymoo's NSGA-II on the same genome, evaluator, seeds
and budget, and prints the hypervolume each reaches, the front's new designs, the wall time and
the libraries' own time per trial (Optuna's calls timed inside the run, journal file included).

    python bench/bench_search.py                      # (S, M2), 200 evaluations
    python bench/bench_search.py --objectives C,S,M1 --budget 200
    python bench/bench_search.py --compare --budget 100 --alphabet A,B,C,D,E,F,G,H,I,J,K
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
from topofind.search.pareto import hypervolume, normaliser


def table1_points(records, objectives) -> list:
    """The 16 designs' objective values (every design whose objectives were computed, folded or not)."""
    return [[r.value(o) for o in objectives] for r in records if all(r.value(o) is not None for o in objectives)]


def hv_of(points, baseline) -> float:
    scale, ref = normaliser(baseline)
    return hypervolume(scale(points), ref)


def minmax_hv(points, baseline) -> float:
    """The hypervolume under the other reading of the normalisation: each objective mapped to
    [0, 1] by the baseline's best and worst, the reference at 1.1 (the worst plus a tenth of the
    range, where `normaliser` puts it at 1.1 x the worst value)."""
    B = np.asarray(baseline, float)
    lo, span = B.min(axis=0), np.where(np.ptp(B, axis=0) > 0, np.ptp(B, axis=0), 1.0)
    return hypervolume((np.asarray(points, float).reshape(-1, B.shape[1]) - lo) / span, np.full(B.shape[1], 1.1))


def baseline_run(study, objectives, folder, executor):
    import dataclasses

    from topofind.search.evaluate import objective_conditions

    sub = dataclasses.replace(study, conditions=objective_conditions(study, objectives))
    t0 = time.perf_counter()
    out = explore(sub, folder, executor, quick=True, report=False)
    return time.perf_counter() - t0, table1_points(out.records, objectives)


def goal(objectives, budget, workers, seed, folder, max_steps=6, population=20, alphabet=None, extend=None, screen=None,
         probe=None, neighbours=None):
    study = british_museum_study()
    config = SearchConfig(objectives=tuple(objectives), max_steps=max_steps, population=population,
                          alphabet=tuple(alphabet) if alphabet else None, extend=extend, screen=screen, probe=probe,
                          neighbours=neighbours)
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
    import topofind.search.loop as loop

    tagged = "told to NSGA-II as its first generation" if loop.seed_generation("nsga2") else "told untagged (never bred from)"
    print(f"the study's designs {tagged}")
    print(f"({', '.join(objectives)}), {budget} evaluations, alphabet {','.join(plan.alphabet)}, max_steps {max_steps}, "
          f"population {population}, extend {plan.config.extend:g}, screen {plan.config.screen}, probe {plan.config.probe}, seed {seed}, "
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
    if plan.config.screen:
        sc = outcome.screening
        print(f"  screening: {sc['children']} children chosen among {sc['decoded']} candidates decoded, "
              f"{sc['known']} of them passed over (known topology or too many faces), in {sc['seconds']:.1f} s; "
              f"{sc['probed']} probed (geometry run), {sc['probes_invalid']} of them invalid (folded or failed); "
              f"{sc['neighbours']} one-step extensions of the front decoded")
    ideal = np.min(np.asarray(base, float), axis=0)
    ok = np.asarray([t["values"] for t in outcome.trials if t["values"] is not None and t["status"] == "ok"], float)
    print(f"  one design at the 16's best of every objective at once ({', '.join(f'{v:.4g}' for v in ideal)}) "
          f"would give {hv_of([ideal], base) / hv_base:.3f} x (not a ceiling: a front may go beyond the 16's best); "
          "the trials' best per objective: "
          + ", ".join(f"{o} {v:.4g}" for o, v in zip(objectives, ok.min(axis=0))))
    mm = minmax_hv(front, base) / minmax_hv(base, base)
    print(f"  the same fronts with min-max normalisation (reference 1.1 in units of the 16's ranges from their best, "
          f"not the issue's 1.1 x their worst): ratio {mm:.3f}")
    for t in outcome.front_trials:
        print(f"    {t['name']:>10} " + " ".join(f"{o}={v:.4g}" for o, v in zip(objectives, t["values"])) + f"  {t['sequence']}")
    return hv_front / hv_base


# ------------------------------------------------------------------------- the comparison


def _encode(genome, alphabet) -> list:
    """A genome as pymoo's real vector: per gene the rule's slot, u, the scope's half of [0, 1)."""
    return [v for r, u, scope in genome
            for v in ((alphabet.index(r) + 0.5) / len(alphabet), u, 0.75 if scope == "orbit" else 0.25)]


def _decode_x(x, alphabet, k) -> list:
    return [(alphabet[min(int(x[3 * i] * len(alphabet)), len(alphabet) - 1)], float(x[3 * i + 1]),
             "orbit" if x[3 * i + 2] >= 0.5 else "site") for i in range(k)]


def run_pymoo(plan, folder, executor, population):
    """pymoo's NSGA-II by ask and tell on the same genome (rule and scope genes as numbers in
    [0, 1)). Its first population is the study's designs a genome writes (their records told,
    not evaluated again, as the Optuna run tells them) and random genomes; pymoo's own time is
    its ask and tell."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.core.termination import NoTermination

    from topofind.search.evaluate import Evaluator
    from topofind.search.genome import OFF, SiteMemo, decode, genome_of_sequence
    from topofind.search.loop import _candidate, _design_candidate

    k, alphabet = plan.config.max_steps, [OFF, *plan.alphabet]
    problem = Problem(n_var=3 * k, n_obj=len(plan.config.objectives), n_ieq_constr=1, xl=0.0, xu=1.0 - 1e-9)
    memo = SiteMemo()
    evaluator = Evaluator(plan.study, plan.config.objectives, folder, executor, quick=True, start=plan.start)
    seeds, genomes = [], []
    for name, sequence, mesh in plan.seeds:
        seeds.append(_design_candidate(f"study-{name}", sequence, mesh, "study"))
        genomes.append(genome_of_sequence(plan.start, sequence, plan.library, k, memo))
    trials = evaluator.evaluate(seeds)
    told = [(np.asarray(_encode(g, alphabet)), rec) for g, rec in zip(genomes, trials)
            if g is not None and all(r in alphabet for r, _, _ in g)]
    x0 = [x for x, _ in told][:population]
    rng = np.random.default_rng(plan.seed)
    while len(x0) < population:
        x0.append(rng.random(3 * k))
    algorithm = NSGA2(pop_size=population, sampling=np.array(x0))
    algorithm.setup(problem, termination=NoTermination(), seed=plan.seed, verbose=False)
    library_time, n = 0.0, 0

    def score(r):
        return (r["values"] if r["values"] is not None else [1e12] * problem.n_obj,
                [r["violation"] if r["values"] is not None else 1.0])

    while len(trials) < plan.budget:
        t0 = time.perf_counter()
        pop = algorithm.ask()
        library_time += time.perf_counter() - t0
        X = pop.get("X")
        known = [next((rec for x, rec in told if np.array_equal(x, row)), None) for row in X]
        fresh = [i for i, rec in enumerate(known) if rec is None][: plan.budget - len(trials)]
        cands = []
        for i in fresh:
            genome = _decode_x(X[i], alphabet, k)
            d = decode(plan.start, genome, plan.library, memo)
            cands.append(_candidate(f"p{n:04d}", d, "search", genome))
            n += 1
        recs = evaluator.evaluate(cands)
        trials += recs
        for i, rec in zip(fresh, recs):
            known[i] = rec
        if any(rec is None for rec in known):
            break  # the budget ended inside this generation
        F, G = zip(*(score(r) for r in known))
        t0 = time.perf_counter()
        pop.set("F", np.array(F), "G", np.array(G))
        algorithm.tell(infills=pop)
        library_time += time.perf_counter() - t0
        told = []  # only the first population holds the seeds
    return trials, library_time


class _OptunaClock:
    """Seconds spent inside Optuna's own calls during a search (ask, tell, told trials, user
    attributes, the study's creation and the samplers' construction), outermost calls only."""

    def __init__(self):
        self.seconds, self._depth, self._undo = 0.0, 0, []

    def _wrap(self, owner, name):
        original = getattr(owner, name)

        def timed(*a, **kw):
            self._depth += 1
            t0 = time.perf_counter()
            try:
                return original(*a, **kw)
            finally:
                self._depth -= 1
                if self._depth == 0:
                    self.seconds += time.perf_counter() - t0

        setattr(owner, name, timed)
        self._undo.append((owner, name, original))

    def __enter__(self):
        import optuna

        import topofind.search.loop as loop

        for name in ("ask", "tell", "add_trial", "set_user_attr", "get_trials"):
            self._wrap(optuna.study.Study, name)
        for name in ("set_constraint", "set_user_attr"):
            self._wrap(optuna.trial.Trial, name)
        self._wrap(optuna, "create_study")
        self._wrap(loop, "make_sampler")
        return self

    def __exit__(self, *exc):
        for owner, name, original in reversed(self._undo):
            setattr(owner, name, original)


def compare(budget, workers, seed, folder, population=20, objectives=("S", "M2"), alphabet=None, max_steps=6):
    from topofind.search.loop import front_of

    study = british_museum_study()
    # plain NSGA-II against plain NSGA-II: no local moves, no screening
    config = SearchConfig(objectives=tuple(objectives), population=population, max_steps=max_steps,
                          alphabet=tuple(alphabet) if alphabet else None, extend=0.0, screen=0)
    rows = []
    load0 = os.getloadavg()[0]
    with open_executor("process", workers) as (executor, where):
        t_base, base = baseline_run(study, objectives, folder, executor)
        for lib in ("optuna", "pymoo"):
            plan = prepare(study, config, sampler="nsga2", seed=seed, budget=budget, quick=True)
            sub = folder / lib
            shutil.copytree(folder / ".cache", sub / ".cache", dirs_exist_ok=True)
            t0 = time.perf_counter()
            if lib == "optuna":
                with _OptunaClock() as clock:
                    trials = search(plan, sub, executor).trials
                lib_t = clock.seconds
            else:
                trials, lib_t = run_pymoo(plan, sub, executor, population)
            wall = time.perf_counter() - t0
            front = [trials[i] for i in front_of(trials)]
            new = sum(t["origin"] == "search" for t in front)
            searched = [t for t in trials if t["origin"] == "search"]
            distinct = len({t["certificate"] for t in searched if not t.get("duplicate_of")})
            rows.append((lib, hv_of([t["values"] for t in front], base) / hv_of(base, base), len(front), new, wall,
                         lib_t / max(1, len(trials)), len(searched), distinct))
    print(f"Optuna against pymoo, NSGA-II, ({', '.join(objectives)}), {budget} evaluations (the study's designs among "
          f"them), alphabet {','.join(plan.alphabet)}, max_steps {max_steps}, population {population}, seed {seed}, "
          f"{where}, load average {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end; "
          f"the 16 designs explored in {t_base:.0f} s")
    for lib, ratio, nf, new, wall, per, n, distinct in rows:
        print(f"  {lib:>6}: hypervolume {ratio:.3f} x the 16 designs', front of {nf} ({new} isomorphic to none of the 16), "
              f"{n} searched trials ({distinct} new topologies), {wall:.0f} s, library {per * 1e3:.1f} ms per trial")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--objectives", default="S,M2")
    p.add_argument("--budget", type=int, default=200)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-steps", type=int, default=6)
    p.add_argument("--population", type=int, default=20)
    p.add_argument("--alphabet", help="the rules a step may use, A,B,... (default: every rule of the study)")
    p.add_argument("--extend", type=float, default=None,
                   help="the share of NSGA-II's children that are a front member plus one step (default: the search's, 0.5)")
    p.add_argument("--screen", type=int, default=None,
                   help="each NSGA-II child the best of K candidates by the surrogate (default: the search's, 16; 0: off)")
    p.add_argument("--neighbours", type=int, default=None,
                   help="probed: this many one-step extensions of the front probed a generation")
    p.add_argument("--probe", type=int, default=None,
                   help="of each child's screened candidates, the R best get their geometry run (default: the search's)")
    p.add_argument("--compare", action="store_true")
    p.add_argument("--untagged-seeds", action="store_true",
                   help="tell the study's designs to NSGA-II without its generation key, as before the fix (they "
                        "are then never bred from): to measure what the fix does")
    p.add_argument("-o", "--output", help="keep the run's folder here (default: a temporary folder)")
    args = p.parse_args(argv)
    if args.untagged_seeds:
        import topofind.search.loop as loop

        loop.seed_generation = lambda kind: {}
    folder = Path(args.output or tempfile.mkdtemp(prefix="bench-search-"))
    try:
        if args.compare:
            compare(args.budget, args.workers, args.seed, folder, args.population, tuple(args.objectives.split(",")),
                    args.alphabet.split(",") if args.alphabet else None, args.max_steps)
        else:
            goal(args.objectives.split(","), args.budget, args.workers, args.seed, folder, args.max_steps, args.population,
                 args.alphabet.split(",") if args.alphabet else None, args.extend, args.screen, args.probe,
                 args.neighbours)
    finally:
        if not args.output:
            shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
