"""A measured local bound for the search's goal: every design one whole-orbit step from some of
Table 1's designs, evaluated by the search's own evaluator at the quick density.

For each named design of the British Museum study (default: 12, 14 and 15, the designs of
lowest M2), every rule of the alphabet is applied at every orbit of its sites on that design's
mesh (`topofind.search.sites`), the whole orbit at once, as a genome's orbit gene applies it.
The distinct results (by certificate) go through `topofind.search.evaluate.Evaluator`, as the
search's candidates do. Printed: the fates, the lowest value of each objective, the designs
that enter the front of the 16 with these neighbours, and the hypervolume ratio that front
reaches (normalised as the goal is: the 16 designs' ranges, reference 1.1 x their worst).

This is a measured bound for one step from these designs, not a proof about the space: a
design two steps away, or one step from another design, may do better.
`search_descent.py` goes on from the front, round after round.

    python bench/search_neighbours.py                         # (S, M2), from 12, 14, 15
    python bench/search_neighbours.py --from 14 --scope site,orbit
    python bench/search_neighbours.py --from '' --sequence "[G@(0,1)+G@(3,7)+G@(19,18)+G@(16,12)]-H@(1,2)-H@(7,15)-H@(18,17)-H@(12,4)-J@(5,8)"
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

from topofind.errors import RuleRefused, TopofindError
from topofind.executors import open_executor
from topofind.exploration.pipeline import edit_coarse
from topofind.exploration.study import british_museum_study
from topofind.search.config import SearchConfig
from topofind.search.evaluate import Evaluator
from topofind.search.genome import _apply_orbit, _label
from topofind.search.loop import _design_candidate, prepare
from topofind.search.pareto import hypervolume, non_dominated, normaliser
from topofind.search.sites import SiteMemo, orbit_sites

PAPER_RULES = "A,B,C,D,E,F,G,H,I,J,K"


def neighbours(plan, name, sequence, mesh, scopes, memo):
    """Candidates one step from a design: every rule of the alphabet at every site orbit."""
    from topofind.engine.apply import apply_rule

    out = []
    for rule_name in plan.alphabet:
        rule = plan.library[rule_name]
        for i, orbit in enumerate(memo(mesh, rule)):
            for scope in scopes:
                if scope == "site" and len(orbit) == 1 and "orbit" in scopes:
                    continue  # the same step as the orbit's
                m = mesh.copy()
                try:
                    if scope == "orbit":
                        text = _apply_orbit(m, rule, orbit_sites(m, rule, orbit))
                    else:
                        apply_rule(m, rule, orbit[0])
                        text = _label(rule, orbit[0])
                except RuleRefused:
                    continue
                seq = f"{sequence}-{text}" if sequence else text
                out.append(_design_candidate(f"n{name}-{rule_name}{i}{scope[0]}", seq, m, "search"))
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--objectives", default="S,M2")
    p.add_argument("--from", dest="designs", default="12,14,15", help="the Table 1 designs to step from")
    p.add_argument("--sequence", action="append", default=[],
                   help="step from this sequence's design as well (on the start topology; repeatable; with "
                        "--from '' only from these)")
    p.add_argument("--alphabet", default=PAPER_RULES)
    p.add_argument("--scope", default="orbit", help="orbit, site or both (site,orbit)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--batch", type=int, default=40)
    p.add_argument("-o", "--output", help="keep the run's folder here (default: a temporary folder)")
    args = p.parse_args(argv)
    objectives = tuple(args.objectives.split(","))
    scopes = tuple(args.scope.split(","))
    study = british_museum_study()
    config = SearchConfig(objectives=objectives, alphabet=tuple(args.alphabet.split(",")))
    plan = prepare(study, config, budget=1, quick=True)
    given = []  # the --sequence designs, replayed before anything runs: one that does not apply stops here
    for k, sequence in enumerate(args.sequence):
        try:
            given.append((f"s{k}", sequence, edit_coarse(plan.start.copy(), sequence, plan.library)))
        except TopofindError as exc:
            print(f"--sequence {sequence!r}: {exc}", file=sys.stderr)
            return 2
    folder = Path(args.output or tempfile.mkdtemp(prefix="bench-neighbours-"))
    load0, t0 = os.getloadavg()[0], time.perf_counter()
    memo = SiteMemo()
    try:
        with open_executor("process", args.workers) as (executor, where):
            ev = Evaluator(study, objectives, folder, executor, quick=True, start=plan.start)
            seeds = ev.evaluate([_design_candidate(f"study-{n}", s, m, "study") for n, s, m in plan.seeds])
            base = [r["values"] for r in seeds if r["values"] is not None]
            cands, seen = [], {r["certificate"] for r in seeds}
            froms = [(n, s, m) for n, s, m in plan.seeds if n in args.designs.split(",")]
            for name, sequence, mesh in given:
                own = _design_candidate(name, sequence, mesh, "search")
                if own["certificate"] not in seen:  # the design itself is evaluated with its neighbours
                    seen.add(own["certificate"])
                    cands.append(own)
                froms.append((name, sequence, mesh))
            for name, sequence, mesh in froms:
                for c in neighbours(plan, name, sequence, mesh, scopes, memo):
                    if c["certificate"] not in seen:
                        seen.add(c["certificate"])
                        cands.append(c)
            print(f"{len(cands)} distinct designs one {'/'.join(scopes)} step from designs "
                  f"{', '.join(n for n, _, _ in froms)} "
                  f"(alphabet {args.alphabet}), not isomorphic to any of the 16", flush=True)
            recs = []
            for k in range(0, len(cands), args.batch):
                recs += ev.evaluate(cands[k:k + args.batch])
                V = [r["values"] for r in recs if r["status"] == "ok"]
                low = ", ".join(f"{o} {v:.4g}" for o, v in zip(objectives, np.min(V, axis=0))) if V else "-"
                print(f"  {len(recs)} evaluated, {time.perf_counter() - t0:.0f} s; lowest so far: {low}", flush=True)
        report(objectives, seeds, base, recs, where, load0, time.perf_counter() - t0)
    finally:
        if not args.output:
            shutil.rmtree(folder, ignore_errors=True)
    return 0


def report(objectives, seeds, base, recs, where, load0, seconds) -> None:
    fates = {}
    for r in recs:
        kind = "ok" if r["status"] == "ok" else "folded" if "folded" in r["status"] else r["status"].split(":")[0]
        fates[kind] = fates.get(kind, 0) + 1
    ok = [r for r in recs if r["status"] == "ok"]
    scale, ref = normaliser(base)
    hv16 = hypervolume(scale(base), ref)
    print(f"({', '.join(objectives)}), quick density, {where}, load average {load0:.1f} at the start, "
          f"{os.getloadavg()[0]:.1f} at the end, {seconds:.0f} s")
    print(f"  fates: {fates}")
    best16 = np.min(np.asarray(base, float), axis=0)
    print("  the 16's best: " + ", ".join(f"{o} {v:.4g}" for o, v in zip(objectives, best16)))
    if not ok:
        return
    V = np.asarray([r["values"] for r in ok], float)
    for j, o in enumerate(objectives):
        r = ok[int(np.argmin(V[:, j]))]
        print(f"  lowest {o} of the neighbours: {V[:, j].min():.4g} ({', '.join(f'{q}={v:.4g}' for q, v in zip(objectives, r['values']))}, "
              f"{r['sequence']})")
    pool = [*[(r, "16") for r in seeds if r["values"] is not None], *[(r, "new") for r in ok]]
    front = [pool[i] for i in non_dominated([r["values"] for r, _ in pool])]
    hv = hypervolume(scale([r["values"] for r, _ in front]), ref)
    print(f"  the front of the 16 and these neighbours: {len(front)} designs, {sum(k == 'new' for _, k in front)} new; "
          f"hypervolume {hv:.4f} / {hv16:.4f} = {hv / hv16:.3f} x the 16's (goal 1.3)")
    for r, kind in front:
        print(f"    {kind:>3} " + " ".join(f"{o}={v:.4g}" for o, v in zip(objectives, r["values"])) + f"  {r['sequence']}")


if __name__ == "__main__":
    sys.exit(main())
