"""topofind.polygons: one edge count, one boundary walk and one area for every face layout."""

from __future__ import annotations

import json

import numpy as np
import pytest

from topofind.errors import InputError
from topofind.formats.polygons import index_list, polymesh_from_dict, read_polygon_json, write_polygon_json
from topofind.polygons import (
    Connectivity,
    FaceList,
    PolyMesh,
    boundary_loops,
    face_areas,
    group_faces,
    half_edges,
    pad_faces,
    unique_edges,
    vector_areas,
    vertex_areas,
)

# a quad, a triangle and a pentagon sharing edges (counter-clockwise), 8 vertices
V = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0.5], [0, 2, 0], [3, 1, 0], [2, 4, 0], [0, 4, 0], [-1, 3, 0]], float)
FACES = [[0, 1, 2, 3], [1, 4, 2], [3, 2, 5, 6, 7]]


def layouts():
    return {
        "lists": FACES,
        "facelist": FaceList.from_lists(FACES),
        "padded": pad_faces(FACES),
        "groups": group_faces(FACES),
        "polymesh": PolyMesh(V, FACES).faces,
    }


@pytest.mark.parametrize("name", ["lists", "facelist", "padded", "groups", "polymesh"])
def test_unique_edges_agree_on_every_layout(name):
    edges, count = unique_edges(layouts()[name])
    assert edges.tolist() == [[0, 1], [0, 3], [1, 2], [1, 4], [2, 3], [2, 4], [2, 5], [3, 7], [5, 6], [6, 7]]
    assert count.tolist() == [1, 1, 2, 1, 2, 1, 1, 1, 1, 1]


def test_inverse_names_the_edge_of_every_side():
    edges, _, inv = unique_edges(FACES, return_inverse=True)
    u, v = half_edges(FACES)
    assert (np.sort(np.column_stack([u, v]), axis=1) == edges[inv]).all()
    # the same edges and twins as the half-edge connectivity
    c = Connectivity(len(V), FaceList.from_lists(FACES))
    assert sorted(map(sorted, c.edges.tolist())) == edges.tolist()
    assert ((c.twin >= 0) == (np.bincount(inv)[inv] == 2)).all()


def test_polymesh_edges_and_boundary_come_from_the_shared_functions():
    m = PolyMesh(V, FACES)
    e, count = unique_edges(FACES)
    assert (m.edges == e).all() and (m.edge_face_count == count).all()
    [loop] = m.boundary_loops()
    assert loop.tolist() == [0, 1, 4, 2, 5, 6, 7, 3]
    assert [lp.tolist() for lp in boundary_loops(m.boundary_edges(), m.n_vertices)] == [loop.tolist()]


def test_boundary_loops_of_a_pinched_boundary_are_refused():
    with pytest.raises(InputError, match="vertex 0 is on more than two boundary edges"):
        boundary_loops(np.array([[0, 1], [1, 2], [2, 0], [0, 3], [3, 4], [4, 0]]), 5)


def test_face_areas_are_the_same_for_a_polymesh_and_a_list():
    m = PolyMesh(V, FACES)
    a = face_areas(V, m)
    assert a == pytest.approx(face_areas(V, FACES), rel=1e-15)
    assert a[1] == pytest.approx(np.linalg.norm(np.cross(V[4] - V[1], V[2] - V[1])) / 2)
    assert vector_areas(V, FACES)[:, 2] == pytest.approx([4.0, 1.0, 4.0 + 1.0])  # plan areas: square + triangle
    assert vertex_areas(V, FACES) == pytest.approx(vertex_areas(V, m))
    assert vertex_areas(V, m).sum() == pytest.approx(a.sum())


def test_polygon_json_round_trip_keeps_other_keys(tmp_path):
    path = tmp_path / "m.json"
    m = PolyMesh(V, FACES, {"format": "x", "fixed": [0, 3]})
    write_polygon_json(m.to_dict(), path)
    text = path.read_text()
    assert "\n" not in text.strip() and json.loads(text)["fixed"] == [0, 3]
    back = read_polygon_json(path)
    assert back.face_list() == FACES and np.allclose(back.vertices, V) and back.extra["format"] == "x"
    assert index_list(back, "fixed").tolist() == [0, 3] and index_list(back, "absent").tolist() == []


def test_polygon_json_errors_name_the_file():
    with pytest.raises(InputError, match=r"^m.json: face 1 names a vertex outside 0..2"):
        polymesh_from_dict({"vertices": [[0, 0], [1, 0], [0, 1]], "faces": [[0, 1, 2], [0, 1, 5]]}, "m.json")
