"""Conforming Delaunay triangulation of the boundary samples, trimmed to the domain (docs/algorithms.md §4.2).

`triangulate`: scipy's Delaunay (Qhull) of the samples and point features, with a seeded 1e-10
jitter (deterministic). A boundary edge missing from the triangulation or encroached from inside
(its opposite angle obtuse) is split at its midpoint and the samples are triangulated again; on
such a Gabriel-conforming triangulation every kept triangle has its circumcentre inside the
domain (the trimming-by-circumcentre criterion), so trimming reads the centroid, which is never
ambiguous at right angles. Zero-area triangles are dropped. Curve features: the copies of a curve
point (one per side of its slit) are one Delaunay vertex; the kept triangles are then unwelded
(`_unweld`), each taking the copy of its side, so a curve is an internal slit.

Examples
--------
>>> from topofind.geometry.domain import Domain
>>> from topofind.geometry.sampling import sample_domain
>>> d = Domain.from_dict({"outer": [[0, 0], [6, 0], [6, 3], [0, 3]]})
>>> tr = triangulate(d, sample_domain(d, 0.5))
>>> tr.tri.shape[1], bool((tr.nbr < len(tr.tri)).all()), tr.refinement_rounds
(3, True, 0)
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.spatial import Delaunay

from topofind.errors import InputError

from .domain import Domain
from .sampling import Samples

__all__ = ["Triangulation", "delaunay_input", "triangulate"]


@dataclass
class Triangulation:
    """The trimmed Delaunay triangulation (triangles counter-clockwise).

    ``nbr[t, k]`` is the kept triangle across the edge opposite vertex k (-1 if none); the edge
    opposite vertex k runs ``tri[t, (k + 1) % 3] -> tri[t, (k + 2) % 3]``.
    """

    domain: Domain
    samples: Samples
    tri: np.ndarray
    nbr: np.ndarray
    cc: np.ndarray
    radius: np.ndarray
    n_delaunay: int
    refinement_rounds: int
    delaunay_seconds: float = 0.0


def _circumcentres(xy: np.ndarray, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = xy[tri[:, 0]]
    b = xy[tri[:, 1]] - a
    c = xy[tri[:, 2]] - a
    d = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    b2 = (b * b).sum(1)
    c2 = (c * c).sum(1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (c[:, 1] * b2 - b[:, 1] * c2) / d
        uy = (b[:, 0] * c2 - c[:, 0] * b2) / d
    return a + np.column_stack([ux, uy]), np.hypot(ux, uy)


def delaunay_input(xy: np.ndarray, seed: int = 0, jitter_rel: float = 1e-10) -> np.ndarray:
    """The points given to Qhull: centred, with a seeded jitter of ``jitter_rel`` of the extent."""
    c = xy - xy.mean(axis=0)
    scale = float(np.abs(c).max()) or 1.0
    return c + np.random.default_rng(seed).uniform(-1.0, 1.0, xy.shape) * (jitter_rel * scale)


def _delaunay(samples: Samples, seed: int, jitter_rel: float):
    """One Delaunay round: counter-clockwise triangles and neighbours over sample ids, doubled
    areas, and the seconds Qhull took."""
    xy = samples.xy
    # the copies of a curve point (one per side of its slit) are one Delaunay vertex
    rep = samples.rep()
    uniq = np.flatnonzero(rep == np.arange(len(xy)))
    t0 = time.perf_counter()
    # Qhull is slow on perfectly structured samples (collinear sides, co-circular arcs): a
    # seeded, deterministic jitter of 1e-10 of the extent goes into the triangulation only
    # (as the authors' +-1e-12 jitter); positions and circumcentres use the exact samples,
    # and the co-circular clustering absorbs whichever diagonal results.
    try:
        dt = Delaunay(delaunay_input(xy[uniq], seed, jitter_rel))
    except Exception as exc:  # Qhull errors on degenerate input
        raise InputError(f"triangulation failed: {exc}".splitlines()[0]) from None
    t_del = time.perf_counter() - t0
    if len(dt.coplanar):
        i = int(uniq[dt.coplanar[0, 0]])
        where = f"loop {samples.loop[i]}" if samples.loop[i] >= 0 else f"point {samples.feature[i]}"
        raise InputError(
            f"{where}: sample at ({xy[i, 0]:.6g}, {xy[i, 1]:.6g}) coincides with another sample "
            "(a point feature on a loop, or loops too close for the spacing)"
        )
    T = uniq[dt.simplices.astype(np.int64)]
    NB = dt.neighbors.astype(np.int64)
    p0, p1, p2 = xy[T[:, 0]], xy[T[:, 1]], xy[T[:, 2]]
    area2 = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0])
    neg = area2 < 0
    T[neg] = T[neg][:, [0, 2, 1]]
    NB[neg] = NB[neg][:, [0, 2, 1]]
    return T, NB, np.abs(area2), t_del


def _boundary_defects(samples: Samples, T: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The boundary edges (by their first sample ``b``): ``found`` in the triangulation, and
    ``obtuse`` (encroached: the angle opposite them is obtuse)."""
    xy = samples.xy
    n = len(xy)
    rep = samples.rep()
    keys = np.stack([T[:, (k + 1) % 3] * n + T[:, (k + 2) % 3] for k in range(3)], axis=1).ravel()
    order = np.argsort(keys)
    skeys = keys[order]
    b = np.flatnonzero(samples.loop >= 0)
    bkey = rep[b] * n + rep[samples.nxt[b]]
    pos = np.minimum(np.searchsorted(skeys, bkey), len(skeys) - 1)
    found = skeys[pos] == bkey
    flat = order[pos]
    t, k = flat // 3, flat % 3
    c = T[t, k]
    va = xy[b] - xy[c]  # (c is a canonical copy: same point)
    vb = xy[samples.nxt[b]] - xy[c]
    dot = (va * vb).sum(1)
    obtuse = found & (dot < -1e-9 * np.linalg.norm(va, axis=1) * np.linalg.norm(vb, axis=1))
    return b, found, obtuse


def _trim(poly, samples: Samples, T: np.ndarray, NB: np.ndarray, area2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The triangles whose centroid lies in the domain and whose area is not zero, with their
    neighbours renumbered (-1 across a dropped triangle)."""
    xy = samples.xy
    cen = (xy[T[:, 0]] + xy[T[:, 1]] + xy[T[:, 2]]) / 3.0
    keep = shapely.contains_xy(poly, cen[:, 0], cen[:, 1])
    keep &= area2 > 1e-12 * samples.spacing**2
    idx = np.flatnonzero(keep)
    remap = np.full(len(T), -1, dtype=np.int64)
    remap[idx] = np.arange(len(idx))
    nb = NB[idx]
    return T[idx], np.where(nb >= 0, remap[np.maximum(nb, 0)], -1)


def triangulate(
    domain: Domain,
    samples: Samples,
    max_rounds: int = 16,
    max_samples: int | None = None,
    seed: int = 0,
    jitter_rel: float = 1e-10,
) -> Triangulation:
    """Conforming Delaunay triangulation of the samples, trimmed to the domain.

    Raises
    ------
    InputError
        If samples coincide, or a boundary edge stays out of the triangulation after refinement.
    """
    poly = domain.polygon()
    shapely.prepare(poly)
    limit = max_samples or max(4 * samples.n, 1000)
    for rnd in range(max_rounds):
        T, NB, area2, t_del = _delaunay(samples, seed, jitter_rel)
        b, found, obtuse = _boundary_defects(samples, T)
        bad = ~found | obtuse
        if not bad.any():
            break
        if rnd == max_rounds - 1 or samples.n + int(bad.sum()) > limit:
            if (~found).any():
                i = int(b[~found][0])
                xy = samples.xy
                raise InputError(
                    f"loop {samples.loop[i]}: the boundary edge at ({xy[i, 0]:.6g}, {xy[i, 1]:.6g}) "
                    "cannot be recovered in the triangulation; use a smaller spacing"
                )
            break  # only encroached edges left: accept
        samples = samples.split_edges(b[bad])
    tri, nbr = _trim(poly, samples, T, NB, area2)
    if (samples.curve >= 0).any():
        tri, nbr = _unweld(samples, tri)
    cc, r = _circumcentres(samples.xy, tri)
    return Triangulation(domain, samples, tri, nbr, cc, r, len(T), rnd, t_del)


def _unweld(samples: Samples, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cut the triangulation along the curve slits (docs/algorithms.md §4.2, "Curve features").

    Every triangle at a curve point takes the copy of the point whose side it lies on: the copy
    whose wedge (from its next loop sample counter-clockwise to its previous one, the domain on
    the left) holds the triangle. Neighbours are then re-read from shared directed edges, so no
    triangle is a neighbour across a slit.
    """
    xy = samples.xy
    n = samples.n
    copies: dict[int, list[int]] = {}
    for v in np.flatnonzero(samples.curve >= 0).tolist():
        copies.setdefault(int(samples.cid[v]), []).append(v)
    rep = samples.rep()
    tri = tri.copy()
    cen = xy[tri].mean(axis=1)
    multi = {rep[g[0]]: g for g in copies.values() if len(g) > 1}
    if multi:
        ts, ks = np.nonzero(np.isin(tri, np.fromiter(multi, dtype=np.int64)))
        for t, k in zip(ts.tolist(), ks.tolist()):
            g = multi[int(tri[t, k])]
            p = xy[g[0]]
            d = cen[t] - p
            th = math.atan2(d[1], d[0])
            best = None
            for c in g:
                a = xy[samples.nxt[c]] - p
                b = xy[samples.prv[c]] - p
                a0 = math.atan2(a[1], a[0])
                span = (math.atan2(b[1], b[0]) - a0) % (2 * math.pi) or 2 * math.pi
                off = (th - a0) % (2 * math.pi)
                if off < span:
                    best = c
                    break
            if best is None:
                best = g[0]
            tri[t, k] = best
    m = len(tri)
    a = tri[:, [1, 2, 0]].ravel()
    b = tri[:, [2, 0, 1]].ravel()
    key = a * n + b
    order = np.argsort(key)
    sk = key[order]
    want = b * n + a
    pos = np.minimum(np.searchsorted(sk, want), len(sk) - 1)
    hit = sk[pos] == want
    nbr = np.where(hit, order[pos] // 3, -1).reshape(m, 3)
    return tri, nbr


