"""Strips (dual chords) and polyedges of a coarse quad mesh.

A *strip* is the chain of faces crossed by walking from an edge to the opposite edge of each face
(docs/algorithms.md §3.1). Its *rungs* are the edges it crosses, in order. A strip is open (both ends on
the boundary or at a pole) or closed, and may cross itself (a face then appears twice, once per
pair of opposite sides). In a pseudo-quad (a triangle with pole p), the two edges touching p are
opposite each other (the strip turns around the pole) and the edge away from p is opposite the
degenerate side (p, p), where the strip ends.

Examples
--------
>>> from topofind.engine.examples import grid
>>> m = grid(3, 2)
>>> s = strip_of_edge(m, 0, 1)
>>> len(s.faces), s.closed, s.ends
(2, False, ('boundary', 'boundary'))
>>> len(collect_strips(m))
5
"""

from __future__ import annotations

from dataclasses import dataclass

from .mesh import MeshError, QuadMesh

__all__ = ["Strip", "opposite_halfedge", "strip_of_edge", "collect_strips", "polyedge"]


@dataclass(frozen=True)
class Strip:
    """A strip: rungs ``r0, r1, ...`` with ``faces[i]`` between ``rungs[i]`` and ``rungs[i + 1]``.

    Each rung (u, v) is oriented so that the face after it lies on its left. A rung ``(p, p)``
    is the degenerate side of a pseudo-quad: the strip ends at pole p. For a closed strip the
    last face leads back to the first rung, and ``len(faces) == len(rungs)``.
    """

    rungs: tuple[tuple[int, int], ...]
    faces: tuple[int, ...]
    closed: bool
    ends: tuple[str, str] | None  # ('boundary' | 'pole', ...) for open strips, None if closed

    @property
    def edges(self) -> frozenset[frozenset[int]]:
        """The rungs as unordered edges (degenerate pole rungs left out)."""
        return frozenset(frozenset(r) for r in self.rungs if r[0] != r[1])

    @property
    def self_crossing(self) -> bool:
        return len(set(self.faces)) != len(self.faces)

    def __len__(self) -> int:
        return len(self.faces)


def opposite_halfedge(mesh: QuadMesh, u: int, v: int) -> tuple[int, int] | None:
    """In the face traversing u -> v, the opposite side as the half-edge (x, w) of the next face.

    Returns the half-edge through which the strip leaves the face (oriented so that the next
    face is on its left), ``(p, p)`` if the strip ends at pole p, or None if u -> v has no face.

    Raises
    ------
    MeshError
        If the face is neither a quad nor a pseudo-quad.
    """
    f = mesh.halfedge[u][v]
    if f is None:
        return None
    cycle = mesh.face[f]
    n = len(cycle)
    i = cycle.index(u)
    pole = mesh.face_pole.get(f)
    if pole is None:
        if n != 4:
            raise MeshError(f"face {f} has {n} vertices: strips need quads and pseudo-quads")
        w, x = cycle[(i + 2) % 4], cycle[(i + 3) % 4]
        return (x, w)
    if n != 3:
        raise MeshError(f"pseudo-quad {f} has {n} vertices: expected a triangle")
    w = cycle[(i + 2) % 3]
    if u == pole:  # (p, v) is opposite (w, p): continue through (p, w)
        return (pole, w)
    if v == pole:  # (u, p) is opposite (p, w): continue through (w, p)
        return (w, pole)
    return (pole, pole)  # the edge away from the pole is opposite the degenerate side


def _walk(mesh: QuadMesh, u0: int, v0: int):
    rungs = [(u0, v0)]
    faces = []
    u, v = u0, v0
    limit = 2 * mesh.number_of_faces() + 2
    while True:
        f = mesh.halfedge[u][v]
        if f is None:
            return rungs, faces, "boundary"
        nxt = opposite_halfedge(mesh, u, v)
        faces.append(f)
        if nxt[0] == nxt[1]:
            rungs.append(nxt)
            return rungs, faces, "pole"
        if nxt == (u0, v0):
            return rungs, faces, "closed"
        rungs.append(nxt)
        u, v = nxt
        if len(faces) > limit:  # pragma: no cover - only on a corrupted half-edge map
            raise MeshError(f"strip walk from {u0}-{v0} does not terminate")


def strip_of_edge(mesh: QuadMesh, u: int, v: int) -> Strip:
    """The strip that crosses edge u-v (either orientation).

    Raises
    ------
    MeshError
        If u-v is not an edge, or the strip meets a face that is not a quad or pseudo-quad.
    """
    if not mesh.has_edge(u, v):
        raise MeshError(f"{u}-{v} is not an edge of the mesh")
    fwd, ffaces, fend = _walk(mesh, u, v)
    if fend == "closed":
        return Strip(tuple(fwd), tuple(ffaces), True, None)
    back, bfaces, bend = _walk(mesh, v, u)
    rungs = [(b, a) for (a, b) in reversed(back[1:])] + fwd
    faces = list(reversed(bfaces)) + ffaces
    return Strip(tuple(rungs), tuple(faces), False, (bend, fend))


def collect_strips(mesh: QuadMesh) -> list[Strip]:
    """Every strip once, in a deterministic order (by the smallest edge not yet assigned)."""
    seen: set[frozenset[int]] = set()
    strips = []
    for u, v in mesh.edges():
        e = frozenset((u, v))
        if e in seen:
            continue
        s = strip_of_edge(mesh, u, v)
        seen.update(s.edges)
        strips.append(s)
    return strips


def polyedge(mesh: QuadMesh, u: int, v: int) -> list[int]:
    """The polyedge that leaves u through v and goes straight on through regular vertices.

    Straight on means: through an interior 4-valent vertex, the edge opposite the arrival edge
    (two faces away in the rotation); along the boundary, through 3-valent boundary vertices. The
    polyedge stops at a singular vertex, a pole, a corner, or when it closes.
    """
    path = [u, v]
    seen = {(u, v)}
    while True:
        a, b = path[-2], path[-1]
        if mesh.is_pole(b):
            break
        nxt = _straight_on(mesh, a, b)
        if nxt is None or (b, nxt) in seen:
            if nxt is not None:
                path.append(nxt)
            break
        seen.add((b, nxt))
        path.append(nxt)
        if nxt == path[0]:
            break
    return path


def _straight_on(mesh: QuadMesh, a: int, b: int) -> int | None:
    he = mesh.halfedge
    k = mesh.valence(b)
    if mesh.is_boundary_vertex(b):
        if k != 3 or not mesh.is_boundary_edge(a, b):
            return None
        for w in he[b]:
            if w != a and mesh.is_boundary_edge(b, w):
                return w
        return None
    if k != 4:
        return None
    # rotate twice around b, starting from the edge b-a
    f = he[a][b]
    w = a
    for _ in range(2):
        if f is None:
            return None
        cycle = mesh.face[f]
        if len(cycle) != 4:
            return None
        i = cycle.index(b)
        w = cycle[(i + 1) % 4]
        f = he[w][b]
    return w
