"""``topofind enumerate``: streaming folder, budgets, sampling, summary, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from topofind.cli import main
from topofind.engine.examples import grid
from topofind.formats import write_mesh

DATA = Path(__file__).resolve().parents[1] / "data"
T0 = str(DATA / "topology0_compas1.json")


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_json_summary_has_the_listed_keys(capsys):
    code, out, _ = run(capsys, "enumerate", T0, "--sequence", "G", "--json", "--workers", "1")
    summary = json.loads(out)
    assert code == 0
    assert set(summary) == {"count", "exhaustive", "estimate", "attempts", "seconds", "levels"}
    assert summary["count"] == 7 and summary["exhaustive"] and summary["estimate"] is None
    assert set(summary["levels"][0]) == {"step", "distinct", "attempts", "refused", "pruned", "seconds"}
    assert summary["levels"][0]["pruned"] == 36


def test_results_stream_into_the_folder(capsys, tmp_path):
    out = tmp_path / "gg"
    code, text, _ = run(capsys, "enumerate", T0, "--sequence", "G-G", "-o", out, "--workers", "1")
    assert code == 0 and "320 distinct topologies" in text
    assert len((out / "index.jsonl").read_text().splitlines()) == 320
    assert len(list(out.glob("result-*.json"))) == 320
    code, _, err = run(capsys, "info", out / "result-00319.json")
    assert code == 0, err


def test_a_budget_stop_says_so_names_the_level_and_estimates(capsys, tmp_path):
    out = tmp_path / "ggg"
    code, text, err = run(capsys, "enumerate", T0, "--sequence", "G-G-G", "--max-attempts", "200", "-o", out,
                          "--workers", "1", "--json")
    summary = json.loads(text)
    assert code == 1 and not summary["exhaustive"]
    assert "stopped by --max-attempts 200 at level 2" in err and "--resume" in err
    assert summary["estimate"]["count"] > 0 and summary["estimate"]["spread"] >= 0
    assert summary["attempts"] == 200


def test_an_existing_folder_needs_resume_or_fresh(capsys, tmp_path):
    out = tmp_path / "g"
    assert run(capsys, "enumerate", T0, "--sequence", "G", "-o", out, "--workers", "1")[0] == 0
    code, _, err = run(capsys, "enumerate", T0, "--sequence", "G", "-o", out, "--workers", "1")
    assert code == 2 and "--resume" in err and "--fresh" in err
    code, text, _ = run(capsys, "enumerate", T0, "--sequence", "G", "-o", out, "--fresh", "--workers", "1")
    assert code == 0 and "7 distinct" in text


def test_resume_continues_a_stopped_run(capsys, tmp_path):
    out = tmp_path / "jg"
    assert run(capsys, "enumerate", T0, "--sequence", "J-G", "-o", out, "--max-attempts", "30", "--workers", "1")[0] == 1
    code, text, _ = run(capsys, "enumerate", T0, "--sequence", "J-G", "-o", out, "--resume", "--workers", "1")
    assert code == 0 and "43 distinct" in text
    assert len(list(out.glob("result-*.json"))) == 43


def test_an_unknown_rule_is_refused_and_nothing_is_written(capsys, tmp_path):
    out = tmp_path / "x"
    code, _, err = run(capsys, "enumerate", T0, "--sequence", "G-X", "-o", out)
    assert code == 2 and "unknown rule 'X'" in err and not out.exists()


def test_a_sample_larger_than_the_space_gives_all_of_it(capsys, tmp_path):
    out = tmp_path / "s"
    code, text, err = run(capsys, "enumerate", T0, "--sequence", "G", "--sample", "20", "--seed", "1", "-o", out)
    assert code == 1 and "holds only 7 distinct results; all of them" in err
    assert len(list(out.glob("result-*.json"))) == 7 and "7 distinct topologies sampled" in text


def test_a_sample_is_reproducible(capsys):
    a = run(capsys, "enumerate", T0, "--sequence", "G-G", "--sample", "5", "--seed", "2")[1]
    b = run(capsys, "enumerate", T0, "--sequence", "G-G", "--sample", "5", "--seed", "2")[1]
    assert a == b and "5 distinct topologies sampled" in a


def test_every_step_site_less_on_10000_faces_holds_the_budget(capsys, tmp_path):
    big = tmp_path / "big.json"
    write_mesh(grid(100, 100), big)
    out = tmp_path / "big"
    code, _, err = run(capsys, "enumerate", big, "--sequence", "G-G-G", "--max-attempts", "3", "-o", out,
                       "--workers", "1")
    assert code == 1 and "stopped by --max-attempts 3 at level 1" in err
    assert json.loads((out / "state.json").read_text())["summary"]["attempts"] == 3


@pytest.mark.parametrize("flags, message", [
    (["--max", "0"], "--max must be at least 1"),
    (["--time-limit", "-1"], "--time-limit must be positive"),
    (["--resume"], "need -o DIR"),
])
def test_bad_budgets_are_refused(capsys, flags, message):
    code, _, err = run(capsys, "enumerate", T0, "--sequence", "G", *flags)
    assert code == 2 and message in err


def test_results_keep_the_start_attributes_once_in_start_json(capsys, tmp_path):
    """The start's curved edges are written once (DIR/start.json): a result file names them and
    reading it merges them back; the frontier lines leave them out and the next level gets the
    start's own values back (its results name them too)."""
    from topofind.formats import read_mesh
    from topofind.formats.topofind_json import mesh_to_dict

    start = read_mesh(T0)
    polylines = {f"{u}-{v}": [[0.0, 0.0], [0.5, 0.25], [1.0, 0.0]] for u, v in start.edges()}
    start.attributes["edge_polylines"] = polylines
    path = tmp_path / "start.json"
    write_mesh(start, path)
    for workers in ("1", "2"):
        out = tmp_path / f"gg{workers}"
        code, _, err = run(capsys, "enumerate", path, "--sequence", "G-G", "-o", out, "--workers", workers)
        assert code == 0, err
        frontier = (out / "levels" / "level-0.jsonl").read_text().splitlines()
        records = [json.loads(line) for line in frontier]
        assert len(records) == 7 and all("edge_polylines" not in r["mesh"]["attributes"] for r in records)
        assert all("edge_polylines" in r["shared_attributes"] for r in records)
        for result in sorted(out.glob("result-*.json")):
            data = json.loads(result.read_text())
            assert "edge_polylines" not in data["attributes"]
            assert data["attributes_from"]["file"] == "start.json" and "edge_polylines" in data["attributes_from"]["names"]
            mesh = read_mesh(result)
            assert mesh.attributes["edge_polylines"] == polylines and mesh.attributes["history"]
            assert mesh_to_dict(mesh)["faces"] == data["faces"]
    # 2 workers encode the results themselves: every file is the serial run's, byte for byte
    # (but the state, which holds times, and the preview sample, drawn for 3 seconds)
    folders = [{p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*"))
                if p.is_file() and p.name != "state.json" and p.parent.name != "sample"}
               for out in (tmp_path / "gg1", tmp_path / "gg2")]
    assert len(folders[0]) == 320 + 3 and folders[0].keys() == folders[1].keys()
    assert [name for name in folders[0] if folders[0][name] != folders[1][name]] == []


def test_a_resume_from_a_start_with_other_attributes_is_refused(capsys, tmp_path):
    from topofind.formats import read_mesh

    start = read_mesh(T0)
    start.attributes["name"] = "first"
    path = tmp_path / "start.json"
    write_mesh(start, path)
    out = tmp_path / "ggg"
    assert run(capsys, "enumerate", path, "--sequence", "G-G-G", "--max-attempts", "100", "-o", out, "--workers", "1")[0] == 1
    start.attributes["name"] = "second"  # the same topology, other attributes: the results would mix them
    write_mesh(start, path)
    code, _, err = run(capsys, "enumerate", path, "--sequence", "G-G-G", "-o", out, "--resume", "--workers", "1")
    assert code == 2 and "the start's attributes differ" in err and "--fresh" in err
