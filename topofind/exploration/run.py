"""Run a study: every design through the pipeline on an executor, cached, then the report.

`explore` is the main job of topofind (paper §5): the start topology is built once (the
medial-axis decomposition, or a file, renumbered if asked), then for each design one geometry task
(rules, dense mesh, relaxation, pattern, metrics) and, when it succeeds, one sizing task per support
condition. Tasks go to any `concurrent.futures.Executor` as soon as their inputs exist; each result
is cached under the content hash of its inputs (`cache`), so a second run, or a run after an
interruption, recomputes only what changed, and two runs on one folder share their work. A design
that fails (a sequence that does not apply, a rule the library does not know) keeps its record
with the reason; nothing stops the others. The report is rebuilt only when its inputs changed.

Output folder::

    designs/NAME/  coarse.json  pattern.json  metrics.json  frame-M1.json ...  design.json
    table.csv  table.md  gallery.png  som.png  report.html
    .cache/    the stage results, and the digest of the report's inputs

Every file is written atomically, and each design folder is swapped in whole.
"""

from __future__ import annotations

import dataclasses
import errno
import json
import os
import shutil
import tempfile
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from topofind.errors import InputError, TopofindError
from topofind.formats.atomic import UMASK, write_text_atomic

from .cache import StageCache, content_hash, file_digest, is_plain_json_list
from .pipeline import GeometryTask, SizingTask, Structure, geometry_stage, rule_library, sizing_stage
from .records import DesignRecord, GeometryResult, SizingResult, Status
from .source import resolve_source
from .source import start_topology as _start_topology
from .study import Study

__all__ = ["explore", "start_topology", "code_digest", "StudyOutcome"]

#: seconds between two looks at the entries another run is computing
POLL = 0.2


@dataclass
class StudyOutcome:
    """What `explore` did: the design records (study order), the files written, the counts of
    stages computed, taken from the cache and found damaged (recomputed), whether the report was
    rebuilt, and the wall-clock time."""

    records: list[DesignRecord]
    files: dict = field(default_factory=dict)
    computed: int = 0
    cached: int = 0
    damaged: int = 0
    report_rebuilt: bool = False
    seconds: float = 0.0
    summary: dict = field(default_factory=dict)

    @property
    def failed(self) -> list[DesignRecord]:
        """The designs that are not complete (failed or partial)."""
        return [r for r in self.records if r.status is not Status.OK]

    def _repr_html_(self) -> str:
        """The interactive study report inline in a notebook, from the folder the report was written to."""
        table = self.files.get("table.csv")
        if table is None:
            return f"<p>{len(self.records)} designs, {len(self.failed)} failed (no report written)</p>"
        from topofind.viewer.notebook import study_html

        return study_html(Path(table).parent)


# ------------------------------------------------------------------------------ start topology


def start_topology(study: Study):
    """The coarse mesh every design of ``study`` starts from, and a phrase saying where it came from."""
    source = resolve_source(**study.source)
    mesh, _, origin = _start_topology(source, start=study.start, spacing=study.spacing, renumber=study.renumber,
                                      where=f"{study.path}: renumber")
    return mesh, origin


def _rule_digests(study: Study) -> dict:
    import topofind.rules as builtin

    folders = [Path(builtin.__file__).parent, *map(Path, study.rules_dirs)]
    return {str(p.name if i == 0 else p): file_digest(p)
            for i, folder in enumerate(folders) for p in sorted(folder.glob("*.rule"))}


# ------------------------------------------------------------------------------------ records


def code_digest() -> str:
    """SHA-256 over topofind's own source, grammar and rule files: a new version of the code
    makes new cache keys (the version number alone would not change with every edit)."""
    import topofind
    import topofind.engine
    import topofind.grammar
    import topofind.rules

    # The package and the three top-level folders mapped into it (pyproject's package-dir):
    # every file that can change a result, found by walking, not by a list kept by hand.
    roots = [Path(m.__file__).resolve().parent for m in (topofind, topofind.engine, topofind.grammar, topofind.rules)]
    paths = sorted({p for root in roots for ext in ("*.py", "*.lark", "*.rule") for p in root.rglob(ext)
                    if "__pycache__" not in p.parts})
    return content_hash({str(p.relative_to(next(r for r in roots if p.is_relative_to(r)).parent)): file_digest(p)
                         for p in paths})


def _unknown_rules(study: Study, library) -> dict[str, str]:
    """Per design, the refusal of a sequence naming a rule the library does not know (the design
    fails alone: its row says why)."""
    from topofind.grammar.sequence import parse_sequence

    out = {}
    for d in study.designs:
        if not d.sequence:
            continue
        names = [step.rule for batch in parse_sequence(d.sequence).steps for step in batch.items
                 if step.lizard is None]  # a lizard step L[...] names no rule
        unknown = [n for n in dict.fromkeys(names) if n not in library]
        if unknown:
            out[d.name] = (f"unknown rule '{unknown[0]}' in {d.sequence!r} "
                           f"(known: {', '.join(sorted(library))})")
    return out


def _sweep(folder: Path) -> None:
    """Remove what a killed run left half-written: design folders still being filled."""
    designs = folder / "designs"
    if designs.is_dir():
        for p in designs.glob(".*"):
            if p.is_dir():
                shutil.rmtree(p, ignore_errors=True)


def _failure(exc: BaseException) -> str:
    if isinstance(exc, TopofindError):
        return str(exc).splitlines()[0] if str(exc) else exc.__class__.__name__
    # a bug, not bad input: keep the study going, say where it happened
    frame = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    where = f" at {Path(frame.filename).name}:{frame.lineno}" if frame else ""
    return f"internal error {exc.__class__.__name__}{where}: {exc}"


def _topology(geometry: GeometryResult, names, strips_max: int) -> dict:
    """The topology metrics of the design's coarse mesh (cheap: computed with the record, not cached)."""
    if not names:
        return {}
    from topofind.formats.topofind_json import mesh_from_dict
    from topofind.metrics.topology import topology_metrics

    out = topology_metrics(mesh_from_dict(geometry.coarse, "coarse mesh"), names, strips_max)
    if "strips_to_delete" in out:
        out["strips_to_delete_max"] = strips_max  # the bound the value was computed with (k + 1: more than k)
    return out


def _record(design, geometry: GeometryResult | None, sizing: dict, conditions: list[str],
            error: str | None, topology=(), strips_max: int = 2) -> DesignRecord:
    if error is not None or geometry is None:
        return DesignRecord(design.name, design.sequence, Status.FAILED, error or "no geometry", family=design.family)
    metrics = dict(geometry.metrics, **_topology(geometry, topology, strips_max))
    rec = DesignRecord(design.name, design.sequence, Status.OK, family=design.family, metrics=metrics,
                       counts=dict(geometry.counts), coarse=geometry.drawing["coarse"],
                       seconds={"geometry": round(geometry.seconds, 3)})
    missing = []
    for c in conditions:
        s = sizing.get(c)
        if s is None:
            missing.append(f"{c} not run")
            continue
        rec.conditions[c] = dataclasses.replace(s, model=None)
        rec.seconds[c] = round(s.seconds, 3)
    rec.pattern = dict(geometry.drawing["pattern"], thrust_points=rec.thrust_points)
    rec = rec.with_outcome()
    if missing:
        rec.status, rec.message = Status.PARTIAL, "; ".join(missing + ([rec.message] if rec.message else []))
    folds = rec.counts.get("inverted_faces", 0)
    if folds:  # a folded pattern cannot be built: its row says so and it is not ranked
        rec.status, rec.message = Status.FOLDED, "; ".join([f"{folds} faces inverted in plan"]
                                                           + ([rec.message] if rec.message else []))
    return rec


def _write_json(path: Path, data) -> None:
    path.write_text(json.dumps(data, indent=None, separators=(",", ":"), allow_nan=False), encoding="utf-8")


def _jsonable(value):
    if is_plain_json_list(value) and all(v - v == 0 for v in value if type(v) is float):  # finite: as it is
        return value
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, np.floating):
        return float(value) if np.isfinite(value) else None
    return value


def _design_files(work: Path, rec: DesignRecord, geometry: GeometryResult, sizing: dict) -> dict:
    sizing = {c: sizing[c] for c in sorted(sizing)}  # conditions come in as they finish: write them by name
    _write_json(work / "coarse.json", _jsonable(geometry.coarse))
    _write_json(work / "pattern.json", _jsonable({
        "format": "topofind/pattern-result", "vertices": geometry.vertices, "faces": geometry.faces,
        "singular": rec.pattern["singular"], "boundary": geometry.boundary,
        "thrust_points": {c: s.thrust_points for c, s in sizing.items()}}))
    _write_json(work / "metrics.json", _jsonable(dict(rec.metrics, per_face=geometry.per_face)))
    files = {"coarse": "coarse.json", "pattern": "pattern.json", "metrics": "metrics.json"}
    for c, s in sizing.items():
        if s.model:
            _write_json(work / f"frame-{c}.json", s.model)
            files[f"frame-{c}"] = f"frame-{c}.json"
    return files


def _swap(work: Path, target: Path, attempts: int = 5) -> None:
    """Rename ``work`` over ``target`` (a folder), the old one moved aside and removed; another run
    on the folder may swap the same design in at the same moment (with the same files): retry."""
    for attempt in range(attempts):
        old = target.with_name(f".{target.name}.old.{time.time_ns()}")
        try:
            target.rename(old)
        except FileNotFoundError:
            old = None
        try:
            work.rename(target)
            return
        except OSError as exc:
            if exc.errno not in (errno.ENOTEMPTY, errno.EEXIST) or attempt == attempts - 1:
                raise
        finally:
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)


def _write_design(folder: Path, rec: DesignRecord, geometry: GeometryResult | None, sizing: dict) -> None:
    """Swap in the design's folder whole: written beside it, then renamed over it."""
    target = folder / "designs" / rec.design
    target.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{rec.design}.", dir=target.parent))
    try:
        os.chmod(work, 0o777 & ~UMASK)  # mkdtemp makes 0700
        files = _design_files(work, rec, geometry, sizing) if geometry is not None else {}
        rec.files = {k: f"designs/{rec.design}/{v}" for k, v in files.items()}
        _write_json(work / "design.json", _jsonable(rec.to_dict()))
        _swap(work, target)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise


# ---------------------------------------------------------------------------------- the study


def _tasks(study: Study, quick: bool, start_dict: dict, rules_digest: str) -> dict[str, GeometryTask]:
    settings = study.settings(quick)
    return {d.name: GeometryTask(
        start=start_dict, sequence=d.sequence, rules_dirs=tuple(study.rules_dirs), rules_digest=rules_digest,
        source=study.source, target_length=settings["target_length"], density=settings["density"],
        pattern=study.pattern, relax_iterations=study.relax_iterations, damping=study.damping,
        embedding=study.embedding, fold_guard=study.fold_guard, planarity=study.planarity) for d in study.designs}


class _Run:
    """The scheduling of one study run: stages submitted as their inputs exist, results cached,
    entries another run is computing waited for (their locks polled)."""

    def __init__(self, study: Study, folder: Path, executor, cache: StageCache, tasks: dict, context: dict,
                 *, fresh: bool, progress, refused: dict):
        self.study, self.folder, self.executor, self.cache, self.fresh = study, folder, executor, cache, fresh
        self.tasks, self.progress = tasks, progress
        self.conditions = study.condition_names
        self.structure = Structure(study.thickness, study.deflection_limit, study.utilisation, study.D_max)
        # the designs share one start (100 kB of curved edges for the British Museum): its digest
        # in their keys, computed once, instead of walking it for every design
        starts: dict[int, str] = {}
        self.gkeys = {}
        for name, t in tasks.items():
            if id(t.start) not in starts:
                starts[id(t.start)] = content_hash(t.start)
            self.gkeys[name] = content_hash({"stage": "geometry", **context, **t.key_fields(), "start": starts[id(t.start)]})
        self.by_name = {d.name: d for d in study.designs}
        self.geometry: dict[str, GeometryResult] = {}
        self.errors: dict[str, str] = dict(refused)
        self.sizing: dict[str, dict] = {d.name: {} for d in study.designs}
        self.records: dict[str, DesignRecord] = {}
        self.pending: dict = {}  # future -> (kind, design, condition, key)
        self.waiting: dict = {}  # key -> (kind, design, condition): another run computes it
        self.computed = self.cached = 0

    # -- helpers
    def note(self, stage, name, status):
        if self.progress is not None:
            self.progress(stage, name, status)

    def skey(self, name, c):
        return content_hash({"stage": "sizing", "geometry": self.gkeys[name], "condition": c,
                             "where": self.study.conditions[c], "structure": self.structure})

    def lookup(self, kind, key):
        read = GeometryResult.from_dict if kind == "geometry" else SizingResult.from_dict
        return None if self.fresh else self.cache.get(key, kind, read)

    def finish_if_complete(self, name):
        if name in self.records or (name not in self.errors and len(self.sizing[name]) < len(self.conditions)):
            return
        rec = _record(self.by_name[name], self.geometry.get(name), self.sizing[name], self.conditions,
                      self.errors.get(name), self.study.topology, self.study.strips_to_delete_max)
        _write_design(self.folder, rec, self.geometry.get(name), self.sizing[name])  # sets its files
        self.records[name] = rec

    # -- stages
    def start(self, kind, name, c, key):
        """Take the stage from the cache, or compute it (its entry locked), or wait for the run
        that is computing it."""
        hit = self.lookup(kind, key)
        if hit is None and self.cache.claim(key):
            hit = self.lookup(kind, key)  # finished by another run between the two looks?
            if hit is None:
                if kind == "geometry":
                    fut = self.executor.submit(geometry_stage, self.tasks[name])
                else:
                    fut = self.executor.submit(sizing_stage, SizingTask(c, self.study.conditions[c], self.geometry[name],
                                                                          self.structure))
                self.pending[fut] = (kind, name, c, key)
                return
        if hit is None:
            self.waiting[key] = (kind, name, c)
            return
        self.cache.release(key)
        self.cached += 1
        self.note(c or "geometry", name, "cached")
        self.accept(kind, name, c, hit)

    def accept(self, kind, name, c, result):
        if kind == "geometry":
            self.geometry[name] = result
            for cc in self.conditions:
                self.start("sizing", name, cc, self.skey(name, cc))
        else:
            self.sizing[name][c] = result
        self.finish_if_complete(name)

    def done(self, fut):
        kind, name, c, key = self.pending.pop(fut)
        exc = fut.exception()
        if isinstance(exc, BrokenExecutor):  # a worker died: the others' work is lost too
            raise InputError(f"a worker process died ({exc.__class__.__name__}); the finished stages are "
                             f"cached in {self.folder / '.cache'}: run again to resume") from None
        out = fut.result() if exc is None else {"error": _failure(exc)}
        if "error" in out:
            self.cache.release(key)
            if kind == "geometry":
                self.errors[name] = out["error"]
                for stage in ["geometry", *self.conditions]:
                    self.note(stage, name, "failed")
                self.finish_if_complete(name)
                return
            out = {"result": SizingResult(c, Status.FAILED, out["error"])}
        else:
            self.cache.put(key, kind, out["result"].to_dict())
            self.cache.release(key)
            self.computed += 1
        result = out["result"]
        self.note(c or "geometry", name, "done" if kind == "geometry" or result.ok else "failed")
        self.accept(kind, name, c, result)

    def poll_waiting(self):
        for key, (kind, name, c) in list(self.waiting.items()):
            if self.cache.claim(key):
                del self.waiting[key]
                self.start(kind, name, c, key)

    def run(self):
        try:
            for d in self.study.designs:
                if d.name in self.errors:
                    for stage in ["geometry", *self.conditions]:
                        self.note(stage, d.name, "failed")
                    self.finish_if_complete(d.name)
                else:
                    self.start("geometry", d.name, None, self.gkeys[d.name])
            while self.pending or self.waiting:
                if self.pending:
                    finished, _ = wait(list(self.pending), timeout=POLL if self.waiting else None,
                                       return_when=FIRST_COMPLETED)
                    for fut in finished:
                        self.done(fut)
                else:
                    time.sleep(POLL)
                self.poll_waiting()
        except BaseException:
            for fut in self.pending:
                fut.cancel()
            raise
        finally:
            self.cache.release_all()
        return [self.records[d.name] for d in self.study.designs]  # every design ends as a record


def _open_folder(folder: Path):
    """Create the output folder and take the run's shared lock; sweep what a killed run left
    half-written only when no other run is using the folder."""
    import fcntl

    try:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / ".cache").mkdir(exist_ok=True)
        fd = os.open(folder / ".cache" / "runs.lock", os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:
        raise InputError(f"output folder {folder}: {exc.strerror or exc}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        _sweep(folder)  # alone on the folder: what is half-written was left by a dead run
    except OSError:
        pass
    fcntl.flock(fd, fcntl.LOCK_SH)
    return fd


#: summary keys that change from run to run without changing the report's content
_VOLATILE = ("seconds", "workers", "computed", "cached", "damaged")
REPORT_FILES = ("table.csv", "table.md", "gallery.png", "som.png", "report.html")


def _report(folder: Path, records: list[DesignRecord], summary: dict, code: str) -> tuple[dict, bool]:
    """Write the report unless its inputs (records, summary, code) are those of the report in
    ``folder`` already: ``(files, rebuilt)``."""
    state = folder / ".cache" / "report.json"
    digest = content_hash({"records": [r.to_dict(drawings=True) for r in records], "code": code,
                           "summary": {k: v for k, v in summary.items() if k not in _VOLATILE}})
    files = {name: folder / name for name in REPORT_FILES}
    try:
        same = json.loads(state.read_text(encoding="utf-8")).get("digest") == digest
    except (OSError, ValueError, AttributeError):
        same = False
    if same and all(p.is_file() for p in files.values()):
        return files, False
    from .report import write_report

    files = write_report(folder, records, summary)
    write_text_atomic(state, json.dumps({"digest": digest}))
    return files, True


def explore(study: Study, output, executor, *, quick: bool = False, progress=None, fresh: bool = False,
            report: bool = True, executor_description: str = "", cache=None) -> StudyOutcome:
    """Run every design of ``study`` on ``executor``; write the designs and the report to ``output``.

    Parameters
    ----------
    study : Study
        Its families are expanded first (`topofind.exploration.families.expand_study`).
    output : path of the output folder (created)
    executor : concurrent.futures.Executor
    quick : use the study's ``quick_target_length`` (a coarse density, for first looks and tests)
    progress : callable ``(stage, design, status)``, optional; ``stage`` is ``"geometry"`` or a
        condition name, ``status`` ``"cached"``, ``"done"`` or ``"failed"``
    fresh : ignore the cache (results are still stored)
    report : write table.csv, table.md, gallery.png, som.png and report.html (when their inputs
        changed)
    cache : folder of the stage cache, optional (default ``output/.cache``): another folder's, so
        that this run's stage results serve that folder's runs (the search's geometry probes)

    Raises
    ------
    InputError
        When the start topology cannot be built, the rules do not load or a family does not
        expand (no design can start); nothing is written then.
    """
    from topofind.formats.topofind_json import mesh_to_dict

    from .families import expand_study

    t0 = time.perf_counter()
    folder = Path(output)
    # what stops the whole study stops it before anything is written: the rules, the surface, the
    # start topology, the families' expansion
    rules = _rule_digests(study)
    rules_digest = content_hash(rules)
    library = rule_library(study.rules_dirs, rules_digest)
    resolve_source(**study.source)  # a surface that does not read stops every design: say so first
    start, origin = start_topology(study)
    study = expand_study(study, start, library)
    refused = _unknown_rules(study, library)
    lock = _open_folder(folder)
    try:
        cache = StageCache(Path(cache) if cache is not None else folder / ".cache")
        files = {k: file_digest(v) for k, v in (("domain", study.domain), ("surface", study.surface)) if v}
        code = code_digest()
        tasks = _tasks(study, quick, mesh_to_dict(start), rules_digest)
        run = _Run(study, folder, executor, cache, tasks, {"code": code, "rules": rules, "files": files},
                   fresh=fresh, progress=progress, refused=refused)
        outcome = StudyOutcome(records=run.run(), computed=run.computed, cached=run.cached, damaged=cache.damaged)
        outcome.seconds = time.perf_counter() - t0
        outcome.summary = {
            "name": study.name, "metrics": study.metric_names,
            "units": {"C": "-", "S": "-", "L": "m", **{c: "t" for c in study.condition_names}},
            "reference": study.reference, "origin": origin, "quick": quick,
            "settings": dict(study.settings(quick), designs=len(study.designs)),
            "seconds": round(outcome.seconds, 1), "workers": executor_description,
            "computed": outcome.computed, "cached": outcome.cached, "damaged": outcome.damaged,
        }
        if study.families:
            outcome.summary["families"] = study.families
        if report:
            outcome.files, outcome.report_rebuilt = _report(folder, outcome.records, outcome.summary, code)
            outcome.seconds = time.perf_counter() - t0
        return outcome
    finally:
        os.close(lock)
