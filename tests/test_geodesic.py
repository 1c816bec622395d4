"""Geodesic extraction (eq. 5, DESIGN §5) and Delaunay edge realizations."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from test_voronoi import METRICS, ExactMaps

from anigeo import Metric, fast_marching, geodesic, path_length, voronoi_diagram
from anigeo.marching.geodesics import descent_field


def _deviation(path, start, seed):
    u = (seed - start) / np.linalg.norm(seed - start)
    return np.abs((path - start) @ np.array([-u[1], u[0]])).max()


def _points(rng, n, k, seed, rmin=10):
    out = []
    while len(out) < k:
        x = rng.integers(0, n, 2).astype(float)
        if np.linalg.norm(x - seed) >= rmin:
            out.append(x)
    return out


@pytest.mark.parametrize("name", list(METRICS))
def test_exact_maps_straight(name):
    """On an exact constant-metric distance map the geodesics are straight to 0.25 px."""
    n = 257
    s = np.array([128.3, 120.6])
    maps = ExactMaps(METRICS[name], [s], n)
    flow = descent_field(maps)
    for x in _points(np.random.default_rng(0), n, 25, s):
        g = geodesic(maps, x, flow=flow)
        assert np.array_equal(g[0], x) and np.array_equal(g[-1], s)
        assert _deviation(g, x, s) < 0.25
        steps = np.linalg.norm(np.diff(g, axis=0), axis=1)
        assert steps.max() <= 0.5 + 1e-9 or len(g) == 2 or steps[:-1].max() <= 0.5 + 1e-9
        length = path_length(maps.metric, g)
        assert abs(length - maps.distance[int(x[0]), int(x[1])]) < 0.01 * length + 0.05


@pytest.mark.parametrize("name", list(METRICS))
def test_fast_marching_straight(name):
    """Issue 3: constant-metric geodesics straight within 1 px (on the marched map)."""
    n = 257
    s = np.array([128.3, 120.6])
    metric = Metric.constant(METRICS[name], (n, n))
    prop = fast_marching(metric, [s])
    flow = descent_field(prop)
    devs = [
        _deviation(geodesic(prop, x, flow=flow), x, s)
        for x in _points(np.random.default_rng(1), n, 25, s)
    ]
    assert max(devs) < 1.0, f"max deviation {max(devs):.2f} px"


def _varying(n, kind):
    ii, jj = np.mgrid[0:n, 0:n].astype(float)
    if kind == "rotating":
        return Metric.from_eigen(np.pi * jj / (n - 1), 9.0, 1.0)
    if kind == "circular":
        c = (n - 1) / 2
        return Metric.from_eigen(np.arctan2(jj - c, ii - c), 4.0, 1.0)
    return Metric.isotropic(1.0 + 0.8 * np.sin(ii / 15.0) * np.sin(jj / 11.0))


@pytest.mark.parametrize("kind", ["rotating", "circular", "isotropic"])
def test_length_matches_distance(kind):
    """Issue 3: the metric length of a geodesic matches U at its start.

    Within 3 %: U itself is off by up to 2 % on the smooth fields (first-order
    scheme outside the small ball where a varying metric allows source
    factorisation). The circular field is singular at the seed, so nothing is
    factorised and U is off by up to 4.7 % against its exact distance 2r: 5 %.
    """
    n = 201
    metric = _varying(n, kind)
    s = np.array([100.4, 99.7])
    prop = fast_marching(metric, [s])
    flow = descent_field(prop)
    errs = []
    for x in _points(np.random.default_rng(2), n, 20, s, rmin=20):
        g = geodesic(prop, x, flow=flow)
        u = prop.distance[int(x[0]), int(x[1])]
        errs.append((path_length(metric, g) - u) / u)
    assert np.abs(errs).max() < (0.05 if kind == "circular" else 0.03), np.round(errs, 4)


def test_stays_in_cell_and_ends_at_seed():
    n = 160
    metric = _varying(n, "rotating")
    seeds = np.array([[40.0, 40.0], [120.0, 50.0], [80.0, 130.0], [30.0, 120.0]])
    prop = fast_marching(metric, seeds)
    flow = descent_field(prop)
    rng = np.random.default_rng(3)
    lab = prop.labels
    for _ in range(30):
        x = rng.uniform(0, n - 1, 2)
        k = lab[int(round(x[0])), int(round(x[1]))]
        g = geodesic(prop, x, flow=flow)
        assert np.array_equal(g[-1], seeds[k])
        # every point's 2x2 block holds a pixel of the target cell
        for p in g:
            i0, j0 = np.minimum(np.floor(p).astype(int), n - 2)
            assert (lab[i0 : i0 + 2, j0 : j0 + 2] == k).any()


def test_edge_path():
    n = 160
    metric = _varying(n, "circular")
    seeds = np.array([[40.0, 40.0], [120.0, 50.0], [80.0, 130.0], [30.0, 120.0], [80, 80]])
    prop = fast_marching(metric, seeds)
    d = voronoi_diagram(prop)
    for r, (i, j) in enumerate(d.edges):
        path = d.edge_path(i, j)
        assert np.array_equal(path[0], seeds[i]) and np.array_equal(path[-1], seeds[j])
        w = d.double_points[r]
        assert np.min(np.linalg.norm(path - w, axis=1)) < 1e-9
        length = path_length(metric, path)
        # the realization is a path of length ~2 U(w), never much shorter
        assert length == pytest.approx(d.edge_lengths[r], rel=0.05)
    with pytest.raises(ValueError, match="not a Delaunay edge"):
        d.edge_path(0, 0)


def test_bad_input():
    n = 64
    ii, jj = np.mgrid[0:n, 0:n]
    dom = (jj < 28) | (jj > 36)  # two halves, the right one unreachable from the seed
    prop = fast_marching(Metric.isotropic(np.ones((n, n))), [[32.0, 10.0]], domain=dom)
    with pytest.raises(ValueError, match="outside the grid"):
        geodesic(prop, (70.0, 3.0))
    with pytest.raises(ValueError, match="outside the domain"):
        geodesic(prop, (10.0, 32.0))
    with pytest.raises(ValueError, match="unreachable"):
        geodesic(prop, (10.0, 50.0))
    with pytest.raises(ValueError, match="step"):
        geodesic(prop, (10.0, 10.0), step=0.8)
    with pytest.raises(ValueError, match="seed"):
        geodesic(prop, (10.0, 10.0), seed=3)
    with pytest.raises(ValueError, match="point"):
        geodesic(prop, [(1.0, 1.0), (2.0, 2.0)])
    with pytest.raises(ValueError, match="flow"):
        geodesic(prop, (10.0, 10.0), flow=np.zeros((3, 3, 2)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g = geodesic(prop, (10.0, 10.0))
    assert np.array_equal(g[-1], [32.0, 10.0])


def test_voronoi_of_exact_maps_edge_path_straight():
    """Edge realizations of a constant metric are two straight halves through w_ij."""
    seeds = np.array([[30.0, 30.0], [90.0, 40.0], [60.0, 100.0]])
    maps = ExactMaps(METRICS["oblique"], seeds, 128)
    maps.flow = lambda: descent_field(maps)
    d = voronoi_diagram(maps)
    for r, (i, j) in enumerate(d.edges):
        path = d.edge_path(i, j)
        w = d.double_points[r]
        k = int(np.argmin(np.linalg.norm(path - w, axis=1)))
        assert _deviation(path[: k + 1], seeds[i], w) < 0.3
        assert _deviation(path[k:], w, seeds[j]) < 0.3


def test_geodesic_goes_around_a_wall_near_the_seed():
    """Issue 10, repro 2: the straight segment near the seed cut through a wall."""
    dom = np.ones((30, 30), bool)
    dom[0:25, 14:17] = False
    prop = fast_marching(Metric.constant(np.eye(2), (30, 30)), [[5, 10]], domain=dom)
    g = geodesic(prop, (5, 20))
    assert np.array_equal(g[0], [5, 20]) and np.array_equal(g[-1], [5, 10])
    from anigeo.marching._geodesic_kernels import segment_inside

    assert all(segment_inside(*g[k], *g[k + 1], dom) for k in range(len(g) - 1))
    assert g[:, 0].max() > 24  # around the wall's end
    u = prop.distance[5, 20]
    assert abs(path_length(prop.metric, g) - u) < 0.05 * u


def test_geodesics_stay_inside_a_maze():
    """Every path on a masked, anisotropic domain keeps to the domain's pixels."""
    from anigeo.marching._geodesic_kernels import segment_inside

    n = 48
    dom = np.ones((n, n), bool)
    dom[:40, 12] = False
    dom[8:, 24] = False
    dom[:40, 36] = False
    m = Metric.from_eigen(np.full((n, n), 0.4), 16.0, 1.0)
    prop = fast_marching(m, [[2.3, 3.6]], domain=dom)
    flow = descent_field(prop)
    rng = np.random.default_rng(5)
    inside = np.argwhere(dom & np.isfinite(prop.distance))
    for x in inside[rng.choice(len(inside), 40, replace=False)]:
        g = geodesic(prop, x.astype(float), flow=flow)
        assert all(segment_inside(*g[k], *g[k + 1], dom) for k in range(len(g) - 1))
        u = prop.distance[tuple(x)]
        assert path_length(m, g) < 1.2 * u + 2.0
