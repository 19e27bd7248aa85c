"""``topofind apply MESH --sequence SEQ [-o OUT | --in-place]``: apply a rule sequence with explicit sites.

``-o`` never names MESH itself: editing in place is ``--in-place``.

Exit 0 when applied, 1 when refused (the reason is printed, nothing is written), 2 on bad usage.
"""

from __future__ import annotations

import os

from topofind.errors import InputError, RuleRefused

from ._common import (
    Output,
    add_force_argument,
    add_rules_dir_argument,
    guard_outputs,
    load_library,
    read_mesh,
    write_mesh,
)


def register(sub) -> None:
    p = sub.add_parser("apply", help="apply a rule sequence such as 'K@(4,5)-J@(8,10)'")
    p.add_argument("mesh", metavar="MESH")
    p.add_argument("--sequence", "-s", required=True, metavar="SEQ")
    g = p.add_mutually_exclusive_group()
    g.add_argument("-o", "--output", metavar="OUT", help="where to write the result (topofind JSON or .obj)")
    g.add_argument("--in-place", action="store_true", help="replace MESH by the result")
    add_force_argument(p)
    add_rules_dir_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.engine.runner import Runner
    from topofind.engine.summary import summarize

    output = args.mesh if args.in_place else args.output
    if output and os.path.splitext(output)[1].lower() not in (".json", ".obj"):
        raise InputError(f"{'--in-place' if args.in_place else '-o'} {output}: use a .json (topofind JSON) or .obj file")
    guard_outputs([] if args.in_place else [args.mesh], [Output(output, "-o", "coarse")], force=args.force)
    library = load_library(args.rules_dir, args.override)
    mesh = read_mesh(args.mesh)
    report = Runner(library).run(mesh, args.sequence)
    if report.stop_reason != "completed":
        raise RuleRefused(report.message)
    s = summarize(mesh)
    print(
        f"applied {report.sequence}: V/E/F {s['vertices']}/{s['edges']}/{s['faces']}, "
        f"{s['strips']} strips, singularities {s['singularities']}"
    )
    if output:
        write_mesh(mesh, output)
        print(f"wrote {output}")
    return 0
