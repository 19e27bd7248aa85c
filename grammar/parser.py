r"""The rule language of topofind: parse ``.rule`` text into `Rule` objects.

A ``.rule`` file is UTF-8 text holding any number of rules (an empty file, or one with only
comments, defines none). Comments run from ``#`` to the end of the line. Layout is free.

Example
-------
::

    # comments start with '#'
    rule K "split a quad in two across a-b: the strip crossing a-b doubles" {
        match {
            face (a b c d);          # a quad, counter-clockwise; the anchor is its first half-edge a->b
        }
        where not pole(a) and valence(b) <= 6;       # any number of `where` lines, AND-ed
        forbid { face (c b x y); where corner(x); }  # NAC blocks; new names allowed inside
        require { vertex a : boundary; }             # PAC blocks
        replace {
            vertex e on (a, b) = [a:1, b:1];   # on the matched side a->b: pushed into the neighbour
            vertex f on (d, c) = [d:1, c:1];   # a side may be named in either direction
            face (a e f d);
            face (e b c f);
        }
    }
    rule J "collapse the strip through edge a-b" {
        match { edge (a b); }
        replace { collapse strip (a, b); }
    }

Structure
---------
``rule NAME "description" { match {...} clauses... replace {...} }``

* ``NAME`` is ``[A-Za-z][A-Za-z0-9_]*`` (``K``, ``Gd``, ``I2``). The description is required, on one
  line, in double quotes (no ``"`` inside).
* ``match { ... }`` comes first, ``replace { ... }`` last; between them, in any order and number:
  ``where EXPR;``, ``forbid { ... }`` (the rule applies only if the block does **not** match) and
  ``require { ... }`` (it applies only if the block matches).
* Names of vertices are ``[A-Za-z_][A-Za-z0-9_]*``. The keywords ``rule match where forbid require
  replace face edge vertex on not and or collapse split strip`` cannot be used as names; they only
  match whole words (``rules`` is a name, not ``rule`` followed by ``s``).

Patterns (inside ``match``, ``forbid`` and ``require``)
-------------------------------------------------------
``face (a b c d);``
    a quad, its vertices counter-clockwise. The first face's first half-edge ``a -> b`` is the
    rule's **anchor**: a site ``(u, v)`` binds ``a = u`` and ``b = v``.
``face (p@ x y);``
    a pseudo-quad: a triangle whose pole is marked ``@`` (exactly one pole, three names).
``edge (u v);``
    as the first (only) match item: anchor the rule on an edge, for strip rules such as J.
``edge (u v) : boundary;`` / ``edge (u v) : interior;``
    the edge between two bound names has that type.
``vertex a : corner;`` / ``vertex a : not pole;``
    a bound vertex has (or has not) a type: ``interior boundary corner pole feature``.
``where EXPR;``
    a condition (also allowed inside ``match`` and inside blocks).

Later faces of a match must share an edge with an earlier face, traversed the other way, so the
matched faces form one connected, counter-clockwise region. Faces in a ``forbid``/``require`` block
may introduce new names, bound only inside the block; each must share an edge (two consecutive
names) with what is bound before it, like ``face (c b x y);`` for the face across ``b - c``.

Conditions
----------
``or`` binds weaker than ``and``, which binds weaker than ``not``, which binds weaker than a
comparison; parentheses group. The atoms are calls of the predicates of
`topofind.grammar.ast.PREDICATES`:

* truth values: ``boundary(a)``, ``boundary(a, b)``, ``interior(a)``, ``interior(a, b)``,
  ``corner(a)``, ``pole(a)``, ``feature(a)``, ``singular(a)``, ``same_strip(a, b, c, d)``,
  ``closed_strip(a, b)``, ``adjacent(a, b)`` (an edge joins them anywhere in the mesh);
* numbers, which must be compared with ``== != < <= > >=`` and an integer: ``valence(a) == 2``,
  ``strip_length(a, b) > 3``.

Replacement (inside ``replace``)
--------------------------------
``vertex e on (u, v) = [u:1, v:2];``
    a new vertex on the side ``u - v`` of the matched region's boundary (written in either
    direction), weighted on ``u`` and ``v`` only. The engine inserts it into the neighbouring face
    across that side, which starts the global propagation. Several vertices on one side are ordered
    by ``t = w_v / (w_u + w_v)`` measured from the side's start.
``vertex m = [a:1, b:1, c:2, d:1];``
    a new inner vertex at the weighted combination of matched or earlier new vertices.
``face (a e f d);`` / ``face (p@ x y);``
    the new faces (quads or pseudo-quads), counter-clockwise like the matched ones. Together they
    must tile a disc whose boundary is the matched region's boundary with the ``on`` vertices
    inserted (see `topofind.grammar.check`).
``collapse strip (a, b);`` / ``split strip (a, b);``
    a built-in strip operation on the strip through the matched edge ``a - b``.

Weights are positive integers, fractions (``2/3``) or decimals (``0.5``), read as `Fraction`.

Errors
------
Every problem raises a `DslError` (`DslSyntaxError` or `DslSemanticError`) whose ``str()`` is
``path:line:column: message``. Syntax errors say what was expected and what was found.

Examples
--------
>>> from topofind.grammar import parse_rules
>>> [rule] = parse_rules('''
... rule K "simple split" {
...     match { face (a b c d); }
...     replace {
...         vertex e on (a, b) = [a:1, b:1];
...         vertex f on (d, c) = [d:1, c:1];
...         face (a e f d);
...         face (e b c f);
...     }
... }''')
>>> rule.name, rule.anchor, [v.on for v in rule.new_vertices]
('K', ('a', 'b'), [('a', 'b'), ('c', 'd')])
>>> parse_rules('rule K "x" { match { face (a b c d) } }', path="K.rule")
Traceback (most recent call last):
...
topofind.grammar.errors.DslSyntaxError: K.rule:1:37: expected ';', found '}'
"""

from __future__ import annotations

import threading
import unicodedata
from pathlib import Path

from lark import Lark, Token
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedInput, UnexpectedToken, VisitError
from lark.lark import PostLex

from .ast import Rule, SourceSpan
from .check import KEYWORDS, check_rule, normalise_rule
from .errors import DslError, DslSemanticError, DslSyntaxError, context_line
from .transform import AstBuilder, tree_too_deep

__all__ = ["parse_rules", "load_rule_file", "get_parser", "clear_parser_cache", "KEYWORDS"]

GRAMMAR_FILE = "rules.lark"


class _BadRuleName(Exception):
    def __init__(self, token: Token) -> None:
        super().__init__(str(token))
        self.token = token


class _NumberTooLong(_BadRuleName):
    pass


#: the most digits a number of a rule may have (a vertex count or a weight, never a long number)
MAX_DIGITS = 40


class _WholeWords(PostLex):
    """Keep NAME in every contextual-lexer state, so that keywords only match whole words; and
    refuse a rule name that does not start with a letter as soon as it is read."""

    always_accept = ("NAME",)

    def process(self, stream):
        previous = None
        for token in stream:
            if previous == "RULE" and token.type == "NAME" and not token[:1].isalpha():
                raise _BadRuleName(token)
            if token.type in ("INT", "NUMBER") and len(token) > MAX_DIGITS:
                raise _NumberTooLong(token)
            previous = token.type
            yield token


_lock = threading.Lock()
_parser: Lark | None = None


def get_parser() -> Lark:
    """Return the LALR parser of ``rules.lark``, built on first use and then memoised.

    Examples
    --------
    >>> get_parser() is get_parser()
    True
    """
    global _parser
    if _parser is None:
        with _lock:
            if _parser is None:
                _parser = Lark.open(
                    GRAMMAR_FILE,
                    rel_to=__file__,
                    parser="lalr",
                    strict=True,
                    propagate_positions=True,
                    maybe_placeholders=False,
                    postlex=_WholeWords(),
                    cache=True,  # the LALR tables, kept in the temp folder: 3x faster start-up
                )
    return _parser


def grammar_parser() -> Lark:
    """A fresh, uncached parser of ``rules.lark`` that keeps its grammar (for `from_lark` fuzzing).

    `get_parser` loads cached LALR tables, which do not carry the grammar object.
    """
    return Lark.open(
        GRAMMAR_FILE, rel_to=__file__, parser="lalr", strict=True, propagate_positions=True,
        maybe_placeholders=False, postlex=_WholeWords(),
    )


def clear_parser_cache() -> None:
    """Forget the memoised parser (the next parse builds a fresh one; for cold benchmarks)."""
    global _parser
    with _lock:
        _parser = None


# ---- syntax error messages ------------------------------------------------------------------------

_TERMINAL_WORDS = {
    "NAME": "a name",
    "DESCRIPTION": "a one-line description in double quotes",
    "CMP_OP": "a comparison ('==', '!=', '<', '<=', '>', '>=')",
    "INT": "an integer",
    "NUMBER": "a weight (such as 2, 2/3 or 0.5)",
    "$END": "end of file",
}


def _terminal_word(parser: Lark, name: str) -> str:
    if name in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[name]
    try:
        pattern = parser.get_terminal(name).pattern
    except KeyError:
        return name.lower()
    if pattern.type == "str":
        return f"'{pattern.value}'"
    return name.lower()


def _expected_words(parser: Lark, names) -> str:
    words = sorted({_terminal_word(parser, n) for n in names}, key=lambda w: (not w.startswith("'"), w))
    if not words:
        return ""
    if len(words) == 1:
        return words[0]
    if len(words) == 2:
        return f"{words[0]} or {words[1]}"
    return "one of " + ", ".join(words)


def _char_word(ch: str) -> str:
    if ch.isprintable() and not ch.isspace():
        return f"character '{ch}'"
    return f"character U+{ord(ch):04X}"


def _found_word(parser: Lark, token: Token) -> str:
    if token.type == "$END":
        return "end of file"
    if token.type == "NAME":
        return f"name '{token}'"
    if token.type in ("INT", "NUMBER"):
        return f"number {token}"
    if token.type == "DESCRIPTION":
        return "a description string"
    return f"'{token}'"


def _end_position(text: str) -> tuple[int, int]:
    line = text.count("\n") + 1
    return line, len(text) - (text.rfind("\n") + 1) + 1


def _after_comparison(expected) -> bool:
    return "SEMICOLON" in expected and "AND" in expected and "OR" in expected


def _parser_accepts(exc: UnexpectedCharacters) -> set[str]:
    """The terminals the parser accepts where the lexer failed (the lexer's own set also holds NAME,
    kept in every state by the post-lexer, and the ignored terminals)."""
    try:
        state = exc.state
        return set(state.parse_conf.states[state.position])
    except Exception:  # pragma: no cover - depends on lark internals; fall back to exc.allowed
        return set()


def _syntax_error(parser: Lark, exc: UnexpectedInput, text: str, path: str) -> DslSyntaxError:
    if isinstance(exc, UnexpectedToken):
        token = exc.token
        if token.type == "$END":
            line, column = _end_position(text)
        else:
            line, column = token.line or 1, token.column or 1
        expected = set(getattr(exc, "accepts", None) or exc.expected)
        if token.type == "NUMBER" and _after_comparison(expected) and text[: token.start_pos or 0][-1:].isdigit():
            # `valence(a) < 2.5` lexes as INT "2" then NUMBER ".5"
            message = "a comparison takes an integer"
        else:
            message = f"expected {_expected_words(parser, expected)}, found {_found_word(parser, token)}"
        err = DslSyntaxError(path, line, column, message, context_line(text, line, column))
        err.expected = frozenset(expected)
        return err
    if isinstance(exc, UnexpectedCharacters):
        line, column = exc.line or 1, exc.column or 1
        ch = exc.char
        allowed = _parser_accepts(exc) or set(exc.allowed or ())
        if ch == '"' and "DESCRIPTION" in allowed:
            message = "unterminated description: it must close with '\"' on the same line"
        elif allowed:
            message = f"expected {_expected_words(parser, allowed)}, found {_char_word(ch)}"
        else:
            message = f"unexpected {_char_word(ch)}"
        err = DslSyntaxError(path, line, column, message, context_line(text, line, column))
        err.expected = frozenset(allowed)
        return err
    line, column = getattr(exc, "line", 1) or 1, getattr(exc, "column", 1) or 1
    return DslSyntaxError(path, max(line, 1), max(column, 1), "syntax error")


def _binary_reason(text: str) -> str | None:
    for ch in text:
        if ch in "\t\n\r\f\v":
            continue
        cat = unicodedata.category(ch)
        if cat == "Cc" or cat == "Cs":
            return f"it contains binary data ({_char_word(ch)})"
    return None


def _decode(data: bytes | str, path: str) -> str:
    if isinstance(data, (bytes, bytearray, memoryview)):
        try:
            text = bytes(data).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise DslSyntaxError(path, 1, 1, f"the file is not UTF-8 text (undecodable byte at offset {exc.start})") from None
    else:
        text = data
    if text.startswith("\ufeff"):
        text = text[1:]
    reason = _binary_reason(text)
    if reason:
        raise DslSyntaxError(path, 1, 1, f"the file is not UTF-8 text: {reason}")
    return text


def parse_rules(text: str | bytes, path: str = "<string>", *, check: bool = True) -> list[Rule]:
    """Parse rule text into a list of `Rule`, checked for soundness.

    Parameters
    ----------
    text : str or bytes
        The rule text; bytes must be UTF-8.
    path : str
        The file name to report in errors and spans.
    check : bool
        Run the static soundness checks (`topofind.grammar.check.check_rule`) on every rule and
        refuse duplicate rule names (default). With ``check=False`` only the syntax is checked;
        ``on`` sides are still normalised to the direction of the matched boundary when possible.

    Returns
    -------
    list of Rule
        In file order. An empty file, or one with only comments, gives ``[]``.

    Raises
    ------
    DslSyntaxError
        The text is not in the rule language, or not UTF-8 text.
    DslSemanticError
        A rule is refused by the checks.

    Examples
    --------
    >>> parse_rules("# nothing here")
    []
    >>> [j] = parse_rules('rule J "collapse" { match { edge (a b); } replace { collapse strip (a, b); } }')
    >>> j.actions[0].name, j.actions[0].args
    ('collapse_strip', ('a', 'b'))
    """
    path = str(path)
    text = _decode(text, path)
    parser = get_parser()
    try:
        tree = parser.parse(text)
    except UnexpectedInput as exc:
        raise _syntax_error(parser, exc, text, path) from None
    except _NumberTooLong as exc:
        tok = exc.token
        raise DslSyntaxError(
            path, tok.line, tok.column, f"a number of {len(tok)} characters; at most {MAX_DIGITS} are read",
            context_line(text, tok.line, tok.column),
        ) from None
    except _BadRuleName as exc:
        tok = exc.token
        raise DslSyntaxError(
            path, tok.line, tok.column, f"a rule name must start with a letter, not '{tok}'",
            context_line(text, tok.line, tok.column),
        ) from None
    except LarkError as exc:  # pragma: no cover - lark raises UnexpectedInput for bad input
        raise DslSyntaxError(path, 1, 1, f"syntax error: {exc}") from None
    deep = tree_too_deep(tree)
    if deep is not None:
        line, column = getattr(deep.meta, "line", 1), getattr(deep.meta, "column", 1)
        raise DslSyntaxError(path, line, column, "condition nested too deeply")
    try:
        rules = AstBuilder(path, text).transform(tree)
    except VisitError as exc:
        orig = exc.orig_exc
        if isinstance(orig, DslError):
            raise orig from None
        if isinstance(orig, RecursionError):
            raise DslSyntaxError(path, 1, 1, "rule text nested too deeply") from None
        raise orig
    except RecursionError:
        raise DslSyntaxError(path, 1, 1, "rule text nested too deeply") from None

    rules = [normalise_rule(rule) for rule in rules]
    if check:
        seen: dict[str, SourceSpan] = {}
        for rule in rules:
            if rule.name in seen:
                raise DslSemanticError.at(rule.span, f"rule '{rule.name}' is already defined at {seen[rule.name]}")
            seen[rule.name] = rule.span
            check_rule(rule)
    return rules


def load_rule_file(path: str | Path, *, check: bool = True) -> list[Rule]:
    """Read and parse one ``.rule`` file.

    Parameters
    ----------
    path : str or Path
        The file to read.
    check : bool
        See `parse_rules`.

    Returns
    -------
    list of Rule

    Raises
    ------
    DslError
        As `parse_rules`; undecodable bytes give a `DslSyntaxError` at 1:1.
    OSError
        The file cannot be read.

    Examples
    --------
    >>> from topofind.grammar import builtin_rules_dir
    >>> [k] = load_rule_file(builtin_rules_dir() / "K.rule")
    >>> k.name, len(k.new_faces)
    ('K', 2)
    """
    path = Path(path)
    return parse_rules(path.read_bytes(), str(path), check=check)
