"""COMPAS mesh JSON: reading the 0.x, 1.x and 2.x forms, writing the 2.x form.

Read (keys normalised to int, docs/algorithms.md §10):

* compas 0.x/1.x bare form: top-level ``vertex`` {key: {x, y, z, ...}}, ``face`` {key: [keys as
  str or int]}, ``facedata``, ``edgedata`` (older: ``edge``), ``dva``/``dfa``/``dea``,
  ``attributes`` (``name``, ``face_pole`` {face: pole}, ...), ``max_int_key``/``max_int_fkey``
  (compas 1: ``max_vertex``/``max_face``);
* wrapped forms: compas 2 ``{"dtype": "compas.datastructures/Mesh", "data": {...}, "name": ...,
  "guid": ...}`` (defaults named ``default_vertex_attributes`` etc.), compas 1
  ``{"dtype": ..., "value": {...}}`` and compas 0.17 ``{"dtype": ..., "value": {"datatype": ...,
  "data": {...}}}``.

A triangle is a pseudo-quad only if ``attributes["face_pole"]`` names its pole; a 2018-style face
``[p, p, x, y]`` is the pseudo-quad ``(p, x, y)`` with pole ``p``. ``max_*`` counters become the
next keys (+1). Face and edge data are ignored; vertex attributes other than x, y, z are kept
(``feature`` marks a designer's point feature).

Write: the compas 2 form, which ``compas.json_load`` turns back into a
``compas.datastructures.Mesh`` with the same keys and cycles and ``attributes["face_pole"]``.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> doc = mesh_to_compas_dict(topology_0())
>>> doc["dtype"], sorted(doc["data"])[4:]
('compas.datastructures/Mesh', ['edgedata', 'face', 'facedata', 'max_face', 'max_vertex', 'vertex'])
>>> doc["data"]["vertex"]["5"], doc["data"]["max_vertex"]
({'x': 3.3, 'y': 3.3, 'z': 0.0}, 19)
>>> mesh_from_compas_dict(doc).state() == topology_0().state()
True
"""

from __future__ import annotations

import json
import os

from topofind.engine.attributes import FEATURE, NAME
from topofind.engine.mesh import QuadMesh
from topofind.errors import InputError

from .atomic import atomic_write
from .readers import (
    build_mesh,
    json_kind,
    load_json,
    parse_coordinate,
    parse_key,
    reading,
    split_repeated,
)
from .topofind_json import check_writable

__all__ = [
    "COMPAS_MESH_DTYPE",
    "mesh_to_compas_dict",
    "write_compas_json",
    "read_compas_json",
    "mesh_from_compas_dict",
]

COMPAS_MESH_DTYPE = "compas.datastructures/Mesh"


# ---------------------------------------------------------------------------------------- writing


def mesh_to_compas_dict(mesh: QuadMesh) -> dict:
    """The compas 2 JSON document of a mesh (what ``compas.json_dumps(mesh)`` would write).

    Poles go to ``data["attributes"]["face_pole"]`` (face key as a string -> pole vertex);
    ``mesh.attributes["name"]``, if any, becomes the top-level ``name``.
    """
    check_writable(mesh)
    attributes = {k: v for k, v in mesh.attributes.items() if k != NAME}
    attributes["face_pole"] = {str(f): mesh.face_pole[f] for f in sorted(mesh.face_pole)}
    vertex = {}
    for key in mesh.vertices():
        attr = mesh.vertex[key]
        x, y, z = (float(c) for c in attr["xyz"])
        entry = {"x": x, "y": y, "z": z}
        entry.update((name, value) for name, value in attr.items() if name != "xyz")
        vertex[str(key)] = entry
    doc = {
        "dtype": COMPAS_MESH_DTYPE,
        "data": {
            "attributes": attributes,
            "default_vertex_attributes": {"x": 0.0, "y": 0.0, "z": 0.0},
            "default_edge_attributes": {},
            "default_face_attributes": {},
            "vertex": vertex,
            "face": {str(f): list(mesh.face[f]) for f in mesh.faces()},
            "facedata": {str(f): {} for f in mesh.faces()},
            "edgedata": {},
            "max_vertex": mesh.next_vertex_key - 1,
            "max_face": mesh.next_face_key - 1,
        },
        "inheritance": [],
    }
    if NAME in mesh.attributes:
        doc["name"] = mesh.attributes[NAME]
    return doc


def write_compas_json(mesh: QuadMesh, path: str | os.PathLike) -> None:
    """Write a mesh as compas 2 JSON, atomically; ``compas.json_load(path)`` reads it back.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from topofind.engine.examples import topology_0
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "t0.json"
    >>> write_compas_json(topology_0(), path)
    >>> read_compas_json(path).number_of_faces()
    12
    """
    doc = mesh_to_compas_dict(mesh)
    with atomic_write(path) as fh:
        json.dump(doc, fh, indent=1, allow_nan=False)
        fh.write("\n")


# ---------------------------------------------------------------------------------------- reading


def read_compas_json(path: str | os.PathLike) -> QuadMesh:
    """Read a COMPAS mesh JSON file (0.x, 1.x or 2.x form); errors are `InputError`."""
    return mesh_from_compas_dict(load_json(path), source=str(path))


def mesh_from_compas_dict(data, source: str = "<dict>") -> QuadMesh:
    """Build a mesh from a parsed COMPAS mesh document (bare or ``dtype``-wrapped).

    Raises
    ------
    InputError
        On a wrong structure, a key that is not an integer, a bad coordinate, a triangle without
        a pole, a pole outside its face, an unknown vertex or a non-manifold edge.

    Examples
    --------
    >>> doc = {"vertex": {"0": {"x": 0, "y": 0}, "1": {"x": 1, "y": 0}, "2": {"x": 0, "y": 1}},
    ...        "face": {"7": ["0", "1", "2"]}}
    >>> try:
    ...     mesh_from_compas_dict(doc, "tri.json")
    ... except InputError as exc:
    ...     print(exc)
    tri.json: face 7 is a triangle but face_pole names no pole for it
    >>> doc["attributes"] = {"face_pole": {"7": "0"}}
    >>> mesh_from_compas_dict(doc, "tri.json").face_pole
    {7: 0}
    """
    with reading(source):
        body, name = _unwrap(data, source)
        return _from_body(body, name, source)


def _unwrap(data, src: str) -> tuple[dict, object]:
    """The mesh body inside any ``dtype``/``datatype`` wrappers, and the compas 2 top-level name."""
    name = None
    for _ in range(4):
        if not isinstance(data, dict):
            raise InputError(f"{src}: expected a COMPAS mesh object, got {json_kind(data)}")
        dtype = data.get("dtype", data.get("datatype"))
        if dtype is None:
            return data, name
        if not isinstance(dtype, str) or not dtype.rsplit("/", 1)[-1].endswith("Mesh"):
            raise InputError(f"{src}: dtype {dtype!r} is not a COMPAS mesh")
        if "name" in data and name is None:
            name = data["name"]
        inner = data.get("data", data.get("value"))
        if inner is None:
            raise InputError(f"{src}: COMPAS object of dtype {dtype!r} has no 'data' (or 'value')")
        data = inner
    raise InputError(f"{src}: COMPAS dtype wrappers nested too deeply")


def _from_body(body: dict, name, src: str) -> QuadMesh:
    def section(*names: str, required: bool = False) -> dict:
        for n in names:
            if n in body and body[n] is not None:
                value = body[n]
                if not isinstance(value, dict):
                    raise InputError(f"{src}: {n!r} must be an object, got {json_kind(value)}")
                return value
        if required:
            raise InputError(f"{src}: missing key {names[0]!r} (not a COMPAS mesh?)")
        return {}

    defaults = section("dva", "default_vertex_attributes")
    vertices = {}
    for skey, attr in section("vertex", required=True).items():
        key = parse_key(skey, src, "vertex key")
        if not isinstance(attr, dict):
            raise InputError(f"{src}: vertex[{skey!r}] must be an object of attributes, got {json_kind(attr)}")
        xyz = []
        for c in "xyz":
            value = attr.get(c, defaults.get(c, 0.0 if c == "z" else None))
            if value is None:
                raise InputError(f"{src}: vertex {key} has no {c!r} coordinate")
            xyz.append(parse_coordinate(value, src, f"vertex {key}: {c}"))
        extra = {n: v for n, v in attr.items() if n not in ("x", "y", "z")}
        if FEATURE in extra and not isinstance(extra[FEATURE], bool):
            raise InputError(f"{src}: vertex {key}: 'feature' must be true or false, got {extra['feature']!r}")
        vertices[key] = (tuple(xyz), extra)

    attributes = dict(section("attributes"))
    face_pole = attributes.pop("face_pole", None) or {}
    if not isinstance(face_pole, dict):
        raise InputError(f"{src}: attributes.face_pole must be an object face -> pole, got {json_kind(face_pole)}")
    poles = {
        parse_key(f, src, "face_pole: face key"): parse_key(p, src, f"face_pole[{f!r}]: pole")
        for f, p in face_pole.items()
    }

    faces = {}
    for skey, cycle in section("face", required=True).items():
        fkey = parse_key(skey, src, "face key")
        if not isinstance(cycle, list):
            raise InputError(f"{src}: face[{skey!r}] must be a list of vertex keys, got {json_kind(cycle)}")
        cycle, pole = split_repeated([parse_key(v, src, f"face {fkey}: vertex") for v in cycle])
        if pole is not None:
            if poles.setdefault(fkey, pole) != pole:
                raise InputError(
                    f"{src}: face {fkey} repeats vertex {pole} (a 2018 pseudo-quad) but face_pole "
                    f"names pole {poles[fkey]}"
                )
        faces[fkey] = cycle

    counters = []
    for names in (("max_vertex", "max_int_key"), ("max_face", "max_int_fkey")):
        value = next((body[n] for n in names if n in body and body[n] is not None), None)
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < -1):
            raise InputError(f"{src}: {names[0]!r} must be an integer >= -1, got {value!r}")
        counters.append(None if value is None else value + 1)

    if name is not None:
        attributes[NAME] = name
    return build_mesh(src, vertices, faces, poles, attributes, counters[0], counters[1])
