"""The outputs of a finished study: table, gallery, map and HTML page (paper §5, Figs. 12-15).

Everything here is a pure function of the design records (`DesignRecord`, one per design, in
study order) and the study summary; nothing runs a design. `write_report` writes, in order:

* ``table.csv``: one row per design, every metric at full precision, the status and, per support
  condition, the CHS diameter and the governing constraint (`tables.write_table_csv`);
* ``table.md``: the shape of the paper's Table 2, ``value (rank)`` per metric, then mean and
  standard deviation (`tables.table_markdown`; ranks and formats in `values`);
* ``gallery.png``: every design's coarse mesh and pattern side by side, as Figures 12-13
  (`gallery.draw_gallery`);
* ``som.png``: the self-organising map of Figure 15 (`som.draw_study_som`);
* ``report.html``: one self-contained page with all of the above (`page.write_report_html`).

Files are written atomically (`topofind.formats.atomic`): a failed report never leaves a
half-written file.

Examples
--------
>>> from topofind.exploration.records import DesignRecord, Status
>>> recs = [DesignRecord.of("0", C=0.012, M1=714.0), DesignRecord("1", "", Status.FAILED, "no mesh")]
>>> print(table_markdown(recs, ["C", "M1"]).splitlines()[3])
| 1 | – | – |
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

from ..records import DesignRecord
from .gallery import draw_gallery
from .page import write_report_html
from .som import complete_designs, draw_study_som
from .tables import CONDITION_FIELDS, table_markdown, write_table_csv, write_table_md
from .values import MISSING, as_records, column_stats, format_value, rank_values

__all__ = [
    "CONDITION_FIELDS",
    "MISSING",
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


def write_report(folder: str | os.PathLike, records: Sequence[DesignRecord], summary: dict, *,
                 som_iterations: int | None = None) -> dict[str, Path]:
    """Write the study's outputs into ``folder``, in order: ``table.csv``, ``table.md``,
    ``gallery.png``, ``som.png``, ``report.html``.

    Parameters
    ----------
    folder : path-like
        The output folder (created if needed).
    records : sequence of DesignRecord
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
    records = as_records(records)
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

