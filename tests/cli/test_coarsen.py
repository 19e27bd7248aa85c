"""``topofind coarsen``, and ``topofind apply`` with polyedge sites and lizard steps."""

from __future__ import annotations

import json
from pathlib import Path

from topofind.cli import main

DATA = Path(__file__).parents[1] / "data"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_densify_coarsen_densify(tmp_path, capsys):
    dense = tmp_path / "dense.json"
    assert run(capsys, "densify", DATA / "topology0_compas1.json", "--density", "3", "-s", "14-11=5", "-o", dense)[0] == 0
    coarse = tmp_path / "coarse.json"
    code, out, _ = run(capsys, "coarsen", dense, "-o", coarse, "--json")
    assert code == 0
    summary = json.loads(out)
    assert (summary["vertices"], summary["edges"], summary["faces"]) == (20, 32, 12)
    assert sorted(summary["strip_densities"].values()) == [3] * 8 + [5]
    args = [a for k, n in summary["strip_densities"].items() for a in ("-s", f"{k}={n}")]
    again = tmp_path / "again.json"
    assert run(capsys, "densify", coarse, "--density", "1", *args, "-o", again)[0] == 0
    a, b = json.loads(dense.read_text()), json.loads(again.read_text())
    assert len(a["vertices"]) == len(b["vertices"])


def test_coarsen_refuses_a_mesh_that_is_not_all_quads(tmp_path, capsys):
    obj = tmp_path / "tri.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nv 3 0.5 0\nf 1 2 3 4\nf 2 5 7 6 3\n")
    out = tmp_path / "c.json"
    code, _, err = run(capsys, "coarsen", obj, "-o", out)
    assert code == 2 and "face 1 has 5 vertices" in err and not out.exists()
    tri = tmp_path / "tri.obj"
    tri.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nf 1 2 3 4\nf 2 5 3\n")
    code, _, err = run(capsys, "coarsen", tri, "-o", out)
    assert code == 2 and "triangle" in err and not out.exists()


def test_apply_with_a_polyedge_site_and_a_lizard_step(tmp_path, capsys):
    out = tmp_path / "t.json"
    code, text, _ = run(capsys, "apply", DATA / "topology0_compas1.json", "--sequence", "S@(5,6,14,13,5)-L[ata]@(0,1)", "-o", out)
    assert code == 0 and "V/E/F" in text and out.exists()
    code, _, err = run(capsys, "apply", DATA / "topology0_compas1.json", "--sequence", "S@(5,9,14)")
    assert code == 1 and "not adjacent" in err
    code, _, err = run(capsys, "apply", DATA / "topology0_compas1.json", "--sequence", "L[atqa]@(0,1)")
    assert code == 2 and "unknown lizard letter 'q'" in err
