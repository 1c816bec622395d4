"""The stencil's state bits and reverse table against their unhurried construction.

:meth:`anigeo.marching.stencil.Stencil.build` skips the tests of pixels whose
stencil cannot leave the grid (no walls, farther than the offsets' reach from
the border) and stores the reverse table as a bit mask over the distinct
offsets when there are at most 64 of them. Both must give what the full tests
and the CSR table give: the same state bits, the same blocked offsets, and for
every pixel the same reverse neighbours in the same order (the march's order,
hence its ties, depends on it).
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from anigeo import Metric
from anigeo.marching import _stencil_kernels as SK
from anigeo.marching.stencil import Stencil


def rough_metric(rng, n0, n1, ratio, smooth):
    """Eigen-field with angles smooth (few distinct offsets) or random (many)."""
    if smooth:
        ii, jj = np.meshgrid(np.arange(n0), np.arange(n1), indexing="ij")
        theta = np.pi * (ii / n0 + jj / n1) * rng.uniform(0.2, 2.0)
    else:
        theta = rng.uniform(0, np.pi, (n0, n1))
    return Metric.from_eigen(theta, ratio, 1.0)


def reverse_lists(st):
    """Per pixel, the reverse offsets ``y - x`` as a list of pairs, in table order."""
    n = st.state0.shape[0]
    if st.rmask.shape[0] > 0:
        masks = np.broadcast_to(st.rmask, (n,)) if st.rmask.shape[0] == 1 else st.rmask
        return [
            [tuple(st.rtab[b]) for b in range(st.rtab.shape[0]) if (int(masks[x]) >> b) & 1]
            for x in range(n)
        ]
    return [[tuple(e) for e in st.rent[st.rptr[x] : st.rptr[x + 1]]] for x in range(n)]


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n0=st.integers(3, 40),
    n1=st.integers(3, 40),
    ratio=st.sampled_from([1.0, 4.0, 30.0, 150.0, 2500.0]),
    smooth=st.booleans(),
    walls=st.booleans(),
    seed=st.integers(0, 2**31),
)
def test_stencil_equals_the_full_tests_and_csr(n0, n1, ratio, smooth, walls, seed):
    rng = np.random.default_rng(seed)
    m = rough_metric(rng, n0, n1, ratio, smooth)
    domain = rng.random((n0, n1)) > 0.15 if walls else None
    st = Stencil.build(m, domain, 1.0)
    if st.shared:
        return
    n = n0 * n1
    inside = np.ones(n, bool) if domain is None else domain.ravel()
    state, blocked = np.empty(n, np.uint8), np.empty(n, np.uint8)
    # A reach beyond the grid turns the shortcuts off: every pixel is tested.
    nblocked = SK.init_state(
        n0, n1, inside, st.offsets, 1, st.weights, 1, state, blocked, max(n0, n1)
    )
    assert np.array_equal(state, st.state0)
    assert np.array_equal(blocked, st.blocked if st.bstride else np.zeros(n, np.uint8))
    assert (nblocked == 0) == (st.bstride == 0)
    # 65 offsets force the CSR table; walls=True turns its shortcut off.
    pad = np.vstack([st.rtab, np.zeros((65, 2), np.int8)])
    rmask, rptr, rent = SK.build_reverse(
        n0, n1, st.offsets, st.weights, state, st.blocked, st.bstride, pad, True
    )
    assert rmask.shape[0] == 0
    csr = [[tuple(e) for e in rent[rptr[x] : rptr[x + 1]]] for x in range(n)]
    assert reverse_lists(st) == csr
    assert (st.rmask.shape[0] > 0) == (st.rtab.shape[0] <= 64)
