"""``topofind decompose DOMAIN|--example british-museum``: medial-axis decomposition to a coarse quad mesh.

DOMAIN is a domain JSON file (docs/domain-format.md) or a Rhino .3dm file (needs the ``rhino``
extra). ``--surface FILE`` maps the plane to 3-D (a surface JSON; a NURBS surface alone gives its
parameter rectangle as the domain). ``-o OUT.json`` writes topofind JSON (``.3dm``: a Rhino file
with the mesh and its edges as curves); ``--draw OUT.png|svg`` renders the Figure 3 sequence.
``--renumber topology-0`` gives the mesh the vertex and face keys of the built-in topology 0 (the
keys the paper's Table 1 sequences and the British Museum study use); it is refused when the
decomposition is not an oriented copy of topology 0.
Nothing is written when any stage fails.
"""

from __future__ import annotations

import json
import os
import sys

from topofind.errors import InputError

from ._common import Output, add_force_argument, guard_outputs, number


def register(sub) -> None:
    p = sub.add_parser(
        "decompose",
        help="generate a coarse quad mesh from a domain through its medial axis (paper §3.1)",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("domain", metavar="DOMAIN", nargs="?", help="domain JSON or .3dm file")
    p.add_argument("--example", choices=["british-museum"], help="use a built-in example domain and surface")
    p.add_argument("--surface", metavar="FILE", help="surface JSON (williams, height-grid, nurbs)")
    p.add_argument("--spacing", metavar="S", type=number, help="boundary sample spacing (default: diagonal / 80)")
    p.add_argument("-o", "--output", metavar="OUT", help="write the coarse mesh (.json topofind JSON, .3dm Rhino)")
    p.add_argument("--draw", metavar="OUT", help="draw the Figure 3 sequence (.png or .svg)")
    p.add_argument("--renumber", choices=["none", "topology-0"], default="none",
                   help="renumber the mesh onto the built-in topology 0, whose keys Table 1's sites use")
    p.add_argument("--labels", nargs="?", const="vertices", choices=("vertices", "halfedges"), default=None,
                   help="with --draw: write the coarse mesh's vertex keys (and, with 'halfedges', every half-edge u,v)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_force_argument(p)
    p.set_defaults(func=run)



def _ext(path: str) -> str:
    return os.path.splitext(path)[1].lower()


def renumbered(mesh, renumber: str):
    """The mesh with the keys of the built-in topology 0 (``"topology-0"``), or as it is."""
    if renumber == "none":
        return mesh
    from topofind.engine.examples import topology_0
    from topofind.engine.relabel import relabel_like

    try:
        return relabel_like(mesh, topology_0())
    except ValueError:
        raise InputError(f"--renumber topology-0: the decomposition ({mesh.number_of_vertices()}/"
                         f"{mesh.number_of_edges()}/{mesh.number_of_faces()} V/E/F) is not an oriented copy "
                         "of the built-in topology 0") from None


def run(args) -> int:
    from topofind.engine.attributes import DECOMPOSITION
    from topofind.engine.strips import collect_strips
    from topofind.engine.topology import boundary_loops, singularity_census
    from topofind.geometry.decomposition import decompose

    if args.output and _ext(args.output) not in (".json", ".3dm"):
        raise InputError(f"-o {args.output}: use a .json (topofind JSON) or .3dm file")
    if args.draw and _ext(args.draw) not in (".png", ".svg"):
        raise InputError(f"--draw {args.draw}: use a .png or .svg file")
    if args.example and args.domain:
        raise InputError("give either DOMAIN or --example, not both")
    kind = "3dm" if args.output and _ext(args.output) == ".3dm" else "coarse"
    guard_outputs([args.domain, args.surface], [Output(args.output, "-o", kind), Output(args.draw, "--draw", "drawing")],
                  force=args.force)

    surface = None
    if args.surface:
        from topofind.geometry.surfaces import load_surface

        surface = load_surface(args.surface)
    if args.example == "british-museum":
        from topofind.examples.british_museum import british_museum_domain, british_museum_surface

        domain = british_museum_domain()
        if surface is None:
            surface = british_museum_surface()
    elif args.domain:
        if _ext(args.domain) == ".3dm":
            from topofind.geometry.rhino import read_3dm

            domain, srf = read_3dm(args.domain)
            surface = surface or srf
        else:
            from topofind.geometry.domain import load_domain

            domain = load_domain(args.domain)
    elif surface is not None and surface.parameter_domain() is not None:
        domain = surface.parameter_domain()
    else:
        raise InputError("give a DOMAIN file, --example british-museum, or a NURBS --surface")

    dec = decompose(domain, spacing=args.spacing, surface=surface)
    mesh = renumbered(dec.mesh, args.renumber)
    if args.draw:
        from topofind.geometry.draw import draw_decomposition

        draw_decomposition(dec, args.draw, labels=args.labels)
    if args.output:
        if _ext(args.output) == ".3dm":
            from topofind.geometry.rhino import write_3dm

            write_3dm(mesh, args.output)
        else:
            from topofind.formats import write_mesh

            write_mesh(mesh, args.output)

    strips = collect_strips(mesh)
    summary = {
        "domain": domain.name,
        "spacing": dec.spacing,
        "samples": int(dec.samples.n),
        "triangles": int(len(dec.triangulation.tri)),
        "vertices": mesh.number_of_vertices(),
        "edges": mesh.number_of_edges(),
        "faces": mesh.number_of_faces(),
        "pseudo_quads": len(mesh.face_pole),
        "euler": mesh.euler(),
        "boundaries": len(boundary_loops(mesh)),
        "singularities": singularity_census(mesh),
        "strips": sorted(len(s) for s in strips),
        "guards": dict(dec.graph.fixes) | {f"rung:{k}": v for k, v in mesh.attributes[DECOMPOSITION]["rungs"].items()},
        "seconds": round(dec.timings["total"], 4),
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        census = summary["singularities"]
        print(
            f"{domain.name}: {summary['samples']} samples, {summary['triangles']} triangles -> "
            f"V={summary['vertices']} E={summary['edges']} F={summary['faces']} "
            f"({summary['pseudo_quads']} pseudo-quads), chi={summary['euler']}, "
            f"{summary['boundaries']} boundaries"
        )
        print(f"  singularities: interior {census['interior']}, boundary {census['boundary']}")
        print(f"  strips: {len(strips)} of {summary['strips']} faces")
        if summary["guards"]:
            print(f"  guards: {summary['guards']}")
        for what, path in (("mesh", args.output), ("drawing", args.draw)):
            if path:
                print(f"  wrote {what} {path}")
        print(f"  {summary['seconds']:.3f} s", file=sys.stderr)
    return 0
