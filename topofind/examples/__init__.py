"""The built-in examples: the paper's fixtures in one place.

* `topology_0`: the paper's topology 0 (20 vertices, 12 quads, 2 boundaries). It is built in the
  engine (`topofind.engine.examples`, beside `grid` and `annulus`) because the engine's rule
  verification draws from it; it is re-exported here so that every example has one address.
* `topofind.examples.british_museum`: the Great Court domain, Williams' roof surface and a polar
  test grid.
* `topofind.examples.table1`: the rule sequences of the paper's Table 1 (topologies 1-15).
* `topofind.examples.domes`: the shallow-dome grids of the frame benchmarks.
* `study_file` / `design_file`: the shipped British Museum study and design configurations.

Examples
--------
>>> topology_0().number_of_faces()
12
>>> study_file("british-museum").name
'british-museum-study.toml'
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from topofind.engine.examples import annulus, grid, topology_0

__all__ = ["topology_0", "grid", "annulus", "study_file", "design_file"]


def _data_file(name: str) -> Path:
    # A regular (not zipped) install: the resource is a file on disk.
    return Path(str(resources.files(__name__).joinpath(name)))


def study_file(example: str = "british-museum") -> Path:
    """The shipped study TOML of a built-in example (``"british-museum"``: the paper's §5)."""
    return _data_file(f"{example}-study.toml")


def design_file(example: str = "british-museum") -> Path:
    """The shipped one-design TOML of a built-in example (the paper's Figures 3, 4 and 6)."""
    return _data_file(f"{example}-design.toml")
