"""The ``_repr_html_`` of meshes and study results: the viewer inline in Jupyter.

Each representation is the viewer's whole page in an ``<iframe srcdoc>``, so that its script
runs in any notebook front end and its style does not leak into the notebook. A page carries
plotly's bundled JavaScript (about 4.6 MB), so a notebook that shows many meshes grows by that
much per output.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> html = topology_0()._repr_html_()
>>> html.startswith("<iframe"), "scene-data" in html
(True, True)
"""

from __future__ import annotations

import os
from html import escape

__all__ = ["inline", "mesh_html", "study_html"]


def inline(page: str, height: int = 640) -> str:
    """A page as an iframe for a notebook cell."""
    return (f'<iframe srcdoc="{escape(page, quote=True)}" style="width:100%;height:{height}px;border:0" '
            'sandbox="allow-scripts allow-same-origin"></iframe>')


def mesh_html(mesh, library=None) -> str:
    """A coarse mesh (with the built-in rules' sites), a dense mesh or a pattern, inline."""
    from topofind.engine.mesh import QuadMesh

    from .build import build_view
    from .page import view_html

    if library is None and isinstance(mesh, QuadMesh):
        from topofind.engine.library import builtin_library

        library = builtin_library()
    view = build_view(mesh, library)
    return inline(view_html(view.scenes, repr(mesh), titles=view.titles), height=900)


def study_html(out_dir: str | os.PathLike) -> str:
    """A study's interactive report, inline (built from its output folder)."""
    from .report import interactive_report_html, report_data

    return inline(interactive_report_html(report_data(out_dir)), height=1400)
