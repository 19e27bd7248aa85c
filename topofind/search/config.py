"""The ``[search]`` table of a study file: what `topofind search` may do to the start topology.

::

    [search]
    alphabet = ["A", "B", ..., "K"]   # the rules a step may use (default: every rule of the study), and
                                      # lizard strings of the strip grammar, "L[atttta]"
    max_steps = 6                     # steps in a genome (a step may be off)
    objectives = ["S", "M2"]          # any metric the study computes, by name (C, S, L, L_relative, one mass
                                      # per support condition, two_colourable and strips_to_delete when its
                                      # [metrics] topology asks for them), faces, poles, singularities
    population = 20                   # designs per generation (NSGA-II), per batch otherwise
    extend = 0.5                      # NSGA-II: the share of children that are a front member plus one step
    screen = 16                       # NSGA-II: each child the best of this many candidates by a model of
                                      # the coarse mesh (0: off; topofind.search.screening)
    probe = 2                         # NSGA-II, screened: of each child's candidates, this many best have
                                      # their geometry stage run (cached for their evaluation) before the
                                      # child is chosen (0 or 1: none)
    neighbours = 0                    # NSGA-II, probed: this many one-step extensions of the parents'
                                      # front probed too, the coarse model's best of all of them (0: none)
                                      # (the three default to 0 with the other samplers, and must be 0 with them)
    seed_with_study = true            # evaluate the study's own designs first (they count)
    [search.constraints]
    max_faces = 80                    # coarse faces; larger designs are refused before any stage
    two_colourable = true             # strips two-colourable (continuous beam families), checked on
                                      # the coarse mesh before any stage

The table is read here from the raw TOML (the study's own parser does not know it), with the
file and line of each bad key. Command-line options override it.

Examples
--------
>>> cfg = parse_search_table('[study]\\nexample = "british-museum"\\n[search]\\nmax_steps = 4\\n', "s.toml")
>>> cfg.max_steps, cfg.objectives, cfg.seed_with_study
(4, ('S', 'M2'), True)
>>> parse_search_table('[search]\\nmax_step = 4\\n', "s.toml")
Traceback (most recent call last):
...
topofind.errors.InputError: s.toml:2: [search] has an unknown key 'max_step' (known: alphabet, max_steps, objectives, population, extend, screen, probe, neighbours, seed_with_study, constraints)
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

from topofind.errors import InputError
from topofind.formats.readers import loads_toml

__all__ = ["SearchConfig", "parse_search_table", "strip_search_table", "COUNT_OBJECTIVES"]

SCHEMA = {"alphabet": list, "max_steps": int, "objectives": list, "population": int, "extend": (float, int),
          "screen": int, "probe": int, "neighbours": int,
          "seed_with_study": bool, "constraints": dict}
CONSTRAINTS = {"max_faces": int, "two_colourable": bool}
#: objectives counted on the coarse mesh (cheap: known before any stage runs)
COUNT_OBJECTIVES = ("faces", "poles", "singularities")
MAX_STEPS = 20
MAX_SCREEN = 1000
#: NSGA-II's defaults: half the children local moves, each child the best of 16 candidates, the
#: 2 best of those probed (the measured choices: docs/search.md, "Measurements"; the probes
#: keep folded designs out of the evaluations, which the whole library's alphabet makes many of).
#: The front's neighbours are off by default: with the paper's rules A-K, `screen = 32, probe = 4,
#: neighbours = 20` is better (hypervolume 1.256 on average against 1.19), with the whole library
#: (the command's alphabet) no better (1.186 against 1.189) and three times slower
NSGA2_EXTEND = 0.5
NSGA2_SCREEN = 16
NSGA2_PROBE = 2
NSGA2_NEIGHBOURS = 0


@dataclass(frozen=True)
class SearchConfig:
    """The search's settings (defaults: the British Museum search of docs/search.md)."""

    alphabet: tuple | None = None  # None: every rule of the study's library
    max_steps: int = 6
    objectives: tuple = ("S", "M2")
    population: int = 20
    extend: float | None = None  # NSGA-II's children made by ExtendStrategy (a front member plus one step)
    screen: int | None = None  # candidates per NSGA-II child, ranked by a surrogate (ScreenStrategy); 0: off
    probe: int | None = None  # of a child's screened candidates, this many best get their geometry run (0, 1: none)
    neighbours: int | None = None  # probed, screened: this many one-step extensions of the front a generation
    seed_with_study: bool = True
    max_faces: int | None = None
    two_colourable: bool | None = None
    path: str = "<study>"

    def for_sampler(self, sampler: str) -> "SearchConfig":
        """The settings with the sampler's defaults for ``extend``, ``screen``, ``probe`` and
        ``neighbours`` where none was given: NSGA-II's `NSGA2_EXTEND`, `NSGA2_SCREEN`,
        `NSGA2_PROBE` and `NSGA2_NEIGHBOURS` (no probe when nothing is screened, no neighbours
        when nothing is probed), 0 for the others (they shape NSGA-II's children only).

        >>> SearchConfig().for_sampler("nsga2").screen, SearchConfig(screen=0).for_sampler("nsga2").screen
        (16, 0)
        >>> SearchConfig().for_sampler("tpe").extend
        0.0
        """
        nsga2 = sampler == "nsga2"
        out = replace(self, extend=float(self.extend) if self.extend is not None else NSGA2_EXTEND if nsga2 else 0.0,
                      screen=self.screen if self.screen is not None else NSGA2_SCREEN if nsga2 else 0,
                      probe=self.probe if self.probe is not None else NSGA2_PROBE if nsga2 and self.screen != 0 else 0)
        return replace(out, neighbours=self.neighbours if self.neighbours is not None else
                       NSGA2_NEIGHBOURS if nsga2 and out.probing else 0)

    @property
    def probing(self) -> bool:
        """Whether NSGA-II's screened candidates are probed (their geometry run): a screen and
        more than one probe; the front's neighbours are probed only then."""
        return bool(self.screen) and (self.probe or 0) > 1

    def with_options(self, **options) -> "SearchConfig":
        """A copy with the command line's options (None: keep the file's)."""
        return replace(self, **{k: v for k, v in options.items() if v is not None})


_HEADER = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+)\s*=")


def _lines(text: str) -> dict:
    """``(table, key) -> line`` for ``[search]`` and ``[search.constraints]``."""
    out, table = {}, None
    for number, line in enumerate(text.splitlines(), 1):
        m = _HEADER.match(line)
        if m:
            table = m.group(1).strip()
            out.setdefault((table, None), number)
            continue
        m = _KEY.match(line)
        if m and table in ("search", "search.constraints"):
            out.setdefault((table, m.group(1)), number)
    return out


def strip_search_table(text: str) -> str:
    """The study text with ``[search]`` and its sub-tables blanked (line numbers kept), for the
    study's parser, which refuses tables it does not know."""
    out, inside = [], False
    for line in text.splitlines():
        m = _HEADER.match(line)
        if m:
            inside = m.group(1).strip().split(".")[0].strip().strip('"') == "search"
        out.append("" if inside else line)
    return "\n".join(out) + "\n"


def parse_search_table(text: str, source: str = "<study>") -> SearchConfig:
    """The ``[search]`` table of a study's TOML text (defaults when there is none)."""
    lines = _lines(text)

    def err(table, key, message):
        line = lines.get((table, key)) or lines.get((table, None))
        return InputError(f"{source}:{line}: {message}" if line else f"{source}: {message}")

    raw = loads_toml(text, source).get("search", {})
    if not isinstance(raw, dict):
        raise err("search", None, "search must be a table [search]")
    values = {}
    for key, value in raw.items():
        if key not in SCHEMA:
            raise err("search", key, f"[search] has an unknown key '{key}' (known: {', '.join(SCHEMA)})")
        kind = SCHEMA[key]
        if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
            what = {list: "a list", int: "an integer", bool: "true or false", dict: "a table",
                    (float, int): "a number"}[kind]
            raise err("search", key, f"[search] {key} = {value!r} has the wrong type: expected {what}")
        values[key] = value
    for key in ("alphabet", "objectives"):
        if key in values:
            v = values[key]
            if not v or not all(isinstance(x, str) and x for x in v) or len(set(v)) != len(v):
                raise err("search", key, f"[search] {key} = {v!r}: a non-empty list of distinct names")
            values[key] = tuple(v)
    if "max_steps" in values and not 1 <= values["max_steps"] <= MAX_STEPS:
        raise err("search", "max_steps", f"[search] max_steps must be between 1 and {MAX_STEPS}, got {values['max_steps']}")
    if "population" in values and values["population"] < 2:
        raise err("search", "population", f"[search] population must be at least 2, got {values['population']}")
    if "extend" in values:
        if not 0.0 <= values["extend"] <= 1.0:
            raise err("search", "extend", f"[search] extend must be a share between 0 and 1, got {values['extend']}")
        values["extend"] = float(values["extend"])
    if "screen" in values and not 0 <= values["screen"] <= MAX_SCREEN:
        raise err("search", "screen", f"[search] screen must be between 0 and {MAX_SCREEN} candidates per child, "
                  f"got {values['screen']}")
    if "probe" in values and not 0 <= values["probe"] <= MAX_SCREEN:
        raise err("search", "probe", f"[search] probe must be between 0 and {MAX_SCREEN} candidates per child, "
                  f"got {values['probe']}")
    if "neighbours" in values and not 0 <= values["neighbours"] <= MAX_SCREEN:
        raise err("search", "neighbours", f"[search] neighbours must be between 0 and {MAX_SCREEN} probes per "
                  f"generation, got {values['neighbours']}")
    for key, value in values.pop("constraints", {}).items():
        table = "search.constraints"
        if key not in CONSTRAINTS:
            raise err(table, key, f"[search.constraints] has an unknown key '{key}' (known: {', '.join(CONSTRAINTS)})")
        kind = CONSTRAINTS[key]
        if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
            raise err(table, key, f"[search.constraints] {key} = {value!r} has the wrong type")
        if key == "max_faces" and value < 1:
            raise err(table, key, f"[search.constraints] max_faces must be at least 1, got {value}")
        values[key] = value
    return SearchConfig(path=source, **values)
