"""Benchmark of the fabrication metrics (topofind.metrics). Prints figures; asserts only agreement.

A perturbed, doubly curved 100,000-quad grid: `fabrication_metrics` (vectorised, faces grouped by
vertex count) beside a naive per-face Python loop computing the same quantities (interior angles,
segment-segment diagonal distance, two-triangle areas, unique edges) on the same mesh, and the ratio.

Run: ``.venv/bin/python bench/bench_metrics.py [number_of_quads]``.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from _timing import best_of  # noqa: E402 - bench/ is the script's folder

from topofind.metrics import fabrication_metrics


def make_mesh(n_quads: int = 100_000, seed: int = 0):
    """A perturbed grid of about ``n_quads`` quads on a saddle, as (vertices, quads)."""
    nx = int(round(math.sqrt(n_quads)))
    ny = max(1, n_quads // nx)
    x, y = np.meshgrid(np.arange(nx + 1, dtype=float), np.arange(ny + 1, dtype=float), indexing="ij")
    rng = np.random.default_rng(seed)
    x += rng.uniform(-0.2, 0.2, x.shape)
    y += rng.uniform(-0.2, 0.2, y.shape)
    z = 0.002 * ((x - nx / 2) ** 2 - (y - ny / 2) ** 2) + rng.normal(0, 0.03, x.shape)
    v = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    k = (i * (ny + 1) + j).ravel()
    return v, np.column_stack([k, k + ny + 1, k + ny + 2, k + 1])


# ---- the naive loop -------------------------------------------------------------------------

def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _len(a):
    return math.sqrt(_dot(a, a))


def _clamp(x):
    return 0.0 if x < 0.0 else 1.0 if x > 1.0 else x


def _segment_distance(p0, p1, q0, q1):
    u, w, r = _sub(p1, p0), _sub(q1, q0), _sub(p0, q0)
    a, b, e, c, f = _dot(u, u), _dot(u, w), _dot(w, w), _dot(u, r), _dot(w, r)
    denom = a * e - b * b
    s = _clamp((b * f - c * e) / denom) if denom > 1e-12 * a * e else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t, s = 0.0, _clamp(-c / a)
    elif t > 1.0:
        t, s = 1.0, _clamp((b - c) / a)
    return _len((r[0] + s * u[0] - t * w[0], r[1] + s * u[1] - t * w[1], r[2] + s * u[2] - t * w[2]))


def naive_metrics(vertices, faces):
    """C_mesh, S_mesh, L_mesh with one Python iteration per face (quads and triangles)."""
    V = [tuple(p) for p in vertices.tolist()]
    wc = ws = area_total = 0.0
    edges = set()
    for f in faces.tolist():
        P = [V[i] for i in f]
        n = len(P)
        normal = (0.0, 0.0, 0.0)
        for i in range(n):
            c = _cross(P[i], P[(i + 1) % n])
            normal = (normal[0] + c[0], normal[1] + c[1], normal[2] + c[2])
        angles = []
        for i in range(n):
            e_prev, e = _sub(P[i], P[i - 1]), _sub(P[(i + 1) % n], P[i])
            turn = _cross(e_prev, e)
            ang = math.degrees(math.atan2(_len(turn), -_dot(e_prev, e)))
            angles.append(360.0 - ang if _dot(turn, normal) < 0 else ang)
            a, b = f[i], f[(i + 1) % n]
            edges.add((a, b) if a < b else (b, a))
        te = 180.0 * (n - 2) / n
        s = max((max(angles) - te) / (180.0 - te), (te - min(angles)) / te)
        if n == 4:
            a, b, c, d = P
            split1 = _len(_cross(_sub(b, a), _sub(c, a))) + _len(_cross(_sub(c, a), _sub(d, a)))
            split2 = _len(_cross(_sub(c, b), _sub(d, b))) + _len(_cross(_sub(d, b), _sub(a, b)))
            area = 0.5 * min(split1, split2)
            cf = _segment_distance(a, c, b, d) / (0.5 * (_len(_sub(c, a)) + _len(_sub(d, b))))
        else:
            area = 0.5 * _len(_cross(_sub(P[1], P[0]), _sub(P[2], P[0])))
            cf = 0.0
        wc += area * cf
        ws += area * s
        area_total += area
    lengths = [_len(_sub(V[i], V[j])) for i, j in edges]
    mean = sum(lengths) / len(lengths)
    L = math.sqrt(sum((x - mean) ** 2 for x in lengths) / len(lengths))
    return wc / area_total, ws / area_total, L


def main(n_quads: int = 100_000) -> None:
    v, q = make_mesh(n_quads)
    print(f"mesh: {len(v)} vertices, {len(q)} quads")
    for planarity in ("segments", "lines"):
        t, m = best_of(lambda: fabrication_metrics(v, q, planarity=planarity))
        print(f"fabrication_metrics ({planarity:8s}): {t * 1e3:8.1f} ms   "
              f"C = {m.C:.5f}  S = {m.S:.4f}  L = {m.L:.4f}  ({len(q) / t / 1e6:.2f} M quads/s)")
    t_vec, m = best_of(lambda: fabrication_metrics(v, q))
    t_naive, (c, s, L) = best_of(lambda: naive_metrics(v, q), repeat=1)
    print(f"naive per-face loop          : {t_naive * 1e3:8.1f} ms   C = {c:.5f}  S = {s:.4f}  L = {L:.4f}")
    print(f"ratio naive / vectorised     : {t_naive / t_vec:8.1f} x")
    assert abs(c - m.C) < 1e-9 and abs(s - m.S) < 1e-9 and abs(L - m.L) < 1e-9, "results disagree"


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100_000)
