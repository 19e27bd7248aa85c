"""A study file with its ``[search]`` table: the study (parsed by the study's own parser, the
table blanked out) and the search settings (parsed by `topofind.search.config`)."""

from __future__ import annotations

from pathlib import Path

from topofind.errors import InputError

from .config import parse_search_table, strip_search_table

__all__ = ["load_search_study"]


def load_search_study(path=None, example: str | None = None):
    """``(study, config)`` of a study file, or of a shipped example (its file has no [search]
    table: the defaults)."""
    from topofind.exploration.study import BRITISH_MUSEUM_STUDY, parse_study

    path = Path(BRITISH_MUSEUM_STUDY if example else path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text") from None
    config = parse_search_table(text, str(path))
    study = parse_study(strip_search_table(text), str(path), base=path.parent)
    return study, config
