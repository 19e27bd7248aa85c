"""``topofind info MESH [--json]``: V, E, F, chi, boundaries, strips, singularities, problems."""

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


def run(args) -> int:
    from topofind.engine.summary import format_summary, summarize

    mesh = read_mesh(args.mesh, allow_polygons=True)
    summary = summarize(mesh)
    if args.draw:
        from topofind.geometry.draw import draw_coarse_mesh

        draw_coarse_mesh(mesh, args.draw, labels=args.labels)
    if args.json:
        keys = ["vertices", "edges", "faces", "euler", "boundaries", "quads", "pseudo_quads",
                "other_faces", "poles", "strips", "singularities", "valid", "problems"]
        print(json.dumps({k: summary[k] for k in keys}, indent=2))
    else:
        print(format_summary(summary, args.mesh))
    return 0
