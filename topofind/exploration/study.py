"""A design study: the TOML file that says what to explore and how to evaluate it.

::

    [study]        name, example | domain | start, surface (a file, or "flat"), renumber, spacing,
                   rules_dirs, reference
    [densify]      target_length | density, quick_target_length
    [pattern]      operator
    [relax]        iterations, damping
    [metrics]      planarity, fabrication (which of C, S, L the table shows), topology
                   (two_colourable, strips_to_delete), strips_to_delete_max
    [structure]    thickness, deflection_limit, utilisation, D_max
    [structure.conditions]   NAME = "boundary" | "corners" | "corners+midpoints" | [[x, y], ...]
    [[design]]     name, sequence        (one table per design)
                   enumerate, seed, max_attempts, time_limit   (a family: a site-less sequence expanded)

The shipped `british-museum-study.toml` is the paper's study and documents every key. A study
with a domain or a start mesh names its surface, or says ``surface = "flat"``. Unknown
keys, wrong types and bad values are refused with the file, the line and the key; paths are
relative to the study file.

A ``[[design]]`` whose sequence has a step without a site, with ``enumerate = "all"`` (every
distinct result) or ``enumerate = N`` (a reproducible sample of N, ``seed`` chosen), is a
*family*: `topofind.exploration.families.expand_study` replaces it by its members, named
``NAME-0000``, ``NAME-0001``... (``NAME`` defaults to the sequence's slug, ``g-g-j``), before any
design runs.

Examples
--------
>>> s = parse_study('''
... [study]
... example = "british-museum"
... [[design]]
... name = "corners"
... sequence = "[G@(0,1)+G@(3,7)+G@(19,18)+G@(16,12)]"
... ''', "mine.toml")
>>> s.name, [d.name for d in s.designs], s.condition_names, s.target_length
('mine', ['corners'], ['M1', 'M2', 'M3'], 3.5)
>>> parse_study('[study]\\nexample = "british-museum"\\ncolour = "red"\\n', "bad.toml")
Traceback (most recent call last):
...
topofind.errors.InputError: bad.toml:3: [study] has an unknown key 'colour' (known: name, example, domain, surface, start, renumber, spacing, rules_dirs, reference)
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from topofind.errors import InputError
from topofind.examples import study_file
from topofind.formats.readers import loads_toml

__all__ = ["Design", "Study", "load_study", "parse_study", "british_museum_study", "BRITISH_MUSEUM_STUDY"]

BRITISH_MUSEUM_STUDY = study_file("british-museum")

NUMBER = (int, float)
SCHEMA: dict[str, dict[str, object]] = {
    "study": {"name": str, "example": str, "domain": str, "surface": str, "start": str, "renumber": str,
              "spacing": NUMBER, "rules_dirs": list, "reference": str},
    "densify": {"target_length": NUMBER, "density": int, "quick_target_length": NUMBER},
    "pattern": {"operator": str},
    "relax": {"iterations": int, "damping": NUMBER, "embedding": str, "fold_guard": bool},
    "metrics": {"planarity": str, "fabrication": list, "topology": list, "strips_to_delete_max": int},
    "structure": {"thickness": NUMBER, "deflection_limit": NUMBER, "utilisation": str, "D_max": NUMBER,
                  "conditions": dict},
    "design": {"name": str, "sequence": str, "enumerate": (str, int), "seed": int, "max_attempts": int,
               "time_limit": NUMBER},
}
#: the [[design]] keys that only a family takes
FAMILY_KEYS = ("seed", "max_attempts", "time_limit")
EXAMPLES = ("british-museum",)
RENUMBER = ("none", "topology-0")
REFERENCES = ("paper-table-2",)
PLANARITY = ("segments", "lines")
EMBEDDING = ("tutte", "rules")  # the coarse mesh re-placed by a convex-combination map, or as the rules left it
UTILISATION = ("linear", "ec3")
NAMED_THRUST = ("boundary", "corners", "corners+midpoints")
DEFAULT_CONDITIONS = {"M1": "boundary", "M2": "corners+midpoints", "M3": "corners"}
MAX_NAME = 100
NAME = r"[A-Za-z0-9][A-Za-z0-9_.\-]{0,%d}" % (MAX_NAME - 1)
#: the CSV's own columns: a support condition names a column too (its mass), so it may not take
#: these names, nor start like a per-condition column (the record keeps conditions apart already)
RESERVED = ("C", "S", "L", "L_relative", "two_colourable", "strips_to_delete", "design", "status")
RESERVED_PREFIXES = ("D_", "governing_", "deflection_", "utilisation_", "buckling_factor_", "status_")
#: ``surface = "flat"``: a study without a surface says so (else a forgotten surface runs flat unseen)
FLAT = "flat"


@dataclass(frozen=True)
class Expansion:
    """How a family expands: every distinct result (``"all"``) or a sample of ``enumerate``
    results drawn with ``seed``, within the budgets; ``where`` is its [[design]]'s ``file:line``."""

    enumerate: str | int = "all"
    seed: int = 0
    max_attempts: int | None = None
    time_limit: float | None = None
    where: str = ""


@dataclass(frozen=True)
class Design:
    """One design of a study: a name and the rule sequence applied to the start topology.

    A family (``expansion`` set, its sequence with site-less steps) stands for its members until
    `topofind.exploration.families.expand_study` replaces it by them; a member keeps its sequence
    with sites and the name of the ``family`` it came from.
    """

    name: str
    sequence: str = ""
    family: str = ""
    expansion: Expansion | None = None


@dataclass
class Study:
    """A parsed study; the defaults are those of the shipped British Museum study (the paper's
    loads, supports and limits; our density and relaxation, which the paper does not give)."""

    name: str
    designs: list[Design]
    example: str | None = None
    domain: str | None = None
    surface: str | None = None  # a file; None with `flat` or an example
    flat: bool = False
    start: str | None = None
    renumber: str = "none"
    spacing: float | None = None
    rules_dirs: list[str] = field(default_factory=list)
    reference: str | None = None
    target_length: float = 3.5
    density: int | None = None
    quick_target_length: float = 5.0
    pattern: str = "quad"
    relax_iterations: int = 100
    damping: float = 0.5
    embedding: str = "tutte"
    fold_guard: bool = True
    planarity: str = "segments"
    fabrication: list = field(default_factory=lambda: ["C", "S", "L"])
    topology: list = field(default_factory=list)  # coarse-mesh metrics (topofind.metrics.topology)
    strips_to_delete_max: int = 2
    thickness: float = 0.040
    deflection_limit: float = 0.060
    utilisation: str = "linear"
    D_max: float = 2.0
    conditions: dict = field(default_factory=lambda: dict(DEFAULT_CONDITIONS))
    path: str = "<study>"
    families: list = field(default_factory=list)  # after expansion: one account (a dict) per family

    @property
    def condition_names(self) -> list[str]:
        return list(self.conditions)

    @property
    def metric_names(self) -> list[str]:
        """The table's columns: the fabrication metrics (C, S, L), the topology metrics asked for
        (two_colourable, strips_to_delete) and one mass per support condition."""
        return [*self.fabrication, *self.topology, *self.conditions]

    @property
    def source(self) -> dict:
        """Where the geometry comes from (what the pipeline needs to find the surface)."""
        if self.example:
            return {"example": self.example}
        return {k: v for k, v in (("domain", self.domain), ("surface", self.surface)) if v}

    def settings(self, quick: bool = False) -> dict:
        """The settings that change results: the report prints them, the design tasks are built from them."""
        return {
            "start": self.start or f"medial axis of {self.example or self.domain}",
            "renumber": self.renumber, "target_length": self.quick_target_length if quick else self.target_length,
            "density": None if quick else self.density,
            "pattern": self.pattern, "relax_iterations": self.relax_iterations, "damping": self.damping,
            "embedding": self.embedding, "fold_guard": self.fold_guard,
            "planarity": self.planarity, "thickness": self.thickness, "deflection_limit": self.deflection_limit,
            "utilisation": self.utilisation, "D_max": self.D_max, "conditions": self.conditions,
            **({"topology": self.topology, "strips_to_delete_max": self.strips_to_delete_max} if self.topology else {}),
        }


# ------------------------------------------------------------------------------ line numbers

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+|\"[^\"]*\")\s*=")


def _key_lines(text: str) -> dict[tuple, int]:
    """``(table, index, key) -> line`` for the simple TOML a study uses (index counts ``[[t]]``)."""
    lines: dict[tuple, int] = {}
    table, index, counts = (), None, {}
    for number, line in enumerate(text.splitlines(), 1):
        m = _HEADER.match(line)
        if m:
            table = tuple(part.strip().strip('"') for part in m.group(2).split("."))
            if m.group(1) == "[[":
                index = counts.get(table, -1) + 1
                counts[table] = index
            else:
                index = counts.get(table[:1]) if table[:1] in counts and len(table) > 1 else None
            lines.setdefault((table, index, None), number)
            continue
        m = _KEY.match(line)
        if m:
            lines.setdefault((table, index, m.group(1).strip('"')), number)
    return lines


class _Errors:
    def __init__(self, source: str, text: str):
        self.source, self.lines = source, _key_lines(text)

    def where(self, table: tuple, index) -> str:
        """``file:line`` of a table (the file alone when the line is not known)."""
        line = self.lines.get((table, index, None))
        return f"{self.source}:{line}" if line else self.source

    def at(self, table: tuple, index, key, message: str) -> InputError:
        line = self.lines.get((table, index, key)) or self.lines.get((table, index, None))
        return InputError(f"{self.source}:{line}: {message}" if line else f"{self.source}: {message}")


def _check_type(value, kind, table: str, key: str, err):
    ok = isinstance(value, kind) and not (isinstance(value, bool) and kind is not bool)
    if not ok:
        expected = {str: "a string", int: "an integer", NUMBER: "a number", list: "a list", dict: "a table",
                    (str, int): '"all" or a positive integer'}.get(kind, str(kind))
        raise err(f"[{table}] {key} = {value!r} has the wrong type: expected {expected}")


# ------------------------------------------------------------------------------------ parsing


def parse_study(text: str, source: str = "<study>", base: Path | None = None) -> Study:
    """Parse a study's TOML text; ``base`` resolves relative paths (default: the current folder)."""
    errors = _Errors(source, text)
    data = loads_toml(text, source)
    for table in data:
        if table not in SCHEMA:
            raise errors.at((table,), None, None, f"unknown table [{table}] (known: {', '.join(SCHEMA)})")
    values: dict = {}
    for table, schema in SCHEMA.items():
        if table == "design":
            continue
        raw = data.get(table, {})
        if not isinstance(raw, dict):
            raise errors.at((table,), None, None, f"{table} must be a table [{table}]")
        for key, value in raw.items():
            err = lambda msg, key=key, table=table: errors.at((table,), None, key, msg)  # noqa: E731
            if key not in schema:
                raise err(f"[{table}] has an unknown key '{key}' (known: {', '.join(schema)})")
            _check_type(value, schema[key], table, key, err)
            values[(table, key)] = value
    study_keys = {k: v for (t, k), v in values.items() if t == "study"}
    err = lambda key, msg: errors.at(("study",), None, key, msg)  # noqa: E731
    sources = [k for k in ("example", "domain", "start") if k in study_keys]
    if not sources:
        raise errors.at(("study",), None, None, "[study] needs one of example, domain or start")
    if "example" in study_keys and ("domain" in study_keys or "surface" in study_keys):
        raise err("example", "[study] gives both example and domain/surface: choose one")
    if "example" in study_keys and study_keys["example"] not in EXAMPLES:
        raise err("example", f"[study] example = {study_keys['example']!r}: known examples are {', '.join(EXAMPLES)}")
    for key, allowed in (("renumber", RENUMBER), ("reference", REFERENCES)):
        if key in study_keys and study_keys[key] not in allowed:
            raise err(key, f"[study] {key} = {study_keys[key]!r}: expected one of {', '.join(allowed)}")
    _resolve_paths(study_keys, errors, base)
    if "spacing" in study_keys and not 0 < study_keys["spacing"] < float("inf"):
        raise err("spacing", "[study] spacing must be a positive number")

    kwargs = dict(study_keys)
    kwargs.setdefault("name", Path(source).stem if source != "<study>" else "study")
    if not re.fullmatch(NAME, kwargs["name"]):
        raise err("name", f"[study] name {kwargs['name']!r}: use up to {MAX_NAME} letters, digits, '.', '_' or '-' "
                  "(it names the default output folder)")
    kwargs.update(_numbers(values, errors))
    kwargs.update(_choices(values, errors))
    thickness, D_max = kwargs.get("thickness", Study.thickness), kwargs.get("D_max", Study.D_max)
    if D_max <= 2 * thickness + 1e-3:  # sizing starts at D = 2t + 1 mm
        key = "D_max" if ("structure", "D_max") in values else "thickness"
        raise errors.at(("structure",), None, key, f"[structure] D_max = {D_max:g} m must exceed twice the wall "
                        f"thickness ({thickness:g} m) plus 1 mm")
    if ("structure", "conditions") in values:
        kwargs["conditions"] = _conditions(values[("structure", "conditions")], errors)
    kwargs["designs"] = _designs(data.get("design"), errors)
    return Study(path=source, **kwargs)


def _numbers(values: dict, errors: "_Errors") -> dict:
    """The checked numeric settings of [densify], [metrics] and [structure]: ``{Study field: value}``."""
    kwargs: dict = {}
    positive = {("densify", "target_length"): "target_length", ("densify", "quick_target_length"): "quick_target_length",
                ("structure", "thickness"): "thickness", ("structure", "deflection_limit"): "deflection_limit",
                ("structure", "D_max"): "D_max"}
    for (table, key), name in positive.items():
        if (table, key) in values:
            v = values[(table, key)]
            if not v > 0 or v != v or v == float("inf"):
                raise errors.at((table,), None, key, f"[{table}] {key} must be a positive number, got {v!r}")
            kwargs[name] = float(v)
    if ("densify", "density") in values:
        if ("densify", "target_length") in values:
            raise errors.at(("densify",), None, "density", "[densify] gives both target_length and density: choose one")
        if values[("densify", "density")] < 1:
            raise errors.at(("densify",), None, "density", "[densify] density must be at least 1")
        kwargs["density"] = values[("densify", "density")]
    if ("metrics", "fabrication") in values:
        chosen = values[("metrics", "fabrication")]
        if not all(isinstance(m, str) and m in ("C", "S", "L") for m in chosen) or len(set(chosen)) != len(chosen):
            raise errors.at(("metrics",), None, "fabrication", f"[metrics] fabrication = {chosen!r}: a list of distinct names among C, S, L")
        kwargs["fabrication"] = list(chosen)
    if ("metrics", "topology") in values:
        from topofind.metrics.topology import TOPOLOGY_METRICS

        chosen = values[("metrics", "topology")]
        if not all(isinstance(m, str) and m in TOPOLOGY_METRICS for m in chosen) or len(set(chosen)) != len(chosen):
            raise errors.at(("metrics",), None, "topology", f"[metrics] topology = {chosen!r}: a list of distinct "
                            f"names among {', '.join(TOPOLOGY_METRICS)}")
        kwargs["topology"] = list(chosen)
    if ("metrics", "strips_to_delete_max") in values:
        k = values[("metrics", "strips_to_delete_max")]
        if not 0 <= k <= 6:
            raise errors.at(("metrics",), None, "strips_to_delete_max",
                            f"[metrics] strips_to_delete_max must be between 0 and 6, got {k!r}")
        kwargs["strips_to_delete_max"] = k
    return kwargs


def _choices(values: dict, errors: "_Errors") -> dict:
    """The checked settings of [relax], [metrics], [structure] and [pattern] that are choices."""
    kwargs: dict = {}
    if ("relax", "iterations") in values:
        if values[("relax", "iterations")] < 1:
            raise errors.at(("relax",), None, "iterations", "[relax] iterations must be at least 1")
        kwargs["relax_iterations"] = values[("relax", "iterations")]
    if ("relax", "damping") in values:
        v = values[("relax", "damping")]
        if not 0 < v <= 1:
            raise errors.at(("relax",), None, "damping", f"[relax] damping must be in (0, 1], got {v!r}")
        kwargs["damping"] = float(v)
    if ("relax", "fold_guard") in values:
        kwargs["fold_guard"] = values[("relax", "fold_guard")]
    for (table, key, allowed, name) in (("relax", "embedding", EMBEDDING, "embedding"),
                                         ("metrics", "planarity", PLANARITY, "planarity"),
                                         ("structure", "utilisation", UTILISATION, "utilisation")):
        if (table, key) in values:
            if values[(table, key)] not in allowed:
                raise errors.at((table,), None, key, f"[{table}] {key} = {values[(table, key)]!r}: expected one of {', '.join(allowed)}")
            kwargs[name] = values[(table, key)]
    if ("pattern", "operator") in values:
        op = values[("pattern", "operator")]
        if op != "quad":
            from topofind.patterns import OPERATORS

            unknown = [s.strip() for s in op.split(",") if s.strip() not in OPERATORS]
            if unknown:
                raise errors.at(("pattern",), None, "operator", f"[pattern] operator = {op!r}: unknown operator "
                                f"{unknown[0]!r} (known: quad, {', '.join(OPERATORS)})")
        kwargs["pattern"] = op
    return kwargs


def _resolve_paths(study_keys: dict, errors: "_Errors", base) -> None:
    """The [study] files made absolute (relative to ``base``, the study's folder) and checked;
    ``surface = "flat"`` (required without a surface file or an example) made explicit."""
    err = lambda key, msg: errors.at(("study",), None, key, msg)  # noqa: E731
    if "example" not in study_keys and "surface" not in study_keys:
        raise errors.at(("study",), None, None, "[study] gives no surface: name a surface file, or say "
                        f'surface = "{FLAT}" for a flat study')
    if study_keys.get("surface") == FLAT:
        del study_keys["surface"]
        study_keys["flat"] = True
    base = Path(base) if base is not None else Path.cwd()
    for key in ("domain", "surface", "start"):
        if key in study_keys:
            path = (base / study_keys[key]).resolve()
            if not path.is_file():
                what = "a folder, not a file" if path.is_dir() else "no such file"
                raise err(key, f"[study] {key} = {study_keys[key]!r}: {what} {path}")
            study_keys[key] = str(path)
    dirs = study_keys.get("rules_dirs", [])
    resolved = []
    for d in dirs:
        if not isinstance(d, str) or not (base / d).is_dir():
            raise err("rules_dirs", f"[study] rules_dirs: {d!r} is not a folder")
        resolved.append(str((base / d).resolve()))
    study_keys["rules_dirs"] = resolved


def _conditions(raw: dict, errors: _Errors) -> dict:
    table = ("structure", "conditions")
    if not raw:
        raise errors.at(table, None, None, "[structure.conditions] lists no support condition")
    out = {}
    for name, where in raw.items():
        err = lambda msg, name=name: errors.at(table, None, name, msg)  # noqa: E731
        if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name) or name in RESERVED or name.startswith(RESERVED_PREFIXES):
            raise err(f"[structure.conditions] {name!r}: a condition name is a word that is not a column of the "
                      f"table already ({', '.join(RESERVED)}, or starting {', '.join(RESERVED_PREFIXES)})")
        if isinstance(where, str):
            if where not in NAMED_THRUST:
                raise err(f"[structure.conditions] {name} = {where!r}: expected one of {', '.join(NAMED_THRUST)} "
                          "or a list of plan points [[x, y], ...]")
            out[name] = where
            continue
        ok = isinstance(where, list) and where and all(
            isinstance(p, list) and len(p) == 2
            and all(isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c) for c in p)
            for p in where)
        if not ok:
            raise err(f"[structure.conditions] {name}: expected a named thrust or a non-empty list of finite [x, y] points")
        out[name] = [[float(c) for c in p] for p in where]
    return out


def _designs(raw, errors: _Errors) -> list[Design]:
    if raw is None:
        raise errors.at(("design",), None, None, "the study lists no [[design]]")
    if not isinstance(raw, list) or not all(isinstance(d, dict) for d in raw):
        raise errors.at(("design",), None, None, "designs are an array of tables: write [[design]] for each")
    if not raw:
        raise errors.at(("design",), None, None, "the study lists no [[design]]")
    out, seen = [], {}
    for i, d in enumerate(raw):
        err = lambda key, msg, i=i: errors.at(("design",), i, key, msg)  # noqa: E731
        for key, value in d.items():
            if key not in SCHEMA["design"]:
                raise err(key, f"[[design]] {i + 1} has an unknown key '{key}' (known: {', '.join(SCHEMA['design'])})")
            _check_type(value, SCHEMA["design"][key], "design", key, lambda m, key=key: err(key, m))
        design = _design(d, i, err, errors.where(("design",), i))
        if design.name.lower() in seen:  # folders of names differing only in case collide on macOS and Windows
            hint = "" if "name" in d else ": give the family a name"
            raise err("name", f"[[design]] name {design.name!r} is used twice (letter case aside){hint}")
        seen[design.name.lower()] = i
        out.append(design)
    _check_member_names(out, errors)
    return out


def _design(d: dict, i: int, err, where: str) -> Design:
    """One [[design]] table (its keys' types checked): a design, or a family to expand."""
    from topofind.engine.family import member_name
    from topofind.grammar.sequence import parse_sequence

    sequence = d.get("sequence", "").strip()
    family = "enumerate" in d
    extra = [k for k in FAMILY_KEYS if k in d]
    if extra and not family:
        raise err(extra[0], f"[[design]] {d.get('name', i + 1)}: {extra[0]} is for a family: it goes with "
                  "enumerate = \"all\" or N")
    if family and not sequence:
        raise err("enumerate", f"[[design]] {d.get('name', i + 1)}: enumerate expands a sequence with a step without "
                  "a site, and this design has no sequence")
    if "name" in d:
        name = d["name"]
    elif family and sequence:  # a family is named by its sequence unless named: "G-G-J" -> g-g-j
        name = member_name(sequence, 0).rsplit("/", 1)[0]
    else:
        raise err(None, f"[[design]] {i + 1} has no name")
    longest = MAX_NAME - len("-0000") if family else MAX_NAME  # room for the members' numbers
    if not re.fullmatch(NAME, name) or len(name) > longest:
        raise err("name", f"[[design]] name {name!r}: use up to {longest} letters, digits, '.', '_' or '-' "
                  f"(it names a folder{', with -NNNN for each member' if family else ''})")
    steps = None
    if sequence:
        try:
            steps = parse_sequence(sequence).steps
        except InputError as exc:
            raise err("sequence", f"[[design]] {name}: {exc}") from None
    if not family:
        return Design(name, sequence)
    return Design(name, sequence, expansion=_expansion(d, name, steps, err, where))


def _expansion(d: dict, name: str, steps, err, where: str) -> Expansion:
    """The checked family keys of a [[design]]: enumerate, seed, max_attempts, time_limit."""
    n = d["enumerate"]
    if n != "all" and (not isinstance(n, int) or n < 1):
        raise err("enumerate", f"[[design]] {name}: enumerate = {n!r}: expected \"all\" (every distinct result) "
                  "or a positive integer (a sample of that many)")
    if all(step.site is not None for batch in steps for step in batch.items):
        raise err("enumerate", f"[[design]] {name}: enumerate expands the steps without a site, and "
                  f"{d['sequence'].strip()!r} has a site at every step (it is one design): leave a site out, "
                  "or drop enumerate")
    if n == "all" and "seed" in d:
        raise err("seed", f"[[design]] {name}: seed draws a sample: it goes with enumerate = N, not \"all\"")
    if d.get("max_attempts", 1) < 1:
        raise err("max_attempts", f"[[design]] {name}: max_attempts must be a positive integer, "
                  f"got {d['max_attempts']!r}")
    limit = d.get("time_limit", 1.0)
    if not 0 < limit < float("inf"):
        raise err("time_limit", f"[[design]] {name}: time_limit must be a positive number of seconds, got {limit!r}")
    return Expansion(n, d.get("seed", 0), d.get("max_attempts"),
                     None if "time_limit" not in d else float(limit), where)


def _check_member_names(designs: list[Design], errors: _Errors) -> None:
    """No design takes the name of a family's member (``NAME-0003`` of a family ``NAME``)."""
    families = [d.name for d in designs if d.expansion is not None]
    for i, d in enumerate(designs):
        for f in families:
            if f != d.name and re.fullmatch(re.escape(f) + r"-\d{4,}", d.name, re.IGNORECASE):
                raise errors.at(("design",), i, "name", f"[[design]] name {d.name!r} is that of a member of the "
                                f"family {f!r}: rename one")


def load_study(path) -> Study:
    """Read and check a study file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text") from None
    return parse_study(text, str(path), base=path.parent)


def british_museum_study() -> Study:
    """The paper's study (the shipped `british-museum-study.toml`)."""
    return load_study(BRITISH_MUSEUM_STUDY)
