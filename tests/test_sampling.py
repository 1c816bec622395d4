"""Farthest point sampling with local updates (issue 3)."""

from __future__ import annotations

import numpy as np
import pytest

from anigeo import Metric, farthest_point_sampling, fast_marching, voronoi_diagram


def _metric(n, seed=0):
    rng = np.random.default_rng(seed)
    ii, jj = np.mgrid[0:n, 0:n]
    w = 1.0 + 0.3 * np.sin(ii / 5.0 + rng.uniform()) * np.cos(jj / 7.0) + 0.01 * rng.random((n, n))
    theta = np.pi * jj / (n - 1)
    return Metric.from_eigen(theta, 4.0 * w, w)


def test_matches_brute_force():
    """Local updates + block maxima pick the same points as full recomputations."""
    n = 64
    metric = _metric(n)
    prop = farthest_point_sampling(metric, 25, start=(10.0, 10.0))
    seeds = [np.array([10.0, 10.0])]
    for _ in range(24):
        full = fast_marching(metric, np.array(seeds), order=1)
        d = np.where(np.isfinite(full.distance), full.distance, -np.inf)
        seeds.append(np.array(np.unravel_index(np.argmax(d), d.shape), float))
    assert np.array_equal(prop.seeds, np.array(seeds))
    full = fast_marching(metric, prop.seeds, order=1)
    np.testing.assert_allclose(prop.distance, full.distance, rtol=1e-12, atol=1e-12)
    # labels may differ only where two seeds tie (equal distances)
    assert (prop.labels != full.labels).mean() < 0.005


def test_count_and_decreasing_radius():
    n = 96
    metric = _metric(n, 1)
    prop = farthest_point_sampling(metric, 40)
    assert prop.n_seeds == 40
    assert len(np.unique(prop.seeds, axis=0)) == 40
    assert not prop.can_undo  # keep_undo=False: no history kept
    radii = [
        fast_marching(metric, prop.seeds[:k], order=1).max_distance()[0] for k in (5, 10, 20, 40)
    ]
    assert all(a > b for a, b in zip(radii, radii[1:], strict=False))


def test_max_distance_stop():
    n = 96
    metric = _metric(n, 2)
    prop = farthest_point_sampling(metric, max_distance=12.0)
    assert prop.max_distance()[0] <= 12.0
    before = fast_marching(metric, prop.seeds[:-1], order=1).max_distance()[0]
    assert before > 12.0
    capped = farthest_point_sampling(metric, 5, max_distance=12.0)
    assert capped.n_seeds == 5


def test_vertex_candidates():
    n = 96
    ii, jj = np.mgrid[0:n, 0:n]
    dom = (ii - 48) ** 2 + (jj - 48) ** 2 < 45**2
    metric = _metric(n, 3)
    prop = farthest_point_sampling(metric, 30, domain=dom, candidates="vertex")
    assert prop.n_seeds == 30
    near = np.rint(prop.seeds).astype(int)
    assert dom[near[:, 0], near[:, 1]].all()
    d = voronoi_diagram(prop)
    assert d.isolated_seeds().size == 0
    u = fast_marching(metric, prop.seeds, domain=dom, order=1).max_distance()[0]
    ref = farthest_point_sampling(metric, 30, domain=dom).max_distance()[0]
    assert u < 1.2 * ref


def test_every_component_gets_a_seed():
    n = 64
    ii, jj = np.mgrid[0:n, 0:n]
    dom = (jj < 28) | (jj > 36)
    for cand in ("pixel", "vertex"):
        prop = farthest_point_sampling(
            Metric.isotropic(np.ones((n, n))), 6, domain=dom, start=(32.0, 5.0), candidates=cand
        )
        assert (prop.seeds[:, 1] > 36).any()
        assert np.isfinite(prop.distance[dom]).all()


def test_progress_bar(capsys):
    farthest_point_sampling(_metric(32), 5, progress=True)
    assert "farthest point sampling" in capsys.readouterr().err


def test_bad_input():
    m = _metric(32)
    with pytest.raises(ValueError, match="count or max_distance"):
        farthest_point_sampling(m)
    with pytest.raises(ValueError, match="count"):
        farthest_point_sampling(m, 0)
    with pytest.raises(TypeError, match="count"):
        farthest_point_sampling(m, 2.5)
    with pytest.raises(ValueError, match="max_distance"):
        farthest_point_sampling(m, max_distance=-1.0)
    with pytest.raises(ValueError, match="candidates"):
        farthest_point_sampling(m, 3, candidates="edge")
    with pytest.raises(ValueError, match="start"):
        farthest_point_sampling(m, 3, start=(40.0, 1.0))
    dom = np.ones((32, 32), bool)
    dom[:, :10] = False
    with pytest.raises(ValueError, match="start.*domain"):
        farthest_point_sampling(m, 3, domain=dom, start=(5.0, 5.0))
    with pytest.raises(ValueError, match="more than count"):
        farthest_point_sampling(m, 1, start=[(5.0, 5.0), (20.0, 20.0)])
    with pytest.raises(TypeError, match="metric"):
        farthest_point_sampling(np.eye(2), 3)


@pytest.mark.parametrize("cand", ["pixel", "vertex"])
@pytest.mark.parametrize("count", [80, 144])
def test_seeds_distinct_and_count_exact(cand, count):
    """Issue 10: 80 vertex seeds on a 12² grid were 68 distinct; pixel mode stopped short."""
    from scipy.spatial.distance import pdist

    prop = farthest_point_sampling(Metric.constant(np.eye(2), (12, 12)), count, candidates=cand)
    assert prop.n_seeds == count
    near = np.rint(prop.seeds).astype(int)
    assert len(np.unique(near, axis=0)) == count  # one seed per pixel
    assert pdist(prop.seeds).min() >= (1.0 if cand == "pixel" else 0.5)


def test_saturated_vertex_sampling_on_anisotropic_disk():
    from scipy.spatial.distance import pdist

    n = 40
    ii, jj = np.mgrid[0:n, 0:n]
    dom = (ii - 20) ** 2 + (jj - 20) ** 2 < 18**2
    metric = Metric.from_eigen(np.pi * jj / (n - 1), 30.0, 1.0)
    k = int(dom.sum())
    prop = farthest_point_sampling(metric, k, domain=dom, candidates="vertex")
    assert prop.n_seeds == k
    near = np.rint(prop.seeds).astype(int)
    assert dom[near[:, 0], near[:, 1]].all()
    assert len(np.unique(near, axis=0)) == k
    assert pdist(prop.seeds).min() >= 0.5


def test_count_beyond_the_pixels_is_an_error():
    m = Metric.constant(np.eye(2), (12, 12))
    with pytest.raises(ValueError, match=r"count=145 is more than the 144 pixels"):
        farthest_point_sampling(m, 145)
    dom = np.zeros((12, 12), bool)
    dom[2:5, 2:5] = True
    with pytest.raises(ValueError, match=r"count=10 is more than the 9 pixels"):
        farthest_point_sampling(m, 10, domain=dom, candidates="vertex")
    assert farthest_point_sampling(m, 9, domain=dom).n_seeds == 9


def test_start_points_must_be_apart():
    m = Metric.constant(np.eye(2), (12, 12))
    with pytest.raises(ValueError, match=r"start\[1\].*start\[0\].*distinct pixels"):
        farthest_point_sampling(m, 4, start=[(3.0, 3.0), (3.0, 3.0)])
    with pytest.raises(ValueError, match=r"start\[1\] = \(3.6, 3\) is 0.2 px"):
        farthest_point_sampling(m, 4, start=[(3.4, 3.0), (3.6, 3.0)])
    assert farthest_point_sampling(m, 4, start=[(3.0, 3.0), (3.0, 4.0)]).n_seeds == 4
