"""Run every benchmark under bench/ in turn (``make bench``); each prints its own figures."""

import runpy
import sys
from pathlib import Path

here = Path(__file__).parent
for path in sorted(here.glob("bench_*.py")):
    print(f"\n=== {path.name} " + "=" * (60 - len(path.name)), flush=True)
    sys.argv = [str(path)]
    try:
        runpy.run_path(str(path), run_name="__main__")
    except SystemExit as exc:
        if exc.code not in (0, None):
            print(f"{path.name} exited with {exc.code}")
