"""Sizing one tube section for a whole design: the smallest diameter meeting every constraint.

The paper (§5.2.2) minimises the mass of a gridshell of one S355 CHS with a fixed wall thickness,
under SLS deflection ≤ 60 mm, ULS utilisation ≤ 1 and first ULS buckling load factor ≥ 1. The mass
``ρ A(D) ΣL`` increases with ``D`` and each constraint is monotone in ``D``, so the optimum is
``D* = max(D_deflection, D_utilisation, D_buckling)``, each the root of one monotone function. The
roots are found by a bracketing secant (Illinois) in ``log D`` on the log-ratios
``log(δ/δ_lim)``, ``log(u/u_lim)`` and ``log(λ_lim/λ)``, which are nearly linear in ``log D``;
the answer is always the feasible end of the final bracket.

One `DesignProblem` keeps the section-independent parts (sparsity pattern, unit matrices, load
vectors): an evaluation at a new diameter is one linear combination, one factorisation, seven
right-hand sides, and, when asked, the buckling of the five ULS combinations on a shared search
space seeded with the modes of the previous evaluation.

Examples
--------
A small pinned gridshell under the paper's seven load cases, t = 10 mm:

>>> from topofind.examples.domes import dome_grid
>>> nodes, elements, faces, boundary = dome_grid(6, span=12.0, rise=2.0)
>>> prob = DesignProblem(nodes, elements, faces, support_conditions(boundary), t=0.01)
>>> res = size_diameter(prob, D_max=1.0)
>>> res.feasible, res.governing, round(res.D * 1e3, 1)           # D in mm
(True, 'buckling', 52.7)
>>> ev = prob.evaluate(res.D)
>>> bool(ev.deflection <= 0.060 and ev.utilisation <= 1 and ev.buckling_factor >= 1)
True
>>> bool(prob.evaluate(res.D - 1e-3).buckling_factor < 1)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from topofind.errors import InputError

from .buckling import combination_buckling
from .eurocode import imperfection_factor, member_utilisation_ec3
from .frame import FrameSystem, member_utilisation
from .loads import LoadCases, paper_load_cases
from .sections import CHS, G_ACC, S355, Material

__all__ = ["Limits", "Evaluation", "DesignProblem", "SizingResult", "size_diameter", "support_conditions"]


@dataclass(frozen=True)
class Limits:
    """Constraint limits: SLS ``deflection`` [m], ULS ``utilisation`` [-], ULS ``buckling`` factor."""

    deflection: float = 0.060
    utilisation: float = 1.0
    buckling: float = 1.0


def support_conditions(boundary: np.ndarray, thrust_points=None, clamp: bool = False) -> np.ndarray:
    """Fixed-DOF mask ``(n, 6)`` for the paper's support conditions.

    Without ``thrust_points`` every boundary node is held in x, y, z (M₁); with them the boundary
    is held in z only and the thrust points in x, y, z (M₂: 8 points, M₃: 4 points). Rotations are
    free unless ``clamp``.

    >>> support_conditions(np.array([True, False, True]), thrust_points=[0]).astype(int).tolist()
    [[1, 1, 1, 0, 0, 0], [0, 0, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0]]
    """
    boundary = np.asarray(boundary)
    if boundary.dtype != bool:
        mask = np.zeros(int(boundary.max()) + 1 if boundary.size else 0, dtype=bool)
        mask[boundary] = True
        boundary = mask
    sup = np.zeros((len(boundary), 6), dtype=bool)
    if thrust_points is None:
        sup[boundary, :3] = True
    else:
        sup[boundary, 2] = True
        sup[np.asarray(thrust_points, dtype=np.int64), :3] = True
    if clamp:
        sup[boundary, 3:] = True
    return sup


@dataclass
class Evaluation:
    """Constraint values of one diameter ``D``.

    ``deflection`` is the largest SLS nodal translation [m], ``utilisation`` the largest ULS member
    utilisation, ``buckling_factor`` the smallest first buckling factor of the ULS combinations
    (``nan`` when not computed, ``inf`` when nothing can buckle); ``per_combination`` holds each
    combination's value.
    """

    D: float
    mass: float
    deflection: float
    utilisation: float
    buckling_factor: float
    per_combination: dict = field(default_factory=dict)
    modes: np.ndarray | None = None

    def margins(self, limits: Limits) -> dict:
        """Log-ratios ``g`` per constraint (``g ≤ 0`` is satisfied); buckling only if computed."""
        out = {
            "deflection": math.log(max(self.deflection, 1e-300) / limits.deflection),
            "utilisation": math.log(max(self.utilisation, 1e-300) / limits.utilisation),
        }
        if not math.isnan(self.buckling_factor):
            lam = self.buckling_factor
            out["buckling"] = -50.0 if lam == math.inf else math.log(limits.buckling / max(lam, 1e-300))
        return out


class DesignProblem:
    """One design, one support condition and its load cases, ready to evaluate at any diameter.

    Parameters
    ----------
    nodes, elements : arrays
        The frame (``(n, 3)`` coordinates, ``(m, 2)`` beams).
    faces : sequence of vertex-index sequences, optional
        The panels, for the face loads; needed unless ``cases`` is given.
    supports : (n, 6) bool array
        Fixed DOFs (see `support_conditions`).
    t : float
        Wall thickness [m] (the paper's 40 mm by default).
    material : Material
        S355 by default.
    cases : LoadCases, optional
        Defaults to `paper_load_cases` (G, G', S0..S4; SLS/ULS combinations).
    limits : Limits
    deflection : {"norm", "uz"}
        Measure of the SLS deflection: translation magnitude or vertical component.
    utilisation : {"linear", "ec3"}
        The ULS member check: the linear N–M interaction (`member_utilisation`, the default) or
        EN 1993-1-1 with flexural buckling of each beam over its length
        (`topofind.analysis.eurocode.member_utilisation_ec3`).
    buckling_curve : str
        EC3 buckling curve for ``utilisation="ec3"``: ``"a"`` (hot-finished CHS, the default) or
        ``"c"`` (cold-formed); ``"a0"``, ``"b"``, ``"d"`` are accepted too.
    """

    def __init__(self, nodes, elements, faces=None, supports=None, t: float = 0.040,
                 material: Material = S355, cases: LoadCases | None = None, limits: Limits = Limits(),
                 deflection: str = "norm", utilisation: str = "linear", buckling_curve: str = "a"):
        if utilisation not in ("linear", "ec3"):
            raise InputError(f"utilisation: 'linear' or 'ec3', not {utilisation!r}")
        imperfection_factor(buckling_curve, "buckling_curve")  # also with "linear": a typo must not pass unseen
        nodes = np.asarray(nodes, dtype=float)
        if supports is None:
            raise InputError("supports: a design needs supports")
        self.system = FrameSystem(nodes, elements, supports)
        if cases is None:
            if faces is None:
                raise InputError("faces: needed for the face loads (or give cases)")
            cases = paper_load_cases(nodes, faces)
        if deflection not in ("norm", "uz"):
            raise InputError(f"deflection: 'norm' or 'uz', not {deflection!r}")
        self.cases, self.t, self.material, self.limits = cases, float(t), material, limits
        self.deflection_measure = deflection
        self.utilisation_method, self.buckling_curve = utilisation, buckling_curve
        names = cases.combination_names
        self.sls = [k for k, nm in enumerate(names) if nm.startswith("SLS")]
        self.uls = [k for k, nm in enumerate(names) if nm.startswith("ULS")]
        self.total_length = float(self.system.L.sum())
        self._modes = None
        self.evaluations = 0

    def section(self, D: float) -> CHS:
        return CHS(float(D), self.t)

    def mass(self, D: float) -> float:
        """Steel mass [kg] at diameter ``D``."""
        return float(self.material.rho * self.section(D).A * self.total_length)

    def evaluate(self, D: float, buckling: bool = True, combinations=None, tol: float = 1e-3) -> Evaluation:
        """Static analysis of the load cases, the combinations, and (if asked) ULS buckling at ``D``.

        ``combinations`` restricts the buckling analysis to some ULS combinations (indices into the
        combination list); all ULS ones by default. ``tol`` is the relative residual at which a
        buckling mode is accepted; the load factor is then accurate to about ``tol²`` (1e-6 for the
        default 1e-3).
        """
        self.evaluations += 1
        sysm, mat = self.system, self.material
        sec = self.section(D)
        EA, EI, GJ = sysm.rigidities(sec, mat)
        K = sysm.stiffness(EA, EI, GJ)
        factor = sysm.factorize(K)
        F, feq, wl = self.cases.vectors(sysm, float(mat.rho * G_ACC * sec.A))
        U = sysm.solve(factor, F)  # (n_dof, 7)
        C = self.cases.combinations
        forces = sysm.member_forces(U, EA, EI, GJ, feq)  # (m, 12, 7)
        Us = U @ C[self.sls].T
        u = Us.reshape(sysm.n_nodes, 6, -1)
        if self.deflection_measure == "norm":
            d = np.sqrt((u[:, :3] ** 2).sum(axis=1)).max(axis=0)
        else:
            d = np.abs(u[:, 2]).max(axis=0)
        fu = forces @ C[self.uls].T
        if self.utilisation_method == "ec3":
            util = member_utilisation_ec3(fu, sec, mat, sysm.L, wl @ C[self.uls].T, curve=self.buckling_curve)
        else:
            util = member_utilisation(fu, sec, mat.fy, wl @ C[self.uls].T, sysm.L)
        self.member_utilisation = util.max(axis=1)  # per member, the largest over the ULS combinations
        util = util.max(axis=0)
        names = self.cases.combination_names
        per = {names[k]: float(v) for k, v in zip(self.sls, d)}
        per.update({names[k] + " utilisation": float(v) for k, v in zip(self.uls, util)})
        lam_min = math.nan
        modes = None
        if buckling:
            which = list(self.uls if combinations is None else combinations)
            P = 0.5 * (forces[:, 6] - forces[:, 0]) @ C[which].T  # (m, c)
            KGs = sysm.geometric_stiffnesses(P, float(2 * sec.I / sec.A))
            KGs = [kg if np.any(P[:, j] < 0) else None for j, kg in enumerate(KGs)]
            starts = self._modes
            lam, modes = combination_buckling(factor, K, KGs, tol=tol, starts=starts)
            if np.any(modes):
                self._modes = modes[:, np.any(modes, axis=0)]
            lam_min = float(lam.min())
            per.update({names[k] + " buckling": float(v) for k, v in zip(which, lam)})
        return Evaluation(float(D), self.mass(D), float(d.max()), float(util.max()), lam_min, per, modes)


@dataclass
class SizingResult:
    """The outcome of `size_diameter`.

    ``D`` is the smallest feasible diameter (``None`` if infeasible up to ``D_max``),
    ``governing`` the constraint that sets it (``"minimum diameter"`` when the lower bound is
    feasible), ``mass`` [kg], ``evaluation`` the constraint values at ``D`` (or at ``D_max`` when
    infeasible, with ``violated`` naming what fails there), ``roots`` the diameter each
    constraint alone needs where it was found (``None``: inactive, below ``D``), and
    ``evaluations`` the number of analyses used.
    """

    feasible: bool
    D: float | None
    governing: str | None
    mass: float | None
    evaluation: Evaluation
    roots: dict
    evaluations: int
    violated: list = field(default_factory=list)

    def to_dict(self) -> dict:
        ev = self.evaluation
        return {
            "feasible": self.feasible, "D": self.D, "governing": self.governing, "mass": self.mass,
            "deflection": ev.deflection, "utilisation": ev.utilisation,
            "buckling_factor": None if not math.isfinite(ev.buckling_factor) else ev.buckling_factor,
            "roots": self.roots, "evaluations": self.evaluations, "violated": self.violated,
        }


def _bracketed_root(g, lo: float, hi: float, glo: float, ghi: float, xtol: float):
    """Illinois secant in ``log D`` for a decreasing ``g``: ``g(lo) > 0 ≥ g(hi)``; returns ``(lo, hi)``
    with ``hi − lo ≤ xtol`` and ``g(hi) ≤ 0`` evaluated (so ``hi`` is feasible)."""
    side = 0
    while hi - lo > xtol:
        a, b = math.log(lo), math.log(hi)
        if math.isfinite(glo) and math.isfinite(ghi) and glo != ghi:
            x = math.exp(b - ghi * (b - a) / (ghi - glo))
        else:
            x = math.sqrt(lo * hi)
        if hi - lo <= 2 * xtol:
            x = 0.5 * (lo + hi)
        else:
            x = min(max(x, lo + 0.5 * xtol), hi - 0.5 * xtol)
        gx = g(x)
        if gx > 0:
            lo, glo = x, gx
            if side == -1:
                ghi *= 0.5
            side = -1
        else:
            hi, ghi = x, gx
            if side == 1:
                glo *= 0.5
            side = 1
    return lo, hi


def size_diameter(problem: DesignProblem, D_min: float | None = None, D_max: float = 2.0,
                  xtol: float = 1e-4) -> SizingResult:
    """Smallest CHS diameter of ``problem`` meeting deflection, utilisation and buckling.

    Parameters
    ----------
    problem : DesignProblem
    D_min : float, optional
        Lower bound [m]; default ``2t + 1 mm``.
    D_max : float
        Upper bound [m]; if a constraint still fails there the design is reported infeasible.
    xtol : float
        Width of the final bracket [m] (0.1 mm by default): ``D − xtol`` violates the governing
        constraint.

    Notes
    -----
    Deflection and utilisation come from one static analysis, so their common root is that of
    ``max(g_δ, g_u)``; buckling is then checked at that diameter only, and root-found above it (on
    the critical combination, re-checked on all of them at the end) only when it fails.
    """
    t = problem.t
    lim = problem.limits
    D_min = 2 * t + 1e-3 if D_min is None else float(D_min)
    if not (D_min >= 2 * t and D_max > D_min):
        raise InputError(f"size_diameter: need 2t ≤ D_min < D_max, got D_min={D_min}, D_max={D_max}, t={t}")
    n0 = problem.evaluations
    cache: dict = {}

    def ev_static(D):
        if D not in cache:
            cache[D] = problem.evaluate(D, buckling=False)
        return cache[D]

    def g12(D):
        m = ev_static(D).margins(lim)
        return max(m["deflection"], m["utilisation"])

    roots: dict = {}
    # 1. deflection and utilisation
    e_lo = ev_static(D_min)
    m_lo = e_lo.margins(lim)
    if g12(D_min) <= 0:
        D12, gov12 = D_min, None
        roots.update(deflection=D_min, utilisation=D_min)
    else:
        e_hi = ev_static(D_max)
        if g12(D_max) > 0:
            m = e_hi.margins(lim)
            bad = [k for k, v in m.items() if v > 0]
            return SizingResult(False, None, None, None, e_hi, roots, problem.evaluations - n0, bad)
        lo, D12 = _bracketed_root(g12, D_min, D_max, g12(D_min), g12(D_max), xtol)
        m = ev_static(lo).margins(lim)
        gov12 = max(("deflection", "utilisation"), key=lambda k: m[k])
        for k in ("deflection", "utilisation"):
            roots[k] = D12 if k == gov12 else (D_min if m_lo[k] <= 0 else None)
    # 2. buckling at the candidate
    e = problem.evaluate(D12, buckling=True)
    if e.buckling_factor >= lim.buckling:
        roots["buckling"] = None if D12 > D_min else D_min
        gov = gov12 or "minimum diameter"
        return SizingResult(True, D12, gov, e.mass, e, roots, problem.evaluations - n0)
    # 3. buckling governs: root-find on the critical combination, then re-check all of them
    names = problem.cases.combination_names
    lo = D12
    while True:
        crit = min((k for k in problem.uls), key=lambda k: e.per_combination.get(names[k] + " buckling", math.inf))

        def g3(D, crit=crit):
            ee = problem.evaluate(D, buckling=True, combinations=[crit])
            return math.log(lim.buckling / ee.buckling_factor) if ee.buckling_factor < math.inf else -50.0

        ghi = g3(D_max)
        if ghi > 0:
            e_hi = problem.evaluate(D_max, buckling=True)
            return SizingResult(False, None, None, None, e_hi, roots, problem.evaluations - n0, ["buckling"])
        glo = math.log(lim.buckling / e.buckling_factor)
        lo, hi = _bracketed_root(g3, lo, D_max, glo, ghi, xtol)
        e = problem.evaluate(hi, buckling=True)
        if e.buckling_factor >= lim.buckling:
            roots["buckling"] = hi
            return SizingResult(True, hi, "buckling", e.mass, e, roots, problem.evaluations - n0)
        lo = hi  # another combination is critical at hi: continue above it
