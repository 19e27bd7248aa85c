"""The stage cache can be shared and cannot lie: nothing in it executes, every entry is verified,
a damaged one is recomputed (and counted), two runs on one folder share their work."""

import os
import pickle
import threading

import numpy as np
import pytest

from topofind.executors import SerialExecutor
from topofind.exploration.cache import CACHE_VERSION, StageCache, content_hash
from topofind.exploration.run import explore

from support import write_study


def run(study, out, **kw):
    return explore(study, out, SerialExecutor(), **kw)


def entries(out):
    return sorted((out / ".cache").rglob("*.entry"))


class Planted:
    """A pickle whose loading runs a command (what a colleague's folder could hold)."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def test_an_entry_round_trips_arrays_and_json_exactly(tmp_path):
    cache = StageCache(tmp_path)
    value = {"X": np.random.default_rng(0).normal(size=(5, 3)), "faces": [[0, 1, 2], [2, 3, 4, 0]],
             "x": 0.1 + 0.2, "none": None, "nan": float("nan")}
    cache.put("ab" * 32, "geometry", value)
    back = cache.get("ab" * 32, "geometry")
    assert np.array_equal(back["X"], value["X"]) and back["X"].dtype == np.float64
    assert back["faces"] == value["faces"] and back["x"] == value["x"] and back["none"] is None
    assert np.isnan(back["nan"])
    assert cache.get("ab" * 32, "sizing") is None and cache.damaged == 1  # of another kind: not trusted
    assert cache.get("ab" * 32, "sizing") is None and cache.damaged == 1  # one entry, counted once


def test_lists_of_plain_numbers_and_of_numpy_scalars_encode_and_hash_alike():
    # plain lists skip the walk; numpy scalars, tuples and arrays inside lists still take it
    from topofind.exploration.cache import encode
    from topofind.exploration.run import _jsonable

    plain = {"rows": [[0.5, 1.0, 2], [3, 4, 5]], "names": ["a", None, True]}
    numpy = {"rows": [[np.float64(0.5), 1.0, np.int64(2)], (3, 4, 5)], "names": ["a", None, True]}
    assert content_hash(plain) == content_hash(numpy)
    assert encode(numpy, {}) == encode(plain, {}) == {"rows": [[0.5, 1.0, 2], [3, 4, 5]], "names": ["a", None, True]}
    arrays = {}
    assert encode([np.zeros(2), 1.0], arrays) == [{"__array__": "a0"}, 1.0] and list(arrays) == ["a0"]
    # JSON files get no NaN or infinity: a list holding one is walked, and they become None
    assert _jsonable([1.0, float("nan"), float("inf")]) == [1.0, None, None]
    assert _jsonable([[1.0, 2.0], [np.float64("nan")]]) == [[1.0, 2.0], [None]]


def test_objects_that_are_not_data_are_not_cached(tmp_path):
    with pytest.raises(TypeError):
        StageCache(tmp_path).put("cd" * 32, "x", {"f": Planted("x")})
    with pytest.raises(TypeError):
        StageCache(tmp_path).put("cd" * 32, "x", {"a": np.array([object()], dtype=object)})


def test_a_planted_executing_pickle_does_not_execute(tmp_path):
    study = write_study(tmp_path, designs=[("plain", "")])
    out = tmp_path / "out"
    first = run(study, out, report=False)
    marker = tmp_path / "executed"
    for path in entries(out):  # every entry replaced by a pickle that would run a command
        path.write_bytes(pickle.dumps(Planted(marker)))
        path.with_suffix(".pkl").write_bytes(pickle.dumps(Planted(marker)))  # the old name too
    again = run(study, out, report=False)
    assert not marker.exists()
    assert (again.damaged, again.computed, again.cached) == (3, 3, 0)
    assert [r.value("M1") for r in again.records] == [r.value("M1") for r in first.records]


@pytest.mark.parametrize("where", ["header", "digest", "archive", "last byte"])
def test_a_bit_flip_anywhere_is_detected_and_recomputed_with_the_same_table(tmp_path, where):
    study = write_study(tmp_path, designs=[("plain", "")])
    out = tmp_path / "out"
    run(study, out)
    table = (out / "table.csv").read_bytes()
    flipped = 0
    for path in entries(out):
        blob = bytearray(path.read_bytes())
        at = {"header": 3, "digest": blob.index(b"\n") + 5, "archive": len(blob) // 2, "last byte": len(blob) - 1}[where]
        blob[at] ^= 0x04
        path.write_bytes(bytes(blob))
        flipped += 1
    (out / "table.csv").unlink()  # rebuilt from the recomputed results
    again = run(study, out)
    assert again.damaged == flipped == 3 and again.computed == 3
    assert (out / "table.csv").read_bytes() == table
    # the recomputed entries are whole again
    assert (run(study, out).damaged, run(study, out).cached) == (0, 3)


def test_every_byte_of_an_entry_is_covered():
    """Not one byte of an entry can change unseen: each single-bit flip of a small entry is refused."""
    import tempfile

    cache = StageCache(tempfile.mkdtemp())
    key = content_hash("k")
    cache.put(key, "sizing", {"condition": "M1", "status": "ok", "mass": 1628.0, "D": np.array([0.3])})
    path = cache._path(key)
    blob = path.read_bytes()
    for i in range(len(blob)):
        damaged = bytearray(blob)
        damaged[i] ^= 1 << (i % 8)
        path.write_bytes(bytes(damaged))
        assert cache.get(key, "sizing") is None, i
    assert cache.damaged == 1
    path.write_bytes(blob)
    assert cache.get(key, "sizing")["mass"] == 1628.0


def test_a_well_formed_entry_of_the_wrong_shape_is_recomputed(tmp_path):
    study = write_study(tmp_path, designs=[("plain", "")])
    out = tmp_path / "out"
    first = run(study, out, report=False)
    cache = StageCache(out / ".cache")
    for path in entries(out):  # valid digests, valid archives, but not a stage result
        key = path.stem
        blob = path.read_bytes()
        kind = "geometry" if b'"kind":"geometry"' in blob else "sizing"
        cache.put(key, kind, {"C": 1.0, "vertices": np.zeros((3, 2))})
    again = run(study, out, report=False)
    assert (again.damaged, again.computed) == (3, 3)
    assert again.records[0].value("M1") == first.records[0].value("M1")


def test_an_unknown_version_is_recomputed(tmp_path):
    study = write_study(tmp_path, designs=[("plain", "")])
    out = tmp_path / "out"
    run(study, out, report=False)
    for path in entries(out):
        blob = path.read_bytes()
        path.write_bytes(blob.replace(b"topofind-cache %d\n" % CACHE_VERSION, b"topofind-cache 999\n", 1))
    assert run(study, out, report=False).damaged == 3


def test_the_cli_says_how_many_entries_were_damaged(tmp_path, capsys):
    from topofind.cli import main

    write_study(tmp_path, designs=[("plain", "")])
    out = tmp_path / "out"
    argv = ["explore", str(tmp_path / "study.toml"), "-o", str(out), "--executor", "serial"]
    assert main(argv) == 0
    for path in entries(out)[:2]:
        path.write_bytes(b"garbage")
    capsys.readouterr()
    assert main(argv) == 0
    assert "2 cache entries were damaged and recomputed" in capsys.readouterr().out


def test_a_stage_another_run_is_computing_is_waited_for_not_recomputed(tmp_path):
    """Run B finds the geometry entry locked by run A: it waits, then takes A's result from the cache."""
    study = write_study(tmp_path, designs=[("plain", "")])
    out = tmp_path / "out"
    reference = run(study, tmp_path / "reference", report=False)
    geometry_key = next(p.stem for p in entries(tmp_path / "reference")
                        if b'"kind":"geometry"' in p.read_bytes())
    a = StageCache(out / ".cache")
    assert a.claim(geometry_key)  # run A is computing the geometry...
    blob = (tmp_path / "reference" / ".cache" / geometry_key[:2] / f"{geometry_key}.entry").read_bytes()

    def a_finishes():
        a._path(geometry_key).parent.mkdir(parents=True, exist_ok=True)
        a._path(geometry_key).write_bytes(blob)
        a.release(geometry_key)

    timer = threading.Timer(1.0, a_finishes)
    timer.start()
    try:
        b = run(study, out, report=False)
    finally:
        timer.join()
    assert b.cached == 1 and b.computed == 2  # the geometry from A, the two sizings by B
    assert b.records[0].value("M1") == reference.records[0].value("M1")


def test_a_lock_is_released_when_its_holder_goes(tmp_path):
    a, b = StageCache(tmp_path), StageCache(tmp_path)
    key = content_hash("x")
    assert a.claim(key) and not b.claim(key)
    a.release(key)
    assert b.claim(key)


def test_the_report_is_rebuilt_only_when_its_inputs_change(tmp_path):
    out = tmp_path / "out"
    first = run(write_study(tmp_path), out)
    assert first.report_rebuilt
    stamp = {p.name: p.stat().st_mtime_ns for p in out.iterdir() if p.is_file()}
    again = run(write_study(tmp_path), out)
    assert not again.report_rebuilt and again.cached == 9
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir() if p.is_file()} == stamp
    (out / "som.png").unlink()  # an output gone: rebuilt
    assert run(write_study(tmp_path), out).report_rebuilt
    changed = run(write_study(tmp_path, structure="deflection_limit = 0.03"), out)
    assert changed.report_rebuilt


def test_two_runs_on_one_folder_share_their_work(tmp_path):
    """Started together on one folder, two runs compute each stage once between them, and agree."""
    study = write_study(tmp_path)
    out = tmp_path / "out"
    outcomes, errors = {}, []

    def one(name):
        try:
            outcomes[name] = run(study, out, report=False)
        except BaseException as exc:  # noqa: BLE001 - reported by the assertion below
            errors.append(exc)

    threads = [threading.Thread(target=one, args=(n,)) for n in "ab"]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    a, b = outcomes["a"], outcomes["b"]
    assert a.computed + b.computed == 9 and a.cached + b.cached == 9
    assert [r.to_dict() for r in a.records] == [r.to_dict() for r in b.records]
    assert sorted(p.name for p in (out / "designs").iterdir()) == ["collapsed", "plain", "pole"]
