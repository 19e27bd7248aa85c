"""``topofind metrics MESH [--json]``: fabrication metrics of a dense mesh or pattern (paper eqs. 1-4).

MESH is any JSON file with top-level ``vertices`` and ``faces`` (a dense mesh, a relaxed mesh, a
pattern). Prints planarity C and skewness S (area-weighted means), the edge-length regularity L
(population standard deviation, in model units) and L / mean.
"""

from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser("metrics", help="fabrication metrics C, S, L of a mesh (paper eqs. 1-4)")
    p.add_argument("mesh", metavar="MESH", help="mesh JSON (vertices + faces)")
    p.add_argument("--lines", action="store_true", help="planarity between the diagonals as infinite lines (the 2018 code)")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.formats.polygons import read_polygon_json
    from topofind.metrics import mesh_metrics
    from topofind.polygons import check_measurable

    mesh = read_polygon_json(args.mesh)
    check_measurable(mesh, args.mesh)
    m = mesh_metrics(mesh, planarity="lines" if args.lines else "segments")
    d = m.as_dict()
    if args.json:
        print(json.dumps(d, indent=2))
    else:
        print(f"{args.mesh}: {d['number_of_faces']} faces")
        print(f"  planarity C   {d['C']:.5f}  (area-weighted; {d['planarity']})")
        print(f"  skewness  S   {d['S']:.5f}  (area-weighted)")
        print(f"  edge lengths  L = {d['L']:.4f} (std), L / mean = {d['L_relative']:.4f}")
    return 0
