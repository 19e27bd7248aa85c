"""Dense mesh files: ``topofind/dense-mesh`` JSON (version 1) and OBJ, written atomically.

JSON layout (the top-level ``vertices`` and ``faces`` are the contract every consumer may rely
on; everything else sits beside them)::

    {"format": "topofind/dense-mesh", "version": 1,
     "vertices": [[x, y, z], ...],
     "faces": [[i, j, k, l], ..., [i, j, k], ...],     # quads first, then the pole triangles
     "face_coarse": [coarse face key per face],
     "face_strips": [[strip, strip] per face],
     "triangle_pole": [dense pole vertex per triangle],
     "coarse_vertex_map": {"<coarse vertex>": dense vertex},
     "coarse_edge_map": {"<u>-<v>" (u < v): [dense vertices from u to v]},
     "densities": {"<strip index>": n},
     "boundary": [...], "fixed": [...], "poles": [...],   # vertex index lists
     "attributes": {...}}

Floats are written with ``repr`` (exact round trip). The reader accepts a file holding only
``format``, ``version``, ``vertices`` and ``faces`` (faces in any order of quads and triangles);
the boundary is then recomputed from the faces. ``fixed`` and ``poles`` use the key names the
relaxation reads (`topofind relax` fixes the vertices listed under ``fixed`` and ``poles``).

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.engine.examples import topology_0
>>> from topofind.dense import densify
>>> d = densify(topology_0(), density=2)
>>> path = pathlib.Path(tempfile.mkdtemp()) / "dense.json"
>>> write_dense_json(d, path)
>>> e = read_dense_json(path)
>>> e.number_of_faces(), bool((e.vertices == d.vertices).all()), e.densities == d.densities
(48, True, True)
"""

from __future__ import annotations

import os

import numpy as np

from topofind.dense.mesh import DenseMesh
from topofind.errors import InputError

from .atomic import write_json_atomic
from .polygons import write_json_or_obj, write_polygon_obj

__all__ = ["FORMAT", "VERSION", "dense_to_dict", "dense_from_dict", "write_dense_json", "read_dense_json", "write_dense_obj", "write_dense"]

FORMAT = "topofind/dense-mesh"
VERSION = 1


def dense_to_dict(dense: DenseMesh) -> dict:
    """The JSON-ready dictionary of a `DenseMesh` (see the module docstring)."""
    edge_map = {}
    for (u, v), chain in dense.coarse_edge_map.items():
        if u < v:
            edge_map[f"{u}-{v}"] = np.asarray(chain).tolist()
    return {
        "format": FORMAT,
        "version": VERSION,
        "vertices": dense.vertices.tolist(),
        "faces": dense.faces,
        "face_coarse": dense.face_coarse.tolist(),
        "face_strips": dense.face_strips.tolist(),
        "triangle_pole": dense.triangle_pole.tolist(),
        "coarse_vertex_map": {str(k): int(v) for k, v in sorted(dense.coarse_vertex_map.items())},
        "coarse_edge_map": dict(sorted(edge_map.items(), key=lambda kv: tuple(map(int, kv[0].split("-"))))),
        "densities": {str(k): int(v) for k, v in sorted(dense.densities.items())},
        "boundary": np.flatnonzero(dense.boundary).tolist(),
        "fixed": np.flatnonzero(dense.fixed).tolist(),
        "poles": dense.poles.tolist(),
        "attributes": dense.attributes,
    }


def write_dense_json(dense: DenseMesh, path: str | os.PathLike) -> None:
    """Write ``topofind/dense-mesh`` JSON atomically."""
    write_json_atomic(path, dense_to_dict(dense))


def write_dense_obj(dense: DenseMesh, path: str | os.PathLike) -> None:
    """Write the vertices and faces as Wavefront OBJ (1-based indices), atomically."""
    write_polygon_obj(path, "topofind dense mesh", dense.vertices, [(None, dense.quads), (None, dense.triangles)])


def write_dense(dense: DenseMesh, path: str | os.PathLike) -> None:
    """Write by extension: ``.json`` (topofind/dense-mesh) or ``.obj``.

    Raises
    ------
    InputError
        On another extension.
    """
    write_json_or_obj(dense, path, write_dense_json, write_dense_obj, "topofind dense mesh")


# ------------------------------------------------------------------------------------ reading


def read_dense_json(path: str | os.PathLike) -> DenseMesh:
    """Read a ``topofind/dense-mesh`` JSON file.

    Raises
    ------
    InputError
        On a missing, unreadable or malformed file, naming it.
    """
    from topofind.formats.readers import load_json

    return dense_from_dict(load_json(path), source=str(path))


def _int_array(value, src: str, what: str, shape_tail=()) -> np.ndarray:
    try:
        arr = np.asarray(value)
    except Exception:
        raise InputError(f"{src}: '{what}' is not an array of integers") from None
    if arr.size == 0:
        return np.zeros((0,) + tuple(shape_tail), np.int64)
    if arr.dtype.kind not in "iu" or arr.shape[1:] != tuple(shape_tail):
        raise InputError(f"{src}: '{what}' must be an array of integers" + (f" with rows of {shape_tail[0]}" if shape_tail else ""))
    return arr.astype(np.int64)


def _check_header(data, src: str) -> None:
    if not isinstance(data, dict):
        raise InputError(f"{src}: expected a JSON object at the top level")
    if data.get("format") != FORMAT:
        raise InputError(f"{src}: not a dense mesh (format {data.get('format')!r}, expected {FORMAT!r})")
    if data.get("version") != VERSION:
        raise InputError(f"{src}: unsupported dense mesh version {data.get('version')!r} (expected {VERSION})")
    for key in ("vertices", "faces"):
        if not isinstance(data.get(key), list):
            raise InputError(f"{src}: '{key}' must be a list")


def _vertices(data: dict, src: str) -> np.ndarray:
    try:
        V = np.asarray(data["vertices"], float)
    except (TypeError, ValueError):
        raise InputError(f"{src}: 'vertices' must be a list of [x, y, z]") from None
    if V.size == 0:
        V = V.reshape(0, 3)
    if V.ndim != 2 or V.shape[1] != 3:
        raise InputError(f"{src}: 'vertices' must be a list of [x, y, z]")
    if not np.isfinite(V).all():
        i = int(np.flatnonzero(~np.isfinite(V).all(axis=1))[0])
        raise InputError(f"{src}: vertex {i} has a NaN or infinite coordinate")
    return V


def _faces(faces: list, n_vertices: int, src: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quads, triangles, and the file position of every dense face (quads first)."""
    sizes = []
    for i, f in enumerate(faces):
        if not isinstance(f, list) or len(f) not in (3, 4) or not all(isinstance(x, int) and not isinstance(x, bool) for x in f):
            raise InputError(f"{src}: face {i} must be a list of 3 or 4 vertex indices, got {f!r}"[:200])
        sizes.append(len(f))
    sizes = np.asarray(sizes, int)
    is_quad = sizes == 4
    order = np.concatenate([np.flatnonzero(is_quad), np.flatnonzero(~is_quad)])
    quads = np.asarray([faces[i] for i in np.flatnonzero(is_quad)], np.int64).reshape(-1, 4)
    tris = np.asarray([faces[i] for i in np.flatnonzero(~is_quad)], np.int64).reshape(-1, 3)
    for arr in (quads, tris):
        if arr.size and (arr.min() < 0 or arr.max() >= n_vertices):
            raise InputError(f"{src}: a face names a vertex index outside 0..{n_vertices - 1}")
    for arr in (quads, tris):
        if arr.size:
            srt = np.sort(arr, axis=1)
            if (srt[:, 1:] == srt[:, :-1]).any():
                raise InputError(f"{src}: a face repeats a vertex")
    return quads, tris, order


def _per_face(data: dict, key: str, order: np.ndarray, src: str, tail=()) -> np.ndarray:
    nf = len(order)
    if key not in data:
        return np.full((nf,) + tail, -1, np.int64)
    arr = _int_array(data[key], src, key, tail)
    if len(arr) != nf:
        raise InputError(f"{src}: '{key}' has {len(arr)} entries for {nf} faces")
    return arr[order]


def _vertex_set(data: dict, key: str, n_vertices: int, src: str) -> np.ndarray | None:
    if key not in data:
        return None
    idx = _int_array(data[key], src, key)
    if idx.size and (idx.min() < 0 or idx.max() >= n_vertices):
        raise InputError(f"{src}: '{key}' names a vertex index outside 0..{n_vertices - 1}")
    flags = np.zeros(n_vertices, bool)
    flags[idx] = True
    return flags


def _int_map(data: dict, key: str, src: str) -> dict[int, int]:
    raw = data.get(key, {})
    if not isinstance(raw, dict):
        raise InputError(f"{src}: '{key}' must be an object")
    try:
        return {int(k): int(v) for k, v in raw.items()}
    except (TypeError, ValueError):
        raise InputError(f"{src}: '{key}' must map integer keys to integers") from None


def _edge_map(data: dict, n_vertices: int, src: str) -> dict:
    """``coarse_edge_map`` in both orientations."""
    edge_map = {}
    raw = data.get("coarse_edge_map", {})
    if not isinstance(raw, dict):
        raise InputError(f"{src}: 'coarse_edge_map' must be an object")
    for key, chain in raw.items():
        try:
            u, v = (int(s) for s in key.split("-"))
        except ValueError:
            raise InputError(f"{src}: coarse_edge_map key {key!r} is not 'u-v'") from None
        arr = _int_array(chain, src, f"coarse_edge_map/{key}")
        if arr.size and (arr.min() < 0 or arr.max() >= n_vertices):
            raise InputError(f"{src}: coarse_edge_map/{key} names a vertex index outside 0..{n_vertices - 1}")
        edge_map[(u, v)] = arr
        edge_map[(v, u)] = arr[::-1].copy()
    return edge_map


def dense_from_dict(data, source: str = "<dict>") -> DenseMesh:
    """Build a `DenseMesh` from its JSON dictionary (see the module docstring).

    Raises
    ------
    InputError
        On a wrong format or version, non-finite coordinates, a face that is not a triangle or a
        quad, an index out of range, or per-face arrays of the wrong length.
    """
    src = source
    _check_header(data, src)
    V = _vertices(data, src)
    n = len(V)
    quads, tris, order = _faces(data["faces"], n, src)
    face_coarse = _per_face(data, "face_coarse", order, src)
    face_strips = _per_face(data, "face_strips", order, src, (2,))
    tri_pole = None
    if "triangle_pole" in data:
        tri_pole = _int_array(data["triangle_pole"], src, "triangle_pole")
        if len(tri_pole) != len(tris):
            raise InputError(f"{src}: 'triangle_pole' has {len(tri_pole)} entries for {len(tris)} triangles")
    edge_map = _edge_map(data, n, src)
    poles = _int_array(data["poles"], src, "poles") if "poles" in data else None
    attributes = data.get("attributes", {})
    if not isinstance(attributes, dict):
        raise InputError(f"{src}: 'attributes' must be an object")
    return DenseMesh(
        vertices=V,
        quads=quads,
        triangles=tris,
        face_coarse=face_coarse,
        face_strips=face_strips,
        coarse_vertex_map=_int_map(data, "coarse_vertex_map", src),
        coarse_edge_map=edge_map,
        densities=_int_map(data, "densities", src),
        boundary=_vertex_set(data, "boundary", n, src),
        fixed=_vertex_set(data, "fixed", n, src),
        triangle_pole=tri_pole,
        poles=poles,
        attributes=attributes,
    )
