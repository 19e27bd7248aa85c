"""The evaluator's screening: a candidate whose geometry folds or fails is never sized."""

from topofind.engine.examples import grid
from topofind.engine.isomorphism import canonical_hash
from topofind.exploration.study import Study
from topofind.search.evaluate import Evaluator


def candidate(name, mesh):
    return {"name": name, "origin": "search", "sequence": name, "mesh": mesh, "certificate": canonical_hash(mesh),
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
