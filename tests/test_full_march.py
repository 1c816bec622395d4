"""The full-propagation march equals the general march it replaces on fresh states.

:func:`anigeo.marching._full_kernels.march_full` adds each Selling term once, as
its neighbour is accepted; :func:`anigeo.marching._kernels.march` redoes the
whole update at every arrival. Run from the same seeds on the same stencil,
both must leave the same distances, per-label distances, labels and state bits,
and march_full must leave its slot array all -1 (it becomes the position array
that later local updates use).
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import ndimage

from anigeo import Metric, fast_marching
from anigeo.marching import _kernels as K
from anigeo.marching import _order2_kernels as O2
from anigeo.marching import _seed_kernels as SK


def general_full(prop, stop_value=np.inf):
    """The general march on a fresh state from the seeds of ``prop``: its five arrays."""
    st = prop.stencil
    n = prop._dist.shape[0]
    pix, val, lab, _, _ = prop._seed_start(prop.seeds, 0)
    dist, vdist = np.full(n, np.inf), np.full(n, np.inf)
    labels, state = np.full(n, -1, np.int32), st.state0.copy()
    pos = np.full(n, -1, np.int32)
    hk, hv = np.empty(8 * n + 64), np.empty(8 * n + 64, np.int64)
    rec = np.empty(n, np.int64)
    e = np.empty(0)
    code, _, _, npop = K.march(
        *prop.shape, dist, vdist, labels, state, pos, st.offsets, st.ostride, st.weights,
        st.wstride, *st.reverse_args, st.blocked, st.bstride, hk, hv, 0, pix, val,
        lab, False, np.empty(0, np.int64), e, e, np.empty(0, np.int32), np.empty(0, np.uint8), 0,
        stop_value, prop._seeds, prop._seed_h, prop.spacing, prop._factored_r2(), rec, 0,
    )  # fmt: skip
    assert code in (K.DONE, K.STOPPED)
    dist2 = dist
    if prop.order == 2:
        dist2 = dist.copy()
        O2.update_pixels(rec[:npop], *prop.shape, dist, dist2, labels, state, *st.kernel_args,
                         st.order2_mask, prop_tau(), prop._seeds, prop._seed_h, prop.spacing,
                         prop._factored_r2())  # fmt: skip
    return dist, vdist, labels, state, dist2


def prop_tau():
    from anigeo.marching.propagation import ORDER2_TAU

    return ORDER2_TAU


def assert_same(prop, stop_value=np.inf):
    dist, vdist, labels, state, dist2 = general_full(prop, stop_value)
    fin = np.isfinite(dist)
    assert np.array_equal(np.isfinite(prop._dist), fin)
    scale = max(1.0, float(dist[fin].max()) if fin.any() else 1.0)
    # The sums of a root may be added in another order where two values are
    # equal: round-off, nothing more.
    assert np.abs(prop._dist[fin] - dist[fin]).max(initial=0) <= 1e-13 * scale
    assert np.abs(prop.distance.ravel()[fin] - dist2[fin]).max(initial=0) <= 1e-13 * scale
    assert np.abs(prop._vd()[fin] - vdist[fin]).max(initial=0) <= 1e-13 * scale
    assert np.array_equal(prop.labels.ravel(), labels)
    assert np.array_equal(prop._state, state)
    assert (prop._pos == -1).all()


def smooth_metric(rng, n0, n1, ratio):
    theta = ndimage.gaussian_filter(rng.normal(size=(n0, n1)), 3) * 15
    lam = np.exp(ndimage.gaussian_filter(rng.normal(size=(n0, n1)), 3) * 4)
    return Metric.from_eigen(theta, lam * ratio, lam)


def rotating(n, kappa=10.0):
    theta = np.broadcast_to(np.pi * np.arange(n) / (n - 1), (n, n))
    return Metric.from_eigen(theta, kappa**2, 1.0)


@pytest.mark.parametrize(
    "name",
    ["isotropic", "constant", "rotating", "smooth", "smooth_walls", "rough"],
)
@pytest.mark.parametrize("nseeds", [1, 5])
@pytest.mark.parametrize("order", [1, 2])
def test_full_march_equals_general_march(name, nseeds, order):
    rng = np.random.default_rng(7)
    n = 72
    domain = None
    if name == "isotropic":
        m = Metric.isotropic(np.ones((n, n)))
    elif name == "constant":
        m = Metric.from_eigen(0.4, 60.0, 1.0, shape=(n, n))
    elif name == "rotating":
        m = rotating(n)
    elif name == "rough":  # per-pixel random tensors: labels meet everywhere
        m = Metric.from_eigen(rng.uniform(0, np.pi, (n, n)), rng.uniform(1, 30, (n, n)), 1.0)
    else:
        m = smooth_metric(rng, n, n, 40.0)
    if name == "smooth_walls":
        domain = np.ones((n, n), bool)
        domain[30, 5:65] = False
        domain[10:50, 50] = False
        domain[rng.random((n, n)) < 0.02] = False
    seeds = rng.uniform(0, n - 1, (nseeds, 2))
    if domain is not None:
        seeds = np.argwhere(domain)[rng.choice(int(domain.sum()), nseeds, replace=False)]
    for factoring in [0.0, None] if nseeds == 1 else [0.0]:
        prop = fast_marching(m, seeds, domain=domain, order=order, factoring=factoring)
        assert_same(prop)


def test_symmetric_seeds_tie_to_the_same_labels():
    """Mirror-symmetric seeds tie exactly on the bisector; the labels must break ties alike.

    This case caught a zero-weight offset of a shared stencil read as a term.
    """
    prop = fast_marching(Metric.isotropic(np.ones((81, 81))), [[20, 20], [60, 60], [20, 60]])
    assert_same(prop)
    assert set(np.unique(prop.labels[:20, 40])) <= {0, 2}


def test_stop_value_leaves_the_same_front():
    rng = np.random.default_rng(3)
    m = smooth_metric(rng, 60, 70, 20.0)
    for seeds in ([[30, 30]], [[10, 10], [50, 60], [30, 5]]):
        prop = fast_marching(m, seeds, order=1, factoring=0, stop_value=12.0)
        assert_same(prop, stop_value=12.0)
        assert (prop._state & 7 == 1).any()  # a front is left, with the general march's bits


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n0=st.integers(8, 40),
    n1=st.integers(8, 40),
    ratio=st.sampled_from([1.0, 4.0, 30.0, 150.0]),
    nseeds=st.integers(1, 6),
    walls=st.booleans(),
    seed=st.integers(0, 2**31),
)
def test_full_march_equals_general_march_random(n0, n1, ratio, nseeds, walls, seed):
    rng = np.random.default_rng(seed)
    m = smooth_metric(rng, n0, n1, ratio)
    domain = None
    if walls:
        domain = rng.random((n0, n1)) > 0.1
        domain[n0 // 2, : n1 - 2] = False
        if domain.sum() < nseeds:
            return
    cells = np.argwhere(np.ones((n0, n1), bool) if domain is None else domain)
    seeds = cells[rng.choice(len(cells), nseeds, replace=False)] + rng.uniform(-0.3, 0.3, (1, 2))
    seeds = np.clip(seeds, 0, [n0 - 1, n1 - 1])
    if domain is not None:  # the nearest pixel must be in the domain
        seeds = np.round(seeds)
    prop = fast_marching(m, seeds, domain=domain, order=1)
    assert_same(prop)
    if nseeds > 1:  # and local updates still run on what the full march left
        prop.add_seed(cells[0])
        full = fast_marching(m, np.vstack([seeds, cells[:1]]), domain=domain, order=1)
        fin = np.isfinite(full._dist)
        assert np.allclose(prop._dist[fin], full._dist[fin], rtol=1e-12, atol=1e-12)


def test_all_seed_pixels_equals_one_call_per_seed():
    """The one-call start of many seeds is each seed's ball, concatenated in seed order."""
    from anigeo.marching.propagation import SEED_METRIC_TOL, SEED_RADIUS

    rng = np.random.default_rng(5)
    n0, n1 = 50, 61
    m = smooth_metric(rng, n0, n1, 10.0)
    inside = rng.random(n0 * n1) > 0.05
    pts = np.argwhere(inside.reshape(n0, n1))[rng.choice(int(inside.sum()), 40, replace=False)]
    pts = pts + rng.uniform(-0.4, 0.4, pts.shape)
    comps = [np.ascontiguousarray(c).ravel() for c in (m.h00, m.h01, m.h11)]
    args = (SEED_RADIUS, SEED_METRIC_TOL, n0, n1, inside, *comps, 0.5)
    pix, val, lab, radii = SK.all_seed_pixels(pts, 7, *args)
    parts = [SK.seed_pixels(float(i), float(j), *args) for i, j in pts]
    assert np.array_equal(pix, np.concatenate([p for p, _, _ in parts]))
    assert np.array_equal(val, np.concatenate([v for _, v, _ in parts]))
    sizes = [len(p) for p, _, _ in parts]
    assert np.array_equal(lab, np.repeat(np.arange(7, 47, dtype=np.int32), sizes))
    assert np.array_equal(radii, [r for _, _, r in parts])
    assert lab.dtype == np.int32 and pix.dtype == np.int64


@pytest.mark.parametrize("grid", [False, True])
def test_first_seed_pixels_equals_all_seed_pixels_first_claims(grid):
    """The fresh start lists exactly the first smallest claim of each pixel, in listed order.

    With ``grid`` the seeds sit on integer pixels of a constant metric, some
    twice, so that claims of equal value (ties, to the first) abound.
    """
    from naive import first_claims

    from anigeo.marching.propagation import SEED_METRIC_TOL, SEED_RADIUS

    rng = np.random.default_rng(6)
    n0, n1 = 57, 48
    inside = rng.random(n0 * n1) > 0.05
    if grid:
        m = Metric.constant(np.array([[2.0, 0.5], [0.5, 1.0]]), (n0, n1))
        inside[:] = True
        pts = np.argwhere(np.ones((n0, n1)))[rng.choice(n0 * n1, 30, replace=False)].astype(float)
        pts = np.concatenate([pts, pts[:5], pts[3:9] + [3.0, -4.0]])
        pts = np.clip(pts, 0, [n0 - 1, n1 - 1])
    else:
        m = smooth_metric(rng, n0, n1, 10.0)
        pts = np.argwhere(inside.reshape(n0, n1))[rng.choice(int(inside.sum()), 60, replace=False)]
        pts = pts + rng.uniform(-0.4, 0.4, pts.shape)
    comps = [np.ascontiguousarray(c).ravel() for c in (m.h00, m.h01, m.h11)]
    args = (SEED_RADIUS, SEED_METRIC_TOL, n0, n1, inside, *comps, 0.5)
    pix, val, lab, radii = SK.all_seed_pixels(pts, 3, *args)
    keep = first_claims(pix, val)
    best = np.full(n0 * n1, np.inf)
    own = np.full(n0 * n1, -1, dtype=np.int32)
    got = SK.first_seed_pixels(pts, 3, *args, best, own)
    for a, b in zip(got, (pix[keep], val[keep], lab[keep], radii), strict=True):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    assert np.isinf(best).all() and (own == -1).all()
    if grid:
        assert len(np.unique(val[keep])) < keep.sum() and keep.sum() < len(pix)
