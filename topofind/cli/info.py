"""``topofind info MESH [--json]``: V, E, F, chi, boundaries, strips, singularities, problems.

Also lists every vertex key with its kind (interior, boundary, corner, pole) and valence, and every
strip by the index that ``densify --strip-density K=N`` takes, with its faces and its edges (the
rungs, ``u-v``, any of which also names the strip).
"""

from __future__ import annotations

import json

from ._common import read_mesh


def register(sub) -> None:
    p = sub.add_parser("info", help="summarise a coarse mesh (topofind JSON, COMPAS JSON or OBJ)")
    p.add_argument("mesh", metavar="MESH")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (a stable contract)")
    p.add_argument("--draw", metavar="FILE", help="draw the mesh's plan with its vertex keys (.png or .svg)")
    p.add_argument("--labels", nargs="?", const="vertices", choices=("vertices", "halfedges"), default="vertices",
                   help="with --draw: write the coarse mesh's vertex keys (and, with 'halfedges', every half-edge u,v)")
    p.set_defaults(func=run)


def vertex_list(mesh) -> list[dict]:
    """Every vertex key with its kind, valence and index (singular when not 0), in key order.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> vertex_list(grid(2, 1))[:2]
    [{'key': 0, 'kind': 'corner', 'valence': 2, 'index': '1/4'}, {'key': 1, 'kind': 'boundary', 'valence': 3, 'index': '0'}]
    """
    from topofind.engine.topology import vertex_index

    return [{"key": v, "kind": mesh.vertex_kind(v), "valence": mesh.valence(v), "index": str(vertex_index(mesh, v))}
            for v in sorted(mesh.vertex)]


def strip_list(mesh) -> list[dict] | None:
    """Every strip by index (the order `collect_strips` gives, which ``--strip-density`` uses),
    with its faces, its ends and its edges ``[u, v]``; ``None`` if the mesh has no strips
    (faces that are not quads).

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> [(s["index"], s["edges"]) for s in strip_list(grid(2, 1))]
    [(0, [[0, 1], [3, 4]]), (1, [[2, 5], [1, 4], [0, 3]]), (2, [[1, 2], [4, 5]])]
    """
    from topofind.engine import MeshError
    from topofind.engine.strips import collect_strips

    try:
        strips = collect_strips(mesh)
    except MeshError:
        return None
    return [{"index": i, "faces": list(s.faces), "closed": s.closed, "ends": list(s.ends) if s.ends else None,
             "edges": [sorted(r) for r in s.rungs if r[0] != r[1]]}
            for i, s in enumerate(strips)]


def format_listing(vertices: list[dict], strips: list[dict] | None) -> str:
    """The text form of `vertex_list` and `strip_list`."""
    lines = ["  vertex keys      key kind valence (index, when not 0: singular)"]
    cells = [f"{v['key']} {v['kind']} {v['valence']}" + (f" ({v['index']})" if v["index"] != "0" else "") for v in vertices]
    lines += ["    " + " | ".join(cells[i:i + 6]) for i in range(0, len(cells), 6)]
    if strips is not None:
        lines.append("  strip index      faces, ends: edges u-v (--strip-density K=N takes the index or an edge)")
        for s in strips:
            ends = "closed" if s["closed"] else "-".join(s["ends"])
            edges = " ".join(f"{u}-{v}" for u, v in s["edges"])
            lines.append(f"    {s['index']:>3}: {len(s['faces'])} faces, {ends}: {edges}")
    return "\n".join(lines)


def run(args) -> int:
    from topofind.engine.summary import format_summary, summarize

    from ._common import Output, guard_outputs

    guard_outputs([args.mesh], [Output(args.draw, "--draw", "drawing")])
    mesh = read_mesh(args.mesh, allow_polygons=True)
    summary = summarize(mesh)
    vertices, strips = vertex_list(mesh), strip_list(mesh)
    if args.draw:
        from topofind.geometry.draw import draw_coarse_mesh

        draw_coarse_mesh(mesh, args.draw, labels=args.labels)
    if args.json:
        keys = ["vertices", "edges", "faces", "euler", "boundaries", "quads", "pseudo_quads",
                "other_faces", "poles", "strips", "singularities", "valid", "problems"]
        out = {k: summary[k] for k in keys} | {"vertex_list": vertices, "strip_list": strips}
        out.update(two_colourings(mesh) if summary["valid"] else {"two_colourable": None})
        print(json.dumps(out, indent=2))
    else:
        print(format_summary(summary, args.mesh))
        print(format_listing(vertices, strips))
    return 0


def two_colourings(mesh) -> dict:
    """The two-colouring fields of ``info --json``: strips (crossing strips differ; the strips are
    numbered as `collect_strips` lists them), polyedges (listed with their vertex keys) and vertices.
    A colouring is null when there is none."""
    from topofind.engine.colouring import polyedge_two_colouring, strip_two_colouring, vertex_two_colouring

    strips = strip_two_colouring(mesh)
    chains, poly = polyedge_two_colouring(mesh)
    vertices = vertex_two_colouring(mesh)
    return {
        "two_colourable": strips is not None,
        "strip_colouring": [strips[i] for i in sorted(strips)] if strips is not None else None,
        "polyedges": [list(c) for c in chains],
        "polyedge_colouring": [poly[i] for i in sorted(poly)] if poly is not None else None,
        "vertex_colouring": {str(v): c for v, c in sorted(vertices.items())} if vertices is not None else None,
    }
