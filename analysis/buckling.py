"""Geometric stiffness and linear (eigenvalue) buckling of frames.

The geometric stiffness of a beam with axial force ``P`` (tension positive) is ``k_G = (P/L)·G_m``
(McGuire, Gallagher & Ziemian eq. 9.18 without the Wagner terms, as in PyNite). The buckling load
factors λ solve ``(K + λ K_G) φ = 0``; ``μ = 1/λ`` is an eigenvalue of ``K⁻¹(−K_G)``, and the first
(smallest positive) λ comes from the largest μ. ARPACK (`scipy.sparse.linalg.eigs`) iterates on the
operator ``x ↦ K⁻¹(−K_G x)`` and so reuses the LU of the static solve; when that fails to converge
the fallback is `scipy.sparse.linalg.eigsh` in buckling mode (shift-invert, its own factorisation).

Examples
--------
A pinned–pinned column of 20 beams under 1 kN against Euler's ``π²EI/L²``:

>>> import numpy as np
>>> from topofind.analysis.frame import FrameModel, analyse
>>> from topofind.analysis.sections import CHS, S355
>>> z = np.linspace(0, 5, 21)
>>> m = FrameModel(np.c_[0 * z, 0 * z, z], np.c_[np.arange(20), np.arange(1, 21)], CHS(0.1, 0.005), S355,
...                supports=[[0, 1, 1, 1, 0, 0, 1], [20, 1, 1, 0, 0, 0, 0]], loads=[[20, 0, 0, -1e3, 0, 0, 0]])
>>> lam = analyse(m).buckling_factor
>>> bool(abs(lam / (np.pi**2 * S355.E * m.section.I / 5**2 / 1e3) - 1) < 1e-5)
True
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["local_unit_geometric", "local_geometric_stiffness", "geometric_stiffness",
           "critical_load_factor", "buckling_factors"]


def local_unit_geometric(L: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local geometric stiffness for ``P = 1``, split as ``(bending+axial, torsion per Ip/A)``.

    ``k_G = P·(gb + (Ip/A)·gt)``; both are ``(m, 12, 12)``.

    >>> gb, gt = local_unit_geometric(np.array([1.0]))
    >>> gb[0, 1, 1], gb[0, 4, 4], gt[0, 3, 9]
    (np.float64(1.2), np.float64(0.13333333333333333), np.float64(-1.0))
    """
    from .frame import _sym

    L = np.asarray(L, dtype=float)
    m = len(L)
    iL = 1 / L
    gb = _sym(np.zeros((m, 12, 12)), [
        (0, 0, iL), (6, 6, iL), (0, 6, -iL),
        (1, 1, 1.2 * iL), (7, 7, 1.2 * iL), (1, 7, -1.2 * iL),
        (1, 5, 0.1 + 0 * L), (1, 11, 0.1 + 0 * L), (5, 7, -0.1 + 0 * L), (7, 11, -0.1 + 0 * L),
        (2, 2, 1.2 * iL), (8, 8, 1.2 * iL), (2, 8, -1.2 * iL),
        (2, 4, -0.1 + 0 * L), (2, 10, -0.1 + 0 * L), (4, 8, 0.1 + 0 * L), (8, 10, 0.1 + 0 * L),
        (4, 4, 2 * L / 15), (5, 5, 2 * L / 15), (10, 10, 2 * L / 15), (11, 11, 2 * L / 15),
        (4, 10, -L / 30), (5, 11, -L / 30),
    ])
    gt = _sym(np.zeros((m, 12, 12)), [(3, 3, iL), (9, 9, iL), (3, 9, -iL)])
    return gb, gt


def local_geometric_stiffness(L, P, ip_over_a: float) -> np.ndarray:
    """Local geometric stiffness matrices ``(m, 12, 12)`` for axial forces ``P`` (tension > 0)."""
    gb, gt = local_unit_geometric(np.atleast_1d(np.asarray(L, dtype=float)))
    return np.asarray(P, dtype=float).reshape(-1, 1, 1) * (gb + ip_over_a * gt)


def geometric_stiffness(system, P: np.ndarray, section) -> sp.csc_matrix:
    """Free-DOF geometric stiffness of ``system`` (a `FrameSystem`) for axial forces ``P``."""
    return system.geometric_stiffness(P, float(2 * section.I / section.A))


def buckling_factors(factor, KG: sp.spmatrix, k: int = 2, tol: float = 1e-10,
                     v0: np.ndarray | None = None, K: sp.spmatrix | None = None):
    """The ``k`` smallest positive buckling load factors of ``(K + λ K_G) φ = 0``.

    Parameters
    ----------
    factor : Factorization
        LU of ``K`` (the free-DOF stiffness), reused by every iteration.
    KG : sparse matrix
        Free-DOF geometric stiffness of the reference load.
    k : int
        Number of eigenpairs asked of ARPACK (2 is robust against the double modes of tubes).
    tol : float
        ARPACK's relative tolerance on the eigenvalues μ = 1/λ (0 = machine precision).
    v0 : array, optional
        Starting vector (e.g. the mode of a nearby design).
    K : sparse matrix, optional
        The stiffness itself, only needed by the shift-invert fallback.

    Returns
    -------
    lam : (k,) array
        Load factors in increasing order; ``inf`` where the eigenvalue ``μ`` is not positive (no
        buckling under this load: it compresses nothing that could buckle).
    modes : (n_free, k) array
        The corresponding modes.
    """
    n = KG.shape[0]
    k = max(1, min(k, n - 2))
    if KG.nnz == 0 or not np.any(KG.data):
        return np.full(k, math.inf), np.zeros((n, k))
    if n <= 12:  # tiny: dense eigenproblem
        import scipy.linalg as sla

        A = factor.solve(-KG.toarray())
        mu, vec = sla.eig(A)
        order = np.argsort(-mu.real)[:k]
        mu, vec = mu.real[order], vec.real[:, order]
    else:
        op = spla.LinearOperator((n, n), matvec=lambda x: factor.solve(-(KG @ x)), dtype=float)
        try:
            mu, vec = spla.eigs(op, k=k, which="LR", tol=tol, v0=v0, ncv=max(2 * k + 1, 20), maxiter=20 * n)
            mu, vec = mu.real, vec.real
        except spla.ArpackNoConvergence:
            if K is None:
                raise
            lam0, vec = spla.eigsh(K, k=k, M=-KG, sigma=1.0, mode="buckling", tol=tol)
            mu = 1 / lam0
        order = np.argsort(-mu)
        mu, vec = mu[order], vec[:, order]
    with np.errstate(divide="ignore"):
        lam = np.where(mu > 0, 1 / np.where(mu > 0, mu, 1.0), math.inf)
    return lam, vec


def critical_load_factor(system, factor, P: np.ndarray, ip_over_a: float, k: int = 2,
                         tol: float = 1e-10, v0: np.ndarray | None = None):
    """First buckling load factor ``λ₁`` of a frame under axial forces ``P`` and its mode.

    Returns ``(λ₁, mode)``; ``λ₁ = inf`` when no buckling is possible (``P`` never compresses).
    """
    if not np.any(np.asarray(P) < 0):
        return math.inf, None
    KG = system.geometric_stiffness(P, ip_over_a)
    lam, vec = buckling_factors(factor, KG, k=k, tol=tol, v0=v0)
    return float(lam[0]), vec[:, 0]
