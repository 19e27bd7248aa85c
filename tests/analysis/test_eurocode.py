"""EN 1993-1-1 member utilisation (topofind.analysis.eurocode) and the ``utilisation="ec3"`` options."""

import doctest
import importlib
import json
import math

import numpy as np
import pytest

from topofind import cli
from topofind.analysis.eurocode import member_utilisation_ec3, reduction_factor, relative_slenderness
from topofind.analysis.frame import FrameModel, FrameSystem, analyse, member_utilisation
from topofind.analysis.model_io import write_frame_model
from topofind.analysis.sections import CHS, S355
from topofind.analysis.sizing import DesignProblem, Limits, size_diameter, support_conditions
from topofind.errors import InputError
from topofind.examples.domes import dome_grid

SEC = CHS(0.1143, 0.005)  # CHS 114.3×5


def _chi(lam, alpha):
    """χ written out from EN 1993-1-1 (6.49), independently of the module."""
    phi = 0.5 * (1 + alpha * (lam - 0.2) + lam**2)
    return min(1.0, 1 / (phi + math.sqrt(phi**2 - lam**2)))


def _strut(N, n=1, length=4.0, section=SEC, transverse=0.0):
    """A pin-ended beam along x of ``n`` elements, pushed (N < 0) or pulled (N > 0) at node n.

    Node 0 is held in x, y, z and twist, node n in y, z; ``transverse`` [N] pushes the middle node in z.
    """
    x = np.linspace(0, length, n + 1)
    loads = [[n, N, 0, 0, 0, 0, 0]]
    if transverse:
        loads.append([n // 2, 0, 0, transverse, 0, 0, 0])
    return FrameModel(np.c_[x, 0 * x, 0 * x], np.c_[np.arange(n), np.arange(1, n + 1)], section, S355,
                      supports=[[0, 1, 1, 1, 1, 0, 0], [n, 0, 1, 1, 0, 0, 0]], loads=loads)


def _forces(model):
    s = FrameSystem.from_model(model)
    EA, EI, GJ = s.rigidities(model.section, model.material)
    U = s.solve(s.factorize(s.stiffness(EA, EI, GJ)), model.loads.reshape(-1, 1))
    return s, s.member_forces(U, EA, EI, GJ)


# -- χ and λ̄ ------------------------------------------------------------------------------------


def test_reduction_factor_hand_values():
    # EN 1993-1-1 Fig. 6.4 / the usual tables: λ̄ = 1 gives 0.6656 on curve a, 0.5399 on curve c
    assert float(reduction_factor(1.0, "a")) == pytest.approx(0.6656, abs=1e-4)
    assert float(reduction_factor(1.0, "c")) == pytest.approx(0.5399, abs=1e-4)
    assert float(reduction_factor(2.0, "a")) == pytest.approx(0.2229, abs=1e-4)
    # up to the plateau λ̄ = 0.2 there is no reduction at all
    assert reduction_factor([0.0, 0.1, 0.2], "a").tolist() == [1.0, 1.0, 1.0]
    assert reduction_factor([0.0, 0.2], "c").tolist() == [1.0, 1.0]
    lam = np.linspace(0.21, 3.0, 50)
    chi_a, chi_c = reduction_factor(lam, "a"), reduction_factor(lam, "c")
    assert np.all(np.diff(chi_a) < 0) and np.all(chi_c < chi_a) and np.all(chi_a < 1)
    assert chi_a == pytest.approx([_chi(v, 0.21) for v in lam], rel=1e-13)


def test_slenderness_is_93_9_epsilon():
    L = 5.0
    lam = relative_slenderness(L, SEC, S355)
    eps = math.sqrt(235e6 / S355.fy)
    assert float(lam) == pytest.approx(L / SEC.i / (93.9 * eps), rel=2e-4)
    assert float(relative_slenderness(L, SEC, 355e6)) == pytest.approx(float(lam), rel=1e-12)  # E = 210 GPa
    assert float(relative_slenderness(L, SEC, (355e6, 4 * 210e9))) == pytest.approx(float(lam) / 2, rel=1e-12)


# -- specifications on small frames ----------------------------------------------------------------


@pytest.mark.parametrize("curve, alpha", [("a", 0.21), ("c", 0.49)])
def test_pin_ended_strut_in_pure_compression(curve, alpha):
    N = 150e3
    m = _strut(-N)
    u = analyse(m, buckling=False, utilisation="ec3", buckling_curve=curve).utilisation
    lam = 4.0 / (SEC.i * math.pi * math.sqrt(S355.E / S355.fy))
    assert lam > 1.3  # a slender strut, so that χ matters
    assert u[0] == pytest.approx(N / (_chi(lam, alpha) * SEC.A * S355.fy), rel=1e-12)
    assert analyse(m, buckling=False).utilisation[0] == pytest.approx(N / (SEC.A * S355.fy), rel=1e-12)


def test_strut_of_several_beams_with_its_buckling_length():
    N, n = 150e3, 4
    s, f = _forces(_strut(-N, n=n))
    lam = 4.0 / (SEC.i * math.pi * math.sqrt(S355.E / S355.fy))
    u = member_utilisation_ec3(f, SEC, S355, s.L, L_cr=4.0)[:, 0]
    assert u == pytest.approx([N / (_chi(lam, 0.21) * SEC.A * S355.fy)] * n, rel=1e-12)
    # by default each beam buckles over its own (a quarter) length: less reduction
    u_beam = member_utilisation_ec3(f, SEC, S355, s.L)[:, 0]
    assert u_beam == pytest.approx([N / (_chi(lam / n, 0.21) * SEC.A * S355.fy)] * n, rel=1e-12)


def test_tie_equals_the_linear_check():
    m = _strut(+300e3, n=2, transverse=-2e3)  # tension and bending
    s, f = _forces(m)
    lin = member_utilisation(f, SEC, S355.fy, L=s.L)
    u, parts = member_utilisation_ec3(f, SEC, S355, s.L, return_parts=True)
    assert np.all(parts["member"] == 0) and np.all(parts["shear"] < lin)  # no buckling, shear small
    assert lin.min() > 0.5 and u == pytest.approx(lin, rel=1e-14)
    assert analyse(m, buckling=False, utilisation="ec3").utilisation == pytest.approx(lin[:, 0], rel=1e-14)


def test_compressed_beams_are_never_below_the_linear_check():
    # the ULS forces of a small dome: compression, tension and bending mixed
    nodes, elements, faces, boundary = dome_grid(6, span=12.0, rise=2.0)
    prob = DesignProblem(nodes, elements, faces, support_conditions(boundary), t=0.005)
    sec = prob.section(0.06)
    s = prob.system
    EA, EI, GJ = s.rigidities(sec, S355)
    F, feq, wl = prob.cases.vectors(s, float(S355.rho * 9.81 * sec.A))
    U = s.solve(s.factorize(s.stiffness(EA, EI, GJ)), F)
    C = prob.cases.combinations[prob.uls]
    f, w = s.member_forces(U, EA, EI, GJ, feq) @ C.T, wl @ C.T
    lin = member_utilisation(f, sec, S355.fy, w, s.L)
    u, parts = member_utilisation_ec3(f, sec, S355, s.L, w, return_parts=True)
    comp = f[:, 6] - f[:, 0] < 0
    assert 0.2 < comp.mean() < 0.9  # both kinds are there
    assert np.all(u[comp] >= lin[comp] * (1 - 1e-14))
    assert np.any(u[comp] > 1.2 * lin[comp])  # and buckling does raise some
    assert u[~comp] == pytest.approx(np.maximum(lin, parts["shear"])[~comp], rel=1e-14)


@pytest.mark.parametrize("L", [3.0, 6.0])  # λ̄ ≈ 0.7: k from (λ̄ − 0.2); λ̄ ≈ 1.4: k capped at 0.8
def test_interaction_with_bending_hand_value(L):
    sec, N, M = CHS(0.1683, 0.008), 200e3, 15e3
    f = np.zeros((1, 12, 1))
    f[0, 0], f[0, 6] = N, -N
    f[0, 4], f[0, 10] = M, -M  # uniform moment M along the beam
    lam = L / (sec.i * math.pi * math.sqrt(S355.E / S355.fy))
    n = N / (_chi(lam, 0.21) * sec.A * S355.fy)
    k = 0.9 * (1 + min(lam - 0.2, 0.8) * n)
    u = member_utilisation_ec3(f, sec, S355, [L])
    assert u[0, 0] == pytest.approx(n + k * M / (sec.W_pl * S355.fy), rel=1e-12)
    assert u[0, 0] > member_utilisation(f, sec, S355.fy, L=[L])[0, 0]


def test_stocky_beam_in_bending_keeps_the_cross_section_check():
    # C_m = 0.9 takes the member check below the cross-section check; the larger one counts
    f = np.zeros((1, 12, 1))
    f[0, 0], f[0, 6] = 50e3, -50e3  # compression
    f[0, 4], f[0, 10] = 20e3, -20e3  # end moments
    sec = CHS(0.2191, 0.008)
    u, parts = member_utilisation_ec3(f, sec, S355, [0.5], return_parts=True)
    assert float(parts["chi"][0]) == 1.0 and parts["member"][0, 0] < parts["section"][0, 0]
    assert u[0, 0] == pytest.approx(member_utilisation(f, sec, S355.fy, L=[0.5])[0, 0], rel=1e-14)


def test_shear_check():
    # a 50 mm link carrying 200 kN of shear in double curvature: V/(A_v fy/√3) with A_v = 2A/π governs
    sec, L, V = SEC, 0.05, 200e3
    f = np.zeros((1, 12, 1))
    f[0, 2], f[0, 8] = V, -V
    f[0, 4], f[0, 10] = -V * L / 2, -V * L / 2  # end moments VL/2, zero at midspan
    u, parts = member_utilisation_ec3(f, sec, S355, [L], return_parts=True)
    expected = V / (2 * sec.A / math.pi * S355.fy / math.sqrt(3))
    assert 0.5 < expected < 1 and parts["section"][0, 0] < 0.5 * expected
    assert u[0, 0] == pytest.approx(expected, rel=1e-14)
    assert member_utilisation(f, sec, S355.fy, L=[L])[0, 0] < 0.5 * expected  # the linear check has none


def test_bad_input_names_the_parameter():
    f = np.zeros((2, 12, 1))
    with pytest.raises(InputError, match="^curve: "):
        member_utilisation_ec3(f, SEC, S355, [1.0, 1.0], curve="z")
    with pytest.raises(InputError, match="^L: "):
        member_utilisation_ec3(f, SEC, S355, [1.0])
    with pytest.raises(InputError, match="^L_cr: "):
        member_utilisation_ec3(f, SEC, S355, [1.0, 1.0], L_cr=0.0)
    with pytest.raises(InputError, match="^C_m: "):
        member_utilisation_ec3(f, SEC, S355, [1.0, 1.0], C_m=-1)
    nodes, elements, faces, boundary = dome_grid(2, span=4.0, rise=1.0)
    sup = support_conditions(boundary)
    with pytest.raises(InputError, match="^utilisation: 'linear' or 'ec3', not 'EC3'"):
        DesignProblem(nodes, elements, faces, sup, utilisation="EC3")
    with pytest.raises(InputError, match="^buckling_curve: "):
        DesignProblem(nodes, elements, faces, sup, utilisation="ec3", buckling_curve="hot")
    with pytest.raises(InputError, match="^utilisation: "):
        analyse(_strut(-1e3), utilisation="karamba")
    with pytest.raises(InputError, match="^buckling_curve: "):
        analyse(_strut(-1e3), utilisation="ec3", buckling_curve=1)


# -- sizing and the command line -------------------------------------------------------------------


def _dome_problem(**kw):
    nodes, elements, faces, boundary = dome_grid(6, span=12.0, rise=2.0)
    # global buckling relaxed so that the member check sets the diameter
    return DesignProblem(nodes, elements, faces, support_conditions(boundary), t=0.01,
                         limits=Limits(deflection=10.0, buckling=1e-3), **kw)


def test_sizing_with_ec3_needs_a_larger_diameter():
    lin = size_diameter(_dome_problem(), D_max=1.0)
    prob = _dome_problem(utilisation="ec3")
    ec3 = size_diameter(prob, D_max=1.0)
    assert lin.feasible and ec3.feasible and lin.governing == ec3.governing == "utilisation"
    assert ec3.D > lin.D + 0.005  # measured: 29.6 → 42.8 mm
    assert prob.evaluate(lin.D).utilisation > 1 >= prob.evaluate(ec3.D).utilisation
    cold = size_diameter(_dome_problem(utilisation="ec3", buckling_curve="c"), D_max=1.0)
    assert cold.D > ec3.D


def test_sizing_default_is_the_linear_check():
    a, b = _dome_problem(), _dome_problem(utilisation="linear")
    assert a.utilisation_method == "linear"
    assert a.evaluate(0.05, buckling=False).per_combination == b.evaluate(0.05, buckling=False).per_combination


def test_cli_utilisation_option(tmp_path, capsys):
    p = tmp_path / "strut.json"
    write_frame_model(_strut(-150e3), p)
    out = {}
    for method in ("linear", "ec3"):
        assert cli.main(["frame", str(p), "--json", "--no-buckling", "--utilisation", method]) == 0
        out[method] = json.loads(capsys.readouterr().out)["max_utilisation"]
    assert cli.main(["frame", str(p), "--json", "--no-buckling"]) == 0
    assert json.loads(capsys.readouterr().out)["max_utilisation"] == out["linear"]
    lam = 4.0 / (SEC.i * math.pi * math.sqrt(S355.E / S355.fy))
    assert out["ec3"] == pytest.approx(out["linear"] / _chi(lam, 0.21), rel=1e-12)
    with pytest.raises(SystemExit):
        cli.main(["frame", str(p), "--utilisation", "elastic"])


def test_docstring_examples():
    res = doctest.testmod(importlib.import_module("topofind.analysis.eurocode"), optionflags=doctest.ELLIPSIS)
    assert res.failed == 0 and res.attempted > 5
