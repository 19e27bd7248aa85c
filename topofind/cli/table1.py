"""``topofind table1``: the paper's Table 1 from the medial-axis topology 0 of the British Museum.

Decomposes the built-in British Museum domain (topology 0 from the medial axis), renumbers it
onto the built-in topology 0 so that Table 1's sites apply, runs the fifteen sequences (7 and 8 as
the valid D x 4 choices on topology 3) and prints each result's counts and singularity census.
"""

from __future__ import annotations

import time
from pathlib import Path

from topofind.engine.attributes import SEQUENCE

from ._common import Output, add_rules_dir_argument, guard_outputs, load_library, write_mesh


def register(sub) -> None:
    p = sub.add_parser("table1", help="reproduce the paper's Table 1 (topologies 0-15 of the British Museum)")
    p.add_argument("-o", "--output", metavar="DIR", help="write each topology as DIR/topology-NN.json")
    p.add_argument("--schematic", action="store_true",
                   help="start from the built-in schematic topology 0 instead of the medial axis")
    add_rules_dir_argument(p)
    p.set_defaults(func=run)


def _census(c: dict) -> str:
    parts = [f"{n} I{k}" for k, n in c["interior"].items()] + [f"{n} B{k}" for k, n in c["boundary"].items()]
    return " + ".join(parts) or "none"


def run(args) -> int:
    from topofind.engine import collect_strips, problems, singularity_census
    from topofind.engine.examples import topology_0
    from topofind.engine.relabel import relabel_like
    from topofind.engine.runner import Runner
    from topofind.examples.table1 import TABLE_1, d_choices_on_topology_3

    guard_outputs([], [Output(args.output, "-o", "folder")])
    t0 = time.perf_counter()
    library = load_library(args.rules_dir, args.override)
    reference = topology_0()
    if args.schematic:
        start, origin = reference, "the built-in schematic topology 0"
    else:
        from topofind.examples.british_museum import british_museum_domain, british_museum_surface
        from topofind.geometry.decomposition import decompose

        dec = decompose(british_museum_domain(), surface=british_museum_surface())
        start = relabel_like(dec.mesh, reference)
        origin = f"the medial axis of the British Museum ({dec.samples.spacing:.2f} m sampling)"
    rows = [(0, "-", start.copy())]
    runner = Runner(library)
    failures = 0
    for number, sequence in TABLE_1:
        mesh = start.copy()
        report = runner.run(mesh, sequence)
        if report.stop_reason != "completed":
            failures += 1
            rows.append((number, sequence, None, report.message))
            continue
        rows.append((number, sequence, mesh))
    valid, distinct = d_choices_on_topology_3(library)
    print(f"Table 1 from {origin}\n")
    print(f"{'topology':>8}  {'V/E/F':>12}  {'poles':>5}  {'strips':>6}  {'singularities':<32}  sequence")
    d_rows = [(7 + i, m) for i, m in enumerate(sorted(distinct, key=lambda m: m.number_of_faces())[:2])]
    all_rows = sorted(rows + [(n, "J@(5,8)-[D x 4] (valid choice)", m) for n, m in d_rows], key=lambda r: r[0])
    for row in all_rows:
        number, sequence, mesh = row[:3]
        if mesh is None:
            print(f"{number:>8}  refused: {row[3]}")
            continue
        vef = f"{mesh.number_of_vertices()}/{mesh.number_of_edges()}/{mesh.number_of_faces()}"
        flag = "" if not problems(mesh) else "  INVALID"
        print(f"{number:>8}  {vef:>12}  {len(mesh.poles()):>5}  {len(collect_strips(mesh)):>6}  "
              f"{_census(singularity_census(mesh)):<32}  {sequence}{flag}")
        if args.output:
            mesh.attributes[SEQUENCE] = sequence
            write_mesh(mesh, Path(args.output) / f"topology-{number:02d}.json")
    print(f"\nD x 4 on topology 3: {valid} of 256 edge choices propagate validly, "
          f"{len(distinct)} distinct topologies ({', '.join(str(m.number_of_faces()) for m in sorted(distinct, key=lambda m: m.number_of_faces()))} faces)")
    if args.output:
        print(f"wrote the topologies to {args.output}/")
    print(f"done in {time.perf_counter() - t0:.1f} s")
    return 1 if failures else 0
