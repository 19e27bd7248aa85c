"""``topofind rules``: list the loaded rules with their descriptions."""

from __future__ import annotations

from ._common import add_rules_dir_argument, load_library


def register(sub) -> None:
    p = sub.add_parser("rules", help="list the loaded rules with their descriptions")
    add_rules_dir_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    library = load_library(args.rules_dir, args.override)
    width = max(len(n) for n in library)
    for name in sorted(library, key=lambda n: (n.upper(), n)):
        rule = library[name]
        span = rule.rule.span
        print(f"{name:<{width}}  {rule.description}  [{span.path.rsplit('/', 1)[-1]}]")
    return 0
