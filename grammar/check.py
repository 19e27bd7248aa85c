"""Static soundness checks of a rule, run once when it is loaded.

`check_rule` refuses, with a `DslSemanticError` located at the offending construct, any rule
whose application could break the mesh locally. A rule that passes can only leave *neighbouring*
faces with extra vertices (its ``on`` vertices), which the global propagation repairs.

The checks
----------
1. **Names.** Every name is bound before use (matched names, then new vertices in order); new
   vertices do not reuse matched names; no duplicates; keywords are not names; weights refer to
   bound names only and are all > 0.
2. **Anchor and kind.** The first match item is a face or an edge pattern. An edge-anchored rule
   replaces with strip actions only. A face rule either rewrites faces (new faces, maybe new
   vertices) or runs strip actions only. Action arguments are an edge of the match.
3. **Matched region.** A quad has 4 distinct names; a pseudo-quad 3, the pole among them. Each
   later face shares an edge with an earlier one, traversed the other way; no directed edge is used
   twice; the faces form a disc (one boundary loop, connected, no pinched vertex, V - E + F = 1).
4. **``on (u, v)``.** ``u - v`` is a side of the matched region's boundary walk (either direction;
   normalised to the walk's direction by `normalise_rule`); the weights are on u and v only, both
   present. Vertices of one side are ordered by ``t = w_v / (w_u + w_v)``; equal ``t`` is refused.
5. **Replacement.** New faces are quads or pseudo-quads as above; they tile a disc (every directed
   edge at most once, connected, no pinch, V - E + F = 1) whose boundary loop is, cyclically, the
   matched boundary walk with each side's ``on`` vertices inserted in ``t`` order; every new vertex
   is used by a face and every matched vertex appears in the replacement.
6. **Vocabulary.** Predicates, their arities, vertex and edge types are known; a number-valued
   call (``valence``) must be compared and a truth-valued one must not be.

Examples
--------
>>> from topofind.grammar import parse_rules, check_rule, DslSemanticError
>>> [k] = parse_rules('''rule K "split" { match { face (a b c d); }
...   replace { vertex e on (a, b) = [a:1, b:1]; vertex f on (c, d) = [c:1, d:1];
...             face (a e f d); face (e b c f); } }''')
>>> check_rule(k).summary()
'ab:1 cd:1'
>>> [bad] = parse_rules('''rule X "clockwise" { match { face (a b c d); }
...   replace { face (a d c b); } }''', check=False)
>>> check_rule(bad)
Traceback (most recent call last):
...
topofind.grammar.errors.DslSemanticError: <string>:2:13: the new faces' boundary runs a -> d, but the matched boundary runs a -> b (the new faces are clockwise; list their vertices counter-clockwise)
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from fractions import Fraction

from networkx.utils import UnionFind

from .ast import (
    ACTIONS,
    EDGE_TYPES,
    POLYEDGE_PREDICATES,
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
    PolyedgePattern,
    Rule,
    SourceSpan,
    VertexType,
)
from .errors import DslSemanticError

__all__ = ["check_rule", "normalise_rule", "RuleShape", "KEYWORDS", "MAX_CONDITION_DEPTH"]

KEYWORDS = frozenset(
    "rule match where forbid require replace face edge vertex on not and or collapse split strip "
    "polyedge add along keeping boundaries changes euler by adds handle".split()
)
MAX_CONDITION_DEPTH = 100
COMPARISONS = ("==", "!=", "<", "<=", ">", ">=")

_RULE_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


@dataclass(frozen=True)
class RuleShape:
    """What `check_rule` learnt about a rule.

    Attributes
    ----------
    anchor : tuple of str
        The names bound by a site ``(u, v)``.
    boundary : tuple of str
        The matched region's boundary walk, counter-clockwise (empty for edge-anchored rules).
    insertions : tuple
        ``((u, v), (names...))`` for every boundary side that receives ``on`` vertices, in walk
        order; the names are ordered from ``u`` to ``v``.
    """

    anchor: tuple[str, str]
    boundary: tuple[str, ...]
    insertions: tuple[tuple[tuple[str, str], tuple[str, ...]], ...]

    def side_counts(self) -> dict[tuple[str, str], int]:
        """Number of vertices each side passes to its neighbour, e.g. ``{('a', 'b'): 3}``."""
        return {side: len(names) for side, names in self.insertions}

    def summary(self) -> str:
        """The side counts as text, ``"ab:3 bc:2"`` (``"u-v:k"`` for longer names)."""
        parts = []
        for (u, v), names in self.insertions:
            key = u + v if len(u) == len(v) == 1 else f"{u}-{v}"
            parts.append(f"{key}:{len(names)}")
        return " ".join(parts)


def _edges(cycle: tuple[str, ...]) -> list[tuple[str, str]]:
    return [(cycle[i], cycle[(i + 1) % len(cycle)]) for i in range(len(cycle))]


def _match_boundary_edges(rule: Rule) -> set[tuple[str, str]]:
    dedges = {e for item in rule.match if isinstance(item, FacePattern) for e in _edges(item.cycle)}
    return {(u, v) for (u, v) in dedges if (v, u) not in dedges}


def normalise_rule(rule: Rule) -> Rule:
    """Return the rule with every ``on (u, v)`` written in the matched boundary's direction.

    Sides that are not on the boundary are left as written (`check_rule` refuses them).

    Examples
    --------
    >>> from topofind.grammar import parse_rules
    >>> [k] = parse_rules('''rule K "split" { match { face (a b c d); } replace {
    ...   vertex e on (b, a) = [a:1, b:1]; vertex f on (d, c) = [d:1, c:1];
    ...   face (a e f d); face (e b c f); } }''')
    >>> [v.on for v in k.new_vertices]
    [('a', 'b'), ('c', 'd')]
    """
    if not any(v.on is not None for v in rule.new_vertices):
        return rule
    boundary = _match_boundary_edges(rule)
    changed = False
    vertices = []
    for vertex in rule.new_vertices:
        if vertex.on is not None and tuple(vertex.on) not in boundary and (vertex.on[1], vertex.on[0]) in boundary:
            vertex = dataclasses.replace(vertex, on=(vertex.on[1], vertex.on[0]))
            changed = True
        vertices.append(vertex)
    return dataclasses.replace(rule, new_vertices=tuple(vertices)) if changed else rule


def check_rule(rule: Rule) -> RuleShape:
    """Check a rule for static soundness (see the module docstring for the list of checks).

    Parameters
    ----------
    rule : Rule
        A parsed rule (``on`` sides may be written in either direction).

    Returns
    -------
    RuleShape
        The matched boundary walk and the per-side insertions.

    Raises
    ------
    DslSemanticError
        At the first offending construct, with the reason.

    Examples
    --------
    >>> from topofind.grammar import load_library, check_rule
    >>> check_rule(load_library()["D"]).summary()
    'ab:3 bc:2 cd:1 da:2'
    """
    return _Checker(rule).run()


def _fmt(x) -> str:
    return str(x)


class _Checker:
    def __init__(self, rule: Rule) -> None:
        self.rule = rule
        self.bound: dict[str, SourceSpan] = {}
        self.face_edges: dict[tuple[str, str], SourceSpan] = {}  # directed edges of matched faces
        self.walk: list[str] = []
        self.polyedges: set[str] = set()  # names bound by `polyedge p;`

    # -- helpers --------------------------------------------------------------------------------
    def fail(self, span, message: str):
        if not isinstance(span, SourceSpan):
            span = self.rule.span
        raise DslSemanticError.at(span, message)

    def name(self, name, span, what: str = "a name") -> None:
        if not isinstance(name, str) or not _NAME.fullmatch(name):
            self.fail(span, f"{name!r} is not a valid name for {what}")
        if name in KEYWORDS:
            self.fail(span, f"'{name}' is a keyword and cannot be used as a name")

    def _match_edges_undirected(self) -> set[frozenset]:
        edges = {frozenset(e) for e in self.face_edges}
        first = self.rule.match[0]
        if isinstance(first, EdgePattern):
            edges.add(frozenset((first.u, first.v)))
        return edges

    # -- main -----------------------------------------------------------------------------------
    def run(self) -> RuleShape:
        rule = self.rule
        self.header()
        edge_rule = self.match()
        self.condition(rule.where, self.bound, "the rule's condition")
        for kind, blocks in (("forbid", rule.forbid), ("require", rule.require)):
            for block in blocks:
                self.block(block, kind)
        insertions = self.replace(edge_rule)
        anchor = rule.anchor
        return RuleShape(anchor=anchor, boundary=tuple(self.walk), insertions=insertions)

    def header(self) -> None:
        rule = self.rule
        if not isinstance(rule.name, str) or not _RULE_NAME.fullmatch(rule.name):
            self.fail(rule.span, f"{rule.name!r} is not a valid rule name (a letter, then letters, digits or '_')")
        desc = rule.description
        if not isinstance(desc, str) or not desc.strip():
            self.fail(rule.span, f"rule '{rule.name}' needs a description")
        if "\n" in desc or '"' in desc:
            self.fail(rule.span, "a description is one line without '\"'")

    # -- match ----------------------------------------------------------------------------------
    def face_shape(self, cycle, pole, span, what: str) -> None:
        if not isinstance(cycle, (tuple, list)) or not cycle:
            self.fail(span, f"{what} has no vertices")
        for n in cycle:
            self.name(n, span, "a vertex")
        if pole is None:
            if len(cycle) != 4:
                self.fail(
                    span,
                    f"{what} has {len(cycle)} vertices: a quad has 4, a pseudo-quad 3 with its pole marked '@'",
                )
        else:
            if len(cycle) != 3:
                self.fail(span, f"{what} has {len(cycle)} vertices, but a pseudo-quad has 3, one of them the pole '@'")
            if pole not in cycle:
                self.fail(span, f"the pole '{pole}' is not a vertex of {what}")
        seen = set()
        for n in cycle:
            if n in seen:
                self.fail(span, f"vertex '{n}' appears twice in {what}")
            seen.add(n)

    def match(self) -> bool:
        rule = self.rule
        if not isinstance(rule.match, (tuple, list)) or not rule.match:
            self.fail(rule.span, "the match block is empty: it needs a face or an edge pattern first")
        first = rule.match[0]
        if not isinstance(first, (FacePattern, EdgePattern, PolyedgePattern)):
            self.fail(getattr(first, "span", None), "the first match item must be a face, an edge or a polyedge pattern (it gives the anchor)")
        if isinstance(first, PolyedgePattern):
            return self.polyedge_match()
        edge_rule = isinstance(first, EdgePattern)
        faces: list[FacePattern] = []
        typed: list = []
        for index, item in enumerate(rule.match):
            if isinstance(item, FacePattern):
                if edge_rule:
                    self.fail(item.span, "an edge-anchored rule matches only its edge; put face conditions in a require or forbid block")
                self.face_shape(item.cycle, item.pole, item.span, "a matched face")
                edges = _edges(item.cycle)
                if faces and not any((v, u) in self.face_edges for (u, v) in edges):
                    self.fail(
                        item.span,
                        "this face shares no edge with the faces before it; each later face must share an "
                        "edge with an earlier one, traversed the other way (all faces counter-clockwise)",
                    )
                for u, v in edges:
                    if (u, v) in self.face_edges:
                        self.fail(
                            item.span,
                            f"the edge {u}->{v} is traversed by two matched faces (also at {self.face_edges[(u, v)]}); "
                            f"faces sharing an edge traverse it in opposite directions",
                        )
                for u, v in edges:
                    self.face_edges[(u, v)] = item.span
                for n in item.cycle:
                    self.bound.setdefault(n, item.span)
                faces.append(item)
            elif isinstance(item, EdgePattern):
                if index > 0:
                    self.fail(
                        item.span,
                        "`edge (u v);` without a type may only be the first match item (an edge anchor); "
                        "to constrain an edge write `edge (u v) : boundary;` or `: interior`",
                    )
                self.name(item.u, item.span)
                self.name(item.v, item.span)
                if item.u == item.v:
                    self.fail(item.span, f"an edge joins two different vertices, not '{item.u}' to itself")
                self.bound[item.u] = item.span
                self.bound[item.v] = item.span
            elif isinstance(item, (EdgeType, VertexType)):
                self.typed_item(item, self.bound, "the match")
                typed.append(item)
            elif isinstance(item, PolyedgePattern):
                self.fail(item.span, "`polyedge p;` may only be the first and only match item (the site is the polyedge)")
            else:
                self.fail(getattr(item, "span", None), f"{type(item).__name__} cannot appear in a match")
        known = self._match_edges_undirected()
        for item in typed:
            if isinstance(item, EdgeType) and frozenset((item.u, item.v)) not in known:
                self.fail(item.span, f"{item.u}-{item.v} is not an edge of the match")
        if faces:
            self.walk = _DiscCheck(self, faces, "the matched faces").boundary(start=faces[0].cycle)
        return edge_rule

    def polyedge_match(self) -> bool:
        first, *rest = self.rule.match
        self.name(first.name, first.span, "a polyedge")
        if rest:
            self.fail(rest[0].span, "a polyedge rule matches only its polyedge; put conditions in `where` lines")
        if self.rule.forbid or self.rule.require:
            span = (self.rule.forbid or self.rule.require)[0].span
            self.fail(span, "a polyedge rule has no forbid or require blocks; use `where closed(p);` and the like")
        self.bound[first.name] = first.span
        self.polyedges.add(first.name)
        return True

    def typed_item(self, item, names: dict, where: str) -> None:
        if isinstance(item, VertexType):
            if item.name not in names:
                self.fail(item.span, f"unknown name '{item.name}': a vertex type applies to a name bound before it in {where}")
            if item.kind not in VERTEX_TYPES:
                self.fail(item.span, f"unknown vertex type '{item.kind}' (known: {', '.join(VERTEX_TYPES)})")
        else:
            for n in (item.u, item.v):
                if n not in names:
                    self.fail(item.span, f"unknown name '{n}': an edge type applies to names bound before it in {where}")
            if item.u == item.v:
                self.fail(item.span, f"an edge joins two different vertices, not '{item.u}' to itself")
            if item.kind not in EDGE_TYPES:
                self.fail(item.span, f"unknown edge type '{item.kind}' (known: {', '.join(EDGE_TYPES)})")

    # -- conditions -----------------------------------------------------------------------------
    def condition(self, expr, names: dict, where: str) -> None:
        if expr is None:
            return
        stack = [(expr, 1)]
        while stack:
            node, depth = stack.pop()
            span = getattr(node, "span", None)
            if depth > MAX_CONDITION_DEPTH:
                self.fail(span, f"condition nested too deeply (more than {MAX_CONDITION_DEPTH} levels)")
            if isinstance(node, (And, Or)):
                stack.append((node.right, depth + 1))
                stack.append((node.left, depth + 1))
            elif isinstance(node, Not):
                stack.append((node.operand, depth + 1))
            elif isinstance(node, Compare):
                if node.op not in COMPARISONS:
                    self.fail(span, f"unknown comparison '{node.op}'")
                if not isinstance(node.left, Call):
                    self.fail(span, "a comparison compares a number-valued call with an integer")
                returns_int = self.call(node.left, names, where)
                if not returns_int:
                    self.fail(
                        node.left.span,
                        f"{node.left.name}() is a truth value and cannot be compared; "
                        f"write `{node.left.name}(...)` or `not {node.left.name}(...)`",
                    )
                if isinstance(node.right, bool) or not isinstance(node.right, int):
                    self.fail(span, "a comparison compares with an integer")
            elif isinstance(node, Call):
                if self.call(node, names, where):
                    self.fail(span, f"{node.name}() gives a number, not a truth value; compare it, e.g. `{node.name}(...) >= 4`")
            else:
                self.fail(span, f"{type(node).__name__} is not a condition")

    def call(self, node: Call, names: dict, where: str) -> bool:
        if node.name not in PREDICATES:
            self.fail(node.span, f"unknown predicate '{node.name}' (known: {', '.join(PREDICATES)})")
        arities, returns_int = PREDICATES[node.name]
        if len(node.args) not in arities:
            want = " or ".join(str(a) for a in arities)
            self.fail(node.span, f"{node.name}() takes {want} argument(s), not {len(node.args)}")
        for arg in node.args:
            if arg not in names:
                self.fail(node.span, f"unknown name '{arg}' in {where}")
            if (node.name in POLYEDGE_PREDICATES) != (arg in self.polyedges):
                if arg in self.polyedges:
                    self.fail(node.span, f"'{arg}' is a polyedge; {node.name}() takes vertices (polyedge predicates: {', '.join(POLYEDGE_PREDICATES)})")
                self.fail(node.span, f"{node.name}() takes a polyedge, and '{arg}' is a vertex")
        return returns_int

    # -- application conditions -----------------------------------------------------------------
    def block(self, block: Block, kind: str) -> None:
        if not isinstance(block, Block):
            self.fail(getattr(block, "span", None), f"a {kind} entry must be a block")
        if not block.patterns and block.where is None:
            self.fail(block.span, f"the {kind} block is empty")
        names = dict(self.bound)
        dedges = dict(self.face_edges)
        known = self._match_edges_undirected()
        typed = []
        for item in block.patterns:
            if isinstance(item, FacePattern):
                self.face_shape(item.cycle, item.pole, item.span, f"a face of the {kind} block")
                if not any(u in names and v in names for u, v in _edges(item.cycle)):
                    self.fail(
                        item.span,
                        f"a face in a {kind} block must share an edge with what is bound before it "
                        f"(two consecutive names already bound), so that it can be reached from the match",
                    )
                for u, v in _edges(item.cycle):
                    if (u, v) in dedges:
                        self.fail(
                            item.span,
                            f"the edge {u}->{v} already belongs to the face at {dedges[(u, v)]}, so this face can never match",
                        )
                    dedges[(u, v)] = item.span
                    known.add(frozenset((u, v)))
                for n in item.cycle:
                    names.setdefault(n, item.span)
            elif isinstance(item, (EdgeType, VertexType)):
                self.typed_item(item, names, f"the {kind} block")
                typed.append(item)
            elif isinstance(item, EdgePattern):
                self.fail(item.span, f"`edge (u v);` without a type is not allowed in a {kind} block; add `: boundary` or `: interior`")
            else:
                self.fail(getattr(item, "span", None), f"{type(item).__name__} cannot appear in a {kind} block")
        for item in typed:
            if isinstance(item, EdgeType) and frozenset((item.u, item.v)) not in known:
                self.fail(item.span, f"{item.u}-{item.v} is not an edge of the match or of the {kind} block")
        self.condition(block.where, names, f"the {kind} block")

    # -- replacement ----------------------------------------------------------------------------
    def replace(self, edge_rule: bool):
        rule = self.rule
        vertices, faces, actions = rule.new_vertices, rule.new_faces, rule.actions
        if self.polyedges:
            if vertices or faces or not actions:
                self.fail((vertices + faces)[0].span if vertices or faces else rule.span,
                          "a polyedge rule replaces with `add strip along p;` only")
            for action in actions:
                if action.name != "add_strip":
                    self.fail(action.span, f"a polyedge rule can only add a strip along its polyedge, not {action.name}")
                if len(action.args) != 1 or action.args[0] not in self.polyedges:
                    self.fail(action.span, f"`add strip along {', '.join(action.args)};` needs the rule's polyedge name")
            if rule.changes is not None:
                self.fail(rule.changes.span, "adding a strip never changes the topology; remove the declaration")
            return ()
        if rule.changes is not None and (edge_rule or actions):
            self.fail(rule.changes.span, "only a rule that rewrites faces can declare a change of topology")
        if edge_rule:
            if not actions:
                self.fail(rule.span, "an edge-anchored rule must replace with `collapse strip (u, v);` or `split strip (u, v);`")
            if vertices or faces:
                self.fail((vertices + faces)[0].span, "an edge-anchored rule only runs strip actions; it cannot create vertices or faces")
        else:
            if actions and (vertices or faces):
                self.fail(actions[0].span, "a face rule either rewrites its faces or runs strip actions, not both")
            if not actions and not faces:
                self.fail(vertices[0].span if vertices else rule.span, "the replacement has no faces: the matched faces would leave a hole")
        known = self._match_edges_undirected()
        for action in actions:
            self.action(action, known)
        if actions:
            return ()
        return self.rewrite(vertices, faces)

    def action(self, action: Action, known) -> None:
        if not isinstance(action, Action):
            self.fail(getattr(action, "span", None), "not an action")
        if action.name not in ACTIONS:
            self.fail(action.span, f"unknown action '{action.name}' (known: {', '.join(ACTIONS)})")
        if action.name == "add_strip":
            self.fail(action.span, "`add strip along p;` needs a polyedge rule: `match { polyedge p; }`")
        if len(action.args) != 2:
            self.fail(action.span, f"{action.name} takes an edge (u, v), not {len(action.args)} name(s)")
        u, v = action.args
        for n in (u, v):
            if n not in self.bound:
                self.fail(action.span, f"unknown name '{n}': a strip action takes an edge of the match")
        if u == v or frozenset((u, v)) not in known:
            self.fail(action.span, f"{u}-{v} is not an edge of the match")

    def rewrite(self, vertices, faces):  # noqa: C901 - over the limit; to split (docs/architecture.md)
        rule = self.rule
        walk = self.walk
        walk_edges = {(walk[i], walk[(i + 1) % len(walk)]) for i in range(len(walk))}
        defined = dict(self.bound)
        new_spans: dict[str, SourceSpan] = {}
        later = {v.name for v in vertices if isinstance(v, NewVertex)}
        per_side: dict[tuple[str, str], list[tuple[Fraction, NewVertex]]] = {}
        for vertex in vertices:
            if not isinstance(vertex, NewVertex):
                self.fail(getattr(vertex, "span", None), "not a new vertex")
            span = vertex.span
            self.name(vertex.name, span, "a new vertex")
            if vertex.name in self.bound:
                self.fail(span, f"new vertex '{vertex.name}' reuses a matched name (bound at {self.bound[vertex.name]})")
            if vertex.name in new_spans:
                self.fail(span, f"vertex '{vertex.name}' is declared twice (first at {new_spans[vertex.name]})")
            if not vertex.weights:
                self.fail(span, f"new vertex '{vertex.name}' needs at least one weight")
            weights: dict[str, Fraction] = {}
            for entry in vertex.weights:
                if not isinstance(entry, tuple) or len(entry) != 2:
                    self.fail(span, "a weight is a pair (name, number)")
                n, w = entry
                if n in weights:
                    self.fail(span, f"'{n}' is weighted twice in vertex '{vertex.name}'")
                if n not in defined:
                    if n == vertex.name:
                        self.fail(span, f"vertex '{vertex.name}' cannot be weighted on itself")
                    if n in later:
                        self.fail(span, f"'{n}' is used before it is declared")
                    self.fail(span, f"unknown name '{n}' in the weights of '{vertex.name}'")
                if isinstance(w, bool) or not isinstance(w, (int, Fraction)) or w <= 0:
                    self.fail(span, f"the weight of '{n}' in vertex '{vertex.name}' must be positive, not {_fmt(w)}")
                weights[n] = Fraction(w)
            if vertex.on is not None:
                if not isinstance(vertex.on, tuple) or len(vertex.on) != 2:
                    self.fail(span, "`on` takes a side (u, v)")
                u, v = vertex.on
                for n in (u, v):
                    if n not in self.bound:
                        self.fail(span, f"on ({u}, {v}): '{n}' is not a matched vertex")
                if (u, v) in walk_edges:
                    side = (u, v)
                elif (v, u) in walk_edges:
                    side = (v, u)
                else:
                    sides = ", ".join(f"{walk[i]}-{walk[(i + 1) % len(walk)]}" for i in range(len(walk)))
                    self.fail(span, f"({u}, {v}) is not a side of the matched region's boundary (its sides: {sides})")
                if set(weights) != {u, v}:
                    self.fail(span, f"a vertex on ({u}, {v}) is weighted on {u} and {v} only, and on both")
                t = weights[side[1]] / (weights[side[0]] + weights[side[1]])
                per_side.setdefault(side, []).append((t, vertex))
            defined[vertex.name] = span
            new_spans[vertex.name] = span

        insertions = []
        expected: list[str] = []
        for i, u in enumerate(walk):
            side = (u, walk[(i + 1) % len(walk)])
            expected.append(u)
            entries = sorted(per_side.get(side, []), key=lambda tv: tv[0])
            for (t0, v0), (t1, v1) in zip(entries, entries[1:]):
                if t0 == t1:
                    self.fail(v1.span, f"'{v0.name}' and '{v1.name}' are at the same place on side {side[0]}-{side[1]} (t = {t1})")
            if entries:
                names = tuple(v.name for _, v in entries)
                insertions.append((side, names))
                expected.extend(names)

        usable = set(defined)
        used: set[str] = set()
        edges: dict[tuple[str, str], SourceSpan] = {}
        for face in faces:
            if not isinstance(face, NewFace):
                self.fail(getattr(face, "span", None), "not a new face")
            self.face_shape(face.cycle, face.pole, face.span, "a new face")
            for n in face.cycle:
                if n not in usable:
                    self.fail(face.span, f"unknown name '{n}': a new face uses matched names and new vertices")
                vspan = new_spans.get(n)
                if vspan is not None and vspan.path == face.span.path and (face.span.line, face.span.column) < (vspan.line, vspan.column):
                    self.fail(face.span, f"'{n}' is used before it is declared (at {vspan})")
            for u, v in _edges(face.cycle):
                if (u, v) in edges:
                    self.fail(
                        face.span,
                        f"the edge {u}->{v} is used by two new faces (also at {edges[(u, v)]}); faces sharing an edge "
                        f"traverse it in opposite directions (are all faces counter-clockwise?)",
                    )
                edges[(u, v)] = face.span
            used.update(face.cycle)
        for vertex in vertices:
            if vertex.name not in used:
                self.fail(vertex.span, f"new vertex '{vertex.name}' is used by no face")
        for n, span in self.bound.items():
            if n not in used:
                self.fail(span, f"matched vertex '{n}' disappears: every matched vertex must appear in the replacement")

        disc = _DiscCheck(self, list(faces), "the new faces", rule.changes)
        got = disc.boundary(start=tuple(expected))
        self.compare_boundaries(expected, got, disc)
        return tuple(insertions)

    def compare_boundaries(self, expected: list[str], got: list[str], disc: "_DiscCheck") -> None:
        n = len(expected)
        if got and got[0] == expected[0] and got == expected:
            return
        succ = disc.succ
        reversed_ok = len(got) == n and [expected[0]] + expected[:0:-1] == got
        hint = " (the new faces are clockwise; list their vertices counter-clockwise)" if reversed_ok else ""
        for i in range(n):
            u, want = expected[i], expected[(i + 1) % n]
            have = succ.get(u)
            if have is None:
                self.fail(
                    self.rule.span if not disc.faces else disc.faces[0].span,
                    f"'{u}' is not on the boundary of the new faces, but it is on the matched boundary" + hint,
                )
            if have != want:
                self.fail(
                    disc.edge_span.get((u, have), self.rule.span),
                    f"the new faces' boundary runs {u} -> {have}, but the matched boundary"
                    f"{' with its `on` vertices' if len(expected) > len(self.walk) else ''} runs {u} -> {want}" + hint,
                )
        if len(got) != n:  # pragma: no cover - the loop above finds the difference
            self.fail(disc.faces[0].span, "the new faces' boundary differs from the matched boundary")


class _DiscCheck:
    """Check that faces (ccw cycles, each directed edge at most once) tile a disc."""

    def __init__(self, checker: _Checker, faces, what: str, changes=None) -> None:
        self.checker = checker
        self.changes = changes  # a declared TopologyChange: the faces tile a disc changed by it
        self.faces = faces
        self.what = what
        self.edge_span: dict[tuple[str, str], SourceSpan] = {}
        for face in faces:
            for e in _edges(face.cycle):
                self.edge_span[e] = face.span
        self.succ: dict[str, str] = {}

    def fail(self, span, message):
        self.checker.fail(span, message)

    def boundary(self, start) -> list[str]:  # noqa: C901 - over the limit; to split (docs/architecture.md)
        faces, what = self.faces, self.what
        free = [(u, v) for (u, v) in self.edge_span if (v, u) not in self.edge_span]
        if not free:
            self.fail(faces[0].span, f"{what} close up on themselves: they have no boundary")
        succ = self.succ
        for u, v in free:
            if u in succ:
                self.fail(self.edge_span[(u, v)], f"{what} do not form a disc: the boundary passes twice through '{u}'")
            succ[u] = v
        first = next((n for n in start if n in succ), free[0][0])
        loop = [first]
        while True:
            nxt = succ[loop[-1]]
            if nxt == first:
                break
            loop.append(nxt)
            if len(loop) > len(succ):  # pragma: no cover - succ is injective, so this cannot loop forever
                break
        changes = self.changes
        want_loops = 1 if changes is None else (None if changes.boundaries is None else 1 + changes.boundaries)
        n_loops = self._count_loops(succ)
        if want_loops is not None and n_loops != want_loops:
            stray = next((u for u in succ if u not in set(loop)), loop[0])
            if changes is None:
                self.fail(self.edge_span[(stray, succ[stray])], f"{what} do not form a disc: their boundary has more than one loop (a hole?); declare it with `adds boundary;`")
            self.fail(changes.span, f"{what} have {n_loops} boundary loop(s), but the declared change gives {want_loops}")
        # connected through shared edges
        pieces = UnionFind(range(len(faces)))
        by_edge: dict[frozenset, int] = {}
        around: dict[str, list[int]] = {}
        for i, face in enumerate(faces):
            for n in face.cycle:
                around.setdefault(n, []).append(i)
            for e in _edges(face.cycle):
                key = frozenset(e)
                if key in by_edge:
                    pieces.union(i, by_edge[key])
                else:
                    by_edge[key] = i
        n_pieces = len(list(pieces.to_sets()))
        if n_pieces > 1:
            self.fail(faces[-1].span, f"{what} fall into {n_pieces} separate pieces; they must form one disc")
        # no pinched vertex: the faces around each vertex are connected through edges at that vertex
        for n, idx in around.items():
            if len(idx) < 2:
                continue
            fan = UnionFind(idx)
            seen: dict[frozenset, int] = {}
            for i in idx:
                for e in _edges(faces[i].cycle):
                    if n in e:
                        key = frozenset(e)
                        if key in seen:
                            fan.union(i, seen[key])
                        else:
                            seen[key] = i
            if len(list(fan.to_sets())) > 1:
                self.fail(faces[idx[-1]].span, f"{what} do not form a disc: they only touch at vertex '{n}'")
        vertices = set(around)
        chi = len(vertices) - len(by_edge) + len(faces)
        if changes is not None:
            if chi != 1 + changes.euler:
                self.fail(changes.span, f"{what} have V - E + F = {chi}: a disc has 1, so they change chi by {chi - 1}, not by the declared {changes.euler}")
        elif chi != 1:
            self.fail(faces[0].span, f"{what} do not form a disc: V - E + F = {chi}, a disc has 1 (a rule that changes the topology declares it: `changes euler by {chi - 1};`)")
        return loop

    @staticmethod
    def _count_loops(succ: dict) -> int:
        seen: set = set()
        loops = 0
        for start in succ:
            if start in seen:
                continue
            loops += 1
            u = start
            while u not in seen:
                seen.add(u)
                u = succ[u]
        return loops
