"""Boundaries as true curves: segments, circular arcs, full circles, NURBS curves and polylines.

A boundary loop of a domain (docs/domain-format.md) is a `CurveLoop`: pieces joined end to end
(a single closed piece — a circle, a closed NURBS curve — is a loop by itself). Every piece knows
its exact closest point (`Piece.closest`, vectorised over points): closed form on segments, arcs
and circles, Newton on the curve parameter on NURBS curves. The loop's *polygon* is a dense
sampling of its pieces, every vertex exactly on the curve (one degree of turn per vertex on arcs,
the piece ends always included): it is what the medial axis, the remap and the sliding windows of
the relaxation work on, while `CurveLoop.closest` puts points back on the curve itself.

Examples
--------
>>> import numpy as np
>>> c = CurveLoop([Circle((0.0, 0.0), 2.0)])
>>> len(c.polygon), c.closest(np.array([[3.0, 0.0], [0.0, -0.5]])).tolist()
(360, [[2.0, 0.0], [0.0, -2.0]])
>>> sq = CurveLoop([Segment((0, 0), (1, 0)), Segment((1, 0), (1, 1)), Segment((1, 1), (0, 0))])
>>> float(sq.distance(np.array([[0.5, -0.25]]))[0])
0.25
>>> Arc((0, 0), (1, 0), (0, 2))
Traceback (most recent call last):
...
topofind.errors.InputError: arc: its ends are not at one distance from its centre (1 and 2)
"""

from __future__ import annotations

import math

import numpy as np

from topofind.errors import InputError

__all__ = ["Piece", "Segment", "Arc", "Circle", "Nurbs", "Polyline", "CurveLoop", "parse_loop", "closest_on_loops",
           "is_curve_loop", "as_circle", "DEGREES_PER_VERTEX"]

DEGREES_PER_VERTEX = 1.0
"""Polygon resolution of arcs and circles: one vertex per degree of turn (a 360-gon circle)."""


class Piece:
    """One piece of a boundary loop: an open curve from `start` to `end` (equal when closed)."""

    kind = "piece"

    def points(self) -> np.ndarray:
        """Polygon vertices of the piece, exactly on it, from its start (its end excluded)."""
        raise NotImplementedError

    def closest(self, P: np.ndarray) -> np.ndarray:
        """Closest points ``(k, 2)`` on the piece of the rows of ``P`` ``(k, 2)``."""
        raise NotImplementedError

    def to_dict(self) -> dict:
        raise NotImplementedError

    @property
    def start(self) -> np.ndarray:
        return self.points()[0]


class Segment(Piece):
    """A straight segment from ``a`` to ``b``."""

    kind = "line"

    def __init__(self, a, b) -> None:
        self.a, self.b = np.asarray(a, float), np.asarray(b, float)
        if np.linalg.norm(self.b - self.a) <= 0:
            raise InputError("line: zero length (its two ends coincide)")

    @property
    def end(self) -> np.ndarray:
        return self.b

    def points(self):
        return self.a[None].copy()

    def closest(self, P):
        d = self.b - self.a
        t = np.clip((np.asarray(P, float) - self.a) @ d / float(d @ d), 0.0, 1.0)
        return self.a + t[:, None] * d

    def to_dict(self):
        return {"type": "line", "points": [self.a.tolist(), self.b.tolist()]}


class Arc(Piece):
    """A circular arc about ``center`` from ``frm`` to ``to``, counter-clockwise unless ``ccw`` is False.

    Raises
    ------
    InputError
        A zero radius, ends at different distances from the centre (relative tolerance ``tol``), or
        coinciding ends (a full circle is a `Circle`).
    """

    kind = "arc"

    def __init__(self, center, frm, to, ccw: bool = True, tol: float = 1e-9) -> None:
        self.c, self.p0, self.p1 = (np.asarray(v, float) for v in (center, frm, to))
        r0, r1 = float(np.linalg.norm(self.p0 - self.c)), float(np.linalg.norm(self.p1 - self.c))
        scale = max(1.0, float(np.abs(self.c).max()), r0, r1)
        if min(r0, r1) <= tol * scale:
            raise InputError("arc: zero radius (an end is at its centre)")
        if abs(r0 - r1) > tol * scale:
            raise InputError(f"arc: its ends are not at one distance from its centre ({r0:.6g} and {r1:.6g})")
        if np.linalg.norm(self.p1 - self.p0) <= tol * scale:
            raise InputError("arc: its two ends coincide (give a full circle as {'type': 'circle'})")
        self.r = 0.5 * (r0 + r1)
        self.ccw = bool(ccw)
        self.t0 = math.atan2(*(self.p0 - self.c)[::-1])
        t1 = math.atan2(*(self.p1 - self.c)[::-1])
        sweep = (t1 - self.t0) % (2 * math.pi)
        self.sweep = sweep if self.ccw else sweep - 2 * math.pi

    @property
    def end(self) -> np.ndarray:
        return self.p1

    def _at(self, t):
        return self.c + self.r * np.column_stack([np.cos(t), np.sin(t)])

    def points(self):
        n = max(1, math.ceil(abs(math.degrees(self.sweep)) / DEGREES_PER_VERTEX - 1e-9))
        P = self._at(self.t0 + self.sweep * np.arange(n) / n)
        P[0] = self.p0
        return P

    def closest(self, P):
        P = np.asarray(P, float)
        v = P - self.c
        # the angle from the start, in the arc's own direction of travel, in [0, 2 pi)
        ang = (np.arctan2(v[:, 1], v[:, 0]) - self.t0) * (1 if self.ccw else -1) % (2 * math.pi)
        inside = ang <= abs(self.sweep)
        rho = np.linalg.norm(v, axis=1)
        radial = self.c + self.r * v / np.where(rho > 0, rho, 1.0)[:, None]
        radial[rho == 0] = self.p0
        d0 = np.linalg.norm(P - self.p0, axis=1)
        d1 = np.linalg.norm(P - self.p1, axis=1)
        ends = np.where((d0 <= d1)[:, None], self.p0, self.p1)
        return np.where(inside[:, None], radial, ends)

    def to_dict(self):
        return {"type": "arc", "center": self.c.tolist(), "from": self.p0.tolist(), "to": self.p1.tolist(),
                "ccw": self.ccw}


class Circle(Piece):
    """A full circle (a loop by itself), starting at angle 0."""

    kind = "circle"

    def __init__(self, center, radius, tol: float = 1e-9, vertices: int | None = None) -> None:
        self.c = np.asarray(center, float)
        self.r = float(radius)
        self.n = math.ceil(360.0 / DEGREES_PER_VERTEX - 1e-9) if vertices is None else int(vertices)
        if not math.isfinite(self.r) or self.r <= tol * max(1.0, float(np.abs(self.c).max())):
            raise InputError(f"circle: the radius must be a positive length, got {radius!r}")

    @property
    def end(self):
        return self.c + (self.r, 0.0)

    def points(self):
        t = 2 * math.pi * np.arange(self.n) / self.n
        return self.c + self.r * np.column_stack([np.cos(t), np.sin(t)])

    def closest(self, P):
        v = np.asarray(P, float) - self.c
        rho = np.sqrt(v[:, 0] ** 2 + v[:, 1] ** 2)
        rho[rho == 0] = math.inf  # the centre: every point is closest; take angle 0
        out = self.c + v * (self.r / rho)[:, None]
        out[~np.isfinite(rho)] = self.end
        return out

    def to_dict(self):
        return {"type": "circle", "center": self.c.tolist(), "radius": self.r, **({} if self.n == 360 else {"vertices": self.n})}


class Nurbs(Piece):
    """A (rational) NURBS curve: ``degree``, clamped ``knots`` (``n + p + 1``, or Rhino's ``n + p - 1``),
    control points ``(n, 2)`` and positive ``weights``.

    Raises
    ------
    InputError
        A degree below 1, too few control points, a knot vector of the wrong length, decreasing,
        not clamped or with an inner knot repeated more than ``degree`` times, or a weight that is
        not positive.
    """

    kind = "nurbs"

    def __init__(self, degree, knots, control_points, weights=None) -> None:
        from scipy.interpolate import BSpline

        p = degree
        if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < 1:
            raise InputError(f"nurbs: the degree must be an integer >= 1, got {degree!r}")
        C = _array(control_points, "nurbs: control_points", 2)
        n = len(C)
        if n < p + 1:
            raise InputError(f"nurbs: degree {p} needs at least {p + 1} control points, got {n}")
        w = np.ones(n) if weights is None else np.asarray(weights, float).reshape(-1)
        if len(w) != n or not np.isfinite(w).all() or (w <= 0).any():
            raise InputError(f"nurbs: weights must be {n} positive numbers")
        U = np.asarray(knots, float).reshape(-1)
        if len(U) == n + p - 1:  # Rhino's knot vector drops the first and last knot
            U = np.r_[U[0], U, U[-1]]
        if len(U) != n + p + 1:
            raise InputError(f"nurbs: bad knots: {n} control points of degree {p} need {n + p + 1} knots "
                             f"(or {n + p - 1}), got {len(np.asarray(knots).reshape(-1))}")
        if not np.isfinite(U).all() or (np.diff(U) < 0).any():
            raise InputError("nurbs: bad knots: they must be finite and non-decreasing")
        if not (np.all(U[: p + 1] == U[0]) and np.all(U[-p - 1 :] == U[-1])) or U[-1] <= U[0]:
            raise InputError(f"nurbs: bad knots: the vector must be clamped (its first and last knot repeated {p + 1} times)")
        inner, counts = np.unique(U[p + 1 : -p - 1], return_counts=True)
        if len(counts) and counts.max() > p:
            raise InputError(f"nurbs: bad knots: the inner knot {inner[counts.argmax()]:g} is repeated {counts.max()} times (at most {p})")
        self.p, self.U, self.C, self.w = int(p), U, C, w
        self.spline = BSpline(U, np.column_stack([C * w[:, None], w]), int(p))
        spans = np.unique(U[p : -p])
        self.t_grid = np.unique(np.concatenate([np.linspace(a, b, 33)[:-1] for a, b in zip(spans[:-1], spans[1:])] + [[U[-1]]]))
        self.grid = self.evaluate(self.t_grid)

    @property
    def end(self):
        return self.grid[-1]

    @property
    def closed(self) -> bool:
        return bool(np.linalg.norm(self.grid[0] - self.grid[-1]) <= 1e-9 * max(1.0, float(np.abs(self.grid).max())))

    def evaluate(self, t, derivatives: int = 0):
        """Points (and up to 2 derivatives) at parameters ``t``: the quotient rule on homogeneous coordinates."""
        t = np.asarray(t, float)
        H = self.spline(t)
        x, w = H[:, :2], H[:, 2:3]
        C = x / w
        if not derivatives:
            return C
        H1 = self.spline(t, nu=1)  # piecewise derivatives: inner knots of multiplicity p are fine
        x1, w1 = H1[:, :2], H1[:, 2:3]
        C1 = (x1 - w1 * C) / w
        H2 = self.spline(t, nu=2) if self.p >= 2 else np.zeros_like(H1)
        C2 = (H2[:, :2] - 2 * w1 * C1 - H2[:, 2:3] * C) / w
        return C, C1, C2

    def points(self):
        return self.grid[:-1].copy()

    def closest(self, P, iterations: int = 12):
        """Newton on the curve parameter from the nearest of a dense sampling (32 per knot span)."""
        from scipy.spatial import cKDTree

        P = np.asarray(P, float)
        _, j = cKDTree(self.grid).query(P)
        t = self.t_grid[j]
        lo, hi = self.U[0], self.U[-1]
        for _ in range(iterations):
            C, C1, C2 = self.evaluate(t, 2)
            r = C - P
            f = np.einsum("ij,ij->i", C1, r)
            df = np.einsum("ij,ij->i", C2, r) + np.einsum("ij,ij->i", C1, C1)
            step = np.where(df > 0, f / np.where(df > 0, df, 1.0), 0.0)
            t = np.clip(t - step, lo, hi)
            if np.abs(step).max(initial=0.0) <= 1e-15 * (hi - lo):
                break
        return self.evaluate(t)

    def to_dict(self):
        return {"type": "nurbs", "degree": self.p, "knots": self.U.tolist(), "control_points": self.C.tolist(),
                "weights": self.w.tolist()}


def as_circle(piece: Piece, tol: float = 1e-9) -> Piece:
    """A NURBS ``piece`` that is a circle or a circular arc (a rational NURBS circle, as Rhino writes
    one), as the `Circle` or `Arc` it is; any other piece as it is.

    The test: every point of a sampling four times the closest-point grid's (128 per knot span)
    at one distance, within ``tol`` of the curve's size, from the centre fitted to them. A
    polynomial approximation of a circle is off by far more than that and stays a NURBS curve.

    >>> h = math.sqrt(0.5)
    >>> quarter = Nurbs(2, [0, 0, 0, 1, 1, 1], [[2, 0], [2, 2], [0, 2]], [1, h, 1])
    >>> arc = as_circle(quarter)
    >>> arc.kind, (arc.c.round(12) + 0.0).tolist(), round(arc.r, 12), arc.ccw  # + 0.0: no -0.0
    ('arc', [0.0, 0.0], 2.0, True)
    >>> as_circle(Nurbs(2, [0, 0, 0, 1, 1, 1], [[2, 0], [2, 2], [0, 2]])).kind     # not rational: a parabola
    'nurbs'
    """
    if not isinstance(piece, Nurbs):
        return piece
    spans = np.unique(piece.U[piece.p : -piece.p])
    t = np.unique(np.concatenate([np.linspace(a, b, 129) for a, b in zip(spans[:-1], spans[1:])]))
    P = piece.evaluate(t)
    # algebraic (Kasa) fit: x^2 + y^2 = 2 a x + 2 b y + c, least squares
    A = np.column_stack([2 * P, np.ones(len(P))])
    (a, b, c), *_ = np.linalg.lstsq(A, (P**2).sum(axis=1), rcond=None)
    centre = np.array([a, b])
    r2 = c + a * a + b * b
    scale = max(1.0, float(np.abs(P).max()))
    if not r2 > 0:
        return piece
    r = math.sqrt(r2)
    if np.abs(np.linalg.norm(P - centre, axis=1) - r).max() > tol * scale or r <= tol * scale:
        return piece
    if piece.closed:
        return Circle(centre, r)
    d = np.diff(P, axis=0)
    turn = float(np.sum((P[:-1, 0] - a) * d[:, 1] - (P[:-1, 1] - b) * d[:, 0]))
    # the ends exactly on the fitted circle (the arc checks them against its radius)
    ends = [centre + r * (q - centre) / np.linalg.norm(q - centre) for q in (P[0], P[-1])]
    return Arc(centre, ends[0], ends[1], ccw=turn > 0)


class Polyline(Piece):
    """A polyline piece (its vertices are the polygon's)."""

    kind = "polyline"

    def __init__(self, points) -> None:
        self.P = _array(points, "polyline", 2)
        if len(self.P) < 2:
            raise InputError("polyline: needs at least 2 points")

    @property
    def end(self):
        return self.P[-1]

    def points(self):
        return self.P[:-1].copy() if len(self.P) > 2 and np.array_equal(self.P[0], self.P[-1]) else self.P[:-1].copy()

    def closest(self, P):
        return closest_on_segments(np.asarray(P, float), self.P[:-1], self.P[1:])

    def to_dict(self):
        return {"type": "polyline", "points": self.P.tolist()}


class CurveLoop:
    """A closed boundary loop made of pieces end to end (docs/domain-format.md).

    Attributes
    ----------
    pieces : list of `Piece`
    polygon : (k, 2) array of vertices exactly on the pieces (the pieces' starts included)
    exact : bool, False when the loop is a plain polygon (today's polyline domain)
    """

    def __init__(self, pieces, exact: bool = True) -> None:
        self.pieces = list(pieces)
        self.exact = bool(exact)
        self.polygon = np.vstack([p.points() for p in self.pieces])

    def __array__(self, dtype=None, copy=None):
        return self.polygon if dtype is None else self.polygon.astype(dtype)

    def __len__(self) -> int:
        return len(self.polygon)

    def closest(self, P: np.ndarray) -> np.ndarray:
        """Closest points on the loop (the nearest over its pieces), vectorised over the rows of ``P``."""
        P = np.asarray(P, float)[:, :2]
        best = self.pieces[0].closest(P)
        if len(self.pieces) > 1:
            d = np.einsum("ij,ij->i", best - P, best - P)
            for piece in self.pieces[1:]:
                Q = piece.closest(P)
                dq = np.einsum("ij,ij->i", Q - P, Q - P)
                better = dq < d
                best[better], d[better] = Q[better], dq[better]
        return best

    def distance(self, P: np.ndarray) -> np.ndarray:
        P = np.asarray(P, float)[:, :2]
        return np.linalg.norm(self.closest(P) - P, axis=1)

    def reversed(self) -> "CurveLoop":
        """The same loop with its polygon in the opposite direction (the pieces are kept: only
        the closest points are asked of them)."""
        out = CurveLoop.__new__(CurveLoop)
        out.pieces, out.exact = self.pieces, self.exact
        out.polygon = self.polygon[::-1].copy()
        return out

    def to_json(self):
        if not self.exact:
            return self.polygon.tolist()
        return [p.to_dict() for p in self.pieces]


def closest_on_loops(P: np.ndarray, loops) -> np.ndarray:
    """Closest points ``(k, 2)`` of the rows of ``P`` on the nearest of ``loops`` (`CurveLoop`).

    >>> closest_on_loops(np.array([[0.0, 3.5], [0.0, 0.9]]), [CurveLoop([Circle((0, 0), 4.0)]), CurveLoop([Circle((0, 0), 1.0)])]).tolist()
    [[0.0, 4.0], [0.0, 1.0]]
    """
    P = np.asarray(P, float)[:, :2]
    best, d = None, None
    for loop in loops:
        Q = loop.closest(P)
        dq = np.einsum("ij,ij->i", Q - P, Q - P)
        if best is None:
            best, d = Q, dq
        else:
            better = dq < d
            best[better], d[better] = Q[better], dq[better]
    return P.copy() if best is None else best


def _array(raw, what: str, dim: int) -> np.ndarray:
    try:
        arr = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected a list of [x, y] points") from None
    if arr.ndim != 2 or arr.shape[1] != dim or not np.isfinite(arr).all():
        raise InputError(f"{what}: expected a list of finite [x, y] points")
    return arr


def _piece(raw, what: str, tol: float) -> Piece:
    if not isinstance(raw, dict) or "type" not in raw:
        raise InputError(f"{what}: a piece is an object with a 'type' (line, arc, circle, nurbs, polyline)")
    kind = raw["type"]
    try:
        if kind == "line":
            pts = _array(raw.get("points"), "line: points", 2)
            if len(pts) != 2:
                raise InputError("line: points must be its two ends")
            return Segment(pts[0], pts[1])
        if kind == "polyline":
            return Polyline(raw.get("points"))
        if kind == "arc":
            c, a, b = (_array([raw.get(k)], f"arc: {k}", 2)[0] for k in ("center", "from", "to"))
            return Arc(c, a, b, ccw=bool(raw.get("ccw", True)), tol=tol)
        if kind == "circle":
            c = _array([raw.get("center")], "circle: center", 2)[0]
            n = raw.get("vertices")
            if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 8):
                raise InputError(f"vertices: its polygon needs an integer >= 8, got {n!r}")
            r = raw.get("radius")
            return Circle(c, r if _is_number(r) else float("nan"), tol=tol, vertices=n)
        if kind == "nurbs":
            return Nurbs(raw.get("degree"), raw.get("knots", []), raw.get("control_points"), raw.get("weights"))
    except InputError as exc:
        raise InputError(f"{what} ({kind}): {str(exc).split(': ', 1)[-1]}") from None
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} ({kind}): {exc}") from None
    raise InputError(f"{what}: unknown piece type {kind!r} (line, arc, circle, nurbs, polyline)")


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def is_curve_loop(raw) -> bool:
    """Whether a loop of the JSON contract is given as curve pieces (not a list of points)."""
    return isinstance(raw, dict) or (isinstance(raw, list) and bool(raw) and isinstance(raw[0], dict))


def parse_loop(raw, what: str, tol: float | None = None) -> CurveLoop:
    """A `CurveLoop` from the JSON contract: one closed piece, or a list of pieces end to end.

    ``tol`` is the closing tolerance: each piece must end within it of the next one's start
    (default 1e-6 times the loop's size, at least 1e-9).

    >>> parse_loop({"type": "circle", "center": [0, 0], "radius": 0}, "hole 0")
    Traceback (most recent call last):
    ...
    topofind.errors.InputError: hole 0, piece 0 (circle): the radius must be a positive length, got 0
    >>> parse_loop([{"type": "line", "points": [[0, 0], [1, 0]]}, {"type": "line", "points": [[1, 0], [0, 1]]}], "outer loop")
    Traceback (most recent call last):
    ...
    topofind.errors.InputError: outer loop: does not close: piece 1 ends at (0, 1), 1 from the start (0, 0) of piece 0
    """
    items = [raw] if isinstance(raw, dict) else list(raw)
    pieces = [_piece(item, f"{what}, piece {i}", 1e-9) for i, item in enumerate(items)]
    ends = np.array([p.end for p in pieces] + [p.start for p in pieces])
    size = max(1.0, float(np.ptp(ends, axis=0).max()) if len(pieces) > 1 else 1.0,
               max((getattr(p, "r", 0.0) for p in pieces), default=0.0))
    tol = max(1e-6 * size, 1e-9) if tol is None else float(tol)
    for i, p in enumerate(pieces):
        if isinstance(p, Circle) and len(pieces) > 1:
            raise InputError(f"{what}, piece {i}: a circle is a loop by itself")
        q = pieces[(i + 1) % len(pieces)]
        gap = float(np.linalg.norm(p.end - q.start))
        if gap > tol:
            j = (i + 1) % len(pieces)
            raise InputError(f"{what}: does not close: piece {i} ends at ({p.end[0]:.6g}, {p.end[1]:.6g}), "
                             f"{gap:.3g} from the start ({q.start[0]:.6g}, {q.start[1]:.6g}) of piece {j}")
    return CurveLoop(pieces)


def closest_on_segments(P: np.ndarray, A: np.ndarray, B: np.ndarray, chunk: int = 2048) -> np.ndarray:
    """Brute-force closest point of each row of P on the segments A[k]-B[k] (chunked)."""
    D = B - A
    dd = np.einsum("ij,ij->i", D, D)
    dd = np.where(dd > 0, dd, 1.0)
    out = np.empty_like(P)
    step = max(1, chunk * 64 // max(len(A), 1))
    for s in range(0, len(P), step):  # chunks of points, each fully vectorised
        p = P[s : s + step, None, :]
        t = np.clip(((p - A) * D).sum(-1) / dd, 0.0, 1.0)
        Q = A + t[..., None] * D
        k = np.argmin(((p - Q) ** 2).sum(-1), axis=1)
        out[s : s + step] = Q[np.arange(len(k)), k]
    return out
