"""The search's genome and its decoding into a rule sequence with sites.

A genome is ``max_steps`` genes; a gene is a rule of the alphabet (or ``"-"``: the step is off)
and a number ``u`` in [0, 1). Decoding applies the genes in order to a copy of the start
topology: a gene's site is ``candidate_sites(mesh, rule)[floor(u * n)]`` on the mesh as it is
then. A gene whose rule matches nowhere, or is refused at its site, is skipped (the mesh is left
as it was), and the decoded record keeps it, with the reason. The result is an ordinary sequence with sites (``J@(5,8)-G@(0,1)``): `topofind
explore` applies it to the same start topology and gets the same mesh.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> d = decode(topology_0(), [("J", 0.0), ("-", 0.3), ("K", 0.99)], builtin_library())
>>> d.sequence.count("@"), [s["status"] for s in d.steps]
(2, ['applied', 'off', 'applied'])
"""

from __future__ import annotations

from dataclasses import dataclass, field

from topofind.engine.apply import apply_rule
from topofind.engine.isomorphism import canonical_hash
from topofind.engine.topology import is_singular
from topofind.errors import RuleRefused

from .sites import mesh_key, result_hash, site_classes, site_key, stable_colours

__all__ = ["OFF", "Decoded", "decode", "genome_of_sequence", "SiteMemo"]

OFF = "-"


class SiteMemo:
    """Site lists memoised by (rule, mesh snapshot): the genomes of one search share prefixes."""

    def __init__(self, size: int = 4096):
        self.size, self.table, self.colours = size, {}, {}

    def __call__(self, mesh, rule) -> list:
        key = mesh_key(mesh)
        hit = self.table.get((rule.name, key))
        if hit is None:
            if len(self.table) >= self.size:
                self.table.clear()
                self.colours.clear()
            colours = self.colours.get(key)
            if colours is None:
                colours = self.colours[key] = stable_colours(mesh)
            hit = self.table[(rule.name, key)] = site_classes(mesh, rule, colours)
        return hit

    def key_of(self, mesh, rule, site) -> tuple:
        """The class key of ``rule`` at ``site`` (NoMatch if it does not match there)."""
        colours = self.colours.get(mesh_key(mesh)) or stable_colours(mesh)
        base = site_key(colours, rule.match(mesh, *site))
        keys = [k for k, _ in self(mesh, rule) if k[:-1] == base]
        if len(keys) == 1:
            return keys[0]
        return base + (result_hash(mesh, rule, site),)


@dataclass
class Decoded:
    """A decoded genome: the sequence with sites of its applied steps, every step's fate, the
    coarse mesh and its certificate (isomorphism-invariant hash)."""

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


def _index(u: float, n: int) -> int:
    return min(max(int(float(u) * n), 0), n - 1)


def decode(start, genome, library, memo=None) -> Decoded:
    """Apply ``genome`` (a list of ``(rule or "-", u)``) to a copy of ``start``."""
    memo = memo or SiteMemo()
    mesh = start.copy()
    steps, applied = [], []
    for rule_name, u in genome:
        if rule_name == OFF:
            steps.append({"rule": OFF, "u": float(u), "site": None, "status": "off"})
            continue
        rule = library[rule_name]
        classes = memo(mesh, rule)
        if not classes:
            steps.append({"rule": rule_name, "u": float(u), "site": None,
                          "status": f"skipped: rule {rule_name} applies nowhere on this mesh"})
            continue
        site = classes[_index(u, len(classes))][1]
        try:
            apply_rule(mesh, rule, site)
        except RuleRefused as exc:  # the mesh is as it was; the record keeps the step
            steps.append({"rule": rule_name, "u": float(u), "site": list(site), "of": len(classes),
                          "status": f"skipped: {str(exc).splitlines()[0]}"})
            continue
        applied.append(f"{rule_name}@({site[0]},{site[1]})")
        steps.append({"rule": rule_name, "u": float(u), "site": list(site), "status": "applied",
                      "of": len(classes)})
    return Decoded("-".join(applied), steps, mesh, canonical_hash(mesh))


def genome_of_sequence(start, sequence, library, max_steps: int, memo=None):
    """A genome that decodes to a design isomorphic to ``sequence`` applied to ``start``, or None.

    Each step of the sequence (a bracket's steps one after the other) becomes a gene whose ``u``
    is the middle of its site class; None when a step does not apply alone on the mesh of the
    step before, or when there are more than ``max_steps`` steps. (The decoded design applies
    the class's first site, which is the given one up to a symmetry of the mesh.)
    """
    from topofind.engine.rewrite import NoMatch
    from topofind.grammar.sequence import parse_sequence

    memo = memo or SiteMemo()
    flat = [(s.rule, s.site) for batch in parse_sequence(sequence).steps for s in batch.items] if sequence else []
    if len(flat) > max_steps or any(site is None for _, site in flat):
        return None
    mesh, genome = start.copy(), []
    for name, site in flat:
        rule = library[name]
        keys = [k for k, _ in memo(mesh, rule)]
        try:
            key = memo.key_of(mesh, rule, tuple(site))
            apply_rule(mesh, rule, tuple(site))
        except (NoMatch, RuleRefused):
            return None
        i = keys.index(key)
        genome.append((name, (i + 0.5) / len(keys)))
    return genome + [(OFF, 0.0)] * (max_steps - len(genome))
