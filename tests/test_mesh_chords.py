"""The boundary chords' floor follows the width of the mask (meshing/boundary.py)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import ndimage
from skimage.draw import polygon

from anigeo import Domain, Metric, medial_axis_metric, mesh
from anigeo.meshing.boundary import (
    CHORD_FLOOR,
    CHORD_FLOOR_MIN,
    CHORD_WIDTH,
    chord_floor,
    part_radius_at,
)
from anigeo.metric.width import _part_radius


def _blobs(seed: int, shape=(70, 90), sigma=3.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    f = ndimage.gaussian_filter(rng.random(shape), sigma)
    m = np.zeros(shape, dtype=bool)
    m[3:-3, 3:-3] = (f > np.percentile(f, 55))[3:-3, 3:-3]
    return m


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("r_max", [2.5, 8.0, 15.0])
def test_part_radius_at_pixel_centres_is_the_grid_rule(seed, r_max):
    # The point rule (one distance transform, k-d trees of each rung's rim)
    # against the grid's ladder of distance transforms, pixel for pixel (up to
    # 16 px the grid rule works on single pixels, not blocks).
    mask = _blobs(seed)
    grid = _part_radius(mask, 1, r_max)
    pts = np.argwhere(mask).astype(float)
    np.testing.assert_array_equal(part_radius_at(mask, pts, r_max), grid[mask])


def test_chord_floor_is_the_full_pixel_on_wide_parts_and_half_on_strokes():
    mask = np.zeros((80, 120), dtype=bool)
    mask[10:70, 10:70] = True  # a 60 px square: ρ well over CHORD_WIDTH
    mask[35:38, 80:115] = True  # a 3 px stroke: ρ at the ladder's bottom (2 px)
    d = Domain.from_mask(mask)
    pts = [np.asarray(c.points) for c in d.curves]
    wide, thin = sorted(pts, key=len, reverse=True)
    np.testing.assert_array_equal(chord_floor(mask, wide), CHORD_FLOOR)
    np.testing.assert_allclose(chord_floor(mask, thin), max(2.0 / CHORD_WIDTH, CHORD_FLOOR_MIN))
    # in pixels of a grid twice as fine (the same mask upsampled)
    fine = np.kron(mask, np.ones((2, 2), dtype=bool))
    np.testing.assert_allclose(
        chord_floor(fine, 2 * thin + 0.5, pixel=2.0), 2 * max(4.0 / 16.0, CHORD_FLOOR_MIN)
    )


def _iou_and_shortest_wall_edge(m, mask):
    cov = np.zeros(mask.shape, dtype=bool)
    for t in m.triangles:
        rr, cc = polygon(m.points[t, 0], m.points[t, 1], shape=mask.shape)
        cov[rr, cc] = True
    T = m.triangles
    e = np.sort(np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]]), axis=1)
    u, c = np.unique(e, axis=0, return_counts=True)
    b = u[c == 1]
    shortest = np.hypot(*(m.points[b[:, 0]] - m.points[b[:, 1]]).T).min()
    return (cov & mask).sum() / (cov | mask).sum(), shortest


def test_thin_irregular_strokes_keep_their_pixels():
    # Strokes 1-4 px wide with single-pixel steps (like scanned text) at a uniform
    # 8 px, which the width bound brings down to 1-2 px: with the 1 px floor the
    # chords skipped the steps (IoU 0.980, 9 of 440 pixels lost or gained).
    rng = np.random.default_rng(1)
    f = ndimage.gaussian_filter(rng.random((100, 140)), 2.0)
    mask = np.zeros(f.shape, dtype=bool)
    mask[4:-4, 4:-4] = (np.abs(f - np.median(f)) < 0.008)[4:-4, 4:-4]
    lab, n = ndimage.label(mask)
    sizes = ndimage.sum(mask, lab, range(1, n + 1))
    mask = np.isin(lab, 1 + np.flatnonzero(sizes >= 20))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the width bound's count warning
        m = mesh(Metric.constant(np.eye(2) / 64, mask.shape), Domain.from_mask(mask), size="unit")
    iou, shortest = _iou_and_shortest_wall_edge(m, mask)
    assert iou >= 0.995, iou
    # no sub-pixel specks at stroke tips (encroachment splits stop at one input pixel)
    assert shortest >= 0.5, shortest


def test_medial_metric_asks_for_chords_the_boundary_can_keep():
    # The medial metric's sagitta (0.07 of h_across) sits under the chord
    # bound's CHORD_ACROSS (0.1) with room for the pixel staircase, so the
    # boundary of a disk is not split below the metric's spacing: its edges
    # keep most of their metric unit length (0.6 median with sagitta 0.1 on
    # the coins), and the triangles on the wall their shape.
    from anigeo.meshing.api import mesh_with_metric
    from anigeo.meshing.quality import _metric_sampler, _tri_measures

    n, r = 121, 45.0
    ii, jj = np.mgrid[0:n, 0:n]
    disk = (ii - 60.0) ** 2 + (jj - 60.0) ** 2 <= r**2
    m, metric = mesh_with_metric(medial_axis_metric(disk), Domain.from_mask(disk), size="unit")
    lens, _, q = _tri_measures(m.points, m.triangles, _metric_sampler(metric, 1.0))
    T = m.triangles
    e = np.sort(np.stack([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]], axis=1), axis=2)
    key = e.reshape(-1, 2)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    wall = (cnt[inv] == 1).reshape(-1, 3)
    assert np.median(lens[wall]) >= 0.75, np.median(lens[wall])
    assert q[wall.any(axis=1)].mean() >= 0.88, q[wall.any(axis=1)].mean()


def _disk(n: int, r: float, c: float) -> np.ndarray:
    ii, jj = np.mgrid[0:n, 0:n]
    return (ii - c) ** 2 + (jj - c) ** 2 <= r * r


def test_shape_vertices_are_the_vertices_on_polygons_and_thin_parts():
    from anigeo.meshing.boundary import shape_vertices

    poly = Domain.from_polygons([[(2, 2), (2, 30), (30, 30)]], (33, 33)).curves[0]
    assert shape_vertices(poly) is poly.points
    stair = Domain.from_mask(np.kron(_disk(40, 15, 19.5), np.ones((2, 2), bool))).curves[0]
    # where the chord floor is CHORD_FLOOR_MIN (thin parts) the chords follow the raster
    np.testing.assert_array_equal(shape_vertices(stair, CHORD_FLOOR_MIN), stair.points)
    moved = np.hypot(*(shape_vertices(stair) - stair.points).T)
    assert 0.0 < moved.max() < 1.0, moved.max()


def test_shape_of_a_two_pixel_staircase_is_nearer_the_circle_it_digitises():
    # A disk of radius 30 digitised, then each pixel doubled: a circle of
    # radius 60 (centre 69.5) behind a staircase two pixels high.
    from anigeo.meshing.boundary import SHAPE_BAND, shape_vertices

    c = Domain.from_mask(np.kron(_disk(70, 30, 34.5), np.ones((2, 2), bool))).curves[0]
    raw = np.abs(np.hypot(*(c.points - 69.5).T) - 60.0)
    shape = np.abs(np.hypot(*(shape_vertices(c) - 69.5).T) - 60.0)
    assert raw.max() > 1.0, raw.max()
    assert shape.max() < raw.max() - 0.15, (shape.max(), raw.max())
    assert np.mean(shape) < np.mean(raw), (np.mean(shape), np.mean(raw))
    # no vertex within the band of the smoothed curve moves: the one-pixel
    # staircase of the same disk keeps most of its vertices
    one = Domain.from_mask(_disk(70, 30, 34.5)).curves[0]
    kept = (shape_vertices(one) == one.points).all(axis=1).mean()
    assert kept > 0.9 and SHAPE_BAND > 0, kept


@pytest.mark.parametrize("seed", [0, 1])
def test_fit_chords_hold_the_shape_within_the_bound(seed):
    # _fit_chords with the shape: every shape sample lies within the bound of
    # the chord between its sub-curve's seeds (on the contour), recomputed here.
    from anigeo.meshing.boundary import _Curve, _fit_chords, shape_vertices

    mask = np.kron(_blobs(seed), np.ones((2, 2), bool))
    for c in Domain.from_mask(mask).curves:
        cv = _Curve(c, 0, 0, 0.5)
        s, p = cv.fit_samples()
        q = shape_vertices(c)
        ref = np.stack([np.interp(s, c.vertex_params, q[:, d], period=c.length) for d in (0, 1)], 1)
        seeds = _fit_chords(s, p, c.length, np.arange(0, c.length, 9.0), 1.0, None, ref)
        ends = np.stack([np.interp(seeds, s, p[:, d], period=c.length) for d in (0, 1)], 1)
        sub = (np.searchsorted(seeds, s, side="right") - 1) % len(seeds)
        a, b = ends[sub], ends[(sub + 1) % len(seeds)]
        u = b - a
        t = np.clip(((ref - a) * u).sum(1) / np.maximum((u * u).sum(1), 1e-300), 0, 1)
        dev = np.hypot(*(ref - a - t[:, None] * u).T)
        assert dev.max() <= 1.0 + 1e-9, dev.max()
        # and fewer seeds than the staircase itself asks for
        raw = _fit_chords(s, p, c.length, np.arange(0, c.length, 9.0), 1.0)
        assert len(seeds) <= len(raw)


def test_two_pixel_staircase_keeps_fewer_boundary_edges(monkeypatch):
    # Raster independence: the 2x disk (r = 60 behind 2 px steps) at a uniform
    # 8 px gets nearer the 49 boundary edges of the same disk digitised at
    # r = 60 than the raw staircase's chords give (92 with the test off).
    import anigeo.meshing.boundary as bnd

    mask = np.kron(_disk(70, 30, 34.5), np.ones((2, 2), bool))

    def wall_edges():
        m = mesh(Metric.constant(np.eye(2) / 64, mask.shape), Domain.from_mask(mask), size="unit")
        T = m.triangles
        e = np.sort(np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]]), axis=1)
        return int((np.unique(e, axis=0, return_counts=True)[1] == 1).sum())

    shape = wall_edges()
    monkeypatch.setattr(bnd, "SHAPE_BAND", np.inf)
    raw = wall_edges()
    assert shape <= 0.9 * raw, (shape, raw)
