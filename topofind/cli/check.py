"""``topofind check FILE...``: validate rule files (exit 0 valid, 2 invalid).

A rule named like a loaded one (the built-in library, and ``--rules-dir``) is invalid unless
``--override``, as for ``topofind rules`` and ``apply``.
"""

from __future__ import annotations

import sys

from ._common import add_rules_dir_argument, load_library, refuse_name_clash


def register(sub) -> None:
    p = sub.add_parser("check", help="validate DSL rule files; errors as file:line:col: message")
    p.add_argument("files", nargs="+", metavar="FILE")
    add_rules_dir_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.engine.rewrite import compile_rule
    from topofind.grammar import DslError, load_rule_file

    library = load_library(args.rules_dir, args.override)
    status = 0
    for path in args.files:
        try:
            rules = load_rule_file(path)
            refuse_name_clash(rules, library, args.override)
            for rule in rules:
                compile_rule(rule)
        except DslError as exc:
            print(str(exc), file=sys.stderr)
            status = 2
            continue
        except OSError as exc:
            print(f"{path}:1:1: cannot read: {exc.strerror or exc}", file=sys.stderr)
            status = 2
            continue
        names = ", ".join(r.name for r in rules) or "no rules"
        print(f"{path}: ok ({names})")
    return status
