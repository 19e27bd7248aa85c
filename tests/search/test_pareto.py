import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from topofind.search.pareto import dominates, hypervolume, hypervolume_gains, non_dominated, normaliser


def brute_non_dominated(points):
    out = []
    for i, p in enumerate(points):
        if any(dominates(q, p) for q in points):
            continue
        if any(tuple(points[j]) == tuple(p) for j in out):
            continue
        out.append(i)
    return out


def brute_hypervolume(points, ref):
    """Inclusion-exclusion over every subset: the union of the boxes [p, ref]."""
    boxes = [np.asarray(p, float) for p in points if np.all(np.asarray(p) < ref)]
    total = 0.0
    for k in range(1, len(boxes) + 1):
        for subset in itertools.combinations(boxes, k):
            corner = np.max(subset, axis=0)
            total += (-1) ** (k + 1) * float(np.prod(np.clip(np.asarray(ref) - corner, 0, None)))
    return total


points = st.integers(2, 3).flatmap(lambda d: st.lists(
    st.tuples(*[st.integers(0, 6).map(float)] * d), min_size=0, max_size=7))


@settings(max_examples=60, deadline=None)
@given(points)
def test_non_dominated_and_hypervolume_agree_with_brute_force(pts):
    assert non_dominated(pts) == brute_non_dominated(pts)
    if pts:
        ref = [6.5] * len(pts[0])
        assert abs(hypervolume(pts, ref) - brute_hypervolume(pts, ref)) < 1e-9


def test_points_beyond_the_reference_add_nothing():
    assert hypervolume([(1.0, 5.0), (0.5, 0.5)], (2.0, 2.0)) == 1.5 * 1.5
    assert hypervolume([(3.0, 3.0)], (2.0, 2.0)) == 0.0


def test_the_normaliser_uses_the_baselines_ranges_and_1_1_times_its_worst():
    scale, ref = normaliser([(1.0, 100.0), (3.0, 300.0)])
    assert scale([(3.0, 300.0)]).tolist() == [[1.5, 1.5]]
    assert ref.tolist() == [1.1 * 3 / 2, 1.1 * 300 / 200]


def _sets(d):
    one = st.lists(st.tuples(*[st.integers(0, 6).map(float)] * d), min_size=0, max_size=6)
    return st.tuples(one, one)


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 3).flatmap(_sets))
def test_a_candidate_s_gain_is_the_hypervolume_it_adds_to_the_front(sets):
    front, candidates = sets
    ref = [6.5] * 3 if (front + candidates) and len((front + candidates)[0]) == 3 else [6.5] * 2
    gains = hypervolume_gains(candidates, front, ref)
    assert len(gains) == len(candidates)
    for p, g in zip(candidates, gains):
        added = brute_hypervolume(front + [p], ref) - brute_hypervolume(front, ref)
        assert abs(g - added) < 1e-9
        assert (g == 0.0) == (added < 1e-12)  # a dominated candidate adds exactly nothing
