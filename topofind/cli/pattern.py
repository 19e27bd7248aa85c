"""``topofind pattern MESH --op OP -o PATTERN [--draw FILE]``: a structural pattern from a dense
mesh by a Conway operator (paper §3.4, docs/algorithms.md §7).

MESH is a dense mesh JSON (`topofind densify`), a pattern JSON (to chain operators) or a coarse
mesh (topofind JSON, COMPAS JSON, OBJ). OP is one of dual, join, ambo, kis, needle, gyro,
triangulate-ac, triangulate-bd, truncate, ortho, expand, snub, meta, bevel, zip, or several
separated by commas (applied left to right). ``-o`` writes ``.json`` (topofind pattern) or
``.obj``; ``--draw`` renders a plan and a 3-D view with the singular elements in magenta. Nothing
is written when any step fails.
"""

from __future__ import annotations

import json
import os
import time

from topofind.errors import InputError

from ._common import Output, add_force_argument, guard_outputs
from .densify import write_outputs


def register(sub) -> None:
    p = sub.add_parser(
        "pattern",
        help="apply a Conway operator (dual, ambo, kis, gyro, ...) to a dense mesh",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("mesh", metavar="MESH", help="dense mesh JSON, pattern JSON or coarse mesh")
    p.add_argument("--op", required=True, metavar="OP", help="operator name, or names separated by commas")
    p.add_argument("-o", "--output", required=True, metavar="PATTERN", help="output (.json pattern, .obj)")
    p.add_argument("--draw", metavar="FILE", help="draw the pattern (.png or .svg)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_force_argument(p)
    p.set_defaults(func=run)


def load_any(path):
    """A dense mesh, a pattern or a coarse mesh, by the file's ``format``."""
    from topofind.formats.dense import FORMAT as DENSE
    from topofind.formats.dense import dense_from_dict
    from topofind.formats.patterns import FORMAT as PATTERN
    from topofind.formats.patterns import pattern_from_dict
    from topofind.formats.readers import load_json

    from ._common import read_mesh

    if os.path.splitext(str(path))[1].lower() == ".obj":
        return read_mesh(path)
    data = load_json(path)
    fmt = data.get("format") if isinstance(data, dict) else None
    if fmt == DENSE:
        return dense_from_dict(data, source=str(path))
    if fmt == PATTERN:
        return pattern_from_dict(data, source=str(path))
    return read_mesh(path)


def run(args) -> int:
    from topofind.formats.patterns import write_pattern
    from topofind.patterns import OPERATORS, apply_operator

    names = [s.strip() for s in args.op.split(",")]
    unknown = [s for s in names if s not in OPERATORS]
    if unknown:
        raise InputError(f"unknown operator {unknown[0]!r}; known operators: {', '.join(OPERATORS)}")
    if os.path.splitext(args.output)[1].lower() not in (".json", ".obj"):
        raise InputError(f"-o {args.output}: use a .json (pattern) or .obj file")
    if args.draw and os.path.splitext(args.draw)[1].lower() not in (".png", ".svg"):
        raise InputError(f"--draw {args.draw}: use a .png or .svg file")
    guard_outputs([args.mesh], [Output(args.output, "-o", "pattern"), Output(args.draw, "--draw", "drawing")],
                  force=args.force)
    mesh = load_any(args.mesh)
    t0 = time.perf_counter()
    pattern = apply_operator(",".join(names), mesh)
    seconds = time.perf_counter() - t0

    def draw(path):
        from topofind.patterns.draw import draw_pattern

        draw_pattern(pattern, path)

    write_outputs(args.output, lambda path: write_pattern(pattern, path), args.draw, draw)
    deg = pattern.degrees()
    summary = {
        "name": pattern.name,
        "vertices": pattern.number_of_vertices(),
        "faces": pattern.number_of_faces(),
        "face_degrees": {str(k): int((deg == k).sum()) for k in sorted(set(deg.tolist()))},
        "singular_faces": int(pattern.face_singular.sum()),
        "singular_vertices": int(pattern.vertex_singular.sum()),
        "seconds": round(seconds, 4),
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            f"{summary['name']}: V={summary['vertices']} F={summary['faces']} (degrees {summary['face_degrees']}), "
            f"{summary['singular_faces']} singular faces, {summary['singular_vertices']} singular vertices"
        )
        print(f"wrote {args.output}" + (f" and {args.draw}" if args.draw else ""))
    return 0
