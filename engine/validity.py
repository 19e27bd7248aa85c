"""Validity of a coarse quad mesh: every problem found, not just a boolean.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> problems(topology_0())
[]
>>> m = topology_0(); _ = m.add_vertex((0, 0))
>>> [p.kind for p in problems(m)]
['isolated_vertex']
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .mesh import QuadMesh
from .topology import boundary_loops, index_sum

__all__ = ["Problem", "problems", "is_valid"]


@dataclass(frozen=True)
class Problem:
    kind: str
    message: str
    vertices: tuple[int, ...] = field(default=())
    faces: tuple[int, ...] = field(default=())

    def __str__(self) -> str:
        return self.message


def problems(mesh: QuadMesh, euler: int | None = None, boundaries: int | None = None) -> list[Problem]:
    """Check a coarse quad mesh; return every problem found (an empty list if valid).

    Checks: faces are quads or pseudo-quads (a triangle with its pole); no hanging vertices are
    left; no isolated vertices; every vertex is manifold (its faces form one fan, with at most one
    boundary gap); the half-edge map agrees with the faces; the index sum equals chi. If
    ``euler`` or ``boundaries`` are given, chi and the number of boundary loops must equal them.
    """
    out: list[Problem] = []
    he = mesh.halfedge
    for f in sorted(mesh.face):
        cycle = mesh.face[f]
        pole = mesh.face_pole.get(f)
        if pole is None and len(cycle) != 4:
            what = "a triangle without a pole" if len(cycle) == 3 else f"a {len(cycle)}-gon"
            out.append(Problem("not_quad", f"face {f} is {what}: {cycle}", faces=(f,)))
        elif pole is not None and (len(cycle) != 3 or pole not in cycle):
            out.append(Problem("bad_pseudo_quad", f"pseudo-quad {f} {cycle} with pole {pole} is not a triangle at its pole", faces=(f,)))
        if mesh.hanging.get(f):
            out.append(Problem("hanging", f"face {f} still has hanging vertices {sorted(mesh.hanging[f])}", faces=(f,)))
        n = len(cycle)
        for i in range(n):
            a, b = cycle[i], cycle[(i + 1) % n]
            if he.get(a, {}).get(b) != f:
                out.append(Problem("halfedge", f"half-edge {a}->{b} does not point to face {f}", (a, b), (f,)))
    for v in sorted(mesh.vertex):
        problem = vertex_problem(mesh, v)
        if problem:
            out.append(Problem(problem[0], problem[1], (v,)))
    chi = mesh.euler()
    if not any(p.kind in ("not_quad", "bad_pseudo_quad", "hanging") for p in out):
        s = index_sum(mesh)
        if s != chi:
            out.append(Problem("index_sum", f"the index sum {s} differs from chi = {chi}"))
    if euler is not None and chi != euler:
        out.append(Problem("euler", f"chi is {chi}, expected {euler}"))
    if boundaries is not None:
        nb = len(boundary_loops(mesh))
        if nb != boundaries:
            out.append(Problem("boundaries", f"{nb} boundary loops, expected {boundaries}"))
    return out


def vertex_problem(mesh: QuadMesh, v: int) -> tuple[str, str] | None:
    """Whether vertex v is isolated or not manifold: (kind, message), or None if it is fine.

    Manifold means its faces form one fan, closed inside and with one gap on the boundary.
    """
    he = mesh.halfedge
    nbrs = he[v]
    if not nbrs:
        return "isolated_vertex", f"vertex {v} belongs to no face"
    starts = [w for w in nbrs if he[w][v] is None]  # edges w -> v with no face: fan starts
    if len(starts) > 1:
        return "non_manifold_vertex", f"vertex {v} lies on {len(starts)} boundary passes (pinched)"
    n_faces = sum(1 for fc in nbrs.values() if fc is not None)
    start = starts[0] if starts else next(iter(nbrs))
    count, w, seen = 0, start, set()
    while True:
        fc = nbrs.get(w)
        if fc is None or fc in seen:
            break
        seen.add(fc)
        count += 1
        cyc = mesh.face[fc]
        w = cyc[cyc.index(v) - 1]  # edge v-w is the next one around v
        if w == start:
            break
    if count != n_faces:
        return "non_manifold_vertex", f"the faces around vertex {v} form more than one fan"
    return None


def is_valid(mesh: QuadMesh, **expected) -> bool:
    return not problems(mesh, **expected)
