"""The search loop on a small study (a 3 x 2 grid on a surface): resume, front.toml, Dask."""

import json
import os
import subprocess
import sys
from dataclasses import replace

import pytest

from topofind.executors import SerialExecutor
from topofind.exploration.run import explore
from topofind.exploration.study import load_study
from topofind.search.config import SearchConfig
from topofind.search.evaluate import _flat
from topofind.search.loop import prepare, search

from support import write_study

CONFIG = SearchConfig(alphabet=("G", "J", "K"), max_steps=2, objectives=("S", "M1"), population=3)


def plan_for(tmp_path, budget=9, config=CONFIG):
    study = write_study(tmp_path)
    return prepare(study, config, sampler="nsga2", seed=3, budget=budget, quick=True)


def explored(sub, folder):
    """The search's own evaluation of a sub-study (explore's records as the flat rows it reads)."""
    records = explore(sub, folder, SerialExecutor(), quick=True, report=False).records
    return [_flat(r, sub.conditions) for r in records]


def front_of(outcome):
    return [(t["name"], t["sequence"], t["values"]) for t in outcome.front_trials]


def stored_records(folder) -> int:
    """The evaluations a search's journal holds: its complete trials and the extra records."""
    import optuna

    from topofind.search.samplers import journal_storage

    storage = journal_storage(folder / "search.journal")
    ostudy = optuna.load_study(study_name=optuna.get_all_study_names(storage)[0], storage=storage)
    complete = ostudy.get_trials(states=(optuna.trial.TrialState.COMPLETE,))
    return sum("record" in t.user_attrs for t in complete) + len(ostudy.user_attrs.get("extra_records", []))


@pytest.mark.parametrize("config", [replace(CONFIG, extend=0.0, screen=0), replace(CONFIG, probe=0), CONFIG,
                                    replace(CONFIG, max_steps=3, neighbours=20)],
                         ids=["nsga2", "screened", "screened and probed (the default)", "with the front's neighbours"])
def test_a_resumed_search_gives_the_front_of_an_uninterrupted_one(tmp_path, config):
    whole = search(plan_for(tmp_path, budget=15, config=config), tmp_path / "whole", SerialExecutor())
    assert len(whole.trials) == 15 and whole.front
    assert [t["origin"] for t in whole.trials[:3]] == ["study"] * 3  # the study's designs seed it

    calls = []

    def stop_in_the_third_batch_that_runs(sub):  # a batch of duplicates runs no stage
        if not sub.conditions:  # each batch's geometry comes first, then its sizing
            calls.append(len(sub.designs))
        if len(calls) == 3:
            raise KeyboardInterrupt
        return explored(sub, tmp_path / "cut")

    with pytest.raises(KeyboardInterrupt):
        search(plan_for(tmp_path, budget=15, config=config), tmp_path / "cut", SerialExecutor(),
               run_study=stop_in_the_third_batch_that_runs)
    kept = stored_records(tmp_path / "cut")  # what the storage held when Ctrl-C came
    resumed = search(plan_for(tmp_path, budget=15, config=config), tmp_path / "cut", SerialExecutor())
    # the seeds and the whole batches before the one in flight were kept; that one ran again
    assert resumed.resumed == kept and 6 <= kept < 15 and kept % 3 == 0
    assert front_of(resumed) == front_of(whole)
    assert [t["sequence"] for t in resumed.trials] == [t["sequence"] for t in whole.trials]
    if config.screen is None:  # NSGA-II's default: screened
        assert whole.screening["children"] > 0 and whole.screening["decoded"] >= 16 * whole.screening["children"]
    assert (whole.screening["probed"] > 0) == (config.screen is None and config.probe is None)  # probed by default
    if config.max_steps == 3:  # room for a step after the front's: its neighbours are probed too
        assert whole.screening["neighbours"] > 0


def test_a_search_stopped_while_it_probes_a_child_s_candidates_resumes_to_the_same_front(tmp_path):
    config = CONFIG  # the default: probed
    whole = search(plan_for(tmp_path, budget=15, config=config), tmp_path / "whole", SerialExecutor())
    assert whole.screening["probed"] > 0

    def stop_at_the_first_probe(sub):
        if any(d.name.startswith("probe-") for d in sub.designs):  # inside the sampler's ask
            raise KeyboardInterrupt
        return explored(sub, tmp_path / "cut")

    with pytest.raises(KeyboardInterrupt):
        search(plan_for(tmp_path, budget=15, config=config), tmp_path / "cut", SerialExecutor(),
               run_study=stop_at_the_first_probe)
    resumed = search(plan_for(tmp_path, budget=15, config=config), tmp_path / "cut", SerialExecutor())
    assert front_of(resumed) == front_of(whole)
    assert [t["sequence"] for t in resumed.trials] == [t["sequence"] for t in whole.trials]


def test_nsga2_breeds_from_the_study_designs_it_was_told(tmp_path):
    import optuna

    from topofind.search.samplers import journal_storage

    outcome = search(plan_for(tmp_path), tmp_path / "s", SerialExecutor())
    told = [t for t in outcome.trials if t["origin"] == "study" and t["genome"] is not None]
    assert told, "the grid study's designs are single steps: a genome writes them"
    storage = journal_storage(tmp_path / "s" / "search.journal")
    ostudy = optuna.load_study(study_name=optuna.get_all_study_names(storage)[0], storage=storage)
    sampler = optuna.samplers.NSGAIISampler(population_size=CONFIG.population)
    first = {t.number for t in sampler.get_population(ostudy, 0)}
    seeds = {t.number for t in ostudy.get_trials() if t.user_attrs["record"]["origin"] == "study"}
    assert seeds and seeds <= first  # without the generation key NSGA-II never reads them
    parents = {t.number for t in sampler.get_parent_population(ostudy, 1)}
    assert parents and parents <= first


def test_front_toml_re_evaluated_by_explore_gives_the_same_objectives(tmp_path):
    outcome = search(plan_for(tmp_path, budget=6), tmp_path / "s", SerialExecutor())
    for name in ("front.csv", "trials.csv", "front.toml", "report.html", "search.journal"):
        assert (tmp_path / "s" / name).is_file()
    assert all((tmp_path / "s" / "designs" / t["name"] / "design.json").is_file() for t in outcome.front_trials)
    study = load_study(tmp_path / "s" / "front.toml")
    again = explore(study, tmp_path / "again", SerialExecutor(), quick=True, report=False)
    by_name = {r.design: r for r in again.records}
    for t in outcome.front_trials:
        assert [by_name[t["name"]].value(o) for o in ("S", "M1")] == pytest.approx(t["values"], rel=1e-12)
    rows = (tmp_path / "s" / "trials.csv").read_text().splitlines()
    assert len(rows) == 1 + len(outcome.trials) and rows[0].startswith("evaluation,design,origin,sequence")


def test_isomorphic_candidates_reuse_results_and_big_ones_are_violations(tmp_path):
    config = SearchConfig(alphabet=("K",), max_steps=2, objectives=("C", "S"), population=4, max_faces=8)
    outcome = search(plan_for(tmp_path, budget=12, config=config), tmp_path / "s", SerialExecutor())
    dupes = [t for t in outcome.trials if t["duplicate_of"]]
    assert dupes, "K on a 3 x 2 grid has few distinct results: some candidates repeat"
    by_name = {t["name"]: t for t in outcome.trials}
    assert all(t["values"] == by_name[t["duplicate_of"]]["values"] for t in dupes)
    big = [t for t in outcome.trials if t["counts"]["faces"] > 8]
    assert all(t["status"].startswith("violates:") and t["values"] is None for t in big)
    assert all(t["status"] == "ok" for t in outcome.front_trials)


DASK_PROBE = """
import json, sys
sys.path.insert(0, {tests!r})
from pathlib import Path
from distributed import LocalCluster
from topofind.executors import SerialExecutor, open_executor
from topofind.search.config import SearchConfig
from topofind.search.loop import prepare, search
from support import write_study

folder = Path({folder!r})
config = SearchConfig(alphabet=("G", "J", "K"), max_steps=2, objectives=("S", "M1"), population=3)
def plan():
    return prepare(write_study(folder), config, seed=3, budget=6, quick=True)
out = {{}}
out["serial"] = [[t["sequence"], t["values"]] for t in search(plan(), folder / "serial", SerialExecutor()).front_trials]
with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
    with open_executor("dask", scheduler=cluster.scheduler_address) as (ex, where):
        out["dask"] = [[t["sequence"], t["values"]] for t in search(plan(), folder / "dask", ex).front_trials]
print(json.dumps(out))
"""


def test_a_dask_cluster_finds_the_front_of_the_serial_run(tmp_path):
    import importlib.util

    if importlib.util.find_spec("distributed") is None:
        pytest.skip("dask[distributed] is not installed")
    script = DASK_PROBE.format(tests=os.path.dirname(os.path.dirname(__file__)), folder=str(tmp_path))
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["dask"] and [s for s, _ in out["dask"]] == [s for s, _ in out["serial"]]
    for (_, a), (_, b) in zip(out["dask"], out["serial"]):
        assert a == pytest.approx(b, rel=1e-12)


def test_an_rdb_storage_url_holds_the_trials_and_resumes(tmp_path):
    url = f"sqlite:///{tmp_path / 'shared.db'}"
    study = write_study(tmp_path)
    first = search(prepare(study, CONFIG, seed=3, budget=4, quick=True, storage=url), tmp_path / "s", SerialExecutor())
    assert (tmp_path / "shared.db").is_file() and not (tmp_path / "s" / "search.journal").exists()
    again = search(prepare(study, CONFIG, seed=3, budget=5, quick=True, storage=url), tmp_path / "s", SerialExecutor())
    assert again.resumed == 4 and len(again.trials) == 5
    assert [t["sequence"] for t in again.trials[:4]] == [t["sequence"] for t in first.trials]


def test_with_extend_the_children_are_earlier_designs_plus_one_gene(tmp_path):
    from dataclasses import replace

    from topofind.search.genome import gene

    plan = plan_for(tmp_path, budget=12, config=replace(CONFIG, extend=1.0))
    assert "-extend1-" in plan.study_name and "-extend" not in plan_for(tmp_path, config=replace(CONFIG, extend=0.0)).study_name
    assert "-extend0.5-screen16-probe2-seed" in plan_for(tmp_path).study_name  # NSGA-II's defaults
    assert "-probe2-neighbours20-seed" in plan_for(tmp_path, config=replace(CONFIG, neighbours=20)).study_name
    assert "-screen16-seed" in plan_for(tmp_path, config=replace(CONFIG, probe=0)).study_name
    outcome = search(plan, tmp_path / "s", SerialExecutor())
    genomes = [[gene(g) for g in t["genome"]] if t["genome"] else None for t in outcome.trials]
    later = range(2 * CONFIG.population, len(genomes))  # bred: after the seeds and the first generation
    for i in later:
        near = [j for j in range(i) if genomes[j] and sum(a != b for a, b in zip(genomes[i], genomes[j])) <= 1]
        assert near, f"trial {i}'s genome {genomes[i]} is one gene from no earlier trial"
    default = search(plan_for(tmp_path, budget=12), tmp_path / "d", SerialExecutor())
    assert [t["genome"] for t in default.trials[6:]] != [t["genome"] for t in outcome.trials[6:]]


def test_the_other_samplers_take_neither_local_moves_nor_screening(tmp_path):
    plan = prepare(write_study(tmp_path), CONFIG, sampler="tpe", seed=3, budget=4, quick=True)
    assert (plan.config.extend, plan.config.screen) == (0.0, 0)
    nsga2 = plan_for(tmp_path)
    assert (nsga2.config.extend, nsga2.config.screen, nsga2.config.probe) == (0.5, 16, 2)


def test_a_searched_candidate_carries_the_certificate_its_decoding_computed(monkeypatch):
    import topofind.search.loop as loop
    from topofind.engine.examples import topology_0
    from topofind.engine.library import builtin_library
    from topofind.search.genome import decode

    d = decode(topology_0(), [("G", 0.0, "orbit"), ("J", 0.5, "site")], builtin_library())
    monkeypatch.setattr(loop, "certificate", lambda mesh: pytest.fail("the certificate was computed again"))
    c = loop._candidate("t0000", d, "search")
    assert (c["certificate"], c["sequence"], c["mesh"]) == (d.certificate, d.sequence, d.mesh)
    assert c["counts"] == d.counts and c["steps"] == d.steps
