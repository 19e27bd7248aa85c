"""The errors topofind raises on purpose, under one root, each with the place it points at.

Every error the command line reports is a `TopofindError`: it prints as one line (or a few) that
name the file, line, vertex or rule at fault. Its class says what kind of failure it is, and the
kind gives the exit code of the command line:

========================  ====  ===============================================================
class                     exit  meaning
========================  ====  ===============================================================
(success)                 0
`RuleRefused`             1     a rule, batch or sequence cannot apply here; nothing changed
`RewriteError`            1     the engine's own refusals (`NoMatch`, `PropagationError`,
                                `CollapseError`); `MeshError` is bad input (2)
`InputError`              2     a file, argument or value given by the user is malformed
                                (`topofind.grammar.DslError` for rule files)
`ComputationError`        4     the input is well formed but the numerics fail: a mechanism, a
                                diverging relaxation, a singular equilibrium
(anything else)           3     an internal error: a bug (the command line says so)
========================  ====  ===============================================================

Examples
--------
>>> from topofind.engine import MeshError, NoMatch
>>> issubclass(NoMatch, RewriteError) and issubclass(MeshError, TopofindError)
True
>>> from topofind.grammar import DslError
>>> issubclass(DslError, InputError), InputError.exit_code, ComputationError.exit_code
(True, 2, 4)
"""

from __future__ import annotations

from enum import StrEnum

__all__ = [
    "TopofindError", "InputError", "RuleRefused", "Refusal", "RewriteError", "ComputationError", "INTERNAL_ERROR_EXIT",
]

INTERNAL_ERROR_EXIT = 3
"""The exit code of an unexpected exception: a bug, never the user's input."""


class TopofindError(Exception):
    """Base class of topofind's user-facing errors."""

    exit_code = 2


class InputError(TopofindError, ValueError):
    """A file, argument or value given by the user is malformed."""


class Refusal(StrEnum):
    """Why a rule could not apply (the ``kind`` of a `RuleRefused`)."""

    NO_MATCH = "no_match"
    """The pattern or a condition does not hold at the site."""
    PROPAGATION = "propagation"
    """The strips cannot absorb the change."""
    COLLAPSE = "collapse"
    """A strip collapse would pinch or delete a boundary."""
    STRIP = "strip"
    """A strip addition, or a deletion that keeps the boundaries, cannot be carried out there."""
    LIZARD = "lizard"
    """A lizard walk leaves the mesh or one of its additions is refused."""
    INVALID_RESULT = "invalid_result"
    """The rewrite itself would have broken the mesh (a non-manifold edge, an edge drawn twice):
    the rule lacks a condition, and `topofind verify` reports it as a counterexample."""


class RuleRefused(TopofindError):
    """A rule (or batch, or sequence) cannot apply here; the mesh is left as it was.

    ``kind`` (a `Refusal`) says why.
    """

    exit_code = 1

    def __init__(self, message: str, kind: Refusal | str = Refusal.NO_MATCH):
        super().__init__(message)
        self.kind = Refusal(kind)

    def __reduce__(self):  # picklable across worker processes
        return (type(self), (str(self), self.kind))


class RewriteError(TopofindError):
    """Base class of the rewrite engine's errors (`topofind.engine`): a match, a propagation or a
    collapse that cannot be carried out, or a mesh that cannot be built as asked."""

    exit_code = 1


class ComputationError(TopofindError):
    """The input is well formed, but a numerical stage cannot produce a result from it: a frame
    that is a mechanism, a relaxation that diverges, an equilibrium without a unique solution."""

    exit_code = 4
