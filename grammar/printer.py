"""Pretty-printer: rule AST -> rule text, such that parsing the text gives the same AST.

``parse_rules(format_rules(rules))`` equals ``rules`` up to source positions (`without_spans`).
Conditions are printed with the fewest parentheses that keep their structure; all ``where`` lines
of a rule are printed as one line (the parser ANDs them, which gives the same tree).

Examples
--------
>>> from topofind.grammar import parse_rules
>>> from topofind.grammar.printer import format_rule
>>> [j] = parse_rules('rule J "collapse" {match{edge(a b);} replace{collapse strip(a,b);}}')
>>> print(format_rule(j))
rule J "collapse" {
    match {
        edge (a b);
    }
    replace {
        collapse strip (a, b);
    }
}
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

from .ast import (
    And,
    Block,
    Call,
    Compare,
    EdgePattern,
    EdgeType,
    FacePattern,
    Not,
    Or,
    PolyedgePattern,
    Rule,
    SourceSpan,
    VertexType,
)

__all__ = ["format_rule", "format_rules", "format_expr", "without_spans", "NO_SPAN"]

NO_SPAN = SourceSpan("", 0, 0)
_ACTION_WORDS = {"collapse_strip": "collapse strip", "split_strip": "split strip"}
_INDENT = "    "

# precedence levels: or = 1, and = 2, not = 3, atom (call / comparison) = 4
_LEVEL = {Or: 1, And: 2, Not: 3, Compare: 4, Call: 4}


def _call(call: Call) -> str:
    return f"{call.name}({', '.join(call.args)})"


def format_expr(expr) -> str:
    """Format a condition with minimal parentheses (iteratively, so deep trees are fine).

    Examples
    --------
    >>> from topofind.grammar.ast import And, Or, Call, Not
    >>> s = NO_SPAN
    >>> p, q, r = (Call(n, ("a",), s) for n in ("pole", "corner", "boundary"))
    >>> format_expr(And(Or(p, q, s), Not(r, s), s))
    '(pole(a) or corner(a)) and not boundary(a)'
    """
    # Each work item is either a string to emit or (node, minimum level it must print at).
    out: list[str] = []
    stack: list = [(expr, 0)]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
            continue
        node, need = item
        level = _LEVEL.get(type(node), 4)
        parts: list = []
        if isinstance(node, Or):
            parts = [(node.left, 1), " or ", (node.right, 2)]
        elif isinstance(node, And):
            parts = [(node.left, 2), " and ", (node.right, 3)]
        elif isinstance(node, Not):
            parts = ["not ", (node.operand, 3)]
        elif isinstance(node, Compare):
            parts = [f"{_call(node.left)} {node.op} {node.right}"]
        elif isinstance(node, Call):
            parts = [_call(node)]
        else:
            raise TypeError(f"not a condition: {node!r}")
        if level < need:
            parts = ["(", *parts, ")"]
        stack.extend(reversed(parts))
    return "".join(out)


def _cycle(cycle, pole) -> str:
    marked = cycle.index(pole) if pole in cycle else -1  # one '@' only, even if a name repeats
    return "(" + " ".join(f"{n}@" if i == marked else n for i, n in enumerate(cycle)) + ")"


def _weight(w) -> str:
    w = Fraction(w)
    return str(w.numerator) if w.denominator == 1 else f"{w.numerator}/{w.denominator}"


def _pattern(item) -> str:
    if isinstance(item, FacePattern):
        return f"face {_cycle(item.cycle, item.pole)};"
    if isinstance(item, EdgePattern):
        return f"edge ({item.u} {item.v});"
    if isinstance(item, PolyedgePattern):
        return f"polyedge {item.name};"
    if isinstance(item, EdgeType):
        return f"edge ({item.u} {item.v}) : {item.kind};"
    if isinstance(item, VertexType):
        return f"vertex {item.name} : {'not ' if item.negated else ''}{item.kind};"
    raise TypeError(f"not a pattern: {item!r}")


def _block(keyword: str, block: Block, indent: str) -> list[str]:
    lines = [f"{indent}{keyword} {{"]
    lines += [f"{indent}{_INDENT}{_pattern(p)}" for p in block.patterns]
    if block.where is not None:
        lines.append(f"{indent}{_INDENT}where {format_expr(block.where)};")
    lines.append(f"{indent}}}")
    return lines


def format_rule(rule: Rule) -> str:
    """Format one rule as canonical text (4-space indentation, one item per line)."""
    i1, i2 = _INDENT, _INDENT * 2
    lines = [f'rule {rule.name} "{rule.description}" {{', f"{i1}match {{"]
    lines += [f"{i2}{_pattern(p)}" for p in rule.match]
    lines.append(f"{i1}}}")
    if rule.where is not None:
        lines.append(f"{i1}where {format_expr(rule.where)};")
    lines += [f"{i1}{d}" for d in _declarations(rule.changes)]
    for block in rule.forbid:
        lines += _block("forbid", block, i1)
    for block in rule.require:
        lines += _block("require", block, i1)
    lines.append(f"{i1}replace {{")
    for v in rule.new_vertices:
        on = f" on ({v.on[0]}, {v.on[1]})" if v.on is not None else ""
        weights = ", ".join(f"{n}:{_weight(w)}" for n, w in v.weights)
        lines.append(f"{i2}vertex {v.name}{on} = [{weights}];")
    for f in rule.new_faces:
        lines.append(f"{i2}face {_cycle(f.cycle, f.pole)};")
    for a in rule.actions:
        if a.name == "add_strip":
            lines.append(f"{i2}add strip along {a.args[0]};")
        elif a.name == "collapse_strip_keeping":
            lines.append(f"{i2}collapse strip ({', '.join(a.args)}) keeping boundaries;")
        else:
            lines.append(f"{i2}{_ACTION_WORDS.get(a.name, a.name)} ({', '.join(a.args)});")
    lines.append(f"{i1}}}")
    lines.append("}")
    return "\n".join(lines)


def _declarations(changes) -> list[str]:
    """The declarations of a topology change (`changes euler by`, `adds boundary`, `adds handle`)."""
    if changes is None:
        return []
    if changes.boundaries is None:
        return [f"changes euler by {changes.euler};"]
    return ["adds boundary;"] * changes.boundaries + ["adds handle;"] * changes.genus


def format_rules(rules) -> str:
    """Format several rules, separated by blank lines, ending with a newline."""
    return "\n\n".join(format_rule(r) for r in rules) + "\n"


def without_spans(obj):
    """Return a copy of an AST (rule, list of rules, any node) with every span set to `NO_SPAN`
    and `Rule.source` emptied, for comparing ASTs parsed from different texts.

    Examples
    --------
    >>> from topofind.grammar import parse_rules
    >>> a = parse_rules('rule J "x" { match { edge (a b); } replace { collapse strip (a, b); } }')
    >>> b = parse_rules('rule J "x" {\\n match { edge (a b); }\\n replace { collapse strip (a, b); } }')
    >>> a == b, without_spans(a) == without_spans(b)
    (False, True)
    """
    # Iterative post-order rebuild, so that deep condition trees need no recursion.
    if isinstance(obj, list):
        return [without_spans(x) for x in obj]
    memo: dict[int, object] = {}
    stack = [(obj, False)]
    while stack:
        node, ready = stack.pop()
        if id(node) in memo:
            continue
        children = _children(node)
        if not ready:
            stack.append((node, True))
            stack.extend((c, False) for c in children if id(c) not in memo)
            continue
        memo[id(node)] = _rebuild(node, memo)
    return memo[id(obj)]


def _children(node):
    if isinstance(node, tuple):
        return list(node)
    if dataclasses.is_dataclass(node) and not isinstance(node, (type, SourceSpan)):
        return [getattr(node, f.name) for f in dataclasses.fields(node)]
    return []


def _rebuild(node, memo):
    if isinstance(node, SourceSpan):
        return NO_SPAN
    if isinstance(node, tuple):
        return tuple(memo.get(id(c), c) for c in node)
    if dataclasses.is_dataclass(node) and not isinstance(node, type):
        changes = {}
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            if isinstance(value, SourceSpan):
                changes[f.name] = NO_SPAN
            else:
                changes[f.name] = memo.get(id(value), value)
        if isinstance(node, Rule):
            changes["source"] = ""
        return dataclasses.replace(node, **changes)
    return node
