"""The viewer's speed and sizes: ``topofind view`` on a 10k-face dense mesh in headless Chromium.

Run: ``.venv/bin/python bench/bench_view.py [--faces N]``. The dense mesh is the British Museum
topology 0 densified to about N faces (10,000) on the Williams roof. Printed:

* the time to write the page (Python) and its size, and the coarse mesh's page size;
* in headless Chromium (Debian's ``/usr/bin/chromium``, driven by Playwright): the time from
  navigation to the page being ready (plan and 3-D drawn, handlers bound), the best of three
  loads; then the time of one 3-D redraw after a drag (a frame of interaction). The in-run
  baseline is an empty page loaded the same way, and the ratio is page / empty page, so that a
  loaded machine shows up in both (the target: ready and interactive within 3 s);
* the interactive study report of a study folder given with ``--report DIR``: size and load time.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from _timing import best_of  # noqa: E402 - bench/ is the script's folder

from topofind.dense import densify
from topofind.engine.library import builtin_library
from topofind.examples.british_museum import british_museum_domain, british_museum_surface
from topofind.geometry.decomposition import decompose
from topofind.viewer import build_view, write_view

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]


def load_seconds(browser, path: Path, repeat: int = 3) -> float:
    def once():
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        t0 = time.perf_counter()
        page.goto(path.resolve().as_uri(), timeout=600_000)
        page.wait_for_selector("body[data-ready='1']", state="attached", timeout=600_000)
        t = time.perf_counter() - t0
        page.close()
        return t

    return best_of(once, repeat)[0]


def redraw_seconds(browser, path: Path) -> float:
    """A drag on the 3-D view, timed in the page from the mouse event to the frame drawn."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.goto(path.resolve().as_uri(), timeout=600_000)
    page.wait_for_selector("body[data-ready='1']", state="attached", timeout=600_000)
    box = page.locator("#view3d-0 canvas").bounding_box()
    drawn = int(page.locator("#view3d-0 canvas").get_attribute("data-drawn"))
    page.mouse.move(box["x"] + 100, box["y"] + 100)
    page.mouse.down()
    t0 = time.perf_counter()
    page.mouse.move(box["x"] + 160, box["y"] + 130)
    page.wait_for_function(f"document.querySelector('#view3d-0 canvas').dataset.drawn > {drawn}", timeout=600_000)
    t = time.perf_counter() - t0
    page.mouse.up()
    page.close()
    return t


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--faces", type=int, default=10_000)
    ap.add_argument("--report", metavar="DIR", help="a study output folder: time its interactive report too")
    args = ap.parse_args()
    coarse = decompose(british_museum_domain(), surface=british_museum_surface()).mesh
    dense = densify(coarse, faces=args.faces)
    tmp = Path(tempfile.mkdtemp())
    t_write, _ = best_of(lambda: write_view(tmp / "dense.html", build_view(dense).scenes, "dense"), 3)
    view = build_view(coarse, builtin_library(), british_museum_surface())
    write_view(tmp / "coarse.html", view.scenes, "coarse")
    (tmp / "empty.html").write_text('<!DOCTYPE html><html><body data-ready="1">empty</body></html>')
    print(f"dense mesh: {dense.number_of_faces()} faces, {dense.number_of_vertices()} vertices")
    print(f"page written in {t_write:.3f} s: dense {(tmp / 'dense.html').stat().st_size / 1e6:.2f} MB, "
          f"coarse (20 vertices, every rule's sites) {(tmp / 'coarse.html').stat().st_size / 1e3:.0f} kB")
    if not Path("/usr/bin/chromium").exists():
        print("no /usr/bin/chromium: browser timings skipped (apt-get install -y chromium)")
        return 0
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=FLAGS, headless=True)
        base = load_seconds(browser, tmp / "empty.html")
        t_dense = load_seconds(browser, tmp / "dense.html")
        t_coarse = load_seconds(browser, tmp / "coarse.html")
        t_redraw = redraw_seconds(browser, tmp / "dense.html")
        print(f"empty page (baseline)     {base:7.3f} s")
        print(f"coarse page ready         {t_coarse:7.3f} s  ({t_coarse / base:5.1f} x baseline)")
        print(f"10k-face dense page ready {t_dense:7.3f} s  ({t_dense / base:5.1f} x baseline)  target < 3 s")
        print(f"one 3-D redraw on a drag  {t_redraw:7.3f} s  ({t_redraw / base:5.1f} x baseline)")
        if args.report:
            from topofind.viewer.report import write_interactive_report

            path = write_interactive_report(args.report)
            t_report = load_seconds(browser, path, repeat=1)
            print(f"interactive report {path.stat().st_size / 1e6:.1f} MB, ready in {t_report:.3f} s "
                  f"({t_report / base:5.1f} x baseline)")
        browser.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
