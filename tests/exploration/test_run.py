"""Running a study: every design completes or says why, stages are cached by their inputs, an
interrupted run resumes, and the designs run the same on a process pool and on a Dask cluster."""

import json

import numpy as np
import pytest

from topofind.engine.examples import grid
from topofind.errors import InputError
from topofind.executors import SerialExecutor, open_executor
from topofind.exploration.records import DesignRecord, Status
from topofind.exploration.run import explore
from topofind.exploration.study import load_study
from topofind.formats import write_mesh

from support import write_study


def run(study, out, **kw):
    return explore(study, out, SerialExecutor(), report=False, **kw)


def test_every_design_gets_its_metrics_masses_and_files(tmp_path):
    outcome = run(write_study(tmp_path), tmp_path / "out")
    assert [r.design for r in outcome.records] == ["plain", "pole", "collapsed"]
    for rec in outcome.records:
        assert rec.status is Status.OK, rec.status_text
        assert all(rec.value(k) is not None and rec.value(k) >= 0 for k in ("C", "S", "L", "M1", "M3"))
        # thrust at 4 corners never needs less steel than all along the boundary (up to the 0.1 mm bracket)
        assert rec.value("M3") >= rec.value("M1") * (1 - 1e-3)
        folder = tmp_path / "out" / "designs" / rec.design
        assert {p.name for p in folder.iterdir()} == {"coarse.json", "pattern.json", "metrics.json", "frame-M1.json",
                                                      "frame-M3.json", "design.json"}
        model = json.loads((folder / "frame-M1.json").read_text())
        assert model["section"]["D"] == pytest.approx(rec.conditions["M1"].D)
    assert outcome.records[1].counts["poles"] == 1
    assert outcome.computed == 3 * 3 and outcome.cached == 0


def test_user_rules_and_a_uniform_density(tmp_path):
    """A study can use rules of its own (here Lz, a double split, from tests/data/rules/user) and one
    subdivision count for every strip."""
    import shutil
    from pathlib import Path

    shutil.copytree(Path(__file__).parents[1] / "data" / "rules" / "user", tmp_path / "my-rules")
    write_study(tmp_path, designs=[("plain", ""), ("split", "Lz@(0,1)")], densify="density = 3")
    text = (tmp_path / "study.toml").read_text().replace('[study]\n', '[study]\nrules_dirs = ["my-rules"]\n', 1)
    (tmp_path / "study.toml").write_text(text)
    outcome = run(load_study(tmp_path / "study.toml"), tmp_path / "out")
    plain, split = outcome.records
    assert plain.status is split.status is Status.OK
    # density 3: every coarse quad gives 3 x 3 dense quads; Lz (known only through rules_dirs)
    # adds coarse quads
    assert plain.counts["dense_faces"] == 6 * 9
    assert split.counts["dense_faces"] == split.counts["coarse_faces"] * 9
    assert split.counts["coarse_faces"] > plain.counts["coarse_faces"]
    assert split.counts["dense_faces"] > plain.counts["dense_faces"]


def test_a_design_whose_sequence_cannot_apply_fails_alone(tmp_path):
    study = write_study(tmp_path, designs=[("plain", ""), ("wrong", "J@(0,99)")])
    outcome = run(study, tmp_path / "out")
    ok, wrong = outcome.records
    assert ok.status is Status.OK and ok.value("M1") > 0
    assert wrong.status is Status.FAILED and "not a half-edge" in wrong.message
    assert wrong.value("M1") is None and wrong.value("C") is None
    saved = json.loads((tmp_path / "out" / "designs" / "wrong" / "design.json").read_text())
    assert (saved["status"], saved["message"]) == ("failed", wrong.message)
    assert DesignRecord.from_dict(saved) == wrong


def test_a_second_run_recomputes_only_what_changed(tmp_path):
    out = tmp_path / "out"
    first = run(write_study(tmp_path), out)
    again = run(write_study(tmp_path), out)
    assert (again.computed, again.cached) == (0, 9)
    assert [r.value("M1") for r in again.records] == [r.value("M1") for r in first.records]
    # a support condition: only its sizing stages run again (the geometry does not depend on it)
    moved = run(write_study(tmp_path, conditions='M1 = "boundary"\nM3 = [[0.0, 4.0], [12.0, 4.0]]'), out)
    assert (moved.computed, moved.cached) == (3, 6)
    stricter = run(write_study(tmp_path, structure="deflection_limit = 0.03"), out)
    assert (stricter.computed, stricter.cached) == (6, 3)
    assert all(s.value("M1") > f.value("M1") for s, f in zip(stricter.records, first.records))
    # a geometry setting: everything
    denser = run(write_study(tmp_path, densify="target_length = 1.0"), out)
    assert (denser.computed, denser.cached) == (9, 0)
    # --fresh ignores the cache
    assert run(write_study(tmp_path), out, fresh=True).computed == 9


def test_an_interrupted_run_resumes_and_leaves_nothing_half_written(tmp_path):
    out = tmp_path / "out"
    seen = []

    def stop_after_four(stage, design, status):
        seen.append((stage, design))
        if len(seen) == 4:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(write_study(tmp_path), out, progress=stop_after_four)
    leftovers = [p for p in (out / "designs").rglob("*") if p.name.startswith(".")] if (out / "designs").exists() else []
    assert leftovers == []
    assert not (out / "table.csv").exists()
    resumed = run(write_study(tmp_path), out)
    assert resumed.cached == 4 and resumed.computed == 5
    assert all(r.status is Status.OK for r in resumed.records)


def test_the_study_runs_the_same_on_a_process_pool(tmp_path):
    serial = run(write_study(tmp_path), tmp_path / "serial")
    with open_executor("process", workers=2) as (pool, where):
        pooled = explore(write_study(tmp_path), tmp_path / "pool", pool, report=False)
    assert where == "2 worker processes"
    assert [r.value("M3") for r in pooled.records] == pytest.approx([r.value("M3") for r in serial.records], rel=1e-12)


# Dask runs in a child process: importing `distributed` installs tblib's exception pickling for
# every exception class of the process, which would change how the other tests' exceptions pickle.
DASK_PROBE = """
import json, sys, time
sys.path.insert(0, {tests!r})
from pathlib import Path
from distributed import LocalCluster
from topofind.errors import InputError
from topofind.executors import SerialExecutor, open_executor
from topofind.exploration.records import DesignRecord, Status
from topofind.exploration.run import explore
from support import write_study

folder = Path({folder!r})
out = {{}}
serial = explore(write_study(folder), folder / "serial", SerialExecutor(), report=False)
out["serial"] = [r.value("M1") for r in serial.records]
with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
    with open_executor("dask", scheduler=cluster.scheduler_address) as (ex, where):
        out["where"] = where
        study = write_study(folder, designs=[("plain", ""), ("pole", "G@(0,1)"), ("wrong", "J@(0,99)")])
        run = explore(study, folder / "dask", ex, report=False)
        out["status"] = [r.status_text for r in run.records]
        out["dask"] = [r.value("M1") for r in run.records]
t0 = time.perf_counter()
try:
    with open_executor("dask", scheduler="tcp://127.0.0.1:9", timeout=1):
        pass
except InputError as exc:
    out["unreachable"] = str(exc)
out["unreachable_seconds"] = time.perf_counter() - t0
print(json.dumps(out))
"""


def test_the_study_runs_on_a_dask_cluster(tmp_path):
    """Against a LocalCluster of 2 worker processes: the same masses as in this process, a design
    refused on a worker reported with its reason, and an address where no scheduler answers
    refused clearly within the timeout (no hang)."""
    import importlib.util
    import os
    import subprocess
    import sys

    if importlib.util.find_spec("distributed") is None:  # find it without importing it
        pytest.skip("dask[distributed] is not installed")
    script = DASK_PROBE.format(tests=os.path.dirname(os.path.dirname(__file__)), folder=str(tmp_path))
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert "Dask cluster" in out["where"] and "2 workers" in out["where"]
    assert out["status"][:2] == ["ok", "ok"]
    assert out["status"][2].startswith("failed: ") and "not a half-edge" in out["status"][2]
    assert out["dask"][:2] == pytest.approx(out["serial"][:2], rel=1e-12)
    assert "no Dask scheduler answers there within 1 s" in out["unreachable"]
    assert out["unreachable_seconds"] < 30


def test_dask_needs_an_address():
    with pytest.raises(InputError, match="needs --scheduler"):
        with open_executor("dask"):
            pass


def test_written_files_get_the_usual_permissions(tmp_path):
    import os
    import stat

    from topofind.formats.atomic import UMASK

    run(write_study(tmp_path, designs=[("plain", "")]), tmp_path / "out")
    folder = tmp_path / "out" / "designs" / "plain"
    assert stat.S_IMODE(os.stat(folder).st_mode) == 0o777 & ~UMASK
    entry = next((tmp_path / "out" / ".cache").rglob("*.entry"))  # written through atomic_write (mkstemp: 0600)
    assert stat.S_IMODE(os.stat(entry).st_mode) == 0o666 & ~UMASK


def test_a_domain_without_a_surface(tmp_path):
    """Flat: the pattern relaxed in 3-D, its boundary sliding on the domain's outline."""
    import shutil
    from pathlib import Path

    shutil.copy(Path(__file__).parents[1] / "data" / "domains" / "l_shape.json", tmp_path / "l.json")
    (tmp_path / "s.toml").write_text('[study]\ndomain = "l.json"\nsurface = "flat"\n[densify]\ndensity = 3\n'
                                     '[structure]\nthickness = 0.01\nD_max = 1.0\n'
                                     '[structure.conditions]\nM1 = "boundary"\nM3 = "corners"\n'
                                     '[[design]]\nname = "l"\n')
    [rec] = run(load_study(tmp_path / "s.toml"), tmp_path / "out").records
    assert rec.status is Status.OK, rec.status_text
    assert rec.value("C") == pytest.approx(0.0, abs=1e-9)  # flat quads
    assert rec.conditions["M3"].ok and len(rec.pattern["thrust_points"]["M3"]) == 6  # an L has 6 corners


def test_thrust_points_on_a_nurbs_surface_are_where_the_pattern_is(tmp_path):
    """The start mesh lives in (u, v) on [0, 1]^2; the surface maps it onto 12 x 8 m: the corners
    taking the thrust are the pattern's four corners in the world, not points near (u, v) = 0."""
    nurbs = {"type": "nurbs", "degree_u": 1, "degree_v": 1, "knots_u": [0, 0, 1, 1], "knots_v": [0, 0, 1, 1],
             "control_points": [[[0, 0, 1], [0, 8, 1]], [[12, 0, 1], [12, 8, 1]]]}
    (tmp_path / "nurbs.json").write_text(json.dumps(nurbs))
    write_mesh(grid(2, 2, size=0.5), tmp_path / "uv.json")
    (tmp_path / "s.toml").write_text('[study]\nstart = "uv.json"\nsurface = "nurbs.json"\n[densify]\ndensity = 2\n'
                                     '[structure]\nthickness = 0.01\nD_max = 1.0\n'
                                     '[structure.conditions]\nM3 = "corners"\n[[design]]\nname = "patch"\n')
    [rec] = run(load_study(tmp_path / "s.toml"), tmp_path / "out").records
    assert rec.status is Status.OK, rec.status_text
    X = np.array(json.loads((tmp_path / "out" / "designs" / "patch" / "pattern.json").read_text())["vertices"])
    corners = {tuple(np.round(X[i, :2], 6)) for i in rec.pattern["thrust_points"]["M3"]}
    assert corners == {(0, 0), (12, 0), (0, 8), (12, 8)}


def test_an_unknown_rule_fails_its_own_design_only(tmp_path):
    """As the README says: the design's row gives the reason, the other designs run."""
    study = write_study(tmp_path, designs=[("plain", ""), ("typo", "G@(0,1)-Q@(0,1)")])
    plain, typo = run(study, tmp_path / "out").records
    assert plain.status is Status.OK and plain.value("M1") > 0
    assert typo.status is Status.FAILED and typo.message.startswith("unknown rule 'Q' in 'G@(0,1)-Q@(0,1)'")
    assert json.loads((tmp_path / "out" / "designs" / "typo" / "design.json").read_text())["status"] == "failed"


def test_a_lizard_step_is_not_an_unknown_rule(tmp_path):
    """A design written by the search with a lizard step replays as `apply` would replay it."""
    study = write_study(tmp_path, designs=[("ring", "L[atttta]@(5,6)")])
    [ring] = run(study, tmp_path / "out").records
    assert "unknown rule" not in ring.status_text
    assert ring.status is Status.OK, ring.status_text
    assert ring.counts["coarse_faces"] > 6  # the strip round a face was added


def test_shared_inputs_are_refused_before_any_design_runs(tmp_path):
    write_study(tmp_path, designs=[("plain", "")])
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "X.rule").write_text('rule X "broken" { match { face (a b c d) } }')
    text = (tmp_path / "study.toml").read_text().replace("[study]\n", '[study]\nrules_dirs = ["broken"]\n', 1)
    (tmp_path / "study.toml").write_text(text.replace('sequence = "Q@(0,1)"', 'sequence = ""'))
    with pytest.raises(InputError, match=r"X.rule:1:\d+"):
        run(load_study(tmp_path / "study.toml"), tmp_path / "out")


def test_a_killed_runs_half_written_design_folder_is_swept(tmp_path):
    out = tmp_path / "out"
    (out / "designs" / ".plain.x1y2").mkdir(parents=True)
    (out / "designs" / ".plain.x1y2" / "coarse.json").write_text("{")
    run(write_study(tmp_path, designs=[("plain", "")]), out)
    assert sorted(p.name for p in (out / "designs").iterdir()) == ["plain"]


def test_a_dead_worker_stops_the_study_with_a_clear_message(tmp_path):
    from concurrent.futures import Executor, Future
    from concurrent.futures.process import BrokenProcessPool

    class Dying(Executor):
        def submit(self, fn, /, *args, **kwargs):
            f = Future()
            f.set_exception(BrokenProcessPool("A process in the process pool was terminated abruptly"))
            return f

    with pytest.raises(InputError, match="a worker process died .*run again to resume"):
        explore(write_study(tmp_path), tmp_path / "out", Dying(), report=False)


def test_topology_metrics_reach_the_record_design_json_and_table(tmp_path):
    import csv

    write_study(tmp_path, designs=[("plain", ""), ("pole", "G@(0,1)"), ("three", "C@(5,6)")], conditions='M1 = "boundary"')
    text = (tmp_path / "study.toml").read_text() + '[metrics]\ntopology = ["two_colourable", "strips_to_delete"]\n'
    (tmp_path / "study.toml").write_text(text)
    study = load_study(tmp_path / "study.toml")
    outcome = explore(study, tmp_path / "out", SerialExecutor(), quick=True)
    got = {r.design: (r.value("two_colourable"), r.value("strips_to_delete")) for r in outcome.records}
    assert got == {"plain": (1, 0), "pole": (0, 1), "three": (0, 3)}  # 3: more than strips_to_delete_max = 2
    saved = json.loads((tmp_path / "out" / "designs" / "pole" / "design.json").read_text())
    assert saved["metrics"]["two_colourable"] == 0 and saved["metrics"]["strips_to_delete"] == 1
    with open(tmp_path / "out" / "table.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0])[:8] == ["design", "family", "C", "S", "L", "two_colourable", "strips_to_delete", "M1"]
    assert [(r["two_colourable"], r["strips_to_delete"]) for r in rows] == [("1", "0"), ("0", "1"), ("0", "3")]
    table = (tmp_path / "out" / "table.md").read_text()
    assert "| plain |" in table and " 1 (1) | 0 (1) |" in table  # two_colourable ranks 1 first
    assert "two_colourable: 1 = two-colourable, ranked first." in table
    assert "| three |" in table and " 0 (2) | > 2 (3) |" in table  # more than the bound k = 2
