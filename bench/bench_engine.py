"""Benchmarks of the rewrite core (issue: the rewrite core). Prints figures; asserts nothing.

* K at a site with propagation through a 50-face strip, and J on a 50 x 50 coarse grid:
  applications per second (each application is undone by the journal, as exploration does),
  beside the same with a mesh copy per application (the authors' tools copy);
* time per local application from 100 to 10,000 faces, and the ratio (flat = O(change));
* every match of every rule in a 10,000-face mesh, beside networkx VF2 finding quads;
* loading and validating the whole rule library.

Run: ``.venv/bin/python bench/bench_engine.py``.
"""

from __future__ import annotations

import time

import networkx as nx

from topofind.engine import apply_rule
from topofind.engine.examples import grid
from topofind.engine.library import builtin_library, load_rules


class _Undo(Exception):
    pass


def rate(mesh, rule, site, seconds=1.0, copy=False):
    """Applications per second at one site, each undone (journal) or on a fresh copy."""
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        if copy:
            apply_rule(mesh.copy(), rule, site)
        else:
            try:
                with mesh.transaction():
                    apply_rule(mesh, rule, site)
                    raise _Undo
            except _Undo:
                pass
        n += 1
    return n / (time.perf_counter() - t0)


def main() -> None:
    lib = builtin_library()
    K, J, Gd = lib["K"], lib["J"], lib["Gd"]
    print("topofind rewrite-core benchmarks (one core)\n")

    # K through a 50-face strip: the column strip of a 50-row grid
    m = grid(10, 50)
    journal = rate(m, K, (5, 6))
    copied = rate(m, K, (5, 6), seconds=0.5, copy=True)
    print(f"K + propagation through a 50-face strip (500-face mesh): {journal:,.0f} applications/s "
          f"(copy per application: {copied:,.0f}/s, ratio {journal / copied:.1f}x)")
    m = grid(50, 50)
    journal = rate(m, J, (0, 51))
    copied = rate(m, J, (0, 51), seconds=0.5, copy=True)
    print(f"J on a 50 x 50 grid (collapse a 50-face strip): {journal:,.0f} applications/s "
          f"(copy per application: {copied:,.0f}/s, ratio {journal / copied:.1f}x)")

    print("\ntime per application against mesh size (flat means O(size of the change)):")
    base = {}
    for n in (10, 32, 100):  # 100, 1,024 and 10,000 faces
        m = grid(n, n)
        c = (n // 2) * (n + 1) + n // 2
        t_local = 1e6 / rate(m, Gd, (c, c + 1), seconds=0.5)
        mk = grid(n, 50) if n >= 50 else grid(n, 50)
        t_k = 1e6 / rate(mk, K, (n // 2, n // 2 + 1), seconds=0.5)
        base.setdefault("local", t_local)
        base.setdefault("k", t_k)
        print(f"  {n * n:>6} faces: Gd (local, no propagation) {t_local:7.1f} us; "
              f"K through a 50-face strip ({n * 50} faces) {t_k:7.1f} us")
    print(f"  ratio 10,000 / 100 faces: Gd {t_local / base['local']:.2f}, K {t_k / base['k']:.2f}")

    m = grid(100, 100)
    t0 = time.perf_counter()
    count = sum(1 for rule in lib.values() for _ in rule.matches(m))
    t_all = time.perf_counter() - t0
    g = nx.Graph(m.edges())
    pattern = nx.cycle_graph(4)
    t0 = time.perf_counter()
    quads = 0
    for _ in nx.algorithms.isomorphism.GraphMatcher(g, pattern).subgraph_monomorphisms_iter():
        quads += 1
        if time.perf_counter() - t0 > 2.0:
            break
    t_vf2 = time.perf_counter() - t0
    print(f"\nevery match of every rule ({len(lib)} rules) in a 10,000-face mesh: {count:,} matches in {t_all:.3f} s")
    print(f"  networkx VF2 finding 4-cycles in the same mesh: {quads:,} (automorphic) matches in {t_vf2:.2f} s "
          f"-> {quads / t_vf2:,.0f}/s vs ours {count / t_all:,.0f}/s")

    t0 = time.perf_counter()
    load_rules()
    print(f"\nloading, checking and compiling the whole rule library: {1e3 * (time.perf_counter() - t0):.0f} ms")


if __name__ == "__main__":
    main()
