"""Linear-elastic 3D frames of Euler–Bernoulli beams: model, assembly, static solve, member forces.

Six DOF per node in the order ``ux, uy, uz, rx, ry, rz``; SI units (N, m, Pa). The formulation is the
one of McGuire, Gallagher & Ziemian (identical to PyNite's ``Member3D``): local axes ``e1`` along the
beam, ``e2 = ref × e1`` with ``ref`` = global Z (global X for near-vertical beams), ``e3 = e1 × e2``.

Everything is vectorised over the elements: the element matrices are ``(m, 12, 12)`` arrays, the
global matrices are assembled through a sparsity pattern computed once per geometry
(`FrameSystem`). Because a tube has ``Iy = Iz = I`` and ``J = 2I``, the stiffness is the linear
combination ``K = EA·K_a + EI·K_b + GJ·K_t`` of three unit matrices on one pattern: changing the
section (sizing) costs one vector operation plus one factorisation.

Examples
--------
A 2 m cantilever along x, clamped at node 0, with 1 kN down at the tip:

>>> from topofind.analysis.sections import CHS, Material
>>> m = FrameModel(nodes=[[0, 0, 0], [1, 0, 0], [2, 0, 0]], elements=[[0, 1], [1, 2]],
...                section=CHS(0.1, 0.005), material=Material(2.1e11, 8.1e10, 7850, 3.55e8),
...                supports=[[0, 1, 1, 1, 1, 1, 1]], loads=[[2, 0, 0, -1000, 0, 0, 0]])
>>> r = analyse(m, buckling=False)
>>> exact = -1000 * 2**3 / (3 * 2.1e11 * m.section.I)
>>> bool(abs(r.displacements[2, 2] / exact - 1) < 1e-12)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from topofind.errors import ComputationError, InputError

from .sections import CHS, G_ACC, Material

__all__ = [
    "DOF_NAMES",
    "FrameModel",
    "MechanismError",
    "FrameSystem",
    "Factorization",
    "FrameResult",
    "element_axes",
    "local_unit_stiffness",
    "local_stiffness",
    "to_global",
    "global_unit_stiffness",
    "global_unit_geometric",
    "member_utilisation",
    "analyse",
]

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")

#: A pivot below this fraction of its diagonal entry means a (near-)singular stiffness.
MECHANISM_PIVOT_RATIO = 1e-10


class MechanismError(ComputationError):
    """The stiffness matrix is singular: the structure (or a part of it) can move freely."""


# --------------------------------------------------------------------------------------------
# The model


@dataclass
class FrameModel:
    """A frame: nodes, beams between them, one CHS section, one material, supports and nodal loads.

    Parameters
    ----------
    nodes : (n, 3) array_like of float
        Node coordinates [m].
    elements : (m, 2) array_like of int
        Node indices ``i, j`` of each beam.
    section : CHS
        The tube section used by every beam.
    material : Material
        Elastic moduli, density and yield strength.
    supports : (s, 7) array_like or (n, 6) bool array, optional
        Rows ``[node, ux, uy, uz, rx, ry, rz]`` with 1 = fixed, 0 = free (rows for the same node are
        merged), or directly the ``(n, 6)`` boolean mask of fixed DOFs.
    loads : (p, 7) array_like or (n, 6) float array, optional
        Rows ``[node, Fx, Fy, Fz, Mx, My, Mz]`` [N, N·m] (rows for the same node add up), or directly
        the ``(n, 6)`` array.

    Notes
    -----
    After construction ``supports`` and ``loads`` always hold the ``(n, 6)`` arrays.

    Examples
    --------
    >>> from topofind.analysis.sections import CHS, S355
    >>> m = FrameModel([[0, 0, 0], [3, 0, 0]], [[0, 1]], CHS(0.2, 0.01), S355,
    ...                supports=[[0, 1, 1, 1, 1, 1, 1]], loads=[[1, 0, 0, -1e3, 0, 0, 0]])
    >>> m.supports.sum(), m.loads[1, 2], round(m.mass, 3)
    (np.int64(6), np.float64(-1000.0), 140.571)
    """

    nodes: np.ndarray
    elements: np.ndarray
    section: CHS
    material: Material
    supports: np.ndarray = None
    loads: np.ndarray = None

    def __post_init__(self):
        nodes = np.asarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3 or len(nodes) == 0:
            raise InputError("nodes: expected a non-empty list of [x, y, z]")
        if not np.all(np.isfinite(nodes)):
            raise InputError("nodes: coordinates must be finite numbers")
        n = len(nodes)
        el = np.asarray(self.elements)
        if el.size == 0:
            raise InputError("elements: expected a non-empty list of [i, j]")
        if el.ndim != 2 or el.shape[1] != 2 or not np.issubdtype(el.dtype, np.integer):
            raise InputError("elements: expected a list of [i, j] node indices (integers)")
        el = el.astype(np.int64)
        bad = np.flatnonzero((el < 0).any(1) | (el >= n).any(1))
        if bad.size:
            raise InputError(f"elements[{bad[0]}]: unknown node in {el[bad[0]].tolist()} (there are {n} nodes)")
        L = np.linalg.norm(nodes[el[:, 1]] - nodes[el[:, 0]], axis=1)
        bad = np.flatnonzero(L <= 1e-9 * max(1.0, float(np.ptp(nodes, axis=0).max())))
        if bad.size:
            raise InputError(f"elements[{bad[0]}]: zero length (nodes {el[bad[0]].tolist()} coincide)")
        if not isinstance(self.section, CHS):
            raise InputError("section: expected a CHS")
        if not isinstance(self.material, Material):
            raise InputError("material: expected a Material")
        self.nodes, self.elements = nodes, el
        self.supports = _node_table(self.supports, n, "supports", bool)
        self.loads = _node_table(self.loads, n, "loads", float)

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        return len(self.elements)

    @property
    def lengths(self) -> np.ndarray:
        """Beam lengths [m], shape ``(m,)``."""
        return np.linalg.norm(self.nodes[self.elements[:, 1]] - self.nodes[self.elements[:, 0]], axis=1)

    @property
    def mass(self) -> float:
        """Steel mass ``ρ A ΣL`` [kg]."""
        return float(self.material.rho * self.section.A * self.lengths.sum())


def _node_table(rows, n: int, key: str, dtype) -> np.ndarray:
    """``[node, 6 values]`` rows → ``(n, 6)`` table (OR-merged for bool, summed for float)."""
    if rows is None:
        return np.zeros((n, 6), dtype=dtype)
    a = np.asarray(rows)
    if a.size == 0:
        return np.zeros((n, 6), dtype=dtype)
    if a.shape == (n, 6):  # already the node table
        return a.astype(dtype)
    if a.ndim != 2 or a.shape[1] != 7:
        raise InputError(f"{key}: expected rows of [node, 6 values]")
    a = a.astype(float)
    idx = a[:, 0]
    bad = np.flatnonzero((idx != np.round(idx)) | (idx < 0) | (idx >= n))
    if bad.size:
        raise InputError(f"{key}[{bad[0]}]: unknown node {rows[bad[0]][0]!r} (there are {n} nodes)")
    idx = idx.astype(np.int64)
    out = np.zeros((n, 6), dtype=float)
    if dtype is bool:
        bad = np.flatnonzero(~np.isin(a[:, 1:], (0, 1)).all(1))
        if bad.size:
            raise InputError(f"{key}[{bad[0]}]: flags must be 0 (free) or 1 (fixed)")
        np.maximum.at(out, idx, a[:, 1:])
        return out.astype(bool)
    if not np.all(np.isfinite(a[:, 1:])):
        raise InputError(f"{key}: values must be finite numbers")
    np.add.at(out, idx, a[:, 1:])
    return out


# --------------------------------------------------------------------------------------------
# Element matrices


def element_axes(nodes: np.ndarray, elements: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lengths ``(m,)`` and rotation matrices ``R`` ``(m, 3, 3)`` whose rows are ``e1, e2, e3``.

    Examples
    --------
    >>> L, R = element_axes(np.array([[0., 0, 0], [0, 2, 0]]), np.array([[0, 1]]))
    >>> L.tolist(), (R[0].round(12) + 0.0).tolist()
    ([2.0], [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    """
    d = nodes[elements[:, 1]] - nodes[elements[:, 0]]
    L = np.linalg.norm(d, axis=1)
    e1 = d / L[:, None]
    ref = np.zeros_like(e1)
    vertical = np.abs(e1[:, 2]) > 0.999
    ref[~vertical, 2] = 1.0
    ref[vertical, 0] = 1.0
    e2 = np.cross(ref, e1)
    e2 /= np.linalg.norm(e2, axis=1)[:, None]
    e3 = np.cross(e1, e2)
    return L, np.stack([e1, e2, e3], axis=1)


def _sym(k: np.ndarray, entries: list[tuple[int, int, np.ndarray]]) -> np.ndarray:
    for a, b, v in entries:
        k[:, a, b] = v
        k[:, b, a] = v
    return k


def local_unit_stiffness(L: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Local stiffness matrices for ``EA = 1``, ``EIy = EIz = 1`` and ``GJ = 1``, each ``(m, 12, 12)``.

    Examples
    --------
    >>> ka, kb, kt = local_unit_stiffness(np.array([2.0]))
    >>> ka[0, 0, 0], ka[0, 0, 6], kb[0, 1, 1], kb[0, 2, 4], kt[0, 3, 9]
    (np.float64(0.5), np.float64(-0.5), np.float64(1.5), np.float64(-1.5), np.float64(-0.5))
    """
    L = np.asarray(L, dtype=float)
    m = len(L)
    z = lambda: np.zeros((m, 12, 12))  # noqa: E731
    ka = _sym(z(), [(0, 0, 1 / L), (6, 6, 1 / L), (0, 6, -1 / L)])
    kt = _sym(z(), [(3, 3, 1 / L), (9, 9, 1 / L), (3, 9, -1 / L)])
    a, b, c, d = 12 / L**3, 6 / L**2, 4 / L, 2 / L
    kb = _sym(z(), [
        # v, θz (local x-y plane)
        (1, 1, a), (7, 7, a), (1, 7, -a), (1, 5, b), (1, 11, b), (5, 7, -b), (7, 11, -b),
        (5, 5, c), (11, 11, c), (5, 11, d),
        # w, θy (local x-z plane)
        (2, 2, a), (8, 8, a), (2, 8, -a), (2, 4, -b), (2, 10, -b), (4, 8, b), (8, 10, b),
        (4, 4, c), (10, 10, c), (4, 10, d),
    ])
    return ka, kb, kt


def local_stiffness(L, E: float, G: float, section: CHS) -> np.ndarray:
    """Local 12×12 stiffness matrices ``(m, 12, 12)`` of tube beams of lengths ``L``.

    >>> from topofind.analysis.sections import CHS
    >>> k = local_stiffness([1.0], 2e11, 8e10, CHS(0.1, 0.01))
    >>> bool(np.allclose(k, k.transpose(0, 2, 1)))
    True
    """
    ka, kb, kt = local_unit_stiffness(np.atleast_1d(np.asarray(L, dtype=float)))
    return E * section.A * ka + E * section.I * kb + G * section.J * kt


def to_global(R: np.ndarray, k: np.ndarray) -> np.ndarray:
    """``Tᵀ k T`` with ``T = blockdiag(R, R, R, R)``, for ``(m, 12, 12)`` local matrices."""
    m = len(R)
    k5 = k.reshape(m, 4, 3, 4, 3)
    tmp = np.einsum("eji,eajbk->eaibk", R, k5, optimize=True)
    return np.einsum("eaibk,ekl->eaibl", tmp, R, optimize=True).reshape(m, 12, 12)


def _rotate_vectors(R: np.ndarray, v: np.ndarray, inverse: bool = False) -> np.ndarray:
    """Apply ``T`` (or ``Tᵀ``) to element vectors ``v`` of shape ``(m, 12, ...)``."""
    m = len(R)
    v4 = v.reshape((m, 4, 3) + v.shape[2:])
    sub = "eji,ebj...->ebi..." if inverse else "eij,ebj...->ebi..."
    return np.einsum(sub, R, v4, optimize=True).reshape(v.shape)


def _skew(a: np.ndarray) -> np.ndarray:
    """``(m, 3, 3)`` cross-product matrices: ``skew(a) b = a × b``."""
    S = np.zeros(a.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2], S[..., 1, 2] = -a[..., 2], a[..., 1], -a[..., 0]
    S[..., 1, 0], S[..., 2, 0], S[..., 2, 1] = a[..., 2], -a[..., 1], a[..., 0]
    return S


def _tube_blocks(tt, tc, rr_ii, rr_ij, e1):
    """Global ``(m, 12, 12)`` matrix of a rotation-symmetric beam from its 3×3 blocks.

    ``tt`` is the translation block (``+tt`` on i–i and j–j, ``−tt`` on i–j), ``tc`` the
    translation–rotation coupling of ``u_i`` with ``θ_i`` and ``θ_j`` (``−tc`` for ``u_j``),
    ``rr_ii`` / ``rr_ij`` the rotation blocks (``rr_ii`` also on j–j).
    """
    m = len(e1)
    k = np.zeros((m, 4, 3, 4, 3))
    neg = lambda x: None if x is None else -x  # noqa: E731
    for (a, b, blk) in ((0, 0, tt), (2, 2, tt), (0, 2, neg(tt)), (1, 1, rr_ii), (3, 3, rr_ii), (1, 3, rr_ij),
                        (0, 1, tc), (0, 3, tc), (2, 1, neg(tc)), (2, 3, neg(tc))):
        if blk is None:
            continue
        k[:, a, :, b, :] = blk
        if a != b:
            k[:, b, :, a, :] = np.swapaxes(blk, -1, -2)
    return k.reshape(m, 12, 12)


def global_unit_stiffness(L: np.ndarray, R: np.ndarray):
    """``Tᵀ k T`` of the three unit matrices of `local_unit_stiffness`, in closed form.

    For a tube (``Iy = Iz``) the bending stiffness is invariant under the roll of the section, so
    with ``P = e1 e1ᵀ``, ``Q = I − P`` and ``S = skew(e1)``: axial ``P/L`` on the translations,
    torsion ``P/L`` on the rotations, bending ``12Q/L³`` (translations), ``−6S/L²`` (coupling),
    ``4Q/L`` and ``2Q/L`` (rotations). Equal to `to_global` of the local matrices.
    """
    e1 = R[:, 0]
    P = e1[:, :, None] * e1[:, None, :]
    Q = np.eye(3) - P
    S = _skew(e1)
    iL = (1 / L)[:, None, None]
    Ka = _tube_blocks(P * iL, None, None, None, e1)
    Kt = _tube_blocks(None, None, P * iL, -P * iL, e1)
    Kb = _tube_blocks(12 * Q * iL**3, -6 * S * iL**2, 4 * Q * iL, 2 * Q * iL, e1)
    return Ka, Kb, Kt


def global_unit_geometric(L: np.ndarray, R: np.ndarray):
    """Global unit geometric matrices (``P = 1``): the bending/axial part and the torsion part.

    Closed form of `to_global` applied to `topofind.analysis.buckling.local_unit_geometric`.
    """
    e1 = R[:, 0]
    P = e1[:, :, None] * e1[:, None, :]
    Q = np.eye(3) - P
    S = _skew(e1)
    Lc = L[:, None, None]
    Gb = _tube_blocks((P + 1.2 * Q) / Lc, -0.1 * S + 0 * Lc, 2 * Lc / 15 * Q, -Lc / 30 * Q, e1)
    Gt = _tube_blocks(None, None, P / Lc, -P / Lc, e1)
    return Gb, Gt


# --------------------------------------------------------------------------------------------
# Assembly and solution


class Factorization:
    """A sparse LU (SuperLU, symmetric mode, diagonal pivots) of the free-DOF stiffness.

    Raises `MechanismError` when the matrix is singular, naming a free DOF of the mechanism.
    """

    def __init__(self, K: sp.csc_matrix, system: "FrameSystem | None" = None):
        self.shape = K.shape
        diag = K.diagonal()
        try:
            self.lu = _splu(K)
        except RuntimeError:  # "Factor is exactly singular": locate it on a regularised copy
            scale = float(np.abs(diag).max()) if diag.size else 1.0
            d = np.where(diag > 0, diag, scale) * 1e-13
            try:
                lu = _splu((K + sp.diags(d)).tocsc())
                bad = ~(_pivot_ratio(lu, diag) > MECHANISM_PIVOT_RATIO)
            except RuntimeError:
                bad = np.zeros(0, bool)
            raise _mechanism(system, np.flatnonzero(bad) if bad.any() else None) from None
        bad = ~(_pivot_ratio(self.lu, diag) > MECHANISM_PIVOT_RATIO)
        if np.any(bad):
            raise _mechanism(system, np.flatnonzero(bad))

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``K⁻¹ b`` for a vector or an ``(nf, k)`` block of right-hand sides."""
        return self.lu.solve(np.asarray(b, dtype=float))


def _splu(K):
    return spla.splu(K, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options=dict(SymmetricMode=True))


def _pivot_ratio(lu, diag):
    """Pivot of each DOF over its diagonal entry (1 for a decoupled DOF, ~0 for a mechanism)."""
    piv = lu.U.diagonal()[lu.perm_c]
    with np.errstate(divide="ignore", invalid="ignore"):
        return piv / diag


def _mechanism(system, free_dofs) -> MechanismError:
    msg = "the structure is a mechanism (singular stiffness matrix)"
    if system is not None and free_dofs is not None and len(free_dofs):
        dofs = system.free_dofs[np.asarray(free_dofs)[:4]]
        where = ", ".join(f"node {d // 6} {DOF_NAMES[d % 6]}" for d in dofs)
        msg += f": free to move at {where}" + (" ..." if len(free_dofs) > 4 else "")
    return MechanismError(msg + "; add supports or elements")


class FrameSystem:
    """The section-independent part of a frame: axes, DOF numbering, sparsity pattern, unit matrices.

    Parameters
    ----------
    nodes, elements : arrays
        As in `FrameModel`.
    supports : (n, 6) bool array
        Fixed DOFs (prescribed zero displacement).

    Notes
    -----
    The free-DOF stiffness is ``K = EA·K_a + EI·K_b + GJ·K_t`` (``stiffness``), the geometric stiffness
    ``K_G(P)`` is a sparse linear map of the axial forces ``P`` (``geometric_stiffness``); both share
    one CSC pattern computed here.

    Examples
    --------
    >>> from topofind.analysis.sections import CHS, S355
    >>> m = FrameModel([[0, 0, 0], [1, 0, 0]], [[0, 1]], CHS(0.1, 0.01), S355,
    ...                supports=[[0, 1, 1, 1, 1, 1, 1]])
    >>> s = FrameSystem.from_model(m)
    >>> s.n_free, s.stiffness(1.0, 1.0, 1.0).shape
    (6, (6, 6))
    """

    def __init__(self, nodes: np.ndarray, elements: np.ndarray, supports: np.ndarray):
        self.nodes = np.asarray(nodes, dtype=float)
        self.elements = np.asarray(elements, dtype=np.int64)
        n, m = len(self.nodes), len(self.elements)
        self.n_nodes, self.n_elements, self.n_dof = n, m, 6 * n
        self.L, self.R = element_axes(self.nodes, self.elements)
        fixed = np.asarray(supports, dtype=bool).reshape(-1)
        self.free_mask = ~fixed
        self.free_dofs = np.flatnonzero(self.free_mask)
        self.n_free = nf = len(self.free_dofs)
        fidx = np.full(self.n_dof, -1, dtype=np.int64)
        fidx[self.free_dofs] = np.arange(nf)
        self.free_index = fidx
        self.dofs = (6 * self.elements[:, [0] * 6 + [1] * 6] + np.tile(np.arange(6), 2)).astype(np.int64)

        self._build_pattern()
        self._Ka, self._Kb, self._Kt = (self._gather(k) for k in global_unit_stiffness(self.L, self.R))
        self._Wb = self._Wt = None

    def _build_pattern(self) -> None:
        """CSC pattern of the free-DOF matrices and the slot of every kept element-matrix entry.

        The pattern is the node adjacency (with the diagonal) expanded to 6×6 blocks, so the slot of
        an entry follows from the node-level pattern by arithmetic: no sort over the ``144 m``
        entries.
        """
        n, m, nf = self.n_nodes, self.n_elements, self.n_free
        i, j = self.elements[:, 0], self.elements[:, 1]
        # node-level pattern: unique (col, row) pairs of the block graph, CSC order
        rows = np.concatenate([np.arange(n), i, j])
        cols = np.concatenate([np.arange(n), j, i])
        key_u, inv = np.unique(cols * n + rows, return_inverse=True)
        deg = np.bincount(key_u // n, minlength=n)
        ptr = np.concatenate([[0], np.cumsum(deg)])
        # position of node `row` within the adjacency list of node `col`
        pos_u = np.arange(len(key_u)) - ptr[key_u // n]
        pos = pos_u[inv]
        pii = pos[:n][i]  # (i,i) block
        pjj = pos[:n][j]
        pij = pos[n:n + m]  # row i in column j
        pji = pos[n + m:]   # row j in column i
        # full-DOF slot: 36 ptr[J] + cj · 6 deg[J] + 6 pos(I in adj J) + ci
        # element entry (a, b): row node/comp from a, column node/comp from b
        node_pos = np.empty((m, 2, 2), dtype=np.int64)  # [row end, col end]
        node_pos[:, 0, 0], node_pos[:, 1, 1], node_pos[:, 0, 1], node_pos[:, 1, 0] = pii, pjj, pij, pji
        ends = self.elements
        comp = np.arange(6)
        # entry (a, b) with a = 6·ra + ca, b = 6·rb + cb
        ra = np.repeat([0, 1], 6)
        J = ends[:, ra]  # (m, 12) column node of b
        posab = node_pos[:, ra[:, None], ra[None, :]]  # (m, 12, 12): pos of row node in column node
        ca = np.tile(comp, 2)
        full_slot = (36 * ptr[J][:, None, :] + ca[None, None, :] * 6 * deg[J][:, None, :]
                     + 6 * posab + ca[None, :, None])
        # the full pattern, then the free rows/cols kept
        nnz_full = 36 * int(ptr[-1])
        col_node = np.repeat(np.arange(n), 36 * deg)
        # rows of the full pattern, column by column
        adj = key_u % n  # row nodes in CSC order
        start = np.repeat(36 * ptr[:-1], 36 * deg)
        off = np.arange(nnz_full) - start
        d6 = 6 * np.repeat(deg, 36 * deg)
        cj = off // d6
        rem = off % d6
        row_node = adj[np.repeat(ptr[:-1], 36 * deg) + rem // 6]
        row_dof = 6 * row_node + rem % 6
        col_dof = 6 * col_node + cj
        fidx = self.free_index
        keep_full = (fidx[row_dof] >= 0) & (fidx[col_dof] >= 0)
        new_slot = np.cumsum(keep_full) - 1
        self.nnz = int(keep_full.sum())
        self._indices = fidx[row_dof[keep_full]].astype(np.int32)
        counts = np.bincount(fidx[col_dof[keep_full]], minlength=nf)
        self._indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
        fs = full_slot.reshape(-1)
        keep = keep_full[fs]
        self._keep = keep
        self._slot = new_slot[fs[keep]]
        self._keep_count = keep.reshape(m, 144).sum(axis=1)

    @classmethod
    def from_model(cls, model: FrameModel) -> "FrameSystem":
        return cls(model.nodes, model.elements, model.supports)

    def _gather(self, kg: np.ndarray) -> np.ndarray:
        return np.bincount(self._slot, weights=kg.reshape(-1)[self._keep], minlength=self.nnz)

    def _csc(self, data: np.ndarray) -> sp.csc_matrix:
        return sp.csc_matrix((data, self._indices, self._indptr), shape=(self.n_free, self.n_free))

    def stiffness(self, EA: float, EI: float, GJ: float) -> sp.csc_matrix:
        """Free-DOF stiffness ``EA·K_a + EI·K_b + GJ·K_t`` (CSC)."""
        return self._csc(EA * self._Ka + EI * self._Kb + GJ * self._Kt)

    def section_stiffness(self, section: CHS, material: Material) -> sp.csc_matrix:
        """Free-DOF stiffness for a tube ``section`` of ``material``."""
        return self.stiffness(*self.rigidities(section, material))

    @staticmethod
    def rigidities(section: CHS, material: Material) -> tuple[float, float, float]:
        return (float(material.E * section.A), float(material.E * section.I), float(material.G * section.J))

    def factorize(self, K: sp.csc_matrix) -> Factorization:
        """Factorise ``K``; raises `MechanismError` if singular."""
        if self.n_free == 0:
            raise InputError("supports: every DOF is fixed, nothing to analyse")
        lonely = np.setdiff1d(np.arange(self.n_nodes), self.elements.ravel())
        lonely = lonely[self.free_mask.reshape(-1, 6)[lonely].any(axis=1)]
        if lonely.size:
            more = f" (and {lonely.size - 1} more)" if lonely.size > 1 else ""
            raise MechanismError(f"the structure is a mechanism: node {lonely[0]}{more} belongs to no element "
                                 "and is not fully supported")
        return Factorization(K, self)

    # -- load vectors and solution -----------------------------------------------------------
    def solve(self, factor: Factorization, F: np.ndarray) -> np.ndarray:
        """Displacements ``(n_dof, k)`` (zero on supports) for loads ``F`` of shape ``(n_dof, k)``."""
        F = np.asarray(F, dtype=float)
        one = F.ndim == 1
        F2 = F.reshape(self.n_dof, -1)
        U = np.zeros_like(F2)
        U[self.free_dofs] = factor.solve(F2[self.free_dofs])
        if not np.all(np.isfinite(U)):
            if np.all(np.isfinite(F2)):  # the factorisation passed its pivot check: an overflow
                raise ComputationError("numerical overflow: the displacements exceed double precision "
                                       "(loads or stiffnesses too large; check the model's units)")
            raise _mechanism(self, None)
        return U[:, 0] if one else U

    def element_displacements(self, U: np.ndarray, local: bool = True) -> np.ndarray:
        """``(m, 12, k)`` element end displacements, in local axes (``u_loc = T u_e``) by default."""
        U2 = U.reshape(self.n_dof, -1)
        ue = U2[self.dofs]
        return _rotate_vectors(self.R, ue) if local else ue

    def member_forces(self, U: np.ndarray, EA: float, EI: float, GJ: float,
                      fixed_end: np.ndarray | None = None) -> np.ndarray:
        """Local end forces ``f = k u_loc − f_eq`` of every beam, shape ``(m, 12, k)``.

        ``f[:, 0:6]`` acts at node i, ``f[:, 6:12]`` at node j, both as forces of the nodes on the beam
        in local axes; the axial force (tension positive) is ``f[:, 6]``. ``fixed_end`` holds the
        local equivalent nodal loads ``f_eq`` of member loads, shape ``(m, 12, k)``.
        """
        u = self.element_displacements(U)
        L = self.L[:, None]
        f = np.empty_like(u)
        f[:, 0] = EA / L * (u[:, 0] - u[:, 6])
        f[:, 6] = -f[:, 0]
        f[:, 3] = GJ / L * (u[:, 3] - u[:, 9])
        f[:, 9] = -f[:, 3]
        a, b, c, d = EI * 12 / L**3, EI * 6 / L**2, EI * 4 / L, EI * 2 / L
        dv, dw = u[:, 1] - u[:, 7], u[:, 2] - u[:, 8]
        f[:, 1] = a * dv + b * (u[:, 5] + u[:, 11])
        f[:, 7] = -f[:, 1]
        f[:, 5] = b * dv + c * u[:, 5] + d * u[:, 11]
        f[:, 11] = b * dv + d * u[:, 5] + c * u[:, 11]
        f[:, 2] = a * dw - b * (u[:, 4] + u[:, 10])
        f[:, 8] = -f[:, 2]
        f[:, 4] = -b * dw + c * u[:, 4] + d * u[:, 10]
        f[:, 10] = -b * dw + d * u[:, 4] + c * u[:, 10]
        if fixed_end is not None:
            f = f - fixed_end.reshape(f.shape)
        return f

    def reactions(self, forces: np.ndarray, F_nodal: np.ndarray) -> np.ndarray:
        """Support reactions ``(n, 6, k)`` from local member end ``forces`` and the nodal loads."""
        fg = _rotate_vectors(self.R, forces, inverse=True)  # global end forces on the beams
        kk = fg.shape[2]
        out = np.zeros((self.n_dof, kk))
        for j in range(kk):  # over load cases, not elements
            out[:, j] = np.bincount(self.dofs.ravel(), fg[:, :, j].ravel(), self.n_dof)
        out -= F_nodal.reshape(self.n_dof, -1)
        out[self.free_dofs] = 0.0
        return out.reshape(self.n_nodes, 6, kk)

    # -- geometric stiffness ------------------------------------------------------------------
    def geometric_stiffness(self, P: np.ndarray, ip_over_a: float) -> sp.csc_matrix:
        """Free-DOF geometric stiffness ``K_G`` for axial forces ``P`` ``(m,)`` (tension positive).

        ``ip_over_a`` is the polar ``(Iy + Iz)/A`` of the section (torsion term of McGuire eq. 9.18).
        """
        if self._Wb is None:
            shape = (self.nnz, self.n_elements)
            ptr = np.concatenate([[0], np.cumsum(self._keep_count)])
            self._Wb, self._Wt = (
                sp.csc_matrix((g.reshape(-1)[self._keep], self._slot, ptr), shape=shape)
                for g in global_unit_geometric(self.L, self.R)
            )
        P = np.asarray(P, dtype=float)
        return self._csc(self._Wb @ P + ip_over_a * (self._Wt @ P))

    def geometric_stiffnesses(self, P: np.ndarray, ip_over_a: float) -> list:
        """`geometric_stiffness` for each column of ``P`` ``(m, c)`` (one sparse product)."""
        self.geometric_stiffness(np.zeros(self.n_elements), ip_over_a)  # build the maps
        D = self._Wb @ P + ip_over_a * (self._Wt @ P)
        return [self._csc(D[:, c]) for c in range(D.shape[1])]


# --------------------------------------------------------------------------------------------
# Utilisation and the one-call analysis


def member_utilisation(forces: np.ndarray, section: CHS, fy: float,
                       w_local: np.ndarray | None = None, L: np.ndarray | None = None) -> np.ndarray:
    """Utilisation ``|N|/(A fy) + √(My² + Mz²)/(W_pl fy)`` per beam, max over ends and midspan.

    Parameters
    ----------
    forces : (m, 12, k) array
        Local member end forces (`FrameSystem.member_forces`).
    w_local : (m, 3, k) array, optional
        Uniform member load in local axes [N/m] (self-weight), for the midspan moment; needs ``L``.

    Returns
    -------
    (m, k) array
        The simple linear N–M interaction (conservative for class 1/2 CHS), per load case.
    """
    f = forces.reshape(forces.shape[0], 12, -1)
    N = np.maximum(np.abs(f[:, 0]), np.abs(f[:, 6]))
    M = _design_moment(f, L, w_local)
    return N / (section.A * fy) + M / (section.W_pl * fy)


def _design_moment(f: np.ndarray, L: np.ndarray | None, w_local: np.ndarray | None) -> np.ndarray:
    """Largest resultant bending moment ``√(My² + Mz²)`` ``(m, k)`` over both ends and midspan.

    ``f`` is ``(m, 12, k)``; without ``L`` the midspan is skipped (ends only). Shared by the linear
    and the EC3 utilisation (`topofind.analysis.eurocode`) so that both check the same moment.
    """
    Mi = np.hypot(f[:, 4], f[:, 5])
    Mj = np.hypot(f[:, 10], f[:, 11])
    # internal moments at midspan from the i end: My = -My_i - x Vz_i - wz x²/2, Mz = -Mz_i + x Vy_i + wy x²/2
    if L is None:
        L = np.zeros(f.shape[0])
    x = (np.asarray(L) / 2)[:, None]
    my = -f[:, 4] - x * f[:, 2]
    mz = -f[:, 5] + x * f[:, 1]
    if w_local is not None:
        w = w_local.reshape(f.shape[0], 3, -1)
        my = my - w[:, 2] * x**2 / 2
        mz = mz + w[:, 1] * x**2 / 2
    Mm = np.hypot(my, mz) if np.any(x) else Mi
    return np.maximum(np.maximum(Mi, Mj), Mm)


@dataclass
class FrameResult:
    """The result of `analyse`: displacements ``(n, 6)``, member end forces ``(m, 12)`` (local),
    reactions ``(n, 6)``, utilisation ``(m,)``, the first buckling load factor (``inf`` when the
    loads cause no compression) and the steel mass [kg]."""

    displacements: np.ndarray
    member_forces: np.ndarray
    reactions: np.ndarray
    utilisation: np.ndarray
    buckling_factor: float | None
    mass: float
    extra: dict = field(default_factory=dict)

    @property
    def max_displacement(self) -> float:
        """Largest nodal translation ``|u|`` [m]."""
        return float(np.linalg.norm(self.displacements[:, :3], axis=1).max())

    def to_dict(self) -> dict:
        bf = self.buckling_factor
        return {
            "displacements": self.displacements.tolist(),
            "max_displacement": self.max_displacement,
            "max_displacement_node": int(np.linalg.norm(self.displacements[:, :3], axis=1).argmax()),
            "buckling_factor": None if bf is None or not math.isfinite(bf) else float(bf),
            "mass": self.mass,
            "max_utilisation": float(self.utilisation.max()) if self.utilisation.size else 0.0,
            "reactions": self.reactions.tolist(),
        }


def analyse(model: FrameModel, self_weight: bool = False, buckling: bool = True,
            system: FrameSystem | None = None, utilisation: str = "linear",
            buckling_curve: str = "a") -> FrameResult:
    """Static analysis of ``model`` under its nodal loads (plus self-weight), and linear buckling.

    Parameters
    ----------
    model : FrameModel
    self_weight : bool
        Add the self-weight ``ρ g A`` as a uniform member load (consistent nodal loads).
    buckling : bool
        Compute the first buckling load factor of the load (``inf`` if nothing is compressed).
    system : FrameSystem, optional
        A prebuilt system of the same geometry and supports.
    utilisation : {"linear", "ec3"}
        `member_utilisation` (the linear N–M interaction) or the EN 1993-1-1 member-buckling check
        `topofind.analysis.eurocode.member_utilisation_ec3`, with ``buckling_curve`` and the beam
        length as buckling length.
    buckling_curve : str
        EC3 buckling curve for ``utilisation="ec3"``: ``"a"`` (hot-finished CHS) or ``"c"``
        (cold-formed); ``"a0"``, ``"b"`` and ``"d"`` are accepted too.

    Examples
    --------
    >>> from topofind.analysis.sections import CHS, S355
    >>> m = FrameModel([[0, 0, 0], [0, 0, 1], [0, 0, 2]], [[0, 1], [1, 2]], CHS(0.1, 0.01), S355,
    ...                supports=[[0, 1, 1, 1, 1, 1, 1]], loads=[[2, 0, 0, -1e5, 0, 0, 0]])
    >>> r = analyse(m)
    >>> euler = np.pi**2 * S355.E * m.section.I / (4 * 2**2) / 1e5   # cantilever, K = 2
    >>> bool(abs(r.buckling_factor / euler - 1) < 1e-3)
    True
    """
    from .buckling import critical_load_factor

    if utilisation not in ("linear", "ec3"):
        raise InputError(f"utilisation: 'linear' or 'ec3', not {utilisation!r}")
    if utilisation == "ec3":
        from .eurocode import imperfection_factor, member_utilisation_ec3

        imperfection_factor(buckling_curve, "buckling_curve")  # fail before the analysis
    sysm = system or FrameSystem.from_model(model)
    sec, mat = model.section, model.material
    EA, EI, GJ = sysm.rigidities(sec, mat)
    F = model.loads.reshape(-1).copy()
    fef = None
    w_loc = None
    if self_weight:
        from .loads import self_weight_loads

        Fg, fef, w_loc = self_weight_loads(sysm, float(mat.rho * G_ACC * sec.A))
        F = F + Fg
    factor = sysm.factorize(sysm.stiffness(EA, EI, GJ))
    U = sysm.solve(factor, F[:, None])
    forces = sysm.member_forces(U, EA, EI, GJ, None if fef is None else fef[:, :, None])
    reactions = sysm.reactions(forces, model.loads.reshape(-1, 1))[:, :, 0]
    wl = None if w_loc is None else w_loc[:, :, None]
    if utilisation == "ec3":
        util = member_utilisation_ec3(forces, sec, mat, sysm.L, wl, curve=buckling_curve)[:, 0]
    else:
        util = member_utilisation(forces, sec, mat.fy, wl, sysm.L)[:, 0]
    lam = None
    if buckling:
        P = 0.5 * (forces[:, 6, 0] - forces[:, 0, 0])
        lam = critical_load_factor(sysm, factor, P, float(2 * sec.I / sec.A))[0]
    return FrameResult(U.reshape(-1, 6), forces[:, :, 0], reactions, util, lam, model.mass)
