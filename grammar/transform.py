"""Parse tree (lark) -> rule AST (`topofind.grammar.ast`).

`AstBuilder` is a lark ``Transformer`` whose callbacks receive the node's ``meta`` (line, column,
offsets; the parser runs with ``propagate_positions=True``) and build the frozen dataclasses of
``ast.py``, each with a `SourceSpan`. Only shape-level problems that the AST cannot express are
raised here (``edge (a b) : not boundary``, ``1/0``); every other check lives in ``check.py``.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from lark import Token, Transformer, Tree, v_args

from .ast import (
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
    PolyedgePattern,
    Rule,
    SourceSpan,
    TopologyChange,
    VertexType,
)
from .errors import DslSemanticError, DslSyntaxError

__all__ = ["AstBuilder", "MAX_TREE_DEPTH", "tree_too_deep"]

#: Deepest parse tree accepted (conditions nest `not`/`and`/`or`); deeper text is refused before
#: the (recursive) transformer runs, so no RecursionError can escape.
MAX_TREE_DEPTH = 120


def tree_too_deep(tree: Tree, limit: int = MAX_TREE_DEPTH) -> Tree | None:
    """Return the first node found deeper than ``limit`` (iteratively), or None."""
    stack: list[tuple[Any, int]] = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, Tree):
            if depth > limit:
                return node
            stack.extend((child, depth + 1) for child in node.children)
    return None


class _Where:
    """A `where` line inside a block, before it is folded into the block's condition."""

    __slots__ = ("expr",)

    def __init__(self, expr):
        self.expr = expr


def and_all(exprs, span: SourceSpan | None = None):
    """AND together a list of conditions, left-associatively (None if the list is empty)."""
    result = None
    for expr in exprs:
        result = expr if result is None else And(result, expr, result.span if span is None else span)
    return result


@v_args(meta=True)
class AstBuilder(Transformer):
    """Transformer from the parse tree of ``rules.lark`` to a list of `Rule`.

    Parameters
    ----------
    path : str
        File name recorded in every `SourceSpan`.
    text : str
        The parsed text (for `Rule.source`).
    """

    def __init__(self, path: str, text: str) -> None:
        super().__init__(visit_tokens=False)
        self.path = path
        self.text = text

    # -- helpers --------------------------------------------------------------------------------
    def _span(self, meta) -> SourceSpan:
        return SourceSpan(self.path, getattr(meta, "line", 1), getattr(meta, "column", 1))

    def _tok(self, token: Token) -> SourceSpan:
        return SourceSpan(self.path, token.line or 1, token.column or 1)

    # -- file and rule --------------------------------------------------------------------------
    def start(self, meta, children):
        return list(children)

    def rule(self, meta, children):
        name_tok, desc_tok, match, *clauses, replace = children
        if not str(name_tok)[:1].isalpha():
            raise DslSyntaxError(
                self.path, name_tok.line, name_tok.column, f"a rule name must start with a letter, not '{name_tok}'"
            )
        match_items, match_wheres = match
        wheres = list(match_wheres)
        forbid: list[Block] = []
        require: list[Block] = []
        changes: list = []
        for clause in clauses:
            if isinstance(clause, _Where):
                wheres.append(clause.expr)
                continue
            kind, payload = clause
            if kind == "changes":
                changes.append(payload)
            elif kind == "forbid":
                forbid.append(payload)
            else:
                require.append(payload)
        new_vertices = tuple(item for kind, item in replace if kind == "vertex")
        new_faces = tuple(item for kind, item in replace if kind == "face")
        actions = tuple(item for kind, item in replace if kind == "action")
        start, end = getattr(meta, "start_pos", None), getattr(meta, "end_pos", None)
        source = self.text[start:end] if start is not None and end is not None else ""
        return Rule(
            name=str(name_tok),
            description=str(desc_tok)[1:-1],
            match=tuple(match_items),
            where=and_all(wheres),
            forbid=tuple(forbid),
            require=tuple(require),
            new_vertices=new_vertices,
            new_faces=new_faces,
            actions=actions,
            span=self._span(meta),
            source=source,
            changes=_combine_changes(changes),
        )

    def match_block(self, meta, children):
        items = [c for c in children if not isinstance(c, _Where)]
        wheres = [c.expr for c in children if isinstance(c, _Where)]
        return items, wheres

    def _block(self, meta, children) -> Block:
        patterns = tuple(c for c in children if not isinstance(c, _Where))
        where = and_all(c.expr for c in children if isinstance(c, _Where))
        return Block(patterns=patterns, where=where, span=self._span(meta))

    def forbid_block(self, meta, children):
        return ("forbid", self._block(meta, children))

    def require_block(self, meta, children):
        return ("require", self._block(meta, children))

    def where_line(self, meta, children):
        # Wrapped so that a block (or the match) can tell its `where` lines from its patterns.
        return _Where(children[0])

    # -- patterns -------------------------------------------------------------------------------
    def plain_ref(self, meta, children):
        return (str(children[0]), False, self._tok(children[0]))

    def pole_ref(self, meta, children):
        return (str(children[0]), True, self._tok(children[0]))

    def _cycle(self, refs):
        cycle = tuple(name for name, _, _ in refs)
        poles = [name for name, is_pole, _ in refs if is_pole]
        if len(poles) > 1:
            _, _, span = [r for r in refs if r[1]][1]
            raise DslSemanticError.at(span, "a face has at most one pole '@' (a pseudo-quad has one)")
        return cycle, (poles[0] if poles else None)

    def polyedge_item(self, meta, children):
        return PolyedgePattern(name=str(children[0]), span=self._span(meta))

    def changes_euler(self, meta, children):
        return ("changes", TopologyChange(int(str(children[0])), None, None, self._span(meta)))

    def adds_boundary(self, meta, children):
        return ("changes", TopologyChange(-1, 1, 0, self._span(meta)))

    def adds_handle(self, meta, children):
        return ("changes", TopologyChange(-2, 0, 1, self._span(meta)))

    def face_item(self, meta, children):
        cycle, pole = self._cycle(children)
        return FacePattern(cycle=cycle, pole=pole, span=self._span(meta))

    def new_face(self, meta, children):
        cycle, pole = self._cycle(children)
        return ("face", NewFace(cycle=cycle, pole=pole, span=self._span(meta)))

    def edge_plain(self, meta, children):
        u, v = children
        return EdgePattern(u=str(u), v=str(v), span=self._span(meta))

    def edge_typed(self, meta, children):
        u, v, kind = children
        return EdgeType(u=str(u), v=str(v), kind=str(kind), span=self._span(meta))

    def edge_not_typed(self, meta, children):
        u, v, kind = children
        other = {"boundary": "interior", "interior": "boundary"}.get(str(kind))
        hint = f"; write ': {other}' instead" if other else ""
        raise DslSemanticError.at(self._tok(kind), f"an edge type cannot be negated{hint}")

    def vertex_typed(self, meta, children):
        name, kind = children
        return VertexType(name=str(name), kind=str(kind), negated=False, span=self._span(meta))

    def vertex_not_typed(self, meta, children):
        name, kind = children
        return VertexType(name=str(name), kind=str(kind), negated=True, span=self._span(meta))

    # -- conditions -----------------------------------------------------------------------------
    def call(self, meta, children):
        name, *args = children
        return Call(name=str(name), args=tuple(str(a) for a in args), span=self._tok(name))

    def compare(self, meta, children):
        left, op, right = children
        return Compare(op=str(op), left=left, right=int(str(right)), span=left.span)

    def not_expr(self, meta, children):
        return Not(operand=children[0], span=self._span(meta))

    def and_expr(self, meta, children):
        left, right = children
        return And(left=left, right=right, span=left.span)

    def or_expr(self, meta, children):
        left, right = children
        return Or(left=left, right=right, span=left.span)

    # -- replacement ----------------------------------------------------------------------------
    def replace_block(self, meta, children):
        return list(children)

    def weights(self, meta, children):
        return tuple(children)

    def weight(self, meta, children):
        name, number = children
        text = str(number)
        if "/" in text and int(text.split("/", 1)[1]) == 0:
            raise DslSyntaxError(self.path, number.line, number.column, f"weight {text} divides by zero")
        return (str(name), Fraction(text))

    def on_vertex(self, meta, children):
        name, u, v, weights = children
        return ("vertex", NewVertex(str(name), weights, (str(u), str(v)), self._span(meta)))

    def inner_vertex(self, meta, children):
        name, weights = children
        return ("vertex", NewVertex(str(name), weights, None, self._span(meta)))

    def collapse_strip(self, meta, children):
        return ("action", Action("collapse_strip", tuple(str(c) for c in children), self._span(meta)))

    def collapse_strip_keeping(self, meta, children):
        return ("action", Action("collapse_strip_keeping", tuple(str(c) for c in children), self._span(meta)))

    def add_strip(self, meta, children):
        return ("action", Action("add_strip", (str(children[0]),), self._span(meta)))

    def split_strip(self, meta, children):
        return ("action", Action("split_strip", tuple(str(c) for c in children), self._span(meta)))


def _combine_changes(changes: list) -> "TopologyChange | None":
    """One declared change from a rule's declarations; contradicting declarations are refused."""
    if not changes:
        return None
    explicit = [c for c in changes if c.boundaries is None]
    implied = [c for c in changes if c.boundaries is not None]
    if len(explicit) > 1:
        raise DslSemanticError.at(explicit[1].span, "`changes euler by` is declared twice")
    euler = sum(c.euler for c in implied)
    boundaries = sum(c.boundaries for c in implied) if implied else None
    genus = sum(c.genus for c in implied) if implied else None
    if explicit and implied and explicit[0].euler != euler:
        raise DslSemanticError.at(
            explicit[0].span,
            f"`changes euler by {explicit[0].euler}` contradicts the other declarations, which change chi by {euler}",
        )
    span = (explicit or implied)[0].span
    return TopologyChange(explicit[0].euler if explicit else euler, boundaries, genus, span)
