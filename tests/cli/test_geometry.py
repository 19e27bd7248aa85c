"""`topofind decompose`: the British Museum end to end, and refusals that write nothing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from topofind.cli import main

DATA = Path(__file__).parents[1] / "data" / "domains"


def test_british_museum_end_to_end(tmp_path, capsys):
    out, fig = tmp_path / "bm.json", tmp_path / "fig3.png"
    assert main(["decompose", "--example", "british-museum", "--draw", str(fig), "-o", str(out)]) == 0
    assert fig.stat().st_size > 20000 and fig.read_bytes()[:4] == b"\x89PNG"
    data = json.loads(out.read_text())
    assert data["format"] == "topofind/coarse-mesh"
    v = next(iter(data["vertices"].values()))
    assert len(v["surface_xyz"]) == 3 and "edge_polylines" in data["attributes"]
    capsys.readouterr()
    assert main(["info", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert (info["vertices"], info["edges"], info["faces"], info["euler"], info["boundaries"]) == (20, 32, 12, 0, 2)
    assert info["singularities"] == {"interior": {"5": 4}, "boundary": {"2": 4}}
    assert info["strips"] == 9 and info["valid"]


def test_domain_file_svg_and_json_summary(tmp_path, capsys):
    fig = tmp_path / "l.svg"
    assert main(["decompose", str(DATA / "l_shape.json"), "--draw", str(fig), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["faces"] == 9 and summary["euler"] == 1
    assert fig.read_text().lstrip().startswith("<?xml")


def test_nurbs_surface_alone_gives_its_parameter_domain(tmp_path, capsys):
    srf = tmp_path / "s.json"
    srf.write_text(json.dumps({
        "type": "nurbs", "degree_u": 1, "degree_v": 1, "knots_u": [0, 0, 2, 2], "knots_v": [0, 0, 1, 1],
        "control_points": [[[0, 0, 0], [0, 1, 1]], [[2, 0, 1], [2, 1, 0]]],
    }))
    out = tmp_path / "m.json"
    assert main(["decompose", "--surface", str(srf), "-o", str(out)]) == 0
    assert json.loads(out.read_text())["vertices"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--example", "british-museum", "--spacing", "0"], "spacing: must be a positive"),
        (["--example", "british-museum", "--spacing", "-2"], "spacing: must be a positive"),
        (["--example", "british-museum", "--spacing", "1e-6"], "too small"),
        (["--example", "british-museum", "--spacing", "abc"], "expected a number"),
        (["MISSING.json"], "no such file"),
        (["BAD"], "outer loop: self-intersecting"),
        (["--example", "british-museum", "--surface", "SURF"], "evaluation fails at vertex"),
        ([], "give a DOMAIN file"),
    ],
)
def test_refusals_write_nothing(tmp_path, capsys, args, message):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"outer": [[0, 0], [1, 1], [1, 0], [0, 1]]}))
    surf = tmp_path / "surf.json"
    surf.write_text(json.dumps({"type": "height-grid", "x": [0, 1], "y": [0, 1], "z": [[0, 0], [0, 0]]}))
    args = [str(bad) if a == "BAD" else str(surf) if a == "SURF" else str(tmp_path / a) if a.endswith(".json") else a for a in args]
    out, fig = tmp_path / "out.json", tmp_path / "out.png"
    try:
        rc = main(["decompose", *args, "-o", str(out), "--draw", str(fig)])
    except SystemExit as exc:  # argparse
        rc = exc.code
    assert rc != 0
    assert message in capsys.readouterr().err
    assert not out.exists() and not fig.exists()


def test_unreadable_3dm(tmp_path, capsys):
    p = tmp_path / "broken.3dm"
    p.write_bytes(b"not a rhino file")
    rc = main(["decompose", str(p), "-o", str(tmp_path / "o.json")])
    assert rc != 0 and ".3dm" in capsys.readouterr().err
    assert not (tmp_path / "o.json").exists()
