"""The boundary fit of mask meshes (meshing/pixelfit.py): area balanced, within the band."""

import numpy as np
import pytest
from mesh_validity import point_polyline_distance

from anigeo import Domain, Metric, mesh
from anigeo.meshing.pixelfit import FIT_ANGLE_DROP, FIT_ANGLE_KEEP, FIT_BAND, _offsets
from anigeo.meshing.quality import _metric_sampler, _tri_measures


def _coverage(m, shape):
    """Pixels whose centre lies in some triangle of the mesh (as benchmarks/meshing_real.py)."""
    from skimage.draw import polygon

    cov = np.zeros(shape, dtype=bool)
    for t in m.triangles:
        rr, cc = polygon(m.points[t, 0], m.points[t, 1], shape=shape)
        cov[rr, cc] = True
    return cov


def _iou(cov, mask):
    return (cov & mask).sum() / (cov | mask).sum()


@pytest.fixture(scope="module")
def disks():
    """Disks of 30 and 25 px (the coins' sizes) at 8 px elements: fitted and not."""
    n = 141
    ii, jj = np.mgrid[0:n, 0:n]
    mask = ((ii - 38) ** 2 + (jj - 38) ** 2 <= 30**2) | ((ii - 108) ** 2 + (jj - 106) ** 2 <= 25**2)
    dom = Domain.from_mask(mask)
    metric = Metric.constant(np.eye(2) / 64, mask.shape)
    fit = mesh(metric, dom, size="unit")
    raw = mesh(metric, dom, size="unit", fit_pixels=False)
    return mask, dom, metric, fit, raw


def test_the_fit_recovers_the_area_the_chords_cut_off(disks):
    mask, _, _, fit, raw = disks
    fit.check()
    i_fit, i_raw = _iou(_coverage(fit, mask.shape), mask), _iou(_coverage(raw, mask.shape), mask)
    # Inscribed 8 px chords lose about 1.5 % of the disks' area, all of it on
    # one side; the fitted chords balance it (50 px² -> 3 px² when measured)
    # and misclassify half as many pixel centres (IoU 0.987 -> 0.993).
    assert abs(fit.area() - mask.sum()) < 0.2 * abs(raw.area() - mask.sum())
    assert raw.area() < mask.sum()
    assert i_fit > i_raw + 0.004 and i_fit > 0.99
    assert fit.stats.boundary_fitted > 0 and raw.stats.boundary_fitted is None


def test_only_boundary_points_move_and_only_within_the_band(disks):
    _, dom, _, fit, raw = disks
    assert np.array_equal(fit.triangles, raw.triangles)
    inner = ~fit.on_boundary
    assert np.array_equal(fit.points[inner], raw.points[inner])
    for k, loop in enumerate(fit.boundary_loops):
        d = point_polyline_distance(fit.points[loop], dom.curves[k].points)
        assert d.max() <= FIT_BAND + 1e-9
    moved = np.hypot(*(fit.points - raw.points).T)
    assert (moved > 1e-9).sum() == fit.stats.boundary_fitted


def test_the_fit_keeps_the_angles(disks):
    _, _, metric, fit, raw = disks
    sampler = _metric_sampler(metric, 1.0)
    a_fit = _tri_measures(fit.points, fit.triangles, sampler)[1].min(axis=1)
    a_raw = _tri_measures(raw.points, raw.triangles, sampler)[1].min(axis=1)
    lowered = a_fit < a_raw - FIT_ANGLE_DROP - 1e-9
    assert (a_fit[lowered] >= FIT_ANGLE_KEEP).all()


def test_polygon_domains_are_not_fitted():
    d = Domain.from_polygons([[(0, 0), (0, 30), (30, 30), (30, 0)]], (31, 31))
    metric = Metric.constant(np.eye(2) / 25, d.shape)
    a = mesh(metric, d, size="unit")
    b = mesh(metric, d, size="unit", fit_pixels=False)
    assert np.array_equal(a.points, b.points)
    assert a.stats.boundary_fitted is None


def test_the_grid_border_holds_the_points():
    mask = np.ones((40, 50), bool)
    mask[15:25, 20:30] = False
    m = mesh(Metric.constant(np.eye(2) / 36, mask.shape), Domain.from_mask(mask), size="unit")
    m.check()
    assert m.points.min() >= -0.5 - 1e-12
    assert (m.points.max(axis=0) <= np.array(mask.shape) - 0.5 + 1e-12).all()


def test_offset_of_a_chord_is_its_mean_distance_from_the_arc():
    # The contour of a disk of radius 60 (oriented with the disk on its left):
    # a chord over 16 px of arc has sagitta 16² / (8 r); the arc lies on the
    # chord's right, outside, and its mean offset is 2/3 of the sagitta (up to
    # the staircase, whose steps average out over the chord).
    n, r = 141, 60.0
    ii, jj = np.mgrid[0:n, 0:n]
    (cv,) = Domain.from_mask((ii - 70) ** 2 + (jj - 70) ** 2 <= r**2).curves
    sag = 16.0**2 / (8 * r)
    got = []
    for s0 in np.linspace(0, cv.length, 24, endpoint=False):
        a, b = cv.at(s0), cv.at(s0 + 16.0)
        got.append(_offsets(cv, s0, s0 + 16.0, a, b))
        # the rest of the contour, convex too, also lies on its chord's right
        assert _offsets(cv, s0 + 16.0, s0 + cv.length, b, a) > 10
    assert np.mean(got) == pytest.approx(2 / 3 * sag, abs=0.05)
    assert min(got) > 0


def test_fit_pixels_must_be_a_bool():
    mask = np.ones((20, 20), bool)
    with pytest.raises(TypeError, match="fit_pixels"):
        mesh(Metric.constant(np.eye(2) / 25, mask.shape), mask, size="unit", fit_pixels="yes")
