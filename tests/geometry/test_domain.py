"""Domain loading, normalisation and refusal of bad input (each error names what is at fault)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from topofind.errors import InputError
from topofind.geometry.decomposition import decompose
from topofind.geometry.domain import Domain, load_domain, signed_area
from topofind.geometry.sampling import sample_domain

RECT = [[0, 0], [10, 0], [10, 5], [0, 5]]


def test_orientation_normalised_and_closing_point_accepted():
    d = Domain.from_dict({"outer": RECT[::-1] + [RECT[-1]], "holes": [[[2, 2], [3, 2], [3, 3], [2, 3]]]})
    assert len(d.outer) == 4 and signed_area(d.outer) > 0
    assert signed_area(d.holes[0]) < 0
    assert d.euler() == 0 and d.n_boundaries() == 2


def test_extra_keys_allowed():
    d = Domain.from_dict({"outer": RECT, "name": "r", "units": "m", "surface": {"type": "williams"}})
    assert d.name == "r" and d.extra["units"] == "m"


@pytest.mark.parametrize(
    "data, message",
    [
        ({"outer": [[0, 0], [1, 1], [1, 0], [0, 1]]}, "outer loop: self-intersecting"),
        ({"outer": [[0, 0], [1, 0], [2, 0]]}, "outer loop: zero area"),
        ({"outer": [[0, 0], [1, 0]]}, "outer loop: needs at least 3 points"),
        ({"outer": [[0, 0], [1, 0], [1, 0], [0, 1]]}, "outer loop: duplicate consecutive points 1 and 2"),
        ({"outer": [[0, 0], [1, 0], [float("nan"), 1], [0, 1]]}, "outer loop: point 2 is not finite"),
        ({"outer": [[0, 0], [1, 0], [1, math.inf]]}, "outer loop: point 2 is not finite"),
        ({"outer": [[0, 0], [1, 0], [1, "a"]]}, "outer loop: every point must be [x, y]"),
        ({"outer": RECT, "holes": [[[20, 20], [21, 20], [21, 21]]]}, "hole 0: lies outside the outer loop"),
        ({"outer": RECT, "holes": [[[8, 1], [12, 1], [12, 2]]]}, "hole 0: crosses or touches the outer loop"),
        (
            {"outer": RECT, "holes": [[[1, 1], [4, 1], [4, 4], [1, 4]], [[3, 2], [6, 2], [6, 3], [3, 3]]]},
            "holes 0 and 1: overlap",
        ),
        ({"outer": RECT, "holes": [[[1, 1], [2, 1], [2, 2], [3, 1]]]}, "hole 0: self-intersecting"),
        ({"outer": RECT, "points": [[30, 2]]}, "point 0 at (30, 2): outside the domain, 20 from its boundary"),
        ({"outer": RECT, "points": [[5, 2], [5, 2]]}, "points 0 and 1: duplicate"),
        ({"outer": RECT, "points": [[5, float("nan")]]}, "point 0: not finite"),
        ({"holes": []}, "missing 'outer'"),
        ([1, 2], "a domain is a JSON object"),
    ],
)
def test_bad_input_refused(data, message):
    with pytest.raises(InputError) as exc:
        Domain.from_dict(data)
    assert message in str(exc.value)


def test_point_within_tolerance_snaps_onto_the_boundary():
    d = Domain.from_dict({"outer": RECT, "points": [[4, 0.05], [5, 2]]})
    assert d.corners.tolist() == [[4.0, 0.0]] and d.corner_index == [0]
    assert d.points.tolist() == [[5.0, 2.0]] and d.point_index == [1]
    assert [4.0, 0.0] in d.outer.tolist()
    s = sample_domain(d, 1.0)
    assert s.forced.sum() == 1


def test_point_in_a_hole_refused_with_distance():
    with pytest.raises(InputError, match=r"point 0 at \(2.5, 2.5\): outside the domain, 1.5 from"):
        Domain.from_dict({"outer": RECT, "holes": [[[1, 1], [4, 1], [4, 4], [1, 4]]], "points": [[2.5, 2.5]]})


@pytest.mark.parametrize("spacing, message", [(0, "positive"), (-1, "positive"), (float("nan"), "positive"), (1e-6, "too small")])
def test_bad_spacing(spacing, message):
    d = Domain.from_dict({"outer": RECT})
    with pytest.raises(InputError, match=message):
        decompose(d, spacing=spacing)


def test_curve_touching_the_boundary_snaps_and_crossing_is_refused():
    # an end on (or within the tolerance of) a loop is snapped onto it and put first
    d = Domain.from_dict({"outer": RECT, "curves": [[[5, 2], [0.02, 2]]]})
    assert d.curve_touch == [0] and d.curves[0][0].tolist() == [0.0, 2.0] and [0.0, 2.0] in d.outer.tolist()
    assert d.euler() == 1 and d.n_boundaries() == 1  # curves lie inside the coarse mesh
    with pytest.raises(InputError, match="curve 0: crosses or touches the outer loop"):
        Domain.from_dict({"outer": RECT, "curves": [[[-1, 2], [5, 2]]]})


def test_load_domain_errors(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_domain(tmp_path / "none.json")
    p = tmp_path / "bad.json"
    p.write_text("{not json")
    with pytest.raises(InputError, match="bad.json: not valid JSON"):
        load_domain(p)
    p.write_text(json.dumps({"outer": [[0, 0], [1, 1], [1, 0], [0, 1]]}))
    with pytest.raises(InputError, match="bad.json: outer loop: self-intersecting"):
        load_domain(p)


def test_sampling_keeps_vertices_and_spacing():
    d = Domain.from_dict({"outer": RECT})
    s = sample_domain(d, 0.7)
    steps = np.linalg.norm(s.xy[s.nxt] - s.xy, axis=1)
    assert steps.max() <= 0.7 + 1e-12
    assert s.vertex.sum() == 4
