"""A view from values: which mesh a file holds, and a sequence applied next to its input.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> v = build_view(topology_0(), builtin_library(), sequence="G@(0,1)")
>>> v.titles, v.refused, len(v.scenes[1]["new"]) > 0
(['input', 'result of G@(0,1)'], False, True)
>>> v = build_view(topology_0(), builtin_library(), sequence="J@(0,99)")
>>> v.refused, len(v.scenes), v.message.startswith("step 1 (J@(0,99)) refused")
(True, 1, True)
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from topofind.errors import InputError

from .scene import coarse_scene, scene_of

__all__ = ["View", "build_view", "read_viewable"]


@dataclass
class View:
    """What a page shows: its scenes with their headings, and a refusal when there is one."""

    scenes: list[dict]
    titles: list[str]
    message: str | None = None
    refused: bool = False
    sequence: str = ""
    extra: dict = field(default_factory=dict)


def read_viewable(path: str | os.PathLike):
    """A coarse mesh (topofind JSON, COMPAS JSON, OBJ), a dense mesh or a pattern, by its content."""
    from topofind.formats.readers import load_json, read_mesh

    if os.fspath(path).lower().endswith(".json"):
        data = load_json(path)
        kind = data.get("format") if isinstance(data, dict) else None
        if kind == "topofind/dense-mesh":
            from topofind.formats.dense import dense_from_dict

            return dense_from_dict(data, source=os.fspath(path))
        if kind == "topofind/pattern":
            from topofind.formats.patterns import pattern_from_dict

            return pattern_from_dict(data, source=os.fspath(path))
        if kind == "topofind/pattern-result":  # a study design's relaxed pattern (designs/NAME/)
            return _pattern_result(data, os.fspath(path))
    return read_mesh(path)


def _pattern_result(data: dict, source: str):
    import numpy as np

    from topofind.patterns.pattern import Pattern

    try:
        vertices = np.asarray(data["vertices"], float).reshape(-1, 3)
        faces = [list(map(int, f)) for f in data["faces"]]
        singular = np.zeros(len(vertices), bool)
        singular[np.asarray(data.get("singular", []), np.int64)] = True
        if any(not 0 <= i < len(vertices) for f in faces for i in f) or not np.isfinite(vertices).all():
            raise ValueError("a face names an unknown vertex, or a coordinate is not finite")
        return Pattern(vertices, faces, vertex_singular=singular, name="pattern-result")
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise InputError(f"{source}: not a readable pattern result ({exc})") from None


def build_view(mesh, library=None, surface=None, sequence: str | None = None) -> View:
    """The scenes of ``mesh`` and, with ``sequence``, of its result with the new vertices marked.

    A sequence that does not apply leaves one scene (the input) and the refusal in ``message``;
    a sequence that cannot be read raises `InputError`.
    """
    from topofind.engine.mesh import QuadMesh

    first = scene_of(mesh, library, surface)
    if not sequence:
        return View([first], [f"{first['kind']} mesh"])
    if not isinstance(mesh, QuadMesh):
        raise InputError("--sequence applies to a coarse mesh, not to a dense mesh or a pattern")
    from topofind.engine.runner import Runner

    result = mesh.copy()
    report = Runner(library).run(result, sequence)
    if report.stop_reason != "completed":
        return View([first], ["input"], message=report.message, refused=True, sequence=sequence)
    new = set(result.vertices()) - set(mesh.vertices())
    second = coarse_scene(result, None, surface, new_vertices=new)
    return View([first, second], ["input", f"result of {sequence}"], sequence=sequence)
