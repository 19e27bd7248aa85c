"""Rule library loading speed: parse and check every built-in ``.rule`` file.

Run: ``.venv/bin/python bench/bench_rule_library.py [--repeat N]``. Prints, in milliseconds:

* ``parser build``: building the LALR parser from ``grammar/rules.lark`` (strict mode, once per
  process; `clear_parser_cache` forces a rebuild);
* ``cold load``: a fresh parser plus loading and checking the whole library (a first
  `load_library` call in a new process, without the import time);
* ``warm load``: the whole library again with the memoised parser (best of N);
* ``check only``: `check_rule` on every rule of the library (best of N).

The target is a warm load well under 200 ms. This is a benchmark, not a test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import time

from _timing import best_time  # noqa: E402 - bench/ is the script's folder

from topofind.grammar import check_rule, load_library
from topofind.grammar.parser import clear_parser_cache, get_parser


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args(argv)

    clear_parser_cache()
    t0 = time.perf_counter()
    get_parser()
    build = time.perf_counter() - t0

    clear_parser_cache()
    t0 = time.perf_counter()
    library = load_library()
    cold = time.perf_counter() - t0

    warm = best_time(load_library, args.repeat)
    rules = list(library.values())
    check = best_time(lambda: [check_rule(r) for r in rules], args.repeat)
    files = len({r.span.path for r in rules})
    lines = sum(r.source.count("\n") + 1 for r in rules)

    print(f"rule library: {len(rules)} rules in {files} files ({lines} rule lines)")
    print(f"{'parser build':>14} {build * 1e3:8.1f} ms")
    print(f"{'cold load':>14} {cold * 1e3:8.1f} ms   (fresh parser + parse + check)")
    print(f"{'warm load':>14} {warm * 1e3:8.1f} ms   (best of {args.repeat})")
    print(f"{'check only':>14} {check * 1e3:8.1f} ms   (best of {args.repeat})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
