"""Helpers shared by the sub-commands: loading meshes and rule libraries with clear errors."""

from __future__ import annotations

import argparse
import json
import os
import re
import tempfile

from topofind.errors import InputError


def number(text: str) -> float:
    """An argparse type: a float, with a plain message when it is not one."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {_clip(text)!r}") from None


def integer(text: str) -> int:
    """An argparse type: an int of at most 18 digits, with a plain message when it is not one.

    Examples
    --------
    >>> integer(" 12"), integer("-3")
    (12, -3)
    >>> integer("9" * 5000)
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected an integer of at most 18 digits, got '99999999999999999999'... (5000 characters)
    """
    digits = text.strip().lstrip("+-")
    if len(digits) > 18:
        raise argparse.ArgumentTypeError(f"expected an integer of at most 18 digits, got {text[:20]!r}... ({len(text)} characters)")
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {_clip(text)!r}") from None


def _clip(text: str, n: int = 40) -> str:
    return text if len(text) <= n else text[:n] + "..."


def load_library(rules_dirs=(), override: bool = False):
    """The compiled rule library, with DSL errors turned into one-line input errors."""
    from topofind.engine.library import builtin_library, load_rules
    from topofind.grammar import DslError

    try:
        if not rules_dirs and not override:
            return builtin_library()
        return load_rules(rules_dirs, override=override)
    except DslError as exc:
        raise InputError(str(exc)) from None
    except OSError as exc:
        raise InputError(f"cannot read rules: {exc}") from None


def refuse_name_clash(rules, library, override: bool = False) -> None:
    """The rule `topofind rules` and `apply` follow (through `load_rules`), for `check` and
    `verify`: a rule may not take the name of a loaded rule unless ``override``.

    Raises
    ------
    DslSemanticError
        At the new rule, naming the file that defines the name already.
    """
    from topofind.grammar.errors import DslSemanticError

    for rule in rules:
        previous = library.get(rule.name)
        if previous is not None and not override:
            span = previous.rule.span
            if os.path.realpath(span.path) == os.path.realpath(rule.span.path):
                continue  # the file that defines the loaded rule itself
            raise DslSemanticError.at(rule.span, f"rule '{rule.name}' is already defined in {span.path} (at {span}); "
                                                 "pass --override to let it replace that rule")


def read_mesh(path, allow_polygons: bool = False):
    """A coarse mesh from a file; unless ``allow_polygons`` (for `topofind info`, which reports
    problems), it must pass the validity check `topofind info` applies, or it is refused here."""
    from topofind.engine.validity import problems
    from topofind.formats import read_mesh as _read

    mesh = _read(path, allow_polygons=allow_polygons)
    if not allow_polygons:
        found = problems(mesh)
        if found:
            more = f" (and {len(found) - 1} more: topofind info {path})" if len(found) > 1 else ""
            raise InputError(f"{path}: not a valid coarse quad mesh: {found[0].message}{more}")
    return mesh


def write_mesh(mesh, path):
    from topofind.formats import write_mesh as _write

    try:
        _write(mesh, path)
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None


def add_rules_dir_argument(parser) -> None:
    parser.add_argument(
        "--rules-dir", action="append", default=[], metavar="DIR",
        help="a folder of .rule files loaded after the built-in library (repeatable)",
    )
    parser.add_argument(
        "--override", action="store_true",
        help="let rules of --rules-dir replace built-in rules of the same name",
    )


def add_force_argument(parser) -> None:
    parser.add_argument(
        "--force", action="store_true",
        help="overwrite an existing output even if it is a file of another kind",
    )


# ------------------------------------------------------------------------------ output guard
#
# Every command checks its outputs before it starts any work: an output that is one of its
# inputs (the same file, a hard or symbolic link), a folder that cannot be written, or an
# existing file of another kind is refused with one line (exit 2), and nothing is touched.

#: what an existing file may be for each kind of output (see `file_kind`)
KINDS = {
    "coarse": ("topofind coarse mesh", "COMPAS mesh", "OBJ mesh"),
    "dense": ("topofind dense mesh", "OBJ mesh"),
    "pattern": ("topofind pattern", "OBJ mesh"),
    "mesh": ("topofind dense mesh", "topofind pattern", "mesh JSON"),
    "drawing": ("PNG image", "SVG drawing"),
    "3dm": ("Rhino .3dm file",),
}


class Output:
    """An output of a command: ``path`` given by ``option``, of ``kind`` (a key of `KINDS`, or
    ``"folder"``). A folder output may name, by ``members`` (a regular expression), the files a
    command writes into it, which must not be inputs either."""

    def __init__(self, path, option: str, kind: str, members: str | None = None):
        self.path, self.option, self.kind, self.members = path, option, kind, members


def guard_outputs(inputs, outputs, force: bool = False) -> None:
    """Refuse, before any work, outputs that would destroy an input or cannot be written.

    Parameters
    ----------
    inputs : iterable of path or None
        The files the command reads (``None`` entries are skipped).
    outputs : iterable of Output
        Entries whose ``path`` is ``None`` are skipped.
    force : bool
        Allow overwriting an existing file of another kind (never an input).

    Raises
    ------
    InputError
        Naming the option, the path and what is wrong.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> mesh = os.path.join(d, "m.json")
    >>> _ = open(mesh, "w").write('{"format": "topofind/coarse-mesh"}')
    >>> os.link(mesh, os.path.join(d, "link.json"))
    >>> guard_outputs([mesh], [Output(os.path.join(d, "link.json"), "-o", "coarse")])
    Traceback (most recent call last):
    ...
    topofind.errors.InputError: -o ...link.json: is the input ...m.json (the same file); choose another output
    >>> guard_outputs([mesh], [Output(mesh, "--draw", "drawing")], force=True)
    Traceback (most recent call last):
    ...
    topofind.errors.InputError: --draw ...m.json: is the input ...m.json (the same file); choose another output
    >>> guard_outputs([mesh], [Output(os.path.join(d, "new", "x.json"), "-o", "dense")])
    """
    inputs = [os.fspath(p) for p in inputs if p]
    for out in outputs:
        if out.path is None:
            continue
        path = os.fspath(out.path)
        _refuse_inputs(out, path, inputs)
        _refuse_unwritable(out, path)
        if not force and out.kind != "folder":
            _refuse_other_kind(out, path)


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def _refuse_inputs(out: Output, path: str, inputs: list[str]) -> None:
    for inp in inputs:
        if os.path.exists(path) and _same_file(path, inp):
            raise InputError(f"{out.option} {path}: is the input {inp} (the same file); choose another output")
        if out.kind == "folder" and out.members and os.path.isdir(path):
            folder, name = os.path.split(os.path.realpath(inp))
            if _same_file(folder, path) and re.fullmatch(out.members, name):
                raise InputError(f"{out.option} {path}: would overwrite the input {inp}; choose another folder")


def _refuse_unwritable(out: Output, path: str) -> None:
    if out.kind == "folder":
        if os.path.exists(path) and not os.path.isdir(path):
            raise InputError(f"{out.option} {path}: exists and is not a folder")
        start = path
    else:
        if os.path.isdir(path):
            raise InputError(f"{out.option} {path}: is a folder, not a file")
        start = os.path.dirname(os.path.abspath(path))
    folder = os.path.abspath(start)
    while not os.path.exists(folder):  # missing folders are made when the output is written
        folder = os.path.dirname(folder)
    what = "output folder" if out.kind == "folder" else "output"
    if not os.path.isdir(folder):
        raise InputError(f"{out.option} {path}: cannot make the {what} there: {folder} is not a folder")
    try:  # a probe, not os.access: it sees read-only mounts, /proc and root's permissions alike
        fd, probe = tempfile.mkstemp(prefix=".topofind-probe-", dir=folder)
    except OSError as exc:
        raise InputError(f"{out.option} {path}: cannot write the {what} in {folder}: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(probe)


def _refuse_other_kind(out: Output, path: str) -> None:
    if not os.path.isfile(path):
        return
    kind = file_kind(path)
    if kind is not None and kind not in KINDS[out.kind]:
        raise InputError(f"{out.option} {path}: exists and is {_article(kind)}, not "
                         f"{' or '.join(_article(k) for k in KINDS[out.kind])}; use --force to replace it")


def _article(kind: str) -> str:
    return ("an " if kind[0] in "AEIOU" else "a ") + kind


def file_kind(path) -> str | None:
    """What an existing file holds, by its content: ``None`` for an empty file.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> def kind(text):
    ...     p = os.path.join(d, "f")
    ...     _ = open(p, "w").write(text)
    ...     return file_kind(p)
    >>> kind('{"format": "topofind/dense-mesh", "vertices": []}'), kind('{"outer": [[0, 0]]}')
    ('topofind dense mesh', 'domain JSON')
    >>> kind("# mesh\\nv 0 0 0\\nf 1 2 3\\n"), kind(""), kind("hello")
    ('OBJ mesh', None, 'file of another kind')
    """
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096)
            if not head:
                return None
            if head.startswith(b"\x89PNG"):
                return "PNG image"
            if head.startswith(b"3D Geometry File Format"):
                return "Rhino .3dm file"
            if b"<svg" in head:
                return "SVG drawing"
            fh.seek(0)
            data = fh.read()
    except OSError:
        return "file that cannot be read"
    try:
        obj = json.loads(data)
    except (ValueError, RecursionError):
        return "OBJ mesh" if _looks_like_obj(head) else "file of another kind"
    return _json_kind(obj)


_FORMAT_NAMES = {"topofind/coarse-mesh": "topofind coarse mesh", "topofind/dense-mesh": "topofind dense mesh",
                 "topofind/pattern": "topofind pattern", "topofind/pattern-result": "topofind pattern"}


def _json_kind(obj) -> str:
    if not isinstance(obj, dict):
        return "JSON file of another kind"
    fmt = obj.get("format")
    if fmt in _FORMAT_NAMES:
        return _FORMAT_NAMES[fmt]
    if "dtype" in obj or ("vertex" in obj and "face" in obj):
        return "COMPAS mesh"
    if isinstance(obj.get("vertices"), list) and isinstance(obj.get("faces"), list):
        return "mesh JSON"
    if "outer" in obj or "boundary" in obj:
        return "domain JSON"
    return "JSON file of another kind"


def _looks_like_obj(head: bytes) -> bool:
    lines = [ln.split(None, 1)[0] for ln in head.decode("utf-8", "replace").splitlines() if ln.strip()]
    words = {"v", "vt", "vn", "f", "l", "o", "g", "s", "mtllib", "usemtl"}
    return bool(lines) and all(w.startswith("#") or w in words for w in lines[:-1] or lines)


class ProgressBar:
    """A rich progress display on stderr when ``enabled``, else nothing: the commands' shared frame.

    One line per task: its label (``label``, a rich format of the task), a bar, done of total,
    a ``note`` field and the time elapsed. Subclasses add tasks to `bar` and update them.
    """

    def __init__(self, enabled: bool, label: str = "{task.description}") -> None:
        self.enabled = enabled
        self.bar = None
        if enabled:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self.bar = Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[note]}"),
                                TimeElapsedColumn(), transient=False)

    def __enter__(self):
        if self.enabled:
            self.bar.__enter__()
        return self

    def __exit__(self, *exc):
        if self.enabled:
            self.bar.__exit__(*exc)
