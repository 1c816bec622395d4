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
