"""The built-in rule library: one ``.rule`` file per grammar rule (see `topofind.grammar`)."""

if __name__ != "topofind.rules":  # this folder is mapped into the package by pyproject.toml
    raise ImportError(
        f"'rules/' is the package topofind.rules: import topofind.rules, not {__name__} "
        "(install topofind with `pip install -e .` or `make test`; see docs/architecture.md)"
    )

from pathlib import Path

RULES_DIR = Path(__file__).parent
