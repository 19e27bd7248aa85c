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
>>> len(list(K.matches(mesh))), len(candidate_sites(mesh, K))  # 12 matches, 6 classes
(12, 6)
"""

from __future__ import annotations

import hashlib

__all__ = ["stable_colours", "site_key", "candidate_sites", "site_classes", "result_hash", "mesh_key"]


def mesh_key(mesh) -> tuple:
    """A hashable snapshot of a mesh's topology and key counters (for memoising)."""
    return (tuple(sorted((f, tuple(c)) for f, c in mesh.face.items())), tuple(sorted(mesh.face_pole.items())),
            mesh.next_vertex_key, mesh.next_face_key)


def _h(text: str) -> str:
    return hashlib.blake2b(text.encode(), digest_size=8).hexdigest()


def stable_colours(mesh) -> dict:
    """Oriented colour refinement of the mesh until no colour class splits:
    ``{("v", key) | ("f", key): colour}``, colours being strings independent of the keys.

    A vertex's new colour is its colour and the multisets of its neighbours' and faces'; a face's,
    its colour and its corners' colours in cyclic order (the least rotation, not reflected: a
    site and its mirror image differ, so that a relabelled copy of the mesh, whose faces turn
    the same way, decodes every later step the same way).

    >>> from topofind.engine.examples import grid
    >>> c = stable_colours(grid(2, 2))
    >>> len({c[("v", v)] for v in range(9)})  # corners, side midpoints, centre
    3
    """
    nbrs = {v: set() for v in mesh.vertex}
    faces_of = {v: [] for v in mesh.vertex}
    for f, cycle in mesh.face.items():
        for i, x in enumerate(cycle):
            y = cycle[(i + 1) % len(cycle)]
            nbrs[x].add(y)
            nbrs[y].add(x)
            faces_of[x].append(f)
    colour = {("v", v): _h("vp" if mesh.is_pole(v) else "vb" if mesh.is_boundary_vertex(v) else "vi") for v in mesh.vertex}
    colour.update({("f", f): _h(f"fp{len(c)}" if mesh.face_pole.get(f) is not None else f"f{len(c)}")
                   for f, c in mesh.face.items()})
    classes = len(set(colour.values()))
    for _ in range(len(colour)):
        new = {}
        for v in mesh.vertex:
            new[("v", v)] = _h(colour[("v", v)] + "|" + ",".join(sorted(colour[("v", u)] for u in nbrs[v])) + "|"
                               + ",".join(sorted(colour[("f", f)] for f in faces_of[v])))
        for f, cycle in mesh.face.items():
            pole = mesh.face_pole.get(f)
            ring = [colour[("v", x)] + ("*" if x == pole else "") for x in cycle]
            new[("f", f)] = _h(colour[("f", f)] + "|" + min(",".join(ring[i:] + ring[:i]) for i in range(len(ring))))
        count = len(set(new.values()))
        colour = new
        if count == classes:
            break
        classes = count
    return colour


def site_key(colours: dict, match) -> tuple:
    """A match's key: the colours of its bound vertices (by the rule's names) and faces. A strip
    rule matches an edge once, in the direction its keys give (u < v): its key is unordered."""
    env = match.bindings
    rule = match.rule
    vertices = tuple(colours[("v", env[name])] for name in sorted(env))
    if rule.edge_anchor and rule.is_strip_rule:
        vertices = tuple(sorted(vertices))
    return vertices + tuple(colours[("f", f)] for f in match.faces)


def candidate_sites(mesh, rule, colours: dict | None = None) -> list[tuple[int, int]]:
    """One site per class of symmetric matches of ``rule`` on ``mesh``, in canonical order.

    Examples
    --------
    >>> from topofind.engine.examples import topology_0
    >>> from topofind.engine.library import builtin_library
    >>> J = builtin_library()["J"]
    >>> len(list(J.matches(topology_0()))), len(candidate_sites(topology_0(), J))  # J matches each edge once
    (32, 6)
    """
    return [site for _, site in site_classes(mesh, rule, colours)]


def result_hash(mesh, rule, site) -> str:
    """The WL hash of ``rule`` applied at ``site`` ("" when refused); the mesh is left as it was."""
    from topofind.engine.apply import apply_rule
    from topofind.engine.isomorphism import canonical_hash
    from topofind.errors import RuleRefused

    class _Undo(Exception):
        pass

    out = ""
    try:
        with mesh.transaction():
            try:
                apply_rule(mesh, rule, site)
            except RuleRefused:
                return ""
            out = canonical_hash(mesh)
            raise _Undo
    except _Undo:
        return out


def site_classes(mesh, rule, colours: dict | None = None) -> list[tuple[tuple, tuple[int, int]]]:
    """``(key, site)`` of each class, sorted by key (see `candidate_sites`).

    Colour refinement cannot tell every pair of sites apart that no symmetry exchanges; so the
    sites of a key that has several are applied, and split by the hash of their results
    (refused ones apart): the key then ends with that hash.
    """
    colours = colours if colours is not None else stable_colours(mesh)
    members: dict[tuple, list[tuple[int, int]]] = {}
    for match in rule.matches(mesh):
        members.setdefault(site_key(colours, match), []).append(tuple(match.site))
    out = []
    for key, sites in members.items():
        if len(sites) == 1:
            out.append((key + ("",), sites[0]))
            continue
        first: dict[str, tuple[int, int]] = {}
        for site in sites:
            first.setdefault(result_hash(mesh, rule, site), site)
        out.extend((key + (h,), site) for h, site in first.items())
    return sorted(out)
