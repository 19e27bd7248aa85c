"""Exact canonical forms and automorphisms of coarse meshes (nauty, or bliss through igraph).

The equivalence is the one of `isomorphism` (its networkx WL hash + VF2 pair stays as the test
oracle): two meshes are the same topology when their coloured incidence graphs are isomorphic,
so relabelling and reflection (orientation reversal) do not count. The graph has one node per
vertex (coloured pole / boundary / interior), one per face (coloured pseudo-quad or by its number
of sides), one marker node between each pseudo-quad and its pole, the vertex-face and the
vertex-vertex edges.

A canonical labelling of that graph (nauty's, through ``pynauty``; or bliss's, through
``igraph``'s ``canonical_permutation``) gives the `Canonical` form in one computation. Large
meshes take the oriented-map code of `mapcode` instead (the same equivalence, no graph built),
and fall back on bliss where it does not apply. The form has:

* ``certificate``: equal exactly when two meshes are the same topology (the SHA-256 digest of the
  colour classes and the canonically relabelled edge list: no collisions to resolve, no VF2);
* ``generators``: the automorphism group, as vertex permutations, each flagged orientation
  preserving or reversing (`site_classes` in `enumeration` uses them to try one site per class);
* ``rank``: each vertex's position in the canonical order (a key-independent order of sites).

Examples
--------
>>> from topofind.engine.examples import grid, topology_0
>>> certificate(grid(2, 3)) == certificate(grid(3, 2))
True
>>> certificate(grid(2, 3)) == certificate(grid(1, 6))
False
>>> form = canonical_form(topology_0())
>>> form.group_order  # four rotations (a quarter turn swaps the openings' sides) and reflections
8
"""

from __future__ import annotations

import hashlib
from collections import Counter
from dataclasses import dataclass
from functools import lru_cache
from itertools import compress, filterfalse, repeat
from operator import contains

from .mesh import QuadMesh

__all__ = ["Canonical", "Automorphism", "canonical_form", "certificate", "certificate_and_graph", "coloured_graph", "BACKENDS"]

BACKENDS = ("nauty", "bliss", "map")


@dataclass(frozen=True)
class Automorphism:
    """A symmetry of the mesh: ``vertex[v]`` is the image of vertex ``v``."""

    vertex: dict[int, int]
    preserving: bool | None  # orientation kept (True), reversed (False), not a map symmetry (None)


@dataclass(frozen=True)
class Canonical:
    """The canonical form of a mesh: its certificate, automorphism generators and canonical ranks."""

    certificate: str
    generators: tuple[Automorphism, ...]
    group_order: int
    rank: dict[int, int]  # vertex key -> position in the canonical order


@dataclass
class ColouredGraph:
    """The incidence graph as nauty wants it: nodes 0..n-1, colour classes in a fixed order."""

    n: int
    adjacency: dict[int, list[int]]  # node -> neighbours; nauty's rows (a vertex's lists each edge both ways)
    classes: list[tuple[str, list[int]]]  # (colour name, its nodes), fixed order, non-empty only
    vertices: list[int]  # node i < len(vertices) is vertex vertices[i]
    faces: list[int]  # node len(vertices) + j is face faces[j]

    def singularity_census(self) -> dict[str, dict[int, int]]:
        """`topology.singularity_census` of the mesh, read off the graph (no second pass over it).

        A vertex node's row lists its neighbours, so its length is the valence; the colour
        classes tell boundary vertices and poles (graphs built without ``features``).
        """
        colours = dict(self.classes)
        row = self.adjacency.__getitem__
        out = {}
        for where, name, regular in (("interior", "vi", 4), ("boundary", "vb", 3)):
            counts = Counter(map(len, map(row, colours.get(name, ()))))  # valences, counted in C
            counts.pop(regular, None)
            out[where] = dict(sorted(counts.items()))
        return out

    @property
    def edges(self) -> list[tuple[int, int]]:
        """Every edge once."""
        nv = len(self.vertices)
        return [(a, b) for a, row in self.adjacency.items() for b in row if a >= nv or a < b]


def coloured_graph(mesh: QuadMesh, features: bool = False, keys_as_nodes: bool = False) -> ColouredGraph:
    """The coloured incidence graph of the mesh (``features=True`` also colours feature vertices).

    ``keys_as_nodes``: when the vertex keys are 0..n-1 (and without ``features``), number each
    vertex node by its key and let the face rows be the mesh's own cycles (read only): the
    enumeration's path, `_dense_graph`. A certificate does not depend on the numbering; the ranks
    of symmetric vertices would, so `canonical_form` keeps the key order of the mesh when it
    computes them.
    """
    he = mesh.halfedge
    nv = len(he)
    if keys_as_nodes and not features and mesh._next_vertex == nv:
        return _dense_graph(mesh)
    poles = mesh._pole_faces
    # an outgoing boundary side tells a boundary vertex (see topology.singularity_census)
    vertices = list(he)
    node_of = dict(zip(vertices, range(nv))).__getitem__
    adjacency = dict(zip(range(nv), [list(map(node_of, nbrs)) for nbrs in he.values()]))
    boundary = [i for i, nbrs in enumerate(he.values()) if None in nbrs.values()]
    pole_nodes = set(map(node_of, poles))
    on_boundary = set(boundary)
    if features:
        colours: dict[str, list[int]] = {}
        for i, v in enumerate(vertices):
            name = "vp" if i in pole_nodes else ("vb" if i in on_boundary else "vi")
            if mesh.vertex[v].get("feature"):
                name += "*"
            colours.setdefault(name, []).append(i)
    else:
        colours = {  # the order inside a class does not matter (nauty takes sets, bliss a colour per node)
            "vp": sorted(pole_nodes),
            "vb": list(on_boundary.difference(pole_nodes)),
            "vi": list(set(range(nv)).difference(on_boundary, pole_nodes)),
        }
    faces = list(mesh.face)
    n = nv + len(faces)
    face_pole = mesh.face_pole
    node = nv
    for f, cycle in mesh.face.items():
        pole = face_pole.get(f)
        if pole is None:
            adjacency[node] = list(map(node_of, cycle))
            k = len(cycle)
            colours.setdefault(_SIDES.get(k) or f"f{k}", []).append(node)
        else:  # the pole side of a pseudo-quad, told apart by a marker node
            adjacency[node] = [node_of(x) if x != pole else n for x in cycle]
            adjacency[n] = [node_of(pole)]
            colours.setdefault("fp", []).append(node)
            colours.setdefault("pm", []).append(n)
            n += 1
        node += 1
    classes = [(name, colours[name]) for name in sorted(colours, key=_colour_order) if colours[name]]
    return ColouredGraph(n, adjacency, classes, vertices, faces)


def _dense_graph(mesh: QuadMesh) -> ColouredGraph:
    """`coloured_graph` of a mesh whose vertex keys are 0..n-1, built for speed (once per attempt).

    The same graph up to the numbering of its face and marker nodes: vertex node = vertex key, the
    faces without a pole first (their rows are the mesh's own cycles), then the pseudo-quads, then
    their markers. The loops over vertices and faces run in C (map, zip, compress); a vertex's row
    lists each edge both ways (pynauty sets the same bit twice). The tests check the certificate
    against the general path's on random meshes.
    """
    he = mesh.halfedge
    nv = len(he)
    face = mesh.face
    face_pole = mesh.face_pole
    poles = mesh._pole_faces
    adjacency = dict(zip(he, map(list, he.values())))
    # a boundary vertex has an outgoing boundary side (see topology.singularity_census)
    boundary = set(compress(he, map(contains, map(dict.values, he.values()), repeat(None))))
    if poles:
        vb = list(boundary.difference(poles))
        vi = list(he.keys() - boundary - poles.keys())
    else:
        vb = list(boundary)
        vi = list(he.keys() - boundary)
    if face_pole:
        plain = list(filterfalse(face_pole.__contains__, face))
        cycles = list(map(face.__getitem__, plain))
    else:
        plain = list(face)
        cycles = list(face.values())
    np_ = len(plain)
    adjacency.update(zip(range(nv, nv + np_), cycles))
    lengths = list(map(len, cycles))
    quads = lengths.count(4) == np_
    if quads:
        colours = {"f4": list(range(nv, nv + np_))}
    else:  # n-gons: only transient, inside a rewrite
        colours = {}
        for node, k in enumerate(lengths, nv):
            colours.setdefault(_SIDES.get(k) or f"f{k}", []).append(node)
    n = nv + len(face)
    if face_pole:
        node, marker = nv + np_, n
        for f, pole in face_pole.items():
            row = face[f].copy()
            row[row.index(pole)] = marker
            adjacency[node] = row
            adjacency[marker] = [pole]
            node += 1
            marker += 1
        colours["fp"] = list(range(nv + np_, n))
        colours["pm"] = list(range(n, marker))
        n = marker
    colours["vp"], colours["vb"], colours["vi"] = sorted(poles), vb, vi
    if quads:  # the usual mesh: its colours in the order of _colour_order
        classes = [(name, nodes) for name in _USUAL if (nodes := colours.get(name))]
    else:
        classes = [(name, colours[name]) for name in sorted(colours, key=_colour_order) if colours[name]]
    return ColouredGraph(n, adjacency, classes, list(range(nv)), plain + list(face_pole))


_USUAL = ("vp", "vb", "vi", "fp", "pm", "f4")


_SIDES = {3: "f3", 4: "f4"}


def _colour_order(name: str):
    return ({"vp": 0, "vp*": 1, "vb": 2, "vb*": 3, "vi": 4, "vi*": 5, "fp": 6, "pm": 7}.get(name, 8), name)


def _header(graph: ColouredGraph) -> bytes:
    return ";".join([f"{name}:{len(nodes)}" for name, nodes in graph.classes]).encode()


def _nauty(graph: ColouredGraph, want_group: bool):
    _, nautywrap = _pynauty()
    # pynauty.Graph's constructor re-checks every vertex in Python; the graph is valid by
    # construction, so hand the C wrapper the four attributes it reads, as plain ones (it iterates
    # each colour class: the lists serve as the sets its constructor would make)
    g = _NautyInput(graph.n, [c for _, c in graph.classes] if len(graph.classes) > 1 else [], graph.adjacency)
    if want_group:
        generators, order_mantissa, order_exponent, _, _ = nautywrap.graph_autgrp(g)
        order = round(order_mantissa * 10**order_exponent)
    else:
        generators, order = [], 1
    cert = nautywrap.graph_cert(g)
    labels = nautywrap.graph_canonlab(g) if want_group else []  # labels[i]: the node at canonical position i
    return cert, generators, order, labels


class _NautyInput:
    """What ``pynauty.nautywrap`` reads of a graph (by attribute name), and nothing else."""

    __slots__ = ("number_of_vertices", "directed", "adjacency_dict", "vertex_coloring")

    def __init__(self, n: int, colouring: list, adjacency: dict) -> None:
        self.number_of_vertices, self.directed = n, False
        self.adjacency_dict, self.vertex_coloring = adjacency, colouring


@lru_cache(maxsize=None)
def _pynauty():
    import pynauty
    from pynauty import nautywrap

    return pynauty, nautywrap


def _bliss(graph: ColouredGraph, want_group: bool):
    import igraph
    import numpy as np

    colour = np.zeros(graph.n, dtype=np.int64)
    for c, (_, nodes) in enumerate(graph.classes):
        colour[nodes] = c
    colour = colour.tolist()
    g = igraph.Graph(n=graph.n, edges=graph.edges)
    # labels[k] is the node placed at canonical position k (checked by the tests: its inverse,
    # not the vector itself, is what relabels a graph into its canonical form)
    labels = g.canonical_permutation(color=colour)
    position = np.argsort(np.asarray(labels))
    relabelled = np.sort(position[np.asarray(graph.edges, dtype=np.int64)], axis=1)
    relabelled = relabelled[np.lexsort((relabelled[:, 1], relabelled[:, 0]))]
    cert = relabelled.astype(np.int32).tobytes()
    if want_group:
        generators = g.automorphism_group(color=colour)
        order = int(g.count_automorphisms(color=colour))
    else:
        generators, order = [], 1
    return cert, generators, order, labels


_BACKEND_FUNCTIONS = {"nauty": _nauty, "bliss": _bliss}


# nauty (dense, through pynauty) is the fastest on small graphs; on large ones the oriented-map
# code (`mapcode`: numpy and scipy's breadth-first order) is, with bliss (sparse) where the map
# code does not apply. The switch depends on the node count alone, and the map code's fallback on
# invariants of the topology, so two isomorphic meshes always meet the same backend
# (bench/bench_enumerate.py measures the three on both sides of it)
DENSE_LIMIT = 600


@lru_cache(maxsize=None)
def _available(module: str) -> bool:
    """Whether a module is installed, without importing it (igraph takes seconds to import)."""
    from importlib.util import find_spec

    return find_spec(module) is not None


def default_backend(nodes: int = 0) -> str:
    """The backend for a graph of ``nodes`` nodes: nauty up to `DENSE_LIMIT`, the map code above."""
    if nodes > DENSE_LIMIT:
        return "map"
    return _graph_backend(nodes)


def _graph_backend(nodes: int) -> str:
    nauty, bliss = _available("pynauty"), _available("igraph")
    if not (nauty or bliss):
        raise ImportError("canonical forms need pynauty (pip install pynauty) or igraph (pip install igraph)")
    if nauty and (nodes <= DENSE_LIMIT or not bliss):
        return "nauty"
    return "bliss"


def _nodes(mesh: QuadMesh) -> int:
    """The node count of `coloured_graph` without building it: vertices, faces, pole markers."""
    return len(mesh.halfedge) + len(mesh.face) + len(mesh.face_pole)


def canonical_form(mesh: QuadMesh, group: bool = True, backend: str | None = None, features: bool = False) -> Canonical:
    """The certificate, the automorphism generators and the canonical vertex ranks of a mesh.

    Parameters
    ----------
    mesh : QuadMesh
    group : bool
        Also compute the automorphism group (``generators``, ``group_order``).
    backend : {"nauty", "bliss"}, optional
        Default: `default_backend` for the graph's size (certificates of different backends differ).
    features : bool
        Colour feature vertices too (a finer equivalence, for symmetries that must keep features).
    """
    backend = backend or default_backend(_nodes(mesh))
    if backend == "map":
        form = _map_form(mesh, group, features)
        if form is not None:
            return form
        backend = "bliss" if _available("igraph") else _graph_backend(0)  # bliss is the faster on large graphs
    graph = coloured_graph(mesh, features=features, keys_as_nodes=not group)
    cert, gens, order, labels = _BACKEND_FUNCTIONS[backend](graph, group)
    digest = _digest(backend, graph, cert)
    vertices = graph.vertices
    nv = len(vertices)
    rank = {}
    for position, node in enumerate(labels):
        if node < nv:
            rank[vertices[node]] = position
    generators = tuple(_automorphism(mesh, graph, g) for g in gens)
    return Canonical(digest, generators, order, rank)


def _map_form(mesh: QuadMesh, group: bool, features: bool, ranks: bool = True) -> Canonical | None:
    from .mapcode import map_code

    code = map_code(mesh, features=features, group=group, ranks=ranks)
    if code is None:
        return None
    digest = hashlib.sha256(b"map|" + code.digest.encode()).hexdigest()
    generators = tuple(Automorphism(vmap, kept) for vmap, kept in code.automorphisms)
    return Canonical(digest, generators, code.group_order if group else 1, code.rank)


def certificate(mesh: QuadMesh, backend: str | None = None) -> str:
    """The mesh's certificate (hex): equal exactly when the topologies are the same."""
    return certificate_and_graph(mesh, backend)[0]


def certificate_and_graph(mesh: QuadMesh, backend: str | None = None) -> tuple[str, ColouredGraph | None]:
    """`certificate`, and the coloured graph it was computed on (None for the map code).

    Enumeration's path, once per attempt: no group, no ranks, no form; the graph then gives a
    new result's census (`ColouredGraph.singularity_census`) without another pass over the mesh.
    """
    if backend is None:
        nodes = len(mesh.halfedge) + len(mesh.face) + len(mesh.face_pole)  # `_nodes`, inlined
        backend = "nauty" if nodes <= DENSE_LIMIT and _available("pynauty") else default_backend(nodes)
    if backend == "nauty":
        graph = coloured_graph(mesh, keys_as_nodes=True)
        return _digest(backend, graph, _nauty(graph, False)[0]), graph
    if backend == "map":
        form = _map_form(mesh, False, False, ranks=False)
        if form is not None:
            return form.certificate, None
        backend = "bliss" if _available("igraph") else _graph_backend(0)  # as canonical_form falls back
    return canonical_form(mesh, group=False, backend=backend).certificate, None


def _digest(backend: str, graph: ColouredGraph, cert: bytes) -> str:
    h = hashlib.sha256(backend.encode() + b"|" + _header(graph) + b"|")
    h.update(cert)
    return h.hexdigest()


def _automorphism(mesh: QuadMesh, graph: ColouredGraph, perm: list[int]) -> Automorphism:
    vertices, faces = graph.vertices, graph.faces
    nv = len(vertices)
    vmap = {vertices[i]: vertices[perm[i]] for i in range(nv)}
    return Automorphism(vmap, _orientation(mesh, vmap, {faces[j]: faces[perm[nv + j] - nv] for j in range(len(faces))}))


def _orientation(mesh: QuadMesh, vmap: dict[int, int], fmap: dict[int, int]) -> bool | None:
    """Whether a graph automorphism keeps every face's cycle direction, reverses all, or neither."""
    seen = set()
    for f, cycle in mesh.face.items():
        image = mesh.face[fmap[f]]
        n = len(cycle)
        where = {x: i for i, x in enumerate(image)}
        for i in range(n):
            a, b = where.get(vmap[cycle[i]]), where.get(vmap[cycle[(i + 1) % n]])
            if a is None or b is None:
                return None
            if (a + 1) % n == b:
                seen.add(True)
            elif (b + 1) % n == a:
                seen.add(False)
            else:
                return None
        if len(seen) > 1:
            return None
    return seen.pop() if seen else True
