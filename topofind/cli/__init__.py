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
from topofind.errors import INTERNAL_ERROR_EXIT, InputError, TopofindError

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
    "coarsen",
    "pattern",
    "relax",
    "formfind",
    "frame",
    "design",
    "explore",
    "metrics",
    "view",
    "search",
]


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (and exit 2), like every other error."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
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
    except OSError as exc:  # the environment, not a bug: a file that cannot be read or written
        print(f"topofind {args.command}: {os_error_message(exc)}", file=sys.stderr)
        return InputError.exit_code
    except Exception as exc:  # a bug, never the user's input: one line, the traceback in a file
        report = _save_traceback(argv)
        print(f"topofind {args.command}: internal error ({type(exc).__name__}: {_first_line(exc)}); this is a "
              f"bug in topofind, not in your input. The traceback is in {report}", file=sys.stderr)
        return INTERNAL_ERROR_EXIT


def os_error_message(exc: OSError) -> str:
    """One line for an `OSError`: the file, then what the system says.

    Examples
    --------
    >>> os_error_message(PermissionError(13, "Permission denied", "/x/out.json"))
    '/x/out.json: Permission denied'
    >>> os_error_message(OSError(30, "Read-only file system", "/a", None, "/b"))
    '/a -> /b: Read-only file system'
    """
    where = " -> ".join(str(f) for f in (exc.filename, exc.filename2) if f is not None)
    what = exc.strerror or _first_line(exc) or type(exc).__name__
    return f"{where}: {what}" if where else what


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0][:300] if text else ""


def _save_traceback(argv) -> str:
    """Write the traceback of the exception being handled, with the command line, to a file."""
    import platform
    import tempfile
    import traceback

    with tempfile.NamedTemporaryFile("w", prefix="topofind-crash-", suffix=".txt", delete=False) as f:
        command = " ".join(sys.argv[:1] + list(sys.argv[1:] if argv is None else argv))
        f.write(f"topofind {__version__}, Python {platform.python_version()} on {platform.platform()}\n")
        f.write(f"command: {command}\n\n")
        traceback.print_exc(file=f)
    return f.name


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
