"""Strip collection (engine/strips.py): the vectorised collection of large meshes against the
strip-by-strip walk, strip for strip, rung for rung and in the same order (J/K sites, the
enumeration's one-site-per-strip pruning and the strip densities depend on that order), and the
two-colouring's vectorised strip numbering against `collect_strips`."""

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topofind.engine import apply_rule
from topofind.engine.addition import PolyedgeError, StripAdditionError, add_strip, random_polyedge
from topofind.engine.colouring import _strip_pairs, strip_graph
from topofind.engine.examples import annulus, grid, topology_0
from topofind.engine.library import builtin_library
from topofind.engine.mesh import MeshError, QuadMesh
from topofind.engine.strips import VECTORISED_FROM, _collect_vectorised, collect_strips, strip_of_edge

from strategies import edited_meshes

LIB = builtin_library()


def reference_strips(mesh):
    """`collect_strips` below VECTORISED_FROM faces: `strip_of_edge` on the smallest free edge."""
    seen, out = set(), []
    for u, v in mesh.edges():
        if frozenset((u, v)) in seen:
            continue
        s = strip_of_edge(mesh, u, v)
        seen.update(s.edges)
        out.append(s)
    return out


def with_poles():
    m = grid(3, 3)
    apply_rule(m, LIB["G"], (5, 6))
    return m


def with_additions():
    """Kinks, a U-turn (a 2-valent doublet) and a self-crossing strip (strip-grammar.md §2.4)."""
    out = []
    for p in ([10, 11, 12, 7, 12, 13, 14], [10, 11, 12, 13, 8, 7, 12, 17, 22], [6, 7, 12, 11, 6]):
        m = grid(4, 4)
        add_strip(m, p)
        out.append(m)
    return out


MESHES = [grid(1, 1), grid(3, 2), grid(7, 5), annulus(6, 2), topology_0(), with_poles(), *with_additions()]


@pytest.mark.parametrize("mesh", MESHES)
def test_the_vectorised_collection_is_the_strip_by_strip_walk(mesh):
    assert _collect_vectorised(mesh) == reference_strips(mesh) == collect_strips(mesh)


def test_a_large_mesh_takes_the_vectorised_path_with_the_same_strips():
    m = grid(40, 30)  # vertex (i, j) is 41 j + i
    crossing = [(0, 2), (1, 2), (2, 2), (3, 2), (3, 1), (2, 1), (2, 2)] + [(2, j) for j in range(3, 31)]
    add_strip(m, [41 * j + i for i, j in crossing])  # a strip crossing itself at (2, 2)
    apply_rule(m, LIB["G"], (41 * 20 + 20, 41 * 20 + 21))  # a pole
    assert m.number_of_faces() >= VECTORISED_FROM
    strips = collect_strips(m)
    assert any(s.self_crossing for s in strips) and any(s.ends and "pole" in s.ends for s in strips)
    assert strips == reference_strips(m)


def test_the_cases_above_include_poles_and_self_crossings():
    assert any(s.ends and "pole" in s.ends for s in collect_strips(with_poles()))
    assert any(s.self_crossing for m in with_additions() for s in collect_strips(m))


@settings(max_examples=60, deadline=None)
@given(mesh=edited_meshes(LIB, max_steps=3), seed=st.integers(0, 10**6))
def test_collect_strips_is_the_reference_on_random_meshes(mesh, seed):
    p = random_polyedge(mesh, random.Random(seed))
    if p is not None:
        try:
            add_strip(mesh, p)
        except (PolyedgeError, StripAdditionError):  # refused: the mesh is as it was
            pass
    assert _collect_vectorised(mesh) == reference_strips(mesh)


@pytest.mark.parametrize("mesh", MESHES)
def test_the_colouring_numbers_strips_as_collect_strips(mesh):
    k, pairs = _strip_pairs(mesh)
    assert k == len(collect_strips(mesh))
    graph = strip_graph(mesh)  # built from collect_strips
    got: dict[int, list[int]] = {i: [] for i in range(k)}
    for a, b in pairs.tolist():
        got[a].append(b)
        if a != b:
            got[b].append(a)
    assert {i: sorted(x) for i, x in got.items()} == {i: sorted(x) for i, x in graph.items()}


def test_a_face_that_is_no_quad_is_refused():
    m = QuadMesh.from_vertices_and_faces({0: (0, 0), 1: (1, 0), 2: (0, 1)}, {0: [0, 1, 2]})
    with pytest.raises(MeshError, match="face 0 has 3 vertices"):
        collect_strips(m)
