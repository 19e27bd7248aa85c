"""Enumerating site-less rule strings: every distinct topology a sequence can reach.

A step without a site means "every site". `enumerate_sequence` explores the sequence level by
level (a level is one batch of the sequence): each mesh of the frontier is tried at every site
class of the level's steps (`symmetry.site_classes`: one site per class of symmetric sites, one
per strip for strip rules), each attempt applied inside the mesh's transaction and rolled back
(only the results that are kept are copied), and the results are deduplicated by their exact
certificate (`canonical.certificate`) after a check of cheap invariants (V/E/F, poles, census).

Semantics:

* exhaustive by default, until a budget stops it: ``max_results`` distinct results of the last
  level, ``max_attempts`` attempts in all, ``time_limit`` seconds; a run stopped so says which
  level was cut, and `estimate_count` gives Knuth's random-probe estimate of the whole count
  with its spread;
* the order of the results is deterministic: frontier order, then site classes in canonical
  order; a parallel run (`workers` > 1) gives the same results in the same order;
* results stream to a `sink` (`store.FolderSink` writes ``result-NNNNN.json`` and
  ``index.jsonl``); memory holds one level's certificates, not its meshes, when the sink keeps
  the frontier on disk.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> result = enumerate_sequence(topology_0(), "G", builtin_library())
>>> result.count, result.exhaustive, result.levels[0].attempts, result.levels[0].pruned
(7, True, 12, 36)
"""

from __future__ import annotations

import gc
import itertools
import math
import random
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Iterator

from topofind.errors import RuleRefused
from topofind.grammar.sequence import Batch, Sequence

from .apply import apply_batch
from .canonical import canonical_form, certificate, certificate_and_graph
from .mesh import MeshError, QuadMesh
from .rewrite import CompiledRule, NoMatch
from .symmetry import site_classes
from .topology import singularity_census

__all__ = [
    "Enumeration", "LevelReport", "Result", "enumerate_sequence", "batch_choices", "invariants",
    "MemorySink", "estimate_count", "sample_sequence", "step_label", "apply_choice", "LizardWalk",
]

STOP_REASONS = ("exhaustive", "max_results", "max_attempts", "time_limit")


@dataclass
class LevelReport:
    """What one level (one batch of the sequence) did."""

    step: str
    distinct: int = 0
    attempts: int = 0
    refused: int = 0
    pruned: int = 0  # sites not tried because a symmetric site (or the same strip) stands for them
    seconds: float = 0.0
    parents: int = 0  # frontier meshes explored
    parents_total: int = 0
    complete: bool = True

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("step", "distinct", "attempts", "refused", "pruned", "seconds")}


@dataclass(frozen=True)
class Result:
    """One distinct result: the sequence with its sites, its certificate and invariants."""

    sequence: str
    certificate: str
    vef: tuple[int, int, int]
    census: dict

    def as_dict(self) -> dict:
        return {"sequence": self.sequence, "certificate": self.certificate, "vef": list(self.vef), "census": self.census}


@dataclass
class Enumeration:
    """The outcome of `enumerate_sequence`."""

    count: int
    exhaustive: bool
    stop_reason: str  # one of STOP_REASONS
    cut_level: int | None  # index of the level a budget cut, None if exhaustive
    levels: list[LevelReport]
    attempts: int
    refused: int
    seconds: float
    meshes: list[QuadMesh] = field(default_factory=list)  # the results, with a MemorySink
    histories: list[str] = field(default_factory=list)
    estimate: dict | None = None

    @property
    def capped(self) -> bool:
        return not self.exhaustive

    def summary(self) -> dict:
        """The ``--json`` summary object."""
        return {
            "count": self.count,
            "exhaustive": self.exhaustive,
            "estimate": self.estimate,
            "attempts": self.attempts,
            "seconds": round(self.seconds, 3),
            "levels": [lv.as_dict() for lv in self.levels],
        }


def step_label(combo) -> str:
    """``G@(0,1)``, or ``[E@(0,1)+E@(9,8)]`` for a batch of several steps."""
    parts = [f"{r.name}@({s[0]},{s[1]})" for r, s in combo]
    return parts[0] if len(parts) == 1 else "[" + "+".join(parts) + "]"


def invariants(mesh: QuadMesh) -> tuple:
    """Cheap isomorphism invariants: V, E, F, poles, and the singularity census."""
    census = singularity_census(mesh)
    return (
        mesh.number_of_vertices(), mesh.number_of_edges(), mesh.number_of_faces(), len(mesh.poles()),
        tuple(census["interior"].items()), tuple(census["boundary"].items()),
    )


def batch_choices(batch: Batch, library: dict[str, CompiledRule], mesh: QuadMesh, prune: bool = True):
    """The concrete (rule, site) lists to try for a batch, and how many sites pruning saved.

    A batch with one step and no site is tried at one site per class (`site_classes`); several
    steps range over the product of their sites (each site-less step over all its matches), the
    same site never twice. A site-less lizard step ``L[letters]`` starts at every half-edge, one
    per class of the orientation-preserving symmetries (`lizard.lizard_sites`).
    """
    items = batch.items
    if len(items) == 1 and items[0].lizard is not None:
        return _lizard_choices(items[0], mesh, prune)
    if prune and len(items) == 1 and items[0].site is None:
        rule = library[items[0].rule]
        n_sites = sum(1 for _ in rule.matches(mesh))
        features = any(a.get("feature") for a in mesh.vertex.values())
        chosen = site_classes(mesh, rule, canonical_form(mesh, features=features)) if n_sites else []
        return [[(rule, s)] for s in chosen], n_sites - len(chosen)
    options = []
    for step in items:
        rule = library[step.rule]
        options.append([(rule, step.site)] if step.site is not None else [(rule, m.site) for m in rule.matches(mesh)])
    combos = [list(c) for c in itertools.product(*options) if len(c) == 1 or len({s for _, s in c}) == len(c)]
    return combos, 0


@dataclass(frozen=True)
class LizardWalk:
    """A lizard string as a step of an attempt: ``L[letters]``, walked from a site (a half-edge)."""

    letters: str

    @property
    def name(self) -> str:
        return f"L[{self.letters}]"


def _lizard_choices(step, mesh: QuadMesh, prune: bool):
    """The starts of a lizard step: its site, or every half-edge up to the mesh's symmetries."""
    walk = LizardWalk(step.lizard)
    if step.site is not None:
        return [[(walk, step.site)]], 0
    every = sorted((u, v) for u in mesh.halfedge for v in mesh.halfedge[u])
    if not prune:
        return [[(walk, s)] for s in every], 0
    from .lizard import lizard_sites

    features = any(a.get("feature") for a in mesh.vertex.values())
    starts = lizard_sites(mesh, canonical_form(mesh, features=features))
    return [[(walk, s)] for s in starts], len(every) - len(starts)


def apply_choice(mesh: QuadMesh, combo, atomic: bool = True) -> None:
    """Apply one choice of `batch_choices`: rules at sites (`apply_batch`), or a lizard walk.

    Raises `RuleRefused` when it does not apply; with ``atomic`` the mesh is then as it was.
    """
    first = combo[0][0]
    if isinstance(first, LizardWalk):
        from topofind.errors import Refusal, RewriteError

        from .lizard import run_lizard

        try:
            run_lizard(mesh, first.letters, combo[0][1])  # its own transaction: a refusal rolls back
        except RewriteError as exc:
            raise RuleRefused(str(exc), Refusal.LIZARD) from None
        return
    apply_batch(mesh, combo, atomic=atomic)


class _Budget:
    """Budgets of one session (a resumed run gets fresh ones)."""

    def __init__(self, max_results, max_attempts, time_limit):
        self.max_results, self.max_attempts = max_results, max_attempts
        self.deadline = time.time() + time_limit if time_limit is not None else None
        self.attempts = 0  # this session's

    def attempts_left(self) -> int | None:
        return None if self.max_attempts is None else max(0, self.max_attempts - self.attempts)

    def time_left(self) -> bool:
        return self.deadline is None or time.time() < self.deadline


class MemorySink:
    """Keeps the frontier and the results in memory (small runs, tests, the library API)."""

    def __init__(self) -> None:
        self.levels: list[list[tuple[Result, QuadMesh]]] = []

    def start_level(self, index: int, last: bool) -> set:
        while len(self.levels) <= index:
            self.levels.append([])
        return {r.certificate for r, _ in self.levels[index]}

    def add(self, index: int, last: bool, result: Result, mesh: QuadMesh) -> None:
        self.levels[index].append((result, mesh))

    def checkpoint(self, state: dict) -> None:
        pass

    def frontier(self, index: int) -> Iterator[tuple[str, QuadMesh]]:
        for r, m in self.levels[index]:
            yield r.sequence, m

    def level_size(self, index: int) -> int:
        return len(self.levels[index])

    def finish(self, enumeration: "Enumeration") -> None:
        if len(self.levels) == len(enumeration.levels):
            enumeration.meshes = [m for _, m in self.levels[-1]]
            enumeration.histories = [r.sequence for r, _ in self.levels[-1]]


class _Rollback(Exception):
    """Raised inside an attempt's transaction to undo it (the attempt itself succeeded)."""


# Up to this many faces an attempt runs on a copy of the parent, thrown away when it is refused or
# seen: a copy costs less than journalling and rolling back (0.04 ms against about 0.15 ms at 30
# faces, measured by bench/bench_enumerate.py), and a new result needs its copy anyway. Above, the
# copy grows with the mesh while the journal grows with the edit: the attempt is rolled back.
COPY_LIMIT = 400


def attempt(mesh: QuadMesh, combo, seen: set, history: str):
    """Apply ``combo``, certify, and keep the result if it is new. Returns ``(outcome, kept)``.

    ``outcome`` is ``"new"`` (then ``kept`` is ``(Result, the result mesh)``), ``"seen"`` or
    ``"refused"``. The mesh is left exactly as it was.
    """
    if mesh.number_of_faces() <= COPY_LIMIT:
        return _attempt_on_copy(mesh, combo, seen, history)
    outcome, kept = "seen", None
    try:
        with mesh.transaction():
            try:
                apply_choice(mesh, combo)
            except (RuleRefused, NoMatch, MeshError):
                outcome = "refused"
                raise _Rollback() from None
            cert = certificate(mesh)
            if cert not in seen:
                outcome, kept = "new", (_result(mesh, combo, cert, history), mesh.copy())
            raise _Rollback()
    except _Rollback:
        pass
    return outcome, kept


def _attempt_on_copy(mesh: QuadMesh, combo, seen: set, history: str):
    result = mesh.copy()
    try:
        apply_choice(result, combo, atomic=False)
    except (RuleRefused, NoMatch, MeshError):
        return "refused", None
    cert, graph = certificate_and_graph(result)
    if cert in seen:
        return "seen", None
    return "new", (_result(result, combo, cert, history, graph), result)


def _result(mesh: QuadMesh, combo, cert: str, history: str, graph=None) -> Result:
    label = step_label(combo)
    vef = (mesh.number_of_vertices(), mesh.number_of_edges(), mesh.number_of_faces())
    return Result(f"{history}-{label}" if history else label, cert, vef, _census(mesh, graph))


def _census(mesh: QuadMesh, graph=None) -> dict:
    c = singularity_census(mesh) if graph is None else graph.singularity_census()
    return {w: {str(k): n for k, n in c[w].items()} for w in ("interior", "boundary")}


def explore_parent(parent: QuadMesh, history: str, batch: Batch, library, seen: set, prune: bool,
                   attempt_limit: int | None = None, deadline: float | None = None):
    """Every attempt at one frontier mesh, in order.

    Yields ``("pruned", n, number of attempts to make)`` first, then ``("attempt", outcome, kept)`` for each attempt,
    and ``("cut", None, None)`` if the limit or the deadline stopped it before the end. ``seen``
    gets the certificates of the new results. The parent is left unchanged.
    """
    combos, pruned = batch_choices(batch, library, parent, prune)
    yield ("pruned", pruned, len(combos))
    for i, combo in enumerate(combos):
        if (attempt_limit is not None and i >= attempt_limit) or (deadline is not None and time.time() >= deadline):
            yield ("cut", None, None)
            return
        outcome, kept = attempt(parent, combo, seen, history)
        if kept is not None:
            seen.add(kept[0].certificate)
        yield ("attempt", outcome, kept)


@contextmanager
def paused_cyclic_gc():
    """Pause Python's cyclic garbage collector for an enumeration (as it was, afterwards).

    An enumeration keeps thousands of meshes (a run's frontier and results, a task's new
    results) and makes no reference cycles (tests/engine/test_enumeration.py checks it): the
    collector's full passes only walked the meshes kept so far, again and again. They took half
    the CPU time of the run's process in a parallel ``G-G-G`` kept in memory, and a sixth of a
    task's. Memory is still freed by reference counting.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def enumerate_sequence(
    mesh: QuadMesh,
    sequence: str | Sequence,
    library: dict[str, CompiledRule],
    max_results: int | None = None,
    max_attempts: int | None = None,
    time_limit: float | None = None,
    sink=None,
    prune: bool = True,
    workers: int = 1,
    executor=None,
    progress: Callable[[LevelReport], None] | None = None,
    resume: dict | None = None,
) -> Enumeration:
    """Apply a sequence at every site class of its site-less steps; keep the distinct results.

    Parameters
    ----------
    mesh : QuadMesh
        The start; not modified.
    sequence : str or Sequence
    library : dict of rule name to CompiledRule
    max_results, max_attempts, time_limit : optional budgets
        Distinct results of the last level, attempts, seconds (of this session, when resuming).
    sink : MemorySink or store.FolderSink, optional
        Where levels and results go (default: in memory, returned in ``meshes``). A sink that
        also has ``worker_encoding(index, last)`` and ``add_encoded(index, last, result, data)``
        gets its results encoded by the parallel workers (`parallel`).
    prune : bool
        Try one site per symmetry class (False: every site; the same results, for checks).
    workers : int
        Worker processes for each level; or give an ``executor`` (see `parallel`).
    progress : callable, optional
        Called with the current level's report after each frontier mesh.
    resume : dict, optional
        A checkpoint written by the sink (`store.FolderSink.resume_state`).

    Returns
    -------
    Enumeration
    """
    from .runner import resolve_sequence

    seq = resolve_sequence(sequence, library)
    start = time.monotonic()
    budget = _Budget(max_results, max_attempts, time_limit)
    sink = sink if sink is not None else MemorySink()
    levels = [LevelReport(str(b)) for b in seq.steps]
    counters = {"attempts": 0, "refused": 0}
    level0, parents_done, before = 0, 0, 0.0
    if resume:
        levels = [LevelReport(**lv) for lv in resume["levels"]]
        counters = {"attempts": resume["attempts"], "refused": resume["refused"]}
        level0, parents_done, before = resume["level"], resume["parents_done"], resume.get("seconds", 0.0)
    if workers > 1 and executor is None:
        from topofind.executors import open_executor

        with open_executor("process", workers=workers) as (pool, _):
            return enumerate_sequence(mesh, seq, library, max_results, max_attempts, time_limit, sink, prune,
                                      workers, pool, progress, resume)
    stop, cut, n = "exhaustive", None, len(seq.steps)
    with paused_cyclic_gc():
        for k in range(level0, n):
            report, last = levels[k], k == n - 1
            run = _LevelRun(k, last, seq.steps[k], levels, sink, budget, library, prune, counters, before, start)
            report.parents_total = 1 if k == 0 else sink.level_size(k - 1)
            frontier = [("", mesh)] if k == 0 else sink.frontier(k - 1)
            skip = parents_done if k == level0 else 0
            if executor is not None and report.parents_total - skip > 1:
                from .parallel import run_level_parallel

                stop = run_level_parallel(run, frontier, skip, workers, executor, progress)
            else:
                stop = run.run_serial(frontier, skip, progress)
            if stop != "exhaustive":
                report.complete, cut = False, k
                break
            run.boundary(k + 1, 0)
            sink.checkpoint(run.state)
            if report.distinct == 0:
                break
    result = Enumeration(
        count=levels[-1].distinct, exhaustive=stop == "exhaustive", stop_reason=stop, cut_level=cut,
        levels=levels, attempts=counters["attempts"], refused=counters["refused"],
        seconds=before + time.monotonic() - start,
    )
    sink.finish(result)
    return result


class _LevelRun:
    """The bookkeeping of one level: counters, budgets, the sink, checkpoints at parent boundaries."""

    def __init__(self, k, last, batch, levels, sink, budget, library, prune, counters, before, start):
        self.k, self.last, self.batch, self.levels, self.sink = k, last, batch, levels, sink
        self.report = levels[k]
        self.budget, self.library, self.prune, self.counters = budget, library, prune, counters
        self.seen = sink.start_level(k, last)
        self.before, self.start = before, start
        self.t0 = time.monotonic() - self.report.seconds
        self.state: dict = {}
        self.boundary(k, self.report.parents)

    def boundary(self, level: int, parents_done: int) -> None:
        """Note a consistent state: every attempt at the first ``parents_done`` parents is on record."""
        self.report.seconds = round(time.monotonic() - self.t0, 3)
        self.state = {
            "level": level, "parents_done": parents_done, **self.counters,
            "seconds": self.before + time.monotonic() - self.start,
            "levels": [dict(lv.__dict__) for lv in self.levels],
        }

    def record(self, outcome: str, kept, encoded: bool = False) -> str | None:
        """Count one attempt; keep its result; return a stop reason if a budget is now spent.

        ``kept`` is ``(Result, mesh)``, or with ``encoded`` ``(Result, the sink's encoding)``.
        """
        self.counters["attempts"] += 1
        self.budget.attempts += 1
        self.report.attempts += 1
        if outcome == "refused":
            self.counters["refused"] += 1
            self.report.refused += 1
        elif outcome == "new":
            self.seen.add(kept[0].certificate)
            if encoded:
                self.sink.add_encoded(self.k, self.last, kept[0], kept[1])
            else:
                self.sink.add(self.k, self.last, kept[0], kept[1])
            self.report.distinct += 1
            if self.last and self.budget.max_results is not None and self.report.distinct >= self.budget.max_results:
                return "max_results"
        if self.budget.attempts_left() == 0:
            return "max_attempts"
        return None

    def parent_done(self, i: int, progress) -> None:
        self.report.parents = i + 1
        self.boundary(self.k, i + 1)
        self.sink.checkpoint(self.state)
        if progress is not None:
            progress(self.report)

    def stopped(self, reason: str, more: bool) -> str:
        """A budget stopped the level: exhaustive all the same if nothing was left to try."""
        self.report.seconds = round(time.monotonic() - self.t0, 3)
        self.sink.checkpoint(self.state)
        return reason if more else "exhaustive"

    def run_serial(self, frontier, skip, progress) -> str:
        for i, (history, parent) in enumerate(frontier):
            if i < skip:
                continue
            if not self.budget.time_left():
                return self.stopped("time_limit", True)
            events = explore_parent(parent, history, self.batch, self.library, self.seen, self.prune,
                                    self.budget.attempts_left(), self.budget.deadline)
            total = done = 0
            for kind, value, kept in events:
                if kind == "pruned":
                    self.report.pruned += value
                    total = kept
                elif kind == "cut":
                    return self.stopped("time_limit" if not self.budget.time_left() else "max_attempts", True)
                else:
                    done += 1
                    stop = self.record(value, kept)
                    if stop:
                        return self.stopped(stop, done < total or i + 1 < self.report.parents_total)
            self.parent_done(i, progress)
        return "exhaustive"


def estimate_count(mesh: QuadMesh, sequence: str | Sequence, library, enumeration: Enumeration, sink,
                   probes: int = 200, seed: int = 0, seconds: float = 5.0) -> dict:
    """Knuth's random-probe estimate of the number of distinct results of a budget-cut run.

    From the last complete level (its distinct meshes are known exactly, D of them), each probe
    picks one of them at random and walks the remaining levels choosing a random site class at
    each (a refused attempt ends the probe with 0); the probe's estimate is D times the product of
    the numbers of classes met. Their mean estimates the number of successful paths; times the
    fraction of distinct results among the successes of the cut level, the number of distinct
    results. The spread is the standard error of the mean, scaled the same way.

    The estimate runs high: repeats among the results of the levels after the cut are not seen
    (``G-G-G`` from topology 0, cut in its second level, is estimated at 28,000-34,000 for an
    exact 19,966), and the spread understates the uncertainty of deep trees.
    """
    from .runner import resolve_sequence

    seq = resolve_sequence(sequence, library)
    cut = enumeration.cut_level
    rng = random.Random(seed)
    if cut == 0:
        parents = [("", mesh)]
    else:
        parents = list(itertools.islice(sink.frontier(cut - 1), 100_000))
    d = len(parents)
    values = []
    deadline = time.monotonic() + seconds
    while len(values) < probes and time.monotonic() < deadline and parents:
        _, start = rng.choice(parents)
        current, weight = start.copy(), float(d)
        for batch in seq.steps[cut:]:
            combos, _ = batch_choices(batch, library, current)
            if not combos:
                weight = 0.0
                break
            weight *= len(combos)
            try:
                apply_choice(current, rng.choice(combos))
            except (RuleRefused, NoMatch, MeshError):
                weight = 0.0
                break
        values.append(weight)
    if not values:
        return {"count": 0, "spread": 0.0, "probes": 0, "cut_level": cut}
    mean = sum(values) / len(values)
    var = sum((v - mean) ** 2 for v in values) / max(1, len(values) - 1)
    report = enumeration.levels[cut]
    successes = report.attempts - report.refused
    ratio = report.distinct / successes if successes else 1.0
    return {
        "count": round(mean * ratio, 1),
        "spread": round(math.sqrt(var / len(values)) * ratio, 1),
        "probes": len(values),
        "cut_level": cut,
        "paths": round(mean, 1),
        "distinct_ratio": round(ratio, 4),
    }


def sample_sequence(mesh: QuadMesh, sequence: str | Sequence, library, n: int, seed: int = 0,
                    max_attempts: int | None = None, time_limit: float | None = None,
                    stall: int | None = None) -> Iterator[tuple[Result, QuadMesh]]:
    """Draw up to ``n`` distinct results by random site choices at each step, reproducibly.

    Each draw walks the sequence from the start: at each step, a random site class (a refused one
    is put aside and another drawn, until one applies or none is left). Draws stop at ``n``
    distinct results, at a budget, or after ``stall`` draws in a row found nothing new (default
    ``50 + 10 n``): the caller then knows the space may be smaller than ``n``.
    """
    from .runner import resolve_sequence

    seq = resolve_sequence(sequence, library)
    rng = random.Random(seed)
    seen: set[str] = set()
    stall = 50 + 10 * n if stall is None else stall
    deadline = None if time_limit is None else time.monotonic() + time_limit
    attempts = misses = found = 0
    while found < n and misses < stall:
        if deadline is not None and time.monotonic() >= deadline:
            return
        if max_attempts is not None and attempts >= max_attempts:
            return
        current, history, ok = mesh.copy(), "", True
        for batch in seq.steps:
            combos, _ = batch_choices(batch, library, current)
            rng.shuffle(combos)
            for combo in combos:
                attempts += 1
                try:
                    apply_choice(current, combo)
                except (RuleRefused, NoMatch, MeshError):
                    continue
                label = step_label(combo)
                history = f"{history}-{label}" if history else label
                break
            else:
                ok = False
                break
        if not ok:
            misses += 1
            continue
        cert = certificate(current)
        if cert in seen:
            misses += 1
            continue
        seen.add(cert)
        misses = 0
        found += 1
        yield Result(history, cert, tuple(invariants(current)[:3]), _census(current)), current
