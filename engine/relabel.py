"""Relabel a coarse mesh onto a reference numbering through an orientation-preserving isomorphism.

The paper's Table 1 names its sites on the built-in topology 0; a topology 0 that comes out of the
medial-axis decomposition has its own keys. `relabel_like` finds an isomorphism that maps every
face cycle of the reference onto a face cycle of the mesh *in the same cyclic order* (so that
half-edge sites keep their meaning) and returns the mesh with the reference's keys and the mesh's
own positions and attributes.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> m = topology_0()
>>> shuffled = QuadMesh.from_vertices_and_faces(
...     {k + 100: m.xyz(k) for k in m.vertex}, [[v + 100 for v in m.face[f]] for f in m.face])
>>> relabelled = relabel_like(shuffled, m)
>>> sorted(relabelled.face.values()) == sorted(m.face.values())
True
"""

from __future__ import annotations

import networkx as nx

from .attributes import POLYLINE_KEYS, XYZ
from .isomorphism import incidence_graph
from .mesh import QuadMesh

__all__ = ["relabel_like", "oriented_isomorphism"]


def _cycles(mesh: QuadMesh) -> set[tuple[int, ...]]:
    out = set()
    for cycle in mesh.face.values():
        k = cycle.index(min(cycle))
        out.add(tuple(cycle[k:] + cycle[:k]))
    return out


def oriented_isomorphism(mesh: QuadMesh, reference: QuadMesh, limit: int = 10_000) -> dict[int, int] | None:
    """A map reference vertex -> mesh vertex preserving faces and their orientation, or None.

    A symmetric topology has several such maps (topology 0: the identity and the half turn); the
    one kept is the closest in plan, both layouts scaled to their bounding boxes, then the smallest
    in key order, so that the choice does not depend on search order (which varies with Python's
    string hashing from one process to the next) and a site keeps its place in the plan.
    """
    g_ref, g = incidence_graph(reference), incidence_graph(mesh)
    target = _cycles(mesh)
    best, best_key = None, None
    ref_xy = _unit_plan(reference)
    mesh_xy = _unit_plan(mesh)
    for i, iso in enumerate(nx.vf2pp_all_isomorphisms(g_ref, g, node_label="label")):
        if i >= limit:
            break
        vmap = {a[1]: b[1] for a, b in iso.items() if a[0] == "v"}
        ok = True
        for cycle in reference.face.values():
            mapped = [vmap[v] for v in cycle]
            k = mapped.index(min(mapped))
            if tuple(mapped[k:] + mapped[:k]) not in target:
                ok = False
                break
        if not ok:
            continue
        cost = sum((ref_xy[a][0] - mesh_xy[b][0]) ** 2 + (ref_xy[a][1] - mesh_xy[b][1]) ** 2 for a, b in vmap.items())
        key = (round(cost, 9), tuple(sorted(vmap.items())))
        if best_key is None or key < best_key:
            best, best_key = vmap, key
    return best


def _unit_plan(mesh: QuadMesh) -> dict[int, tuple[float, float]]:
    """Plan positions scaled to the unit square of their bounding box."""
    xy = {k: mesh.xyz(k)[:2] for k in mesh.vertex}
    xs = [p[0] for p in xy.values()]
    ys = [p[1] for p in xy.values()]
    sx, sy = (max(xs) - min(xs)) or 1.0, (max(ys) - min(ys)) or 1.0
    return {k: ((p[0] - min(xs)) / sx, (p[1] - min(ys)) / sy) for k, p in xy.items()}


def relabel_like(mesh: QuadMesh, reference: QuadMesh) -> QuadMesh:
    """The mesh renumbered with the reference's vertex and face keys (positions kept).

    Raises
    ------
    ValueError
        If the two meshes are not isomorphic with the same orientation.
    """
    vmap = oriented_isomorphism(mesh, reference)
    if vmap is None:
        raise ValueError("the mesh is not an oriented copy of the reference topology")
    inverse = {b: a for a, b in vmap.items()}
    vertices = {a: mesh.xyz(b) for a, b in vmap.items()}
    faces, poles = {}, {}
    by_cycle = {}
    for f, cycle in mesh.face.items():
        k = cycle.index(min(cycle))
        by_cycle[tuple(cycle[k:] + cycle[:k])] = f
    for fr, cycle in reference.face.items():
        mapped = [vmap[v] for v in cycle]
        k = mapped.index(min(mapped))
        f = by_cycle[tuple(mapped[k:] + mapped[:k])]
        faces[fr] = list(cycle)
        if f in mesh.face_pole:
            poles[fr] = inverse[mesh.face_pole[f]]
    out = QuadMesh.from_vertices_and_faces(vertices, faces, poles=poles)
    for a, b in vmap.items():
        for name, value in mesh.vertex[b].items():
            if name != XYZ:
                out.vertex[a][name] = value
    out.attributes = dict(mesh.attributes)
    for name in POLYLINE_KEYS:  # keyed "u-v" by vertex: renumber them
        if isinstance(mesh.attributes.get(name), dict):
            out.attributes[name] = _relabel_polylines(mesh.attributes[name], inverse)
    return out


def _relabel_polylines(polylines: dict, inverse: dict[int, int]) -> dict:
    out = {}
    for key, points in polylines.items():
        try:
            u, v = (int(s) for s in str(key).split("-"))
        except ValueError:
            continue
        if u in inverse and v in inverse:
            out[f"{inverse[u]}-{inverse[v]}"] = points
    return out
