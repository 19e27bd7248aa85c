"""The typed contracts of a study: what each stage of a design returns, and the design's record.

* `GeometryResult`: what the geometry stage gives (rules, dense mesh, relaxed pattern, metrics);
* `SizingResult`: one support condition of one design, sized (its fields are the one definition
  of a sizing result's keys: the cache, design.json and the table all read them from here);
* `DesignRecord`: one design of a study as the report shows it, the metrics and one
  `SizingResult` per support condition in a nested mapping (a condition's name never meets the
  record's own keys);
* `Status` plus a message, instead of one string carrying both.

Each converts to plain dicts only at the edges (the cache's JSON, design.json): ``to_dict`` and
``from_dict``; ``from_dict`` checks the shape it reads and raises `ValueError` when it is not the
contract (a damaged cache entry is then recomputed).

Examples
--------
>>> s = SizingResult("M1", Status.INFEASIBLE, "deflection still fails at D_max = 1 m")
>>> s.status_text
'infeasible: deflection still fails at D_max = 1 m'
>>> r = DesignRecord("7", "G@(0,1)", Status.OK, metrics={"C": 0.01}, conditions={"M1": s})
>>> r.with_outcome().status_text, r.value("C"), r.value("M1")
('partial: M1 infeasible: deflection still fails at D_max = 1 m', 0.01, None)
>>> DesignRecord.from_dict(r.to_dict()) == r
True
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

__all__ = ["Status", "GeometryResult", "SizingResult", "DesignRecord", "FABRICATION_METRICS",
           "RECORD_FORMAT", "RECORD_VERSION"]

#: The fabrication metrics a geometry stage measures (paper §4.2), in the table's order.
FABRICATION_METRICS = ("C", "S", "L", "L_relative")
RECORD_FORMAT = "topofind/design-record"
RECORD_VERSION = 1


class Status(Enum):
    """The outcome of a design or of one of its support conditions."""

    OK = "ok"
    PARTIAL = "partial"  # a design: some condition did not give a mass
    FAILED = "failed"  # a design or a stage: refused (its message says why)
    INFEASIBLE = "infeasible"  # a condition: no diameter up to D_max meets every constraint
    MECHANISM = "mechanism"  # a condition: the supports leave the frame free to move
    FOLDED = "folded"  # a design: faces of its relaxed pattern inverted in plan (cannot be built; not ranked)

    def text(self, message: str = "") -> str:
        """``"ok"``, or ``"kind: message"`` (the table's status cells)."""
        return f"{self.value}: {message}" if message else self.value


def _number(value) -> float | None:
    if value is None:
        return None
    x = float(value)
    return x if math.isfinite(x) else None


def _require(data: Any, keys, what: str) -> dict:
    if not isinstance(data, dict):
        raise ValueError(f"{what}: expected a mapping, got {type(data).__name__}")
    missing = [k for k in keys if k not in data]
    if missing:
        raise ValueError(f"{what}: missing {', '.join(missing)}")
    return data


def _array(value, dtype, ndim: int, what: str, width: int | None = None) -> np.ndarray:
    a = np.asarray(value, dtype=dtype)
    if a.ndim != ndim or (width is not None and a.shape[-1] != width):
        raise ValueError(f"{what}: expected a {ndim}-d array{f' of width {width}' if width else ''}, got shape {a.shape}")
    return a


# ------------------------------------------------------------------------------------ sizing


@dataclass
class SizingResult:
    """One support condition of one design, sized: the smallest CHS diameter meeting the SLS
    deflection, ULS utilisation and buckling limits, and the steel mass.

    ``mass`` [t] and ``model`` (the frame model JSON dict at ``D``) are None unless the status is
    OK; ``thrust_points`` are pattern vertex indices; ``per_combination`` holds each load
    combination's deflection [m], utilisation and buckling factor at ``D``.
    """

    condition: str
    status: Status
    message: str = ""
    mass: float | None = None
    D: float | None = None
    governing: str | None = None
    deflection: float | None = None
    utilisation: float | None = None
    buckling_factor: float | None = None
    evaluations: int = 0
    thrust_points: list = field(default_factory=list)
    per_combination: dict = field(default_factory=dict)
    model: dict | None = None
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.status is Status.OK

    @property
    def status_text(self) -> str:
        return self.status.text(self.message)

    def to_dict(self, model: bool = True) -> dict:
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out["status"] = self.status.value
        out["thrust_points"] = [int(i) for i in self.thrust_points]
        if not model:
            out.pop("model")
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "SizingResult":
        names = [f.name for f in dataclasses.fields(cls)]
        _require(data, ("condition", "status"), "sizing result")
        unknown = set(data) - set(names)
        if unknown:
            raise ValueError(f"sizing result: unknown keys {sorted(unknown)}")
        kw = dict(data)
        kw["status"] = Status(data["status"])
        for k in ("mass", "D", "deflection", "utilisation", "buckling_factor"):
            if k in kw:
                kw[k] = _number(kw[k])
        kw["evaluations"] = int(kw.get("evaluations", 0))
        kw["thrust_points"] = [int(i) for i in np.asarray(kw.get("thrust_points", []), np.int64).reshape(-1)]
        if not isinstance(kw.get("per_combination", {}), dict) or not isinstance(kw.get("model") or {}, dict):
            raise ValueError("sizing result: per_combination and model are mappings")
        kw["seconds"] = float(kw.get("seconds", 0.0))
        return cls(**kw)


# ---------------------------------------------------------------------------------- geometry


@dataclass
class GeometryResult:
    """The geometry stage of one design: the edited coarse mesh (topofind JSON dict), the relaxed
    pattern (``vertices`` (n, 3), ``faces`` index lists, ``edges`` (m, 2)), its fabrication
    ``metrics`` and ``per_face`` values, its boundary (``loops``, ``boundary`` indices), the
    design's ``outline`` in plan (k, 2) for the thrust points, ``counts``, the ``drawing`` of the
    gallery and the time it took."""

    coarse: dict
    vertices: np.ndarray
    faces: list
    edges: np.ndarray
    metrics: dict
    per_face: dict
    loops: list
    outline: np.ndarray
    boundary: np.ndarray
    counts: dict
    drawing: dict
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, data: dict) -> "GeometryResult":
        names = [f.name for f in dataclasses.fields(cls)]
        _require(data, names, "geometry result")
        V = _array(data["vertices"], float, 2, "vertices", 3)
        faces = [[int(i) for i in f] for f in data["faces"]]
        if any(len(f) < 3 or min(f) < 0 or max(f) >= len(V) for f in faces):
            raise ValueError("faces: a face has fewer than 3 vertices or an index out of range")
        edges = _array(data["edges"], np.int64, 2, "edges", 2)
        metrics = _require(data["metrics"], FABRICATION_METRICS, "metrics")
        drawing = _require(data["drawing"], ("coarse", "pattern"), "drawing")
        return cls(
            coarse=_require(data["coarse"], ("vertices", "faces"), "coarse"), vertices=V, faces=faces, edges=edges,
            metrics={k: float(metrics[k]) for k in FABRICATION_METRICS},
            per_face=_require(data["per_face"], ("C", "S"), "per_face"),
            loops=[_array(lp, np.int64, 1, "loops") for lp in data["loops"]],
            outline=_array(data["outline"], float, 2, "outline", 2),
            boundary=_array(data["boundary"], np.int64, 1, "boundary"),
            counts=dict(_require(data["counts"], (), "counts")), drawing=drawing, seconds=float(data["seconds"]),
        )


# ------------------------------------------------------------------------------------ record


@dataclass
class DesignRecord:
    """One design of a study as the report shows it.

    ``metrics`` are the fabrication metrics (None when the geometry failed); ``conditions`` one
    `SizingResult` per support condition that ran (its ``model`` dropped: the frame files hold
    it); ``coarse`` and ``pattern`` are the gallery's drawings (``pattern`` with the thrust
    points per condition), ``files`` the design's files relative to the output folder;
    ``family`` is the name of the family the design is a member of ("" for a plain design).
    """

    design: str
    sequence: str
    status: Status
    message: str = ""
    metrics: dict = field(default_factory=lambda: dict.fromkeys(FABRICATION_METRICS))
    conditions: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    coarse: dict | None = None
    pattern: dict | None = None
    files: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict)
    family: str = ""

    def __post_init__(self):
        self.metrics = {**dict.fromkeys(FABRICATION_METRICS), **self.metrics}  # every metric, None if not measured

    @classmethod
    def of(cls, design: str, sequence: str = "", status: Status = Status.OK, message: str = "",
           **values) -> "DesignRecord":
        """A record from column values (for examples and tests): the fabrication metrics, and a
        mass per support condition (None: the condition is infeasible).

        >>> r = DesignRecord.of("3", C=0.01, M1=714.0, M2=None)
        >>> r.value("M1"), r.conditions["M2"].status_text, r.with_outcome().status.value
        (714.0, 'infeasible: no diameter', 'partial')
        """
        metrics = dict.fromkeys(FABRICATION_METRICS)
        conditions = {}
        for k, v in values.items():
            if k in FABRICATION_METRICS:
                metrics[k] = v
            elif v is None:
                conditions[k] = SizingResult(k, Status.INFEASIBLE, "no diameter")
            else:
                conditions[k] = SizingResult(k, Status.OK, mass=float(v))
        return cls(design, sequence, status, message, metrics=metrics, conditions=conditions)

    @property
    def status_text(self) -> str:
        return self.status.text(self.message)

    @property
    def failed(self) -> bool:
        return self.status is Status.FAILED

    def value(self, metric: str) -> float | None:
        """A column of the table: a fabrication metric, or the mass [t] of a support condition."""
        if metric in self.metrics:
            return _number(self.metrics[metric])
        s = self.conditions.get(metric)
        return None if s is None else s.mass

    @property
    def thrust_points(self) -> dict:
        return {c: s.thrust_points for c, s in self.conditions.items() if s.thrust_points}

    def with_outcome(self) -> "DesignRecord":
        """The record with its status made from its conditions': PARTIAL, naming each one that
        gave no mass, when the geometry succeeded and a condition did not."""
        if self.status is Status.FAILED:
            return self
        bad = [f"{c} {s.status_text}" for c, s in self.conditions.items() if not s.ok]
        if not bad:
            return dataclasses.replace(self, status=Status.OK, message="")
        return dataclasses.replace(self, status=Status.PARTIAL, message="; ".join(bad))

    def to_dict(self, drawings: bool = False) -> dict:
        """The JSON of design.json (without the drawings, which coarse.json and pattern.json hold)."""
        out = {"format": RECORD_FORMAT, "version": RECORD_VERSION, "design": self.design, "sequence": self.sequence,
               "family": self.family, "status": self.status.value, "message": self.message, "metrics": dict(self.metrics),
               "conditions": {c: s.to_dict(model=False) for c, s in self.conditions.items()},
               "counts": dict(self.counts), "files": dict(self.files), "seconds": dict(self.seconds),
               "thrust_points": self.thrust_points}
        if drawings:
            out.update(coarse=self.coarse, pattern=self.pattern)
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "DesignRecord":
        _require(data, ("design", "status"), "design record")
        if data.get("format", RECORD_FORMAT) != RECORD_FORMAT or data.get("version", RECORD_VERSION) != RECORD_VERSION:
            raise ValueError(f"design record: format {data.get('format')!r} version {data.get('version')!r} "
                             f"(expected {RECORD_FORMAT!r} version {RECORD_VERSION})")
        metrics = dict.fromkeys(FABRICATION_METRICS)
        metrics.update({k: _number(v) for k, v in (data.get("metrics") or {}).items()})
        return cls(
            design=str(data["design"]), sequence=str(data.get("sequence") or ""), status=Status(data["status"]),
            message=str(data.get("message") or ""), metrics=metrics,
            conditions={str(c): SizingResult.from_dict(s) for c, s in (data.get("conditions") or {}).items()},
            counts=dict(data.get("counts") or {}), coarse=data.get("coarse"), pattern=data.get("pattern"),
            files=dict(data.get("files") or {}), seconds=dict(data.get("seconds") or {}),
            family=str(data.get("family") or ""),
        )
