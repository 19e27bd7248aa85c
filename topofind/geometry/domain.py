"""Planar design domains: an outer loop, holes, point features and curve features.

A `Domain` is the input of the medial-axis decomposition (docs/algorithms.md §4): coordinates in metres
(or the surface's parameter units), loops normalised on load (outer counter-clockwise, holes
clockwise, so the domain is always on the left of a loop's direction), validated with shapely.
The JSON contract is documented in docs/domain-format.md::

    {"outer": [[x, y], ...], "holes": [[[x, y], ...], ...],
     "points": [[x, y], ...], "curves": [[[x, y], ...], ...]}

Examples
--------
>>> d = Domain.from_dict({"outer": [[0, 0], [4, 0], [4, 2], [0, 2], [0, 0]]})
>>> len(d.outer), d.euler(), d.n_boundaries()
(4, 1, 1)
>>> Domain.from_dict({"outer": [[0, 0], [1, 1], [1, 0], [0, 1]]})
Traceback (most recent call last):
...
topofind.errors.InputError: outer loop: self-intersecting near (0.5, 0.5)
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import LinearRing, LineString, Point, Polygon

from topofind.errors import InputError

__all__ = ["Domain", "load_domain", "signed_area"]


def signed_area(xy: np.ndarray) -> float:
    """Signed area of a closed loop (positive when counter-clockwise)."""
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


@dataclass
class Domain:
    """A validated planar domain.

    Attributes
    ----------
    outer : (n, 2) array, counter-clockwise, first point not repeated
    holes : list of (m, 2) arrays, clockwise
    points : (p, 2) array of point features strictly inside (poles)
    curves : list of (k, 2) open polylines inside (internal slits); a curve with an end on a loop
        starts there (that point is then also a vertex of the loop)
    curve_touch : per curve, the loop (0 outer, 1.. holes) its first point lies on, or -1
    corners : (c, 2) array of point features snapped onto the boundary (forced corners)
    point_index : indices (in the input "points") of ``points``; ``corner_index`` likewise
    name : str
    """

    outer: np.ndarray
    holes: list = field(default_factory=list)
    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    curves: list = field(default_factory=list)
    curve_touch: list = field(default_factory=list)
    corners: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    point_index: list = field(default_factory=list)
    corner_index: list = field(default_factory=list)
    name: str = "domain"
    extra: dict = field(default_factory=dict)
    loop_curves: list = field(default_factory=list)

    def boundary_curves(self) -> list:
        """The loops as `topofind.geometry.curves.CurveLoop` (outer first): the true curves where
        the domain gives them, the polygon itself (``exact`` False) for a polyline loop."""
        from .curves import CurveLoop, Polyline

        out = []
        for i, loop in enumerate(self.loops()):
            c = self.loop_curves[i] if i < len(self.loop_curves) else None
            if c is None:
                c = CurveLoop([Polyline(np.vstack([loop, loop[:1]]))], exact=False)
                c.polygon = np.asarray(loop, float).copy()
            out.append(c)
        return out

    def is_exact(self) -> bool:
        """Whether some loop is given as true curves (arcs, circles, NURBS, segments)."""
        return any(c is not None for c in self.loop_curves)

    # ------------------------------------------------------------------ queries

    def loops(self) -> list[np.ndarray]:
        """The outer loop, then the holes."""
        return [self.outer, *self.holes]

    def n_boundaries(self) -> int:
        """Boundary loops of the coarse mesh: curves are welded back, so they do not count."""
        return 1 + len(self.holes)

    def euler(self) -> int:
        """Euler characteristic of the coarse mesh: 1 - holes (curves lie inside the mesh)."""
        return 1 - len(self.holes)

    def polygon(self) -> Polygon:
        return Polygon(self.outer, [h for h in self.holes])

    def bbox(self) -> tuple[float, float, float, float]:
        lo, hi = self.outer.min(axis=0), self.outer.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    def diagonal(self) -> float:
        x0, y0, x1, y1 = self.bbox()
        return math.hypot(x1 - x0, y1 - y0)

    def perimeter(self) -> float:
        total = 0.0
        for loop in self.loops():
            total += float(np.linalg.norm(np.roll(loop, -1, axis=0) - loop, axis=1).sum())
        for c in self.curves:
            total += 2 * float(np.linalg.norm(np.diff(c, axis=0), axis=1).sum())
        return total

    def default_spacing(self) -> float:
        """Boundary sample spacing when none is given: 1/80 of the bounding-box diagonal."""
        return self.diagonal() / 80.0

    def to_dict(self) -> dict:
        curves = self.loop_curves + [None] * (1 + len(self.holes) - len(self.loop_curves))
        out = {"name": self.name, "outer": curves[0].to_json() if curves[0] is not None else self.outer.tolist()}
        if self.holes:
            out["holes"] = [c.to_json() if c is not None else h.tolist() for c, h in zip(curves[1:], self.holes)]
        pts = [None] * (len(self.point_index) + len(self.corner_index))
        for i, p in zip(self.point_index, self.points):
            pts[i] = p.tolist()
        for i, p in zip(self.corner_index, self.corners):
            pts[i] = p.tolist()
        if pts:
            out["points"] = pts
        if self.curves:
            out["curves"] = [c.tolist() for c in self.curves]
        return out

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_dict(cls, data, source: str = "domain", snap_tolerance: float | None = None) -> "Domain":  # noqa: C901 - over the limit; to split (docs/architecture.md)
        """Validate and normalise a domain given as the JSON contract (a dict).

        Parameters
        ----------
        data : dict with "outer" and optional "holes", "points", "curves" (other keys kept)
        source : name used in error messages (a file name)
        snap_tolerance : float, optional
            Point features within this distance of the boundary are snapped onto it as corners
            (default 1 % of the bounding-box diagonal); farther outside they are refused.

        Raises
        ------
        InputError
            Naming the loop, point or curve at fault.
        """
        if not isinstance(data, dict):
            raise InputError(f"{source}: a domain is a JSON object with an 'outer' loop")
        if "outer" not in data:
            raise InputError(f"{source}: missing 'outer' (the outer boundary loop)")
        tolerance = data.get("tolerance")
        outer, outer_curve = _true_loop(data["outer"], "outer loop", tolerance)
        holes_raw = data.get("holes") or []
        if not isinstance(holes_raw, list):
            raise InputError(f"{source}: 'holes' must be a list of loops")
        parsed = [_true_loop(h, f"hole {i}", tolerance) for i, h in enumerate(holes_raw)]
        holes = [h for h, _ in parsed]
        loop_curves = [outer_curve] + [c for _, c in parsed]
        if signed_area(outer) < 0:
            outer = outer[::-1].copy()
            loop_curves[0] = loop_curves[0] and loop_curves[0].reversed()
        for i, h in enumerate(holes):
            if signed_area(h) > 0:
                holes[i] = h[::-1].copy()
                loop_curves[i + 1] = loop_curves[i + 1] and loop_curves[i + 1].reversed()

        shell = Polygon(outer)
        for i, h in enumerate(holes):
            hp = Polygon(h)
            if not shell.contains(hp):
                if not shell.intersects(hp):
                    raise InputError(f"hole {i}: lies outside the outer loop")
                raise InputError(f"hole {i}: crosses or touches the outer loop (it must lie strictly inside)")
        for i in range(len(holes)):
            pi = Polygon(holes[i])
            for j in range(i + 1, len(holes)):
                if pi.intersects(Polygon(holes[j])):
                    raise InputError(f"holes {i} and {j}: overlap or touch each other")
        poly = Polygon(outer, holes)
        diag = float(np.linalg.norm(outer.max(axis=0) - outer.min(axis=0)))
        tol = 0.01 * diag if snap_tolerance is None else float(snap_tolerance)

        curves_raw = data.get("curves") or []
        if not isinstance(curves_raw, list):
            raise InputError(f"{source}: 'curves' must be a list of polylines")
        curves, curve_touch = [], []
        loops = [outer, *holes]
        for i, c in enumerate(curves_raw):
            cc, touch = _curve(c, i, poly, loops, tol)
            line = LineString(cc)
            for j, other in enumerate(curves):
                if line.distance(LineString(other)) <= tol:
                    raise InputError(f"curves {j} and {i}: cross or come within {tol:.4g} of each other")
            if touch >= 0:
                loops[touch] = _insert_vertex(loops[touch], cc[0])
            curves.append(cc)
            curve_touch.append(touch)
        outer, holes = loops[0], loops[1:]
        poly = Polygon(outer, holes)

        points, corners, p_idx, c_idx = [], [], [], []
        raw_points = data.get("points") or []
        if not isinstance(raw_points, list):
            raise InputError(f"{source}: 'points' must be a list of [x, y]")
        boundary = poly.boundary
        for i, p in enumerate(raw_points):
            xy = _point(p, f"point {i}")
            pt = Point(xy)
            dist = float(boundary.distance(pt))
            inside = poly.contains(pt)
            if dist <= tol:
                corners.append(xy)
                c_idx.append(i)
            elif inside:
                for j, c in enumerate(curves):
                    if LineString(c).distance(pt) <= tol:
                        raise InputError(f"point {i}: within {tol:.4g} of curve {j}")
                points.append(xy)
                p_idx.append(i)
            else:
                raise InputError(
                    f"point {i} at ({xy[0]:.6g}, {xy[1]:.6g}): outside the domain, {dist:.4g} from its "
                    f"boundary (snap tolerance {tol:.4g})"
                )
        pts = np.array(points, dtype=float).reshape(-1, 2)
        for i in range(len(pts)):
            d = np.linalg.norm(pts[i + 1 :] - pts[i], axis=1)
            if len(d) and d.min() <= 1e-9 * max(diag, 1.0):
                j = p_idx[i + 1 + int(d.argmin())]
                raise InputError(f"points {p_idx[i]} and {j}: duplicate point features")

        dom = cls(
            outer=outer,
            holes=holes,
            points=pts,
            curves=curves,
            curve_touch=curve_touch,
            corners=np.array(corners, dtype=float).reshape(-1, 2),
            point_index=p_idx,
            corner_index=c_idx,
            name=str(data.get("name", source)),
            extra={k: v for k, v in data.items() if k not in ("outer", "holes", "points", "curves")},
            loop_curves=loop_curves if any(c is not None for c in loop_curves) else [],
        )
        dom._snap_corners()
        return dom

    def _snap_corners(self) -> None:
        """Insert the snapped point features into their nearest loop as vertices."""
        if not len(self.corners):
            return
        snapped = []
        for xy in self.corners:
            best = None
            for li, loop in enumerate(self.loops()):
                ring = LinearRing(loop)
                s = ring.project(Point(xy))
                q = np.array(ring.interpolate(s).coords[0])
                d = float(np.linalg.norm(q - xy))
                if best is None or d < best[0]:
                    best = (d, li, q)
            _, li, q = best
            loop = self.loops()[li]
            seg = np.roll(loop, -1, axis=0) - loop
            t = np.clip(np.einsum("ij,ij->i", q - loop, seg) / np.einsum("ij,ij->i", seg, seg), 0, 1)
            dist = np.linalg.norm(loop + t[:, None] * seg - q, axis=1)
            k = int(dist.argmin())
            scale = float(np.linalg.norm(seg[k]))
            if t[k] * scale <= 1e-9 * scale + 1e-12:
                q = loop[k].copy()
            elif (1 - t[k]) * scale <= 1e-9 * scale + 1e-12:
                q = loop[(k + 1) % len(loop)].copy()
            else:
                loop = np.insert(loop, k + 1, q, axis=0)
                if li == 0:
                    self.outer = loop
                else:
                    self.holes[li - 1] = loop
            snapped.append(q)
        self.corners = np.array(snapped, dtype=float).reshape(-1, 2)


def load_domain(path: str | os.PathLike, snap_tolerance: float | None = None) -> Domain:
    """Read a domain JSON file (docs/domain-format.md)."""
    from topofind.formats.readers import load_json

    name = os.fspath(path)
    data = load_json(path, "domain file", style="plain")
    try:
        return Domain.from_dict(data, source=name, snap_tolerance=snap_tolerance)
    except InputError as exc:
        msg = str(exc)
        raise InputError(msg if msg.startswith(name) else f"{name}: {msg}") from None


# ---------------------------------------------------------------------- validation helpers


def _coords(raw, what: str, min_points: int) -> np.ndarray:
    if not isinstance(raw, (list, tuple)):
        raise InputError(f"{what}: expected a list of [x, y] points")
    for i, point in enumerate(raw):  # strict: "1.5" or true is not a coordinate
        if isinstance(point, (list, tuple)):
            for value in point:
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise InputError(f"{what}: every point must be [x, y] with two numbers (point {i} has {value!r})")
    try:
        arr = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: every point must be [x, y] with two numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InputError(f"{what}: every point must be [x, y] with two numbers")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        raise InputError(f"{what}: point {int(np.flatnonzero(bad)[0])} is not finite (NaN or inf)")
    if len(arr) < min_points:
        raise InputError(f"{what}: needs at least {min_points} points, got {len(arr)}")
    return arr


def _loop(raw, what: str) -> np.ndarray:
    arr = _coords(raw, what, 3)
    if len(arr) > 3 and np.array_equal(arr[0], arr[-1]):
        arr = arr[:-1]
    scale = max(float(np.abs(arr).max()), 1.0)
    step = np.linalg.norm(np.roll(arr, -1, axis=0) - arr, axis=1)
    dup = np.flatnonzero(step <= 1e-12 * scale)
    if len(dup):
        i = int(dup[0])
        raise InputError(f"{what}: duplicate consecutive points {i} and {(i + 1) % len(arr)}")
    if len(arr) < 3:
        raise InputError(f"{what}: needs at least 3 distinct points, got {len(arr)}")
    ring = LinearRing(arr)
    if abs(signed_area(arr)) <= 1e-12 * scale * scale and _collinear(arr):
        raise InputError(f"{what}: zero area (all points collinear)")
    if not ring.is_simple:
        where = _self_intersection(arr)
        raise InputError(f"{what}: self-intersecting near ({where[0]:.6g}, {where[1]:.6g})")
    if abs(signed_area(arr)) <= 1e-12 * scale * scale:
        raise InputError(f"{what}: zero area")
    return arr


def _true_loop(raw, what: str, tolerance=None):
    """A loop of the contract: a list of points (a polygon, no curve), or true curve pieces
    (`topofind.geometry.curves.parse_loop`, validated, then as their polygon)."""
    from .curves import is_curve_loop, parse_loop

    if not is_curve_loop(raw):
        return _loop(raw, what), None
    if tolerance is not None and (isinstance(tolerance, bool) or not isinstance(tolerance, (int, float))
                                  or not math.isfinite(tolerance) or tolerance <= 0):
        raise InputError(f"tolerance: must be a positive length, got {tolerance!r}")
    curve = parse_loop(raw, what, tolerance)
    return _loop(curve.polygon.tolist(), what), curve


def _polyline(raw, what: str) -> np.ndarray:
    arr = _coords(raw, what, 2)
    scale = max(float(np.abs(arr).max()), 1.0)
    step = np.linalg.norm(np.diff(arr, axis=0), axis=1)
    dup = np.flatnonzero(step <= 1e-12 * scale)
    if len(dup):
        raise InputError(f"{what}: duplicate consecutive points {int(dup[0])} and {int(dup[0]) + 1}")
    return arr


def _curve(raw, i: int, poly: Polygon, loops: list, tol: float) -> tuple[np.ndarray, int]:
    """Validate curve i; an end within ``tol`` of a loop is snapped onto it and put first.

    Returns the curve and the loop its first point lies on (-1: both ends inside).
    """
    what = f"curve {i}"
    cc = _polyline(raw, what)
    if len(cc) > 2 and np.array_equal(cc[0], cc[-1]):
        raise InputError(f"{what}: closed curves are not supported")
    line = LineString(cc)
    if not line.is_simple:
        raise InputError(f"{what}: self-intersecting")
    rings = [LinearRing(lp) for lp in loops]
    names = ["the outer loop"] + [f"hole {j}" for j in range(len(loops) - 1)]
    near = []
    for end in (0, len(cc) - 1):
        d = [r.distance(Point(cc[end])) for r in rings]
        j = int(np.argmin(d))
        near.append(j if d[j] <= tol else -1)
    if near[0] >= 0 and near[1] >= 0:
        raise InputError(f"{what}: both ends on the boundary (a curve cutting the domain is not supported)")
    touch = max(near)
    if near[1] >= 0:
        cc = cc[::-1].copy()
    if touch >= 0:
        ring = rings[touch]
        q = np.array(ring.interpolate(ring.project(Point(cc[0]))).coords[0])
        cc = cc.copy()
        cc[0] = q
        if len(cc) > 1 and np.linalg.norm(cc[1] - q) <= 1e-9 * max(1.0, float(np.abs(q).max())):
            raise InputError(f"{what}: duplicate consecutive points 0 and 1 after snapping onto the boundary")
        line = LineString(cc)
        if not line.is_simple:
            raise InputError(f"{what}: self-intersecting")
        # the curve minus a sliver at the snapped end must lie strictly inside
        first = cc[0] + 1e-6 * (cc[1] - cc[0])
        inner = LineString(np.vstack([first[None], cc[1:]]))
        far = LineString(cc[1:]) if len(cc) > 2 else Point(cc[1])
    else:
        inner = line
        far = line
    for j, r in enumerate(rings):
        if inner.intersects(r):
            raise InputError(f"{what}: crosses or touches {names[j]}")
    if not poly.contains(inner):
        raise InputError(f"{what}: lies outside the domain")
    d = float(poly.boundary.distance(far))
    if d <= tol:
        raise InputError(
            f"{what}: comes within {d:.4g} of the boundary (tolerance {tol:.4g}); only an end may touch it"
        )
    return cc, touch


def _insert_vertex(loop: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The loop with q (a point on it) as a vertex."""
    d = np.linalg.norm(loop - q, axis=1)
    k = int(d.argmin())
    if d[k] <= 1e-9 * max(1.0, float(np.abs(q).max())):
        loop = loop.copy()
        loop[k] = q
        return loop
    seg = np.roll(loop, -1, axis=0) - loop
    t = np.clip(np.einsum("ij,ij->i", q - loop, seg) / np.einsum("ij,ij->i", seg, seg), 0, 1)
    dist = np.linalg.norm(loop + t[:, None] * seg - q, axis=1)
    k = int(dist.argmin())
    return np.insert(loop, k + 1, q, axis=0)


def _point(raw, what: str) -> np.ndarray:
    try:
        arr = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected [x, y]") from None
    if arr.shape != (2,):
        raise InputError(f"{what}: expected [x, y]")
    if not np.isfinite(arr).all():
        raise InputError(f"{what}: not finite (NaN or inf)")
    return arr


def _collinear(arr: np.ndarray) -> bool:
    d = arr - arr[0]
    return bool(np.linalg.matrix_rank(d, tol=1e-12 * max(float(np.abs(d).max()), 1e-300)) < 2)


def _self_intersection(arr: np.ndarray) -> tuple[float, float]:
    """A point where a loop crosses itself (for the error message)."""
    n = len(arr)
    segs = [LineString([arr[i], arr[(i + 1) % n]]) for i in range(n)]
    tree = shapely.STRtree(segs)
    for i, s in enumerate(segs):
        for j in tree.query(s):
            j = int(j)
            if j <= i or j == (i + 1) % n or i == (j + 1) % n:
                continue
            inter = s.intersection(segs[j])
            if not inter.is_empty:
                c = inter.representative_point()
                return (c.x, c.y)
    c = LinearRing(arr).centroid
    return (c.x, c.y)
