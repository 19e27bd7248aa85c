"""``topofind densify COARSE (--target-length L | --density N | --faces N) -o DENSE``: strip
densities and the dense quad mesh (paper §3.3, docs/algorithms.md §5).

``--strip-density K=N`` (repeatable) sets the density of one strip: K is a strip index (the order
`topofind info` lists) or an edge ``u-v`` of the strip. ``--curved`` follows the decomposition's
curved edges. ``-o`` writes ``.json`` (topofind dense mesh) or ``.obj``; ``--draw`` renders a
plan and a 3-D view (.png or .svg). Nothing is written when any step fails.
"""

from __future__ import annotations

import json
import os
import time

from topofind.errors import InputError

from ._common import Output, add_force_argument, guard_outputs, integer, number, read_mesh


def register(sub) -> None:
    p = sub.add_parser(
        "densify",
        help="densify a coarse quad mesh strip by strip (dense quad mesh JSON or OBJ)",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("coarse", metavar="COARSE", help="coarse mesh (topofind JSON, COMPAS JSON, OBJ)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--target-length", "-t", type=number, metavar="L", help="density = ceil(mean strip edge length / L)")
    g.add_argument("--density", "-n", type=integer, metavar="N", help="the same density N for every strip")
    g.add_argument("--faces", type=integer, metavar="N", help="about N dense faces: density round(sqrt(N / coarse faces))")
    p.add_argument("--strip-density", "-s", action="append", default=[], metavar="K=N", help="density N for strip K (index or edge u-v); repeatable")
    p.add_argument("--curved", action="store_true", help="follow the curved coarse edges (edge_polylines) where present")
    p.add_argument("--plane", action="store_true", help="densify in the plane even if the vertices have surface_xyz")
    p.add_argument("--max-faces", type=integer, default=None, metavar="N", help="refuse more dense faces than N (default 2,000,000)")
    p.add_argument("-o", "--output", required=True, metavar="DENSE", help="output (.json dense mesh, .obj)")
    p.add_argument("--draw", metavar="FILE", help="draw the dense mesh (.png or .svg)")
    p.add_argument("--labels", nargs="?", const="vertices", choices=("vertices",), default=None,
                   help="with --draw: write the coarse vertex keys at their dense vertices")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_force_argument(p)
    p.set_defaults(func=run)




def parse_strip_densities(items) -> dict:
    """``["3=10", "4-5=2"]`` -> ``{3: 10, "4-5": 2}`` (keys resolved by `strip_densities`)."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise InputError(f"--strip-density {item!r}: expected K=N (K a strip index or an edge u-v)")
        try:
            n = int(value)
        except ValueError:
            raise InputError(f"--strip-density {item!r}: the density {value!r} is not a whole number") from None
        key = key.strip()
        out[int(key) if key.lstrip("-").isdigit() else key] = n
    return out


def _drawer(dense, labels: bool = False):
    def draw(path):
        from topofind.dense.draw import draw_dense

        draw_dense(dense, path, labels=labels)

    return draw


def write_outputs(output, write, draw_path=None, draw=None) -> None:
    """Write the result and the optional drawing, both or neither.

    The drawing is rendered to a temporary file beside its target first; the result is then
    written (atomically) and the drawing moved into place. A failure at any step leaves no new
    file behind.
    """
    tmp = None
    try:
        if draw_path:
            folder, name = os.path.split(os.path.abspath(draw_path))
            base, ext = os.path.splitext(name)
            tmp = os.path.join(folder, f".{base}.{os.getpid()}.tmp{ext}")
            draw(tmp)
        try:
            write(output)
        except OSError as exc:
            raise InputError(f"{output}: cannot write: {exc.strerror or exc}") from None
        if tmp:
            os.replace(tmp, draw_path)
            tmp = None
    finally:
        if tmp and os.path.exists(tmp):
            os.unlink(tmp)


def run(args) -> int:
    from topofind.dense import MAX_FACES, densify
    from topofind.formats.dense import write_dense

    ext = os.path.splitext(args.output)[1].lower()
    if ext not in (".json", ".obj"):
        raise InputError(f"-o {args.output}: use a .json (dense mesh) or .obj file")
    if args.draw and os.path.splitext(args.draw)[1].lower() not in (".png", ".svg"):
        raise InputError(f"--draw {args.draw}: use a .png or .svg file")
    overrides = parse_strip_densities(args.strip_density)
    if args.target_length is None and args.density is None and args.faces is None and not overrides:
        raise InputError("give --target-length L, --density N or --faces N (and/or --strip-density K=N for every strip)")
    guard_outputs([args.coarse], [Output(args.output, "-o", "dense"), Output(args.draw, "--draw", "drawing")],
                  force=args.force)
    mesh = read_mesh(args.coarse)
    t0 = time.perf_counter()
    dense = densify(
        mesh, args.target_length, density=args.density, faces=args.faces, overrides=overrides,
        curved=args.curved, use_surface=not args.plane,
        max_faces=MAX_FACES if args.max_faces is None else args.max_faces,
    )
    seconds = time.perf_counter() - t0
    write_outputs(args.output, lambda path: write_dense(dense, path), args.draw, _drawer(dense, bool(args.labels)))
    summary = {
        "vertices": dense.number_of_vertices(),
        "edges": dense.number_of_edges(),
        "faces": dense.number_of_faces(),
        "quads": int(len(dense.quads)),
        "triangles": int(len(dense.triangles)),
        "densities": {str(k): v for k, v in dense.densities.items()},
        "singular_vertices": int(dense.vertex_singular().sum()),
        "geometry": dense.attributes.get("geometry"),
        "seconds": round(seconds, 4),
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            f"densified: V/E/F {summary['vertices']}/{summary['edges']}/{summary['faces']} "
            f"({summary['triangles']} pole triangles), densities "
            f"{[dense.densities[k] for k in sorted(dense.densities)]}, {summary['singular_vertices']} singular vertices"
        )
        print(f"wrote {args.output}" + (f" and {args.draw}" if args.draw else ""))
    return 0
