"""Raster independence of the shape metrics (issue 11, item 1).

The same physical shape at two resolutions (``spacing`` scaled) must ask for
about the same mesh: ideal counts ``∫ sqrt(det H) dA / (√3/4)`` close, no
spur of the rasterised boundary setting the local size. The family-wide
figures are in benchmarks/medial_resolution.py and docs/design.md.
"""

import naive
import numpy as np
import pytest
from skimage import data

from anigeo import boundary_distance_metric, medial_axis_metric
from anigeo.metric.shape import _scale_axis_balls


def _ideal(H, mask, spacing):
    det = np.maximum(H.h00 * H.h11 - H.h01**2, 0.0)
    return float(np.sqrt(det)[mask].sum() * spacing**2 / (np.sqrt(3) / 4))


def _ellipse_with_slot(n):
    y, x = (np.mgrid[0:n, 0:n] + 0.5) / n
    m = ((x - 0.5) / 0.42) ** 2 + ((y - 0.5) / 0.25) ** 2 < 1
    return m & ~((np.abs(y - 0.5) < 0.04) & (x > 0.3))


def _band(n, half_width, angle=25.0):
    """A band at ``angle`` degrees; also the coordinate ``u`` along it."""
    i, j = np.mgrid[0:n, 0 : 2 * n] + 0.5
    c, s = np.cos(np.deg2rad(angle)), np.sin(np.deg2rad(angle))
    u = (j - n) * c + (i - n / 2) * s
    v = -(j - n) * s + (i - n / 2) * c
    return (np.abs(v) < half_width) & (np.abs(u) < 0.8 * n), u


def test_same_shape_at_two_resolutions_asks_for_the_same_mesh():
    counts, bd = [], []
    for n in (60, 180):
        mask, h = _ellipse_with_slot(n), 6.0 / n  # the same 6 x 6 shape
        # a floor of one pixel: a spur would show instead of hiding behind it
        counts.append(_ideal(medial_axis_metric(mask, spacing=h, min_size=h), mask, h))
        H = boundary_distance_metric(mask, h_min=0.1, h_max=1.0, growth=0.2, spacing=h)
        bd.append(_ideal(H, mask, h))
    assert max(counts) / min(counts) < 1.3, counts
    assert max(bd) / min(bd) < 1.1, bd


def test_staircase_spurs_do_not_set_the_half_width():
    # A band of half-width 12.3 px upscaled 3x by repetition: a staircase of
    # 3-pixel steps, each of which grows a spur on the plain medial axis.
    coarse, u = _band(40, 4.1)
    rep = np.ones((3, 3), bool)
    mask, u = np.kron(coarse, rep), np.kron(u, np.ones((3, 3))) * 3
    R0 = 12.3
    middle = np.abs(u) < 0.8 * 120 - 40  # away from the band's ends

    def small_balls_kept(scale):
        (si, sj), rr, src = _scale_axis_balls(mask, scale)
        kept = src[si, sj] == np.arange(si.size)
        return int((kept & middle[si, sj] & (rr < 0.5 * R0)).sum()), rr[src[mask & middle]]

    n_plain, _ = small_balls_kept(1.0)
    n_scale, R = small_balls_kept(1.35)
    assert n_plain > 50  # the spurs are there on the medial axis ...
    assert n_scale == 0  # ... and none of their balls survives on the scale axis
    assert R.min() > 0.8 * R0  # every pixel of the band takes the band's half-width


@pytest.mark.parametrize("case", ["horse", "noisy ellipse"])
def test_medial_metric_is_spd_and_finite_on_the_domain(case):
    if case == "horse":
        mask = data.horse() == 0
    else:
        rng = np.random.default_rng(1)
        mask = _ellipse_with_slot(120) ^ (rng.random((120, 120)) < 0.02)
    H = medial_axis_metric(mask, spacing=0.5)
    lam1, lam2, _ = H.eigen()
    assert np.isfinite(H.h00).all() and np.isfinite(H.h01).all() and np.isfinite(H.h11).all()
    assert (np.minimum(lam1, lam2)[mask] > 0).all()


def test_scale_axis_one_is_the_plain_medial_axis_and_below_one_an_error():
    mask = np.zeros((31, 60), bool)
    mask[10:21, 2:58] = True
    H = medial_axis_metric(mask, scale_axis=1.0)
    assert np.isfinite(H.h00).all()
    with pytest.raises(ValueError, match="scale_axis"):
        medial_axis_metric(mask, scale_axis=0.9)


def _steps(h, inside):
    """Largest ``|h(x) - h(y)| / |x - y|`` over 8-neighbour pairs of inside pixels."""
    worst = 0.0
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = (slice(0, h.shape[0] - di), slice(max(0, -dj), h.shape[1] - max(0, dj)))
        b = (slice(di, None), slice(max(0, dj), h.shape[1] + min(0, dj) or None))
        both = inside[a] & inside[b]
        worst = max(worst, float(np.abs(h[a] - h[b])[both].max()) / np.hypot(di, dj))
    return worst


def _lengths(H):
    lam1, lam2, _ = H.eigen()
    return 1 / np.sqrt(np.maximum(lam1, lam2)), 1 / np.sqrt(np.minimum(lam1, lam2))


@pytest.mark.parametrize("seed", range(4))
def test_grade_sizes_equals_plain_relaxation(seed):
    """The sweeps + FIFO kernel reaches the relaxation's fixed point bit for bit,
    on masks whose paths wind around walls (several passes of sweeps needed)."""
    from anigeo.metric._medial_kernels import grade_sizes

    rng = np.random.default_rng(seed)
    inside = rng.random((40, 37)) > 0.35
    inside[5:35:6, 2:] = False  # a comb: shortest paths zigzag through the gaps
    inside[8:35:12, :-2] = True
    h = rng.uniform(1, 30, inside.shape)
    got = h.copy()
    grade_sizes(got, inside, 0.3)
    np.testing.assert_array_equal(got, naive.graded_sizes(h, inside, 0.3))


def test_grade_sizes_fixed_point_when_its_queue_grows():
    """On a grid whose FIFO outgrows its first buffer (4096 entries) the result is
    still the closure: below ``h``, no inside neighbour lowers it, and each value
    is ``h`` or exactly a neighbour's value plus its step (so the chain of tight
    neighbours ends at a source, which makes the fixed point unique)."""
    from anigeo.metric._medial_kernels import grade_sizes

    rng = np.random.default_rng(7)
    inside = rng.random((200, 190)) > 0.3
    inside[5:195:6, 2:] = False
    inside[8:195:12, :-2] = True
    h = rng.uniform(1, 30, inside.shape)
    got = h.copy()
    assert grade_sizes(got, inside, 0.3) > 4096
    assert (got <= h).all()
    tight = (got == h) | ~inside
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if (di, dj) == (0, 0):
                continue
            step = 0.3 * (1.4142135623730951 if di and dj else 1.0)
            src = np.full(h.shape, np.inf)  # value of the neighbour at (i + di, j + dj)
            ok = np.zeros(h.shape, bool)
            a = (
                slice(max(0, -di), h.shape[0] - max(0, di)),
                slice(max(0, -dj), h.shape[1] - max(0, dj)),
            )
            b = (
                slice(max(0, di), h.shape[0] + min(0, di)),
                slice(max(0, dj), h.shape[1] + min(0, dj)),
            )
            src[a] = got[b]
            ok[a] = inside[b]
            cand = np.where(ok, src + step, np.inf)
            assert not (inside & (cand < got)).any()
            tight |= inside & (cand == got)
    assert tight.all()


@pytest.mark.parametrize("beta", [1.2, 1.5])
def test_gradation_bounds_the_growth_of_both_unit_lengths(beta):
    mask = _ellipse_with_slot(120)
    across, along = _lengths(medial_axis_metric(mask, gradation=beta))
    # the chamfer's diagonal step is exact, so the bound holds to rounding
    assert _steps(across, mask) <= (beta - 1) * (1 + 1e-9)
    assert _steps(along, mask) <= (beta - 1) * (1 + 1e-9)
    # without it, the unit length along the axis jumps at the slot's end and the junctions
    _, free = _lengths(medial_axis_metric(mask, gradation=None))
    assert _steps(free, mask) > 2 * (beta - 1)
    with pytest.raises(ValueError, match="gradation"):
        medial_axis_metric(mask, gradation=1.0)
    # a boundary layer (aspect 4, growth 0.2: lengths along grow at 0.8)
    H = boundary_distance_metric(mask, h_min=1, h_max=20, growth=0.2, aspect=4, gradation=beta)
    across, along = _lengths(H)
    assert _steps(along, mask) <= (beta - 1) * (1 + 1e-9)
    _, free = _lengths(boundary_distance_metric(mask, h_min=1, h_max=20, growth=0.2, aspect=4))
    assert _steps(free, mask) > 0.7


def test_sagitta_caps_the_unit_length_along_a_curved_wall():
    from scipy import ndimage

    n, r = 161, 70.0
    ii, jj = np.mgrid[0:n, 0:n]
    disk = (ii - 80.0) ** 2 + (jj - 80.0) ** 2 <= r**2
    wall = disk & ~ndimage.binary_erosion(disk)
    for sag in (0.05, 0.2):
        across, along = _lengths(medial_axis_metric(disk, sagitta=sag, gradation=None))
        # a unit edge along the wall strays from the circle by L² / 8r <= sag x h_across
        stray = along[wall] ** 2 / (8 * r) / (sag * across[wall])
        assert np.percentile(stray, 95) <= 1.15, np.percentile(stray, 95)
    _, free = _lengths(medial_axis_metric(disk, sagitta=None, gradation=None))
    assert np.median(free[wall] ** 2 / (8 * r) / (0.05 * across[wall])) > 2


@pytest.mark.slow  # a minute on a busy machine; benchmarks/medial_resolution.py (auto column)
def test_medial_meshes_of_one_shape_at_two_rasters_have_about_the_same_count():
    # Plain mesh(size="unit") of the horse and of the horse upscaled 3x (the
    # default chord bound follows the size across the wall, not the raster):
    # 734 against 1,397 triangles with the former 1 px bound. The fast case of
    # the chord bound is tests/test_mesh_opt.py's disk at 1x and 3x.
    import warnings

    from skimage import transform

    from anigeo import mesh

    counts = []
    for k in (1, 3):
        m = (~data.horse()).astype(float)
        if k > 1:
            m = transform.resize(m, (m.shape[0] * k, m.shape[1] * k), order=1) >= 0.5
        mask = np.pad(m >= 0.5, 4)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            counts.append(mesh(medial_axis_metric(mask), mask, size="unit").n_triangles)
    assert max(counts) / min(counts) < 1.5, counts


# --------------------------------------------------------------------------- coarse path
# Large masks are computed on a block-averaged grid (docs/design.md, "Medial-axis
# and boundary-distance metrics"): the horse at 3x (1000 x 1216 pixels) takes
# that path; the reference is the full-resolution path (COARSE_MIN_PIXELS raised).


def _horse3x():
    from skimage import transform

    m = (~data.horse()).astype(float)
    return np.pad(transform.resize(m, (m.shape[0] * 3, m.shape[1] * 3), order=1) >= 0.5, 8)


@pytest.fixture(scope="module")
def horse_full_and_coarse():
    from anigeo.metric import shape

    mask = _horse3x()
    f, _, crops = shape._coarse_plan(mask, 4.0, None)
    coarse = [medial_axis_metric(mask) for _ in range(2)]
    old = shape.COARSE_MIN_PIXELS
    shape.COARSE_MIN_PIXELS = mask.size + 1
    try:
        full = medial_axis_metric(mask)
    finally:
        shape.COARSE_MIN_PIXELS = old
    return mask, f, len(crops), full, coarse


def test_coarse_path_matches_the_full_resolution_metric(horse_full_and_coarse):
    from scipy import ndimage

    mask, f, n_crops, full, (coarse, _) = horse_full_and_coarse
    assert f == 2 and n_crops > 0  # the coarse path, with the hooves and ears in crops
    # the ideal counts agree (1,503 against 1,518 when written) ...
    assert abs(_ideal(coarse, mask, 1.0) / _ideal(full, mask, 1.0) - 1) < 0.04
    # ... and so do the unit lengths away from the walls: h_across within 2% at
    # the median and 6% at the 90th percentile; h_along follows the axis
    # tensor's anisotropy, pooled over 2 coarse pixels, hence the wider band
    a_full, l_full = _lengths(full)
    a_coarse, l_coarse = _lengths(coarse)
    away = ndimage.binary_erosion(mask, iterations=2 * f)
    err_a = np.abs(a_coarse / a_full - 1)[away]
    err_l = np.abs(l_coarse / l_full - 1)[away]
    assert np.median(err_a) < 0.02 and np.percentile(err_a, 90) < 0.06
    assert np.median(err_l) < 0.05 and np.percentile(err_l, 90) < 0.15


def test_coarse_path_is_deterministic_graded_floored_and_spd(horse_full_and_coarse):
    mask, _, _, _, (H, again) = horse_full_and_coarse
    for a, b in zip(H.components().T, again.components().T, strict=True):
        np.testing.assert_array_equal(a, b)
    across, along = _lengths(H)
    # graded again on the full grid: the bound holds exactly there
    assert _steps(across, mask) <= 0.3 * (1 + 1e-9)
    assert _steps(along, mask) <= 0.3 * (1 + 1e-9)
    assert across[mask].min() >= 1.0 * (1 - 1e-9)  # min_size stays a floor
    lam1, lam2, _ = H.eigen()
    assert np.isfinite(H.h00).all() and (np.minimum(lam1, lam2) > 0).all()  # SPD off the mask too


def test_thin_masks_keep_the_full_resolution():
    from anigeo.metric.shape import COARSE_MIN_PIXELS, _coarse_plan

    n = 1100
    assert n * n >= COARSE_MIN_PIXELS
    i, j = np.mgrid[0:n, 0:n]
    vessels = (np.abs((i + 0.3 * j) % 90 - 45) < 3) | (np.abs(j % 120 - 60) < 4)
    assert _coarse_plan(vessels, 4.0, None)[0] == 1
    thick = np.hypot(i - n / 2, j - n / 2) < 0.45 * n
    assert _coarse_plan(thick, 4.0, None)[0] > 1
    # a constant size finer than 3 coarse pixels also keeps the full grid
    assert _coarse_plan(thick, 4.0, 2.0)[0] == 1


def test_width_bound_caps_only_long_edges_of_the_coarse_path_metric(horse_full_and_coarse):
    from test_width import assert_only_long_edges_capped

    mask = horse_full_and_coarse[0]
    assert_only_long_edges_capped(medial_axis_metric(mask), mask)  # the coarse path
