"""Topological queries on a coarse quad mesh: boundaries, singularities, the index sum.

Pure functions of a `QuadMesh`, in the manner of networkx algorithms.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> m = topology_0()
>>> len(boundary_loops(m)), m.euler()
(2, 0)
>>> singularity_census(m)
{'interior': {5: 4}, 'boundary': {2: 4}}
>>> index_sum(m) == m.euler()
True
"""

from __future__ import annotations

from fractions import Fraction

from .mesh import QuadMesh

__all__ = [
    "boundary_loops",
    "boundary_halfedges",
    "vertex_index",
    "index_sum",
    "singularities",
    "singularity_census",
    "is_singular",
]


def boundary_halfedges(mesh: QuadMesh) -> list[tuple[int, int]]:
    """Half-edges ``u -> v`` with no face (the boundary side), sorted."""
    return sorted((u, v) for u, nbrs in mesh.halfedge.items() for v, f in nbrs.items() if f is None)


def boundary_loops(mesh: QuadMesh) -> list[list[int]]:
    """The boundary loops, each a vertex cycle, in a deterministic order.

    A loop follows the face-less half-edges; it runs clockwise around the mesh (the faces are on
    its right). Loops are listed by their smallest vertex key and start there. A vertex on two
    loop passes (a pinched, non-manifold boundary) makes the walk ambiguous; `validity.problems`
    reports it, and here the walk takes the first exit in key order.
    """
    out_edges: dict[int, list[int]] = {}
    for u, v in boundary_halfedges(mesh):
        out_edges.setdefault(u, []).append(v)
    used: set[tuple[int, int]] = set()
    loops = []
    for u0 in sorted(out_edges):
        for v0 in out_edges[u0]:
            if (u0, v0) in used:
                continue
            loop = [u0]
            u, v = u0, v0
            while True:
                used.add((u, v))
                if v == u0:
                    break
                loop.append(v)
                nxt = [w for w in out_edges.get(v, ()) if (v, w) not in used]
                if not nxt:
                    break
                u, v = v, nxt[0]
            k = loop.index(min(loop))
            loops.append(loop[k:] + loop[:k])
    loops.sort(key=lambda lp: lp[0])
    return loops


def is_singular(mesh: QuadMesh, v: int) -> bool:
    """Valence differs from the regular one: 4 inside, 3 on the boundary (poles are not counted)."""
    if mesh.is_pole(v):
        return False
    regular = 3 if mesh.is_boundary_vertex(v) else 4
    return mesh.valence(v) != regular


def singularities(mesh: QuadMesh) -> dict[int, tuple[str, int]]:
    """Singular non-pole vertices: key -> ('interior' | 'boundary', valence)."""
    out = {}
    for v in sorted(mesh.vertex):
        if mesh.is_pole(v):
            continue
        b = mesh.is_boundary_vertex(v)
        k = mesh.valence(v)
        if k != (3 if b else 4):
            out[v] = ("boundary" if b else "interior", k)
    return out


def singularity_census(mesh: QuadMesh) -> dict[str, dict[int, int]]:
    """Count of singular non-pole vertices by position and valence.

    Returns ``{"interior": {valence: count}, "boundary": {valence: count}}`` with sorted keys.
    (The same count as `singularities`, in one pass over the half-edges: enumeration calls it
    for every result it keeps.)
    """
    poles = mesh._pole_faces
    interior: dict[int, int] = {}
    boundary: dict[int, int] = {}
    for v, nbrs in mesh.halfedge.items():
        if v in poles:
            continue
        k = len(nbrs)
        # a vertex has as many boundary sides leaving it as reaching it (each face at v uses one
        # of each), so an outgoing boundary side alone tells a boundary vertex
        if None in nbrs.values():
            if k != 3:
                boundary[k] = boundary.get(k, 0) + 1
        elif k != 4:
            interior[k] = interior.get(k, 0) + 1
    return {"interior": dict(sorted(interior.items())), "boundary": dict(sorted(boundary.items()))}


def vertex_index(mesh: QuadMesh, v: int) -> Fraction:
    """The topological index of a vertex (docs/algorithms.md §0.2, pole-aware).

    Interior: (4 - k)/4; boundary: (3 - k)/4, with k the valence. Each pseudo-quad whose pole is
    ``v`` adds 1/4: a full pole then has index 1 inside and 1/2 on the boundary, and a partial
    pole (regular - k')/4 with k' its faces that are not its pseudo-quads (+1 on the boundary),
    the convention of the authors' 2019+ code. Derivation: with Q quads and T pole triangles,
    4Q + 3T = 2E - E_b gives 4 chi = sum_int (4 - k) + sum_bnd (3 - k) + T.
    """
    regular = 3 if mesh.is_boundary_vertex(v) else 4
    return Fraction(regular - mesh.valence(v) + mesh._pole_faces.get(v, 0), 4)


def index_sum(mesh: QuadMesh) -> Fraction:
    """Sum of the vertex indices; equals the Euler characteristic on a valid mesh."""
    total = 0  # in quarters, with integers: this runs after every checked edit
    pole_faces = mesh._pole_faces
    for v, nbrs in mesh.halfedge.items():
        regular = 3 if mesh.is_boundary_vertex(v) else 4
        total += regular - len(nbrs) + pole_faces.get(v, 0)
    return Fraction(total, 4)
