"""The frame model JSON file: a contract in SI units (m, N, Pa, kg/m³).

::

    {"nodes": [[x, y, z], ...],
     "elements": [[i, j], ...],
     "section": {"D": 0.3, "t": 0.01},
     "material": {"E": 2.1e11, "G": 8.077e10, "rho": 7850, "fy": 3.55e8},
     "supports": [[node, ux, uy, uz, rx, ry, rz], ...],      # 1 = fixed, 0 = free
     "loads": [[node, Fx, Fy, Fz, Mx, My, Mz], ...]}

``nodes``, ``elements`` and ``section`` are required; ``material`` defaults to S355
(E = 210 GPa, G = 81 GPa, ρ = 7850 kg/m³, fy = 355 MPa) and ``supports`` / ``loads`` to none.
Node indices are 0-based. Rows for the same node are merged (supports) or added (loads). Any other
key is an error, and every error names the key (and row) at fault.

Examples
--------
>>> m = parse_frame_model({"nodes": [[0, 0, 0], [2, 0, 0]], "elements": [[0, 1]],
...                        "section": {"D": 0.1, "t": 0.005}, "supports": [[0, 1, 1, 1, 1, 1, 1]],
...                        "loads": [[1, 0, 0, -1000, 0, 0, 0]]})
>>> m.n_nodes, m.material.fy
(2, 355000000.0)
>>> parse_frame_model({"nodes": [[0, 0, 0]], "elements": [], "section": {}, "colour": "red"})
Traceback (most recent call last):
...
topofind.errors.InputError: model: unknown key 'colour' (expected nodes, elements, section, material, supports, loads)
>>> parse_frame_model({"nodes": [[0, 0, 0], [1, 0, 0]], "elements": [[0, 2]], "section": {"D": 0.1, "t": 0.01}})
Traceback (most recent call last):
...
topofind.errors.InputError: model: elements[0]: unknown node 2 (there are 2 nodes)
"""

from __future__ import annotations

import math
import os

import numpy as np

from topofind.errors import InputError

from .frame import FrameModel
from .sections import CHS, S355, Material

__all__ = ["MODEL_KEYS", "parse_frame_model", "read_frame_model", "frame_model_to_dict", "write_frame_model"]

MODEL_KEYS = ("nodes", "elements", "section", "material", "supports", "loads")
REQUIRED = ("nodes", "elements", "section")
SECTION_KEYS = ("D", "t")
MATERIAL_KEYS = ("E", "G", "rho", "fy")


def _is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_int(v) -> bool:
    return (isinstance(v, int) and not isinstance(v, bool)) or (isinstance(v, float) and v.is_integer())


def _keys(value: dict, allowed, required, where: str, prefix: str = "") -> None:
    """Check that every key of ``value`` is allowed and every required key is present (``prefix`` goes
    before a key in the messages)."""
    for k in value:
        if k not in allowed:
            raise InputError(f"{where}: unknown key '{prefix}{k}' (expected {', '.join(allowed)})")
    for k in required:
        if k not in value:
            raise InputError(f"{where}: missing key '{prefix}{k}'")


def _object(value, key: str, allowed, required, where: str) -> dict:
    if not isinstance(value, dict):
        raise InputError(f"{where}: {key}: expected an object, got {type(value).__name__}")
    _keys(value, allowed, required, where, f"{key}.")
    for k in required:
        if not _is_num(value[k]):
            raise InputError(f"{where}: {key}.{k}: expected a number, got {value[k]!r}")
    return value


def _rows(value, key: str, width: int, where: str, kinds: str) -> list:
    """Check a list of fixed-width rows; ``kinds`` is a type letter per column: i(nt), n(umber), f(lag)."""
    if not isinstance(value, list):
        raise InputError(f"{where}: {key}: expected a list, got {type(value).__name__}")
    for r, row in enumerate(value):
        if not isinstance(row, list) or len(row) != width:
            raise InputError(f"{where}: {key}[{r}]: expected a list of {width} values, got {row!r}")
        for c, (v, kind) in enumerate(zip(row, kinds)):
            ok = _is_num(v) and (kind == "n" or _is_int(v)) and (kind != "f" or v in (0, 1))
            if not ok:
                what = {"i": "an integer index", "n": "a number", "f": "0 or 1"}[kind]
                raise InputError(f"{where}: {key}[{r}][{c}]: expected {what}, got {v!r}")
    return value


def parse_frame_model(data, source: str = "model") -> FrameModel:
    """A `FrameModel` from the decoded JSON ``data``; errors name ``source`` and the key at fault."""
    where = source
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a JSON object with keys {', '.join(MODEL_KEYS)}")
    _keys(data, MODEL_KEYS, REQUIRED, where)
    nodes = _rows(data["nodes"], "nodes", 3, where, "nnn")
    if not nodes:
        raise InputError(f"{where}: nodes: expected at least one node")
    n = len(nodes)
    elements = _rows(data["elements"], "elements", 2, where, "ii")
    if not elements:
        raise InputError(f"{where}: elements: expected at least one element")
    for r, (i, j) in enumerate(elements):
        for v in (i, j):
            if not 0 <= v < n:
                raise InputError(f"{where}: elements[{r}]: unknown node {int(v)} (there are {n} nodes)")
    sec = _object(data["section"], "section", SECTION_KEYS, SECTION_KEYS, where)
    if "material" in data:
        mat = _object(data["material"], "material", MATERIAL_KEYS, MATERIAL_KEYS, where)
    else:
        mat = S355.to_dict()
    supports = _rows(data.get("supports", []), "supports", 7, where, "iffffff")
    loads = _rows(data.get("loads", []), "loads", 7, where, "innnnnn")
    for key, rows in (("supports", supports), ("loads", loads)):
        for r, row in enumerate(rows):
            if not 0 <= row[0] < n:
                raise InputError(f"{where}: {key}[{r}]: unknown node {int(row[0])} (there are {n} nodes)")
    try:
        section = CHS(float(sec["D"]), float(sec["t"]))
        material = Material(**{k: float(mat[k]) for k in MATERIAL_KEYS})
        return FrameModel(
            np.array(nodes, dtype=float), np.array(elements, dtype=np.int64), section, material,
            supports=np.array(supports, dtype=float).reshape(-1, 7),
            loads=np.array(loads, dtype=float).reshape(-1, 7),
        )
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def read_frame_model(path: str | os.PathLike) -> FrameModel:
    """Read a frame model JSON file (see the module docstring for the format)."""
    from topofind.formats.readers import load_json

    return parse_frame_model(load_json(path, "frame model file", style="plain"), str(path))


def frame_model_to_dict(model: FrameModel) -> dict:
    """The JSON-ready dict of ``model`` (supports and loads only for the nodes that have them).

    >>> from topofind.examples.domes import shallow_dome_grid
    >>> d = frame_model_to_dict(shallow_dome_grid(2))
    >>> sorted(d), len(d["supports"]), d["loads"]
    (['elements', 'loads', 'material', 'nodes', 'section', 'supports'], 8, [[4, 0.0, 0.0, -10000.0, 0.0, 0.0, 0.0]])
    """
    sup = np.flatnonzero(model.supports.any(axis=1))
    lod = np.flatnonzero((model.loads != 0).any(axis=1))
    return {
        "nodes": model.nodes.tolist(),
        "elements": model.elements.tolist(),
        "section": model.section.to_dict(),
        "material": model.material.to_dict(),
        "supports": [[int(i), *model.supports[i].astype(int).tolist()] for i in sup],
        "loads": [[int(i), *model.loads[i].tolist()] for i in lod],
    }


def write_frame_model(model: FrameModel, path: str | os.PathLike) -> None:
    """Write ``model`` as frame model JSON, atomically (full float precision)."""
    from topofind.formats.atomic import write_json_atomic

    try:
        write_json_atomic(path, frame_model_to_dict(model))
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
