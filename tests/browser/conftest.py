"""Headless Chromium for the browser tests, driven by Playwright.

The browser is Debian's ``chromium`` (Playwright cannot download its own build here). Locally the
tests skip, saying why, when ``/usr/bin/chromium`` or Playwright is missing; in CI (``CI`` set)
they fail instead, so that CI never passes without running them.
"""

import os
import shutil

import pytest

CHROMIUM = os.environ.get("TOPOFIND_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]


def _missing() -> str | None:
    if not os.path.exists(CHROMIUM):
        return f"no Chromium at {CHROMIUM} (install it: apt-get install -y chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "Playwright is not installed (pip install '.[test]')"
    return None


@pytest.fixture(scope="session")
def browser():
    why = _missing()
    if why:
        if os.environ.get("CI"):
            pytest.fail(f"browser tests cannot run in CI: {why}")
        pytest.skip(why)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS, headless=True)
        yield b
        b.close()


class Page:
    """A page with its console errors and every request it made."""

    def __init__(self, browser, path):
        self.errors, self.requests = [], []
        self.page = browser.new_page(viewport={"width": 1400, "height": 1000})
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        # generous: the machine may be shared (plotly's 4.6 MB of script take a while under load);
        # the speed target is measured in bench/bench_view.py, never asserted here
        self.page.set_default_timeout(240_000)
        self.page.goto(path.resolve().as_uri(), timeout=240_000)
        self.page.wait_for_selector("body[data-ready='1']", state="attached", timeout=240_000)

    def outside_requests(self):
        return [u for u in self.requests if not u.startswith(("file:", "data:", "blob:", "about:"))]


@pytest.fixture
def open_page(browser):
    pages = []

    def _open(path):
        p = Page(browser, path)
        pages.append(p)
        return p

    yield _open
    for p in pages:
        p.page.close()


def coloured_fraction(png: bytes) -> float:
    """The share of a screenshot's pixels that are coloured (not white, grey or black): an empty
    plotly scene has only grey axes, a drawn mesh or frame has its colours."""
    import io

    import numpy as np
    from PIL import Image

    a = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).reshape(-1, 3).astype(int)
    return float(((a.max(axis=1) - a.min(axis=1)) > 40).mean())


@pytest.fixture
def coloured():
    return coloured_fraction


@pytest.fixture(scope="session")
def load_page(browser):
    """Open a page for a module-scoped fixture (closing it is the caller's)."""
    return lambda path: Page(browser, path)
