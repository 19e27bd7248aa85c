"""Reading mesh files: the sniffing entry point `read_mesh` and the checks every reader shares.

Every reader of `topofind.formats` fails with a one-line `topofind.errors.InputError` that names
the file (and the line for OBJ, the key for JSON): a missing or empty file, binary data, text that
is not UTF-8, invalid JSON (with line:column), a wrong structure, a face naming an unknown vertex,
a non-manifold edge, a NaN or infinite coordinate. Nothing else escapes a reader.

The shared rules of a coarse mesh file are checked here, before the mesh is built: a face is a
quad, or a triangle with a pole (a pseudo-quad); a 2018-style face with a repeated consecutive
vertex ``[p, p, x, y]`` is the pseudo-quad ``(p, x, y)`` with pole ``p``.

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.engine.examples import topology_0
>>> from topofind.formats import write_mesh
>>> path = pathlib.Path(tempfile.mkdtemp()) / "t0.json"
>>> write_mesh(topology_0(), path)
>>> read_mesh(path)
<QuadMesh V=20 E=32 F=12 poles=0>
>>> try:
...     read_mesh(path.with_name("missing.json"))
... except InputError as exc:
...     print(str(exc).endswith("missing.json: no such file"))
True
"""

from __future__ import annotations

import contextvars
import json
import math
import os
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator, Mapping

from topofind.engine.attributes import FEATURE
from topofind.engine.mesh import MeshError, QuadMesh
from topofind.errors import InputError

__all__ = [
    "read_mesh",
    "read_text",
    "load_json",
    "sniff_json",
    "json_kind",
    "parse_key",
    "parse_coordinate",
    "split_repeated",
    "face_problem",
    "build_mesh",
    "reading",
]


_ALLOW_POLYGONS = contextvars.ContextVar("allow_polygons", default=False)


def read_mesh(path: str | os.PathLike, allow_polygons: bool = False) -> QuadMesh:
    """Read a coarse mesh from an OBJ, topofind JSON or COMPAS (0.x, 1.x, 2.x) JSON file.

    With ``allow_polygons``, faces that are neither quads nor pseudo-quads (n-gons, triangles
    without a pole) are read as they are, for ``topofind info`` to report them as problems;
    a non-manifold edge is still an error.

    ``.obj`` files are read as OBJ (by extension); anything else must be JSON, and the content
    tells which JSON format it is (see `sniff_json`).

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    QuadMesh

    Raises
    ------
    InputError
        On any problem with the file, naming it.
    """
    token = _ALLOW_POLYGONS.set(allow_polygons)
    try:
        return _read_mesh(path)
    finally:
        _ALLOW_POLYGONS.reset(token)


def _read_mesh(path):
    from .compas_json import mesh_from_compas_dict
    from .obj import read_obj
    from .topofind_json import mesh_from_dict

    source = str(path)
    if Path(path).suffix.lower() == ".obj":
        return read_obj(path)
    data = load_json(path)
    kind = sniff_json(data, source)
    if kind == "topofind":
        return mesh_from_dict(data, source=source)
    return mesh_from_compas_dict(data, source=source)



def loads_toml(text: str, source: str) -> dict:
    """Parse TOML text; every failure is an `InputError` naming ``source``.

    tomllib raises its own error for bad syntax, but a plain ValueError for an integer beyond
    Python's digit limit and a RecursionError for arrays nested too deeply (both found by the
    CLI fuzz test).

    Examples
    --------
    >>> loads_toml("[study]\\nname = 'bm'", "s.toml")
    {'study': {'name': 'bm'}}
    >>> loads_toml("x = " + "9" * 5000, "s.toml")
    Traceback (most recent call last):
    ...
    topofind.errors.InputError: s.toml: not valid TOML: a number has more than 4300 digits
    """
    import tomllib

    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:
        raise InputError(f"{source}: not valid TOML: nested too deeply") from None
    except ValueError:
        raise InputError(f"{source}: not valid TOML: a number has more than {sys.get_int_max_str_digits()} digits") from None

# ---------------------------------------------------------------------------------------- files


def read_text(path: str | os.PathLike, what: str = "mesh file") -> str:
    """The text of a UTF-8 file (a leading BOM is dropped), or an `InputError` naming the file.

    ``what`` names the kind of file in the messages that say what the file is not
    (``"is a directory, not a mesh file"``, ``"binary data, not a text mesh file"``).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "blob.json"
    >>> _ = p.write_bytes(b"\\x00\\x01\\x02")
    >>> try:
    ...     read_text(p)
    ... except InputError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    binary data, not a text mesh file
    """
    source = str(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise InputError(f"{source}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{source}: is a directory, not a {what}") from None
    except PermissionError:
        raise InputError(f"{source}: permission denied") from None
    except OSError as exc:
        raise InputError(f"{source}: cannot read ({exc.strerror or exc})") from None
    if not raw.strip():
        raise InputError(f"{source}: file is empty")
    if b"\x00" in raw:
        raise InputError(f"{source}: binary data, not a text {what}")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(
            f"{source}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})"
        ) from None


# How `load_json` words invalid JSON, by style: (a decoding error, nesting too deep to parse).
_INVALID_JSON = {
    # the place first, as a compiler (and the OBJ reader, ``m.obj:12: ...``) puts it
    "located": (
        "{source}:{line}:{column}: invalid JSON: {msg}",
        "{source}: invalid JSON: nested too deeply",
    ),
    # the file name alone first, the place in the words after it
    "plain": (
        "{source}: not valid JSON: line {line} column {column}: {msg}",
        "{source}: not valid JSON: nested too deeply",
    ),
}


def load_json(path: str | os.PathLike, what: str = "mesh file", *, style: str = "located"):
    """Parse a JSON file; every problem is an `InputError` naming the file.

    The file is read by `read_text` (``what`` as there). Invalid JSON is worded by ``style``:
    ``"located"`` gives ``file:line:col: invalid JSON: ...`` (the mesh readers' form,
    docs/formats.md), ``"plain"`` gives ``file: not valid JSON: line L column C: ...`` (the
    domain, surface and frame model files).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "bad.json"
    >>> _ = p.write_text('{"a": 1,}')
    >>> for style in ("located", "plain"):
    ...     try:
    ...         load_json(p, style=style)
    ...     except InputError as exc:
    ...         print(str(exc).split("bad.json", 1)[1])
    :1:9: invalid JSON: Expecting property name enclosed in double quotes
    : not valid JSON: line 1 column 9: Expecting property name enclosed in double quotes
    """
    try:
        invalid, too_deep = _INVALID_JSON[style]
    except KeyError:
        raise ValueError(f"style must be one of {', '.join(_INVALID_JSON)}, not {style!r}") from None
    source = str(path)
    text = read_text(path, what)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(invalid.format(source=source, line=exc.lineno, column=exc.colno, msg=exc.msg)) from None
    except RecursionError:
        raise InputError(too_deep.format(source=source)) from None
    except ValueError:  # json raises it for an integer beyond Python's digit limit for int(str)
        raise InputError(f"{source}: not valid input: a number has more than {sys.get_int_max_str_digits()} digits") from None


def sniff_json(data, source: str) -> str:
    """Which mesh format parsed JSON is: ``"topofind"``, ``"compas2"`` or ``"compas1"``.

    ``"compas2"`` is any ``{"dtype": ..., "data"/"value": ...}`` wrapper (compas 1.x wrote
    ``"value"``, compas 2.x writes ``"data"``); ``"compas1"`` is the bare compas 0.x/1.x form
    with top-level ``vertex`` and ``face``.

    Examples
    --------
    >>> sniff_json({"format": "topofind/coarse-mesh", "version": 1}, "x.json")
    'topofind'
    >>> sniff_json({"dtype": "compas.datastructures/Mesh", "data": {}}, "x.json")
    'compas2'
    >>> sniff_json({"vertex": {}, "face": {}}, "x.json")
    'compas1'
    """
    if not isinstance(data, dict):
        raise InputError(f"{source}: expected a JSON object at the top level, got {json_kind(data)}")
    if "format" in data:
        if data["format"] != "topofind/coarse-mesh":
            raise InputError(f"{source}: unknown format {data['format']!r}; expected 'topofind/coarse-mesh'")
        return "topofind"
    if "dtype" in data:
        return "compas2"
    if "vertex" in data and "face" in data:
        return "compas1"
    keys = ", ".join(sorted(map(str, data))[:6]) or "none"
    raise InputError(
        f"{source}: not a topofind or COMPAS mesh (no 'format', 'dtype' or 'vertex'/'face' keys; "
        f"top-level keys: {keys})"
    )


# ---------------------------------------------------------------------------------------- values


def json_kind(value) -> str:
    """What a parsed JSON value is, for messages: 'an object', 'an array', 'a string', ..."""
    return {dict: "an object", list: "an array", str: "a string", bool: "a boolean"}.get(
        type(value), "null" if value is None else "a number"
    )


def parse_key(value, source: str, what: str) -> int:
    """A non-negative integer key from an int or a decimal string (JSON object keys are strings).

    Examples
    --------
    >>> parse_key("12", "f.json", "vertex key"), parse_key(3, "f.json", "vertex key")
    (12, 3)
    """
    if isinstance(value, bool):
        pass
    elif isinstance(value, int):
        if value >= 0:
            return value
    elif isinstance(value, str) and value.isascii() and value.isdigit():
        return int(value)
    raise InputError(f"{source}: {what} {value!r} is not a non-negative integer")


def parse_coordinate(value, source: str, where: str) -> float:
    """A finite float from a JSON number; NaN, infinity, booleans and strings are errors."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{source}: {where} must be a number, got {json_kind(value)}")
    try:
        x = float(value)
    except OverflowError:
        raise InputError(f"{source}: {where} is too large") from None
    if not math.isfinite(x):
        raise InputError(f"{source}: {where} is {value!r}; coordinates must be finite")
    return x


def split_repeated(cycle: list[int]) -> tuple[list[int], int | None]:
    """Turn a 2018-style pseudo-quad ``[p, p, x, y]`` (any rotation) into ``([p, x, y], p)``.

    A cycle without a repeated consecutive vertex comes back unchanged with pole None.

    Examples
    --------
    >>> split_repeated([5, 5, 1, 2]), split_repeated([1, 2, 5, 5]), split_repeated([1, 2, 3, 4])
    (([5, 1, 2], 5), ([5, 1, 2], 5), ([1, 2, 3, 4], None))
    """
    n = len(cycle)
    if n != 4:
        return cycle, None
    for i in range(n):
        if cycle[i] == cycle[(i + 1) % n]:
            p = cycle[i]
            rest = [cycle[(i + k) % n] for k in range(2, n)]
            if p in rest or len(set(rest)) != len(rest):
                return cycle, None  # more than one repetition: left for face_problem to report
            return [p] + rest, p
    return cycle, None


def face_problem(fkey: int, cycle: list[int], pole: int | None, base: int = 0) -> str | None:
    """Why a face cannot be part of a coarse mesh file, or None if it can (quad or pseudo-quad).

    ``base`` is added to every key in the message (1 for OBJ, whose indices are 1-based).

    Examples
    --------
    >>> face_problem(7, [1, 2, 3], None)
    'face 7 is a triangle but face_pole names no pole for it'
    >>> face_problem(7, [1, 2, 3], 2) is None
    True
    """
    n = len(cycle)
    f = fkey + base
    shown = [v + base for v in cycle]
    if len(set(cycle)) != n:
        return f"face {f} repeats a vertex in {shown}"
    if pole is not None:
        if pole not in cycle:
            return f"face {f}: pole {pole + base} is not a vertex of the face {shown}"
        if n != 3:
            return f"face {f} has pole {pole + base} but {n} vertices; a pseudo-quad is a triangle"
        return None
    if n == 3:
        return f"face {f} is a triangle but face_pole names no pole for it"
    if n != 4:
        return f"face {f} has {n} vertices; a coarse mesh has only quads and pseudo-quads"
    return None


def build_mesh(
    source: str,
    vertices: Mapping[int, tuple[tuple[float, float, float], dict]],
    faces: Mapping[int, list[int]],
    poles: Mapping[int, int],
    attributes: dict | None = None,
    next_vertex_key: int | None = None,
    next_face_key: int | None = None,
    where: Callable[[int], str] | None = None,
    base: int = 0,
) -> QuadMesh:
    """Check parsed data against the coarse-mesh rules and build the `QuadMesh`.

    Parameters
    ----------
    source : str
        The file name, first in every message.
    vertices : mapping of key to ``(xyz, attributes)``
        ``attributes`` are the vertex's other attributes (``"feature"`` among them).
    faces : mapping of face key to cycle
    poles : mapping of face key to pole vertex
    attributes : dict, optional
        Mesh attributes.
    next_vertex_key, next_face_key : int, optional
    where : callable, optional
        Face key -> where the face is, in place of ``source`` in messages (e.g. ``"m.obj:12"``).
    base : int
        Added to keys in messages (1 for OBJ, whose indices are 1-based).

    Raises
    ------
    InputError
        On an unknown vertex, a face that is neither a quad nor a pseudo-quad, a pole for an
        unknown face, or a non-manifold edge.
    """
    def fail(fkey: int, message: str) -> InputError:
        return InputError(f"{where(fkey) if where else source}: {message}")

    for fkey in poles:
        if fkey not in faces:
            raise InputError(f"{source}: face_pole names face {fkey + base}, which is not a face of the mesh")
    owner: dict[tuple[int, int], int] = {}
    for fkey, cycle in faces.items():
        for v in cycle:
            if v not in vertices:
                raise fail(fkey, f"face {fkey + base} names unknown vertex {v + base}")
        problem = face_problem(fkey, cycle, poles.get(fkey), base)
        if problem and not (_ALLOW_POLYGONS.get() and len(set(cycle)) == len(cycle) >= 3 and fkey not in poles):
            raise fail(fkey, problem)
        n = len(cycle)
        for i in range(n):
            he = (cycle[i], cycle[(i + 1) % n])
            if he in owner:
                u, v, g, f = he[0] + base, he[1] + base, owner[he] + base, fkey + base
                raise fail(
                    fkey,
                    f"non-manifold edge {u}-{v}: faces {g} and {f} both traverse {u}->{v} "
                    "(two faces on one side of an edge, or inconsistent orientation)",
                )
            owner[he] = fkey
    features = [k for k, (_, attr) in vertices.items() if attr.get(FEATURE) is True]
    with reading(source):
        mesh = QuadMesh.from_vertices_and_faces(
            {k: xyz for k, (xyz, _) in vertices.items()},
            dict(faces),
            poles=dict(poles),
            features=features,
            next_vertex_key=next_vertex_key,
            next_face_key=next_face_key,
        )
    for k, (_, attr) in vertices.items():
        mesh.vertex[k].update((name, value) for name, value in attr.items() if name != "xyz")
    mesh.attributes = dict(attributes or {})
    return mesh


@contextmanager
def reading(source: str) -> Iterator[None]:
    """Turn any error escaping a reader's block into an `InputError` naming ``source``.

    A reader checks what it can with precise messages; this is the guarantee that nothing else
    (a `MeshError` from the engine, a stray ``TypeError``) ever escapes as another type.
    """
    try:
        yield
    except InputError:
        raise
    except MeshError as exc:
        raise InputError(f"{source}: {exc}") from None
    except (TypeError, ValueError, KeyError, IndexError, AttributeError, OverflowError, RecursionError) as exc:
        raise InputError(f"{source}: malformed mesh data ({type(exc).__name__}: {exc})") from None
