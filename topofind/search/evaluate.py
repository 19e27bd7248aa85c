"""One evaluation path for the search: decoded designs go through `explore`'s stages and cache.

A batch of candidates becomes a study of those designs only (the same start topology, settings
and support conditions; only the conditions an objective needs are sized), run by
`topofind.exploration.run.explore` into the search's folder: the same stage tasks, the same
content-hash cache in ``DIR/.cache``, the same ``designs/NAME/`` folders. Before any stage runs:

* a candidate isomorphic to a design already evaluated takes its results (certificate cache:
  WL hash, then VF2++);
* a candidate over ``max_faces`` is a constraint violation, with no stage run.

Invalid geometry is a violation, never a good score: a refused geometry stage (a failed
relaxation), folded faces, and a sizing that is a mechanism or infeasible for an objective's
condition.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import networkx as nx

from topofind.engine.isomorphism import incidence_graph
from topofind.exploration.study import Design

__all__ = ["Evaluator", "objective_conditions"]


def objective_conditions(study, objectives) -> dict:
    """The support conditions an objective needs sized (a mass per condition)."""
    return {c: w for c, w in study.conditions.items() if c in objectives}


class Evaluator:
    """Evaluates candidates (name, sequence, coarse mesh, certificate) in batches.

    ``run_study(sub_study) -> records`` runs a study of the batch's designs (default: `explore`
    into ``output`` on ``executor``); the lead can point it at the exploration package's single
    pipeline function when it lands.
    """

    def __init__(self, study, objectives, output, executor, *, quick=True, max_faces=None, run_study=None, start=None):
        self.study, self.objectives, self.output = study, tuple(objectives), output
        self.max_faces = max_faces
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
        self.known: dict[str, list] = {}  # certificate -> [(graph, record)]
        self.stages = {"computed": 0, "cached": 0}

    def _explore(self, sub_study):
        from topofind.exploration.run import explore

        out = explore(sub_study, self.output, self.executor, quick=self.quick, report=False)
        self.stages["computed"] += out.computed
        self.stages["cached"] += out.cached
        return [_flat(r, sub_study.conditions) for r in out.records]

    def remember(self, mesh, record) -> None:
        """Add an evaluated design to the certificate cache."""
        if record.get("duplicate_of") is None and record["certificate"]:
            self.known.setdefault(record["certificate"], []).append((incidence_graph(mesh), record))

    def lookup(self, mesh, certificate):
        g = incidence_graph(mesh)
        for other, rec in self.known.get(certificate, ()):
            if nx.vf2pp_is_isomorphic(other, g, node_label="label"):
                return rec
        return None

    def evaluate(self, candidates) -> list[dict]:
        """Records of ``candidates`` (dicts with name, sequence, mesh, certificate, counts and
        anything else to keep), in order."""
        t0 = time.perf_counter()
        out, run = [], []
        for cand in candidates:
            rec = {k: v for k, v in cand.items() if k != "mesh"}
            rec.update(duplicate_of=None, violation=0.0, values=None)
            hit = self.lookup(cand["mesh"], cand["certificate"])
            if hit is not None:  # certificate cache: nothing runs
                rec.update(status=hit["status"], values=hit["values"], violation=hit["violation"],
                           metrics=hit["metrics"], duplicate_of=hit["name"])
            elif self.max_faces is not None and cand["counts"]["faces"] > self.max_faces:
                rec.update(status=f"violates: {cand['counts']['faces']} coarse faces > max_faces {self.max_faces}",
                           violation=float(cand["counts"]["faces"] - self.max_faces), metrics={})
            else:
                run.append(rec)
            out.append((cand, rec))
        if run:
            sub = dataclasses.replace(self.sub, designs=[Design(r["name"], r["sequence"]) for r in run])
            records = {r["design"]: r for r in self.run_study(sub)}
            for rec in run:
                self._score(rec, records[rec["name"]])
        seconds = (time.perf_counter() - t0) / max(1, len(candidates))
        ran = {id(r) for r in run}
        for cand, rec in out:
            rec.setdefault("seconds", round(seconds, 3))
            if id(rec) in ran:
                self.remember(cand["mesh"], rec)
        return [rec for _, rec in out]

    def _score(self, rec: dict, explored: dict) -> None:
        counts = explored.get("counts") or {}
        metrics = {k: explored.get(k) for k in ("C", "S", "L", "L_relative", *self.sub.conditions)}
        metrics.update(rec["counts"])
        rec["metrics"] = metrics
        status = explored["status"]
        why = None
        if status.startswith("failed"):
            why = status
        elif counts.get("inverted_faces", 0) > 0:
            why = f"violates: {counts['inverted_faces']} folded faces"
        else:
            missing = [o for o in self.objectives if metrics.get(o) is None]
            if missing:
                why = f"violates: no {', '.join(missing)} ({status})"
        if why is not None:
            rec.update(status=why, violation=1.0)
            return
        rec.update(status="ok", values=[float(metrics[o]) for o in self.objectives])


def _flat(record, conditions) -> dict:
    """An explore `DesignRecord` as the flat row the scoring reads: design, status text, counts,
    the fabrication metrics and a mass per support condition."""
    row = {"design": record.design, "status": record.status_text, "counts": dict(record.counts)}
    for k in ("C", "S", "L", "L_relative", *conditions):
        row[k] = record.value(k)
    return row
