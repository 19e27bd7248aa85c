"""The command line as a user meets it: exit codes, messages, files written or not."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from topofind.cli import main

DATA = Path(__file__).parents[1] / "data"
RULES = Path(__file__).parents[1] / "data" / "rules"
LIBRARY = Path(__file__).parents[2] / "rules"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_info_json_on_the_authors_compas_file(capsys):
    code, out, _ = run(capsys, "info", DATA / "topology0_compas1.json", "--json")
    assert code == 0
    info = json.loads(out)
    assert (info["vertices"], info["edges"], info["faces"], info["euler"], info["boundaries"]) == (20, 32, 12, 0, 2)
    assert info["singularities"] == {"interior": {"5": 4}, "boundary": {"2": 4}}
    assert set(info) == {"vertices", "edges", "faces", "euler", "boundaries", "quads", "pseudo_quads",
                         "other_faces", "poles", "strips", "singularities", "valid", "problems", "vertex_list", "strip_list",
                         "two_colourable", "strip_colouring", "polyedges", "polyedge_colouring", "vertex_colouring"}
    assert info["valid"] and info["problems"] == [] and info["strips"] == 9
    # topology 0: strips not two-colourable (an odd cycle), vertices two-colourable (strip-grammar.md §5)
    assert info["two_colourable"] is False and info["strip_colouring"] is None
    assert info["vertex_colouring"] is not None and len(info["polyedges"]) == 21


def test_info_on_the_mesh_with_poles(capsys):
    code, out, _ = run(capsys, "info", DATA / "topology0_poles_compas1.json", "--json")
    info = json.loads(out)
    assert (info["faces"], info["pseudo_quads"], info["poles"]) == (16, 8, 4)


def test_rules_lists_the_library(capsys):
    code, out, _ = run(capsys, "rules")
    assert code == 0
    names = [line.split()[0] for line in out.splitlines()]
    for name in ["A", "B", "C", "D", "E", "F", "G", "Gd", "H", "I", "I2", "J", "K", "K2"]:
        assert name in names


class TestCheck:
    def test_valid_files(self, capsys):
        code, out, _ = run(capsys, "check", LIBRARY / "K.rule", LIBRARY / "J.rule")
        assert code == 0 and "ok" in out

    def test_invalid_file_gives_location(self, capsys):
        code, _, err = run(capsys, "check", RULES / "unsound" / "clockwise.rule")
        assert code == 2
        assert err.startswith(str(RULES / "unsound" / "clockwise.rule") + ":")
        assert err.split(":")[1].isdigit() and err.split(":")[2].isdigit()

    def test_binary_garbage(self, capsys, tmp_path):
        bad = tmp_path / "x.rule"
        bad.write_bytes(bytes(range(256)))
        code, _, err = run(capsys, "check", bad)
        assert code == 2 and f"{bad}:1:1:" in err

    def test_missing_file(self, capsys, tmp_path):
        code, _, err = run(capsys, "check", tmp_path / "nope.rule")
        assert code == 2 and "cannot read" in err


class TestApply:
    def test_apply_writes_the_result(self, capsys, tmp_path):
        out = tmp_path / "t3.json"
        code, text, _ = run(capsys, "apply", DATA / "topology0_compas1.json", "--sequence", "J@(5,8)", "-o", out)
        assert code == 0 and out.exists()
        code, text, _ = run(capsys, "info", out, "--json")
        assert json.loads(text)["singularities"] == {"interior": {}, "boundary": {"2": 4, "4": 4}}

    def test_refused_sequence_writes_nothing_and_exits_1(self, capsys, tmp_path):
        src = tmp_path / "in.json"
        src.write_text((DATA / "topology0_compas1.json").read_text())
        before = src.read_bytes()
        out = tmp_path / "out.json"
        code, _, err = run(capsys, "apply", src, "--sequence", "J@(8,10)-J@(11,9)", "-o", out)
        assert code == 1 and "pinch" in err and "step 2" in err
        assert not out.exists() and src.read_bytes() == before

    def test_existing_output_is_not_touched_on_refusal(self, capsys, tmp_path):
        out = tmp_path / "out.json"
        keep = (DATA / "topology0_compas2.json").read_bytes()  # a mesh: an output of the same kind
        out.write_bytes(keep)
        code, _, _ = run(capsys, "apply", DATA / "topology0_compas1.json", "--sequence", "E@(5,6)", "-o", out)
        assert code == 1 and out.read_bytes() == keep
        out.write_text("keep me")  # not a mesh: refused before any work, unless --force
        code, _, err = run(capsys, "apply", DATA / "topology0_compas1.json", "--sequence", "E@(5,6)", "-o", out)
        assert code == 2 and "--force" in err and out.read_text() == "keep me"

    @pytest.mark.parametrize("seq, message", [
        ("K@(4,5", "expected ')'"),
        ("Q@(4,5)", "unknown rule 'Q'"),
        ("K", "names no site"),
        ("K@(4,99)", "not a half-edge"),
    ])
    def test_bad_sequences(self, capsys, seq, message):
        code, _, err = run(capsys, "apply", DATA / "topology0_compas1.json", "--sequence", seq)
        assert code in (1, 2) and message in err
        assert "Traceback" not in err

    def test_user_rule_from_a_folder_applies(self, capsys, tmp_path):
        out = tmp_path / "lz.json"
        code, text, err = run(capsys, "apply", DATA / "topology0_compas1.json", "--sequence", "Lz@(4,5)",
                              "--rules-dir", RULES / "user", "-o", out)
        assert code == 0, err
        code, text, _ = run(capsys, "info", out, "--json")
        assert json.loads(text)["faces"] == 18  # like K2: both strips through the face split

    def test_user_rule_name_collision_is_an_error(self, capsys, tmp_path):
        (tmp_path / "K.rule").write_text((LIBRARY / "K.rule").read_text())
        code, _, err = run(capsys, "rules", "--rules-dir", tmp_path)
        assert code == 2 and "K" in err
        code, _, err = run(capsys, "rules", "--rules-dir", tmp_path, "--override")
        assert code == 0

    @pytest.mark.parametrize("content", [b"", b"\x00\xff\x10garbage", b"{not json", b'{"vertex": {}, "face": {"0": [1, 2, 3, 4]}}'])
    def test_bad_mesh_files(self, capsys, tmp_path, content):
        bad = tmp_path / "bad.json"
        bad.write_bytes(content)
        out = tmp_path / "out.json"
        code, _, err = run(capsys, "apply", bad, "--sequence", "K@(4,5)", "-o", out)
        assert code == 2 and str(bad) in err and not out.exists()


def test_enumerate_every_j(capsys, tmp_path):
    code, out, _ = run(capsys, "enumerate", DATA / "topology0_compas1.json", "--sequence", "J", "-o", tmp_path)
    assert code == 0
    # the ring, an outer strip, and a radial strip (the opening becomes a triangle)
    assert "3 distinct topologies" in out
    assert len(list(tmp_path.glob("result-*.json"))) == 3


class TestVerify:
    def test_the_shipped_library_passes(self, capsys):
        files = sorted(LIBRARY.glob("*.rule"))
        code, out, err = run(capsys, "verify", *files, "--examples", "10")
        assert code == 0, err
        assert out.count(": ok:") == len(files)

    def test_a_deliberately_unsound_rule_is_caught(self, capsys, tmp_path):
        code, out, err = run(capsys, "verify", RULES / "unsound" / "runtime_double_diagonal.rule",
                             "--examples", "20", "-o", tmp_path)
        assert code == 1 and "COUNTEREXAMPLE" in err and "already an edge" in err
        found = tmp_path / "counterexample-Xdup.json"
        assert found.exists()
        code, text, _ = run(capsys, "info", found, "--json")
        assert code == 0 and json.loads(text)["faces"] <= 4  # shrunk to a small mesh

    def test_statically_unsound_rules_are_refused_with_their_location(self, capsys):
        code, _, err = run(capsys, "verify", RULES / "unsound" / "wrong_side.rule")
        assert code == 2 and "wrong_side.rule:" in err


def test_console_script_runs():
    result = subprocess.run([sys.executable, "-m", "topofind", "info", str(DATA / "topology0_compas1.json")],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and "20 / 32 / 12" in result.stdout


def test_table1_main_job(capsys, tmp_path):
    code, out, _ = run(capsys, "table1", "-o", tmp_path)
    assert code == 0
    assert "8 of 256 edge choices" in out
    assert len(list(tmp_path.glob("topology-*.json"))) == 16


def test_info_reports_faces_that_are_not_quads(capsys, tmp_path):
    obj = tmp_path / "pentagon.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4 5\n")
    code, out, _ = run(capsys, "info", obj, "--json")
    info = json.loads(out)
    assert code == 0 and info["other_faces"] == 1 and not info["valid"]
    assert any("5-gon" in p for p in info["problems"])
    code, _, err = run(capsys, "apply", obj, "--sequence", "K@(0,1)")
    assert code == 2 and "5 vertices" in err


def test_metrics_of_a_densified_topology_0(capsys, tmp_path):
    dense = tmp_path / "dense.json"
    code, _, err = run(capsys, "densify", DATA / "topology0_compas1.json", "--density", "3", "-o", dense)
    assert code == 0, err
    code, out, _ = run(capsys, "metrics", dense, "--json")
    m = json.loads(out)
    assert code == 0 and m["number_of_faces"] == 12 * 9
    assert m["C"] < 1e-12  # a plane mesh: every quad is planar
    assert 0 < m["S"] < 1 and m["L"] > 0
