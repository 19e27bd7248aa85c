"""Canonical hashing and isomorphism of coarse meshes, to deduplicate topologies.

Two coarse meshes are the same topology when their vertex-face incidence graphs (with vertex
kinds and face kinds as labels, and the edges between vertices) are isomorphic. Orientation is
ignored: a mirror image is the same design. The hash is networkx's Weisfeiler-Lehman hash of that
graph: equal for isomorphic meshes; rare collisions are resolved by `is_isomorphic` (VF2++).

Examples
--------
>>> from topofind.engine.examples import grid
>>> a, b = grid(2, 3), grid(3, 2)
>>> canonical_hash(a) == canonical_hash(b), is_isomorphic(a, b)
(True, True)
"""

from __future__ import annotations

import networkx as nx

from .mesh import QuadMesh

__all__ = ["incidence_graph", "canonical_hash", "is_isomorphic", "TopologySet"]


def incidence_graph(mesh: QuadMesh) -> nx.Graph:
    """Vertices and faces as labelled nodes; vertex-face and vertex-vertex edges."""
    g = nx.Graph()
    for v in mesh.vertex:
        label = "vp" if mesh.is_pole(v) else ("vb" if mesh.is_boundary_vertex(v) else "vi")
        g.add_node(("v", v), label=label)
    for f, cycle in mesh.face.items():
        pole = mesh.face_pole.get(f)
        g.add_node(("f", f), label="fp" if pole is not None else f"f{len(cycle)}")
        for x in cycle:
            g.add_edge(("v", x), ("f", f), label="pole" if x == pole else "corner")
    for u, v in mesh.edges():
        g.add_edge(("v", u), ("v", v), label="edge")
    return g


def canonical_hash(mesh: QuadMesh, iterations: int = 4) -> str:
    """An isomorphism-invariant hash of the mesh's topology (hex string)."""
    return nx.weisfeiler_lehman_graph_hash(
        incidence_graph(mesh), node_attr="label", edge_attr="label", iterations=iterations
    )


def is_isomorphic(a: QuadMesh, b: QuadMesh) -> bool:
    """Whether two meshes have the same topology (up to relabelling and reflection)."""
    if (a.number_of_vertices(), a.number_of_edges(), a.number_of_faces()) != (
        b.number_of_vertices(), b.number_of_edges(), b.number_of_faces()
    ):
        return False
    return nx.vf2pp_is_isomorphic(incidence_graph(a), incidence_graph(b), node_label="label")


class TopologySet:
    """Distinct topologies, deduplicated by hash then isomorphism.

    >>> from topofind.engine.examples import grid
    >>> s = TopologySet()
    >>> s.add(grid(2, 3)), s.add(grid(3, 2)), len(s)
    (True, False, 1)
    """

    def __init__(self) -> None:
        self._buckets: dict[str, list[QuadMesh]] = {}
        self._order: list[QuadMesh] = []

    def add(self, mesh: QuadMesh) -> bool:
        """Add a mesh; return False if an isomorphic one is already in the set."""
        h = canonical_hash(mesh)
        bucket = self._buckets.setdefault(h, [])
        for other in bucket:
            if is_isomorphic(mesh, other):
                return False
        bucket.append(mesh)
        self._order.append(mesh)
        return True

    def __len__(self) -> int:
        return len(self._order)

    def __iter__(self):
        return iter(self._order)
