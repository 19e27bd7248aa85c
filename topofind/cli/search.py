"""``topofind search [STUDY.toml | --example british-museum] -o DIR``: guided search of the design space.

Searches rule sequences (up to the [search] table's max_steps, rules of its alphabet, a site per
step chosen among the rule's distinct sites) for designs that are good on several objectives
(``--objectives S,M2``). Every candidate runs through the stages of ``explore`` and shares its
cache; isomorphic candidates reuse the results. The trials are kept in an Optuna storage (a
journal file in DIR, or ``--storage URL``): running the same command again resumes. Writes DIR/front.csv,
trials.csv, front.toml (a study ``explore`` re-evaluates), report.html and designs/NAME/.
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

from topofind.errors import InputError
from topofind.search.config import MAX_SCREEN

from ._common import ProgressBar, integer, number


def register(sub) -> None:
    p = sub.add_parser("search", help="multi-objective search of rule sequences (resumable)",
                       description=__doc__.split("\n\n", 1)[1])
    p.add_argument("study", nargs="?", metavar="STUDY.toml", help="the study file (its [search] table, if any)")
    p.add_argument("--example", choices=["british-museum"], help="the paper's study of the British Museum")
    p.add_argument("-o", "--output", metavar="DIR", help="output folder (default: out/NAME-search)")
    p.add_argument("--objectives", metavar="A,B", help="objectives to minimise (default: the [search] table's, or S,M2)")
    p.add_argument("--budget", metavar="N", default="200", help="evaluations (default 200)")
    p.add_argument("--sampler", choices=["nsga2", "tpe", "random"], default="nsga2", help="default nsga2")
    p.add_argument("--seed", type=integer, default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("--alphabet", metavar="A,B", help="the rules a step may use, and lizard strings L[letters] "
                   "(default: the [search] table's, or every rule of the study)")
    p.add_argument("--max-steps", type=integer, metavar="K", help="steps in a genome (default: the [search] table's, or 6)")
    p.add_argument("--population", type=integer, metavar="N", help="designs per generation (default 20)")
    p.add_argument("--extend", type=number, metavar="P", help="NSGA-II: the share of children that are a front "
                   "member plus one step (default: the [search] table's, or 0.5 with NSGA-II)")
    p.add_argument("--screen", type=integer, metavar="K", help="NSGA-II: each child the best of K candidates, judged "
                   "on their coarse meshes by a model of the designs evaluated (default: the [search] table's, or 16 with "
                   "NSGA-II; 0: off)")
    p.add_argument("--probe", type=integer, metavar="R", help="NSGA-II, screened: of each child's candidates, the R best "
                   "have their geometry run before the child is chosen (default: the [search] table's, or 2 with NSGA-II; "
                   "0: off)")
    p.add_argument("--neighbours", type=integer, metavar="N", help="NSGA-II, probed: the N most promising one-step "
                   "extensions of the parents' front, by the model, probed too each generation (default: the [search] "
                   "table's, or 0: off)")
    p.add_argument("--no-seed-designs", action="store_true", help="do not evaluate the study's own designs first")
    p.add_argument("--quick", action="store_true", help="the study at its coarse density")
    p.add_argument("--storage", metavar="URL", help="Optuna RDB storage (default: the journal file DIR/search.journal; "
                   "postgresql://user@host/db shares a search between machines)")
    p.add_argument("--workers", type=integer, metavar="N", help="worker processes (default: the number of cores)")
    p.add_argument("--executor", choices=["process", "serial", "dask"], default="process")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address, with --executor dask")
    p.add_argument("--timeout", type=number, default=10.0, metavar="S", help="seconds to wait for the Dask scheduler")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _budget(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise InputError(f"--budget {text!r}: expected a positive whole number of evaluations") from None
    if value < 1:
        raise InputError(f"--budget {text!r}: expected a positive whole number of evaluations")
    return value


def _names(text, option):
    """A comma-separated list of distinct names, or None."""
    if text is None:
        return None
    names = tuple(n.strip() for n in text.split(","))
    if not all(names) or len(set(names)) != len(names):
        raise InputError(f"{option} {text!r}: a comma-separated list of distinct names")
    return names


def _interrupt(signum, frame):
    raise KeyboardInterrupt


class _Bar(ProgressBar):
    def __init__(self, budget: int, enabled: bool):
        super().__init__(enabled, "search")
        if enabled:
            self.task = self.bar.add_task("search", total=budget, note="")

    def __call__(self, done, budget, front, hv):
        if self.enabled:
            self.bar.update(self.task, completed=done, note=f"front {front}, hypervolume {hv:.3f}")


def run(args) -> int:
    from topofind.executors import open_executor
    from topofind.search.loop import prepare, search
    from topofind.search.study_file import load_search_study

    if bool(args.study) == bool(args.example):
        raise InputError("give a study file or --example british-museum (one of them)")
    study, config = load_search_study(args.study, args.example)
    objectives = _names(args.objectives, "--objectives")
    alphabet = _names(args.alphabet, "--alphabet")
    config = config.with_options(objectives=objectives, alphabet=alphabet, max_steps=args.max_steps,
                                 population=args.population, extend=args.extend, screen=args.screen, probe=args.probe,
                                 neighbours=args.neighbours,
                                 seed_with_study=False if args.no_seed_designs else None)
    if config.max_steps < 1 or config.population < 2:
        raise InputError("--max-steps must be at least 1 and --population at least 2")
    if config.extend is not None and not 0.0 <= config.extend <= 1.0:
        raise InputError(f"--extend {config.extend:g}: expected a share between 0 and 1")
    if config.screen is not None and not 0 <= config.screen <= MAX_SCREEN:
        raise InputError(f"--screen {config.screen}: expected between 0 and {MAX_SCREEN} candidates per child")
    if config.probe is not None and not 0 <= config.probe <= MAX_SCREEN:
        raise InputError(f"--probe {config.probe}: expected between 0 and {MAX_SCREEN} candidates per child")
    if config.neighbours is not None and not 0 <= config.neighbours <= MAX_SCREEN:
        raise InputError(f"--neighbours {config.neighbours}: expected between 0 and {MAX_SCREEN} probes per generation")
    if objectives is not None or alphabet is not None:
        config = config.with_options(path="--objectives" if alphabet is None else "--alphabet" if objectives is None
                                     else "--objectives/--alphabet")
    output = Path(args.output or f"out/{study.name}-search{'-quick' if args.quick else ''}")
    if output.exists() and not output.is_dir():
        raise InputError(f"-o {output}: exists and is not a folder")
    plan = prepare(study, config, sampler=args.sampler, seed=args.seed, budget=_budget(args.budget),
                   quick=args.quick, storage=args.storage)
    show = not args.no_progress and sys.stderr.isatty()
    signal.signal(signal.SIGTERM, _interrupt)
    with open_executor(args.executor, args.workers, args.scheduler, args.timeout) as (executor, where):
        print(f"search '{plan.study_name}': {plan.budget} evaluations, objectives {', '.join(config.objectives)}, "
              f"{where} -> {output}/", flush=True)
        try:
            with _Bar(plan.budget, show) as bar:
                outcome = search(plan, output, executor, progress=bar)
        except KeyboardInterrupt:
            print(f"\ninterrupted: the finished evaluations are in {plan.storage_url or output / 'search.journal'}; "
                  "run the same command again to resume", file=sys.stderr)
            return 130
    hv = outcome.history[-1] if outcome.history else 0.0
    print(f"{len(outcome.trials)} evaluations ({outcome.resumed} resumed, {outcome.stages['computed']} stages "
          f"computed, {outcome.stages['cached']} cached) in {outcome.seconds:.1f} s; {len(outcome.front)} designs "
          f"on the front, hypervolume {hv:.4f}")
    for t in outcome.front_trials:
        print(f"  {t['name']:>14}  " + "  ".join(f"{o}={v:.4g}" for o, v in zip(config.objectives, t["values"]))
              + f"  {t['sequence'] or '(start)'}")
    print(f"report: {outcome.files['report.html']}")
    return 0
