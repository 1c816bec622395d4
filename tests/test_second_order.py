"""Second-order fast marching against exact distances on varying metrics.

The metrics are :mod:`anigeo.marching.exact`'s: pull-backs of the Euclidean
metric by smooth maps, and a spherical cap. The constant of the scheme
(``ORDER2_TAU``) was chosen on "shear6" alone; the other maps are held out.
"""

from __future__ import annotations

import numpy as np
import pytest

import anigeo
from anigeo.marching.exact import pullback, sphere_cap


def _errors(case, **kw):
    prop = anigeo.fast_marching(
        case.metric, case.seed, spacing=case.spacing, domain=case.domain, **kw
    )
    return case.errors(prop.distance)[0], prop


@pytest.mark.parametrize("name", ["shear6", "shear4", "stretch10"])
def test_order2_beats_order1_on_pullbacks(name):
    case = pullback(257, name)
    e1, _ = _errors(case, order=1, factoring=0)
    e2, p2 = _errors(case, order=2, factoring=0)
    assert e2 < 0.8 * e1
    fin = np.isfinite(p2.distance)
    assert fin.all() and (p2.distance >= 0).all()


def test_order2_accuracy_on_the_tuning_map():
    # Measured: 5.1e-4 at 257 (order 1: 6.3e-3).
    e2, _ = _errors(pullback(257, "shear6"), order=2, factoring=0)
    assert e2 < 1e-3


@pytest.mark.parametrize("name", ["shear6", "shear4"])
def test_observed_order_at_least_one_and_a_half(name):
    """From 129² to 513² the error of order 2 falls at least like h^1.5."""
    e_coarse, _ = _errors(pullback(129, name), order=2, factoring=0)
    e_fine, _ = _errors(pullback(513, name), order=2, factoring=0)
    assert np.log2(e_coarse / e_fine) / 2 >= 1.5


def test_sphere_cap_with_factorisation():
    """The cap's metric varies slowly at the seed: the factorised order 2 reaches 1e-4."""
    coarse, _ = _errors(sphere_cap(129), order=2)
    fine, prop = _errors(sphere_cap(513), order=2)
    assert prop.factoring_radius > 10
    assert fine < 1e-4
    assert np.log2(coarse / fine) / 2 >= 1.5
    plain, _ = _errors(sphere_cap(513), order=1, factoring=0)
    assert fine < plain / 20


def test_two_seeds_exact_minimum():
    """Several seeds: the distance is the minimum of the seeds' exact distances."""
    n = 257
    a = pullback(n, "shear6")
    s2 = a.seed + np.array([0.19 * n, -0.13 * n])
    # The second seed's exact distance, by the same map (a case per seed).
    from anigeo.marching import exact as E

    M, aa, bb, f = E.PULLBACKS["shear6"]
    h = a.spacing
    u0, u1 = np.meshgrid(np.arange(n) * h, np.arange(n) * h, indexing="ij")

    def phi(p0, p1):
        q0, q1 = p0 + aa * np.sin(f * p1), p1 + bb * np.sin(f * p0)
        return M[0, 0] * q0 + M[0, 1] * q1, M[1, 0] * q0 + M[1, 1] * q1

    F0, F1 = phi(u0, u1)
    g0, g1 = phi(s2[0] * h, s2[1] * h)
    exact = np.minimum(a.exact, np.hypot(F0 - g0, F1 - g1))
    errs = []
    for order in (1, 2):
        prop = anigeo.fast_marching(a.metric, [a.seed, s2], spacing=h, order=order)
        errs.append(np.abs(prop.distance - exact)[a.inner].mean() / exact[a.inner].max())
    assert errs[1] < errs[0] / 4


def test_constant_metric_order2_is_not_worse():
    """A constant metric (the cone): order 2 lowers the mean error of order 1."""
    H = np.array([[4.0, 1.0], [1.0, 2.0]])
    metric = anigeo.Metric.constant(H, (61, 61))
    s = np.array([30.3, 29.6])
    ii, jj = np.mgrid[0:61, 0:61]
    d = np.stack([ii - s[0], jj - s[1]], -1)
    exact = np.sqrt(np.einsum("...i,ij,...j->...", d, H, d))
    e1 = np.abs(anigeo.fast_marching(metric, s, order=1, factoring=0).distance - exact).mean()
    e2 = np.abs(anigeo.fast_marching(metric, s, order=2, factoring=0).distance - exact).mean()
    assert e2 < e1


def test_labels_and_reach_are_order_1s():
    case = pullback(129, "shear4")
    dom = np.ones(case.metric.shape, bool)
    dom[40:90, 60:63] = False
    seeds = [case.seed, [20.5, 100.25], [110.0, 15.5]]
    p1 = anigeo.fast_marching(case.metric, seeds, domain=dom, order=1)
    p2 = anigeo.fast_marching(case.metric, seeds, domain=dom, order=2)
    assert np.array_equal(p1.labels, p2.labels)
    assert np.array_equal(np.isfinite(p1.distance), np.isfinite(p2.distance))
    fin = np.isfinite(p2.distance)
    assert (p2.distance[fin] >= 0).all()
    # Seeds' exact starting values are kept.
    for s in seeds:
        i, j = (int(round(v)) for v in s)
        assert p2.distance[i, j] == p1.distance[i, j]


def test_stop_value_keeps_the_front_tentative():
    case = pullback(129, "shear6")
    full = anigeo.fast_marching(case.metric, case.seed, spacing=case.spacing)
    stop = 0.5 * float(np.max(full.distance))
    part = anigeo.fast_marching(case.metric, case.seed, spacing=case.spacing, stop_value=stop)
    inside = full.distance < 0.9 * stop
    assert np.allclose(part.distance[inside], full.distance[inside], rtol=0, atol=0)


def test_jump_of_the_metric_no_negative_values():
    """The correctness issue's repro: factorised order 2 stays non-negative."""
    th = np.where(np.arange(12) < 6, 0.3, 2.0)
    metric = anigeo.Metric.from_eigen(np.broadcast_to(th, (12, 12)), 100.0, 1.0)
    prop = anigeo.fast_marching(metric, [1, 6], order=2)
    assert prop.distance.min() >= 0.0


@pytest.mark.parametrize("bad", [0, 3, 1.5, "2", True])
def test_order_is_validated(bad):
    metric = anigeo.Metric.constant(np.eye(2), (9, 9))
    with pytest.raises(ValueError, match="order must be 1 or 2"):
        anigeo.fast_marching(metric, [4, 4], order=bad)


def test_add_seed_then_undo_restores_order2_bit_for_bit():
    case = pullback(97, "shear4")
    prop = anigeo.fast_marching(case.metric, [case.seed, [10.5, 80.0]], order=2)
    before = prop.distance.copy()
    n = prop.add_seed([70.25, 20.5])
    assert n == prop.changed_pixels().size
    full = anigeo.fast_marching(case.metric, prop.seeds, order=2)
    assert np.allclose(prop.distance, full.distance, rtol=1e-12, atol=0)
    prop.undo()
    assert np.array_equal(prop.distance, before)


def test_defaulted_order_follows_the_seed_count_through_add_seed():
    """One seed defaults to order 2, several to order 1: add_seed switches, undo goes back."""
    case = pullback(97, "shear4")
    prop = anigeo.fast_marching(case.metric, case.seed)
    assert prop.order == 2
    before = prop.distance.copy()
    prop.add_seed([70.25, 20.5])
    full = anigeo.fast_marching(case.metric, prop.seeds)
    assert prop.order == full.order == 1
    assert np.allclose(prop.distance, full.distance, rtol=1e-12, atol=0)
    prop.undo()
    assert prop.order == 2 and np.array_equal(prop.distance, before)
