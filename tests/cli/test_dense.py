"""Dense mesh files (topofind/dense-mesh JSON, OBJ) and the `topofind densify` command."""

import json
from pathlib import Path

import pytest

from topofind.cli import main
from topofind.dense import densify
from topofind.engine.examples import topology_0
from topofind.errors import InputError
from topofind.formats import read_mesh, write_mesh
from topofind.formats.dense import dense_from_dict, dense_to_dict, read_dense_json, write_dense, write_dense_json

DATA = Path(__file__).parents[1] / "data"


@pytest.fixture()
def pole_dense():
    return densify(read_mesh(DATA / "topology0_poles_compas1.json"), density=2, overrides={3: 4})


def test_json_contract_and_round_trip(tmp_path, pole_dense):
    d = pole_dense
    path = tmp_path / "d.json"
    write_dense_json(d, path)
    data = json.loads(path.read_text())
    assert data["format"] == "topofind/dense-mesh" and data["version"] == 1
    # the contract: vertices as [x, y, z], faces as index lists into them
    assert len(data["vertices"]) == d.number_of_vertices() and all(len(p) == 3 for p in data["vertices"])
    assert len(data["faces"]) == d.number_of_faces()
    assert {len(f) for f in data["faces"]} == {3, 4}
    assert max(max(f) for f in data["faces"]) < len(data["vertices"])
    e = read_dense_json(path)
    assert (e.vertices == d.vertices).all()
    assert (e.quads == d.quads).all() and (e.triangles == d.triangles).all()
    assert (e.face_coarse == d.face_coarse).all() and (e.face_strips == d.face_strips).all()
    assert (e.boundary == d.boundary).all() and (e.fixed == d.fixed).all()
    assert (e.poles == d.poles).all() and (e.triangle_pole == d.triangle_pole).all()
    assert e.coarse_vertex_map == d.coarse_vertex_map and e.densities == d.densities
    assert e.coarse_edge_map.keys() == d.coarse_edge_map.keys()
    assert all((e.coarse_edge_map[k] == d.coarse_edge_map[k]).all() for k in d.coarse_edge_map)


def test_minimal_json_is_read_and_faces_are_reordered():
    data = {
        "format": "topofind/dense-mesh", "version": 1,
        "vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]],
        "faces": [[1, 4, 2], [0, 1, 2, 3]],
        "face_coarse": [7, 8],
    }
    d = dense_from_dict(data)
    assert d.quads.tolist() == [[0, 1, 2, 3]] and d.triangles.tolist() == [[1, 4, 2]]
    assert d.face_coarse.tolist() == [8, 7]
    assert d.boundary.all()


@pytest.mark.parametrize(
    "patch, message",
    [
        ({"format": "topofind/coarse-mesh"}, "not a dense mesh"),
        ({"version": 2}, "version"),
        ({"vertices": [[0, 0]]}, r"\[x, y, z\]"),
        ({"vertices": [[0, 0, float("nan")]] * 4}, "NaN"),
        ({"faces": [[0, 1, 2, 3, 0]]}, "3 or 4"),
        ({"faces": [[0, 1, 9]]}, "outside"),
        ({"faces": [[0, 1, 1]]}, "repeats"),
        ({"face_coarse": [1, 2, 3]}, "entries for 1 faces"),
    ],
)
def test_bad_json(patch, message):
    data = {"format": "topofind/dense-mesh", "version": 1, "vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], "faces": [[0, 1, 2, 3]]}
    data.update(patch)
    with pytest.raises(InputError, match=message):
        dense_from_dict(data, source="x.json")


def test_obj_and_extension(tmp_path, pole_dense):
    write_dense(pole_dense, tmp_path / "d.obj")
    lines = (tmp_path / "d.obj").read_text().splitlines()
    assert sum(ln.startswith("v ") for ln in lines) == pole_dense.number_of_vertices()
    faces = [ln.split()[1:] for ln in lines if ln.startswith("f ")]
    assert len(faces) == pole_dense.number_of_faces()
    assert min(int(i) for f in faces for i in f) == 1
    with pytest.raises(InputError, match=".json"):
        write_dense(pole_dense, tmp_path / "d.txt")
    assert not (tmp_path / "d.txt").exists()


def test_dict_is_json_serialisable(pole_dense):
    json.dumps(dense_to_dict(pole_dense), allow_nan=False)


# ------------------------------------------------------------------------------------ CLI


def test_cli_densify(tmp_path, capsys):
    coarse = tmp_path / "t0.json"
    write_mesh(topology_0(), coarse)
    out = tmp_path / "dense.json"
    # strip 1 is the bottom outer strip (faces 0, 1, 2); the other strips as the authors had them
    args = ["densify", str(coarse), "-s", "0=2", "-s", "1=10", "-s", "2=7", "-s", "3=2", "-s", "4=8",
            "-s", "5=4", "-s", "6=8", "-s", "7=7", "-s", "15-19=3", "-o", str(out), "--json"]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert (summary["vertices"], summary["edges"], summary["faces"]) == (342, 637, 295)
    assert read_dense_json(out).number_of_faces() == 295
    assert main(["densify", str(coarse), "-t", "0.5", "-o", str(tmp_path / "d.obj"), "--draw", str(tmp_path / "d.png")]) == 0
    assert (tmp_path / "d.obj").stat().st_size > 0 and (tmp_path / "d.png").stat().st_size > 0
    assert main(["densify", str(coarse), "--faces", "1200", "-o", str(out)]) == 0
    assert read_dense_json(out).number_of_faces() == 1200


@pytest.mark.parametrize(
    "extra, message",
    [
        (["-n", "0"], "at least 1"),
        (["-t", "-1"], "positive"),
        (["-t", "0"], "positive"),
        (["-n", "3", "-s", "x"], "K=N"),
        (["-n", "3", "-s", "2=a"], "whole number"),
        (["-n", "3", "-s", "42=3"], "no such strip"),
        (["-n", "5000"], "maximum"),
        ([], "give --target-length"),
    ],
)
def test_cli_densify_bad_input(tmp_path, capsys, extra, message):
    coarse = tmp_path / "t0.json"
    write_mesh(topology_0(), coarse)
    out, png = tmp_path / "dense.json", tmp_path / "d.png"
    assert main(["densify", str(coarse), *extra, "-o", str(out), "--draw", str(png)]) == 2
    assert message in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t0.json"]


def test_cli_densify_bad_files(tmp_path, capsys):
    coarse = tmp_path / "t0.json"
    write_mesh(topology_0(), coarse)
    assert main(["densify", str(coarse), "-n", "2", "-o", str(tmp_path / "d.txt")]) == 2
    assert main(["densify", str(coarse), "-n", "2", "-o", str(tmp_path / "d.json"), "--draw", str(tmp_path / "d.jpg")]) == 2
    assert main(["densify", str(tmp_path / "missing.json"), "-n", "2", "-o", str(tmp_path / "d.json")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t0.json"]
    with pytest.raises(SystemExit) as exc:
        main(["densify", str(coarse), "-n", "2", "-t", "1", "-o", str(tmp_path / "d.json")])
    assert exc.value.code == 2
