"""One evaluation path for the search: decoded designs go through `explore`'s stages and cache.

A batch of candidates becomes a study of those designs only (the same start topology, settings
and support conditions; only the conditions an objective needs are sized), run by
`topofind.exploration.run.explore` into the search's folder: the same stage tasks, the same
content-hash cache in ``DIR/.cache``, the same ``designs/NAME/`` folders. Before any stage runs:

* a candidate isomorphic to a design already evaluated takes its results (the certificate
  cache: exact certificates, so a hit needs no isomorphism test);
* a candidate over ``max_faces``, or whose strips are not two-colourable when the constraint
  ``two_colourable = true`` asks for it, is a constraint violation, with no stage run.

Invalid geometry is a violation, never a good score: a refused geometry stage (a failed
relaxation), folded faces, and a sizing that is a mechanism or infeasible for an objective's
condition. The geometry stage runs first for the whole batch (a study with no support
condition): a failed or folded candidate is a violation there and is never sized (sizing is
most of an evaluation's time, and about half the candidates fold at the quick density); the
others are sized in a second study, whose geometry comes from the cache.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from topofind.engine.colouring import strip_two_colouring
from topofind.exploration.study import Design
from topofind.metrics.topology import HIGHER_IS_BETTER

__all__ = ["Evaluator", "objective_conditions", "geometry_violation"]


def objective_conditions(study, objectives) -> dict:
    """The support conditions an objective needs sized (a mass per condition)."""
    return {c: w for c, w in study.conditions.items() if c in objectives}


class Evaluator:
    """Evaluates candidates (name, sequence, coarse mesh, certificate) in batches.

    ``run_study(sub_study) -> records`` runs a study of the batch's designs (default: `explore`
    into ``output`` on ``executor``); the lead can point it at the exploration package's single
    pipeline function when it lands.
    """

    def __init__(self, study, objectives, output, executor, *, quick=True, max_faces=None, two_colourable=None,
                 run_study=None, start=None):
        self.study, self.objectives, self.output = study, tuple(objectives), output
        self.max_faces = max_faces
        self.two_colourable = two_colourable
        self.sub = dataclasses.replace(study, conditions=objective_conditions(study, objectives))
        if start is not None:
            # the start topology built once (the decomposition takes seconds), read back by every
            # batch: its JSON, hence every cache key, is the one `explore` computes itself
            from topofind.formats import write_mesh

            path = Path(output) / "start.json"
            write_mesh(start, path)
            self.sub = dataclasses.replace(self.sub, start=str(path.resolve()), renumber="none")
        self.quick = quick
        self.executor = executor
        self.run_study = run_study or self._explore
        self._probe_study = run_study  # the probes' geometry: explore into output/probes unless a test fakes it
        self.known: dict[str, dict] = {}  # certificate -> the record of its first evaluation
        self.stages = {"computed": 0, "cached": 0, "screened": 0}
        self.seconds: dict[str, float] = {}  # stage kind -> the stages' own seconds, summed

    def _explore(self, sub_study):
        from topofind.exploration.run import explore

        out = explore(sub_study, self.output, self.executor, quick=self.quick, report=False)
        self.stages["computed"] += out.computed
        self.stages["cached"] += out.cached
        return [_flat(r, sub_study.conditions) for r in out.records]

    def remember(self, record) -> None:
        """Add an evaluated design to the certificate cache."""
        if record.get("duplicate_of") is None and record["certificate"]:
            self.known.setdefault(record["certificate"], record)

    def lookup(self, certificate):
        """The record of an evaluated design with this certificate (the same topology), or None."""
        return self.known.get(certificate)

    def evaluate(self, candidates) -> list[dict]:
        """Records of ``candidates`` (dicts with name, sequence, mesh, certificate, counts and
        anything else to keep), in order."""
        t0 = time.perf_counter()
        out, run = [], []
        for cand in candidates:
            rec = {k: v for k, v in cand.items() if k != "mesh"}
            rec.update(duplicate_of=None, violation=0.0, values=None)
            hit = self.lookup(cand["certificate"])
            if hit is not None:  # certificate cache: nothing runs
                rec.update(status=hit["status"], values=hit["values"], violation=hit["violation"],
                           metrics=hit["metrics"], duplicate_of=hit["name"])
            elif self.max_faces is not None and cand["counts"]["faces"] > self.max_faces:
                rec.update(status=f"violates: {cand['counts']['faces']} coarse faces > max_faces {self.max_faces}",
                           violation=float(cand["counts"]["faces"] - self.max_faces), metrics={})
            elif self.two_colourable and strip_two_colouring(cand["mesh"]) is None:
                rec.update(status="violates: the strips are not two-colourable", violation=1.0, metrics={})
            else:
                run.append(rec)
            out.append((cand, rec))
        if run:
            self._run(run)
        seconds = (time.perf_counter() - t0) / max(1, len(candidates))
        ran = {id(r) for r in run}
        for cand, rec in out:
            rec.setdefault("seconds", round(seconds, 3))
            if id(rec) in ran:
                self.remember(rec)
        return [rec for _, rec in out]

    def probe(self, candidates) -> list[dict]:
        """The geometry stage alone of ``candidates`` (dicts with name and sequence): per candidate
        its flat row (status, counts, and the metrics the geometry gives: C, S, L, L_relative),
        in order (`geometry_violation` says whether the geometry is valid).

        The designs are explored into ``output/probes`` on the search's own stage cache, so that
        a probed design evaluated later takes its geometry from the cache; they are not records of
        the search.
        """
        if not candidates:
            return []
        sub = self._study_of(candidates, conditions={})
        if self._probe_study is not None:
            rows = self._probe_study(sub)
        else:
            from topofind.exploration.run import explore

            out = explore(sub, Path(self.output) / "probes", self.executor, quick=self.quick, report=False,
                          cache=Path(self.output) / ".cache")
            rows = [_flat(r, {}) for r in out.records]
        by_name = {r["design"]: r for r in rows}
        self._time(by_name.values(), ("geometry",))
        return [by_name[c["name"]] for c in candidates]

    def _study_of(self, recs, **change):
        return dataclasses.replace(self.sub, designs=[Design(r["name"], r["sequence"]) for r in recs], **change)

    def _run(self, run: list[dict]) -> None:
        """Geometry for all of ``run``, then sizing for those whose geometry is valid."""
        study_of = self._study_of
        if self.sub.conditions:
            shapes = {r["design"]: r for r in self.run_study(study_of(run, conditions={}))}
            self._time(shapes.values(), ("geometry",))
            sized = []
            for rec in run:
                if geometry_violation(shapes[rec["name"]]) is None:
                    sized.append(rec)
                else:
                    self._score(rec, shapes[rec["name"]])
                    self.stages["screened"] += 1
            run = sized
        if run:
            records = {r["design"]: r for r in self.run_study(study_of(run))}
            self._time(records.values(), ("sizing",) if self.sub.conditions else ("geometry",))
            for rec in run:
                self._score(rec, records[rec["name"]])

    def _time(self, rows, kinds) -> None:
        """Add the stages' own seconds (as their records give them, cached ones included)."""
        for row in rows:
            for stage, t in (row.get("seconds") or {}).items():
                kind = "geometry" if stage == "geometry" else "sizing"
                if kind in kinds:
                    self.seconds[kind] = self.seconds.get(kind, 0.0) + t

    def _score(self, rec: dict, explored: dict) -> None:
        own = explored.get("seconds") or {}
        rec["stage_seconds"] = {"geometry": own.get("geometry", 0.0),
                                "sizing": sum(t for k, t in own.items() if k != "geometry")}
        metrics = dict(explored["metrics"])
        metrics.update(rec["counts"])
        rec["metrics"] = metrics
        status = explored["status"]
        why = geometry_violation(explored)
        if why is None:
            missing = [o for o in self.objectives if metrics.get(o) is None]
            if missing:
                why = f"violates: no {', '.join(missing)} ({status})"
        if why is not None:
            rec.update(status=why, violation=1.0)
            return
        # the sampler minimises: a metric that is better higher (two_colourable) enters negated
        rec.update(status="ok", values=[-float(metrics[o]) if o in HIGHER_IS_BETTER else float(metrics[o])
                                        for o in self.objectives])


def geometry_violation(explored: dict) -> str | None:
    """Why an explored design's geometry is invalid (a failed stage, folded faces), or None."""
    if explored["status"].startswith("failed"):
        return explored["status"]
    folds = (explored.get("counts") or {}).get("inverted_faces", 0)
    return f"violates: {folds} folded faces" if folds > 0 else None


def _flat(record, conditions) -> dict:
    """An explore `DesignRecord` as the flat row the scoring reads: design, status text, counts,
    and ``metrics``: every metric the record has, by name (the fabrication metrics and any other
    the study computes), and a mass per support condition."""
    names = [*record.metrics, *(c for c in conditions if c not in record.metrics)]
    return {"design": record.design, "status": record.status_text, "counts": dict(record.counts),
            "metrics": {k: record.value(k) for k in names}, "seconds": dict(record.seconds)}
