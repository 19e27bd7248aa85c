"""The force density method (Schek 1974) with scipy.sparse (docs/structural.md §6.1).

With the branch-node matrix C (m x n; C[k, i] = -1, C[k, j] = +1 for edge k = (i, j)) split into
free and fixed columns, C = [C_n | C_f], and Q = diag(q), the free positions solve

    D_n X_n = P_n - D_f X_f,    D_n = C_nᵀ Q C_n,  D_f = C_nᵀ Q C_f,

for x, y and z at once: one sparse LU factorisation (scipy.sparse.linalg.splu), three right-hand
sides. q > 0 is tension (a hanging net sags under downward loads), q < 0 compression (it rises).
Edge forces are f = q ∘ l.

Examples
--------
>>> import numpy as np
>>> V = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, 0]], float)
>>> E = np.array([[4, 0], [4, 1], [4, 2], [4, 3]])
>>> r = fdm(V, E, fixed=[0, 1, 2, 3], q=2.0, loads=np.array([0, 0, 0, 0, -8.0]))
>>> r.vertices[4].tolist()          # z = p / (4 q)
[1.0, 1.0, -1.0]
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from topofind.errors import ComputationError, InputError

__all__ = ["fdm", "FDMResult", "FormFindingError", "connectivity_matrix", "tributary_loads", "as_mask"]


class FormFindingError(ComputationError):
    """The equilibrium problem has no (unique) solution for this input: the message names a vertex."""


@dataclass
class FDMResult:
    """Outcome of `fdm`.

    Attributes
    ----------
    vertices : (n, 3) equilibrium positions
    edges : (m, 2) int
    q : (m,) force densities (kN/m; > 0 tension)
    lengths : (m,) edge lengths
    forces : (m,) axial forces q * l (kN; > 0 tension)
    loads : (n, 3) nodal loads used
    reactions : (n, 3) support reactions (zero at free vertices)
    fixed : (n,) bool
    residual : float, max norm of the out-of-balance force at the free vertices
    seconds : float, assembly + factorisation + solve
    """

    vertices: np.ndarray
    edges: np.ndarray
    q: np.ndarray
    lengths: np.ndarray
    forces: np.ndarray
    loads: np.ndarray
    reactions: np.ndarray
    fixed: np.ndarray
    residual: float
    seconds: float

    def summary(self) -> dict:
        return {
            "vertices": int(len(self.vertices)),
            "edges": int(len(self.edges)),
            "supports": int(self.fixed.sum()),
            "max_force": float(np.abs(self.forces).max()) if len(self.forces) else 0.0,
            "residual": float(self.residual),
            "z_range": [float(self.vertices[:, 2].min()), float(self.vertices[:, 2].max())],
            "seconds": round(float(self.seconds), 5),
        }


def connectivity_matrix(edges: np.ndarray, n: int) -> sp.csr_matrix:
    """Branch-node matrix C (m, n): -1 at the start, +1 at the end of every edge.

    Examples
    --------
    >>> connectivity_matrix(np.array([[0, 2]]), 3).toarray().tolist()
    [[-1.0, 0.0, 1.0]]
    """
    m = len(edges)
    rows = np.repeat(np.arange(m), 2)
    cols = np.asarray(edges, dtype=np.int64).ravel()
    data = np.tile([-1.0, 1.0], m)
    return sp.csr_matrix((data, (rows, cols)), shape=(m, n))


def as_mask(fixed, n: int, what: str = "fixed") -> np.ndarray:
    """An index array or a bool mask of length n, as a bool mask (validated)."""
    if fixed is None:
        return np.zeros(n, bool)
    arr = np.asarray(fixed)
    if arr.dtype == bool:
        if arr.shape != (n,):
            raise InputError(f"{what}: a mask must have {n} entries, got {arr.shape}")
        return arr.copy()
    try:
        idx = arr.astype(np.int64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be vertex indices") from None
    if ((idx < 0) | (idx >= n)).any():
        raise InputError(f"{what} names a vertex outside 0..{n - 1}")
    mask = np.zeros(n, bool)
    mask[idx] = True
    return mask


def tributary_loads(vertices, mesh, load: float = 1.0, projected: bool = False) -> np.ndarray:
    """Downward nodal loads -load * (tributary area), each face's area shared by its corners.

    Parameters
    ----------
    vertices : (n, 3) positions where the areas are measured
    mesh : PolyMesh (the faces)
    load : float, load per unit area (kN/m²)
    projected : bool, measure areas in plan (snow-like) instead of in 3-D (self-weight)

    Returns
    -------
    (n,) vertical loads (negative = downward)

    Examples
    --------
    >>> from topofind.polygons import PolyMesh
    >>> m = PolyMesh.grid(2, 2)
    >>> tributary_loads(m.vertices, m, 4.0).reshape(3, 3)[1].tolist()
    [-0.5, -1.0, -0.5]
    """
    from topofind.polygons import vertex_areas

    X = np.asarray(vertices, float)
    if projected:
        X = np.column_stack([X[:, :2], np.zeros(len(X))])
    return -float(load) * vertex_areas(X, mesh)


def _check_q(q, m: int, name: str = "q") -> np.ndarray:
    try:
        qv = np.broadcast_to(np.asarray(q, float), (m,)).copy()
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number or one number per edge ({m})") from None
    if not np.isfinite(qv).all():
        raise InputError(f"{name} of edge {int(np.flatnonzero(~np.isfinite(qv))[0])} is not finite")
    return qv


def _check_connected(edges, q, fixed, n) -> None:
    """Every free vertex must reach a support through edges of non-zero force density."""
    from scipy.sparse.csgraph import connected_components

    e = edges[q != 0]
    G = sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    _, label = connected_components(G, directed=False)
    supported = np.zeros(label.max() + 1, bool)
    supported[label[fixed]] = True
    bad = ~supported[label]
    if bad.any():
        v = int(np.flatnonzero(bad)[0])
        count = int(bad.sum())
        raise FormFindingError(
            f"singular system: vertex {v} is not connected to any support"
            + (f" ({count} free vertices in all)" if count > 1 else "")
        )


class _Solver:
    """D_n = C_nᵀ Q C_n factorised once; solves for any right-hand sides."""

    def __init__(self, C, q, free, fixed) -> None:
        Cn = C[:, free]
        Cf = C[:, fixed]
        CnT_Q = (Cn.T @ sp.diags(q)).tocsr()
        self.Dn = (CnT_Q @ Cn).tocsc()
        self.Df = (CnT_Q @ Cf).tocsr()
        self.free = free
        try:
            self.lu = spla.splu(self.Dn, permc_spec="MMD_AT_PLUS_A")
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise FormFindingError(f"singular system ({exc}); the force densities cancel out") from None
        d = np.abs(self.lu.U.diagonal())
        if len(d) and (not np.isfinite(d).all() or d.min() <= 1e-13 * d.max()):
            k = int(np.argmin(d))
            v = int(free[self.lu.perm_c[k]]) if k < len(free) else int(free[0])
            raise FormFindingError(f"singular system near vertex {v}: the force densities cancel out")

    def solve(self, rhs):
        out = self.lu.solve(np.asarray(rhs, float))
        if not np.isfinite(out).all():
            raise FormFindingError("the equilibrium solve produced a non-finite position")
        return out


def _loads_array(loads, n) -> np.ndarray:
    if loads is None:
        return np.zeros((n, 3))
    P = np.asarray(loads, float)
    if P.shape == (n,):
        P = np.column_stack([np.zeros(n), np.zeros(n), P])
    if P.shape != (n, 3):
        raise InputError(f"loads must be ({n},) vertical or ({n}, 3), got {P.shape}")
    if not np.isfinite(P).all():
        raise InputError(f"the load at vertex {int(np.flatnonzero(~np.isfinite(P).all(axis=1))[0])} is not finite")
    return P


def fdm(vertices, edges, fixed, q=1.0, loads=None) -> FDMResult:
    """Equilibrium positions of a network with given force densities (force density method).

    Parameters
    ----------
    vertices : (n, 3) array; the fixed vertices keep their positions
    edges : (m, 2) int array
    fixed : index array or (n,) bool mask of the supports
    q : float or (m,) array of force densities (> 0 tension, < 0 compression)
    loads : None, (n,) vertical loads, or (n, 3) nodal loads

    Returns
    -------
    FDMResult

    Raises
    ------
    InputError
        Malformed input (NaN, indices out of range, no support).
    FormFindingError
        A singular system: a free vertex not connected to any support (named), or force densities
        that cancel out.

    Examples
    --------
    >>> import numpy as np
    >>> V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.]])
    >>> fdm(V, np.array([[0, 1], [1, 2]]), fixed=[0, 2], q=1.0, loads=[0, -1, 0]).vertices[1].tolist()
    [1.0, 0.0, -0.5]
    """
    t0 = time.perf_counter()
    X = np.array(vertices, float)
    if X.ndim != 2 or X.shape[1] != 3:
        raise InputError(f"vertices must be an (n, 3) array, got shape {X.shape}")
    n = len(X)
    if not np.isfinite(X).all():
        raise InputError(f"vertex {int(np.flatnonzero(~np.isfinite(X).all(axis=1))[0])} has a coordinate that is not finite")
    E = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    if ((E < 0) | (E >= n)).any():
        raise InputError(f"an edge names a vertex outside 0..{n - 1}")
    fmask = as_mask(fixed, n)
    if not fmask.any():
        raise FormFindingError("no support: fix at least one vertex")
    qv = _check_q(q, len(E))
    P = _loads_array(loads, n)
    free = np.flatnonzero(~fmask)
    fix = np.flatnonzero(fmask)
    C = connectivity_matrix(E, n)
    if len(free):
        _check_connected(E, qv, fmask, n)
        solver = _Solver(C, qv, free, fix)
        X[free] = solver.solve(P[free] - solver.Df @ X[fix])
    U = C @ X
    lengths = np.sqrt(np.einsum("ij,ij->i", U, U))
    forces = qv * lengths
    internal = C.T @ (qv[:, None] * U)  # = D X: minus the sum of the edge forces on each vertex
    out_of_balance = internal - P
    reactions = np.zeros((n, 3))
    reactions[fix] = out_of_balance[fix]
    residual = float(np.abs(out_of_balance[free]).max()) if len(free) else 0.0
    return FDMResult(X, E, qv, lengths, forces, P, reactions, fmask, residual, time.perf_counter() - t0)
