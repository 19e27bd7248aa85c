"""Densification: strip densities -> a dense quad mesh (docs/algorithms.md §5).

Every strip of the coarse mesh gets one integer density (`strip_densities`). Each coarse face is
then subdivided as a discrete Coons patch over the points of its four sides (`densify`): a quad
with densities n (sides ab, dc) and m (sides bc, ad) becomes an (n + 1) x (m + 1) lattice of
n * m quads; a pseudo-quad (p, x, y) is the quad (p, p, x, y) whose degenerate side collapses,
so its first row of cells is a fan of n triangles at the pole.

Welding is topological: the dense vertices are numbered once per coarse vertex, once per interior
point of a coarse edge (shared by the two faces of the edge) and once per interior lattice point
of a face. No positions are compared, so coincident but distinct vertices never merge.

Dense vertex numbering: the coarse vertices first (sorted keys), then the interior points of
every coarse edge (edges sorted, points from the smaller key to the larger), then the interior
points of every face (faces sorted, lattice order).

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> m = topology_0()
>>> d = densify(m, target_length=0.5)
>>> sorted(d.densities.values())
[2, 4, 4, 5, 5, 5, 5, 7, 7]
>>> d.number_of_faces(), d.euler()
(234, 0)
>>> densify(m, faces=1200).densities[0]
10
"""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Mapping

import numpy as np

from topofind.engine.attributes import FEATURE, NAME, SURFACE_XYZ, XYZ, edge_polylines, on_surface
from topofind.engine.mesh import MeshError, QuadMesh
from topofind.engine.strips import Strip, collect_strips
from topofind.errors import InputError

from .mesh import DenseMesh

__all__ = ["MAX_FACES", "densify", "strip_densities", "strip_lengths", "edge_strip_index", "face_count"]

MAX_FACES = 2_000_000


# ------------------------------------------------------------------------------------ geometry


def _use_surface(mesh: QuadMesh, use_surface: bool) -> bool:
    """Surface positions are used only if asked for and present on every vertex."""
    return bool(use_surface) and on_surface(mesh)


def _positions(mesh: QuadMesh, surface: bool) -> dict[int, np.ndarray]:
    name = SURFACE_XYZ if surface else XYZ
    return {k: np.asarray(a[name], float) for k, a in mesh.vertex.items()}


def _polylines(mesh: QuadMesh, surface: bool, curved: bool) -> dict[tuple[int, int], np.ndarray]:
    """Curved edge polylines ``{(u, v) u < v: (k, 3) points from u to v}`` (empty if not curved)."""
    if not curved:
        return {}
    raw = edge_polylines(mesh, surface)
    pos = _positions(mesh, surface)
    out = {}
    for key, pts in raw.items():
        try:
            u, v = (int(s) for s in str(key).split("-"))
            arr = np.asarray(pts, float)
        except (TypeError, ValueError):
            raise InputError(f"edge polyline {key!r}: expected key 'u-v' and a list of points") from None
        if arr.ndim != 2 or arr.shape[1] not in (2, 3) or len(arr) < 2 or not np.isfinite(arr).all():
            raise InputError(f"edge polyline {key!r}: expected at least 2 finite points of 2 or 3 coordinates")
        if arr.shape[1] == 2:
            arr = np.column_stack([arr, np.zeros(len(arr))])
        if u > v:
            u, v, arr = v, u, arr[::-1]
        if mesh.has_edge(u, v) and _ends_match(arr, pos[u], pos[v]):
            out[(u, v)] = arr
    return out


def _ends_match(poly: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether a polyline still runs from ``a`` to ``b``: a rule that moved or merged an end
    vertex leaves a stale polyline behind, which must give way to the straight edge."""
    tol = 1e-6 * max(float(np.linalg.norm(b - a)), 1.0)
    return bool(np.linalg.norm(poly[0] - a) <= tol and np.linalg.norm(poly[-1] - b) <= tol)


def _arc_length(poly: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(poly, axis=0), axis=1))])


def _edge_points(a: np.ndarray, b: np.ndarray, poly: np.ndarray | None, n: int) -> np.ndarray:
    """The n - 1 interior points of an edge from a to b at parameters i / n (arc length if curved)."""
    t = np.arange(1, n) / n
    if poly is None:
        return a + t[:, None] * (b - a)
    s = _arc_length(poly)
    if s[-1] <= 0:
        return a + t[:, None] * (b - a)
    target = t * s[-1]
    return np.column_stack([np.interp(target, s, poly[:, k]) for k in range(3)])


def _edge_lengths(mesh: QuadMesh, pos, polys) -> dict[tuple[int, int], float]:
    out = {}
    for u, v in mesh.edges():
        poly = polys.get((u, v))
        out[(u, v)] = float(_arc_length(poly)[-1]) if poly is not None else float(np.linalg.norm(pos[v] - pos[u]))
    return out


# ------------------------------------------------------------------------------------ densities


def _check_mesh(mesh: QuadMesh) -> None:
    if not isinstance(mesh, QuadMesh):
        raise InputError(f"densify needs a coarse QuadMesh, got {type(mesh).__name__}")
    if mesh.number_of_faces() == 0:
        raise InputError("the coarse mesh has no faces")
    for f in mesh.faces():
        kind = mesh.face_kind(f)
        if kind == "other" or mesh.hanging.get(f):
            n = len(mesh.face[f])
            what = "a triangle without a pole" if n == 3 and f not in mesh.face_pole else f"a {n}-gon"
            raise InputError(
                f"face {f} is {what} {mesh.face[f]}: densification needs quads and pseudo-quads "
                "(triangles with a pole)"
            )


def _strips(mesh: QuadMesh) -> list[Strip]:
    try:
        return collect_strips(mesh)
    except MeshError as exc:
        raise InputError(f"cannot collect the strips: {exc}") from None


def edge_strip_index(strips: list[Strip]) -> dict[tuple[int, int], int]:
    """``{(u, v): strip index}`` for every non-degenerate rung, in both orientations."""
    out = {}
    for i, s in enumerate(strips):
        for u, v in s.rungs:
            if u != v:
                out[(u, v)] = i
                out[(v, u)] = i
    return out


def strip_lengths(mesh: QuadMesh, use_surface: bool = True, curved: bool = False, strips=None) -> np.ndarray:
    """Mean length of the edges of every strip (degenerate pole rungs excluded).

    Lengths are measured on the geometry densification uses: straight between ``surface_xyz``
    (``use_surface`` and present on every vertex) or ``xyz``; along the edge polylines if
    ``curved``.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> strip_lengths(grid(2, 1, size=3.0)).tolist()
    [3.0, 3.0, 3.0]
    """
    strips = _strips(mesh) if strips is None else strips
    surface = _use_surface(mesh, use_surface)
    lengths = _edge_lengths(mesh, _positions(mesh, surface), _polylines(mesh, surface, curved))
    out = np.zeros(len(strips))
    for i, s in enumerate(strips):
        es = [tuple(sorted(e)) for e in s.edges]
        out[i] = float(np.mean([lengths[e] for e in es])) if es else 0.0
    return out


def _positive_int(value, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral):
        if isinstance(value, Real) and float(value).is_integer():
            value = int(value)
        else:
            raise InputError(f"{what} must be a whole number, got {value!r}")
    if value < 1:
        raise InputError(f"{what} must be at least 1, got {value}")
    return int(value)


def _override_strip(key, mesh: QuadMesh, strips, by_edge) -> int:
    if isinstance(key, str):
        text = key.strip()
        if text.lstrip("-").isdigit():
            key = int(text)
        else:
            parts = text.replace(",", "-").split("-")
            try:
                key = tuple(int(p) for p in parts)
            except ValueError:
                raise InputError(f"strip {key!r}: expected a strip index or an edge 'u-v'") from None
    if isinstance(key, Integral) and not isinstance(key, bool):
        if not 0 <= key < len(strips):
            raise InputError(f"strip {key}: no such strip (the mesh has strips 0 to {len(strips) - 1})")
        return int(key)
    if isinstance(key, (tuple, list)) and len(key) == 2:
        u, v = (int(x) for x in key)
        if (u, v) not in by_edge:
            raise InputError(f"strip of edge {u}-{v}: {u}-{v} is not an edge of the coarse mesh")
        return by_edge[(u, v)]
    raise InputError(f"strip {key!r}: expected a strip index or an edge (u, v)")


def strip_densities(
    mesh: QuadMesh,
    target_length: float | None = None,
    *,
    density: int | None = None,
    faces: int | None = None,
    overrides: Mapping | None = None,
    use_surface: bool = True,
    curved: bool = False,
    strips: list[Strip] | None = None,
) -> dict[int, int]:
    """One density per strip, ``{strip index: n}`` (strips in `collect_strips` order).

    Parameters
    ----------
    mesh : QuadMesh
    target_length : float, optional
        n = ceil(mean edge length of the strip / target_length) (docs/algorithms.md §5.1).
    density : int, optional
        The same n for every strip.
    faces : int, optional
        A target number of dense faces N: n = round(sqrt(N / F)) for every strip, F the number
        of coarse faces (at least 1).
    overrides : mapping, optional
        ``{strip index or edge (u, v) or "u-v": n}``, applied last. Without one of the three
        setters above, the overrides must name every strip.
    use_surface, curved : bool
        Which geometry lengths are measured on (see `strip_lengths`).

    Raises
    ------
    InputError
        On more than one setter, no density for some strip, a density below 1, a target length
        that is not a positive number, or an override naming no strip.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> m = grid(3, 2)
    >>> strip_densities(m, density=2, overrides={0: 5, (1, 2): 7})
    {0: 5, 1: 2, 2: 7, 3: 2, 4: 2}
    >>> strip_densities(m, target_length=0.4)
    {0: 3, 1: 3, 2: 3, 3: 3, 4: 3}
    """
    _check_mesh(mesh)
    strips = _strips(mesh) if strips is None else strips
    given = [name for name, v in (("target_length", target_length), ("density", density), ("faces", faces)) if v is not None]
    if len(given) > 1:
        raise InputError(f"give one of target length, density or face count, not {' and '.join(given)}")
    out: dict[int, int] = {}
    if target_length is not None:
        if isinstance(target_length, bool) or not isinstance(target_length, Real) or not math.isfinite(target_length) or target_length <= 0:
            raise InputError(f"the target length must be a positive number, got {target_length!r}")
        lengths = strip_lengths(mesh, use_surface, curved, strips)
        for i, length in enumerate(lengths):
            out[i] = max(1, int(math.ceil(length / target_length - 1e-9)))
    elif density is not None:
        n = _positive_int(density, "the density")
        out = {i: n for i in range(len(strips))}
    elif faces is not None:
        total = _positive_int(faces, "the target number of faces")
        n = max(1, int(round(math.sqrt(total / mesh.number_of_faces()))))
        out = {i: n for i in range(len(strips))}
    if overrides:
        by_edge = edge_strip_index(strips)
        for key, value in dict(overrides).items():
            i = _override_strip(key, mesh, strips, by_edge)
            out[i] = _positive_int(value, f"the density of strip {key!r}")
    missing = [i for i in range(len(strips)) if i not in out]
    if missing:
        raise InputError(
            f"no density for strip(s) {missing[:10]}: give a target length, a density or a face "
            "count, or override every strip"
        )
    return dict(sorted(out.items()))


def face_count(mesh: QuadMesh, densities: Mapping[int, int], strips=None) -> int:
    """The number of dense faces the densities give: the sum over faces of n_i * n_j."""
    strips = _strips(mesh) if strips is None else strips
    by_edge = edge_strip_index(strips)
    total = 0
    for f in mesh.faces():
        c = mesh.face[f]
        total += densities[by_edge[(c[0], c[1])]] * densities[by_edge[(c[1], c[2])]]
    return total


# ------------------------------------------------------------------------------------ densify


def densify(
    mesh: QuadMesh,
    target_length: float | None = None,
    *,
    density: int | None = None,
    faces: int | None = None,
    overrides: Mapping | None = None,
    curved: bool = False,
    use_surface: bool = True,
    max_faces: int = MAX_FACES,
    curves=None,
) -> DenseMesh:
    """Subdivide every coarse face into a Coons lattice of its strips' densities.

    Parameters
    ----------
    mesh : QuadMesh
        Quads and pseudo-quads only.
    target_length, density, faces, overrides
        How the strip densities are set (see `strip_densities`).
    curved : bool
        Follow ``mesh.attributes["edge_polylines"]`` (or ``"edge_polylines_3d"`` on the surface),
        resampled by arc length, where a coarse edge has one; straight edges elsewhere.
    use_surface : bool
        Use the vertices' ``surface_xyz`` when every vertex has one, else ``xyz``.
    max_faces : int
        Refuse densities giving more dense faces than this.
    curves : list of `topofind.geometry.curves.CurveLoop`, optional
        The true boundary curves, in the plan of the positions: the dense vertices of every coarse
        boundary edge are put on the nearest one (exact closest point in (x, y)) before the
        faces are filled, so the boundary of the dense mesh is on the curves, not on chords.

    Returns
    -------
    DenseMesh

    Raises
    ------
    InputError
        On a face that is neither a quad nor a pseudo-quad, bad densities (see
        `strip_densities`), or too many faces.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> d = densify(grid(1, 1), overrides={0: 3, 1: 2})
    >>> d.number_of_faces(), d.vertices[d.coarse_edge_map[(0, 1)]][:, 0].tolist()
    (6, [0.0, 0.3333333333333333, 0.6666666666666666, 1.0])
    """
    _check_mesh(mesh)
    strips = _strips(mesh)
    dens = strip_densities(
        mesh, target_length, density=density, faces=faces, overrides=overrides,
        use_surface=use_surface, curved=curved, strips=strips,
    )
    by_edge = edge_strip_index(strips)
    total = face_count(mesh, dens, strips)
    if total > max_faces:
        raise InputError(
            f"the densities give {total:,} dense faces, more than the maximum {max_faces:,}; "
            "use a longer target length or smaller densities"
        )
    surface = _use_surface(mesh, use_surface)
    pos = _positions(mesh, surface)
    polys = _polylines(mesh, surface, curved)

    # dense vertex ids: coarse vertices, then edge interiors, then face interiors
    vkeys = mesh.vertices()
    vid = {k: i for i, k in enumerate(vkeys)}
    edges = mesh.edges()
    e_n = [dens[by_edge[e]] for e in edges]
    e_start = np.concatenate([[len(vkeys)], len(vkeys) + np.cumsum([n - 1 for n in e_n])]).astype(np.int64)
    fkeys = mesh.faces()
    sides = []
    for f in fkeys:
        c = list(mesh.face[f])
        p = mesh.face_pole.get(f)
        if p is not None:
            k = c.index(p)
            c = c[k:] + c[:k]
            c = [p] + c  # (p, p, x, y)
            n, m = dens[by_edge[(c[2], c[3])]], dens[by_edge[(c[1], c[2])]]
            st = (by_edge[(c[2], c[3])], by_edge[(c[1], c[2])])
        else:
            n, m = dens[by_edge[(c[0], c[1])]], dens[by_edge[(c[1], c[2])]]
            st = (by_edge[(c[0], c[1])], by_edge[(c[1], c[2])])
        sides.append((f, c, p, n, m, st))
    f_sizes = [(n - 1) * (m - 1) for (_, _, _, n, m, _) in sides]
    f_start = np.concatenate([[e_start[-1]], e_start[-1] + np.cumsum(f_sizes)]).astype(np.int64)
    nv = int(f_start[-1])

    X = np.empty((nv, 3))
    X[: len(vkeys)] = np.array([pos[k] for k in vkeys]).reshape(-1, 3)
    edge_map: dict[tuple[int, int], np.ndarray] = {}
    n_curved = 0
    for i, (u, v) in enumerate(edges):
        n = e_n[i]
        ids = np.arange(e_start[i], e_start[i] + n - 1, dtype=np.int64)
        poly = polys.get((u, v))
        n_curved += poly is not None
        X[ids] = _edge_points(pos[u], pos[v], poly, n)
        if curves and len(ids) and mesh.is_boundary_edge(u, v):
            from topofind.geometry.curves import closest_on_loops

            X[ids, :2] = closest_on_loops(X[ids, :2], curves)
        chain = np.concatenate([[vid[u]], ids, [vid[v]]])
        edge_map[(u, v)] = chain
        edge_map[(v, u)] = chain[::-1].copy()

    quads, tris, qf, tf, qs, ts, tp = [], [], [], [], [], [], []
    for fi, (f, c, p, n, m, st) in enumerate(sides):
        a, b, cc, d = c
        L = np.empty((n + 1, m + 1), np.int64)
        L[:, 0] = edge_map[(a, b)] if p is None else vid[p]
        L[n, :] = edge_map[(b, cc)]
        L[:, m] = edge_map[(cc, d)][::-1]
        L[0, :] = edge_map[(d, a)][::-1]
        if n > 1 and m > 1:
            inner = np.arange(f_start[fi], f_start[fi + 1], dtype=np.int64).reshape(n - 1, m - 1)
            L[1:-1, 1:-1] = inner
            s = (np.arange(1, n) / n)[:, None, None]
            t = (np.arange(1, m) / m)[None, :, None]
            AB, DC = X[L[1:-1, 0]][:, None], X[L[1:-1, m]][:, None]
            AD, BC = X[L[0, 1:-1]][None], X[L[n, 1:-1]][None]
            pa, pb, pc, pd = X[L[0, 0]], X[L[n, 0]], X[L[n, m]], X[L[0, m]]
            P = (1 - t) * AB + t * DC + (1 - s) * AD + s * BC
            P -= (1 - s) * (1 - t) * pa + s * (1 - t) * pb + s * t * pc + (1 - s) * t * pd
            X[inner.ravel()] = P.reshape(-1, 3)
        cells = np.stack([L[:-1, :-1], L[1:, :-1], L[1:, 1:], L[:-1, 1:]], axis=-1)  # (n, m, 4)
        if p is None:
            q = cells.reshape(-1, 4)
        else:
            q = cells[:, 1:].reshape(-1, 4)
            t3 = cells[:, 0][:, [0, 2, 3]]
            tris.append(t3)
            tf.append(np.full(len(t3), f, np.int64))
            ts.append(np.tile(st, (len(t3), 1)))
            tp.append(np.full(len(t3), vid[p], np.int64))
        quads.append(q)
        qf.append(np.full(len(q), f, np.int64))
        qs.append(np.tile(st, (len(q), 1)))

    def cat(parts, width):
        return np.concatenate(parts) if parts else np.zeros((0, width) if width else 0, np.int64)

    quads_a, tris_a = cat(quads, 4), cat(tris, 3)
    face_coarse = np.concatenate([cat(qf, 0), cat(tf, 0)])
    face_strips = np.concatenate([cat(qs, 2), cat(ts, 2)]).reshape(-1, 2)

    boundary = np.zeros(nv, bool)
    fixed = np.zeros(nv, bool)
    for u, v in edges:
        if mesh.is_boundary_edge(u, v):
            boundary[edge_map[(u, v)]] = True
    for k in vkeys:
        if mesh.is_corner(k) or mesh.is_pole(k) or mesh.vertex[k].get(FEATURE):
            fixed[vid[k]] = True
    attributes = {
        "source": "densify",
        "coarse": {"vertices": mesh.number_of_vertices(), "edges": mesh.number_of_edges(), "faces": mesh.number_of_faces()},
        "geometry": (SURFACE_XYZ if surface else XYZ) + (" + curved edges" if n_curved else ""),
        "curved_edges": int(n_curved),
    }
    if target_length is not None:
        attributes["target_length"] = float(target_length)
    if NAME in mesh.attributes:
        attributes["name"] = mesh.attributes[NAME]
    return DenseMesh(
        vertices=X,
        quads=quads_a,
        triangles=tris_a,
        face_coarse=face_coarse,
        face_strips=face_strips,
        coarse_vertex_map=vid,
        coarse_edge_map=edge_map,
        densities=dens,
        boundary=boundary,
        fixed=fixed,
        triangle_pole=cat(tp, 0),
        poles=np.array(sorted(vid[p] for p in mesh.poles()), np.int64),
        attributes=attributes,
    )
