"""Stage results cached by a content hash of their inputs: a re-run recomputes only what changed.

A key is the SHA-256 of the canonical JSON of everything a stage's result depends on (its task,
the rule files, the surface and domain files, topofind's code). An entry is a file that cannot
execute anything when read, and cannot be trusted unverified:

* a first line ``topofind-cache <version>`` (an unknown version is not read);
* a second line, the SHA-256 of the rest (any changed byte is detected);
* the rest, an ``.npz`` archive read with ``allow_pickle=False``: the arrays of the result, and
  ``__json__``, the JSON of the rest of it (arrays replaced by references), with the key and the
  kind of result it holds.

An entry that fails any check (version, digest, archive, key, or the shape its reader expects) is
*damaged*: `StageCache.get` counts it in `StageCache.damaged` and answers None, so the stage is
recomputed and the entry rewritten. Entries are written atomically (temporary file + rename), so
an interrupted run leaves only whole entries behind.

Two runs on one folder share work: `StageCache.claim` takes a file lock (``flock``) per entry
while its stage is computed, so the other run waits for that entry instead of computing it again.
A lock dies with its process (even under SIGKILL): a killed run never leaves an entry locked.

Examples
--------
>>> import tempfile
>>> cache = StageCache(tempfile.mkdtemp())
>>> key = content_hash({"sequence": "G@(0,1)", "target_length": 1.5})
>>> cache.get(key, "metrics") is None
True
>>> cache.put(key, "metrics", {"C": 0.01, "faces": np.arange(4)}); cache.get(key, "metrics")
{'C': 0.01, 'faces': array([0, 1, 2, 3])}
>>> content_hash({"a": 1, "b": [1.0, 2]}) == content_hash({"b": [1.0, 2], "a": 1})
True
"""

from __future__ import annotations

import dataclasses
import errno
import hashlib
import io
import json
import os
from enum import Enum
from pathlib import Path

import numpy as np

from topofind.formats.atomic import atomic_write

__all__ = ["content_hash", "file_digest", "StageCache", "CACHE_VERSION", "encode", "decode"]

#: The entry format's version: a reader refuses (and recomputes) any other.
CACHE_VERSION = 2
_MAGIC = b"topofind-cache"


#: the types JSON takes as they are: a list of only these needs no walk (exact types: numpy's
#: scalars, a float64 among them, are converted)
_JSON_SCALARS = frozenset((bool, int, float, str, type(None)))


def is_plain_json_list(value) -> bool:
    """Whether ``value`` is a list of JSON scalars (coordinates, indices): one pass at C speed,
    instead of a call per element."""
    return type(value) is list and all(type(v) in _JSON_SCALARS for v in value)


def _plain(value):
    if is_plain_json_list(value):
        return value
    if isinstance(value, np.ndarray):
        return {"__array__": str(value.dtype), "shape": list(value.shape),
                "sha256": hashlib.sha256(np.ascontiguousarray(value).tobytes()).hexdigest()}
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating,)):
        return float(value)
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, Enum):
        return value.value
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def content_hash(value) -> str:
    """SHA-256 hex digest of the canonical JSON of ``value`` (dict keys sorted, arrays by content)."""
    text = json.dumps(_plain(value), sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def file_digest(path) -> str:
    """SHA-256 of a file's bytes (the contents, not the name, decide)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# ------------------------------------------------------------------------------- JSON + arrays


def encode(value, arrays: dict) -> object:
    """``value`` as JSON-able data, each numpy array moved into ``arrays`` under a reference.

    Dict keys must be strings (as in JSON); tuples become lists.

    >>> arrays = {}
    >>> encode({"X": np.zeros(2), "n": [1, (2, 3)]}, arrays), list(arrays)
    ({'X': {'__array__': 'a0'}, 'n': [1, [2, 3]]}, ['a0'])
    """
    if is_plain_json_list(value):
        return value
    if isinstance(value, np.ndarray):
        if value.dtype == object:
            raise TypeError("object arrays are not cached")
        name = f"a{len(arrays)}"
        arrays[name] = value
        return {"__array__": name}
    if isinstance(value, dict):
        if any(not isinstance(k, str) for k in value):
            raise TypeError("cached mappings have string keys")
        if "__array__" in value:
            raise TypeError("'__array__' is a reserved key")
        return {k: encode(v, arrays) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [encode(v, arrays) for v in value]
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"cannot cache a {type(value).__name__}")


def decode(data, arrays) -> object:
    """The inverse of `encode`."""
    if isinstance(data, dict):
        if set(data) == {"__array__"}:
            return arrays[data["__array__"]]
        return {k: decode(v, arrays) for k, v in data.items()}
    if isinstance(data, list):
        return [decode(v, arrays) for v in data]
    return data


class DamagedEntry(ValueError):
    """An entry that is not what it says: recomputed, never trusted."""


def _pack(key: str, kind: str, value) -> bytes:
    arrays: dict = {}
    meta = {"key": key, "kind": kind, "value": encode(value, arrays)}
    buf = io.BytesIO()
    text = json.dumps(meta, separators=(",", ":"), allow_nan=True).encode()
    np.savez(buf, __json__=np.frombuffer(text, np.uint8), **arrays)
    body = buf.getvalue()
    return b"%s %d\n%s\n" % (_MAGIC, CACHE_VERSION, hashlib.sha256(body).hexdigest().encode()) + body


def _unpack(blob: bytes, key: str, kind: str):
    head, _, rest = blob.partition(b"\n")
    if head != b"%s %d" % (_MAGIC, CACHE_VERSION):
        raise DamagedEntry(f"unknown header {head[:40]!r}")
    digest, _, body = rest.partition(b"\n")
    if hashlib.sha256(body).hexdigest().encode() != digest:
        raise DamagedEntry("content digest mismatch")
    try:
        with np.load(io.BytesIO(body), allow_pickle=False) as npz:
            arrays = {name: npz[name] for name in npz.files}
        meta = json.loads(arrays.pop("__json__").tobytes().decode())
    except (ValueError, OSError, KeyError, UnicodeDecodeError, EOFError) as exc:
        raise DamagedEntry(f"not a readable archive ({exc.__class__.__name__})") from None
    if not isinstance(meta, dict) or meta.get("key") != key or meta.get("kind") != kind:
        raise DamagedEntry("the entry is of another key or kind")
    return decode(meta["value"], arrays)


class StageCache:
    """A folder of stage results, one verified entry per key (see the module docstring).

    ``damaged`` counts the entries found damaged (and so recomputed) by this instance, each once.
    """

    def __init__(self, folder):
        self.folder = Path(folder)
        self._damaged: set[str] = set()
        self._locks: dict[str, int] = {}

    @property
    def damaged(self) -> int:
        return len(self._damaged)

    def _path(self, key: str) -> Path:
        return self.folder / key[:2] / f"{key}.entry"

    def get(self, key: str, kind: str, read=None):
        """The entry of ``key``, holding a result of ``kind``, passed through ``read`` (which
        raises ValueError, KeyError or TypeError on a wrong shape); None when absent or damaged."""
        path = self._path(key)
        try:
            blob = path.read_bytes()
        except FileNotFoundError:
            return None
        except OSError:
            self._damaged.add(key)
            return None
        try:
            value = _unpack(blob, key, kind)
            return read(value) if read is not None else value
        except (DamagedEntry, ValueError, KeyError, TypeError, IndexError, AttributeError):
            self._damaged.add(key)
            return None

    def put(self, key: str, kind: str, value) -> None:
        """Store ``value`` (JSON-able data and numpy arrays) under ``key``, atomically."""
        blob = _pack(key, kind, value)
        with atomic_write(self._path(key), "wb") as fh:
            fh.write(blob)

    # ----------------------------------------------------------------------------------- locks

    def claim(self, key: str) -> bool:
        """Take the lock of ``key`` for this run (True), or say that another run holds it (False).

        Claiming a key this instance holds already is True."""
        if key in self._locks:
            return True
        import fcntl

        path = self._path(key).with_suffix(".lock")
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                return False
            raise
        self._locks[key] = fd
        return True

    def release(self, key: str) -> None:
        """Let go of the lock of ``key`` (nothing when not held)."""
        fd = self._locks.pop(key, None)
        if fd is not None:
            os.close(fd)  # closing the descriptor drops the flock

    def release_all(self) -> None:
        for key in list(self._locks):
            self.release(key)
