"""Mesh file formats: exact round trips, the COMPAS fixtures, real-compas interop, bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from topofind.engine.examples import topology_0
from topofind.engine.mesh import MeshError, QuadMesh
from topofind.errors import InputError
from topofind.formats import (
    mesh_from_dict,
    mesh_to_dict,
    read_compas_json,
    read_mesh,
    read_obj,
    write_compas_json,
    write_mesh,
    write_obj,
)
from topofind.formats import obj as obj_module
from topofind.formats.readers import load_json

DATA = Path(__file__).parents[1] / "data"

# Topology 0 with G' at the 4 corners, keyed as the authors' face_pole (docs/algorithms.md §10).
POLE_FACES = {
    0: [1, 2, 6, 5], 1: [4, 5, 13, 12], 2: [6, 7, 15, 14], 3: [13, 14, 18, 17],
    4: [3, 7, 6], 5: [3, 6, 2], 6: [0, 1, 5], 7: [0, 5, 4],
    8: [16, 12, 13], 9: [16, 13, 17], 10: [19, 18, 14], 11: [19, 14, 15],
    12: [5, 6, 9, 8], 13: [6, 14, 11, 9], 14: [14, 13, 10, 11], 15: [13, 5, 8, 10],
}  # fmt: skip
FACE_POLE = {4: 3, 5: 3, 6: 0, 7: 0, 8: 16, 9: 16, 10: 19, 11: 19}


def topology_0_poles() -> QuadMesh:
    t0 = topology_0()
    return QuadMesh.from_vertices_and_faces(
        {k: a["xyz"] for k, a in t0.vertex.items()}, POLE_FACES, poles=FACE_POLE
    )


def edited_mesh() -> QuadMesh:
    """A mesh with key gaps, bumped counters, a feature, attributes and awkward floats."""
    m = topology_0_poles()
    m.delete_face(15)
    m.add_face([13, 5, 8, 10], key=21)
    v = m.add_vertex((0.1 + 0.2, -1e-17, 1 / 3), key=40)
    m.delete_vertex(v)
    m.set_position(9, (6.000000000000001, 4.1, 0.0))
    m.vertex[0]["feature"] = True
    m.vertex[3]["label"] = "corner"
    m.attributes = {"name": "edited", "notes": [1, 2]}
    return m


def vef(m: QuadMesh) -> tuple[int, int, int]:
    return m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()


def expect_input_error(path, *fragments: str) -> str:
    with pytest.raises(InputError) as info:
        read_mesh(path)
    message = str(info.value)
    assert str(path) in message
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message, message
    return message


# ---------------------------------------------------------------------------------- round trips


def test_topofind_json_round_trip_is_exact(tmp_path):
    m = edited_mesh()
    write_mesh(m, tmp_path / "m.json")
    back = read_mesh(tmp_path / "m.json")
    assert back.state() == m.state()
    assert back.attributes == m.attributes
    assert (back.next_vertex_key, back.next_face_key) == (41, 22)
    assert back.vertex[9]["xyz"] == (6.000000000000001, 4.1, 0.0)
    assert mesh_from_dict(mesh_to_dict(m)).state() == m.state()


def test_topofind_json_layout(tmp_path):
    write_mesh(topology_0_poles(), tmp_path / "p.json")
    data = json.loads((tmp_path / "p.json").read_text())
    assert data["format"] == "topofind/coarse-mesh" and data["version"] == 1
    assert data["poles"] == {str(f): p for f, p in FACE_POLE.items()}
    assert data["faces"]["4"] == [3, 7, 6]
    assert data["vertices"]["5"] == {"xyz": [3.3, 3.3, 0.0]}
    assert (data["next_vertex_key"], data["next_face_key"]) == (20, 16)


def test_obj_round_trip(tmp_path):
    m = topology_0_poles()
    m.vertex[19]["feature"] = True
    write_mesh(m, tmp_path / "p.obj")
    text = (tmp_path / "p.obj").read_text()
    assert text.startswith("# topofind coarse mesh: 20 vertices, 36 edges, 16 faces")
    assert "f 4 8 7\n# topofind pole 5 4\n" in text  # face 4 (3 7 6), pole 3, 1-based
    back = read_obj(tmp_path / "p.obj")
    assert back.state() == m.state()  # keys 0..n-1 and faces 0..m-1: the compact order is the identity


def test_obj_compacts_keys(tmp_path):
    m = edited_mesh()
    write_obj(m, tmp_path / "e.obj")
    back = read_obj(tmp_path / "e.obj")
    assert vef(back) == vef(m) and len(back.face_pole) == len(m.face_pole) == 8
    assert sorted(back.face) == list(range(16))
    order = sorted(m.vertex)
    assert [back.vertex[i]["xyz"] for i in range(20)] == [m.vertex[k]["xyz"] for k in order]
    assert [k for k in back.vertex if back.vertex[k].get("feature")] == [order.index(0)]


def test_obj_2018_repeated_pole_and_negative_indices(tmp_path):
    path = tmp_path / "q.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nv 2 0 0\nf -4 -4 -1 -3 \n")
    m = read_obj(path)
    assert m.face == {0: [0, 1, 2, 3], 1: [1, 4, 2]} and m.face_pole == {1: 1}


def test_compas_json_round_trip_through_our_reader(tmp_path):
    m = edited_mesh()
    write_mesh(m, tmp_path / "c.json", fmt="compas")
    back = read_mesh(tmp_path / "c.json")
    assert back.state() == m.state()
    assert back.attributes == m.attributes


def test_write_mesh_dispatch(tmp_path):
    m = topology_0()
    with pytest.raises(InputError, match="extension"):
        write_mesh(m, tmp_path / "m.txt")
    with pytest.raises(InputError, match="unknown mesh format"):
        write_mesh(m, tmp_path / "m.json", fmt="ply")
    write_mesh(m, tmp_path / "m.txt", fmt="topofind")
    assert read_mesh(tmp_path / "m.txt").state() == m.state()  # JSON sniffed from the content
    m.add_vertex((9, 9, 0), key=30)
    m.insert_on_side(0, 0, 1, [30])
    with pytest.raises(MeshError, match="face 0 has 5 vertices"):
        write_mesh(m, tmp_path / "ngon.json")
    assert not (tmp_path / "ngon.json").exists()


# ---------------------------------------------------------------------------------- fixtures


def test_fixture_compas1_topology_0():
    raw = json.loads((DATA / "topology0_compas1.json").read_text())
    assert isinstance(raw["face"]["0"][0], str) and "max_int_key" in raw
    m = read_mesh(DATA / "topology0_compas1.json")
    assert vef(m) == (20, 32, 12) and m.euler() == 0
    assert m.state() == topology_0().state()
    assert m.face_pole == {} and not any(a.get("feature") for a in m.vertex.values())
    assert m.attributes == {"name": "topology_0"}


def test_fixture_compas1_topology_0_with_poles():
    m = read_compas_json(DATA / "topology0_poles_compas1.json")
    assert vef(m) == (20, 36, 16)
    assert m.face_pole == FACE_POLE
    assert m.poles() == [0, 3, 16, 19]
    assert all(m.valence(v) == 6 for v in (5, 6, 13, 14))
    assert sum(1 for f in m.face if m.face_kind(f) == "pseudo_quad") == 8
    assert m.state() == topology_0_poles().state()


def test_fixture_written_by_compas2():
    raw = json.loads((DATA / "topology0_compas2.json").read_text())
    assert raw["dtype"] == "compas.datastructures/Mesh" and "max_vertex" in raw["data"]
    m = read_mesh(DATA / "topology0_compas2.json")
    assert vef(m) == (20, 36, 16)
    assert m.face_pole == FACE_POLE
    assert sorted(k for k, a in m.vertex.items() if a.get("feature")) == [0, 3, 16, 19]
    assert m.attributes["name"] == "topology_0_poles"
    assert (m.next_vertex_key, m.next_face_key) == (20, 16)


def test_compas_older_wrappers_and_2018_pseudo_quads(tmp_path):
    body = json.loads((DATA / "topology0_compas1.json").read_text())
    body.pop("max_int_key"), body.pop("max_int_fkey")
    body.update(max_vertex=24, max_face=30, edge=body.pop("edgedata"))
    body["face"]["0"] = ["0", "0", "1", "5"]  # corner quad -> 2018-style pseudo-quad at 0
    body["face"]["12"] = ["0", "5", "4"]
    for i, doc in enumerate([
        {"dtype": "compas.datastructures/Mesh", "value": body},  # compas 1.x
        {"dtype": "compas.datastructures/Mesh",
         "value": {"compas": "0.17.3", "datatype": "compas.datastructures/Mesh", "data": body}},
        body,
    ]):  # fmt: skip
        if i == 2:
            body["attributes"]["face_pole"] = {"12": 0}
        path = tmp_path / f"w{i}.json"
        path.write_text(json.dumps(doc))
        if i < 2:
            expect_input_error(path, "face 12 is a triangle but face_pole names no pole for it")
            body["attributes"]["face_pole"] = {"12": "0"}
            path.write_text(json.dumps(doc))
        m = read_mesh(path)
        assert vef(m) == (20, 33, 13)
        assert m.face_pole == {0: 0, 12: 0} and m.face[0] == [0, 1, 5]
        assert (m.next_vertex_key, m.next_face_key) == (25, 31)
        del body["attributes"]["face_pole"]


# ---------------------------------------------------------------------------------- real compas


def test_compas_loads_what_we_write(tmp_path):
    compas = pytest.importorskip("compas")
    from compas.datastructures import Mesh

    m = topology_0_poles()
    m.vertex[16]["feature"] = True
    m.attributes["name"] = "poles"
    write_compas_json(m, tmp_path / "ours.json")
    cm = compas.json_load(str(tmp_path / "ours.json"))
    assert isinstance(cm, Mesh)
    assert {f: list(cm.face_vertices(f)) for f in cm.faces()} == m.face
    assert {int(f): p for f, p in cm.attributes["face_pole"].items()} == m.face_pole
    assert cm.name == "poles"
    for v in cm.vertices():
        assert tuple(cm.vertex_coordinates(v)) == m.vertex[v]["xyz"]
    assert cm.vertex_attribute(16, "feature") is True
    assert (cm.number_of_vertices(), cm.number_of_edges(), cm.number_of_faces()) == (20, 36, 16)


def test_we_read_what_compas_writes(tmp_path):
    compas = pytest.importorskip("compas")
    from compas.datastructures import Mesh

    t0 = topology_0()
    cm = Mesh()
    for k, attr in t0.vertex.items():
        x, y, z = attr["xyz"]
        cm.add_vertex(key=k, x=x, y=y, z=z)
    for f, cycle in POLE_FACES.items():
        cm.add_face(cycle, fkey=f)
    cm.attributes["face_pole"] = dict(FACE_POLE)
    compas.json_dump(cm, str(tmp_path / "theirs.json"))
    m = read_mesh(tmp_path / "theirs.json")
    assert m.state() == topology_0_poles().state()


# ---------------------------------------------------------------------------------- bad input


def test_missing_empty_binary_and_not_utf8(tmp_path):
    expect_input_error(tmp_path / "nope.json", "no such file")
    expect_input_error(tmp_path / "nope.obj", "no such file")
    expect_input_error(tmp_path, "is a directory")
    for name in ("empty.json", "empty.obj"):
        (tmp_path / name).write_text(" \n\t\n")
        expect_input_error(tmp_path / name, "file is empty")
    (tmp_path / "bin.json").write_bytes(bytes(range(256)) * 4)
    expect_input_error(tmp_path / "bin.json", "binary data")
    (tmp_path / "latin.obj").write_bytes("# caf\xe9\nv 0 0 0\n".encode("latin-1"))
    expect_input_error(tmp_path / "latin.obj", "not UTF-8", "offset 5")


def test_invalid_json_names_line_and_column(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{\n  "vertex": {\n    "0": {"x": 1,, "y": 2}\n')
    expect_input_error(path, f"{path}:3:18: invalid JSON")


def test_load_json_styles(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{\n  "a": 1,,\n}')
    with pytest.raises(InputError) as info:
        load_json(path)
    assert str(info.value) == f"{path}:2:10: invalid JSON: Expecting property name enclosed in double quotes"
    with pytest.raises(InputError) as info:
        load_json(path, style="plain")
    assert str(info.value) == f"{path}: not valid JSON: line 2 column 10: Expecting property name enclosed in double quotes"
    path.write_text("[" * 100_000)
    with pytest.raises(InputError, match="not valid JSON: nested too deeply"):
        load_json(path, style="plain")
    with pytest.raises(ValueError, match="style"):
        load_json(path, style="terse")
    path.write_text('{"version": ' + "9" * 5000 + "}")  # beyond int()'s digit limit: an input error
    with pytest.raises(InputError, match="a number has more than .* digits"):
        load_json(path)


def _json_readers():
    from topofind.analysis.model_io import read_frame_model
    from topofind.formats.polygons import read_polygon_json
    from topofind.geometry.domain import load_domain
    from topofind.geometry.surfaces import load_surface

    return [
        (load_domain, "domain file", "plain"),
        (load_surface, "surface file", "plain"),
        (read_frame_model, "frame model file", "plain"),
        (read_polygon_json, "mesh file", "located"),
    ]


@pytest.mark.parametrize("reader, what, style", _json_readers(), ids=lambda x: getattr(x, "__name__", None))
def test_every_json_reader_shares_the_file_checks(tmp_path, reader, what, style):
    def error(path) -> str:
        with pytest.raises(InputError) as info:
            reader(path)
        message = str(info.value)
        assert message.startswith(f"{path}:") and "\n" not in message
        return message

    assert error(tmp_path / "nope.json").endswith("nope.json: no such file")
    assert error(tmp_path).endswith(f": is a directory, not a {what}")
    (tmp_path / "empty.json").write_text(" \n")
    assert error(tmp_path / "empty.json").endswith(": file is empty")
    (tmp_path / "bin.json").write_bytes(bytes(range(256)))
    assert error(tmp_path / "bin.json").endswith(f": binary data, not a text {what}")
    (tmp_path / "latin.json").write_bytes('{"caf\xe9": 1}'.encode("latin-1"))
    assert "not UTF-8 text (byte 0xe9 at offset 5)" in error(tmp_path / "latin.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    expected = f"{bad}:1:2: invalid JSON" if style == "located" else f"{bad}: not valid JSON: line 1 column 2"
    assert error(bad).startswith(expected)


@pytest.mark.parametrize(
    "doc, fragment",
    [
        ([1, 2], "expected a JSON object"),
        ({"foo": 1}, "not a topofind or COMPAS mesh"),
        ({"format": "other/thing"}, "unknown format 'other/thing'"),
        ({"format": "topofind/coarse-mesh", "version": 2, "vertices": {}, "faces": {}}, "version 2 is newer"),
        ({"format": "topofind/coarse-mesh", "version": "1"}, "'version' must be an integer"),
        ({"format": "topofind/coarse-mesh", "version": 1, "faces": {}}, "missing key 'vertices'"),
        ({"format": "topofind/coarse-mesh", "version": 1, "vertices": [], "faces": {}}, "'vertices' must be an object"),
        ({"format": "topofind/coarse-mesh", "version": 1, "vertices": {"a": {"xyz": [0, 0]}}, "faces": {}}, "vertex key 'a'"),
        ({"format": "topofind/coarse-mesh", "version": 1, "vertices": {"0": {"xyz": "0 0"}}, "faces": {}}, "xyz must be a list"),
        ({"format": "topofind/coarse-mesh", "version": 1, "vertices": {"0": {"xyz": [0, True]}}, "faces": {}}, "must be a number"),
        ({"format": "topofind/coarse-mesh", "version": 1, "vertices": {"0": {"xyz": [0, 0], "feature": 1}}, "faces": {}}, "feature must be true or false"),
        ({"format": "topofind/coarse-mesh", "version": 1, "vertices": {}, "faces": {"0": [0, 1, 2, 3]}}, "face 0 names unknown vertex 0"),
        ({"dtype": "compas.geometry/Point", "data": {}}, "is not a COMPAS mesh"),
        ({"dtype": "compas.datastructures/Mesh"}, "has no 'data'"),
        ({"vertex": {"0": {"x": 0}}, "face": {}}, "vertex 0 has no 'y' coordinate"),
        ({"vertex": {"0": {"x": 0, "y": "1"}}, "face": {}}, "vertex 0: y must be a number"),
        ({"vertex": [], "face": {}}, "'vertex' must be an object"),
        ({"vertex": {}, "face": {"0": "0 1 2"}}, "face['0'] must be a list"),
        ({"vertex": {}, "face": {"0": [0, 1, 2, 3]}}, "face 0 names unknown vertex 0"),
        ({"vertex": {}, "face": {}, "max_vertex": "3"}, "'max_vertex' must be an integer"),
        ({"vertex": {}, "face": {}, "attributes": {"face_pole": [1]}}, "face_pole must be an object"),
        ({"vertex": {}, "face": {}, "attributes": {"face_pole": {"3": 0}}}, "face_pole names face 3"),
    ],
)
def test_wrong_structure(tmp_path, doc, fragment):
    path = tmp_path / "wrong.json"
    path.write_text(json.dumps(doc))
    expect_input_error(path, fragment)


def _square_doc(**changes) -> dict:
    vertex = {str(k): {"x": x, "y": y, "z": 0} for k, (x, y) in enumerate([(0, 0), (1, 0), (1, 1), (0, 1), (2, 0), (2, 1)])}
    doc = {"vertex": vertex, "face": {"0": [0, 1, 2, 3], "1": [1, 4, 5, 2]}, "attributes": {}}
    doc.update(changes)
    return doc


@pytest.mark.parametrize(
    "changes, fragment",
    [
        ({"face": {"0": [0, 1, 2, 3], "7": [1, 4, 2]}}, "face 7 is a triangle but face_pole names no pole for it"),
        ({"face": {"0": [0, 1, 2, 3], "7": [1, 4, 2]}, "attributes": {"face_pole": {"7": 0}}}, "face 7: pole 0 is not a vertex of the face [1, 4, 2]"),
        ({"face": {"0": [0, 1, 2, 3], "1": [0, 1, 4, 5]}}, "non-manifold edge 0-1: faces 0 and 1"),
        ({"face": {"0": [0, 1, 2, 3], "1": [1, 4, 5, 2, 3]}}, "face 1 has 5 vertices"),
        ({"face": {"0": [0, 1, 0, 3]}}, "face 0 repeats a vertex"),
        ({"face": {"0": [0, 1, 2, 3]}, "attributes": {"face_pole": {"0": 0}}}, "face 0 has pole 0 but 4 vertices"),
        ({"face": {"0": [0, 0, 1, 2]}, "attributes": {"face_pole": {"0": 1}}}, "face 0 repeats vertex 0"),
        ({"face": {"0": [0, 1, 2, 99]}}, "face 0 names unknown vertex 99"),
    ],
)
def test_bad_faces_compas(tmp_path, changes, fragment):
    path = tmp_path / "faces.json"
    path.write_text(json.dumps(_square_doc(**changes)))
    expect_input_error(path, fragment)


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999"])
def test_non_finite_coordinates_json(tmp_path, literal):
    path = tmp_path / "nan.json"
    path.write_text(json.dumps(_square_doc()).replace('"x": 2', f'"x": {literal}', 1))
    expect_input_error(path, "vertex 4: x is", "must be finite")
    doc = mesh_to_dict(topology_0())
    text = json.dumps(doc).replace("[3.3, 3.3, 0.0]", f"[3.3, {literal}, 0.0]", 1)
    path.write_text(text)
    expect_input_error(path, "vertices['5'].xyz[1]", "must be finite")


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", ":4: face 1 is a triangle but no '# topofind pole 1 <vertex>'"),
        ("v 0 0 0\nv 1 0 nan\n", ":2: z coordinate is nan"),
        ("v 0 0 0\nv 1 0 inf\n", ":2: z coordinate is inf"),
        ("v 0 0 0\nv 1 zero 0\n", ":2: y coordinate 'zero' is not a number"),
        ("v 0 0\n", ":1: a 'v' line needs 3 coordinates"),
        ("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3 9\n", ":4: vertex index 9 is out of range"),
        ("v 0 0 0\nv 1 0 0\nf 1 x 2 2\n", ":3: vertex index 'x' is not an integer"),
        ("v 0 0 0\nf 1 1\n", ":2: a face needs at least 3 vertices"),
        ("v 0 0 0\nbogus 1 2\n", ":2: unknown OBJ statement 'bogus'"),
        ("v 0 0 0\n# topofind pole x\n", ":2: malformed comment"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# topofind pole 2 1\n", ":5: pole comment names face 2"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# topofind pole 1 9\n", ":5: pole comment names vertex 9"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 0\nf 1 2 3\n# topofind pole 1 4\n", ":5: face 1: pole 4 is not a vertex"),
        ("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 1 2 6 5\n", ":8: non-manifold edge 1-2: faces 1 and 2"),
        ("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4 4 1\n", ":5: face 1 repeats a vertex"),
        ("v 0 0 0\n# topofind feature 3\n", ":2: feature comment names vertex 3"),
    ],
)
def test_bad_obj(tmp_path, text, fragment):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    expect_input_error(path, fragment)


# ---------------------------------------------------------------------------------- fuzzing

_json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-3, 30) | st.floats(allow_nan=True) | st.text(max_size=4),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=3), inner, max_size=4),
    max_leaves=8,
)


def _paths(value, prefix=()):
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _paths(v, prefix + (i,))


_DOCS = [
    mesh_to_dict(topology_0_poles()),
    json.loads((DATA / "topology0_poles_compas1.json").read_text()),
    json.loads((DATA / "topology0_compas2.json").read_text()),
]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(which=st.integers(0, len(_DOCS) - 1), pick=st.integers(0, 10**6), value=_json_values)
def test_fuzzed_json_only_ever_raises_input_error(tmp_path, which, pick, value):
    doc = json.loads(json.dumps(_DOCS[which]))
    paths = [p for p in _paths(doc) if p]
    path = paths[pick % len(paths)]
    target = doc
    for step in path[:-1]:
        target = target[step]
    target[path[-1]] = value
    file = tmp_path / "fuzz.json"
    file.write_text(json.dumps(doc))
    try:
        read_mesh(file)
    except InputError as exc:
        assert str(file) in str(exc) and "\n" not in str(exc)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(lines=st.lists(st.sampled_from(["v", "f", "#", "# topofind pole", "# topofind feature", "vt"])
                      .flatmap(lambda w: st.tuples(st.just(w), st.lists(st.sampled_from(["1", "2", "-1", "0", "3/1", "nan", "x", "1e400"]), max_size=5))),
                      max_size=12))
def test_fuzzed_obj_only_ever_raises_input_error(tmp_path, lines):
    file = tmp_path / "fuzz.obj"
    file.write_text("\n".join(" ".join([w, *args]) for w, args in lines) + "\n")
    try:
        m = read_obj(file)
    except InputError as exc:
        assert str(file) in str(exc) and "\n" not in str(exc)
    else:
        assert all(math.isfinite(c) for a in m.vertex.values() for c in a["xyz"])


# ---------------------------------------------------------------------------------- atomic writes


class _Unserialisable:
    pass


def _assert_untouched(path: Path, before: str) -> None:
    assert path.read_text() == before
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # no temporary file left


@pytest.mark.parametrize("fmt", ["topofind", "compas"])
def test_failed_json_write_leaves_existing_file(tmp_path, fmt):
    path = tmp_path / "out.json"
    write_mesh(topology_0(), path)
    before = path.read_text()
    m = topology_0_poles()
    m.vertex[19]["weight"] = _Unserialisable()  # the last vertex: fails after lines were written
    with pytest.raises(TypeError):
        write_mesh(m, path, fmt=fmt)
    _assert_untouched(path, before)


def test_failed_obj_write_leaves_existing_file(tmp_path, monkeypatch):
    path = tmp_path / "out.obj"
    write_mesh(topology_0(), path)
    before = path.read_text()
    calls = []

    def flaky(x):
        calls.append(x)
        if len(calls) > 10:
            raise OSError("disk full")
        return repr(float(x))

    monkeypatch.setattr(obj_module, "_format_float", flaky)
    with pytest.raises(OSError, match="disk full"):
        write_mesh(topology_0_poles(), path)
    _assert_untouched(path, before)


@pytest.mark.parametrize(
    "module",
    ["topofind.formats", "topofind.formats.readers", "topofind.formats.polygons", "topofind.formats.obj",
     "topofind.formats.topofind_json", "topofind.formats.compas_json"],
)
def test_docstring_examples(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


def test_polygon_obj_leaves_out_empty_groups(tmp_path):
    import numpy as np

    from topofind.formats.polygons import write_polygon_obj

    path = tmp_path / "p.obj"
    V = [[0, 0, 0], [1, 0, 0], [0, 0.1, 0]]
    write_polygon_obj(path, "t", V, [("quads", np.zeros((0, 4), int)), ("tri", [[0, 1, 2]]), (None, [])])
    assert path.read_text() == "# t: 3 vertices, 1 faces\nv 0 0 0\nv 1 0 0\nv 0 0.10000000000000001 0\ng tri\nf 1 2 3\n"


def test_shared_attributes_are_the_start_s_own_values():
    """Only the start's own objects are shared: a value a rule replaced is the result's own."""
    from topofind.formats.enumeration import SharedAttributes

    start = {"edge_polylines": {"0-1": [[0.0, 0.0], [0.5, 0.1]]}, "name": "bm", "fixes": [1, 2], "gone": None}
    shared = SharedAttributes(start)
    attributes = {"history": "G@(0,1)", **start, "name": "".join(["b", "m"])}  # equal, another object
    assert shared.names(attributes) == ["edge_polylines", "fixes", "gone"]
    assert shared.strip(attributes) == ["edge_polylines", "fixes", "gone"]
    assert attributes == {"history": "G@(0,1)", "name": "bm"}


def test_a_file_reads_the_attributes_it_keeps_beside_it(tmp_path):
    from topofind.engine.examples import grid
    from topofind.formats import read_mesh

    start = grid(1, 1)
    start.attributes["edge_polylines"] = {"0-1": [[0.0, 0.0], [1.0, 0.5]]}
    write_mesh(start, tmp_path / "start.json")
    result = grid(1, 1)
    result.attributes["history"] = "G@(0,1)"
    data = mesh_to_dict(result) | {"attributes_from": {"file": "start.json", "names": ["edge_polylines"]}}
    (tmp_path / "r.json").write_text(json.dumps(data))
    mesh = read_mesh(tmp_path / "r.json")
    assert mesh.attributes == {"edge_polylines": {"0-1": [[0.0, 0.0], [1.0, 0.5]]}, "history": "G@(0,1)"}
    (tmp_path / "alone").mkdir()
    (tmp_path / "alone" / "r.json").write_text(json.dumps(data))
    with pytest.raises(InputError, match=r"r.json: its attributes edge_polylines are kept in start.json beside it, which is missing"):
        read_mesh(tmp_path / "alone" / "r.json")
    data["attributes_from"]["names"] = ["edge_polylines", "name"]
    (tmp_path / "r.json").write_text(json.dumps(data))
    with pytest.raises(InputError, match="lacks the attributes name"):
        read_mesh(tmp_path / "r.json")
    (tmp_path / "list.json").write_text("[]")
    data["attributes_from"] = {"file": "list.json", "names": ["edge_polylines"]}
    (tmp_path / "r.json").write_text(json.dumps(data))
    with pytest.raises(InputError, match="lacks the attributes edge_polylines"):
        read_mesh(tmp_path / "r.json")
    data["attributes_from"] = {"file": "../start.json", "names": ["edge_polylines"]}
    (tmp_path / "alone" / "r.json").write_text(json.dumps(data))
    with pytest.raises(InputError, match="a file name beside it"):
        read_mesh(tmp_path / "alone" / "r.json")


def test_a_polygon_mesh_with_an_infinite_number_in_a_kept_key_is_refused():
    """The kept keys are written again with the output: 1e400 (found by the CLI fuzz test) is refused on reading."""
    from topofind.formats.polygons import polymesh_from_dict

    data = {"vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0]], "faces": [[0, 1, 2]], "maps": {"a": [1.0, float("inf")]}}
    with pytest.raises(InputError, match=r"x.json: 'maps'.a\[1\] is not a finite number"):
        polymesh_from_dict(data, "x.json")
    data["maps"] = {"a": [1.0, 2.5]}
    assert polymesh_from_dict(data, "x.json").extra["maps"] == {"a": [1.0, 2.5]}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_mesh_json_is_json_dumps_of_the_document_with_the_vertex_texts_kept_between_meshes(data):
    """`mesh_json` writes each vertex once and gives its text back to the meshes that share its
    values (copies): the text is `json.dumps(mesh_to_dict(...))` all the same, when vertices move
    (to -0.0 too), gain attributes, or are other vertices under the same key in another mesh."""
    from topofind.engine.library import builtin_library
    from topofind.formats.topofind_json import mesh_json

    from strategies import edited_meshes

    texts: dict = {}
    library = builtin_library()
    for _ in range(data.draw(st.integers(1, 4))):
        mesh = data.draw(edited_meshes(library, max_steps=2))
        for copy in range(data.draw(st.integers(1, 3))):
            other = mesh.copy()
            keys = sorted(other.vertex)
            for key in data.draw(st.lists(st.sampled_from(keys), max_size=3)):
                change = data.draw(st.sampled_from(["move", "negative zero", "attribute", "feature"]))
                attr = other.vertex[key]
                if change == "move":
                    attr["xyz"] = (attr["xyz"][0] + 0.5, attr["xyz"][1], attr["xyz"][2])
                elif change == "negative zero":
                    attr["xyz"] = (-0.0, attr["xyz"][1], -0.0)
                elif change == "attribute":
                    attr["surface_xyz"] = [1.0, 2.0, data.draw(st.floats(allow_nan=False))]
                else:
                    attr["feature"] = True
            attributes = data.draw(st.sampled_from([None, {}, {"history": "G@(0,1)", "n": 1.5}]))
            more = data.draw(st.sampled_from([None, {"attributes_from": {"file": "start.json", "names": ["a"]}}]))
            expected = mesh_to_dict(other)
            if attributes is not None:
                expected["attributes"] = attributes
            assert mesh_json(other, attributes, more, texts) == json.dumps({**expected, **(more or {})})
