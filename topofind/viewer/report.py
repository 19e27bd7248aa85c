"""The interactive study report: one self-contained HTML file read from a study's output folder.

`write_interactive_report` reads what ``topofind explore`` wrote (``table.csv`` and every
``designs/NAME/`` folder, see docs/formats.md "A study's output folder") and writes
``report-interactive.html`` beside it:

* every design in 3-D: the relaxed pattern on the surface, the members coloured by their
  utilisation under the sized frame's ULS combinations (or by the sized diameter), the supports and the
  thrust points of each support condition;
* the table, sortable by any column, with Table 2's ranks (1 = lowest), and the family of each
  design that is a family's member (the design list groups them);
* parallel coordinates of the metrics, and a scatter of any two with the non-dominated designs
  (lower is better in both) marked;
* the existing pictures (gallery, self-organising map), embedded for print.

plotly's bundled JavaScript is embedded once (about 4.6 MB); the designs' geometry is rounded to
the millimetre. The page's size budget is 15 MB (`SIZE_BUDGET`); a larger page is still written,
with a warning in it.

Examples
--------
>>> SIZE_BUDGET, REPORT_NAME
(15000000, 'report-interactive.html')
"""

from __future__ import annotations

import base64
import csv
import math
import os
from pathlib import Path

import numpy as np

from topofind.errors import InputError

from .page import asset, json_script, plotly_js

__all__ = ["SIZE_BUDGET", "REPORT_NAME", "read_table_csv", "study_metrics", "design_scene", "report_data",
           "interactive_report_html", "write_interactive_report"]

#: the page's size budget in bytes (the British Museum report must stay under it)
SIZE_BUDGET = 15_000_000
#: the file written into the study's output folder
REPORT_NAME = "report-interactive.html"


def _number(text):
    try:
        x = float(text)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def read_table_csv(path: str | os.PathLike) -> tuple[list[str], list[dict]]:
    """The header and the rows of a study's ``table.csv``; numbers as floats, blanks as None.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "table.csv"
    >>> _ = p.write_text("design,C,M1,status\\nbase,0.01,714.4,ok\\nx,,,failed: no site\\n")
    >>> header, rows = read_table_csv(p)
    >>> rows[0]["M1"], rows[1]["C"], rows[1]["status"]
    (714.4, None, 'failed: no site')
    """
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            header = list(reader.fieldnames or [])
            rows = list(reader)
    except OSError as exc:
        raise InputError(f"{path}: cannot read the study table ({exc.strerror or exc})") from None
    if "design" not in header:
        raise InputError(f"{path}: not a study table (no 'design' column)")
    text = {"design", "family", "status"} | {h for h in header if h.startswith(("governing_", "status_"))}
    out = [{h: (r.get(h) or "") if h in text else _number(r.get(h)) for h in header} for r in rows]
    return header, out


def study_metrics(header: list[str]) -> tuple[list[str], list[str]]:
    """The metric columns (before ``status``, without ``design``, ``family`` and ``L_relative``)
    and the support conditions (the names ``X`` with a ``D_X`` column).

    >>> study_metrics(["design", "family", "C", "S", "L", "M1", "M3", "L_relative", "status", "D_M1", "D_M3"])
    (['C', 'S', 'L', 'M1', 'M3'], ['M1', 'M3'])
    """
    end = header.index("status") if "status" in header else len(header)
    metrics = [h for h in header[:end] if h not in ("design", "family", "L_relative")]
    conditions = [h[2:] for h in header if h.startswith("D_")]
    return metrics, conditions


def _frame(folder: Path, condition: str) -> dict | None:
    """A condition's sized frame: diameter, member utilisation, supports and thrust points."""
    from topofind.analysis.frame import analyse
    from topofind.analysis.model_io import design_problem, read_frame_file
    from topofind.errors import TopofindError

    path = folder / f"frame-{condition}.json"
    if not path.exists():
        return None
    try:
        model, checks = read_frame_file(path)
        if checks is not None:  # a sized design: its members under the ULS combinations sizing checked
            problem = design_problem(model, checks)
            problem.evaluate(model.section.D, buckling=False)
            util = problem.member_utilisation
        else:
            util = analyse(model, buckling=False).utilisation
    except TopofindError as exc:
        return {"error": str(exc)}
    sup = np.asarray(model.supports)
    return {
        "D": float(model.section.D),
        "elements": np.asarray(model.elements, int).tolist(),
        "utilisation": np.round(np.asarray(util, float), 2).tolist(),
        "supports": np.flatnonzero(sup[:, 2] > 0).tolist(),
        "thrust": np.flatnonzero((sup[:, 0] > 0) & (sup[:, 1] > 0)).tolist(),
    }


def design_scene(folder: str | os.PathLike, conditions: list[str]) -> dict | None:
    """One design's 3-D data from its folder: the relaxed pattern and each condition's frame."""
    from topofind.formats.readers import load_json

    folder = Path(folder)
    path = folder / "pattern.json"
    if not path.exists():
        return None
    data = load_json(path)
    xyz = np.asarray(data.get("vertices", []), float).reshape(-1, 3)
    frames = {c: f for c in conditions if (f := _frame(folder, c)) is not None}
    # the conditions' frames share the pattern's members: keep them once, per design
    elements = next((f["elements"] for f in frames.values() if "elements" in f), [])
    for f in frames.values():
        if f.get("elements") == elements:
            del f["elements"]
    return {
        "xyz": np.round(xyz, 3).tolist(),
        "faces": [list(map(int, f)) for f in data.get("faces", [])],
        "singular": [int(i) for i in data.get("singular", [])],
        "elements": elements,
        "frames": frames,
    }


def _image(folder: Path, name: str) -> str | None:
    path = folder / name
    if not path.exists():
        return None
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def report_data(out_dir: str | os.PathLike) -> dict:
    """Everything the page shows, from a study's output folder."""
    out = Path(out_dir)
    header, rows = read_table_csv(out / "table.csv")
    metrics, conditions = study_metrics(header)
    designs = {}
    for r in rows:
        scene = design_scene(out / "designs" / r["design"], conditions)
        if scene is not None:
            designs[r["design"]] = scene
    return {"name": out.name, "header": header, "rows": rows, "metrics": metrics, "conditions": conditions,
            "designs": designs}


def interactive_report_html(data: dict, images: dict[str, str | None] | None = None) -> str:
    """The page for `report_data` (``images``: name -> data URI, for the print section)."""
    from html import escape

    figures = "".join(
        f'<figure><img src="{uri}" alt="{escape(name)}"><figcaption>{escape(name)}</figcaption></figure>'
        for name, uri in (images or {}).items() if uri)
    title = f"topofind study {data['name']}: interactive report"
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{escape(title)}</title><style>{asset('report.css')}</style>"
        f"<script>{plotly_js()}</script></head><body>"
        f"<header><h1>{escape(title)}</h1><p class=\"budget\" id=\"budget\"></p></header>"
        "<section><h2>Designs in 3-D</h2><div class=\"controls\">design <select id=\"design\"></select> "
        "support condition <select id=\"condition\"></select> colour <select id=\"colour\">"
        "<option value=\"utilisation\">utilisation</option><option value=\"diameter\">diameter</option></select>"
        " <span id=\"frame-info\"></span></div><div id=\"view3d\"></div></section>"
        "<section><h2>Table (click a heading to sort; ranks in brackets, 1 = lowest)</h2>"
        "<table id=\"table\"></table></section>"
        "<section><h2>Parallel coordinates</h2><div id=\"parcoords\"></div></section>"
        "<section><h2>Two metrics</h2><div class=\"controls\">x <select id=\"sx\"></select> y "
        "<select id=\"sy\"></select> <span class=\"legend\">◆ non-dominated (lower is better in both)</span></div>"
        "<div id=\"scatter\"></div></section>"
        f"<section class=\"print\"><h2>Pictures</h2>{figures}</section>"
        f"{json_script(data, 'report-data')}<script>{asset('report.js')}</script></body></html>\n"
    )


def write_interactive_report(out_dir: str | os.PathLike) -> Path:
    """Write ``report-interactive.html`` into a study's output folder; returns its path.

    Raises
    ------
    InputError
        When the folder has no readable ``table.csv``.
    """
    from topofind.formats.atomic import atomic_write

    out = Path(out_dir)
    data = report_data(out)
    images = {"gallery": _image(out, "gallery.png"), "self-organising map": _image(out, "som.png")}
    html = interactive_report_html(data, images)
    size = len(html.encode("utf-8"))
    budget = f"{size / 1e6:.1f} MB of a {SIZE_BUDGET / 1e6:.1f} MB budget"
    if size > SIZE_BUDGET:
        budget += " (over budget)"
    html = html.replace('<p class="budget" id="budget"></p>', f'<p class="budget" id="budget">{budget}</p>', 1)
    path = out / REPORT_NAME
    with atomic_write(path, "w") as fh:
        fh.write(html)
    return path


def _main() -> None:  # pragma: no cover - `python -m topofind.viewer.report DIR`
    import sys

    print(write_interactive_report(sys.argv[1]))


if __name__ == "__main__":  # pragma: no cover
    _main()
