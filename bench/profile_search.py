"""Where a search evaluation's time goes, and what becomes of random genomes (issue 14).

Decodes ``--n`` random genomes of the British Museum search (the sampler's own distribution:
each gene a uniform rule or off, a uniform site number, and the orbit flag when the genome has
it), evaluates the distinct ones through the search's `Evaluator` (explore's stages at the quick
density), and prints the seconds per evaluation of each part (decode, geometry + sizing,
Optuna's ask and tell against each storage) and the fractions of trials that are refused
(no step applied), duplicates, folded or failed.

    python bench/profile_search.py --n 40
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

from topofind.executors import open_executor
from topofind.exploration.study import british_museum_study
from topofind.search.config import SearchConfig
from topofind.search.evaluate import Evaluator
from topofind.search.genome import SiteMemo, decode
from topofind.search.loop import _candidate, prepare
from topofind.search.samplers import genome_from_params, genome_space, make_sampler, require_optuna


def random_genomes(plan, n, seed):
    optuna = require_optuna()
    space = genome_space(plan.alphabet, plan.config.max_steps)
    s = optuna.create_study(sampler=make_sampler("random", seed, 10))
    return [genome_from_params(s.ask(space).params, plan.config.max_steps) for _ in range(n)]


def optuna_seconds(plan, storage, trials=100, population=20):
    """Optuna's own seconds per trial (ask + tell) on this genome, objectives made up."""
    optuna = require_optuna()
    space = genome_space(plan.alphabet, plan.config.max_steps)
    rng = np.random.default_rng(0)
    s = optuna.create_study(storage=storage, directions=["minimize"] * len(plan.config.objectives))
    t0 = time.perf_counter()
    for i in range(0, trials, population):
        s.sampler = make_sampler("nsga2", i, population)
        asked = [s.ask(space) for _ in range(population)]
        for t in asked:
            t.set_constraint("violation", 0.0)
            t.set_user_attr("record", {"steps": [{"rule": "G", "u": 0.5, "status": "applied"}] * 6})
            s.tell(t, list(rng.random(len(plan.config.objectives))))
    return (time.perf_counter() - t0) / trials


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=40)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--objectives", default="S,M2")
    p.add_argument("--no-evaluate", action="store_true", help="decode only")
    args = p.parse_args(argv)
    objectives = tuple(args.objectives.split(","))
    plan = prepare(british_museum_study(), SearchConfig(objectives=objectives), budget=args.n, quick=True)
    genomes = random_genomes(plan, args.n, args.seed)
    memo = SiteMemo()
    t0 = time.perf_counter()
    decoded, kept, crashed = [], [], 0
    for g in genomes:
        try:
            decoded.append(decode(plan.start, g, plan.library, memo))
        except Exception:  # noqa: BLE001 - counted: a decoder bug is a figure too
            crashed += 1
            continue
        kept.append(g)
    genomes = kept
    t_decode = (time.perf_counter() - t0) / args.n
    steps = Counter(s["status"].split(":")[0] for d in decoded for s in d.steps)
    empty = sum(1 for d in decoded if not d.sequence)
    certs = Counter(d.certificate for d in decoded)
    print(f"{args.n} random genomes of {plan.config.max_steps} genes, load average {os.getloadavg()[0]:.1f}")
    print(f"  decoder errors: {crashed}")
    print(f"  decode {t_decode * 1e3:.1f} ms per genome; steps: {dict(steps)}")
    print(f"  designs with no step applied: {empty}; distinct designs {len(certs)} "
          f"({args.n - len(certs)} duplicates of an earlier one)")
    with tempfile.TemporaryDirectory() as tmp:
        for name, url in (("in memory", None), ("SQLite", f"sqlite:///{tmp}/o.db")):
            print(f"  Optuna NSGA-II ask + tell, {name}: {optuna_seconds(plan, url) * 1e3:.1f} ms per trial")
        optuna = require_optuna()
        from optuna.storages.journal import JournalFileBackend

        journal = optuna.storages.JournalStorage(JournalFileBackend(f"{tmp}/o.log"))
        print(f"  Optuna NSGA-II ask + tell, journal file: {optuna_seconds(plan, journal) * 1e3:.1f} ms per trial")
    if args.no_evaluate:
        return 0
    folder = Path(tempfile.mkdtemp(prefix="profile-search-"))
    try:
        seen, cands = set(), []
        for i, d in enumerate(decoded):
            if d.certificate not in seen:
                seen.add(d.certificate)
                cands.append(_candidate(f"r{i:03d}", d, "search", genomes[i]))
        with open_executor("process", args.workers) as (executor, where):
            ev = Evaluator(plan.study, objectives, folder, executor, quick=True, start=plan.start)
            t0 = time.perf_counter()
            recs = ev.evaluate(cands)
            t_eval = time.perf_counter() - t0
        status = Counter(r["status"].split(" ")[0].rstrip(":") if r["status"] != "ok" else "ok" for r in recs)
        folded = sum(1 for r in recs if "folded" in r["status"])
        print(f"  evaluation ({where}): {t_eval:.1f} s for {len(cands)} distinct designs, "
              f"{t_eval / len(cands):.2f} s each; statuses {dict(status)}, {folded} folded, "
              f"{ev.stages.get('screened', 0)} screened out before sizing")
        for r in sorted(recs, key=lambda r: r["counts"]["faces"]):
            secs = r.get("stage_seconds", {})
            print(f"    {r['counts']['faces']:4d} coarse faces  geometry {secs.get('geometry', 0):6.2f} s  "
                  f"sizing {secs.get('sizing', 0):6.2f} s  {r['status'][:40]}")
        own = ", ".join(f"{k} {v / len(cands):.2f} s" for k, v in ev.seconds.items())
        print(f"  the stages' own seconds per distinct design: {own or 'not recorded'}")
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
