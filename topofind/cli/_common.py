"""Helpers shared by the sub-commands: loading meshes and rule libraries with clear errors."""

from __future__ import annotations

import argparse

from topofind.errors import InputError


def number(text: str) -> float:
    """An argparse type: a float, with a plain message when it is not one."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def integer(text: str) -> int:
    """An argparse type: an int, with a plain message when it is not one."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def load_library(rules_dirs=(), override: bool = False):
    """The compiled rule library, with DSL errors turned into one-line input errors."""
    from topofind.engine.library import builtin_library, load_rules
    from topofind.grammar import DslError

    try:
        if not rules_dirs and not override:
            return builtin_library()
        return load_rules(rules_dirs, override=override)
    except DslError as exc:
        raise InputError(str(exc)) from None
    except OSError as exc:
        raise InputError(f"cannot read rules: {exc}") from None


def read_mesh(path, allow_polygons: bool = False):
    from topofind.formats import read_mesh as _read

    return _read(path, allow_polygons=allow_polygons)


def write_mesh(mesh, path):
    from topofind.formats import write_mesh as _write

    try:
        _write(mesh, path)
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None


def add_rules_dir_argument(parser) -> None:
    parser.add_argument(
        "--rules-dir", action="append", default=[], metavar="DIR",
        help="a folder of .rule files loaded after the built-in library (repeatable)",
    )
    parser.add_argument(
        "--override", action="store_true",
        help="let rules of --rules-dir replace built-in rules of the same name",
    )
