"""Stage results cached by a content hash of their inputs: a re-run recomputes only what changed.

A key is the SHA-256 of the canonical JSON of everything a stage's result depends on (its task,
the rule files, the surface and domain files, topofind's version). Entries are pickles written
atomically (temporary file + rename), so an interrupted run leaves only whole entries behind and
the next run resumes from them; an unreadable entry counts as missing.

Examples
--------
>>> import tempfile
>>> cache = StageCache(tempfile.mkdtemp())
>>> key = content_hash({"sequence": "G@(0,1)", "target_length": 1.5})
>>> cache.get(key) is None
True
>>> cache.put(key, {"C": 0.01}); cache.get(key)
{'C': 0.01}
>>> content_hash({"a": 1, "b": [1.0, 2]}) == content_hash({"b": [1.0, 2], "a": 1})
True
"""

from __future__ import annotations

import hashlib
import json
import pickle
from pathlib import Path

import numpy as np

from topofind.formats.atomic import atomic_write

__all__ = ["content_hash", "file_digest", "StageCache"]


def _plain(value):
    if isinstance(value, np.ndarray):
        return {"__array__": str(value.dtype), "shape": list(value.shape),
                "sha256": hashlib.sha256(np.ascontiguousarray(value).tobytes()).hexdigest()}
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating,)):
        return float(value)
    if isinstance(value, Path):
        return str(value)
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


class StageCache:
    """A folder of stage results, one pickle per key."""

    def __init__(self, folder):
        self.folder = Path(folder)

    def _path(self, key: str) -> Path:
        return self.folder / key[:2] / f"{key}.pkl"

    def get(self, key: str):
        path = self._path(key)
        try:
            with open(path, "rb") as fh:
                return pickle.load(fh)
        except FileNotFoundError:
            return None
        except Exception:  # a damaged entry is recomputed, never trusted
            return None

    def put(self, key: str, value) -> None:
        path = self._path(key)
        with atomic_write(path, "wb") as fh:
            pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
