"""``topofind info MESH [--json]``: V, E, F, chi, boundaries, strips, singularities, problems."""

from __future__ import annotations

import json

from ._common import read_mesh


def register(sub) -> None:
    p = sub.add_parser("info", help="summarise a coarse mesh (topofind JSON, COMPAS JSON or OBJ)")
    p.add_argument("mesh", metavar="MESH")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (a stable contract)")
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.engine.summary import format_summary, summarize

    mesh = read_mesh(args.mesh, allow_polygons=True)
    summary = summarize(mesh)
    if args.json:
        keys = ["vertices", "edges", "faces", "euler", "boundaries", "quads", "pseudo_quads",
                "other_faces", "poles", "strips", "singularities", "valid", "problems"]
        out = {k: summary[k] for k in keys}
        out.update(two_colourings(mesh) if summary["valid"] else {"two_colourable": None})
        print(json.dumps(out, indent=2))
    else:
        print(format_summary(summary, args.mesh))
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
