"""The `topofind` command line: ``topofind COMMAND ...`` (see ``topofind --help``).

One module per sub-command. Each module defines ``register(subparsers)``, which adds its parser
and sets ``func`` to a function ``run(args) -> int`` (the exit code). Commands parse arguments, call the library's pure stages,
and write files atomically; the stages know nothing of the command line.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from topofind import __version__
from topofind.errors import INTERNAL_ERROR_EXIT, TopofindError

COMMAND_MODULES = [
    "rules",
    "check",
    "info",
    "apply",
    "enumerate",
    "verify",
    "table1",
    "decompose",
    "densify",
    "pattern",
    "relax",
    "formfind",
    "frame",
    "design",
    "explore",
    "metrics",
    "search",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="topofind",
        description="Topology finding of structural patterns: coarse quad meshes, grammar rules, exploration.",
    )
    parser.add_argument("--version", action="version", version=f"topofind {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"topofind.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"topofind.cli.{name}":
                continue  # a command not written yet
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except TopofindError as exc:
        print(f"topofind {args.command}: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("topofind: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`topofind ... | head`): stop quietly
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except Exception as exc:  # a bug, never the user's input: one line, the traceback in a file
        report = _save_traceback()
        print(f"topofind {args.command}: internal error ({type(exc).__name__}: {exc}); this is a bug in "
              f"topofind, not in your input. The traceback is in {report}", file=sys.stderr)
        return INTERNAL_ERROR_EXIT


def _save_traceback() -> str:
    import tempfile
    import traceback

    with tempfile.NamedTemporaryFile("w", prefix="topofind-crash-", suffix=".txt", delete=False) as f:
        traceback.print_exc(file=f)
    return f.name


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
