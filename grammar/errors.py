"""Errors raised by the rule language: every problem with a ``.rule`` file is a `DslError`.

``str(error)`` is exactly ``path:line:column: message`` (1-based line and column), so that editors
and terminals can jump to the spot. The parts are also available as attributes.

Examples
--------
>>> from topofind.grammar import DslSyntaxError
>>> err = DslSyntaxError("K.rule", 3, 14, "expected ';', found '}'")
>>> str(err)
"K.rule:3:14: expected ';', found '}'"
>>> (err.path, err.line, err.column)
('K.rule', 3, 14)
"""

from __future__ import annotations

from topofind.errors import InputError

from .ast import SourceSpan

__all__ = ["DslError", "DslSyntaxError", "DslSemanticError"]


class DslError(InputError):
    """A problem in rule text, located at ``path:line:column``.

    Parameters
    ----------
    path : str
        The file name (or ``"<string>"`` for text given directly).
    line, column : int
        1-based position of the offending construct.
    message : str
        What is wrong, in user-facing words.
    context : str, optional
        The offending source line with a caret under the column (not part of ``str()``).
    """

    def __init__(self, path: str, line: int, column: int, message: str, context: str = "") -> None:
        self.path = str(path)
        self.line = int(line)
        self.column = int(column)
        self.message = str(message)
        self.context = context
        super().__init__(str(self))

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}: {self.message}"

    def __reduce__(self):  # keep errors picklable (multiprocessing, pytest-xdist)
        return (type(self), (self.path, self.line, self.column, self.message, self.context))

    @classmethod
    def at(cls, span: SourceSpan, message: str) -> "DslError":
        """Build an error located at a `SourceSpan`.

        Examples
        --------
        >>> from topofind.grammar.ast import SourceSpan
        >>> str(DslSemanticError.at(SourceSpan("A.rule", 2, 5), "unknown name 'q'"))
        "A.rule:2:5: unknown name 'q'"
        """
        return cls(span.path, span.line, span.column, message)


class DslSyntaxError(DslError):
    """The text is not in the rule language (or not UTF-8 text at all).

    ``expected`` holds the names of the grammar terminals that would have been accepted (empty
    when not known); the message already says them in user-facing words.
    """

    expected: frozenset = frozenset()


class DslSemanticError(DslError):
    """The text parses but the rule is refused: unknown names, unsound replacement, clashes."""


def context_line(text: str, line: int, column: int) -> str:
    """Return the source line ``line`` of ``text`` with a caret under ``column``."""
    lines = text.splitlines() or [""]
    if not 1 <= line <= len(lines):
        return ""
    src = lines[line - 1].expandtabs(1)
    return f"{src}\n{' ' * max(column - 1, 0)}^"
