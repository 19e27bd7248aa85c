"""Topology metrics (topofind/metrics/topology.py) on small inline meshes: two_colourable against a
brute-force colouring of the strips, strips_to_delete against a brute-force search over strip
deletions, and the bound's k + 1."""

import itertools

import pytest

from topofind.engine import apply_rule
from topofind.engine.colouring import _delete_strips, strip_graph
from topofind.engine.examples import grid, topology_0
from topofind.engine.library import builtin_library
from topofind.engine.mesh import QuadMesh
from topofind.engine.strips import collect_strips
from topofind.metrics.topology import TOPOLOGY_METRICS, topology_metrics

LIB = builtin_library()

# a 2 x 1 grid of quads, written out: two strips across, one along, all two-colourable
TWO_QUADS = ({0: (0, 0), 1: (1, 0), 2: (2, 0), 3: (0, 1), 4: (1, 1), 5: (2, 1)},
             {0: [0, 1, 4, 3], 1: [1, 2, 5, 4]})
# three quads round a 3-valent vertex 0: three strips pairwise crossing, an odd cycle
TRIANGLE_OF_QUADS = ({0: (0, 0), 1: (1, 0), 2: (0.5, 0.9), 3: (-0.5, 0.9), 4: (-1, 0), 5: (-0.5, -0.9),
                      6: (0.5, -0.9)},
                     {0: [0, 6, 1, 2], 1: [0, 2, 3, 4], 2: [0, 4, 5, 6]})


def brute_colourable(mesh) -> bool:
    adj = strip_graph(mesh)
    return any(all(c[a] != c[b] for a in adj for b in adj[a]) for c in itertools.product((0, 1), repeat=len(adj)))


def brute_strips_to_delete(mesh, kmax):
    """The fewest strips whose deletion (keeping the boundaries, χ unchanged) leaves the mesh
    two-colourable, trying every set of up to kmax strips."""
    if brute_colourable(mesh):
        return 0
    strips = collect_strips(mesh)
    for k in range(1, kmax + 1):
        for subset in itertools.combinations(strips, k):
            rungs = [next(r for r in s.rungs if r[0] != r[1]) for s in subset]
            result = _delete_strips(mesh, rungs)
            if result is not None and result.euler() == mesh.euler() and brute_colourable(result):
                return k
    return kmax + 1


def edited(rule, site):
    m = grid(3, 2)
    apply_rule(m, LIB[rule], site)
    return m


MESHES = {
    "two quads": QuadMesh.from_vertices_and_faces(*TWO_QUADS),
    "three quads round a 3-valent vertex": QuadMesh.from_vertices_and_faces(*TRIANGLE_OF_QUADS),
    "topology 0": topology_0(),
    "a pole (G)": edited("G", (0, 1)),
    "C": edited("C", (5, 6)),
    "F": edited("F", (0, 1)),
}


@pytest.mark.parametrize("name", MESHES)
def test_the_metrics_agree_with_brute_force(name):
    mesh = MESHES[name]
    got = topology_metrics(mesh, TOPOLOGY_METRICS, strips_max=2)
    assert got["two_colourable"] == int(brute_colourable(mesh))
    assert got["strips_to_delete"] == brute_strips_to_delete(mesh, 2)


def test_the_inline_cases_are_what_they_say():
    assert topology_metrics(MESHES["two quads"], TOPOLOGY_METRICS) == {"two_colourable": 1, "strips_to_delete": 0}
    assert topology_metrics(MESHES["three quads round a 3-valent vertex"], ["two_colourable"]) == {"two_colourable": 0}
    assert topology_metrics(topology_0(), TOPOLOGY_METRICS) == {"two_colourable": 0, "strips_to_delete": 1}


def test_more_than_k_deletions_read_k_plus_one():
    mesh = MESHES["C"]  # three deletions needed
    assert topology_metrics(mesh, ["strips_to_delete"], strips_max=2) == {"strips_to_delete": 3}
    assert topology_metrics(mesh, ["strips_to_delete"], strips_max=1) == {"strips_to_delete": 2}
    assert topology_metrics(mesh, ["strips_to_delete"], strips_max=0) == {"strips_to_delete": 1}
    assert topology_metrics(mesh, ["strips_to_delete"], strips_max=3) == {"strips_to_delete": 3}
    assert brute_strips_to_delete(mesh, 3) == 3


def test_unknown_names_and_bounds_are_refused():
    with pytest.raises(ValueError, match="unknown topology metric.*colourable.*known: two_colourable, strips_to_delete"):
        topology_metrics(topology_0(), ["colourable"])
    with pytest.raises(ValueError, match="0 or more"):
        topology_metrics(topology_0(), ["strips_to_delete"], strips_max=-1)
