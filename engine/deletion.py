"""Strip deletion that keeps the boundaries (rule Jb; compas_singular's ``preserve_boundaries``).

Collapsing a strip can pinch a boundary loop (leave it with one or two edges) or make it vanish
(close a hole). Plain J refuses then. `collapse_strip_keeping_boundaries` first splits the strips
that would otherwise disappear from the loop, then collapses:

* a loop left with **one** surviving edge: the strip through that edge is split into three;
* a loop left with **two** surviving edges: the strips through both are split into two;

so that every boundary loop keeps at least three edges (strip-grammar.md §3). A loop that would
lose every edge (the strip covers the whole loop) cannot be saved and is refused.

The splits and the collapse run inside the caller's transaction: a refusal undoes the splits too.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.collapse import collapse_strip
>>> m = topology_0()
>>> _ = collapse_strip_keeping_boundaries(m, 13, 5)      # radial-bottom: plain J collapses it too
>>> m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()
(17, 27, 10)
"""

from __future__ import annotations

from .collapse import CollapseError, _loop_through, collapse_strip, rung_components
from .mesh import QuadMesh
from .propagation import propagate, split_edge
from .strips import strip_of_edge

__all__ = ["collapse_strip_keeping_boundaries", "strips_to_split"]


def strips_to_split(mesh: QuadMesh, u: int, v: int) -> list[tuple[tuple[int, int], int]]:
    """The boundary edges whose strips must be split before collapsing the strip through u-v.

    Returns ``[((a, b), parts), ...]``: split the strip through boundary edge a-b into ``parts``.

    Raises
    ------
    CollapseError
        If a boundary loop would lose every edge.
    """
    strip = strip_of_edge(mesh, u, v)
    rep = {x: g[0] for g in rung_components(strip) for x in g}
    seen: set[int] = set()
    out = []
    for x in sorted(rep):
        if x in seen or not mesh.is_boundary_vertex(x):
            continue
        loop = _loop_through(mesh, x)
        seen.update(loop)
        n = len(loop)
        survivors = [
            (loop[i], loop[(i + 1) % n]) for i in range(n)
            if rep.get(loop[i], loop[i]) != rep.get(loop[(i + 1) % n], loop[(i + 1) % n])
        ]
        if not survivors:
            raise CollapseError(
                f"collapsing the strip through {u}-{v} would delete the whole boundary loop through vertex {min(loop)}"
            )
        if len(survivors) == 1:
            out.append((survivors[0], 3))
        elif len(survivors) == 2:
            out.extend((e, 2) for e in survivors)
    return out


def collapse_strip_keeping_boundaries(mesh: QuadMesh, u: int, v: int) -> list[int]:
    """Split what must be split so that no boundary pinches or vanishes, then collapse the strip
    through u-v. Returns the faces that need propagation (none: it propagates its own splits).

    Call it inside `QuadMesh.transaction` (as `apply_batch` does).
    """
    for _ in range(4):  # plan, split, and plan again until every loop keeps three edges
        plan = strips_to_split(mesh, u, v)
        if not plan:
            break
        for (x, y), parts in plan:
            if not mesh.has_edge(x, y):
                continue  # already split: both survivors lie in one strip
            for k in range(parts - 1):
                w = split_edge(mesh, x, y, 1.0 / (parts - k))
                propagate(mesh, list(mesh.vertex_faces(w)))
                x = w  # the next cut goes on the rest of the edge, w-y
    collapse_strip(mesh, u, v)
    return []
