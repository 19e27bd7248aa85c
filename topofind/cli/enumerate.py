"""``topofind enumerate MESH --sequence SEQ [--max N] [-o DIR]``: every distinct result."""

from __future__ import annotations

from pathlib import Path

from topofind.engine.attributes import HISTORY
from topofind.errors import InputError

from ._common import Output, add_rules_dir_argument, guard_outputs, integer, load_library, read_mesh, write_mesh


def register(sub) -> None:
    p = sub.add_parser("enumerate", help="apply a sequence at every site of its site-less steps; keep distinct topologies")
    p.add_argument("mesh", metavar="MESH")
    p.add_argument("--sequence", "-s", required=True, metavar="SEQ")
    p.add_argument("--max", type=integer, default=1000, metavar="N", help="stop after N distinct results (default 1000)")
    p.add_argument("-o", "--output", metavar="DIR", help="write each result as DIR/result-NNN.json")
    add_rules_dir_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.engine.runner import enumerate_sequence
    from topofind.engine.summary import summarize

    if args.max < 1:
        raise InputError(f"--max must be at least 1, got {args.max}")
    guard_outputs([args.mesh], [Output(args.output, "-o", "folder", members=r"result-\d+\.json")])
    library = load_library(args.rules_dir, args.override)
    mesh = read_mesh(args.mesh)
    result = enumerate_sequence(mesh, args.sequence, library, max_results=args.max)
    for i, (m, history) in enumerate(zip(result.meshes, result.histories)):
        s = summarize(m)
        print(f"{i:3d}  {history}  V/E/F {s['vertices']}/{s['edges']}/{s['faces']}  {s['singularities']}")
    if args.output:
        out = Path(args.output)
        for i, m in enumerate(result.meshes):
            m.attributes[HISTORY] = result.histories[i]
            write_mesh(m, out / f"result-{i:03d}.json")
    cap = " (capped)" if result.capped else ""
    print(f"{result.count} distinct topologies{cap} from {result.attempts} attempts ({result.refused} refused)")
    return 0
