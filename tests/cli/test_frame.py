"""Frame model JSON (reader errors, writer round trip) and the ``topofind frame`` command."""

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

from topofind import cli
from topofind.analysis.frame import MechanismError, analyse
from topofind.analysis.model_io import frame_model_to_dict, parse_frame_model, read_frame_model, write_frame_model
from topofind.errors import InputError
from topofind.examples.domes import shallow_dome_grid

DATA = Path(__file__).parents[1] / "data" / "frames"

GOOD = {
    "nodes": [[0, 0, 0], [2, 0, 0], [4, 0, 1]],
    "elements": [[0, 1], [1, 2]],
    "section": {"D": 0.1, "t": 0.005},
    "material": {"E": 2.1e11, "G": 8.077e10, "rho": 7850, "fy": 3.55e8},
    "supports": [[0, 1, 1, 1, 1, 1, 1]],
    "loads": [[2, 0, 0, -1000, 0, 0, 0]],
}


def _run(argv, capsys):
    if "frame" not in cli.COMMAND_MODULES:  # pragma: no cover - until the command is registered
        pytest.skip("frame is not in topofind.cli.COMMAND_MODULES")
    code = cli.main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_dome30_file_reproduces_oracle(capsys):
    m = read_frame_model(DATA / "dome30.json")
    assert (m.n_nodes, m.n_elements) == (961, 1860)
    code, out, err = _run(["frame", str(DATA / "dome30.json"), "--json"], capsys)
    assert code == 0, err
    res = json.loads(out)
    assert set(res) >= {"displacements", "max_displacement", "buckling_factor", "mass"}
    assert len(res["displacements"]) == 961 and len(res["displacements"][0]) == 6
    assert res["displacements"][15 * 31 + 15][2] * 1e3 == pytest.approx(-3.750985366247, rel=1e-9)
    assert res["buckling_factor"] == pytest.approx(26.0367094, rel=1e-6)
    assert res["mass"] == pytest.approx(7850 * np.pi / 4 * (0.3**2 - 0.28**2) * m.lengths.sum(), rel=1e-12)
    assert m.lengths.sum() > 1860
    code, out, err = _run(["frame", str(DATA / "dome30.json")], capsys)
    assert code == 0 and "buckling factor 26.03" in out and "kg" in out


def test_shipped_dome30_is_the_generated_model():
    assert read_frame_model(DATA / "dome30.json").nodes.tolist() == shallow_dome_grid(30).nodes.tolist()


def test_round_trip(tmp_path):
    m = parse_frame_model(GOOD)
    write_frame_model(m, tmp_path / "m.json")
    m2 = read_frame_model(tmp_path / "m.json")
    assert frame_model_to_dict(m2) == frame_model_to_dict(m)
    assert np.array_equal(analyse(m2).displacements, analyse(m).displacements)


def test_material_defaults_to_s355_and_rows_merge():
    d = copy.deepcopy(GOOD)
    del d["material"]
    d["loads"].append([2, 0, 0, -500, 0, 0, 0])
    d["supports"].append([1, 0, 0, 1, 0, 0, 0])
    m = parse_frame_model(d)
    assert m.material.E == 210e9 and m.material.fy == 355e6
    assert m.loads[2, 2] == -1500 and m.supports[1].tolist() == [False, False, True, False, False, False]


def _bad(mutate):
    d = copy.deepcopy(GOOD)
    mutate(d)
    return d


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.update(colour="red"), "unknown key 'colour'"),
    (lambda d: d["section"].update(d=0.2), "unknown key 'section.d'"),
    (lambda d: d["material"].update(nu=0.3), "unknown key 'material.nu'"),
    (lambda d: d.pop("section"), "missing key 'section'"),
    (lambda d: d["material"].pop("fy"), "missing key 'material.fy'"),
    (lambda d: d["section"].update(D="big"), "section.D: expected a number"),
    (lambda d: d["section"].update(t=0.2), "t = 0.2 m must be in (0, D/2]"),
    (lambda d: d["material"].update(E=-1), "material.E"),
    (lambda d: d.update(nodes={"a": 1}), "nodes: expected a list"),
    (lambda d: d["nodes"].__setitem__(1, [2, 0]), "nodes[1]: expected a list of 3 values"),
    (lambda d: d["nodes"].__setitem__(1, [2, "0", 0]), "nodes[1][1]: expected a number"),
    (lambda d: d["nodes"].__setitem__(1, [2, True, 0]), "nodes[1][1]: expected a number"),
    (lambda d: d["elements"].__setitem__(1, [1, 7]), "elements[1]: unknown node 7 (there are 3 nodes)"),
    (lambda d: d["elements"].__setitem__(1, [1, 1.5]), "elements[1][1]: expected an integer index"),
    (lambda d: d["elements"].__setitem__(1, [1, 1]), "elements[1]: zero length"),
    (lambda d: d.update(elements=[]), "elements: expected at least one element"),
    (lambda d: d["supports"].__setitem__(0, [0, 1, 1, 2, 1, 1, 1]), "supports[0][3]: expected 0 or 1"),
    (lambda d: d["supports"].__setitem__(0, [9, 1, 1, 1, 1, 1, 1]), "supports[0]: unknown node 9"),
    (lambda d: d["loads"].__setitem__(0, [-1, 0, 0, 1, 0, 0, 0]), "loads[0]: unknown node -1"),
    (lambda d: d["loads"].__setitem__(0, [2, 0, 0, None, 0, 0, 0]), "loads[0][3]: expected a number"),
])
def test_bad_input_names_the_key(mutate, message):
    with pytest.raises(InputError) as exc:
        parse_frame_model(_bad(mutate), "m.json")
    assert message in str(exc.value) and str(exc.value).startswith("m.json: ")


def test_cli_bad_input_exit_2(tmp_path, capsys):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(_bad(lambda d: d["elements"].append([0, 5]))))
    code, out, err = _run(["frame", str(p)], capsys)
    assert code == 2 and "elements[2]: unknown node 5" in err and out == ""
    p.write_text("{not json")
    code, out, err = _run(["frame", str(p)], capsys)
    assert code == 2 and "not valid JSON: line 1" in err
    code, out, err = _run(["frame", str(tmp_path / "missing.json")], capsys)
    assert code == 2 and "missing.json: no such file" in err


MECHANISMS = {
    "unsupported": dict(supports=[]),
    "free twist": dict(supports=[[0, 1, 1, 1, 0, 0, 0], [2, 1, 1, 1, 0, 0, 0]],
                       nodes=[[0, 0, 0], [2, 0, 0], [4, 0, 0]]),
    "node without element": dict(nodes=[[0, 0, 0], [2, 0, 0], [4, 0, 1], [9, 9, 9]]),
}


@pytest.mark.parametrize("name", sorted(MECHANISMS))
def test_mechanism_is_a_clear_error(name, tmp_path, capsys):
    d = copy.deepcopy(GOOD)
    d.update(MECHANISMS[name])
    with pytest.raises(MechanismError, match="mechanism"):
        analyse(parse_frame_model(d))
    p = tmp_path / "mech.json"
    p.write_text(json.dumps(d))
    code, out, err = _run(["frame", str(p), "--json"], capsys)
    assert code == 4 and "mechanism" in err and out == "" and "nan" not in err.lower()


def test_mechanism_names_the_dof():
    d = copy.deepcopy(GOOD)
    d.update(MECHANISMS["free twist"])
    with pytest.raises(MechanismError, match=r"node 1 rx"):
        analyse(parse_frame_model(d))


def test_tension_only_has_no_buckling_factor(tmp_path, capsys):
    d = copy.deepcopy(GOOD)
    d["nodes"] = [[0, 0, 0], [2, 0, 0], [4, 0, 0]]
    d["supports"] = [[0, 1, 1, 1, 1, 1, 1], [2, 0, 1, 1, 0, 0, 0]]
    d["loads"] = [[2, 1000, 0, 0, 0, 0, 0]]
    p = tmp_path / "t.json"
    p.write_text(json.dumps(d))
    code, out, err = _run(["frame", str(p), "--json"], capsys)
    res = json.loads(out)
    assert code == 0 and res["buckling_factor"] is None
    assert res["max_displacement"] == pytest.approx(1000 * 4 / (2.1e11 * parse_frame_model(d).section.A))
    assert analyse(parse_frame_model(d)).buckling_factor == math.inf
