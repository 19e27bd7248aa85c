"""What the viewer shows, as plain JSON-able values: a mesh turned into a *scene*.

A scene is a dict that the page's script draws; nothing here knows about HTML. Three kinds:

``"coarse"`` (a `topofind.engine.QuadMesh`)
    ``keys`` (vertex keys), ``xyz`` (plan coordinates with z lifted onto the surface when one was
    given), ``faces`` (``{"key", "cycle", "pole"}``), ``halfedges`` (``[u, v, face, twin_face,
    strip]``; only the half-edges that lie in a face), ``strips`` (``{"faces", "closed",
    "ends"}``), ``singular`` (``[key, where, valence]``), ``poles``, ``rules`` (rule name ->
    ``{"description", "sites"}``, every site where the rule matches) and ``new`` (vertex keys
    that an applied sequence added).
``"dense"`` (a `topofind.dense.DenseMesh`) and ``"pattern"`` (a `topofind.patterns.Pattern`)
    ``xyz``, ``faces`` (lists of vertex indices), ``singular`` (vertex indices) and ``poles``.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> s = coarse_scene(topology_0(), builtin_library())
>>> s["kind"], len(s["keys"]), len(s["faces"]), len(s["strips"])
('coarse', 20, 12, 9)
>>> [0, 1] in s["rules"]["G"]["sites"]
True
>>> sorted(v for v, where, k in s["singular"] if where == "interior")
[5, 6, 13, 14]
"""

from __future__ import annotations

import numpy as np

__all__ = ["coarse_scene", "dense_scene", "pattern_scene", "scene_of", "rule_sites"]


def _round(a, digits: int = 4) -> list:
    """Coordinates rounded for the page (0.1 mm on metre-sized meshes keeps pages small)."""
    return np.round(np.asarray(a, float), digits).tolist()


def rule_sites(mesh, library) -> dict[str, dict]:
    """Every rule of ``library`` with its description and the sites ``[u, v]`` where it matches.

    ``edge`` is true for a strip rule anchored on an edge (J): its sites are edges ``u < v``, and
    either half-edge of the edge stands for the site.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> from topofind.engine.library import builtin_library
    >>> sites = rule_sites(grid(1, 1), builtin_library())
    >>> sites["K"]["sites"][:2]
    [[0, 1], [1, 3]]
    """
    out = {}
    for name in sorted(library):
        rule = library[name]
        sites = sorted({tuple(m.site) for m in rule.matches(mesh)})
        edge = bool(rule.edge_anchor and rule.is_strip_rule)  # a strip rule sees the edge, not a side
        out[name] = {"description": rule.description, "sites": [list(s) for s in sites], "edge": edge}
    return out


def _strip_table(mesh) -> tuple[list[dict], dict]:
    """The strips, and the strip index of every (unordered) edge that is one of their rungs."""
    from topofind.engine.mesh import MeshError
    from topofind.engine.strips import collect_strips

    try:
        strips = collect_strips(mesh)
    except MeshError:  # a mesh with problems still shows; it just has no strips
        return [], {}
    table, of_edge = [], {}
    for i, s in enumerate(strips):
        table.append({"faces": list(s.faces), "closed": s.closed, "ends": list(s.ends or ())})
        for e in s.edges:
            of_edge[e] = i
    return table, of_edge


def coarse_scene(mesh, library=None, surface=None, new_vertices=()) -> dict:
    """The scene of a coarse mesh: keys, faces, half-edges with strips, singularities, rule sites.

    Parameters
    ----------
    mesh : QuadMesh
    library : dict of rule name to CompiledRule, optional
        Rules whose sites are listed (none without it).
    surface : a surface with ``evaluate(xy) -> (n, 3)``, optional
        Lifts the 3-D view onto it; without one the vertices keep their own z.
    new_vertices : iterable of int
        Keys to mark as new (added by a sequence).
    """
    from topofind.engine.topology import singularities

    keys = mesh.vertices()
    xyz = np.array([mesh.vertex[k]["xyz"] for k in keys], float).reshape(-1, 3)
    if surface is not None and len(keys):
        xyz = np.asarray(surface.evaluate(xyz[:, :2]), float)
    strips, of_edge = _strip_table(mesh)
    halfedges = []
    for u in sorted(mesh.halfedge):
        for v in sorted(mesh.halfedge[u]):
            f = mesh.halfedge[u][v]
            if f is not None:
                halfedges.append([u, v, f, mesh.halfedge[v][u], of_edge.get(frozenset((u, v)))])
    return {
        "kind": "coarse",
        "keys": keys,
        "xyz": _round(xyz),
        "faces": [{"key": f, "cycle": list(mesh.face[f]), "pole": mesh.face_pole.get(f)} for f in mesh.faces()],
        "halfedges": halfedges,
        "strips": strips,
        "singular": [[v, where, k] for v, (where, k) in sorted(singularities(mesh).items())],
        "poles": sorted(mesh.poles()),
        "rules": rule_sites(mesh, library) if library else {},
        "new": sorted(set(new_vertices)),
    }


def _polygon_scene(kind: str, vertices, faces, singular, poles=()) -> dict:
    return {
        "kind": kind,
        "xyz": _round(vertices),
        "faces": [list(map(int, f)) for f in faces],
        "singular": sorted(int(i) for i in singular),
        "poles": sorted(int(i) for i in poles),
    }


def dense_scene(dense) -> dict:
    """The scene of a dense mesh: positions, faces, singular vertices and poles.

    Examples
    --------
    >>> from topofind.dense import densify
    >>> from topofind.engine.examples import topology_0
    >>> s = dense_scene(densify(topology_0(), density=2))
    >>> s["kind"], len(s["faces"]), len(s["singular"])
    ('dense', 48, 8)
    """
    return _polygon_scene("dense", dense.vertices, dense.faces, dense.singular_vertices(), dense.poles)


def pattern_scene(pattern) -> dict:
    """The scene of a structural pattern: positions, faces of any degree, singular vertices."""
    return _polygon_scene("pattern", pattern.vertices, pattern.faces.tolist(),
                          np.flatnonzero(pattern.vertex_singular))


def scene_of(mesh, library=None, surface=None) -> dict:
    """The scene of a coarse mesh, a dense mesh or a pattern, by its type."""
    from topofind.dense.mesh import DenseMesh
    from topofind.patterns.pattern import Pattern

    if isinstance(mesh, DenseMesh):
        return dense_scene(mesh)
    if isinstance(mesh, Pattern):
        return pattern_scene(mesh)
    return coarse_scene(mesh, library, surface)
