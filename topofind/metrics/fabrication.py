"""Fabrication metrics of a polygon mesh: planarity C, skewness S and edge-length regularity L.

The definitions follow Oval et al. (AAG 2018), eqs. 1-4:

* **Planarity** of a quad, ``C_f = d / ((|p| + |q|) / 2)``: the distance ``d`` between its two
  diagonals ``p = v0 -> v2`` and ``q = v1 -> v3`` over their mean length. ``C_mesh`` is the
  area-weighted mean.
* **Skewness** of a face, from its interior angles (equiangle skewness)::

      S_f = max((theta_max - theta_e) / (180 - theta_e), (theta_e - theta_min) / theta_e)

  with ``theta_e = 180 (1 - 2/n)``: 90 for quads, where it is the paper's
  ``max((theta_max - 90)/90, (90 - theta_min)/90)``, 60 for triangles, 108 for pentagons.
  ``S_mesh`` is the area-weighted mean.
* **Edge-length regularity** ``L_mesh``: the population standard deviation (divided by N) of the
  lengths of the unique edges, in model units. ``L_relative = L / mean`` is reported beside it.

Conventions (all of them tested)
--------------------------------
Diagonal distance (``planarity=``)
    ``"segments"`` (default): the shortest distance between the two diagonal *segments*, which is
    what "the shortest distance between the diagonals" says. ``"lines"``: the distance between the
    two diagonals as *infinite lines*, ``|(v1 - v0) . n| / |n|`` with ``n = p x q``, which is what
    the 2018 code computed. The two agree for every convex quad whose diagonals' closest points
    fall inside them (every quad of a reasonable mesh); they differ for non-convex or strongly
    skewed quads. Note that a *planar non-convex* quad has C = 0 with ``"lines"`` but C > 0 with
    ``"segments"`` (its diagonals do not cross), which counts the non-convexity as a defect.
Triangles (pole fans)
    A triangle is planar: its C is 0. With ``triangles_in_C=True`` (default) it enters
    ``C_mesh`` as a perfectly planar panel of its area, which is eq. 1 read literally (the sum
    runs over the faces of the mesh and ``A_mesh`` is the area of the whole mesh). With
    ``triangles_in_C=False`` the triangles are excluded from the numerator *and* the
    denominator, so ``C_mesh`` is the area-weighted mean over the quads only. Triangles always
    count in ``S_mesh``, with ``theta_e = 60``.
Other polygons
    A face with five or more vertices has no planarity defined by the paper: its ``per_face_C`` is
    NaN and it is left out of ``C_mesh``. Its skewness uses ``theta_e = 180 (1 - 2/n)``.
Interior angles
    The angle at each corner between its two edges, in [0, 180], taken as reflex
    (``360 - angle``) when the corner turns against the face's vector-area normal, so that
    a planar non-convex face gets its true interior angles. Hence S <= 1 exactly for convex
    faces; S > 1 flags a non-convex or folded (bow-tie) face, whose angles sum to 720 degrees.
Face areas
    A triangle: its area. A quad: the smaller of the two sums of two triangles' areas (split along
    v0-v2 or v1-v3). That is exact for every planar quad, convex or not (the other split of a
    non-convex quad overlaps itself), independent of which vertex comes first, and for a
    non-planar quad the area of a two-triangle panel. Five or more vertices: the norm of the
    vector area (exact for planar polygons).
Statistics
    ``C_min``/``C_max``/``C_mean`` are unweighted and run over the faces that enter ``C_mesh``;
    ``S_*`` over all faces; ``edge_length_*`` over the unique edges.

All computations group the faces by vertex count and process each group as one array.

Examples
--------
>>> import numpy as np
>>> v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.2]], float)
>>> m = fabrication_metrics(v, np.array([[0, 1, 2, 3]]))
>>> round(m.C, 4), round(m.S, 4), round(m.L, 4)
(0.0697, 0.0245, 0.0099)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from topofind.polygons import FaceGroups, group_faces, unique_edges

__all__ = [
    "FabricationMetrics",
    "PLANARITY_METHODS",
    "edge_lengths",
    "equiangle",
    "fabrication_metrics",
    "panel_areas",
    "face_planarity",
    "face_skewness",
    "mesh_metrics",
]

PLANARITY_METHODS = ("segments", "lines")

_EPS = 1e-300  # guards divisions by exactly zero (degenerate faces)


# --------------------------------------------------------------------------------------------
# Per-group geometry (arrays of g faces with n vertices each)
# --------------------------------------------------------------------------------------------


# Vectors are arrays with their 3 components on the FIRST axis, and a group of g n-gons is
# (3, n, g): every component of every corner is a contiguous (g,) array, which makes the
# element-wise arithmetic several times faster than on (g, n, 3) arrays.


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _norm(x: np.ndarray) -> np.ndarray:
    return np.sqrt(_dot(x, x))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    np.subtract(a[1] * b[2], a[2] * b[1], out=out[0])
    np.subtract(a[2] * b[0], a[0] * b[2], out=out[1])
    np.subtract(a[0] * b[1], a[1] * b[0], out=out[2])
    return out


def _roll(x: np.ndarray, k: int) -> np.ndarray:
    """``x[:, (i + k) % n]`` along the corner axis 1 of (3, n, g) arrays."""
    return np.concatenate([x[:, k:], x[:, :k]], axis=1)


def _corners(P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Edges and corner turns of polygons P (3, n, g).

    Returns ``e`` (3, n, g) with ``e[:, i] = P[i+1] - P[i]``, ``e_prev[:, i] = e[:, i-1]``,
    ``turn = e_prev x e`` (along the normal at a convex corner of a counter-clockwise face;
    ``|turn[:, i]|`` is twice the area of the triangle ``P[i-1] P[i] P[i+1]``) and the vector
    area (3, g).
    """
    n = P.shape[1]
    e = _roll(P, 1) - P
    e_prev = _roll(e, n - 1)
    turn = _cross(e_prev, e)
    if n == 3:
        normal = 0.5 * turn[:, 0]
    elif n == 4:
        normal = 0.5 * _cross(P[:, 2] - P[:, 0], P[:, 3] - P[:, 1])
    else:  # about the centroid: numerically stable far from the origin
        Q = P - P.mean(axis=1, keepdims=True)
        normal = 0.5 * _cross(Q, _roll(Q, 1)).sum(axis=1)
    return e, e_prev, turn, normal


def _areas(turn_norm: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Face areas (g,) from the corner turns' norms (n, g) and the vector areas (3, g)."""
    n = turn_norm.shape[0]
    if n == 3:
        return 0.5 * turn_norm[0]
    if n == 4:  # split v0-v2: triangles at v1 and v3; split v1-v3: triangles at v0 and v2
        return 0.5 * np.minimum(turn_norm[1] + turn_norm[3], turn_norm[0] + turn_norm[2])
    return _norm(normal)


def _angle_keys(e: np.ndarray, e_prev: np.ndarray, turn: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """A key (n, g) increasing with the interior angle: ``-cos`` in [-1, 1] at a convex corner,
    ``2 + cos`` in [1, 3] at a reflex one (see the module notes); `_key_angle` inverts it.

    Comparing keys and converting only each face's extremes saves one arctan per corner.
    """
    lengths = _norm(e)
    denom = _roll(lengths[None], -1)[0] * lengths  # |e[i-1]| |e[i]|
    ok = denom > 0
    cos = np.where(ok, -_dot(e_prev, e) / np.where(ok, denom, 1.0), 1.0)  # degenerate: angle 0
    reflex = _dot(turn, normal[:, None, :]) < 0
    return np.where(reflex, 2.0 + cos, -cos)


def _key_angle(k: np.ndarray) -> np.ndarray:
    """Interior angles in degrees of the keys of `_angle_keys`."""
    return np.where(k > 1.0, 360.0 - np.degrees(np.arccos(np.clip(k - 2.0, -1.0, 1.0))),
                    np.degrees(np.arccos(np.clip(-k, -1.0, 1.0))))


def _interior_angles(P: np.ndarray) -> np.ndarray:
    """Interior angles (n, g) in degrees of polygons P (3, n, g)."""
    e, e_prev, turn, normal = _corners(P)
    return _key_angle(_angle_keys(e, e_prev, turn, normal))


def _face_geometry(P: np.ndarray, planarity: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Area, skewness and (quads, if ``planarity``) planarity of polygons P (3, n, g)."""
    e, e_prev, turn, normal = _corners(P)
    area = _areas(_norm(turn), normal)
    keys = _angle_keys(e, e_prev, turn, normal)
    theta_max, theta_min = _key_angle(keys.max(axis=0)), _key_angle(keys.min(axis=0))
    te = equiangle(P.shape[1])
    skew = np.maximum((theta_max - te) / (180.0 - te), (te - theta_min) / te)
    c = _planarity(P, planarity) if planarity is not None and P.shape[1] == 4 else None
    return area, skew, c


def equiangle(n: int) -> float:
    """The angle ``180 (1 - 2/n)`` of the equiangular n-gon, in degrees.

    Examples
    --------
    >>> equiangle(3), equiangle(4), equiangle(5)
    (60.0, 90.0, 108.0)
    """
    return 180.0 * (n - 2) / n


def _segment_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Shortest distances (g,) between the segments p0-p1 and q0-q1 (arrays (3, g)).

    The closest parameters ``s`` on p and ``t`` on q minimise ``|p0 + s u - q0 - t w|`` over the
    unit square: the lines' minimum ``s`` is clamped, ``t`` is optimised for it, and if ``t`` had
    to be clamped, ``s`` is optimised again for the clamped ``t`` (exact for segments).
    """
    u, w, r = p1 - p0, q1 - q0, p0 - q0
    a, b, e = _dot(u, u), _dot(u, w), _dot(w, w)
    c, f = _dot(u, r), _dot(w, r)
    denom = a * e - b * b
    ok_a, ok_e = a > _EPS, e > _EPS
    a_safe = np.where(ok_a, a, 1.0)
    # Non-parallel: minimum over s of the infinite lines, clamped; parallel: s = 0.
    skew_lines = denom > 1e-12 * np.maximum(a * e, _EPS)
    s = np.clip(np.where(skew_lines, (b * f - c * e) / np.where(skew_lines, denom, 1.0), 0.0), 0.0, 1.0)
    t = np.where(ok_e, (b * s + f) / np.where(ok_e, e, 1.0), 0.0)
    s = np.where(t < 0.0, np.clip(-c / a_safe, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a_safe, 0.0, 1.0), s))
    s = np.where(ok_a, s, 0.0)
    t = np.clip(t, 0.0, 1.0)
    return _norm(r + s * u - t * w)


def _line_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Distances (g,) between the infinite lines through p0-p1 and q0-q1 (2018 code)."""
    u = p1 - p0
    n = _cross(u, q1 - q0)
    nn = _norm(n)
    ok = nn > 1e-12 * np.maximum(_norm(u) * _norm(q1 - q0), _EPS)
    r = q0 - p0
    d = np.abs(_dot(r, n)) / np.where(ok, nn, 1.0)
    if not ok.all():  # parallel (degenerate quad): distance from q0 to the line p
        uu = _dot(u, u)
        uu = np.where(uu > _EPS, uu, 1.0)
        d = np.where(ok, d, _norm(r - (_dot(r, u) / uu) * u))
    return d


def _planarity(P: np.ndarray, method: str) -> np.ndarray:
    """Planarity C (g,) of quads P (3, 4, g)."""
    a, b, c, d = P[:, 0], P[:, 1], P[:, 2], P[:, 3]
    if method == "segments":
        dist = _segment_distance(a, c, b, d)
    elif method == "lines":
        dist = _line_distance(a, c, b, d)
    else:
        raise ValueError(f"planarity must be one of {PLANARITY_METHODS}, not {method!r}")
    mean_diagonal = 0.5 * (_norm(c - a) + _norm(d - b))
    ok = mean_diagonal > _EPS
    return np.where(ok, dist / np.where(ok, mean_diagonal, 1.0), 0.0)


def _unique_edge_lengths(V: np.ndarray, fg: FaceGroups) -> np.ndarray:
    edges, _ = unique_edges(fg)
    i, j = edges[:, 0], edges[:, 1]
    return np.sqrt(((V[j] - V[i]) ** 2).sum(axis=1))


# --------------------------------------------------------------------------------------------
# Public per-face functions
# --------------------------------------------------------------------------------------------


def _prepare(vertices: Any, faces: Any, triangles: Any) -> tuple[np.ndarray, FaceGroups]:
    V = np.asarray(vertices, dtype=float)
    if V.ndim != 2 or V.shape[1] not in (2, 3):
        raise ValueError(f"vertices must have shape (n, 3), not {V.shape}")
    if V.shape[1] == 2:
        V = np.column_stack([V, np.zeros(len(V))])
    return V, group_faces(faces, triangles, len(V))


def _gather(V: np.ndarray, f: np.ndarray, transposed: bool = False) -> np.ndarray:
    """Face corner positions as (3, n, g) from vertices (V, 3) (or (3, V) if ``transposed``)."""
    VT = V if transposed else np.ascontiguousarray(V.T)
    return np.take(VT, np.ascontiguousarray(f.T), axis=1)


def _per_face(V: np.ndarray, fg: FaceGroups, fn, fill: float = np.nan, sizes: Sequence[int] | None = None):
    out = np.full(fg.number_of_faces, fill)
    for n, (index, f) in fg.groups.items():
        if sizes is None or n in sizes:
            out[index] = fn(_gather(V, f))
    return out


def face_planarity(vertices: Any, faces: Any, triangles: Any = None, planarity: str = "segments") -> np.ndarray:
    """Planarity ``C`` of each face: diagonal distance over mean diagonal length.

    Parameters
    ----------
    vertices : (n, 3) float array
    faces, triangles
        As in `group_faces`.
    planarity : {"segments", "lines"}
        Distance between the diagonal segments (default) or the infinite lines (2018 code).

    Returns
    -------
    ndarray, shape (m,)
        C per face: quads as defined, triangles 0, five or more vertices NaN.

    Examples
    --------
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.5], [2, 0, 0]], float)
    >>> face_planarity(v, [[0, 1, 2, 3], [1, 4, 2]]).round(4).tolist()
    [0.1618, 0.0]
    """
    V, fg = _prepare(vertices, faces, triangles)
    out = _per_face(V, fg, lambda P: _planarity(P, planarity), sizes=(4,))
    if 3 in fg.groups:
        out[fg.groups[3][0]] = 0.0
    return out


def face_skewness(vertices: Any, faces: Any, triangles: Any = None) -> np.ndarray:
    """Equiangle skewness ``S`` of each face, from its interior angles.

    Examples
    --------
    >>> h = np.sqrt(3) / 2
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0.5, h, 0], [0, 1, 0], [1, 1, 0]], float)
    >>> face_skewness(v, [[0, 1, 2], [0, 1, 4, 3]]).round(6).tolist()
    [0.0, 0.0]
    """
    V, fg = _prepare(vertices, faces, triangles)
    return _per_face(V, fg, lambda P: _face_geometry(P)[1])


def panel_areas(vertices: Any, faces: Any, triangles: Any = None) -> np.ndarray:
    """Area of each face as a fabricated panel: a quad is the smaller of its two two-triangle
    splits (see the module notes; `topofind.polygons.face_areas` is the vector-area norm).

    Examples
    --------
    >>> v = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], float)
    >>> panel_areas(v, [[0, 1, 2, 3], [0, 1, 2]]).tolist()
    [2.0, 1.0]
    """
    V, fg = _prepare(vertices, faces, triangles)
    return _per_face(V, fg, lambda P: _face_geometry(P)[0])


def edge_lengths(vertices: Any, faces: Any, triangles: Any = None) -> np.ndarray:
    """Lengths of the unique (undirected) edges of the faces, sorted by vertex pair.

    Examples
    --------
    >>> v = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], float)
    >>> edge_lengths(v, [[0, 1, 2], [0, 2, 3]]).round(3).tolist()
    [2.0, 2.236, 1.0, 1.0, 2.0]
    """
    V, fg = _prepare(vertices, faces, triangles)
    return _unique_edge_lengths(V, fg)


# --------------------------------------------------------------------------------------------
# Mesh metrics
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FabricationMetrics:
    """Fabrication metrics of one mesh (Oval et al. 2018, eqs. 1-4).

    Attributes
    ----------
    C : float
        Area-weighted mean planarity ``C_mesh`` (NaN if no face enters it).
    S : float
        Area-weighted mean skewness ``S_mesh``.
    L : float
        Population standard deviation of the edge lengths ``L_mesh``, in model units.
    L_relative : float
        ``L / mean edge length`` (dimensionless).
    per_face_C, per_face_S : ndarray, shape (m,)
        Per face, in input order (triangles after the ``faces``); ``per_face_C`` is 0 for a
        triangle and NaN for a face with five or more vertices.
    edge_lengths : ndarray, shape (E,)
        The unique edges' lengths.
    face_areas : ndarray, shape (m,)
        The weights.
    face_sizes : ndarray, shape (m,)
        Vertex count per face.
    C_min, C_max, C_mean, S_min, S_max, S_mean : float
        Unweighted statistics (C over the faces that enter ``C``).
    edge_length_min, edge_length_max, edge_length_mean : float
    planarity : str
        ``"segments"`` or ``"lines"``.
    triangles_in_C : bool
        Whether the triangles entered ``C`` (as planar faces).
    """

    C: float
    S: float
    L: float
    L_relative: float
    per_face_C: np.ndarray
    per_face_S: np.ndarray
    edge_lengths: np.ndarray
    face_areas: np.ndarray
    face_sizes: np.ndarray
    C_min: float
    C_max: float
    C_mean: float
    S_min: float
    S_max: float
    S_mean: float
    edge_length_min: float
    edge_length_max: float
    edge_length_mean: float
    planarity: str = "segments"
    triangles_in_C: bool = True

    SCALARS = ("C", "S", "L", "L_relative", "C_min", "C_max", "C_mean", "S_min", "S_max", "S_mean",
               "edge_length_min", "edge_length_max", "edge_length_mean")

    @property
    def number_of_faces(self) -> int:
        return int(self.face_sizes.size)

    @property
    def number_of_edges(self) -> int:
        return int(self.edge_lengths.size)

    def vector(self, keys: Sequence[str] = ("C", "S", "L")) -> np.ndarray:
        """The chosen scalars as an array (e.g. a row of the self-organising map's input).

        Examples
        --------
        >>> v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
        >>> fabrication_metrics(v, [[0, 1, 2, 3]]).vector().tolist()
        [0.0, 0.0, 0.0]
        """
        return np.array([getattr(self, k) for k in keys], float)

    def as_dict(self, arrays: bool = False) -> dict:
        """JSON-ready dict: the scalars, counts and conventions; the per-face and per-edge arrays
        as lists if ``arrays`` (NaN becomes None).

        Examples
        --------
        >>> v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
        >>> d = fabrication_metrics(v, [[0, 1, 2, 3]]).as_dict()
        >>> d["C"], d["S"], d["L"], d["number_of_faces"], d["planarity"]
        (0.0, 0.0, 0.0, 1, 'segments')
        """
        def num(x: float):
            return None if not np.isfinite(x) else float(x)

        out: dict = {k: num(getattr(self, k)) for k in self.SCALARS}
        out.update(number_of_faces=self.number_of_faces, number_of_edges=self.number_of_edges,
                   planarity=self.planarity, triangles_in_C=self.triangles_in_C)
        if arrays:
            for k in ("per_face_C", "per_face_S", "edge_lengths", "face_areas"):
                out[k] = [num(x) for x in getattr(self, k).tolist()]
            out["face_sizes"] = self.face_sizes.tolist()
        return out


def _weighted_mean(x: np.ndarray, w: np.ndarray) -> float:
    total = w.sum()
    if x.size == 0:
        return float("nan")
    if total <= 0:
        return float(x.mean())
    return float((w * x).sum() / total)


def _stats(x: np.ndarray) -> tuple[float, float, float]:
    if x.size == 0:
        return (float("nan"),) * 3
    return float(x.min()), float(x.max()), float(x.mean())


def fabrication_metrics(vertices: Any, faces: Any, triangles: Any = None, *, planarity: str = "segments",
                        triangles_in_C: bool = True) -> FabricationMetrics:
    """Planarity C, skewness S and edge-length regularity L of a polygon mesh.

    Parameters
    ----------
    vertices : (n, 3) float array
        Vertex positions ((n, 2) is read as z = 0).
    faces : (m, k) int array or sequence of int sequences
        The faces (e.g. an (m, 4) quad array, or a list of faces of mixed sizes).
    triangles : (t, 3) int array, optional
        Triangles numbered after ``faces`` (pole fans of a `topofind.dense.DenseMesh`).
    planarity : {"segments", "lines"}
        Diagonal distance between the segments (default) or the infinite lines (2018 code).
    triangles_in_C : bool
        Count the triangles in ``C_mesh`` as planar faces (default) or leave them out of the
        weighting; see the module notes.

    Returns
    -------
    FabricationMetrics

    Examples
    --------
    A 2 x 1 planar grid of unit squares plus a pole fan of two triangles:

    >>> v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0],
    ...               [1, 2, 0]], float)
    >>> m = fabrication_metrics(v, np.array([[0, 1, 4, 3], [1, 2, 5, 4]]),
    ...                         triangles=np.array([[3, 4, 6], [4, 5, 6]]))
    >>> m.C, round(m.S, 4), m.per_face_C.tolist()
    (0.0, 0.0833, [0.0, 0.0, 0.0, 0.0])
    >>> m.per_face_S.round(4).tolist()
    [0.0, 0.0, 0.25, 0.25]
    """
    V, fg = _prepare(vertices, faces, triangles)
    if planarity not in PLANARITY_METHODS:
        raise ValueError(f"planarity must be one of {PLANARITY_METHODS}, not {planarity!r}")
    m = fg.number_of_faces
    VT = np.ascontiguousarray(V.T)
    per_C = np.full(m, np.nan)
    per_S = np.empty(m)
    area = np.empty(m)
    for n, (index, f) in fg.groups.items():
        P = _gather(VT, f, transposed=True)
        area[index], per_S[index], c = _face_geometry(P, planarity)
        if n == 4:
            per_C[index] = c
        elif n == 3:
            per_C[index] = 0.0
    in_C = fg.sizes == 4
    if triangles_in_C:
        in_C |= fg.sizes == 3
    lengths = _unique_edge_lengths(V, fg)
    L = float(lengths.std()) if lengths.size else float("nan")
    mean_length = float(lengths.mean()) if lengths.size else float("nan")
    c_stats, s_stats, e_stats = _stats(per_C[in_C]), _stats(per_S), _stats(lengths)
    return FabricationMetrics(
        C=_weighted_mean(per_C[in_C], area[in_C]),
        S=_weighted_mean(per_S, area),
        L=L,
        L_relative=L / mean_length if mean_length > 0 else float("nan"),
        per_face_C=per_C,
        per_face_S=per_S,
        edge_lengths=lengths,
        face_areas=area,
        face_sizes=fg.sizes,
        C_min=c_stats[0], C_max=c_stats[1], C_mean=c_stats[2],
        S_min=s_stats[0], S_max=s_stats[1], S_mean=s_stats[2],
        edge_length_min=e_stats[0], edge_length_max=e_stats[1], edge_length_mean=e_stats[2],
        planarity=planarity,
        triangles_in_C=triangles_in_C,
    )


def mesh_metrics(mesh: Any, **options: Any) -> FabricationMetrics:
    """`fabrication_metrics` of a mesh object: anything with ``vertices`` and either ``quads``
    (plus optional ``triangles``, e.g. `topofind.dense.DenseMesh`) or ``faces``.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> from topofind.dense import densify
    >>> m = mesh_metrics(densify(grid(2, 1), density=2))
    >>> m.number_of_faces, m.C, m.S
    (8, 0.0, 0.0)
    """
    vertices = mesh.vertices
    if hasattr(mesh, "quads"):
        return fabrication_metrics(vertices, mesh.quads, getattr(mesh, "triangles", None), **options)
    return fabrication_metrics(vertices, mesh.faces, **options)
