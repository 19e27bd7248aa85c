"""One design through the stages: thrust points, geometry, sizing and how each stage refuses."""

import dataclasses

import numpy as np
import pytest

from topofind.engine.examples import grid
from topofind.errors import InputError, RuleRefused
from topofind.exploration.pipeline import (
    geometry_task_for_tests,
    run_geometry,
    run_sizing,
    sizing_task,
    thrust_point_indices,
)
from topofind.exploration.records import Status
from topofind.formats.topofind_json import mesh_to_dict

# a 4 x 2 rectangle of boundary vertices, counter-clockwise: corners 0, 4, 6, 10 (plan)
RECT = np.array([[x, 0, 0] for x in range(5)] + [[4, 1, 0], [4, 2, 0]] + [[x, 2, 0] for x in (3, 2, 1, 0)]
                + [[0, 1, 0]], float)
LOOP = [np.arange(len(RECT))]


def test_corners_are_where_the_outer_boundary_turns():
    assert thrust_point_indices(RECT, LOOP, "corners").tolist() == [0, 4, 6, 10]


def test_midpoints_are_half_way_along_each_side():
    # sides 0-4 (length 4, middle 2), 4-6 (middle 5), 6-10 (middle 8), 10-0 (middle 11)
    assert thrust_point_indices(RECT, LOOP, "corners+midpoints").tolist() == [0, 2, 4, 5, 6, 8, 10, 11]


def test_plan_points_take_the_nearest_boundary_vertex():
    assert thrust_point_indices(RECT, LOOP, [[2.2, -0.5], [3.9, 1.8]]).tolist() == [2, 6]


def test_boundary_is_every_boundary_vertex_of_every_loop():
    inner = np.arange(20, 24)
    X = np.vstack([RECT, np.zeros((12, 3))])
    assert thrust_point_indices(X, [LOOP[0], inner], "boundary").tolist() == list(range(12)) + list(range(20, 24))


def test_only_the_outer_boundary_gives_corners():
    hole = np.array([[1.5, 0.8, 0], [2.5, 0.8, 0], [2.5, 1.2, 0], [1.5, 1.2, 0]])
    X = np.vstack([RECT, hole])
    assert thrust_point_indices(X, [LOOP[0], np.arange(12, 16)[::-1]], "corners").tolist() == [0, 4, 6, 10]


def test_a_boundary_without_corners_is_refused_clearly():
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    circle = np.column_stack([np.cos(t), np.sin(t), 0 * t])
    with pytest.raises(InputError, match="no corner"):
        thrust_point_indices(circle, [np.arange(40)], "corners")


def small_task(**overrides):
    return geometry_task_for_tests(mesh_to_dict(grid(3, 2, size=4.0)), **overrides)


def test_geometry_of_a_flat_grid():
    geo = run_geometry(small_task())
    n = geo.counts
    # 12 x 8 m at 2 m: 6 x 4 quads, 7 x 5 vertices
    assert (n["dense_faces"], n["dense_vertices"], n["beams"]) == (24, 35, 58)
    assert geo.metrics["C"] == pytest.approx(0.0, abs=1e-12)
    assert geo.metrics["S"] == pytest.approx(0.0, abs=1e-9)
    corners = thrust_point_indices(geo.vertices, geo.loops, "corners", geo.outline)
    X = geo.vertices
    assert {tuple(X[i, :2]) for i in corners} == {(0, 0), (12, 0), (0, 8), (12, 8)}
    assert len(geo.boundary) == 20


def test_a_sequence_changes_the_design():
    plain = run_geometry(small_task())
    with_pole = run_geometry(small_task(sequence="G@(0,1)"))
    assert with_pole.counts["poles"] == 1 and plain.counts["poles"] == 0
    assert with_pole.drawing["coarse"]["poles"]


def test_a_sequence_that_cannot_apply_is_refused_with_its_reason():
    with pytest.raises(RuleRefused, match=r"J@\(0,99\).*not a half-edge"):
        run_geometry(small_task(sequence="J@(0,99)"))


def test_sizing_finds_the_thrust_points_of_its_condition():
    task = small_task()
    geo = run_geometry(task)
    out = run_sizing(sizing_task(geo, "M3", task))
    X = geo.vertices
    assert {tuple(X[i, :2]) for i in out.thrust_points} == {(0, 0), (12, 0), (0, 8), (12, 8)}
    fixed = {row[0]: row[1:4] for row in out.model["supports"]}
    assert all(fixed[i] == [1, 1, 1] for i in out.thrust_points)
    assert sum(v == [0, 0, 1] for v in fixed.values()) == len(geo.boundary) - 4


def test_sizing_reports_the_governing_constraint_and_the_mass():
    task = small_task()
    geo = run_geometry(task)
    out = run_sizing(sizing_task(geo, "M1", task))
    assert out.status is Status.OK and out.mass > 0
    assert out.deflection <= 0.06 + 1e-9 and out.utilisation <= 1 + 1e-9
    assert out.model["section"]["D"] == pytest.approx(out.D)
    # the frame model written for the design holds its supports and what sizing checked: the seven
    # load cases (self-weight as a multiple of the beams' weight, in G), the ten combinations, the limit
    assert len(out.model["supports"]) == len(geo.boundary)
    cases = {c["name"]: c for c in out.model["load_cases"]}
    assert list(cases) == ["G", "G'", "S0", "S1", "S2", "S3", "S4"]
    assert cases["G"]["self_weight"] == 1.0 and cases["G"]["loads"] == [] and out.model["loads"] == []
    assert sum(row[3] for row in cases["S0"]["loads"]) == pytest.approx(-1e3 * 12 * 8)  # 1 kN/m² on the plan
    assert [c["name"] for c in out.model["combinations"]] == [f"SLS{i}" for i in range(5)] + [f"ULS{i}" for i in range(5)]
    assert out.model["combinations"][5]["factors"] == {"G": 1.35, "G'": 1.35, "S0": 1.5}
    assert out.model["checks"]["deflection_limit"] == 0.06


def test_no_feasible_diameter_is_reported_infeasible():
    task = small_task(structure={"thickness": 0.01, "deflection_limit": 1e-7, "utilisation": "linear", "D_max": 0.2})
    geo = run_geometry(task)
    out = run_sizing(sizing_task(geo, "M1", task))
    assert out.status_text.startswith("infeasible: deflection still fails at D_max = 0.2 m")
    assert out.mass is None and out.model is None


def test_a_mechanism_is_reported_not_a_nan_mass():
    task = small_task(conditions={"M1": "boundary", "one": [[0.0, 0.0]]})
    geo = run_geometry(task)
    one = thrust_point_indices(geo.vertices, geo.loops, [[0.0, 0.0]])  # one support point only
    st = sizing_task(dataclasses.replace(geo, boundary=one), "one", task)
    out = run_sizing(st)
    assert out.status is Status.MECHANISM and out.mass is None and out.message


def test_inverted_faces_are_counted():
    from topofind.exploration.pipeline import _inverted_faces

    X = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], float)
    assert _inverted_faces(X, [[0, 1, 2, 3], [1, 4, 5, 2]]) == 0
    assert _inverted_faces(X, [[0, 1, 2, 3], [1, 2, 5, 4], [0, 2, 3]]) == 1
