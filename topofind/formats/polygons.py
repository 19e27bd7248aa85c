"""Writing polygon meshes held as arrays (dense meshes, patterns): OBJ, and JSON or OBJ by extension.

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
import os
from pathlib import Path
from typing import Callable, Iterable, Sequence, TypeVar

import numpy as np

from topofind.errors import InputError

from .atomic import write_text_atomic

__all__ = ["write_polygon_obj", "write_json_or_obj"]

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
