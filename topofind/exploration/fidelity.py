"""How close a study's results are to a published reference (the paper's Table 2).

`fidelity` compares, metric by metric, the range, mean and standard deviation of our designs
with the reference's, and the Spearman rank correlation between the two over the designs they
share (matched by label). Ranks, not values, are the fair comparison: the paper's numbers come
from Karamba/Goat with the authors' densities and relaxation, so a faithful re-implementation
should rank the designs alike, not reproduce the digits (docs/british-museum.md).

The paper's ``L`` column is dimensionless (0.15-0.47: the edge lengths' standard deviation over
their mean, presumably), while our ``L`` is in metres; both our ``L`` and our ``L_relative``
(``L / mean``) are compared with it, under the keys ``"L"`` and ``"L_relative"``.

Standard deviations are sample ones (``ddof=1``), as in the paper's Table 2 (see
`topofind.exploration.report`).

Examples
--------
>>> from topofind.som import paper_table2
>>> data, labels, _ = paper_table2()
>>> records = [{"design": lab, "C": 2 * row[0], "S": row[1], "L": 30 * row[2], "L_relative": row[2],
...             "M1": row[3], "M2": row[4], "M3": row[5]} for lab, row in zip(labels, data)]
>>> fid = fidelity(records)
>>> fid["metrics"]["C"]["spearman"], fid["metrics"]["C"]["pairs"]
(1.0, 16)
>>> fid["metrics"]["L_relative"]["compared_with"]
'L'
"""

from __future__ import annotations

import math
import warnings
from typing import Any, Sequence

import numpy as np

__all__ = ["REFERENCES", "fidelity", "fidelity_markdown", "fidelity_rows", "reference_table"]

#: The references `fidelity` knows.
REFERENCES = ("paper-table-2",)

# Our metric -> the paper's Table 2 column it is compared with (C_mesh, S_mesh, L_mesh, M1, M2, M3).
_PAPER_COLUMNS = {"C": 0, "S": 1, "L": 2, "L_relative": 2, "M1": 3, "M2": 4, "M3": 5}
_PAPER_NAMES = ("C", "S", "L", "M1", "M2", "M3")

_NOTES = {
    "L": "ours: std of edge lengths [m]; paper: dimensionless",
    "L_relative": "ours: std / mean of edge lengths [-]; paper: dimensionless",
}

_FORMATS = {"C": ".3f", "S": ".3f", "L": ".2f", "L_relative": ".2f", "M1": ".0f", "M2": ".0f", "M3": ".0f"}


def finite_number(value: Any) -> float | None:
    """A finite float, or None (missing, failed, NaN, not a number)."""
    if value is None or isinstance(value, bool):
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _label(value: Any) -> str:
    """Design label for matching: "07" and 7 both match the paper's "7"."""
    s = str(value).strip()
    return str(int(s)) if s.isdigit() else s


def reference_table(reference: str = "paper-table-2") -> dict[str, dict[str, float]]:
    """The reference's values: ``{metric: {design label: value}}`` (metrics C, S, L, M1, M2, M3).

    Examples
    --------
    >>> reference_table()["M1"]["7"]
    610.0
    """
    if reference not in REFERENCES:
        raise ValueError(f"unknown reference {reference!r}; known: {', '.join(REFERENCES)}")
    from topofind.som import paper_table2

    data, labels, _ = paper_table2()
    return {name: {lab: float(data[i, k]) for i, lab in enumerate(labels)}
            for k, name in enumerate(_PAPER_NAMES)}


def _stats(values: Sequence[float]) -> dict[str, Any]:
    v = np.asarray(values, float)
    return {
        "range": [float(v.min()), float(v.max())] if len(v) else None,
        "mean": float(v.mean()) if len(v) else None,
        "std": float(v.std(ddof=1)) if len(v) >= 2 else None,  # sample std, as the paper
        "n": int(len(v)),
    }


def _spearman(ours: Sequence[float], theirs: Sequence[float]) -> tuple[float | None, float | None]:
    """Spearman rho and its p-value; None with fewer than 3 pairs or a constant side."""
    if len(ours) < 3 or np.ptp(ours) == 0 or np.ptp(theirs) == 0:
        return None, None
    from scipy.stats import spearmanr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = spearmanr(ours, theirs)
    rho, p = float(res.statistic), float(res.pvalue)
    return (None, None) if not math.isfinite(rho) else (rho, p if math.isfinite(p) else None)


def _flat(record) -> dict:
    """A record as ``{"design": label, metric: value}`` (a `DesignRecord`'s columns, or a dict)."""
    if isinstance(record, dict):
        return record
    return {"design": record.design, **{m: record.value(m) for m in (*record.metrics, *record.conditions)}}


def fidelity(records: Sequence[dict], reference: str = "paper-table-2") -> dict[str, Any]:
    """Compare a study's designs with a reference, metric by metric.

    Parameters
    ----------
    records : sequence of DesignRecord or dict
        Design records (or dicts of a ``"design"`` label and metric values; None or missing when
        failed).
    reference : str
        ``"paper-table-2"``: Oval et al. (2018), Table 2, designs ``"0"`` .. ``"15"``.

    Returns
    -------
    dict
        ``{"reference", "designs", "matched", "metrics": {name: entry}}``, with one entry for each
        of ``C, S, L, L_relative, M1, M2, M3``::

            {"compared_with": "L",             # the reference's column
             "ours_range": [min, max], "ours_mean", "ours_std", "ours_n",
             "paper_range": [min, max], "paper_mean", "paper_std", "paper_n",
             "spearman": rho, "p_value": p,    # None with < 3 pairs or a constant side
             "pairs": n,                       # designs in both, with a value in both
             "note": "..."}                    # only for L and L_relative (units differ)

        Means and ranges are over all designs with a value on each side (the paper's over its
        16), standard deviations are sample ones. All values are plain floats (JSON-able).

    Examples
    --------
    >>> fid = fidelity([{"design": "7", "M1": 1.0}, {"design": "3", "M1": 2.0},
    ...                 {"design": "15", "M1": 3.0}, {"design": "x", "M1": 9.0}])
    >>> m1 = fid["metrics"]["M1"]
    >>> m1["spearman"], m1["pairs"], m1["ours_range"], m1["paper_range"]
    (1.0, 3, [1.0, 9.0], [610.0, 968.0])
    """
    table = reference_table(reference)
    records = [_flat(r) for r in records]
    labels = [_label(r.get("design")) for r in records]
    metrics: dict[str, Any] = {}
    for name, column in _PAPER_COLUMNS.items():
        paper_name = _PAPER_NAMES[column]
        paper = table[paper_name]
        ours = {lab: x for lab, r in zip(labels, records) if (x := finite_number(r.get(name))) is not None}
        pairs = [(ours[lab], paper[lab]) for lab in dict.fromkeys(labels) if lab in ours and lab in paper]
        rho, p = _spearman([a for a, _ in pairs], [b for _, b in pairs])
        mine = _stats([finite_number(r.get(name)) for r in records if finite_number(r.get(name)) is not None])
        theirs = _stats(list(paper.values()))
        entry = {"compared_with": paper_name}
        entry.update({f"ours_{k}": v for k, v in mine.items()})
        entry.update({f"paper_{k}": v for k, v in theirs.items()})
        entry.update({"spearman": rho, "p_value": p, "pairs": len(pairs)})
        if name in _NOTES:
            entry["note"] = _NOTES[name]
        metrics[name] = entry
    matched = sorted({lab for lab in labels if lab in table["C"]}, key=lambda s: (len(s), s))
    return {"reference": reference, "designs": len(records), "matched": matched, "metrics": metrics}


def _fmt(value: float | None, spec: str) -> str:
    return "–" if value is None else format(value, spec)


def _fmt_mean_std(mean: float | None, std: float | None, spec: str) -> str:
    if mean is None:
        return "–"
    return format(mean, spec) if std is None else f"{format(mean, spec)} ± {format(std, spec)}"


def _fmt_range(r: list | None, spec: str) -> str:
    return "–" if not r else f"{format(r[0], spec)} – {format(r[1], spec)}"


def fidelity_rows(fid: dict) -> tuple[list[str], list[list[str]]]:
    """Header and formatted rows of the fidelity table (shared by Markdown and HTML)."""
    header = ["metric", "vs paper", "our range", "paper range", "our mean ± std",
              "paper mean ± std", "Spearman ρ", "pairs"]
    rows = []
    for name, e in fid["metrics"].items():
        spec = _FORMATS.get(name, ".4g")
        # the paper's column keeps its own format (its L is dimensionless, 2 decimals)
        pspec = _FORMATS.get(e["compared_with"], ".4g")
        rows.append([
            name, e["compared_with"], _fmt_range(e["ours_range"], spec), _fmt_range(e["paper_range"], pspec),
            _fmt_mean_std(e["ours_mean"], e["ours_std"], spec),
            _fmt_mean_std(e["paper_mean"], e["paper_std"], pspec),
            _fmt(e["spearman"], ".2f"), str(e["pairs"]),
        ])
    return header, rows


def fidelity_markdown(fid: dict) -> str:
    """The fidelity comparison as a small Markdown table.

    Examples
    --------
    >>> fid = fidelity([{"design": d, "M1": m} for d, m in [("7", 600.0), ("3", 700.0), ("15", 950.0)]])
    >>> for line in fidelity_markdown(fid).splitlines():
    ...     if line.startswith("| M"):
    ...         print(line)
    | M1 | M1 | 600 – 950 | 610 – 968 | 750 ± 180 | 758 ± 95 | 1.00 | 3 |
    | M2 | M2 | – | 1284 – 1969 | – | 1570 ± 191 | – | 0 |
    | M3 | M3 | – | 2106 – 2798 | – | 2449 ± 194 | – | 0 |
    """
    header, rows = fidelity_rows(fid)
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join([":---"] * 2 + ["---:"] * (len(header) - 2)) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    notes = [f"{name}: {e['note']}" for name, e in fid["metrics"].items() if e.get("note")]
    text = "\n".join(lines)
    if notes:
        text += "\n\n" + "; ".join(notes) + "."
    text += (f"\n\nReference: {fid['reference']}; {len(fid['matched'])} of {fid['designs']} designs matched by "
             "label; Spearman over the designs with a value on both sides; sample standard deviations.")
    return text + "\n"
