"""The study's table: ``table.csv`` (every value at full precision) and the Markdown in the
shape of the paper's Table 2 (``value (rank)`` per metric, then mean and standard deviation).

Examples
--------
>>> from topofind.exploration.records import DesignRecord, Status
>>> recs = [DesignRecord.of("0", C=0.012, M1=714.0),
...         DesignRecord("1", "", Status.FAILED, "no mesh")]
>>> print(table_markdown(recs, ["C", "M1"]).splitlines()[2])
| 0 | 0.012 (1) | 714 (1) |
"""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from topofind.formats.atomic import atomic_write, write_text_atomic
from topofind.metrics.topology import HIGHER_IS_BETTER, TOPOLOGY_METRICS

from ..fidelity import REFERENCES, reference_table
from ..records import DesignRecord
from .values import as_records, column_stats, format_value, number, rank_values
from .values import units as column_units

__all__ = ["CONDITION_FIELDS", "write_table_csv", "table_markdown", "write_table_md", "table_cells",
           "higher_is_better_note"]

#: Per-condition columns of the CSV, named ``<field>_<condition>`` (fields of a `SizingResult`;
#: ``status`` is its status text).
CONDITION_FIELDS = ("D", "governing", "deflection", "utilisation", "buckling_factor", "status")


def _condition_names(records: Sequence[DesignRecord], metrics: Sequence[str]) -> list[str]:
    """Conditions present in any record: those among the metrics first, in the metrics' order."""
    seen: dict[str, None] = {}
    for r in records:
        for name in r.conditions:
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


def _counted(value, metric: str):
    """A topology metric as the integer it is (two_colourable 1/0, strips_to_delete)."""
    return int(value) if value is not None and metric in TOPOLOGY_METRICS else value


def _condition_cells(record: DesignRecord, conditions: Sequence[str]) -> list[str]:
    row = []
    for c in conditions:
        s = record.conditions.get(c)
        for f in CONDITION_FIELDS:
            if s is None:
                row.append("")
            elif f == "status":
                row.append(s.status_text)
            elif f == "governing":
                row.append(_cell(s.governing))
            else:
                row.append(_cell(number(getattr(s, f))))
    return row


def write_table_csv(records: Sequence[DesignRecord], path: str | os.PathLike, metrics: Sequence[str]) -> Path:
    """Write the study's table as CSV, one row per design in study order.

    Columns: ``design``, ``family`` (the family a member came from; empty for a plain design), the
    metrics (masses in tonnes; the topology metrics as integers: two_colourable 1/0,
    strips_to_delete), ``L_relative`` (unless among the metrics), ``status``, then per support
    condition ``D_<c>, governing_<c>, deflection_<c>,
    utilisation_<c>, buckling_factor_<c>, status_<c>``. A failed design keeps its row, with empty
    cells and its status saying why.

    Parameters
    ----------
    records : sequence of DesignRecord
        The design records.
    path : path-like
        The CSV file (written atomically).
    metrics : sequence of str
        The study's metric columns, e.g. ``["C", "S", "L", "M1", "M2", "M3"]``.

    Returns
    -------
    Path
    """
    records = as_records(records)
    metrics = list(metrics)
    extra = [] if "L_relative" in metrics else ["L_relative"]
    conditions = _condition_names(records, metrics)
    header = ["design", "family", *metrics, *extra, "status"]
    header += [f"{f}_{c}" for c in conditions for f in CONDITION_FIELDS]
    path = Path(path)
    with atomic_write(path, "w") as fh:
        # "\n" rows: the file is opened in text mode, which already translates line endings
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(header)
        for r in records:
            writer.writerow([r.design, r.family, *[_cell(_counted(r.value(m), m)) for m in metrics + extra],
                             r.status_text,
                             *_condition_cells(r, conditions)])
    return path


def _text(record: DesignRecord, value, metric: str) -> str:
    """A value as the tables print it; a strips_to_delete beyond its record's bound k as "> k"."""
    k = record.metrics.get("strips_to_delete_max") if metric == "strips_to_delete" else None
    if k is not None and value is not None and value > k:
        return f"> {int(k)}"
    return format_value(value, metric)


def table_cells(records: Sequence[DesignRecord], metrics: Sequence[str], reference: str | None) -> dict[str, Any]:
    """Everything the Markdown and HTML tables show: per design the formatted value and rank of
    each metric, the mean / std rows, and the reference's mean / std when it has the metric."""
    columns = {}
    for m in metrics:
        values = [r.value(m) for r in records]
        mean, std = column_stats(values)
        columns[m] = {"text": [_text(r, v, m) for r, v in zip(records, values)],
                      "rank": rank_values(values, m in HIGHER_IS_BETTER),
                      "n": sum(v is not None for v in values),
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
    return {"labels": [r.design for r in records], "columns": columns, "extra": extra}


def table_markdown(records: Sequence[DesignRecord], metrics: Sequence[str], reference: str | None = None, *,
                   units: dict | None = None) -> str:
    """The study's results in the shape of the paper's Table 2, as Markdown.

    One row per design (with a ``family`` column when a design is a family's member), each metric
    as ``value (rank)`` (rank 1 = lowest = best; ties share the
    smaller rank; a missing value is "–" and not ranked), then the rows ``mean`` and ``st. dev.``
    (sample standard deviation, as the paper's; see `topofind.exploration.report.values`).

    Parameters
    ----------
    records : sequence of DesignRecord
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
    >>> from topofind.exploration.records import DesignRecord
    >>> recs = [DesignRecord.of("0", C=0.012, L=0.27, M1=714.0), DesignRecord.of("1", C=0.009, L=0.30, M1=864.0),
    ...         DesignRecord.of("2", C=0.009, L=0.32, M1=None).with_outcome()]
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
    records = as_records(records)
    metrics = list(metrics)
    t = table_cells(records, metrics, reference)
    u = column_units(metrics, units)
    families = any(r.family for r in records)  # a study with families: a column says whose member each is
    head = ["design", *(["family"] if families else [])] + [f"{m} [{u[m]}]" if u[m] else m for m in metrics]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---:"] * len(head)) + "|"]
    blank = " |" * families
    for i, label in enumerate(t["labels"]):
        cells = [label, *([records[i].family] if families else [])]
        for m in metrics:
            c = t["columns"][m]
            cells.append(c["text"][i] if c["rank"][i] is None else f"{c['text'][i]} ({c['rank'][i]})")
        lines.append("| " + " | ".join(_md_escape(x) for x in cells) + " |")
    lines.append(f"| mean |{blank} " + " | ".join(t["columns"][m]["mean"] for m in metrics) + " |")
    lines.append(f"| st. dev. |{blank} " + " | ".join(t["columns"][m]["std"] for m in metrics) + " |")
    for name, row in t["extra"]:
        lines.append(f"| {name} |{blank} " + " | ".join(row) + " |")
    note = ("Rank 1 = lowest = best; equal values share a rank; – = failed, not ranked. "
            "St. dev. = sample standard deviation.")
    if reference and "L" in metrics:
        note += " The paper's L is dimensionless (ours in the L column is in metres)."
    note += higher_is_better_note(metrics)
    return "\n".join(lines) + "\n\n" + note + "\n"


def higher_is_better_note(metrics: Sequence[str]) -> str:
    """The tables' note on the columns ranked highest first (none: the empty string).

    >>> higher_is_better_note(["C", "two_colourable"])
    ' two_colourable: 1 = two-colourable, ranked first.'
    """
    return "".join(f" {m}: 1 = two-colourable, ranked first." for m in metrics if m in HIGHER_IS_BETTER)


def _md_escape(text: str) -> str:
    return str(text).replace("|", "\\|")


def write_table_md(records: Sequence[DesignRecord], path: str | os.PathLike, metrics: Sequence[str],
                   reference: str | None = None, *, units: dict | None = None) -> Path:
    """Write `table_markdown` to ``path`` (atomically)."""
    path = Path(path)
    write_text_atomic(path, table_markdown(records, metrics, reference, units=units))
    return path
