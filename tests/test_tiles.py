"""The tiled full march (marching/tiles.py) against the one-grid march.

Each tile is marched on its own pixels and a halo; a tile whose halo does
not hold its neighbours' own distances next to it is marched again with a
doubled halo. The result must be the one-grid march's: distances within
round-off everywhere, the same labels and states away from exact ties.
"""

import numpy as np
import pytest
from scipy import ndimage

import anigeo.marching.tiles as TL
from anigeo import Metric, fast_marching


@pytest.fixture
def small_tiles(monkeypatch):
    """Tiles of 32 px with a thin halo, so that some are marched again."""
    monkeypatch.setattr(TL, "TILE", 32)
    monkeypatch.setattr(TL, "HALO", 2)
    monkeypatch.setattr(TL, "MIN_TILES", 4)
    runs = []
    orig = TL.march_tiled

    def counted(*a, **k):
        runs.append(orig(*a, **k))
        return runs[-1]

    monkeypatch.setattr(TL, "march_tiled", counted)
    return runs


def smooth_field(rng, n, ratio):
    theta = ndimage.gaussian_filter(rng.normal(size=(n, n)), 4) * 15
    lam = np.exp(ndimage.gaussian_filter(rng.normal(size=(n, n)), 4) * 3)
    return Metric.from_eigen(theta, lam * ratio, lam)


def assert_same(a, b, max_label_share=0.0):
    fin = np.isfinite(a.distance)
    assert np.array_equal(np.isfinite(b.distance), fin)
    rel = np.abs(a.distance[fin] - b.distance[fin]) / np.maximum(a.distance[fin], 1.0)
    assert rel.max(initial=0) <= 1e-12
    assert (a.labels != b.labels).mean() <= max_label_share
    same = (a.labels == b.labels).ravel()
    va, vb = a._vd(), b._vd()
    assert np.array_equal(np.isfinite(va)[same], np.isfinite(vb)[same])
    both = same & np.isfinite(va)
    vd = np.abs(va[both] - vb[both])
    assert vd.max(initial=0) <= 1e-12 * max(1.0, float(a.distance[fin].max()))
    assert (b._pos == -1).all()


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("ratio", [1.0, 20.0])
def test_tiled_march_equals_the_one_grid_march(small_tiles, seed, ratio):
    rng = np.random.default_rng(seed)
    n = 130
    m = smooth_field(rng, n, ratio)
    seeds = rng.uniform(0, n - 1, (60, 2))
    a = fast_marching(m, seeds, order=1)
    b = fast_marching(m, seeds, order=1, tiles=True)
    n_tiles = (-(-n // 32)) ** 2
    assert small_tiles and small_tiles[0] >= n_tiles
    assert_same(a, b)
    assert np.array_equal(a._state, b._state)


def test_tiled_march_with_walls_and_marched_again(small_tiles):
    """A domain with walls (FALLBACK pixels, blocked offsets) and few seeds: halos must grow."""
    rng = np.random.default_rng(5)
    n = 140
    m = smooth_field(rng, n, 10.0)
    dom = np.ones((n, n), bool)
    dom[40:44, 10:120] = False
    dom[90:92, 30:140] = False
    dom[rng.uniform(size=(n, n)) < 0.01] = False
    seeds = rng.uniform(0, n - 1, (12, 2))
    seeds = seeds[dom[tuple(np.rint(seeds).astype(int).T)]]
    a = fast_marching(m, seeds, domain=dom, order=1)
    b = fast_marching(m, seeds, domain=dom, order=1, tiles=True)
    assert small_tiles[0] > (-(-n // 32)) ** 2  # some tiles were marched again
    assert_same(a, b)


def test_tiled_march_at_exact_ties(small_tiles):
    """Seeds on a lattice of a constant metric: pixels exactly between two seeds."""
    m = Metric.constant(np.eye(2), (128, 128))
    g = np.arange(8, 128, 16, dtype=float)
    seeds = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    a = fast_marching(m, seeds, order=1)
    b = fast_marching(m, seeds, order=1, tiles=True)
    # Labels at ties follow the order of pops, which tiles do not share.
    assert_same(a, b, max_label_share=0.05)


def test_tiles_ignored_where_they_do_not_apply(small_tiles):
    """One seed, order 2 or a stop value: the one-grid march, bit for bit."""
    rng = np.random.default_rng(3)
    m = smooth_field(rng, 100, 5.0)
    seeds = rng.uniform(0, 99, (20, 2))
    for kw in ({"order": 2}, {"stop_value": 30.0, "order": 1}):
        a = fast_marching(m, seeds, **kw)
        b = fast_marching(m, seeds, tiles=True, **kw)
        assert np.array_equal(a.distance, b.distance)
        assert np.array_equal(a.labels, b.labels)
    a = fast_marching(m, [50, 50])
    b = fast_marching(m, [50, 50], tiles=True)
    assert np.array_equal(a.distance, b.distance)
    assert not small_tiles


def test_local_updates_on_a_tiled_start(small_tiles):
    """add_seed on a tiled propagation gives the one-grid propagation's update."""
    rng = np.random.default_rng(4)
    m = smooth_field(rng, 120, 8.0)
    seeds = rng.uniform(0, 119, (40, 2))
    a = fast_marching(m, seeds, order=1)
    b = fast_marching(m, seeds, order=1, tiles=True)
    for p in rng.uniform(0, 119, (5, 2)):
        a.add_seed(p)
        b.add_seed(p)
    assert_same(a, b)


def test_tiles_must_be_a_bool():
    m = Metric.constant(np.eye(2), (20, 20))
    with pytest.raises(TypeError, match="tiles"):
        fast_marching(m, [[5, 5], [10, 10]], tiles="yes")


@pytest.mark.parametrize("m", [50, 40_000])
def test_tile_entries_lists_each_region_in_entry_order(m):
    """Region r's entries are those within its tile and halo, ascending."""
    rng = np.random.default_rng(7)
    n0, n1, tile, halo = 150, 131, 40, 9
    pix = rng.integers(0, n0 * n1, m)
    ptr, idx = TL.tile_entries(pix, n0, n1, tile, halo)
    i, j = pix // n1, pix % n1
    nt0, nt1 = -(-n0 // tile), -(-n1 // tile)
    assert ptr.shape == (nt0 * nt1 + 1,) and ptr[0] == 0 and ptr[-1] == idx.shape[0]
    for ti in range(nt0):
        for tj in range(nt1):
            r = ti * nt1 + tj
            inr = (i >= ti * tile - halo) & (i < (ti + 1) * tile + halo)
            inr &= (j >= tj * tile - halo) & (j < (tj + 1) * tile + halo)
            assert np.array_equal(idx[ptr[r] : ptr[r + 1]], np.flatnonzero(inr))
