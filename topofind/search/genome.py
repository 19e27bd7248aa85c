"""The search's genome and its decoding into a rule sequence with sites.

A genome is ``max_steps`` genes; a gene is a rule of the alphabet (or ``"-"``: the step is off),
a number ``u`` in [0, 1) and a scope, ``"site"`` or ``"orbit"``. Decoding applies the genes in
order to a copy of the start topology. A gene picks the orbit ``floor(u * n)`` of the rule's
``n`` site orbits on the mesh as it is then (`topofind.search.sites`, canonical order):

* scope ``"site"``: the rule at the orbit's first site;
* scope ``"orbit"``: the rule at every site of the orbit, as one batch propagated once
  (``[G@(0,1)+G@(3,7)+...]``, as the paper's Table 1 designs apply a rule at the four symmetric
  corners); a strip rule (J, K) at one site per strip of the orbit, one strip after the other
  (``J@(0,4)-J@(14,15)-...``, as Table 1 does). If the batch is refused, or for strips, each
  group's first site that still applies is applied in turn, as long as one applies. A mesh keeps its symmetry
  under an orbit step, so a genome of orbit steps stays in the symmetric designs.

A gene may also be a lizard string of the strip grammar, ``L[atttta]`` (`topofind.engine.lizard`):
its "sites" are the half-edges the walk may start on, one class per orientation-preserving
symmetry (`SiteMemo.lizard`); scope ``"site"`` walks from the class's first half-edge, scope
``"orbit"`` from each half-edge of the class in turn (those still on the mesh; a walk that is
refused is passed over), so that a symmetric mesh gets the strip at every symmetric place.

A gene whose rule matches nowhere, or is refused, is skipped (the mesh is left as it was), and
the decoded record keeps it, with the reason. The result is an ordinary sequence with sites
(``J@(5,8)-[G@(0,1)+G@(3,7)]``): `topofind explore` applies it to the same start topology and
gets the same mesh.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> d = decode(topology_0(), [("G", 0.0, "orbit"), ("-", 0.3), ("J", 0.5)], builtin_library())
>>> d.sequence.count("@"), [s["status"] for s in d.steps]  # G at the four corners, then one J
(5, ['applied', 'off', 'applied'])
"""

from __future__ import annotations

from dataclasses import dataclass, field

from topofind.engine.apply import apply_batch, apply_rule
from topofind.engine.canonical import certificate
from topofind.engine.symmetry import acts_on_strip
from topofind.engine.topology import is_singular
from topofind.errors import RuleRefused

from .sites import SiteMemo, orbit_sites

__all__ = ["OFF", "SCOPES", "Decoded", "decode", "genome_of_sequence", "SiteMemo", "gene", "lizard_string"]

OFF = "-"
SCOPES = ("site", "orbit")


def gene(g) -> tuple:
    """A gene as ``(rule, u, scope)`` (a two-field gene is a single site)."""
    return (g[0], float(g[1]), g[2] if len(g) > 2 else "site")


@dataclass
class Decoded:
    """A decoded genome: the sequence with sites of its applied steps, every step's fate, the
    coarse mesh and its certificate (`topofind.engine.canonical.certificate`: equal exactly when
    two designs are the same topology)."""

    sequence: str
    steps: list = field(default_factory=list)
    mesh: object = None
    certificate: str = ""

    @property
    def counts(self) -> dict:
        """The cheap objectives, counted on the coarse mesh."""
        m = self.mesh
        return {"faces": m.number_of_faces(), "poles": len(m.poles()),
                "singularities": sum(1 for v in m.vertex if is_singular(m, v))}


def lizard_string(name: str) -> str | None:
    """The letters of an alphabet entry ``L[letters]``, or None for a rule's name.

    >>> lizard_string("L[atttta]"), lizard_string("G")
    ('atttta', None)
    """
    if name.startswith("L[") and name.endswith("]"):
        return name[2:-1]
    return None


def _walk(mesh, string, starts) -> str:
    """Walk ``string`` from each start still on the mesh, in turn; the sequence text of the
    walks that applied, RuleRefused when none did (each refused walk leaves the mesh as it was)."""
    from topofind.engine.lizard import LizardError, run_lizard

    done, last = [], None
    for u, v in starts:
        if u not in mesh.vertex or v not in mesh.vertex or not mesh.has_edge(u, v):
            continue
        try:
            run_lizard(mesh, string, (u, v))
        except LizardError as exc:
            last = exc
            continue
        done.append(f"L[{string}]@({u},{v})")
    if not done:
        raise RuleRefused(str(last) if last else f"L[{string}]: no start of the class is on the mesh")
    return "-".join(done)


def _index(u: float, n: int) -> int:
    return min(max(int(float(u) * n), 0), n - 1)


def _label(rule, site) -> str:
    """``G@(0,1)``; a polyedge rule's site is its polyedge ``S@(0,4,8)``."""
    return f"{rule.name}@({','.join(str(k) for k in site)})"


def _apply_orbit(mesh, rule, groups) -> str:
    """Apply ``rule`` at every group of an orbit; the sequence text, RuleRefused if none applies.
    A strip rule goes one strip after the other (a collapse changes the strips it crosses)."""
    firsts = [g[0] for g in groups]
    if len(firsts) > 1 and not acts_on_strip(rule):
        try:
            apply_batch(mesh, [(rule, s) for s in firsts])
            return "[" + "+".join(_label(rule, s) for s in firsts) + "]"
        except RuleRefused:
            pass  # one after the other, below
    done, last, alias = [], None, {}

    def now(k):  # a vertex's key after the collapses so far (a collapsed rung keeps one of its two)
        while k in alias:
            k = alias[k]
        return k

    for group in groups:
        for site in group:
            u, v = now(site[0]), now(site[1])
            if u == v or u not in mesh.vertex or v not in mesh.vertex or not mesh.has_edge(u, v):
                continue
            rungs = _rungs(mesh, (u, v))
            try:
                apply_rule(mesh, rule, (u, v))
            except RuleRefused as exc:
                last = exc
                continue
            for a, b in rungs:  # which of a collapsed rung's keys survived depends on the keys
                if a not in mesh.vertex and b in mesh.vertex:
                    alias[a] = b
                elif b not in mesh.vertex and a in mesh.vertex:
                    alias[b] = a
            done.append(_label(rule, (u, v)))
            break
    if not done:
        raise last or RuleRefused(f"{rule.name}: no site of the orbit applies")
    return "-".join(done)


def _rungs(mesh, edge) -> tuple:
    """The rungs of the strip through ``edge`` (none if the strip cannot be read)."""
    from topofind.engine.mesh import MeshError
    from topofind.engine.strips import strip_of_edge

    try:
        return strip_of_edge(mesh, *edge).rungs  # that strip's walk only, not every strip's
    except MeshError:
        return ()


def decode(start, genome, library, memo=None, prefix: Decoded | None = None) -> Decoded:
    """Apply ``genome`` (a list of ``(rule or "-", u[, scope])``) to a copy of ``start``.

    ``prefix``, the decoding of the genome's first ``len(prefix.steps)`` genes, saves applying
    them again: the genes after it are applied to a copy of its mesh (the same result).

    >>> from topofind.engine.examples import topology_0
    >>> from topofind.engine.library import builtin_library
    >>> lib, genome = builtin_library(), [("G", 0.0, "orbit"), ("J", 0.5)]
    >>> first = decode(topology_0(), genome[:1], lib)
    >>> decode(topology_0(), genome, lib, prefix=first).certificate == decode(topology_0(), genome, lib).certificate
    True
    """
    memo = memo or SiteMemo()
    mesh = (prefix.mesh if prefix is not None else start).copy()
    steps = list(prefix.steps) if prefix is not None else []
    applied = [prefix.sequence] if prefix is not None and prefix.sequence else []
    for rule_name, u, scope in map(gene, genome[len(steps):]):
        if rule_name == OFF:
            steps.append({"rule": OFF, "u": u, "scope": scope, "site": None, "status": "off"})
            continue
        string = lizard_string(rule_name)
        rule = library[rule_name] if string is None else None
        orbits = memo(mesh, rule) if string is None else memo.lizard(mesh)
        if not orbits:
            steps.append({"rule": rule_name, "u": u, "scope": scope, "site": None,
                          "status": f"skipped: rule {rule_name} applies nowhere on this mesh"})
            continue
        orbit = orbits[_index(u, len(orbits))]
        step = {"rule": rule_name, "u": u, "scope": scope, "site": list(orbit[0]), "of": len(orbits)}
        try:
            if string is not None:
                applied.append(_walk(mesh, string, orbit if scope == "orbit" else orbit[:1]))
            elif scope == "orbit":
                applied.append(_apply_orbit(mesh, rule, orbit_sites(mesh, rule, orbit)))
            else:
                apply_rule(mesh, rule, orbit[0])
                applied.append(_label(rule, orbit[0]))
        except RuleRefused as exc:  # the mesh is as it was; the record keeps the step
            steps.append({**step, "status": f"skipped: {str(exc).splitlines()[0]}"})
            continue
        steps.append({**step, "status": "applied", "applied": applied[-1]})
    return Decoded("-".join(applied), steps, mesh, certificate(mesh))


def _orbit_of(memo, mesh, rule, site):
    """(index, orbit) of the orbit holding ``site``; None when the rule does not match there."""
    for i, orbit in enumerate(memo(mesh, rule)):
        if tuple(site) in orbit:
            return i, orbit
    return None


def _orbit_steps(batches, p, rule, groups) -> list[int] | None:
    """Indices of the batches that apply ``rule`` at every group of an orbit, or None: the batch
    at ``p`` if it does, else single steps of the run of ``rule``'s single steps from ``p``
    (in any order: Table 1 collapses two orbits of strips alternately)."""
    def group(site):
        return next((k for k, g in enumerate(groups) if tuple(site) in g), None)

    if len(groups) < 2:
        return None
    if len(batches[p]) > 1:
        ks = [group(s) for r, s in batches[p]]
        same = all(r == rule.name for r, _ in batches[p])
        return [p] if same and None not in ks and sorted(ks) == list(range(len(groups))) else None
    taken, seen = [], set()
    for q in range(p, len(batches)):
        if len(batches[q]) > 1 or batches[q][0][0] != rule.name or len(seen) == len(groups):
            break
        k = group(batches[q][0][1])
        if k is not None and k not in seen:
            seen.add(k)
            taken.append(q)
    return taken if len(seen) == len(groups) else None


def _genes_of(start, batches, library, memo, orbits: bool):
    """Genes for the batches of a sequence (each a list of (rule, site)), or None. With
    ``orbits``, a batch, or single steps of one run, that cover one orbit become an orbit gene."""
    mesh, genes, batches = start.copy(), [], list(batches)
    while batches:
        batch = batches[0]
        if lizard_string(batch[0][0]) is not None:  # a lizard step: a site gene of its start's class
            gene = _lizard_gene(memo, mesh, *batch[0])
            if gene is None:
                return None
            genes.append(gene)
            batches = batches[1:]
            continue
        rule = library[batch[0][0]]
        found = _orbit_of(memo, mesh, rule, batch[0][1])
        if found is None:
            return None
        i, orbit = found
        n = len(memo(mesh, rule))
        taken = _orbit_steps(batches, 0, rule, orbit_sites(mesh, rule, orbit)) if orbits else None
        if taken is None and len(batch) > 1:
            return None  # a batch that is not one orbit: no gene applies it
        genes.append((rule.name, (i + 0.5) / n, "site" if taken is None else "orbit"))
        for q in taken or [0]:
            try:
                apply_batch(mesh, [(library[r], tuple(s)) for r, s in batches[q]])
            except RuleRefused:
                return None
        batches = [b for q, b in enumerate(batches) if q not in set(taken or [0])]
    return genes


def _lizard_gene(memo, mesh, name, site):
    """The site gene of a lizard step (walked on ``mesh``), or None if its start is on no class."""
    from topofind.engine.lizard import LizardError, run_lizard

    classes = memo.lizard(mesh)
    i = next((k for k, c in enumerate(classes) if tuple(site) in c), None)
    if i is None:
        return None
    try:
        run_lizard(mesh, lizard_string(name), tuple(site))
    except LizardError:
        return None
    return (name, (i + 0.5) / len(classes), "site")


def genome_of_sequence(start, sequence, library, max_steps: int, memo=None):
    """A genome that decodes to a design isomorphic to ``sequence`` applied to ``start``, or None.

    A batch, or a run of single steps of one rule, that covers one orbit of the rule's sites
    becomes an orbit gene; any other step a single-site gene whose ``u`` is the middle of its
    orbit's range. None when a step does not apply on the mesh of the step before, when a batch
    is not one orbit, when there are more than ``max_steps`` genes, or when the genome's design
    is not the sequence's (checked).
    """
    from topofind.engine.isomorphism import is_isomorphic
    from topofind.engine.runner import Runner
    from topofind.grammar.sequence import parse_sequence

    memo = memo or SiteMemo()
    parsed = parse_sequence(sequence).steps if sequence else ()
    batches = [[(s.rule if s.lizard is None else f"L[{s.lizard}]", s.site) for s in b.items] for b in parsed]
    if any(site is None for b in batches for _, site in b):
        return None
    target = start.copy()
    if sequence:
        Runner(library).run(target, sequence)
    for orbits in (True, False):
        genes = _genes_of(start, batches, library, memo, orbits)
        if genes is None or len(genes) > max_steps:
            continue
        genome = genes + [(OFF, 0.0, "site")] * (max_steps - len(genes))
        if is_isomorphic(decode(start, genome, library, memo).mesh, target):
            return genome
    return None
