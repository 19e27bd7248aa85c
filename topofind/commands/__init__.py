"""Sub-commands of the `topofind` command line, one module each.

Each module defines ``register(subparsers)``, which adds its parser and sets ``func`` to a function
``run(args) -> int`` (the exit code). Commands parse arguments, call the library's pure stages,
and write files atomically; the stages know nothing of the command line.
"""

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
]
