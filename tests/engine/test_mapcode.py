"""The oriented-map code: its walk, its fallbacks, and agreement with the graph backends."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topofind.engine.canonical import canonical_form, certificate
from topofind.engine.enumeration import enumerate_sequence
from topofind.engine.examples import annulus, grid, topology_0
from topofind.engine.library import builtin_library
from topofind.engine.mapcode import _code, _graph, darts, map_code, mirror
from topofind.engine.mesh import QuadMesh

from strategies import edited_meshes
from support import relabelled

LIBRARY = builtin_library()


def python_walk(d, start):
    """The numbering the code is defined by, walked in Python: a first-come queue over darts and
    their helper nodes, a dart leading to its next and then to its helper, a helper to the twin."""
    queue, seen, order = deque([("dart", start)]), {("dart", start)}, []
    while queue:
        kind, i = queue.popleft()
        if kind == "dart":
            order.append(i)
            steps = [("dart", int(d.next[i])), ("helper", i)]
        else:
            steps = [("dart", int(d.twin[i]))]
        for node in steps:
            if node not in seen:
                seen.add(node)
                queue.append(node)
    return order


@pytest.mark.parametrize("mesh", [topology_0(), grid(4, 3), annulus(5, 2)], ids=["topology0", "grid", "annulus"])
def test_the_numbering_is_the_walk_next_before_twin(mesh):
    d = darts(mesh)
    graph = _graph(d)
    for start in (0, len(d.next) // 2, len(d.next) - 1):
        _, order = _code(d, graph, start)
        assert order.tolist() == python_walk(d, start)


def test_mirror_darts_are_the_darts_of_the_reversed_faces():
    mesh = topology_0()
    reversed_mesh = relabelled(mesh, 0, reflect=True)
    a, b = mirror(darts(mesh)), darts(reversed_mesh)
    # same multiset of (face size / pole place, origin degree) colours, same sizes
    assert sorted(a.colour.tolist()) == sorted(b.colour.tolist())
    assert np.array_equal(np.sort(np.bincount(a.origin)), np.sort(np.bincount(b.origin)))
    assert map_code(mesh).digest == map_code(reversed_mesh).digest


def test_group_orders_agree_with_nauty_on_every_g_g_result():
    meshes = enumerate_sequence(topology_0(), "G-G", LIBRARY).meshes
    assert len(meshes) == 320
    assert len({map_code(m).digest for m in meshes}) == 320
    assert [map_code(m).group_order for m in meshes] == [canonical_form(m, backend="nauty").group_order for m in meshes]


def test_automorphisms_are_symmetries_with_their_orientation():
    for mesh in (topology_0(), grid(3, 3), annulus(6, 1)):
        code = map_code(mesh)
        faces = {frozenset(c) for c in mesh.face.values()}
        cycles = {tuple(c[i:] + c[:i]) for c in mesh.face.values() for i in range(len(c))}
        for vmap, kept in code.automorphisms:
            assert {frozenset(vmap[v] for v in c) for c in mesh.face.values()} == faces
            image = [[vmap[v] for v in c] for c in mesh.face.values()]
            assert all(tuple(c if kept else c[::-1]) in cycles for c in image)


def test_a_large_mesh_keeps_its_code_under_relabelling_and_reflection():
    mesh = grid(20, 15)
    assert certificate(mesh, "map") == certificate(relabelled(mesh, 3, reflect=True), "map")
    assert certificate(mesh, "map") != certificate(grid(15, 20).copy(), "bliss")
    assert certificate(mesh, "map") != certificate(grid(25, 12), "map")


def test_where_the_code_does_not_apply_the_graph_backend_answers():
    # two quads that share only a corner: two boundary loops touch there
    xyz = {i: (float(i), 0.0, 0.0) for i in range(7)}
    bowtie = QuadMesh.from_vertices_and_faces(xyz, {0: [0, 1, 2, 3], 1: [0, 4, 5, 6]})
    assert map_code(bowtie) is None
    assert certificate(bowtie, "map") == certificate(relabelled(bowtie, 1), "map")
    # a start class larger than allowed: the code gives up (a graph tool is the faster then)
    assert map_code(grid(4, 4), max_starts=1) is None


def python_darts(mesh):
    """The dart arrays by their definition, in Python: face darts in face and cycle order, their
    twins by lookup, then one boundary dart per face dart without a twin, in that order."""
    keys = sorted(mesh.halfedge)
    index = {k: i for i, k in enumerate(keys)}
    src, nxt, colour, at = [], [], [], {}
    for f, cycle in mesh.face.items():
        n, base, pole = len(cycle), len(src), mesh.face_pole.get(f)
        for i, v in enumerate(cycle):
            w = cycle[(i + 1) % n]
            at[(v, w)] = len(src)
            src.append(index[v])
            nxt.append(base + (i + 1) % n)
            colour.append(min(n, 5) if pole is None else 6 if v == pole else 7 if w == pole else 8)
    m = len(src)
    twin = [at.get((keys[src[nxt[i]]], keys[src[i]]), -1) for i in range(m)]
    open_ = [i for i in range(m) if twin[i] < 0]
    by_origin = {src[nxt[i]]: k for k, i in enumerate(open_)}  # the boundary dart v->u leaves v
    for k, i in enumerate(open_):
        twin[i] = m + k
        src.append(src[nxt[i]])
        nxt.append(m + by_origin[src[i]])
        twin.append(i)
        colour.append(0)
    return src, nxt, twin, colour, keys


@settings(max_examples=60)
@given(mesh=edited_meshes({k: LIBRARY[k] for k in ("A", "G", "K", "J", "Gd")}, max_steps=4), seed=st.integers(0, 10**6))
def test_the_dart_arrays_are_those_of_their_definition(mesh, seed):
    """Both paths of `darts` (keys 0..n-1 as their own ranks, and ranked keys) against Python."""
    for m in (mesh, relabelled(mesh, seed)):
        d = darts(m)
        if d is None:  # two boundary loops touch: the graph backends answer (tested below)
            continue
        src, nxt, twin, colour, keys = python_darts(m)
        assert d.origin.tolist() == src and d.next.tolist() == nxt and d.twin.tolist() == twin
        assert d.colour.tolist() == colour and d.vertices.tolist() == keys


@settings(max_examples=60)
@given(mesh=edited_meshes({k: LIBRARY[k] for k in ("A", "G", "K", "J", "Gd")}, max_steps=4), features=st.booleans())
def test_a_certificate_from_the_orbits_of_the_starts_is_the_least_code_of_them_all(mesh, features):
    """`map_code` without the group codes one start per orbit its symmetries show, and reaches the
    digest of coding every start."""
    if features:
        for v in list(mesh.vertex)[::3]:
            mesh.vertex[v]["feature"] = True
    every = map_code(mesh, features=features)
    least = map_code(mesh, features=features, group=False, ranks=False)
    assert (every is None) == (least is None)
    if every is not None:
        assert least.digest == every.digest and least.rank == {} and every.rank


def test_symmetric_starts_are_not_coded(monkeypatch):
    import topofind.engine.mapcode as mapcode

    coded = []
    real = mapcode._code
    monkeypatch.setattr(mapcode, "_code", lambda d, graph, start: coded.append(start) or real(d, graph, start))
    for mesh, order in ((grid(6, 6), 8), (annulus(6, 2), 24)):
        coded.clear()
        every = map_code(mesh)
        assert every.group_order == order and len(coded) == order  # the group needs them all
        coded.clear()
        assert map_code(mesh, group=False).digest == every.digest
        assert len(coded) <= 4  # one orbit: the first start, and one per generator found


def reference_refine(d, rounds=8):
    """`refine` by its definition: each round ranks the (class, next's class, twin's class) triples."""
    c = np.unique(d.colour, return_inverse=True)[1].ravel()
    classes, smallest, steady = int(c.max()) + 1, len(c), 0
    for _ in range(rounds):
        c2 = np.unique(np.stack([c, c[d.next], c[d.twin]], axis=1), axis=0, return_inverse=True)[1].ravel()
        new, c = int(c2.max()) + 1, c2
        if new == classes:
            break
        classes, least = new, int(np.bincount(c).min())
        steady, smallest = (steady + 1 if least == smallest else 0), least
        if steady == 2:
            break
    return c


@pytest.mark.parametrize("mesh", [topology_0(), grid(32, 32), annulus(30, 6), grid(7, 40)], ids=["t0", "grid32", "annulus", "grid7x40"])
def test_refinement_ranks_the_triples_of_classes(mesh):
    from topofind.engine.mapcode import refine

    d = darts(mesh)
    assert refine(d).tolist() == reference_refine(d).tolist()
    m = relabelled(mesh, 5, reflect=True)
    e = darts(m)
    assert refine(e).tolist() == reference_refine(e).tolist()
