"""The viewer's page: scenes (`topofind.viewer.scene`) in one self-contained HTML file.

The page carries its script, its style and the scenes as JSON; the plan is SVG and the 3-D view
a canvas drawn by the page's own script, so it needs no plotting library, requests nothing outside
the file, works offline and can be mailed. (The study report, `topofind.viewer.report`, embeds
plotly's bundled JavaScript once, with `plotly_js`.)

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> from topofind.viewer.scene import coarse_scene
>>> html = view_html([coarse_scene(topology_0(), builtin_library())], "topology 0")
>>> html.startswith("<!DOCTYPE html>"), "scene-data" in html, html.count("<script") == 2
(True, True, True)
"""

from __future__ import annotations

import json
import os
from functools import lru_cache
from html import escape
from importlib import resources
from pathlib import Path

__all__ = ["plotly_js", "asset", "json_script", "view_html", "write_view"]


@lru_cache(maxsize=None)
def plotly_js() -> str:
    """plotly's bundled JavaScript (about 4.6 MB), read once per process."""
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def asset(name: str) -> str:
    """A file shipped with this package (the page's script and style)."""
    return resources.files("topofind.viewer").joinpath(name).read_text(encoding="utf-8")


def json_script(data, element_id: str) -> str:
    """``data`` as a JSON script element that no string inside it can close early.

    >>> json_script({"a": "</script>"}, "d")
    '<script type="application/json" id="d">{"a":"<\\\\/script>"}</script>'
    """
    text = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return f'<script type="application/json" id="{escape(element_id)}">{text}</script>'


def _panel(i: int, title: str) -> str:
    return (f'<section class="panel"><h2>{escape(title)}: plan</h2><div class="plan-holder" id="plan-{i}"></div>'
            f'<h2>{escape(title)}: 3-D</h2><div class="view3d" id="view3d-{i}"></div></section>')


def _tools(coarse: bool, sequence: str) -> str:
    keys = "checked" if coarse else ""
    parts = [
        '<h2>Show</h2>',
        f'<label><input type="checkbox" id="show-keys" {keys}> vertex keys</label><br>',
        '<label><input type="checkbox" id="show-singular" checked> singularities (colour = valence)</label><br>',
        '<label><input type="checkbox" id="show-poles" checked> poles</label><br>',
    ]
    if coarse:
        parts += [
            '<label><input type="checkbox" id="show-strips" checked> the strip of the hovered half-edge</label>',
            '<h2>Half-edge</h2><div id="info">Hover a half-edge (the short segments inside the faces); '
            'click it to keep it here.</div>',
            '<h2>Sequence</h2>',
            f'<textarea id="sequence" spellcheck="false">{escape(sequence)}</textarea>',
            '<button id="copy">copy</button> <button id="clear">clear</button><div id="status"></div>',
            '<h2>Rules (click one, then a green site)</h2><ul id="rules"></ul>',
        ]
    else:
        parts.append('<div id="status"></div>')
    return "".join(parts)


def view_html(scenes: list[dict], title: str, titles: list[str] | None = None, message: str | None = None,
              sequence: str = "") -> str:
    """The whole page for ``scenes`` (the first is the one whose sites can be picked).

    Parameters
    ----------
    scenes : list of dict
        Scenes from `topofind.viewer.scene`; a second one is drawn next to the first (the result
        of a sequence).
    title : str
        The page's heading.
    titles : list of str, optional
        One heading per scene (``"input"``, ``"result"`` by default).
    message : str, optional
        A refusal or warning shown above the views.
    sequence : str
        The sequence box's starting text.
    """
    if titles is None:
        titles = ["input", "result"] if len(scenes) > 1 else [f"{scenes[0]['kind']} mesh"]
    banner = f'<div class="refusal" id="message">{escape(message)}</div>' if message else ""
    panels = "".join(_panel(i, t) for i, t in enumerate(titles))
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{escape(title)}</title><style>{asset('view.css')}</style>"
        "</head><body>"
        f"<header><h1>{escape(title)}</h1></header>{banner}"
        f"<main><aside>{_tools(scenes[0]['kind'] == 'coarse', sequence)}</aside>"
        f"<div class=\"panels\">{panels}</div></main>"
        f"{json_script({'scenes': scenes}, 'scene-data')}"
        f"<script>{asset('view.js')}</script></body></html>\n"
    )


def write_view(path: str | os.PathLike, scenes: list[dict], title: str, **kwargs) -> Path:
    """Write `view_html` to ``path`` atomically; returns the path."""
    from topofind.formats.atomic import atomic_write

    with atomic_write(path, "w") as fh:
        fh.write(view_html(scenes, title, **kwargs))
    return Path(path)
