"""Parallel levels: a level's frontier split over worker processes, merged in serial order.

Each task explores a run of consecutive frontier meshes with its own certificate set and sends
back every attempt's outcome in order, and the meshes of its first-seen results; or, for a sink
that offers a ``worker_encoding`` (`topofind.formats.enumeration.FolderSink`), their text, so that
the run's process only numbers and writes them instead of encoding results while the workers
compete with it for the cores. The merge walks the tasks in frontier order and replays the
outcomes through the same bookkeeping as a serial run (`enumeration._LevelRun.record`): a task's
new result that an earlier task already found becomes a repeat. So the results, their order and
every count are those of a serial run, budgets on results and attempts included; only a time
limit can cut elsewhere.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> from topofind.engine.enumeration import enumerate_sequence
>>> from topofind.executors import SerialExecutor
>>> a = enumerate_sequence(topology_0(), "G-G", builtin_library())
>>> b = enumerate_sequence(topology_0(), "G-G", builtin_library(), executor=SerialExecutor())
>>> a.histories == b.histories, b.count
(True, 320)
"""

from __future__ import annotations

import itertools
from collections import deque

__all__ = ["run_level_parallel", "explore_task"]

_LIBRARIES: dict = {}


def _library(rules: tuple):
    """The compiled library of a task, compiled once per worker process."""
    key = tuple((name, rule.source, str(rule.span)) for name, rule in rules)
    lib = _LIBRARIES.get(key)
    if lib is None:
        from .rewrite import compile_rule

        lib = {name: compile_rule(rule) for name, rule in rules}
        _LIBRARIES.clear()
        _LIBRARIES[key] = lib
    return lib


def explore_task(rules: tuple, batch, parents: list, prune: bool, attempt_limit, deadline, encode=None,
                 contexts=None):
    """Explore frontier meshes ``[(history, mesh), ...]``; per parent (pruned, outcomes, complete).

    ``outcomes`` lists ``(outcome, kept)`` in attempt order; ``kept`` (a result and its mesh) only
    for the task's first sighting of a certificate. With ``encode`` (a sink's
    ``worker_encoding``), ``kept`` holds the result and ``encode(result, mesh, parent, context)``
    instead of the mesh, ``contexts`` giving each parent's context.
    """
    from .enumeration import paused_cyclic_gc

    with paused_cyclic_gc():  # a task keeps its new results: the collector would walk them again and again
        return _explore(_library(rules), batch, parents, prune, attempt_limit, deadline, encode, contexts)


def _explore(library, batch, parents, prune, attempt_limit, deadline, encode, contexts) -> list:
    from .enumeration import explore_parent

    seen: set = set()
    out = []
    left = attempt_limit
    for j, (history, mesh) in enumerate(parents):
        pruned, outcomes, complete = 0, [], True
        for kind, value, kept in explore_parent(mesh, history, batch, library, seen, prune, left, deadline):
            if kind == "pruned":
                pruned = value
            elif kind == "cut":
                complete = False
            else:
                if kept is not None and encode is not None:
                    kept = (kept[0], encode(kept[0], kept[1], mesh, contexts[j]))
                elif kept is not None:
                    _leave_out_parent_attributes(kept[1], mesh)
                outcomes.append((value, kept))
        if left is not None:
            left = max(0, left - len(outcomes))
        out.append((pruned, outcomes, complete))
        if not complete:
            break
    return out


# A result's attribute values are its parent's own objects unless a rule replaced them (a copy
# shares them): a task sends this mark instead, and the merge puts the parent's values back. The
# British Museum's start carries 100 kB of edge polylines; sent back with every result, they cost
# the main process more to receive than the workers saved.
_PARENT_VALUE = "\x00topofind: the parent's value"


def _leave_out_parent_attributes(mesh, parent) -> None:
    attributes, theirs = mesh.attributes, parent.attributes
    for name, value in attributes.items():
        if theirs.get(name) is value:
            attributes[name] = _PARENT_VALUE


def _put_back_parent_attributes(mesh, parent) -> None:
    attributes = mesh.attributes
    for name, value in attributes.items():
        if isinstance(value, str) and value == _PARENT_VALUE:
            attributes[name] = parent.attributes[name]


def run_level_parallel(run, frontier, skip: int, workers: int, executor, progress) -> str:
    """Run one level over an executor; the same outcome as `_LevelRun.run_serial`."""
    from topofind.executors import open_executor

    if executor is not None:
        return _run(run, frontier, skip, executor, max(1, workers), progress)
    with open_executor("process", workers=workers) as (ex, _):
        return _run(run, frontier, skip, ex, workers, progress)


def _chunks(frontier, skip: int, size: int):
    it = itertools.islice(enumerate(frontier), skip, None)
    while True:
        chunk = list(itertools.islice(it, size))
        if not chunk:
            return
        yield chunk


def _run(run, frontier, skip, executor, workers, progress) -> str:
    rules = tuple((name, cr.rule) for name, cr in sorted(run.library.items()))
    total = run.report.parents_total
    size = max(1, min(64, (total - skip) // (workers * 8) or 1))
    pending: deque = deque()
    chunks = _chunks(frontier, skip, size)
    encoding = getattr(run.sink, "worker_encoding", None)
    encode, context = encoding(run.k, run.last) if encoding is not None else (None, None)

    def submit():
        chunk = next(chunks, None)
        if chunk is None:
            return False
        parents = [p for _, p in chunk]
        contexts = [context(mesh) for _, mesh in parents] if encode is not None else None
        pending.append((chunk[0][0], parents, executor.submit(explore_task, rules, run.batch, parents, run.prune,
                                                                run.budget.attempts_left(), run.budget.deadline,
                                                                encode, contexts)))
        return True

    for _ in range(2 * workers):
        if not submit():
            break
    try:
        while pending:
            first, parents, future = pending.popleft()
            results = future.result()
            for j, (pruned, outcomes, complete) in enumerate(results):
                i = first + j
                run.report.pruned += pruned
                for n, (outcome, kept) in enumerate(outcomes):
                    if outcome == "new" and kept[0].certificate in run.seen:
                        outcome, kept = "seen", None
                    elif kept is not None and encode is None:
                        _put_back_parent_attributes(kept[1], parents[j][1])
                    stop = run.record(outcome, kept, encoded=encode is not None)
                    if stop:
                        more = n + 1 < len(outcomes) or not complete or i + 1 < total
                        return run.stopped(stop, more)
                if not complete:
                    return run.stopped("time_limit" if not run.budget.time_left() else "max_attempts", True)
                run.parent_done(i, progress)
            if not run.budget.time_left() and (pending or first + len(results) < total):
                return run.stopped("time_limit", True)
            submit()
        return "exhaustive"
    finally:
        for _, _, f in pending:
            f.cancel()
