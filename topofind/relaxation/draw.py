"""Drawing a relaxed mesh: plan view and 3-D view side by side (matplotlib, Agg backend).

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.polygons import PolyMesh
>>> from topofind.relaxation.smoothing import relax
>>> m = PolyMesh.grid(4, 4)
>>> r = relax(m, iterations=2)
>>> out = pathlib.Path(tempfile.mkdtemp()) / "relaxed.png"
>>> draw_relaxation(m, r, out)
>>> out.stat().st_size > 0
True
"""

from __future__ import annotations

import io
import os

import numpy as np

from topofind.errors import InputError

__all__ = ["draw_relaxation", "save_figure"]


def save_figure(fig, path) -> None:
    """Render ``fig`` to memory, then write it atomically (.png or .svg by extension)."""
    from topofind.formats.atomic import write_bytes_atomic

    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in (".png", ".svg"):
        raise InputError(f"{path}: drawings are .png or .svg files")
    buf = io.BytesIO()
    fig.savefig(buf, format=ext[1:], dpi=150)
    try:
        write_bytes_atomic(path, buf.getvalue())
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None


def _segments(X, edges):
    return np.stack([X[edges[:, 0]], X[edges[:, 1]]], axis=1)


def draw_relaxation(mesh, result, path, title: str | None = None, before: bool = True) -> None:
    """Plan (before in grey, after in black; fixed vertices red, sliding ones blue) and 3-D view.

    Parameters
    ----------
    mesh : PolyMesh (its vertices are the positions before relaxation)
    result : RelaxResult
    path : .png or .svg
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    X0 = mesh.vertices
    X = result.vertices
    E = mesh.edges
    lw = 0.6 if len(E) < 5000 else 0.15
    fig = Figure(figsize=(12, 6))
    ax = fig.add_subplot(1, 2, 1)
    if before:
        ax.add_collection(LineCollection(_segments(X0[:, :2], E), colors="0.75", linewidths=lw))
    ax.add_collection(LineCollection(_segments(X[:, :2], E), colors="k", linewidths=lw))
    if len(result.boundary):
        ax.plot(X[result.boundary, 0], X[result.boundary, 1], ".", color="tab:blue", ms=2)
    if len(result.fixed):
        ax.plot(X[result.fixed, 0], X[result.fixed, 1], "o", color="tab:red", ms=4)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title("plan (grey: before)")
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    ax3.add_collection3d(Line3DCollection(_segments(X, E), colors="k", linewidths=lw))
    lo, hi = X.min(axis=0), X.max(axis=0)
    mid, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 1e-9)
    ax3.set_xlim(mid[0] - half, mid[0] + half)
    ax3.set_ylim(mid[1] - half, mid[1] + half)
    ax3.set_zlim(mid[2] - half, mid[2] + half)
    ax3.set_title("3-D")
    fig.suptitle(
        title
        or f"relaxation: {result.iterations} iterations ({result.stop_reason}), max move {result.max_move:.3g}"
    )
    save_figure(fig, path)
