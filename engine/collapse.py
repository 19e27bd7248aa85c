"""Strip collapse (rule J), component-based, with the boundary-preservation guard (docs/algorithms.md §3).

Collapsing the strip through an edge deletes the strip's faces and merges each connected group of
its rung vertices into one vertex:

* the merged vertex keeps the smallest key of its group;
* its position is the centroid of the group's vertices that became isolated (old corners and
  boundary positions), else of those that were on the boundary, else of all of them, so corners
  and boundary lines are preserved;
* a quad that loses one side (both ends merged) becomes a pseudo-quad whose pole is the merged
  vertex; a face left with fewer than three distinct vertices, or with a repeated vertex that is
  not a collapsed side, makes the collapse invalid.

Strips are derived from the topology on demand, so strips lying wholly inside the collapsed one
(collateral strips) simply disappear with it.

Guard: each boundary loop must keep at least three edges, and the number of boundary loops and the
Euler characteristic must not change; otherwise `CollapseError` says which loop would pinch or
vanish, and the caller's transaction restores the mesh.
"""

from __future__ import annotations

from networkx.utils import UnionFind

from topofind.errors import RewriteError

from .mesh import MeshError, QuadMesh
from .strips import Strip, strip_of_edge
from .validity import vertex_problem

__all__ = ["CollapseError", "collapse_strip", "rung_components"]


class CollapseError(RewriteError):
    """The strip cannot be collapsed without breaking the mesh; the message says why."""


def rung_components(strip: Strip) -> list[list[int]]:
    """Connected groups of rung vertices (degenerate pole rungs skipped), each sorted."""
    groups = UnionFind()
    for a, b in strip.rungs:
        if a != b:
            groups.union(a, b)
    return sorted(sorted(g) for g in groups.to_sets())


def _loop_through(mesh: QuadMesh, start: int) -> list[int]:
    """The boundary loop through boundary vertex ``start`` (walking face-less half-edges)."""
    he = mesh.halfedge
    loop = [start]
    u = start
    while True:
        nxt = [w for w, f in he[u].items() if f is None]
        if not nxt:
            return loop
        u = min(nxt)
        if u == start or len(loop) > mesh.number_of_edges():
            return loop
        loop.append(u)


def collapse_strip(mesh: QuadMesh, u: int, v: int) -> Strip:
    """Collapse the strip through edge u-v; return the strip that was removed.

    Raises
    ------
    CollapseError
        If a boundary loop would keep fewer than three edges (pinch) or none at all, if a face
        would degenerate, or if the collapse would change the number of boundaries or chi.
    MeshError
        If u-v is not an edge or the strip meets a face that is not a quad or pseudo-quad.

    Call it inside `QuadMesh.transaction` so that a refusal leaves the mesh unchanged.
    """
    strip = strip_of_edge(mesh, u, v)
    groups = rung_components(strip)
    rep = {x: g[0] for g in groups for x in g}

    # -- guard: boundary loops touched by the strip keep >= 3 edges ------------------------
    loops: dict[int, list[int]] = {}
    seen: set[int] = set()
    for x in rep:
        if x not in seen and mesh.is_boundary_vertex(x):
            loop = _loop_through(mesh, x)
            seen.update(loop)
            loops[min(loop)] = loop
    for key, loop in sorted(loops.items()):
        n = len(loop)
        collapsed = sum(
            1 for i in range(n) if rep.get(loop[i], loop[i]) == rep.get(loop[(i + 1) % n], loop[(i + 1) % n])
        )
        remaining = n - collapsed
        if remaining < 3:
            fate = "vanish" if remaining == 0 else f"pinch to {remaining} edge{'s' if remaining != 1 else ''}"
            raise CollapseError(
                f"collapsing the strip through {u}-{v} would make the boundary loop through vertex "
                f"{key} ({n} edges) {fate}; split a strip of that boundary first (rule K)"
            )
    euler_before = mesh.euler()
    n_loops_before = len(loops)
    was_boundary = {x: mesh.is_boundary_vertex(x) for x in rep}

    # -- delete the strip's faces --------------------------------------------------------------
    for f in sorted(set(strip.faces)):
        mesh.delete_face(f)

    # -- merge each group ----------------------------------------------------------------------
    affected: dict[int, None] = {}
    for g in groups:
        alive = [x for x in g if mesh.halfedge[x]]
        if not alive:
            continue
        isolated = [x for x in g if not mesh.halfedge[x]]
        basis = isolated or [x for x in g if was_boundary[x]] or g
        pts = [mesh.xyz(x) for x in basis]
        centroid = tuple(sum(p[k] for p in pts) / len(pts) for k in range(3))
        mesh.set_position(g[0], centroid)
        for x in alive:
            for f in mesh.vertex_faces(x):
                affected[f] = None
    rewritten = []
    for f in affected:
        cycle = mesh.face[f]
        pole = mesh.face_pole.get(f)
        new = [rep.get(x, x) for x in cycle]
        rewritten.append((f, cycle, pole, new))
    for f, *_ in rewritten:
        mesh.delete_face(f)
    for f, old, pole, new in rewritten:
        cycle, new_pole = _dedupe_cycle(new, pole, rep, f, old)
        try:
            mesh.add_face(cycle, key=f, pole=new_pole)
        except MeshError as exc:
            raise CollapseError(f"collapsing the strip through {u}-{v}: {exc}") from None
    for x in list(rep):
        if x in mesh.vertex and not mesh.halfedge[x]:
            mesh.delete_vertex(x)

    # -- post-conditions -----------------------------------------------------------------------
    if mesh.euler() != euler_before:
        raise CollapseError(
            f"collapsing the strip through {u}-{v} would change the Euler characteristic "
            f"from {euler_before} to {mesh.euler()}"
        )
    touched = set(rep.values())
    for f, _, _, _ in rewritten:
        touched.update(mesh.face[f])
    for x in sorted(touched):
        problem = vertex_problem(mesh, x) if x in mesh.vertex else None
        if problem:
            raise CollapseError(f"collapsing the strip through {u}-{v} would pinch the mesh: {problem[1]}")
    after: set[int] = set()
    seen.clear()
    for x in sorted(set(rep.values())):
        if x in mesh.vertex and x not in seen and mesh.is_boundary_vertex(x):
            loop = _loop_through(mesh, x)
            seen.update(loop)
            after.add(min(loop))
    if len(after) != n_loops_before:
        raise CollapseError(
            f"collapsing the strip through {u}-{v} would change the number of boundary loops "
            f"it touches from {n_loops_before} to {len(after)}"
        )
    return strip


def _dedupe_cycle(new: list[int], pole: int | None, rep: dict, f: int, old: list[int]):
    n = len(new)
    out = [new[i] for i in range(n) if new[i] != new[(i + 1) % n]]
    collapsed_at = [new[i] for i in range(n) if new[i] == new[(i + 1) % n]]
    if len(set(out)) != len(out) or len(out) < 3:
        raise CollapseError(f"face {f} {old} would degenerate to {out} after the collapse")
    new_pole = rep.get(pole, pole) if pole is not None else None
    if len(out) == 3:
        if pole is None:
            if len(collapsed_at) != 1:
                raise CollapseError(f"face {f} {old} would become a triangle with no pole")
            new_pole = collapsed_at[0]  # the collapsed side becomes the degenerate side at a pole
        elif collapsed_at:
            raise CollapseError(f"pseudo-quad {f} {old} would lose a side")
    elif len(out) == 4 and pole is not None:  # pragma: no cover - a triangle cannot grow
        raise CollapseError(f"face {f} {old} would change kind")
    return out, new_pole
