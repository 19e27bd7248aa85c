"""Scenes: what the viewer shows of a coarse mesh, a dense mesh and a pattern."""

from topofind.dense import densify
from topofind.engine.examples import grid, topology_0
from topofind.engine.library import builtin_library
from topofind.engine.strips import collect_strips
from topofind.patterns.operators import dual
from topofind.viewer.build import build_view
from topofind.viewer.scene import coarse_scene, dense_scene, pattern_scene, rule_sites


def test_every_half_edge_in_a_face_has_its_faces_and_its_strip():
    mesh = topology_0()
    s = coarse_scene(mesh)
    assert len(s["halfedges"]) == 2 * mesh.number_of_edges() - sum(
        1 for u, v in mesh.edges() if mesh.is_boundary_edge(u, v))
    strips = collect_strips(mesh)
    for u, v, f, twin, strip in s["halfedges"]:
        assert mesh.halfedge[u][v] == f and mesh.halfedge[v][u] == twin
        assert frozenset((u, v)) in strips[strip].edges


def test_rule_sites_are_the_matches_of_the_library():
    mesh, library = topology_0(), builtin_library()
    sites = rule_sites(mesh, library)
    assert set(sites) == set(library)
    for name, rule in library.items():
        assert sites[name]["sites"] == sorted([list(m.site) for m in rule.matches(mesh)])
    assert sites["J"]["edge"] and not sites["G"]["edge"]
    assert all(u < v for u, v in sites["J"]["sites"])


def test_a_surface_lifts_the_3d_view_and_keeps_the_plan_keys():
    class Dome:
        def evaluate(self, xy):
            import numpy as np

            xy = np.asarray(xy, float)
            return np.column_stack([xy, 1.0 + xy[:, 0]])

    s = coarse_scene(grid(2, 1), surface=Dome())
    assert [p[2] for p in s["xyz"]] == [1.0 + p[0] for p in s["xyz"]]


def test_dense_and_pattern_scenes_index_their_vertices():
    d = densify(topology_0(), density=2)
    s = dense_scene(d)
    assert len(s["xyz"]) == d.number_of_vertices() and len(s["faces"]) == d.number_of_faces()
    assert s["singular"] == d.singular_vertices().tolist()
    p = dual(d)
    ps = pattern_scene(p)
    assert ps["kind"] == "pattern" and len(ps["faces"]) == p.number_of_faces()
    assert max(max(f) for f in ps["faces"]) < len(ps["xyz"])


def test_a_sequence_marks_exactly_the_new_vertices():
    mesh = topology_0()
    view = build_view(mesh, builtin_library(), sequence="[K@(9,8)+K@(10,11)]-J@(8,10)")
    result = view.scenes[1]
    assert set(result["new"]) == set(result["keys"]) - set(mesh.vertices())
    assert result["new"] and not view.refused
    assert mesh.number_of_faces() == 12  # the input is left as it was
