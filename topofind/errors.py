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
    """A rule (or batch, or sequence) cannot apply here; the mesh is left as it was."""

    exit_code = 1
