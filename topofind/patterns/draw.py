"""Drawing a pattern (matplotlib, Agg backend): plan view and 3-D view, singular faces and
vertices in magenta.

Examples
--------
>>> import tempfile, pathlib
>>> from topofind.engine.examples import topology_0
>>> from topofind.dense import densify
>>> from topofind.patterns import dual
>>> path = pathlib.Path(tempfile.mkdtemp()) / "dual.svg"
>>> draw_pattern(dual(densify(topology_0(), density=2)), path)
>>> path.read_text()[:5]
'<?xml'
"""

from __future__ import annotations

import os

from topofind.dense.draw import MAGENTA, draw_mesh_views

__all__ = ["draw_pattern", "MAGENTA"]


def draw_pattern(pattern, path: str | os.PathLike, title: str | None = None) -> None:
    """Render a `Pattern` to ``path`` (.png or .svg), atomically."""
    if title is None:
        title = (
            f"pattern {pattern.name}: V={pattern.number_of_vertices()} F={pattern.number_of_faces()}, "
            f"{int(pattern.face_singular.sum())} singular faces, "
            f"{int(pattern.vertex_singular.sum())} singular vertices (magenta)"
        )
    draw_mesh_views(
        pattern.vertices, pattern.faces.indices, pattern.faces.offsets, path,
        face_singular=pattern.face_singular, vertex_singular=pattern.vertex_singular, title=title,
    )
