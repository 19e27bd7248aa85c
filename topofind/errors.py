"""The errors a user can cause, each with the place it points at.

Every error the command line reports is a `TopofindError`: it prints as one line (or a few) that
name the file, line, vertex or rule at fault, and maps to exit code 2 (bad input) unless it says
otherwise. A refused rule application is not an error of the input: it is `RuleRefused` (exit 1).
"""

from __future__ import annotations

__all__ = ["TopofindError", "InputError", "RuleRefused"]


class TopofindError(Exception):
    """Base class of topofind's user-facing errors."""

    exit_code = 2


class InputError(TopofindError, ValueError):
    """A file, argument or value given by the user is malformed."""


class RuleRefused(TopofindError):
    """A rule (or batch, or sequence) cannot apply here; the mesh is left as it was.

    ``kind`` says why: ``"no_match"`` (the pattern or a condition does not hold there),
    ``"propagation"`` (the strips cannot absorb the change), ``"collapse"`` (a strip collapse would
    pinch or delete a boundary), or ``"invalid_result"``: the rewrite itself would have broken the
    mesh (a non-manifold edge, an edge drawn twice). The last one means the rule lacks a condition:
    `topofind verify` reports it as a counterexample.
    """

    exit_code = 1

    def __init__(self, message: str, kind: str = "no_match"):
        super().__init__(message)
        self.kind = kind
