"""Built-in examples: the British Museum Great Court (Williams 2001).

>>> d = british_museum_domain()
>>> d.euler(), d.n_boundaries(), len(d.holes[0])
(0, 2, 360)
"""

from __future__ import annotations

import numpy as np

from .domain import Domain

__all__ = ["british_museum_domain", "british_museum_surface", "BM_A", "BM_B", "BM_C", "BM_D"]

BM_A = 22.245  # Reading Room radius
BM_B = 36.625  # half width east-west
BM_C = 46.025  # north edge
BM_D = 51.125  # south edge (y = -d)


def british_museum_domain(n_circle: int = 360) -> Domain:
    """The Great Court: rectangle x in [-b, b], y in [-d, c], minus the Reading Room circle."""
    outer = [[-BM_B, -BM_D], [BM_B, -BM_D], [BM_B, BM_C], [-BM_B, BM_C]]
    t = 2 * np.pi * np.arange(n_circle) / n_circle
    hole = np.column_stack([BM_A * np.cos(t), BM_A * np.sin(t)])
    return Domain.from_dict(
        {"name": "british-museum", "units": "m", "outer": outer, "holes": [hole.tolist()]},
        source="british-museum",
    )


def british_museum_surface():
    """The Williams (2001) roof height field."""
    from .surfaces import WilliamsSurface

    return WilliamsSurface()
