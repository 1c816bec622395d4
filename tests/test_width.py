"""The width bound of meshing metrics (docs/design.md, "Width bound").

A metric whose edges are wider than the domain is scaled up there, keeping its
directions; a mesh of a thin mask at a uniform size wider than its strokes then
resolves the strokes with well-shaped triangles.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from anigeo import Metric, medial_axis_metric, mesh, mesh_quality, width_bounded_metric
from anigeo.metric._medial_kernels import bound_width
from anigeo.metric.width import WIDTH_ASPECT, WIDTH_TOL


def _strip(width, n0=40, n1=120, tilt=0.0):
    i, j = np.mgrid[0:n0, 0:n1] + 0.5
    return np.abs(i - n0 / 2 - tilt * (j - n1 / 2)) < width / 2


@settings(max_examples=60, deadline=None)
@given(
    st.floats(0.0, np.pi),
    st.floats(0.01, 4.0),
    st.floats(1.0, 30.0),
    st.floats(0.5, 20.0),
    st.floats(0.3, 3.0),
)
def test_bound_width_against_the_eigendecomposition(theta, lam, ratio, hb, size):
    e = np.array([np.cos(theta), np.sin(theta)])
    p = np.array([-e[1], e[0]])
    H = lam * ratio * np.outer(e, e) + lam * np.outer(p, p)
    comp = [np.full((1, 1), v) for v in (H[0, 0], H[0, 1], H[1, 1])]
    out = [np.empty((1, 1)) for _ in range(3)]
    inside = np.ones((1, 1), bool)
    args = (np.full((1, 1), hb), 1, WIDTH_ASPECT, WIDTH_TOL, inside, size, True)
    n = bound_width(*comp, *args, *out)
    G = np.array([[out[0][0, 0], out[1][0, 0]], [out[1][0, 0], out[2][0, 0]]])
    need = size**2 / hb**2  # the eigenvalue of an edge of hb
    t2 = (1 + WIDTH_TOL) ** 2
    if lam * ratio * t2 < need:  # coarser than the domain: isotropic, edge hb
        assert n == 1
        np.testing.assert_allclose(G, need * np.eye(2), rtol=1e-12)
    elif lam * t2 < need / WIDTH_ASPECT**2:  # long edge capped at WIDTH_ASPECT hb
        assert n == 1
        np.testing.assert_allclose(G @ e, lam * ratio * e, rtol=1e-9, atol=1e-12 * need)
        np.testing.assert_allclose(p @ G @ p, need / WIDTH_ASPECT**2, rtol=1e-9)
    else:
        assert n == 0
        np.testing.assert_array_equal(G, H)


def test_uniform_size_on_a_thin_strip_resolves_it():
    mask = _strip(5.0, tilt=0.1)
    H = Metric.constant(np.eye(2) / 8.0**2, mask.shape)
    plain = mesh(H, mask, size="unit", min_across=None)
    with pytest.warns(RuntimeWarning, match="wider than the domain"):
        bounded = mesh(H, mask, size="unit")
    assert plain.stats.width_bounded is None
    assert bounded.stats.width_bounded > 0.95
    P, T = bounded.points, bounded.triangles
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]).sum()
    assert abs(area / mask.sum() - 1) < 0.03
    # Four edges across the width: 2ρ / 4 with ρ = 3 (the centre pixel's distance to
    # the outside, as the medial metric's radii), rounded up by the ladder (√2);
    # and edges wider than the strip are gone.
    Hb = width_bounded_metric(H, mask)
    h = 1 / np.sqrt(Hb.h00[mask])
    assert 1.5 - 1e-9 <= h.min() and h.max() <= 1.5 * np.sqrt(2) + 1e-9
    e = np.concatenate([P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 1]], P[T[:, 0]] - P[T[:, 2]]])
    assert np.hypot(*e.T).max() < 4.0  # the strip is 5 px wide, the metric asked for 8
    q = mesh_quality(bounded, Hb)
    assert q.q_mean > 0.9 and q.angle_min > 25.0

    # Without the bound every triangle spans the strip (no interior point);
    # with it, several rows of triangles do.
    def interior_share(m):
        return 1 - len(np.unique(np.concatenate(m.boundary_loops))) / m.n_points

    assert interior_share(plain) == 0.0 and interior_share(bounded) > 0.3


def test_metrics_that_fit_are_left_alone():
    i, j = np.mgrid[0:80, 0:80]
    disk = np.hypot(i - 39.5, j - 39.5) < 35
    H = Metric.constant(np.diag([1 / 4.0**2, 1 / 7.0**2]), disk.shape)
    assert width_bounded_metric(H, disk) is H
    assert mesh(H, disk, size="unit").stats.width_bounded == 0.0
    # A medial metric of the same mask: its edges across the axis are 2R / 4 already,
    # with R its own half-width (scale axis, smoothed), at most the part radius; only
    # its long edges change, where its aspect exceeds 3 (graded across, not along).
    y, x = (np.mgrid[0:90, 0:150] + 0.5) / 90
    slot = ((x - 0.8) / 0.7) ** 2 + ((y - 0.5) / 0.4) ** 2 < 1
    slot &= ~((np.abs(y - 0.5) < 0.05) & (x > 0.5))
    assert_only_long_edges_capped(medial_axis_metric(slot), slot)


def assert_only_long_edges_capped(M, mask):
    B = width_bounded_metric(M, mask)
    (l1, l2, _), (b1, b2, _) = M.eigen(), B.eigen()
    big, small = np.maximum(l1, l2), np.minimum(l1, l2)
    np.testing.assert_allclose(np.maximum(b1, b2)[mask], big[mask], rtol=1e-9)
    changed = np.minimum(b1, b2) > small * (1 + 1e-9)
    assert (big[changed & mask] > WIDTH_ASPECT**2 * small[changed & mask]).all()
    np.testing.assert_allclose(
        np.minimum(b1, b2)[changed & mask], big[changed & mask] / WIDTH_ASPECT**2, rtol=0.05
    )


def test_part_radius_of_a_strip_a_disk_and_a_square():
    from anigeo.metric.width import _part_radius

    i, j = np.mgrid[0:120, 0:120] + 0.5
    for mask, want in [
        (np.abs(i - 60) < 6, 6.0),  # strip 12 px wide: about 6 everywhere
        (np.hypot(i - 60, j - 60) < 40, 40.0),  # disk: its radius, walls included
        ((np.abs(i - 60) < 40) & (np.abs(j - 60) < 40), 40.0),  # square: corners too
    ]:
        rho = _part_radius(mask, 1, 1e9)[mask]
        # the ladder (ratio √2) rounds up; the walls lie half a pixel inside
        assert want / 1.2 <= rho.min() and rho.max() <= want * 1.5, (want, rho.min(), rho.max())


def test_the_bound_is_in_physical_units():
    mask = _strip(4.0)
    H = Metric.constant(np.eye(2) / 6.0**2, mask.shape)
    px = width_bounded_metric(H, mask)
    sp = 0.25
    phys = width_bounded_metric(
        Metric.constant(np.eye(2) / (6.0 * sp) ** 2, mask.shape), mask, spacing=sp
    )
    np.testing.assert_allclose(phys.h00 * sp**2, px.h00, rtol=1e-12)
    # size S: edges of S unit lengths, so the metric is scaled by S² less
    half = width_bounded_metric(H, mask, size=2.0)
    np.testing.assert_allclose(half.h00[mask], 4 * px.h00[mask], rtol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [({"across": 0}, "across"), ({"size": -1.0}, "size"), ({"spacing": 0.0}, "spacing")],
)
def test_bad_arguments_are_named(kwargs, word):
    mask = _strip(4.0)
    H = Metric.constant(np.eye(2), mask.shape)
    with pytest.raises(ValueError, match=word):
        width_bounded_metric(H, mask, **kwargs)


def test_bad_inputs_of_the_public_function_and_of_mesh():
    mask = _strip(4.0)
    H = Metric.constant(np.eye(2), mask.shape)
    with pytest.raises(TypeError, match="metric"):
        width_bounded_metric(np.eye(2), mask)
    with pytest.raises(ValueError, match="shape"):
        width_bounded_metric(H, mask[:, :50])
    with pytest.raises(ValueError, match="min_across"):
        mesh(H, mask, size="unit", min_across=0.0)


def test_mesh_warns_when_the_bound_multiplies_the_count():
    mask = _strip(5.0, tilt=0.1)
    H = Metric.constant(np.eye(2) / 8.0**2, mask.shape)
    with pytest.warns(RuntimeWarning, match=r"wider than the domain .* asks for \d+\.\dx"):
        mesh(H, mask, size="unit")
    # a size the strip holds: no warning
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mesh(Metric.constant(np.eye(2), mask.shape), mask, size="unit")


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("r_stop", [3.0, 11.0, 40.0, 120.0])
def test_the_last_rung_shortcut_agrees_with_the_ladder(seed, r_stop):
    # _all_at_top says the whole ladder would end at r_stop everywhere; when it
    # does, the ladder must say so, and when every pixel ends there it must too.
    from scipy import ndimage

    from anigeo.metric.width import _all_at_top, _part_radius

    rng = np.random.default_rng(seed)
    f = ndimage.gaussian_filter(rng.random((160, 200)), 6.0 + 4 * seed)
    m = np.zeros(f.shape, dtype=bool)
    m[4:-4, 4:-4] = (f > np.percentile(f, 40))[4:-4, 4:-4]
    for mask in (m, np.pad(np.ones((150, 150), dtype=bool), 5)):
        rho = _part_radius(mask, 1, r_stop)
        assert _all_at_top(mask, 1, r_stop) == bool((rho[mask] == r_stop).all())


def test_a_wide_domain_under_a_coarse_metric_is_returned_as_it_is():
    mask = np.pad(np.ones((300, 300), dtype=bool), 2)
    metric = Metric.constant(np.eye(2) / 30.0**2, mask.shape)
    assert width_bounded_metric(metric, mask) is metric


def test_a_one_pixel_hole_grades_the_sizes_around_it():
    # A hole of one pixel is a loop of three points: the bound there is a third
    # of its four pixel edges, and grows away from it at the gradation's
    # 0.3 per pixel (chamfer paths, at most 8.24% longer than Euclidean ones).
    from anigeo.meshing.api import mesh_with_metric

    i, j = np.mgrid[0:90, 0:90]
    disk = np.hypot(i - 44.5, j - 44.5) < 38
    holed = disk.copy()
    holed[45, 45] = False
    H = Metric.constant(np.eye(2) / 8.0**2, disk.shape)
    assert width_bounded_metric(H, disk) is H
    B = width_bounded_metric(H, holed)
    np.testing.assert_array_equal(B.h01, 0.0)
    np.testing.assert_array_equal(B.h00, B.h11)
    h = 1 / np.sqrt(B.h00)
    d = np.hypot(i - 45, j - 45)
    wall = holed & (d < 1.5)
    np.testing.assert_allclose(h[wall], 4 / 3)
    graded = 4 / 3 + 0.3 * 1.0824 * np.maximum(d[holed] - 1.0, 0.0)
    assert (h[holed] <= (1 + WIDTH_TOL) * graded).all()  # edges within 2% are left alone
    assert (h[holed & (d > 25)] == 8.0).all() and h[holed].min() == 4 / 3
    # Meshed: well-shaped triangles around the hole (as given, a 1 px loop inside
    # 8 px triangles: mean Q 0.903, smallest angle 21.4 degrees; now 0.942, 34.4).
    m, Mb = mesh_with_metric(H, holed, size="unit")
    q = mesh_quality(m, Mb)
    assert q.q_mean > 0.93 and q.angle_min > 30.0


def test_small_holes_cap_their_walls_at_a_third_of_their_perimeter():
    # Holes of one, two and four pixels (4, 6 and 8 pixel edges) get 4/3, 2 and
    # 8/3 px on their 8-neighbours; a hole whose cap is no less than the largest
    # bound, the outside around the square and a mask without holes get none.
    from anigeo.metric.width import _hole_cap

    sq = np.zeros((60, 90), bool)
    sq[5:55, 5:85] = True
    holed = sq.copy()
    holed[20, 20] = False
    holed[20, 40:42] = False
    holed[20:22, 60:62] = False
    holed[40:50, 40:50] = False  # 40 edges: a cap of 13.3 px, not under 8
    cap = _hole_cap(holed, 1, 8.0)
    rings = np.zeros(sq.shape, bool)
    for box, want in [
        ((20, 20), 4 / 3),
        ((20, slice(40, 42)), 2.0),
        ((slice(20, 22), slice(60, 62)), 8 / 3),
    ]:
        hole = np.zeros(sq.shape, bool)
        hole[box] = True
        ring = ndimage.binary_dilation(hole, np.ones((3, 3), bool)) & holed
        np.testing.assert_array_equal(cap[ring], want)
        rings |= ring
    assert np.isinf(cap[~rings]).all()
    # A mask on 2 x 2 blocks: caps in pixels of the full grid.
    np.testing.assert_array_equal(_hole_cap(holed, 2, 8.0)[20, 19:22], [8 / 3, np.inf, 8 / 3])
    assert _hole_cap(sq, 1, 8.0) is None and _hole_cap(holed, 1, 0.9) is None
