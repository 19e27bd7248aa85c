"""The rule language (DSL) of topofind: parse, check and load ``.rule`` files.

The syntax is documented in `topofind.grammar.parser`; the soundness checks in
`topofind.grammar.check`; the AST handed to the engine in `topofind.grammar.ast`.

Examples
--------
>>> from topofind.grammar import load_library
>>> library = load_library()
>>> sorted(library)[:4]
['A', 'B', 'C', 'D']
>>> library["K"].anchor
('a', 'b')
"""


from __future__ import annotations

if __name__ != "topofind.grammar":  # this folder is mapped into the package by pyproject.toml
    raise ImportError(
        f"'grammar/' is the package topofind.grammar: import topofind.grammar, not {__name__} "
        "(install topofind with `pip install -e .` or `make test`; see docs/architecture.md)"
    )

from pathlib import Path
from typing import Iterable

from .ast import Rule
from .check import RuleShape, check_rule, normalise_rule
from .errors import DslError, DslSemanticError, DslSyntaxError
from .parser import load_rule_file, parse_rules

__all__ = [
    "parse_rules",
    "load_rule_file",
    "load_library",
    "check_rule",
    "normalise_rule",
    "RuleShape",
    "DslError",
    "DslSyntaxError",
    "DslSemanticError",
    "builtin_rules_dir",
]


def builtin_rules_dir() -> Path:
    """The folder of the built-in ``.rule`` files.

    Examples
    --------
    >>> (builtin_rules_dir() / "A.rule").is_file()
    True
    """
    from ..rules import RULES_DIR

    return RULES_DIR


def load_library(extra_dirs: Iterable[str | Path] = (), override: bool = False) -> dict[str, Rule]:
    """Load the built-in rules, then the ``*.rule`` files of each extra folder.

    Parameters
    ----------
    extra_dirs : iterable of str or Path
        User folders, read after the built-in one, in the order given; the files of a folder are
        read in name order.
    override : bool
        If False (default), a rule name defined twice is an error naming both files. If True, the
        definition read later wins.

    Returns
    -------
    dict of str to Rule
        Rules by name, in loading order. Every rule has passed `check_rule`.

    Raises
    ------
    DslError
        A file does not parse or a rule is refused; or a name clash (without ``override``).
    FileNotFoundError
        An extra folder does not exist.

    Examples
    --------
    >>> lib = load_library()
    >>> "J" in lib and lib["J"].actions[0].name
    'collapse_strip'
    """
    if isinstance(extra_dirs, (str, Path)):
        extra_dirs = [extra_dirs]
    folders = [builtin_rules_dir(), *(Path(d) for d in extra_dirs)]
    library: dict[str, Rule] = {}
    for folder in folders:
        if not folder.is_dir():
            raise FileNotFoundError(f"rule folder not found: {folder}")
        for path in sorted(folder.glob("*.rule")):
            for rule in load_rule_file(path):
                previous = library.get(rule.name)
                if previous is not None and not override:
                    raise DslSemanticError.at(
                        rule.span,
                        f"rule '{rule.name}' is already defined in {previous.span.path} "
                        f"(at {previous.span}); pass override=True to let later folders win",
                    )
                library.pop(rule.name, None)
                library[rule.name] = rule
    return library
