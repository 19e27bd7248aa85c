"""Static soundness checks (grammar/check.py): every check can fail, at the right place."""

from __future__ import annotations

import dataclasses
import textwrap
from pathlib import Path

import pytest

from topofind.grammar import DslSemanticError, check_rule, load_rule_file, parse_rules
from topofind.grammar.ast import FacePattern, NewFace, NewVertex, SourceSpan

UNSOUND = Path(__file__).parents[1] / "data" / "rules" / "unsound"


def rule_text(replace: str, match: str = "face (a b c d);", clauses: str = "") -> str:
    """A rule laid out one item per line: match items from line 3, then clauses, then replace."""
    lines = ['rule X "test rule" {', "    match {"]
    lines += [f"        {m.strip()}" for m in match.strip().splitlines()]
    lines.append("    }")
    lines += [f"    {c.strip()}" for c in clauses.strip().splitlines() if c.strip()]
    lines.append("    replace {")
    lines += [f"        {r.strip()}" for r in replace.strip().splitlines() if r.strip()]
    lines += ["    }", "}"]
    return "\n".join(lines) + "\n"


def refuse(text: str, message: str, line: int | None = None) -> DslSemanticError:
    with pytest.raises(DslSemanticError) as info:
        parse_rules(textwrap.dedent(text), path="x.rule")
    err = info.value
    assert message in err.message, str(err)
    assert str(err) == f"x.rule:{err.line}:{err.column}: {err.message}"
    if line is not None:
        assert err.line == line, str(err)
    return err


K_BODY = """
vertex e on (a, b) = [a:1, b:1];
vertex f on (c, d) = [c:1, d:1];
face (a e f d);
face (e b c f);
"""


def test_the_template_is_sound():
    [rule] = parse_rules(rule_text(K_BODY))
    assert check_rule(rule).summary() == "ab:1 cd:1"


# ---- 1. names -----------------------------------------------------------------------------------


def test_unknown_name_in_face():
    refuse(rule_text("face (a b c z);"), "unknown name 'z'", line=6)


def test_new_vertex_reuses_matched_name():
    refuse(rule_text("vertex c = [a:1, b:1];\nface (a b c d);"), "reuses a matched name", line=6)


def test_duplicate_new_vertex():
    body = "vertex m = [a:1];\nvertex m = [b:1];\nface (a b c d);"
    refuse(rule_text(body), "declared twice", line=7)


def test_weight_on_unknown_name():
    refuse(rule_text("vertex m = [q:1];\nface (a b m d);"), "unknown name 'q' in the weights", line=6)


def test_weight_on_a_later_vertex():
    body = "vertex m = [n:1];\nvertex n = [a:1];\nface (a b m n);"
    refuse(rule_text(body), "'n' is used before it is declared", line=6)


def test_weight_must_be_positive():
    refuse(rule_text("vertex m = [a:0, c:1];\nface (a b m d);"), "must be positive", line=6)


def test_weighted_twice():
    refuse(rule_text("vertex m = [a:1, a:2];\nface (a b m d);"), "weighted twice", line=6)


def test_face_uses_vertex_before_declaration():
    body = "face (a e f d);\nface (e b c f);\nvertex e on (a, b) = [a:1, b:1];\nvertex f on (c, d) = [c:1, d:1];"
    refuse(rule_text(body), "'e' is used before it is declared", line=6)


def test_keyword_as_name():
    refuse(rule_text("face (a b c on);", match="face (a b c on);"), "'on' is a keyword", line=3)


# ---- 2. anchor and kind of rule --------------------------------------------------------------------


def test_first_item_must_be_a_pattern():
    refuse(rule_text("face (a b c d);", match="vertex a : corner;\nface (a b c d);"), "first match item", line=3)


def test_empty_match():
    refuse('rule X "x" { match { } replace { face (a b c d); } }', "match block is empty")


def test_untyped_edge_only_first():
    refuse(rule_text("face (a b c d);", match="face (a b c d);\nedge (a b);"), "may only be the first", line=4)


def test_edge_rule_needs_actions():
    refuse(rule_text("", match="edge (a b);"), "must replace with `collapse strip")


def test_edge_rule_cannot_create_faces():
    refuse(rule_text("collapse strip (a, b);\nface (a b c d);", match="edge (a b);"), "only runs strip actions", line=7)


def test_edge_rule_cannot_match_faces():
    refuse(rule_text("collapse strip (a, b);", match="edge (a b);\nface (a b c d);"), "matches only its edge", line=4)


def test_face_rule_cannot_mix_actions_and_faces():
    refuse(rule_text("split strip (a, b);\n" + K_BODY), "not both", line=6)


def test_face_rule_with_only_actions_is_allowed():
    [rule] = parse_rules(rule_text("split strip (b, c);"))
    assert rule.actions[0].args == ("b", "c")
    assert check_rule(rule).insertions == ()


def test_action_on_a_diagonal():
    refuse(rule_text("split strip (a, c);"), "a-c is not an edge of the match", line=6)


def test_action_on_unbound_name():
    refuse(rule_text("collapse strip (a, q);", match="edge (a b);"), "unknown name 'q'", line=6)


def test_empty_replacement():
    refuse(rule_text(""), "has no faces")


# ---- 3. matched region ------------------------------------------------------------------------------


def test_quad_needs_four_names():
    refuse(rule_text("face (a b c);", match="face (a b c);"), "a quad has 4", line=3)


def test_pseudo_quad_needs_three_names():
    refuse(rule_text("face (a b c d);", match="face (a@ b c d);"), "a pseudo-quad has 3", line=3)


def test_repeated_name_in_face():
    refuse(rule_text("face (a b c d);", match="face (a b a d);"), "appears twice", line=3)


def test_two_poles():
    refuse(rule_text("face (a b c);", match="face (a@ b@ c);"), "at most one pole", line=3)


def test_later_face_must_share_an_edge():
    refuse(rule_text("face (a b c d);", match="face (a b c d);\nface (e f g h);"), "shares no edge", line=4)


def test_later_face_sharing_an_edge_the_same_way():
    # the third face shares b->a reversed with the second, but repeats a->b of the first
    match = "face (a b c d);\nface (b a e f);\nface (a b g h);"
    refuse(rule_text("face (a b c d);", match=match), "traversed by two matched faces", line=5)


def test_matched_faces_pinched():
    match = "face (a b c d);\nface (b a e f);\nface (d c f g);"
    refuse(rule_text("face (a b c d);", match=match), "passes twice through 'f'")


def test_matched_faces_around_a_hole():
    match = "face (a b f e);\nface (b c g f);\nface (c d h g);\nface (d a e h);"
    refuse(rule_text("face (a b c d);", match=match), "more than one loop")


def test_matched_fan_around_an_inner_vertex_is_a_disc():
    match = "face (x a b c);\nface (x c d e);\nface (x e f a);"
    [rule] = parse_rules(rule_text("face (x a b c);\nface (x c d e);\nface (x e f a);", match=match))
    assert check_rule(rule).boundary == ("a", "b", "c", "d", "e", "f")


# ---- 4. `on` vertices ---------------------------------------------------------------------------


def test_on_a_diagonal():
    body = "vertex e on (a, c) = [a:1, c:1];\nface (a b c d);"
    refuse(rule_text(body), "is not a side of the matched region's boundary", line=6)


def test_on_weighted_elsewhere():
    body = "vertex e on (a, b) = [a:1, b:1, c:1];\nface (a e b c d);"
    refuse(rule_text(body), "weighted on a and b only", line=6)


def test_on_weighted_on_one_end_only():
    body = "vertex e on (a, b) = [a:1];\nface (a e b c);"
    refuse(rule_text(body), "weighted on a and b only, and on both", line=6)


def test_on_vertices_at_the_same_place():
    body = "vertex e on (a, b) = [a:1, b:1];\nvertex f on (b, a) = [b:2, a:2];\nface (a e f b c d);"
    refuse(rule_text(body), "at the same place on side a-b", line=7)


def test_on_sides_are_normalised_and_ordered():
    body = """
    vertex f on (b, a) = [a:1, b:2];
    vertex e on (a, b) = [a:2, b:1];
    vertex g on (d, c) = [d:1, c:1];
    face (a e g d);
    face (e f c g);
    face (f b c);
    """
    # not a valid replacement (a triangle), but ordering happens before the faces are checked
    with pytest.raises(DslSemanticError):
        parse_rules(rule_text(body))
    [rule] = parse_rules(rule_text(body), check=False)
    assert [v.on for v in rule.new_vertices] == [("a", "b"), ("a", "b"), ("c", "d")]


# ---- 5. the replacement -----------------------------------------------------------------------------


def test_new_face_pentagon():
    body = "vertex e on (a, b) = [a:1, b:1];\nface (a e b c d);"
    refuse(rule_text(body), "has 5 vertices", line=7)


def test_new_pseudo_quad_with_four_names():
    refuse(rule_text("face (a@ b c d);"), "a pseudo-quad has 3", line=6)


def test_new_pseudo_quad_pole_outside_cycle():
    [rule] = parse_rules(rule_text("face (a@ b c);\nface (a@ c d);"))
    face = rule.new_faces[0]
    bad = dataclasses.replace(rule, new_faces=(dataclasses.replace(face, pole="q"), rule.new_faces[1]))
    with pytest.raises(DslSemanticError, match="the pole 'q' is not a vertex"):
        check_rule(bad)


def test_new_faces_clockwise():
    err = refuse(rule_text("face (a d c b);"), "the new faces are clockwise", line=6)
    assert "runs a -> d" in err.message


def test_new_faces_one_face_reversed():
    body = "vertex e on (a, b) = [a:1, b:1];\nvertex f on (c, d) = [c:1, d:1];\nface (d f e a);\nface (e b c f);"
    refuse(rule_text(body), "used by two new faces", line=9)


def test_new_boundary_misses_an_on_vertex():
    body = "vertex e on (a, b) = [a:1, b:1];\nvertex f = [c:1, d:1];\nface (a e f d);\nface (e b c f);"
    err = refuse(rule_text(body), "runs c -> f, but the matched boundary with its `on` vertices runs c -> d")
    assert err.line == 9


def test_on_vertices_in_the_wrong_order():
    # e is at 1/3 and f at 2/3 of a-b, but the faces run a -> f -> e -> b
    body = """
    vertex e on (a, b) = [a:2, b:1];
    vertex f on (a, b) = [a:1, b:2];
    vertex h on (c, d) = [c:2, d:1];
    vertex g on (c, d) = [c:1, d:2];
    face (a f g d);
    face (f e h g);
    face (e b c h);
    """
    refuse(rule_text(body), "runs a -> f, but the matched boundary with its `on` vertices runs a -> e", line=10)


def test_new_vertex_unused():
    refuse(rule_text("vertex m = [a:1, c:1];\nface (a b c d);"), "used by no face", line=6)


def test_matched_vertex_disappears():
    refuse(rule_text("vertex m = [c:1, d:1];\nface (a b c m);"), "matched vertex 'd' disappears", line=3)


def test_separate_closed_piece():
    body = "vertex p = [a:1];\nvertex q = [b:1];\nvertex r = [c:1];\nvertex s = [d:1];\n"
    body += "face (a b c d);\nface (p q r s);\nface (s r q p);"
    refuse(rule_text(body), "separate pieces")


def test_replacement_with_a_handle():
    # a 3x3 torus of quads minus one face: connected, one boundary loop (a b c d), V - E + F = -1
    names = {(0, 0): "a", (0, 1): "b", (1, 1): "c", (1, 0): "d"}
    vid = lambda i, j: names.get((i % 3, j % 3), f"t{i % 3}{j % 3}")  # noqa: E731
    lines = [f"vertex {vid(i, j)} = [a:1, c:{i + 3 * j}];" for j in range(3) for i in range(3) if (i, j) not in names]
    for i in range(3):
        for j in range(3):
            if (i, j) != (0, 0):
                lines.append(f"face ({vid(i, j)} {vid(i + 1, j)} {vid(i + 1, j + 1)} {vid(i, j + 1)});")
    refuse(rule_text("\n".join(lines)), "V - E + F = -1")


def test_replacement_pinched():
    # two pseudo-quads meeting only at vertex m: the boundary passes twice through m
    body = "vertex m = [a:1, c:1];\nface (m@ a b);\nface (m@ c d);"
    refuse(rule_text(body), "passes twice through")


# ---- 6. vocabulary ----------------------------------------------------------------------------------


def test_unknown_predicate():
    refuse(rule_text("face (a b c d);", clauses="where round(a);"), "unknown predicate 'round'", line=5)


def test_predicate_arity():
    refuse(rule_text("face (a b c d);", clauses="where corner(a, b);"), "corner() takes 1 argument(s), not 2", line=5)


def test_unknown_vertex_type():
    refuse(rule_text("face (a b c d);", match="face (a b c d);\nvertex a : round;"), "unknown vertex type 'round'", line=4)


def test_unknown_edge_type():
    refuse(rule_text("face (a b c d);", match="face (a b c d);\nedge (a b) : sharp;"), "unknown edge type 'sharp'", line=4)


def test_negated_edge_type():
    refuse(rule_text("face (a b c d);", match="face (a b c d);\nedge (a b) : not boundary;"), "write ': interior'", line=4)


def test_truth_value_compared():
    refuse(rule_text("face (a b c d);", clauses="where pole(a) == 1;"), "pole() is a truth value", line=5)


def test_number_used_as_truth_value():
    refuse(rule_text("face (a b c d);", clauses="where valence(a) and pole(b);"), "valence() gives a number", line=5)


def test_condition_on_unknown_name():
    refuse(rule_text("face (a b c d);", clauses="where pole(z);"), "unknown name 'z'", line=5)


def test_condition_on_a_new_vertex():
    refuse(rule_text(K_BODY, clauses="where pole(e);"), "unknown name 'e'", line=5)


def test_edge_type_not_an_edge():
    refuse(rule_text("face (a b c d);", match="face (a b c d);\nedge (a c) : interior;"), "a-c is not an edge", line=4)


def test_type_of_unbound_name():
    refuse(rule_text("face (a b c d);", match="face (a b c d);\nvertex q : corner;"), "unknown name 'q'", line=4)


# ---- application conditions -----------------------------------------------------------------------


def test_forbid_block_with_new_names():
    clauses = "forbid { face (c b x y); where corner(x) or valence(y) >= 5; }\nrequire { vertex a : boundary; }"
    [rule] = parse_rules(rule_text(K_BODY, clauses=clauses))
    assert rule.forbid[0].patterns[0].cycle == ("c", "b", "x", "y")
    assert rule.require[0].patterns[0].kind == "boundary"


def test_block_face_must_share_an_edge():
    refuse(rule_text(K_BODY, clauses="forbid { face (b x y z); }"), "must share an edge", line=5)


def test_block_face_cannot_reuse_a_matched_edge():
    refuse(rule_text(K_BODY, clauses="forbid { face (a b x y); }"), "can never match", line=5)


def test_block_names_stay_in_the_block():
    clauses = "forbid { face (c b x y); }\nwhere corner(x);"
    refuse(rule_text(K_BODY, clauses=clauses), "unknown name 'x' in the rule's condition", line=6)


def test_empty_block():
    refuse(rule_text(K_BODY, clauses="require { }"), "the require block is empty", line=5)


def test_untyped_edge_in_block():
    refuse(rule_text(K_BODY, clauses="require { edge (a b); }"), "not allowed in a require block", line=5)


# ---- header -----------------------------------------------------------------------------------------


def test_description_required():
    refuse('rule X "  " { match { face (a b c d); } replace { face (a b c d); } }', "needs a description")


def test_duplicate_rule_in_one_file():
    one = 'rule X "x" { match { face (a b c d); } replace { face (a b c d); } }\n'
    err = refuse(one + one, "rule 'X' is already defined at x.rule:1:1")
    assert (err.line, err.column) == (2, 1)


def test_check_rule_accepts_unnormalised_sides():
    [rule] = parse_rules(rule_text(K_BODY))
    e = rule.new_vertices[0]
    flipped = dataclasses.replace(rule, new_vertices=(dataclasses.replace(e, on=("b", "a")), rule.new_vertices[1]))
    assert check_rule(flipped).insertions == ((("a", "b"), ("e",)), (("c", "d"), ("f",)))


def test_hand_built_rule_without_positions():
    """The engine team may build rules in code with one dummy span: the checks still work."""
    span = SourceSpan("<code>", 1, 1)
    [template] = parse_rules(rule_text(K_BODY))
    rule = dataclasses.replace(
        template,
        match=(FacePattern(("a", "b", "c", "d"), None, span),),
        new_vertices=(
            NewVertex("e", (("a", 1), ("b", 1)), ("a", "b"), span),
            NewVertex("f", (("c", 1), ("d", 1)), ("c", "d"), span),
        ),
        new_faces=(NewFace(("a", "e", "f", "d"), None, span), NewFace(("e", "b", "c", "f"), None, span)),
        span=span,
    )
    assert check_rule(rule).summary() == "ab:1 cd:1"


# ---- fixture files ----------------------------------------------------------------------------------


def _expectation(path: Path) -> str:
    for line in path.read_text().splitlines():
        if line.startswith("# expect:"):
            return line[len("# expect:"):].strip()
    raise AssertionError(f"{path} has no '# expect:' line")


@pytest.mark.parametrize("path", sorted(UNSOUND.glob("*.rule")), ids=lambda p: p.stem)
def test_unsound_fixture_files(path):
    expect = _expectation(path)
    if expect.startswith("passes"):
        # statically sound, wrong only at run time (see the file): the engine must guard it
        [rule] = load_rule_file(path)
        check_rule(rule)
        return
    where, message = expect.split(" ", 1)
    line, column = (int(x) for x in where.split(":"))
    with pytest.raises(DslSemanticError) as info:
        load_rule_file(path)
    err = info.value
    assert (err.path, err.line, err.column) == (str(path), line, column), str(err)
    assert message in err.message, str(err)


def test_there_are_unsound_fixtures():
    assert len(list(UNSOUND.glob("*.rule"))) >= 3
