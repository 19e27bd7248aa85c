"""Remap an edited coarse mesh onto the design: its boundary on the domain's boundary.

Rules move and merge vertices, and insert new ones on straight coarse edges: after a strip
collapse a boundary edge of the coarse mesh may cut straight across a curved boundary (the Reading
Room circle), and the dense mesh built on it folds when the relaxation slides its boundary back
onto the curve. `fit_boundary` maps every coarse boundary loop onto its domain loop (paper §3.2:
the coarse mesh is remapped before densification): each boundary vertex moves to its closest point
on the loop, and each boundary edge gets the stretch of the loop between its two ends as its
``edge_polylines`` entry, so that densification follows the curve. The boundary vertices come
out in order round their loop, no two at one point (`order_on_loop`): a strip added along a
boundary polyedge leaves coincident copies there, which no map of the interior could pull apart.
Interior vertices keep the positions the rules gave them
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

__all__ = ["fit_boundary", "order_on_loop"]

KINK_ANGLE = 30.0  # degrees: a loop corner, as the relaxation's default corner_angle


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


def _at(loop: np.ndarray, t) -> np.ndarray:
    """Points of the closed polyline ``loop`` at arc-length parameters ``t``, shape (len(t), 2)."""
    closed = np.vstack([loop, loop[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
    t = np.asarray(t, float) % s[-1]
    return np.column_stack([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])])


def _gaps(s: np.ndarray, direction: int, perimeter: float) -> np.ndarray:
    """Arc lengths from each parameter of ``s`` to the next (cyclically), going ``direction``;
    a difference a rounding error below zero is a zero gap, not a whole turn."""
    g = ((np.roll(s, -1) - s) * direction) % perimeter
    return np.where(g > perimeter * (1 - 1e-9), g - perimeter, g)


def _kinks(loop: np.ndarray, angle: float = KINK_ANGLE) -> np.ndarray:
    """Arc-length parameters of the corners of the closed polyline ``loop``: its vertices where
    it turns by more than ``angle`` degrees (the relaxation pins a vertex at each of them)."""
    e_in = loop - np.roll(loop, 1, axis=0)
    e_out = np.roll(loop, -1, axis=0) - loop
    n_in, n_out = np.linalg.norm(e_in, axis=1), np.linalg.norm(e_out, axis=1)
    cos = np.einsum("ij,ij->i", e_in, e_out) / np.maximum(n_in * n_out, 1e-300)
    s0 = np.concatenate([[0.0], np.cumsum(n_out)[:-1]])
    return s0[cos < np.cos(np.radians(angle))]


def order_on_loop(s, perimeter: float, valence, kinks=(), tol: float = 1e-6) -> tuple[np.ndarray, int]:
    """Arc-length parameters of a boundary cycle on its loop, put in order: ``(s, direction)``.

    The rules leave boundary vertices where their local rewrite puts them: a strip added along a
    boundary polyedge (rule S) leaves two coincident copies at each of its ends, a strip added
    along an edge made interior by an earlier one puts its copies back across them. Pinned so,
    the faces between them have no area or fold, and no map of the interior can undo it. The
    largest set of vertices already in order round the loop (more than ``tol`` x ``perimeter``
    apart) stays where it is; each run of the others is spread evenly between the two kept
    vertices around it, in cycle order. Among the vertices at one point, a corner of the loop (in
    ``kinks``) keeps the one of least valence (a 2-valent corner vertex takes the corner), any
    other point the one of greatest valence (the vertex the other faces hold).

    Parameters
    ----------
    s : (n,) arc-length parameters of the cycle's vertices, in cycle order
    perimeter : the loop's length
    valence : (n,) the vertices' valences
    kinks : parameters of the loop's corners

    Returns
    -------
    s : (n,) the parameters, in order round the loop (``s`` itself when it was)
    direction : +1 when the cycle runs the loop's way, -1 otherwise

    >>> s = np.array([0.0, 1.0, 1.0, 3.0])             # vertices 1 and 2 coincide, 2 holds more faces
    >>> order_on_loop(s, 4.0, [2, 2, 3, 2])[0].tolist()
    [0.0, 0.5, 1.0, 3.0]
    >>> order_on_loop(s, 4.0, [2, 2, 3, 2], kinks=[1.0])[0].tolist()   # a corner: the 2-valent one stays
    [0.0, 1.0, 2.0, 3.0]
    >>> order_on_loop(np.array([0.0, 2.0, 1.0, 3.0]), 4.0, [3, 3, 3, 3])[0].tolist()   # one vertex back
    [0.0, 2.0, 2.5, 3.0]
    """
    s = np.asarray(s, float)
    valence = np.asarray(valence, float)
    n = len(s)
    turns = {d: _gaps(s, d, perimeter).sum() for d in (1, -1)}
    direction = 1 if turns[1] <= turns[-1] else -1
    gap = _gaps(s, direction, perimeter)
    if abs(turns[direction] - perimeter) <= 1e-6 * perimeter and (gap > tol * perimeter).all():
        return s, direction
    kinks = np.asarray(kinks, float)
    corner = np.zeros(n, bool)
    if len(kinks):
        off = np.abs((s[:, None] - kinks[None] + 0.5 * perimeter) % perimeter - 0.5 * perimeter)
        corner = off.min(axis=1) <= tol * perimeter
    # a kept vertex scores 1, and less than 1/n more for the valence it is best kept for
    rank = valence / (valence.max() + 1.0)
    weight = 1.0 + (np.where(corner, 1.0 - rank, rank)) / (n + 1.0)
    keep = _kept_in_order(s, direction, perimeter, weight, tol)
    if len(keep) < 2:
        return s, direction
    out = s.copy()
    position = {v: i for i, v in enumerate(keep)}
    for a_i, a in enumerate(keep):  # the vertices from kept a to the next kept b, evenly between
        b = keep[(a_i + 1) % len(keep)]
        span = ((s[b] - s[a]) * direction) % perimeter or perimeter
        between = []
        v = (a + 1) % n
        while v != b and v not in position:
            between.append(v)
            v = (v + 1) % n
        for k, v in enumerate(between, 1):
            out[v] = (s[a] + direction * span * k / (len(between) + 1)) % perimeter
    return out, direction


def _kept_in_order(s, direction: int, perimeter: float, weight, tol: float) -> list[int]:
    """The cycle's vertices of greatest total ``weight`` that go round the loop in order, more
    than ``tol`` x ``perimeter`` apart (a longest increasing subsequence, tried from every start)."""
    n = len(s)
    best, keep = -1.0, []
    for r in range(n):
        order = np.roll(np.arange(n), -r)
        u = ((s[order] - s[r]) * direction) % perimeter
        u[u > perimeter * (1 - 1e-9)] = 0.0  # a rounding error short of a whole turn: at the start
        score = np.full(n, -np.inf)
        prev = np.full(n, -1)
        score[0] = weight[order[0]]
        for i in range(1, n):
            ok = np.flatnonzero((u[:i] < u[i] - tol * perimeter) & np.isfinite(score[:i]))
            if len(ok) and u[i] < perimeter * (1 - tol):
                j = ok[np.argmax(score[ok])]
                score[i], prev[i] = score[j] + weight[order[i]], j
        i = int(np.argmax(score))
        if score[i] > best:
            best, chain = score[i], []
            while i >= 0:
                chain.append(int(order[i]))
                i = prev[i]
            keep = chain[::-1]
    return keep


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
        loop = loops[j]
        perimeter = float(np.linalg.norm(np.roll(loop, -1, axis=0) - loop, axis=1).sum())
        # the direction in which the mesh's boundary goes round the loop, its vertices in order
        ordered, direction = order_on_loop(s, perimeter, [out.valence(k) for k in cycle], _kinks(loop))
        moved = ordered != s
        if moved.any():  # coincident or crossed copies: spread along the loop
            s, Q = ordered, Q.copy()
            Q[moved] = _at(loop, s[moved])
        if exact[j] is not None:  # from the loop's polygon onto the curve itself
            Q = exact[j].closest(Q)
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
