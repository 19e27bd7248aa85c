"""The paper's Table 1: the sequences of rules that give topologies 1-15 from topology 0.

Sites are half-edges of the built-in `topology_0` (corners 0, 3, 16, 19; 5-valent vertices 5, 6,
13, 14; opening 8, 9, 11, 10), chosen as the paper describes: corner rules at the four corner
quads, E/F on the top and bottom quads of the ring (topologies 9, 10), I at the ends of the four
side quads, G at the corners and H on the outer boundary of the side quads (its midpoints), J on
the outer strips or the ring. Brackets apply rules together before one propagation, as the
paper-era editing loop does; sites of later steps name keys of the mesh at that point (keys are
stable, and a merged vertex keeps the smallest key of its group).

Topologies 7 and 8 (D four times on topology 3, "with two different orientations") are not one
sequence but the valid subset of the 4^4 edge choices; see `d_choices_on_topology_3`.

Examples
--------
>>> [number for number, _ in TABLE_1][:4]
[1, 2, 3, 4]
"""

from __future__ import annotations

import itertools

from topofind.engine.apply import apply_batch
from topofind.engine.examples import topology_0
from topofind.engine.isomorphism import TopologySet
from topofind.engine.mesh import QuadMesh
from topofind.engine.rewrite import CompiledRule
from topofind.engine.runner import Runner
from topofind.errors import RuleRefused

__all__ = ["TABLE_1", "CORNER_SITES", "run_table_1", "d_choices_on_topology_3"]

# the corner quads' half-edges leaving each corner (counter-clockwise in its face)
CORNER_SITES = ((0, 1), (3, 7), (19, 18), (16, 12))
_corners = lambda rule: "[" + "+".join(f"{rule}@({u},{v})" for u, v in CORNER_SITES) + "]"  # noqa: E731
_OUTER_J = "J@(0,4)-J@(14,15)-J@(12,16)-J@(12,13)"  # the bottom, right, top and left outer strips

_G4 = _corners("G")
_H4 = "H@(1,2)-H@(7,15)-H@(18,17)-H@(12,4)"  # the middle edge of each side: poles at the midpoints
_J_G = "J@(0,20)-J@(3,28)-J@(19,30)-J@(16,38)"  # after G x 4: the strips G added at the corners
_J_H = "J@(1,40)-J@(2,42)-J@(18,70)-J@(17,72)"  # after H x 4: the strips H added beside its poles

TABLE_1: list[tuple[int, str]] = [
    (1, "[K@(9,8)+K@(10,11)]-J@(8,10)-J@(11,9)"),  # split the top and bottom radial strips first
    (2, _OUTER_J),
    (3, "J@(5,8)"),  # the ring around the opening
    (4, _corners("A")),
    (5, _corners("B")),
    (6, _corners("C")),
    (9, _OUTER_J + "-[E@(0,2)+E@(12,10)]"),  # E on the bottom and top quads of the 4-quad ring
    (10, _OUTER_J + "-[F@(0,2)+F@(14,12)]"),
    (11, "I@(1,5)-I@(7,6)-I@(18,14)-I@(12,22)"),  # b on the boundary, one by one
    (12, _G4),
    (13, f"{_G4}-{_J_G}"),
    (14, f"{_G4}-{_H4}"),
    (15, f"{_G4}-{_H4}-{_J_G}-{_J_H}"),
]


def run_table_1(library: dict[str, CompiledRule]) -> list[tuple[int, str, object]]:
    """Run every sequence of `TABLE_1` on a fresh topology 0; return (number, sequence, report)."""
    runner = Runner(library)
    return [(number, seq, runner.run(topology_0(), seq)) for number, seq in TABLE_1]


def d_choices_on_topology_3(library: dict[str, CompiledRule]):
    """Apply D to the four corner quads of topology 3 with every choice of edge (4^4 = 256).

    Returns ``(valid, distinct)``: the number of choices that propagate validly, and the distinct
    topologies among them (a `TopologySet`).
    """
    base = topology_0()
    Runner(library).run(base, "J@(5,8)")
    corner_faces = [base.halfedge[u][v] for u, v in CORNER_SITES]
    options = []
    for f in corner_faces:
        cycle = base.face[f]
        options.append([(cycle[i], cycle[(i + 1) % 4]) for i in range(4)])
    distinct = TopologySet()
    valid = 0
    d = library["D"]
    for choice in itertools.product(*options):
        m: QuadMesh = base.copy()
        try:
            apply_batch(m, [(d, site) for site in choice])
        except RuleRefused:
            continue
        valid += 1
        distinct.add(m)
    return valid, distinct
