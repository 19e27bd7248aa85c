"""Constraints of the relaxation (docs/algorithms.md §6.1): points fixed, boundaries sliding, the rest on the surface.

Every constraint works in a *constraint space* (`ConstraintSpace`): the plan (x, y) for a height
field, the parameter plane (u, v) for a NURBS surface, 3-D space when there is no surface.
`to_param` maps 3-D points into that space (vertical projection; closest point by Newton
iterations; identity), `lift` maps them back onto the surface. Boundary curves are polylines of the
constraint space, and `CurveConstraint` projects points onto them with a vectorised segment
projection restricted to a window of segments around each point's previous segment.

Examples
--------
>>> import numpy as np
>>> from topofind.geometry.surfaces import WilliamsSurface
>>> sp = make_space(WilliamsSurface())
>>> sp.kind, sp.dim
('height', 2)
>>> round(float(sp.lift(np.array([[30.0], [0.0]]))[2, 0]), 3)
22.588
>>> corners = detect_corners(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0.]]),
...                          [np.arange(5)], angle=30.0)
>>> corners.tolist()
[0, 2, 3, 4]
"""

from __future__ import annotations

import numpy as np

from topofind.errors import InputError
from topofind.geometry.curves import closest_on_segments

__all__ = [
    "ConstraintSpace",
    "make_space",
    "nurbs_closest_point",
    "detect_corners",
    "CurveConstraint",
    "project_to_polylines",
]

# ---------------------------------------------------------------------- spaces


class ConstraintSpace:
    """The space the constraints work in, and the maps to and from 3-D.

    All maps work on *transposed* arrays (one row per coordinate, one column per point), so every
    coordinate is contiguous: ``to_param(YT (3, k), guessT (d, k)) -> (d, k)`` and
    ``lift(QT (d, k)) -> (3, k)``. They are pure functions, safe to call from several threads on
    disjoint chunks.

    Attributes
    ----------
    kind : "plain" | "height" | "nurbs"
    dim : 3 for "plain", 2 otherwise
    """

    kind = "plain"
    dim = 3

    def __init__(self, surface=None) -> None:
        self.surface = surface

    def init_param(self, XT: np.ndarray, parametersT=None) -> np.ndarray:
        """Initial constraint-space coordinates (d, n) of the 3-D points ``XT`` (3, n)."""
        return np.array(XT if parametersT is None else parametersT, float)

    def to_param(self, YT: np.ndarray, guessT: np.ndarray) -> np.ndarray:
        return YT

    def lift(self, QT: np.ndarray) -> np.ndarray:
        return np.array(QT, float)

    def clamp(self, QT: np.ndarray) -> np.ndarray:
        return QT


class _HeightSpace(ConstraintSpace):
    kind = "height"
    dim = 2

    def init_param(self, XT, parametersT=None):
        return np.array((XT if parametersT is None else parametersT)[:2], float)

    def to_param(self, YT, guessT):
        return YT[:2]

    def lift(self, QT):
        out = np.empty((3, QT.shape[1]))
        out[:2] = QT
        out[2] = self.surface.height(QT.T)
        return out


class _NurbsSpace(ConstraintSpace):
    kind = "nurbs"
    dim = 2

    def __init__(self, surface, domain=None, newton_iterations: int = 8) -> None:
        super().__init__(surface)
        self.trim = _trim_polygon(domain)
        self.newton_iterations = newton_iterations

    def init_param(self, XT, parametersT=None):
        if parametersT is not None:
            return self.clamp(np.array(parametersT[:2], float))
        uv, _ = nurbs_closest_point(self.surface, XT.T, iterations=40, trim=self.trim)
        return np.ascontiguousarray(uv.T)

    def to_param(self, YT, guessT):
        uv, _ = nurbs_closest_point(
            self.surface, YT.T, guessT.T, iterations=self.newton_iterations, trim=self.trim
        )
        return np.ascontiguousarray(uv.T)

    def lift(self, QT):
        return np.ascontiguousarray(self.surface.evaluate(self.clamp(QT).T).T)

    def clamp(self, QT):
        u0, u1, v0, v1 = self.surface.bounds
        uv = np.column_stack([np.clip(QT[0], u0, u1), np.clip(QT[1], v0, v1)])
        return np.ascontiguousarray(_snap_inside(uv, self.trim).T)


def make_space(surface=None, domain=None) -> ConstraintSpace:
    """The constraint space of ``surface``.

    Parameters
    ----------
    surface : None, a height field (has ``height(xy)``), a `NurbsSurface` (``kind == "nurbs"``), or
        a callable ``f(x, y) -> z``.
    domain : optional trimmed domain of a NURBS surface in (u, v): a `Domain`, a shapely polygon or a
        list of loops (outer first, then holes).

    Raises
    ------
    InputError
        For an object that is none of these.
    """
    if surface is None:
        return ConstraintSpace(None)
    if getattr(surface, "kind", None) == "nurbs":
        return _NurbsSpace(surface, domain)
    if hasattr(surface, "height"):
        return _HeightSpace(surface)
    if callable(surface):
        from topofind.geometry.surfaces import HeightField

        return _HeightSpace(HeightField(surface))
    raise InputError(f"unsupported surface {type(surface).__name__}: expected a height field or a NURBS surface")


# ---------------------------------------------------------------------- NURBS closest point


def _trim_polygon(domain):
    if domain is None:
        return None
    from shapely.geometry import Polygon

    if hasattr(domain, "polygon"):
        poly = domain.polygon()
    elif isinstance(domain, Polygon):
        poly = domain
    else:
        loops = [np.asarray(lp, float)[:, :2] for lp in domain]
        poly = Polygon(loops[0], loops[1:])
    loops = [np.asarray(poly.exterior.coords)] + [np.asarray(r.coords) for r in poly.interiors]
    A = np.concatenate([lp[:-1] for lp in loops])
    B = np.concatenate([lp[1:] for lp in loops])
    return poly, A, B


def _snap_inside(uv: np.ndarray, trim) -> np.ndarray:
    """Points of ``uv`` outside the trimmed domain moved to the nearest point of its loops."""
    if trim is None or not len(uv):
        return uv
    import shapely

    poly, A, B = trim
    out = ~shapely.intersects_xy(poly, uv[:, 0], uv[:, 1])
    if out.any():
        uv = uv.copy()
        uv[out] = closest_on_segments(uv[out], A, B)
    return uv


def _nurbs_derivs(surface, uv: np.ndarray, second: bool = True):
    """S, S_u, S_v (and S_uu, S_uv, S_vv) of the rational surface at ``uv`` (inside the bounds)."""
    spl = surface.spline
    pu, pv = surface.degrees

    def d(a, b):
        if a > pu or b > pv:
            return np.zeros((len(uv), 4))
        return spl(uv, nu=(a, b))

    H = d(0, 0)
    Hu, Hv = d(1, 0), d(0, 1)
    w = H[:, 3:4]
    S = H[:, :3] / w
    Su = (Hu[:, :3] - Hu[:, 3:4] * S) / w
    Sv = (Hv[:, :3] - Hv[:, 3:4] * S) / w
    if not second:
        return S, Su, Sv, None, None, None
    Huu, Huv, Hvv = d(2, 0), d(1, 1), d(0, 2)
    Suu = (Huu[:, :3] - 2 * Hu[:, 3:4] * Su - Huu[:, 3:4] * S) / w
    Svv = (Hvv[:, :3] - 2 * Hv[:, 3:4] * Sv - Hvv[:, 3:4] * S) / w
    Suv = (Huv[:, :3] - Hu[:, 3:4] * Sv - Hv[:, 3:4] * Su - Huv[:, 3:4] * S) / w
    return S, Su, Sv, Suu, Suv, Svv


def _point(surface, uv):
    h = surface.spline(uv)
    return h[:, :3] / h[:, 3:4]


def _initial_uv(surface, X: np.ndarray, trim=None) -> np.ndarray:
    from scipy.spatial import cKDTree

    u0, u1, v0, v1 = surface.bounds
    nu, nv = surface.points.shape[:2]
    ns_u = int(np.clip(8 * (nu + surface.degrees[0]), 32, 160))
    ns_v = int(np.clip(8 * (nv + surface.degrees[1]), 32, 160))
    U, V = np.meshgrid(np.linspace(u0, u1, ns_u), np.linspace(v0, v1, ns_v), indexing="ij")
    uv = np.column_stack([U.ravel(), V.ravel()])
    if trim is not None:
        import shapely

        keep = shapely.intersects_xy(trim[0], uv[:, 0], uv[:, 1])
        if keep.sum() >= 4:
            uv = uv[keep]
    pts = _point(surface, uv)
    _, k = cKDTree(pts).query(X)
    return uv[k]


def nurbs_closest_point(surface, points, uv0=None, *, iterations: int = 30, tol: float = 1e-14, trim=None):
    """Closest points on a NURBS surface by vectorised, safeguarded Newton iterations in (u, v).

    Newton's step on ``|S(u, v) - x|²`` (full Hessian, Gauss-Newton where it is not positive
    definite), projected on the parameter rectangle (a coordinate at a bound whose step points out
    is frozen and the other one takes a 1-D Newton step), with step halving until the distance
    decreases. The result never leaves the parameter rectangle, nor the trimmed domain when
    ``trim`` is given (points outside are snapped to the nearest trim loop point in (u, v)).

    Parameters
    ----------
    surface : NurbsSurface
    points : (n, 3) array
    uv0 : (n, 2) array, optional
        Starting parameters (default: nearest point of a sampling of the surface).
    iterations : int
        Maximum Newton iterations.
    tol : float
        Stop when the parameter step is below ``tol`` times the parameter range.
    trim : optional
        A trimmed domain as returned by `_trim_polygon` (or a `Domain` / shapely polygon / loops).

    Returns
    -------
    uv : (n, 2) array
    xyz : (n, 3) array

    Examples
    --------
    >>> from topofind.geometry.surfaces import NurbsSurface
    >>> import numpy as np
    >>> P = [[[x, y, 0.5 * x * y] for y in (0., 1., 2.)] for x in (0., 1., 2.)]
    >>> s = NurbsSurface(2, 2, [0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1], P)
    >>> uv, xyz = nurbs_closest_point(s, np.array([[1.0, 1.0, 2.0]]))
    >>> bool(np.linalg.norm(xyz - [1.0, 1.0, 2.0]) < 1.8)
    True
    """
    X = np.asarray(points, float).reshape(-1, 3)
    if trim is not None and not isinstance(trim, tuple):
        trim = _trim_polygon(trim)
    u0, u1, v0, v1 = surface.bounds
    lo = np.array([u0, v0])
    hi = np.array([u1, v1])
    span = float(max(u1 - u0, v1 - v0))
    uv = _initial_uv(surface, X, trim) if uv0 is None else np.clip(np.array(uv0, float).reshape(-1, 2), lo, hi)
    active = np.arange(len(X))
    for _ in range(iterations):
        if not len(active):
            break
        q = uv[active]
        x = X[active]
        S, Su, Sv, Suu, Suv, Svv = _nurbs_derivs(surface, q)
        r = S - x
        f = np.einsum("ij,ij->i", r, r)
        g1 = np.einsum("ij,ij->i", Su, r)
        g2 = np.einsum("ij,ij->i", Sv, r)
        a = np.einsum("ij,ij->i", Su, Su)
        b = np.einsum("ij,ij->i", Su, Sv)
        c = np.einsum("ij,ij->i", Sv, Sv)
        h11 = a + np.einsum("ij,ij->i", Suu, r)
        h12 = b + np.einsum("ij,ij->i", Suv, r)
        h22 = c + np.einsum("ij,ij->i", Svv, r)
        det = h11 * h22 - h12 * h12
        pd = (h11 > 0) & (det > 1e-14 * (a * c + 1e-300))
        h11 = np.where(pd, h11, a)
        h12 = np.where(pd, h12, b)
        h22 = np.where(pd, h22, c)
        reg = 1e-12 * (a + c) + 1e-300
        h11 = h11 + reg
        h22 = h22 + reg
        det = h11 * h22 - h12 * h12
        du = -(h22 * g1 - h12 * g2) / det
        dv = -(h11 * g2 - h12 * g1) / det
        # projected step at the parameter bounds
        at_lo = q <= lo
        at_hi = q >= hi
        fu = (at_lo[:, 0] & (du < 0)) | (at_hi[:, 0] & (du > 0))
        fv = (at_lo[:, 1] & (dv < 0)) | (at_hi[:, 1] & (dv > 0))
        du = np.where(fu, 0.0, np.where(fv, -g1 / h11, du))
        dv = np.where(fv, 0.0, np.where(fu, -g2 / h22, dv))
        step = np.column_stack([du, dv])
        # cap absurd steps to a quarter of the range
        nrm = np.linalg.norm(step, axis=1)
        cap = 0.25 * span
        step *= np.minimum(1.0, cap / np.maximum(nrm, 1e-300))[:, None]
        accepted = np.zeros(len(active), bool)
        new = q.copy()
        todo = np.arange(len(active))
        t = 1.0
        for _half in range(6):  # step halving, vectorised over the points still refused
            trial = np.clip(q[todo] + t * step[todo], lo, hi)
            rt = _point(surface, trial) - x[todo]
            ft = np.einsum("ij,ij->i", rt, rt)
            ok = ft <= f[todo] * (1 + 1e-12) + 1e-300
            new[todo[ok]] = trial[ok]
            accepted[todo[ok]] = True
            todo = todo[~ok]
            if not len(todo):
                break
            t *= 0.5
        moved = np.linalg.norm(new - q, axis=1)
        uv[active] = new
        done = (~accepted) | (moved <= tol * span)
        active = active[~done]
    uv = _snap_inside(uv, trim)
    return uv, surface.evaluate(uv)


# ---------------------------------------------------------------------- corners and curves


def detect_corners(X: np.ndarray, loops, angle: float = 30.0) -> np.ndarray:
    """Boundary vertices whose turning angle (in 3-D) exceeds ``angle`` degrees.

    Parameters
    ----------
    X : (n, d) positions
    loops : list of ordered vertex index arrays (closed, first not repeated)
    angle : float, degrees; ``None`` or >= 180 disables the detection

    Returns
    -------
    sorted int array of vertex indices
    """
    if angle is None or angle >= 180 or not loops:
        return np.zeros(0, dtype=np.int64)
    cos_max = np.cos(np.radians(angle))
    out = []
    for loop in loops:  # a few loops; each is vectorised
        if len(loop) < 3:
            out.append(loop)
            continue
        P = X[loop]
        e_in = P - np.roll(P, 1, axis=0)
        e_out = np.roll(P, -1, axis=0) - P
        n_in = np.linalg.norm(e_in, axis=1)
        n_out = np.linalg.norm(e_out, axis=1)
        cosang = np.einsum("ij,ij->i", e_in, e_out) / np.maximum(n_in * n_out, 1e-300)
        out.append(loop[cosang < cos_max])
    return np.unique(np.concatenate(out)).astype(np.int64)


def _turning_points(curve: np.ndarray, closed: bool, angle: float) -> np.ndarray:
    """Indices of kinks of a polyline (and the ends of an open one)."""
    n = len(curve)
    if n < 3:
        return np.arange(n)
    if closed:
        idx = np.arange(n)
    else:
        idx = np.arange(1, n - 1)
    e_in = curve[idx] - curve[(idx - 1) % n]
    e_out = curve[(idx + 1) % n] - curve[idx]
    cosang = np.einsum("ij,ij->i", e_in, e_out) / np.maximum(
        np.linalg.norm(e_in, axis=1) * np.linalg.norm(e_out, axis=1), 1e-300
    )
    kinks = idx[cosang < np.cos(np.radians(angle))] if angle is not None and angle < 180 else idx[:0]
    return kinks if closed else np.r_[0, kinks, n - 1]


def project_to_polylines(P: np.ndarray, curves) -> np.ndarray:
    """Closest point of each row of ``P`` on any of the polylines ``curves`` (brute force, chunked).

    Examples
    --------
    >>> project_to_polylines(np.array([[0.5, 0.3]]), [np.array([[0., 0.], [1., 0.]])]).tolist()
    [[0.5, 0.0]]
    """
    A = np.concatenate([c[:-1] for c in curves])
    B = np.concatenate([c[1:] for c in curves])
    return closest_on_segments(np.asarray(P, float), A, B)


class CurveConstraint:
    """Vertices sliding on polylines: vectorised projection on a window of candidate segments.

    Every constrained vertex ``idx[i]`` has a range of admissible global segments ``lo[i]..hi[i]``
    (its piece of boundary between two fixed vertices, or a whole curve, cyclic when closed) and a
    current segment ``cur[i]``; `project` tests the ``2 * window + 1`` segments around ``cur``.

    Build it with `from_loops` (the initial boundary loops) or `from_curves` (given polylines).
    """

    def __init__(self, A, B, idx, lo, hi, cyclic, cur, window: int = 3) -> None:
        self.A = np.asarray(A, float)
        self.B = np.asarray(B, float)
        self.D = self.B - self.A
        dd = np.einsum("ij,ij->i", self.D, self.D)
        self.dd = np.where(dd > 0, dd, 1.0)
        self.idx = np.asarray(idx, dtype=np.int64)
        self.lo = np.asarray(lo, dtype=np.int64)
        self.hi = np.asarray(hi, dtype=np.int64)
        self.cyclic = np.asarray(cyclic, bool)
        self.cur = np.asarray(cur, dtype=np.int64)
        self.offsets = np.arange(-int(window), int(window) + 1)

    @property
    def n(self) -> int:
        return len(self.idx)

    def polylines(self) -> list[np.ndarray]:
        """The segments as 2-point polylines (for drawing and tests)."""
        return [np.array([a, b]) for a, b in zip(self.A, self.B)]

    def project(self, P: np.ndarray) -> np.ndarray:
        """Project the rows of ``P`` (one per constrained vertex, in ``idx`` order); updates ``cur``."""
        if not self.n:
            return P
        c = self.cur[:, None] + self.offsets[None, :]
        length = (self.hi - self.lo + 1)[:, None]
        wrapped = self.lo[:, None] + np.mod(c - self.lo[:, None], length)
        clipped = np.clip(c, self.lo[:, None], self.hi[:, None])
        seg = np.where(self.cyclic[:, None], wrapped, clipped)
        A = self.A[seg]
        D = self.D[seg]
        p = P[:, None, :]
        t = np.clip(np.einsum("ijk,ijk->ij", p - A, D) / self.dd[seg], 0.0, 1.0)
        Q = A + t[..., None] * D
        d2 = np.einsum("ijk,ijk->ij", p - Q, p - Q)
        k = np.argmin(d2, axis=1)
        rows = np.arange(self.n)
        self.cur = seg[rows, k]
        out = Q[rows, k]
        exact = getattr(self, "exact", None)
        if exact:  # from the polyline onto the true curve: exact closest point, next to it
            which = getattr(self, "which", None)
            for ci, c in enumerate(exact):
                if c is None:
                    continue
                sel = which == ci
                if sel.any():
                    out[sel, :2] = c.closest(out[sel, :2])
        return out

    @classmethod
    def from_loops(cls, loops, P0: np.ndarray, fixed: np.ndarray, window: int = 3) -> "CurveConstraint":
        """Slide on the initial boundary polylines, each split into pieces at the fixed vertices.

        Parameters
        ----------
        loops : list of ordered vertex index arrays
        P0 : (n, d) initial constraint-space positions
        fixed : (n,) bool mask
        """
        A, B, idx, lo, hi, cyc, cur = [], [], [], [], [], [], []
        off = 0
        for loop in loops:  # per loop, vectorised inside
            L = len(loop)
            if L < 2:
                continue
            fpos = np.flatnonzero(fixed[loop])
            if len(fpos):
                loop = np.roll(loop, -fpos[0])
                fpos = fpos - fpos[0]
            pts = P0[loop]
            A.append(pts)
            B.append(np.roll(pts, -1, axis=0))
            pos = np.flatnonzero(~fixed[loop])
            idx.append(loop[pos])
            if len(fpos):
                j = np.searchsorted(fpos, pos, side="right") - 1
                nxt = np.r_[fpos, L][j + 1]
                lo.append(off + fpos[j])
                hi.append(off + nxt - 1)
                cyc.append(np.zeros(len(pos), bool))
            else:
                lo.append(np.full(len(pos), off))
                hi.append(np.full(len(pos), off + L - 1))
                cyc.append(np.ones(len(pos), bool))
            cur.append(off + pos)
            off += L
        if not A:
            d = P0.shape[1]
            e = np.zeros(0, dtype=np.int64)
            return cls(np.zeros((0, d)), np.zeros((0, d)), e, e, e, e.astype(bool), e, window)
        cat = np.concatenate
        return cls(cat(A), cat(B), cat(idx), cat(lo), cat(hi), cat(cyc), cat(cur), window)

    @classmethod
    def from_curves(
        cls, curves, loops, P0: np.ndarray, fixed: np.ndarray, closed=None, edge_length: float | None = None
    ) -> "CurveConstraint":
        """Slide on given polylines: every boundary loop goes to the nearest curve (mean distance).

        Parameters
        ----------
        curves : list of (k, d) polylines in the constraint space (a closed one may repeat its first
            point or be flagged in ``closed``)
        loops : boundary loops of the mesh
        P0 : (n, d) initial constraint-space positions
        fixed : (n,) bool mask
        closed : list of bool, optional (default: every curve is closed; a repeated last point is
            dropped)
        edge_length : the longest mesh boundary edge, to size the search window
        """
        d = P0.shape[1]
        polys, flags = [], []
        for i, c in enumerate(curves):
            c = np.asarray(c, float)
            if c.ndim != 2 or c.shape[1] < d or len(c) < 2 or not np.isfinite(c).all():
                raise InputError(f"boundary curve {i} must be a list of at least 2 finite points of dimension {d}")
            c = c[:, :d]
            is_closed = bool(closed[i]) if closed is not None else True
            if np.allclose(c[0], c[-1]):
                c = c[:-1]
                is_closed = True
            polys.append(np.vstack([c, c[:1]]) if is_closed else c)
            flags.append(is_closed)
        offs = np.cumsum([0] + [len(p) - 1 for p in polys])
        A = np.concatenate([p[:-1] for p in polys])
        B = np.concatenate([p[1:] for p in polys])
        seglen = np.linalg.norm(B - A, axis=1)
        idx, lo, hi, cyc, cur = [], [], [], [], []
        for loop in loops:
            pos = loop[~fixed[loop]]
            if not len(pos):
                continue
            pts = P0[pos]
            best, best_d = 0, np.inf
            for ci, p in enumerate(polys):  # a few curves
                dist = np.linalg.norm(pts - closest_on_segments(pts, p[:-1], p[1:]), axis=1).mean()
                if dist < best_d:
                    best, best_d = ci, dist
            a, b = polys[best][:-1], polys[best][1:]
            D = b - a
            dd = np.where((D * D).sum(1) > 0, (D * D).sum(1), 1.0)
            t = np.clip(((pts[:, None, :] - a) * D).sum(-1) / dd, 0, 1)
            dist = ((pts[:, None, :] - a - t[..., None] * D) ** 2).sum(-1)
            idx.append(pos)
            cur.append(offs[best] + np.argmin(dist, axis=1))
            lo.append(np.full(len(pos), offs[best]))
            hi.append(np.full(len(pos), offs[best + 1] - 1))
            cyc.append(np.full(len(pos), flags[best]))
        window = 3
        if edge_length is not None and len(seglen) and seglen.min() > 0:
            window = int(np.clip(np.ceil(edge_length / np.median(seglen)) + 2, 3, 64))
        if not idx:
            e = np.zeros(0, dtype=np.int64)
            return cls(A, B, e, e, e, e.astype(bool), e, window)
        cat = np.concatenate
        out = cls(A, B, cat(idx), cat(lo), cat(hi), cat(cyc), cat(cur), window)
        out.curves = polys
        out.closed = flags
        out.which = np.searchsorted(offs, out.lo, side="right") - 1  # the curve of each vertex
        return out
