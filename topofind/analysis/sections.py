"""Circular hollow sections (CHS) and the S355 structural steel.

All quantities are SI (m, N, Pa, kg). Every property of `CHS` is a numpy expression, so a section
may hold an array of diameters (vectorised sizing sweeps) as well as one.

Examples
--------
>>> s = CHS(D=0.3, t=0.01)
>>> round(s.A * 1e4, 3), round(s.I * 1e8, 1)     # cm², cm⁴
(91.106, 9588.9)
>>> S355.fy, s355_fy(0.04), s355_fy(0.05)
(355000000.0, 355000000.0, 335000000.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from topofind.errors import InputError

__all__ = ["CHS", "Material", "S355", "s355_fy", "G_ACC"]

#: Standard gravity [m/s²] used for self-weight.
G_ACC = 9.81


def _f(x):
    """0-d results as Python floats, arrays as they are."""
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x


@dataclass(frozen=True)
class CHS:
    """A circular hollow section of outer diameter ``D`` and wall thickness ``t`` [m].

    With ``d = D - 2t``: ``A = π/4 (D² − d²)``, ``I = Iy = Iz = π/64 (D⁴ − d⁴)``, ``J = 2I``,
    ``W_el = 2I/D``, ``W_pl = (D³ − d³)/6``, ``i = √(I/A)``, shear area ``A_v = 2A/π`` (EC3 6.2.6)
    and torsional modulus ``W_t = 2 W_el``.

    Examples
    --------
    >>> s = CHS(0.1, 0.05)        # a solid round bar
    >>> round(s.J / s.I, 12)
    2.0
    >>> CHS(0.05, 0.03)
    Traceback (most recent call last):
    ...
    topofind.errors.InputError: section: t = 0.03 m must be in (0, D/2] with D = 0.05 m
    """

    D: float
    t: float

    def __post_init__(self):
        D = np.asarray(self.D, dtype=float)
        t = np.asarray(self.t, dtype=float)
        if not (np.all(np.isfinite(D)) and np.all(np.isfinite(t))) or np.any(D <= 0):
            raise InputError(f"section: D = {self.D} m must be a positive finite number")
        if np.any(t <= 0) or np.any(2 * t > D * (1 + 1e-12)):
            raise InputError(f"section: t = {self.t} m must be in (0, D/2] with D = {self.D} m")

    @property
    def d(self):
        """Inner diameter ``D − 2t`` (0 for a solid bar)."""
        return _f(np.maximum(np.asarray(self.D) - 2 * np.asarray(self.t), 0.0))

    @property
    def A(self):
        """Cross-section area [m²]."""
        return _f(math.pi / 4 * (np.asarray(self.D) ** 2 - self.d ** 2))

    @property
    def I(self):  # noqa: E743 - the engineering symbol
        """Second moment of area about any diameter, ``Iy = Iz`` [m⁴]."""
        return _f(math.pi / 64 * (np.asarray(self.D) ** 4 - self.d ** 4))

    Iy = I
    Iz = I

    @property
    def J(self):
        """Torsion constant ``2I`` [m⁴]."""
        return 2 * self.I

    @property
    def W_el(self):
        """Elastic section modulus ``2I/D`` [m³]."""
        return _f(2 * self.I / np.asarray(self.D))

    @property
    def W_pl(self):
        """Plastic section modulus ``(D³ − d³)/6`` [m³]."""
        return _f((np.asarray(self.D) ** 3 - self.d ** 3) / 6)

    @property
    def i(self):
        """Radius of gyration ``√(I/A)`` [m]."""
        return _f(np.sqrt(self.I / self.A))

    @property
    def A_v(self):
        """Shear area ``2A/π`` [m²] (EN 1993-1-1 6.2.6 (3) g)."""
        return 2 * self.A / math.pi

    @property
    def W_t(self):
        """Torsional section modulus ``2 W_el`` [m³]."""
        return 2 * self.W_el

    def to_dict(self) -> dict:
        """``{"D": ..., "t": ...}`` as in the frame model JSON."""
        return {"D": float(self.D), "t": float(self.t)}


@dataclass(frozen=True)
class Material:
    """An isotropic linear-elastic material: moduli ``E``, ``G`` [Pa], density ``rho`` [kg/m³],
    yield strength ``fy`` [Pa].

    Examples
    --------
    >>> Material(E=2.1e11, G=8.1e10, rho=7850, fy=3.55e8).E
    210000000000.0
    """

    E: float
    G: float
    rho: float
    fy: float

    def __post_init__(self):
        for key in ("E", "G", "fy"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"material.{key}: must be a positive number, got {v!r}")
        if not (isinstance(self.rho, (int, float)) and math.isfinite(self.rho) and self.rho >= 0):
            raise InputError(f"material.rho: must be a non-negative number, got {self.rho!r}")
        object.__setattr__(self, "E", float(self.E))
        object.__setattr__(self, "G", float(self.G))
        object.__setattr__(self, "rho", float(self.rho))
        object.__setattr__(self, "fy", float(self.fy))

    def to_dict(self) -> dict:
        """``{"E", "G", "rho", "fy"}`` as in the frame model JSON."""
        return {"E": self.E, "G": self.G, "rho": self.rho, "fy": self.fy}


def s355_fy(t: float) -> float:
    """Yield strength of S355 for wall thickness ``t`` [m] (EN 1993-1-1 Table 3.1).

    355 MPa for t ≤ 40 mm, 335 MPa for 40 < t ≤ 80 mm.

    >>> s355_fy(0.01)
    355000000.0
    """
    if t <= 0.040 + 1e-12:
        return 355e6
    if t <= 0.080 + 1e-12:
        return 335e6
    raise InputError(f"S355: thickness {t} m beyond the 80 mm of EN 1993-1-1 Table 3.1")


#: S355 with t ≤ 40 mm: E = 210 GPa, G = 81 GPa, ρ = 7850 kg/m³, fy = 355 MPa.
S355 = Material(E=210e9, G=81e9, rho=7850.0, fy=355e6)
