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

A sized design's model (a study's ``frame-M1.json``, ...) also carries what sizing checked, so
that `topofind frame` reproduces the design's record (`DesignChecks`)::

     "load_cases": [{"name": "G", "self_weight": 1.0, "loads": [[node, Fx, ...], ...]}, ...],
     "combinations": [{"name": "SLS0", "factors": {"G": 1.0, "G'": 1.0, "S0": 1.0}}, ...],
     "checks": {"deflection_limit": 0.06, "deflection": "norm", "utilisation": "linear",
                "buckling_curve": "a"}

``self_weight`` is the multiple of the beams' own weight ρ g A(D) the case holds, applied as a
uniform load along each beam (as sizing applies it); ``loads`` the case's other nodal loads. A
combination named ``SLS…`` is checked for deflection, one named ``ULS…`` for utilisation and
buckling.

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
from dataclasses import dataclass

import numpy as np

from topofind.errors import InputError

from .frame import FrameModel
from .sections import CHS, S355, Material

__all__ = ["MODEL_KEYS", "DesignChecks", "parse_frame_model", "parse_design_checks", "read_frame_model",
           "read_frame_file", "frame_model_to_dict", "design_checks_to_dict", "evaluate_design_checks",
           "write_frame_model"]

MODEL_KEYS = ("nodes", "elements", "section", "material", "supports", "loads")
CHECK_KEYS = ("load_cases", "combinations", "checks")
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
    _keys({k: v for k, v in data.items() if k not in CHECK_KEYS}, MODEL_KEYS, REQUIRED, where)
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
    return read_frame_file(path)[0]


def read_frame_file(path: str | os.PathLike):
    """Read a frame model JSON file: ``(FrameModel, DesignChecks or None)``."""
    from topofind.formats.readers import load_json

    data = load_json(path, "frame model file", style="plain")
    model = parse_frame_model(data, str(path))
    return model, parse_design_checks(data, model, str(path))


@dataclass(frozen=True)
class DesignChecks:
    """What sizing checked a design's frame for: its load cases (`LoadCases`: nodal loads, the
    self-weight multiple per case, the combinations), the SLS deflection limit and measure, the
    ULS utilisation check and buckling curve."""

    cases: object
    deflection_limit: float = 0.060
    deflection: str = "norm"
    utilisation: str = "linear"
    buckling_curve: str = "a"


def _case_rows(nodal: np.ndarray) -> list:
    F = nodal.reshape(-1, 6)
    return [[int(i), *F[i].tolist()] for i in np.flatnonzero((F != 0).any(axis=1))]


def design_checks_to_dict(checks: DesignChecks) -> dict:
    """The JSON keys of ``checks`` (see the module docstring), to add to the model's dict."""
    c = checks.cases
    return {
        "load_cases": [{"name": name, "self_weight": float(c.self_weight[k]), "loads": _case_rows(c.nodal[:, k])}
                       for k, name in enumerate(c.names)],
        "combinations": [{"name": name, "factors": {c.names[k]: float(f) for k, f in enumerate(row) if f != 0}}
                         for name, row in zip(c.combination_names, c.combinations)],
        "checks": {"deflection_limit": checks.deflection_limit, "deflection": checks.deflection,
                   "utilisation": checks.utilisation, "buckling_curve": checks.buckling_curve},
    }


def parse_design_checks(data: dict, model: FrameModel, source: str = "model") -> DesignChecks | None:
    """The `DesignChecks` of a model's decoded JSON (None when it has none); errors name the key."""
    from .loads import LoadCases

    if not any(k in data for k in CHECK_KEYS):
        return None
    missing = [k for k in CHECK_KEYS if k not in data]
    if missing:
        raise InputError(f"{source}: {', '.join(CHECK_KEYS)} go together: missing {', '.join(missing)}")
    cases, combos, checks = data["load_cases"], data["combinations"], data["checks"]
    if not isinstance(cases, list) or not cases or not all(isinstance(c, dict) for c in cases):
        raise InputError(f"{source}: load_cases: expected a non-empty list of objects")
    n = model.n_nodes
    names = []
    nodal = np.zeros((6 * n, len(cases)))
    weight = np.zeros(len(cases))
    for k, case in enumerate(cases):
        where = f"load_cases[{k}]"
        _keys(case, ("name", "self_weight", "loads"), ("name",), source, f"{where}.")
        if not isinstance(case["name"], str) or case["name"] in names:
            raise InputError(f"{source}: {where}.name: expected a new case name, got {case['name']!r}")
        names.append(case["name"])
        if not _is_num(case.get("self_weight", 0.0)):
            raise InputError(f"{source}: {where}.self_weight: expected a number")
        weight[k] = float(case.get("self_weight", 0.0))
        for row in _rows(case.get("loads", []), f"{where}.loads", 7, source, "innnnnn"):
            if not 0 <= row[0] < n:
                raise InputError(f"{source}: {where}.loads: unknown node {int(row[0])} (there are {n} nodes)")
            nodal[6 * int(row[0]):6 * int(row[0]) + 6, k] += row[1:]
    if not isinstance(combos, list) or not all(isinstance(c, dict) for c in combos):
        raise InputError(f"{source}: combinations: expected a list of objects")
    C = np.zeros((len(combos), len(cases)))
    cnames = []
    for j, combo in enumerate(combos):
        where = f"combinations[{j}]"
        _keys(combo, ("name", "factors"), ("name", "factors"), source, f"{where}.")
        if not isinstance(combo["name"], str) or not combo["name"].startswith(("SLS", "ULS")):
            raise InputError(f"{source}: {where}.name: a combination is named SLS... or ULS..., not {combo['name']!r}")
        cnames.append(combo["name"])
        if not isinstance(combo["factors"], dict):
            raise InputError(f"{source}: {where}.factors: expected an object of case: factor")
        for case, f in combo["factors"].items():
            if case not in names or not _is_num(f):
                raise InputError(f"{source}: {where}.factors: {case!r}: expected a load case and a number")
            C[j, names.index(case)] = float(f)
    if not isinstance(checks, dict):
        raise InputError(f"{source}: checks: expected an object")
    _keys(checks, ("deflection_limit", "deflection", "utilisation", "buckling_curve"), (), source, "checks.")
    limit = checks.get("deflection_limit", 0.060)
    if not _is_num(limit) or limit <= 0:
        raise InputError(f"{source}: checks.deflection_limit: expected a positive number")
    return DesignChecks(LoadCases(nodal, weight, tuple(names), C, tuple(cnames)), float(limit),
                        str(checks.get("deflection", "norm")), str(checks.get("utilisation", "linear")),
                        str(checks.get("buckling_curve", "a")))


def design_problem(model: FrameModel, checks: DesignChecks):
    """The `DesignProblem` a sized model's checks describe (its load cases, combinations, limits)."""
    from .sizing import DesignProblem, Limits

    return DesignProblem(model.nodes, model.elements, supports=model.supports.astype(bool), t=model.section.t,
                         material=model.material, cases=checks.cases,
                         limits=Limits(deflection=checks.deflection_limit), deflection=checks.deflection,
                         utilisation=checks.utilisation, buckling_curve=checks.buckling_curve)


def evaluate_design_checks(model: FrameModel, checks: DesignChecks):
    """The model's section checked as sizing checks it: an `Evaluation` (the largest SLS deflection,
    the largest ULS utilisation, the smallest ULS buckling factor and each combination's value)."""
    return design_problem(model, checks).evaluate(model.section.D)


def frame_model_to_dict(model: FrameModel, checks: DesignChecks | None = None) -> dict:
    """The JSON-ready dict of ``model`` (supports and loads only for the nodes that have them).

    >>> from topofind.examples.domes import shallow_dome_grid
    >>> d = frame_model_to_dict(shallow_dome_grid(2))
    >>> sorted(d), len(d["supports"]), d["loads"]
    (['elements', 'loads', 'material', 'nodes', 'section', 'supports'], 8, [[4, 0.0, 0.0, -10000.0, 0.0, 0.0, 0.0]])
    """
    sup = np.flatnonzero(model.supports.any(axis=1))
    lod = np.flatnonzero((model.loads != 0).any(axis=1))
    out = {
        "nodes": model.nodes.tolist(),
        "elements": model.elements.tolist(),
        "section": model.section.to_dict(),
        "material": model.material.to_dict(),
        "supports": [[int(i), *model.supports[i].astype(int).tolist()] for i in sup],
        "loads": [[int(i), *model.loads[i].tolist()] for i in lod],
    }
    if checks is not None:
        out.update(design_checks_to_dict(checks))
    return out


def write_frame_model(model: FrameModel, path: str | os.PathLike) -> None:
    """Write ``model`` as frame model JSON, atomically (full float precision)."""
    from topofind.formats.atomic import write_json_atomic

    try:
        write_json_atomic(path, frame_model_to_dict(model))
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
