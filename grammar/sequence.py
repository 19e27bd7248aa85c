"""Rule-sequence strings (the paper's Table 1), parsed with lark.

Syntax::

    sequence := step ("-" step)*
    step     := RULE ["@" SITE] | "L[" LETTERS "]" ["@" SITE] | "[" step ("+" step)* "]"
    SITE     := "(" key "," key ("," key)* ")"

A site is a half-edge ``u -> v`` (its face is the one that traverses u -> v; for strip rules such
as J only the edge matters). For a polyedge rule such as S the site is a polyedge
``(k0, k1, ..., kn)``: consecutive keys adjacent, ``k0 == kn`` if it is closed. A lizard step
``L[atttpa]@(u,v)`` walks the lizard string from the half-edge ``u -> v`` (letters t, p, a, d;
see `topofind.engine.lizard`). A bracket applies its steps together and propagates once. A step
without a site means "every site".

Examples
--------
>>> parse_sequence("K@(4,5)-[E@(0,1)+E@(9,8)]-J")
Sequence(steps=(Batch(items=(Step(rule='K', site=(4, 5), column=1, lizard=None),)), Batch(items=(Step(rule='E', site=(0, 1), column=10, lizard=None), Step(rule='E', site=(9, 8), column=18, lizard=None))), Batch(items=(Step(rule='J', site=None, column=27, lizard=None),))))
>>> str(parse_sequence("S@(10,11,12,13,14)-L[atttta]@(0,1)"))
'S@(10,11,12,13,14)-L[atttta]@(0,1)'
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from lark import Lark, Transformer, UnexpectedInput, v_args
from lark.exceptions import VisitError

from topofind.errors import InputError

__all__ = ["Step", "Batch", "Sequence", "SequenceSyntaxError", "parse_sequence"]


class SequenceSyntaxError(InputError):
    """A malformed sequence string; says the column and what was expected."""


LIZARD_LETTERS = "tpad"


@dataclass(frozen=True)
class Step:
    """One step: a rule at a site (a half-edge, or a polyedge for polyedge rules), or a lizard walk."""

    rule: str
    site: tuple[int, ...] | None
    column: int
    lizard: str | None = None  # the letters of a lizard step L[...]

    def __str__(self) -> str:
        head = f"{self.rule}[{self.lizard}]" if self.lizard is not None else self.rule
        return head + (f"@({','.join(map(str, self.site))})" if self.site else "")


@dataclass(frozen=True)
class Batch:
    """Steps applied together, then propagated once (a plain step is a batch of one)."""

    items: tuple[Step, ...]

    def __str__(self) -> str:
        parts = [str(s) for s in self.items]
        return parts[0] if len(parts) == 1 else "[" + "+".join(parts) + "]"


@dataclass(frozen=True)
class Sequence:
    steps: tuple[Batch, ...]

    def __str__(self) -> str:
        return "-".join(str(b) for b in self.steps)


class _ToAst(Transformer):
    @v_args(meta=True)
    def single(self, meta, children):
        rule = str(children[0])
        site = children[1] if len(children) > 1 else None
        return Step(rule, site, meta.column)

    @v_args(meta=True)
    def lizard(self, meta, children):
        rule, letters = str(children[0]), children[1]
        if rule != "L":
            raise SequenceSyntaxError(f"sequence:1:{meta.column}: '{rule}[...]' is not a step; a lizard step is written L[letters]@(u,v)")
        bad = [c for c in str(letters) if c not in LIZARD_LETTERS]
        if bad:
            col = letters.column + str(letters).index(bad[0])
            raise SequenceSyntaxError(
                f"sequence:1:{col}: unknown lizard letter '{bad[0]}' in L[{letters}] (the letters are t turn, p pivot, a add, d delete)"
            )
        site = children[2] if len(children) > 2 else None
        if site is not None and len(site) != 2:
            raise SequenceSyntaxError(f"sequence:1:{meta.column}: a lizard starts at a half-edge (u,v), not at {len(site)} keys")
        return Step("L", site, meta.column, str(letters))

    def site(self, children):
        return tuple(int(c) for c in children)

    def batch(self, children):
        items = []
        for c in children:
            items.extend(c.items if isinstance(c, Batch) else [c])
        return Batch(tuple(items))

    def start(self, children):
        return Sequence(tuple(c if isinstance(c, Batch) else Batch((c,)) for c in children))


@lru_cache(maxsize=1)
def _parser() -> Lark:
    # cache=True: the LALR tables, kept in the temp folder (building them checks regex collisions
    # with interegular, about 1.5 s at every start-up without the cache)
    return Lark.open("sequence.lark", rel_to=__file__, parser="lalr", propagate_positions=True, cache=True)


_NAMES = {"RULE": "a rule name", "INT": "a vertex key", "LSQB": "'['", "RSQB": "']'", "PLUS": "'+'",
          "MINUS": "'-'", "LPAR": "'('", "RPAR": "')'", "COMMA": "','", "AT": "'@'", "$END": "the end"}


#: the most digits of a vertex key, and the deepest bracket nesting, a sequence may have
MAX_DIGITS = 18
MAX_DEPTH = 32


def parse_sequence(text: str) -> Sequence:
    """Parse a sequence string; raise `SequenceSyntaxError` naming the column on error.

    Vertex keys have at most `MAX_DIGITS` digits and brackets nest at most `MAX_DEPTH` deep
    (nested brackets are one batch): both are checked by a scan before the parser runs.

    Examples
    --------
    >>> str(parse_sequence("[[K@(4,5)]]"))
    'K@(4,5)'
    >>> parse_sequence("[" * 100 + "K" + "]" * 100)
    Traceback (most recent call last):
    ...
    topofind.grammar.sequence.SequenceSyntaxError: sequence:1:33: brackets nested deeper than 32
    """
    if not text.strip():
        raise SequenceSyntaxError("sequence:1:1: the sequence is empty")
    _check_bounds(text)
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        expected = sorted({_NAMES.get(t, t) for t in (getattr(exc, "expected", None) or getattr(exc, "allowed", None) or ())})
        token = getattr(exc, "token", None)
        if token is not None:
            found = "the end" if token.type == "$END" else f"'{token}'"
        else:
            pos = getattr(exc, "pos_in_stream", None)
            found = f"'{text[pos]}'" if pos is not None and pos < len(text) else "the end"
        msg = f"sequence:{exc.line}:{exc.column}: found {found}"
        if expected:
            msg += f", expected {' or '.join(expected)}"
        lines = text.splitlines() or [text]
        line = lines[min(max(exc.line, 1), len(lines)) - 1]  # the line the caret points into, alone
        raise SequenceSyntaxError(f"{msg}\n  {line}\n  {' ' * (exc.column - 1)}^") from None
    try:
        return _ToAst().transform(tree)
    except VisitError as exc:  # an error raised by the transformer (a bad lizard letter, ...)
        raise exc.orig_exc from None



def _check_bounds(text: str) -> None:
    """Refuse, by one pass over the characters, keys too long and brackets too deep."""
    depth, digits = 0, 0
    for i, ch in enumerate(text):
        digits = digits + 1 if ch.isdigit() else 0
        if digits > MAX_DIGITS:
            start = i - digits + 2
            raise SequenceSyntaxError(f"sequence:1:{start}: a vertex key of more than {MAX_DIGITS} digits")
        depth += (ch == "[") - (ch == "]")
        if depth > MAX_DEPTH:
            raise SequenceSyntaxError(f"sequence:1:{i + 1}: brackets nested deeper than {MAX_DEPTH}")
