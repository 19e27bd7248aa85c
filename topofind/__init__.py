"""topofind: topology finding of structural patterns (Oval et al., AAG 2018).

The pipeline flows one way: boundary -> skeleton -> coarse mesh -> (rules) -> dense mesh ->
pattern -> relaxed pattern -> metrics -> report. The names a user needs are here; each is loaded
on first use, so ``import topofind`` stays cheap. The sub-packages hold the rest
(docs/architecture.md): `topofind.engine` (the coarse quad mesh and the rewrite engine),
`topofind.grammar` (the rule language), `topofind.rules` (the built-in library),
`topofind.geometry`, `topofind.dense`, `topofind.patterns`, `topofind.relaxation`,
`topofind.formfinding`, `topofind.analysis`, `topofind.metrics`, `topofind.som`,
`topofind.exploration`, `topofind.formats`, `topofind.examples` and `topofind.cli`.

Examples
--------
>>> import topofind
>>> mesh = topofind.examples.topology_0()
>>> pole = topofind.apply(mesh, "G@(0,1)")
>>> pole.number_of_faces(), len(pole.poles())
(20, 1)
>>> sorted(topofind.load_rules())[:3]
['A', 'B', 'C']
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

# name -> the module that defines it
_EXPORTS = {
    "QuadMesh": "topofind.engine.mesh",
    "read_mesh": "topofind.formats",
    "write_mesh": "topofind.formats",
    "load_rules": "topofind.engine.library",
    "builtin_library": "topofind.engine.library",
    "Runner": "topofind.engine.runner",
    "apply": "topofind.api",
    "enumerate": "topofind.api",
    "load_domain": "topofind.geometry.domain",
    "load_surface": "topofind.geometry.surfaces",
    "decompose": "topofind.geometry.decomposition",
    "densify": "topofind.dense",
    "relax": "topofind.relaxation",
    "load_study": "topofind.exploration.study",
    "explore": "topofind.exploration.run",
    "TopofindError": "topofind.errors",
    "InputError": "topofind.errors",
    "RuleRefused": "topofind.errors",
}
_SUBPACKAGES = ("examples", "engine", "grammar", "rules", "formats", "geometry", "dense", "patterns",
                "relaxation", "formfinding", "analysis", "metrics", "som", "exploration", "errors")

__all__ = ["__version__", *_EXPORTS, *_SUBPACKAGES]


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
    elif name in _SUBPACKAGES:
        value = importlib.import_module(f"topofind.{name}")
    else:
        raise AttributeError(f"module 'topofind' has no attribute {name!r}")
    globals()[name] = value  # loaded once
    return value


def __dir__():
    return sorted(__all__)
