"""Remap an edited coarse mesh onto the design: its boundary on the domain's boundary.

Rules move and merge vertices, and insert new ones on straight coarse edges: after a strip
collapse a boundary edge of the coarse mesh may cut straight across a curved boundary (the Reading
Room circle), and the dense mesh built on it folds when the relaxation slides its boundary back
onto the curve. `fit_boundary` maps every coarse boundary loop onto its domain loop (paper §3.2:
the coarse mesh is remapped before densification): each boundary vertex moves to its closest point
on the loop, and each boundary edge gets the stretch of the loop between its two ends as its
``edge_polylines`` entry, so that densification follows the curve. Interior vertices keep the positions the rules gave them
(docs/algorithms.md §0.2: initial guesses, settled by the relaxation of the dense mesh): re-placing them
by a harmonic map was tried and pulled vertices into the openings (a harmonic map knows nothing of
holes), giving five times more folded faces on the British Museum's sixteen designs.

Examples
--------
>>> import numpy as np
>>> from topofind.engine.examples import grid
>>> m = grid(2, 2, size=1.0)          # a 2 x 2 square, boundary vertices on the square's outline
>>> t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
>>> circle = np.column_stack([1 + 1.2 * np.cos(t), 1 + 1.2 * np.sin(t)])
>>> fitted = fit_boundary(m, [circle], tolerance=0.5)
>>> r = [float(np.hypot(*(np.array(fitted.xyz(k)[:2]) - 1))) for k in fitted.vertex if fitted.is_boundary_vertex(k)]
>>> round(min(r), 4), round(max(r), 4)
(1.2, 1.2)
>>> len(fitted.attributes["edge_polylines"])      # the 8 boundary edges follow the circle
8
"""

from __future__ import annotations

import numpy as np

from topofind.engine.attributes import EDGE_POLYLINES, EDGE_POLYLINES_3D, SURFACE_XYZ, XYZ, edge_polylines

__all__ = ["fit_boundary"]


def _closest_on_loop(loop: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest points of ``P`` on the closed polyline ``loop``: (points, arc-length parameters, distances)."""
    A = loop
    B = np.roll(loop, -1, axis=0)
    AB = B - A
    L2 = np.maximum((AB**2).sum(axis=1), 1e-300)
    t = np.clip(((P[:, None, :] - A[None]) * AB[None]).sum(axis=2) / L2[None], 0.0, 1.0)
    Q = A[None] + t[..., None] * AB[None]
    d = np.linalg.norm(P[:, None, :] - Q, axis=2)
    i = d.argmin(axis=1)
    seg = np.sqrt(L2)
    s0 = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
    rows = np.arange(len(P))
    return Q[rows, i], s0[i] + t[rows, i] * seg[i], d[rows, i]


def _arc(loop: np.ndarray, s0: float, s1: float, direction: int) -> np.ndarray:
    """The polyline along ``loop`` from parameter s0 to s1, going ``direction`` (+1: the loop's own)."""
    if direction < 0:  # backwards from s0 to s1 is forwards from s1 to s0, reversed
        return _arc(loop, s1, s0, 1)[::-1]
    closed = np.vstack([loop, loop[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
    perimeter = float(s[-1])
    length = (s1 - s0) % perimeter
    offset = (s[:-1] - s0) % perimeter
    inside = (offset > 0) & (offset < length)
    pts = loop[inside][np.argsort(offset[inside])]

    def at(t):
        return np.array([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])])

    return np.vstack([at(s0), pts, at(s1)])


def fit_boundary(mesh, loops, tolerance: float | None = None):
    """A copy of ``mesh`` with its boundary on the domain ``loops`` (plan polylines, closed).

    Parameters
    ----------
    mesh : QuadMesh
    loops : list of (k, 2) arrays, or of `topofind.geometry.curves.CurveLoop`
        The domain's boundary loops, in the coordinates of the mesh's ``xyz`` (plan, or (u, v)).
        On a true curve the vertices go to their exact closest point on it.
    tolerance : float, optional
        A coarse boundary loop whose vertices lie, on average, further than this from its nearest
        domain loop is left as it is (default: 25 % of the domain's size). Each mesh boundary goes
        to its nearest domain loop; if two would share one, nothing is fitted.

    Returns
    -------
    QuadMesh
        Boundary vertices moved onto their loop, boundary edges with ``edge_polylines`` following
        it; ``surface_xyz`` and ``edge_polylines_3d`` are dropped (they belong to the old
        positions: apply the surface again).
    """
    from topofind.engine.topology import boundary_loops

    exact = [lp if getattr(lp, "exact", False) else None for lp in loops]  # true curves (CurveLoop)
    loops = [np.asarray(lp, float)[:, :2] for lp in loops]
    if not loops:
        return mesh.copy()
    out = mesh.copy()
    allpts = np.vstack(loops)
    size = float(np.ptp(allpts, axis=0).max())
    tol = 0.25 * size if tolerance is None else float(tolerance)
    polylines = {k: v for k, v in edge_polylines(out).items()}
    cycles = boundary_loops(out)
    fits, choice = [], []
    for cycle in cycles:
        P = np.array([out.xyz(k)[:2] for k in cycle], float)
        f = [_closest_on_loop(lp, P) for lp in loops]
        fits.append(f)
        choice.append(int(np.argmin([g[2].mean() for g in f])))
    if len(set(choice)) != len(choice):  # two mesh boundaries on one domain loop: no sound fit
        return out
    for cycle, f, j in zip(cycles, fits, choice):
        Q, s, d = f[j]
        if d.mean() > tol:
            continue
        if exact[j] is not None:  # from the loop's polygon onto the curve itself
            Q = exact[j].closest(Q)
        loop = loops[j]
        perimeter = float(np.linalg.norm(np.roll(loop, -1, axis=0) - loop, axis=1).sum())
        # the direction along the domain loop in which the mesh's boundary goes round once
        forward = float(np.sum((np.roll(s, -1) - s) % perimeter))
        backward = float(np.sum((s - np.roll(s, -1)) % perimeter))
        direction = 1 if abs(forward - perimeter) <= abs(backward - perimeter) else -1
        if min(abs(forward - perimeter), abs(backward - perimeter)) > 1e-6 * perimeter:
            continue  # its vertices do not go round the loop in order (`smooth_edited` re-places them)
        for k, q in zip(cycle, Q):
            z = out.xyz(k)[2] if len(out.xyz(k)) > 2 else 0.0
            out.vertex[k][XYZ] = (float(q[0]), float(q[1]), float(z))
        n = len(cycle)
        for i in range(n):
            u, v = cycle[i], cycle[(i + 1) % n]
            arc = _arc(loop, s[i], s[(i + 1) % n], direction)
            arc[0], arc[-1] = Q[i], Q[(i + 1) % n]
            a, b = (u, v) if u < v else (v, u)
            pts = arc if u < v else arc[::-1]
            polylines[f"{a}-{b}"] = pts.tolist()  # plan points, as the decomposition writes them
            polylines.pop(f"{b}-{a}", None)
    for k in out.vertex:
        out.vertex[k].pop(SURFACE_XYZ, None)
    out.attributes[EDGE_POLYLINES] = polylines
    out.attributes.pop(EDGE_POLYLINES_3D, None)
    return out
