"""The library against the slow references of :mod:`naive` (issue 14).

Selling's decomposition is checked from its definition on random SPD tensors;
the fast marching (``factoring=0``, seeds at pixel centres) against a plain
Dijkstra of the same scheme to 1e-9, without and with a mask; the Voronoi
labels against the argmin of one naive distance map per seed, away from ties.
"""

from __future__ import annotations

import naive
import numpy as np
import pytest

from anigeo import Metric, fast_marching
from anigeo.marching import Stencil
from anigeo.marching._stencil_kernels import _selling_one

N = 21


# --------------------------------------------------------------------------- metrics
def random_spd(rng, cond: float) -> np.ndarray:
    """An SPD matrix of condition number ``cond``, random orientation and scale."""
    t = rng.uniform(0, np.pi)
    R = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
    scale = 10.0 ** rng.uniform(-3, 3)
    return scale * R @ np.diag([1.0, 1.0 / cond]) @ R.T


def smooth_metric(rng, ratio: float, n: int = N) -> Metric:
    """Random smooth orientation and anisotropy, up to ``ratio`` in unit lengths."""
    ii, jj = np.mgrid[0:n, 0:n] / n
    a = rng.normal(size=4)
    theta = a[0] + 2.0 * np.sin(3 * a[1] * ii + 2 * a[2] * jj) + a[3] * ii * jj
    mix = 0.5 + 0.5 * np.sin(2 * np.pi * (rng.uniform() + ii + 0.5 * jj))
    stretch = 1.0 + (ratio - 1.0) * mix
    return Metric.from_eigen(theta, np.ones((n, n)), 1.0 / stretch**2)


def piecewise_metric(rng, ratio: float, n: int = N) -> Metric:
    """Constant tensors on the two sides of a random line: a jump of the metric."""
    ii, jj = np.mgrid[0:n, 0:n]
    c, s = np.cos(rng.uniform(0, np.pi)), np.sin(rng.uniform(0, np.pi))
    side = (ii - n / 2) * c + (jj - n / 2) * s > rng.uniform(-3, 3)
    theta = np.where(side, rng.uniform(0, np.pi), rng.uniform(0, np.pi))
    lam2 = np.where(side, 1.0 / ratio**2, 1.0 / rng.uniform(1, ratio) ** 2)
    return Metric.from_eigen(theta, np.ones((n, n)), lam2)


def tensors(metric: Metric) -> np.ndarray:
    H = np.empty(metric.shape + (2, 2))
    H[..., 0, 0], H[..., 1, 1] = metric.h00, metric.h11
    H[..., 0, 1] = H[..., 1, 0] = metric.h01
    return H


def random_mask(rng, n: int = N) -> np.ndarray:
    """A disc with a wall one pixel thin and a gap, and a few holes: walls of every kind."""
    ii, jj = np.mgrid[0:n, 0:n]
    mask = (ii - n / 2) ** 2 + (jj - n / 2) ** 2 < (0.48 * n) ** 2
    row = int(rng.integers(n // 3, 2 * n // 3))
    gap = int(rng.integers(2, n - 4))
    mask[row, :gap] = False
    mask[row, gap + 3 :] = False
    for _ in range(3):
        ci, cj = rng.integers(3, n - 3, size=2)
        mask[(ii - ci) ** 2 + (jj - cj) ** 2 <= rng.uniform(0.5, 2.5)] = False
    return mask


def seed_pixels(rng, k: int, mask=None, n: int = N) -> list[tuple[int, int]]:
    free = np.argwhere(np.ones((n, n), bool) if mask is None else mask)
    pick = rng.choice(len(free), size=k, replace=False)
    return [tuple(int(v) for v in free[p]) for p in pick]


# --------------------------------------------------------------------------- Selling
@pytest.mark.parametrize("cond", [1.0, 10.0, 1e2, 1e3, 1e4])
def test_selling_decomposition(cond):
    """ρ ≥ 0, Σ ρ v vᵀ = D to 1e-12, a superbase, and the naive reduction's set."""
    rng = np.random.default_rng(int(cond))
    off = np.empty((3, 2), dtype=np.int64)
    rho = np.empty(3)
    for _ in range(200):
        D = random_spd(rng, cond)
        assert _selling_one(D[0, 0], D[0, 1], D[1, 1], off, rho) >= 0
        assert (rho >= 0).all()
        back = sum(r * np.outer(v, v) for r, v in zip(rho, off, strict=True))
        assert np.abs(back - D).max() <= 1e-12 * np.abs(D).max()
        for a, b in ((0, 1), (1, 2), (0, 2)):
            assert abs(off[a, 0] * off[b, 1] - off[a, 1] * off[b, 0]) == 1
        # The offsets are the superbase turned by 90°: they sum to zero up to sign.
        assert (off.sum(axis=0) == 0).all()
        n_off, n_rho = naive.selling(D)
        ours = naive.stencil_set(off.tolist(), rho.tolist())
        ref = naive.stencil_set(n_off, n_rho)
        assert {v for v, _ in ours} == {v for v, _ in ref}
        for (v, r), (w, s) in zip(sorted(ours), sorted(ref), strict=True):
            assert v == w and abs(r - s) <= 1e-12 * max(n_rho)


def test_stencil_build_matches_naive_selling():
    """Stencil.build stores the naive decomposition of H⁻¹, weights ρ / h² in float32."""
    rng = np.random.default_rng(5)
    metric = smooth_metric(rng, 50.0, n=9)
    h = 0.7
    st = Stencil.build(metric, None, h)
    H = tensors(metric)
    for p in range(81):
        i, j = divmod(p, 9)
        o, r = naive.selling(naive._inverse(H[i, j]))
        ref = naive.stencil_set(o, [float(np.float32(x / h**2)) for x in r])
        got = naive.stencil_set(st.offsets[p].tolist(), st.weights[p].astype(float).tolist())
        assert got == ref, (i, j)


# --------------------------------------------------------------------------- fast marching
CASES = [(kind, ratio) for kind in ("smooth", "piecewise") for ratio in (1.0, 5.0, 20.0, 50.0)]


def _metric(kind, ratio, rng):
    return (smooth_metric if kind == "smooth" else piecewise_metric)(rng, ratio)


def _compare(lib: np.ndarray, ref: np.ndarray) -> float:
    assert np.array_equal(np.isinf(lib), np.isinf(ref))
    fin = np.isfinite(ref)
    rel = np.abs(lib[fin] - ref[fin]) / np.maximum(ref[fin], 1e-300)
    rel[ref[fin] == 0] = np.abs(lib[fin][ref[fin] == 0])
    return float(rel.max())


@pytest.mark.parametrize(("kind", "ratio"), CASES)
def test_fast_marching_matches_naive(kind, ratio):
    rng = np.random.default_rng(int(ratio) + (kind == "smooth"))
    metric = _metric(kind, ratio, rng)
    seeds = seed_pixels(rng, 2)
    for pts in (seeds[:1], seeds):
        lib = fast_marching(metric, pts, factoring=0, spacing=0.5, order=1).distance
        ref = naive.fast_marching(tensors(metric), pts, spacing=0.5)
        assert _compare(lib, ref) <= 1e-9


@pytest.mark.parametrize(("kind", "ratio"), CASES)
def test_fast_marching_with_mask_matches_naive(kind, ratio):
    rng = np.random.default_rng(100 + int(ratio) + (kind == "smooth"))
    metric = _metric(kind, ratio, rng)
    mask = random_mask(rng)
    seeds = seed_pixels(rng, 2, mask)
    for pts in (seeds[:1], seeds):
        lib = fast_marching(metric, pts, domain=mask, factoring=0, order=1).distance
        ref = naive.fast_marching(tensors(metric), pts, mask=mask)
        assert _compare(lib, ref) <= 1e-9


@pytest.mark.parametrize(("kind", "ratio"), CASES)
def test_second_order_matches_naive(kind, ratio):
    """The second-order pass against its plain writing, on the library's order 1."""
    rng = np.random.default_rng(200 + int(ratio) + (kind == "smooth"))
    metric = _metric(kind, ratio, rng)
    mask = random_mask(rng)
    seeds = seed_pixels(rng, 2, mask)
    for pts, dom in ((seeds[:1], None), (seeds, None), (seeds, mask)):
        kw = dict(domain=dom, factoring=0, spacing=0.5)
        one = fast_marching(metric, pts, order=1, **kw)
        lib = fast_marching(metric, pts, order=2, **kw)
        assert np.array_equal(lib.labels, one.labels)
        ref = naive.second_order(
            tensors(metric), pts, one.distance, one.labels, mask=dom, spacing=0.5
        )
        assert _compare(lib.distance, ref) <= 1e-9
        # A different scheme: order 2 moved the values outside the seed balls
        # (which cover much of these small grids).
        fin = np.isfinite(ref)
        assert (lib.distance[fin] != one.distance[fin]).mean() > 0.1


def test_segment_test_sees_thin_walls():
    """The naive wall test: a one-pixel wall blocks, a gap of one pixel does not."""
    mask = np.ones((5, 5), bool)
    mask[2, :] = False
    assert naive.segment_leaves_domain(mask, (1, 1), (2, 1))
    mask[2, 1:3] = True
    assert not naive.segment_leaves_domain(mask, (1, 1), (2, 1))
    # A diagonal step through a corner stays in the closed squares of its ends.
    mask = np.array([[1, 0], [0, 1]], bool)
    assert not naive.segment_leaves_domain(mask, (0, 0), (1, 1))


# --------------------------------------------------------------------------- Voronoi
@pytest.mark.parametrize(("kind", "ratio", "masked"), [(*c, m) for c in CASES for m in (0, 1)])
def test_labels_match_brute_force_voronoi(kind, ratio, masked):
    rng = np.random.default_rng(200 + int(ratio) + 2 * (kind == "smooth") + masked)
    metric = _metric(kind, ratio, rng)
    mask = random_mask(rng) if masked else None
    seeds = seed_pixels(rng, 4, mask)
    prop = fast_marching(metric, seeds, domain=mask, factoring=0)
    ref, gap = naive.voronoi_labels(tensors(metric), seeds, mask=mask)
    # Away from ties: the two nearest seeds are more than a one-pixel step apart,
    # measured in the metric's strongest direction (the longest such step).
    a, b, c = metric.h00, metric.h01, metric.h11
    step = np.sqrt(0.5 * (a + c) + np.sqrt(0.25 * (a - c) ** 2 + b * b))
    clear = gap > step
    assert clear.sum() >= 0.1 * (ref >= 0).sum()  # the comparison is not vacuous
    assert np.array_equal(prop.labels[clear], ref[clear])
    assert np.array_equal(prop.labels == -1, ref == -1)
