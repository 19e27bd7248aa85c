"""Every example on the documentation pages runs: the pages' ``>>>`` lines are doctests."""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
PAGES = sorted(p for p in (ROOT / "docs").rglob("*.md")
               if re.search(r"^\s*>>> ", p.read_text(encoding="utf-8"), re.M))  # pages with examples


def test_the_pages_have_examples():
    assert {p.name for p in PAGES} >= {"index.md", "rule-language.md", "sequences.md", "studies.md", "viewer.md"}


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT / "docs")))
def test_the_examples_of_a_page_run(page, monkeypatch):
    monkeypatch.chdir(ROOT)  # examples read files as a user in the repository would
    result = doctest.testfile(str(page), module_relative=False, optionflags=doctest.ELLIPSIS, verbose=False)
    assert result.attempted > 0 and result.failed == 0, f"{page}: {result.failed} of {result.attempted} failed"
