"""The built-in rule library (rules/*.rule) against the rule specification it implements.

The tables below are that specification (the authors' paper-era rule geometry, as reconstructed
in the project's reference notes; docs/algorithms.md §1.4 says how to read them): for each rule, the
number of new vertices and faces,
the per-side insertion counts ("Sides: ab:3 bc:2 ..."), the sketch coordinates of the new vertices
("new vertices in creation order: 1=(0.33,0.00), ...") and the face list ("faces: (a,1,8,7) ...",
a 2018 pseudo-quad written [p,p,x,y]). New vertex k of the specification is ``nk`` in the rule files
(PQS keeps the specification's letters d, e, f, g).
"""

from __future__ import annotations

import re
from fractions import Fraction

import pytest

from topofind.grammar import builtin_rules_dir, check_rule, load_library, load_rule_file
from topofind.grammar.ast import FacePattern

LIBRARY = load_library()

UNIT = {"a": (0, 0), "b": (1, 0), "c": (1, 1), "d": (0, 1)}
# I, I2: a patch two units wide, F1 = (b e f a) on the left, F2 = (e b c d) on the right
PATCH = {"a": (0, 0), "b": (1, 0), "c": (2, 0), "d": (2, 1), "e": (1, 1), "f": (0, 1)}
# Im1: F = (a b c d), F1 = (c b e f) on its right, F2 = (d c g h) above
PATCH_M1 = {"a": (0, 0), "b": (1, 0), "e": (2, 0), "f": (2, 1), "c": (1, 1), "d": (0, 1), "g": (1, 2), "h": (0, 2)}
TRIANGLE = {"a": (0, 0), "b": (1, 0), "c": (0.5, 1)}

# name: (new vertices, new faces, pseudo-quads, sides, matched coordinates)
EXPECTED = {
    "A": (1, 2, 0, "", UNIT),
    "B": (3, 3, 0, "bc:1 cd:1", UNIT),
    "C": (7, 6, 0, "ab:1 bc:1 cd:1 da:1", UNIT),
    "D": (12, 9, 0, "ab:3 bc:2 cd:1 da:2", UNIT),
    "E": (8, 6, 0, "ab:2 bc:1 cd:1 da:2", UNIT),
    "F": (8, 6, 0, "ab:3 bc:1 cd:1 da:1", UNIT),
    "G": (5, 5, 2, "ab:1 bc:1 cd:1 da:1", UNIT),
    "Gd": (0, 2, 2, "", UNIT),
    "H": (9, 8, 3, "ab:3 bc:1 cd:2 da:1", UNIT),
    "I": (2, 3, 0, "de:1 ef:1", PATCH),
    "I2": (4, 4, 0, "de:2 ef:2", PATCH),
    "J": (0, 0, 0, "", None),
    "K": (2, 2, 0, "ab:1 cd:1", UNIT),
    "K2": (5, 4, 0, "ab:1 bc:1 cd:1 da:1", UNIT),
    "FP": (13, 12, 4, "ab:2 bc:2 cd:2 da:2", UNIT),
    "PQS": (4, 3, 0, "ab:1 bc:1 ca:1", TRIANGLE),
    "Im1": (2, 4, 0, "fc:1 cg:1", PATCH_M1),
    "S": (0, 0, 0, "", None),
    "Jb": (0, 0, 0, "", None),
    "Open": (4, 4, 0, "", UNIT),
    "Handle": (8, 12, 0, "", None),
}
ACTION_RULES = ("J", "Jb", "S")  # strip-level rules: no faces matched or made

# the specification's "new vertices in creation order"
POSITIONS = {
    "A": "1=(0.50,0.50)",
    "B": "1=(1.00,0.50), 2=(0.50,1.00), 3=(0.50,0.50)",
    "C": "1=(0.00,0.50), 2=(0.50,0.00), 3=(1.00,0.50), 4=(0.50,1.00), 5=(0.40,0.60), 6=(0.60,0.40), 7=(0.50,0.50)",
    "D": "1=(0.33,0.00), 2=(0.50,0.00), 3=(0.67,0.00), 4=(1.00,0.50), 5=(1.00,0.67), 6=(0.50,1.00), 7=(0.00,0.67), "
    "8=(0.00,0.50), 9=(0.38,0.38), 10=(0.50,0.33), 11=(0.62,0.38), 12=(0.50,0.67)",
    "E": "1=(0.33,0.00), 2=(0.67,0.00), 3=(1.00,0.67), 4=(0.67,1.00), 5=(0.00,0.67), 6=(0.00,0.33), 7=(0.33,0.33), 8=(0.67,0.67)",
    "F": "1=(0.33,0.00), 2=(0.50,0.00), 3=(0.67,0.00), 4=(1.00,0.67), 5=(0.50,1.00), 6=(0.00,0.67), 7=(0.50,0.33), 8=(0.50,0.50)",
    "G": "1=(0.67,0.00), 2=(1.00,0.67), 3=(0.67,1.00), 4=(0.00,0.67), 5=(0.60,0.60)",
    "Gd": "",
    "H": "1=(0.33,0.00), 2=(0.50,0.00), 3=(0.67,0.00), 4=(1.00,0.67), 5=(0.67,1.00), 6=(0.33,1.00), 7=(0.00,0.67), "
    "8=(0.40,0.60), 9=(0.60,0.60)",
    "I": "1=(1.50,1.00), 2=(0.50,1.00)",
    "I2": "1=(1.67,1.00), 2=(1.33,1.00), 3=(0.67,1.00), 4=(0.33,1.00)",
    "K": "1=(0.50,0.00), 2=(0.50,1.00)",
    "K2": "1=(0.50,0.00), 2=(1.00,0.50), 3=(0.50,1.00), 4=(0.00,0.50), 5=(0.50,0.50)",
    "Im1": "1=(1.50,1.00), 2=(1.00,1.67)",
}

# docs/algorithms.md's "faces:" lists
FACES = {
    "A": "(a,b,c,1) (a,1,c,d)",
    "B": "(a,b,1,3) (1,c,2,3) (d,a,3,2)",
    "C": "(a,2,6,7) (2,b,3,6) (6,3,c,7) (a,7,5,1) (7,c,4,5) (1,5,4,d)",
    "D": "(a,1,9,8) (1,2,10,9) (2,3,11,10) (3,b,4,11) (8,9,12,7) (9,10,11,12) (11,4,5,12) (7,12,6,d) (12,5,c,6)",
    "E": "(a,1,7,6) (1,2,8,7) (2,b,3,8) (6,7,8,5) (5,8,4,d) (8,3,c,4)",
    "F": "(a,1,8,6) (1,2,7,8) (2,3,8,7) (3,b,4,8) (6,8,5,d) (8,4,c,5)",
    "G": "(a,a,5,4) (a,a,1,5) (1,b,2,5) (4,5,3,d) (5,2,c,3)",
    "Gd": "(a,a,b,c) (a,a,c,d)",
    "H": "(a,1,8,7) (1,2,2,8) (8,2,2,9) (2,2,3,9) (3,b,4,9) (7,8,6,d) (8,9,5,6) (9,4,c,5)",
    "I": "(a,b,2,f) (b,1,e,2) (b,c,d,1)",
    "I2": "(a,b,4,f) (b,e,3,4) (b,1,2,e) (b,c,d,1)",
    "K": "(a,1,2,d) (1,b,c,2)",
    "K2": "(a,1,5,4) (1,b,2,5) (4,5,3,d) (5,2,c,3)",
    "PQS": "(a,d,g,f) (b,e,g,d) (c,f,g,e)",
    "Im1": "(a,c,2,d) (a,b,1,c) (d,2,g,h) (b,e,f,1)",
}

# the matched faces and the anchor of every rule (docs/algorithms.md 0.2 and the brief)
MATCHES = {
    "I": ["(b,e,f,a)", "(e,b,c,d)"],
    "I2": ["(b,e,f,a)", "(e,b,c,d)"],
    "PQS": ["(a,a,b,c)"],
    "Im1": ["(a,b,c,d)", "(c,b,e,f)", "(d,c,g,h)"],
}


def _name(label: str) -> str:
    return f"n{label}" if label.isdigit() else label


def _parse_face(text: str):
    """'(1,2,2,8)' -> (cycle, pole) with the repeated pole collapsed, as a canonical rotation."""
    labels = [_name(x) for x in text.strip("()").split(",")]
    pole = None
    for i in range(len(labels)):
        if labels[i] == labels[(i + 1) % len(labels)]:
            pole = labels[i]
            labels = labels[:i] + labels[i + 1:] if i + 1 < len(labels) else labels[1:]
            break
    return _canon(tuple(labels)), pole


def _canon(cycle):
    i = cycle.index(min(cycle))
    return cycle[i:] + cycle[:i]


def _position(rule, coords):
    pos = {k: (Fraction(x), Fraction(y)) for k, (x, y) in coords.items()}
    for v in rule.new_vertices:
        total = sum(w for _, w in v.weights)
        pos[v.name] = (
            sum(w * pos[n][0] for n, w in v.weights) / total,
            sum(w * pos[n][1] for n, w in v.weights) / total,
        )
    return pos


def _area(cycle, pos):
    return sum(pos[cycle[i]][0] * pos[cycle[(i + 1) % len(cycle)]][1] - pos[cycle[(i + 1) % len(cycle)]][0] * pos[cycle[i]][1] for i in range(len(cycle))) / 2


def test_the_whole_library_loads_and_is_sound():
    assert set(EXPECTED) == set(LIBRARY)
    for rule in LIBRARY.values():
        check_rule(rule)


def test_one_file_per_rule_named_after_it_with_a_sketch():
    for path in sorted(builtin_rules_dir().glob("*.rule")):
        [rule] = load_rule_file(path)
        assert rule.name == path.stem
        text = path.read_text(encoding="utf-8")
        header = text[: text.index("\nrule ")].splitlines()
        assert all(line.startswith("#") for line in header), path
        assert len(header) >= 8, f"{path.name}: a sketch and the parameters are expected"
        assert any(re.search(r"[-|]{3,}", line) for line in header), f"{path.name}: no ASCII sketch"
        assert any("Valences" in line or "Valence" in line or "valence" in line for line in header) or rule.name in ("J", "Jb")


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_descriptions(name):
    desc = LIBRARY[name].description
    assert desc.strip() and len(desc) >= 10 and "\n" not in desc


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_counts_and_sides_match_grammar_md(name):
    n_vertices, n_faces, n_pseudo, sides, _ = EXPECTED[name]
    rule = LIBRARY[name]
    assert len(rule.new_vertices) == n_vertices
    assert len(rule.new_faces) == n_faces
    assert sum(f.pole is not None for f in rule.new_faces) == n_pseudo
    assert check_rule(rule).summary() == sides


@pytest.mark.parametrize("name", sorted(POSITIONS))
def test_positions_match_the_sketches(name):
    rule = LIBRARY[name]
    pos = _position(rule, EXPECTED[name][4])
    listed = re.findall(r"(\d+)=\(([\d.]+),([\d.]+)\)", POSITIONS[name])
    assert [f"n{k}" for k, _, _ in listed] == [v.name for v in rule.new_vertices]
    for k, x, y in listed:
        px, py = pos[f"n{k}"]
        assert abs(float(px) - float(x)) <= 0.006 and abs(float(py) - float(y)) <= 0.006, (name, k, float(px), float(py))


@pytest.mark.parametrize("name", sorted(FACES))
def test_faces_match_grammar_md(name):
    rule = LIBRARY[name]
    expected = sorted(_parse_face(f) for f in FACES[name].split())
    got = sorted((_canon(f.cycle), f.pole) for f in rule.new_faces)
    assert got == expected


@pytest.mark.parametrize("name", sorted(n for n in EXPECTED if n not in ACTION_RULES + ("Handle",)))
def test_every_face_is_counter_clockwise(name):
    rule = LIBRARY[name]
    pos = _position(rule, EXPECTED[name][4])
    for face in rule.match:
        if isinstance(face, FacePattern):
            assert _area(face.cycle, pos) > 0, (name, face.cycle)
    for face in rule.new_faces:
        assert _area(face.cycle, pos) > 0, (name, face.cycle)
    # the new faces cover the matched region exactly (an opening leaves its hole uncovered)
    matched = sum(_area(f.cycle, pos) for f in rule.match if isinstance(f, FacePattern))
    if rule.changes is None:
        assert sum(_area(f.cycle, pos) for f in rule.new_faces) == matched
    else:
        assert 0 < sum(_area(f.cycle, pos) for f in rule.new_faces) < matched


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_matches_and_anchors(name):
    rule = LIBRARY[name]
    if name in ("J", "Jb"):
        action = {"J": "collapse_strip", "Jb": "collapse_strip_keeping"}[name]
        assert rule.anchor == ("a", "b") and [a.name for a in rule.actions] == [action]
        return
    if name == "S":
        assert rule.anchor == ("p",) and [a.name for a in rule.actions] == ["add_strip"]
        return
    if name == "Handle":
        assert [(f.cycle, f.pole) for f in rule.match] == [(("a", "b", "c", "d"), None), (("b", "e", "f", "c"), None)]
        assert rule.anchor == ("a", "b") and rule.changes.genus == 1 and rule.changes.euler == -2
        return
    expected = [_parse_face(f) for f in MATCHES.get(name, ["(a,b,c,d)"])]
    got = [(f.cycle, f.pole) for f in rule.match if isinstance(f, FacePattern)]
    assert [(_canon(c), p) for c, p in got] == expected
    anchor = {"I": ("b", "e"), "I2": ("b", "e")}.get(name, ("a", "b"))
    assert rule.anchor == anchor


def test_on_vertices_lie_on_their_sides():
    for name, (_, _, _, _, coords) in EXPECTED.items():
        rule = LIBRARY[name]
        if coords is None:
            continue
        pos = _position(rule, coords)
        for v in rule.new_vertices:
            if v.on is None:
                continue
            (ux, uy), (wx, wy), (px, py) = pos[v.on[0]], pos[v.on[1]], pos[v.name]
            assert (wx - ux) * (py - uy) == (wy - uy) * (px - ux), (name, v.name)  # collinear


def test_poles():
    assert {f.pole for f in LIBRARY["G"].new_faces if f.pole} == {"a"}
    assert {f.pole for f in LIBRARY["Gd"].new_faces} == {"a"}
    assert {f.pole for f in LIBRARY["H"].new_faces if f.pole} == {"n2"}
    assert {f.pole for f in LIBRARY["FP"].new_faces if f.pole} == {"n13"}
    assert all(f.pole is None for f in LIBRARY["PQS"].new_faces)
