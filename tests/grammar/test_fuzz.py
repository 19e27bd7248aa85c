"""Fuzzing the rule language: nothing but a `DslError` may ever escape, and printing round-trips.

* strings of the grammar itself (hypothesis ``from_lark``), raw and with spaced-out tokens;
* random text, random token soup, random bytes, and random edits of the library's files;
* random rule ASTs: ``format -> parse`` is the identity (up to positions), and `check_rule`
  only ever raises `DslSemanticError`;
* random mutations of the library's rules: `check_rule` never crashes.
"""

from __future__ import annotations

import dataclasses

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.lark import from_lark

from topofind.grammar import DslError, DslSemanticError, builtin_rules_dir, check_rule, load_library, parse_rules
from topofind.grammar.ast import (
    EDGE_TYPES,
    PREDICATES,
    VERTEX_TYPES,
    Action,
    And,
    Block,
    Call,
    Compare,
    EdgePattern,
    EdgeType,
    FacePattern,
    NewFace,
    NewVertex,
    Not,
    Or,
    Rule,
    VertexType,
)
from topofind.grammar.check import KEYWORDS, normalise_rule
from topofind.grammar.parser import get_parser, grammar_parser
from topofind.grammar.printer import NO_SPAN, format_rules, without_spans

_HEALTH = [HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large]
FUZZ = settings(max_examples=200, deadline=None, suppress_health_check=_HEALTH)
# from_lark spends ~0.1 s drawing one string of this grammar (hypothesis makes ~1000 choices per
# string): fewer examples keep the suite fast. HYPOTHESIS_PROFILE=dev does not change these.
FUZZ_LARK = settings(max_examples=30, deadline=None, suppress_health_check=_HEALTH)
FUZZ_AST = settings(max_examples=50, deadline=None, suppress_health_check=_HEALTH)
LIBRARY_TEXTS = [p.read_text(encoding="utf-8") for p in sorted(builtin_rules_dir().glob("*.rule"))]
LIBRARY_RULES = list(load_library().values())


def parse_or_dsl_error(text, check=True):
    """Parse; a DslError is a fine outcome, anything else propagates and fails the test."""
    try:
        return parse_rules(text, path="fuzz.rule", check=check)
    except DslError as err:
        assert str(err).startswith(f"fuzz.rule:{err.line}:{err.column}: ")
        assert err.line >= 1 and err.column >= 1
        return None


# ---- strings of the grammar ----------------------------------------------------------------------


def _spaced_terminals():
    """Explicit strategies that end every word with a space, so that generated tokens stay apart."""
    parser = get_parser()
    explicit = {}
    for term in parser.terminals:
        pattern = term.pattern
        if pattern.type == "str" and pattern.value.isalpha():
            explicit[term.name] = st.just(pattern.value + " ")
    explicit["NAME"] = st.sampled_from(["a", "b", "c", "d", "e", "f", "x", "n1", "_p", "on", "pole", "valence"]).map(lambda s: s + " ")
    explicit["INT"] = st.integers(0, 12).map(lambda n: f"{n} ")
    explicit["NUMBER"] = st.sampled_from(["1", "2", "2/3", "0.5", "0", "3/0", ".25"]).map(lambda s: s + " ")
    explicit["DESCRIPTION"] = st.sampled_from(['"d"', '""', '"a rule"']).map(lambda s: s + " ")
    explicit["COMMENT"] = st.just("# comment\n")
    explicit["WS"] = st.sampled_from([" ", "\n"])
    explicit["CMP_OP"] = st.sampled_from(["==", "!=", "<", "<=", ">", ">="]).map(lambda s: s + " ")
    return explicit


# Drawing terminals through from_regex is what makes from_lark slow; cheap pools of values (odd
# ones included) keep the examples coming without changing the grammar's structure.
RAW_TERMINALS = {
    "NAME": st.sampled_from(["a", "b", "c", "d", "x", "_p", "face", "not", "rule", "n1", "Z"]),
    "INT": st.sampled_from(["0", "4", "10"]),
    "NUMBER": st.sampled_from(["1", "2/3", "0.5", ".5", "0", "1/0"]),
    "DESCRIPTION": st.sampled_from(['"d"', '""', '"  "', '"a # b"']),
    "COMMENT": st.sampled_from(["#", "# c"]),
    "WS": st.sampled_from([" ", "\n", "\t", "\r\n"]),
    "CMP_OP": st.sampled_from(["==", "!=", "<", "<=", ">", ">="]),
}


@FUZZ_LARK
@given(from_lark(grammar_parser(), explicit=RAW_TERMINALS))
def test_grammar_strings_only_raise_dsl_errors(text):
    parse_or_dsl_error(text)


@FUZZ_LARK
@given(from_lark(grammar_parser(), explicit=_spaced_terminals()))
def test_spaced_grammar_strings_parse_and_round_trip(text):
    rules = parse_or_dsl_error(text, check=False)
    if rules is None:
        return
    again = parse_rules(format_rules(rules), check=False) if rules else []
    assert without_spans(again) == without_spans(rules)
    for rule in rules:
        try:
            check_rule(rule)
        except DslSemanticError:
            pass


# ---- random input ----------------------------------------------------------------------------------

TOKENS = (
    "rule match where forbid require replace face edge vertex on not and or collapse split strip "
    "{ } ( ) [ ] ; : , @ = == != < <= > >= # a b c d e x K J 1 2 2/3 0.5 \"desc\" \" \n pole valence boundary"
).split(" ")


@FUZZ
@given(st.text())
def test_random_text_only_raises_dsl_errors(text):
    parse_or_dsl_error(text)


@FUZZ
@given(st.lists(st.sampled_from(TOKENS), max_size=60).map(" ".join))
def test_token_soup_only_raises_dsl_errors(text):
    parse_or_dsl_error(text)


@FUZZ
@given(st.binary())
def test_random_bytes_only_raise_dsl_errors(data):
    parse_or_dsl_error(data)


@FUZZ
@given(
    st.sampled_from(LIBRARY_TEXTS),
    st.lists(st.tuples(st.floats(0, 1), st.integers(0, 12), st.sampled_from(TOKENS + [""])), min_size=1, max_size=4),
)
def test_edited_library_files_only_raise_dsl_errors(text, edits):
    for where, length, insert in edits:
        i = int(where * len(text))
        text = text[:i] + insert + text[i + length:]
    parse_or_dsl_error(text)


# ---- random ASTs ---------------------------------------------------------------------------------

NAMES = ["a", "b", "c", "d", "e", "f", "x", "y", "n1", "n2", "_p"]
KINDS = list(VERTEX_TYPES) + ["round", "sharp"]
names = st.sampled_from(NAMES)
assert not KEYWORDS & set(NAMES + KINDS)


@st.composite
def cycles(draw):
    cycle = tuple(draw(st.lists(names, min_size=1, max_size=5)))
    pole = draw(st.none() | st.sampled_from(cycle)) if len(set(cycle)) == len(cycle) else None
    return cycle, pole


def calls():
    return st.builds(
        lambda name, args: Call(name, tuple(args), NO_SPAN),
        st.sampled_from(list(PREDICATES) + ["unknown"]),
        st.lists(names, max_size=4),
    )


def conditions():
    leaf = calls() | st.builds(
        lambda c, op, n: Compare(op, c, n, NO_SPAN), calls(), st.sampled_from(["==", "!=", "<", "<=", ">", ">="]), st.integers(0, 99)
    )
    return st.recursive(
        leaf,
        lambda inner: st.builds(lambda e: Not(e, NO_SPAN), inner)
        | st.builds(lambda l, r: And(l, r, NO_SPAN), inner, inner)
        | st.builds(lambda l, r: Or(l, r, NO_SPAN), inner, inner),
        max_leaves=6,
    )


CONDITIONS = conditions()
face_patterns = cycles().map(lambda cp: FacePattern(cp[0], cp[1], NO_SPAN))
edge_patterns = st.builds(lambda u, v: EdgePattern(u, v, NO_SPAN), names, names)
edge_types = st.builds(lambda u, v, k: EdgeType(u, v, k, NO_SPAN), names, names, st.sampled_from(list(EDGE_TYPES) + ["sharp"]))
vertex_types = st.builds(lambda n, k, neg: VertexType(n, k, neg, NO_SPAN), names, st.sampled_from(KINDS), st.booleans())
weights = st.lists(
    st.tuples(names, st.fractions(min_value=0, max_value=5, max_denominator=6)), min_size=1, max_size=4
).map(tuple)
new_vertices = st.builds(
    lambda n, w, on: NewVertex(n, w, on, NO_SPAN), names, weights, st.none() | st.tuples(names, names)
)
new_faces = cycles().map(lambda cp: NewFace(cp[0], cp[1], NO_SPAN))
actions = st.builds(lambda n, u, v: Action(n, (u, v), NO_SPAN), st.sampled_from(["collapse_strip", "split_strip"]), names, names)
blocks = st.builds(
    lambda p, w: Block(tuple(p), w, NO_SPAN),
    st.lists(face_patterns | edge_types | vertex_types, max_size=3),
    st.none() | CONDITIONS,
)
descriptions = st.text(
    st.characters(blacklist_categories=("Cc", "Cs"), blacklist_characters='"\n'), max_size=20
)


@st.composite
def rules(draw):
    first = draw(face_patterns | edge_patterns)
    rest = draw(st.lists(face_patterns | edge_types | vertex_types | edge_patterns, max_size=3))
    return Rule(
        name=draw(st.sampled_from(["K", "Gd", "I2", "x_1", "Z9"])),
        description=draw(descriptions),
        match=(first, *rest),
        where=draw(st.none() | CONDITIONS),
        forbid=tuple(draw(st.lists(blocks, max_size=2))),
        require=tuple(draw(st.lists(blocks, max_size=2))),
        new_vertices=tuple(draw(st.lists(new_vertices, max_size=4))),
        new_faces=tuple(draw(st.lists(new_faces, max_size=4))),
        actions=tuple(draw(st.lists(actions, max_size=2))),
        span=NO_SPAN,
    )


@FUZZ_AST
@given(st.lists(rules(), max_size=3))
def test_print_then_parse_is_the_identity(generated):
    text = format_rules(generated)
    parsed = parse_rules(text, check=False)
    assert without_spans(parsed) == without_spans([normalise_rule(r) for r in generated])


@FUZZ_AST
@given(rules())
def test_check_rule_only_raises_semantic_errors(rule):
    try:
        check_rule(rule)
    except DslSemanticError:
        pass


# ---- mutated library rules -----------------------------------------------------------------------


def _mutate(rule: Rule, data) -> Rule:
    kind = data.draw(st.sampled_from(["reverse", "drop", "rename", "weight", "flip_on", "pole", "swap_match"]))
    faces, vertices = list(rule.new_faces), list(rule.new_vertices)
    if kind == "reverse" and faces:
        i = data.draw(st.integers(0, len(faces) - 1))
        faces[i] = dataclasses.replace(faces[i], cycle=tuple(reversed(faces[i].cycle)))
    elif kind == "drop" and faces:
        faces.pop(data.draw(st.integers(0, len(faces) - 1)))
    elif kind == "rename" and faces:
        i = data.draw(st.integers(0, len(faces) - 1))
        j = data.draw(st.integers(0, len(faces[i].cycle) - 1))
        cycle = list(faces[i].cycle)
        cycle[j] = data.draw(names)
        pole = faces[i].pole if faces[i].pole in cycle else None
        faces[i] = dataclasses.replace(faces[i], cycle=tuple(cycle), pole=pole)
    elif kind == "weight" and vertices:
        i = data.draw(st.integers(0, len(vertices) - 1))
        w = list(vertices[i].weights)
        w[0] = (w[0][0], data.draw(st.fractions(min_value=0, max_value=3, max_denominator=4)))
        vertices[i] = dataclasses.replace(vertices[i], weights=tuple(w))
    elif kind == "flip_on" and vertices:
        i = data.draw(st.integers(0, len(vertices) - 1))
        vertices[i] = dataclasses.replace(vertices[i], on=data.draw(st.none() | st.tuples(names, names)))
    elif kind == "pole" and faces:
        i = data.draw(st.integers(0, len(faces) - 1))
        faces[i] = dataclasses.replace(faces[i], pole=data.draw(st.none() | names))
    elif kind == "swap_match" and len(rule.match) > 0:
        match = list(rule.match)
        match.insert(0, data.draw(face_patterns | edge_patterns | vertex_types))
        return dataclasses.replace(rule, match=tuple(match))
    return dataclasses.replace(rule, new_faces=tuple(faces), new_vertices=tuple(vertices))


@FUZZ
@given(st.sampled_from(LIBRARY_RULES), st.data())
def test_mutated_library_rules_only_raise_semantic_errors(rule, data):
    mutated = _mutate(rule, data)
    try:
        check_rule(mutated)
    except DslSemanticError as err:
        assert str(err).endswith(err.message)
    try:
        check_rule(normalise_rule(mutated))
    except DslSemanticError:
        pass
