"""Closed-form and published oracles for the frame solver (topofind.analysis)."""

import doctest
import importlib
import math

import numpy as np
import pytest

from topofind.analysis.frame import FrameModel, FrameSystem, analyse
from topofind.analysis.sections import CHS, Material
from topofind.examples.domes import shallow_dome_grid

MAT = Material(E=210e9, G=80.77e9, rho=7850.0, fy=355e6)
SEC = CHS(0.1, 0.005)


def _line(direction, length, n):
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    nodes = np.outer(np.linspace(0, length, n + 1), d) + np.array([1.0, -2.0, 0.5])
    return nodes, np.c_[np.arange(n), np.arange(1, n + 1)]


def test_dome30_centre_deflection():
    """Structural reference §4.1: PyNite, OpenSeesPy and an own solver agree on -3.750985366247 mm."""
    m = shallow_dome_grid(30)
    assert (m.n_nodes, m.n_elements, int((~m.supports).sum())) == (961, 1860, 5046)
    r = analyse(m, buckling=False)
    centre = 15 * 31 + 15
    assert np.allclose(m.nodes[centre], [0, 0, 3])
    assert r.displacements[centre, 2] * 1e3 == pytest.approx(-3.750985366247, rel=1e-9)


@pytest.mark.parametrize("direction", [(1, 0, 0), (0, 0, 1), (1, 2, 2), (-3, 1, 0.2)])
def test_cantilever_tip(direction):
    L, P, T, N = 4.0, 1e3, 500.0, 2e4
    nodes, el = _line(direction, L, 8)
    e1 = nodes[-1] - nodes[0]
    e1 /= np.linalg.norm(e1)
    perp = np.cross(e1, [0.3, 0.5, 0.8])
    perp /= np.linalg.norm(perp)
    tip = len(nodes) - 1
    load = np.r_[P * perp + N * e1, T * e1]
    m = FrameModel(nodes, el, SEC, MAT, supports=[[0, 1, 1, 1, 1, 1, 1]], loads=[[tip, *load]])
    u = analyse(m, buckling=False).displacements[tip]
    EI, GJ, EA = MAT.E * SEC.I, MAT.G * SEC.J, MAT.E * SEC.A
    assert u[:3] @ perp == pytest.approx(P * L**3 / (3 * EI), rel=1e-9)
    assert u[:3] @ e1 == pytest.approx(N * L / EA, rel=1e-9)
    assert u[3:] @ e1 == pytest.approx(T * L / GJ, rel=1e-9)
    assert u[3:] @ np.cross(e1, perp) == pytest.approx(P * L**2 / (2 * EI), rel=1e-9)


def test_simply_supported_beam_midspan():
    L, P, n = 6.0, 2e4, 10
    nodes, el = _line((1, 1, 0), L, n)
    # pinned at 0 (plus the twist), and at n in all translations: the axial force stays zero
    # because nothing loads the beam along its axis
    sup = [[0, 1, 1, 1, 1, 0, 0], [n, 1, 1, 1, 0, 0, 0]]
    m = FrameModel(nodes, el, SEC, MAT, supports=sup, loads=[[n // 2, 0, 0, -P, 0, 0, 0]])
    r = analyse(m, buckling=False)
    EI = MAT.E * SEC.I
    assert r.displacements[n // 2, 2] == pytest.approx(-P * L**3 / (48 * EI), rel=1e-9)
    assert r.reactions[0, 2] == pytest.approx(P / 2, rel=1e-9)
    # end rotation PL²/16EI about the horizontal axis across the beam
    axis = np.array([-1.0, 1.0, 0.0]) / math.sqrt(2)
    assert abs(r.displacements[0, 3:] @ axis) == pytest.approx(P * L**2 / (16 * EI), rel=1e-9)


def test_uniform_load_simply_supported_consistent_self_weight():
    """Consistent member loads: midspan 5wL⁴/384EI and span moment wL²/8 in the utilisation."""
    L, n = 8.0, 8
    nodes, el = _line((1, 0, 0), L, n)
    m = FrameModel(nodes, el, SEC, MAT, supports=[[0, 1, 1, 1, 1, 0, 0], [n, 0, 1, 1, 0, 0, 0]])
    r = analyse(m, self_weight=True, buckling=False)
    w = MAT.rho * 9.81 * SEC.A
    assert r.displacements[n // 2, 2] == pytest.approx(-5 * w * L**4 / (384 * MAT.E * SEC.I), rel=1e-9)
    # the two middle beams carry the largest moment wL²/8 at their shared end
    assert r.utilisation.max() == pytest.approx(w * L**2 / 8 / (SEC.W_pl * MAT.fy), rel=1e-9)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_euler_column(axis):
    """Pinned–pinned column of 24 beams: first buckling factor π²EI/L² / P."""
    L, P, n = 5.0, 1e3, 24
    direction = np.eye(3)[axis]
    nodes, el = _line(direction, L, n)
    sup = np.zeros((n + 1, 6), bool)
    sup[0, :3] = True
    sup[0, 3 + axis] = True  # twist
    sup[n, :3] = True
    sup[n, axis] = False  # roller along the axis
    m = FrameModel(nodes, el, SEC, MAT, supports=sup, loads=[[n, *(-P * direction), 0, 0, 0]])
    r = analyse(m)
    assert r.buckling_factor == pytest.approx(math.pi**2 * MAT.E * SEC.I / L**2 / P, rel=1e-5)
    # under tension nothing buckles
    m.loads = -m.loads
    assert analyse(m).buckling_factor == math.inf


MODULES = ["topofind.analysis", "topofind.analysis.sections", "topofind.analysis.frame",
           "topofind.analysis.loads", "topofind.analysis.buckling", "topofind.analysis.sizing",
           "topofind.analysis.model_io"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert res.failed == 0 and res.attempted > 0


def _random_frame(seed=1):
    rng = np.random.default_rng(seed)
    nodes = rng.standard_normal((7, 3))
    nodes[5] = nodes[4] + [0, 0, 2]  # a vertical beam (the other reference axis)
    el = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 4], [4, 5], [5, 6], [6, 2]])
    sup = np.zeros((7, 6), bool)
    sup[0] = True
    sup[3, :3] = True
    return nodes, el, sup


def test_closed_form_and_pattern_equal_the_textbook_assembly():
    """Tᵀ k T element by element, summed into a dense matrix, against the vectorised system."""
    from topofind.analysis.buckling import local_unit_geometric
    from topofind.analysis.frame import (
        element_axes,
        global_unit_geometric,
        global_unit_stiffness,
        local_unit_stiffness,
        to_global,
    )

    nodes, el, sup = _random_frame()
    L, R = element_axes(nodes, el)
    for a, b in zip(global_unit_stiffness(L, R), local_unit_stiffness(L)):
        assert np.abs(a - to_global(R, b)).max() < 1e-12 * np.abs(a).max()
    for a, b in zip(global_unit_geometric(L, R), local_unit_geometric(L)):
        assert np.abs(a - to_global(R, b)).max() < 1e-12 * np.abs(a).max()
    s = FrameSystem(nodes, el, sup)
    EA, EI, GJ = 2.0, 3.0, 5.0
    kl = sum(c * k for c, k in zip((EA, EI, GJ), local_unit_stiffness(L)))
    P = np.random.default_rng(2).standard_normal(len(el))
    gb, gt = local_unit_geometric(L)
    for got, kk in ((s.stiffness(EA, EI, GJ), kl), (s.geometric_stiffness(P, 0.7), P[:, None, None] * (gb + 0.7 * gt))):
        dense = np.zeros((s.n_dof, s.n_dof))
        kg = to_global(R, kk)
        for e in range(len(el)):
            dense[np.ix_(s.dofs[e], s.dofs[e])] += kg[e]
        assert np.abs(got.toarray() - dense[np.ix_(s.free_dofs, s.free_dofs)]).max() < 1e-12 * np.abs(dense).max()
    # analytic member forces = k · T u_e
    U = np.random.default_rng(3).standard_normal((s.n_dof, 2))
    f = s.member_forces(U, EA, EI, GJ)
    ref = np.matmul(kl, s.element_displacements(U))
    assert np.abs(f - ref).max() < 1e-12 * np.abs(ref).max()
    # reactions balance the loads
    m = FrameModel(nodes, el, SEC, MAT, supports=sup, loads=[[6, 1e3, -2e3, 5e2, 10, 0, -30]])
    r = analyse(m, buckling=False)
    total = r.reactions.sum(axis=0)[:3] + m.loads.sum(axis=0)[:3]
    assert np.abs(total).max() < 1e-9 * 2e3
