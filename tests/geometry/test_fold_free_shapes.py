"""Fold-free designs on the held-out-style test shapes (L, cross, T, discs with holes, rectangles
with point features): random valid rule sequences from each shape's medial-axis topology,
densified and relaxed in the plane, have no face folded in plan (issue 11)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

DATA = Path(__file__).parents[1] / "data" / "domains"
SHAPES = ["l_shape", "cross", "t_shape", "disc_hole", "disc_3holes", "rectangle_1point", "rectangle_5points"]
DEV = os.environ.get("HYPOTHESIS_PROFILE") == "dev"


@pytest.fixture(scope="module")
def starts():
    from topofind.geometry.decomposition import decompose
    from topofind.geometry.domain import load_domain

    return {name: decompose(load_domain(DATA / f"{name}.json")).mesh for name in SHAPES}


@pytest.mark.parametrize("name", SHAPES)
@given(data=st.data())
@settings(max_examples=40 if DEV else 2)
def test_random_rules_on_the_test_shapes_relax_without_folds(starts, name, data):
    from topofind.exploration.pipeline import geometry_task_for_tests, run_geometry
    from topofind.formats.topofind_json import mesh_to_dict

    from strategies import rule_sequences

    mesh = data.draw(rule_sequences(starts[name], max_rules=4))
    size = max(max(abs(c) for c in mesh.xyz(k)[:2]) for k in mesh.vertex)
    task = geometry_task_for_tests(mesh_to_dict(mesh), source={"domain": str(DATA / f"{name}.json")},
                                   target_length=size / 8, relax_iterations=40)
    counts = run_geometry(task).counts
    assert counts["inverted_faces"] == 0, counts
    assert counts["max_boundary_distance"] is None or counts["max_boundary_distance"] <= 1e-6, counts
