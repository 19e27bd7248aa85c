"""Coarsening (engine/coarsening.py): densify(coarsen(D)) has the topology of D (a property test),
on topology 0, grids, every Table 1 design and meshes with poles."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topofind.dense.densify import densify
from topofind.engine import apply_rule
from topofind.engine.coarsening import CoarseningError, coarsen_faces
from topofind.engine.examples import annulus, grid, topology_0
from topofind.engine.isomorphism import is_isomorphic
from topofind.engine.library import builtin_library
from topofind.engine.mesh import QuadMesh

LIB = builtin_library()


def as_mesh(dense):
    faces = [list(map(int, f)) for f in dense.quads] + [list(map(int, t)) for t in dense.triangles]
    poles = {len(dense.quads) + i: int(p) for i, p in enumerate(dense.triangle_pole)}
    return QuadMesh.from_vertices_and_faces({i: tuple(p) for i, p in enumerate(dense.vertices)}, faces, poles)


def round_trip(dense):
    coarse = coarsen_faces(dense.vertices, dense.quads, dense.triangles, dense.triangle_pole)
    overrides = {tuple(map(int, k.split("-"))): n for k, n in coarse.attributes["strip_densities"].items()}
    again = densify(coarse, overrides=overrides, use_surface=False)
    return coarse, again


def with_poles():
    m = topology_0()
    apply_rule(m, LIB["Gd"], (0, 1))
    apply_rule(m, LIB["G"], (6, 9))
    return m


@pytest.mark.parametrize("make", [topology_0, lambda: grid(3, 2), lambda: annulus(6, 2), with_poles])
@pytest.mark.parametrize("density", [1, 2, 3])
def test_round_trip(make, density):
    dense = densify(make(), density=density, use_surface=False)
    coarse, again = round_trip(dense)
    assert is_isomorphic(as_mesh(again), as_mesh(dense))
    assert set(coarse.vertex) <= set(range(len(dense.vertices)))  # dense keys kept


def test_topology_0_comes_back_with_its_densities():
    dense = densify(topology_0(), density=2, overrides={(14, 11): 5}, use_surface=False)
    coarse, _ = round_trip(dense)
    assert is_isomorphic(coarse, topology_0())
    assert sorted(coarse.attributes["strip_densities"].values()) == [2] * 8 + [5]


def test_every_table1_design_round_trips():
    from topofind.examples.table1 import run_table_1

    runs = run_table_1(LIB)
    assert len(runs) == 13  # the sequences of Table 1 (7 and 8 are the D choices, elsewhere)
    for number, sequence, report in runs:
        assert report.stop_reason == "completed", sequence
        dense = densify(report.mesh, density=2, use_surface=False)
        _, again = round_trip(dense)
        assert is_isomorphic(as_mesh(again), as_mesh(dense)), (number, sequence)


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_round_trip_property(data):
    m = grid(data.draw(st.integers(1, 3)), data.draw(st.integers(1, 3)))
    for _ in range(data.draw(st.integers(0, 2))):
        name = data.draw(st.sampled_from(["A", "D", "E", "G", "Gd", "K", "J"]))
        sites = [x.site for x in LIB[name].matches(m)]
        if sites:
            try:
                apply_rule(m, LIB[name], data.draw(st.sampled_from(sites)))
            except Exception:
                pass
    dense = densify(m, density=data.draw(st.integers(1, 3)), use_surface=False)
    _, again = round_trip(dense)
    assert is_isomorphic(as_mesh(again), as_mesh(dense))


def test_a_triangle_without_a_pole_is_refused():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    with pytest.raises(CoarseningError, match="triangle without a pole"):
        coarsen_faces(v, np.zeros((0, 4), int), [[0, 1, 2]], [])


def bm_pole_version():
    """Topology 0 with each corner quad split into two pseudo-quads at the corner (strip-grammar.md
    §1: 20/36/16, interior {6: 4})."""
    m = topology_0()
    for pole in [v for v in m.vertex if m.is_corner(v)]:
        (f,) = m.vertex_faces(pole)
        cycle = m.face[f]
        k = cycle.index(pole)
        p, a, c, b = cycle[k:] + cycle[:k]
        m.delete_face(f)
        m.add_face([p, a, c], pole=p)
        m.add_face([p, c, b], pole=p)
    return m


def full_pole(k: int, ring: bool):
    """k pseudo-quads all round an interior pole 0 (a full pole), with a ring of k quads outside if ``ring``."""
    import math

    vertices = {0: (0.0, 0.0)}
    faces = {}
    for i in range(k):
        a = 2 * math.pi * i / k
        vertices[i + 1] = (math.cos(a), math.sin(a))
        vertices[k + i + 1] = (2 * math.cos(a), 2 * math.sin(a))
        faces[i] = [0, i + 1, (i + 1) % k + 1]
        if ring:
            faces[k + i] = [i + 1, k + i + 1, k + (i + 1) % k + 1, (i + 1) % k + 1]
    if not ring:
        vertices = {v: x for v, x in vertices.items() if v <= k}
    return QuadMesh.from_vertices_and_faces(vertices, faces, poles=dict.fromkeys(range(k), 0))


def grid_pole():
    m = grid(3, 3)
    apply_rule(m, LIB["G"], (5, 6))
    return m


# (mesh, the minimal coarse mesh's V/E/F): the coarse mesh of a densified mesh with poles does not
# depend on the density; where the input is itself minimal it comes back
POLE_CASES = [
    (with_poles, "28/49/21"), (bm_pole_version, "20/36/16"), (grid_pole, "16/25/10"),
    (lambda: full_pole(4, ring=False), "4/6/3"), (lambda: full_pole(5, ring=True), "4/6/3"),
]


@pytest.mark.parametrize("make, vef", POLE_CASES)
def test_poles_coarsen_to_the_minimal_mesh_at_every_density(make, vef):
    m = make()
    results = []
    for density in (1, 2, 3):
        dense = densify(m, density=density, use_surface=False)
        coarse, again = round_trip(dense)
        assert is_isomorphic(as_mesh(again), as_mesh(dense))
        assert f"{coarse.number_of_vertices()}/{coarse.number_of_edges()}/{coarse.number_of_faces()}" == vef
        assert coarse.poles()
        results.append(coarse)
    assert all(is_isomorphic(c, results[0]) for c in results[1:])
    if vef == f"{m.number_of_vertices()}/{m.number_of_edges()}/{m.number_of_faces()}":
        assert is_isomorphic(results[0], m)


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_the_coarse_mesh_does_not_depend_on_the_density(data):
    m = grid(data.draw(st.integers(1, 3)), data.draw(st.integers(1, 3)))
    for _ in range(data.draw(st.integers(1, 3))):
        name = data.draw(st.sampled_from(["G", "Gd", "G", "A", "D"]))
        sites = [x.site for x in LIB[name].matches(m)]
        if sites:
            try:
                apply_rule(m, LIB[name], data.draw(st.sampled_from(sites)))
            except Exception:
                pass
    coarse = [round_trip(densify(m, density=n, use_surface=False))[0] for n in (1, 2, 3)]
    assert is_isomorphic(coarse[0], coarse[1]) and is_isomorphic(coarse[0], coarse[2])
