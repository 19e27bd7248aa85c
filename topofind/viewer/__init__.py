"""Interactive views in one self-contained HTML file: meshes for rule authoring, study reports.

* `scene`: a coarse mesh, dense mesh or pattern as plain values (keys, half-edges, strips,
  singularities, rule sites);
* `build`: which mesh a file holds, a sequence's result next to its input;
* `page`: the page (plan in SVG, 3-D with plotly's bundled JavaScript, embedded once);
* `report`: the interactive study report (`write_interactive_report`);
* `notebook`: the ``_repr_html_`` of meshes and study results.
"""

from .build import View, build_view, read_viewable
from .page import view_html, write_view
from .scene import coarse_scene, dense_scene, pattern_scene, rule_sites, scene_of

__all__ = ["View", "build_view", "read_viewable", "view_html", "write_view", "coarse_scene", "dense_scene",
           "pattern_scene", "rule_sites", "scene_of"]
