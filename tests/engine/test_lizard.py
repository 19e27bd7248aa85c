"""Lizard strings (engine/lizard.py). Expected counts: strip-grammar.md §4, the authors' runs of
compas_quad ce121a0 on grid(2,2) from the start (0, 1); copied from that record."""

import random
from collections import Counter

import pytest

from topofind.engine import apply_rule
from topofind.engine.examples import grid, topology_0
from topofind.engine.library import builtin_library
from topofind.engine.lizard import (
    LizardError,
    LizardStringError,
    all_lizard_strings,
    lizard_sites,
    lizard_start,
    random_lizard_string,
    run_lizard,
)
from topofind.engine.runner import Runner
from topofind.engine.validity import problems
from topofind.grammar.sequence import SequenceSyntaxError


def census(mesh):
    inner, border = Counter(), Counter()
    for v in mesh.vertex:
        (border if mesh.is_boundary_vertex(v) else inner)[mesh.valence(v)] += 1
    return dict(inner), dict(border)

AUTHORS = [
    ("atttta", (0, 1, 4, 3, 0), "13/20/8", {3: 4, 5: 1}, {2: 3, 3: 3, 4: 2}),
    ("ata", (0, 1), "11/15/5", {4: 1}, {2: 5, 3: 4, 4: 1}),
    ("attta", (0, 1, 4, 3), "13/19/7", {3: 2, 5: 1}, {2: 4, 3: 5, 4: 1}),
    ("d", None, "6/7/2", {}, {2: 4, 3: 2}),
    ("attpptta", (0, 1, 4, 5, 8), "14/21/8", {3: 3, 5: 1}, {2: 4, 3: 4, 4: 2}),
]


@pytest.mark.parametrize("string, path, vef, inner, border", AUTHORS)
def test_the_authors_lizard_examples(string, path, vef, inner, border):
    m = grid(2, 2)
    run = run_lizard(m, string, (0, 1))
    assert f"{m.number_of_vertices()}/{m.number_of_edges()}/{m.number_of_faces()}" == vef
    assert census(m) == (inner, border)
    assert problems(m) == []
    assert run.paths == ([path] if path else [])


def test_atttad_works_where_the_authors_crash():
    # compas_quad: KeyError (9, 10) after the addition; here the lizard goes on and deletes
    m = grid(2, 2)
    run = run_lizard(m, "atttad", (0, 1))
    assert len(run.paths) == 1 and len(run.deleted) == 1 and problems(m) == []


def test_two_additions_in_one_string():
    m = grid(3, 3)
    run = run_lizard(m, "atttaata", (0, 1))
    assert len(run.paths) == 2 and problems(m) == []


def test_default_start_needs_no_keys():
    assert lizard_start(grid(2, 2)) == (0, 1)
    a, b = grid(2, 2), grid(2, 2)
    run_lizard(a, "attta")
    run_lizard(b, "attta", (0, 1))
    assert a.state() == b.state()


@pytest.mark.parametrize(
    "string, start, error, reason",
    [
        ("atxa", (0, 1), LizardStringError, "letter 3 'x' is unknown"),
        ("att", (0, 1), LizardError, "never ended"),
        ("aa", (0, 1), LizardError, "has not moved"),
        ("ata", (0, 4), LizardError, "not a half-edge"),
    ],
)
def test_bad_strings_are_refused_and_nothing_changes(string, start, error, reason):
    m = grid(2, 2)
    before = m.state()
    with pytest.raises(error, match=reason):
        run_lizard(m, string, start)
    assert m.state() == before


def test_a_walk_that_ends_inside_is_refused_unchanged():
    # a t p t: the lizard stops on interior vertex 4; an open strip must end on the boundary
    m = grid(2, 2)
    before = m.state()
    with pytest.raises(LizardError, match="inside the mesh"):
        run_lizard(m, "atta", (0, 1))
    assert m.state() == before


def test_sequence_lizard_steps():
    lib = builtin_library()
    m = grid(2, 2)
    assert Runner(lib).run(m, "L[attta]@(0,1)").stop_reason == "completed"
    assert m.number_of_faces() == 7
    report = Runner(lib).run(grid(2, 2), "L[att]@(0,1)")
    assert report.stop_reason == "refused" and "never ended" in report.message
    with pytest.raises(SequenceSyntaxError, match="sequence:1:5: unknown lizard letter 'x'"):
        Runner(lib).run(grid(2, 2), "L[atxa]@(0,1)")
    with pytest.raises(SequenceSyntaxError, match="half-edge"):
        Runner(lib).run(grid(2, 2), "L[ata]@(0,1,2)")


def test_generators():
    assert all_lizard_strings(2, "atp") == ["aa", "at", "ap", "ta", "tt", "tp", "pa", "pt", "pp"]
    assert len(all_lizard_strings(4, "tpad")) == 4**4
    rng = random.Random(1)
    strings = [random_lizard_string(10, rng) for _ in range(50)]
    assert all(s.count("a") % 2 == 0 and set(s) <= set("tpa") for s in strings)
    assert random_lizard_string(10, 5) == random_lizard_string(10, 5)


def test_random_strings_keep_the_mesh_valid_or_unchanged():
    rng = random.Random(7)
    applied = 0
    for _ in range(60):
        m = grid(3, 3)
        before = m.state()
        s = random_lizard_string(8, rng, {"t": 0.5, "p": 0.2, "a": 0.2, "d": 0.1})
        try:
            run_lizard(m, s)
            applied += 1
            assert problems(m, euler=1, boundaries=1) == [], s
        except (LizardError, LizardStringError):
            assert m.state() == before, s
    assert applied > 10


def _outcomes(mesh, string, starts):
    """The certificate of the result of walking ``string`` from each start ('refused' if refused)."""
    from topofind.engine.canonical import certificate

    out = {}
    for s in starts:
        m = mesh.copy()
        try:
            run_lizard(m, string, s)
        except LizardError:
            out[s] = "refused"
            continue
        out[s] = certificate(m)
    return out


def _g_edited():
    m = grid(3, 3)
    apply_rule(m, builtin_library()["G"], (5, 6))
    return m


@pytest.mark.parametrize("make", [lambda: grid(2, 2), lambda: grid(3, 2), topology_0, _g_edited])
@pytest.mark.parametrize("string", ["atta", "attta", "atpta", "atttta", "d", "tpd", "attatta"])
def test_site_less_lizard_starts_give_every_outcome_once_per_class(make, string):
    mesh = make()
    every = sorted((u, v) for u in mesh.halfedge for v in mesh.halfedge[u])
    reps = lizard_sites(mesh)
    assert len(set(reps)) == len(reps) and set(reps) <= set(every)
    assert set(_outcomes(mesh, string, reps).values()) == set(_outcomes(mesh, string, every).values())


def test_lizard_sites_are_classes_of_the_rotations():
    assert len(lizard_sites(grid(2, 2))) == 24 // 4  # four quarter turns, no half-edge fixed
    assert len(lizard_sites(topology_0())) == 64 // 4
    assert len(lizard_sites(grid(3, 2))) == 34 // 2  # the half turn
