"""EN 1993-1-1 member checks of CHS beams: flexural buckling, N–M interaction and shear.

The EC3 variant of the utilisation (structural reference §2.13), closer to what Karamba reports
than the linear interaction of `topofind.analysis.frame.member_utilisation`:

* relative slenderness ``λ̄ = L_cr / (i λ₁)`` with ``λ₁ = π √(E/fy)`` (6.3.1.3; ``93.9 ε`` for
  E = 210 GPa, ``ε = √(235 MPa / fy)``), the buckling length ``L_cr`` being the beam length unless
  given;
* reduction factor ``χ = 1 / (Φ + √(Φ² − λ̄²)) ≤ 1``, ``Φ = 0.5 [1 + α (λ̄ − 0.2) + λ̄²]`` (6.3.1.2),
  ``α`` from the buckling curve (Table 6.1: ``a`` = 0.21 for hot-finished CHS, ``c`` = 0.49 for
  cold-formed ones);
* compressed beams: ``N/(χ A fy) + k M/(W_pl fy)`` with ``k = C_m (1 + (λ̄ − 0.2) n) ≤ C_m (1 + 0.8 n)``,
  ``n = N/(χ A fy)`` (6.3.3, Annex B for class 1/2 sections, ``C_m = 0.9``);
* every beam: the cross-section check ``N/(A fy) + M/(W_pl fy)`` (6.2.1 (7)) and the shear
  ``V / (A_v fy / √3)`` (6.2.6).

The utilisation is the largest of these. All partial factors γ_M are 1. ``M`` is the resultant
moment ``√(My² + Mz²)`` (a tube bends alike about every diameter), the largest of both ends and
midspan, as in the linear check; torsion is not checked (neither is it there).

Examples
--------
A 4 m pin-ended CHS 114.3×5 strut under 200 kN of compression:

>>> import numpy as np
>>> from topofind.analysis.frame import member_utilisation
>>> from topofind.analysis.sections import CHS, S355
>>> sec = CHS(0.1143, 0.005)
>>> f = np.zeros((1, 12, 1))
>>> f[0, 0, 0], f[0, 6, 0] = 200e3, -200e3          # the nodes push on both ends: compression
>>> lam = relative_slenderness(4.0, sec, S355)
>>> round(float(lam), 3), round(float(reduction_factor(lam, "a")), 3)
(1.353, 0.442)
>>> u = member_utilisation_ec3(f, sec, S355, L=[4.0])
>>> round(float(u[0, 0]), 3), round(float(member_utilisation(f, sec, S355.fy)[0, 0]), 3)
(0.743, 0.328)
"""

from __future__ import annotations

import math

import numpy as np

from topofind.errors import InputError

from .frame import _design_moment

__all__ = ["IMPERFECTION_FACTORS", "imperfection_factor", "relative_slenderness", "reduction_factor",
           "member_utilisation_ec3"]

#: Imperfection factor α of each flexural buckling curve (EN 1993-1-1 Table 6.1).
IMPERFECTION_FACTORS = {"a0": 0.13, "a": 0.21, "b": 0.34, "c": 0.49, "d": 0.76}

#: E assumed when only fy is given: the 210 GPa behind EC3's ``λ₁ = 93.9 ε``.
E_STEEL = 210e9


def imperfection_factor(curve: str, name: str = "curve") -> float:
    """α of buckling ``curve``; an unknown curve raises `InputError` naming the parameter ``name``.

    >>> imperfection_factor("a"), imperfection_factor("c")
    (0.21, 0.49)
    >>> imperfection_factor("e", "buckling_curve")
    Traceback (most recent call last):
    ...
    topofind.errors.InputError: buckling_curve: one of 'a0', 'a', 'b', 'c', 'd' (EN 1993-1-1 Table 6.1), not 'e'
    """
    try:
        return IMPERFECTION_FACTORS[curve]
    except (KeyError, TypeError):
        known = ", ".join(repr(c) for c in IMPERFECTION_FACTORS)
        raise InputError(f"{name}: one of {known} (EN 1993-1-1 Table 6.1), not {curve!r}") from None


def _fy_E(material) -> tuple[float, float]:
    """``(fy, E)`` from a `Material`, an ``(fy, E)`` pair or ``fy`` alone (E = 210 GPa)."""
    # duck-typed, so that a Material of a second import of the package (doctests by path) works too
    if hasattr(material, "fy") and hasattr(material, "E"):
        fy, E = material.fy, material.E
    elif np.ndim(material) == 1 and len(material) == 2:
        fy, E = material
    else:
        fy, E = material, E_STEEL
    fy, E = float(fy), float(E)
    if not (math.isfinite(fy) and fy > 0 and math.isfinite(E) and E > 0):
        raise InputError(f"material: fy and E must be positive numbers, got fy={fy!r}, E={E!r}")
    return fy, E


def relative_slenderness(L_cr, section, material) -> np.ndarray:
    """``λ̄ = L_cr / (i λ₁)``, ``λ₁ = π √(E/fy)``, for buckling lengths ``L_cr`` [m] (scalar or ``(m,)``).

    ``material`` is a `Material`, an ``(fy, E)`` pair or ``fy`` [Pa] (then E = 210 GPa, and
    ``λ₁ = 93.9 ε``).

    >>> from topofind.analysis.sections import CHS
    >>> s = CHS(0.1, 0.005)
    >>> L = s.i * np.pi * np.sqrt(210e9 / 235e6)          # the length at which λ̄ = 1 for S235
    >>> round(float(relative_slenderness(L, s, 235e6)), 12)
    1.0
    """
    fy, E = _fy_E(material)
    lam1 = math.pi * math.sqrt(E / fy)
    return np.asarray(L_cr, dtype=float) / (section.i * lam1)


def reduction_factor(lam, curve: str = "a") -> np.ndarray:
    """Flexural buckling reduction ``χ(λ̄)`` on buckling ``curve`` (EN 1993-1-1 6.3.1.2), same shape.

    ``χ = 1`` for ``λ̄ ≤ 0.2``, where buckling may be ignored (6.3.1.2 (4)).

    >>> reduction_factor([0.1, 0.2, 1.0, 2.0], "a").round(4).tolist()
    [1.0, 1.0, 0.6656, 0.2229]
    >>> reduction_factor(1.0, "c").round(4).tolist()
    0.5399
    """
    alpha = imperfection_factor(curve)
    lam = np.asarray(lam, dtype=float)
    phi = 0.5 * (1 + alpha * (lam - 0.2) + lam**2)
    # Φ ≥ λ̄ for every α ≤ 0.76, so the root is real; the formula gives χ > 1 below λ̄ = 0.2, hence the cap
    chi = 1 / (phi + np.sqrt(np.maximum(phi**2 - lam**2, 0.0)))
    return np.where(lam <= 0.2, 1.0, np.minimum(chi, 1.0))


def member_utilisation_ec3(forces: np.ndarray, section, material, L, w_local: np.ndarray | None = None,
                           curve: str = "a", L_cr=None, C_m: float = 0.9, return_parts: bool = False):
    """EN 1993-1-1 utilisation per beam and load case: buckling, cross-section and shear checks.

    Parameters
    ----------
    forces : (m, 12, k) array
        Local member end forces (`FrameSystem.member_forces`): the forces of the nodes on the beam,
        so the axial force (tension positive) is ``−f[:, 0]`` at node i and ``f[:, 6]`` at node j.
    section : CHS
        The tube (one section for every beam).
    material : Material, (fy, E) pair or float
        Yield strength and Young's modulus; ``fy`` alone implies E = 210 GPa.
    L : (m,) array_like
        Beam lengths [m], for the midspan moment and the default buckling length.
    w_local : (m, 3, k) array, optional
        Uniform member load in local axes [N/m] (self-weight), for the midspan moment.
    curve : {"a", "c", "a0", "b", "d"}
        Flexural buckling curve: ``"a"`` for hot-finished CHS, ``"c"`` for cold-formed ones.
    L_cr : float or (m,) array_like, optional
        Buckling lengths [m]; the beam lengths by default (pinned between nodes).
    C_m : float
        Equivalent uniform moment factor of Annex B (0.9, the upper value for sway members).
    return_parts : bool
        Also return a dict of the separate checks: ``"section"``, ``"member"`` (0 for beams in
        tension), ``"shear"``, each ``(m, k)``, and ``"slenderness"``, ``"chi"``, each ``(m,)``.

    Returns
    -------
    (m, k) array
        The largest of the member-buckling interaction (compressed beams), the cross-section
        interaction ``N/(A fy) + M/(W_pl fy)`` and ``V/(A_v fy/√3)``. For a beam in tension this is
        the linear `member_utilisation` unless shear governs.

    Notes
    -----
    A beam is compressed when its mean axial force is negative (as for the geometric stiffness);
    ``N`` is then the larger end value. The cross-section check stays in for compressed beams because
    ``C_m < 1`` can bring the member check below it for stocky beams in bending, and EC3 requires both.

    Examples
    --------
    A 3 m CHS 168.3×8 tie: same utilisation as the linear check; compressed, larger:

    >>> from topofind.analysis.frame import member_utilisation
    >>> from topofind.analysis.sections import CHS, S355
    >>> sec = CHS(0.1683, 0.008)
    >>> f = np.zeros((1, 12, 2))
    >>> f[0, 0], f[0, 6] = [-300e3, 300e3], [300e3, -300e3]   # case 0 pulls, case 1 pushes
    >>> f[0, 4], f[0, 10] = 10e3, -10e3                        # 10 kN·m at both ends
    >>> member_utilisation_ec3(f, sec, S355, [3.0]).round(3).tolist()
    [[0.347, 0.384]]
    >>> member_utilisation(f, sec, S355.fy, L=[3.0]).round(3).tolist()
    [[0.347, 0.347]]
    """
    fy, E = _fy_E(material)
    if not (isinstance(C_m, (int, float)) and math.isfinite(C_m) and C_m > 0):
        raise InputError(f"C_m: must be a positive number, got {C_m!r}")
    f = np.asarray(forces, dtype=float)
    m = f.shape[0]
    f = f.reshape(m, 12, -1)
    L = np.asarray(L, dtype=float).reshape(-1)
    if L.shape != (m,):
        raise InputError(f"L: expected {m} beam lengths, got {L.size}")
    L_cr = L if L_cr is None else np.broadcast_to(np.asarray(L_cr, dtype=float), (m,))
    if not np.all(L_cr > 0):
        raise InputError("L_cr: buckling lengths must be positive")
    lam = relative_slenderness(L_cr, section, (fy, E))
    chi = reduction_factor(lam, curve)

    N_i, N_j = -f[:, 0], f[:, 6]  # internal axial force at each end, tension positive
    N = np.maximum(np.abs(N_i), np.abs(N_j))
    compressed = N_i + N_j < 0
    M = _design_moment(f, L, w_local)
    N_Rk, M_Rk = section.A * fy, section.W_pl * fy
    mu = M / M_Rk
    u_section = N / N_Rk + mu
    n = N / (chi[:, None] * N_Rk)
    k = C_m * np.minimum(1 + (lam[:, None] - 0.2) * n, 1 + 0.8 * n)
    u_member = np.where(compressed, n + k * mu, 0.0)
    # the shear force is largest at an end (a uniform load only makes it vary linearly)
    V = np.maximum(np.hypot(f[:, 1], f[:, 2]), np.hypot(f[:, 7], f[:, 8]))
    u_shear = V / (section.A_v * fy / math.sqrt(3))
    u = np.maximum(np.maximum(u_member, u_section), u_shear)
    if return_parts:
        return u, {"section": u_section, "member": u_member, "shear": u_shear, "slenderness": lam, "chi": chi}
    return u
