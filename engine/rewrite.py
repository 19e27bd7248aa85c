"""Matching and local application of DSL rules (rooted at a half-edge).

A `CompiledRule` turns a parsed `topofind.grammar.ast.Rule` into a fixed walk over the half-edge
map (GP 2-style rooted matching): the site ``(u, v)`` binds the anchor, the first face is the face
traversing ``u -> v``, and each later face is reached through an edge shared with an earlier one.
No search, no backtracking: a one-face rule matches in O(1).

`CompiledRule.rewrite` performs the local part of an application: delete the matched faces, add
the new vertices and faces, insert the ``on (u, v)`` vertices into the neighbours across their
sides (which become n-gons with hanging vertices). The global propagation (`propagation.py`) and
the transaction around both live in `apply.py`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import Callable, Iterator

from topofind.errors import RewriteError
from topofind.grammar import ast

from .attributes import FEATURE, XYZ
from .mesh import MeshError, QuadMesh
from .strips import strip_of_edge

__all__ = ["CompiledRule", "Match", "NoMatch", "compile_rule"]


class NoMatch(RewriteError):
    """The rule does not match at this site; the message says why."""


class _Where:
    """``rule G at (3, 4)``, the start of a refusal's message, formatted only if one is raised."""

    __slots__ = ("name", "u", "v")

    def __init__(self, name: str, u: int, v: int) -> None:
        self.name, self.u, self.v = name, u, v

    def __str__(self) -> str:
        return f"rule {self.name} at ({self.u}, {self.v})"


class Match:
    """A match: the rule, its site, the matched faces, and the bindings of the rule's names.

    Bindings are built on first use: enumerating every match of a big mesh stays cheap.
    """

    __slots__ = ("rule", "site", "faces", "_env", "_names", "_values")

    def __init__(self, rule, site, env, faces, names=None, values=None):
        self.rule, self.site, self.faces = rule, site, faces
        self._env, self._names, self._values = env, names, values

    @property
    def bindings(self) -> dict[str, int]:
        if self._env is None:
            self._env = dict(zip(self._names, self._values))
        return self._env

    def __repr__(self) -> str:
        return f"Match({self.rule.name}@{self.site}, faces={self.faces})"


# ---------------------------------------------------------------------------- predicates


def _pred_boundary(mesh, *vs):
    return mesh.is_boundary_edge(*vs) if len(vs) == 2 else mesh.is_boundary_vertex(vs[0])


def _pred_interior(mesh, *vs):
    return not _pred_boundary(mesh, *vs)


def _pred_singular(mesh, v):
    if mesh.is_pole(v):
        return False
    return mesh.valence(v) != (3 if mesh.is_boundary_vertex(v) else 4)


def _pred_same_strip(mesh, a, b, c, d):
    return frozenset((c, d)) in strip_of_edge(mesh, a, b).edges


PREDICATE_FUNCTIONS: dict[str, Callable] = {
    "valence": lambda mesh, v: mesh.valence(v),
    "boundary": _pred_boundary,
    "interior": _pred_interior,
    "corner": lambda mesh, v: mesh.is_corner(v),
    "pole": lambda mesh, v: mesh.is_pole(v),
    "feature": lambda mesh, v: bool(mesh.vertex[v].get(FEATURE)),
    "singular": _pred_singular,
    "same_strip": _pred_same_strip,
    "closed_strip": lambda mesh, a, b: strip_of_edge(mesh, a, b).closed,
    "strip_length": lambda mesh, a, b: len(strip_of_edge(mesh, a, b)),
    "adjacent": lambda mesh, a, b: mesh.has_edge(a, b),
    "closed": lambda mesh, p: len(p) > 2 and p[0] == p[-1],
    "ends_on_boundary": lambda mesh, p: p[0] != p[-1] and mesh.is_boundary_vertex(p[0]) and mesh.is_boundary_vertex(p[-1]),
    "polyedge_length": lambda mesh, p: len(p) - 1,
}

_CMP = {
    "==": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
}


def _evaluate(expr, mesh: QuadMesh, env: dict[str, int]):
    if isinstance(expr, ast.Call):
        args = []
        for name in expr.args:
            args.append(env[name])
        if expr.name in ("boundary", "interior") and len(args) == 2 and not mesh.has_edge(*args):
            return False
        if expr.name in ("same_strip",) and not (mesh.has_edge(args[0], args[1]) and mesh.has_edge(args[2], args[3])):
            return False
        if expr.name in ("closed_strip", "strip_length") and not mesh.has_edge(*args):
            return False if expr.name == "closed_strip" else 0
        return PREDICATE_FUNCTIONS[expr.name](mesh, *args)
    if isinstance(expr, ast.Compare):
        return _CMP[expr.op](_evaluate(expr.left, mesh, env), expr.right)
    if isinstance(expr, ast.Not):
        return not _evaluate(expr.operand, mesh, env)
    if isinstance(expr, ast.And):
        return _evaluate(expr.left, mesh, env) and _evaluate(expr.right, mesh, env)
    if isinstance(expr, ast.Or):
        return _evaluate(expr.left, mesh, env) or _evaluate(expr.right, mesh, env)
    raise TypeError(f"unknown condition node {expr!r}")  # pragma: no cover


def compile_condition(expr) -> Callable[[QuadMesh, dict], object]:
    """Turn a condition into a closure ``f(mesh, env)``: no tree walk at match time.

    Same semantics as `_evaluate` (which stays the reference, and is what the tests compare to).
    """
    if isinstance(expr, ast.Call):
        fn, names = PREDICATE_FUNCTIONS[expr.name], expr.args
        if expr.name == "adjacent":
            a, b = names
            return lambda mesh, env: mesh.has_edge(env[a], env[b])
        if len(names) == 1 and expr.name not in ("boundary", "interior"):
            (a,) = names
            return lambda mesh, env: fn(mesh, env[a])
        return lambda mesh, env: _evaluate(expr, mesh, env)
    if isinstance(expr, ast.Compare):
        left, op, right = compile_condition(expr.left), _CMP[expr.op], expr.right
        return lambda mesh, env: op(left(mesh, env), right)
    if isinstance(expr, ast.Not):
        inner = compile_condition(expr.operand)
        return lambda mesh, env: not inner(mesh, env)
    if isinstance(expr, ast.And):
        l, r = compile_condition(expr.left), compile_condition(expr.right)
        return lambda mesh, env: l(mesh, env) and r(mesh, env)
    if isinstance(expr, ast.Or):
        l, r = compile_condition(expr.left), compile_condition(expr.right)
        return lambda mesh, env: l(mesh, env) or r(mesh, env)
    raise TypeError(f"unknown condition node {expr!r}")  # pragma: no cover


def _vertex_type_holds(mesh: QuadMesh, v: int, kind: str) -> bool:
    if kind == "interior":
        return not mesh.is_boundary_vertex(v)
    if kind == "boundary":
        return mesh.is_boundary_vertex(v)
    if kind == "corner":
        return mesh.is_corner(v)
    if kind == "pole":
        return mesh.is_pole(v)
    if kind == "feature":
        return bool(mesh.vertex[v].get(FEATURE))
    raise ValueError(kind)  # pragma: no cover


# ---------------------------------------------------------------------------- matching


def _bind_face(mesh: QuadMesh, pattern: ast.FacePattern, fkey: int | None, start: int, env: dict, used: dict, what: str):
    """Bind a face pattern to face ``fkey`` rotated so that pattern.cycle[start] is at ``env``."""
    if fkey is None:
        raise NoMatch(f"{what}: no face there (boundary side)")
    cycle = mesh.face[fkey]
    pole = mesh.face_pole.get(fkey)
    if pattern.pole is None:
        if pole is not None or len(cycle) != 4:
            kind = "a pseudo-quad" if pole is not None else f"a {len(cycle)}-gon"
            raise NoMatch(f"{what}: face {fkey} is {kind}, the rule needs a quad")
    elif pole is None or len(cycle) != 3:
        raise NoMatch(f"{what}: face {fkey} is not a pseudo-quad")
    anchor_vertex = env[pattern.cycle[start]]
    i = cycle.index(anchor_vertex)
    n = len(cycle)
    for k, name in enumerate(pattern.cycle):
        v = cycle[(i + k - start) % n]
        bound = env.get(name)
        if bound is None:
            if v in used:
                raise NoMatch(f"{what}: vertex {v} is already matched as '{used[v]}' (matching is injective)")
            env[name] = v
            used[v] = name
        elif bound != v:
            raise NoMatch(f"{what}: '{name}' would be both {bound} and {v}")
    if pattern.pole is not None and env[pattern.pole] != pole:
        raise NoMatch(f"{what}: the pole of face {fkey} is {pole}, not '{pattern.pole}' = {env[pattern.pole]}")


def _anchor_index(pattern: ast.FacePattern, bound: set[str]) -> int:
    """An index i such that cycle[i] and cycle[i+1] are bound (the face is reached through them)."""
    n = len(pattern.cycle)
    for i in range(n):
        if pattern.cycle[i] in bound and pattern.cycle[(i + 1) % n] in bound:
            return i
    return -1


@dataclass
class _Plan:
    """A pattern list compiled into a walk: each face pattern with the index it is reached by."""

    items: list  # (pattern, anchor_index) for faces; (pattern, None) for constraints

    @classmethod
    def build(cls, patterns, bound: set[str], rule: ast.Rule, where: str) -> "_Plan":
        from topofind.grammar import DslSemanticError

        bound = set(bound)
        items = []
        for p in patterns:
            if isinstance(p, ast.FacePattern):
                i = _anchor_index(p, bound)
                if i < 0:
                    raise DslSemanticError(
                        p.span.path, p.span.line, p.span.column,
                        f"rule {rule.name}: this face of the {where} shares no edge with the faces "
                        f"matched before it, so it cannot be reached from the anchor",
                    )
                items.append((p, i))
                bound.update(p.cycle)
            else:
                items.append((p, None))
        return cls(items)

    def run(self, mesh: QuadMesh, env: dict, used: dict, faces: list, what: str) -> None:
        for p, i in self.items:
            if isinstance(p, ast.FacePattern):
                n = len(p.cycle)
                a, b = env[p.cycle[i]], env[p.cycle[(i + 1) % n]]
                if not mesh.has_edge(a, b):
                    raise NoMatch(f"{what}: {a}-{b} is not an edge")
                f = mesh.halfedge[a][b]
                if f in faces:
                    raise NoMatch(f"{what}: face {f} is matched twice")
                _bind_face(mesh, p, f, i, env, used, what)
                faces.append(f)
            elif isinstance(p, ast.VertexType):
                holds = _vertex_type_holds(mesh, env[p.name], p.kind)
                if holds == p.negated:
                    neg = "not " if p.negated else ""
                    raise NoMatch(f"{what}: vertex '{p.name}' = {env[p.name]} is {'' if p.negated else 'not '}{p.kind} (needs {neg}{p.kind})")
            elif isinstance(p, ast.EdgeType):
                a, b = env[p.u], env[p.v]
                if not mesh.has_edge(a, b):
                    raise NoMatch(f"{what}: {a}-{b} is not an edge")
                if mesh.is_boundary_edge(a, b) != (p.kind == "boundary"):
                    raise NoMatch(f"{what}: edge {a}-{b} is not a {p.kind} edge")


# ---------------------------------------------------------------------------- compiled rule


@dataclass
class CompiledRule:
    """A rule ready to match and rewrite. Build it with `compile_rule`."""

    rule: ast.Rule
    plan: _Plan
    forbid: list  # (plan, where)
    require: list
    on_sides: dict  # (u, v) names -> [new vertex names ordered from u to v]
    edge_anchor: bool
    new_chords: tuple = ()  # edges the replacement draws between matched vertices (diagonals)
    position_weights: tuple = ()  # (new vertex, ((source, normalised float weight), ...)), in order
    condition: Callable | None = None  # the rule's `where`, compiled

    @property
    def name(self) -> str:
        return self.rule.name

    @property
    def description(self) -> str:
        return self.rule.description

    @property
    def is_strip_rule(self) -> bool:
        return bool(self.rule.actions)

    # -- matching ---------------------------------------------------------------

    @cached_property
    def is_polyedge_rule(self) -> bool:
        return self.rule.polyedge_rule

    @cached_property
    def _anchor(self) -> tuple[str, ...]:
        return self.rule.anchor  # a property of the AST, computed: the match of every attempt reads it

    def match_site(self, mesh: QuadMesh, site: tuple[int, ...]) -> Match:
        """Match at a site: a half-edge ``(u, v)``, or a polyedge for a polyedge rule."""
        if self.is_polyedge_rule:
            return self.match_polyedge(mesh, site)
        if len(site) != 2:
            raise NoMatch(f"rule {self.name}: its site is a half-edge (u,v), not {len(site)} keys")
        return self.match(mesh, *site)

    def match_polyedge(self, mesh: QuadMesh, keys) -> Match:
        """Match a polyedge rule on the polyedge ``keys``; raise `NoMatch` with the reason."""
        from .addition import PolyedgeError, check_polyedge

        keys = tuple(int(k) for k in keys)
        what = f"rule {self.name} at ({','.join(map(str, keys))})"
        try:
            check_polyedge(mesh, keys)
        except PolyedgeError as exc:
            raise NoMatch(f"{what}: {exc}") from None
        env = {self.rule.anchor[0]: keys}
        if self.condition is not None and not self.condition(mesh, env):
            raise NoMatch(f"{what}: the condition 'where' does not hold")
        return Match(self, keys, env, ())

    def match(self, mesh: QuadMesh, u: int, v: int) -> Match:
        """Match the rule with its anchor at half-edge ``u -> v``; raise `NoMatch` with the reason."""
        what = _Where(self.rule.name, u, v)  # formatted only into a refusal's message
        if self.is_polyedge_rule:
            raise NoMatch(f"{what}: the site of rule {self.name} is a polyedge (k0,k1,...,kn), not a half-edge")
        row = mesh.halfedge.get(u)
        if row is None or v not in mesh.vertex or v not in row:
            raise NoMatch(f"{what}: ({u}, {v}) is not a half-edge of the mesh")
        a, b = self._anchor
        env = {a: u, b: v}
        if u == v:
            raise NoMatch(f"{what}: a site needs two distinct vertices")
        used = {u: a, v: b}
        faces: list[int] = []
        self.plan.run(mesh, env, used, faces, what)  # for an edge anchor: what follows the edge
        if self.condition is not None and not self.condition(mesh, env):
            raise NoMatch(f"{what}: the condition 'where' does not hold")
        for plan, where in self.forbid:
            if _block_matches(plan, where, mesh, env, used, faces):
                raise NoMatch(f"{what}: a 'forbid' block matches")
        for plan, where in self.require:
            if not _block_matches(plan, where, mesh, env, used, faces):
                raise NoMatch(f"{what}: a 'require' block does not match")
        return Match(self, (u, v), env, tuple(faces))

    def sites(self, mesh: QuadMesh) -> Iterator[tuple[int, int]]:
        """Candidate anchor sites, in a deterministic order (every half-edge; edges once for J)."""
        for u in sorted(mesh.halfedge):
            for v in sorted(mesh.halfedge[u]):
                if self.edge_anchor and self.rule.actions and u > v:
                    continue  # strip rules only see the edge
                yield (u, v)

    def matches(self, mesh: QuadMesh) -> Iterator[Match]:
        """Every match of the rule in the mesh, in a deterministic order.

        One-face rules without blocks take a fast path: walk the faces (in key order) and their
        rotations instead of trying every half-edge; the result is the same set of matches.
        """
        if self.is_polyedge_rule:
            yield from self._polyedge_matches(mesh)
            return
        if self._one_face:
            yield from self._one_face_matches(mesh)
            return
        if self._faces_only:
            yield from self._faces_matches(mesh)
            return
        for u, v in self.sites(mesh):
            try:
                yield self.match(mesh, u, v)
            except NoMatch:
                continue

    def _polyedge_matches(self, mesh: QuadMesh) -> Iterator[Match]:
        """Site-less polyedge steps range over the mesh's straight polyedges (boundary to boundary, or closed)."""
        from .addition import straight_polyedges

        for keys in straight_polyedges(mesh):
            try:
                yield self.match_polyedge(mesh, keys)
            except NoMatch:
                continue

    @property
    def _one_face(self) -> bool:
        r = self.rule
        return len(r.match) == 1 and isinstance(r.match[0], ast.FacePattern) and not r.forbid and not r.require

    @property
    def _faces_only(self) -> bool:
        r = self.rule
        return (not r.forbid and not r.require and isinstance(r.match[0], ast.FacePattern)
                and all(isinstance(p, ast.FacePattern) for p in r.match))

    def _faces_matches(self, mesh: QuadMesh) -> Iterator[Match]:
        """Several faces and a condition, no blocks: the walk of `_Plan.run` without exceptions."""
        first, *rest = self.rule.match
        steps = []  # (pattern, anchor index, n) for the faces after the first
        for p, i in self.plan.items[1:]:
            steps.append((p, i, len(p.cycle)))
        names0, n0 = first.cycle, len(first.cycle)
        pole_at = names0.index(first.pole) if first.pole is not None else None
        he, face, face_pole = mesh.halfedge, mesh.face, mesh.face_pole
        where = self.condition
        for f0 in sorted(face):
            cycle0 = face[f0]
            if len(cycle0) != n0 or (face_pole.get(f0) is None) != (pole_at is None):
                continue
            for r in range(n0):
                rotated = cycle0[r:] + cycle0[:r]
                if pole_at is not None and rotated[pole_at] != face_pole[f0]:
                    continue
                env = dict(zip(names0, rotated))
                used = set(rotated)
                faces = [f0]
                ok = True
                for p, i, n in steps:
                    a, b = env[p.cycle[i]], env[p.cycle[(i + 1) % n]]
                    g = he[a].get(b)
                    if g is None or g in faces:
                        ok = False
                        break
                    cyc = face[g]
                    pole = face_pole.get(g)
                    if len(cyc) != n or (pole is None) != (p.pole is None):
                        ok = False
                        break
                    k = cyc.index(a)
                    for j, name in enumerate(p.cycle):
                        x = cyc[(k + j - i) % n]
                        bound = env.get(name)
                        if bound is None:
                            if x in used:
                                ok = False
                                break
                            env[name] = x
                            used.add(x)
                        elif bound != x:
                            ok = False
                            break
                    if not ok or (p.pole is not None and env[p.pole] != pole):
                        ok = False
                        break
                    faces.append(g)
                if not ok:
                    continue
                if where is not None and not where(mesh, env):
                    continue
                yield Match(self, (rotated[0], rotated[1]), env, tuple(faces))

    def _one_face_matches(self, mesh: QuadMesh) -> Iterator[Match]:
        pattern = self.rule.match[0]
        names = pattern.cycle
        n = len(names)
        pole_at = names.index(pattern.pole) if pattern.pole is not None else None
        where = self.condition
        face_pole = mesh.face_pole
        for f in sorted(mesh.face):
            cycle = mesh.face[f]
            if len(cycle) != n:
                continue
            pole = face_pole.get(f)
            if (pole is None) != (pole_at is None):
                continue
            for i in range(n):
                rotated = cycle[i:] + cycle[:i]
                if pole_at is not None and rotated[pole_at] != pole:
                    continue
                if where is not None:
                    env = dict(zip(names, rotated))
                    if not where(mesh, env):
                        continue
                    yield Match(self, (rotated[0], rotated[1]), env, (f,))
                else:
                    yield Match(self, (rotated[0], rotated[1]), None, (f,), names, rotated)

    # -- rewriting --------------------------------------------------------------

    def rewrite(self, mesh: QuadMesh, m: Match) -> list[int]:
        """Apply the local part of the rule; return the faces that now have hanging vertices.

        Call inside a transaction; propagation is the caller's (see `apply.apply_batch`).
        """
        rule = self.rule
        env = dict(m.bindings)
        if rule.actions:
            return self._run_actions(mesh, env)
        for x, y in self.new_chords:
            if mesh.has_edge(env[x], env[y]):
                # a safety net, not a matching condition: a sound rule forbids this itself
                raise MeshError(
                    f"rule {self.name} draws edge {x}-{y}, but {env[x]}-{env[y]} is already an edge "
                    f"of the mesh (the edge would be doubled)"
                )
        for f in m.faces:
            mesh.delete_face(f)
        vertex = mesh.vertex
        for name, weights in self.position_weights:
            x = y = z = 0.0
            for src, w in weights:
                p = vertex[env[src]][XYZ]
                x += w * p[0]
                y += w * p[1]
                z += w * p[2]
            env[name] = mesh._add_point((x, y, z))
        for nf in rule.new_faces:
            mesh.add_face([env[n] for n in nf.cycle], pole=env[nf.pole] if nf.pole else None)
        touched = []
        for (un, vn), names in self.on_sides.items():
            a, b = env[un], env[vn]
            g = mesh.halfedge[b].get(a) if a in mesh.halfedge[b] else None
            if g is None:
                continue  # a boundary side: nothing to conform to
            mesh.insert_on_side(g, b, a, [env[n] for n in reversed(names)])
            touched.append(g)
        return touched

    def _run_actions(self, mesh: QuadMesh, env: dict) -> list[int]:
        from .collapse import collapse_strip
        from .propagation import split_edge

        touched = []
        for action in self.rule.actions:
            if action.name == "add_strip":
                from .addition import add_strip

                add_strip(mesh, env[action.args[0]])
                continue
            a, b = (env[n] for n in action.args)
            if action.name == "collapse_strip":
                collapse_strip(mesh, a, b)
            elif action.name == "collapse_strip_keeping":
                from .deletion import collapse_strip_keeping_boundaries

                touched.extend(collapse_strip_keeping_boundaries(mesh, a, b))
            elif action.name == "split_strip":
                if not mesh.has_edge(a, b):
                    raise NoMatch(f"rule {self.name}: {a}-{b} is not an edge")
                x = split_edge(mesh, a, b)
                touched.extend(f for f in mesh.vertex_faces(x))
            else:  # pragma: no cover - the grammar only admits known actions
                raise ValueError(action.name)
        return touched


def _block_matches(plan: _Plan, where, mesh, env, used, faces) -> bool:
    env2, used2, faces2 = dict(env), dict(used), list(faces)
    try:
        plan.run(mesh, env2, used2, faces2, "block")
    except (NoMatch, KeyError, MeshError):
        return False
    return where is None or bool(_evaluate(where, mesh, env2))


def _region_walk(faces: list[ast.FacePattern]) -> list[tuple[str, str]]:
    directed = set()
    for p in faces:
        n = len(p.cycle)
        directed.update((p.cycle[i], p.cycle[(i + 1) % n]) for i in range(n))
    return [(a, b) for (a, b) in sorted(directed) if (b, a) not in directed]


def compile_rule(rule: ast.Rule) -> CompiledRule:
    """Compile a checked rule into its matcher and rewriter."""
    first = rule.match[0]
    edge_anchor = isinstance(first, ast.EdgePattern)
    bound = {*rule.anchor}
    patterns = rule.match[1:] if edge_anchor else rule.match
    plan = _Plan.build(patterns, bound if not edge_anchor else bound, rule, "match")
    match_names = set(bound)
    for p in rule.match:
        if isinstance(p, ast.FacePattern):
            match_names.update(p.cycle)
    forbid = [(_Plan.build(b.patterns, match_names, rule, "forbid block"), b.where) for b in rule.forbid]
    require = [(_Plan.build(b.patterns, match_names, rule, "require block"), b.where) for b in rule.require]
    # on-side vertices, ordered from the side's first vertex, sides oriented as the region walks them
    walk = set(_region_walk([p for p in rule.match if isinstance(p, ast.FacePattern)]))
    on_sides: dict[tuple[str, str], list[tuple[Fraction, str]]] = {}
    for nv in rule.new_vertices:
        if nv.on is None:
            continue
        u, v = nv.on
        if (u, v) not in walk:
            u, v = v, u
        w = dict(nv.weights)
        t = Fraction(w.get(v, 0)) / sum(w.values())
        on_sides.setdefault((u, v), []).append((t, nv.name))
    ordered = {side: [name for _, name in sorted(items)] for side, items in on_sides.items()}
    sides = set()  # every edge the matched faces already have (the region's sides and inner edges)
    for p in rule.match:
        if isinstance(p, ast.FacePattern):
            k = len(p.cycle)
            sides.update(frozenset((p.cycle[i], p.cycle[(i + 1) % k])) for i in range(k))
    chords = set()
    for nf in rule.new_faces:
        n = len(nf.cycle)
        for i in range(n):
            x, y = nf.cycle[i], nf.cycle[(i + 1) % n]
            if x in match_names and y in match_names and frozenset((x, y)) not in sides:
                chords.add(tuple(sorted((x, y))))
    weights = tuple(
        (nv.name, tuple((src, float(w / sum(x for _, x in nv.weights))) for src, w in nv.weights))
        for nv in rule.new_vertices
    )
    condition = compile_condition(rule.where) if rule.where is not None else None
    return CompiledRule(rule, plan, forbid, require, ordered, edge_anchor, tuple(sorted(chords)), weights, condition)
