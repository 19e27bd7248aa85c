"""A fixed-plan thrust network (RhinoVAULT-like, compression only; docs/structural.md §6.2).

1. **Horizontal equilibrium** of the plan (the form diagram, kept fixed): at every free vertex
   Σ_j t_ij (x_j - x_i) = 0 (and y), linear in the compression force densities t = -q > 0:
   E_H t = 0 with E_H = [C_nᵀ diag(C x); C_nᵀ diag(C y)]. Uniform t is used when it already
   balances the plan; otherwise t is a bounded least-squares fit of E_H t = 0 with a tiny pull
   towards uniform t (so that the solution is unique): one sparse solve of the regularised normal
   equations, an active set clamping the force densities that leave the bounds, and, on small
   networks (<= 2,000 edges), ``scipy.optimize.lsq_linear(..., bounds=(t_min, t_max))``, keeping
   the better of the two. A plan that admits no compression-only solution
   keeps a non-zero residual |E_H t|, which is *reported*, not hidden.
2. **Vertical equilibrium** for z with the loads: D_n(q) z_n = p_z - D_f z_f. Scaling q by s gives
   z = a/s + b (a = D_n(q₀)⁻¹ p_z, b = -D_n(q₀)⁻¹ D_f z_f): the thrust scale is found in closed
   form, to put the highest vertex at a target height (1/s = min_i (H - b_i)/a_i) or to fit the
   input surface in least squares (1/s = aᵀ(z_t - b)/aᵀa). One factorisation of D_n(q₀) serves
   every solve.
3. **Self-weight**: the loads follow the 3-D tributary areas, so a few fixed-point iterations
   update p_z from the current z and re-solve (the scale is refitted every time).

Examples
--------
>>> from topofind.polygons import PolyMesh
>>> m = PolyMesh.grid(6, 6, size=(10.0, 10.0))
>>> tn = thrust_network(m, load=1.0, target_height=2.0)
>>> round(float(tn.vertices[:, 2].max()), 9), tn.compression_only, tn.residual_h < 1e-9
(2.0, True, True)
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from topofind.errors import InputError

from .fdm import FormFindingError, _check_connected, _Solver, as_mask, connectivity_matrix, tributary_loads

__all__ = ["thrust_network", "ThrustNetwork", "horizontal_equilibrium"]


@dataclass
class ThrustNetwork:
    """Outcome of `thrust_network`.

    Attributes
    ----------
    vertices : (n, 3) thrust network (plan unchanged, z solved)
    plan : (n, 2) form diagram
    edges : (m, 2)
    q : (m,) force densities, FDM convention (< 0 compression), scaled
    forces : (m,) axial forces q * l (kN, < 0 compression)
    horizontal_forces : (m,) q * l_plan (kN)
    loads : (n,) vertical nodal loads of the last iteration (kN, < 0 downward)
    reactions : (n, 3) support reactions
    supports : (n,) bool
    scale : float, thrust scale s (q = s q₀)
    residual_h : float, max norm of the horizontal out-of-balance force at a free vertex (kN)
    residual_h_rel : float, residual_h relative to the largest horizontal force at a vertex
    compression_only : bool, every edge in compression and the horizontal residual negligible
    self_weight_change : float, max change of z in the last self-weight iteration
    iterations : int, self-weight iterations run
    fit : "target" or "surface"
    """

    vertices: np.ndarray
    plan: np.ndarray
    edges: np.ndarray
    q: np.ndarray
    forces: np.ndarray
    horizontal_forces: np.ndarray
    loads: np.ndarray
    reactions: np.ndarray
    supports: np.ndarray
    scale: float
    residual_h: float
    residual_h_rel: float
    compression_only: bool
    self_weight_change: float
    iterations: int
    fit: str
    seconds: float = 0.0

    def summary(self) -> dict:
        return {
            "vertices": int(len(self.vertices)),
            "edges": int(len(self.edges)),
            "supports": int(self.supports.sum()),
            "fit": self.fit,
            "z_max": float(self.vertices[:, 2].max()),
            "scale": float(self.scale),
            "max_force": float(np.abs(self.forces).max()),
            "residual_h": float(self.residual_h),
            "residual_h_rel": float(self.residual_h_rel),
            "compression_only": bool(self.compression_only),
            "self_weight_iterations": int(self.iterations),
            "self_weight_change": float(self.self_weight_change),
            "seconds": round(float(self.seconds), 5),
        }


def _horizontal_matrix(C, plan, free):
    U = C @ plan  # (m, 2) plan edge vectors
    CnT = C[:, free].T.tocsr()
    return sp.vstack([CnT @ sp.diags(U[:, 0]), CnT @ sp.diags(U[:, 1])]).tocsr()


def horizontal_equilibrium(plan, edges, supports, t0=1.0, bounds=(0.1, 10.0), tol: float = 1e-10):
    """Compression force densities t > 0 balancing a fixed plan (least squares with bounds).

    Parameters
    ----------
    plan : (n, 2) form diagram
    edges : (m, 2)
    supports : (n,) bool mask or indices
    t0 : float or (m,) starting / preferred force densities (> 0)
    bounds : (t_min, t_max), relative to ``t0``
    tol : relative residual under which ``t0`` is accepted as it is

    Returns
    -------
    t : (m,) compression force densities (> 0)
    residual : float, max norm of the out-of-balance (kN for t in kN/m)
    relative : float, residual relative to the largest nodal horizontal force

    Examples
    --------
    >>> from topofind.polygons import PolyMesh
    >>> m = PolyMesh.grid(3, 3)
    >>> t, r, rel = horizontal_equilibrium(m.vertices[:, :2], m.edges, m.boundary_mask())
    >>> bool(np.allclose(t, 1.0)), r < 1e-12
    (True, True)
    """
    from scipy.optimize import lsq_linear

    plan = np.asarray(plan, float)[:, :2]
    n = len(plan)
    E = np.asarray(edges, dtype=np.int64)
    smask = as_mask(supports, n, "supports")
    free = np.flatnonzero(~smask)
    m = len(E)
    t0 = np.broadcast_to(np.asarray(t0, float), (m,)).copy()
    if (t0 <= 0).any() or not np.isfinite(t0).all():
        raise InputError("force densities of a thrust network must be positive (compression) and finite")
    C = connectivity_matrix(E, n)
    A = _horizontal_matrix(C, plan, free)
    lplan = np.linalg.norm(C @ plan, axis=1)

    def measure(t):
        r = (A @ t).reshape(2, -1)
        res = float(np.sqrt((r * r).sum(axis=0)).max()) if r.size else 0.0
        scale = np.abs(C[:, free]).T @ (t * lplan)  # sum of |horizontal force| at each free vertex
        ref = float(scale.max()) if len(scale) else 1.0
        return res, res / (ref or 1.0)

    res, rel = measure(t0)
    if rel <= tol or not len(free):
        return t0, res, rel
    lo, hi = bounds
    if not (0 < lo <= 1 <= hi):
        raise InputError(f"bounds must satisfy 0 < t_min <= 1 <= t_max (relative to t0), got {bounds}")
    L = float(lplan.mean()) or 1.0
    mu = 1e-4  # weak pull towards t0: a unique solution, negligible against an exact equilibrium
    D = sp.diags(t0)
    AD = (A @ D / L).tocsr()  # unknowns w = t / t0
    # 1. without the bounds: (ADᵀAD + mu² I) w = mu² 1, one sparse factorisation
    from scipy.sparse.linalg import splu

    N = (AD.T @ AD + mu * mu * sp.identity(m)).tocsc()
    try:
        w = splu(N).solve(np.full(m, mu * mu))
    except RuntimeError:
        w = np.full(m, np.nan)
    if np.isfinite(w).all() and (w >= lo).all() and (w <= hi).all():
        t = t0 * w
        res1, rel1 = measure(t)
        return t, res1, rel1
    # 2. with the bounds: an active-set method (Lawson-Hanson style feasible steps, one sparse
    #    factorisation per pass) on  min |AD w|² + mu² |w - 1|²,  lo <= w <= hi
    w = np.ones(m)
    at = np.zeros(m, np.int8)  # -1 at the lower bound, +1 at the upper bound, 0 free
    for _ in range(200):
        F = np.flatnonzero(at == 0)
        B = np.flatnonzero(at != 0)
        z = w.copy()
        if len(F):
            ADF = AD[:, F]
            rhs = np.full(len(F), mu * mu) - (ADF.T @ (AD[:, B] @ w[B]) if len(B) else 0.0)
            try:
                z[F] = splu((ADF.T @ ADF + mu * mu * sp.identity(len(F))).tocsc()).solve(rhs)
            except RuntimeError:
                break
        bad = (z[F] < lo) | (z[F] > hi)
        if bad.any():  # step towards z up to the first bounds, which become active
            d = z[F] - w[F]
            with np.errstate(divide="ignore", invalid="ignore"):
                alpha = np.where(d < 0, (lo - w[F]) / d, np.where(d > 0, (hi - w[F]) / d, np.inf))
            step = float(np.clip(alpha[bad].min(), 0.0, 1.0))
            w[F] = np.clip(w[F] + step * d, lo, hi)
            hit_lo = F[w[F] <= lo + 1e-12]
            hit_hi = F[w[F] >= hi - 1e-12]
            at[hit_lo] = -1
            at[hit_hi] = 1
            continue
        w = z
        g = AD.T @ (AD @ w) + mu * mu * (w - 1.0)  # gradient: release the bounds it pulls away from
        release = ((at == -1) & (g < -1e-14)) | ((at == 1) & (g > 1e-14))
        if not release.any():
            break
        at[release] = 0
    t = t0 * w
    res1, rel1 = measure(t)
    if rel1 > 1e-9 and m <= 2000:  # small problems: the exact bounded least squares as well
        M = sp.vstack([AD, mu * sp.identity(m)]).tocsr()
        b = np.r_[np.zeros(A.shape[0]), mu * np.ones(m)]
        sol = lsq_linear(M, b, bounds=(lo, hi), method="trf", lsmr_tol="auto", tol=1e-10, max_iter=200)
        t2 = t0 * sol.x
        res2, rel2 = measure(t2)
        if res2 < res1:
            return t2, res2, rel2
    return t, res1, rel1


def thrust_network(
    vertices,
    faces=None,
    supports=None,
    *,
    load: float = 1.0,
    target_height: float | None = None,
    fit_surface: bool | None = None,
    t0=1.0,
    bounds=(0.1, 10.0),
    self_weight: bool = True,
    iterations: int = 10,
    tol: float = 1e-9,
) -> ThrustNetwork:
    """A compression-only thrust network on a fixed plan (RhinoVAULT-like).

    Parameters
    ----------
    vertices : (n, 3) array or a `PolyMesh` (then ``faces`` is ignored); x, y are the plan, z the
        input surface (used by ``fit_surface``) and the support heights
    faces : faces of the mesh (for the tributary areas)
    supports : indices or (n,) mask (default: the boundary vertices)
    load : float > 0, load per unit area (kN/m²; self-weight per 3-D area, else per plan area)
    target_height : float, the height of the highest vertex
    fit_surface : bool, fit the thrust scale to the input z (least squares) instead; default:
        True when no ``target_height`` is given and the input z varies
    t0 : float or (m,), preferred compression force densities
    bounds : (t_min, t_max) relative to t0 for the horizontal fit
    self_weight : bool, loads from the 3-D tributary areas (fixed-point iterations)
    iterations : int, maximum self-weight iterations
    tol : float, stop the self-weight iterations when z changes less than this

    Returns
    -------
    ThrustNetwork

    Raises
    ------
    InputError
        Bad input: non-positive load, a target height below the supports, no support.
    FormFindingError
        A free vertex not connected to any support (named).
    """
    from topofind.polygons import PolyMesh

    t_start = time.perf_counter()
    mesh = vertices if hasattr(vertices, "boundary_loops") else PolyMesh(vertices, faces)
    X = mesh.vertices.copy()
    n = len(X)
    E = mesh.edges
    smask = mesh.boundary_mask() if supports is None else as_mask(supports, n, "supports")
    if not smask.any():
        raise FormFindingError("no support: the mesh has no boundary; give the supports")
    try:
        load = float(load)
    except (TypeError, ValueError):
        raise InputError(f"load must be a number, got {load!r}") from None
    if not np.isfinite(load) or load <= 0:
        raise InputError(f"load must be positive and finite, got {load}")
    if isinstance(iterations, bool) or not isinstance(iterations, (int, np.integer)) or iterations < 1:
        raise InputError(f"iterations must be an integer >= 1, got {iterations!r}")
    if target_height is not None:
        target_height = float(target_height)
        if not np.isfinite(target_height):
            raise InputError("target height must be finite")
    free = np.flatnonzero(~smask)
    fix = np.flatnonzero(smask)
    if not len(free):
        raise InputError("every vertex is a support: there is no free vertex to find")
    z_input = X[:, 2].copy()
    if fit_surface is None:
        fit_surface = target_height is None and np.ptp(z_input[free] if len(free) else z_input) > 1e-12
    if target_height is None and not fit_surface:
        raise InputError("give a target height (the input z is flat, there is no surface to fit)")
    plan = X[:, :2].copy()

    # 1. horizontal equilibrium on the fixed plan
    t, res_h, rel_h = horizontal_equilibrium(plan, E, smask, t0=t0, bounds=bounds)
    q0 = -t
    C = connectivity_matrix(E, n)
    _check_connected(E, q0, smask, n)
    solver = _Solver(C, q0, free, fix)
    zf = X[fix, 2]
    b = -solver.solve(solver.Df @ zf) if len(free) else np.zeros(0)

    def fit_scale(a):
        if fit_surface:
            aa = float(a @ a)
            lam = float(a @ (z_input[free] - b)) / aa if aa > 0 else 0.0
            if not lam > 0:
                raise InputError("the input surface does not rise above its supports: no compression thrust fits it")
            return lam
        pos = a > 1e-300 * max(float(np.abs(a).max()), 1.0)
        if not pos.any():
            raise InputError("the loads do not lift any vertex: cannot reach a target height")
        if target_height <= float(zf.max()) or (b[~pos] > target_height).any():
            raise InputError(f"target height {target_height} is not above the supports (highest at {zf.max():.6g})")
        return float(((target_height - b[pos]) / a[pos]).min())

    # 2.-3. vertical equilibrium with the thrust scale in closed form, then self-weight iterations
    Z = X.copy()
    Z[free, 2] = 0.0 if target_height is not None else z_input[free]
    geometry = Z if fit_surface else np.column_stack([plan, np.zeros(n)])
    p = tributary_loads(geometry, mesh, load, projected=not self_weight)
    change = np.inf
    k = 0
    for k in range(1, iterations + 1):
        a = solver.solve(p[free])
        lam = fit_scale(a)
        znew = a * lam + b
        change = float(np.abs(znew - Z[free, 2]).max()) if len(free) else 0.0
        Z[free, 2] = znew
        if not self_weight or (change <= tol and k > 1) or k == iterations:
            break
        p = tributary_loads(Z, mesh, load)
    q = q0 / lam
    U = C @ Z
    lengths = np.sqrt(np.einsum("ij,ij->i", U, U))
    lplan = np.linalg.norm(U[:, :2], axis=1)
    P = np.column_stack([np.zeros(n), np.zeros(n), p])
    out = C.T @ (q[:, None] * U) - P
    reactions = np.zeros((n, 3))
    reactions[fix] = out[fix]
    res_h = float(np.sqrt((out[free, :2] ** 2).sum(axis=1)).max()) if len(free) else 0.0
    ref = np.abs(C[:, free]).T @ (np.abs(q) * lplan)
    rel_h = res_h / (float(ref.max()) if len(ref) and ref.max() > 0 else 1.0)
    return ThrustNetwork(
        vertices=Z,
        plan=plan,
        edges=E,
        q=q,
        forces=q * lengths,
        horizontal_forces=q * lplan,
        loads=p,
        reactions=reactions,
        supports=smask,
        scale=1.0 / lam,
        residual_h=res_h,
        residual_h_rel=rel_h,
        compression_only=bool((q < 0).all() and rel_h <= 1e-6),
        self_weight_change=change,
        iterations=k,
        fit="surface" if fit_surface else "target",
        seconds=time.perf_counter() - t_start,
    )
