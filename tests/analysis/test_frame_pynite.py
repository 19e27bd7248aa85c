"""Cross-check against PyNite (pip ``PyNiteFEA``, import ``Pynite``), an independent 3D frame code."""

import numpy as np
import pytest

from topofind.analysis.frame import FrameModel, analyse
from topofind.analysis.sections import CHS, Material
from topofind.examples.domes import shallow_dome_grid

Pynite = pytest.importorskip("Pynite")

DOFS = ("DX", "DY", "DZ", "RX", "RY", "RZ")
LOADS = ("FX", "FY", "FZ", "MX", "MY", "MZ")


def pynite_displacements(model: FrameModel) -> np.ndarray:
    fe = Pynite.FEModel3D()
    for k, (x, y, z) in enumerate(model.nodes):
        fe.add_node(f"N{k}", float(x), float(y), float(z))
    E, G = model.material.E, model.material.G
    fe.add_material("steel", E, G, E / (2 * G) - 1, model.material.rho)
    s = model.section
    fe.add_section("chs", float(s.A), float(s.I), float(s.I), float(s.J))
    for e, (i, j) in enumerate(model.elements):
        fe.add_member(f"M{e}", f"N{i}", f"N{j}", "steel", "chs")
    for k in np.flatnonzero(model.supports.any(axis=1)):
        fe.def_support(f"N{k}", *map(bool, model.supports[k]))
    for k in np.flatnonzero((model.loads != 0).any(axis=1)):
        for d, v in zip(LOADS, model.loads[k]):
            if v:
                fe.add_node_load(f"N{k}", d, float(v))
    fe.analyze_linear(check_stability=False)
    combo = next(iter(fe.load_combos))
    return np.array([[getattr(fe.nodes[f"N{k}"], d)[combo] for d in DOFS] for k in range(len(model.nodes))])


def space_frame() -> FrameModel:
    """Two storeys of columns (vertical local axes), beams along x and y, braces, an inclined
    cantilever; clamped and pinned feet; forces and moments in every direction."""
    rng = np.random.default_rng(7)
    base = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], float)
    nodes = [[x, y, z] for z in (0.0, 3.5, 6.5) for x, y in base]
    nodes.append([6.0, 1.5, 8.0])  # tip of the inclined cantilever
    el = []
    for lvl in range(2):
        for k in range(4):
            el.append([4 * lvl + k, 4 * (lvl + 1) + k])  # columns
    for lvl in (1, 2):
        for k in range(4):
            el.append([4 * lvl + k, 4 * lvl + (k + 1) % 4])  # ring beams
    el += [[0, 5], [2, 7], [4, 9], [6, 11]]  # braces
    el.append([10, 12])
    nodes = np.array(nodes) + rng.normal(0, 0.05, (13, 3)) * [1, 1, 0]
    sup = [[0, 1, 1, 1, 1, 1, 1], [1, 1, 1, 1, 0, 0, 0], [2, 1, 1, 1, 1, 1, 1], [3, 1, 1, 1, 0, 0, 1]]
    loads = [[k, *rng.normal(0, 1e4, 3), *rng.normal(0, 2e3, 3)] for k in range(4, 13)]
    mat = Material(E=210e9, G=80.77e9, rho=7850.0, fy=355e6)
    return FrameModel(nodes, el, CHS(0.168, 0.008), mat, supports=sup, loads=loads)


@pytest.mark.parametrize("build", [space_frame, lambda: shallow_dome_grid(6)])
def test_matches_pynite(build):
    m = build()
    ours = analyse(m, buckling=False).displacements
    ref = pynite_displacements(m)
    scale = np.abs(ref).max(axis=0)
    assert np.all(scale[:3] > 0)
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    # and per DOF type (translations and rotations have different scales)
    for c in range(6):
        assert np.abs(ours[:, c] - ref[:, c]).max() <= 1e-9 * max(scale[c], 1e-300)
