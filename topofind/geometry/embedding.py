"""A plan embedding of an edited coarse mesh that cannot fold: a convex-combination (Tutte) map.

Rules move, merge and insert coarse vertices wherever their local rewrite puts them (grammar.md
§0.2), and after a few of them the coarse mesh may be tangled in plan (the British Museum's design
11). `embed` re-places every vertex that is not pinned — pinned: every boundary vertex, on its
boundary curve (the outer loop and every hole), and every point or curve feature — as a
positive-weight average of its neighbours, solving one sparse linear system.

Weights (``weights=``): ``"mean-value"`` (Floater 2003: w_ij = (tan(a/2) + tan(b/2)) / |x_i - x_j|,
a and b the angles at i on either side of edge ij, taken on the rule-made positions, so the map
keeps their shape where it is sound), or ``"uniform"`` (Tutte 1963). Both are positive.

Guarantee: when the mesh has a single boundary loop pinned on a convex curve in order, every
interior vertex is a strict convex combination, and the graph is 3-connected, Tutte's theorem
(Floater's for any positive weights) says the map is an embedding: no face folds. With holes, or a
non-convex outer loop, the pinned holes may still fold faces next to them. They are detected
(`folded_faces`: a non-positive signed area in plan, or a quad crossing itself) and repaired: the
folded region (the faces' vertices and one ring around) is re-solved with uniform weights, then
with mean-value weights taken on the current positions, up to `REPAIR_ROUNDS` times, then
untangled by optimisation (`untangle`). What is left is counted in the `Embedding` report,
never hidden. A face whose vertices are all pinned — a quad with its four corners on one straight
side of the boundary, which a strip added along a boundary polyedge (rule S) makes — is flat in
every map of the coarse mesh: it is counted and left to the dense mesh, whose vertices on its
interior edges are free (`untangle` gives its dense faces their area).

Mean-value weights have linear precision: a vertex lying inside the polygon of its neighbours is
reproduced where the rules put it, so the map moves what is tangled and little else.

Examples
--------
>>> import numpy as np
>>> from topofind.engine.examples import grid
>>> m = grid(3, 3, size=1.0)
>>> m.vertex[5]["xyz"] = (2.9, 2.9, 0.0)            # an interior vertex thrown across the mesh
>>> plan_folds(m)[0] > 0
True
>>> out, report = embed(m)
>>> report.folded, report.folded_before_repair, report.moved
(0, 0, 4)
>>> [round(c, 6) for c in embed(m, weights="uniform")[0].xyz(5)[:2]]   # Tutte's: the grid again
[1.0, 1.0]
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from topofind.engine.attributes import EDGE_POLYLINES, EDGE_POLYLINES_3D, SURFACE_XYZ
from topofind.errors import InputError

__all__ = ["embed", "embed_positions", "untangle", "folded_faces", "Embedding", "plan_folds", "face_signed_areas", "WEIGHTS", "REPAIR_ROUNDS"]

WEIGHTS = ("mean-value", "uniform")
REPAIR_ROUNDS = 8


@dataclass
class Embedding:
    """What `embed` did.

    Attributes
    ----------
    folded : faces folded in plan after the repair (`folded_faces`; 0 on success)
    folded_before_repair : the same straight after the convex-combination solve
    repair_rounds : re-solves of folded regions
    min_area : the smallest signed face area in plan after the repair
    moved : vertices re-placed (the unknowns of the solve)
    seconds : wall-clock time
    flat_edges : the interior edges ``(u, v)`` of the folded faces whose vertices are all pinned
        (flat in every map of the coarse mesh): densify their strips at least twice, so that the
        dense mesh has a free vertex on each to give those faces their area
    """

    folded: int
    folded_before_repair: int
    repair_rounds: int
    min_area: float
    moved: int
    seconds: float = 0.0
    flat_edges: tuple = ()

    def to_dict(self) -> dict:
        return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in self.__dict__.items()}


def face_signed_areas(XY: np.ndarray, faces) -> np.ndarray:
    """Signed plan areas (shoelace) of polygon faces given as index lists or a (m, k) array padded with -1.

    >>> face_signed_areas(np.array([[0, 0], [1, 0], [1, 1], [0, 1.]]), [[0, 1, 2, 3], [0, 3, 2]]).tolist()
    [1.0, -0.5]
    """
    XY = np.asarray(XY, float)
    F = _padded(faces)
    valid = F >= 0
    nxt = np.where(np.roll(valid, -1, axis=1), np.roll(F, -1, axis=1), F[:, :1])  # close each cycle
    Fi = np.where(valid, F, 0)
    x, y = XY[Fi, 0], XY[Fi, 1]
    xn, yn = XY[nxt, 0], XY[nxt, 1]
    return 0.5 * np.where(valid, x * yn - xn * y, 0.0).sum(axis=1)


def folded_faces(XY: np.ndarray, faces, sign: float = 1.0) -> np.ndarray:
    """Mask of the faces folded in plan: a non-positive signed area, or a quad crossing itself (a
    bow-tie, whose area may still be positive): a quad (a, b, c, d) is sound when one of its
    diagonals splits it into two positive triangles (corners b and d, or a and c, positive).

    >>> XY = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [2, 0.5]], float)
    >>> folded_faces(XY, [[0, 1, 2, 3], [0, 4, 3, 2], [0, 3, 2, 1]]).tolist()   # sound, bow-tie, inverted
    [False, True, True]
    """
    XY = np.asarray(XY, float)
    F = _padded(faces)
    bad = sign * face_signed_areas(XY, F) <= 0
    quads = np.flatnonzero((F >= 0).sum(axis=1) == 4)
    if len(quads):
        P = XY[F[quads, :4]]  # (q, 4, 2)
        e_in = P - np.roll(P, 1, axis=1)
        e_out = np.roll(P, -1, axis=1) - P
        corner = sign * (e_in[..., 0] * e_out[..., 1] - e_in[..., 1] * e_out[..., 0]) > 0
        simple = (corner[:, 1] & corner[:, 3]) | (corner[:, 0] & corner[:, 2])
        bad[quads] |= ~simple
    return bad


def _padded(faces) -> np.ndarray:
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        return faces.astype(np.int64)
    faces = [list(f) for f in faces]
    k = max((len(f) for f in faces), default=3)
    F = np.full((len(faces), k), -1, np.int64)
    for i, f in enumerate(faces):
        F[i, : len(f)] = f
    return F


def _corner_weights(XY: np.ndarray, F: np.ndarray, kind: str, n: int) -> sp.csr_matrix:
    """Positive weights W (n, n) from the face corners: consecutive neighbours of a vertex are the
    previous and next vertex of a face around it, so each corner angle feeds the two edges it lies
    between (mean value), or each edge gets 1 (uniform)."""
    valid = F >= 0
    size = valid.sum(axis=1)
    cols = np.arange(F.shape[1])[None, :]
    prv = np.take_along_axis(F, (cols - 1) % size[:, None], axis=1)
    nxt = np.take_along_axis(F, (cols + 1) % size[:, None], axis=1)
    i, p, q = F[valid], prv[valid], nxt[valid]
    if kind == "uniform":
        w = np.full(len(i), 0.5)
        rows, cols_, vals = np.r_[i, i], np.r_[p, q], np.r_[w, w]
    else:
        a, b = XY[p] - XY[i], XY[q] - XY[i]
        la, lb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
        cos = np.einsum("ij,ij->i", a, b) / np.maximum(la * lb, 1e-300)
        half = 0.5 * np.arccos(np.clip(cos, -1.0, 1.0))
        t = np.tan(np.clip(half, 1e-6, 0.5 * np.pi - 1e-6))
        scale = float(np.median(np.r_[la, lb])) or 1.0
        la, lb = np.maximum(la, 1e-9 * scale), np.maximum(lb, 1e-9 * scale)
        rows, cols_, vals = np.r_[i, i], np.r_[p, q], np.r_[t / la, t / lb]
    return sp.csr_matrix((vals, (rows, cols_)), shape=(n, n))


def embed_positions(XY, faces, pinned, weights: str = "mean-value", reference=None) -> np.ndarray:
    """Convex-combination positions ``(n, 2)``: rows ``pinned`` keep ``XY``, the others solve
    x_i = sum_j w_ij x_j / sum_j w_ij (one sparse LU of the free block).

    Parameters
    ----------
    XY : (n, 2) array, the pinned positions (and the reference shape for mean-value weights)
    faces : index lists or a (m, k) array padded with -1
    pinned : (n,) bool mask
    weights : "mean-value" | "uniform"
    reference : (n, 2) array, optional: positions the mean-value angles are taken on (default ``XY``)

    Raises
    ------
    InputError
        Unknown weights, or a free vertex no face reaches.

    >>> XY = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [1.7, 0.2]], float)
    >>> F = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    >>> embed_positions(XY, F, np.array([1, 1, 1, 1, 0], bool), "uniform")[4].tolist()
    [1.0, 1.0]
    """
    if weights not in WEIGHTS:
        raise InputError(f"embedding weights must be one of {', '.join(WEIGHTS)}, got {weights!r}")
    XY = np.asarray(XY, float)[:, :2]
    n = len(XY)
    pinned = np.asarray(pinned, bool)
    F = _padded(faces)
    W = _corner_weights(XY if reference is None else np.asarray(reference, float)[:, :2], F, weights, n)
    free = np.flatnonzero(~pinned)
    out = XY.copy()
    if not len(free):
        return out
    deg = np.asarray(W.sum(axis=1)).ravel()
    if (deg[free] <= 0).any():
        raise InputError(f"embedding: vertex {int(free[deg[free] <= 0][0])} is in no face")
    fix = np.flatnonzero(pinned)
    L = (sp.diags(deg) - W).tocsr()
    A = L[free][:, free].tocsc()
    rhs = -(L[free][:, fix] @ XY[fix])
    out[free] = spla.splu(A).solve(rhs)
    return out


def plan_folds(mesh) -> tuple[int, float]:
    """Faces of a coarse ``QuadMesh`` with non-positive signed area in plan, and the smallest area."""
    keys = sorted(mesh.vertex)
    index = {k: i for i, k in enumerate(keys)}
    XY = np.array([mesh.xyz(k)[:2] for k in keys], float)
    faces = [[index[v] for v in mesh.face[f]] for f in sorted(mesh.face)]
    area = face_signed_areas(XY, faces)
    return int(folded_faces(XY, faces).sum()), float(area.min()) if len(area) else 0.0


def embed(mesh, weights: str = "mean-value", pinned=None):
    """A copy of the coarse ``mesh`` re-placed by a convex-combination map, and an `Embedding`.

    Pinned where they are: every boundary vertex (put it on its curve first, with
    `topofind.geometry.remap.fit_boundary`), every vertex with a ``feature`` attribute (a point or
    curve feature), and the keys in ``pinned``. The edge polylines of edges that moved are dropped
    (those edges are straight now), as are ``surface_xyz`` and ``edge_polylines_3d`` (apply the
    surface again).
    """
    t0 = time.perf_counter()
    keys = sorted(mesh.vertex)
    index = {k: i for i, k in enumerate(keys)}
    XY = np.array([mesh.xyz(k)[:2] for k in keys], float)
    faces = _padded([[index[v] for v in mesh.face[f]] for f in sorted(mesh.face)])
    fixed = np.array([mesh.is_boundary_vertex(k) or mesh.vertex[k].get("feature") is not None for k in keys], bool)
    for k in pinned or ():
        fixed[index[k]] = True
    new = embed_positions(XY, faces, fixed, weights)
    folded = folded_faces(new, faces)
    before = int(folded.sum())
    # a face with every vertex pinned no map can change (a quad on one straight side of the
    # boundary, as a strip added along it leaves): counted, and left to the dense untangling
    movable = ((faces >= 0) & ~fixed[np.where(faces >= 0, faces, 0)]).any(axis=1)
    rounds = 0
    best = (int(folded.sum()), new, folded)  # a repair may make things worse: the best is kept
    while (folded & movable).any() and rounds < REPAIR_ROUNDS:
        new = _repair(new, faces, fixed, folded & movable, "uniform" if rounds % 2 == 0 else "mean-value")
        folded = folded_faces(new, faces)
        best = min(best, (int(folded.sum()), new, folded), key=lambda b: b[0])
        rounds += 1
    if (folded & movable).any():
        new = _untangle_corners(new, faces, fixed, 1.0)
        folded = folded_faces(new, faces)
        best = min(best, (int(folded.sum()), new, folded), key=lambda b: b[0])
    _, new, folded = best
    area = face_signed_areas(new, faces)
    out = mesh.copy()
    moved = np.flatnonzero(np.linalg.norm(new - XY, axis=1) > 1e-12 * max(1.0, float(np.abs(XY).max())))
    for i in moved:
        z = mesh.xyz(keys[i])[2] if len(mesh.xyz(keys[i])) > 2 else 0.0
        out.vertex[keys[i]]["xyz"] = (float(new[i, 0]), float(new[i, 1]), float(z))
    moved_keys = {keys[i] for i in moved}
    polylines = out.attributes.get(EDGE_POLYLINES) or {}
    out.attributes[EDGE_POLYLINES] = {e: p for e, p in polylines.items()
                                        if not ({int(v) for v in e.split("-")} & moved_keys)}
    out.attributes.pop(EDGE_POLYLINES_3D, None)
    for k in out.vertex:
        out.vertex[k].pop(SURFACE_XYZ, None)
    fkeys = sorted(mesh.face)
    flat = sorted({tuple(sorted(e)) for i in np.flatnonzero(folded & ~movable) for e in _face_edges(mesh.face[fkeys[i]])
                   if not mesh.is_boundary_edge(*e)})
    report = Embedding(folded=int(folded.sum()), folded_before_repair=before, repair_rounds=rounds,
                       min_area=float(area.min()) if len(area) else 0.0, moved=int((~fixed).sum()),
                       seconds=time.perf_counter() - t0, flat_edges=tuple(flat))
    return out, report


def _face_edges(cycle) -> list[tuple[int, int]]:
    return [(u, v) for u, v in zip(cycle, [*cycle[1:], cycle[0]]) if u != v]


def untangle(XY, faces, pinned, rounds: int = REPAIR_ROUNDS) -> tuple[np.ndarray, int, int]:
    """Repair the faces of a (dense) mesh folded in plan: the folded region, grown by one ring of
    faces per round, is re-solved as a convex-combination map with the rest pinned; what still
    folds is untangled by optimisation (every face corner pushed to a positive signed area, the
    sound corners left alone). Returns the positions, the folded faces before and after.

    >>> XY = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [2.5, 1.5]], float)
    >>> F = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    >>> Y, before, after = untangle(XY, F, np.array([1, 1, 1, 1, 0], bool))
    >>> before, after, Y[4].tolist()
    (1, 0, [1.0, 1.0])
    """
    XY = np.asarray(XY, float)[:, :2].copy()
    F = _padded(faces)
    pinned = np.asarray(pinned, bool)
    sign = 1.0 if face_signed_areas(XY, F).sum() >= 0 else -1.0
    folded = folded_faces(XY, F, sign)
    before = int(folded.sum())
    grow = 1
    while folded.any() and grow <= rounds:
        XY = _repair(XY, F, pinned, folded, "uniform", rings=grow)
        folded = folded_faces(XY, F, sign)
        grow += 1
    if folded.any():  # pinned holes (or a concave outline) can fold any linear map: optimise
        XY = _untangle_corners(XY, F, pinned, sign)
        folded = folded_faces(XY, F, sign)
    return XY, before, int(folded.sum())


def _corners(F: np.ndarray):
    """(corner vertex, next, previous) of every face corner."""
    valid = F >= 0
    size = valid.sum(axis=1)
    cols = np.arange(F.shape[1])[None, :]
    nxt = np.take_along_axis(F, (cols + 1) % size[:, None], axis=1)
    prv = np.take_along_axis(F, (cols - 1) % size[:, None], axis=1)
    return F[valid], nxt[valid], prv[valid]


def _untangle_corners(XY, F, pinned, sign, iterations: int = 2000):
    """Knupp's untangling: minimise sum over face corners of max(0, eps - a)^2, a the corner's
    signed area (n - i) x (p - i), over the free vertices (L-BFGS, vectorised gradient). Corners
    that are sound contribute nothing, so only the folded region moves; eps is a small fraction of
    the typical corner area, so that the result is strictly unfolded."""
    from scipy.optimize import minimize

    i, nx, pv = _corners(F)
    free = np.flatnonzero(~pinned)
    n = len(XY)

    def corner_area(X):
        a = X[nx] - X[i]
        b = X[pv] - X[i]
        return sign * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]), a, b

    area0, _, _ = corner_area(XY)
    eps = 0.05 * float(np.median(np.abs(area0))) or 1e-9

    def f(z):
        X = XY.copy()
        X[free] = z.reshape(-1, 2)
        area, a, b = corner_area(X)
        h = np.maximum(0.0, eps - area)
        g = -2.0 * h * sign  # d f / d (signed cross)
        # d(a x b)/d n = (b_y, -b_x), d/d p = (-a_y, a_x), d/d i = -(both)
        gn = np.column_stack([b[:, 1], -b[:, 0]]) * g[:, None]
        gp = np.column_stack([-a[:, 1], a[:, 0]]) * g[:, None]
        G = np.zeros((n, 2))
        for c in range(2):
            G[:, c] = np.bincount(nx, gn[:, c], n) + np.bincount(pv, gp[:, c], n) - np.bincount(i, gn[:, c] + gp[:, c], n)
        return float((h * h).sum()), G[free].ravel()

    res = minimize(f, XY[free].ravel(), jac=True, method="L-BFGS-B",
                   options={"maxiter": iterations, "gtol": 1e-14, "ftol": 1e-16})
    out = XY.copy()
    out[free] = res.x.reshape(-1, 2)
    return out


def _repair(XY, F, fixed, folded, weights, rings: int = 1):
    """Re-solve the folded region (its faces' free vertices and one ring of faces around) with
    everything else pinned, the region's weights taken afresh."""
    region = np.zeros(len(XY), bool)
    verts = F[folded]
    region[verts[verts >= 0]] = True
    for _ in range(rings):
        ring = (region[np.where(F >= 0, F, 0)] & (F >= 0)).any(axis=1)
        verts = F[ring]
        region[verts[verts >= 0]] = True
    return embed_positions(XY, F, fixed | ~region, weights, reference=XY)
