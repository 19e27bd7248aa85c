"""Loads: self-weight of the beams, face loads lumped to nodes, the paper's load cases and combinations.

The paper (§5.2.2) uses seven load cases: ``G`` (self-weight), ``G'`` = 1 kN/m² permanent on the
surface area, and snow 1 kN/m² on the plan area on the whole roof (``S0``) or on one quarter of it
(``S1``..``S4``); combined as ``SLS_i = 1.0(G + G') + 1.0 S_i`` and ``ULS_i = 1.35(G + G') + 1.5 S_i``.
Everything is linear, so the seven cases are solved once (one factorisation, seven right-hand sides)
and the ten combinations are formed by superposition (`COMBINATIONS`).

Examples
--------
>>> import numpy as np
>>> nodes = np.array([[0., 0, 0], [1, 0, 0], [1, 1, 1], [0, 1, 1]])
>>> face_areas(nodes, [[0, 1, 2, 3]])                       # (surface, plan)
(array([1.41421356]), array([1.]))
>>> face_loads(nodes, [[0, 1, 2, 3]], 1000.0, projected=True).tolist()
[250.0, 250.0, 250.0, 250.0]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from topofind.errors import InputError

__all__ = [
    "CASE_NAMES",
    "COMBINATION_NAMES",
    "COMBINATIONS",
    "self_weight_loads",
    "face_areas",
    "face_loads",
    "quadrant_faces",
    "LoadCases",
    "paper_load_cases",
]

CASE_NAMES = ("G", "G'", "S0", "S1", "S2", "S3", "S4")
COMBINATION_NAMES = tuple(f"SLS{i}" for i in range(5)) + tuple(f"ULS{i}" for i in range(5))


def _combinations() -> np.ndarray:
    C = np.zeros((10, 7))
    for i in range(5):
        C[i, :2] = 1.0
        C[i, 2 + i] = 1.0
        C[5 + i, :2] = 1.35
        C[5 + i, 2 + i] = 1.5
    return C


#: ``(10, 7)`` factors: rows SLS0..SLS4, ULS0..ULS4; columns G, G', S0..S4.
COMBINATIONS = _combinations()


def self_weight_loads(system, w: float, direction=(0.0, 0.0, -1.0)):
    """Consistent nodal loads of a uniform line load ``w`` [N/m] along ``direction`` on every beam.

    Parameters
    ----------
    system : FrameSystem
    w : float
        Load per unit length, e.g. ``ρ g A`` for self-weight.

    Returns
    -------
    F : (n_dof,) array
        Global equivalent nodal loads.
    f_eq : (m, 12) array
        Local equivalent nodal loads per beam (``F_x,y,z = w_x,y,z L/2`` at each end,
        ``M_y = ∓ w_z L²/12``, ``M_z = ± w_y L²/12``); member end forces are ``k u − f_eq``.
    w_local : (m, 3) array
        The load in local axes [N/m].

    Examples
    --------
    >>> from topofind.analysis.frame import FrameSystem
    >>> s = FrameSystem(np.array([[0., 0, 0], [2, 0, 0]]), np.array([[0, 1]]), np.zeros((2, 6), bool))
    >>> F, feq, wl = self_weight_loads(s, 10.0)
    >>> F.reshape(2, 6).tolist()
    [[0.0, 0.0, -10.0, 0.0, 3.333333333333333, 0.0], [0.0, 0.0, -10.0, 0.0, -3.333333333333333, 0.0]]
    """
    R, L = system.R, system.L
    wg = w * np.asarray(direction, dtype=float)
    wl = R @ wg  # (m, 3)
    m = len(L)
    f = np.zeros((m, 12))
    half = wl * (L / 2)[:, None]
    f[:, 0:3] = half
    f[:, 6:9] = half
    c = L**2 / 12
    f[:, 4] = -wl[:, 2] * c
    f[:, 5] = wl[:, 1] * c
    f[:, 10] = wl[:, 2] * c
    f[:, 11] = -wl[:, 1] * c
    fg = np.einsum("eji,ebj->ebi", R, f.reshape(m, 4, 3)).reshape(m, 12)
    F = np.bincount(system.dofs.ravel(), fg.ravel(), system.n_dof)
    return F, f, wl


def _faces_by_size(faces):
    """Group a list of faces (sequences of vertex indices) by length → {n: (indices, (k, n) array)}."""
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        return {faces.shape[1]: (np.arange(len(faces)), faces.astype(np.int64))}
    groups: dict[int, list[int]] = {}
    for i, f in enumerate(faces):
        groups.setdefault(len(f), []).append(i)
    return {k: (np.array(ix), np.array([faces[i] for i in ix], dtype=np.int64)) for k, ix in groups.items()}


def face_areas(nodes: np.ndarray, faces) -> tuple[np.ndarray, np.ndarray]:
    """Surface and plan (XY-projected) areas of polygonal faces.

    The vector area ``½ Σ v_k × v_{k+1}`` of a face; for a quad it equals ``½ (v2 − v0) × (v3 − v1)``.
    Its norm is the surface area, its z component the plan area.
    """
    nodes = np.asarray(nodes, dtype=float)
    nf = len(faces)
    A = np.zeros(nf)
    Axy = np.zeros(nf)
    for k, (ix, F) in _faces_by_size(faces).items():
        if k < 3:
            raise InputError(f"faces: face {ix[0]} has {k} vertices")
        if F.min() < 0 or F.max() >= len(nodes):
            raise InputError("faces: vertex index out of range")
        P = nodes[F]  # (f, k, 3)
        va = 0.5 * np.cross(P, np.roll(P, -1, axis=1)).sum(axis=1)
        A[ix] = np.linalg.norm(va, axis=1)
        Axy[ix] = np.abs(va[:, 2])
    return A, Axy


def face_loads(nodes: np.ndarray, faces, q: float | np.ndarray, projected: bool = False,
               mask: np.ndarray | None = None) -> np.ndarray:
    """Vertical nodal forces ``(n,)`` [N] from a pressure ``q`` [N/m²] on faces, by tributary area.

    Each face gives ``q·A_f/n_f`` to each of its ``n_f`` vertices, with ``A_f`` its surface area, or
    its plan area when ``projected``. ``mask`` selects the loaded faces. The sign is that of ``q``
    (pass a negative ``q`` for a downward force, or use `LoadCases`, which does).
    """
    n = len(nodes)
    A, Axy = face_areas(nodes, faces)
    a = (Axy if projected else A) * q
    if mask is not None:
        a = np.where(mask, a, 0.0)
    out = np.zeros(n)
    for k, (ix, F) in _faces_by_size(faces).items():
        out += np.bincount(F.ravel(), np.repeat(a[ix] / k, k), n)
    return out


def quadrant_faces(nodes: np.ndarray, faces, centre=None) -> np.ndarray:
    """``(4, n_faces)`` masks of the faces whose centroid lies in each plan quadrant.

    Quadrants 1..4 counter-clockwise from ``x ≥ cx, y ≥ cy``, about ``centre`` (default: the centre
    of the plan bounding box).
    """
    nodes = np.asarray(nodes, dtype=float)
    c = np.zeros((len(faces), 2))
    for k, (ix, F) in _faces_by_size(faces).items():
        c[ix] = nodes[F][:, :, :2].mean(axis=1)
    if centre is None:
        centre = 0.5 * (nodes[:, :2].min(axis=0) + nodes[:, :2].max(axis=0))
    dx, dy = c[:, 0] - centre[0], c[:, 1] - centre[1]
    return np.stack([(dx >= 0) & (dy >= 0), (dx < 0) & (dy >= 0), (dx < 0) & (dy < 0), (dx >= 0) & (dy < 0)])


@dataclass
class LoadCases:
    """Section-independent load cases of a frame, with the self-weight kept per unit area.

    Attributes
    ----------
    nodal : (n_dof, k) array
        Nodal loads of the ``k`` cases **excluding** self-weight.
    self_weight : (k,) array
        Multiple of the self-weight ``ρ g A`` in each case (1 for ``G``, 0 otherwise).
    names : tuple of str
    combinations : (c, k) array
        Combination factors, rows named ``combination_names``.
    """

    nodal: np.ndarray
    self_weight: np.ndarray
    names: tuple
    combinations: np.ndarray
    combination_names: tuple

    def vectors(self, system, w: float):
        """Nodal loads ``(n_dof, k)``, local equivalent loads ``(m, 12, k)`` and local line loads
        ``(m, 3, k)`` of every case for self-weight ``w = ρ g A`` [N/m]."""
        Fg, feq, wl = self_weight_loads(system, w)
        sw = self.self_weight
        return (self.nodal + Fg[:, None] * sw, feq[:, :, None] * sw, wl[:, :, None] * sw)


def paper_load_cases(nodes: np.ndarray, faces, g_perm: float = 1e3, snow: float = 1e3,
                     centre=None) -> LoadCases:
    """The seven cases ``G, G', S0..S4`` of the paper on a mesh with ``faces``, and its combinations.

    ``G'`` (``g_perm`` N/m², default 1 kN/m²) acts on the surface area, snow (``snow`` N/m²) on the
    plan area, on all faces (``S0``) or those of one quadrant (``S1``..``S4``); all downward.

    Examples
    --------
    >>> nodes = np.array([[x, y, 0.0] for y in range(3) for x in range(3)])
    >>> faces = [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]]
    >>> lc = paper_load_cases(nodes, faces)
    >>> (0.0 - lc.nodal[2::6].sum(axis=0)).tolist()         # total vertical load per case [N]
    [0.0, 4000.0, 4000.0, 1000.0, 1000.0, 1000.0, 1000.0]
    """
    n = len(nodes)
    k = len(CASE_NAMES)
    nodal = np.zeros((6 * n, k))
    nodal[2::6, 1] = -face_loads(nodes, faces, g_perm)
    nodal[2::6, 2] = -face_loads(nodes, faces, snow, projected=True)
    for i, msk in enumerate(quadrant_faces(nodes, faces, centre)):
        nodal[2::6, 3 + i] = -face_loads(nodes, faces, snow, projected=True, mask=msk)
    sw = np.zeros(k)
    sw[0] = 1.0
    return LoadCases(nodal, sw, CASE_NAMES, COMBINATIONS.copy(), COMBINATION_NAMES)
