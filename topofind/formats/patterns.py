"""Pattern files: ``topofind/pattern`` JSON (version 1) and OBJ, written atomically.

JSON layout (``vertices`` and ``faces`` are the same contract as the dense mesh's)::

    {"format": "topofind/pattern", "version": 1, "name": "dual",
     "vertices": [[x, y, z], ...],
     "faces": [[i, j, k, ...], ...],
     "singular_faces": [indices into faces],
     "singular_vertices": [indices into vertices],
     "attributes": {...}}

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.engine.examples import grid
>>> from topofind.patterns import dual
>>> p = dual(grid(2, 2))
>>> path = pathlib.Path(tempfile.mkdtemp()) / "p.json"
>>> write_pattern_json(p, path)
>>> q = read_pattern_json(path)
>>> q.name, q.faces == p.faces, bool((q.face_singular == p.face_singular).all())
('dual', True, True)
"""

from __future__ import annotations

import os

import numpy as np

from topofind.errors import InputError
from topofind.patterns.pattern import Pattern
from topofind.polygons import FaceList

from .atomic import write_json_atomic
from .polygons import write_json_or_obj, write_polygon_obj

__all__ = ["FORMAT", "VERSION", "pattern_to_dict", "pattern_from_dict", "write_pattern_json", "read_pattern_json", "write_pattern_obj", "write_pattern"]

FORMAT = "topofind/pattern"
VERSION = 1


def pattern_to_dict(p: Pattern) -> dict:
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": p.name,
        "vertices": p.vertices.tolist(),
        "faces": p.faces.tolist(),
        "singular_faces": np.flatnonzero(p.face_singular).tolist(),
        "singular_vertices": np.flatnonzero(p.vertex_singular).tolist(),
        "attributes": p.attributes,
    }


def write_pattern_json(p: Pattern, path: str | os.PathLike) -> None:
    """Write ``topofind/pattern`` JSON atomically."""
    write_json_atomic(path, pattern_to_dict(p))


def write_pattern_obj(p: Pattern, path: str | os.PathLike) -> None:
    """Vertices and faces as OBJ (1-based); the singular faces form the group ``singular``."""
    faces = p.faces.tolist()
    groups = [
        (name, [faces[i] for i in np.flatnonzero(p.face_singular == singular).tolist()])
        for name, singular in (("regular", False), ("singular", True))
    ]
    write_polygon_obj(path, f"topofind pattern {p.name}", p.vertices, groups)


def write_pattern(p: Pattern, path: str | os.PathLike) -> None:
    """By extension: ``.json`` (topofind/pattern) or ``.obj``."""
    write_json_or_obj(p, path, write_pattern_json, write_pattern_obj, "topofind pattern")


def read_pattern_json(path: str | os.PathLike) -> Pattern:
    from topofind.formats.readers import load_json

    return pattern_from_dict(load_json(path), source=str(path))


def pattern_from_dict(data, source: str = "<dict>") -> Pattern:
    """Raises `InputError` on a malformed pattern dictionary."""
    src = source
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(f"{src}: not a pattern (format {data.get('format') if isinstance(data, dict) else None!r}, expected {FORMAT!r})")
    if data.get("version") != VERSION:
        raise InputError(f"{src}: unsupported pattern version {data.get('version')!r} (expected {VERSION})")
    try:
        V = np.asarray(data["vertices"], float).reshape(-1, 3)
    except (KeyError, TypeError, ValueError):
        raise InputError(f"{src}: 'vertices' must be a list of [x, y, z]") from None
    if not np.isfinite(V).all():
        raise InputError(f"{src}: a vertex has a NaN or infinite coordinate")
    faces = data.get("faces")
    if not isinstance(faces, list) or not all(
        isinstance(f, list) and len(f) >= 3 and all(isinstance(i, int) and not isinstance(i, bool) for i in f) for f in faces
    ):
        raise InputError(f"{src}: 'faces' must be a list of lists of at least 3 vertex indices")
    fl = FaceList.from_lists(faces)
    if len(fl.indices) and (fl.indices.min() < 0 or fl.indices.max() >= len(V)):
        raise InputError(f"{src}: a face names a vertex index outside 0..{len(V) - 1}")

    def flags(key, n):
        out = np.zeros(n, bool)
        idx = data.get(key, [])
        if not isinstance(idx, list) or not all(isinstance(i, int) and 0 <= i < n for i in idx):
            raise InputError(f"{src}: '{key}' must list indices in 0..{n - 1}")
        out[idx] = True
        return out

    return Pattern(
        V, fl, flags("singular_faces", len(fl)), flags("singular_vertices", len(V)),
        str(data.get("name", "")), dict(data.get("attributes") or {}),
    )
