"""Files of polygon meshes held as arrays (`topofind.polygons`): JSON and OBJ.

* `read_polygon_json` / `polymesh_from_dict`: the JSON contract shared by dense meshes and
  patterns, read as a `PolyMesh`: a top-level ``vertices`` (list of [x, y, z], or [x, y] with
  z = 0) and ``faces`` (lists of vertex indices); every other key (``fixed``, ``format``, maps back
  to a coarse mesh...) is kept in `PolyMesh.extra`; `index_list` reads one of them as vertex
  indices; `write_polygon_json` writes such a dict back (compact, atomically);
* `write_polygon_obj`: vertices and groups of faces as OBJ; `write_json_or_obj`: one or the
  other by extension.

Examples
--------
>>> import tempfile, pathlib
>>> import numpy as np
>>> path = pathlib.Path(tempfile.mkdtemp()) / "m.obj"
>>> V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]], float)
>>> write_polygon_obj(path, "two faces", V, [(None, np.array([[0, 1, 2, 3]])), ("extra", [[1, 4, 2]])])
>>> print(path.read_text(), end="")
# two faces: 5 vertices, 2 faces
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
f 1 2 3 4
g extra
f 2 5 3
"""

from __future__ import annotations

import io
import math
import os
from pathlib import Path
from typing import Callable, Iterable, Sequence, TypeVar

import numpy as np

from topofind.errors import InputError
from topofind.polygons import PolyMesh

from .atomic import write_json_atomic, write_text_atomic
from .readers import load_json

__all__ = [
    "read_polygon_json", "polymesh_from_dict", "index_list", "write_polygon_json", "write_polygon_obj", "write_json_or_obj",
]

T = TypeVar("T")


def write_polygon_obj(
    path: str | os.PathLike,
    title: str,
    vertices,
    groups: Iterable[tuple[str | None, np.ndarray | Sequence[Sequence[int]]]],
) -> None:
    """Write vertices and faces as Wavefront OBJ (1-based indices), atomically.

    The file opens with ``# title: V vertices, F faces``, then the vertices at full precision,
    then each group of faces in turn, after a ``g name`` line when the group has a name; a group
    without faces is left out.

    Parameters
    ----------
    path : str or path-like
    title : str
    vertices : (n, 3) float array
    groups : iterable of ``(name or None, faces)``
        ``faces`` are 0-based: an (m, k) int array (faces of one degree) or a list of index lists.
    """
    groups = [(name, faces) for name, faces in groups if len(faces)]
    V = np.asarray(vertices, dtype=float).reshape(-1, 3)
    buf = io.StringIO()
    buf.write(f"# {title}: {len(V)} vertices, {sum(len(faces) for _, faces in groups)} faces\n")
    np.savetxt(buf, V, fmt="v %.17g %.17g %.17g")
    for name, faces in groups:
        if name:
            buf.write(f"g {name}\n")
        if isinstance(faces, np.ndarray) and faces.ndim == 2:
            np.savetxt(buf, faces + 1, fmt="f" + " %d" * faces.shape[1])
        else:
            buf.write("".join("f " + " ".join(str(v + 1) for v in face) + "\n" for face in faces))
    write_text_atomic(path, buf.getvalue())


def write_json_or_obj(
    item: T,
    path: str | os.PathLike,
    write_json: Callable[[T, str | os.PathLike], None],
    write_obj: Callable[[T, str | os.PathLike], None],
    what: str,
) -> None:
    """Write ``item`` with ``write_json`` or ``write_obj``, as the extension of ``path`` says.

    Raises
    ------
    InputError
        On an extension other than ``.json`` or ``.obj``: ``use a .json (what) or .obj file``.
    """
    ext = Path(path).suffix.lower()
    if ext == ".json":
        write_json(item, path)
    elif ext == ".obj":
        write_obj(item, path)
    else:
        raise InputError(f"{path}: use a .json ({what}) or .obj file")


# ---------------------------------------------------------------------- JSON


def _fail(source, msg):
    raise InputError(f"{source}: {msg}")


def polymesh_from_dict(data, source: str = "mesh") -> PolyMesh:
    """A `PolyMesh` from the JSON contract (``vertices`` + ``faces``, other keys kept).

    ``vertices`` may also be a mapping ``{"key": [x, y, z] | {"xyz": [x, y, z]}}`` (topofind coarse
    JSON); keys are then renumbered 0..n-1 in their sorted order and ``extra["vertex_keys"]`` keeps
    them.
    """
    if not isinstance(data, dict):
        _fail(source, "a mesh is a JSON object with 'vertices' and 'faces'")
    for k in ("vertices", "faces"):
        if k not in data:
            _fail(source, f"missing '{k}'")
    verts, faces = data["vertices"], data["faces"]
    extra = {k: v for k, v in data.items() if k not in ("vertices", "faces")}
    for k, v in extra.items():  # the kept keys are written again: a 1e400 would then fail the writer
        where = _non_finite(v)
        if where is not None:
            _fail(source, f"'{k}'{where} is not a finite number")
    keymap = None
    if isinstance(verts, dict):
        keys = sorted(verts, key=lambda s: (len(str(s)), str(s)))
        keymap = {str(k): i for i, k in enumerate(keys)}
        verts = [verts[k]["xyz"] if isinstance(verts[k], dict) else verts[k] for k in keys]
        extra["vertex_keys"] = keys
    if isinstance(faces, dict):
        faces = [faces[k] for k in sorted(faces, key=lambda s: (len(str(s)), str(s)))]
    if not isinstance(verts, list) or not isinstance(faces, list):
        _fail(source, "'vertices' and 'faces' must be lists")
    try:
        V = np.asarray(verts, dtype=float)
    except (TypeError, ValueError):
        _fail(source, "'vertices' must be a list of [x, y, z] numbers")
    if V.ndim != 2 or V.shape[1] not in (2, 3) or len(V) == 0:
        _fail(source, f"'vertices' must be a non-empty list of [x, y, z], got shape {V.shape}")
    rows = []
    for i, f in enumerate(faces):
        if not isinstance(f, list) or not all(isinstance(v, (int, str)) and not isinstance(v, bool) for v in f):
            _fail(source, f"face {i} must be a list of vertex indices")
        try:
            rows.append([keymap[str(v)] if keymap is not None else int(v) for v in f])
        except (KeyError, ValueError):
            _fail(source, f"face {i} names an unknown vertex")
        if any(v < 0 or v >= len(V) for v in rows[-1]):
            _fail(source, f"face {i} names a vertex outside 0..{len(V) - 1}")
    if not rows:
        _fail(source, "'faces' is empty")
    try:
        return PolyMesh(V, rows, extra)
    except InputError as exc:
        _fail(source, str(exc))


def _non_finite(value, depth: int = 0) -> str | None:
    """Where a JSON value holds an infinite or NaN number (``"[3]"``, ``".x"``), or None."""
    if isinstance(value, float):
        return None if math.isfinite(value) else ""
    if depth > 50:
        return None
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, item in items:
        if isinstance(item, (float, dict, list)):
            where = _non_finite(item, depth + 1)
            if where is not None:
                return (f".{key}" if isinstance(value, dict) else f"[{key}]") + where
    return None


def read_polygon_json(path: str | os.PathLike) -> PolyMesh:
    """Read a mesh JSON file (dense mesh, pattern, or anything with ``vertices`` + ``faces``).

    Raises
    ------
    InputError
        Missing file, invalid JSON, wrong structure, NaN coordinates, bad indices.
    """
    name = os.fspath(path)
    return polymesh_from_dict(load_json(path), source=name)


def index_list(mesh: PolyMesh, key: str, source: str = "mesh") -> np.ndarray:
    """An index list stored under ``extra[key]`` (e.g. ``"fixed"``), validated; empty if absent."""
    val = mesh.extra.get(key)
    if val is None:
        return np.zeros(0, dtype=np.int64)
    if isinstance(val, dict):
        val = list(val.values()) if all(isinstance(v, int) for v in val.values()) else list(val)
    try:
        arr = np.asarray(val, dtype=np.int64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{source}: '{key}' must be a list of vertex indices") from None
    if ((arr < 0) | (arr >= mesh.n_vertices)).any():
        raise InputError(f"{source}: '{key}' names a vertex outside 0..{mesh.n_vertices - 1}")
    return arr


def write_polygon_json(data: dict, path: str | os.PathLike) -> None:
    """Write a polygon mesh's JSON dict (`PolyMesh.to_dict`, plus any keys) atomically, compact on
    one line as dense meshes and patterns are (no partial file on error)."""
    try:
        write_json_atomic(path, data)
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
