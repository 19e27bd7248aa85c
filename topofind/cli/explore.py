"""``topofind explore [STUDY.toml | --example british-museum] -o DIR``: the main job (paper §5).

Runs every design of a study (rules -> dense mesh -> relaxed pattern -> fabrication metrics C, S,
L -> sized frames for each support condition, masses M1..) in parallel, caches each stage by a
content hash of its inputs (a re-run recomputes only what changed; an interrupted run resumes),
and writes DIR/table.csv, table.md, gallery.png, som.png and report.html, plus every design's files
under DIR/designs/. ``--quick`` runs the same study at the study's coarse density.
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

from topofind.errors import InputError

from ._common import Output, ProgressBar, guard_outputs, integer, number


def register(sub) -> None:
    p = sub.add_parser("explore", help="run a design study: every design's metrics and masses, table, gallery, map, report",
                       description=__doc__.split("\n\n", 1)[1])
    p.add_argument("study", nargs="?", metavar="STUDY.toml", help="the study file (see the shipped british-museum-study.toml)")
    p.add_argument("--example", choices=["british-museum"], help="the paper's study of the British Museum (Tables 1 and 2)")
    p.add_argument("-o", "--output", metavar="DIR", help="output folder (default: out/NAME, or out/NAME-quick)")
    p.add_argument("--quick", action="store_true", help="the study at its coarse density (quick_target_length)")
    p.add_argument("--workers", type=integer, metavar="N", help="worker processes (default: the number of cores)")
    p.add_argument("--executor", choices=["process", "serial", "dask"], default="process",
                   help="where designs run (default: a process pool)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address, with --executor dask")
    p.add_argument("--timeout", type=number, default=10.0, metavar="S", help="seconds to wait for the Dask scheduler (default 10)")
    p.add_argument("--fresh", action="store_true", help="recompute every stage (ignore the cache)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (also when not on a terminal)")
    p.set_defaults(func=run)


class _Progress(ProgressBar):
    """A rich progress bar: one line for whole designs, one per stage (geometry, M1, M2, ...)."""

    def __init__(self, n_designs: int, conditions: list[str], enabled: bool):
        super().__init__(enabled, "{task.description:<10}")
        self.failed = 0
        if not enabled:
            return
        self.stages = {"designs": self.bar.add_task("designs", total=n_designs, note="")}
        for stage in ["geometry", *conditions]:
            self.stages[stage] = self.bar.add_task(stage, total=n_designs, note="")
        self.per_design: dict[str, int] = {}
        self.n_stages = 1 + len(conditions)

    def __call__(self, stage: str, design: str, status: str) -> None:
        if status == "failed":
            self.failed += 1
        if not self.enabled:
            return
        self.bar.advance(self.stages[stage])
        if status != "done":
            self.bar.update(self.stages[stage], note=f"{status}: {design}")
        self.per_design[design] = self.per_design.get(design, 0) + 1
        if self.per_design[design] == self.n_stages:
            self.bar.advance(self.stages["designs"])


def _family_line(f: dict) -> str:
    """``family j: J, every distinct result: 3 designs j-0000 .. j-0002``."""
    from topofind.exploration.families import member_design_name

    n, asked = f["members"], f["enumerate"]
    how = "every distinct result" if asked == "all" else f"a sample of {asked}, seed {f['seed']}"
    short = f" (only {n} found: the space may hold no more)" if asked != "all" and n < asked else ""
    names = member_design_name(f["name"], 0) + (f" .. {member_design_name(f['name'], n - 1)}" if n > 1 else "")
    return f"family {f['name']}: {f['sequence']}, {how}: {n} design{'s' if n != 1 else ''} {names}{short}"


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def run(args) -> int:
    from topofind.executors import open_executor
    from topofind.exploration.run import explore
    from topofind.exploration.study import british_museum_study, load_study

    if bool(args.study) == bool(args.example):
        raise InputError("give a study file or --example british-museum (one of them)")
    study = british_museum_study() if args.example else load_study(args.study)
    output = Path(args.output or f"out/{study.name}{'-quick' if args.quick else ''}")
    guard_outputs([args.study], [Output(output, "-o", "folder")])
    if args.timeout <= 0:
        raise InputError("--timeout must be positive")
    from topofind.exploration.families import expand_study

    study = expand_study(study)  # each family becomes its members, before anything is written
    show = not args.no_progress and sys.stderr.isatty()
    signal.signal(signal.SIGTERM, _interrupt)  # a terminated run stops as an interrupted one: cleanly
    with open_executor(args.executor, args.workers, args.scheduler, args.timeout) as (executor, where):
        print(f"study '{study.name}': {len(study.designs)} designs, {where}"
              f"{', quick density' if args.quick else ''} -> {output}/", flush=True)
        for f in study.families:
            print(f"  {_family_line(f)}", flush=True)
        progress = _Progress(len(study.designs), study.condition_names, show)
        try:
            with progress:
                outcome = explore(study, output, executor, quick=args.quick, progress=progress, fresh=args.fresh,
                                  executor_description=where)
        except KeyboardInterrupt:
            print(f"\ninterrupted: finished stages are cached in {output}/.cache; run the same command again to resume",
                  file=sys.stderr)
            return 130
        except OSError as exc:  # the output folder cannot be written
            raise InputError(f"-o {output}: cannot write: {exc.strerror or exc} ({exc.filename or output})") from None
    s = outcome.summary
    print(f"{len(outcome.records) - len(outcome.failed)} of {len(outcome.records)} designs complete "
          f"({outcome.computed} stages computed, {outcome.cached} from the cache) in {outcome.seconds:.1f} s")
    if outcome.damaged:
        print(f"{outcome.damaged} cache entr{'y was' if outcome.damaged == 1 else 'ies were'} damaged and recomputed")
    for rec in outcome.failed:
        print(f"  design {rec.design}: {rec.status_text}")
    cols = s["metrics"]
    width = max(8, *(len(r.design) for r in outcome.records))
    print("  " + "  ".join([f"{'design':>{width}}", *(f"{c:>8}" for c in cols)]))
    for rec in outcome.records:
        cells = [f"{rec.design:>{width}}"]
        for c in cols:
            v = rec.value(c)
            if v is None:
                cells.append(f"{'-':>8}")
            elif c in ("C", "S", "L"):
                cells.append(f"{v:8.4f}")
            else:  # a mass in tonnes
                cells.append(f"{v:8.0f}" if v >= 100 else f"{v:8.2f}")
        print("  " + "  ".join(cells))
    if outcome.files and not outcome.report_rebuilt:
        print("report unchanged (its inputs are those of the last run)")
    report = outcome.files.get("report.html") or output / "report.html"
    print(f"report: {report}")
    interactive = output / "report-interactive.html"
    if outcome.files and (outcome.report_rebuilt or not interactive.exists()):
        from topofind.viewer.report import write_interactive_report

        interactive = write_interactive_report(output)  # every design in 3-D, sortable, comparable
    if interactive.exists():
        print(f"interactive report: {interactive}")
    return 0
