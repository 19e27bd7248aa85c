"""Drawing a form-found network: plan (form diagram) and 3-D view, edge forces as line widths.

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.relaxation import PolyMesh
>>> from topofind.formfinding import thrust_network
>>> tn = thrust_network(PolyMesh.grid(4, 4, size=(8.0, 8.0)), target_height=2.0)
>>> out = pathlib.Path(tempfile.mkdtemp()) / "tna.png"
>>> draw_network(tn.vertices, tn.edges, tn.forces, out, supports=tn.supports)
>>> out.stat().st_size > 0
True
"""

from __future__ import annotations

import numpy as np

__all__ = ["draw_network"]


def draw_network(vertices, edges, forces, path, supports=None, title: str | None = None, max_width: float = 4.0) -> None:
    """Plan and 3-D view; width ∝ |force|, blue = compression, red = tension (.png or .svg)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    from topofind.relaxation.draw import save_figure

    X = np.asarray(vertices, float)
    E = np.asarray(edges, dtype=np.int64)
    f = np.asarray(forces, float)
    fmax = float(np.abs(f).max()) if len(f) else 0.0
    widths = 0.2 + max_width * np.abs(f) / (fmax or 1.0)
    if len(E) > 20000:
        widths = widths * 0.3
    colors = np.where(f < 0, "tab:blue", "tab:red")
    seg = np.stack([X[E[:, 0]], X[E[:, 1]]], axis=1)
    fig = Figure(figsize=(12, 6))
    ax = fig.add_subplot(1, 2, 1)
    ax.add_collection(LineCollection(seg[:, :, :2], colors=colors, linewidths=widths))
    if supports is not None and np.any(supports):
        s = np.asarray(supports)
        s = np.flatnonzero(s) if s.dtype == bool else s
        ax.plot(X[s, 0], X[s, 1], "^", color="k", ms=3)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title(f"form diagram (plan); max |force| {fmax:.3g} kN")
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    ax3.add_collection3d(Line3DCollection(seg, colors=colors, linewidths=widths))
    lo, hi = X.min(axis=0), X.max(axis=0)
    mid, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 1e-9)
    ax3.set_xlim(mid[0] - half, mid[0] + half)
    ax3.set_ylim(mid[1] - half, mid[1] + half)
    ax3.set_zlim(mid[2] - half, mid[2] + half)
    ax3.set_title("3-D network")
    fig.suptitle(title or "form finding (blue: compression, red: tension; width ∝ |force|)")
    save_figure(fig, path)
