"""The evaluator's screening: a candidate whose geometry folds or fails is never sized, one that
breaks a constraint never runs, and an isomorphic candidate takes the first one's record."""

from topofind.engine.canonical import certificate
from topofind.engine.examples import grid, topology_0
from topofind.exploration.study import Study
from topofind.search.evaluate import Evaluator


def candidate(name, mesh):
    return {"name": name, "origin": "search", "sequence": name, "mesh": mesh, "certificate": certificate(mesh),
            "counts": {"faces": mesh.number_of_faces()}}


def test_folded_and_failed_geometry_is_a_violation_and_never_sized(tmp_path):
    calls = []

    def run_study(sub):
        calls.append((sorted(sub.conditions), [d.name for d in sub.designs]))
        rows = []
        for d in sub.designs:
            folds = 3 if d.name == "folded" else 0
            status = "failed: the relaxation diverged" if d.name == "failed" else "ok"
            metrics = {"C": 1.0, "S": 0.1}
            if sub.conditions:
                metrics["M2"] = 1500.0
            rows.append({"design": d.name, "status": status, "counts": {"inverted_faces": folds}, "metrics": metrics})
        return rows

    study = Study(name="s", designs=[], conditions={"M1": "boundary", "M2": "corners"})
    ev = Evaluator(study, ("S", "M2"), tmp_path, None, run_study=run_study)
    meshes = {"folded": grid(1, 1), "failed": grid(2, 1), "good": grid(3, 1)}
    recs = {r["name"]: r for r in ev.evaluate([candidate(n, m) for n, m in meshes.items()])}
    assert calls == [([], ["folded", "failed", "good"]), (["M2"], ["good"])]  # only M2 is an objective's
    assert recs["folded"]["status"] == "violates: 3 folded faces" and recs["folded"]["values"] is None
    assert recs["failed"]["status"].startswith("failed") and recs["failed"]["violation"] == 1.0
    assert recs["good"]["status"] == "ok" and recs["good"]["values"] == [0.1, 1500.0]
    assert ev.stages["screened"] == 2


def _geometry_only(sub):
    return [{"design": d.name, "status": "ok", "counts": {"inverted_faces": 0},
             "metrics": {"C": 1.0, "S": 0.1, "two_colourable": 1 if d.name == "grid" else 0}} for d in sub.designs]


def test_the_two_colourable_constraint_refuses_before_any_stage(tmp_path):
    calls = []

    def run_study(sub):
        calls.append([d.name for d in sub.designs])
        return _geometry_only(sub)

    study = Study(name="s", designs=[])
    ev = Evaluator(study, ("S",), tmp_path, None, two_colourable=True, run_study=run_study)
    recs = {r["name"]: r for r in ev.evaluate([candidate("grid", grid(2, 2)), candidate("t0", topology_0())])}
    assert calls == [["grid"]]  # topology 0's strips cross themselves: it never runs
    assert recs["t0"]["status"] == "violates: the strips are not two-colourable" and recs["t0"]["violation"] == 1.0
    assert recs["grid"]["status"] == "ok"


def test_two_colourable_as_an_objective_is_minimised_negated(tmp_path):
    study = Study(name="s", designs=[])
    ev = Evaluator(study, ("two_colourable", "S"), tmp_path, None, run_study=_geometry_only)
    recs = {r["name"]: r for r in ev.evaluate([candidate("grid", grid(2, 2)), candidate("t0", topology_0())])}
    assert recs["grid"]["values"] == [-1.0, 0.1] and recs["t0"]["values"] == [0.0, 0.1]


def test_an_isomorphic_candidate_takes_the_first_ones_record(tmp_path):
    calls = []

    def run_study(sub):
        calls.append([d.name for d in sub.designs])
        return _geometry_only(sub)

    ev = Evaluator(Study(name="s", designs=[]), ("S",), tmp_path, None, run_study=run_study)
    ev.evaluate([candidate("a", grid(2, 3))])
    again = ev.evaluate([candidate("b", grid(3, 2))])[0]  # the same topology, turned
    assert calls == [["a"]] and again["duplicate_of"] == "a" and again["values"] == [0.1]
