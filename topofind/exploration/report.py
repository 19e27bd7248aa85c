"""The outputs of a finished study: table, gallery, map and HTML page (paper §5, Figs. 12-15).

Everything here is a pure function of the design records (plain JSON-able dicts, one per design,
in study order) and the study summary; nothing runs a design. `write_report` writes, in order:

* ``table.csv``: one row per design, every metric at full precision, the status and, per support
  condition, the CHS diameter and the governing constraint (`write_table_csv`);
* ``table.md``: the shape of the paper's Table 2, ``value (rank)`` per metric, then mean and
  standard deviation (`table_markdown`);
* ``gallery.png``: every design's coarse mesh and pattern side by side, as Figures 12-13
  (`draw_gallery`);
* ``som.png``: the self-organising map of Figure 15 (`draw_study_som`);
* ``report.html``: one self-contained page with all of the above (`write_report_html`).

Ranks: 1 is the lowest value (the best: every metric is to be minimised); equal values share the
smaller rank ("min" ranking); missing values (failed design or condition) are shown as "–" and not
ranked. The paper's own ties (e.g. C = 0.016 for designs 3, 7 and 8, ranked 16, 15, 14) were
broken on unrounded values; ours are ranked on the values as stored.

Standard deviation: the *sample* one (``ddof=1``). The paper's Table 2 rows ``mean`` and
``st. dev.`` settle it: from its own sixteen rows, the sample std gives 0.004, 0.054, 0.07, 95, 191,
194 and the population std 0.004, 0.052, 0.07, 92, 185, 188; the paper prints 0.004, 0.053, 0.07,
95, 191, 194 (its S presumably from unrounded values): the masses match the sample std exactly.

Files are written atomically (`topofind.formats.atomic`): a failed report never leaves a half-written
file. Figures use matplotlib's object API with the Agg canvas (no pyplot, no global state).

Examples
--------
>>> recs = [{"design": "0", "status": "ok", "C": 0.012, "M1": 714.0},
...         {"design": "1", "status": "failed: no mesh", "C": None, "M1": None}]
>>> print(table_markdown(recs, ["C", "M1"]).splitlines()[2])
| 0 | 0.012 (1) | 714 (1) |
"""

from __future__ import annotations

import base64
import csv
import html
import json
import math
import os
import re
import tempfile
import textwrap
from pathlib import Path
from typing import Any, Sequence
from urllib.parse import quote

import numpy as np

from topofind.formats.atomic import atomic_write, write_text_atomic

from .fidelity import REFERENCES, finite_number as _number, fidelity, fidelity_rows, reference_table

__all__ = [
    "column_stats",
    "complete_designs",
    "draw_gallery",
    "draw_study_som",
    "format_value",
    "rank_values",
    "table_markdown",
    "write_report",
    "write_report_html",
    "write_table_csv",
    "write_table_md",
]

MISSING = "–"  # en dash, as in the paper's tables

#: Number formats of the known metrics; a mass "M<k>" is in integer tonnes, others 4 significant.
FORMATS = {"C": ".3f", "S": ".3f", "L": ".2f", "L_relative": ".2f"}
DEFAULT_UNITS = {"C": "-", "S": "-", "L": "m", "L_relative": "-"}

#: Per-condition columns of the CSV (keys of a record's ``conditions[name]``).
CONDITION_FIELDS = ("D", "governing", "deflection", "utilisation", "buckling_factor", "status")

SINGULAR = "#D000D0"  # magenta, as the paper's singularities
# thrust-point markers, by the order of the conditions that have points: marker, face, edge, size
THRUST_STYLES = (("o", "none", "#0072B2", 34), ("s", "#E69F00", "#7a4f00", 12), ("^", "#009E73", "#00573f", 16),
                 ("D", "none", "#CC79A7", 14), ("v", "#56B4E9", "#1f5f80", 16))

_MASS = re.compile(r"^M\d+$")


# ------------------------------------------------------------------------------- values, ranks


def _spec(metric: str) -> str:
    return ".0f" if _MASS.match(metric) else FORMATS.get(metric, ".4g")


def format_value(value: Any, metric: str) -> str:
    """A metric value as printed in the tables ("–" when missing).

    Examples
    --------
    >>> format_value(0.01234, "C"), format_value(714.4, "M1"), format_value(0.271, "L"), format_value(None, "S")
    ('0.012', '714', '0.27', '–')
    """
    x = _number(value)
    return MISSING if x is None else format(x, _spec(metric))


def rank_values(values: Sequence[Any]) -> list[int | None]:
    """Ranks, 1 = lowest; equal values share the smaller rank; missing values get None.

    Examples
    --------
    >>> rank_values([3.0, 1.0, None, 3.0, 2.0])
    [3, 1, None, 3, 2]
    """
    xs = [_number(v) for v in values]
    present = np.sort([x for x in xs if x is not None])
    # the rank of x is 1 + how many values are strictly lower: ties share the smaller rank
    return [None if x is None else int(np.searchsorted(present, x, side="left")) + 1 for x in xs]


def column_stats(values: Sequence[Any]) -> tuple[float | None, float | None]:
    """Mean and *sample* standard deviation (``ddof=1``, as the paper) of the present values.

    The std is None with fewer than two values, both are None with none.

    Examples
    --------
    >>> column_stats([1.0, 2.0, None, 6.0])
    (3.0, 2.6457513110645907)
    """
    xs = np.array([x for v in values if (x := _number(v)) is not None], float)
    if len(xs) == 0:
        return None, None
    return float(xs.mean()), (float(xs.std(ddof=1)) if len(xs) >= 2 else None)


def _reason(status: str) -> str:
    """The reason of a "failed: ..." / "partial: ..." status."""
    head, _, tail = str(status).partition(":")
    return tail.strip() if tail else head.strip()


def _is_failed(record: dict) -> bool:
    return str(record.get("status", "")).startswith("failed")


# ---------------------------------------------------------------------------------------- CSV


def _condition_names(records: Sequence[dict], metrics: Sequence[str]) -> list[str]:
    """Conditions present in any record: those among the metrics first, in the metrics' order."""
    seen: dict[str, None] = {}
    for r in records:
        for name in (r.get("conditions") or {}):
            seen.setdefault(str(name))
    return [m for m in metrics if m in seen] + [c for c in seen if c not in metrics]


def _cell(value: Any) -> str:
    """CSV cell: numbers at full precision (shortest repr), missing values empty."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (int, float, np.integer, np.floating)):
        return repr(float(value)) if isinstance(value, (float, np.floating)) else str(int(value))
    return str(value)


def write_table_csv(records: Sequence[dict], path: str | os.PathLike, metrics: Sequence[str]) -> Path:
    """Write the study's table as CSV, one row per design in study order.

    Columns: ``design``, the metrics (masses in tonnes), ``L_relative`` (unless among the metrics),
    ``status``, then per support condition ``D_<c>, governing_<c>, deflection_<c>,
    utilisation_<c>, buckling_factor_<c>, status_<c>``. A failed design keeps its row, with empty
    cells and its status saying why.

    Parameters
    ----------
    records : sequence of dict
        The design records.
    path : path-like
        The CSV file (written atomically).
    metrics : sequence of str
        The study's metric columns, e.g. ``["C", "S", "L", "M1", "M2", "M3"]``.

    Returns
    -------
    Path
    """
    metrics = list(metrics)
    extra = [] if "L_relative" in metrics else ["L_relative"]
    conditions = _condition_names(records, metrics)
    header = ["design", *metrics, *extra, "status"]
    header += [f"{f}_{c}" for c in conditions for f in CONDITION_FIELDS]
    path = Path(path)
    with atomic_write(path, "w") as fh:
        # "\n" rows: the file is opened in text mode, which already translates line endings
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(header)
        for r in records:
            row = [str(r.get("design", "")), *[_cell(_number(r.get(m))) for m in metrics + extra],
                   str(r.get("status", ""))]
            conds = r.get("conditions") or {}
            for c in conditions:
                cond = conds.get(c) or {}
                for f in CONDITION_FIELDS:
                    v = cond.get(f)
                    row.append(_cell(v) if f in ("governing", "status") else _cell(_number(v)))
            writer.writerow(row)
    return path


# ------------------------------------------------------------------------------ Table 2 shape


def _units(metrics: Sequence[str], units: dict | None) -> dict[str, str]:
    out = {m: ("t" if _MASS.match(m) else DEFAULT_UNITS.get(m, "")) for m in metrics}
    out.update({k: str(v) for k, v in (units or {}).items()})
    return out


def _table(records: Sequence[dict], metrics: Sequence[str], reference: str | None) -> dict[str, Any]:
    """Everything the Markdown and HTML tables show: per design the formatted value and rank of
    each metric, the mean / std rows, and the reference's mean / std when it has the metric."""
    columns = {}
    for m in metrics:
        values = [r.get(m) for r in records]
        mean, std = column_stats(values)
        columns[m] = {"text": [format_value(v, m) for v in values], "rank": rank_values(values),
                      "n": sum(_number(v) is not None for v in values),
                      "mean": format_value(mean, m), "std": format_value(std, m)}
    extra = []
    if reference in REFERENCES:  # an unknown reference adds nothing here (the HTML says why)

        paper = reference_table(reference)
        mean_row, std_row = [], []
        for m in metrics:
            mean, std = column_stats(list(paper[m].values())) if m in paper else (None, None)
            mean_row.append(format_value(mean, m))
            std_row.append(format_value(std, m))
        extra = [("mean (paper)", mean_row), ("st. dev. (paper)", std_row)]
    return {"labels": [str(r.get("design", i)) for i, r in enumerate(records)], "columns": columns,
            "extra": extra}


def table_markdown(records: Sequence[dict], metrics: Sequence[str], reference: str | None = None, *,
                   units: dict | None = None) -> str:
    """The study's results in the shape of the paper's Table 2, as Markdown.

    One row per design, each metric as ``value (rank)`` (rank 1 = lowest = best; ties share the
    smaller rank; a missing value is "–" and not ranked), then the rows ``mean`` and ``st. dev.``
    (sample standard deviation, as the paper's; see the module docstring).

    Parameters
    ----------
    records : sequence of dict
        The design records, in study order.
    metrics : sequence of str
        The metric columns.
    reference : str, optional
        ``"paper-table-2"`` adds the paper's mean and st. dev. rows for comparison.
    units : dict, optional
        Column units (default: C, S ``-``; L ``m``; masses ``t``).

    Returns
    -------
    str

    Examples
    --------
    >>> recs = [{"design": "0", "C": 0.012, "L": 0.27, "M1": 714.0},
    ...         {"design": "1", "C": 0.009, "L": 0.30, "M1": 864.0},
    ...         {"design": "2", "C": 0.009, "L": 0.32, "M1": None, "status": "partial: M1 mechanism"}]
    >>> print(table_markdown(recs, ["C", "L", "M1"]))
    | design | C [-] | L [m] | M1 [t] |
    |---:|---:|---:|---:|
    | 0 | 0.012 (3) | 0.27 (1) | 714 (1) |
    | 1 | 0.009 (1) | 0.30 (2) | 864 (2) |
    | 2 | 0.009 (1) | 0.32 (3) | – |
    | mean | 0.010 | 0.30 | 789 |
    | st. dev. | 0.002 | 0.03 | 106 |
    <BLANKLINE>
    Rank 1 = lowest = best; equal values share a rank; – = failed, not ranked. St. dev. = sample standard deviation.
    <BLANKLINE>
    """
    metrics = list(metrics)
    t = _table(records, metrics, reference)
    u = _units(metrics, units)
    head = ["design"] + [f"{m} [{u[m]}]" if u[m] else m for m in metrics]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---:"] * len(head)) + "|"]
    for i, label in enumerate(t["labels"]):
        cells = [label]
        for m in metrics:
            c = t["columns"][m]
            cells.append(c["text"][i] if c["rank"][i] is None else f"{c['text'][i]} ({c['rank'][i]})")
        lines.append("| " + " | ".join(_md_escape(x) for x in cells) + " |")
    lines.append("| mean | " + " | ".join(t["columns"][m]["mean"] for m in metrics) + " |")
    lines.append("| st. dev. | " + " | ".join(t["columns"][m]["std"] for m in metrics) + " |")
    for name, row in t["extra"]:
        lines.append(f"| {name} | " + " | ".join(row) + " |")
    note = ("Rank 1 = lowest = best; equal values share a rank; – = failed, not ranked. "
            "St. dev. = sample standard deviation.")
    if reference and "L" in metrics:
        note += " The paper's L is dimensionless (ours in the L column is in metres)."
    return "\n".join(lines) + "\n\n" + note + "\n"


def _md_escape(text: str) -> str:
    return str(text).replace("|", "\\|")


def write_table_md(records: Sequence[dict], path: str | os.PathLike, metrics: Sequence[str],
                   reference: str | None = None, *, units: dict | None = None) -> Path:
    """Write `table_markdown` to ``path`` (atomically)."""
    path = Path(path)
    write_text_atomic(path, table_markdown(records, metrics, reference, units=units))
    return path


# ------------------------------------------------------------------------------------ figures


def _new_figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig


def _save_png(fig: Any, path: Path, dpi: int) -> Path:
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


def _design_geometry(record: dict) -> tuple[dict | None, dict | None]:
    coarse = record.get("coarse") if isinstance(record.get("coarse"), dict) else None
    pattern = record.get("pattern") if isinstance(record.get("pattern"), dict) else None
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


def draw_gallery(records: Sequence[dict], path: str | os.PathLike, columns: int = 4, *,
                 title: str | None = None, dpi: int = 150) -> Path:
    """Draw all designs in a grid, as the paper's Figures 12 and 13, and write a PNG.

    Per design two plan-view panels side by side, at the same scale: the coarse mesh (black
    edges, singular vertices as magenta dots, poles as larger magenta markers) and the pattern
    (thin edges, singular vertices magenta, the thrust points of M2 and M3 when present); above
    them the design's label, large, and its rule sequence in small type. A failed design shows
    "failed" and the reason (beside its coarse mesh when it has one); a partial one says which
    condition failed under its panels.

    All designs share one axes measured in inches, each design scaled into its cell, so that the
    edges of every design go into one LineCollection per style: 16 patterns of ~8,000 edges
    draw in about a second and a half, most of it the PNG encoding.

    Parameters
    ----------
    records : sequence of dict
        The design records (``"coarse"`` and ``"pattern"`` as in the study's record format).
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
    from matplotlib.lines import Line2D

    path = Path(path)
    n = len(records)
    columns = max(1, min(int(columns), max(n, 1)))
    rows = max(1, math.ceil(n / columns))
    geometry = [_design_geometry(r) for r in records]
    plans = [(_xy((c or {}).get("vertices")), _xy((p or {}).get("vertices"))) for c, p in geometry]

    # One panel aspect for the whole grid (the designs of a study share their domain): the median
    # height / width of the designs' plan boxes.
    aspects = [(b[3] - b[1]) / (b[2] - b[0]) for cp in plans
               if (b := _bbox(*cp)) and b[2] > b[0] and b[3] > b[1]]
    aspect = float(np.clip(np.median(aspects), 0.4, 2.0)) if aspects else 1.0

    pw = 2.2  # panel width [in]
    ph = pw * aspect
    gap = 0.12  # between the two panels of a design
    cw = 2 * pw + gap + 0.45  # cell width, with room between designs
    head = 0.72  # label and sequence above the panels
    ch = ph + head + 0.25
    top = 0.55 if title else 0.15
    bottom = 0.45  # legend
    W, H = columns * cw + 0.2, rows * ch + top + bottom
    fig = _new_figure(W, H)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, W)
    ax.set_ylim(0, H)
    ax.set_axis_off()
    if title:
        ax.text(W / 2, H - 0.3, title, ha="center", va="center", fontsize=15, fontweight="bold",
                parse_math=False)
    seq_width = int(cw * 72 / (6.0 * 0.62))  # characters per line at 6 pt, monospace
    thrust_names = list(dict.fromkeys(name for r in records for name in
                                      ((r.get("pattern") or {}).get("thrust_points") or {})))
    layers = _Layers(thrust_names)

    for k, (r, (coarse, pattern), (cxy, pxy)) in enumerate(zip(records, geometry, plans)):
        row, col = divmod(k, columns)
        left = 0.1 + col * cw + 0.2
        cell_top = H - top - row * ch
        bottom_y = cell_top - head - ph
        cx = left + pw + gap / 2
        status = str(r.get("status", "ok"))
        sequence = str(r.get("sequence") or "") or "(start topology)"
        ax.text(cx, cell_top - 0.2, str(r.get("design", k)), ha="center", va="center", fontsize=17,
                fontweight="bold", parse_math=False)
        ax.text(cx, cell_top - 0.42, _shorten(sequence, seq_width, 2), ha="center", va="top", fontsize=6,
                color="#444444", family="monospace", parse_math=False)
        if status.startswith("partial"):
            ax.text(cx, bottom_y - 0.04, _shorten("partial: " + _reason(status), seq_width, 1), ha="center",
                    va="top", fontsize=6, color="#B35806", parse_math=False)

        # both panels at one scale: the design's plan box fitted into a panel, centred
        box = _bbox(cxy, pxy)
        if box is not None:
            bw, bh = max(box[2] - box[0], 1e-9), max(box[3] - box[1], 1e-9)
            scale = min(pw / bw, ph / bh) / 1.06
            centre = np.array([(box[0] + box[2]) / 2, (box[1] + box[3]) / 2])

            def place(xy: np.ndarray, panel_left: float) -> np.ndarray:
                return (xy - centre) * scale + np.array([panel_left + pw / 2, bottom_y + ph / 2])

        failed = status.startswith("failed")
        if failed and (coarse is None or not len(cxy)):
            # nothing to draw: one panel across the cell says why
            _message(ax, (left, bottom_y, 2 * pw + gap, ph), "failed", _reason(status))
            continue
        for kind, geo, xy, panel_left in (("coarse", coarse, cxy, left), ("pattern", pattern, pxy, left + pw + gap)):
            rect = (panel_left, bottom_y, pw, ph)
            if failed and kind == "pattern":
                _message(ax, rect, "failed", _reason(status))
                continue
            if geo is None or not len(xy):
                _message(ax, rect, "", f"no {'coarse mesh' if kind == 'coarse' else 'pattern'}")
                continue
            p = place(xy, panel_left)
            layers.add_lines(kind, _lines(p, geo.get("edges")))
            if kind == "coarse":
                layers.add_points("singular", p[_indices(geo.get("singular"), len(p))])
                layers.add_points("pole", p[_indices(geo.get("poles"), len(p))])
            else:
                layers.add_points("p_singular", p[_indices(geo.get("singular"), len(p))])
                thrust = geo.get("thrust_points") or {}
                for name in thrust_names:
                    layers.add_points(name, p[_indices(thrust.get(name), len(p))])
    layers.draw(ax)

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
    return _save_png(fig, path, dpi)


def _placeholder(path: Path, message: str, dpi: int) -> Path:
    fig = _new_figure(6.0, 3.0)
    fig.text(0.5, 0.62, "No self-organising map", ha="center", va="center", fontsize=14,
             fontweight="bold", parse_math=False)
    fig.text(0.5, 0.42, "\n".join(textwrap.wrap(message, 60)), ha="center", va="top", fontsize=9,
             color="#444444", parse_math=False)
    return _save_png(fig, path, dpi)


def complete_designs(records: Sequence[dict], metrics: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """The metric vectors ``(n, d)`` and labels of the designs with every metric present."""
    rows, labels = [], []
    for i, r in enumerate(records):
        xs = [_number(r.get(m)) for m in metrics]
        if all(x is not None for x in xs):
            rows.append(xs)
            labels.append(str(r.get("design", i)))
    return np.array(rows, float).reshape(len(rows), len(metrics)), labels


def draw_study_som(records: Sequence[dict], path: str | os.PathLike, metrics: Sequence[str], seed: int = 0,
                   *, iterations: int | None = None, dpi: int = 150) -> Path:
    """Figure 15: the self-organising map of the designs with every metric present, as a PNG.

    Trains `topofind.som.train_som` (seeded) on those designs' metric vectors and draws it with
    `topofind.som.save_som`. With fewer than 3 complete designs (no map to speak of) a placeholder
    image says why instead.

    Parameters
    ----------
    records : sequence of dict
        The design records.
    path : path-like
        The PNG file (rendered beside it, then renamed).
    metrics : sequence of str
        The map's criteria, e.g. ``["C", "S", "L", "M1", "M2", "M3"]``.
    seed : int
        The map's seed (same records and seed, same map).
    iterations : int, optional
        Training steps (default: `train_som`'s).
    dpi : int
        Resolution.

    Returns
    -------
    Path
    """
    from topofind.som import save_som, train_som

    path = Path(path)
    metrics = list(metrics)
    data, labels = complete_designs(records, metrics)
    left_out = len(records) - len(labels)
    if len(labels) < 3:
        return _placeholder(path, f"{len(labels)} of {len(records)} designs have all of "
                                  f"{', '.join(metrics)}; a map needs at least 3.", dpi)
    som = train_som(data, labels=labels, criteria=metrics, seed=seed, iterations=iterations)
    title = f"Self-organising map (U-matrix) of {len(labels)} designs"
    if left_out:
        title += f" ({left_out} incomplete left out)"
    path.parent.mkdir(parents=True, exist_ok=True)
    # save_som picks the format from the suffix: a temporary name beside path ending in it
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    os.close(fd)
    try:
        save_som(som, tmp, dpi=dpi, title=title)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


# ----------------------------------------------------------------------------------------- HTML

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 1.5em auto;
       max-width: 1300px; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { font-size: 1.25em; margin-top: 1.6em;
     border-bottom: 1px solid #ddd; padding-bottom: 0.2em; }
.meta { color: #555; }
table { border-collapse: collapse; font-size: 0.9em; margin: 0.5em 0; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.6em; }
th { background: #f3f3f3; }
table.num td { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.num td:first-child, table.kv td:first-child { text-align: left; font-weight: 600; }
tr.stat td { background: #fafafa; font-style: italic; }
td.missing { color: #999; }
.rank { color: #555; font-size: 0.85em; }
code, pre { font-family: ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; font-size: 0.85em; }
pre { background: #f7f7f7; padding: 0.5em; overflow-x: auto; }
img { max-width: 100%; height: auto; border: 1px solid #eee; }
.failed { color: #B2182B; } .partial { color: #B35806; }
.note { color: #555; font-size: 0.85em; }
"""

# rank colours, best to worst: a light green - white - light red ramp (the text stays readable)
_RAMP = ((0.0, (166, 219, 160)), (0.5, (247, 247, 247)), (1.0, (244, 165, 130)))


def _rank_colour(rank: int, n: int) -> str:
    t = 0.0 if n <= 1 else (rank - 1) / (n - 1)
    for (t0, c0), (t1, c1) in zip(_RAMP, _RAMP[1:]):
        if t <= t1:
            f = (t - t0) / (t1 - t0)
            return "#" + "".join(f"{round(a + f * (b - a)):02x}" for a, b in zip(c0, c1))
    return "#" + "".join(f"{c:02x}" for c in _RAMP[-1][1])


def _status_class(status: str) -> str:
    """` class="failed"` / ` class="partial"` for a table cell, nothing for "ok"."""
    for kind in ("failed", "partial"):
        if status.startswith(kind):
            return f' class="{kind}"'
    return ""


def _e(text: Any) -> str:
    return html.escape(str(text), quote=True)


def _flatten(settings: Any, prefix: str = "") -> list[tuple[str, str]]:
    """Nested settings as (dotted key, value text) pairs."""
    if isinstance(settings, dict):
        out = []
        for k, v in settings.items():
            out += _flatten(v, f"{prefix}.{k}" if prefix else str(k))
        return out
    if isinstance(settings, (list, tuple)):
        text = json.dumps(settings, default=str)
    else:
        text = str(settings)
    return [(prefix or "(value)", text)]


def _duration(seconds: Any) -> str:
    s = _number(seconds)
    if s is None:
        return MISSING
    if s < 60:
        return f"{s:.1f} s"
    m, sec = divmod(round(s), 60)
    h, m = divmod(m, 60)
    return (f"{h} h {m:02d} min {sec:02d} s" if h else f"{m} min {sec:02d} s") + f" ({s:.0f} s)"


def _html_table2(records: Sequence[dict], metrics: Sequence[str], units: dict, reference: str | None) -> str:
    t = _table(records, metrics, reference)
    u = _units(metrics, units)
    out = ['<table class="num"><thead><tr><th>design</th>']
    out += [f"<th>{_e(m)} [{_e(u[m])}]</th>" if u[m] else f"<th>{_e(m)}</th>" for m in metrics]
    out.append("</tr></thead><tbody>")
    for i, (label, r) in enumerate(zip(t["labels"], records)):
        seq = str(r.get("sequence") or "") or "(start topology)"
        status = str(r.get("status", "ok"))
        out.append(f'<tr><td title="{_e(seq)}"{_status_class(status)}>{_e(label)}</td>')
        for m in metrics:
            c = t["columns"][m]
            rank = c["rank"][i]
            if rank is None:
                out.append(f'<td class="missing">{_e(c["text"][i])}</td>')
            else:
                out.append(f'<td style="background:{_rank_colour(rank, c["n"])}">{_e(c["text"][i])} '
                           f'<span class="rank">({rank})</span></td>')
        out.append("</tr>")
    out.append("</tbody><tbody>")
    rows = [("mean", [t["columns"][m]["mean"] for m in metrics]),
            ("st. dev.", [t["columns"][m]["std"] for m in metrics])] + t["extra"]
    for name, cells in rows:
        out.append(f'<tr class="stat"><td>{_e(name)}</td>' + "".join(f"<td>{_e(c)}</td>" for c in cells) + "</tr>")
    out.append("</tbody></table>")
    out.append('<p class="note">Rank 1 = lowest = best (green), the highest red; equal values share a rank; '
               "– = failed, not ranked. St. dev. = sample standard deviation (as the paper's Table 2). "
               "Hover a design for its rule sequence.</p>")
    return "\n".join(out)


def _html_fidelity(records: Sequence[dict], reference: str) -> str:
    try:
        fid = fidelity(records, reference)
    except ValueError as exc:
        return f'<p class="failed">{_e(exc)}</p>'
    header, rows = fidelity_rows(fid)
    out = ['<table class="num"><thead><tr>' + "".join(f"<th>{_e(h)}</th>" for h in header) + "</tr></thead><tbody>"]
    for row in rows:
        out.append("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in row) + "</tr>")
    out.append("</tbody></table>")
    notes = [f"{name}: {e['note']}" for name, e in fid["metrics"].items() if e.get("note")]
    out.append(f'<p class="note">Reference {_e(reference)}: {len(fid["matched"])} of {fid["designs"]} designs '
               "matched by label; Spearman rank correlation over the designs with a value on both sides "
               f"(1 = same order). {_e('; '.join(notes))}.</p>")
    return "\n".join(out)


def _html_image(folder: Path, name: str, alt: str) -> str:
    p = folder / name
    if not p.is_file():
        return f'<p class="note">{_e(name)} was not written.</p>'
    data = base64.b64encode(p.read_bytes()).decode("ascii")
    mime = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}.get(
        p.suffix.lower(), "application/octet-stream")
    return f'<img alt="{_e(alt)}" src="data:{mime};base64,{data}">'


def _href(rel: Any) -> str:
    """A relative link to a file of the output folder (URL-quoted, then HTML-escaped)."""
    text = str(rel).replace(os.sep, "/")
    return _e(quote(text, safe="/-_.~"))


def _html_failures(records: Sequence[dict]) -> str:
    items = []
    for i, r in enumerate(records):
        label, status = str(r.get("design", i)), str(r.get("status", "ok"))
        bad = [(c, str((v or {}).get("status", ""))) for c, v in (r.get("conditions") or {}).items()
               if str((v or {}).get("status", "ok")) != "ok"]
        if status == "ok" and not bad:
            continue
        cls = "failed" if status.startswith("failed") else "partial"
        sub = "".join(f"<li>{_e(c)}: {_e(s)}</li>" for c, s in bad)
        items.append(f'<li><b>design {_e(label)}</b> <code>{_e(r.get("sequence") or "(start topology)")}</code>: '
                     f'<span class="{cls}">{_e(status)}</span>' + (f"<ul>{sub}</ul>" if sub else "") + "</li>")
    return "<ul>" + "\n".join(items) + "</ul>" if items else "<p>None: every design and condition succeeded.</p>"


def _html_designs(records: Sequence[dict]) -> str:
    out = ['<table class="kv"><thead><tr><th>design</th><th>rule sequence</th><th>status</th>'
           "<th>time</th><th>files</th></tr></thead><tbody>"]
    for i, r in enumerate(records):
        files = r.get("files") or {}
        links = " ".join(f'<a href="{_href(v)}">{_e(k)}</a>' for k, v in files.items() if v)
        seconds = sum(x for v in (r.get("seconds") or {}).values() if (x := _number(v)) is not None)
        status = str(r.get("status", "ok"))
        out.append(f"<tr><td>{_e(r.get('design', i))}</td><td><code>{_e(r.get('sequence') or '(start topology)')}"
                   f"</code></td><td{_status_class(status)}>{_e(status)}</td><td>{_e(_duration(seconds))}</td>"
                   f"<td>{links}</td></tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def _workers(value) -> str:
    """The executor as the runner describes it ("2 worker processes"), or a bare count."""
    return f"{value} worker(s)" if isinstance(value, int) else str(value)


def write_report_html(folder: str | os.PathLike, records: Sequence[dict], summary: dict,
                      images: Sequence[str] = ("gallery.png", "som.png")) -> Path:
    """Write ``report.html``: one self-contained page of the study, readable offline.

    The page holds the title, the study settings, the Table-2-shaped table (ranks coloured as a
    heat map), the fidelity table when ``summary["reference"]`` is set, the images of ``folder``
    embedded as base64 data URIs, the failures with their reasons, per design relative links to
    its files, the total time and the number of workers. No external CSS, scripts or fonts; all
    text is HTML-escaped.

    Parameters
    ----------
    folder : path-like
        The study's output folder (the images are read from it; the page is written in it).
    records : sequence of dict
        The design records.
    summary : dict
        ``name``, ``metrics``, ``units``, ``reference``, ``settings``, ``seconds``, ``workers``.
    images : sequence of str
        Image files of ``folder`` to embed (gallery, then map).

    Returns
    -------
    Path
    """
    folder = Path(folder)
    metrics = list(summary.get("metrics") or ["C", "S", "L", "M1", "M2", "M3"])
    name = str(summary.get("name") or "study")
    reference = summary.get("reference")
    n = len(records)
    failed = sum(_is_failed(r) for r in records)
    partial = sum(str(r.get("status", "")).startswith("partial") for r in records)
    ok = n - failed - partial
    captions = {"gallery.png": "Designs: coarse meshes and patterns (Figures 12–13)",
                "som.png": "Self-organising map (Figure 15)"}

    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>topofind study: {_e(name)}</title><style>{_CSS}</style></head><body>",
        f"<h1>topofind study: {_e(name)}</h1>",
        f'<p class="meta">{n} designs: {ok} ok, {partial} partial, {failed} failed · total time '
        f"{_e(_duration(summary.get('seconds')))} · {_e(_workers(summary.get('workers', MISSING)))}</p>",
        "<h2>Settings</h2>",
    ]
    settings = _flatten(summary.get("settings") or {})
    if settings:
        parts.append('<table class="kv"><tbody>' + "".join(
            f"<tr><td>{_e(k)}</td><td><code>{_e(v)}</code></td></tr>" for k, v in settings) + "</tbody></table>")
    else:
        parts.append('<p class="note">No settings recorded.</p>')
    parts += ["<h2>Performance of each design (Table 2)</h2>",
              _html_table2(records, metrics, summary.get("units") or {}, reference)]
    if reference:
        parts += [f"<h2>Fidelity to the reference ({_e(reference)})</h2>", _html_fidelity(records, reference)]
    for img in images:
        caption = captions.get(img, img)
        parts += [f"<h2>{_e(caption)}</h2>", _html_image(folder, img, caption)]
    parts += ["<h2>Failures</h2>", _html_failures(records), "<h2>Designs and files</h2>", _html_designs(records),
              "</body></html>", ""]
    path = folder / "report.html"
    write_text_atomic(path, "\n".join(parts))
    return path


# ---------------------------------------------------------------------------------- everything


def write_report(folder: str | os.PathLike, records: Sequence[dict], summary: dict, *,
                 som_iterations: int | None = None) -> dict[str, Path]:
    """Write the study's outputs into ``folder``, in order: ``table.csv``, ``table.md``,
    ``gallery.png``, ``som.png``, ``report.html``.

    Parameters
    ----------
    folder : path-like
        The output folder (created if needed).
    records : sequence of dict
        The design records, in study order.
    summary : dict
        The study summary (``name``, ``metrics``, ``units``, ``reference``, ``settings``,
        ``seconds``, ``workers``; ``seed`` for the map, default 0).
    som_iterations : int, optional
        Training steps of the map (default: `topofind.som.train_som`'s).

    Returns
    -------
    dict of str to Path
        ``{"table.csv": ..., "table.md": ..., "gallery.png": ..., "som.png": ..., "report.html": ...}``.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    metrics = list(summary.get("metrics") or ["C", "S", "L", "M1", "M2", "M3"])
    reference = summary.get("reference")
    units = summary.get("units") or {}
    seed = int(summary.get("seed") or 0)
    out = {
        "table.csv": write_table_csv(records, folder / "table.csv", metrics),
        "table.md": write_table_md(records, folder / "table.md", metrics, reference, units=units),
        "gallery.png": draw_gallery(records, folder / "gallery.png",
                                    title=f"{summary.get('name') or 'study'}: {len(records)} designs"),
        "som.png": draw_study_som(records, folder / "som.png", metrics, seed=seed, iterations=som_iterations),
    }
    out["report.html"] = write_report_html(folder, records, summary, images=("gallery.png", "som.png"))
    return out
