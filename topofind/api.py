"""The two verbs of the rewrite engine for a library user: apply a rule sequence, enumerate one.

Both take the rule library by folder (``rules_dirs``) or as a loaded library, and never modify the
mesh they are given.

Examples
--------
>>> from topofind.examples import topology_0
>>> t1 = apply(topology_0(), "[K@(9,8)+K@(10,11)]-J@(8,10)-J@(11,9)")  # the paper's topology 1
>>> t1.number_of_faces(), t1.number_of_vertices()
(12, 20)
>>> enumerate(topology_0(), "G").count  # G at every site, up to symmetry
7
"""

from __future__ import annotations

import builtins
from os import PathLike
from typing import Iterable

from topofind.engine.library import builtin_library, load_rules
from topofind.engine.mesh import QuadMesh
from topofind.engine.rewrite import CompiledRule
from topofind.engine.runner import Enumeration, Runner, StopReason, enumerate_sequence
from topofind.errors import RuleRefused

__all__ = ["apply", "enumerate"]

Library = dict[str, CompiledRule]


def _library(rules: Library | None, rules_dirs: Iterable[str | PathLike]) -> Library:
    if rules is not None:
        return rules
    dirs = builtins.tuple(rules_dirs)
    return load_rules(dirs) if dirs else builtin_library()


def apply(mesh: QuadMesh, sequence: str, *, rules: Library | None = None,
          rules_dirs: Iterable[str | PathLike] = ()) -> QuadMesh:
    """The mesh that ``sequence`` (every step with its site) makes of a copy of ``mesh``.

    Raises `topofind.errors.RuleRefused` (with its ``kind``) when a step cannot apply, and
    `topofind.errors.InputError` for an unknown rule or a malformed sequence.
    """
    result = mesh.copy()
    report = Runner(_library(rules, rules_dirs)).run(result, sequence)
    if report.stop_reason is not StopReason.COMPLETED:
        raise RuleRefused(report.message, report.refusal or "no_match")
    return result


def enumerate(mesh: QuadMesh, sequence: str, *, rules: Library | None = None,
              rules_dirs: Iterable[str | PathLike] = (), **options) -> Enumeration:
    """The distinct topologies (up to isomorphism) that ``sequence`` reaches from ``mesh``; a step
    without a site is tried at every site. ``options`` go to
    `topofind.engine.runner.enumerate_sequence` (caps, budgets)."""
    return enumerate_sequence(mesh, sequence, _library(rules, rules_dirs), **options)
