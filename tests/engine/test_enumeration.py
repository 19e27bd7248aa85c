"""Enumeration: counts with and without pruning, an independent count, parallel = serial, resume."""

from __future__ import annotations

import json

import pytest

from topofind.engine import apply_batch
from topofind.engine.enumeration import MemorySink, enumerate_sequence, estimate_count, sample_sequence
from topofind.engine.examples import grid, topology_0
from topofind.engine.isomorphism import TopologySet
from topofind.engine.library import builtin_library
from topofind.errors import InputError, RuleRefused
from topofind.executors import SerialExecutor
from topofind.formats.enumeration import FolderSink
from topofind.grammar.sequence import parse_sequence

LIBRARY = builtin_library()


def oracle_count(mesh, sequence: str) -> int:
    """Today's algorithm, independently: every site, copies, the networkx WL + VF2 set per level."""
    frontier = [mesh]
    for name in sequence.split("-"):
        rule = LIBRARY[name]
        found = TopologySet()
        for m in frontier:
            for match in list(rule.matches(m)):
                c = m.copy()
                try:
                    apply_batch(c, [(rule, match.site)])
                except RuleRefused:
                    continue
                found.add(c)
        frontier = list(found)
    return len(frontier)


def test_topology0_g_gives_7_and_g_g_320():
    assert enumerate_sequence(topology_0(), "G", LIBRARY).count == 7
    result = enumerate_sequence(topology_0(), "G-G", LIBRARY)
    assert result.count == 320 and result.exhaustive and result.stop_reason == "exhaustive"


def test_an_independent_count_confirms_7_and_320():
    assert oracle_count(topology_0(), "G") == 7
    assert oracle_count(topology_0(), "G-G") == 320


@pytest.mark.parametrize("sequence", ["G", "G-G", "J-G", "K-G"])
@pytest.mark.parametrize("mesh", [topology_0(), grid(3, 2), grid(3, 3)], ids=["topology0", "grid3x2", "grid3x3"])
def test_counts_are_the_same_with_pruning_and_without(sequence, mesh):
    if sequence == "G-G" and mesh.number_of_faces() > 6:
        pytest.skip("covered on topology 0 by the 320 test and the oracle")
    pruned = enumerate_sequence(mesh, sequence, LIBRARY)
    full = enumerate_sequence(mesh, sequence, LIBRARY, prune=False)
    assert pruned.count == full.count
    assert sorted(r for r in _certs(pruned)) == sorted(_certs(full))
    assert pruned.attempts + sum(lv.pruned for lv in pruned.levels) >= full.attempts
    assert sum(lv.pruned for lv in full.levels) == 0


def _certs(result):
    from topofind.engine.canonical import certificate

    return [certificate(m) for m in result.meshes]


def test_the_start_mesh_is_left_as_it_was():
    mesh = topology_0()
    before = mesh.state()
    enumerate_sequence(mesh, "J-G", LIBRARY)
    assert mesh.state() == before


def test_attempts_on_copies_and_rolled_back_attempts_agree(monkeypatch):
    import topofind.engine.enumeration as enumeration

    start = topology_0()
    before = start.state()
    on_copies = enumerate_sequence(start, "G-J", LIBRARY)
    monkeypatch.setattr(enumeration, "COPY_LIMIT", 0)  # every attempt journalled and rolled back
    rolled_back = enumerate_sequence(start, "G-J", LIBRARY)
    assert on_copies.histories == rolled_back.histories and on_copies.count == rolled_back.count > 0
    assert [m.state() for m in on_copies.meshes] == [m.state() for m in rolled_back.meshes]
    assert start.state() == before


def test_a_parallel_run_equals_a_serial_run():
    serial = enumerate_sequence(topology_0(), "J-G", LIBRARY)
    with_executor = enumerate_sequence(topology_0(), "J-G", LIBRARY, executor=SerialExecutor())
    processes = enumerate_sequence(topology_0(), "K-G", LIBRARY, workers=2)
    serial_k = enumerate_sequence(topology_0(), "K-G", LIBRARY)
    for a, b in ((serial, with_executor), (serial_k, processes)):
        assert a.histories == b.histories
        assert [lv.as_dict() | {"seconds": 0} for lv in a.levels] == [lv.as_dict() | {"seconds": 0} for lv in b.levels]


@pytest.mark.parametrize("enabled", [True, False])
def test_an_enumeration_makes_no_reference_cycles_and_leaves_the_collector_as_it_was(enabled, tmp_path):
    """The cyclic garbage collector is paused during an enumeration (`paused_cyclic_gc`): that
    is only right while an enumeration makes no garbage that reference counting cannot free."""
    import gc

    from topofind.engine import parallel

    enumerate_sequence(topology_0(), "G", LIBRARY)  # first calls (caches, lark) out of the way
    start = _with_polylines()
    gc.collect()
    was = gc.isenabled()
    (gc.enable if enabled else gc.disable)()
    try:
        for sequence in ("G-G", "J-G-J", "K-J-G"):
            result = enumerate_sequence(start, sequence, LIBRARY, executor=SerialExecutor())
            assert gc.isenabled() == enabled and result.count > 0
            parallel.explore_task(tuple(sorted((n, r.rule) for n, r in LIBRARY.items())), parse_sequence("G").steps[0],
                                  [("", start)], True, None, None)
            assert gc.isenabled() == enabled
            gc.disable()
            enumerate_sequence(start, sequence, LIBRARY, sink=FolderSink(tmp_path / sequence, start, sequence))
            assert gc.collect() == 0, sequence
            (gc.enable if enabled else gc.disable)()
    finally:
        (gc.enable if was else gc.disable)()


def test_budgets_in_parallel_cut_where_serial_runs_cut():
    for budget in ({"max_results": 30}, {"max_attempts": 50}):
        a = enumerate_sequence(topology_0(), "J-G", LIBRARY, **budget)
        b = enumerate_sequence(topology_0(), "J-G", LIBRARY, executor=SerialExecutor(), **budget)
        assert not a.exhaustive and a.histories == b.histories and a.attempts == b.attempts


def test_a_budget_stop_names_the_cut_level_and_estimates():
    sink = MemorySink()
    result = enumerate_sequence(topology_0(), "G-G", LIBRARY, max_attempts=100, sink=sink)
    assert not result.exhaustive and result.stop_reason == "max_attempts" and result.cut_level == 1
    assert result.attempts == 100 and not result.levels[1].complete
    est = estimate_count(topology_0(), "G-G", LIBRARY, result, sink, probes=100)
    assert est["probes"] == 100 and est["cut_level"] == 1 and 100 < est["count"] < 2000


def test_max_results_caps_the_last_level():
    result = enumerate_sequence(topology_0(), "G-G", LIBRARY, max_results=10)
    assert result.count == 10 and result.stop_reason == "max_results"
    assert result.histories == enumerate_sequence(topology_0(), "G-G", LIBRARY).histories[:10]


def test_a_stop_on_the_very_last_attempt_is_still_exhaustive():
    full = enumerate_sequence(topology_0(), "G", LIBRARY)
    capped = enumerate_sequence(topology_0(), "G", LIBRARY, max_attempts=full.attempts)
    assert capped.exhaustive and capped.count == full.count


def test_sampling_is_reproducible_and_distinct():
    a = [r.sequence for r, _ in sample_sequence(topology_0(), "G-G", LIBRARY, 15, seed=3)]
    b = [r.sequence for r, _ in sample_sequence(topology_0(), "G-G", LIBRARY, 15, seed=3)]
    c = [r.certificate for r, _ in sample_sequence(topology_0(), "G-G", LIBRARY, 15, seed=4)]
    assert a == b and len(a) == 15 and len(set(c)) == 15


def test_sampling_more_than_the_space_stops_with_all_of_it():
    drawn = list(sample_sequence(topology_0(), "G", LIBRARY, 50, seed=0))
    assert len({r.certificate for r, _ in drawn}) == len(drawn) == 7


class TestFolder:
    def test_results_stream_to_disk_with_an_index(self, tmp_path):
        out = tmp_path / "jg"
        result = enumerate_sequence(topology_0(), "J-G", LIBRARY, sink=FolderSink(out, topology_0(), "J-G"))
        lines = [json.loads(x) for x in (out / "index.jsonl").read_text().splitlines()]
        assert len(lines) == result.count == len(list(out.glob("result-*.json")))
        assert set(lines[0]) == {"n", "sequence", "certificate", "vef", "census"}
        state = json.loads((out / "state.json").read_text())
        assert state["done"] and state["summary"]["count"] == result.count

    def test_resume_after_a_stop_gives_the_run_without_a_stop(self, tmp_path):
        whole = enumerate_sequence(topology_0(), "J-G", LIBRARY, sink=FolderSink(tmp_path / "a", topology_0(), "J-G"))
        b = tmp_path / "b"
        first = enumerate_sequence(topology_0(), "J-G", LIBRARY, max_attempts=40, sink=FolderSink(b, topology_0(), "J-G"))
        assert not first.exhaustive
        sink = FolderSink(b, topology_0(), "J-G", resume=True)
        rest = enumerate_sequence(topology_0(), "J-G", LIBRARY, sink=sink, resume=sink.resume_state)
        assert rest.exhaustive and rest.count == whole.count and rest.attempts == whole.attempts
        assert (b / "index.jsonl").read_text() == (tmp_path / "a" / "index.jsonl").read_text()

    def test_writes_after_the_checkpoint_are_undone_on_resume(self, tmp_path):
        out = tmp_path / "c"
        enumerate_sequence(topology_0(), "J-G", LIBRARY, max_attempts=40, sink=FolderSink(out, topology_0(), "J-G"))
        with open(out / "index.jsonl", "a") as fh:  # as if Ctrl-C came between a result and the checkpoint
            fh.write('{"n": 999, "sequence": "x", "certificate": "y", "vef": [], "census": {}}\n')
        (out / "result-00999.json").write_text("{}")
        sink = FolderSink(out, topology_0(), "J-G", resume=True)
        rest = enumerate_sequence(topology_0(), "J-G", LIBRARY, sink=sink, resume=sink.resume_state)
        assert not (out / "result-00999.json").exists()
        assert len((out / "index.jsonl").read_text().splitlines()) == rest.count == 43

    @pytest.mark.parametrize("how", [{"executor": SerialExecutor()}, {"workers": 2}])
    def test_a_parallel_run_writes_the_serial_runs_folder_byte_for_byte(self, tmp_path, how):
        """Parallel workers encode the results (the result file's and the lines' text, the start's
        attributes named); the run's process numbers and writes them. J-J-G runs its second level
        (frontier lines) and its last (result files) in parallel."""
        start = _with_polylines()
        serial = enumerate_sequence(start, "J-J-G", LIBRARY, sink=FolderSink(tmp_path / "serial", start, "J-J-G"))
        parallel = enumerate_sequence(start, "J-J-G", LIBRARY, sink=FolderSink(tmp_path / "parallel", start, "J-J-G"), **how)
        assert [lv.distinct for lv in serial.levels] == [3, 6, 93]
        a, b = _folder_files(tmp_path / "serial"), _folder_files(tmp_path / "parallel")
        assert "levels/level-1.jsonl" in a and "result-00092.json" in a
        assert "[0.5, 0.1]" not in a["result-00092.json"] + a["levels/level-1.jsonl"]  # the polylines: in start.json
        assert sorted(b) == sorted(a) and [name for name in a if a[name] != b[name]] == []
        assert _checkpoint(tmp_path / "parallel") == _checkpoint(tmp_path / "serial")
        assert _untimed(parallel.summary()) == _untimed(serial.summary())

    def test_the_folder_holds_the_documented_text(self, tmp_path):
        """The files are JSON as `json.dumps` writes it, "n" first in a record, the start's
        attributes named in a result file and listed in a frontier record (encoded here
        independently from the results kept in memory)."""
        from topofind.formats.topofind_json import mesh_to_dict

        start = _with_polylines()
        enumerate_sequence(start, "J-J-G", LIBRARY, sink=FolderSink(tmp_path / "run", start, "J-J-G"), workers=2)
        files = _folder_files(tmp_path / "run")
        sink = MemorySink()
        enumerate_sequence(start, "J-J-G", LIBRARY, sink=sink)
        shared = ["edge_polylines", "name"]
        for k, level in enumerate(sink.levels[:-1]):
            expected = []
            for n, (result, mesh) in enumerate(level):
                data = mesh_to_dict(mesh)
                data["attributes"] = {a: v for a, v in data["attributes"].items() if a not in shared}
                expected.append(json.dumps({"n": n, **result.as_dict(), "mesh": data, "shared_attributes": shared}))
            assert files[f"levels/level-{k}.jsonl"] == "".join(line + "\n" for line in expected)
        lines = []
        for n, (result, mesh) in enumerate(sink.levels[-1]):
            lines.append(json.dumps({"n": n, **result.as_dict()}) + "\n")
            data = mesh_to_dict(mesh)
            data["attributes"] = {"history": result.sequence, "certificate": result.certificate}
            data["attributes_from"] = {"file": "start.json", "names": shared}
            assert files[f"result-{n:05d}.json"] == json.dumps(data)
        assert files["index.jsonl"] == "".join(lines) and len(lines) == 93

    @pytest.mark.parametrize("budget", [{"max_attempts": 40}, {"max_results": 30}])
    def test_a_parallel_run_stopped_and_resumed_writes_the_serial_runs_folder(self, tmp_path, budget):
        start = _with_polylines()
        enumerate_sequence(start, "J-J-G", LIBRARY, sink=FolderSink(tmp_path / "serial", start, "J-J-G"))
        out = tmp_path / "parallel"
        first = enumerate_sequence(start, "J-J-G", LIBRARY, sink=FolderSink(out, start, "J-J-G"), workers=2, **budget)
        assert not first.exhaustive
        if "max_results" in budget:
            return  # a stop at the last level's cap is the end of that run: nothing to resume
        sink = FolderSink(out, start, "J-J-G", resume=True)
        rest = enumerate_sequence(start, "J-J-G", LIBRARY, sink=sink, resume=sink.resume_state, workers=2)
        assert rest.exhaustive
        a, b = _folder_files(tmp_path / "serial"), _folder_files(out)
        assert sorted(b) == sorted(a) and [name for name in a if a[name] != b[name]] == []

    def test_an_existing_folder_is_refused_without_resume_or_fresh(self, tmp_path):
        out = tmp_path / "d"
        enumerate_sequence(topology_0(), "G", LIBRARY, sink=FolderSink(out, topology_0(), "G"))
        with pytest.raises(InputError, match="exists"):
            FolderSink(out, topology_0(), "G")
        with pytest.raises(InputError, match="finished"):
            FolderSink(out, topology_0(), "G", resume=True)
        with pytest.raises(InputError, match="another start or sequence"):
            FolderSink(out, topology_0(), "G-G", resume=True)
        FolderSink(out, topology_0(), "G", fresh=True)
        assert not (out / "index.jsonl").exists()
        other = tmp_path / "not-ours"
        other.mkdir()
        (other / "precious.txt").write_text("keep")
        with pytest.raises(InputError, match="not an enumeration folder"):
            FolderSink(other, topology_0(), "G", fresh=True)
        assert (other / "precious.txt").exists()


@pytest.mark.parametrize("letters", ["atttpa", "attpa", "a"])
@pytest.mark.parametrize("mesh", [grid(3, 3), topology_0()], ids=["grid3x3", "topology0"])
def test_a_site_less_lizard_step_starts_everywhere_up_to_symmetry(letters, mesh):
    from topofind.engine.canonical import certificate
    from topofind.engine.runner import Runner

    pruned = enumerate_sequence(mesh, f"G-L[{letters}]", LIBRARY)
    full = enumerate_sequence(mesh, f"G-L[{letters}]", LIBRARY, prune=False)
    assert pruned.count == full.count and sorted(_certs(pruned)) == sorted(_certs(full))
    assert enumerate_sequence(mesh, f"L[{letters}]", LIBRARY).levels[0].pruned > 0  # a symmetric start
    for history, result in zip(pruned.histories, pruned.meshes):  # each history replays to its result
        assert f"L[{letters}]@(" in history
        replayed = Runner(LIBRARY).run(mesh.copy(), history).mesh
        assert certificate(replayed) == certificate(result)


def _folder_files(folder) -> dict[str, str]:
    """Every file of an enumeration folder but its state (which holds times), by relative path."""
    return {p.relative_to(folder).as_posix(): p.read_text() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name != "state.json"}


def _untimed(record: dict) -> dict:
    """A summary or a checkpoint without its times."""
    return {**record, "seconds": 0, "levels": [{**level, "seconds": 0} for level in record["levels"]]}


def _checkpoint(folder) -> dict:
    state = json.loads((folder / "state.json").read_text())
    return {**state, "checkpoint": _untimed(state["checkpoint"]), "summary": _untimed(state["summary"])}


def _with_polylines():
    start = topology_0()
    start.attributes["edge_polylines"] = {f"{u}-{v}": [[0.0, 0.0], [0.5, 0.1], [1.0, 0.0]] for u, v in start.edges()}
    start.attributes["name"] = "t0"
    return start


@pytest.mark.parametrize("how", [{"executor": SerialExecutor()}, {"workers": 2}])
def test_parallel_results_carry_their_parents_attribute_values(how):
    """A task sends a mark for the attribute values a result shares with its parent, and the merge
    puts the parent's own values back: the results are those of a serial run, attributes too."""
    start = _with_polylines()
    serial = enumerate_sequence(start, "G-G", LIBRARY)
    parallel = enumerate_sequence(start, "G-G", LIBRARY, **how)
    assert parallel.histories == serial.histories and parallel.count == 320
    for a, b in zip(serial.meshes, parallel.meshes):
        assert a.state() == b.state() and b.attributes == a.attributes
        assert b.attributes["edge_polylines"] is start.attributes["edge_polylines"]
