"""Riemannian fast marching: accuracy, labels, local updates, undo, invariants, errors."""

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from scipy import ndimage

from anigeo import Metric, fast_marching
from anigeo.plot import boundaries


def rot(t):
    return np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])


def constant_H(kappa, angle=np.pi / 6):
    return rot(angle) @ np.diag([1.0, kappa**2]) @ rot(angle).T


def exact_distance(H, shape, seed):
    ii, jj = np.mgrid[0 : shape[0], 0 : shape[1]]
    d = np.stack([ii - seed[0], jj - seed[1]], -1).astype(float)
    return np.sqrt(np.einsum("...i,ij,...j->...", d, H, d))


def centre_errors(kappa, n):
    H = constant_H(kappa)
    c = (n - 1) / 2
    U = fast_marching(Metric.constant(H, (n, n)), [c, c]).distance
    ex = exact_distance(H, (n, n), (c, c))
    err = np.abs(U - ex)
    return err.max() / ex.max(), err.mean() / ex.mean()


# --------------------------------------------------------------------------- accuracy
@pytest.mark.parametrize("kappa", [1, 4, 10, 50])
def test_constant_metric_accuracy_513(kappa):
    """Relative max error = max|U - d| / max d, relative mean = mean|U - d| / mean d."""
    rel_max, rel_mean = centre_errors(kappa, 513)
    assert rel_max <= 0.01
    assert rel_mean <= 0.003


@pytest.mark.parametrize("kappa", [1, 4, 10, 50])
def test_first_order_convergence(kappa):
    means = [centre_errors(kappa, n)[1] for n in (257, 513, 1025)]
    assert means[0] / means[1] >= 1.6
    assert means[1] / means[2] >= 1.6


def test_seed_between_pixel_centres():
    H = constant_H(4)
    s = (40.5, 31.25)
    p = fast_marching(Metric.constant(H, (80, 80)), [s])
    ex = exact_distance(H, (80, 80), s)
    near = ex < 6
    np.testing.assert_allclose(p.distance[near], ex[near], rtol=1e-12)
    assert np.abs(p.distance - ex).max() < 0.01 * ex.max()


def test_spacing_and_metric_scaling_are_exact():
    rng = np.random.default_rng(3)
    n = 40
    m = Metric.from_eigen(rng.uniform(0, np.pi, (n, n)), rng.uniform(2, 9, (n, n)), 1.0)
    seeds = rng.uniform(0, n - 1, (3, 2))
    base = fast_marching(m, seeds).distance
    scaled = fast_marching(Metric(m.components() * 4.0), seeds).distance
    np.testing.assert_allclose(scaled, 2.0 * base, rtol=1e-12)
    spaced = fast_marching(m, seeds, spacing=0.25).distance
    np.testing.assert_allclose(spaced, 0.25 * base, rtol=1e-12)


# --------------------------------------------------------------------------- labels
@pytest.mark.parametrize("kappa", [1, 4, 10, 50])
def test_labels_are_nearest_seed_away_from_bisectors(kappa):
    n = 257
    H = constant_H(kappa)
    rng = np.random.default_rng(7)
    seeds = rng.uniform(10, n - 11, (12, 2))
    p = fast_marching(Metric.constant(H, (n, n)), seeds)
    ii, jj = np.mgrid[0:n, 0:n]
    X = np.stack([ii, jj], -1).astype(float)
    d = np.stack([exact_distance(H, (n, n), s) for s in seeds], -1)
    order = np.argsort(d, -1)
    first, second = order[..., 0], order[..., 1]
    gap = np.take_along_axis(d, order[..., 1:2], -1)[..., 0] - d.min(-1)

    def grad(k):  # gradient of the metric distance to seed k at X
        v = (X - seeds[k]) @ H
        return v / np.maximum(np.einsum("...i,...i", v, X - seeds[k]) ** 0.5, 1e-12)[..., None]

    # Euclidean distance (pixels) to the bisector of the two nearest seeds
    band = gap / np.maximum(np.linalg.norm(grad(first) - grad(second), axis=-1), 1e-12)
    wrong = p.labels != first
    assert (wrong & (band > 2.0)).sum() == 0
    assert (wrong & (band > 1.5)).sum() <= 1e-4 * n * n


# --------------------------------------------------------------------------- reach
@pytest.mark.parametrize("kappa", [10, 50, 100])
@pytest.mark.parametrize("angle", [0.1, np.pi / 6, np.pi / 3, 2.0])
def test_every_pixel_reached_including_corners(kappa, angle):
    n = 101
    p = fast_marching(Metric.constant(constant_H(kappa, angle), (n, n)), [50.0, 50.0])
    assert np.isfinite(p.distance).all()
    assert (p.labels == 0).all()


def test_domain_with_hole_and_unreachable_component():
    n = 120
    ii, jj = np.mgrid[0:n, 0:n]
    dom = (ii - 60) ** 2 + (jj - 60) ** 2 > 20**2
    dom[:, 100:110] = False  # a thick wall cuts off the strip j >= 110
    th = np.pi * jj / (n - 1)
    m = Metric.from_eigen(th, 100.0, 1.0)
    p = fast_marching(m, [[10, 10], [110, 20]], domain=dom)
    reach = dom.copy()
    reach[:, 100:] = False
    assert np.isfinite(p.distance[reach]).all()
    assert np.isinf(p.distance[~reach]).all()
    assert (p.labels[~reach] == -1).all()
    assert (p.labels[reach] >= 0).all()


def test_thick_wall_blocks_long_offsets():
    """A wall wider than the longest stencil offset is never stepped over."""
    n = 100
    dom = np.ones((n, n), bool)
    dom[:, 45:60] = False
    m = Metric.constant(constant_H(50, 0.2), (n, n))
    p = fast_marching(m, [50.0, 20.0], domain=dom)
    assert 1 < np.abs(p.stencil.offsets).max() < 15
    assert np.isfinite(p.distance[:, :45]).all()
    assert np.isinf(p.distance[:, 45:]).all()
    dom[95:, 45:60] = True  # a gap at the bottom opens the far side
    p = fast_marching(m, [50.0, 20.0], domain=dom)
    assert np.isfinite(p.distance[dom]).all()


def test_thin_wall_blocks_long_offsets():
    """A one-pixel wall is never stepped over, whatever the offsets' length (issue 10)."""
    n = 60
    dom = np.ones((n, n), bool)
    dom[:50, 30] = False  # thin wall, open below row 50
    m = Metric.constant(constant_H(10, 0.3), (n, n))
    p = fast_marching(m, [20.0, 20.0], domain=dom)
    assert np.abs(p.stencil.offsets).max() > 1
    free = fast_marching(m, [20.0, 20.0])
    # Beyond the wall every path goes around its end: far longer than straight.
    assert (p.distance[:40, 31:40] > free.distance[:40, 31:40] + 5).all()
    # And never below the exact distance around the wall's end (row 49.5).
    H = constant_H(10, 0.3)
    corner = np.array([49.5, 30.0])

    def norm(v):
        return np.sqrt(np.einsum("...i,ij,...j->...", v, H, v))

    ii, jj = np.mgrid[0:40, 31:40]
    x = np.stack([ii, jj], -1).astype(float)
    around = norm(corner - np.array([20.0, 20.0])) + norm(x - corner)
    assert (p.distance[:40, 31:40] >= 0.97 * around).all()


def test_factorisation_across_a_metric_jump():
    """Issue 10, repro 1: a seed on a jump of the metric gave U = -0.535."""
    th = np.where(np.arange(12) < 6, 0.3, 2.0) * np.ones((3, 12))
    m = Metric.from_eigen(th, 100.0, 1.0)
    p = fast_marching(m, [[1, 6]])
    assert p.factoring > 0 and p.factoring_radius == 0.0
    plain = fast_marching(m, [[1, 6]], factoring=0)
    assert np.array_equal(p.distance, plain.distance)
    assert p.distance.min() == 0.0


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["jump", "random", "smooth"]))
def test_factorised_single_seed_keeps_the_lower_bound(seed, kind):
    """Default single-seed marches on non-constant metrics stay above 0.9 sqrt(λmin)|x - s|."""
    rng = np.random.default_rng(seed)
    n0, n1 = (int(v) for v in rng.integers(4, 30, 2))
    ratio = float(np.exp(rng.uniform(0.0, np.log(100.0))))
    ii, jj = np.mgrid[0:n0, 0:n1]
    if kind == "jump":
        cut = ii * rng.uniform(-1, 1) + jj * rng.uniform(-1, 1) < rng.uniform(-5, 5)
        th = np.where(cut, rng.uniform(0, np.pi), rng.uniform(0, np.pi))
    elif kind == "random":
        th = rng.uniform(0, np.pi, (n0, n1))
    else:
        th = rng.uniform(0, np.pi) + rng.uniform(-3, 3) * (ii / n0 + rng.uniform(-1, 1) * jj / n1)
    m = Metric.from_eigen(th, ratio, 1.0)  # λmin = 1 everywhere
    s = rng.uniform([0, 0], [n0 - 1, n1 - 1])
    d = fast_marching(m, [s]).distance
    r = np.hypot(ii - s[0], jj - s[1])
    assert d.min() >= 0.0
    assert (d >= 0.9 * r - 1e-9).all()


# --------------------------------------------------------------------------- local updates
metric_params = st.tuples(
    st.floats(0.0, np.pi),  # base angle
    st.floats(1.0, 30.0),  # anisotropy ratio kappa
    st.floats(0.0, 2.0),  # angle variation
    st.integers(0, 2**16),  # rng seed
)


def random_case(params, n=40, holes=True):
    a0, kappa, var, seed = params
    rng = np.random.default_rng(seed)
    ii, jj = np.mgrid[0:n, 0:n]
    theta = a0 + var * np.sin(ii / 7.0 + rng.uniform(0, 6)) * np.cos(jj / 9.0)
    lam = 1.0 + (kappa**2 - 1) * (0.5 + 0.5 * np.cos(jj / 11.0 + rng.uniform(0, 6)))
    metric = Metric.from_eigen(theta, lam, 1.0)
    dom = np.ones((n, n), bool)
    if holes:
        for _ in range(rng.integers(0, 3)):
            ci, cj, r = rng.uniform(5, n - 5), rng.uniform(5, n - 5), rng.uniform(2, 6)
            dom &= (ii - ci) ** 2 + (jj - cj) ** 2 > r * r
    seeds = []
    while len(seeds) < rng.integers(2, 8):
        s = rng.uniform(0, n - 1, 2)
        if dom[int(round(s[0])), int(round(s[1]))]:
            seeds.append(s)
    return metric, dom, np.array(seeds)


@pytest.mark.parametrize("order", [1, 2])
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params=metric_params)
def test_local_update_equals_full_recompute(order, params):
    metric, dom, seeds = random_case(params)
    p = fast_marching(metric, seeds[:1], domain=dom, order=order)
    for k, s in enumerate(seeds[1:]):
        before = p.distance.copy()
        p.add_seed(s)
        # Order 1 is monotone: a new seed only lowers distances. (Not order 2: a
        # term that turns first order at the new Voronoi edge may raise a value.)
        if k > 0 and order == 1:  # the first insertion also drops the factorisation
            assert (p.distance <= before).all()
    full = fast_marching(metric, seeds, domain=dom, order=order)
    fin = np.isfinite(full.distance)
    assert (np.isfinite(p.distance) == fin).all()
    tol = 1e-9 * full.distance[fin].max()
    assert np.abs(p.distance[fin] - full.distance[fin]).max() <= tol
    # Undo goes back exactly, one insertion at a time.
    ref = fast_marching(metric, seeds[:2], domain=dom, order=order).distance
    for _ in range(len(seeds) - 2):
        p.undo()
    assert np.abs(p.distance[fin] - ref[fin]).max() <= tol


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.tuples(
        st.floats(0.0, np.pi), st.floats(1.0, 8.0), st.floats(0.0, 0.4), st.integers(0, 2**16)
    )
)
@example((0.0, 6.0, 0.0, 512))  # 24 of 1,554 pixels differ
@example((0.0, 5.0, 0.0, 361))  # 33 of 1,600
def test_local_update_labels_match_near_edges_only(params):
    """The per-label fronts that decide labels near Voronoi edges are not monotone:
    after local insertions a few pixels next to an edge may differ, none elsewhere.
    (On metrics the stencils do not resolve, differences reach further.)"""
    metric, dom, seeds = random_case(params)
    p = fast_marching(metric, seeds[:1], domain=dom)
    for s in seeds[1:]:
        p.add_seed(s)
    full = fast_marching(metric, seeds, domain=dom)
    wrong = p.labels != full.labels
    near_edge = ndimage.binary_dilation(boundaries(full.labels), iterations=2)
    assert not (wrong & ~near_edge).any()
    # The count is heavy-tailed: over 402 cases of this family (the two below
    # included) the worst had 7.3 % of the edge band (2.1 % of the reached
    # pixels), the fifth worst 2.3 %.
    assert wrong.sum() <= 0.1 * near_edge.sum()


@settings(max_examples=20, deadline=None)
@given(metric_params)
def test_undo_restores_bit_for_bit(params):
    metric, dom, seeds = random_case(params)
    p = fast_marching(metric, seeds[:2], domain=dom)
    snap = (p.distance.copy(), p.labels.copy(), p.seeds.copy())
    for s in seeds[2:]:
        p.add_seed(s)
    for _ in seeds[2:]:
        p.undo()
    assert np.array_equal(p.distance, snap[0])
    assert np.array_equal(p.labels, snap[1])
    assert np.array_equal(p.seeds, snap[2])
    with pytest.raises(RuntimeError, match="nothing to undo"):
        p.undo()


def test_undo_of_factorised_single_seed():
    m = Metric.constant(constant_H(4), (64, 64))
    p = fast_marching(m, [30.3, 30.0])
    assert p.factoring > 0
    d0 = p.distance.copy()
    p.add_seed([10.0, 50.0])
    assert p.factoring == 0
    p.undo()
    assert p.factoring > 0 and np.array_equal(p.distance, d0)


def test_local_update_touches_only_the_new_cell():
    n = 256
    m = Metric.constant(np.eye(2), (n, n))
    rng = np.random.default_rng(2)
    p = fast_marching(m, rng.uniform(0, n - 1, (64, 2)))
    before = p.distance.copy()
    changed = p.add_seed([100.5, 100.5])
    assert changed == p.changed_pixels().size
    assert changed < 0.05 * n * n  # about one cell among 65
    moved = np.flatnonzero((p.distance != before).ravel())
    assert set(moved) <= set(p.changed_pixels())


# --------------------------------------------------------------------------- invariants
# Lipschitz bounds need a metric the stencils resolve: offsets up to ~kappa px
# long must not span large changes of the tensor.
smooth_params = st.tuples(
    st.floats(0.0, np.pi), st.floats(1.0, 8.0), st.floats(0.0, 0.4), st.integers(0, 2**16)
)


@settings(max_examples=30, deadline=None)
@given(smooth_params)
def test_invariants(params):
    metric, dom, seeds = random_case(params, holes=False)
    seeds = np.rint(seeds)
    seeds = seeds[np.sort(np.unique(seeds, axis=0, return_index=True)[1])]  # a tie has no label
    p = fast_marching(metric, seeds)
    U = p.distance
    assert np.isfinite(U).all() and (U >= 0).all()
    si, sj = seeds.astype(int).T
    assert (U[si, sj] == 0).all()
    assert (p.labels[si, sj] == np.arange(len(seeds))).all()
    # |U(x) - U(y)| <= d_H(x, y) for 4- and 8-neighbours, up to discretisation
    H = metric.tensors
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        e = np.array([di, dj], float)
        a = U[max(di, 0) : U.shape[0] + min(di, 0), max(dj, 0) : U.shape[1] + min(dj, 0)]
        b = U[max(-di, 0) : U.shape[0] + min(-di, 0), max(-dj, 0) : U.shape[1] + min(-dj, 0)]
        Ha = H[max(di, 0) : U.shape[0] + min(di, 0), max(dj, 0) : U.shape[1] + min(dj, 0)]
        Hb = H[max(-di, 0) : U.shape[0] + min(-di, 0), max(-dj, 0) : U.shape[1] + min(-dj, 0)]
        step = np.maximum(
            np.sqrt(np.einsum("i,...ij,j", e, Ha, e)), np.sqrt(np.einsum("i,...ij,j", e, Hb, e))
        )
        # first-order errors two pixels from a seed reach ~30% of one step
        assert (np.abs(a - b) <= 1.35 * step + 1e-9).all()


def test_flow_points_to_the_seed():
    n = 101
    p = fast_marching(Metric.constant(np.eye(2), (n, n)), [50.0, 50.0])
    f = p.flow()
    ii, jj = np.mgrid[0:n, 0:n]
    to_seed = np.stack([50 - ii, 50 - jj], -1).astype(float)
    r = np.linalg.norm(to_seed, axis=-1)
    far = r > 10
    cos = np.sum(f * to_seed, -1)[far] / r[far]
    assert cos.min() > 0.9
    np.testing.assert_allclose(np.linalg.norm(f, axis=-1)[far], 1.0)


def test_stop_value_freezes_the_front():
    m = Metric.constant(np.eye(2), (64, 64))
    p = fast_marching(m, [32.0, 32.0], stop_value=10.0)
    d = p.distance
    assert np.isinf(d[0, 0])
    assert (d[np.isfinite(d)] < 12.0).all()


# --------------------------------------------------------------------------- errors
def test_bad_inputs_get_clear_errors():
    m = Metric.constant(np.eye(2), (20, 30))
    with pytest.raises(TypeError, match="metric"):
        fast_marching(np.eye(2), [1, 1])
    with pytest.raises(ValueError, match=r"seeds\[1\] .* outside the grid"):
        fast_marching(m, [[1, 1], [25, 3]])
    with pytest.raises(ValueError, match=r"seeds\[0\] .* not finite"):
        fast_marching(m, [[np.nan, 1]])
    with pytest.raises(ValueError, match="seeds is empty"):
        fast_marching(m, np.empty((0, 2)))
    with pytest.raises(ValueError, match="shape"):
        fast_marching(m, [[1, 2, 3]])
    dom = np.ones((20, 30), bool)
    dom[5, 5] = False
    with pytest.raises(ValueError, match="outside the domain"):
        fast_marching(m, [5.2, 4.9], domain=dom)
    with pytest.raises(ValueError, match="domain has shape"):
        fast_marching(m, [1, 1], domain=np.ones((3, 3), bool))
    with pytest.raises(ValueError, match="domain is empty"):
        fast_marching(m, [1, 1], domain=np.zeros((20, 30), bool))
    with pytest.raises(TypeError, match="boolean"):
        fast_marching(m, [1, 1], domain=np.full((20, 30), 0.5))
    with pytest.raises(ValueError, match="spacing"):
        fast_marching(m, [1, 1], spacing=0)
    with pytest.raises(ValueError, match="factoring applies to a single seed"):
        fast_marching(m, [[1, 1], [3, 3]], factoring=5)
    p = fast_marching(m, [1, 1], domain=dom)
    with pytest.raises(ValueError, match="point"):
        p.add_seed([5, 5])
    with pytest.raises(ValueError, match="single"):
        p.add_seed([[1, 2], [3, 4]])
    with pytest.raises(ValueError, match=r"metric at pixel \(0, 0\) is too badly conditioned"):
        fast_marching(Metric.constant(constant_H(1e5, 0.3), (20, 20)), [1, 1])


@settings(max_examples=60, deadline=None)
@given(
    vals=st.lists(
        st.sampled_from([0.0, 0.5, 1.0, 1.0 + 2**-52, 3.0, np.inf]) | st.floats(0, 10),
        min_size=0,
        max_size=300,
    )
)
def test_start_order_is_the_stable_argsort(vals):
    """The seeds' start entries are ordered as a stable sort would, ties by index."""
    from anigeo.marching.propagation import _stable_order

    val = np.array(vals, dtype=np.float64)
    order, srt = _stable_order(val)
    assert np.array_equal(order, np.argsort(val, kind="stable"))
    assert np.array_equal(srt, val[order])


def test_radix_argsort_orders_signs_zeros_and_nans_as_numpy():
    """The radix sort's key transform: negatives, -0.0 == 0.0, subnormals, NaN last."""
    from anigeo.marching._seed_kernels import stable_argsort

    rng = np.random.default_rng(3)
    special = np.array([0.0, -0.0, np.nan, -np.inf, np.inf, 5e-324, -5e-324, 1.0, -1.0])
    val = np.concatenate([rng.choice(special, 500), rng.normal(size=500) * 1e3])
    rng.shuffle(val)
    order, srt = stable_argsort(val)
    assert np.array_equal(order, np.argsort(val, kind="stable"))
    assert np.array_equal(srt, val[order], equal_nan=True)


def test_start_order_of_many_ties():
    """Long runs of ties, where numpy's default sort leaves indices out of order."""
    from anigeo.marching.propagation import _stable_order

    val = np.random.default_rng(1).integers(0, 50, 100_000).astype(np.float64)
    val[::7] = np.inf
    assert not np.array_equal(np.argsort(val), np.argsort(val, kind="stable"))
    order, srt = _stable_order(val)
    assert np.array_equal(order, np.argsort(val, kind="stable"))
    assert np.array_equal(srt, val[order])
