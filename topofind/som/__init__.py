"""Self-organising maps of the designs' performance (Oval et al. 2018, §5.3, Fig. 15).

`train_som` standardises the designs' metric vectors, trains a seeded hexagonal map (minisom)
and returns a `SelfOrganisingMap` (best-matching units, positions, U-matrix, quality);
`draw_som` draws it as in the paper's Figure 15 (U-matrix hexagons, Voronoi cells of the designs,
a bar glyph of ``X* = X / max X`` per design).

Examples
--------
>>> from topofind.som import paper_table2, train_som, draw_som
>>> data, labels, criteria = paper_table2()
>>> som = train_som(data, labels=labels, criteria=criteria, seed=0)
>>> fig = draw_som(som)
>>> len(fig.axes) >= 1
True
"""

from .draw import draw_som, save_som
from .map import (
    PAPER_CRITERIA,
    SelfOrganisingMap,
    map_shape,
    paper_table2,
    standardise,
    train_som,
    umatrix,
    unit_coordinates,
)

__all__ = [
    "PAPER_CRITERIA",
    "SelfOrganisingMap",
    "draw_som",
    "map_shape",
    "paper_table2",
    "save_som",
    "standardise",
    "train_som",
    "umatrix",
    "unit_coordinates",
]
