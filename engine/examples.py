"""Small coarse meshes written inline: grids, annuli and the paper's topology 0.

Examples
--------
>>> m = topology_0()
>>> m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()
(20, 32, 12)
>>> grid(2, 2).number_of_faces(), annulus(4, 1).euler()
(4, 0)
"""

from __future__ import annotations

import math

from .mesh import QuadMesh

__all__ = ["grid", "annulus", "topology_0", "TOPOLOGY_0_CORNERS", "TOPOLOGY_0_FIVE_VALENT"]


def grid(nx: int, ny: int, size: float = 1.0) -> QuadMesh:
    """An ``nx`` by ``ny`` grid of quads; vertex (i, j) has key ``j * (nx + 1) + i``."""
    if nx < 1 or ny < 1:
        raise ValueError("a grid needs at least one face in each direction")
    verts = {j * (nx + 1) + i: (i * size, j * size, 0.0) for j in range(ny + 1) for i in range(nx + 1)}
    faces = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            faces.append([a, a + 1, a + nx + 2, a + nx + 1])
    return QuadMesh.from_vertices_and_faces(verts, faces)


def annulus(n_around: int, n_radial: int = 1, r_inner: float = 1.0, r_outer: float = 2.0) -> QuadMesh:
    """A ring of ``n_around`` by ``n_radial`` quads between two circles (chi = 0, two boundaries).

    Vertex (i around, j radial) has key ``j * n_around + i``; ring j = 0 is the inner boundary.
    """
    if n_around < 3 or n_radial < 1:
        raise ValueError("an annulus needs at least 3 faces around and 1 across")
    verts = {}
    for j in range(n_radial + 1):
        r = r_inner + (r_outer - r_inner) * j / n_radial
        for i in range(n_around):
            t = 2 * math.pi * i / n_around
            verts[j * n_around + i] = (r * math.cos(t), r * math.sin(t), 0.0)
    faces = []
    for j in range(n_radial):
        for i in range(n_around):
            a, b = j * n_around + i, j * n_around + (i + 1) % n_around
            faces.append([a, b, b + n_around, a + n_around])
    return QuadMesh.from_vertices_and_faces(verts, faces)


# Topology 0 of the British Museum (docs/algorithms.md §10): a schematic 6 x 8 rectangle (x 2..8, y 1..9)
# with a square opening (4..6 x 4..6). Corners 0, 3, 16, 19; interior 5-valent vertices 5, 6, 13, 14
# (the S points of the medial axis); 1-5, 4-5, 8-5 are the grafts of S point 5, and so on.
_T0_VERTICES = {
    0: (2, 1), 1: (4, 1), 2: (6, 1), 3: (8, 1),
    4: (2, 3), 5: (3.3, 3.3), 6: (6.7, 3.3), 7: (8, 3),
    8: (4, 4), 9: (6, 4), 10: (4, 6), 11: (6, 6),
    12: (2, 7), 13: (3.3, 6.7), 14: (6.7, 6.7), 15: (8, 7),
    16: (2, 9), 17: (4, 9), 18: (6, 9), 19: (8, 9),
}  # fmt: skip
_T0_FACES = [
    [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],  # bottom: corner, side, corner
    [4, 5, 13, 12], [6, 7, 15, 14],  # left and right sides
    [12, 13, 17, 16], [13, 14, 18, 17], [14, 15, 19, 18],  # top: corner, side, corner
    [5, 6, 9, 8], [6, 14, 11, 9], [14, 13, 10, 11], [13, 5, 8, 10],  # the ring around the opening
]
TOPOLOGY_0_CORNERS = (0, 3, 16, 19)
TOPOLOGY_0_FIVE_VALENT = (5, 6, 13, 14)


def topology_0() -> QuadMesh:
    """The paper's topology 0: 20 vertices, 32 edges, 12 quads, chi 0, 2 boundaries, 9 strips."""
    return QuadMesh.from_vertices_and_faces(_T0_VERTICES, _T0_FACES)
