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
