"""Drawing of a self-organising map as in Figure 15 of Oval et al. (2018).

Layers, bottom to top:

1. the U-matrix, one pointy-top hexagon per unit, in greys (dark = large distance between
   neighbouring units' weights: a boundary between performance clusters);
2. the Voronoi cells of the designs' map positions, clipped to the map's bounding rectangle
   (`scipy.spatial.Voronoi` of the positions and their mirror images in the rectangle's four
   sides, which bounds every cell of an original point exactly by the rectangle);
3. per design, a small bar chart of ``X* = X / max X`` over the criteria (eq. 6), on a white
   card, with the design number above it.

Designs with identical positions (identical vectors) share a cell; their glyphs sit side by side.
Only matplotlib's object API and the Agg canvas are used (no pyplot, no global state).

Examples
--------
>>> from topofind.som import paper_table2, train_som
>>> data, labels, criteria = paper_table2()
>>> fig = draw_som(train_som(data, labels=labels, criteria=criteria, seed=0))
>>> fig.axes[0].get_title()
'Self-organising map (U-matrix) of 16 designs'
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .map import SelfOrganisingMap

__all__ = ["clipped_voronoi", "draw_som", "hexagon_vertices", "save_som", "spread_boxes"]

HEX_RADIUS = 1.0 / math.sqrt(3.0)  # circumradius of a unit of the hexagonal map

# Criterion colours (Okabe-Ito, colour-blind safe), cycled for more than 8 criteria.
PALETTE = ("#0072B2", "#E69F00", "#009E73", "#D55E00", "#56B4E9", "#CC79A7", "#F0E442", "#000000")


def hexagon_vertices(centres: np.ndarray, radius: float = HEX_RADIUS) -> np.ndarray:
    """Vertices ``(k, 6, 2)`` of pointy-top hexagons around ``centres (k, 2)``.

    Examples
    --------
    >>> hexagon_vertices(np.zeros((1, 2)))[0, 0].round(4).tolist()
    [0.5, 0.2887]
    """
    angles = np.radians(30.0 + 60.0 * np.arange(6))
    ring = radius * np.column_stack([np.cos(angles), np.sin(angles)])
    return np.asarray(centres, float)[:, None, :] + ring[None, :, :]


def clipped_voronoi(points: np.ndarray, box: tuple[float, float, float, float]) -> list[np.ndarray]:
    """Voronoi cells of ``points (k, 2)`` clipped to ``box = (xmin, ymin, xmax, ymax)``.

    The points are mirrored in the four sides of the box; the cells of the originals are then
    bounded, and exactly the clipped cells. Points must be distinct and strictly inside the box.

    Returns
    -------
    list of ndarray (v, 2)
        One convex polygon per point, counter-clockwise.

    Examples
    --------
    >>> cells = clipped_voronoi(np.array([[0.25, 0.5], [0.75, 0.5]]), (0, 0, 1, 1))
    >>> [c.min(axis=0).tolist() + c.max(axis=0).tolist() for c in cells]
    [[0.0, 0.0, 0.5, 1.0], [0.5, 0.0, 1.0, 1.0]]
    """
    from scipy.spatial import Voronoi

    p = np.asarray(points, float)
    x0, y0, x1, y1 = box
    mirrored = np.vstack([
        p,
        np.column_stack([2 * x0 - p[:, 0], p[:, 1]]),
        np.column_stack([2 * x1 - p[:, 0], p[:, 1]]),
        np.column_stack([p[:, 0], 2 * y0 - p[:, 1]]),
        np.column_stack([p[:, 0], 2 * y1 - p[:, 1]]),
    ])
    vor = Voronoi(mirrored)
    cells = []
    for k in range(len(p)):
        region = vor.regions[vor.point_region[k]]
        poly = vor.vertices[region]
        poly[:, 0] = np.clip(poly[:, 0], x0, x1)  # round-off only: the cell lies in the box
        poly[:, 1] = np.clip(poly[:, 1], y0, y1)
        centre = poly.mean(axis=0)
        order = np.argsort(np.arctan2(poly[:, 1] - centre[1], poly[:, 0] - centre[0]))
        cells.append(poly[order])
    return cells


def spread_boxes(centres: np.ndarray, size: tuple[float, float], box: tuple[float, float, float, float],
                 iterations: int = 300) -> np.ndarray:
    """Move axis-aligned boxes of ``size = (w, h)`` centred at ``centres (k, 2)`` apart until they
    no longer overlap (or ``iterations`` passes), keeping them inside ``box``.

    Each pass pushes every overlapping pair apart along its axis of least overlap (all pairs at
    once, half the overlap each); boxes barely move when there is room.

    Examples
    --------
    >>> c = spread_boxes(np.array([[1.0, 1.0], [1.1, 1.0]]), (0.5, 0.5), (0, 0, 3, 3))
    >>> bool(abs(c[1, 0] - c[0, 0]) >= 0.5 - 1e-9), c[:, 1].tolist()
    (True, [1.0, 1.0])
    """
    c = np.array(centres, float)
    w, h = size
    x0, y0, x1, y1 = box
    lo = np.array([x0 + w / 2, y0 + h / 2])
    hi = np.array([max(x1 - w / 2, x0 + w / 2), max(y1 - h / 2, y0 + h / 2)])
    k = len(c)
    if k < 2:
        return np.clip(c, lo, hi)
    i, j = np.triu_indices(k, 1)
    for _ in range(iterations):
        d = c[j] - c[i]
        ox = w - np.abs(d[:, 0])
        oy = h - np.abs(d[:, 1])
        hit = (ox > 1e-9) & (oy > 1e-9)
        if not hit.any():
            break
        along_x = ox <= oy * (w / h)
        push = np.zeros((hit.sum(), 2))
        hx, hy = hit & along_x, hit & ~along_x
        push[along_x[hit], 0] = (0.5 * ox * np.sign(d[:, 0]) + 1e-9 * (d[:, 0] == 0))[hx]
        push[~along_x[hit], 1] = (0.5 * oy * np.sign(d[:, 1]) + 1e-9 * (d[:, 1] == 0))[hy]
        move = np.zeros_like(c)
        np.add.at(move, j[hit], 0.5 * push)
        np.add.at(move, i[hit], -0.5 * push)
        c = np.clip(c + move, lo, hi)
    return c


def _map_box(som: SelfOrganisingMap) -> tuple[float, float, float, float]:
    xy = som.unit_xy.reshape(-1, 2)
    return (float(xy[:, 0].min() - 0.5), float(xy[:, 1].min() - HEX_RADIUS),
            float(xy[:, 0].max() + 0.5), float(xy[:, 1].max() + HEX_RADIUS))


def draw_som(som: SelfOrganisingMap, *, ax: Any = None, title: str | None = None,
             criteria: Sequence[str] | None = None, cmap: str = "Greys",
             glyph_size: float | None = None, colors: Sequence[str] | None = None,
             positions: str = "positions", voronoi: bool = True, colorbar: bool = True,
             figsize: tuple[float, float] | None = None) -> Any:
    """Draw the map as in the paper's Figure 15.

    Parameters
    ----------
    som : SelfOrganisingMap
        From `train_som`.
    ax : matplotlib Axes, optional
        Draw into it; by default a new `matplotlib.figure.Figure` with an Agg canvas.
    title : str, optional
        Axes title (default: "Self-organising map (U-matrix) of n designs"; "" for none).
    criteria : sequence of str, optional
        Legend names of the criteria (default ``som.criteria``), e.g. ``"C*"``.
    cmap : str
        Colormap of the U-matrix.
    glyph_size : float, optional
        Glyph width in map units (the units are 1 apart); default from the mean cell size.
    colors : sequence of str, optional
        One colour per criterion (default: Okabe-Ito palette).
    positions : {"positions", "bmu"}
        Place the designs at their continuous positions (default) or at their BMUs' centres.
    voronoi, colorbar : bool
        Draw the Voronoi cells / a U-matrix colour bar.
    figsize : (float, float), optional
        Figure size in inches (default from the map's aspect).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib import patheffects
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    if positions not in ("positions", "bmu"):
        raise ValueError(f"positions must be 'positions' or 'bmu', not {positions!r}")
    x0, y0, x1, y1 = _map_box(som)
    width, height = x1 - x0, y1 - y0
    if ax is None:
        if figsize is None:
            scale = 9.0 / max(width, height)
            figsize = (max(5.0, width * scale + (1.6 if colorbar else 0.4)), max(4.0, height * scale + 1.4))
        fig = Figure(figsize=figsize, layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
    else:
        fig = ax.figure

    # 1. U-matrix
    centres = som.unit_xy.reshape(-1, 2)
    u = som.umatrix.reshape(-1)
    norm = Normalize(vmin=float(u.min()), vmax=float(u.max()) if u.max() > u.min() else float(u.min()) + 1.0)
    hexes = PolyCollection(hexagon_vertices(centres), array=u, cmap=cmap, norm=norm,
                           edgecolors="white", linewidths=0.6, zorder=1)
    ax.add_collection(hexes)
    if colorbar:
        cb = fig.colorbar(hexes, ax=ax, shrink=0.6, pad=0.02)
        cb.set_label("U-matrix: mean distance to neighbours (z-scores)")

    # 2. Voronoi cells of the (distinct) design positions
    pos = som.positions if positions == "positions" else som.bmu_xy
    key = np.round(pos, 9)
    unique, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    sites = np.array([pos[inverse == k].mean(axis=0) for k in range(len(unique))])
    n_sites = len(sites)
    if glyph_size is None:
        glyph_size = float(np.clip(0.5 * math.sqrt(width * height / max(n_sites, 1)), 0.35, 1.2))
    if voronoi and n_sites >= 2:
        cells = clipped_voronoi(sites, (x0, y0, x1, y1))
        segs = [np.vstack([c, c[:1]]) for c in cells]
        ax.add_collection(LineCollection(segs, colors="#B2182B", linewidths=1.3, zorder=2))

    # 3. Glyphs: bars of X* per design, on cards moved apart where they would overlap, with a
    #    dot at the design's position and a leader line when its card had to move.
    xstar = som.normalised()
    d = xstar.shape[1]
    colors = list(colors) if colors is not None else [PALETTE[k % len(PALETTE)] for k in range(d)]
    names = list(criteria) if criteria is not None else list(som.criteria)
    bar_w = glyph_size / d
    bar_h = 0.55 * glyph_size
    pad = 0.06 * glyph_size
    label_h = 0.32 * glyph_size  # room for the design number above the card
    card_w, card_h = glyph_size + 2 * pad, bar_h + 2 * pad + label_h
    anchors = pos + np.array([0.0, label_h / 2])  # card + label centred on the position
    centres = spread_boxes(anchors, (card_w * 1.04, card_h * 1.04), (x0, y0, x1, y1))
    cards, bars, bar_colors = [], [], []
    for i in range(som.n_designs):
        cx, cy = centres[i]
        left, base = cx - glyph_size / 2, cy - card_h / 2 + pad
        cards.append([(left - pad, base - pad), (left + glyph_size + pad, base - pad),
                      (left + glyph_size + pad, base + bar_h + pad), (left - pad, base + bar_h + pad)])
        for c in range(d):
            h = max(xstar[i, c], 0.0) * bar_h
            bl = left + c * bar_w
            bars.append([(bl, base), (bl + 0.86 * bar_w, base), (bl + 0.86 * bar_w, base + h), (bl, base + h)])
            bar_colors.append(colors[c])
        ax.text(cx, base + bar_h + pad * 1.5, som.labels[i], ha="center", va="bottom",
                fontsize=10, fontweight="bold", color="black", zorder=6,
                path_effects=[patheffects.withStroke(linewidth=2.5, foreground="white")])
    moved = np.linalg.norm(centres - anchors, axis=1) > 0.05 * glyph_size
    if moved.any():
        leaders = [np.array([pos[i], [centres[i, 0], centres[i, 1] - card_h / 2]]) for i in np.flatnonzero(moved)]
        ax.add_collection(LineCollection(leaders, colors="#222222", linewidths=0.7, zorder=3))
    ax.scatter(pos[:, 0], pos[:, 1], s=9, c="#B2182B", edgecolors="white", linewidths=0.5, zorder=3)
    ax.add_collection(PolyCollection(cards, facecolors=(1, 1, 1, 0.85), edgecolors="#444444",
                                     linewidths=0.5, zorder=4))
    ax.add_collection(PolyCollection(bars, facecolors=bar_colors, edgecolors="none", zorder=5))

    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    if title is None:
        title = f"Self-organising map (U-matrix) of {som.n_designs} designs"
    if title:
        ax.set_title(title)
    handles = [Patch(facecolor=colors[c], label=f"{names[c]}*") for c in range(d)]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.01), ncol=min(d, 6),
              frameon=False, fontsize=9, title="X* = X / max X", title_fontsize=9)
    return fig


def save_som(som: SelfOrganisingMap, *paths: str | Path, dpi: int = 150, **options: Any) -> list[Path]:
    """Draw the map (`draw_som` options) and write it to each path; the format follows the
    suffix (``.png``, ``.svg``, ``.pdf``).

    Examples
    --------
    >>> import tempfile, os
    >>> from topofind.som import paper_table2, train_som
    >>> som = train_som(paper_table2()[0], seed=0)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = save_som(som, os.path.join(tmp, "som.png"), os.path.join(tmp, "som.svg"))
    ...     [p.suffix for p in out], all(p.stat().st_size > 1000 for p in out)
    (['.png', '.svg'], True)
    """
    fig = draw_som(som, **options)
    out = []
    for p in paths:
        p = Path(p)
        p.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(p, dpi=dpi, bbox_inches="tight")
        out.append(p)
    return out
