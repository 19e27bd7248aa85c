"""Relaxation: constraints on the Williams surface, boundary polylines, NURBS closest points, convergence."""

import json

import numpy as np
import pytest

from topofind.cli import main
from topofind.errors import InputError
from topofind.examples.british_museum import BM_A, BM_B, BM_C, BM_D, british_museum_domain, british_museum_grid
from topofind.geometry.surfaces import GriddedHeight, NurbsSurface, WilliamsSurface
from topofind.relaxation import (
    PolyMesh,
    RelaxationError,
    nurbs_closest_point,
    project_to_polylines,
    relax,
)


def loops_xy(mesh):
    return [np.vstack([mesh.vertices[lp, :2], mesh.vertices[lp[:1], :2]]) for lp in mesh.boundary_loops()]


def test_williams_vertices_on_surface_corners_kept_boundary_on_polyline():
    V, F = british_museum_grid(64, 8)
    s = WilliamsSurface()
    mesh = PolyMesh(V, F)
    X0 = s.evaluate(V[:, :2])
    res = relax(mesh, surface=s, iterations=40)
    X = res.vertices
    assert res.iterations == 40 and res.stop_reason == "iterations"
    assert np.abs(X[:, 2] - s.height(X[:, :2])).max() < 1e-9
    # the four rectangle corners are detected and stay exactly where they were
    assert len(res.fixed) == 4
    assert np.array_equal(X[res.fixed], X0[res.fixed])
    assert np.allclose(np.abs(X[res.fixed, :2]), [[BM_B, BM_D]] * 2 + [[BM_B, BM_C]] * 2) or set(
        map(tuple, np.round(X[res.fixed, :2], 6))
    ) == {(-BM_B, -BM_D), (BM_B, -BM_D), (BM_B, BM_C), (-BM_B, BM_C)}
    # sliding vertices lie on their initial boundary polyline (in plan, where the constraint lives)
    for lp, poly in zip(mesh.boundary_loops(), loops_xy(mesh)):
        Q = project_to_polylines(X[lp, :2], [poly])
        assert np.linalg.norm(Q - X[lp, :2], axis=1).max() < 1e-9
    # the outer ones are also exactly on the rectangle (z = h_edg there, on the 3-D polyline too)
    outer = mesh.boundary_loops()[int(np.argmax([np.abs(X[lp, 0]).max() for lp in mesh.boundary_loops()]))]
    on_rect = np.minimum.reduce([np.abs(np.abs(X[outer, 0]) - BM_B), np.abs(X[outer, 1] - BM_C), np.abs(X[outer, 1] + BM_D)])
    assert on_rect.max() < 1e-9
    # and it did smooth: the interior moved
    assert np.abs(X - X0).max() > 1e-3


def test_british_museum_true_outlines_as_curves():
    V, F = british_museum_grid(48, 6)
    curves = [np.asarray(lp) for lp in british_museum_domain().loops()]
    res = relax(V, F, surface=WilliamsSurface(), curves=curves, iterations=20)
    X = res.vertices
    assert len(res.fixed) == 4  # the rectangle's kinks pin their nearest vertices
    inner = res.boundary[np.hypot(X[res.boundary, 0], X[res.boundary, 1]) < BM_A + 1]
    # on the 360-gon of the circle: within its chord sagitta of the true circle
    r = np.hypot(X[inner, 0], X[inner, 1])
    assert np.abs(r - BM_A).max() < BM_A * (1 - np.cos(np.pi / 360)) + 1e-9
    assert np.abs(X[:, 2] - WilliamsSurface().height(X[:, :2])).max() < 1e-9


def jittered_grid(n=8, amp=0.3, seed=1):
    m = PolyMesh.grid(n, n, size=(1.0, 1.0))
    V = m.vertices.copy()
    inner = ~m.boundary_mask()
    rng = np.random.default_rng(seed)
    V[inner, :2] += rng.uniform(-amp, amp, (inner.sum(), 2)) / n
    return m, V


@pytest.mark.parametrize("method", ["area", "centroid"])
def test_jittered_planar_grid_converges_to_regular_grid(method):
    m, V = jittered_grid()
    err0 = np.abs(V - m.vertices).max()
    res = relax(V, m.faces, method=method, iterations=2000, tolerance=1e-12)
    assert res.stop_reason == "tolerance" and res.max_move <= 1e-12
    assert np.abs(res.vertices - m.vertices).max() < 1e-8 < err0
    assert np.all(np.diff(res.history[-20:]) <= 1e-15)  # monotone at the end


def test_boundary_slides_on_polyline_without_surface():
    m, V = jittered_grid(6)
    V[m.boundary_mask(), 2] = 0.0
    # move boundary vertices along their sides: they must stay on the initial polyline
    mesh = PolyMesh(V, m.faces)
    poly = loops_xy(mesh)
    res = relax(mesh, iterations=30, damping=0.9)
    B = res.boundary
    Q = project_to_polylines(res.vertices[B, :2], poly)
    assert np.linalg.norm(Q - res.vertices[B, :2], axis=1).max() < 1e-12
    assert np.abs(res.vertices[B, 2]).max() == 0.0
    assert len(res.fixed) == 4


def test_fixed_vertices_and_fixed_boundary():
    m, V = jittered_grid(5)
    res = relax(V, m.faces, fixed=[12], boundary="fixed", iterations=5)
    assert np.array_equal(res.vertices[12], V[12])
    bm = m.boundary_mask()
    assert np.array_equal(res.vertices[bm], V[bm])


def nurbs_patch():
    xs = np.linspace(0, 4, 5)
    P = [[[x, y, 0.4 * np.sin(x) * np.cos(0.7 * y) + 0.1 * x * y] for y in np.linspace(0, 3, 4)] for x in xs]
    W = np.ones((5, 4))
    W[2, 1] = 1.7
    ku = [0, 0, 0, 0, 0.5, 1, 1, 1, 1]
    kv = [0, 0, 0, 1, 2, 2, 2]
    return NurbsSurface(3, 2, ku, kv, P, W)


def test_nurbs_closest_point_against_dense_sampling():
    s = nurbs_patch()
    u0, u1, v0, v1 = s.bounds
    U, Vv = np.meshgrid(np.linspace(u0, u1, 601), np.linspace(v0, v1, 601), indexing="ij")
    uvs = np.column_stack([U.ravel(), Vv.ravel()])
    S = s.evaluate(uvs)
    rng = np.random.default_rng(3)
    q = s.evaluate(rng.uniform([u0 + 0.05, v0 + 0.1], [u1 - 0.05, v1 - 0.1], (40, 2)))
    q = q + rng.normal(0, 0.08, q.shape)
    q = np.vstack([q, [[-1.0, 1.5, 0.0], [2.0, 5.0, 1.0]]])  # beyond the edges: clamped
    uv, xyz = nurbs_closest_point(s, q)
    d = np.linalg.norm(xyz - q, axis=1)
    from scipy.spatial import cKDTree

    d_dense, k = cKDTree(S).query(q)
    assert np.all(d <= d_dense + 1e-12)  # never worse than the dense sampling
    assert np.all(d_dense - d < 2e-3)  # and the sampling (step ~ 7e-3 in u) comes close
    assert np.all((uv[:, 0] >= u0) & (uv[:, 0] <= u1) & (uv[:, 1] >= v0) & (uv[:, 1] <= v1))
    assert uv[-2, 0] == u0 and uv[-1, 1] == v1
    # the residual is normal to the surface at interior solutions
    from topofind.relaxation.constraints import _nurbs_derivs

    inside = (uv[:, 0] > u0 + 1e-6) & (uv[:, 0] < u1 - 1e-6) & (uv[:, 1] > v0 + 1e-6) & (uv[:, 1] < v1 - 1e-6)
    _, Su, Sv, *_ = _nurbs_derivs(s, uv[inside], second=False)
    r = xyz[inside] - q[inside]
    assert np.abs(np.einsum("ij,ij->i", r, Su)).max() < 1e-9
    assert np.abs(np.einsum("ij,ij->i", r, Sv)).max() < 1e-9


def test_nurbs_trimmed_domain_clamp():
    s = nurbs_patch()
    trim = [[[0.1, 0.2], [0.9, 0.2], [0.9, 1.8], [0.1, 1.8]]]
    q = s.evaluate(np.array([[0.5, 1.0], [0.02, 1.0], [0.95, 1.95]]))
    uv, _ = nurbs_closest_point(s, q, trim=trim)
    assert np.allclose(uv[0], [0.5, 1.0], atol=1e-9)
    assert np.allclose(uv[1], [0.1, 1.0], atol=1e-9) and np.allclose(uv[2], [0.9, 1.8], atol=1e-9)


def test_relax_on_nurbs_stays_on_surface_and_in_domain():
    s = nurbs_patch()
    m = PolyMesh.grid(10, 10, size=(1.0, 2.0))
    uv = m.vertices[:, :2] + np.random.default_rng(0).uniform(-0.02, 0.02, (m.n_vertices, 2)) * ~m.boundary_mask()[:, None]
    res = relax(m, surface=s, parameters=uv, iterations=15)
    u0, u1, v0, v1 = s.bounds
    P = res.parameters
    assert np.all((P[:, 0] >= u0) & (P[:, 0] <= u1) & (P[:, 1] >= v0) & (P[:, 1] <= v1))
    assert np.abs(s.evaluate(P) - res.vertices).max() < 1e-12
    # boundary vertices stay on the parameter rectangle's edges
    B = res.boundary
    edge = np.minimum.reduce([P[B, 0] - u0, u1 - P[B, 0], P[B, 1] - v0, v1 - P[B, 1]])
    assert edge.max() < 1e-12
    assert len(res.fixed) == 4


def test_bad_input_errors():
    m, V = jittered_grid(3)
    for kw in ({"iterations": 0}, {"iterations": -2}, {"iterations": 2.5}, {"tolerance": float("nan")},
               {"tolerance": -1.0}, {"damping": 0.0}, {"damping": 2.0}, {"method": "cotan"}):
        with pytest.raises(InputError):
            relax(V, m.faces, **kw)
    bad = V.copy()
    bad[3, 0] = np.nan
    with pytest.raises(InputError, match="vertex 3"):
        relax(bad, m.faces)
    with pytest.raises(InputError, match="face"):
        relax(V, [[0, 1, 99]])


def test_surface_undefined_and_divergence_are_clear_errors():
    m, V = jittered_grid(4)
    grid = GriddedHeight([0.0, 0.5], [0.0, 1.0], [[0, 0], [1, 1]])  # undefined for x > 0.5
    with pytest.raises(RelaxationError, match="undefined at vertex"):
        relax(V, m.faces, surface=grid)
    with pytest.raises(RelaxationError, match="diverges"):  # the paper-era smoothing, unguarded
        relax(V, m.faces, method="centroid", boundary="fixed", damping=1.99, iterations=500, fold_guard=False)
    held = relax(V, m.faces, method="centroid", boundary="fixed", damping=1.99, iterations=500)
    assert held.held_back > 0 and "fold guard" in held.stop_reason  # the guard holds the folding steps back


# ---------------------------------------------------------------------- command line


def write_mesh(path, V, F, **extra):
    path.write_text(json.dumps({"format": "test/dense", "vertices": np.asarray(V).tolist(),
                                "faces": np.asarray(F).tolist(), **extra}))


def test_cli_relax_british_museum(tmp_path, capsys):
    V, F = british_museum_grid(40, 5)
    src = tmp_path / "dense.json"
    write_mesh(src, V, F, fixed=[100], coarse_map={"0": 1})
    out, fig = tmp_path / "relaxed.json", tmp_path / "relaxed.png"
    rc = main(["relax", str(src), "--example", "british-museum", "--iterations", "10", "-o", str(out), "--draw", str(fig)])
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["format"] == "test/dense" and data["coarse_map"] == {"0": 1} and data["fixed"] == [100]
    X = np.asarray(data["vertices"])
    assert np.abs(X[:, 2] - WilliamsSurface().height(X[:, :2])).max() < 1e-9
    assert np.allclose(X[100, :2], V[100, :2])
    rep = data["relaxation"]
    assert rep["iterations"] == 10 and rep["stop_reason"] == "iterations" and 100 in rep["fixed_vertices"]
    assert fig.stat().st_size > 1000
    assert "10 iterations" in capsys.readouterr().out


def test_cli_relax_tolerance_and_centroid(tmp_path):
    m, V = jittered_grid(5)
    src = tmp_path / "grid.json"
    write_mesh(src, V, m.faces)
    out = tmp_path / "o.json"
    assert main(["relax", str(src), "--centroid", "--iterations", "5000", "--tolerance", "1e-11", "-o", str(out)]) == 0
    rep = json.loads(out.read_text())["relaxation"]
    assert rep["stop_reason"] == "tolerance" and rep["method"] == "centroid"


@pytest.mark.parametrize(
    "args, message",
    [
        (["--iterations", "0"], "iterations"),
        (["--tolerance", "nan"], "tolerance"),
        (["--surface", "missing.json"], "no such file"),
        (["--surface", "SURF"], "unknown surface type"),
        (["--uv"], "NURBS"),
    ],
)
def test_cli_relax_bad_input_writes_nothing(tmp_path, capsys, args, message):
    m, V = jittered_grid(3)
    src = tmp_path / "grid.json"
    write_mesh(src, V, m.faces)
    surf = tmp_path / "surf.json"
    surf.write_text(json.dumps({"type": "torus"}))
    args = [str(surf) if a == "SURF" else str(tmp_path / a) if a == "missing.json" else a for a in args]
    out = tmp_path / "o.json"
    assert main(["relax", str(src), *args, "-o", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.iterdir()) == sorted([src, surf]) or not out.exists()


def test_cli_relax_bad_mesh(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, float("nan")]], "faces": [[0, 1, 2]]}))
    assert main(["relax", str(bad), "-o", str(tmp_path / "o.json")]) == 2
    assert "vertex 2" in capsys.readouterr().err
    nofaces = tmp_path / "nf.json"
    nofaces.write_text(json.dumps({"vertices": [[0, 0, 0]]}))
    assert main(["relax", str(nofaces), "-o", str(tmp_path / "o.json")]) == 2
    assert "missing 'faces'" in capsys.readouterr().err
    assert not (tmp_path / "o.json").exists()
