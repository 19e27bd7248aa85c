"""Self-organising maps (topofind.som): training, BMUs, U-matrix, Figure-15 drawing."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

pytest.importorskip("minisom")

from minisom import MiniSom  # noqa: E402

from topofind.som import (  # noqa: E402
    SelfOrganisingMap,
    draw_som,
    map_shape,
    paper_table2,
    save_som,
    standardise,
    train_som,
    umatrix,
    unit_coordinates,
)
from topofind.som.draw import clipped_voronoi, hexagon_vertices, spread_boxes  # noqa: E402

FAST = dict(iterations=3000)


def clusters(k=3, per=6, d=4, spread=0.05, gap=10.0, seed=0):
    rng = np.random.default_rng(seed)
    centres = rng.normal(size=(k, d))
    centres = gap * centres / np.linalg.norm(centres, axis=1, keepdims=True)
    data = np.vstack([c + rng.normal(0, spread, (per, d)) for c in centres])
    return data, np.repeat(np.arange(k), per)


@pytest.fixture(scope="module")
def paper_som():
    data, labels, criteria = paper_table2()
    return train_som(data, labels=labels, criteria=criteria, seed=0, iterations=5000)


# ---- preprocessing and geometry -------------------------------------------------------------


def test_standardise():
    X = np.array([[1.0, 10.0, 3.0], [2.0, 30.0, 3.0], [3.0, 20.0, 3.0]])
    z, mean, std = standardise(X)
    assert z.mean(axis=0) == pytest.approx(np.zeros(3), abs=1e-12)
    assert z[:, :2].std(axis=0) == pytest.approx(np.ones(2))
    assert np.all(z[:, 2] == 0) and std[2] == 1.0  # a constant criterion
    assert (z * std + mean) == pytest.approx(X)
    with pytest.raises(ValueError):
        standardise([1.0, 2.0])


def test_map_shape_grows_with_the_number_of_designs():
    sizes = [np.prod(map_shape(n)) for n in (2, 16, 100, 400, 1000, 10000)]
    assert sizes == sorted(sizes)
    assert 60 <= np.prod(map_shape(16)) <= 72
    assert np.prod(map_shape(10000)) >= 500
    assert min(map_shape(2)) >= 3
    # data stretched along one principal direction -> a map wider than tall (z-scores equalise
    # the variances, so the stretch comes from correlated criteria)
    rng = np.random.default_rng(0)
    t = rng.normal(size=200)
    correlated = np.column_stack([t, t + 0.1 * rng.normal(size=200), rng.normal(size=200)])
    c, r = map_shape(200, correlated)
    assert c > 1.2 * r * np.sqrt(3) / 2
    c, r = map_shape(200)
    assert abs(c - r * np.sqrt(3) / 2) <= 1.0  # round without data


def test_unit_coordinates_match_minisom():
    for columns, rows in [(3, 3), (4, 5), (6, 2), (5, 4)]:
        som = MiniSom(columns, rows, 2, topology="hexagonal", random_seed=0)
        xx, yy = som.get_euclidean_coordinates()
        assert np.allclose(unit_coordinates(columns, rows), np.stack([xx, yy], axis=-1))
        # every interior unit has exactly 6 neighbours at distance 1
        xy = unit_coordinates(columns, rows).reshape(-1, 2)
        d = np.linalg.norm(xy[:, None] - xy[None], axis=-1)
        counts = (np.abs(d - 1) < 1e-9).sum(axis=1)
        assert counts.max() <= 6
        if min(columns, rows) >= 3:
            assert counts.max() == 6
        assert d[~np.eye(len(xy), dtype=bool)].min() == pytest.approx(1.0)


def test_umatrix():
    w = np.zeros((3, 3, 2))
    w[1, 1] = [3.0, 4.0]  # distance 5 to each of its 6 neighbours
    u = umatrix(w, unit_coordinates(3, 3))
    assert u[1, 1] == pytest.approx(5.0)
    # a corner unit next to (1, 1) gets 5 over its number of neighbours
    xy = unit_coordinates(3, 3).reshape(-1, 2)
    nb = np.abs(np.linalg.norm(xy[:, None] - xy[None], axis=-1) - 1) < 1e-9
    counts = nb.sum(axis=1).reshape(3, 3)
    touches = nb[4].reshape(3, 3)
    assert np.allclose(u[touches], 5.0 / counts[touches])
    assert np.allclose(u[~touches & (np.arange(9).reshape(3, 3) != 4)], 0.0)


@pytest.mark.parametrize("shape", [(5, 5), (4, 3), (7, 5)])
def test_umatrix_matches_minisom_for_odd_rows(shape):
    som = MiniSom(*shape, 3, topology="hexagonal", random_seed=1)
    u = umatrix(som.get_weights(), unit_coordinates(*shape))
    assert np.allclose(u / u.max(), som.distance_map(scaling="mean"))


def test_hexagons_tile_the_map():
    xy = unit_coordinates(4, 4).reshape(-1, 2)
    hexes = hexagon_vertices(xy)
    assert hexes.shape == (16, 6, 2)
    # neighbouring hexagons share an edge: two vertices in common
    a, b = hexes[0], hexes[1]  # units (0, 0) and (0, 1) are neighbours
    assert np.linalg.norm(xy[0] - xy[1]) == pytest.approx(1.0)
    common = (np.linalg.norm(a[:, None] - b[None], axis=-1) < 1e-9).sum()
    assert common == 2


def test_clipped_voronoi_partitions_the_box():
    rng = np.random.default_rng(2)
    pts = rng.uniform([0.1, 0.1], [3.9, 1.9], size=(12, 2))
    box = (0.0, 0.0, 4.0, 2.0)
    cells = clipped_voronoi(pts, box)

    def area(c):
        x, y = c[:, 0], c[:, 1]
        return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))

    assert sum(area(c) for c in cells) == pytest.approx(8.0)
    for p, c in zip(pts, cells):
        assert c[:, 0].min() >= 0 and c[:, 0].max() <= 4 and c[:, 1].min() >= 0 and c[:, 1].max() <= 2
        # the site lies inside its (convex, counter-clockwise) cell
        e = np.roll(c, -1, axis=0) - c
        r = p - c
        assert np.all(e[:, 0] * r[:, 1] - e[:, 1] * r[:, 0] > -1e-12)
    single = clipped_voronoi(np.array([[1.0, 1.0]]), box)
    assert area(single[0]) == pytest.approx(8.0)


def test_spread_boxes_removes_overlaps():
    rng = np.random.default_rng(4)
    c = rng.uniform(1, 3, size=(10, 2))
    c[3] = c[4]  # coincident
    w, h = 0.6, 0.4
    out = spread_boxes(c, (w, h), (0, 0, 8, 8))
    dx = np.abs(out[:, None, 0] - out[None, :, 0])
    dy = np.abs(out[:, None, 1] - out[None, :, 1])
    overlap = (dx < w - 1e-6) & (dy < h - 1e-6)
    np.fill_diagonal(overlap, False)
    assert not overlap.any()
    assert spread_boxes(np.array([[1.0, 1.0], [5.0, 5.0]]), (w, h), (0, 0, 8, 8)) == pytest.approx(
        np.array([[1.0, 1.0], [5.0, 5.0]]))


# ---- training -------------------------------------------------------------------------------


def test_deterministic_with_a_seed():
    data, _ = clusters()
    a = train_som(data, seed=7, **FAST)
    b = train_som(data, seed=7, **FAST)
    assert np.array_equal(a.weights, b.weights)
    assert np.array_equal(a.bmu, b.bmu) and np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.umatrix, b.umatrix)
    c = train_som(data, seed=8, **FAST)
    assert not np.array_equal(a.weights, c.weights)


def test_identical_vectors_share_a_bmu():
    data, _ = clusters(per=4)
    data = np.vstack([data, data[[0, 5, 9]], data[[0]]])
    som = train_som(data, seed=0, **FAST)
    n = len(data)
    for dup, orig in [(n - 4, 0), (n - 3, 5), (n - 2, 9), (n - 1, 0)]:
        assert som.bmu[dup].tolist() == som.bmu[orig].tolist()
        assert np.array_equal(som.positions[dup], som.positions[orig])
        assert som.map_distance(dup, orig) == 0.0


def test_separated_clusters_map_to_distant_units():
    data, group = clusters(k=3, per=8, gap=10.0, spread=0.05)
    som = train_som(data, seed=3, **FAST)
    D = np.linalg.norm(som.bmu_xy[:, None] - som.bmu_xy[None], axis=-1)
    same = group[:, None] == group[None, :]
    assert D[same].max() < D[~same].min()
    assert D[~same].min() >= 2.0  # at least two units apart
    assert som.topographic_error <= 0.25
    # continuous positions preserve the separation too
    P = np.linalg.norm(som.positions[:, None] - som.positions[None], axis=-1)
    assert P[same].max() < P[~same].min()


def test_result_fields(paper_som):
    som = paper_som
    assert isinstance(som, SelfOrganisingMap)
    assert som.shape == map_shape(16, som.data)
    c, r = som.shape
    assert som.weights.shape == (c, r, 6) and som.umatrix.shape == (c, r)
    assert som.bmu.shape == (16, 2) and som.bmu.dtype.kind == "i"
    assert np.all((som.bmu >= 0) & (som.bmu < [c, r]))
    assert som.bmu_index.tolist() == (som.bmu[:, 0] * r + som.bmu[:, 1]).tolist()
    assert np.array_equal(som.winners(som.data), som.bmu)
    assert som.bmu_xy == pytest.approx(som.unit_xy[som.bmu[:, 0], som.bmu[:, 1]])
    assert som.labels == [str(i) for i in range(16)] and som.criteria[0] == "C_mesh"
    xs = som.normalised()
    assert xs.max(axis=0) == pytest.approx(np.ones(6)) and xs.min() > 0
    d = json.loads(json.dumps(som.as_dict()))
    assert d["shape"] == [c, r] and len(d["bmu"]) == 16 and d["seed"] == 0
    # with one position unit the positions are the BMU centres
    one = train_som(som.data, seed=0, iterations=5000, position_units=1)
    assert np.allclose(one.positions, one.bmu_xy)


def test_paper_table2_clusters(paper_som):
    # The paper reads 12/13/14 (poles) as one performance cluster.
    P = paper_som.bmu_xy
    D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    overall = D[np.triu_indices(16, 1)].mean()
    g = np.array([12, 13, 14])
    within = D[np.ix_(g, g)][np.triu_indices(3, 1)].mean()
    assert within < 0.6 * overall


def test_explicit_shape_and_errors():
    data, _ = clusters()
    som = train_som(data, shape=(6, 3), seed=0, iterations=1000, sigma=1.5, learning_rate=0.3)
    assert som.shape == (6, 3) and som.sigma == 1.5 and som.iterations == 1000
    one_d = train_som(data[:, :1], seed=0, iterations=500)  # one criterion: random init
    assert one_d.weights.shape[-1] == 1
    with pytest.raises(ValueError):
        train_som(data[:1])
    with pytest.raises(ValueError):
        train_som(np.array([[0.0, np.nan], [1.0, 2.0]]))
    with pytest.raises(ValueError):
        train_som(data, labels=["a"])
    with pytest.raises(ValueError):
        train_som(data, shape=(1, 1))


# ---- drawing --------------------------------------------------------------------------------


def png_size(path):
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


def test_figure_writes_png_and_svg(paper_som, tmp_path):
    png, svg = save_som(paper_som, tmp_path / "som.png", tmp_path / "sub" / "som.svg", dpi=100)
    w, h = png_size(png)
    assert 500 < w < 3000 and 400 < h < 3000
    assert png.stat().st_size > 20_000
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text
    for label in ("C_mesh*", "M3*"):
        assert label in text  # legend (fonts are embedded as paths, names kept in comments)
    assert svg.stat().st_size > 50_000


def test_figure_contents(paper_som):
    from matplotlib.collections import LineCollection, PolyCollection

    fig = draw_som(paper_som, title="Fig. 15")
    ax = fig.axes[0]
    assert ax.get_title() == "Fig. 15"
    polys = [c for c in ax.collections if isinstance(c, PolyCollection)]
    n_units = np.prod(paper_som.shape)
    assert any(len(c.get_paths()) == n_units for c in polys)  # U-matrix hexagons
    assert any(len(c.get_paths()) == 16 * 6 for c in polys)  # 6 bars per design
    lines = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert any(len(c.get_segments()) == 16 for c in lines)  # a Voronoi cell per design
    texts = sorted(t.get_text() for t in ax.texts)
    assert texts == sorted(str(i) for i in range(16))
    assert len(fig.axes) == 2  # with the colour bar


def test_draw_into_existing_axes_at_bmus():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    data, _ = clusters(per=3)
    data = np.vstack([data, data[:1]])  # a duplicate: shared cell, glyphs moved apart
    som = train_som(data, seed=0, **FAST)
    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    out = draw_som(som, ax=ax, positions="bmu", colorbar=False, title="", criteria=list("abcd"))
    assert out is fig and len(fig.axes) == 1
    fig.canvas.draw()
    with pytest.raises(ValueError):
        draw_som(som, positions="centroids")
