"""Ears: poor triangles with all three vertices on the boundary get a Steiner point
(:mod:`anigeo.meshing.ears`), and the optimiser mends them."""

import math

import numpy as np

from anigeo import Metric
from anigeo.meshing import Domain, api, mesh
from anigeo.meshing.check import _tri_area2, check_triangulation
from anigeo.meshing.ears import EAR_ANGLE, split_ears
from anigeo.meshing.quality import _metric_sampler, _tri_measures

IDENTITY = _metric_sampler(np.eye(2), 1.0)


def _ccw(P, T):
    T = np.asarray(T, dtype=np.int64)
    return np.where((_tri_area2(P, T) < 0)[:, None], T[:, [0, 2, 1]], T)


def test_a_long_quad_gets_its_diagonal_split_at_the_midpoint():
    # 10 x 3 rectangle, two triangles across the diagonal: angles of 16.7° and no interior point
    P = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 3.0], [0.0, 3.0]])
    loops = [np.array([0, 1, 2, 3])]
    T = _ccw(P, [[0, 1, 2], [0, 2, 3]])
    P2, T2 = split_ears(P, T, loops, IDENTITY)
    assert len(P2) == 5 and len(T2) == 4
    np.testing.assert_array_equal(P2[:4], P)
    np.testing.assert_allclose(P2[4], [5.0, 1.5])
    check_triangulation(P2, T2, loops)  # valid, same boundary
    assert _tri_area2(P2, T2).sum() / 2 == np.float64(30.0)
    assert (T2 == 4).any(axis=1).sum() == 4  # every half has the new point


def test_good_or_interior_triangles_are_left_alone():
    # a square's two triangles are 45-45-90: above EAR_ANGLE
    P = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
    loops = [np.array([0, 1, 2, 3])]
    T = _ccw(P, [[0, 1, 2], [0, 2, 3]])
    P2, T2 = split_ears(P, T, loops, IDENTITY)
    assert P2 is P and T2 is T
    # a poor triangle with an interior vertex is not an ear
    P = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 3.0], [0.0, 3.0], [9.0, 1.0]])
    T = _ccw(P, [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    _, ang, _ = _tri_measures(P, T, IDENTITY)
    assert ang.min() < EAR_ANGLE
    P2, T2 = split_ears(P, T, loops, IDENTITY)
    assert P2 is P and T2 is T


def test_a_sharp_corner_is_not_halved():
    # A kite whose tip at the origin is 11.4°: its triangle is poor, but the only
    # interior edge lies opposite the tip, and halving the tip would make it worse.
    P = np.array([[0.0, 0.0], [10.0, -1.0], [12.0, 0.0], [10.0, 1.0]])
    loops = [np.array([0, 1, 2, 3])]
    T = _ccw(P, [[0, 1, 3], [1, 2, 3]])
    _, ang, _ = _tri_measures(P, T, IDENTITY)
    assert ang.min() < 12.0
    P2, T2 = split_ears(P, T, loops, IDENTITY)
    assert P2 is P and T2 is T


def test_the_split_follows_the_metric():
    # Stretched 4:1 along i, the 10 x 3 rectangle is 40 x 3 in the metric (still poor);
    # stretched 1:4 it is 10 x 12, whose diagonal triangles have 39.8° and stay.
    P = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 3.0], [0.0, 3.0]])
    loops = [np.array([0, 1, 2, 3])]
    T = _ccw(P, [[0, 1, 2], [0, 2, 3]])
    assert len(split_ears(P, T, loops, _metric_sampler(np.diag([16.0, 1.0]), 1.0))[0]) == 5
    assert len(split_ears(P, T, loops, _metric_sampler(np.diag([1.0, 16.0]), 1.0))[0]) == 4


def _half_ring(n=100, r=30.0, w=5.0):
    i, j = np.mgrid[:n, :n]
    d = np.hypot(i - n / 2, j - n / 2)
    return (np.abs(d - r) < w / 2) & (i > n / 2 - 10)


def _ears(m, metric):
    _, ang, _ = _tri_measures(m.points, m.triangles, _metric_sampler(metric, 1.0))
    on_b = np.zeros(len(m.points), dtype=bool)
    for lp in m.boundary_loops:
        on_b[lp] = True
    return ang, on_b[m.triangles].all(axis=1) & (ang.min(axis=1) < EAR_ANGLE)


def test_a_thin_bent_strip_loses_its_ears(monkeypatch):
    # A half ring 5 px wide meshed with 8 px elements: one element across, so the
    # refinement leaves triangles spanning the strip with no interior vertex (the
    # width bound, which would give it four across, is off).
    mask = _half_ring()
    metric = Metric.constant(np.eye(2) / 64, mask.shape)
    dom = Domain.from_mask(mask)
    m = mesh(metric, dom, size="unit", min_across=None)
    ang, ears = _ears(m, metric)
    assert not ears.any()
    assert ang.min() >= 30.0  # 33.0° measured; 26.9° without the split
    area = sum(
        0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
        for p in (m.points[lp] for lp in m.boundary_loops)
    )
    assert math.isclose(_tri_area2(m.points, m.triangles).sum() / 2, area, rel_tol=1e-12)
    again = mesh(metric, dom, size="unit", min_across=None)
    np.testing.assert_array_equal(again.points, m.points)
    np.testing.assert_array_equal(again.triangles, m.triangles)
    # without the step, the same run keeps its ears (so the test above can fail)
    monkeypatch.setattr(api, "split_ears", lambda P, T, loops, sampler: (P, T))
    bare = mesh(metric, dom, size="unit", min_across=None)
    ang0, ears0 = _ears(bare, metric)
    assert ears0.sum() >= 1 and ang0.min() < 30.0
    assert len(bare.triangles) < len(m.triangles) <= len(bare.triangles) + 2 * ears0.sum()
