"""``topofind apply MESH --sequence SEQ [-o OUT]``: apply a rule sequence with explicit sites.

Exit 0 when applied, 1 when refused (the reason is printed, nothing is written), 2 on bad usage.
"""

from __future__ import annotations

import sys

from topofind.errors import RuleRefused

from ._common import add_rules_dir_argument, load_library, read_mesh, write_mesh


def register(sub) -> None:
    p = sub.add_parser("apply", help="apply a rule sequence such as 'K@(4,5)-J@(8,10)'")
    p.add_argument("mesh", metavar="MESH")
    p.add_argument("--sequence", "-s", required=True, metavar="SEQ")
    p.add_argument("-o", "--output", metavar="OUT", help="where to write the result (topofind JSON or .obj)")
    add_rules_dir_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.engine.runner import Runner
    from topofind.engine.summary import summarize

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
    if args.output:
        write_mesh(mesh, args.output)
        print(f"wrote {args.output}")
    elif not sys.stdout.isatty():
        pass
    return 0
