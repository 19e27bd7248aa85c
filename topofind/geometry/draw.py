"""The paper's Figure 3 sequence in one matplotlib picture (Agg backend, PNG or SVG).

(a) triangulation, (b) skeleton (S and C points), (c) pruning, (d) grafting (B points),
(e) closing, (f) the extracted coarse mesh with its singularities marked by valence.
"""

from __future__ import annotations

import os

import numpy as np

from topofind.engine.attributes import edge_polylines
from topofind.errors import InputError

__all__ = ["draw_decomposition", "draw_coarse_mesh", "label_coarse", "LABELS"]

#: what ``--labels`` writes on a coarse mesh: vertex keys, or vertex keys and half-edges
LABELS = ("vertices", "halfedges")

_S = dict(color="#d62728", s=36, zorder=5)
_B = dict(color="#1f77b4", s=18, zorder=5)
_C = dict(color="#2ca02c", s=30, zorder=5, marker="s")


def _boundary(ax, dom):
    for loop in dom.loops():
        c = np.vstack([loop, loop[:1]])
        ax.plot(c[:, 0], c[:, 1], color="black", lw=1.0, zorder=3)
    if len(dom.points):
        ax.scatter(dom.points[:, 0], dom.points[:, 1], color="black", marker="x", s=30, zorder=6)


def label_coarse(ax, mesh, labels: str | None) -> None:
    """Write the vertex keys (``"vertices"``) and also every half-edge ``u,v`` inside its face
    (``"halfedges"``) on a plan of a coarse mesh; nothing for None."""
    if not labels:
        return
    if labels not in LABELS:
        raise InputError(f"--labels {labels}: use one of {', '.join(LABELS)}")
    for v in mesh.vertices():
        p = mesh.vertex[v]["xyz"]
        ax.annotate(str(v), (p[0], p[1]), textcoords="offset points", xytext=(3, 3), fontsize=7,
                    color="#08306b", zorder=8)
    if labels == "halfedges":
        for f, cycle in mesh.face.items():
            pts = np.array([mesh.vertex[v]["xyz"][:2] for v in cycle], float)
            c = pts.mean(axis=0)
            for i, (u, v) in enumerate(zip(cycle, cycle[1:] + cycle[:1])):
                m = 0.5 * (pts[i] + pts[(i + 1) % len(cycle)])
                q = m + 0.3 * (c - m)  # inside the face the half-edge belongs to
                ax.text(q[0], q[1], f"{u},{v}", fontsize=5, color="#7f2704", ha="center", va="center", zorder=8)


def draw_coarse_mesh(mesh, path: str | os.PathLike, labels: str | None = "vertices", title: str | None = None) -> None:
    """A plan of a coarse mesh (faces, singularities by valence, poles) with its labels, atomically."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    from topofind.formats.atomic import atomic_write

    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in (".png", ".svg"):
        raise InputError(f"--draw {path}: use a .png or .svg file")
    fig, ax = plt.subplots(figsize=(9, 9))
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    _coarse_panel(ax, mesh, labels)
    ax.set_title(title or f"V={mesh.number_of_vertices()} E={mesh.number_of_edges()} F={mesh.number_of_faces()}, "
                 f"chi={mesh.euler()}", fontsize=11)
    fig.tight_layout()
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format=ext[1:], dpi=130)
    plt.close(fig)


def _coarse_panel(ax, mesh, labels: str | None) -> None:
    """Faces shaded, edges (curved where the mesh has them), singularities by valence, poles."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Polygon as MPoly

    from topofind.engine.topology import singularities

    for fk in mesh.faces():
        pts = np.array([mesh.vertex[v]["xyz"][:2] for v in mesh.face[fk]])
        color = "#fde0c5" if mesh.is_pseudo_quad(fk) else "#dbe9f6"
        ax.add_patch(MPoly(pts, closed=True, facecolor=color, edgecolor="none", zorder=1))
    polys = [np.asarray(p) for p in edge_polylines(mesh).values()]
    if not polys:
        polys = [np.array([mesh.vertex[u]["xyz"][:2], mesh.vertex[v]["xyz"][:2]]) for u, v in mesh.edges()]
    ax.add_collection(LineCollection(polys, colors="#333333", lw=1.2, zorder=3))
    V = np.array([mesh.vertex[v]["xyz"][:2] for v in mesh.vertices()])
    ax.scatter(V[:, 0], V[:, 1], s=8, color="#333333", zorder=4)
    palette = {2: "#2ca02c", 3: "#1f77b4", 5: "#d62728", 6: "#9467bd"}
    for v, (where, k) in singularities(mesh).items():
        p = mesh.vertex[v]["xyz"]
        col = palette.get(k, "#e377c2")
        ax.scatter([p[0]], [p[1]], s=60, color=col, zorder=6, edgecolor="black", lw=0.5)
        if not labels:  # the valence where no key is written
            ax.annotate(str(k), (p[0], p[1]), textcoords="offset points", xytext=(4, 4), fontsize=8, color=col, zorder=7)
    for v in mesh.poles():
        p = mesh.vertex[v]["xyz"]
        ax.scatter([p[0]], [p[1]], s=70, color="#ff7f0e", marker="*", zorder=6, edgecolor="black", lw=0.5)
    label_coarse(ax, mesh, labels)
    lo, hi = V.min(axis=0), V.max(axis=0)
    pad = 0.04 * max(float(np.max(hi - lo)), 1e-9)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)


def draw_decomposition(dec, path: str | os.PathLike, title: str | None = None, labels: str | None = None) -> None:
    """Render the six stages of a `Decomposition` to ``path`` (.png or .svg), atomically.

    ``labels`` (``"vertices"`` or ``"halfedges"``) writes the coarse mesh's keys on panel (f).
    """
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    from topofind.formats.atomic import atomic_write

    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in (".png", ".svg"):
        raise InputError(f"--draw {path}: use a .png or .svg file")
    dom, tr, sk, mesh = dec.domain, dec.triangulation, dec.skeleton, dec.mesh
    xy = tr.samples.xy
    S = sk.centre[sk.s_nodes] if sk.s_nodes else np.zeros((0, 2))
    C = xy[sk.c_points] if sk.c_points else np.zeros((0, 2))
    Bv = sk.b_points
    B = xy[Bv] if Bv else np.zeros((0, 2))
    all_br = [b.polyline for b in sk.branches]
    kept_br = [b.polyline for b in sk.branches if b.kept]
    graft_segs = [np.array([sk.centre[c], xy[v]]) for c, gl in sk.grafts.items() for _, v in gl]
    rung_xy = sk.centre[list(sk.rungs)] if sk.rungs else np.zeros((0, 2))

    lo, hi = xy.min(axis=0), xy.max(axis=0)
    aspect = (hi[1] - lo[1]) / max(hi[0] - lo[0], 1e-12)
    w = 15.0
    h = min(max(2 * (w / 3) * aspect + 1.2, 5.0), 16.0)
    fig, axes = plt.subplots(2, 3, figsize=(w, h))
    names = ["(a) triangulation", "(b) skeleton", "(c) pruning", "(d) grafting", "(e) closing", "(f) extraction"]
    for ax, name in zip(axes.ravel(), names):
        ax.set_aspect("equal")
        ax.set_title(name, fontsize=11)
        ax.set_xticks([])
        ax.set_yticks([])
        pad = 0.03 * max(hi - lo)
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        _boundary(ax, dom)
    a, b, c, d, e, f = axes.ravel()
    a.triplot(xy[:, 0], xy[:, 1], tr.tri, color="#7f7f7f", lw=0.35)
    a.scatter(xy[:, 0], xy[:, 1], s=2, color="black", zorder=4)

    b.add_collection(LineCollection(all_br, colors="#9467bd", lw=1.2))
    for ax in (b, c, d, e):
        ax.scatter(S[:, 0], S[:, 1], **_S, label="S")
    for ax in (b, c, d, e):
        if len(C):
            ax.scatter(C[:, 0], C[:, 1], **_C, label="C")
    c.add_collection(LineCollection(kept_br, colors="#9467bd", lw=1.6))
    for ax in (d, e):
        ax.add_collection(LineCollection(kept_br, colors="#9467bd", lw=1.6))
        ax.add_collection(LineCollection(graft_segs, colors="#ff7f0e", lw=1.2))
        ax.scatter(B[:, 0], B[:, 1], **_B, label="B")
        if len(rung_xy):
            ax.scatter(rung_xy[:, 0], rung_xy[:, 1], color="#8c564b", s=20, marker="D", zorder=5, label="guard")
    # closing: boundary pieces between consecutive splits, alternating colours
    pieces = [ed[2] for ed in dec.graph.edges if ed is not None and ed[3] == "boundary"]
    e.add_collection(LineCollection(pieces, colors=["#17becf", "#bcbd22"] * (len(pieces) // 2 + 1), lw=3.0, zorder=2))
    b.legend(loc="upper right", fontsize=8, framealpha=0.8)
    d.legend(loc="upper right", fontsize=8, framealpha=0.8)

    # (f) the coarse mesh with its curved edges; faces shaded, singularities by valence
    _coarse_panel(f, mesh, labels)
    f.set_xlim(lo[0] - pad, hi[0] + pad)
    f.set_ylim(lo[1] - pad, hi[1] + pad)
    nq = sum(1 for k in mesh.faces() if mesh.face_kind(k) == "quad")
    f.set_title(
        f"(f) extraction: V={mesh.number_of_vertices()} E={mesh.number_of_edges()} F={mesh.number_of_faces()} "
        f"({nq} quads), chi={mesh.euler()}",
        fontsize=10,
    )
    fig.suptitle(title or f"{dom.name}: medial-axis decomposition (spacing {tr.samples.spacing:.3g})", fontsize=13)
    fig.tight_layout()
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format=ext[1:], dpi=110)
    plt.close(fig)
