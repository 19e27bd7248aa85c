"""Loads, load cases and diameter sizing (topofind.analysis.loads / sizing)."""

import math

import numpy as np
import pytest

from topofind.analysis.buckling import buckling_factors, combination_buckling
from topofind.analysis.frame import FrameSystem
from topofind.analysis.loads import (
    COMBINATIONS,
    face_areas,
    face_loads,
    paper_load_cases,
    quadrant_faces,
    self_weight_loads,
)
from topofind.analysis.sizing import DesignProblem, Limits, size_diameter, support_conditions
from topofind.errors import InputError
from topofind.examples.domes import dome_grid, shallow_dome_grid


def _problem(n=6, span=12.0, rise=2.0, t=0.01, thrust=None, limits=Limits()):
    nodes, elements, faces, boundary = dome_grid(n, span=span, rise=rise)
    tp = None if thrust is None else [0, n, (n + 1) * n, (n + 1) ** 2 - 1]
    return DesignProblem(nodes, elements, faces, support_conditions(boundary, tp), t=t, limits=limits)


def test_face_loads_totals():
    nodes, _, faces, _ = dome_grid(5, span=10.0, rise=2.0)
    A, Axy = face_areas(nodes, faces)
    assert Axy.sum() == pytest.approx(100.0, rel=1e-12)
    assert A.sum() > 100.0
    assert face_loads(nodes, faces, 1e3).sum() == pytest.approx(1e3 * A.sum(), rel=1e-12)
    quads = quadrant_faces(nodes, faces)
    assert quads.sum(axis=0).tolist() == [1] * len(faces)  # a partition
    # mixed polygon sizes: a triangle and a quad
    tri = [[0, 1, 6], [1, 2, 8, 7]]
    assert face_areas(nodes, tri)[1].tolist() == pytest.approx([2.0, 4.0])
    with pytest.raises(InputError):
        face_areas(nodes, [[0, 1]])


def test_paper_load_cases_and_combinations():
    nodes, elements, faces, boundary = dome_grid(4, span=8.0, rise=1.0)
    lc = paper_load_cases(nodes, faces)
    Fz = lc.nodal[2::6]
    assert -Fz[:, 2].sum() == pytest.approx(64e3)  # S0: 1 kN/m² on the 8 × 8 m plan
    assert np.allclose(Fz[:, 3:].sum(axis=1), Fz[:, 2])  # quarters add up to S0
    assert -Fz[:, 1].sum() == pytest.approx(1e3 * face_areas(nodes, faces)[0].sum())
    assert COMBINATIONS[0].tolist() == [1, 1, 1, 0, 0, 0, 0]
    assert COMBINATIONS[7].tolist() == [1.35, 1.35, 0, 0, 1.5, 0, 0]
    s = FrameSystem(nodes, elements, support_conditions(boundary))
    F, feq, wl = lc.vectors(s, 100.0)
    assert -F[2::6, 0].sum() == pytest.approx(100.0 * s.L.sum())  # self-weight total
    assert np.allclose(F[:, 1:], lc.nodal[:, 1:])


def test_combination_buckling_matches_arpack():
    m = shallow_dome_grid(12)
    s = FrameSystem.from_model(m)
    EA, EI, GJ = s.rigidities(m.section, m.material)
    K = s.stiffness(EA, EI, GJ)
    f = s.factorize(K)
    U = s.solve(f, m.loads.reshape(-1, 1))
    P = s.member_forces(U, EA, EI, GJ)[:, 6, 0]
    ipa = 2 * m.section.I / m.section.A
    loads = np.c_[P, 0.5 * P + 0.2 * P * (m.nodes[m.elements[:, 0], 0] > 0), -P]
    KGs = s.geometric_stiffnesses(loads, ipa)
    lam, modes = combination_buckling(f, K, [KGs[0], KGs[1], None], tol=1e-8)
    for c in range(2):
        ref = buckling_factors(f, KGs[c], k=3, tol=0)[0][0]
        assert lam[c] == pytest.approx(ref, rel=1e-9)
    assert lam[2] == math.inf


@pytest.mark.parametrize("kwargs, governing", [
    (dict(), "buckling"),
    (dict(n=8, span=30.0, rise=3.0, t=0.04, thrust="corners"), "deflection"),
    (dict(rise=0.0, limits=Limits(deflection=10.0)), "utilisation"),
])
def test_sizing_returns_the_smallest_feasible_diameter(kwargs, governing):
    prob = _problem(**kwargs)
    res = size_diameter(prob, D_max=1.5)
    assert res.feasible and res.governing == governing
    ev = prob.evaluate(res.D)
    lim = prob.limits
    assert ev.deflection <= lim.deflection and ev.utilisation <= lim.utilisation
    assert ev.buckling_factor >= lim.buckling
    assert res.mass == pytest.approx(prob.mass(res.D))
    below = prob.evaluate(res.D - 1e-3).margins(lim)
    assert below[governing] > 0  # 1 mm thinner violates the governing constraint
    others = [k for k in below if k != governing]
    assert res.roots[governing] == res.D
    for k in others:  # the others hold (they are not what sets D)
        assert prob.evaluate(res.D).margins(lim)[k] <= 0


def test_sizing_lower_bound_active():
    prob = _problem(limits=Limits(deflection=100.0, utilisation=100.0, buckling=1e-3))
    res = size_diameter(prob, D_max=1.0)
    assert res.feasible and res.governing == "minimum diameter" and res.D == pytest.approx(0.021)


def test_sizing_infeasible_is_reported():
    prob = _problem()
    res = size_diameter(prob, D_max=0.045)
    assert not res.feasible and res.D is None and res.violated == ["buckling"]
    assert res.evaluation.D == 0.045 and res.evaluation.buckling_factor < 1
    res = size_diameter(_problem(limits=Limits(deflection=1e-5)), D_max=0.3)
    assert not res.feasible and "deflection" in res.violated
    with pytest.raises(InputError):
        size_diameter(prob, D_min=0.01)


def test_constraints_are_monotone_in_D():
    prob = _problem()
    evs = [prob.evaluate(D) for D in (0.03, 0.05, 0.08, 0.13, 0.2)]
    for a, b in zip(evs, evs[1:]):
        assert b.deflection < a.deflection and b.utilisation < a.utilisation
        assert b.buckling_factor > a.buckling_factor and b.mass > a.mass


def test_self_weight_consistent_loads_moment_sign():
    s = FrameSystem(np.array([[0.0, 0, 0], [3, 0, 0]]), np.array([[0, 1]]), np.zeros((2, 6), bool))
    F, feq, wl = self_weight_loads(s, 12.0)
    assert F.reshape(2, 6)[:, 2].tolist() == [-18.0, -18.0]
    assert F.reshape(2, 6)[:, 4].tolist() == pytest.approx([9.0, -9.0])  # wL²/12, sagging
