"""Applying rules: one, or a batch propagated once, inside a transaction.

A batch is several local rules applied one after the other and then propagated once (the paper's
editing loop: E or F on the top and bottom quads of a ring are only valid together,
docs/algorithms.md §2.5). Whatever goes wrong (no match, a failed propagation, a refused collapse, a
non-manifold result) the mesh is restored exactly and `RuleRefused` carries the reason.

Examples
--------
>>> from topofind.engine.examples import grid
>>> from topofind.engine.library import builtin_library
>>> m = grid(3, 1)  # three quads in a row; keys 0-3 along the bottom, 4-7 along the top
>>> result = apply_rule(m, builtin_library()["K"], (2, 6))  # split the row: both neighbours re-gridded
>>> m.number_of_faces(), result.regridded
(6, 2)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from topofind.errors import Refusal, RewriteError, RuleRefused

from .collapse import CollapseError
from .mesh import MeshError, QuadMesh
from .propagation import PropagationError, propagate
from .rewrite import CompiledRule, NoMatch

__all__ = ["ApplyResult", "apply_rule", "apply_batch", "RuleRefused"]


@dataclass(frozen=True)
class ApplyResult:
    steps: tuple[tuple[str, tuple[int, int]], ...]  # (rule name, site) applied
    regridded: int  # faces re-gridded by the propagation
    new_vertices: int
    new_faces: int


def apply_rule(mesh: QuadMesh, rule: CompiledRule, site: tuple[int, int]) -> ApplyResult:
    """Apply one rule at a site (a half-edge ``(u, v)``) and propagate."""
    return apply_batch(mesh, [(rule, site)])


def apply_batch(mesh: QuadMesh, steps: Sequence[tuple[CompiledRule, tuple[int, int]]],
                atomic: bool = True) -> ApplyResult:
    """Apply local rules one after the other, then propagate once.

    Parameters
    ----------
    atomic : bool
        Undo everything on a refusal (the default). False skips the journal, for a caller that
        throws the mesh away when the batch is refused (enumeration's attempts on a copy).

    Raises
    ------
    RuleRefused
        With the reason, if any step does not match or the propagation fails; the mesh is then
        exactly as it was (keys and key counters included), unless ``atomic`` is False.
    """
    v0, f0 = mesh.number_of_vertices(), mesh.number_of_faces()
    try:
        if atomic:
            with mesh.transaction():
                regridded = _apply(mesh, steps)
        else:
            regridded = _apply(mesh, steps)
    except NoMatch as exc:
        raise RuleRefused(f"{exc}", Refusal.NO_MATCH) from None
    except PropagationError as exc:
        label = _label(steps)
        raise RuleRefused(f"{label}: propagation failed: {exc}", Refusal.PROPAGATION) from None
    except CollapseError as exc:
        raise RuleRefused(f"{_label(steps)}: {exc}", Refusal.COLLAPSE) from None
    except MeshError as exc:
        raise RuleRefused(f"{_label(steps)}: the result would not be a valid mesh: {exc}", Refusal.INVALID_RESULT) from None
    except RewriteError as exc:  # strip addition and deletion refusals (topofind.engine.addition, deletion)
        raise RuleRefused(f"{_label(steps)}: {exc}", Refusal.STRIP) from None
    return ApplyResult(
        tuple((r.name, s) for r, s in steps),
        regridded,
        mesh.number_of_vertices() - v0,
        mesh.number_of_faces() - f0,
    )


def _apply(mesh: QuadMesh, steps) -> int:
    dirty: list[int] = []
    for rule, site in steps:
        match = rule.match_site(mesh, site)
        dirty.extend(rule.rewrite(mesh, match))
    regridded = propagate(mesh, dirty)
    leftover = [f for f, h in mesh.hanging.items() if h]
    if leftover:  # pragma: no cover - propagate() empties the worklist
        raise PropagationError(f"faces {leftover} still have hanging vertices")
    return regridded


def _label(steps) -> str:
    return " + ".join(f"{r.name}@({','.join(map(str, s))})" for r, s in steps)
