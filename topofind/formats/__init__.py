"""Reading and writing coarse meshes: topofind JSON, COMPAS JSON (0.x/1.x/2.x) and OBJ.

`read_mesh` sniffs the format; `write_mesh` picks it from the extension (``.json``: topofind
JSON, ``.obj``: OBJ) or from ``fmt`` (``"topofind"``, ``"compas"``, ``"obj"``). Every write is
atomic; every read error is a one-line `topofind.errors.InputError` naming the file.
See docs/formats.md. The array meshes' files have their own modules: `topofind.formats.dense`
(dense meshes), `topofind.formats.patterns` (patterns), `topofind.formats.polygons` (any polygon
mesh as a `topofind.polygons.PolyMesh`, and the OBJ writer they share).

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.engine.examples import topology_0
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> m = topology_0()
>>> for name, fmt in [("a.json", None), ("b.obj", None), ("c.json", "compas")]:
...     write_mesh(m, folder / name, fmt=fmt)
...     print(name, read_mesh(folder / name))
a.json <QuadMesh V=20 E=32 F=12 poles=0>
b.obj <QuadMesh V=20 E=32 F=12 poles=0>
c.json <QuadMesh V=20 E=32 F=12 poles=0>
"""

from __future__ import annotations

import os
from pathlib import Path

from topofind.engine.mesh import QuadMesh
from topofind.errors import InputError

from .atomic import atomic_write
from .compas_json import mesh_from_compas_dict, mesh_to_compas_dict, read_compas_json, write_compas_json
from .obj import read_obj, write_obj
from .readers import read_mesh
from .topofind_json import mesh_from_dict, mesh_to_dict, read_mesh_json, write_mesh_json

__all__ = [
    "read_mesh",
    "write_mesh",
    "mesh_to_dict",
    "mesh_from_dict",
    "read_mesh_json",
    "write_mesh_json",
    "write_compas_json",
    "read_compas_json",
    "mesh_to_compas_dict",
    "mesh_from_compas_dict",
    "write_obj",
    "read_obj",
    "atomic_write",
]

_WRITERS = {"topofind": write_mesh_json, "compas": write_compas_json, "obj": write_obj}
_BY_EXTENSION = {".json": "topofind", ".obj": "obj"}


def write_mesh(mesh: QuadMesh, path: str | os.PathLike, fmt: str | None = None) -> None:
    """Write a mesh atomically, in the format ``fmt`` or the one the extension names.

    Parameters
    ----------
    mesh : QuadMesh
    path : str or path-like
    fmt : {"topofind", "compas", "obj"}, optional
        Default: ``.json`` -> ``"topofind"``, ``.obj`` -> ``"obj"``.

    Raises
    ------
    InputError
        On an unknown ``fmt``, or no ``fmt`` and an extension that names no format.
    MeshError
        If a face is neither a quad nor a pseudo-quad (no reader would take it back).
    """
    if fmt is None:
        fmt = _BY_EXTENSION.get(Path(path).suffix.lower())
        if fmt is None:
            raise InputError(
                f"{path}: cannot tell the format from the extension; use .json or .obj, "
                "or give the format (topofind, compas, obj)"
            )
    writer = _WRITERS.get(fmt)
    if writer is None:
        raise InputError(f"unknown mesh format {fmt!r}; expected one of: {', '.join(_WRITERS)}")
    writer(mesh, path)
