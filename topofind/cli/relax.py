"""``topofind relax MESH``: constrained smoothing of a dense mesh on a surface (paper §3.4, docs/algorithms.md §6).

MESH is any JSON file with top-level ``vertices`` ([x, y, z] lists) and ``faces`` (index lists):
a dense mesh, a pattern. Vertices listed under ``fixed``, ``poles``, ``corners`` or ``features``
stay where they are, as do boundary corners (turning angle above ``--corner-angle``); the other
boundary vertices slide on the boundary polyline, and all the rest stay on the surface
(``--surface FILE`` or ``--example british-museum``; without a surface the mesh is smoothed in 3-D).
With ``--example british-museum`` the boundaries are the true Great Court outlines (rectangle and
Reading Room circle). ``-o OUT.json`` gets the input's keys with the relaxed vertices and a
``relaxation`` report; ``--draw OUT.png|svg`` draws plan and 3-D views. Nothing is written when
anything fails.
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np

from topofind.errors import InputError

from ._common import Output, add_force_argument, guard_outputs, integer, number


def register(sub) -> None:
    p = sub.add_parser(
        "relax",
        help="relax a dense mesh on a surface (area-weighted smoothing with constraints)",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("mesh", metavar="MESH", help="mesh JSON (vertices + faces)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--surface", metavar="FILE", help="surface JSON (williams, height-grid, nurbs)")
    g.add_argument("--example", choices=["british-museum"], help="the Great Court roof and outlines")
    p.add_argument("--iterations", type=integer, default=20, metavar="N", help="maximum iterations (default 20)")
    p.add_argument("--tolerance", type=number, default=0.0, metavar="T", help="stop when no vertex moves more than T")
    p.add_argument("--damping", type=number, default=0.5, metavar="D", help="damping in (0, 2) (default 0.5)")
    p.add_argument("--centroid", action="store_true", help="plain centroid smoothing instead of area-weighted")
    p.add_argument("--corner-angle", type=number, default=30.0, metavar="DEG", help="boundary corner angle (default 30)")
    p.add_argument("--fix-boundary", action="store_true", help="keep every boundary vertex fixed")
    p.add_argument("--uv", action="store_true", help="the mesh's x, y are the NURBS parameters (u, v)")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="write the relaxed mesh (.json)")
    p.add_argument("--draw", metavar="FILE", help="draw plan and 3-D views (.png or .svg)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    add_force_argument(p)
    p.set_defaults(func=run)


FIXED_KEYS = ("fixed", "poles", "corners", "features")


def run(args) -> int:
    from topofind.formats.polygons import index_list, read_polygon_json, write_polygon_json
    from topofind.polygons import check_measurable
    from topofind.relaxation.smoothing import relax

    if os.path.splitext(args.output)[1].lower() != ".json":
        raise InputError(f"-o {args.output}: the relaxed mesh is written as .json")
    if args.draw and os.path.splitext(args.draw)[1].lower() not in (".png", ".svg"):
        raise InputError(f"--draw {args.draw}: use a .png or .svg file")
    for name in ("tolerance", "damping", "corner_angle"):
        if not np.isfinite(getattr(args, name)):
            raise InputError(f"--{name.replace('_', '-')} must be finite")
    if args.iterations < 1:
        raise InputError(f"--iterations must be >= 1, got {args.iterations}")
    guard_outputs([args.mesh, args.surface], [Output(args.output, "-o", "mesh"), Output(args.draw, "--draw", "drawing")],
                  force=args.force)
    mesh = read_polygon_json(args.mesh)
    check_measurable(mesh, args.mesh)
    fixed = np.unique(np.concatenate([index_list(mesh, k, args.mesh) for k in FIXED_KEYS]))
    surface, curves = None, None
    if args.surface:
        from topofind.geometry.surfaces import load_surface

        surface = load_surface(args.surface)
    elif args.example == "british-museum":
        from topofind.examples.british_museum import british_museum_domain, british_museum_surface

        surface = british_museum_surface()
        curves = [np.asarray(loop, float) for loop in british_museum_domain().loops()]
    if args.uv and getattr(surface, "kind", None) != "nurbs":
        raise InputError("--uv needs a NURBS --surface")
    result = relax(
        mesh,
        surface=surface,
        fixed=fixed,
        curves=curves,
        corner_angle=args.corner_angle,
        parameters=mesh.vertices[:, :2] if args.uv else None,
        boundary="fixed" if args.fix_boundary else "slide",
        method="centroid" if args.centroid else "area",
        iterations=args.iterations,
        tolerance=args.tolerance,
        damping=args.damping,
    )
    report = result.summary()
    data = mesh.to_dict(result.vertices)
    data["relaxation"] = dict(report, method="centroid" if args.centroid else "area", fixed_vertices=result.fixed.tolist())
    if args.draw:
        from topofind.relaxation.draw import draw_relaxation

        draw_relaxation(mesh, result, args.draw)
    write_polygon_json(data, args.output)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(
            f"{args.mesh}: V={mesh.n_vertices} F={mesh.n_faces}: {report['iterations']} iterations "
            f"({report['stop_reason']}), max move {report['max_move']:.3g}; fixed {report['fixed']}, "
            f"sliding {report['boundary']}, on surface {report['surface']}"
        )
        print(f"  wrote {args.output}" + (f", {args.draw}" if args.draw else ""))
        print(f"  {report['seconds']:.3f} s", file=sys.stderr)
    return 0
