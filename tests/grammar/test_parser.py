"""The rule-language parser: AST shape, positions, error messages, files and the library loader."""

from __future__ import annotations

import doctest
import importlib
from fractions import Fraction

import pytest

from topofind import grammar
from topofind.grammar import (
    DslError,
    DslSemanticError,
    DslSyntaxError,
    builtin_rules_dir,
    load_library,
    load_rule_file,
    parse_rules,
)
from topofind.grammar import parser as parser_module
from topofind.grammar.ast import (
    And,
    Call,
    Compare,
    EdgePattern,
    EdgeType,
    FacePattern,
    Not,
    Or,
    SourceSpan,
    VertexType,
)
from topofind.grammar.printer import format_expr, format_rules, without_spans

BRIEF_EXAMPLE = """\
# comments start with '#'
rule K "split a quad in two across a-b: the strip crossing a-b doubles" {
    match {
        face (a b c d);          # a quad, counter-clockwise; the anchor is its first half-edge a->b
    }
    where not pole(a) and valence(b) <= 6;     # optional, any number of `where` lines (AND-ed)
    forbid { face (c b x y); where corner(x); }  # optional NAC blocks; new names allowed inside
    require { vertex a : boundary; }           # optional PAC blocks
    replace {
        vertex e on (a, b) = [a:1, b:1];   # on the matched side a->b: pushed into the neighbour
        vertex f on (d, c) = [d:1, c:1];   # sides may be named in either direction of the walk
        face (a e f d);
        face (e b c f);
    }
}
rule J "collapse the strip through edge a-b" {
    match { edge (a b); }
    replace { collapse strip (a, b); }
}
"""


def syntax_error(text: str, path: str = "t.rule") -> DslSyntaxError:
    with pytest.raises(DslSyntaxError) as info:
        parse_rules(text, path=path)
    return info.value


# ---- the AST ------------------------------------------------------------------------------------


def test_brief_example():
    k, j = parse_rules(BRIEF_EXAMPLE, path="ex.rule")
    assert k.name == "K" and k.description.startswith("split a quad")
    assert k.match == (FacePattern(("a", "b", "c", "d"), None, SourceSpan("ex.rule", 4, 9)),)
    assert k.anchor == ("a", "b")
    assert k.span == SourceSpan("ex.rule", 2, 1)
    assert isinstance(k.where, And) and isinstance(k.where.left, Not)
    assert k.where.right == Compare("<=", Call("valence", ("b",), SourceSpan("ex.rule", 6, 27)), 6, SourceSpan("ex.rule", 6, 27))
    [nac] = k.forbid
    assert nac.patterns[0].cycle == ("c", "b", "x", "y") and nac.where.name == "corner"
    assert nac.span == SourceSpan("ex.rule", 7, 5)
    [pac] = k.require
    assert pac.patterns == (VertexType("a", "boundary", False, SourceSpan("ex.rule", 8, 15)),)
    e, f = k.new_vertices
    assert e.weights == (("a", Fraction(1)), ("b", Fraction(1))) and e.on == ("a", "b")
    assert f.on == ("c", "d")  # normalised to the walk's direction; the weights keep their order
    assert f.weights == (("d", 1), ("c", 1))
    assert [face.cycle for face in k.new_faces] == [("a", "e", "f", "d"), ("e", "b", "c", "f")]
    assert k.actions == ()
    assert k.source.startswith('rule K "split') and k.source.endswith("}")
    assert j.match == (EdgePattern("a", "b", SourceSpan("ex.rule", 17, 13)),)
    assert j.anchor == ("a", "b")
    assert [(a.name, a.args) for a in j.actions] == [("collapse_strip", ("a", "b"))]
    assert j.new_faces == () and j.new_vertices == ()


def test_empty_and_comment_only_files_define_no_rules():
    assert parse_rules("") == []
    assert parse_rules("   \n\n\t") == []
    assert parse_rules("# just a comment\n# and another") == []


def test_pseudo_quad_pole_anywhere_in_the_cycle():
    [r] = parse_rules('rule P "p" { match { face (b a@ c); } replace { face (a@ c b); } }')
    assert r.match[0] == FacePattern(("b", "a", "c"), "a", r.match[0].span)
    assert r.new_faces[0].pole == "a" and r.new_faces[0].cycle == ("a", "c", "b")
    assert r.anchor == ("b", "a")


def test_weights_integers_fractions_decimals():
    [r] = parse_rules(
        'rule W "w" { match { face (a b c d); } replace { vertex m = [a:2, b:2/3, c:0.25, d:.5];'
        " face (a b c m); face (a m c d); } }"
    )
    assert r.new_vertices[0].weights == (("a", 2), ("b", Fraction(2, 3)), ("c", Fraction(1, 4)), ("d", Fraction(1, 2)))
    assert all(isinstance(w, Fraction) for _, w in r.new_vertices[0].weights)


def test_precedence_or_and_not_comparison():
    [r] = parse_rules(
        'rule P "p" { match { face (a b c d); } where pole(a) or corner(b) and not valence(c) == 3;'
        " replace { face (a b c d); } }"
    )
    w = r.where
    assert isinstance(w, Or) and isinstance(w.right, And) and isinstance(w.right.right, Not)
    assert isinstance(w.right.right.operand, Compare)
    assert format_expr(w) == "pole(a) or corner(b) and not valence(c) == 3"


def test_parentheses_group():
    [r] = parse_rules(
        'rule P "p" { match { face (a b c d); } where (pole(a) or corner(b)) and not (pole(c) and pole(d));'
        " replace { face (a b c d); } }"
    )
    assert isinstance(r.where, And) and isinstance(r.where.left, Or) and isinstance(r.where.right.operand, And)
    assert format_expr(r.where) == "(pole(a) or corner(b)) and not (pole(c) and pole(d))"


@pytest.mark.parametrize("op", ["==", "!=", "<", "<=", ">", ">="])
def test_comparisons(op):
    [r] = parse_rules(f'rule P "p" {{ match {{ face (a b c d); }} where strip_length(a, b) {op} 3; replace {{ face (a b c d); }} }}')
    assert r.where.op == op and r.where.right == 3 and r.where.left.args == ("a", "b")


def test_where_lines_everywhere_are_anded_in_order():
    [r] = parse_rules(
        'rule P "p" { match { face (a b c d); where pole(a); } where corner(b);'
        " forbid { face (c b x y); } where boundary(c); replace { face (a b c d); } }"
    )
    assert format_expr(r.where) == "pole(a) and corner(b) and boundary(c)"


def test_types_in_match():
    [r] = parse_rules(
        'rule T "t" { match { face (a b c d); vertex a : not pole; edge (a b) : boundary; }'
        " replace { face (a b c d); } }"
    )
    assert isinstance(r.match[1], VertexType) and r.match[1].negated and r.match[1].kind == "pole"
    assert isinstance(r.match[2], EdgeType) and r.match[2].kind == "boundary"


def test_names_and_rule_names():
    [r] = parse_rules('rule I2_b "x" { match { face (_a b1 C_ d); } replace { face (_a b1 C_ d); } }')
    assert r.name == "I2_b" and r.match[0].cycle == ("_a", "b1", "C_", "d")


def test_multiple_rules_and_layout():
    text = 'rule A1 "a" {match{face(a b c d);}replace{face(a b c d);}}\r\nrule A2 "b"{match{face(a b c d);}\treplace{face(a b c d);}}'
    assert [r.name for r in parse_rules(text)] == ["A1", "A2"]


def test_byte_order_mark_and_bytes_input():
    [r] = parse_rules('\ufeffrule A "a" { match { face (a b c d); } replace { face (a b c d); } }')
    assert r.span.line == 1 and r.span.column == 1
    assert parse_rules(b"# bytes are decoded as UTF-8\n") == []


# ---- syntax errors ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, line, column, message",
    [
        ('rule K "x" { match { face (a b c d) } }', 1, 37, "expected ';', found '}'"),
        ('rule K "x" {\n  match {\n    face (a b c d);\n  }\n}', 5, 1, "expected one of 'adds', 'changes', 'forbid', 'replace', 'require', 'where', found '}'"),
        ('rule K "x" { match { face (a b c d); } replace { face (a b c d); }', 1, 67, "expected '}', found end of file"),
        ('rule K "x" { mach { } }', 1, 14, "expected 'match', found name 'mach'"),
        ("rule K {", 1, 8, "expected a one-line description in double quotes, found '{'"),
        ('rule K "x {\n}', 1, 8, "unterminated description"),
        ('rule _K "x" {', 1, 6, "a rule name must start with a letter"),
        ('rule 2K "x" {', 1, 6, "expected a name, found number 2"),
        ("rules K", 1, 1, "expected 'rule' or end of file, found name 'rules'"),
        ('ruleK "x" {', 1, 1, "found name 'ruleK'"),
        ('rule K "x" { match { facex (a b c d); } }', 1, 22, "found name 'facex'"),
        ('rule K "x" { match { face (a, b c d); } }', 1, 29, "expected one of ')', '@', a name, found ','"),
        ('rule K "x" { match { face (a b c d); } where valence(a) = 2; }', 1, 57, "a comparison ('=='"),
        ('rule K "x" { match { face (a b c d); } where valence(a) < 2.5; }', 1, 60, "a comparison takes an integer"),
        ('rule K "x" { match { face (a b c d); } replace { vertex e = [a:-1]; } }', 1, 64, "expected a weight (such as 2, 2/3 or 0.5), found '-1'"),
        ('rule K "x" { match { face (a b c d); } replace { vertex e = [a:1/0]; } }', 1, 64, "divides by zero"),
        ('rule K "x" { match { face (a b c d); } replace { face (a b c d); } } %', 1, 70, "expected 'rule' or end of file, found character '%'"),
        ("rule K \"x\" { match { face (a b c d); } where pole(a) \u00e9", 1, 54, "found character '\u00e9'"),
    ],
)
def test_syntax_error_messages(text, line, column, message):
    err = syntax_error(text)
    assert (err.line, err.column) == (line, column), str(err)
    assert message in err.message, str(err)


def test_error_string_is_path_line_column_message():
    err = syntax_error('rule K "x" {\n  match { face (a b c d) }\n}', path="dir/K.rule")
    assert str(err) == "dir/K.rule:2:26: expected ';', found '}'"
    assert (err.path, err.line, err.column, err.message) == ("dir/K.rule", 2, 26, "expected ';', found '}'")
    assert isinstance(err, DslError)
    assert err.context.splitlines() == ["  match { face (a b c d) }", " " * 25 + "^"]


def test_expected_never_names_terminals():
    for text in ['rule K "x" { match { face (a b c d) ', "rule", 'rule K "x" { match { face (a b c d); } where', "rule K \"x\" { match { edge (a"]:
        err = syntax_error(text)
        for terminal in ("SEMICOLON", "RPAR", "NAME", "RULE_NAME", "LBRACE", "$END", "CMP_OP"):
            assert terminal not in err.message, err.message


def test_undecodable_bytes():
    err = syntax_error(b"rule K \xff\xfe garbage")
    assert (err.line, err.column) == (1, 1) and "not UTF-8 text" in err.message


def test_binary_garbage():
    err = syntax_error("rule K\x00\x01\x02")
    assert (err.line, err.column) == (1, 1) and "not UTF-8 text" in err.message


def test_undecodable_file(tmp_path):
    path = tmp_path / "bad.rule"
    path.write_bytes(bytes(range(128, 256)))
    with pytest.raises(DslSyntaxError) as info:
        load_rule_file(path)
    assert str(info.value).startswith(f"{path}:1:1: the file is not UTF-8 text")


def test_deep_nesting_is_refused_cleanly():
    text = 'rule K "x" { match { face (a b c d); } where ' + "not " * 5000 + "pole(a); replace { face (a b c d); } }"
    assert "nested too deeply" in syntax_error(text).message
    text = 'rule K "x" { match { face (a b c d); } where ' + " and ".join(["pole(a)"] * 5000) + "; replace { face (a b c d); } }"
    assert "nested too deeply" in syntax_error(text).message


def test_many_where_lines_are_refused_cleanly():
    text = 'rule K "x" { match { face (a b c d); } ' + "where pole(a);\n" * 300 + "replace { face (a b c d); } }"
    with pytest.raises(DslSemanticError, match="nested too deeply"):
        parse_rules(text)


def test_parenthesised_depth_is_free():
    text = 'rule K "x" { match { face (a b c d); } where ' + "(" * 500 + "pole(a)" + ")" * 500 + "; replace { face (a b c d); } }"
    [r] = parse_rules(text)
    assert r.where == Call("pole", ("a",), r.where.span)


def test_errors_pickle():
    import pickle

    err = syntax_error('rule K "x" { match { face (a b c d) } }')
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == str(err) and type(again) is DslSyntaxError


# ---- the parser object -------------------------------------------------------------------------


def test_parser_is_lalr_strict_and_memoised():
    p = parser_module.get_parser()
    assert p is parser_module.get_parser()
    assert p.options.parser == "lalr" and p.options.strict and p.options.propagate_positions
    parser_module.clear_parser_cache()
    fresh = parser_module.get_parser()
    assert fresh is not p and fresh is parser_module.get_parser()


# ---- files and the library -----------------------------------------------------------------------


def _write(folder, name, text):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text(text)
    return folder / name


SIMPLE = 'rule {name} "user rule" {{ match {{ face (a b c d); }} replace {{ face (a b c d); }} }}\n'


def test_library_loads_builtin_rules_first():
    lib = load_library()
    assert {"A", "B", "C", "D", "E", "F", "G", "Gd", "H", "I", "I2", "J", "K", "K2"} <= set(lib)
    assert all(rule.span.path.startswith(str(builtin_rules_dir())) for rule in lib.values())


def test_library_with_user_folder(tmp_path):
    _write(tmp_path / "mine", "Z.rule", SIMPLE.format(name="Z"))
    _write(tmp_path / "mine", "empty.rule", "# nothing yet\n")
    lib = load_library([tmp_path / "mine"])
    assert "Z" in lib and lib["Z"].description == "user rule"
    assert list(lib)[-1] == "Z"


def test_library_name_clash_names_both_files(tmp_path):
    path = _write(tmp_path / "mine", "K.rule", "\n" + SIMPLE.format(name="K"))
    with pytest.raises(DslSemanticError) as info:
        load_library([tmp_path / "mine"])
    err = info.value
    assert (err.path, err.line, err.column) == (str(path), 2, 1)
    assert str(builtin_rules_dir() / "K.rule") in err.message


def test_library_clash_between_user_folders(tmp_path):
    first = _write(tmp_path / "one", "Z.rule", SIMPLE.format(name="Z"))
    second = _write(tmp_path / "two", "other.rule", SIMPLE.format(name="Z"))
    with pytest.raises(DslSemanticError) as info:
        load_library([tmp_path / "one", tmp_path / "two"])
    assert info.value.path == str(second) and str(first) in info.value.message


def test_library_override_later_wins(tmp_path):
    _write(tmp_path / "one", "K.rule", SIMPLE.format(name="K"))
    _write(tmp_path / "two", "K.rule", SIMPLE.format(name="K").replace("user rule", "second"))
    lib = load_library([tmp_path / "one", tmp_path / "two"], override=True)
    assert lib["K"].description == "second"
    assert lib["K"].span.path == str(tmp_path / "two" / "K.rule")


def test_library_reports_bad_user_files(tmp_path):
    path = _write(tmp_path / "bad", "X.rule", 'rule X "x" {\n match { face (a b c d) }\n}\n')
    with pytest.raises(DslSyntaxError) as info:
        load_library([tmp_path / "bad"])
    assert info.value.path == str(path) and info.value.line == 2


def test_library_missing_folder(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_library([tmp_path / "nope"])


# ---- printer round trip -------------------------------------------------------------------------


def test_round_trip_of_the_brief_example():
    rules = parse_rules(BRIEF_EXAMPLE)
    again = parse_rules(format_rules(rules))
    assert without_spans(again) == without_spans(rules)


def test_round_trip_of_the_library():
    rules = list(load_library().values())
    text = format_rules(rules)
    assert without_spans(parse_rules(text)) == without_spans(rules)


# ---- docstring examples run -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "module",
    ["topofind.grammar", "topofind.grammar.parser", "topofind.grammar.check", "topofind.grammar.errors", "topofind.grammar.printer"],
)
def test_docstring_examples(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


def test_public_names():
    for name in ("parse_rules", "load_rule_file", "load_library", "check_rule", "DslError", "DslSyntaxError", "DslSemanticError", "builtin_rules_dir"):
        assert name in grammar.__all__ and hasattr(grammar, name)
    assert issubclass(DslSyntaxError, DslError) and issubclass(DslSemanticError, DslError)


def test_a_sequence_error_echoes_the_line_the_caret_points_into():
    """A sequence on several lines (found by the CLI fuzz test with '0\\n'): the message shows the
    offending line alone, indented, with the caret under the column."""
    from topofind.grammar.sequence import SequenceSyntaxError, parse_sequence

    with pytest.raises(SequenceSyntaxError) as info:
        parse_sequence("G-\nH-0\n")
    assert str(info.value) == "sequence:2:3: found '0', expected '[' or a rule name\n  H-0\n    ^"
