"""``topofind formfind MESH``: form finding of a mesh (force density method or thrust network).

MESH is any JSON file with top-level ``vertices`` and ``faces`` (a dense or relaxed mesh, a
pattern). Supports are the vertices listed under ``supports`` or ``fixed`` in the file, else the
whole boundary. Loads are ``--load`` kN/m² times each vertex's tributary area (downward).

* ``--method fdm``: force density method with ``--q`` (kN/m, uniform; > 0 tension, a hanging net;
  < 0 compression, a standing shell; default -1).
* ``--method tna`` (default): a RhinoVAULT-like compression-only thrust network on the fixed plan:
  horizontal equilibrium fitted by bounded least squares, the highest vertex at
  ``--target-height`` (default: fit the thrust scale to the input z, or 20% of the plan span when
  the input is flat), self-weight by fixed-point iterations. The horizontal residual is reported:
  it is non-zero when the plan admits no compression-only equilibrium.

``-o OUT.json`` writes the input's keys with the new vertices and a ``formfinding`` report with
edges, force densities and forces; ``--draw`` draws plan and 3-D views, forces as line widths.
Nothing is written when anything fails.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from topofind.errors import InputError

from ._common import Output, add_force_argument, guard_outputs, integer, number


def register(sub) -> None:
    p = sub.add_parser(
        "formfind",
        help="form finding: force density method or a fixed-plan thrust network",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("mesh", metavar="MESH", help="mesh JSON (vertices + faces)")
    p.add_argument("--method", choices=["fdm", "tna"], default="tna", help="default: tna")
    p.add_argument("--q", type=number, default=-1.0, metavar="Q", help="force density for fdm (default -1)")
    p.add_argument("--load", type=number, default=1.0, metavar="KN_PER_M2", help="area load (default 1 kN/m²)")
    p.add_argument("--target-height", type=number, metavar="H", help="tna: height of the highest vertex")
    p.add_argument("--iterations", type=integer, default=10, metavar="N", help="tna: self-weight iterations (default 10)")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="write the network (.json)")
    p.add_argument("--draw", metavar="FILE", help="draw plan and 3-D views (.png or .svg)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    add_force_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.formats.polygons import index_list, read_polygon_json, write_polygon_json
    from topofind.formfinding import fdm, thrust_network, tributary_loads
    from topofind.polygons import check_measurable

    if os.path.splitext(args.output)[1].lower() != ".json":
        raise InputError(f"-o {args.output}: the network is written as .json")
    if args.draw and os.path.splitext(args.draw)[1].lower() not in (".png", ".svg"):
        raise InputError(f"--draw {args.draw}: use a .png or .svg file")
    for name in ("q", "load", "target_height"):
        v = getattr(args, name)
        if v is not None and not np.isfinite(v):
            raise InputError(f"--{name.replace('_', '-')} must be finite")
    if args.load <= 0:
        raise InputError(f"--load must be positive, got {args.load}")
    if args.q == 0:
        raise InputError("--q must not be 0")
    if args.iterations < 1:
        raise InputError(f"--iterations must be >= 1, got {args.iterations}")
    guard_outputs([args.mesh], [Output(args.output, "-o", "mesh"), Output(args.draw, "--draw", "drawing")],
                  force=args.force)
    mesh = read_polygon_json(args.mesh)
    check_measurable(mesh, args.mesh)
    supports = np.unique(np.concatenate([index_list(mesh, k, args.mesh) for k in ("supports", "fixed")]))
    smask = np.zeros(mesh.n_vertices, bool)
    smask[supports] = True
    if not smask.any():
        smask = mesh.boundary_mask()
    if smask.all():
        raise InputError(f"{args.mesh}: every vertex is a support ({'the listed supports' if len(supports) else 'the whole boundary'}): "
                         "there is nothing to find; list the supports under 'supports'")
    if args.method == "fdm":
        loads = tributary_loads(mesh.vertices, mesh, args.load)
        res = fdm(mesh.vertices, mesh.edges, smask, q=args.q, loads=loads)
        report = dict(res.summary(), method="fdm", q=args.q, load=args.load)
        X, forces, q = res.vertices, res.forces, res.q
    else:
        target = args.target_height
        fit = None
        if target is None:
            z = mesh.vertices[:, 2]
            if np.ptp(z[~smask]) > 1e-12 if (~smask).any() else False:
                fit = True
            else:
                span = float(np.ptp(mesh.vertices[:, :2], axis=0).min())
                target = float(z[smask].max()) + 0.2 * span
        res = thrust_network(mesh, supports=smask, load=args.load, target_height=target, fit_surface=fit,
                             iterations=args.iterations)  # fmt: skip
        report = dict(res.summary(), method="tna", load=args.load, target_height=target)
        X, forces, q = res.vertices, res.forces, res.q
    data = mesh.to_dict(X)
    data["formfinding"] = dict(
        report,
        supports=np.flatnonzero(smask).tolist(),
        edges=mesh.edges.tolist(),
        q=np.asarray(q).tolist(),
        forces=np.asarray(forces).tolist(),
    )
    if args.draw:
        from topofind.formfinding.draw import draw_network

        draw_network(X, mesh.edges, forces, args.draw, supports=smask)
    write_polygon_json(data, args.output)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        line = (f"{args.mesh}: {args.method} on V={mesh.n_vertices} E={len(mesh.edges)}, "
                f"{int(smask.sum())} supports: z in [{X[:, 2].min():.4g}, {X[:, 2].max():.4g}], "
                f"max |force| {np.abs(forces).max():.4g} kN")  # fmt: skip
        print(line)
        if args.method == "tna":
            print(f"  horizontal residual {report['residual_h']:.3g} kN (relative {report['residual_h_rel']:.3g}); "
                  f"compression only: {report['compression_only']}")  # fmt: skip
        print(f"  wrote {args.output}" + (f", {args.draw}" if args.draw else ""))
        print(f"  {report['seconds']:.3f} s", file=sys.stderr)
    return 0
