"""Property-based verification of rules: apply them at random sites of random valid meshes.

For a rule author: `verify_rule` first checks the rule at every site of a small exhaustive corpus
(small grids and a ring, each edited once by every rule of the library and by the rule itself,
and once more by the rule: the interactions of a rule with itself and its neighbours' output are
where unsound rules break), then draws random coarse meshes (grids, annuli, the paper's topology 0, the
same with poles, and the results of random sequences of the built-in rules), draws a site where
the rule matches, applies it, and checks every invariant:

* after an application: quads and pseudo-quads only, manifold, chi and the number of boundary
  loops unchanged, index sum = chi;
* after a refusal: the mesh is bit-for-bit what it was.

The first counterexample is shrunk by hypothesis to the smallest mesh and site it can find.

Examples
--------
>>> from topofind.engine.library import builtin_library
>>> lib = builtin_library()
>>> result = verify_rule(lib["K"], lib, examples=20)
>>> result.ok, result.applied > 0
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass

from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

from topofind.errors import Refusal, RuleRefused

from .apply import apply_rule
from .examples import annulus, grid, topology_0
from .isomorphism import TopologySet
from .mesh import QuadMesh
from .rewrite import CompiledRule
from .topology import boundary_loops
from .validity import problems

__all__ = ["Counterexample", "VerificationResult", "verify_rule", "random_meshes"]


@dataclass
class Counterexample:
    mesh: QuadMesh  # the mesh before the application
    site: tuple[int, ...]
    problem: str


@dataclass
class VerificationResult:
    rule: str
    examples: int
    applied: int
    refused: int
    counterexample: Counterexample | None

    @property
    def ok(self) -> bool:
        return self.counterexample is None


def _with_poles(mesh: QuadMesh, library: dict[str, CompiledRule], sites) -> QuadMesh:
    rule = library.get("Gd")
    if rule is None:
        return mesh
    for site in sites:
        try:
            apply_rule(mesh, rule, site)
        except RuleRefused:
            pass
    return mesh


@st.composite
def random_meshes(draw, library: dict[str, CompiledRule], max_steps: int = 3, extra: CompiledRule | None = None):
    """A small valid coarse mesh; simpler meshes first, so that shrinking finds small ones.

    The random edits draw from ``library`` and, if given, the rule under test (``extra``), so
    that the rule is also checked on meshes it has already rewritten.
    """
    if extra is not None:
        library = {**library, extra.name: extra}
    kind = draw(st.sampled_from(["grid", "annulus", "topology0", "poles"]))
    if kind == "grid":
        mesh = grid(draw(st.integers(1, 4)), draw(st.integers(1, 4)))
    elif kind == "annulus":
        mesh = annulus(draw(st.integers(3, 6)), draw(st.integers(1, 3)))
    elif kind == "topology0":
        mesh = topology_0()
    else:  # the authors' "topology 0 with poles": G' at the four corners, or a pole in a grid
        if draw(st.booleans()):
            mesh = _with_poles(grid(2, 2), library, [(4, 5)])
        else:
            mesh = _with_poles(topology_0(), library, [(0, 1), (3, 7), (19, 18), (16, 12)])
    names = sorted(n for n in library if not library[n].is_strip_rule) + sorted(
        n for n in library if library[n].is_strip_rule
    )
    for _ in range(draw(st.integers(0, max_steps))):
        rule = library[draw(st.sampled_from(names))]
        matches = [m.site for m in rule.matches(mesh)]
        if not matches:
            continue
        try:
            apply_rule(mesh, rule, draw(st.sampled_from(matches)))
        except RuleRefused:
            pass
        if mesh.number_of_faces() > 200:
            break
    return mesh


def _check(rule: CompiledRule, mesh: QuadMesh, site: tuple[int, int], context: tuple | None = None) -> tuple[str | None, bool]:
    """Apply on a copy and check; return (problem or None, applied).

    ``context`` = (state, chi, boundary loops) of ``mesh``, computed once per mesh by callers that
    check many sites of it.
    """
    before, euler, loops = context or (mesh.state(), mesh.euler(), len(boundary_loops(mesh)))
    changes = rule.rule.changes  # a declared change of topology (openings, handles)
    if changes is not None:
        euler += changes.euler
        loops = None if changes.boundaries is None else loops + changes.boundaries
    work = mesh.copy()
    try:
        apply_rule(work, rule, site)
    except RuleRefused as exc:
        if work.state() != before:
            return "the rule was refused but the mesh changed", False
        if exc.kind is Refusal.INVALID_RESULT:
            # the engine's safety net stopped a rewrite that would have broken the mesh: the
            # rule matched where its replacement is not valid, so it lacks a condition
            return f"the rewrite would break the mesh: {exc}", False
        return None, False
    except Exception as exc:  # a crash inside the engine is a counterexample too
        return f"applying the rule raised {type(exc).__name__}: {exc}", False
    found = problems(work, euler=euler, boundaries=loops)
    if found:
        return "; ".join(p.message for p in found[:5]), True
    return None, True


_BASES = (lambda: [grid(1, 1), grid(2, 1), grid(2, 2), annulus(3, 1)])
_LIBRARY_CORPUS: dict[tuple, list[QuadMesh]] = {}


def _grow(meshes, rules, limit, seen: TopologySet) -> list[QuadMesh]:
    out = []
    for mesh in meshes:
        for r in rules:
            for m in r.matches(mesh):
                if len(out) >= limit:
                    return out
                work = mesh.copy()
                try:
                    apply_rule(work, r, m.site)
                except RuleRefused:
                    continue
                if work.number_of_faces() <= 40 and seen.add(work):
                    out.append(work)
    return out


def _corpus(rule: CompiledRule, library: dict[str, CompiledRule], budget: int = 60) -> list[QuadMesh]:
    """Small distinct meshes: bases, bases edited once by any rule, then once more by ``rule``.

    The library's part is computed once per library and reused for every rule verified.
    """
    key = (id(library), tuple(sorted(library)))
    if key not in _LIBRARY_CORPUS:
        seen = TopologySet()
        bases = _BASES()
        for b in bases:
            seen.add(b)
        _LIBRARY_CORPUS[key] = bases + _grow(bases, [library[n] for n in sorted(library)], 4 * budget, seen)
    shared = _LIBRARY_CORPUS[key]
    seen = TopologySet()
    for m in shared:
        seen.add(m)
    own = _grow(_BASES(), [rule], budget, seen)
    level2 = _grow(shared + own, [rule], budget, seen)
    corpus = shared + own + level2
    corpus.sort(key=lambda x: (x.number_of_faces(), x.number_of_vertices()))
    return corpus


def verify_rule(
    rule: CompiledRule,
    library: dict[str, CompiledRule],
    examples: int = 200,
    seed: int = 0,
    sites_per_mesh: int = 12,
) -> VerificationResult:
    """Check a rule on ``examples`` random (mesh, site) pairs; shrink the first failure."""
    counts = {"applied": 0, "refused": 0}
    last_failure: list[Counterexample] = []

    for mesh in _corpus(rule, library):  # smallest first: the first failure is a small one
        context = (mesh.state(), mesh.euler(), len(boundary_loops(mesh)))
        matches = list(rule.matches(mesh))
        step = max(1, len(matches) // sites_per_mesh)  # an even spread of sites on big meshes
        for m in matches[::step]:
            problem, applied = _check(rule, mesh, m.site, context)
            counts["applied" if applied else "refused"] += 1
            if problem:
                return VerificationResult(
                    rule.name, examples, counts["applied"], counts["refused"],
                    Counterexample(mesh.copy(), m.site, problem),
                )

    @settings(
        max_examples=examples, deadline=None, database=None, derandomize=False,
        suppress_health_check=list(HealthCheck), phases=[Phase.generate, Phase.shrink],
        report_multiple_bugs=False,
    )
    @given(data=st.data(), mesh=random_meshes(library, extra=rule))
    def prop(data, mesh):
        sites = [m.site for m in rule.matches(mesh)]
        if rule.is_polyedge_rule:  # straight polyedges, and random walks (kinks, U-turns, loops)
            import random

            from .addition import random_polyedge

            rng = random.Random(data.draw(st.integers(0, 2**32 - 1), label="walk"))
            walks = [random_polyedge(mesh, rng) for _ in range(8)]
            sites += [w for w in walks if w is not None]
        if sites:
            site = data.draw(st.sampled_from(sites), label="site")
        else:
            halfedges = sorted((u, v) for u in mesh.halfedge for v in mesh.halfedge[u])
            site = data.draw(st.sampled_from(halfedges), label="site")
        problem, applied = _check(rule, mesh, site)
        counts["applied" if applied else "refused"] += 1
        if problem:
            last_failure.append(Counterexample(mesh.copy(), site, problem))
            raise AssertionError(problem)

    prop = hypothesis_seed(seed)(prop)
    try:
        prop()
    except AssertionError:
        pass
    return VerificationResult(
        rule.name, examples, counts["applied"], counts["refused"], last_failure[-1] if last_failure else None
    )
