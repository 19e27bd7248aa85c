"""Constrained smoothing on a surface (docs/algorithms.md §6.2): Jacobi updates, vectorised with scipy.sparse.

Each iteration snapshots the positions, computes for every vertex a target

* ``"area"`` (the paper's choice): the area-weighted average of the centroids of its faces,
  c̄ = Σ A_f c_f / Σ A_f;
* ``"centroid"``: the average of its neighbours,

moves every free vertex by ``damping * (target - x)``, then applies the constraints: fixed
vertices stay where they are, boundary vertices slide on their boundary curve, all others go back
onto the surface (vertical projection on a height field, closest point on a NURBS surface).
It stops after ``iterations`` or as soon as the largest move of an iteration is at most
``tolerance``.

The incidence matrices are built once; face areas and centroids are recomputed every iteration
with numpy on dense (m_s, s) blocks of equal-size faces.

Examples
--------
>>> import numpy as np
>>> from topofind.polygons import PolyMesh
>>> m = PolyMesh.grid(4, 4)
>>> rng = np.random.default_rng(0)
>>> V = m.vertices.copy()
>>> inner = ~m.boundary_mask()
>>> V[inner, :2] += rng.uniform(-0.05, 0.05, (inner.sum(), 2))
>>> res = relax(V, m.faces, iterations=200, tolerance=1e-10)
>>> res.stop_reason, bool(np.abs(res.vertices - m.vertices).max() < 1e-6)
('tolerance', True)
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from topofind.errors import ComputationError, InputError
from topofind.polygons import PolyMesh

from .constraints import CurveConstraint, _turning_points, detect_corners, make_space

__all__ = ["relax", "RelaxResult", "RelaxationError", "AreaSmoother", "CentroidSmoother", "FoldGuard"]


class RelaxationError(ComputationError):
    """The relaxation cannot go on: a position became NaN/infinite, or the iteration diverged."""


@dataclass
class RelaxResult:
    """Outcome of `relax`.

    Attributes
    ----------
    vertices : (n, 3) relaxed positions
    parameters : (n, d) constraint-space coordinates ((x, y) plan, (u, v), or xyz)
    iterations : int, iterations run
    stop_reason : "tolerance" or "iterations", followed by "; fold guard held back N vertex moves
        in K iterations" when the fold guard had to hold back
    held_back : int, vertex moves the fold guard refused (0: it never had to)
    max_move : float, largest vertex displacement of the last iteration
    history : (iterations,) largest displacement of every iteration
    fixed, boundary, surface : index arrays of the three constraint classes
    seconds : wall-clock time of the iterations
    """

    vertices: np.ndarray
    parameters: np.ndarray
    iterations: int
    stop_reason: str
    max_move: float
    history: np.ndarray
    fixed: np.ndarray
    boundary: np.ndarray
    surface: np.ndarray
    seconds: float = 0.0
    curve: CurveConstraint | None = field(default=None, repr=False)
    held_back: int = 0

    def summary(self) -> dict:
        return {
            "iterations": int(self.iterations),
            "stop_reason": self.stop_reason,
            "max_move": float(self.max_move),
            "fixed": int(len(self.fixed)),
            "boundary": int(len(self.boundary)),
            "surface": int(len(self.surface)),
            "seconds": round(float(self.seconds), 4),
            "held_back": int(self.held_back),
        }


def _pool(threads: int | None):
    """A shared thread pool (numpy and scipy.sparse release the GIL on large arrays), or None."""
    global _POOL
    n = min(os.cpu_count() or 1, 8) if threads is None else int(threads)
    if n < 2:
        return None
    if _POOL is None or _POOL._max_workers != n:
        _POOL = ThreadPoolExecutor(max_workers=n, thread_name_prefix="topofind-relax")
    return _POOL


_POOL: ThreadPoolExecutor | None = None
_PARALLEL_MIN = 20_000  # below this many vertices everything runs in the calling thread


def _run(pool, tasks):
    """Run the zero-argument callables ``tasks`` (on the pool when there are several)."""
    if pool is None or len(tasks) == 1:
        return [t() for t in tasks]
    return list(pool.map(lambda t: t(), tasks))


def _ranges(n: int, k: int) -> list[tuple[int, int]]:
    b = np.linspace(0, n, max(1, min(k, n)) + 1).astype(np.int64)
    return [(int(b[i]), int(b[i + 1])) for i in range(len(b) - 1)]


class _Smoother:
    """Targets of every vertex, computed on transposed positions XT (3, n), in vertex chunks."""

    def __init__(self, mesh: PolyMesh, threads: int | None = None) -> None:
        self.mesh = mesh
        n = mesh.n_vertices
        self.pool = _pool(threads) if n >= _PARALLEL_MIN else None
        self.k = self.pool._max_workers if self.pool is not None else 1
        self.vranges = _ranges(n, self.k)

    def prepare(self, XT: np.ndarray) -> None:
        """Per-iteration work shared by all vertex chunks (face areas and centroids)."""

    def chunk(self, XT: np.ndarray, lo: int, hi: int) -> np.ndarray:
        raise NotImplementedError

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """Targets (n, 3) of positions ``X`` (n, 3)."""
        XT = np.ascontiguousarray(np.asarray(X, float).T)
        self.prepare(XT)
        parts = _run(self.pool, [lambda lo=lo, hi=hi: self.chunk(XT, lo, hi) for lo, hi in self.vranges])
        return np.concatenate(parts, axis=1).T


class AreaSmoother(_Smoother):
    """Targets c̄_v = Σ_f A_f c_f / Σ_f A_f over the faces f around each vertex.

    Face areas (norm of the vector area) and centroids (vertex average) are recomputed at every
    call on dense blocks of equal-size faces; the sums over the faces around each vertex are one
    sparse product with the vertex-face incidence, built once.

    Parameters
    ----------
    mesh : PolyMesh
    threads : int, optional
        Worker threads for large meshes (default: the CPU count, at most 8).

    Examples
    --------
    >>> from topofind.polygons import PolyMesh
    >>> m = PolyMesh.grid(2, 2)
    >>> AreaSmoother(m)(m.vertices)[4].tolist()
    [0.5, 0.5, 0.0]
    """

    def __init__(self, mesh: PolyMesh, threads: int | None = None) -> None:
        super().__init__(mesh, threads)
        self.W = np.empty((mesh.n_faces, 4))
        self.blocks = []
        for idx in mesh.size_groups():  # one block per face size, split into chunks
            s = int(mesh.face_sizes[idx[0]])
            for lo, hi in _ranges(len(idx), self.k):
                sel = idx[lo:hi]
                contiguous = len(sel) and sel[-1] - sel[0] == len(sel) - 1
                cols = [np.ascontiguousarray(mesh.faces[sel, i]) for i in range(s)]
                self.blocks.append(self._block(sel, contiguous, s, cols))
        VF = mesh.incidence()
        self.VF = [VF[lo:hi] for lo, hi in self.vranges]
        self._unweighted = None

    def _block(self, sel, contiguous, s, cols):
        m = len(sel)
        buf = np.empty((3 * min(s, 4), m))
        tmp = np.empty((9, m))
        W = self.W
        rows = slice(int(sel[0]), int(sel[-1]) + 1) if contiguous else sel
        inv_s = 1.0 / s

        def run(XT):
            if s in (3, 4):
                for i in range(s):
                    for c in range(3):
                        np.take(XT[c], cols[i], out=buf[3 * i + c])
                p = [buf[3 * i : 3 * i + 3] for i in range(s)]
                d1, d2, cr = tmp[0:3], tmp[3:6], tmp[6:9]
                if s == 4:
                    np.subtract(p[2], p[0], out=d1)
                    np.subtract(p[3], p[1], out=d2)
                else:
                    np.subtract(p[1], p[0], out=d1)
                    np.subtract(p[2], p[0], out=d2)
                csum = p[0]
                for q in p[1:]:
                    csum += q
            else:
                P = XT[:, np.stack(cols, axis=1)]  # (3, m, s)
                csum = P.sum(axis=2)
                d = P[:, :, 1:] - P[:, :, :1]
                va = np.cross(d[:, :, :-1], d[:, :, 1:], axis=0).sum(axis=2)
                d1 = d2 = None
                cr = va
            if d1 is not None:
                np.multiply(d1[1], d2[2], out=cr[0])
                cr[0] -= d1[2] * d2[1]
                np.multiply(d1[2], d2[0], out=cr[1])
                cr[1] -= d1[0] * d2[2]
                np.multiply(d1[0], d2[1], out=cr[2])
                cr[2] -= d1[1] * d2[0]
            cr *= cr
            A = np.sqrt(cr.sum(axis=0))  # twice the area; the factor cancels in the ratio
            As = A * inv_s
            for c in range(3):
                W[rows, c] = csum[c] * As
            W[rows, 3] = A

        return run

    def prepare(self, XT):
        _run(self.pool, [lambda b=b: b(XT) for b in self.blocks])

    def chunk(self, XT, lo, hi):
        S = self.VF[self.vranges.index((lo, hi))] @ self.W
        den = S[:, 3]
        tiny = den <= 1e-300
        if tiny.any():  # every face around the vertex is degenerate: unweighted face centroids
            if self._unweighted is None:
                self._unweighted = CentroidSmoother(self.mesh, faces=True, threads=1)
            S[tiny, :3] = self._unweighted.M[lo:hi][tiny] @ XT.T
            den = np.where(tiny, 1.0, den)
        return S[:, :3].T / den


class CentroidSmoother(_Smoother):
    """Targets: the average of the neighbours (or, with ``faces=True``, of the face centroids).

    Examples
    --------
    >>> from topofind.polygons import PolyMesh
    >>> m = PolyMesh.grid(2, 2)
    >>> CentroidSmoother(m)(m.vertices)[4].tolist()
    [0.5, 0.5, 0.0]
    """

    def __init__(self, mesh: PolyMesh, faces: bool = False, threads: int | None = None) -> None:
        super().__init__(mesh, threads)
        if faces:
            VF = mesh.incidence()
            S = sp.diags(1.0 / mesh.face_sizes) @ VF.T.tocsr()  # face centroids (m, n)
            M = VF @ S
        else:
            M = mesh.adjacency()
        deg = np.asarray(M.sum(axis=1)).ravel()
        deg[deg == 0] = 1.0
        self.M = (sp.diags(1.0 / deg) @ M).tocsr()
        self.Mj = [self.M[lo:hi] for lo, hi in self.vranges]

    def chunk(self, XT, lo, hi):
        Mj = self.Mj[self.vranges.index((lo, hi))]
        return np.stack([Mj @ XT[c] for c in range(3)])


class FoldGuard:
    """Keeps the plan embedding: a sound face (in the constraint plane: plan (x, y), or (u, v)) —
    a positive signed area, and for a quad no crossing of itself — never folds.

    `hold_back` is the step-size control: after an iteration, the vertices of every face it would
    invert go back to where they were (a zero step for them), until no face is inverted; a face
    inverted from the start is left to the smoothing (it may come right) and guarded from then on.

    >>> from topofind.polygons import PolyMesh
    >>> m = PolyMesh.grid(2, 2)
    >>> g = FoldGuard(m, m.vertices[:, :2].T)
    >>> Y = m.vertices[:, :2].T.copy(); Y[:, 4] = (2.5, 2.5)     # the centre thrown outside
    >>> held = g.hold_back(Y, m.vertices[:, :2].T)
    >>> held, Y[:, 4].tolist()
    (1, [0.5, 0.5])
    """

    def __init__(self, mesh: PolyMesh, PT: np.ndarray) -> None:
        self.groups = [(idx, [np.ascontiguousarray(mesh.faces[idx, i]) for i in range(int(mesh.face_sizes[idx[0]]))])
                       for idx in mesh.size_groups()]
        self.m = mesh.n_faces
        self.sign = 1.0 if self.areas(PT).sum() >= 0 else -1.0
        self.sound = self.positive(PT)

    def areas(self, PT: np.ndarray) -> np.ndarray:
        """Twice the signed areas of the faces, from the first two rows of ``PT`` (d, n)."""
        x, y = PT[0], PT[1]
        out = np.empty(self.m)
        for idx, cols in self.groups:
            a = np.zeros(len(idx))
            for i in range(len(cols)):
                j = cols[(i + 1) % len(cols)]
                a += x[cols[i]] * y[j] - x[j] * y[cols[i]]
            out[idx] = a
        return out

    def positive(self, PT: np.ndarray) -> np.ndarray:
        """Faces unfolded in ``PT``: a positive area, and a quad not crossing itself (one of its
        diagonals splits it into two positive triangles; `topofind.geometry.embedding.folded_faces`)."""
        x, y = PT[0], PT[1]
        out = np.empty(self.m, bool)
        s = self.sign
        for idx, cols in self.groups:
            if len(cols) != 4:
                a = np.zeros(len(idx))
                for i in range(len(cols)):
                    j = cols[(i + 1) % len(cols)]
                    a += x[cols[i]] * y[j] - x[j] * y[cols[i]]
                out[idx] = s * a > 0
                continue
            X = [x.take(c) for c in cols]
            Y = [y.take(c) for c in cols]
            ex = [X[(i + 1) % 4] - X[i] for i in range(4)]  # edge i: from vertex i to i + 1
            ey = [Y[(i + 1) % 4] - Y[i] for i in range(4)]

            def corner(i):  # the corner at vertex i turns left (for s > 0)
                a = ex[i - 1] * ey[i]
                a -= ey[i - 1] * ex[i]
                return a > 0 if s > 0 else a < 0

            # positive corners at 1 and 3 (or 0 and 2): two positive triangles on one diagonal,
            # hence a positive area too
            ok = corner(1)
            ok &= corner(3)
            other = corner(0)
            other &= corner(2)
            ok |= other
            out[idx] = ok
        return out

    def folded(self, PT: np.ndarray) -> np.ndarray:
        """Sound faces that ``PT`` folds (indices); newly sound faces join the guarded ones."""
        positive = self.positive(PT)
        bad = np.flatnonzero(self.sound & ~positive)
        self.sound |= positive
        return bad

    def hold_back(self, PT: np.ndarray, PT_prev: np.ndarray, XT=None, XT_prev=None, rounds: int = 50) -> int:
        """Put back (in place) the vertices of faces ``PT`` would invert; returns how many."""
        held = np.zeros(PT.shape[1], bool)
        for _ in range(rounds):
            bad = self.folded(PT)
            if not len(bad):
                break
            verts = np.unique(np.concatenate([_face_vertices(*item) for item in _by_group(self.groups, bad)]))
            held[verts[(PT[:, verts] != PT_prev[:, verts]).any(axis=0)]] = True
            PT[:, verts] = PT_prev[:, verts]
            if XT is not None:
                XT[:, verts] = XT_prev[:, verts]
        else:  # still folding: the whole step is refused
            PT[:] = PT_prev
            if XT is not None:
                XT[:] = XT_prev
            held[:] = True
        return int(held.sum())


def _by_group(groups, faces: np.ndarray):
    """The positions, within each size group, of the faces ``faces``."""
    out = []
    for idx, cols in groups:
        pos = np.flatnonzero(np.isin(idx, faces))
        out.append((cols, pos))
    return out


def _face_vertices(cols, pos) -> np.ndarray:
    return np.concatenate([c[pos] for c in cols]) if len(pos) else np.zeros(0, np.int64)


def _check_int(name, value, minimum=1):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise InputError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def _check_float(name, value, lo=None, hi=None, lo_open=False, hi_open=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(v):
        raise InputError(f"{name} must be finite, got {value!r}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise InputError(f"{name} must be {'>' if lo_open else '>='} {lo}, got {v}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise InputError(f"{name} must be {'<' if hi_open else '<='} {hi}, got {v}")
    return v


def _first_bad(X, where=""):
    bad = ~np.isfinite(X).reshape(len(X), -1).all(axis=1)
    return int(np.flatnonzero(bad)[0]) if bad.any() else None


def relax(  # noqa: C901 - over the limit; to split (docs/architecture.md)
    vertices,
    faces=None,
    surface=None,
    *,
    fixed=None,
    corner_angle: float | None = 30.0,
    curves=None,
    closed=None,
    domain=None,
    parameters=None,
    boundary: str = "slide",
    method: str = "area",
    iterations: int = 20,
    tolerance: float = 0.0,
    damping: float = 0.5,
    callback=None,
    threads: int | None = None,
    fold_guard: bool = True,
) -> RelaxResult:
    """Relax a mesh on a surface with the paper's constraints (docs/algorithms.md §6).

    Parameters
    ----------
    vertices : (n, 3) array, or a `PolyMesh` (then ``faces`` is ignored)
    faces : list of index sequences or (m, k) array padded with -1
    surface : None | height field | NurbsSurface | callable f(x, y)
        None relaxes in 3-D without a surface constraint.
    fixed : int array, optional
        Vertices that do not move (corners, poles, point features).
    corner_angle : float or None
        Without ``curves``: boundary vertices turning by more than this (degrees) are fixed. With
        ``curves``: every kink of a curve (and each end of an open curve) pins its nearest boundary
        vertex onto it. None disables the detection.
    curves : list of (k, d) polylines, optional
        Boundary curves in the constraint space (plan (x, y) for a height field, (u, v) for a NURBS
        surface, xyz without surface). Default: the initial boundary loops, split at the fixed
        vertices, each vertex sliding on its own piece.
    closed : list of bool, optional
        Whether each of ``curves`` is closed (default: all closed).
    domain : optional
        Trimmed domain of a NURBS surface in (u, v) (`Domain`, shapely polygon or loops).
    parameters : (n, 2) array, optional
        Initial constraint-space coordinates, when the mesh lives in the plan / parameter plane
        (e.g. a mesh in (u, v) to map onto a NURBS surface); default: projection of ``vertices``.
    boundary : "slide" | "fixed" | "free"
        Boundary vertices slide on their curve, stay fixed, or go on the surface like the others.
    method : "area" | "centroid"
        Area-weighted face centroids (the paper) or neighbour average.
    iterations : int >= 1
        Maximum number of iterations.
    tolerance : float >= 0
        Stop when an iteration's largest displacement is at most this.
    damping : float in (0, 2)
        Fraction of the way to the target moved per iteration.
    callback : callable(k, X), optional
        Called after every iteration with its number and the positions (n, 3) (a view).
    threads : int, optional
        Worker threads for meshes of 20,000 vertices or more (default: CPU count, at most 8).
    fold_guard : bool
        Keep the plan embedding (`FoldGuard`): a step that would invert a face is held back for
        that face's vertices; the stop reason then says how often. False: the paper-era smoothing.

    Returns
    -------
    RelaxResult

    Raises
    ------
    InputError
        Bad arguments or input (non-positive iterations, NaN coordinates...).
    RelaxationError
        A position becomes NaN or infinite (e.g. the surface is undefined there) or the iteration
        diverges; the message names a vertex and the iteration.

    Examples
    --------
    >>> import numpy as np
    >>> from topofind.polygons import PolyMesh
    >>> m = PolyMesh.grid(6, 6, size=(2.0, 2.0), origin=(-1.0, -1.0))
    >>> dome = lambda x, y: 1.0 - 0.2 * (x ** 2 + y ** 2)
    >>> r = relax(m, surface=dome, iterations=10)
    >>> r.iterations, r.stop_reason, len(r.fixed)
    (10, 'iterations', 4)
    >>> bool(np.abs(r.vertices[:, 2] - dome(r.vertices[:, 0], r.vertices[:, 1])).max() < 1e-12)
    True
    """
    mesh = vertices if hasattr(vertices, "boundary_loops") else PolyMesh(vertices, faces)
    iterations = _check_int("iterations", iterations, 1)
    tolerance = _check_float("tolerance", tolerance, lo=0.0)
    damping = _check_float("damping", damping, lo=0.0, hi=2.0, lo_open=True, hi_open=True)
    if method not in ("area", "centroid"):
        raise InputError(f"method must be 'area' or 'centroid', got {method!r}")
    if boundary not in ("slide", "fixed", "free"):
        raise InputError(f"boundary must be 'slide', 'fixed' or 'free', got {boundary!r}")
    if corner_angle is not None:
        corner_angle = _check_float("corner_angle", corner_angle, lo=0.0, hi=180.0)
    n = mesh.n_vertices
    space = make_space(surface, domain)
    dim = space.dim

    # -- initial constraint-space coordinates PT (d, n) and positions XT (3, n) on the surface
    XT = np.ascontiguousarray(mesh.vertices.T)
    parT = None
    if parameters is not None:
        parameters = np.asarray(parameters, float)
        if parameters.ndim != 2 or len(parameters) != n or parameters.shape[1] < dim:
            raise InputError(f"parameters must be an ({n}, {dim}) array")
        if not np.isfinite(parameters).all():
            raise InputError(f"parameters of vertex {_first_bad(parameters)} are not finite")
        parT = np.ascontiguousarray(parameters[:, :dim].T)
    PT = np.array(space.init_param(XT, parT), float)
    XT = np.ascontiguousarray(space.lift(PT))
    bad = _first_bad(XT.T)
    if bad is not None:
        raise RelaxationError(
            f"the surface is undefined at vertex {bad} (constraint-space point {np.round(PT[:, bad], 6).tolist()})"
        )

    # -- constraint classes
    fixed_mask = np.zeros(n, bool)
    if fixed is not None:
        f = np.asarray(fixed, dtype=np.int64).reshape(-1)
        if ((f < 0) | (f >= n)).any():
            raise InputError(f"fixed names a vertex outside 0..{n - 1}")
        fixed_mask[f] = True
    loops = mesh.boundary_loops()
    bmask = mesh.boundary_mask()
    if boundary == "fixed":
        fixed_mask |= bmask
    curve = None
    if boundary == "slide":
        P = PT.T.copy()
        if curves is None:
            fixed_mask[detect_corners(XT.T, loops, corner_angle)] = True
            curve = CurveConstraint.from_loops(loops, P, fixed_mask)
        else:
            # true curves (`topofind.geometry.curves.CurveLoop`): slide on their polygon, then
            # onto the curve itself by exact closest point
            exact = [c if getattr(c, "exact", False) and hasattr(c, "closest") else None for c in curves]
            curves = [np.asarray(c, float) for c in curves]
            bidx = np.flatnonzero(bmask)
            pinned = []
            if corner_angle is not None and len(bidx):
                for i, c in enumerate(curves):  # pin the nearest boundary vertex to every kink
                    if c.ndim != 2 or c.shape[1] < dim:
                        raise InputError(f"boundary curve {i} must be a list of points of dimension {dim}")
                    cl = True if closed is None else bool(closed[i])
                    cc = c[:-1] if (len(c) > 2 and np.allclose(c[0], c[-1])) else c
                    for k in _turning_points(cc[:, :dim], cl, corner_angle):
                        j = bidx[np.argmin(np.linalg.norm(P[bidx] - cc[k, :dim], axis=1))]
                        fixed_mask[j] = True
                        P[j] = cc[k, :dim]
                        pinned.append(j)
            be = mesh.boundary_edges()
            elen = float(np.linalg.norm(P[be[:, 0]] - P[be[:, 1]], axis=1).max()) if len(be) else None
            curve = CurveConstraint.from_curves(curves, loops, P, fixed_mask, closed=closed, edge_length=elen)
            if any(c is not None for c in exact) and dim == 2:
                curve.exact = exact
            if pinned:
                pinned = np.asarray(pinned)
                PT[:, pinned] = P[pinned].T
                XT[:, pinned] = space.lift(np.ascontiguousarray(PT[:, pinned]))
        if curve.n:  # place the sliding vertices on their curves
            PT[:, curve.idx] = curve.project(P[curve.idx]).T
            XT[:, curve.idx] = space.lift(np.ascontiguousarray(PT[:, curve.idx]))
    fixed_idx = np.flatnonzero(fixed_mask)
    bidx = curve.idx if curve is not None else np.zeros(0, np.int64)
    on_surface = np.setdiff1d(np.flatnonzero(~fixed_mask), bidx)
    XT_fixed = XT[:, fixed_idx].copy()
    PT_fixed = PT[:, fixed_idx].copy()

    smoother = AreaSmoother(mesh, threads) if method == "area" else CentroidSmoother(mesh, threads=threads)
    pool = smoother.pool
    diag = float(np.linalg.norm(np.ptp(XT, axis=1))) or 1.0
    history = np.zeros(iterations)
    stop = "iterations"
    YT = np.empty_like(XT)
    chunks = []
    for lo, hi in smoother.vranges:  # boundary vertices of every chunk, and where they sit in bidx
        sel = np.flatnonzero((bidx >= lo) & (bidx < hi))
        chunks.append((lo, hi, bidx[sel] - lo, sel))
    QbT = None

    def step_a(lo, hi):
        T = smoother.chunk(XT, lo, hi)
        Xc = XT[:, lo:hi]
        Yc = YT[:, lo:hi]
        np.subtract(T, Xc, out=Yc)
        Yc *= damping
        Yc += Xc

    def step_b(lo, hi, loc, sel):
        Q = np.array(space.to_param(YT[:, lo:hi], PT[:, lo:hi]), float)
        if len(loc):
            Q[:, loc] = QbT[:, sel]
        Xn = space.lift(Q)
        d = Xn - XT[:, lo:hi]
        d2 = np.einsum("ij,ij->j", d, d)
        # only this chunk's columns are read here, and nothing else reads XT until the next
        # iteration: commit in place (a NaN or a divergence raises before the results are used)
        PT[:, lo:hi] = Q
        XT[:, lo:hi] = Xn
        return Q, d2

    guard = FoldGuard(mesh, PT if dim == 2 else XT) if fold_guard and mesh.n_faces else None
    held_moves = held_iterations = 0
    t0 = time.perf_counter()
    k = 0
    move = 0.0
    for k in range(1, iterations + 1):
        if guard is not None:
            XT_prev, PT_prev = XT.copy(), PT.copy()
        smoother.prepare(XT)
        _run(pool, [lambda lo=lo, hi=hi: step_a(lo, hi) for lo, hi in smoother.vranges])
        YT[:, fixed_idx] = XT_fixed
        if len(bidx):
            Qb = space.to_param(np.ascontiguousarray(YT[:, bidx]), np.ascontiguousarray(PT[:, bidx]))
            QbT = np.ascontiguousarray(curve.project(np.ascontiguousarray(np.asarray(Qb).T)).T)
        out = _run(pool, [lambda c=c: step_b(*c) for c in chunks])
        d2 = np.concatenate([o[1] for o in out])
        move2 = float(d2.max()) if len(d2) else 0.0
        if not np.isfinite(move2):
            bad = int(np.flatnonzero(~np.isfinite(d2))[0])
            Q = np.concatenate([o[0] for o in out], axis=1)
            raise RelaxationError(
                f"iteration {k}: vertex {bad} left the surface's domain or became NaN "
                f"(constraint-space point {np.round(Q[:, bad], 6).tolist()})"
            )
        move = float(np.sqrt(move2))
        if move > 2.0 * diag:
            bad = int(np.argmax(d2))
            raise RelaxationError(
                f"iteration {k}: the relaxation diverges (vertex {bad} moved {move:.3g}, "
                f"mesh size {diag:.3g}); lower the damping"
            )
        XT[:, fixed_idx] = XT_fixed
        PT[:, fixed_idx] = PT_fixed
        if guard is not None:
            held = guard.hold_back(PT, PT_prev, XT, XT_prev) if dim == 2 else guard.hold_back(XT, XT_prev, PT, PT_prev)
            if held:
                held_moves += held
                held_iterations += 1
        history[k - 1] = move
        if callback is not None:
            callback(k, XT.T)
        if move <= tolerance:
            stop = "tolerance"
            break
    seconds = time.perf_counter() - t0
    if held_iterations:
        stop = f"{stop}; fold guard held back {held_moves} vertex moves in {held_iterations} iterations"
    return RelaxResult(
        vertices=np.ascontiguousarray(XT.T),
        parameters=np.ascontiguousarray(PT.T),
        iterations=k,
        stop_reason=stop,
        max_move=move,
        history=history[:k],
        fixed=fixed_idx,
        boundary=np.sort(bidx),
        surface=on_surface,
        seconds=seconds,
        curve=curve,
        held_back=held_moves,
    )
