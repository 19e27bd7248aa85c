"""Plain dataclasses for parsed rules: the contract between the DSL and the engine.

The parser (`topofind.grammar.parser`) turns a ``.rule`` file into these objects; the static checks
(`topofind.grammar.check`) refuse unsound rules; the engine (`topofind.engine.rewrite`) compiles a
`Rule` into a matcher and an applier. Nothing here knows about meshes.

Vocabulary
----------
* A *match* is a list of patterns. The first pattern's first half-edge is the **anchor**: a site
  ``(u, v)`` given by a user binds the first two names of the first pattern to ``u`` and ``v``.
  Corner rules read the tail of the anchor as the corner; edge rules read it as the edge.
* A `FacePattern` is an oriented face cycle (counter-clockwise). With ``pole=None`` it matches a
  quad (4 distinct vertices); with ``pole="p"`` it matches a pseudo-quad, a triangle whose pole is
  ``p`` (written ``face (p@ x y);``).
* A `VertexType` / `EdgeType` constrains already bound names (``vertex a : corner;``,
  ``edge (a b) : boundary;``).
* An `EdgePattern` anchors a rule on an edge without a face (strip rules such as J).
* In the replacement, a `NewVertex` with ``on=(u, v)`` lies on the side ``u -> v`` of the matched
  region; the engine inserts it into the neighbouring face across that side, which triggers the
  global propagation. Its position is the weighted combination of matched vertices.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Union

__all__ = [
    "SourceSpan",
    "FacePattern",
    "EdgePattern",
    "PolyedgePattern",
    "TopologyChange",
    "VertexType",
    "EdgeType",
    "Call",
    "Compare",
    "Not",
    "And",
    "Or",
    "Expr",
    "Block",
    "NewVertex",
    "NewFace",
    "Action",
    "Rule",
    "VERTEX_TYPES",
    "EDGE_TYPES",
    "PREDICATES",
    "ACTIONS",
    "POLYEDGE_PREDICATES",
]


@dataclass(frozen=True)
class SourceSpan:
    """Where a construct starts in its file (1-based line and column)."""

    path: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}"


@dataclass(frozen=True)
class FacePattern:
    cycle: tuple[str, ...]
    pole: str | None
    span: SourceSpan


@dataclass(frozen=True)
class EdgePattern:
    u: str
    v: str
    span: SourceSpan


@dataclass(frozen=True)
class PolyedgePattern:
    """``polyedge p;``: the rule's site is a polyedge ``(k0, ..., kn)`` bound to ``p``."""

    name: str
    span: SourceSpan


@dataclass(frozen=True)
class TopologyChange:
    """A declared change of topology: ``changes euler by -1;``, ``adds boundary;``, ``adds handle;``.

    ``euler`` is the change of V - E + F, ``boundaries`` of the number of boundary loops and
    ``genus`` of the genus (chi = 2 - 2 genus - boundaries). The soundness check accepts a rule
    whose replacement changes the topology only if it declares exactly that change.
    """

    euler: int
    boundaries: int | None
    genus: int | None
    span: SourceSpan


@dataclass(frozen=True)
class VertexType:
    name: str
    kind: str  # one of VERTEX_TYPES
    negated: bool
    span: SourceSpan


@dataclass(frozen=True)
class EdgeType:
    u: str
    v: str
    kind: str  # one of EDGE_TYPES
    span: SourceSpan


@dataclass(frozen=True)
class Call:
    """A predicate or query call: ``valence(a)``, ``boundary(a, b)``, ``same_strip(a, b, c, d)``."""

    name: str
    args: tuple[str, ...]
    span: SourceSpan


@dataclass(frozen=True)
class Compare:
    op: str  # "==", "!=", "<", "<=", ">", ">="
    left: Call
    right: int
    span: SourceSpan


@dataclass(frozen=True)
class Not:
    operand: "Expr"
    span: SourceSpan


@dataclass(frozen=True)
class And:
    left: "Expr"
    right: "Expr"
    span: SourceSpan


@dataclass(frozen=True)
class Or:
    left: "Expr"
    right: "Expr"
    span: SourceSpan


Expr = Union[Call, Compare, Not, And, Or]


@dataclass(frozen=True)
class Block:
    """The body of a ``forbid { }`` or ``require { }`` application condition.

    Its patterns may introduce new names (bound only inside the block); the condition holds when
    the block matches (require) or when it does not (forbid).
    """

    patterns: tuple[Union[FacePattern, VertexType, EdgeType], ...]
    where: Expr | None
    span: SourceSpan


@dataclass(frozen=True)
class NewVertex:
    name: str
    weights: tuple[tuple[str, Fraction], ...]  # (matched or earlier new name, positive weight)
    on: tuple[str, str] | None  # the matched side u -> v it lies on, or None if inside
    span: SourceSpan


@dataclass(frozen=True)
class NewFace:
    cycle: tuple[str, ...]
    pole: str | None
    span: SourceSpan


@dataclass(frozen=True)
class Action:
    """A built-in strip-level operation: ``collapse strip (a, b);``, ``split strip (a, b);``,
    ``collapse strip (a, b) keeping boundaries;`` or ``add strip along p;``."""

    name: str  # one of ACTIONS
    args: tuple[str, ...]
    span: SourceSpan


@dataclass(frozen=True)
class Rule:
    name: str
    description: str
    match: tuple[Union[FacePattern, EdgePattern, VertexType, EdgeType], ...]
    where: Expr | None
    forbid: tuple[Block, ...]
    require: tuple[Block, ...]
    new_vertices: tuple[NewVertex, ...]
    new_faces: tuple[NewFace, ...]
    actions: tuple[Action, ...]
    span: SourceSpan
    source: str = field(default="", compare=False, repr=False)  # the rule's text, for listings
    changes: TopologyChange | None = None  # a declared change of topology (openings, handles)

    @property
    def polyedge_rule(self) -> bool:
        """Whether the site is a polyedge (the first match item is ``polyedge p;``)."""
        return bool(self.match) and isinstance(self.match[0], PolyedgePattern)

    @property
    def anchor(self) -> tuple[str, str]:
        """The names bound by a site ``(u, v)``: the first half-edge of the first pattern."""
        first = self.match[0]
        if isinstance(first, EdgePattern):
            return (first.u, first.v)
        if isinstance(first, PolyedgePattern):
            return (first.name,)
        assert isinstance(first, FacePattern)
        return (first.cycle[0], first.cycle[1])


VERTEX_TYPES = ("interior", "boundary", "corner", "pole", "feature")
EDGE_TYPES = ("interior", "boundary")
# name -> (arities accepted, returns an int (for comparisons) rather than a truth value)
PREDICATES: dict[str, tuple[tuple[int, ...], bool]] = {
    "valence": ((1,), True),
    "boundary": ((1, 2), False),  # vertex on a boundary, or edge u-v on a boundary
    "interior": ((1, 2), False),
    "corner": ((1,), False),  # boundary vertex of valence 2
    "pole": ((1,), False),
    "feature": ((1,), False),
    "singular": ((1,), False),  # valence differs from the regular one (4 inside, 3 on the boundary)
    "same_strip": ((4,), False),  # edges (a, b) and (c, d) lie in one strip
    "closed_strip": ((2,), False),  # the strip through edge (a, b) is closed
    "strip_length": ((2,), True),  # number of faces of the strip through (a, b)
    "adjacent": ((2,), False),  # a and b are joined by an edge (anywhere in the mesh)
    "closed": ((1,), False),  # the polyedge p is closed (k0 == kn)
    "ends_on_boundary": ((1,), False),  # the polyedge p is open and both its ends are on the boundary
    "polyedge_length": ((1,), True),  # the number of edges of the polyedge p
}
POLYEDGE_PREDICATES = ("closed", "ends_on_boundary", "polyedge_length")
ACTIONS = ("collapse_strip", "split_strip", "collapse_strip_keeping", "add_strip")
