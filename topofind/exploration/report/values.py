"""Values as the report shows them: number formats, ranks, column statistics, the records.

Ranks: 1 is the lowest value (the best: every metric is to be minimised, except those of
``topofind.metrics.topology.HIGHER_IS_BETTER``, two_colourable, ranked highest first); values within
`TIE` of each other (relative, or absolute below 1) share the smaller rank ("min" ranking);
missing values (failed design or condition) are shown as "–" and not ranked. A value within `TIE`
of zero is numerically zero: shown as 0 (never "-0.000"). The paper's own ties (e.g. C = 0.016
for designs 3, 7 and 8, ranked 16, 15, 14) were broken on unrounded values; ours are ranked on
the values as stored.

Standard deviation: the *sample* one (``ddof=1``). The paper's Table 2 rows ``mean`` and
``st. dev.`` settle it: from its own sixteen rows, the sample std gives 0.004, 0.054, 0.07, 95, 191,
194 and the population std 0.004, 0.052, 0.07, 92, 185, 188; the paper prints 0.004, 0.053, 0.07,
95, 191, 194 (its S presumably from unrounded values): the masses match the sample std exactly.
"""

from __future__ import annotations

import re
from typing import Any, Sequence

import numpy as np

from ..fidelity import finite_number as number
from ..records import DesignRecord

__all__ = ["MISSING", "FORMATS", "DEFAULT_UNITS", "TIE", "format_value", "rank_values", "column_stats",
           "as_records", "number", "is_mass", "units"]

MISSING = "–"  # en dash, as in the paper's tables

#: Number formats of the known metrics; a mass "M<k>" is in integer tonnes, others 4 significant.
FORMATS = {"C": ".3f", "S": ".3f", "L": ".2f", "L_relative": ".2f", "two_colourable": ".0f", "strips_to_delete": ".0f"}
DEFAULT_UNITS = {"C": "-", "S": "-", "L": "m", "L_relative": "-", "two_colourable": "-", "strips_to_delete": "-"}

#: Values closer than this (relative to their size, absolute below 1) are equal: they share a rank.
TIE = 1e-12

_MASS = re.compile(r"^M\d+$")


def is_mass(metric: str) -> bool:
    """A support condition's mass column ("M1", "M2", ...)."""
    return bool(_MASS.match(metric))


def _spec(metric: str) -> str:
    return ".0f" if is_mass(metric) else FORMATS.get(metric, ".4g")


def format_value(value: Any, metric: str) -> str:
    """A metric value as printed in the tables ("–" when missing, 0 when numerically zero).

    Examples
    --------
    >>> format_value(0.01234, "C"), format_value(714.4, "M1"), format_value(0.271, "L"), format_value(None, "S")
    ('0.012', '714', '0.27', '–')
    >>> format_value(-3e-17, "C")
    '0.000'
    """
    x = number(value)
    if x is None:
        return MISSING
    return format(0.0 if abs(x) <= TIE else x, _spec(metric))


def rank_values(values: Sequence[Any], higher_is_better: bool = False) -> list[int | None]:
    """Ranks, 1 = lowest (the highest with ``higher_is_better``); values within `TIE` share the
    smaller rank; missing values get None.

    Examples
    --------
    >>> rank_values([3.0, 1.0, None, 3.0, 2.0])
    [3, 1, None, 3, 2]
    >>> rank_values([1e-17, 3e-17, 2e-17])     # numerical noise about zero: one rank
    [1, 1, 1]
    >>> rank_values([0, 1, 1, None], higher_is_better=True)   # two_colourable: 1 first
    [3, 1, 1, None]
    """
    if higher_is_better:
        return rank_values([None if (x := number(v)) is None else -x for v in values])
    xs = [number(v) for v in values]
    present = np.sort([x for x in xs if x is not None])
    # the rank of x is 1 + how many values are lower by more than the tie tolerance
    return [None if x is None else int(np.searchsorted(present, x - TIE * max(1.0, abs(x)), side="left")) + 1
            for x in xs]


def column_stats(values: Sequence[Any]) -> tuple[float | None, float | None]:
    """Mean and *sample* standard deviation (``ddof=1``, as the paper) of the present values.

    The std is None with fewer than two values, both are None with none.

    Examples
    --------
    >>> column_stats([1.0, 2.0, None, 6.0])
    (3.0, 2.6457513110645907)
    """
    xs = np.array([x for v in values if (x := number(v)) is not None], float)
    if len(xs) == 0:
        return None, None
    return float(xs.mean()), (float(xs.std(ddof=1)) if len(xs) >= 2 else None)


def as_records(records: Sequence[Any]) -> list[DesignRecord]:
    """The records as `DesignRecord` (a dict is read as design.json holds one, with its drawings)."""
    return [r if isinstance(r, DesignRecord) else DesignRecord.from_dict(r) for r in records]


def units(metrics: Sequence[str], given: dict | None) -> dict[str, str]:
    """Each column's unit: the ``given`` ones, else the defaults (masses in t)."""
    out = {m: ("t" if is_mass(m) else DEFAULT_UNITS.get(m, "")) for m in metrics}
    out.update({k: str(v) for k, v in (given or {}).items()})
    return out
