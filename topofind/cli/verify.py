"""``topofind verify RULEFILE... [--examples N] [--seed S]``: property-based checks of new rules.

Each rule of the files is applied at random sites of random valid coarse meshes; every invariant
is checked after each application. The first counterexample is shrunk and written as a mesh file
the author can open with ``topofind info``. Exit 0 all rules hold, 1 a counterexample was found,
2 a rule file is invalid.
"""

from __future__ import annotations

import sys
from pathlib import Path

from topofind.errors import InputError

from ._common import Output, add_rules_dir_argument, guard_outputs, integer, load_library, refuse_name_clash, write_mesh


def register(sub) -> None:
    p = sub.add_parser("verify", help="check new rules on random meshes with hypothesis; shrink counterexamples")
    p.add_argument("files", nargs="+", metavar="RULEFILE")
    p.add_argument("--examples", type=integer, default=200, metavar="N", help="random (mesh, site) pairs per rule (default 200)")
    p.add_argument("--seed", type=integer, default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("-o", "--output-dir", default=".", metavar="DIR", help="where counterexamples are written (default .)")
    add_rules_dir_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.engine.rewrite import compile_rule
    from topofind.engine.verification import verify_rule
    from topofind.grammar import DslError, load_rule_file

    if args.examples < 1:
        raise InputError(f"--examples must be at least 1, got {args.examples}")
    guard_outputs(args.files, [Output(args.output_dir, "-o", "folder", members=r"counterexample-.*\.json")])
    library = load_library(args.rules_dir, args.override)
    rules = []
    for path in args.files:
        try:
            parsed = load_rule_file(path)
            refuse_name_clash(parsed, library, args.override)
            rules.extend(compile_rule(r) for r in parsed)
        except DslError as exc:
            raise InputError(str(exc)) from None
        except OSError as exc:
            raise InputError(f"{path}:1:1: cannot read: {exc.strerror or exc}") from None
    if not rules:
        raise InputError("the files define no rules")
    status = 0
    for rule in rules:
        result = verify_rule(rule, library, examples=args.examples, seed=args.seed)
        tried = result.applied + result.refused
        if result.ok:
            note = "" if result.applied else "  (warning: it never applied, so nothing was verified)"
            print(f"{rule.name}: ok: {result.applied} applications checked, {result.refused} refused as expected{note}")
            continue
        status = 1
        ce = result.counterexample
        out = Path(args.output_dir) / f"counterexample-{rule.name}.json"
        ce.mesh.attributes.update({"rule": rule.name, "site": list(ce.site), "problem": ce.problem})
        write_mesh(ce.mesh, out)
        print(
            f"{rule.name}: COUNTEREXAMPLE after {tried} tries, at site {ce.site} of a mesh with "
            f"{ce.mesh.number_of_faces()} faces:\n  {ce.problem}\n  the mesh before the rule: {out} "
            f"(topofind info {out}; topofind apply {out} --sequence '{rule.name}@({ce.site[0]},{ce.site[1]})')",
            file=sys.stderr,
        )
    return status
