"""Strip addition along a polyedge (engine/addition.py, rule S).

The expected V/E/F and valence censuses are the authors' results as recorded, by running
compas_quad ce121a0 and compas_singular, in /work/shared/reference/strip-grammar.md §2.4 (we
could not run compas_quad here; the values are copied from that record, not from our code). Where
their code corrupts the mesh or crashes (reversed quads, KeyError, TypeError) the counts they
report are still the topology they build, and ours must equal them with a valid mesh.
"""

import random
from collections import Counter

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topofind.engine import apply_rule, boundary_loops, index_sum, problems
from topofind.engine.addition import (
    PolyedgeError,
    StripAdditionError,
    add_strip,
    check_polyedge,
    random_polyedge,
    straight_polyedges,
)
from topofind.engine.examples import grid, topology_0
from topofind.engine.isomorphism import is_isomorphic
from topofind.engine.library import builtin_library
from topofind.engine.runner import Runner

from strategies import edited_meshes

LIB = builtin_library()


def census(mesh):
    """Valence histograms {valence: count} of the interior and the boundary vertices."""
    inner, border = Counter(), Counter()
    for v in mesh.vertex:
        (border if mesh.is_boundary_vertex(v) else inner)[mesh.valence(v)] += 1
    return dict(inner), dict(border)


# mesh, polyedge, V/E/F, interior valences, boundary valences (strip-grammar.md §2.4)
AUTHORS = [
    ("grid", [10, 11, 12, 13, 14], "30/49/20", {4: 12}, {2: 4, 3: 14}),
    ("grid", [6, 7, 8, 13, 18, 17, 16, 11, 6], "33/56/24", {3: 4, 4: 9, 5: 4}, {2: 4, 3: 12}),
    ("grid", [6, 7, 12, 11, 6], "29/48/20", {3: 4, 4: 5, 5: 4}, {2: 4, 3: 12}),
    ("grid", [10, 11, 12, 17, 22], "30/49/20", {3: 1, 4: 10, 5: 1}, {2: 4, 3: 14}),
    ("grid", [10, 11, 12, 7, 2], "30/49/20", {3: 1, 4: 10, 5: 1}, {2: 4, 3: 14}),
    ("grid", [5, 6, 7, 12, 17, 18, 19], "32/53/22", {3: 2, 4: 10, 5: 2}, {2: 4, 3: 14}),
    ("grid", [5, 6, 11, 10], "29/47/19", {3: 2, 4: 7, 5: 2}, {2: 4, 3: 14}),
    ("grid", [0, 1, 2], "28/45/18", {4: 10}, {2: 5, 3: 12, 4: 1}),
    ("grid", [10, 11, 12, 7, 12, 13, 14], "32/53/22", {2: 1, 3: 2, 4: 9, 6: 2}, {2: 4, 3: 14}),
    ("grid", [10, 11, 12, 13, 8, 7, 12, 17, 22], "35/59/25", {3: 3, 4: 11, 5: 3}, {2: 4, 3: 14}),
    ("t0", [1, 5, 13, 17], "24/39/15", {4: 2, 5: 4}, {2: 4, 3: 14}),
    ("t0", [4, 5, 1], "23/37/14", {3: 1, 5: 3, 6: 1}, {2: 4, 3: 14}),
    ("t0", [5, 6, 14, 13, 5], "24/40/16", {4: 4, 5: 4}, {2: 4, 3: 12}),
]


def _mesh(kind):
    return grid(4, 4) if kind == "grid" else topology_0()


@pytest.mark.parametrize("kind, polyedge, vef, inner, border", AUTHORS)
def test_the_authors_worked_examples(kind, polyedge, vef, inner, border):
    m = _mesh(kind)
    euler, loops = m.euler(), len(boundary_loops(m))
    result = add_strip(m, polyedge)
    assert f"{m.number_of_vertices()}/{m.number_of_edges()}/{m.number_of_faces()}" == vef
    assert census(m) == (inner, border)
    assert problems(m, euler=euler, boundaries=loops) == []
    assert index_sum(m) == m.euler()
    assert result.closed == (polyedge[0] == polyedge[-1])


def test_the_new_strip_is_one_strip_with_the_rungs_reported():
    from topofind.engine.strips import strip_of_edge

    m = grid(4, 4)
    r = add_strip(m, [6, 7, 8, 13, 18, 17, 16, 11, 6])
    a, b = r.rungs[0]
    s = strip_of_edge(m, a, b)
    assert s.closed and len(s.faces) == 8
    assert s.edges == frozenset(frozenset(x) for x in r.rungs)
    assert len(r.copies) == 8 and all(len(c) == 2 for c in r.copies.values())


def test_keys_are_stable_and_one_copy_keeps_the_old_key():
    m = grid(4, 4)
    old = set(m.vertex)
    r = add_strip(m, [10, 11, 12, 13, 14])
    assert old <= set(m.vertex)
    assert all(copies[0] == v for v, copies in r.copies.items())
    assert min(set(m.vertex) - old) == 25  # new keys continue the counter


def test_a_straight_strip_is_a_strip_split():
    m = grid(4, 4)
    add_strip(m, [10, 11, 12, 13, 14])
    assert is_isomorphic(m, grid(4, 5))
    t = topology_0()
    add_strip(t, [1, 5, 13, 17])  # side-bottom, split by K
    k = topology_0()
    apply_rule(k, LIB["K"], (5, 4))
    assert is_isomorphic(t, k)


def test_the_closed_loop_is_no_single_rule_result():
    # the measurement: the kinked closed loop on a 4x4 grid, +8 V, +8 F, four 3-valent and
    # four 5-valent vertices, is none of the single-rule results of the paper's rules
    m = grid(4, 4)
    add_strip(m, [6, 7, 8, 13, 18, 17, 16, 11, 6])
    for name, rule in LIB.items():
        if name in ("S", "Open", "Handle"):
            continue
        for match in rule.matches(grid(4, 4)):
            other = grid(4, 4)
            try:
                apply_rule(other, rule, match.site)
            except Exception:
                continue
            assert not is_isomorphic(m, other), (name, match.site)


def test_an_open_polyedge_may_end_at_a_pole():
    m = topology_0()
    apply_rule(m, LIB["G"], (6, 9))  # a pole at 6
    pole = m.poles()[0]
    faces = m.number_of_faces()
    # from the boundary vertex 2 straight in to the pole
    path = [2, pole] if m.has_edge(2, pole) else None
    if path is None:
        nbr = next(w for w in m.halfedge[pole] if m.is_boundary_vertex(w))
        path = [nbr, pole]
    r = add_strip(m, path)
    assert m.number_of_faces() == faces + 1 and problems(m) == []
    assert r.rungs[-1] == (pole, pole)
    assert m.face_pole[r.new_faces[-1]] == pole


@pytest.mark.parametrize(
    "polyedge, reason",
    [
        ([6, 8, 9], "are consecutive but not adjacent"),
        ([6, 7, 8], "inside the mesh"),
        ([10, 11, 12, 13, 14, 9, 4, 3, 8, 13, 14], "used twice"),
        ([10, 11], "inside the mesh"),
        ([6, 7, 6], "at least 3 distinct vertices"),
        ([99, 1], "not in the mesh"),
        ([0], "at least 2 vertices"),
    ],
)
def test_bad_polyedges_are_refused_with_the_reason_and_nothing_changes(polyedge, reason):
    m = grid(4, 4)
    before = m.state()
    with pytest.raises(PolyedgeError, match=reason):
        add_strip(m, polyedge)
    assert m.state() == before


def test_a_polyedge_touching_itself_without_crossing():
    # 12 is visited twice, turning both times (11-12-7 and 17-12-13): the passes touch, not cross;
    # each pass keeps its inner corner, the two outer sectors share one copy: 3 copies, no new quad
    # there; at 13 the passes 8-13-18 and 12-13-14 cross: 4 copies and one crossing quad
    m = grid(4, 4)
    euler = m.euler()
    r = add_strip(m, [10, 11, 12, 7, 8, 13, 18, 17, 12, 13, 14])
    assert problems(m, euler=euler, boundaries=1) == []
    assert len(r.copies[12]) == 3 and len(r.copies[13]) == 4 and len(r.new_faces) == 10 + 1


def test_the_rule_and_the_sequence_site():
    m = grid(4, 4)
    report = Runner(LIB).run(m, "S@(6,7,8,13,18,17,16,11,6)-J@(0,1)")
    assert report.stop_reason == "completed"
    refused = Runner(LIB).run(grid(4, 4), "S@(6,7,8)")
    assert refused.stop_reason == "refused" and "inside the mesh" in refused.message


def test_a_user_rule_with_a_polyedge_condition():
    from topofind.engine.rewrite import compile_rule
    from topofind.grammar import parse_rules

    [rule] = parse_rules('rule Sc "closed strips only" { match { polyedge p; } where closed(p) and polyedge_length(p) >= 4; replace { add strip along p; } }')
    lib = {**LIB, "Sc": compile_rule(rule)}
    assert Runner(lib).run(grid(4, 4), "Sc@(6,7,12,11,6)").stop_reason == "completed"
    m = grid(4, 4)
    before = m.state()
    report = Runner(lib).run(m, "Sc@(10,11,12,13,14)")
    assert report.stop_reason == "refused" and "condition" in report.message
    assert m.state() == before


def test_site_less_s_ranges_over_the_straight_polyedges():
    assert sorted(straight_polyedges(grid(2, 2))) == [(1, 4, 7), (3, 4, 5)]
    assert [m.site for m in LIB["S"].matches(grid(2, 2))] == [(1, 4, 7), (3, 4, 5)]


@settings(max_examples=60, deadline=None)
@given(mesh=edited_meshes(LIB, max_steps=2), seed=st.integers(0, 10**6))
def test_random_polyedges_keep_every_invariant_or_change_nothing(mesh, seed):
    rng = random.Random(seed)
    for _ in range(3):
        p = random_polyedge(mesh, rng)
        if p is None:
            continue
        euler, loops, before = mesh.euler(), len(boundary_loops(mesh)), mesh.state()
        v0, e0, f0 = mesh.number_of_vertices(), mesh.number_of_edges(), mesh.number_of_faces()
        try:
            r = add_strip(mesh, p)
        except (PolyedgeError, StripAdditionError):
            assert mesh.state() == before
            continue
        assert problems(mesh, euler=euler, boundaries=loops) == []
        assert mesh.number_of_faces() - f0 == len(r.new_faces)
        dv, de = mesh.number_of_vertices() - v0, mesh.number_of_edges() - e0
        assert dv - de + len(r.new_faces) == 0
        assert len(r.rungs) == len(p) - (1 if r.closed else 0)


def test_check_polyedge_says_open_or_closed():
    m = grid(4, 4)
    assert check_polyedge(m, [6, 7, 12, 11, 6]) is True
    assert check_polyedge(m, [0, 1, 2]) is False
