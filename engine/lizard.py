"""Lizard strings: a site-free turtle encoding of strip additions and deletions.

A *lizard* stands on a vertex (its tail) and looks along an edge at a neighbour (its head): the
half-edge ``tail -> head``. It reads a string of letters (the encoding of compas_quad's lizard,
strip-grammar.md §4; our semantics are written out here):

* ``t`` **turn**: step onto the head, then look along the next edge of the face on the left
  (``h <- next(h)``); on the boundary it follows the boundary. Repeated t's walk round a face.
* ``p`` **pivot**: stay, and look at the next neighbour round the tail (``h <- next(twin(h))``).
* ``a`` **add**: the first ``a`` starts recording the vertices the lizard stands on; the second
  adds a strip along them (`topofind.engine.addition.add_strip`; closed when the lizard came back
  to where it started). The lizard then stands on the right copy of its vertex, looking at its
  head if that copy still sees it, else across the new strip.
* ``d`` **delete**: collapse the strip crossing the edge the lizard looks along (rule J); the
  lizard pivots first and then stands on the merged vertex, looking at the merged pivot head.

Any number of additions and deletions per string are allowed. A string is a genome that needs
no vertex keys: `lizard_start` gives a start fixed by the mesh alone, and `lizard_sites` the
starts a site-less step ``L[...]`` ranges over (every half-edge, one per symmetry class).

The whole walk runs in one transaction: an unknown letter, a strip that cannot be added (an
open path ending inside the mesh, ...) or an unclosed ``a`` leaves the mesh unchanged.

Examples
--------
>>> from topofind.engine.examples import grid
>>> m = grid(2, 2)
>>> run = run_lizard(m, "attta", (0, 1))    # the path 0, 1, 4, 3 (strip-grammar.md's example)
>>> run.paths
[(0, 1, 4, 3)]
>>> m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()
(13, 19, 7)
>>> all_lizard_strings(2, "atp")
['aa', 'at', 'ap', 'ta', 'tt', 'tp', 'pa', 'pt', 'pp']
"""

from __future__ import annotations

import itertools
import random
from dataclasses import dataclass, field

from topofind.errors import InputError, RewriteError

from .mesh import QuadMesh

__all__ = [
    "LETTERS",
    "LizardError",
    "LizardStringError",
    "LizardRun",
    "run_lizard",
    "lizard_start",
    "all_lizard_strings",
    "random_lizard_string",
    "lizard_sites",
]

LETTERS = "tpad"


class LizardStringError(InputError):
    """A lizard string with a letter that is not t, p, a or d."""


class LizardError(RewriteError):
    """A lizard walk that cannot be carried out; the message names the letter and why."""


@dataclass
class LizardRun:
    """What a lizard walk did: the strips added (their paths) and deleted, and where it ended."""

    string: str
    start: tuple[int, int]
    state: tuple[int, int]
    paths: list[tuple[int, ...]] = field(default_factory=list)
    deleted: list[tuple[int, int]] = field(default_factory=list)


def lizard_start(mesh: QuadMesh) -> tuple[int, int]:
    """A start fixed by the mesh alone: the smallest key, looking at its smallest neighbour."""
    u = min(mesh.vertex)
    return (u, min(mesh.halfedge[u]))


def check_string(string: str) -> None:
    """Refuse a string with a letter other than t, p, a, d (naming the letter and its position)."""
    for i, c in enumerate(string):
        if c not in LETTERS:
            raise LizardStringError(
                f"lizard string '{string}': letter {i + 1} '{c}' is unknown (t turn, p pivot, a add, d delete)"
            )


def _turn(mesh: QuadMesh, tail: int, head: int) -> tuple[int, int]:
    he = mesh.halfedge
    f = he[tail][head]
    if f is None:  # the exterior is on the left: follow the boundary
        nxt = next(w for w, g in he[head].items() if g is None)
        return head, nxt
    cyc = mesh.face[f]
    return head, cyc[(cyc.index(head) + 1) % len(cyc)]


def _pivot(mesh: QuadMesh, tail: int, head: int) -> tuple[int, int]:
    he = mesh.halfedge
    f = he[head][tail]
    if f is None:  # across the boundary gap: the first neighbour after it
        return tail, next(w for w, g in he[tail].items() if g is None)
    cyc = mesh.face[f]
    return tail, cyc[(cyc.index(tail) + 1) % len(cyc)]


def run_lizard(mesh: QuadMesh, string: str, start: tuple[int, int] | None = None) -> LizardRun:
    """Walk a lizard string on the mesh, in place.

    Parameters
    ----------
    mesh : QuadMesh
    string : str
        Letters t, p, a, d.
    start : (int, int), optional
        The half-edge ``tail -> head`` the lizard starts on; `lizard_start` if omitted.

    Raises
    ------
    LizardStringError
        On an unknown letter (nothing has changed).
    LizardError
        If the start is not a half-edge, an ``a`` is never closed, or an addition or deletion is
        refused (the mesh is rolled back to where it was before the string).
    """
    check_string(string)
    tail, head = start if start is not None else lizard_start(mesh)
    if tail not in mesh.vertex or head not in mesh.vertex or not mesh.has_edge(tail, head):
        raise LizardError(f"lizard string '{string}': the start ({tail},{head}) is not a half-edge of the mesh")
    run = LizardRun(string, (tail, head), (tail, head))
    with mesh.transaction():
        path: list[int] | None = None
        opened_at = 0
        for i, c in enumerate(string):
            where = f"lizard string '{string}', letter {i + 1} '{c}'"
            if c == "t":
                tail, head = _turn(mesh, tail, head)
                if path is not None:
                    path.append(tail)
            elif c == "p":
                tail, head = _pivot(mesh, tail, head)
            elif c == "a":
                if path is None:
                    path, opened_at = [tail], i + 1
                    continue
                tail, head = _add(mesh, path, tail, head, where)
                run.paths.append(tuple(path))
                path = None
            else:
                tail, head = _delete(mesh, tail, head, where)
                run.deleted.append(run.state)
                if path is not None:
                    raise LizardError(f"{where}: a strip cannot be deleted while one is being added (from letter {opened_at})")
            run.state = (tail, head)
        if path is not None:
            raise LizardError(f"lizard string '{string}': the strip started at letter {opened_at} is never ended (an 'a' is missing)")
    return run


def _add(mesh, path, tail, head, where):
    from .addition import add_strip

    if len(path) < 2:
        raise LizardError(f"{where}: the lizard has not moved since the strip started; put a 't' between the two 'a's")
    try:
        added = add_strip(mesh, path)
    except RewriteError as exc:
        raise LizardError(f"{where}: {exc}") from None
    right, left = added.rungs[0] if added.closed else added.rungs[-1]
    for copy in (right, left):
        if mesh.has_edge(copy, head):
            return copy, head
    return right, left


def _delete(mesh, tail, head, where):
    from .collapse import CollapseError, collapse_strip, rung_components

    _, look = _pivot(mesh, tail, head)
    try:
        strip = collapse_strip(mesh, tail, head)
    except (CollapseError, RewriteError) as exc:
        raise LizardError(f"{where}: {exc}") from None
    rep = {x: g[0] for g in rung_components(strip) for x in g}
    new_tail, new_head = rep.get(tail, tail), rep.get(look, look)
    if new_tail == new_head or new_head not in mesh.vertex or not mesh.has_edge(new_tail, new_head):
        raise LizardError(f"{where}: after the deletion the lizard has no edge to look along")
    return new_tail, new_head


def all_lizard_strings(length: int, letters: str = "tpa") -> list[str]:
    """Every string of ``length`` letters, in lexicographic order of ``letters`` (exhaustive search)."""
    check_string(letters)
    return ["".join(s) for s in itertools.product(letters, repeat=length)]


def random_lizard_string(length: int, rng: random.Random | int | None = None, weights: dict | None = None) -> str:
    """A random string of ``length`` letters drawn with ``weights`` (default t 0.5, p 0.3, a 0.2).

    An odd number of ``a``'s gets a closing ``a`` appended, so that every strip started is ended.

    >>> s = random_lizard_string(12, rng=3)
    >>> len(s) >= 12 and s.count("a") % 2 == 0
    True
    """
    rng = rng if isinstance(rng, random.Random) else random.Random(rng)
    weights = weights or {"t": 0.5, "p": 0.3, "a": 0.2}
    check_string("".join(weights))
    letters, w = zip(*weights.items())
    s = "".join(rng.choices(letters, weights=w, k=length))
    return s + "a" if s.count("a") % 2 else s


def lizard_sites(mesh: QuadMesh, form=None) -> list[tuple[int, int]]:
    """The starts a site-less lizard step ``L[letters]`` ranges over: every half-edge of the mesh,
    one per class of the mesh's orientation-preserving symmetries.

    A walk is made of ``next`` and ``twin`` steps and strip additions and deletions, which every
    orientation-preserving automorphism commutes with: two starts of one class give the same
    topology, whatever the string. (A reflection does not: it turns ``t`` into a walk the other
    way round the face.) The representatives are the canonically smallest of their classes, the
    classes in canonical order, as `topofind.engine.symmetry.site_classes` gives them for rules.

    Parameters
    ----------
    mesh : QuadMesh
    form : Canonical, optional
        The mesh's canonical form with its group (feature vertices coloured if the mesh has any).

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> len(lizard_sites(grid(2, 2)))   # 24 half-edges, four to a class under the quarter turns
    6
    """
    from .canonical import canonical_form
    from .symmetry import orbits

    sites = sorted((u, v) for u in mesh.halfedge for v in mesh.halfedge[u])
    if not sites:
        return []
    if form is None:
        form = canonical_form(mesh, features=any(a.get("feature") for a in mesh.vertex.values()))
    return [c[0] for c in orbits(sites, form)]
