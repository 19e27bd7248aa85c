"""Pattern files (topofind/pattern JSON, OBJ) and the `topofind pattern` command."""

import json

import numpy as np
import pytest

from topofind.cli import main
from topofind.dense import densify
from topofind.engine.examples import topology_0
from topofind.errors import InputError
from topofind.formats import write_mesh
from topofind.formats.dense import write_dense_json
from topofind.formats.patterns import pattern_from_dict, pattern_to_dict, read_pattern_json, write_pattern
from topofind.patterns import OPERATORS, dual, gyro


@pytest.fixture()
def files(tmp_path):
    coarse = tmp_path / "t0.json"
    write_mesh(topology_0(), coarse)
    dense = tmp_path / "dense.json"
    write_dense_json(densify(topology_0(), density=2), dense)
    return tmp_path, coarse, dense


def test_json_round_trip_and_contract(tmp_path):
    p = gyro(densify(topology_0(), density=2))
    write_pattern(p, tmp_path / "g.json")
    data = json.loads((tmp_path / "g.json").read_text())
    assert data["format"] == "topofind/pattern" and data["version"] == 1 and data["name"] == "gyro"
    assert len(data["vertices"]) == p.number_of_vertices() and all(len(v) == 3 for v in data["vertices"])
    assert [len(f) for f in data["faces"]] == p.degrees().tolist()
    assert data["singular_faces"] == np.flatnonzero(p.face_singular).tolist()
    q = read_pattern_json(tmp_path / "g.json")
    assert q.faces == p.faces and (q.vertices == p.vertices).all()
    assert (q.vertex_singular == p.vertex_singular).all() and (q.face_singular == p.face_singular).all()


def test_obj_groups(tmp_path):
    p = dual(densify(topology_0(), density=2))
    write_pattern(p, tmp_path / "d.obj")
    lines = (tmp_path / "d.obj").read_text().splitlines()
    assert sum(ln.startswith("v ") for ln in lines) == p.number_of_vertices()
    assert sum(ln.startswith("f ") for ln in lines) == p.number_of_faces()
    i = lines.index("g singular")
    assert sum(ln.startswith("f ") for ln in lines[i:]) == p.face_singular.sum() == 8
    with pytest.raises(InputError):
        write_pattern(p, tmp_path / "d.ply")


@pytest.mark.parametrize(
    "patch, message",
    [
        ({"format": "x"}, "not a pattern"),
        ({"version": 3}, "version"),
        ({"faces": [[0, 1]]}, "at least 3"),
        ({"faces": [[0, 1, 7]]}, "outside"),
        ({"singular_faces": [5]}, "singular_faces"),
        ({"vertices": [[0, 0, float("inf")]] * 3}, "NaN or infinite"),
    ],
)
def test_bad_pattern_json(patch, message):
    data = pattern_to_dict(dual(densify(topology_0(), density=1)))
    data.update({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]], "singular_faces": [], "singular_vertices": []})
    data.update(patch)
    with pytest.raises(InputError, match=message):
        pattern_from_dict(data)


def test_cli_pattern(files, capsys):
    tmp, coarse, dense = files
    assert main(["pattern", str(dense), "--op", "dual", "-o", str(tmp / "dual.json"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["singular_faces"] == 8 and summary["face_degrees"]["5"] == 8
    # chain: a pattern file as input, and a comma list
    assert main(["pattern", str(tmp / "dual.json"), "--op", "kis", "-o", str(tmp / "kd.obj")]) == 0
    assert main(["pattern", str(dense), "--op", "dual,kis", "-o", str(tmp / "kd.json"), "--draw", str(tmp / "kd.png")]) == 0
    assert read_pattern_json(tmp / "kd.json").name == "kis(dual)"
    assert (tmp / "kd.png").stat().st_size > 0
    # a coarse mesh as input
    assert main(["pattern", str(coarse), "--op", "ambo", "-o", str(tmp / "a.json")]) == 0
    assert read_pattern_json(tmp / "a.json").number_of_faces() == 12 + 20


@pytest.mark.parametrize("op", sorted(OPERATORS))
def test_cli_every_operator(files, op):
    tmp, _, dense = files
    assert main(["pattern", str(dense), "--op", op, "-o", str(tmp / f"{op}.json")]) == 0


def test_cli_unknown_operator_and_bad_files(files, capsys):
    tmp, coarse, dense = files
    before = sorted(p.name for p in tmp.iterdir())
    assert main(["pattern", str(dense), "--op", "spin", "-o", str(tmp / "x.json"), "--draw", str(tmp / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "unknown operator 'spin'" in err and "dual, join, ambo, kis, needle, gyro" in err
    assert main(["pattern", str(dense), "--op", "dual", "-o", str(tmp / "x.txt")]) == 2
    assert main(["pattern", str(dense), "--op", "dual", "-o", str(tmp / "x.json"), "--draw", str(tmp / "x.gif")]) == 2
    assert main(["pattern", str(tmp / "nothing.json"), "--op", "dual", "-o", str(tmp / "x.json")]) == 2
    assert "no such file" in capsys.readouterr().err
    bad = tmp / "bad.json"
    bad.write_text(json.dumps({"format": "topofind/dense-mesh", "version": 1, "vertices": [[0, 0, 0]], "faces": [[0, 1, 2]]}))
    assert main(["pattern", str(bad), "--op", "dual", "-o", str(tmp / "x.json")]) == 2
    assert sorted(p.name for p in tmp.iterdir()) == sorted(before + ["bad.json"])
