"""The topofind JSON format (``topofind/coarse-mesh``, version 1): an exact image of a `QuadMesh`.

Layout (see docs/formats.md)::

    {"format": "topofind/coarse-mesh", "version": 1,
     "vertices": {"<key>": {"xyz": [x, y, z], "feature": true, ...}},
     "faces": {"<key>": [v, ...]},
     "poles": {"<face key>": <pole vertex>},
     "next_vertex_key": int, "next_face_key": int,
     "attributes": {...},
     "attributes_from": {"file": "start.json", "names": [...]}}   (optional)

``attributes_from`` names attributes kept in another topofind JSON file beside this one (an
enumeration's results keep the start's curved edges once, in ``DIR/start.json``); reading the
file merges them in, before its own.

Keys, key counters, positions (floats written with ``repr``, so bit for bit), poles, features and
JSON-valued vertex and mesh attributes survive a round trip.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> m = topology_0()
>>> data = mesh_to_dict(m)
>>> data["format"], data["version"], data["faces"]["0"], data["vertices"]["5"]
('topofind/coarse-mesh', 1, [0, 1, 5, 4], {'xyz': [3.3, 3.3, 0.0]})
>>> mesh_from_dict(data).state() == m.state()
True
"""

from __future__ import annotations

import json
import operator
import os
from pathlib import Path

from topofind.engine.attributes import FEATURE
from topofind.engine.mesh import MeshError, QuadMesh
from topofind.errors import InputError

from .atomic import atomic_write
from .readers import (
    build_mesh,
    face_problem,
    json_kind,
    load_json,
    parse_coordinate,
    parse_key,
    reading,
)

__all__ = ["FORMAT", "VERSION", "mesh_to_dict", "mesh_json", "mesh_from_dict", "write_mesh_json", "read_mesh_json"]

FORMAT = "topofind/coarse-mesh"
VERSION = 1


def check_writable(mesh: QuadMesh) -> None:
    """Refuse (`MeshError`) a mesh with a face that no reader would accept back.

    A coarse mesh file holds quads and pseudo-quads only; an n-gon or a face with hanging
    vertices exists only inside a rewrite.
    """
    for fkey in mesh.faces():
        problem = face_problem(fkey, mesh.face[fkey], mesh.face_pole.get(fkey))
        if problem:
            raise MeshError(f"cannot write the mesh: {problem}")


def mesh_to_dict(mesh: QuadMesh) -> dict:
    """The topofind JSON document of a mesh, as plain Python data (keys as strings, sorted).

    Raises
    ------
    MeshError
        If a face is neither a quad nor a pseudo-quad.
    """
    check_writable(mesh)
    return {
        "format": FORMAT,
        "version": VERSION,
        "vertices": {str(key): _vertex_entry(mesh.vertex[key]) for key in mesh.vertices()},
        "faces": {str(f): list(mesh.face[f]) for f in mesh.faces()},
        "poles": {str(f): mesh.face_pole[f] for f in sorted(mesh.face_pole)},
        "next_vertex_key": mesh.next_vertex_key,
        "next_face_key": mesh.next_face_key,
        "attributes": dict(mesh.attributes),
    }


def _vertex_entry(attr: dict) -> dict:
    entry = {"xyz": [float(c) for c in attr["xyz"]]}
    entry.update((name, value) for name, value in attr.items() if name != "xyz")
    return entry


def mesh_json(mesh: QuadMesh, attributes: dict | None = None, more: dict | None = None,
              vertex_texts: dict | None = None) -> str:
    """``json.dumps`` of `mesh_to_dict` (with ``attributes`` instead of the mesh's, and the items
    of ``more`` after them), the same text, written faster for meshes that share vertices.

    Writing a float costs a microsecond (its shortest ``repr``), and a vertex holds three to six:
    the vertices are most of the text and of the time. An enumeration writes thousands of
    results that keep most of their parent's vertices, and a copy of a mesh shares its vertices'
    attribute values (`QuadMesh.copy` copies each vertex's dict, not the values in it; nothing
    changes a value in place, or a copy would change with it). So ``vertex_texts``, a dict kept
    between calls, holds each vertex key's text with the values it was written from, and a
    vertex whose values are those same objects gets that text back.

    Examples
    --------
    >>> from topofind.engine.examples import topology_0
    >>> m, texts = topology_0(), {}
    >>> mesh_json(m, vertex_texts=texts) == json.dumps(mesh_to_dict(m)), len(texts)
    (True, 20)
    >>> c = m.copy()  # shares 19 vertices' values with m; not vertex 5's, moved
    >>> c.vertex[5]["xyz"] = (3.3, 3.4, 0.0)
    >>> more = {"attributes_from": {"file": "start.json", "names": []}}
    >>> mesh_json(c, {}, more, texts) == json.dumps(mesh_to_dict(c) | {"attributes": {}} | more)
    True
    """
    check_writable(mesh)
    dumps = json.dumps
    texts = vertex_texts if vertex_texts is not None else {}
    vertices = []
    for key in mesh.vertices():
        attr = mesh.vertex[key]
        cached = texts.get(key)
        values = tuple(attr.values())
        if cached is None or cached[0] != tuple(attr) or not all(map(operator.is_, cached[1], values)):
            cached = texts[key] = (tuple(attr), values, dumps(_vertex_entry(attr)))
        vertices.append(f'"{key}": {cached[2]}')
    data = {"format": FORMAT, "version": VERSION, "vertices": None,
            "faces": {str(f): list(mesh.face[f]) for f in mesh.faces()},
            "poles": {str(f): mesh.face_pole[f] for f in sorted(mesh.face_pole)},
            "next_vertex_key": mesh.next_vertex_key, "next_face_key": mesh.next_face_key,
            "attributes": dict(mesh.attributes) if attributes is None else attributes, **(more or {})}
    head, tail = dumps(data).split('"vertices": null', 1)  # the first such text: keys come first
    return head + '"vertices": {' + ", ".join(vertices) + "}" + tail


def write_mesh_json(mesh: QuadMesh, path: str | os.PathLike) -> None:
    """Write a mesh as topofind JSON, atomically (one vertex or face per line).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from topofind.engine.examples import grid
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "g.json"
    >>> write_mesh_json(grid(1, 1), path)
    >>> print(path.read_text().splitlines()[4])
        "0": {"xyz": [0.0, 0.0, 0.0]},
    """
    data = mesh_to_dict(mesh)
    with atomic_write(path) as fh:
        fh.write("{\n")
        items = list(data.items())
        for i, (name, value) in enumerate(items):
            comma = "," if i < len(items) - 1 else ""
            if isinstance(value, dict) and value and name in ("vertices", "faces", "poles"):
                fh.write(f"  {json.dumps(name)}: {{\n")
                entries = list(value.items())
                for j, (key, item) in enumerate(entries):
                    sep = "," if j < len(entries) - 1 else ""
                    fh.write(f"    {json.dumps(key)}: {json.dumps(item, allow_nan=False)}{sep}\n")
                fh.write(f"  }}{comma}\n")
            else:
                fh.write(f"  {json.dumps(name)}: {json.dumps(value, allow_nan=False)}{comma}\n")
        fh.write("}\n")


def read_mesh_json(path: str | os.PathLike) -> QuadMesh:
    """Read a topofind JSON file (errors are `InputError` naming the file and the key)."""
    return mesh_from_dict(load_json(path), source=str(path))


def mesh_from_dict(data, source: str = "<dict>") -> QuadMesh:
    """Build a mesh from a topofind JSON document (as parsed by `json.load`).

    Parameters
    ----------
    data : dict
    source : str
        Names the origin in error messages (the file name).

    Raises
    ------
    InputError
        On a wrong format or version, a wrong structure, a bad key or coordinate, or a face that
        breaks the coarse-mesh rules.

    Examples
    --------
    >>> try:
    ...     mesh_from_dict({"format": "topofind/coarse-mesh", "version": 2}, "m.json")
    ... except InputError as exc:
    ...     print(exc)
    m.json: format version 2 is newer than this topofind reads (version 1); upgrade topofind
    """
    with reading(source):
        return _from_dict(data, source)


def _from_dict(data, src: str) -> QuadMesh:
    if not isinstance(data, dict):
        raise InputError(f"{src}: expected a JSON object at the top level, got {json_kind(data)}")
    if data.get("format") != FORMAT:
        raise InputError(f"{src}: 'format' is {data.get('format')!r}; expected {FORMAT!r}")
    version = data.get("version")
    if isinstance(version, bool) or not isinstance(version, int):
        raise InputError(f"{src}: 'version' must be an integer, got {version!r}")
    if version > VERSION:
        raise InputError(
            f"{src}: format version {version} is newer than this topofind reads (version {VERSION}); "
            "upgrade topofind"
        )
    if version < 1:
        raise InputError(f"{src}: unknown format version {version}")

    def section(name: str, required: bool = True) -> dict:
        if name not in data:
            if required:
                raise InputError(f"{src}: missing key {name!r}")
            return {}
        value = data[name]
        if not isinstance(value, dict):
            raise InputError(f"{src}: {name!r} must be an object, got {json_kind(value)}")
        return value

    vertices = {}
    for skey, entry in section("vertices").items():
        key = parse_key(skey, src, "vertex key")
        where = f"vertices[{skey!r}]"
        if not isinstance(entry, dict):
            raise InputError(f"{src}: {where} must be an object with 'xyz', got {json_kind(entry)}")
        xyz = entry.get("xyz")
        if not isinstance(xyz, list) or len(xyz) not in (2, 3):
            raise InputError(f"{src}: {where}.xyz must be a list of 2 or 3 numbers, got {xyz!r:.60}")
        xyz = [parse_coordinate(c, src, f"{where}.xyz[{i}]") for i, c in enumerate(xyz)]
        if len(xyz) == 2:
            xyz.append(0.0)
        attr = {name: value for name, value in entry.items() if name != "xyz"}
        if FEATURE in attr and not isinstance(attr[FEATURE], bool):
            raise InputError(f"{src}: {where}.feature must be true or false, got {attr['feature']!r}")
        vertices[key] = (tuple(xyz), attr)

    faces = {}
    for skey, cycle in section("faces").items():
        fkey = parse_key(skey, src, "face key")
        if not isinstance(cycle, list):
            raise InputError(f"{src}: faces[{skey!r}] must be a list of vertex keys, got {json_kind(cycle)}")
        faces[fkey] = [parse_key(v, src, f"faces[{skey!r}]: vertex") for v in cycle]

    poles = {}
    for skey, pole in section("poles", required=False).items():
        poles[parse_key(skey, src, "poles: face key")] = parse_key(pole, src, f"poles[{skey!r}]: pole")

    counters = []
    for name in ("next_vertex_key", "next_face_key"):
        value = data.get(name)
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 0):
            raise InputError(f"{src}: {name!r} must be a non-negative integer, got {value!r}")
        counters.append(value)

    attributes = section("attributes", required=False)
    if "attributes_from" in data:
        attributes = _referenced_attributes(data["attributes_from"], src, attributes)
    return build_mesh(
        src,
        vertices,
        faces,
        poles,
        attributes=attributes,
        next_vertex_key=counters[0],
        next_face_key=counters[1],
    )


def _referenced_attributes(ref, src: str, own: dict) -> dict:
    """The attributes a file keeps in another beside it (``attributes_from``), then its own."""
    if not (isinstance(ref, dict) and isinstance(ref.get("file"), str) and isinstance(ref.get("names"), list)
            and all(isinstance(n, str) for n in ref["names"]) and Path(ref["file"]).name == ref["file"]):
        raise InputError(f'{src}: \'attributes_from\' must be {{"file": a file name beside it, "names": [attribute names]}}, got {ref!r:.80}')
    path = Path(src).parent / ref["file"]
    if not path.is_file():
        raise InputError(
            f"{src}: its attributes {', '.join(ref['names'])} are kept in {ref['file']} beside it, which is "
            f"missing (copy {ref['file']} along with it)"
        )
    data = load_json(path)
    theirs = data.get("attributes") if isinstance(data, dict) else None
    missing = [n for n in ref["names"] if not isinstance(theirs, dict) or n not in theirs]
    if missing:
        raise InputError(f"{src}: {path} lacks the attributes {', '.join(missing)} that it should keep for it")
    return {**{n: theirs[n] for n in ref["names"]}, **own}
