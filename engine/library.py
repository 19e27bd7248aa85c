"""The rule library: built-in rules A-K (and variants) plus the user's rule folders, compiled.

Examples
--------
>>> lib = builtin_library()
>>> sorted(lib)[:4]
['A', 'B', 'C', 'D']
>>> lib["K"].description.startswith("split")
True
"""

from __future__ import annotations

from functools import lru_cache
from os import PathLike
from typing import Iterable

from .rewrite import CompiledRule, compile_rule

__all__ = ["load_rules", "builtin_library"]


def load_rules(extra_dirs: Iterable[str | PathLike] = (), override: bool = False) -> dict[str, CompiledRule]:
    """Load and compile the built-in library and the rule files of ``extra_dirs``.

    A user rule whose name is already taken is an error (naming both files) unless ``override``.
    Raises `topofind.grammar.DslError` subclasses on any syntax or soundness problem.
    """
    from topofind.grammar import load_library

    rules = load_library(tuple(extra_dirs), override=override)
    return {name: compile_rule(rule) for name, rule in rules.items()}


@lru_cache(maxsize=1)
def _builtin() -> dict[str, CompiledRule]:
    return load_rules()


def builtin_library() -> dict[str, CompiledRule]:
    """The compiled built-in library (loaded once per process)."""
    return dict(_builtin())
