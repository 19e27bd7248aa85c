"""Built-in examples: the British Museum Great Court (Williams 2001).

>>> d = british_museum_domain()
>>> d.euler(), d.n_boundaries(), len(d.holes[0])
(0, 2, 360)
"""

from __future__ import annotations

import numpy as np

from topofind.geometry.domain import Domain

__all__ = ["british_museum_domain", "british_museum_surface", "british_museum_grid", "BM_A", "BM_B", "BM_C", "BM_D"]

BM_A = 22.245  # Reading Room radius
BM_B = 36.625  # half width east-west
BM_C = 46.025  # north edge
BM_D = 51.125  # south edge (y = -d)


def british_museum_domain(n_circle: int = 360, exact: bool = True) -> Domain:
    """The Great Court: rectangle x in [-b, b], y in [-d, c], minus the Reading Room circle.

    With ``exact`` (the default) the loops are the true rectangle (four segments) and the true
    circle (its polygon of ``n_circle`` vertices on it); without, they are the two polygons.

    >>> d = british_museum_domain()
    >>> import numpy as np
    >>> float(d.boundary_curves()[1].distance(np.array([[BM_A * np.cos(0.3), BM_A * np.sin(0.3)]]))[0]) < 1e-12
    True
    """
    corners = [[-BM_B, -BM_D], [BM_B, -BM_D], [BM_B, BM_C], [-BM_B, BM_C]]
    if exact:
        outer = [{"type": "line", "points": [corners[i], corners[(i + 1) % 4]]} for i in range(4)]
        hole = {"type": "circle", "center": [0.0, 0.0], "radius": BM_A}
        if n_circle != 360:
            hole["vertices"] = int(n_circle)
    else:
        t = 2 * np.pi * np.arange(n_circle) / n_circle
        outer, hole = corners, np.column_stack([BM_A * np.cos(t), BM_A * np.sin(t)]).tolist()
    return Domain.from_dict(
        {"name": "british-museum", "units": "m", "outer": outer, "holes": [hole]},
        source="british-museum",
    )


def british_museum_surface():
    """The Williams (2001) roof height field."""
    from topofind.geometry.surfaces import WilliamsSurface

    return WilliamsSurface()


def british_museum_grid(n_around: int, n_rings: int):
    """A plain quad grid of the Great Court, ``(vertices (n, 3), quads (m, 4))`` in plan.

    ``n_around`` vertices round the rectangle (its corners on samples, the sides sampled in
    proportion to their lengths), each joined radially to the Reading Room circle through
    ``n_rings`` rings; for tests and benchmarks of the downstream stages.

    >>> V, F = british_museum_grid(64, 8)
    >>> V.shape, F.shape
    ((512, 3), (448, 4))
    """
    sides = [2 * BM_B, BM_C + BM_D, 2 * BM_B, BM_C + BM_D]
    ns = [int(round(n_around * s / sum(sides))) for s in sides]
    ns[-1] = n_around - sum(ns[:-1])
    C = np.array([(-BM_B, -BM_D), (BM_B, -BM_D), (BM_B, BM_C), (-BM_B, BM_C)])
    out = np.vstack([C[i] + (np.arange(ns[i]) / ns[i])[:, None] * (C[(i + 1) % 4] - C[i]) for i in range(4)])
    th = np.arctan2(out[:, 1], out[:, 0])
    inner = BM_A * np.column_stack([np.cos(th), np.sin(th)])
    r = np.linspace(0, 1, n_rings)[:, None, None]
    P = (inner[None] * (1 - r) + out[None] * r).reshape(-1, 2)
    i, j = np.meshgrid(np.arange(n_around), np.arange(n_rings - 1))
    a = (j * n_around + i).ravel()
    b = (j * n_around + (i + 1) % n_around).ravel()
    return np.column_stack([P, np.zeros(len(P))]), np.column_stack([a, b, b + n_around, a + n_around])
