"""Topology metrics of a design's coarse quad mesh: strip two-colourability (Oval et al., CAD 2019).

* ``two_colourable``: 1 when the strips are two-colourable (no two strips of one colour cross, no
  strip crosses itself: continuous beam families), else 0. **Higher is better**: the tables rank
  1 first.
* ``strips_to_delete``: the fewest strip deletions (each keeping the boundaries) after which the
  mesh is two-colourable, from the projection of `topofind.engine.colouring`: 0 when it already
  is; when no set of up to ``k`` strips works, ``k + 1``, read "more than k" (a lower bound that
  still ranks after every count within the bound). Lower is better.

Both are computed on the coarse mesh the design's rules give, before densification: they cost
nothing next to the geometry.

Examples
--------
>>> from topofind.engine.mesh import QuadMesh
>>> grid = QuadMesh.from_vertices_and_faces(
...     {0: (0, 0), 1: (1, 0), 2: (2, 0), 3: (0, 1), 4: (1, 1), 5: (2, 1)},
...     {0: [0, 1, 4, 3], 1: [1, 2, 5, 4]})
>>> topology_metrics(grid, TOPOLOGY_METRICS)
{'two_colourable': 1, 'strips_to_delete': 0}
>>> from topofind.engine.examples import topology_0
>>> topology_metrics(topology_0(), TOPOLOGY_METRICS)  # an odd cycle of strips; deleting the ring mends it
{'two_colourable': 0, 'strips_to_delete': 1}
>>> topology_metrics(topology_0(), ["strips_to_delete"], strips_max=0)  # 0 + 1: more than 0
{'strips_to_delete': 1}
"""

from __future__ import annotations

from typing import Sequence

__all__ = ["TOPOLOGY_METRICS", "HIGHER_IS_BETTER", "STRIPS_MAX", "topology_metrics"]

#: The topology metrics a study may ask for (``[metrics] topology``), in the table's order.
TOPOLOGY_METRICS = ("two_colourable", "strips_to_delete")
#: The metrics ranked highest first (every other metric is minimised).
HIGHER_IS_BETTER = frozenset({"two_colourable"})
#: The default bound k of ``strips_to_delete`` (``[metrics] strips_to_delete_max``).
STRIPS_MAX = 2


def topology_metrics(mesh, names: Sequence[str], strips_max: int = STRIPS_MAX) -> dict[str, int]:
    """The named topology metrics of a coarse mesh, as integers.

    Parameters
    ----------
    mesh : QuadMesh
        The design's coarse mesh.
    names : sequence of str
        Among `TOPOLOGY_METRICS`.
    strips_max : int
        The bound k of ``strips_to_delete`` (0 or more): ``k + 1`` when more than k deletions are
        needed.

    Raises
    ------
    ValueError
        On an unknown name or a negative bound.
    """
    from topofind.engine.colouring import strips_to_delete, two_colourable

    unknown = [n for n in names if n not in TOPOLOGY_METRICS]
    if unknown:
        raise ValueError(f"unknown topology metric(s) {', '.join(unknown)} (known: {', '.join(TOPOLOGY_METRICS)})")
    if strips_max < 0:
        raise ValueError(f"strips_to_delete bound must be 0 or more, got {strips_max}")
    out: dict[str, int] = {}
    colourable = two_colourable(mesh)
    for name in names:
        if name == "two_colourable":
            out[name] = int(colourable)
        elif colourable:
            out[name] = 0
        else:
            n = strips_to_delete(mesh, kmax=strips_max) if strips_max > 0 else None
            out[name] = strips_max + 1 if n is None else n
    return out

