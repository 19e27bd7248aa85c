"""``topofind view``: the page of a coarse mesh, a dense mesh or a pattern; bad input writes nothing."""

from __future__ import annotations

import json
import re
from pathlib import Path

from topofind.cli import main
from topofind.dense import densify
from topofind.engine.examples import topology_0
from topofind.formats.dense import write_dense_json

DATA = Path(__file__).parents[1] / "data"
T0 = DATA / "topology0_compas1.json"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def scenes(path):
    html = Path(path).read_text()
    m = re.search(r'<script type="application/json" id="scene-data">(.*?)</script>', html, re.S)
    return json.loads(m.group(1).replace("<\\/", "</"))["scenes"], html


def test_a_coarse_mesh_page_has_every_key_every_rule_and_no_outside_reference(capsys, tmp_path):
    code, out, _ = run(capsys, "view", T0, "-o", tmp_path / "v.html")
    assert code == 0 and "wrote" in out
    (scene,), html = scenes(tmp_path / "v.html")
    assert sorted(scene["keys"]) == list(range(20))
    assert {"A", "G", "J", "K"} <= set(scene["rules"])
    assert not re.search(r'(src|href)\s*=\s*"(https?:)?//', html)  # self-contained


def test_a_sequence_shows_its_result_and_the_new_vertices(capsys, tmp_path):
    code, _, _ = run(capsys, "view", T0, "--sequence", "[K@(9,8)+K@(10,11)]-J@(8,10)", "-o", tmp_path / "v.html")
    assert code == 0
    (first, second), html = scenes(tmp_path / "v.html")
    assert set(second["new"]) == set(second["keys"]) - set(first["keys"]) != set()
    assert "result of [K@(9,8)+K@(10,11)]-J@(8,10)" in html


def test_a_sequence_that_does_not_apply_writes_the_input_with_the_refusal_and_exits_1(capsys, tmp_path):
    code, out, _ = run(capsys, "view", T0, "--sequence", "J@(0,99)", "-o", tmp_path / "v.html")
    assert code == 1 and "refused" in out
    (scene,), html = scenes(tmp_path / "v.html")
    assert 'id="message"' in html and "(0, 99) is not a half-edge" in html and len(scene["keys"]) == 20


def test_bad_input_exits_2_and_writes_nothing(capsys, tmp_path):
    bad_rules = tmp_path / "rules"
    bad_rules.mkdir()
    (bad_rules / "X.rule").write_text("rule X { match { face (a b c); } }\n")
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    cases = [
        [tmp_path / "missing.json"],
        [broken],
        [T0, "--rules-dir", bad_rules],
        [T0, "--sequence", "G@("],
        [T0, "--sequence", "Nope@(0,1)"],
    ]
    for args in cases:
        out = tmp_path / "v.html"
        code, _, err = run(capsys, "view", *args, "-o", out)
        assert code == 2 and err.startswith("topofind view: "), (args, err)
        assert "\n" not in err.strip() or "^" in err, err  # one message (a sequence error points at its column)
        assert not out.exists(), args


def test_a_dense_mesh_page(capsys, tmp_path):
    d = densify(topology_0(), density=3)
    write_dense_json(d, tmp_path / "d.json")
    code, _, _ = run(capsys, "view", tmp_path / "d.json", "-o", tmp_path / "d.html")
    assert code == 0
    (scene,), _ = scenes(tmp_path / "d.html")
    assert scene["kind"] == "dense" and len(scene["faces"]) == d.number_of_faces()
    code, _, err = run(capsys, "view", tmp_path / "d.json", "--sequence", "G@(0,1)", "-o", tmp_path / "e.html")
    assert code == 2 and "coarse mesh" in err and not (tmp_path / "e.html").exists()


def test_view_lifts_the_plan_onto_the_british_museum_roof(capsys, tmp_path):
    code, _, _ = run(capsys, "decompose", "--example", "british-museum", "-o", tmp_path / "bm.json")
    assert code == 0
    code, _, _ = run(capsys, "view", tmp_path / "bm.json", "--example", "british-museum", "-o", tmp_path / "v.html")
    assert code == 0
    (scene,), _ = scenes(tmp_path / "v.html")
    assert min(p[2] for p in scene["xyz"]) > 15.0  # on the roof (about 20 m high), not at z = 0


def test_a_study_designs_pattern_result_page(capsys, tmp_path):
    pattern = {"format": "topofind/pattern-result", "vertices": [[0, 0, 1], [1, 0, 1], [1, 1, 2], [0, 1, 2]],
               "faces": [[0, 1, 2, 3]], "singular": [2], "boundary": [0, 1, 2, 3], "thrust_points": {}}
    (tmp_path / "pattern.json").write_text(json.dumps(pattern))
    assert run(capsys, "view", tmp_path / "pattern.json", "-o", tmp_path / "p.html")[0] == 0
    (scene,), _ = scenes(tmp_path / "p.html")
    assert scene["kind"] == "pattern" and scene["singular"] == [2] and scene["faces"] == [[0, 1, 2, 3]]
    pattern["faces"] = [[0, 1, 2, 9]]
    (tmp_path / "pattern.json").write_text(json.dumps(pattern))
    code, _, err = run(capsys, "view", tmp_path / "pattern.json", "-o", tmp_path / "q.html")
    assert code == 2 and "not a readable pattern result" in err and not (tmp_path / "q.html").exists()
