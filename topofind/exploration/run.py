"""Run a study: every design through the pipeline on an executor, cached, then the report.

`explore` is the main job of topofind (paper §5): the start topology is built once (the
medial-axis decomposition, or a file, renumbered if asked), then for each design one geometry task
(rules, dense mesh, relaxation, pattern, metrics) and, when it succeeds, one sizing task per support
condition. Tasks go to any `concurrent.futures.Executor` as soon as their inputs exist; each result
is cached under the content hash of its inputs (`cache`), so a second run, or a run after an
interruption, recomputes only what changed. A design that fails keeps its record with the reason;
nothing stops the others.

Output folder::

    designs/NAME/  coarse.json  pattern.json  metrics.json  frame-M1.json ...  design.json
    table.csv  table.md  gallery.png  som.png  report.html
    .cache/    the stage results

Every file is written atomically, and each design folder is swapped in whole.
"""

from __future__ import annotations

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
from topofind.formats.atomic import UMASK

from .cache import StageCache, content_hash, file_digest
from .pipeline import geometry_stage, sizing_stage, sizing_task
from .study import Study

__all__ = ["explore", "start_topology", "StudyOutcome"]


@dataclass
class StudyOutcome:
    """What `explore` did: the design records (study order), the files written, the counts of
    stages computed and taken from the cache, and the wall-clock time."""

    records: list[dict]
    files: dict = field(default_factory=dict)
    computed: int = 0
    cached: int = 0
    seconds: float = 0.0
    summary: dict = field(default_factory=dict)

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.records if r["status"] != "ok"]


# ------------------------------------------------------------------------------ start topology


def start_topology(study: Study):
    """The coarse mesh every design starts from, and a phrase saying where it came from."""
    from topofind.engine.examples import topology_0
    from topofind.engine.relabel import relabel_like

    if study.start:
        from topofind.formats import read_mesh

        mesh, origin = read_mesh(study.start), f"the coarse mesh {study.start}"
    else:
        from topofind.geometry.decomposition import decompose

        if study.example == "british-museum":
            from topofind.examples.british_museum import british_museum_domain, british_museum_surface

            domain, surface = british_museum_domain(), british_museum_surface()
        else:
            from topofind.geometry.domain import load_domain

            domain = load_domain(study.domain)
            surface = None
            if study.surface:
                from topofind.geometry.surfaces import load_surface

                surface = load_surface(study.surface)
        dec = decompose(domain, spacing=study.spacing, surface=surface)
        mesh = dec.mesh
        origin = f"the medial axis of {study.example or Path(study.domain).name} ({dec.samples.spacing:.2f} m sampling)"
    if study.renumber == "topology-0":
        try:
            mesh = relabel_like(mesh, topology_0())
        except ValueError:
            raise InputError(f"{study.path}: renumber = \"topology-0\": the start topology "
                             f"({mesh.number_of_vertices()}/{mesh.number_of_edges()}/{mesh.number_of_faces()} V/E/F) "
                             "is not an oriented copy of the built-in topology 0") from None
        origin += ", renumbered onto topology 0"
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


def _check_inputs(study: Study, rules_digest: str) -> None:
    """Refuse, before any design runs, what every design shares: the rules (and the rules each
    sequence names), the surface."""
    from topofind.grammar.sequence import parse_sequence

    from .pipeline import rule_library, surface_and_curves

    library = rule_library(study.rules_dirs, rules_digest)
    for d in study.designs:
        if not d.sequence:
            continue
        for batch in parse_sequence(d.sequence).steps:
            for step in batch.items:
                if step.rule not in library:
                    raise InputError(f"{study.path}: design {d.name}: unknown rule '{step.rule}' in "
                                     f"{d.sequence!r} (known: {', '.join(sorted(library))})")
    surface_and_curves(study.source)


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


def _record(design, geometry: dict | None, sizing: dict, conditions: list[str], error: str | None) -> dict:
    rec = {"design": design.name, "sequence": design.sequence, "status": "ok",
           "C": None, "S": None, "L": None, "L_relative": None, "conditions": {}, "counts": {},
           "coarse": None, "pattern": None, "files": {}, "seconds": {}}
    for c in conditions:
        rec[c] = None
    if error is not None or geometry is None:
        rec["status"] = f"failed: {error}"
        return rec
    rec.update({k: geometry["metrics"][k] for k in ("C", "S", "L", "L_relative")})
    rec["counts"] = geometry["counts"]
    rec["coarse"] = geometry["drawing"]["coarse"]
    rec["pattern"] = dict(geometry["drawing"]["pattern"], thrust_points={
        c: s["thrust_points"] for c, s in sizing.items() if s.get("thrust_points")})
    rec["seconds"]["geometry"] = round(geometry["seconds"], 3)
    bad = []
    if rec["counts"].get("inverted_faces"):  # a folded pattern cannot be built: say so in its row
        bad.append(f"folded ({rec['counts']['inverted_faces']} faces inverted in plan)")
    for c in conditions:
        s = sizing.get(c)
        if s is None:
            bad.append(f"{c} not run")
            continue
        rec["conditions"][c] = {k: s[k] for k in ("status", "D", "governing", "deflection", "utilisation",
                                                  "buckling_factor", "evaluations")}
        rec[c] = s["mass"]
        rec["seconds"][c] = round(s["seconds"], 3)
        if s["status"] != "ok":
            bad.append(f"{c} {s['status']}")
    if bad:
        rec["status"] = "partial: " + "; ".join(bad)
    return rec


def _write_json(path: Path, data) -> None:
    path.write_text(json.dumps(data, indent=None, separators=(",", ":"), allow_nan=False), encoding="utf-8")


def _jsonable(value):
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


def _write_design(folder: Path, rec: dict, geometry: dict | None, sizing: dict) -> None:
    """Swap in the design's folder whole: written beside it, then renamed over it."""
    target = folder / "designs" / rec["design"]
    target.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{rec['design']}.", dir=target.parent))
    try:
        os.chmod(work, 0o777 & ~UMASK)  # mkdtemp makes 0700
        files = {}
        if geometry is not None:
            _write_json(work / "coarse.json", _jsonable(geometry["coarse"]))
            _write_json(work / "pattern.json", _jsonable({
                "format": "topofind/pattern-result", "vertices": geometry["vertices"], "faces": geometry["faces"],
                "singular": rec["pattern"]["singular"], "boundary": geometry["boundary"],
                "thrust_points": {c: s.get("thrust_points", []) for c, s in sizing.items()}}))
            _write_json(work / "metrics.json", _jsonable({
                "C": rec["C"], "S": rec["S"], "L": rec["L"], "L_relative": rec["L_relative"],
                "per_face": geometry["per_face"]}))
            files.update(coarse="coarse.json", pattern="pattern.json", metrics="metrics.json")
            for c, s in sizing.items():
                if s.get("model"):
                    _write_json(work / f"frame-{c}.json", s["model"])
                    files[f"frame-{c}"] = f"frame-{c}.json"
        rec["files"] = {k: f"designs/{rec['design']}/{v}" for k, v in files.items()}
        # the drawings' arrays are in coarse.json and pattern.json already
        saved = {k: v for k, v in rec.items() if k not in ("coarse", "pattern")}
        saved["thrust_points"] = (rec.get("pattern") or {}).get("thrust_points", {})
        _write_json(work / "design.json", _jsonable(saved))
        old = None
        if target.exists():
            old = target.with_name(f".{rec['design']}.old.{time.time_ns()}")
            target.rename(old)
        work.rename(target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise


# ---------------------------------------------------------------------------------- the study


def explore(study: Study, output, executor, *, quick: bool = False, progress=None, fresh: bool = False,
            report: bool = True, executor_description: str = "") -> StudyOutcome:
    """Run every design of ``study`` on ``executor``; write the designs and the report to ``output``.

    Parameters
    ----------
    study : Study
    output : path of the output folder (created)
    executor : concurrent.futures.Executor
    quick : use the study's ``quick_target_length`` (a coarse density, for first looks and tests)
    progress : callable ``(stage, design, status)``, optional; ``stage`` is ``"geometry"`` or a
        condition name, ``status`` ``"cached"``, ``"done"`` or ``"failed"``
    fresh : ignore the cache (results are still stored)
    report : write table.csv, table.md, gallery.png, som.png and report.html

    Raises
    ------
    InputError
        When the start topology cannot be built (the designs cannot start).
    """
    t0 = time.perf_counter()
    folder = Path(output)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        _sweep(folder)
    except OSError as exc:
        raise InputError(f"output folder {folder}: {exc.strerror or exc}") from None
    cache = StageCache(folder / ".cache")
    from topofind.formats.topofind_json import mesh_to_dict

    rules = _rule_digests(study)
    rules_digest = content_hash(rules)
    _check_inputs(study, rules_digest)
    start, origin = start_topology(study)
    start_dict = mesh_to_dict(start)
    conditions = study.condition_names
    files = {k: file_digest(v) for k, v in (("domain", study.domain), ("surface", study.surface)) if v}
    context = {"code": code_digest(), "rules": rules, "files": files}
    settings = study.settings(quick)
    tasks, gkeys = {}, {}
    for d in study.designs:
        task = {
            "start": start_dict, "sequence": d.sequence, "rules_dirs": study.rules_dirs,
            "rules_digest": rules_digest, "source": study.source,
            "target_length": settings["target_length"], "density": settings["density"], "pattern": study.pattern,
            "relax_iterations": study.relax_iterations, "embedding": study.embedding, "fold_guard": study.fold_guard,
            "damping": study.damping, "planarity": study.planarity, "conditions": study.conditions,
            "structure": {"thickness": study.thickness, "deflection_limit": study.deflection_limit,
                          "utilisation": study.utilisation, "D_max": study.D_max},
        }
        tasks[d.name] = task
        gkeys[d.name] = content_hash({"stage": "geometry", **context,
                                      **{k: v for k, v in task.items() if k not in ("structure", "rules_dirs", "conditions")}})
    geometry: dict[str, dict | None] = {}
    errors: dict[str, str] = {}
    sizing: dict[str, dict] = {d.name: {} for d in study.designs}
    records: dict[str, dict] = {}
    pending: dict = {}
    outcome = StudyOutcome(records=[])
    by_name = {d.name: d for d in study.designs}

    def note(stage, name, status):
        if progress is not None:
            progress(stage, name, status)

    def skey(name, c):
        t = tasks[name]
        return content_hash({"stage": "sizing", "geometry": gkeys[name], "condition": c,
                             "where": t["conditions"][c], "structure": t["structure"]})

    def finish_if_complete(name):
        if name in records or (name not in errors and len(sizing[name]) < len(conditions)):
            return
        records[name] = _record(by_name[name], geometry.get(name), sizing[name], conditions, errors.get(name))
        _write_design(folder, records[name], geometry.get(name), sizing[name])  # sets its "files"

    def geometry_ready(name, g):
        geometry[name] = g
        for c in conditions:
            k = skey(name, c)
            hit = None if fresh else cache.get(k)
            if hit is not None:
                sizing[name][c] = hit
                outcome.cached += 1
                note(c, name, "cached")
            else:
                pending[executor.submit(sizing_stage, sizing_task(g, c, tasks[name]))] = ("sizing", name, c, k)
        finish_if_complete(name)

    try:
        for d in study.designs:
            hit = None if fresh else cache.get(gkeys[d.name])
            if hit is not None:
                outcome.cached += 1
                note("geometry", d.name, "cached")
                geometry_ready(d.name, hit)
            else:
                pending[executor.submit(geometry_stage, tasks[d.name])] = ("geometry", d.name, None, gkeys[d.name])
        while pending:
            finished, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            for fut in finished:
                kind, name, c, key = pending.pop(fut)
                exc = fut.exception()
                if isinstance(exc, BrokenExecutor):  # a worker died: the others' work is lost too
                    raise InputError(f"a worker process died ({exc.__class__.__name__}); the finished stages are "
                                     f"cached in {folder / '.cache'}: run again to resume") from None
                out = fut.result() if exc is None else {"error": _failure(exc)}
                if kind == "geometry":
                    if "error" in out:
                        errors[name] = out["error"]
                        note("geometry", name, "failed")
                        for cc in conditions:
                            note(cc, name, "failed")
                        finish_if_complete(name)
                        continue
                    result = out["result"]
                    cache.put(key, result)
                    outcome.computed += 1
                    note("geometry", name, "done")
                    geometry_ready(name, result)
                else:
                    if "error" in out:
                        result = {"condition": c, "status": f"failed: {out['error']}", "mass": None, "D": None,
                                  "governing": None, "deflection": None, "utilisation": None,
                                  "buckling_factor": None, "evaluations": 0, "model": None, "seconds": 0.0}
                    else:
                        result = out["result"]
                        cache.put(key, result)
                        outcome.computed += 1
                    sizing[name][c] = result
                    note(c, name, "done" if result["status"] == "ok" else "failed")
                    finish_if_complete(name)
    except BaseException:
        for fut in pending:
            fut.cancel()
        raise
    outcome.records = [records[d.name] for d in study.designs]  # every design ends as a record
    outcome.seconds = time.perf_counter() - t0
    outcome.summary = {
        "name": study.name, "metrics": study.metric_names,
        "units": {"C": "-", "S": "-", "L": "m", **{c: "t" for c in conditions}},
        "reference": study.reference, "origin": origin, "quick": quick,
        "settings": dict(study.settings(quick), designs=len(study.designs)),
        "seconds": round(outcome.seconds, 1), "workers": executor_description,
        "computed": outcome.computed, "cached": outcome.cached,
    }
    if report:
        from .report import write_report

        outcome.files = write_report(folder, outcome.records, outcome.summary)
        outcome.seconds = time.perf_counter() - t0
    return outcome
