"""Nothing lost, nothing trusted blindly (issue 15): the exit codes, one validity check for coarse
meshes, one name-collision rule for rule files, strict numbers, degenerate meshes, the documented
path from `decompose` to `apply`, and `info`'s keys and strips."""

from __future__ import annotations

import doctest
import importlib
import json
from pathlib import Path

import pytest

from topofind.cli import main
from topofind.engine.examples import grid
from topofind.formats import write_mesh

DATA = Path(__file__).parents[1] / "data"
LIBRARY = Path(__file__).parents[2] / "rules"

PINCHED_OBJ = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 1 0\nv 2 2 0\nv 1 2 0\nf 1 2 3 4\nf 3 5 6 7\n"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def one_line(err: str) -> bool:
    return err.count("\n") == 1 and err.startswith("topofind")


# ---- exit codes -----------------------------------------------------------------------------


def test_an_internal_error_is_one_line_exit_3_and_a_traceback_file(capsys, monkeypatch, tmp_path):
    import topofind.cli.metrics as metrics

    def broken(args):
        raise KeyError("status")

    monkeypatch.setattr(metrics, "run", broken)
    code, _, err = run(capsys, "metrics", tmp_path / "x.json")
    assert code == 3 and one_line(err) and "internal error (KeyError" in err and "bug in topofind" in err
    report = Path(err.rstrip().rsplit(" ", 1)[-1])
    text = report.read_text()
    assert "Traceback" in text and "KeyError: 'status'" in text and "command:" in text
    report.unlink()


def test_an_os_error_is_one_line_exit_2(capsys, monkeypatch):
    import topofind.cli.metrics as metrics

    def denied(args):
        raise PermissionError(13, "Permission denied", "/somewhere/out.json")

    monkeypatch.setattr(metrics, "run", denied)
    code, _, err = run(capsys, "metrics", "x.json")
    assert code == 2 and err == "topofind metrics: /somewhere/out.json: Permission denied\n"


def test_usage_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["apply", "mesh.json"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and one_line(err) and "--sequence" in err and "--help" in err


def test_frame_reports_an_overflow_as_an_overflow(capsys, tmp_path):
    model = json.loads((DATA / "frames" / "dome30.json").read_text())
    model["loads"][0][3] = -1e308
    path = tmp_path / "frame.json"
    path.write_text(json.dumps(model))
    code, _, err = run(capsys, "frame", path, "--no-buckling")
    assert code == 4 and one_line(err) and "overflow" in err and "mechanism" not in err


# ---- one validity check, one name-collision rule ---------------------------------------------


def test_a_pinched_mesh_is_refused_by_every_command_that_reads_a_coarse_mesh(capsys, tmp_path):
    mesh = tmp_path / "pinched.obj"
    mesh.write_text(PINCHED_OBJ)
    code, out, _ = run(capsys, "info", mesh)
    assert code == 0 and "valid            no" in out
    for argv in (["apply", mesh, "-s", "J@(0,1)", "-o", tmp_path / "a.json"],
                 ["densify", mesh, "-n", "2", "-o", tmp_path / "d.json"],
                 ["enumerate", mesh, "-s", "J"],
                 ["pattern", mesh, "--op", "dual", "-o", tmp_path / "p.json"]):
        code, _, err = run(capsys, *argv)
        assert code == 2 and one_line(err) and "not a valid coarse quad mesh" in err and "vertex 2" in err, argv
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pinched.obj"]


def test_check_and_verify_refuse_a_rule_named_like_a_builtin_as_rules_does(capsys, tmp_path):
    clash = tmp_path / "J.rule"
    clash.write_text((LIBRARY / "J.rule").read_text())
    code, _, err_rules = run(capsys, "rules", "--rules-dir", tmp_path)
    assert code == 2 and "already defined" in err_rules
    code, _, err = run(capsys, "check", clash)
    assert code == 2 and "rule 'J' is already defined in" in err and "--override" in err
    code, _, err = run(capsys, "verify", clash, "--examples", "1", "-o", tmp_path)
    assert code == 2 and "rule 'J' is already defined in" in err
    code, out, _ = run(capsys, "check", clash, "--override")
    assert code == 0 and "ok (J)" in out
    code, out, _ = run(capsys, "check", *sorted(LIBRARY.glob("*.rule")))  # the library itself is fine
    assert code == 0


# ---- strict and bounded numbers ---------------------------------------------------------------


def test_domain_coordinates_given_as_strings_are_refused(capsys, tmp_path):
    domain = tmp_path / "d.json"
    domain.write_text('{"outer": [[0, 0], ["12", 0], [12, 6], [0, 6]]}')
    code, _, err = run(capsys, "decompose", domain)
    assert code == 2 and one_line(err) and "every point must be [x, y] with two numbers (point 1 has '12')" in err
    domain.write_text('{"outer": [[0, 0], [12, true], [12, 6], [0, 6]]}')
    assert run(capsys, "decompose", domain)[0] == 2


@pytest.mark.parametrize("sequence, message", [
    ("[" * 600 + "J" + "]" * 600, "brackets nested deeper than 32"),
    (f"J@({'9' * 5000},1)", "a vertex key of more than 18 digits"),
])
def test_sequences_bound_their_depth_and_keys(capsys, tmp_path, sequence, message):
    write_mesh(grid(3, 2), tmp_path / "m.json")
    code, _, err = run(capsys, "apply", tmp_path / "m.json", "-s", sequence)
    assert code == 2 and message in err and "Traceback" not in err


def test_rule_numbers_are_bounded(capsys, tmp_path):
    rule = tmp_path / "Jx.rule"
    text = (LIBRARY / "J.rule").read_text().replace("rule J ", "rule Jx ", 1)
    rule.write_text(text.replace("replace", f"where valence(a) < {'9' * 5000};\n  replace", 1))
    code, _, err = run(capsys, "check", rule)
    assert code == 2 and "a number of 5000 characters; at most 40 are read" in err


# ---- degenerate meshes --------------------------------------------------------------------------


@pytest.mark.parametrize("vertices, message", [
    ([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], "the mesh has no area"),
    ([[0, 0, 0]] * 4, "the mesh has no area"),
    ([[0, 0, 0], [1e308, 0, 0], [1e308, 1e308, 0], [0, 1e308, 0]], "areas and lengths overflow"),
])
@pytest.mark.parametrize("command", ["metrics", "relax", "formfind"])
def test_degenerate_meshes_get_domain_errors(capsys, tmp_path, command, vertices, message):
    mesh = tmp_path / "m.json"
    mesh.write_text(json.dumps({"vertices": vertices, "faces": [[0, 1, 2, 3]]}))
    argv = [command, mesh] + ([] if command == "metrics" else ["-o", tmp_path / "out.json"])
    code, _, err = run(capsys, *argv)
    assert code == 2 and one_line(err) and message in err
    assert not (tmp_path / "out.json").exists()


def test_formfind_with_every_vertex_supported_is_refused(capsys, tmp_path):
    mesh = tmp_path / "m.json"
    mesh.write_text(json.dumps({"vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], "faces": [[0, 1, 2, 3]]}))
    code, _, err = run(capsys, "formfind", mesh, "-o", tmp_path / "out.json")
    assert code == 2 and "every vertex is a support" in err


# ---- the documented path ------------------------------------------------------------------------


def test_decompose_renumber_topology_0_gives_the_table_1_keys(capsys, tmp_path):
    bm = tmp_path / "bm.json"
    code, _, err = run(capsys, "decompose", "--example", "british-museum", "-o", bm)
    assert code == 0
    code, _, err = run(capsys, "apply", bm, "-s", "J@(5,8)", "-o", tmp_path / "t2.json")
    assert code == 1  # the medial axis's own keys: Table 1's sites name other vertices
    code, _, _ = run(capsys, "decompose", "--example", "british-museum", "--renumber", "topology-0", "-o", bm,
                     "--force")
    assert code == 0
    code, out, err = run(capsys, "apply", bm, "-s", "J@(5,8)", "-o", tmp_path / "t2.json")
    assert code == 0, err


def test_renumber_refuses_another_topology(capsys, tmp_path):
    code, _, err = run(capsys, "decompose", DATA / "domains" / "rectangle.json", "--renumber", "topology-0")
    assert code == 2 and "not an oriented copy of the built-in topology 0" in err


def test_info_lists_keys_and_strips_that_densify_takes(capsys, tmp_path):
    mesh = tmp_path / "m.json"
    write_mesh(grid(3, 2, size=4.0), mesh)
    code, out, _ = run(capsys, "info", mesh, "--json")
    info = json.loads(out)
    kinds = {v["key"]: v["kind"] for v in info["vertex_list"]}
    assert len(kinds) == info["vertices"] and kinds[0] == "corner" and "interior" in kinds.values()
    strips = info["strip_list"]
    assert [s["index"] for s in strips] == list(range(info["strips"]))
    u, v = strips[1]["edges"][0]
    code, text, _ = run(capsys, "info", mesh)
    assert "vertex keys" in text and f"{u}-{v}" in text and "0 corner 2" in text
    for key in ("1", f"{u}-{v}"):  # an index and an edge of that strip name the same strip
        code, out, _ = run(capsys, "densify", mesh, "-n", "2", "-s", f"{key}=5", "-o", tmp_path / "d.json", "--json")
        assert code == 0 and json.loads(out)["densities"]["1"] == 5


@pytest.mark.parametrize("module", ["topofind.cli", "topofind.cli._common", "topofind.cli.info",
                                    "topofind.grammar.sequence", "topofind.polygons.mesh"])
def test_docstring_examples(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0
