"""The convex-combination embedding of edited coarse meshes, the untangling of what still folds,
and the property the issue asks for: designs reached by rules from topology 0 have no face
inverted in plan once densified and relaxed (issue 11)."""

from __future__ import annotations

import itertools
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topofind.engine.examples import grid
from topofind.errors import InputError
from topofind.geometry.embedding import embed, embed_positions, face_signed_areas, plan_folds, untangle

from strategies import rule_sequences

DEV = os.environ.get("HYPOTHESIS_PROFILE") == "dev"


@pytest.mark.parametrize("weights", ["mean-value", "uniform"])
@given(data=st.data())
@settings(max_examples=25)
def test_a_convex_boundary_gives_an_embedding_whatever_the_rules_did(weights, data):
    """Tutte / Floater: single convex boundary loop, positive weights -> no fold, from any tangle."""
    n = data.draw(st.integers(2, 6))
    m = grid(n, n, size=1.0)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    for k in m.vertex:
        if not m.is_boundary_vertex(k):
            m.vertex[k]["xyz"] = (*rng.uniform(-n, 2 * n, 2), 0.0)
    out, report = embed(m, weights=weights)
    assert report.folded == 0 and report.folded_before_repair == 0
    assert plan_folds(out)[0] == 0 and plan_folds(out)[1] > 0


def test_mean_value_weights_keep_sound_rule_made_positions():
    """Mean-value weights taken on the positions reproduce them (linear precision) where a vertex
    lies inside the polygon of its neighbours: the map only moves what is tangled."""
    m = grid(2, 2, size=1.0)
    m.vertex[4]["xyz"] = (1.3, 0.9, 0.0)
    out, report = embed(m)
    assert np.allclose(out.xyz(4)[:2], (1.3, 0.9), atol=1e-12) and report.folded == 0


def test_uniform_weights_put_a_grid_back_and_boundary_and_features_stay():
    m = grid(4, 3, size=2.0)
    ref = {k: m.xyz(k) for k in m.vertex}
    m.vertex[6]["feature"] = 0
    m.vertex[6]["xyz"] = (2.5, 2.5, 0.0)
    m.vertex[7]["xyz"] = (-3.0, 9.0, 0.0)
    out, report = embed(m, weights="uniform")
    assert out.xyz(6) == (2.5, 2.5, 0.0)  # a point feature is pinned
    for k in out.vertex:
        if m.is_boundary_vertex(k):
            assert out.xyz(k) == ref[k]
    assert report.moved == 5 and report.folded == 0


def test_edge_polylines_of_moved_edges_are_dropped():
    m = grid(2, 2, size=1.0)
    m.attributes["edge_polylines"] = {"0-1": [[0, 0], [0.5, -0.1], [1, 0]], "1-4": [[1, 0], [1.2, 0.5], [1, 1]]}
    m.vertex[4]["xyz"] = (1.3, 0.9, 0.0)
    out, _ = embed(m, weights="uniform")
    assert set(out.attributes["edge_polylines"]) == {"0-1"}


def test_bad_weights_and_isolated_vertices_are_refused():
    XY = np.zeros((4, 2))
    with pytest.raises(InputError, match="weights"):
        embed_positions(XY, [[0, 1, 2]], np.array([1, 1, 1, 0], bool), weights="cotangent")
    with pytest.raises(InputError, match="vertex 3 is in no face"):
        embed_positions(XY, [[0, 1, 2]], np.array([1, 1, 1, 0], bool))


def _annulus(n_around=24, rings=4, bulge=0.0):
    """A quad annulus between circles of radius 1 and 3, inner ring pulled off by ``bulge``."""
    t = 2 * np.pi * np.arange(n_around) / n_around
    r = np.linspace(1, 3, rings)
    P = np.concatenate([np.column_stack([ri * np.cos(t), ri * np.sin(t)]) for ri in r])
    a = np.arange(n_around)
    F = np.concatenate([np.column_stack([j * n_around + a, j * n_around + (a + 1) % n_around,
                                         (j + 1) * n_around + (a + 1) % n_around, (j + 1) * n_around + a])
                        for j in range(rings - 1)])
    return P, F


def test_untangle_repairs_a_fold_next_to_a_pinned_hole():
    P, F = _annulus()
    pinned = np.zeros(len(P), bool)
    pinned[:24] = pinned[-24:] = True
    X = P.copy()
    X[24:48] *= 0.4  # the first ring pulled inside the hole: a linear re-solve alone is not enough
    X[24] = (5.0, 0.2)
    assert (face_signed_areas(X, F) <= 0).sum() > 0
    Y, before, after = untangle(X, F, pinned)
    assert before > 0 and after == 0
    assert np.array_equal(Y[pinned], X[pinned])


def test_untangle_leaves_a_sound_mesh_alone():
    P, F = _annulus()
    pinned = np.zeros(len(P), bool)
    pinned[:24] = pinned[-24:] = True
    Y, before, after = untangle(P, F, pinned)
    assert before == after == 0 and np.array_equal(Y, P)


# ----------------------------------------------------------------- the British Museum property


@pytest.fixture(scope="module")
def bm_start():
    from topofind.exploration.run import start_topology
    from topofind.exploration.study import british_museum_study

    return start_topology(british_museum_study())[0]


def _geometry(mesh, **overrides):
    from topofind.exploration.pipeline import geometry_task_for_tests, run_geometry
    from topofind.formats.topofind_json import mesh_to_dict

    task = geometry_task_for_tests(mesh_to_dict(mesh), source={"example": "british-museum"},
                                   target_length=6.0, relax_iterations=40, **overrides)
    return run_geometry(task).counts


def _sound(counts):
    assert counts["inverted_faces"] == 0, counts
    assert counts["max_boundary_distance"] <= 1e-6, counts
    assert counts["max_surface_distance"] <= 1e-9, counts


@given(data=st.data())
@settings(max_examples=200 if DEV else 8)
def test_random_rule_sequences_from_topology_0_relax_without_folds(bm_start, data):
    _sound(_geometry(data.draw(rule_sequences(bm_start))))


@given(data=st.data())
@settings(max_examples=200 if DEV else 8)
def test_random_sequences_with_the_strip_grammar_relax_without_folds(bm_start, data):
    """The strip grammar's S (strip addition along a polyedge) and Jb (collapse keeping the
    boundaries) drawn too. Open and Handle stay out: they add a hole or a handle, a boundary no
    curve of the domain pins."""
    _sound(_geometry(data.draw(rule_sequences(bm_start, strip_grammar=True))))


# Sequences that folded (hypothesis and a targeted search found them), each for its own cause.
FOUND = {
    # S along a boundary edge (22/35/13, the hypothesis find): the strip's end copies coincide
    # on the boundary, pinned in a quad of no area (spread along the loop, the corner to the
    # 2-valent copy)
    "S along the boundary at a corner": [("S", (0, 1))],
    # the same mid-side: the new quad has its four corners on one straight side, flat in any
    # coarse map (its strip densified twice, the dense vertex on its inner edge free)
    "S along the boundary mid-side": [("S", (1, 2))],
    "S along the boundary, one dense row": [("D", (5, 4)), ("E", (6, 33)), ("A", (18, 17)), ("S", (65, 64))],
    # S along the edge an earlier S made interior: its copies land across the first ones
    "S across an earlier S": [("S", (18, 17)), ("I", (18, 14)), ("Gd", (26, 3)), ("S", (18, 17))],
    # a pole next to the opening: the dense untangling must move the pole with its fan
    "FP next to the opening": [("FP", (5, 8))],
    # the embedding's repair rounds folded more than the solve: the best is kept
    "Jb and a pole by the opening": [("Jb", (16, 17)), ("D", (2, 3)), ("Jb", (29, 30)), ("Jb", (0, 2)), ("H", (28, 24))],
}


@pytest.mark.parametrize("name", sorted(FOUND))
def test_sequences_that_folded_relax_without_folds(bm_start, name):
    from topofind.engine import apply_rule
    from topofind.engine.library import builtin_library

    library = builtin_library()
    mesh = bm_start.copy()
    for rule, site in FOUND[name]:
        apply_rule(mesh, library[rule], site)
    _sound(_geometry(mesh))


def test_a_strip_along_the_boundary_is_spread_and_its_flat_quad_reported(bm_start):
    from topofind.engine import apply_rule
    from topofind.engine.library import builtin_library
    from topofind.exploration.source import resolve_source
    from topofind.geometry.remap import fit_boundary

    curves = resolve_source(example="british-museum").curves()
    for site, flat in [((0, 1), ()), ((1, 2), ((1, 2),))]:
        mesh = bm_start.copy()
        apply_rule(mesh, builtin_library()["S"], site)
        copies = sorted(set(mesh.vertex) - set(bm_start.vertex))
        assert [mesh.xyz(k) for k in copies] == [bm_start.xyz(k) for k in site]  # the rule's coincident copies
        fitted = fit_boundary(mesh, curves)
        xy = {fitted.xyz(k)[:2] for k in fitted.vertex if fitted.is_boundary_vertex(k)}
        assert len(xy) == sum(fitted.is_boundary_vertex(k) for k in fitted.vertex)  # no two coincide
        out, report = embed(fitted)
        assert report.flat_edges == flat and report.folded == len(flat) and report.repair_rounds == 0


def test_design_11_is_tangled_by_the_rules_and_untangled_by_the_embedding(bm_start):
    from topofind.engine.library import builtin_library
    from topofind.engine.runner import Runner
    from topofind.exploration.source import resolve_source
    from topofind.geometry.remap import fit_boundary

    mesh = bm_start.copy()
    Runner(builtin_library()).run(mesh, "I@(1,5)-I@(7,6)-I@(18,14)-I@(12,22)")
    fitted = fit_boundary(mesh, resolve_source(example="british-museum").curves())
    assert plan_folds(fitted)[0] > 0  # the paper-era positions
    embedded, report = embed(fitted)
    assert plan_folds(embedded)[0] == 0 and report.folded == 0
    _sound(_geometry(mesh))


def _b_points(mesh):
    """The 8 boundary B points of topology 0: the rectangle's vertices of valence 3 (not the
    Reading Room's)."""
    return [k for k in sorted(mesh.vertex) if mesh.is_boundary_vertex(k) and mesh.valence(k) == 3
            and np.hypot(*mesh.xyz(k)[:2]) > 30.0]


def _apply_I(mesh, b):
    """I at B point ``b``: its site is the edge to its interior neighbour at that moment."""
    from topofind.engine import apply_rule
    from topofind.engine.library import builtin_library

    inner = sorted(w for w in mesh.neighbours(b) if not mesh.is_boundary_edge(b, w))
    apply_rule(mesh, builtin_library()["I"], (b, inner[0]))


def _orders():
    every = list(itertools.permutations(range(8), 4))
    assert len(every) == 1680
    return every if DEV else every[::210]  # 8 spread over the set in CI, all 1,680 with the dev profile


@pytest.mark.parametrize("order", _orders())
def test_orders_of_I_at_the_boundary_B_points_relax_without_folds(bm_start, order):
    points = _b_points(bm_start)
    assert points == [1, 2, 4, 7, 12, 15, 17, 18]
    from topofind.errors import RewriteError, RuleRefused

    mesh = bm_start.copy()
    try:
        for i in order:
            _apply_I(mesh, points[i])
    except (RewriteError, RuleRefused):  # 48 of the 1,680 orders do not apply (a strip crosses itself)
        return
    _sound(_geometry(mesh))
