"""Two-colourings (engine/colouring.py) against brute force, and the projection on topology 0
(expected classes: compas_singular's projection_4(kmax=2) as recorded in strip-grammar.md §5)."""

import itertools
import random

import pytest

from topofind.engine import apply_rule
from topofind.engine.colouring import (
    polyedge_two_colouring,
    strip_graph,
    strip_two_colouring,
    strips_to_delete,
    two_colour_projection,
    two_colourable,
    vertex_two_colouring,
)
from topofind.engine.examples import annulus, grid, topology_0
from topofind.engine.library import builtin_library
from topofind.engine.strips import collect_strips

LIB = builtin_library()


def brute_force_strips(mesh):
    adj = strip_graph(mesh)
    n = len(adj)
    for colours in itertools.product((0, 1), repeat=n):
        if all(colours[a] != colours[b] for a in adj for b in adj[a]):
            return True
    return False


def small_meshes():
    out = [grid(1, 1), grid(2, 3), grid(3, 3), annulus(4, 1), annulus(5, 2), topology_0()]
    rng = random.Random(4)
    names = sorted(n for n in LIB if n not in ("S", "Open", "Handle"))
    for _ in range(25):
        m = grid(rng.randint(1, 3), rng.randint(1, 3))
        for _ in range(2):
            rule = LIB[rng.choice(names)]
            sites = [x.site for x in rule.matches(m)]
            if sites:
                try:
                    apply_rule(m, rule, rng.choice(sites))
                except Exception:
                    pass
        if len(collect_strips(m)) <= 14:
            out.append(m)
    return out


@pytest.mark.parametrize("mesh", small_meshes())
def test_strip_colouring_agrees_with_brute_force(mesh):
    colouring = strip_two_colouring(mesh)
    assert (colouring is not None) == brute_force_strips(mesh)
    if colouring is not None:
        adj = strip_graph(mesh)
        assert all(colouring[a] != colouring[b] for a in adj for b in adj[a])


@pytest.mark.parametrize("mesh", small_meshes()[:12])
def test_vertex_colouring_agrees_with_brute_force(mesh):
    keys = sorted(mesh.vertex)
    edges = mesh.edges()
    brute = any(
        all(c[keys.index(u)] != c[keys.index(v)] for u, v in edges)
        for c in itertools.product((0, 1), repeat=len(keys))
    ) if len(keys) <= 16 else None
    got = vertex_two_colouring(mesh)
    if brute is not None:
        assert (got is not None) == brute
    if got is not None:
        assert all(got[u] != got[v] for u, v in edges)


def test_topology_0():
    t = topology_0()
    assert not two_colourable(t)  # the authors: an odd 5-cycle
    assert vertex_two_colouring(t) is not None
    chains, colouring = polyedge_two_colouring(t)  # the authors' code raises StopIteration here
    assert len(chains) == 21 and colouring is not None
    assert two_colourable(grid(4, 4)) and strips_to_delete(grid(4, 4)) == 0
    assert strips_to_delete(t) == 1


def test_a_self_crossing_strip_is_never_two_colourable():
    from topofind.engine.addition import add_strip

    m = grid(4, 4)
    add_strip(m, [10, 11, 12, 13, 8, 7, 12, 17, 22])
    assert strip_two_colouring(m) is None


def test_projection_on_topology_0():
    found = two_colour_projection(topology_0(), kmax=2)
    counts = sorted((p.mesh.number_of_vertices(), p.mesh.number_of_edges(), p.mesh.number_of_faces()) for p in found)
    # ring; two opposite sides; a radial and the side opposite it; two opposite radials
    assert counts == [(12, 18, 6), (13, 20, 7), (16, 24, 8), (20, 32, 12)]
    assert all(two_colourable(p.mesh) and p.mesh.euler() == 0 for p in found)
