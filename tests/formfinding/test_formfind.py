"""Form finding: FDM against hand solutions, singular systems, thrust networks (fit, residual), CLI."""

import json

import numpy as np
import pytest

from topofind.cli import main
from topofind.errors import InputError
from topofind.formfinding import FormFindingError, fdm, horizontal_equilibrium, thrust_network, tributary_loads
from topofind.relaxation import PolyMesh


def grid(n, a=1.0):
    return PolyMesh.grid(n, n, size=(n * a, n * a))


def test_fdm_square_net_hand_solution():
    """5 x 5 vertices, 3 x 3 free: with r = p / q, corner-free c = 11r/16, edge-free e = 7r/8, centre 9r/8."""
    a, q, load = 2.0, 3.0, 1.5
    m = grid(4, a)
    p = tributary_loads(m.vertices, m, load)
    res = fdm(m.vertices, m.edges, m.boundary_mask(), q=q, loads=p)
    r = -load * a * a / q  # the load of an interior vertex is load * a², downward
    Z = res.vertices[:, 2].reshape(5, 5)
    assert np.allclose(Z[1:4, 1:4], r * np.array([[11 / 16, 7 / 8, 11 / 16], [7 / 8, 9 / 8, 7 / 8], [11 / 16, 7 / 8, 11 / 16]]), atol=1e-13)
    assert np.allclose(Z, Z.T) and np.allclose(Z, Z[::-1]) and (Z[1:4, 1:4] < 0).all()  # symmetric sag
    assert np.allclose(res.vertices[:, :2], m.vertices[:, :2], atol=1e-13)  # a regular plan stays
    assert res.residual < 1e-12
    # supports carry the whole load
    assert np.isclose(res.reactions[:, 2].sum(), -p.sum())
    assert np.allclose(res.forces, q * res.lengths)


def test_fdm_2x2_free_and_compression_mirror():
    m = grid(3)
    p = tributary_loads(m.vertices, m, 1.0)
    up = fdm(m.vertices, m.edges, m.boundary_mask(), q=-1.0, loads=p)
    down = fdm(m.vertices, m.edges, m.boundary_mask(), q=1.0, loads=p)
    free = ~m.boundary_mask()
    assert np.allclose(down.vertices[free, 2], -0.5) and np.allclose(up.vertices[free, 2], 0.5)  # z = p / (2q)
    assert (up.forces[np.abs(up.forces) > 0] < 0).all()


def test_fdm_per_edge_q_and_3d_loads():
    V = np.array([[0, 0, 0], [1, 0, 0], [3, 0, 0.0]])
    E = np.array([[0, 1], [1, 2]])
    res = fdm(V, E, [0, 2], q=[2.0, 1.0], loads=np.array([[0, 0, 0], [0, 0, -3.0], [0, 0, 0]]))
    # x: 2 (x - 0) + 1 (x - 3) = 0 -> x = 1; z: 3 z = -3
    assert np.allclose(res.vertices[1], [1.0, 0.0, -1.0])


def test_fdm_singular_system_names_a_vertex():
    m = grid(3)
    E = m.edges
    # cut vertex 6 (free, interior of a 4 x 4 grid) off, and a free island {5} too
    keep = ~np.isin(E, [6]).any(axis=1)
    with pytest.raises(FormFindingError, match="vertex 6 is not connected to any support"):
        fdm(m.vertices, E[keep], m.boundary_mask(), q=1.0)
    V = np.vstack([m.vertices, [[9, 9, 0], [10, 9, 0]]])
    E2 = np.vstack([m.edges, [[16, 17]]])
    with pytest.raises(FormFindingError, match="vertex 16"):
        fdm(V, E2, np.r_[m.boundary_mask(), False, False], q=1.0)
    with pytest.raises(FormFindingError, match="no support"):
        fdm(m.vertices, m.edges, [], q=1.0)
    with pytest.raises(InputError):
        fdm(m.vertices, m.edges, m.boundary_mask(), q=np.nan)
    with pytest.raises(FormFindingError, match="singular"):  # q of mixed signs cancelling at a vertex
        V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]])
        fdm(V, [[0, 1], [1, 2]], [0, 2], q=[1.0, -1.0])


def test_tna_dome_compression_only_height_fitted():
    m = grid(8, 1.5)
    tn = thrust_network(m, load=2.0, target_height=3.0)
    Z = tn.vertices[:, 2]
    assert abs(Z.max() - 3.0) < 1e-6
    assert tn.compression_only and (tn.q < 0).all() and (tn.forces < 0).all()
    assert tn.residual_h < 1e-9 and tn.residual_h_rel < 1e-9
    assert np.array_equal(tn.vertices[:, :2], m.vertices[:, :2])  # the plan is kept
    G = Z.reshape(9, 9)
    assert np.allclose(G, G.T) and np.allclose(G, G[::-1]) and G[4, 4] == Z.max()  # dome-like
    assert (G[1:-1, 1:-1] > 0).all() and np.all(np.diff(G[4, :5]) > 0)
    assert tn.iterations >= 2 and tn.self_weight_change < 1e-6
    # vertical equilibrium holds with the final loads; supports carry them
    assert np.isclose(tn.reactions[:, 2].sum(), -tn.loads.sum())


def test_tna_fit_to_input_surface_least_squares():
    m = grid(6)
    V = m.vertices.copy()
    x, y = V[:, 0] - 3, V[:, 1] - 3
    V[:, 2] = np.maximum(0, 9 - x * x - y * y) * 0.1 * ~m.boundary_mask()
    tn = thrust_network(PolyMesh(V, m.faces), fit_surface=True, self_weight=False)
    free = ~m.boundary_mask()
    # the scale minimises the squared distance to the input z: perturbing it only makes it worse
    z = tn.vertices[free, 2]
    err = np.sum((z - V[free, 2]) ** 2)
    for f in (0.98, 1.02):
        assert np.sum((z * f - V[free, 2]) ** 2) > err  # supports at 0: z scales with 1/s
    assert tn.fit == "surface" and tn.compression_only


def test_tna_plan_without_compression_solution_reports_residual():
    m = grid(4)
    V = m.vertices.copy()
    V[6, :2] = [-0.5, 1.0]  # interior vertex outside the convex hull of its neighbours
    tn = thrust_network(PolyMesh(V, m.faces), target_height=1.0)
    assert tn.residual_h > 0.1 and tn.residual_h_rel > 1e-2
    assert not tn.compression_only
    assert abs(tn.vertices[:, 2].max() - 1.0) < 1e-6
    t, res, rel = horizontal_equilibrium(V[:, :2], m.edges, m.boundary_mask())
    assert res > 0.1 and (t > 0).all()


def test_tna_perturbed_plan_finds_non_uniform_compression():
    m = grid(6)
    V = m.vertices.copy()
    inner = ~m.boundary_mask()
    V[inner, :2] += np.random.default_rng(2).uniform(-0.15, 0.15, (inner.sum(), 2))
    tn = thrust_network(PolyMesh(V, m.faces), target_height=1.5)
    assert tn.residual_h_rel < 1e-6 and tn.compression_only
    assert np.ptp(tn.q) > 1e-3  # not uniform


def test_tna_bad_input():
    m = grid(3)
    with pytest.raises(InputError, match="target height"):
        thrust_network(m)  # flat input, no target
    with pytest.raises(InputError, match="not above the supports"):
        thrust_network(m, target_height=-1.0)
    with pytest.raises(InputError, match="load"):
        thrust_network(m, target_height=1.0, load=0.0)


def write(path, m, **extra):
    path.write_text(json.dumps({"vertices": m.vertices.tolist(), "faces": m.face_list(), **extra}))


@pytest.mark.parametrize("method", ["fdm", "tna"])
def test_cli_formfind(tmp_path, capsys, method):
    m = grid(6)
    src, out, fig = tmp_path / "m.json", tmp_path / "o.json", tmp_path / "f.svg"
    write(src, m, format="test/pattern")
    args = ["formfind", str(src), "--method", method, "--load", "2", "-o", str(out), "--draw", str(fig)]
    if method == "tna":
        args += ["--target-height", "1.25"]
    assert main(args) == 0
    data = json.loads(out.read_text())
    assert data["format"] == "test/pattern"
    rep = data["formfinding"]
    X = np.asarray(data["vertices"])
    assert len(rep["forces"]) == len(rep["edges"]) == len(m.edges)
    if method == "tna":
        assert abs(X[:, 2].max() - 1.25) < 1e-6 and rep["compression_only"]
        assert "horizontal residual" in capsys.readouterr().out
    else:
        assert X[:, 2].max() > 0  # q = -1 by default: a standing shell
    assert fig.stat().st_size > 1000


@pytest.mark.parametrize("args, message", [(["--load", "0"], "load"), (["--q", "nan"], "finite"),
                                           (["--method", "tna", "--target-height", "-3"], "not above")])
def test_cli_formfind_bad_input_writes_nothing(tmp_path, capsys, args, message):
    m = grid(3)
    src, out = tmp_path / "m.json", tmp_path / "o.json"
    write(src, m)
    assert main(["formfind", str(src), *args, "-o", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_cli_formfind_singular(tmp_path, capsys):
    m = grid(3)
    src, out = tmp_path / "m.json", tmp_path / "o.json"
    write(src, m, supports=[0])
    V = np.vstack([m.vertices, [[9, 9, 0], [10, 9, 0], [10, 10, 0]]])
    F = m.face_list() + [[16, 17, 18]]
    src.write_text(json.dumps({"vertices": V.tolist(), "faces": F, "supports": [0]}))
    assert main(["formfind", str(src), "--method", "fdm", "-o", str(out)]) == 4  # ComputationError: well formed, but no unique equilibrium
    assert "vertex 16 is not connected to any support" in capsys.readouterr().err
    assert not out.exists()
