"""An enumeration's folder: results streamed as they are found, a checkpoint to resume from.

Layout of ``DIR``::

    state.json              the run (sequence, start certificate) and the last checkpoint
    start.json              the start mesh: its attributes (curved edges, ...) are kept here once
    index.jsonl             one line per result: sequence (with sites), certificate, vef, census
    result-00000.json ...   the results (topofind JSON), in the order they were found; the
                            start's attributes that a result shares are named in its
                            ``attributes_from`` (reading it merges them back from start.json)
    levels/level-K.jsonl    the frontier of each level before the last (sequence, certificate, mesh)

Each result file is written atomically (beside, then renamed) before its index line; the checkpoint (written at frontier
mesh boundaries, at most twice a second, and at every stop) says how many lines of each file
are on record. After a Ctrl-C the folder is consistent up to the checkpoint, and `FolderSink`
with ``resume=True`` truncates whatever was written after it and carries on from there.

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> from topofind.engine.enumeration import enumerate_sequence
>>> out = pathlib.Path(tempfile.mkdtemp()) / "g"
>>> sink = FolderSink(out, topology_0(), "G")
>>> result = enumerate_sequence(topology_0(), "G", builtin_library(), sink=sink)
>>> len((out / "index.jsonl").read_text().splitlines()), len(list(out.glob("result-*.json")))
(7, 7)
"""

from __future__ import annotations

import json
import os
import shutil
import time
from pathlib import Path
from typing import Iterator

from topofind.engine.canonical import certificate
from topofind.engine.mesh import QuadMesh
from topofind.errors import InputError
from topofind.formats.topofind_json import mesh_json

__all__ = ["FolderSink", "LevelEncoding", "SampleFolder", "SharedAttributes", "is_enumeration_folder"]

STATE = "state.json"
_MISSING = object()
START = "start.json"


class SharedAttributes:
    """The start mesh's attribute values, which the results carry unchanged: kept once.

    A result is a copy of the start with rules applied, and a copy shares its attribute values
    (the British Museum's start carries 100 kB of curved edge polylines). Written into every
    result and every frontier line, they made `G-G-G` write 2 GB, and encoding them cost more
    than the attempts. A result file names them in ``attributes_from`` (``DIR/start.json`` keeps
    them: reading the file merges them back), a frontier line lists them, and `attach` puts the
    start's own values back on read.

    Examples
    --------
    >>> start = {"curves": {"0-1": [[0, 0], [1, 0]]}}
    >>> shared = SharedAttributes(start)
    >>> attributes = {"history": "G@(0,1)", **start}
    >>> shared.strip(attributes), attributes
    (['curves'], {'history': 'G@(0,1)'})
    """

    def __init__(self, attributes: dict | None = None) -> None:
        self.values = dict(attributes or {})

    def names(self, attributes: dict) -> list[str]:
        """The attributes whose value is the start's own object (a rule did not replace it)."""
        values = self.values
        return [k for k, v in attributes.items() if values.get(k, _MISSING) is v]

    def strip(self, attributes: dict) -> list[str]:
        """Remove the shared values from ``attributes`` (in place); return their names."""
        names = self.names(attributes)
        for name in names:
            del attributes[name]
        return names

    def attach(self, mesh: QuadMesh, names) -> QuadMesh:
        """Put the start's values of ``names`` back into the mesh's attributes."""
        for name in names:
            mesh.attributes[name] = self.values[name]
        return mesh


def is_enumeration_folder(path: Path) -> bool:
    return (path / STATE).is_file() or (path / "index.jsonl").is_file()


class FolderSink:
    """Streams an enumeration into a folder (see the module docstring for the layout).

    Parameters
    ----------
    folder : path
    mesh : QuadMesh
        The start (its certificate is kept, so a resume from another mesh is refused).
    sequence : str
    resume : bool
        Continue the run recorded in the folder.
    fresh : bool
        Empty an existing enumeration folder first.

    Raises
    ------
    InputError
        If the folder exists and neither ``resume`` nor ``fresh`` is given, if ``fresh`` is given
        for a folder that is not an enumeration's, or if ``resume`` finds another run.
    """

    def __init__(self, folder, mesh: QuadMesh, sequence: str, resume: bool = False, fresh: bool = False,
                 options: dict | None = None) -> None:
        self.folder = Path(folder)
        self.spec = {"sequence": str(sequence), "start": certificate(mesh), **(options or {})}
        self.shared = SharedAttributes(mesh.attributes)
        self.resume_state: dict | None = None
        self._prepare(resume, fresh)
        _keep_start(self.folder, mesh, resume)
        self._handles: dict[int, object] = {}
        self._encodings: dict[int, LevelEncoding] = {}
        self.counts: dict[int, int] = {}
        self._state: dict | None = None
        self._written_at = 0.0
        self._last_level: int | None = None
        self.done = False

    def _prepare(self, resume: bool, fresh: bool) -> None:
        f = self.folder
        if f.exists() and not f.is_dir():
            raise InputError(f"{f}: exists and is not a folder")
        exists = f.is_dir() and any(f.iterdir())
        if exists and resume:
            state = self._read_state()
            if state.get("spec", {}).get("sequence") != self.spec["sequence"] or state["spec"].get("start") != self.spec["start"]:
                raise InputError(
                    f"{f}: --resume: the folder holds the run of {state.get('spec', {}).get('sequence')!r} "
                    f"from another start or sequence; use --fresh to start over"
                )
            if state.get("done"):
                raise InputError(f"{f}: --resume: that run is finished (exhaustive); nothing to resume")
            self.resume_state = state.get("checkpoint")
            return
        if exists and not fresh:
            raise InputError(f"{f}: the output folder exists; give --resume to continue it or --fresh to replace it")
        if exists and fresh:
            if not is_enumeration_folder(f):
                raise InputError(f"{f}: --fresh: not an enumeration folder (no {STATE}); remove it yourself")
            shutil.rmtree(f)
        if resume and not exists:
            raise InputError(f"{f}: --resume: nothing to resume there")
        (f / "levels").mkdir(parents=True, exist_ok=True)

    def _read_state(self) -> dict:
        try:
            return json.loads((self.folder / STATE).read_text())
        except (OSError, ValueError) as exc:
            raise InputError(f"{self.folder / STATE}: cannot resume: {exc}") from None

    # ---------------------------------------------------------------- the sink protocol

    def _path(self, index: int, last: bool) -> Path:
        return self.folder / "index.jsonl" if last else self.folder / "levels" / f"level-{index}.jsonl"

    def start_level(self, index: int, last: bool) -> set:
        """Open level ``index`` (truncated to the checkpoint when resuming); its certificates so far."""
        keep = 0
        if self.resume_state and index < len(self.resume_state["levels"]):
            keep = self.resume_state["levels"][index]["distinct"] if index <= self.resume_state["level"] else 0
        path = self._path(index, last)
        seen, lines = set(), []
        if path.exists():
            with open(path, encoding="utf-8") as fh:
                for line in fh:
                    if len(lines) >= keep:
                        break
                    lines.append(line)
                    seen.add(json.loads(line)["certificate"])
        with open(path, "w", encoding="utf-8") as fh:
            fh.writelines(lines)
        if last:
            for p in self.folder.glob("result-*.json"):
                if int(p.stem.split("-")[1]) >= len(lines):
                    p.unlink()
            self._last_level = index
        self._handles[index] = open(path, "a", encoding="utf-8")
        self._encodings[index] = LevelEncoding(last)
        self.counts[index] = len(lines)
        return seen

    def add(self, index: int, last: bool, result, mesh: QuadMesh) -> None:
        self.add_encoded(index, last, result, self._encodings[index].encode(result, mesh, self.shared))

    def worker_encoding(self, index: int, last: bool):
        """``(encode, context)`` for parallel workers: they send a level's text, not its meshes.

        ``context(parent)``, here, names the parent's attributes that are the start's values;
        ``encode(result, mesh, parent, context)``, in a worker, gives what `add_encoded` writes:
        the same text as `add` (`LevelEncoding`).
        """
        return LevelEncoding(last), self._shared_names

    def _shared_names(self, parent: QuadMesh) -> list[str]:
        return self.shared.names(parent.attributes)

    def add_encoded(self, index: int, last: bool, result, encoded: tuple) -> None:
        """Write a result encoded by `LevelEncoding`: its file, then its line, numbered here."""
        data, line = encoded
        fh = self._handles[index]
        n = self.counts[index]
        if last:
            _write_atomic(self.folder / f"result-{n:05d}.json", data)
        fh.write(f'{{"n": {n}, {line[1:]}\n')  # json.dumps({"n": n, **record}): "n" first
        fh.flush()
        self.counts[index] = n + 1

    def checkpoint(self, state: dict, force: bool = False) -> None:
        self._state = state
        now = time.monotonic()
        if force or now - self._written_at >= 0.5:
            self._write_state()
            self._written_at = now

    def frontier(self, index: int) -> Iterator[tuple[str, QuadMesh]]:
        from topofind.formats.topofind_json import mesh_from_dict

        with open(self._path(index, False), encoding="utf-8") as fh:
            for line in fh:
                rec = json.loads(line)
                mesh = mesh_from_dict(rec["mesh"], f"{self.folder}/levels/level-{index}.jsonl")
                yield rec["sequence"], self.shared.attach(mesh, rec.get("shared_attributes", ()))

    def level_size(self, index: int) -> int:
        if index in self.counts:
            return self.counts[index]
        with open(self._path(index, False), encoding="utf-8") as fh:
            return sum(1 for _ in fh)

    def clear_level(self, index: int, last: bool) -> None:
        """Empty a level (and its result files), to write it again from the start."""
        self._handles.pop(index).close()
        saved, self.resume_state = self.resume_state, None
        self.start_level(index, last)
        self.resume_state = saved

    def record_summary(self, summary: dict) -> None:
        """Keep the run's summary in state.json (after an estimate, say)."""
        self.summary = summary
        self._write_state()

    def finish(self, enumeration) -> None:
        self.done = enumeration.exhaustive
        self.summary = enumeration.summary()
        self.close()

    def close(self) -> None:
        """Write the last checkpoint and close the files (also after a Ctrl-C)."""
        for fh in self._handles.values():
            fh.close()
        self._handles.clear()
        self._write_state()

    def _write_state(self) -> None:
        from topofind.formats.atomic import write_json_atomic

        for fh in self._handles.values():
            fh.flush()
        data = {"spec": self.spec, "checkpoint": self._state, "done": self.done}
        if getattr(self, "summary", None):
            data["summary"] = self.summary
        write_json_atomic(self.folder / STATE, data)


class LevelEncoding:
    """A level's results as the folder's text, the start's attribute values named, not repeated.

    The last level's result is a topofind JSON file (its ``history`` and ``certificate`` set as
    attributes) and an ``index.jsonl`` record; an earlier level's, a frontier record with the
    mesh. A record leaves out its number ``n``, which `FolderSink.add_encoded` puts first. Small
    and picklable: parallel workers encode their results with it (`parallel.explore_task`), so
    the run's process only writes, and the text is the serial run's (which uses it too).

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> from topofind.engine.enumeration import Result
    >>> mesh = grid(1, 1)
    >>> mesh.attributes["curves"] = curves = {"0-1": [[0, 0], [1, 0]]}
    >>> result = Result("G@(0,1)", "c0ffee", (4, 4, 1), {"interior": {}, "boundary": {}})
    >>> data, record = LevelEncoding(True).encode(result, mesh, SharedAttributes({"curves": curves}))
    >>> json.loads(data)["attributes_from"], record[:28]
    ({'file': 'start.json', 'names': ['curves']}, '{"sequence": "G@(0,1)", "cer')
    """

    def __init__(self, last: bool) -> None:
        self.last = last
        self.vertex_texts: dict = {}  # `mesh_json`'s: results share most of their parent's vertices

    def __getstate__(self) -> dict:
        return {"last": self.last, "vertex_texts": {}}

    def encode(self, result, mesh: QuadMesh, shared: SharedAttributes) -> tuple[bytes | None, str]:
        """``(the result file's bytes, or None before the last level; the record without n)``."""
        if self.last:
            mesh.attributes["history"] = result.sequence
            mesh.attributes["certificate"] = result.certificate
            return _result_text(mesh, shared, self.vertex_texts).encode(), json.dumps(result.as_dict())
        # the start's attributes are not repeated on every line: `FolderSink.frontier` puts them back
        attributes = dict(mesh.attributes)
        names = shared.strip(attributes)
        text = mesh_json(mesh, attributes, vertex_texts=self.vertex_texts)
        return None, f'{json.dumps(result.as_dict())[:-1]}, "mesh": {text}, "shared_attributes": {json.dumps(names)}}}'

    def __call__(self, result, mesh: QuadMesh, parent: QuadMesh, names) -> tuple[bytes | None, str]:
        """`encode` in a worker: ``names`` are the parent's attributes that are the start's values
        (`SharedAttributes.names`, in the run's process); a result shares them if it holds the
        parent's own objects."""
        theirs = parent.attributes
        return self.encode(result, mesh, SharedAttributes({name: theirs[name] for name in names}))


def _result_text(mesh: QuadMesh, shared: SharedAttributes, vertex_texts: dict | None = None) -> str:
    """A result's topofind JSON, the start's attribute values named, not repeated (`SharedAttributes`)."""
    attributes = dict(mesh.attributes)
    names = shared.strip(attributes)
    more = {"attributes_from": {"file": START, "names": names}} if names else None
    return mesh_json(mesh, attributes, more, vertex_texts)


def _keep_start(folder: Path, start: QuadMesh, resume: bool) -> None:
    """``folder/start.json``: the start, whose attributes the results name (checked on a resume)."""
    from topofind.formats.topofind_json import write_mesh_json

    path = folder / START
    if resume and path.is_file():
        from topofind.formats.readers import load_json

        if load_json(path).get("attributes") != json.loads(json.dumps(start.attributes)):
            raise InputError(f"{folder}: --resume: the start's attributes differ from {path}'s; use --fresh to start over")
        return
    write_mesh_json(start, path)


def _write_atomic(path: Path, data: bytes) -> None:
    """Write beside, then rename: a reader (or a resume) never sees half a file.

    No fsync per result (`topofind.formats.atomic` does one, which costs more than an attempt on
    a busy disk): the checkpoint, fsynced, is what a resume trusts, and it is written after the
    results it counts. Plain `os` calls: half the time of ``Path.write_text`` (0.08 ms against
    0.15 ms for a 5 kB result, measured on 3,000 files), in the run's process.
    """
    tmp = path.with_name(f".{path.name}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
    finally:
        os.close(fd)
    os.replace(tmp, path)


class SampleFolder:
    """``DIR/sample/``: results drawn at random (`enumeration.sample_sequence`), streamed the same way.

    An exhaustive run of a long sequence writes its results only at its last level; the sample
    puts valid results on disk within seconds, and stays as the answer when a budget cuts the run
    before its last level.
    """

    def __init__(self, folder, start: QuadMesh | None = None) -> None:
        self.folder = Path(folder)
        self.shared = SharedAttributes(start.attributes if start is not None else None)
        if self.folder.exists():
            shutil.rmtree(self.folder)
        self.folder.mkdir(parents=True)
        if start is not None:
            _keep_start(self.folder, start, False)
        self.count = 0
        self.seen: set = set()
        self._index = open(self.folder / "index.jsonl", "a", encoding="utf-8")

    def add(self, result, mesh: QuadMesh) -> bool:
        """Write a result unless its certificate is already in the sample; True if written."""
        if result.certificate in self.seen:
            return False
        self.seen.add(result.certificate)
        mesh.attributes["history"] = result.sequence
        mesh.attributes["certificate"] = result.certificate
        _write_atomic(self.folder / f"result-{self.count:05d}.json", _result_text(mesh, self.shared).encode())
        self._index.write(json.dumps({"n": self.count, **result.as_dict()}) + "\n")
        self._index.flush()
        self.count += 1
        return True

    def close(self) -> None:
        self._index.close()
