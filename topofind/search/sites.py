"""Where a rule may apply: its sites on a mesh, one class per symmetry orbit, in canonical order.

A genome step says "rule R at the orbit picked by u in [0, 1)", and either at the orbit's first
site or at the whole orbit. For the same genome to mean the same design on a relabelled copy of
the mesh, the list of orbits must be the same up to the relabelling: it is the engine's
`topofind.engine.symmetry.site_orbits` (sites exchanged by an orientation-preserving
automorphism of the mesh are one orbit; for a rule that acts on a whole strip, every site of the
strips exchanged so), each orbit and the list ordered by the canonical ranks (of the site's
edge, then of its first vertex) of
`topofind.engine.canonical.canonical_form` (turned to one orientation, `oriented_form`). The
canonical form is computed once per mesh and shared by the rules (`SiteMemo`).

`orbit_sites` is what "the whole orbit" applies: every site of the orbit, or for a strip rule the
first site of each strip of the orbit, in canonical order.

Examples
--------
>>> from topofind.engine.examples import grid, topology_0
>>> from topofind.engine.library import builtin_library
>>> rules = builtin_library()
>>> [len(o) for o in SiteMemo()(topology_0(), rules["G"])][:3]  # 48 corner sites, 4 by 4
[4, 4, 4]
>>> orbits = SiteMemo()(grid(3, 3), rules["J"])  # a 3 x 3 grid: the outer strips, the middle ones
>>> len(orbits), [len(orbit_sites(grid(3, 3), rules["J"], o)) for o in orbits]
(2, [4, 2])
"""

from __future__ import annotations

import dataclasses

from topofind.engine.canonical import canonical_form
from topofind.engine.mesh import MeshError, QuadMesh
from topofind.engine.strips import collect_strips
from topofind.engine.symmetry import acts_on_strip, site_orbits

__all__ = ["SiteMemo", "candidate_sites", "orbit_sites", "oriented_form", "mesh_key"]


def mesh_key(mesh) -> tuple:
    """A hashable snapshot of a mesh's topology and key counters (for memoising)."""
    return (tuple(sorted((f, tuple(c)) for f, c in mesh.face.items())), tuple(sorted(mesh.face_pole.items())),
            mesh.next_vertex_key, mesh.next_face_key)


def _oriented_faces(mesh, rank) -> list:
    """The faces as cycles of ranks (each at its least rotation, not reflected), sorted."""
    out = []
    for cycle in mesh.face.values():
        ring = [rank[x] for x in cycle]
        out.append(min(tuple(ring[i:] + ring[:i]) for i in range(len(ring))))
    return sorted(out)


def _in_key_order(mesh):
    """The mesh rebuilt in key order: its canonical labelling then depends on the topology and
    the keys alone, not on the order rewrites left the mesh's tables in (which differs between
    processes: a labelling differing by a symmetry picks another, symmetric, first site)."""
    try:
        return QuadMesh.from_vertices_and_faces(
            {k: mesh.xyz(k) for k in sorted(mesh.vertex)}, {f: list(mesh.face[f]) for f in sorted(mesh.face)},
            poles=dict(mesh.face_pole), features=[k for k, a in mesh.vertex.items() if a.get("feature")])
    except MeshError:
        return mesh


def oriented_form(mesh):
    """The mesh's canonical form, its ranks turned to one orientation.

    The canonical labelling does not see orientation: on a mesh with a reflection symmetry ``r``,
    two isomorphic copies may get labellings that correspond through a reflection, and a site
    and its mirror image (which a rule that is not mirror-symmetric tells apart) would swap
    places in the order. Of the two labellings ``rank`` and ``rank o r``, the one whose faces,
    written in ranks, come first is kept: the kept labellings of two copies then correspond
    through an orientation-preserving isomorphism.
    """
    features = any(a.get("feature") for a in mesh.vertex.values())
    form = canonical_form(_in_key_order(mesh), features=features)
    mirror = next((g.vertex for g in form.generators if g.preserving is False), None)
    if mirror is None:
        return form
    other = {v: form.rank[mirror[v]] for v in form.rank}
    if _oriented_faces(mesh, other) < _oriented_faces(mesh, form.rank):
        return dataclasses.replace(form, rank=other)
    return form


class SiteMemo:
    """A rule's orbits on a mesh, memoised by (rule, mesh snapshot): the genomes of one search
    share prefixes, and the rules of one mesh share its canonical form."""

    def __init__(self, size: int = 4096):
        self.size, self.table, self.forms = size, {}, {}

    def __call__(self, mesh, rule) -> list[list[tuple[int, int]]]:
        """``site_orbits(mesh, rule)``: lists of sites, in canonical order."""
        key = mesh_key(mesh)
        hit = self.table.get((rule.name, key))
        if hit is None:
            if len(self.table) >= self.size:
                self.table.clear()
                self.forms.clear()
            form = self.forms.get(key)
            if form is None:
                form = self.forms[key] = oriented_form(mesh)
            hit = self.table[(rule.name, key)] = _in_order(site_orbits(mesh, rule, form), form.rank)
        return hit


    def lizard(self, mesh) -> list[list[tuple[int, int]]]:
        """The starts of a site-less lizard step: every half-edge, in classes under the mesh's
        orientation-preserving symmetries (a walk commutes with them, whatever its string), in
        the canonical order the rules' orbits have."""
        from topofind.engine.symmetry import orbits

        key = mesh_key(mesh)
        hit = self.table.get(("L[]", key))
        if hit is None:
            form = self.forms.get(key)
            if form is None:
                form = self.forms[key] = oriented_form(mesh)
            halfedges = sorted((u, v) for u in mesh.halfedge for v in mesh.halfedge[u])
            hit = self.table[("L[]", key)] = _in_order(orbits(halfedges, form), form.rank) if halfedges else []
        return hit


def _in_order(orbits, rank) -> list:
    """Orbits and their sites sorted by the canonical ranks of the site's keys read in the
    direction that comes first, then as given: a strip rule matches an edge once (a polyedge
    rule a polyedge), in a direction its keys give, so the direction must not count first."""
    def key(site):
        r = tuple(rank[k] for k in site)
        return (min(r, r[::-1]), r)

    out = [sorted(o, key=key) for o in orbits]
    return sorted(out, key=lambda o: key(o[0]))


def candidate_sites(mesh, rule, memo: SiteMemo | None = None) -> list[tuple[int, int]]:
    """The first site of each orbit of ``rule`` on ``mesh``, in canonical order.

    >>> from topofind.engine.examples import topology_0
    >>> from topofind.engine.library import builtin_library
    >>> J = builtin_library()["J"]
    >>> len(list(J.matches(topology_0()))), len(candidate_sites(topology_0(), J))  # 32 edges, 3 kinds of strip
    (32, 3)
    """
    return [orbit[0] for orbit in (memo or SiteMemo())(mesh, rule)]


def orbit_sites(mesh, rule, orbit) -> list[list[tuple[int, int]]]:
    """The sites "the whole orbit" applies, as groups: one group per site of ``orbit``, or for a
    strip rule one per strip (its sites in canonical order: the first is applied, the others
    stand in when an earlier step of the orbit removed it)."""
    if not acts_on_strip(rule):
        return [[s] for s in orbit]
    try:
        strips = collect_strips(mesh)
    except MeshError:
        return [[s] for s in orbit]
    strip_of = {e: i for i, s in enumerate(strips) for e in s.edges}
    groups: dict = {}
    for s in orbit:
        groups.setdefault(strip_of.get(frozenset(s), s), []).append(s)
    return list(groups.values())  # in the order of their first sites: canonical
