"""Self-organising map of design performance vectors (Oval et al. 2018, §5.3, Fig. 15).

The designs' metric vectors (e.g. ``C, S, L, M1, M2, M3``) are standardised to z-scores, and a
2-D hexagonal Kohonen map (`minisom`) is trained on them with a fixed seed: PCA initialisation,
then random-order training with a Gaussian neighbourhood, all driven by one seeded random
generator, so that the same data and seed give the same map. The result holds each design's
best-matching unit (BMU), a continuous position on the map, the U-matrix and the map quality.

Map geometry: unit ``(i, j)`` (``i < columns``, ``j < rows``) lies at ``x = i`` (minus 0.5 on
alternate rows) and ``y = j * sqrt(3) / 2`` (minisom's hexagonal layout), so neighbouring units are
exactly 1 apart. The U-matrix is computed here from those coordinates (mean weight distance to
the up to 6 neighbours) rather than with ``MiniSom.distance_map``, whose hexagonal neighbour
table assumes a row parity that holds only for an odd number of rows.

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> data = np.vstack([rng.normal(0, 0.1, (5, 3)), rng.normal(5, 0.1, (5, 3))])
>>> som = train_som(data, seed=1)
>>> som.shape, som.bmu.shape, som.umatrix.shape
((10, 4), (10, 2), (10, 4))
>>> bool(som.map_distance(0, 9) > som.map_distance(0, 1))
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

__all__ = [
    "PAPER_CRITERIA",
    "SelfOrganisingMap",
    "map_shape",
    "paper_table2",
    "standardise",
    "train_som",
]

HEX_ROW = math.sqrt(3.0) / 2.0  # vertical distance between rows of the hexagonal map

PAPER_CRITERIA = ("C_mesh", "S_mesh", "L_mesh", "M1", "M2", "M3")

# Table 2 of Oval et al. (2018): designs 0-15, C [-], S [-], L [-], M1, M2, M3 [t].
_PAPER_TABLE2 = (
    (0.012, 0.091, 0.27, 714, 1818, 2532),
    (0.015, 0.170, 0.30, 864, 1969, 2798),
    (0.009, 0.169, 0.32, 639, 1490, 2448),
    (0.016, 0.082, 0.15, 784, 1755, 2413),
    (0.009, 0.150, 0.27, 758, 1378, 2240),
    (0.007, 0.123, 0.32, 806, 1612, 2534),
    (0.008, 0.167, 0.27, 778, 1379, 2299),
    (0.016, 0.099, 0.20, 610, 1495, 2106),
    (0.016, 0.107, 0.22, 629, 1748, 2552),
    (0.010, 0.188, 0.35, 780, 1561, 2731),
    (0.011, 0.200, 0.33, 656, 1415, 2520),
    (0.014, 0.158, 0.29, 712, 1730, 2544),
    (0.005, 0.146, 0.30, 804, 1531, 2450),
    (0.006, 0.160, 0.33, 816, 1373, 2189),
    (0.007, 0.150, 0.31, 813, 1284, 2225),
    (0.010, 0.310, 0.47, 968, 1579, 2597),
)


def paper_table2() -> tuple[np.ndarray, list[str], list[str]]:
    """The paper's Table 2: the 16 designs' six metrics, their labels and the criteria names.

    Examples
    --------
    >>> data, labels, criteria = paper_table2()
    >>> data.shape, labels[:3], criteria[0]
    ((16, 6), ['0', '1', '2'], 'C_mesh')
    """
    return np.array(_PAPER_TABLE2, float), [str(i) for i in range(16)], list(PAPER_CRITERIA)


def standardise(data: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Z-scores of the columns: ``(data - mean) / std`` (population std; a constant column gets
    std 1, hence z = 0).

    Returns
    -------
    z, mean, std : ndarray

    Examples
    --------
    >>> z, mean, std = standardise([[1.0, 5.0], [3.0, 5.0]])
    >>> z.tolist(), mean.tolist(), std.tolist()
    ([[-1.0, 0.0], [1.0, 0.0]], [2.0, 5.0], [1.0, 1.0])
    """
    X = np.asarray(data, float)
    if X.ndim != 2:
        raise ValueError(f"data must be 2-D (designs x criteria), not of shape {X.shape}")
    mean = X.mean(axis=0)
    std = X.std(axis=0)
    std = np.where(std > 1e-12 * np.maximum(np.abs(mean), 1.0), std, 1.0)
    return (X - mean) / std, mean, std


def map_shape(n_designs: int, data: Any = None, units_per_sqrt: float = 5.0,
              min_side: int = 3) -> tuple[int, int]:
    """Map size ``(columns, rows)`` from the number of designs.

    About ``units_per_sqrt * sqrt(n)`` units (Vesanto's rule of thumb, 5 sqrt(n)), but at least
    ``min(4 n, 64)`` so that a few dozen designs spread over the map instead of crowding onto
    shared units (the paper's 16 designs get 8 x 8 = 64 units). The sides'
    ratio follows the square root of the ratio of the two largest principal variances of the
    standardised ``data`` (1 without data; at most 3), corrected for the hexagonal rows'
    spacing so that the map's width over height matches it.

    Examples
    --------
    >>> map_shape(16), map_shape(100), map_shape(1000)
    ((7, 9), (7, 9), (12, 13))
    """
    if n_designs < 1:
        raise ValueError("need at least one design")
    units = max(min_side * min_side, math.ceil(units_per_sqrt * math.sqrt(n_designs)), min(4 * n_designs, 64))
    ratio = 1.0
    if data is not None:
        z = standardise(data)[0]
        if z.shape[0] > 2 and z.shape[1] > 1:
            ev = np.sort(np.linalg.eigvalsh(np.cov(z, rowvar=False)))[::-1]
            ratio = 3.0 if ev[1] <= 1e-12 * max(ev[0], 1e-300) else min(3.0, math.sqrt(ev[0] / ev[1]))
    columns = max(min_side, round(math.sqrt(units * ratio * HEX_ROW)))
    rows = max(min_side, round(units / columns))
    return int(columns), int(rows)


def unit_coordinates(columns: int, rows: int) -> np.ndarray:
    """Plane coordinates ``(columns, rows, 2)`` of the hexagonal map's units (minisom layout:
    the rows ``rows - 1, rows - 3, ...`` are shifted by -0.5).

    Examples
    --------
    >>> unit_coordinates(2, 2)[:, :, 0].tolist()
    [[0.0, -0.5], [1.0, 0.5]]
    """
    xx, yy = np.meshgrid(np.arange(columns, dtype=float), np.arange(rows, dtype=float), indexing="ij")
    xx[:, rows - 1::-2] -= 0.5
    return np.stack([xx, yy * HEX_ROW], axis=-1)


def _neighbour_pairs(xy: np.ndarray) -> np.ndarray:
    """Pairs (k, 2) of flat unit indices at distance 1 (hexagonal neighbours)."""
    from scipy.spatial import cKDTree

    return cKDTree(xy).query_pairs(1.0 + 1e-6, output_type="ndarray")


@dataclass
class SelfOrganisingMap:
    """A trained hexagonal self-organising map and where the designs fall on it.

    Attributes
    ----------
    shape : (int, int)
        ``(columns, rows)``.
    data : ndarray (n, d)
        The designs' raw vectors.
    z : ndarray (n, d)
        Their z-scores (the training data); ``mean`` and ``std`` (d,) undo them.
    weights : ndarray (columns, rows, d)
        Units' weights, in z-score space.
    unit_xy : ndarray (columns, rows, 2)
        Units' plane coordinates (neighbours 1 apart).
    bmu : ndarray (n, 2), int
        Each design's best-matching unit ``(i, j)``.
    bmu_xy : ndarray (n, 2)
        Their coordinates.
    positions : ndarray (n, 2)
        Continuous positions: the inverse-distance-weighted mean of the coordinates of the
        ``position_units`` best-matching units (ties between designs sharing a BMU are broken;
        identical vectors keep identical positions). Equal to ``bmu_xy`` with ``position_units=1``.
    umatrix : ndarray (columns, rows)
        Mean z-space distance from each unit's weight to its neighbours' (not normalised).
    quantization_error : float
        Mean distance from a design's z-vector to its BMU's weight.
    topographic_error : float
        Fraction of designs whose two best units are not neighbours.
    labels, criteria : list[str]
    seed, iterations, sigma, learning_rate : training parameters.
    som : minisom.MiniSom
        The trained map itself, for further queries.
    """

    shape: tuple[int, int]
    data: np.ndarray
    z: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    weights: np.ndarray
    unit_xy: np.ndarray
    bmu: np.ndarray
    bmu_xy: np.ndarray
    positions: np.ndarray
    umatrix: np.ndarray
    quantization_error: float
    topographic_error: float
    labels: list = field(default_factory=list)
    criteria: list = field(default_factory=list)
    seed: int = 0
    iterations: int = 0
    sigma: float = 1.0
    learning_rate: float = 0.5
    som: Any = None

    @property
    def n_designs(self) -> int:
        return int(self.data.shape[0])

    @property
    def bmu_index(self) -> np.ndarray:
        """Flat unit index ``i * rows + j`` of each design's BMU."""
        return self.bmu[:, 0] * self.shape[1] + self.bmu[:, 1]

    def winners(self, data: Any) -> np.ndarray:
        """BMUs ``(m, 2)`` of new raw vectors (standardised with the training mean and std).

        Examples
        --------
        >>> som = train_som([[0, 0], [0, 1], [5, 5], [5, 6]], seed=0)
        >>> som.winners([[0, 0.5]]).shape
        (1, 2)
        """
        z = (np.atleast_2d(np.asarray(data, float)) - self.mean) / self.std
        order = _unit_order(z, self.weights)
        return np.column_stack(np.unravel_index(order[:, 0], self.shape))

    def map_distance(self, a: int, b: int) -> float:
        """Plane distance between the BMUs of designs ``a`` and ``b`` (0 if they share it)."""
        return float(np.linalg.norm(self.bmu_xy[a] - self.bmu_xy[b]))

    def normalised(self) -> np.ndarray:
        """``X* = X / max X`` per criterion (eq. 6 of the paper), the bar heights of the figure.
        A criterion whose maximum is not positive gives zeros.

        Examples
        --------
        >>> train_som([[1, 2], [2, 4], [4, 8]], seed=0).normalised().tolist()
        [[0.25, 0.25], [0.5, 0.5], [1.0, 1.0]]
        """
        top = self.data.max(axis=0)
        ok = top > 0
        return np.where(ok, self.data / np.where(ok, top, 1.0), 0.0)

    def as_dict(self) -> dict:
        """JSON-ready summary: shape, per-design BMU and position, quality, parameters."""
        return {
            "shape": list(self.shape),
            "labels": list(self.labels),
            "criteria": list(self.criteria),
            "bmu": self.bmu.tolist(),
            "positions": self.positions.round(6).tolist(),
            "quantization_error": self.quantization_error,
            "topographic_error": self.topographic_error,
            "seed": self.seed,
            "iterations": self.iterations,
            "sigma": self.sigma,
            "learning_rate": self.learning_rate,
        }


def _unit_order(z: np.ndarray, weights: np.ndarray, k: int | None = None) -> np.ndarray:
    """Flat unit indices sorted by distance to each z-vector (n, units), or the k nearest."""
    d = _unit_distances(z, weights)
    return np.argsort(d, axis=1, kind="stable")[:, :k]


def _unit_distances(z: np.ndarray, weights: np.ndarray) -> np.ndarray:
    w = weights.reshape(-1, weights.shape[-1])
    return np.sqrt(((z[:, None, :] - w[None, :, :]) ** 2).sum(axis=-1))


def umatrix(weights: np.ndarray, unit_xy: np.ndarray) -> np.ndarray:
    """Mean weight distance from each unit to its hexagonal neighbours, ``(columns, rows)``.

    Examples
    --------
    >>> w = np.zeros((3, 3, 2)); w[1, 1] = [3.0, 4.0]
    >>> u = umatrix(w, unit_coordinates(3, 3))
    >>> float(u[1, 1]), int((u > 0).sum())
    (5.0, 7)
    """
    shape = weights.shape[:2]
    xy = unit_xy.reshape(-1, 2)
    w = weights.reshape(-1, weights.shape[-1])
    pairs = _neighbour_pairs(xy)
    if len(pairs) == 0:
        return np.zeros(shape)
    d = np.linalg.norm(w[pairs[:, 0]] - w[pairs[:, 1]], axis=1)
    total = np.bincount(pairs.ravel(), np.repeat(d, 2), minlength=len(xy))
    count = np.bincount(pairs.ravel(), minlength=len(xy))
    return (total / np.maximum(count, 1)).reshape(shape)


def train_som(data: Any, *, labels: Sequence[str] | None = None, criteria: Sequence[str] | None = None,
              shape: tuple[int, int] | None = None, seed: int = 0, iterations: int | None = None,
              sigma: float | None = None, learning_rate: float = 0.5, position_units: int = 3,
              units_per_sqrt: float = 5.0) -> SelfOrganisingMap:
    """Train a hexagonal self-organising map on the designs' metric vectors.

    Parameters
    ----------
    data : (n, d) array
        One row per design, one column per criterion (raw values; standardised here).
    labels : sequence of str, optional
        Design names (default ``"0" .. "n-1"``).
    criteria : sequence of str, optional
        Criterion names (default ``"X1" .. "Xd"``).
    shape : (columns, rows), optional
        Map size; default `map_shape` of ``n`` and the data.
    seed : int
        Seed of minisom's random generator (sample order); same data + seed -> same map.
    iterations : int, optional
        Training steps (one design each); default ``500 * units`` (Kohonen's rule of thumb),
        between 5,000 and 50,000.
    sigma : float, optional
        Initial neighbourhood radius; default ``max(1, max(shape) / 2)``. It decays as
        ``sigma / (1 + t (sigma - 1) / T)`` (minisom's default, reaching 1 at the end).
    learning_rate : float
        Initial learning rate (asymptotic decay).
    position_units : int
        Number of best units averaged (inverse-distance weights) into `positions`.
    units_per_sqrt : float
        Passed to `map_shape`.

    Returns
    -------
    SelfOrganisingMap

    Examples
    --------
    >>> from topofind.som import paper_table2
    >>> data, labels, criteria = paper_table2()
    >>> som = train_som(data, labels=labels, criteria=criteria, seed=0)
    >>> som.shape, som.topographic_error
    ((8, 8), 0.0)
    >>> som.bmu.tolist() == train_som(data, seed=0).bmu.tolist()
    True
    """
    from minisom import MiniSom

    X = np.asarray(data, float)
    if X.ndim != 2 or X.shape[0] < 2 or X.shape[1] < 1:
        raise ValueError(f"data must be (n >= 2 designs, d >= 1 criteria), not of shape {X.shape}")
    if not np.isfinite(X).all():
        raise ValueError("data must be finite (no NaN or inf)")
    n, d = X.shape
    labels = [str(i) for i in range(n)] if labels is None else [str(s) for s in labels]
    criteria = [f"X{k + 1}" for k in range(d)] if criteria is None else [str(s) for s in criteria]
    if len(labels) != n or len(criteria) != d:
        raise ValueError("labels and criteria must match the data's shape")
    z, mean, std = standardise(X)
    columns, rows = map_shape(n, X, units_per_sqrt) if shape is None else (int(shape[0]), int(shape[1]))
    if columns < 1 or rows < 1 or columns * rows < 2:
        raise ValueError(f"the map needs at least 2 units, not {columns} x {rows}")
    units = columns * rows
    if iterations is None:
        iterations = int(min(50_000, max(5000, 500 * units)))
    if sigma is None:
        sigma = max(1.0, max(columns, rows) / 2.0)
    som = MiniSom(columns, rows, d, sigma=sigma, learning_rate=learning_rate,
                  neighborhood_function="gaussian", topology="hexagonal", random_seed=seed)
    if d >= 2 and min(columns, rows) > 1 and np.ptp(z, axis=0).max() > 0:
        som.pca_weights_init(z)
    else:
        som.random_weights_init(z)
    som.train(z, iterations, random_order=True)

    weights = np.array(som.get_weights(), float)
    xx, yy = som.get_euclidean_coordinates()
    unit_xy = np.stack([xx, yy], axis=-1).astype(float)
    flat_xy = unit_xy.reshape(-1, 2)
    dist = _unit_distances(z, weights)
    k = max(1, min(position_units, units))
    order = np.argsort(dist, axis=1, kind="stable")
    best = order[:, 0]
    bmu = np.column_stack(np.unravel_index(best, (columns, rows)))
    near = order[:, :k]
    dn = np.take_along_axis(dist, near, axis=1)
    w = 1.0 / np.maximum(dn, 1e-12)
    exact = dn[:, :1] <= 1e-12
    w = np.where(exact.any(axis=1, keepdims=True), np.where(np.arange(k) == 0, 1.0, 0.0), w)
    positions = (w[:, :, None] * flat_xy[near]).sum(axis=1) / w.sum(axis=1, keepdims=True)
    if units > 1:
        second = order[:, 1]
        gap = np.linalg.norm(flat_xy[best] - flat_xy[second], axis=1)
        topographic = float(np.mean(gap > 1.0 + 1e-6))
    else:
        topographic = 0.0
    return SelfOrganisingMap(
        shape=(columns, rows), data=X, z=z, mean=mean, std=std, weights=weights, unit_xy=unit_xy,
        bmu=bmu, bmu_xy=flat_xy[best], positions=positions, umatrix=umatrix(weights, unit_xy),
        quantization_error=float(dist[np.arange(n), best].mean()), topographic_error=topographic,
        labels=labels, criteria=criteria, seed=seed, iterations=iterations, sigma=float(sigma),
        learning_rate=float(learning_rate), som=som,
    )
