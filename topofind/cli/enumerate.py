"""``topofind enumerate MESH --sequence SEQ [-o DIR] [budgets] [--sample N --seed S] [--json]``.

Every distinct topology a sequence with site-less steps reaches (see `topofind.engine.enumeration`
for the semantics). Exhaustive unless a budget stops it; a stopped run says which level was cut
and estimates the whole count. With ``-o DIR`` the results stream to ``DIR/result-NNNNN.json`` and
``DIR/index.jsonl`` as they are found; Ctrl-C leaves a folder that ``--resume`` continues.

Exit codes: 0 the whole space was enumerated (or the sample drawn); 1 a budget stopped the run,
or the space holds fewer results than ``--sample`` asked for (the output says so; every result on
disk is valid); 2 bad input; 130 interrupted (the folder is consistent: ``--resume``).
"""

from __future__ import annotations

import json
import sys

from topofind.errors import InputError

from ._common import Output, add_rules_dir_argument, guard_outputs, integer, load_library, number, read_mesh

STOPPED = 1
PREVIEW, PREVIEW_SECONDS = 20, 3.0  # results drawn into DIR/sample/ before a multi-level run
SAMPLE = 200  # results drawn there when a budget cuts the run before its last level
SAMPLE_FACES = 2000

_BUDGET_NAMES = {"max_results": "--max", "max_attempts": "--max-attempts", "time_limit": "--time-limit"}


def register(sub) -> None:
    p = sub.add_parser("enumerate", help="apply a sequence at every site of its site-less steps; keep distinct topologies")
    p.add_argument("mesh", metavar="MESH")
    p.add_argument("--sequence", "-s", required=True, metavar="SEQ")
    p.add_argument("-o", "--output", metavar="DIR", help="stream the results into DIR (result-NNNNN.json, index.jsonl)")
    p.add_argument("--max", type=integer, metavar="N", help="stop after N distinct results (default: no limit)")
    p.add_argument("--max-attempts", type=integer, metavar="N", help="stop after N attempts")
    p.add_argument("--time-limit", type=number, metavar="S", help="stop after S seconds")
    p.add_argument("--sample", type=integer, metavar="N", help="draw N distinct results by random site choices")
    p.add_argument("--seed", type=integer, default=0, metavar="S", help="seed of --sample and of the estimate (default 0)")
    p.add_argument("--json", action="store_true", help="print one summary object on stdout")
    p.add_argument("--resume", action="store_true", help="continue the run recorded in DIR")
    p.add_argument("--fresh", action="store_true", help="replace the enumeration folder DIR")
    p.add_argument("--workers", type=integer, metavar="N", help="worker processes per level (default: one per core)")
    p.add_argument("--executor", choices=("process", "serial", "dask"), default="process")
    p.add_argument("--scheduler", metavar="ADDR", help="the Dask scheduler, with --executor dask")
    p.add_argument("--no-prune", action="store_true", help="try every site, not one per symmetry class (checks)")
    add_rules_dir_argument(p)
    p.set_defaults(func=run)


def _check(args) -> None:
    for name in ("max", "max_attempts", "sample", "workers"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise InputError(f"--{name.replace('_', '-')} must be at least 1, got {value}")
    if args.time_limit is not None and args.time_limit <= 0:
        raise InputError(f"--time-limit must be positive, got {args.time_limit:g}")
    if args.resume and args.fresh:
        raise InputError("--resume and --fresh exclude each other")
    if (args.resume or args.fresh) and not args.output:
        raise InputError("--resume and --fresh need -o DIR")
    if args.sample is not None and args.resume:
        raise InputError("--sample runs cannot be resumed; draw again with the same --seed")


def run(args) -> int:
    from topofind.engine.runner import resolve_sequence

    _check(args)
    guard_outputs([args.mesh], [Output(args.output, "-o", "folder", members=r"result-\d+\.json|index\.jsonl")])
    library = load_library(args.rules_dir, args.override)
    mesh = read_mesh(args.mesh)
    seq = resolve_sequence(args.sequence, library)  # unknown rules refused before any file is written
    sink = None
    if args.output:
        from topofind.formats.enumeration import FolderSink

        sink = FolderSink(args.output, mesh, str(seq), resume=args.resume, fresh=args.fresh)
    try:
        if args.sample is not None:
            return _sample(args, mesh, seq, library, sink)
        return _enumerate(args, mesh, seq, library, sink)
    except KeyboardInterrupt:
        if sink is not None:
            sink.close()
            print(f"topofind enumerate: interrupted; {args.output} is consistent: continue with --resume", file=sys.stderr)
        raise


def _executor(args):
    from contextlib import nullcontext

    from topofind.executors import open_executor

    if args.executor == "serial" or args.workers == 1:
        return nullcontext((None, "in this process"))
    return open_executor(args.executor, workers=args.workers, scheduler=args.scheduler)


def _enumerate(args, mesh, seq, library, sink) -> int:
    from topofind.engine.enumeration import MemorySink, enumerate_sequence, estimate_count

    resume = sink.resume_state if sink is not None else None
    store = sink if sink is not None else MemorySink()
    sample = None
    small = mesh.number_of_faces() <= SAMPLE_FACES  # a random walk on a huge mesh is no preview
    if sink is not None and len(seq.steps) > 1 and resume is None and small:
        sample = _draw_sample(args, mesh, seq, library, None, PREVIEW, PREVIEW_SECONDS)
    with _progress(args) as progress, _executor(args) as (executor, _):
        result = enumerate_sequence(
            mesh, seq, library, max_results=args.max, max_attempts=args.max_attempts, time_limit=args.time_limit,
            sink=store, prune=not args.no_prune, executor=executor, progress=progress, resume=resume,
        )
    if not result.exhaustive:
        seconds = 5.0 if args.time_limit is None else max(0.5, min(5.0, args.time_limit / 2))
        result.estimate = estimate_count(mesh, seq, library, result, store, seed=args.seed, seconds=seconds)
        if sink is not None and small and result.cut_level < len(seq.steps) - 1:  # nothing at the last level yet
            sample = _draw_sample(args, mesh, seq, library, sample, SAMPLE, seconds)
    if sample is not None:
        sample.close()
        args.sample_count = sample.count
    if sink is None:
        _print_results(args, result)
    else:
        sink.record_summary(result.summary())
    if args.json:
        print(json.dumps(result.summary()))
    else:
        print(_closing_line(args, result))
    if not result.exhaustive:
        print(_stop_message(args, result), file=sys.stderr)
        return STOPPED
    return 0


def _draw_sample(args, mesh, seq, library, folder, n, seconds):
    """Random results into DIR/sample/ (first results on disk within seconds; kept as the sample)."""
    from pathlib import Path

    from topofind.engine.enumeration import sample_sequence
    from topofind.formats.enumeration import SampleFolder

    folder = folder or SampleFolder(Path(args.output) / "sample", mesh)
    seed = args.seed + folder.count  # a second draw goes on with other random choices
    for result, m in sample_sequence(mesh, seq, library, n, seed=seed, time_limit=seconds):
        folder.add(result, m)
    return folder


def _print_results(args, result) -> None:
    if args.json:
        return
    for i, (history, m) in enumerate(zip(result.histories, result.meshes)):
        print(f"{i:5d}  {history}  V/E/F {m.number_of_vertices()}/{m.number_of_edges()}/{m.number_of_faces()}")


def _closing_line(args, result) -> str:
    where = f" in {args.output}" if args.output else ""
    cap = "" if result.exhaustive else " (stopped by a budget)"
    pruned = sum(lv.pruned for lv in result.levels)
    return (f"{result.count} distinct topologies{cap}{where} from {result.attempts} attempts "
            f"({result.refused} refused, {pruned} saved by symmetry) in {result.seconds:.1f} s")


def _stop_message(args, result) -> str:
    level = result.levels[result.cut_level]
    budget = _BUDGET_NAMES[result.stop_reason]
    value = {"--max": args.max, "--max-attempts": args.max_attempts, "--time-limit": args.time_limit}[budget]
    text = (f"topofind enumerate: stopped by {budget} {value:g} at level {result.cut_level + 1} "
            f"({level.step}: {level.parents} of {level.parents_total} frontier meshes explored); "
            f"{result.count} distinct results so far")
    est = result.estimate
    if est and est.get("probes"):
        text += f"; estimated whole count {est['count']:g} +- {est['spread']:g} (Knuth, {est['probes']} probes)"
    elif est is not None:
        text += "; no estimate (no probe finished in time)"
    if getattr(args, "sample_count", None):
        text += f"; a random sample of {args.sample_count} results is in {args.output}/sample"
    if args.output:
        text += f"; continue with --resume -o {args.output}"
    return text


def _sample(args, mesh, seq, library, sink) -> int:
    import time

    from topofind.engine.enumeration import MemorySink, enumerate_sequence, sample_sequence

    start = time.monotonic()
    drawn = []
    if sink is not None:
        sink.start_level(0, True)
    for result, m in sample_sequence(mesh, seq, library, args.sample, seed=args.seed,
                                     max_attempts=args.max_attempts, time_limit=args.time_limit):
        drawn.append((result, m) if sink is None else (result, None))
        if sink is not None:
            sink.add(0, True, result, m)
    all_of_them = False
    if len(drawn) < args.sample:  # the sampler stalled or a budget hit: is the space that small?
        memory = MemorySink()
        left = None if args.time_limit is None else max(0.1, args.time_limit - (time.monotonic() - start))
        whole = enumerate_sequence(mesh, seq, library, max_attempts=args.max_attempts, time_limit=left, sink=memory)
        if whole.exhaustive and whole.count <= args.sample:
            all_of_them = True
            if sink is not None:
                sink.clear_level(0, True)
                for r, m in memory.levels[-1]:
                    sink.add(0, True, r, m)
            drawn = list(memory.levels[-1]) if whole.levels[-1].distinct else []
    summary = {"count": len(drawn), "exhaustive": all_of_them, "estimate": None,
               "attempts": None, "seconds": round(time.monotonic() - start, 3), "levels": []}
    if sink is not None:
        sink.done = all_of_them
        sink.close()
        sink.record_summary(summary)
    if args.json:
        print(json.dumps(summary))
    else:
        if sink is None:
            for i, (r, m) in enumerate(drawn):
                print(f"{i:5d}  {r.sequence}  V/E/F {r.vef[0]}/{r.vef[1]}/{r.vef[2]}")
        print(f"{len(drawn)} distinct topologies sampled (seed {args.seed})" + (f" in {args.output}" if args.output else ""))
    if len(drawn) < args.sample:
        if all_of_them:
            print(f"topofind enumerate: --sample {args.sample}: the space holds only {len(drawn)} distinct "
                  f"results; all of them are given", file=sys.stderr)
        else:
            print(f"topofind enumerate: --sample {args.sample}: drew {len(drawn)} distinct results before "
                  f"a budget or the sampler stopped (the space may be smaller)", file=sys.stderr)
        return STOPPED
    return 0


def _progress(args):
    """A rich progress bar per level on a terminal's stderr; nothing otherwise."""
    from contextlib import contextmanager, nullcontext

    if args.json or not sys.stderr.isatty():
        return nullcontext(None)

    @contextmanager
    def bar():
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                   TextColumn("{task.fields[info]}"), TimeElapsedColumn())
        with Progress(*columns, transient=False) as progress:
            tasks: dict = {}

            def update(report):
                task = tasks.get(id(report))
                if task is None:
                    task = tasks[id(report)] = progress.add_task(f"level {report.step}", total=report.parents_total, info="")
                rate = report.attempts / report.seconds if report.seconds else 0.0
                progress.update(task, completed=report.parents,
                                info=f"{report.attempts} attempts, {report.distinct} distinct, {rate:.0f}/s")

            yield update

    return bar()
