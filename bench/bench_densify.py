"""Densification speed: the British Museum topology 0 densified to about 100,000 quads.

Run: ``.venv/bin/python bench/bench_densify.py [--faces N] [--check]``. The coarse mesh is the
medial-axis decomposition of the Great Court on the Williams roof surface (20/32/12). Each line
gives the best of a few runs of `topofind.dense.densify` (straight edges on the surface, and along
the curved decomposition edges), and, as the in-run baseline, a naive densification of the same
mesh written below: a Python loop over every lattice point of every coarse face, evaluating the
Coons formula point by point and welding by 3-decimal geometric keys (the paper-era approach). The
ratio is baseline / vectorised. A few pattern operators on the dense mesh follow for scale.
``--check`` fails (exit 1) unless the vectorised densification takes < 1 s.
"""

from __future__ import annotations

import argparse
import sys
import time

from _timing import best_time  # noqa: E402 - bench/ is the script's folder

from topofind.dense import densify, strip_densities
from topofind.dense.densify import edge_strip_index
from topofind.engine.strips import collect_strips
from topofind.examples.british_museum import british_museum_domain, british_museum_surface
from topofind.geometry.decomposition import decompose
from topofind.patterns import OPERATORS, as_pattern


def naive_densify(mesh, densities):
    """Baseline: point-by-point Coons lattices in pure Python, welded by rounded coordinates."""
    by_edge = edge_strip_index(collect_strips(mesh))
    pos = {k: a.get("surface_xyz", a["xyz"]) for k, a in mesh.vertex.items()}
    key_to_id, verts, faces = {}, [], []

    def lerp(p, q, t):
        return (p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t, p[2] + (q[2] - p[2]) * t)

    def vertex(x):
        k = (round(x[0], 3), round(x[1], 3), round(x[2], 3))
        i = key_to_id.get(k)
        if i is None:
            i = key_to_id[k] = len(verts)
            verts.append(x)
        return i

    for f in mesh.faces():
        c = list(mesh.face[f])
        p = mesh.face_pole.get(f)
        if p is not None:
            k = c.index(p)
            c = [p] + c[k:] + c[:k]
        a, b, cc, d = (pos[v] for v in c)
        n = densities[by_edge[(c[2], c[3])]] if p is not None else densities[by_edge[(c[0], c[1])]]
        m = densities[by_edge[(c[1], c[2])]]
        ids = {}
        for i in range(n + 1):
            s = i / n
            for j in range(m + 1):
                t = j / m
                ab, dc, ad, bc = lerp(a, b, s), lerp(d, cc, s), lerp(a, d, t), lerp(b, cc, t)
                x = tuple(
                    (1 - t) * ab[k] + t * dc[k] + (1 - s) * ad[k] + s * bc[k]
                    - ((1 - s) * (1 - t) * a[k] + s * (1 - t) * b[k] + s * t * cc[k] + (1 - s) * t * d[k])
                    for k in range(3)
                )
                ids[i, j] = vertex(x)
        for i in range(n):
            for j in range(m):
                cyc = [ids[i, j], ids[i + 1, j], ids[i + 1, j + 1], ids[i, j + 1]]
                cyc = [v for q, v in enumerate(cyc) if v != cyc[q - 1]]
                faces.append(cyc)
    return verts, faces


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--faces", type=int, default=100_000)
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args(argv)
    mesh = decompose(british_museum_domain(), surface=british_museum_surface()).mesh
    dens = strip_densities(mesh, faces=args.faces)
    print(f"coarse mesh V/E/F {mesh.number_of_vertices()}/{mesh.number_of_edges()}/{mesh.number_of_faces()}, "
          f"density {dens[0]} per strip (target {args.faces:,} faces)")
    d = densify(mesh, overrides=dens)
    t_vec = best_time(lambda: densify(mesh, overrides=dens), 5)
    t_cur = best_time(lambda: densify(mesh, overrides=dens, curved=True), 5)
    t0 = time.perf_counter()
    verts, faces = naive_densify(mesh, dens)
    t_naive = time.perf_counter() - t0
    print(f"dense mesh V/E/F {d.number_of_vertices()}/{d.number_of_edges()}/{d.number_of_faces()} "
          f"(naive baseline: V {len(verts)}, F {len(faces)})")
    print(f"{'densify (straight, surface)':34s} {t_vec:8.4f} s")
    print(f"{'densify (curved edges, surface)':34s} {t_cur:8.4f} s")
    print(f"{'naive Python-loop baseline':34s} {t_naive:8.4f} s")
    print(f"{'ratio baseline / vectorised':34s} {t_naive / t_vec:8.1f} x")
    base = as_pattern(d)
    t_conn = best_time(lambda: as_pattern(d).connectivity(), 3)
    print(f"{'pattern connectivity':34s} {t_conn:8.4f} s")
    base.connectivity()
    for name in ("dual", "ambo", "kis", "gyro", "needle"):
        t = best_time(lambda: OPERATORS[name](base), 3)
        print(f"{'pattern ' + name:34s} {t:8.4f} s")
    if args.check and t_vec >= 1.0:
        print(f"FAIL: densification took {t_vec:.3f} s (limit 1 s)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
