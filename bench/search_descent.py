"""A measured multi-step bound for the search's goal: a Pareto descent by whole-orbit steps.

Round 0 evaluates the study's 16 designs. Each round after it expands the ``--per-round``
members of the current front (the 16 and every design seen, objectives minimised) that have
not been expanded yet, chosen by their exclusive hypervolume contribution (the hypervolume the
front loses without them, largest first; ties by the objectives in order): every rule of the
alphabet at every site orbit of the member's mesh, the whole orbit at once, as a genome's orbit
gene applies it (`search_neighbours.neighbours`). The neighbours not seen before (certificate
cache) go through the search's own `topofind.search.evaluate.Evaluator`. The descent ends when
every front member is expanded, after ``--rounds`` rounds, or past ``--time-limit`` (checked
between batches: a round is cut in the middle, and the next run finishes it).

Per round it prints the designs evaluated (the round's and in all), the lowest value of each
objective among the valid designs seen, and the hypervolume ratio of the 16 and every design
seen to the 16's own, normalised as the goal is (`topofind.search.pareto.normaliser`: the 16's
ranges, reference 1.1 x their worst).

Resumable: every evaluated record and every expansion is appended to ``DIR/descent.jsonl``;
the same command with the same ``-o DIR`` reads it back and goes on (the stage cache in
``DIR/.cache`` keeps the geometry and sizing of a batch that was cut).

    python bench/search_descent.py -o /tmp/descent --time-limit 3600
    python bench/search_descent.py -o /tmp/descent --per-round 2 --rounds 3
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
from search_neighbours import PAPER_RULES, neighbours

from topofind.engine.runner import Runner
from topofind.executors import open_executor
from topofind.exploration.study import british_museum_study
from topofind.search.config import SearchConfig
from topofind.search.evaluate import Evaluator
from topofind.search.loop import _design_candidate, prepare
from topofind.search.pareto import hypervolume, non_dominated, normaliser
from topofind.search.sites import SiteMemo


def contributions(points, scale, ref) -> list[float]:
    """Each point's exclusive hypervolume: the front's hypervolume less that without it."""
    S = scale(points)
    total = hypervolume(S, ref)
    return [total - hypervolume(np.delete(S, i, axis=0), ref) for i in range(len(S))]


def pick(front, done, scale, ref, k) -> list[dict]:
    """The ``k`` front members not yet expanded with the largest exclusive contributions."""
    gain = contributions([r["values"] for r in front], scale, ref)
    order = sorted(range(len(front)), key=lambda i: (-gain[i], *front[i]["values"]))
    return [front[i] for i in order if front[i]["certificate"] not in done][:k]


class Journal:
    """The descent's records and expansions, one JSON line each, appended as they come."""

    def __init__(self, path: Path):
        self.path, self.records, self.expanded, self.rounds = path, [], set(), 0
        if path.exists():
            for line in path.read_text().splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue  # a line cut by a kill
                if "expanded" in row:
                    self.expanded.add(row["expanded"])
                    self.rounds = max(self.rounds, row.get("round", len(self.expanded)))
                else:
                    self.records.append(row)

    def add(self, rows) -> None:
        with self.path.open("a") as f:
            for row in rows:
                f.write(json.dumps(row) + "\n")

    def keep(self, recs) -> None:
        rows = [{k: r[k] for k in ("name", "sequence", "certificate", "status", "values", "parent")} for r in recs]
        self.records += rows
        self.add(rows)

    def mark(self, certificate, rnd: int) -> None:
        self.expanded.add(certificate)
        self.rounds = max(self.rounds, rnd)
        self.add([{"expanded": certificate, "round": rnd}])


def front_records(records) -> list[dict]:
    ok = [r for r in records if r["status"] == "ok"]
    return [ok[i] for i in non_dominated([r["values"] for r in ok])]


def summary(records, base, objectives) -> str:
    scale, ref = normaliser(base)
    ok = np.asarray([r["values"] for r in records if r["status"] == "ok"], float)
    low = ", ".join(f"lowest {o} {v:.4g}" for o, v in zip(objectives, ok.min(axis=0)))
    ratio = hypervolume(scale(ok), ref) / hypervolume(scale(base), ref)
    return f"{low}; hypervolume of the 16 and all seen / the 16's = {ratio:.3f} (goal 1.3)"


def expand(plan, member, runner, memo):
    """The candidates one whole-orbit step from ``member`` (its mesh rebuilt from its sequence)."""
    mesh = plan.start.copy()
    if member["sequence"]:
        report = runner.run(mesh, member["sequence"])
        if report.stop_reason != "completed":
            raise RuntimeError(f"{member['name']}: {member['sequence']} does not replay: {report.message}")
    out = neighbours(plan, member["name"], member["sequence"], mesh, ("orbit",), memo)
    for c in out:
        c["parent"] = member["name"]
    return out


def descend(args) -> int:
    objectives = tuple(args.objectives.split(","))
    study = british_museum_study()
    config = SearchConfig(objectives=objectives, alphabet=tuple(args.alphabet.split(",")))
    plan = prepare(study, config, budget=1, quick=True)
    folder = Path(args.output)
    folder.mkdir(parents=True, exist_ok=True)
    journal = Journal(folder / "descent.jsonl")
    # design names d00000, d00001, ... go on after the largest one read back (each names a folder)
    names = iter(range(1 + max((int(r["name"][1:]) for r in journal.records if r["name"][0] == "d"), default=-1), 10**9))
    runner, memo = Runner(plan.library), SiteMemo()
    load0, t0 = os.getloadavg()[0], time.perf_counter()
    print(f"({', '.join(objectives)}), quick density, alphabet {args.alphabet}, whole-orbit steps, "
          f"{args.per_round} front member(s) a round; {len(journal.records)} records and "
          f"{len(journal.expanded)} expansions read back; load average {load0:.1f}", flush=True)
    with open_executor("process", args.workers) as (executor, where):
        ev = Evaluator(study, objectives, folder, executor, quick=True, start=plan.start)
        if not journal.records:
            seeds = ev.evaluate([_design_candidate(f"study-{n}", s, m, "study") for n, s, m in plan.seeds])
            journal.keep([{**r, "parent": None} for r in seeds])
        base = [r["values"] for r in journal.records if r["name"].startswith("study-") and r["values"] is not None]
        scale, ref = normaliser(base)
        first = journal.rounds + 1
        print(f"round 0: the 16{'' if first == 1 else f' and the {first - 1} rounds read back'}, "
              f"{summary(journal.records, base, objectives)}", flush=True)
        for rnd in range(first, first + args.rounds):
            members = pick(front_records(journal.records), journal.expanded, scale, ref, args.per_round)
            if not members:
                print("every front member is expanded: the descent has converged")
                break
            seen = {r["certificate"] for r in journal.records}
            fresh = []
            for m in members:
                for c in expand(plan, m, runner, memo):
                    if c["certificate"] not in seen:
                        seen.add(c["certificate"])
                        fresh.append({**c, "name": f"d{next(names):05d}"})
            print(f"round {rnd}: expanding {', '.join(m['name'] + ' ' + (m['sequence'] or '(topology 0)') for m in members)}"
                  f": {len(fresh)} new neighbours", flush=True)
            for k in range(0, len(fresh), args.batch):
                if time.perf_counter() - t0 > args.time_limit:
                    print(f"time limit {args.time_limit:.0f} s: stopped in round {rnd} (the same command goes on)")
                    return report(journal, base, objectives, where, load0, t0)
                recs = ev.evaluate(fresh[k:k + args.batch])
                journal.keep(recs)
            for m in members:
                journal.mark(m["certificate"], rnd)
            print(f"round {rnd} done: {len(fresh)} evaluated, {len(journal.records)} in all, "
                  f"{time.perf_counter() - t0:.0f} s; {summary(journal.records, base, objectives)}", flush=True)
    return report(journal, base, objectives, where, load0, t0)


def report(journal, base, objectives, where, load0, t0) -> int:
    fates = {}
    for r in journal.records:
        kind = "ok" if r["status"] == "ok" else "folded" if "folded" in r["status"] else r["status"].split(":")[0]
        fates[kind] = fates.get(kind, 0) + 1
    print(f"{where}, load average {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end, "
          f"{time.perf_counter() - t0:.0f} s in this run; {len(journal.records)} designs (the 16 included), fates {fates}")
    print("  " + summary(journal.records, base, objectives))
    front = front_records(journal.records)
    print(f"  the front: {len(front)} designs, {sum(not r['name'].startswith('study-') for r in front)} new")
    for r in sorted(front, key=lambda r: r["values"]):
        star = "*" if r["certificate"] in journal.expanded else " "
        print(f"   {star}{r['name']:>12} " + " ".join(f"{o}={v:.4g}" for o, v in zip(objectives, r["values"]))
              + f"  {r['sequence']}")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--objectives", default="S,M2")
    p.add_argument("--alphabet", default=PAPER_RULES)
    p.add_argument("--per-round", type=int, default=1, help="front members expanded a round")
    p.add_argument("--rounds", type=int, default=100, help="rounds of this run")
    p.add_argument("--time-limit", type=float, default=3600.0, help="seconds of this run")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--batch", type=int, default=40)
    p.add_argument("-o", "--output", required=True, help="the descent's folder (the same one resumes)")
    return descend(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
