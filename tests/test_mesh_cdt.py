"""The mesh repair's numba kernels (meshing._cdt_kernels) against the Python reference.

``anigeo.meshing._cdt.metric_cdt`` must return exactly what ``naive.metric_cdt``
(the repair as first written, a dict of directed edges) returns: the same
triangles in the same order and the same info dict, on seeded random point
sets in polygons with holes, with constant and varying metrics; and the same
MeshError on the failure paths.
"""

from __future__ import annotations

import naive
import numpy as np
import pytest

from anigeo.meshing._cdt import metric_cdt
from anigeo.meshing.assemble import _in_loops
from anigeo.meshing.check import MeshError, check_triangulation


def _ring(c, r, n, rng, jitter, clockwise=False):
    t = np.sort(rng.uniform(0, 2 * np.pi, n)) if jitter else np.linspace(0, 2 * np.pi, n, False)
    rr = r * (1 + jitter * rng.uniform(-1, 1, n))
    p = np.c_[c[0] + rr * np.cos(t), c[1] + rr * np.sin(t)]
    return p[::-1] if clockwise else p


def _case(seed):
    """Points, loops (domain on the left), metric ``H`` of a random domain with holes."""
    rng = np.random.default_rng(seed)
    n_out = int(rng.integers(12, 80))
    rings = [_ring((0.5, 0.5), 0.45, n_out, rng, 0.15 * rng.uniform())]
    for _ in range(int(rng.integers(0, 3))):
        c = rng.uniform(0.3, 0.7, 2)
        rings.append(_ring(c, 0.06, int(rng.integers(5, 20)), rng, 0.2, clockwise=True))
    B = np.vstack(rings)
    loops, k = [], 0
    for r in rings:
        loops.append(np.arange(k, k + len(r)))
        k += len(r)
    if len(rings) > 2 and (_in_loops(rings[2], B, loops[:2]) != 1).any():
        rings, loops = rings[:2], loops[:2]  # holes overlap: keep one
        B = np.vstack(rings)
    Q = rng.uniform(0.02, 0.98, (int(rng.integers(10, 300)), 2))
    Q = Q[_in_loops(Q, B, loops)]
    d = np.min(np.hypot(*(Q[:, None, :] - B[None, :, :]).transpose(2, 0, 1)), axis=1)
    P = np.vstack([B, Q[d > 0.01]])
    kind = seed % 3
    if kind == 0:  # constant, anisotropic: segments need flips after the mapping
        a, th = rng.uniform(1, 30), rng.uniform(0, np.pi)
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        M = R @ np.diag([a, 1.0]) @ R.T
        H = np.tile([M[0, 0], M[0, 1], M[1, 1]], (len(P), 1))
    else:  # varying: direction and ratio change across the domain
        th = 3 * P[:, 0] + 2 * P[:, 1] * kind
        a = 1 + 20 * P[:, 1] ** 2
        c, s = np.cos(th), np.sin(th)
        H = np.c_[a * c * c + s * s, (a - 1) * c * s, a * s * s + c * c]
    return P, loops, H


def _both(P, loops, H, **kw):
    fn = lambda q: _in_loops(q, P, loops)  # noqa: E731
    return metric_cdt(P, loops, H, fn, **kw), naive.metric_cdt(P, loops, H, fn, **kw)


@pytest.mark.parametrize("seed", range(60))
def test_metric_cdt_equals_reference(seed):
    P, loops, H = _case(seed)
    (T, info), (T0, info0) = _both(P, loops, H)
    assert T.dtype == np.int64 and T.shape == T0.shape
    assert np.array_equal(T, T0)
    assert info == info0
    assert all(type(info[k]) is type(info0[k]) for k in info0)
    check_triangulation(P, T, loops)


@pytest.mark.parametrize("seed", range(0, 60, 7))
def test_metric_cdt_flip_cap_equals_reference(seed):
    P, loops, H = _case(seed)
    H = H * np.c_[1 + 50 * P[:, 0], np.ones(len(P)), 1 + 50 * P[:, 1]]  # a wilder field
    (T, info), (T0, info0) = _both(P, loops, H, max_flip_factor=0)
    assert np.array_equal(T, T0) and info == info0


def test_cases_cover_the_paths():
    # the equality above means something only if recovery and capped flips occur
    infos = [
        naive.metric_cdt(P, lp, H, lambda q, P=P, lp=lp: _in_loops(q, P, lp), max_flip_factor=f)[1]
        for P, lp, H in map(_case, range(60))
        for f in (30, 0)
    ]
    assert sum(i["segment_flips"] > 0 for i in infos) >= 10
    assert sum(i["lawson_flips"] > 0 for i in infos) >= 20
    assert sum(i["flip_cap_reached"] for i in infos) >= 3


def _raises_same(P, loops, H, match):
    fn = lambda q: _in_loops(q, P, loops)  # noqa: E731
    with pytest.raises(MeshError, match=match) as e1:
        metric_cdt(P, loops, H, fn)
    with pytest.raises(MeshError, match=match) as e0:
        naive.metric_cdt(P, loops, H, fn)
    assert str(e1.value) == str(e0.value)


def test_metric_cdt_errors_as_reference():
    sq = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
    H = np.tile([1.0, 0.0, 1.0], (6, 1))
    # a seed on the boundary edge 0-1
    P = np.vstack([sq, [(0.5, 0.0), (0.5, 0.5)]])
    _raises_same(P, [np.arange(4)], H, "a seed lies on it")
    # coinciding seeds
    P = np.vstack([sq, [(0.5, 0.5), (0.5, 0.5)]])
    _raises_same(P, [np.arange(4)], H, "coincide")
    # no area
    P = np.zeros((6, 2))
    _raises_same(P, [np.arange(4)], H, "span an area")
