"""Wavefront OBJ: coarse meshes as ``v``/``f`` lines, with poles and features in comments.

`write_obj` numbers the vertices 1..n in increasing key order (a compact order: gaps in the keys
are closed) and writes the faces in increasing key order. A pseudo-quad is written as its
triangle, followed by a comment naming its pole; point features are comments too::

    # topofind pole <face index> <vertex index>
    # topofind feature <vertex index>

Both indices are 1-based, as in ``f`` lines (the face index counts ``f`` lines). `read_obj` gives
vertex i the key i - 1 and the i-th face the key i - 1. A triangle is read as a pseudo-quad only
if such a comment names its pole; without one it is an error naming its line. OBJ keeps no key
counters nor mesh attributes. Messages of `read_obj` use the file's 1-based indices.

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.engine.examples import grid
>>> path = pathlib.Path(tempfile.mkdtemp()) / "g.obj"
>>> write_obj(grid(1, 1), path)
>>> print(path.read_text())
# topofind coarse mesh: 4 vertices, 4 edges, 1 faces, 0 pseudo-quads
# pseudo-quads are triangles; '# topofind pole <face> <vertex>' names the pole (1-based indices)
v 0.0 0.0 0.0
v 1.0 0.0 0.0
v 0.0 1.0 0.0
v 1.0 1.0 0.0
f 1 2 4 3
<BLANKLINE>
>>> read_obj(path).face
{0: [0, 1, 3, 2]}
"""

from __future__ import annotations

import os

from topofind.engine.attributes import FEATURE
from topofind.engine.mesh import QuadMesh
from topofind.errors import InputError

from .atomic import atomic_write
from .readers import build_mesh, parse_coordinate, read_text, reading, split_repeated
from .topofind_json import check_writable

__all__ = ["write_obj", "read_obj"]

# Statements of polygonal OBJ files that carry nothing a coarse mesh needs.
_IGNORED = {"vt", "vn", "vp", "g", "o", "s", "l", "p", "usemtl", "mtllib"}


def _format_float(x: float) -> str:
    return repr(float(x))


def write_obj(mesh: QuadMesh, path: str | os.PathLike) -> None:
    """Write a mesh as OBJ, atomically (see the module notes for the layout).

    Raises
    ------
    MeshError
        If a face is neither a quad nor a pseudo-quad.
    """
    check_writable(mesh)
    index = {key: i for i, key in enumerate(mesh.vertices(), start=1)}
    with atomic_write(path) as fh:
        fh.write(
            f"# topofind coarse mesh: {mesh.number_of_vertices()} vertices, {mesh.number_of_edges()} "
            f"edges, {mesh.number_of_faces()} faces, {len(mesh.face_pole)} pseudo-quads\n"
            "# pseudo-quads are triangles; '# topofind pole <face> <vertex>' names the pole "
            "(1-based indices)\n"
        )
        for key, i in index.items():
            fh.write("v " + " ".join(_format_float(c) for c in mesh.vertex[key]["xyz"]) + "\n")
            if mesh.vertex[key].get(FEATURE):
                fh.write(f"# topofind feature {i}\n")
        for n, fkey in enumerate(mesh.faces(), start=1):
            fh.write("f " + " ".join(str(index[v]) for v in mesh.face[fkey]) + "\n")
            if fkey in mesh.face_pole:
                fh.write(f"# topofind pole {n} {index[mesh.face_pole[fkey]]}\n")


def read_obj(path: str | os.PathLike) -> QuadMesh:
    """Read an OBJ file of quads (and triangles whose pole a ``# topofind pole`` comment names).

    Raises
    ------
    InputError
        As ``file:line: message``: a bad number or index, a NaN coordinate, a face that is not
        a quad or a named pseudo-quad, a non-manifold edge, an unknown statement.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.obj"
    >>> _ = path.write_text("v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nf 1 2 3\\n")
    >>> try:
    ...     read_obj(path)
    ... except InputError as exc:
    ...     print(str(exc).rsplit("/", 1)[1])
    tri.obj:4: face 1 is a triangle but no '# topofind pole 1 <vertex>' comment names its pole
    """
    src = str(path)
    text = read_text(path)
    with reading(src):
        return _parse(text, src)


def _parse(text: str, src: str) -> QuadMesh:  # noqa: C901 - over the limit; to split (docs/architecture.md)
    vertices: dict[int, tuple] = {}
    faces: dict[int, list[int]] = {}
    face_line: dict[int, int] = {}
    pole_comments: list[tuple[int, int, int]] = []  # (line, face index, vertex index)
    feature_comments: list[tuple[int, int]] = []

    def fail(line: int, message: str) -> InputError:
        return InputError(f"{src}:{line}: {message}")

    def index(token: str, line: int) -> int:
        """A 1-based vertex index (negative: relative to the vertices so far) -> vertex key."""
        head = token.split("/", 1)[0]
        try:
            i = int(head)
        except ValueError:
            raise fail(line, f"vertex index {token!r} is not an integer") from None
        if i < 0:
            i = len(vertices) + i + 1
        if not 1 <= i <= len(vertices):
            raise fail(line, f"vertex index {head} is out of range (1..{len(vertices)} so far)")
        return i - 1

    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            words = line[1:].split()
            if len(words) >= 2 and words[0] == "topofind" and words[1] in ("pole", "feature"):
                try:
                    ints = [int(w) for w in words[2:]]
                except ValueError:
                    ints = []
                if words[1] == "pole" and len(ints) == 2:
                    pole_comments.append((number, ints[0], ints[1]))
                elif words[1] == "feature" and len(ints) == 1:
                    feature_comments.append((number, ints[0]))
                else:
                    raise fail(number, f"malformed comment {line!r}; expected "
                               "'# topofind pole <face> <vertex>' or '# topofind feature <vertex>'")
            continue
        keyword, *args = line.split()
        if keyword == "v":
            if len(args) not in (3, 4):
                raise fail(number, f"a 'v' line needs 3 coordinates, got {len(args)}")
            xyz = []
            for name, token in zip("xyz", args):
                try:
                    value = float(token)
                except ValueError:
                    raise fail(number, f"{name} coordinate {token!r} is not a number") from None
                xyz.append(parse_coordinate(value, f"{src}:{number}", f"{name} coordinate"))
            vertices[len(vertices)] = (tuple(xyz), {})
        elif keyword == "f":
            if len(args) < 3:
                raise fail(number, f"a face needs at least 3 vertices, got {len(args)}")
            fkey = len(faces)
            faces[fkey] = [index(t, number) for t in args]
            face_line[fkey] = number
        elif keyword not in _IGNORED:
            raise fail(number, f"unknown OBJ statement {keyword!r:.40}")

    poles: dict[int, int] = {}
    for number, face_index, vertex_index in pole_comments:
        if not 1 <= face_index <= len(faces):
            raise fail(number, f"pole comment names face {face_index}; the file has {len(faces)} faces")
        if not 1 <= vertex_index <= len(vertices):
            raise fail(number, f"pole comment names vertex {vertex_index}; the file has {len(vertices)} vertices")
        poles[face_index - 1] = vertex_index - 1
    for fkey, cycle in faces.items():
        cycle, pole = split_repeated(cycle)
        if pole is not None:
            if poles.setdefault(fkey, pole) != pole:
                raise fail(face_line[fkey], f"face {fkey + 1} repeats vertex {pole + 1} but its pole "
                           f"comment names vertex {poles[fkey] + 1}")
            faces[fkey] = cycle
        if len(cycle) == 3 and fkey not in poles:
            raise fail(face_line[fkey], f"face {fkey + 1} is a triangle but no "
                       f"'# topofind pole {fkey + 1} <vertex>' comment names its pole")
    for number, vertex_index in feature_comments:
        if not 1 <= vertex_index <= len(vertices):
            raise fail(number, f"feature comment names vertex {vertex_index}; the file has {len(vertices)} vertices")
        vertices[vertex_index - 1][1][FEATURE] = True
    return build_mesh(src, vertices, faces, poles, where=lambda f: f"{src}:{face_line[f]}", base=1)
