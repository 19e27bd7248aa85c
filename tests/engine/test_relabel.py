"""Renumbering a decomposed topology 0 onto the built-in one keeps its geometry attached to the
right edges: every curved edge polyline still runs between its own two vertices."""

import numpy as np

from topofind.dense.densify import densify
from topofind.engine.examples import topology_0
from topofind.engine.relabel import relabel_like
from topofind.examples.british_museum import british_museum_domain, british_museum_surface
from topofind.geometry.decomposition import decompose


def _decomposed():
    return decompose(british_museum_domain(), surface=british_museum_surface()).mesh


def test_edge_polylines_follow_the_renumbering():
    mesh = relabel_like(_decomposed(), topology_0())
    for name, position in (("edge_polylines", "xyz"), ("edge_polylines_3d", "surface_xyz")):
        polylines = mesh.attributes[name]
        assert len(polylines) == mesh.number_of_edges()
        for key, points in polylines.items():
            u, v = (int(s) for s in key.split("-"))
            points = np.asarray(points, float)
            a, b = np.asarray(mesh.vertex[u][position], float), np.asarray(mesh.vertex[v][position], float)
            assert np.allclose(points[0, : len(a)], a[: points.shape[1]]) and np.allclose(points[-1, : len(b)], b[: points.shape[1]]), key


def test_renumbering_does_not_change_the_dense_mesh():
    original = _decomposed()
    renumbered = relabel_like(original, topology_0())
    a = densify(original, 1.5, curved=True)
    b = densify(renumbered, 1.5, curved=True)
    assert a.number_of_vertices() == b.number_of_vertices()
    assert np.allclose(np.sort(a.vertices, axis=0), np.sort(b.vertices, axis=0))


def test_a_stale_polyline_gives_way_to_the_straight_edge():
    mesh = _decomposed()
    key = next(iter(mesh.attributes["edge_polylines_3d"]))
    u, v = (int(s) for s in key.split("-"))
    moved = mesh.copy()
    moved.vertex[u]["surface_xyz"] = list(np.asarray(moved.vertex[u]["surface_xyz"]) + [0.5, 0.0, 0.0])
    dense = densify(moved, 1.5, curved=True)
    chain = dense.coarse_edge_map[(u, v)]
    p = dense.vertices[chain]
    # the interior points now lie on the straight segment between the two ends
    d = p[-1] - p[0]
    off = np.cross(p - p[0], d) / np.linalg.norm(d)
    assert np.abs(off).max() < 1e-9


def test_the_renumbering_keeps_the_plan_and_does_not_depend_on_hashing():
    """Topology 0 maps onto itself by a half turn too: the renumbering must keep corner 0 at the
    south-west of the court in every process, whatever PYTHONHASHSEED is."""
    import json
    import os
    import subprocess
    import sys

    script = (
        "from topofind.engine.examples import topology_0\n"
        "from topofind.engine.relabel import relabel_like\n"
        "from topofind.geometry.decomposition import decompose\n"
        "from topofind.examples.british_museum import british_museum_domain, british_museum_surface\n"
        "m = relabel_like(decompose(british_museum_domain(), surface=british_museum_surface()).mesh, topology_0())\n"
        "print([round(c, 3) for c in m.xyz(0)[:2]])\n"
    )
    outputs = set()
    for seed in ("0", "1", "2", "3"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
        outputs.add(out.stdout.strip())
    assert len(outputs) == 1
    x, y = json.loads(outputs.pop())
    assert x < 0 and y < 0  # vertex 0 is the south-west corner, as in the built-in topology 0
