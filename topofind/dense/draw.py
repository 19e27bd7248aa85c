"""Drawing a dense mesh (matplotlib, Agg backend): plan view and 3-D view, singular vertices in
magenta, pole triangles shaded, the coarse edges drawn over the dense ones.

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.engine.examples import topology_0
>>> from topofind.dense import densify
>>> path = pathlib.Path(tempfile.mkdtemp()) / "dense.png"
>>> draw_dense(densify(topology_0(), density=2), path)
>>> path.stat().st_size > 0
True
"""

from __future__ import annotations

import os

import numpy as np

from topofind.errors import InputError
from topofind.polygons import FaceList, unique_edges

__all__ = ["draw_dense", "MAGENTA", "draw_mesh_views"]

MAGENTA = "#e6007e"
_MAX_3D_EDGES = 60_000  # beyond this the 3-D view draws every k-th edge (the plan view draws all)


def _edge_segments(vertices, indices, offsets):
    """Every edge as a segment, (E, 2, 3)."""
    return vertices[unique_edges(FaceList(indices, offsets))[0]]


def draw_mesh_views(
    vertices,
    indices,
    offsets,
    path,
    *,
    face_singular=None,
    vertex_singular=None,
    shaded=None,
    overlay=(),
    title: str = "",
    labels=(),
) -> None:
    """Plan + 3-D views of a polygon mesh given in compressed form, written atomically.

    Parameters
    ----------
    vertices : (V, 3) array
    indices, offsets : face i is ``indices[offsets[i]:offsets[i + 1]]``
    face_singular, vertex_singular : boolean arrays, drawn in magenta
    shaded : boolean face array, drawn in a light orange (pole fans)
    overlay : polylines ((k, 3) arrays) drawn thick over the mesh (coarse edges)
    labels : (point, text) pairs written in the plan (the coarse vertex keys)
    path : .png or .svg
    """
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PolyCollection
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    from topofind.formats.atomic import atomic_write

    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in (".png", ".svg"):
        raise InputError(f"{path}: draw to a .png or .svg file")
    V = np.asarray(vertices, float)
    indices = np.asarray(indices, np.int64)
    offsets = np.asarray(offsets, np.int64)
    nf = len(offsets) - 1
    fs = np.zeros(nf, bool) if face_singular is None else np.asarray(face_singular, bool)
    vs = np.zeros(len(V), bool) if vertex_singular is None else np.asarray(vertex_singular, bool)
    sh = np.zeros(nf, bool) if shaded is None else np.asarray(shaded, bool)

    fig = plt.figure(figsize=(14, 7))
    ax = fig.add_subplot(1, 2, 1)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])

    colour = np.where(fs, MAGENTA, np.where(sh, "#fdd0a2", "#dbe9f6"))
    special = np.flatnonzero(fs | sh)
    if len(special):
        polys = [V[indices[offsets[i] : offsets[i + 1]], :2] for i in special]
        ax.add_collection(PolyCollection(polys, facecolors=list(colour[special]), edgecolors="none", alpha=0.7, zorder=1))
    seg = _edge_segments(V, indices, offsets)
    lw = 0.3 if len(seg) > 20_000 else 0.6
    ax.add_collection(LineCollection(seg[:, :, :2], colors="#4a6fa5", lw=lw, zorder=2))
    for pl in overlay:
        pl = np.asarray(pl, float)
        ax.plot(pl[:, 0], pl[:, 1], color="#222222", lw=1.4, zorder=3)
    if vs.any():
        ax.scatter(V[vs, 0], V[vs, 1], s=18, color=MAGENTA, zorder=4, edgecolor="black", lw=0.3)
    for p, text in labels:
        ax.annotate(text, (p[0], p[1]), textcoords="offset points", xytext=(3, 3), fontsize=7, color="#08306b",
                    zorder=6)
    lo, hi = V[:, :2].min(axis=0), V[:, :2].max(axis=0)
    pad = 0.03 * max(float(np.max(hi - lo)), 1e-9)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_title("plan", fontsize=11)

    step = max(1, len(seg) // _MAX_3D_EDGES)
    ax3.add_collection3d(Line3DCollection(seg[::step], colors="#4a6fa5", lw=0.3))
    for pl in overlay:
        pl = np.asarray(pl, float)
        ax3.plot(pl[:, 0], pl[:, 1], pl[:, 2], color="#222222", lw=1.2)
    if vs.any():
        ax3.scatter(V[vs, 0], V[vs, 1], V[vs, 2], s=14, color=MAGENTA, depthshade=False)
    if fs.any():
        c = np.add.reduceat(V[indices], offsets[:-1], axis=0) / np.diff(offsets)[:, None]
        ax3.scatter(c[fs, 0], c[fs, 1], c[fs, 2], s=8, color=MAGENTA, marker="s", depthshade=False)
    lo3, hi3 = V.min(axis=0), V.max(axis=0)
    size = max(float(np.max(hi3 - lo3)), 1e-9)
    flat = 0.02 * size  # a flat mesh gets a thin box rather than a magnified z axis
    if hi3[2] - lo3[2] < flat:
        mid = 0.5 * (hi3[2] + lo3[2])
        lo3[2], hi3[2] = mid - flat / 2, mid + flat / 2
    ax3.set_xlim(lo3[0], hi3[0])
    ax3.set_ylim(lo3[1], hi3[1])
    ax3.set_zlim(lo3[2], hi3[2])
    span = np.maximum(hi3 - lo3, 1e-9 * size)
    ax3.set_box_aspect(tuple(span / span.max()))
    ax3.set_title("3-D" + (f" (every {step}th edge)" if step > 1 else ""), fontsize=11)
    fig.suptitle(title, fontsize=12)
    fig.tight_layout()
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format=ext[1:], dpi=110)
    plt.close(fig)


def draw_dense(dense, path: str | os.PathLike, title: str | None = None, labels: bool = False) -> None:
    """Render a `DenseMesh` to ``path`` (.png or .svg), atomically.

    Singular vertices (irregular valence or poles) are magenta; pole triangles are shaded; the
    coarse edges (dense polyedges of ``coarse_edge_map``) are drawn thick; with ``labels`` the
    coarse vertex keys are written at their dense vertices.
    """
    indices, offsets = dense.face_offsets()
    shaded = np.zeros(dense.number_of_faces(), bool)
    shaded[len(dense.quads) :] = True
    overlay = [dense.vertices[chain] for (u, v), chain in dense.coarse_edge_map.items() if u < v]
    if title is None:
        title = (
            f"dense mesh: V={dense.number_of_vertices()} E={dense.number_of_edges()} "
            f"F={dense.number_of_faces()} ({len(dense.triangles)} triangles), "
            f"densities {[dense.densities[k] for k in sorted(dense.densities)]}"
        )
    draw_mesh_views(
        dense.vertices, indices, offsets, path,
        vertex_singular=dense.vertex_singular(), shaded=shaded, overlay=overlay, title=title,
        labels=[(dense.vertices[d], str(c)) for c, d in dense.coarse_vertex_map.items()] if labels else (),
    )
