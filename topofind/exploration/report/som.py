"""The self-organising map of a study's designs, as the paper's Figure 15 (``som.png``).

A criterion that is numerically zero for every design (a flat study's C, say: 1e-17 of noise) is
drawn as zero, not normalised into full-height bars of noise.
"""

from __future__ import annotations

import os
import tempfile
import textwrap
from pathlib import Path
from typing import Sequence

import numpy as np

from ..records import DesignRecord
from .gallery import new_figure, save_png
from .values import TIE, as_records

__all__ = ["complete_designs", "draw_study_som"]


def _placeholder(path: Path, message: str, dpi: int) -> Path:
    fig = new_figure(6.0, 3.0)
    fig.text(0.5, 0.62, "No self-organising map", ha="center", va="center", fontsize=14,
             fontweight="bold", parse_math=False)
    fig.text(0.5, 0.42, "\n".join(textwrap.wrap(message, 60)), ha="center", va="top", fontsize=9,
             color="#444444", parse_math=False)
    return save_png(fig, path, dpi)


def complete_designs(records: Sequence[DesignRecord], metrics: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """The metric vectors ``(n, d)`` and labels of the designs with every metric present (a value
    within `TIE` of zero as 0)."""
    rows, labels = [], []
    for r in as_records(records):
        xs = [r.value(m) for m in metrics]
        if all(x is not None for x in xs):
            rows.append(xs)
            labels.append(r.design)
    data = np.array(rows, float).reshape(len(rows), len(metrics))
    data[np.abs(data) <= TIE] = 0.0  # numerically zero: zero, so the map neither ranks nor scales noise
    return data, labels


def draw_study_som(records: Sequence[DesignRecord], path: str | os.PathLike, metrics: Sequence[str], seed: int = 0,
                   *, iterations: int | None = None, dpi: int = 150) -> Path:
    """Figure 15: the self-organising map of the designs with every metric present, as a PNG.

    Trains `topofind.som.train_som` (seeded) on those designs' metric vectors and draws it with
    `topofind.som.save_som`. With fewer than 3 complete designs (no map to speak of) a placeholder
    image says why instead.

    Parameters
    ----------
    records : sequence of DesignRecord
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


