"""Strip grammar speed: strip addition, coarsening, two-colouring.

Run: ``.venv/bin/python bench/bench_strips.py``. Each line is the best of a few runs, with a
baseline measured in the same run (the machine's load varies):

* strip addition along a 50-edge straight polyedge of a 50x50 grid (`add_strip`), against our
  rule K splitting the same strip (same result up to isomorphism); ratio = K / add_strip;
* coarsening a dense mesh of about 100,000 quads (topology 0 densified), against densifying it;
  the issue's target is under 1 s;
* strip collection of a 100x100 grid (10,000 faces), against the strip-by-strip collection it
  replaced, and the strip two-colouring of that grid (the issue's target is under 0.2 s), in CPU
  seconds (``time.process_time``) since the machine is shared.
"""

from __future__ import annotations

import time

from _timing import best_of  # noqa: E402 - bench/ is the script's folder

from topofind.cli.info import two_colourings
from topofind.dense.densify import densify
from topofind.engine.addition import add_strip
from topofind.engine.apply import apply_rule
from topofind.engine.coarsening import coarsen_faces
from topofind.engine.colouring import strip_two_colouring
from topofind.engine.examples import grid, topology_0
from topofind.engine.isomorphism import is_isomorphic
from topofind.engine.library import builtin_library
from topofind.engine.strips import collect_strips, strip_of_edge


def addition() -> None:
    n = 50
    base = grid(n, n)
    row = [25 * (n + 1) + i for i in range(n + 1)]  # a straight polyedge of 50 edges, boundary to boundary
    k_site = (24 * (n + 1) + 1, 25 * (n + 1) + 1)
    K = builtin_library()["K"]

    def with_s():
        m = base.copy()
        add_strip(m, row)
        return m

    def with_k():
        m = base.copy()
        apply_rule(m, K, k_site)
        return m

    copy_t, _ = best_of(base.copy, 5)
    t_s, ms = best_of(with_s, 5)
    t_k, mk = best_of(with_k, 5)
    same = is_isomorphic(ms, mk)
    print(f"strip addition, 50-edge polyedge on a 50x50 grid: add_strip {1e3 * (t_s - copy_t):.2f} ms, "
          f"K on the same strip {1e3 * (t_k - copy_t):.2f} ms (copy {1e3 * copy_t:.2f} ms subtracted): "
          f"K / add_strip = {(t_k - copy_t) / (t_s - copy_t):.1f}x; same topology: {same}")


def coarsening() -> None:
    t_d, dense = best_of(lambda: densify(topology_0(), faces=100_000, use_surface=False), 2)
    args = (dense.vertices, dense.quads, dense.triangles, dense.triangle_pole)
    t_c, coarse = best_of(lambda: coarsen_faces(*args), 3)
    print(f"coarsening {len(dense.quads)} quads: {t_c:.3f} s (target < 1 s: {'met' if t_c < 1 else 'NOT met'}) "
          f"-> V/E/F {coarse.number_of_vertices()}/{coarse.number_of_edges()}/{coarse.number_of_faces()}; "
          f"densifying it took {t_d:.3f} s: coarsen / densify = {t_c / t_d:.2f}")


def reference_strips(mesh):
    """The former strip collection (the baseline): `strip_of_edge` on the smallest free edge."""
    seen, out = set(), []
    for u, v in mesh.edges():
        if frozenset((u, v)) not in seen:
            s = strip_of_edge(mesh, u, v)
            seen.update(s.edges)
            out.append(s)
    return out


def colouring() -> None:
    m = grid(100, 100)
    t_ref, ref = best_of(lambda: reference_strips(m), 5, clock=time.process_time)
    t_s, strips = best_of(lambda: collect_strips(m), 5, clock=time.process_time)
    t_c, col = best_of(lambda: strip_two_colouring(m), 5, clock=time.process_time)
    t_i, _ = best_of(lambda: two_colourings(m), 3, clock=time.process_time)
    print(f"strip collection of a {m.number_of_faces()}-face grid: collect_strips {t_s:.3f} s, the strip-by-strip "
          f"baseline {t_ref:.3f} s: baseline / collect_strips = {t_ref / t_s:.1f}x; same strips: {strips == ref}")
    print(f"strip two-colouring of the same grid: {t_c:.3f} s (target < 0.2 s: {'met' if t_c < 0.2 else 'NOT met'}), "
          f"two-colourable {col is not None}; baseline collection / colouring = {t_ref / t_c:.1f}x; "
          f"all of info --json's colourings (strips, polyedges, vertices) {t_i:.3f} s")


if __name__ == "__main__":
    addition()
    coarsening()
    colouring()
