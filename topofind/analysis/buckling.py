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
           "critical_load_factor", "buckling_factors", "combination_buckling"]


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


def combination_buckling(factor, K: sp.spmatrix, KGs, tol: float = 1e-6, starts=None,
                         max_dim: int = 400, seed: int = 0):
    """First buckling load factor of several loadings sharing one stiffness, on one search space.

    A subspace method in the ``K`` inner product (a Davidson iteration whose preconditioner is the
    exact ``K⁻¹``, i.e. the static LU, so no new factorisation): for loading ``c`` the Ritz pair
    ``(μ, y)`` of largest μ on ``span V`` is corrected by ``t = K⁻¹(−K_G,c y − μ K y)``, which is
    appended to ``V``. For a single loading this is the Lanczos method on ``K⁻¹(−K_G)``; for the
    next loadings the space already holds the earlier modes, which are close to theirs, so each
    needs only a few corrections.

    Parameters
    ----------
    factor : Factorization
        LU of ``K``.
    K : sparse matrix
        The free-DOF stiffness.
    KGs : sequence of sparse matrices
        Geometric stiffness of each loading (``None`` for a loading that compresses nothing).
    tol : float
        Stop when ``‖K⁻¹(−K_G y) − μ y‖_K ≤ tol·μ`` (the eigenvalue is then far more accurate,
        typically ``tol²``).
    starts : (n, j) array, optional
        Vectors added to the space after the first loading has converged from a random start,
        e.g. the modes of a nearby design.

    Returns
    -------
    lam : (c,) array
        First load factor of each loading, ``inf`` where it cannot buckle.
    modes : (n, c) array
        Its mode (zeros where ``inf``).
    """
    n = K.shape[0]
    nc = len(KGs)
    lam = np.full(nc, math.inf)
    modes = np.zeros((n, nc))
    live = [c for c in range(nc) if KGs[c] is not None and KGs[c].nnz and np.any(KGs[c].data)]
    if not live:
        return lam, modes
    if n <= 30:
        for c in live:
            l, v = buckling_factors(factor, KGs[c], k=1)
            lam[c], modes[:, c] = l[0], v[:, 0]
        return lam, modes
    space = _KSubspace(K, min(max_dim, n), {c: KGs[c].T for c in live})  # CSR view of the symmetric K_G
    # Lanczos from a random vector first: a structured start (a symmetric design's static shape or
    # earlier modes) can stop the iteration on a converged second mode before the first appears
    v0 = np.random.default_rng(seed).standard_normal(n)
    space.add(v0, K @ v0)
    # first the first loading alone (Lanczos), then all the others together, one block solve per round
    for phase, group in enumerate(([live[0]], live[1:])):
        if phase == 1 and starts is not None:  # warm starts only enrich the space after a
            S = np.asarray(starts, dtype=float).reshape(n, -1)  # Lanczos run from a random vector
            q0 = space.p
            for j in range(S.shape[1]):
                if np.any(S[:, j]):
                    space.add(S[:, j], K @ S[:, j])
            space.grow(q0)
        pending = list(group)
        for c in pending:
            space.track(c)
        while pending:
            q = space.p
            ritz, R = space.ritz_residuals(pending)
            T = factor.solve(R).reshape(n, -1)
            for k, c in enumerate(list(pending)):
                th, sv = ritz[c]
                mu, r, t = th[-1], R[:, k], T[:, k]
                res = math.sqrt(abs(r @ t))
                done = (mu > 0 and res <= tol * mu) or (mu <= 0 and q > 20 and res <= tol * abs(th).max())
                if not done and not space.add(t, r):
                    if space.p >= space.max_dim:  # subspace full: ARPACK for this loading
                        l, v = buckling_factors(factor, KGs[c], k=2, tol=tol, v0=sv @ space.V[:q])
                        lam[c], modes[:, c] = l[0], v[:, 0]
                        pending.remove(c)
                        space.untrack(c)
                        continue
                    done = True  # no new direction: the Ritz pair is as good as it gets
                if done:
                    if mu > 0:
                        lam[c] = 1.0 / mu
                        modes[:, c] = sv @ space.V[:q]
                    pending.remove(c)
                    space.untrack(c)
            space.grow(q)
    return lam, modes


class _KSubspace:
    """A K-orthonormal basis (rows of ``V``, with ``KV = V K``) and, per tracked loading c, the
    projections ``MV[c] = V M_c`` and ``H[c] = V M_c Vᵀ`` of ``M_c = −K_G,c``."""

    def __init__(self, K, max_dim: int, Ms: dict):
        n = K.shape[0]
        self.max_dim, self.n, self.Ms = max_dim, n, Ms
        self.V = np.empty((max_dim, n))
        self.KV = np.empty((max_dim, n))
        self.p = 0
        self.MV: dict = {}
        self.H: dict = {}

    def add(self, t, Kt) -> bool:
        """Append ``t`` (with ``K t``), K-orthogonalised; False when full or nothing new."""
        V, KV, p = self.V, self.KV, self.p
        if p >= self.max_dim:
            return False
        nrm0 = math.sqrt(max(t @ Kt, 0.0))
        if nrm0 == 0:
            return False
        nrm = nrm0
        for _ in range(2):  # classical Gram-Schmidt, repeated only if it cancelled much (DGKS)
            if p:
                cf = V[:p] @ Kt
                t = t - cf @ V[:p]
                Kt = Kt - cf @ KV[:p]
            prev, nrm = nrm, math.sqrt(max(t @ Kt, 0.0))
            if nrm > 0.7 * prev:
                break
        if nrm <= 1e-10 * nrm0:
            return False
        V[p] = t / nrm
        KV[p] = Kt / nrm
        self.p = p + 1
        return True

    def track(self, c) -> None:
        """Start projecting loading c on the current space."""
        p, V = self.p, self.V
        self.MV[c] = np.empty((self.max_dim, self.n))
        self.MV[c][:p] = -(self.Ms[c] @ V[:p].T).T
        self.H[c] = np.zeros((self.max_dim, self.max_dim))
        self.H[c][:p, :p] = V[:p] @ self.MV[c][:p].T

    def untrack(self, c) -> None:
        del self.MV[c], self.H[c]

    def grow(self, q: int) -> None:
        """Project the tracked loadings on the new basis vectors q..p-1."""
        p, V = self.p, self.V
        if p == q:
            return
        for c in self.MV:
            MV, H = self.MV[c], self.H[c]
            MV[q:p] = -(self.Ms[c] @ V[q:p].T).T
            H[q:p, :p] = MV[q:p] @ V[:p].T
            H[:p, q:p] = H[q:p, :p].T

    def ritz_residuals(self, pending):
        """The Ritz values and largest Ritz vector of each pending loading, and the residuals
        ``M y − μ K y`` as the columns of R."""
        q = self.p
        ritz = {}
        R = np.empty((self.n, len(pending)))
        for k, c in enumerate(pending):
            Hp = self.H[c][:q, :q]
            th, Sv = np.linalg.eigh(0.5 * (Hp + Hp.T))
            ritz[c] = (th, Sv[:, -1])
            R[:, k] = Sv[:, -1] @ self.MV[c][:q] - th[-1] * (Sv[:, -1] @ self.KV[:q])
        return ritz, R
