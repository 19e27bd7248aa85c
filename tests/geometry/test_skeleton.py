"""The skeleton's phases one by one (topofind.geometry.skeleton), each on a small inline domain:
classify -> trace_branches -> prune -> guard_flips -> graft -> guard_boundary -> close."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from topofind.geometry import skeleton as sk_mod
from topofind.geometry.domain import Domain, load_domain
from topofind.geometry.sampling import sample_domain
from topofind.geometry.skeleton import (
    DecompositionError,
    build_skeleton,
    classify,
    close,
    graft,
    guard_boundary,
    guard_flips,
    prune,
    trace_branches,
)
from topofind.geometry.triangulation import triangulate

DATA = Path(__file__).parents[1] / "data" / "domains"
RECT = {"outer": [[0, 0], [6, 0], [6, 3], [0, 3]]}  # medial axis: one S-S branch, four S-C spokes


def ring(r: float, n: int, clockwise: bool = False) -> list:
    s = -1 if clockwise else 1
    return [[r * math.cos(s * 2 * math.pi * i / n), r * math.sin(s * 2 * math.pi * i / n)] for i in range(n)]


ANNULUS = {"outer": ring(10, 48), "holes": [ring(6, 32, clockwise=True)]}  # medial axis: one loop, no S


def tri_of(data: dict, spacing: float):
    d = Domain.from_dict(data)
    return triangulate(d, sample_domain(d, spacing))


def graph_of(data: dict, spacing: float):
    return classify(tri_of(data, spacing))


def pruned(data: dict, spacing: float):
    g = graph_of(data, spacing)
    return prune(g, trace_branches(g, g.degree != 2))


# ---------------------------------------------------------------------- 1. classify


def test_classify_clusters_and_exits_of_a_rectangle():
    g = graph_of(RECT, 0.5)
    assert len(g.comp) == len(g.tr.tri) and g.comp.max() == g.n_clusters - 1
    # two S nodes (the ends of the S-S branch), four C corners, the rest chain clusters
    assert np.bincount(g.degree).tolist()[1:] == [4, g.n_clusters - 6, 2]
    # exits pair up: the twin runs back between the same clusters
    h = np.arange(len(g.ex_t))
    assert (g.twin[g.twin] == h).all() and (g.src[g.twin] == g.dst).all()
    assert (g.comp[g.ex_t] == g.src).all() and (g.comp[g.ex_n] == g.dst).all() and (g.src != g.dst).all()
    assert (g.degree == np.bincount(g.src, minlength=g.n_clusters)).all()


def test_classify_merges_co_circular_triangles_into_one_node():
    # the square's four corners' bisectors meet in one point: one node of degree 4, whatever
    # diagonal Qhull chose for the co-circular samples around it
    g = graph_of({"outer": [[0, 0], [5, 0], [5, 5], [0, 5]]}, 0.5)
    assert (g.degree >= 3).sum() == 1 and g.degree.max() == 4
    np.testing.assert_allclose(g.centre[np.argmax(g.degree)], [2.5, 2.5], atol=1e-9)


def test_classify_refuses_an_empty_triangulation():
    tr = tri_of(RECT, 0.5)
    empty = replace(tr, tri=np.zeros((0, 3), np.int64), nbr=np.zeros((0, 3), np.int64))
    with pytest.raises(DecompositionError, match="empty"):
        classify(empty)


# ---------------------------------------------------------------------- 2. branches


def test_trace_branches_walks_chains_between_nodes():
    g = graph_of(RECT, 0.5)
    branches = trace_branches(g, g.degree != 2)
    assert sorted(b.kind for b in branches) == ["S-C"] * 4 + ["S-S"]
    for b in branches:
        assert (g.dst[b.exits[:-1]] == g.src[b.exits[1:]]).all()  # consecutive exits
        assert g.src[b.exits[0]] == b.start and g.dst[b.exits[-1]] == b.end
        np.testing.assert_allclose(b.polyline[0], g.centre[b.start])
        assert not b.kept
    # every exit is on one branch, in one direction or the other
    on = np.concatenate([b.exits for b in branches])
    assert sorted(np.concatenate([on, g.twin[on]]).tolist()) == list(range(len(g.ex_t)))


def test_trace_branches_finds_a_loop_without_nodes():
    g = graph_of(ANNULUS, 1.0)
    assert (g.degree == 2).all()
    [b] = trace_branches(g, g.degree != 2)
    assert b.kind == "loop" and abs(abs(b.turning) - 2 * math.pi) < 1e-6


# ---------------------------------------------------------------------- 3. prune


def test_prune_keeps_the_s_s_branch_only():
    growth = pruned(RECT, 0.5)
    assert [b.kind for b in growth.branches if b.kept] == ["S-S"]
    [ss] = [b for b in growth.branches if b.kept]
    kept = np.flatnonzero(growth.kept_exit)
    assert sorted(kept.tolist()) == sorted(np.concatenate([ss.exits, growth.graph.twin[ss.exits]]).tolist())


def test_prune_keeps_a_loop_in_a_component_without_s():
    growth = pruned(ANNULUS, 1.0)
    assert [b.kind for b in growth.branches if b.kept] == ["loop"] and growth.kept_exit.all()


# ---------------------------------------------------------------------- 4. flip guard


def test_guard_flips_puts_rungs_on_a_loop():
    growth = guard_flips(pruned(ANNULUS, 1.0))
    # one rung per quarter turn (at least three), each a chain cluster with its exit out
    assert len(growth.rungs) == 4 and set(growth.reason.values()) == {"flip"}
    g = growth.graph
    assert all(g.degree[c] == 2 and g.src[h] == c for c, h in growth.rungs.items())


def test_guard_flips_leaves_a_straight_branch_alone():
    growth = guard_flips(pruned(RECT, 0.5))
    assert growth.rungs == {} and growth.notes == []


def test_guard_flips_makes_a_lens_on_an_s_less_branch():
    t = [2 * math.pi * i / 60 for i in range(60)]
    d = Domain.from_dict({"outer": [[10 * math.cos(a), 5 * math.sin(a)] for a in t]})
    g = classify(triangulate(d, sample_domain(d, 3.0 * d.default_spacing())))
    growth = prune(g, trace_branches(g, g.degree != 2))
    assert [b.kind for b in growth.branches if b.kept] == ["C-C"]
    n_kept = int(growth.kept_exit.sum())
    guard_flips(growth)
    assert sorted(growth.reason.values()) == ["lens", "lens"]
    assert growth.notes == ["S-less medial branch: lens of 4 quads"]
    assert 0 < growth.kept_exit.sum() < n_kept  # kept between the two rungs only


# ---------------------------------------------------------------------- 5. graft


def test_graft_links_s_nodes_to_b_points_and_finds_c_points():
    growth = graft(guard_flips(pruned(RECT, 0.5)))
    smp = growth.graph.tr.samples
    assert len(growth.s_nodes) == 2 and all(len(growth.grafts[c]) == 3 for c in growth.s_nodes)
    # the C points are the rectangle's corners
    assert sorted(map(tuple, smp.xy[growth.c_points].tolist())) == [(0, 0), (0, 3), (6, 0), (6, 3)]
    assert all(growth.splits[v] == {"C"} for v in growth.c_points)
    assert all("B" in growth.splits[v] for v in growth.b_points) and len(growth.b_points) == 6
    # grafts name positions on the node's polygon
    for c, gl in growth.grafts.items():
        verts, _ = growth.polygons[c]
        assert all(verts[j] == v for j, v in gl)


def test_graft_gives_a_disc_its_tripod():
    d = load_domain(DATA / "disc.json")
    g = classify(triangulate(d, sample_domain(d)))
    growth = graft(guard_flips(prune(g, trace_branches(g, g.degree != 2))))
    assert g.n_clusters == 1 and growth.disc_node == 0
    assert len(growth.grafts[0]) == 3 and len(growth.disc_grafts) == 3
    assert growth.notes == ["disc: medial axis is one point; tripod of 3 quads"]


def test_graft_grafts_each_rung_to_the_ends_of_its_exit_edge():
    growth = graft(guard_flips(pruned(ANNULUS, 1.0)))
    g = growth.graph
    for c, h in growth.rungs.items():
        (_, a), (_, b) = growth.grafts[c]
        t, k = int(g.ex_t[h]), int(g.ex_k[h])
        assert {a, b} == {int(g.tr.tri[t, (k + 1) % 3]), int(g.tr.tri[t, (k + 2) % 3])}


# ---------------------------------------------------------------------- 6. boundary guards


def test_guard_boundary_splits_a_snapped_point_with_a_corner_rung():
    growth = graft(guard_flips(pruned({"outer": [[0, 0], [10, 0], [10, 5], [0, 5]], "points": [[4, 0.05]]}, 0.5)))
    smp = growth.graph.tr.samples
    [v] = np.flatnonzero(smp.forced).tolist()
    assert v not in growth.splits
    guard_boundary(growth)
    assert "forced" in growth.splits[v] and list(growth.reason.values()) == ["corner"]
    np.testing.assert_allclose(smp.xy[v], [4, 0])


def test_collapsed_boundary_guard_restores_three_splits():
    growth = graft(guard_flips(pruned(RECT, 0.5)))
    growth.splits.clear()  # as if no node had reached the loop
    sk_mod._guard_collapsed(growth)
    assert len(growth.splits) >= 3 and set(growth.reason.values()) == {"boundary"}
    assert growth.notes == ["collapsed-boundary guard on loop 0"]


@pytest.mark.parametrize("sp, want", [([], [0, 4, 8]), ([0], [4, 8]), ([0, 3], [7]), ([0, 9], [4])])
def test_wanted_splits_fill_the_longest_gap(sp, want):
    assert sk_mod._wanted_splits(sp, 12) == want


# ---------------------------------------------------------------------- 7. close


def ends(sk) -> list:
    return [(b.start, b.end, b.kind) for b in sk.graph_branches]


def test_close_gives_the_skeleton_of_build_skeleton():
    tr = tri_of(RECT, 0.5)
    g = classify(tr)
    sk = close(guard_boundary(graft(guard_flips(prune(g, trace_branches(g, g.degree != 2))))))
    ref = build_skeleton(tr)
    assert ends(sk) == ends(ref)
    assert sk.splits == ref.splits and sk.grafts == ref.grafts and sk.c_points == ref.c_points
    assert all(b.kept for b in sk.graph_branches)


def test_close_cuts_branches_at_rungs():
    sk = close(guard_boundary(graft(guard_flips(pruned(ANNULUS, 1.0)))))
    # the loop, cut at its four rungs, is four rung-to-rung branches
    assert sorted(b.kind for b in sk.graph_branches) == ["R-R"] * 4
    assert {c for b in sk.graph_branches for c in (b.start, b.end)} == set(sk.rungs)
