"""The gallery of a study's designs, as the paper's Figures 12 and 13 (``gallery.png``).

Figures use matplotlib's object API with the Agg canvas (no pyplot, no global state) and are
written atomically: a failed drawing never leaves a half-written file.
"""

from __future__ import annotations

import dataclasses
import math
import os
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from topofind.formats.atomic import atomic_write

from ..records import DesignRecord, Status
from .values import as_records

__all__ = ["draw_gallery", "new_figure", "save_png", "SINGULAR", "THRUST_STYLES"]

SINGULAR = "#D000D0"  # magenta, as the paper's singularities
# thrust-point markers, by the order of the conditions that have points: marker, face, edge, size
THRUST_STYLES = (("o", "none", "#0072B2", 34), ("s", "#E69F00", "#7a4f00", 12), ("^", "#009E73", "#00573f", 16),
                 ("D", "none", "#CC79A7", 14), ("v", "#56B4E9", "#1f5f80", 16))


def new_figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Any, path: Path, dpi: int) -> Path:
    """Render to a temporary file beside ``path``, then rename it over ``path``."""
    with atomic_write(path, "wb") as fh:
        # zlib level 3: for these line drawings both faster and smaller than PIL's default
        fig.savefig(fh, format="png", dpi=dpi, facecolor="white", pil_kwargs={"compress_level": 3})
    return path


def _xy(points: Any) -> np.ndarray:
    """Plan coordinates (k, 2) of a vertex list (x, y used; z ignored)."""
    try:
        a = np.asarray(points if points is not None else [], float)
    except (TypeError, ValueError):
        return np.zeros((0, 2))
    if a.ndim != 2 or a.shape[1] < 2:
        return np.zeros((0, 2))
    return a[:, :2]


def _indices(values: Any, n: int) -> np.ndarray:
    """Valid vertex indices of a list (out-of-range ones dropped)."""
    idx = np.asarray(values if values is not None else [], int).reshape(-1)
    return idx[(idx >= 0) & (idx < n)]


def _edge_array(edges: Any, n: int) -> np.ndarray:
    e = np.asarray(edges if edges is not None else [], int).reshape(-1, 2)
    return e[((e >= 0) & (e < n)).all(axis=1)]


def _lines(xy: np.ndarray, edges: Any) -> np.ndarray:
    """All the edges as one NaN-separated polyline ``(3 m, 2)``.

    matplotlib builds one Path per LineCollection item: ~8,000 two-point paths per pattern cost
    about 0.2 s to build and more to draw; one path with NaN breaks (Agg lifts the pen at a NaN)
    is built by numpy in a millisecond and drawn in one go.

    Examples
    --------
    >>> _lines(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]), [[0, 1], [1, 2], [2, 9]]).tolist()
    [[0.0, 0.0], [1.0, 0.0], [nan, nan], [1.0, 0.0], [1.0, 1.0], [nan, nan]]
    """
    seg = xy[_edge_array(edges, len(xy))]  # (m, 2, 2)
    gap = np.full((len(seg), 1, 2), np.nan)
    return np.concatenate([seg, gap], axis=1).reshape(-1, 2)


def _bbox(*arrays: np.ndarray) -> tuple[float, float, float, float] | None:
    pts = [a for a in arrays if len(a)]
    if not pts:
        return None
    p = np.vstack(pts)
    x0, y0 = p.min(axis=0)
    x1, y1 = p.max(axis=0)
    return float(x0), float(y0), float(x1), float(y1)


def _shorten(text: str, width: int, lines: int) -> str:
    """Wrap to ``lines`` lines of ``width`` characters, with an ellipsis when cut."""
    # rule sequences have no spaces: wrap breaks them at the width
    wrapped = textwrap.wrap(text, width, break_on_hyphens=False) or [text]
    if len(wrapped) > lines:
        wrapped = wrapped[:lines]
        wrapped[-1] = wrapped[-1][: width - 1] + "…"
    return "\n".join(wrapped)


def _design_geometry(record: DesignRecord) -> tuple[dict | None, dict | None]:
    coarse = record.coarse if isinstance(record.coarse, dict) else None
    pattern = record.pattern if isinstance(record.pattern, dict) else None
    return coarse, pattern


class _Layers:
    """The gallery's artists gathered across designs: one LineCollection per edge style and one
    scatter per marker style for the whole figure, however many designs (fast to draw)."""

    def __init__(self, thrust: Sequence[str] = ()) -> None:
        self.thrust = list(thrust)
        self.lines: dict[str, list[np.ndarray]] = {"coarse": [], "pattern": []}
        self.points: dict[str, list[np.ndarray]] = {k: [] for k in ("singular", "pole", "p_singular", *self.thrust)}

    def add_lines(self, kind: str, polyline: np.ndarray) -> None:
        if len(polyline):
            self.lines[kind].append(polyline)

    def add_points(self, kind: str, xy: np.ndarray) -> None:
        if len(xy):
            self.points[kind].append(xy)

    def draw(self, ax: Any) -> None:
        from matplotlib.collections import LineCollection

        styles = {"coarse": dict(colors="black", linewidths=0.9, zorder=2),
                  "pattern": dict(colors="#303030", linewidths=0.25, zorder=2)}
        for kind, style in styles.items():
            if self.lines[kind]:
                ax.add_collection(LineCollection([np.vstack(self.lines[kind])], capstyle="round", **style))
        marks = {
            "singular": dict(s=16, c=SINGULAR, linewidths=0, zorder=3),
            "pole": dict(s=60, c=SINGULAR, marker="o", edgecolors="white", linewidths=0.8, zorder=4),
            "p_singular": dict(s=9, c=SINGULAR, linewidths=0, zorder=3),
        }
        for i, name in enumerate(self.thrust):
            marker, face, edge, size = THRUST_STYLES[i % len(THRUST_STYLES)]
            marks[name] = dict(s=size, marker=marker, facecolors=face, edgecolors=edge, linewidths=0.9, zorder=4 + i)
        for kind, style in marks.items():
            if self.points[kind]:
                ax.scatter(*np.vstack(self.points[kind]).T, **style)


def _message(ax: Any, rect: tuple[float, float, float, float], title: str, reason: str = "",
             frame: bool = True) -> None:
    """A framed panel (inches on the gallery's axes) saying ``title`` in red and the wrapped
    ``reason``."""
    from matplotlib.patches import Rectangle

    x, y, w, h = rect
    if frame:
        ax.add_patch(Rectangle((x, y), w, h, facecolor="#fafafa", edgecolor="#cccccc", linewidth=0.8, zorder=1))
    if title:
        ax.text(x + w / 2, y + 0.62 * h, title, ha="center", va="center", fontsize=13, fontweight="bold",
                color="#B2182B", parse_math=False, zorder=6)
    if reason:
        width = max(12, int(w * 72 / (6.5 * 0.58)))  # characters per line at 6.5 pt
        ax.text(x + w / 2, y + (0.5 if title else 0.55) * h, _shorten(reason, width, 8), ha="center", va="top",
                fontsize=6.5, color="#333333", parse_math=False, linespacing=1.25, zorder=6)


@dataclass(frozen=True)
class _Grid:
    """The gallery's layout in inches: ``columns`` cells of two panels (``pw`` x ``ph``) with a
    head for the label and sequence, the figure ``W`` x ``H``."""

    columns: int
    pw: float
    ph: float
    top: float
    W: float
    H: float
    gap: float = 0.12  # between the two panels of a design
    head: float = 0.72  # label and sequence above the panels

    @property
    def cw(self) -> float:  # cell width, with room between designs
        return 2 * self.pw + self.gap + 0.45

    @property
    def ch(self) -> float:
        return self.ph + self.head + 0.25

    @classmethod
    def of(cls, plans, columns: int, titled: bool) -> "_Grid":
        n = len(plans)
        columns = max(1, min(int(columns), max(n, 1)))
        rows = max(1, math.ceil(n / columns))
        # One panel aspect for the whole grid (the designs of a study share their domain): the
        # median height / width of the designs' plan boxes.
        aspects = [(b[3] - b[1]) / (b[2] - b[0]) for cp in plans
                   if (b := _bbox(*cp)) and b[2] > b[0] and b[3] > b[1]]
        aspect = float(np.clip(np.median(aspects), 0.4, 2.0)) if aspects else 1.0
        pw = 2.2  # panel width [in]
        g = cls(columns, pw, pw * aspect, 0.55 if titled else 0.15, 0.0, 0.0)
        bottom = 0.45  # legend
        return dataclasses.replace(g, W=columns * g.cw + 0.2, H=rows * g.ch + g.top + bottom)


def _draw_design(ax: Any, layers: "_Layers", grid: _Grid, k: int, r: DesignRecord, drawings, plan) -> None:
    """Design ``k``'s cell: label, sequence, its two panels (or why they are missing)."""
    (coarse, pattern), (cxy, pxy) = drawings, plan
    pw, ph, gap = grid.pw, grid.ph, grid.gap
    row, col = divmod(k, grid.columns)
    left = 0.1 + col * grid.cw + 0.2
    cell_top = grid.H - grid.top - row * grid.ch
    bottom_y = cell_top - grid.head - ph
    cx = left + pw + gap / 2
    seq_width = int(grid.cw * 72 / (6.0 * 0.62))  # characters per line at 6 pt, monospace
    ax.text(cx, cell_top - 0.2, r.design, ha="center", va="center", fontsize=17, fontweight="bold", parse_math=False)
    sequence = r.sequence or "(start topology)"
    if r.family:  # a family's member says whose: its name is the family's plus a number
        sequence = f"family {r.family}: {sequence}"
    ax.text(cx, cell_top - 0.42, _shorten(sequence, seq_width, 2), ha="center", va="top",
            fontsize=6, color="#444444", family="monospace", parse_math=False)
    if r.status is Status.PARTIAL:
        ax.text(cx, bottom_y - 0.04, _shorten(r.status_text, seq_width, 1), ha="center",
                va="top", fontsize=6, color="#B35806", parse_math=False)
    failed = r.status is Status.FAILED
    if failed and (coarse is None or not len(cxy)):
        # nothing to draw: one panel across the cell says why
        _message(ax, (left, bottom_y, 2 * pw + gap, ph), "failed", r.message)
        return
    # both panels at one scale: the design's plan box fitted into a panel, centred
    box = _bbox(cxy, pxy) or (0.0, 0.0, 1.0, 1.0)
    scale = min(pw / max(box[2] - box[0], 1e-9), ph / max(box[3] - box[1], 1e-9)) / 1.06
    centre = np.array([(box[0] + box[2]) / 2, (box[1] + box[3]) / 2])
    for kind, geo, xy, panel_left in (("coarse", coarse, cxy, left), ("pattern", pattern, pxy, left + pw + gap)):
        rect = (panel_left, bottom_y, pw, ph)
        if failed and kind == "pattern":
            _message(ax, rect, "failed", r.message)
            continue
        if geo is None or not len(xy):
            _message(ax, rect, "", f"no {'coarse mesh' if kind == 'coarse' else 'pattern'}")
            continue
        p = (xy - centre) * scale + np.array([panel_left + pw / 2, bottom_y + ph / 2])
        layers.add_lines(kind, _lines(p, geo.get("edges")))
        if kind == "coarse":
            layers.add_points("singular", p[_indices(geo.get("singular"), len(p))])
            layers.add_points("pole", p[_indices(geo.get("poles"), len(p))])
        else:
            layers.add_points("p_singular", p[_indices(geo.get("singular"), len(p))])
            thrust = geo.get("thrust_points") or {}
            for name in layers.thrust:
                layers.add_points(name, p[_indices(thrust.get(name), len(p))])


def _legend(fig: Any, thrust_names: Sequence[str], H: float) -> None:
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color="black", lw=0.9, label="coarse mesh"),
        Line2D([], [], color="#303030", lw=0.4, label="pattern"),
        Line2D([], [], ls="", marker="o", ms=4, mfc=SINGULAR, mec=SINGULAR, label="singular vertex"),
        Line2D([], [], ls="", marker="o", ms=7.5, mfc=SINGULAR, mec="white", label="pole"),
    ]
    for i, name in enumerate(thrust_names):
        marker, face, edge, size = THRUST_STYLES[i % len(THRUST_STYLES)]
        handles.append(Line2D([], [], ls="", marker=marker, ms=size ** 0.5, mfc=face, mec=edge,
                              label=f"thrust point {name}"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False, fontsize=8,
               bbox_to_anchor=(0.5, 0.05 / H))


def draw_gallery(records: Sequence[DesignRecord], path: str | os.PathLike, columns: int = 4, *,
                 title: str | None = None, dpi: int = 150) -> Path:
    """Draw all designs in a grid, as the paper's Figures 12 and 13, and write a PNG.

    Per design two plan-view panels side by side, at the same scale: the coarse mesh (black
    edges, singular vertices as magenta dots, poles as larger magenta markers) and the pattern
    (thin edges, singular vertices magenta, the thrust points of M2 and M3 when present); above
    them the design's label, large, and its rule sequence in small type (after ``family NAME:``
    for a family's member). A failed design shows
    "failed" and the reason (beside its coarse mesh when it has one); a partial one says which
    condition failed under its panels.

    All designs share one axes measured in inches, each design scaled into its cell, so that the
    edges of every design go into one LineCollection per style: 16 patterns of ~8,000 edges
    draw in about a second and a half, most of it the PNG encoding.

    Parameters
    ----------
    records : sequence of DesignRecord
        The design records (with their ``coarse`` and ``pattern`` drawings).
    path : path-like
        The PNG file (rendered to a temporary file beside it, then renamed).
    columns : int
        Designs per row.
    title : str, optional
        A figure title.
    dpi : int
        Resolution.

    Returns
    -------
    Path
    """
    path = Path(path)
    records = as_records(records)
    geometry = [_design_geometry(r) for r in records]
    plans = [(_xy((c or {}).get("vertices")), _xy((p or {}).get("vertices"))) for c, p in geometry]
    grid = _Grid.of(plans, columns, bool(title))
    fig = new_figure(grid.W, grid.H)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, grid.W)
    ax.set_ylim(0, grid.H)
    ax.set_axis_off()
    if title:
        ax.text(grid.W / 2, grid.H - 0.3, title, ha="center", va="center", fontsize=15, fontweight="bold",
                parse_math=False)
    thrust_names = list(dict.fromkeys(name for r in records for name in
                                      ((r.pattern or {}).get("thrust_points") or {})))
    layers = _Layers(thrust_names)
    for k, (r, drawings, plan) in enumerate(zip(records, geometry, plans)):
        _draw_design(ax, layers, grid, k, r, drawings, plan)
    layers.draw(ax)
    _legend(fig, thrust_names, grid.H)
    return save_png(fig, path, dpi)


