"""The built-in rule library: one ``.rule`` file per grammar rule (see `topofind.grammar`)."""

from pathlib import Path

RULES_DIR = Path(__file__).parent
