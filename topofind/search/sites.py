"""Where a rule may apply: its sites on a mesh, one per symmetry class, in an order that does not
depend on the mesh's vertex keys.

A genome step says "rule R at the site picked by u in [0, 1)". For the same genome to mean the
same design on a relabelled copy of the mesh, the list of sites must be the same up to the
relabelling. `candidate_sites` builds it from the rule's matches: each match gets a key, the
stable colours (colour refinement, the Weisfeiler-Lehman test run until the partition stops
splitting) of the vertices and faces it binds, in the rule's own order of names. Matches with
equal keys are one class (sites exchanged by a symmetry of the mesh have equal keys; the rare
non-symmetric sites that colour refinement cannot tell apart are merged too); the first of each
class in match order is its site, and the classes are sorted by key. Whether the rule then
applies is for the step to find out: a refused step is skipped and its record says why.

This is the interim site choice of the search: the lead swaps in the exact symmetry orbits of a
rule's sites and their canonical order when they land in the engine; only this module changes.

Examples
--------
>>> from topofind.engine.examples import grid
>>> from topofind.engine.library import builtin_library
>>> K = builtin_library()["K"]
>>> mesh = grid(3, 1)
>>> len(list(K.matches(mesh))), len(candidate_sites(mesh, K))  # 12 matches, 5 classes by symmetry
(12, 5)
"""

from __future__ import annotations

import hashlib

from topofind.engine.isomorphism import incidence_graph

__all__ = ["stable_colours", "site_key", "candidate_sites", "mesh_key"]


def mesh_key(mesh) -> tuple:
    """A hashable snapshot of a mesh's topology and key counters (for memoising)."""
    return (tuple(sorted((f, tuple(c)) for f, c in mesh.face.items())), tuple(sorted(mesh.face_pole.items())),
            mesh.next_vertex_key, mesh.next_face_key)


def _h(text: str) -> str:
    return hashlib.blake2b(text.encode(), digest_size=8).hexdigest()


def stable_colours(mesh) -> dict:
    """Colour refinement of the mesh's incidence graph until no colour class splits:
    ``{("v", key) | ("f", key): colour}``, colours being strings independent of the keys.

    >>> from topofind.engine.examples import grid
    >>> c = stable_colours(grid(2, 2))
    >>> len({c[("v", v)] for v in range(9)})  # corners, side midpoints, centre
    3
    """
    g = incidence_graph(mesh)
    colour = {n: _h(d["label"]) for n, d in g.nodes(data=True)}
    classes = len(set(colour.values()))
    for _ in range(g.number_of_nodes()):
        new = {n: _h(colour[n] + "|" + ",".join(sorted(f"{g.edges[n, m]['label']}:{colour[m]}" for m in g[n])))
               for n in g}
        count = len(set(new.values()))
        colour = new
        if count == classes:
            break
        classes = count
    return colour


def site_key(colours: dict, match) -> tuple:
    """A match's key: the colours of its bound vertices (by the rule's names) and faces."""
    env = match.bindings
    return tuple(colours[("v", env[name])] for name in sorted(env)) + tuple(colours[("f", f)] for f in match.faces)


def candidate_sites(mesh, rule, colours: dict | None = None) -> list[tuple[int, int]]:
    """One site per class of symmetric matches of ``rule`` on ``mesh``, in canonical order.

    Examples
    --------
    >>> from topofind.engine.examples import topology_0
    >>> from topofind.engine.library import builtin_library
    >>> J = builtin_library()["J"]
    >>> len(list(J.matches(topology_0()))), len(candidate_sites(topology_0(), J))  # J matches each edge once
    (32, 9)
    """
    return [site for _, site in site_classes(mesh, rule, colours)]


def site_classes(mesh, rule, colours: dict | None = None) -> list[tuple[tuple, tuple[int, int]]]:
    """``(key, site)`` of each class, sorted by key (see `candidate_sites`)."""
    colours = colours if colours is not None else stable_colours(mesh)
    first: dict[tuple, tuple[int, int]] = {}
    for match in rule.matches(mesh):
        first.setdefault(site_key(colours, match), tuple(match.site))
    return sorted(first.items())
