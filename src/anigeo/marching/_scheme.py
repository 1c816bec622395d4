"""State bits, indexed heap and local solve shared by the fast marching kernels.

Nothing here checks its input. Pixels are addressed by their linear index
``p = i * n1 + j``.

Per-pixel state (uint8): the low 3 bits hold the status; bit 3 (FALLBACK)
marks a pixel whose Selling stencil leaves the grid or the domain, which also
gets the 8-neighbour fallback update; bit 5 (NEARFB) marks the 8-neighbours of
such pixels, which must update them when accepted; bit 4 (LOGGED) marks a pixel
already logged in the current run, so that each change is logged once; bit 6
(VDIFF) marks a pixel whose per-label distance V differs from U; bit 7
(SEEDPIX) marks a pixel that holds a seed's exact starting value, which the
second-order pass (:mod:`._order2_kernels`) keeps.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.cpython.unsafe.numbers import trailing_zeros

FAR = 0  # never reached
TRIAL = 1  # tentative value, in the heap
ACCEPTED = 2  # final value of the current run
OUTSIDE = 3  # outside the domain: never entered
STATUS = 7
FALLBACK = 8
LOGGED = 16
NEARFB = 32
VDIFF = 64  # the per-label distance V differs from U (downstream of a Voronoi edge)
SEEDPIX = 128  # the pixel holds a seed's exact starting value (the second-order pass keeps it)

# march() return codes
DONE = 0
HEAP_FULL = 1
LOG_FULL = 2
STOPPED = 3

_NB8 = np.array(
    [[-1, -1], [-1, 0], [-1, 1], [0, -1], [0, 1], [1, -1], [1, 0], [1, 1]], dtype=np.int64
)


# --------------------------------------------------------------------------- reverse table
@njit(cache=True, inline="always")
def _popcount(b):
    """Number of set bits of the uint64 ``b``."""
    b = b - ((b >> np.uint64(1)) & np.uint64(0x5555555555555555))
    b = (b & np.uint64(0x3333333333333333)) + ((b >> np.uint64(2)) & np.uint64(0x3333333333333333))
    b = (b + (b >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    return np.int64((b * np.uint64(0x0101010101010101)) >> np.uint64(56))


@njit(cache=True, inline="always")
def _rev_start(x, rmask, rptr):
    """``(bits, base, nrev)``: where the reverse neighbours of pixel ``x`` are listed.

    With a bit mask (``rmask`` not empty; one word for all pixels when the
    stencil is shared) bit ``b`` of ``bits`` stands for the offset ``rtab[b]``;
    otherwise they are the CSR entries ``rent[base : base + nrev]``.
    """
    if rmask.shape[0] > 0:
        bits = rmask[x if rmask.shape[0] > 1 else 0]
        return bits, 0, _popcount(bits)
    base = rptr[x]
    return np.uint64(0), base, rptr[x + 1] - base


@njit(cache=True, inline="always")
def _rev_next(bits, base, t, rmask, rtab, rent):
    """``(di, dj, bits)``: entry ``t`` of :func:`_rev_start`'s list (in order), the bits left."""
    if rmask.shape[0] > 0:
        b = trailing_zeros(bits)
        return np.int64(rtab[b, 0]), np.int64(rtab[b, 1]), bits & (bits - np.uint64(1))
    return np.int64(rent[base + t, 0]), np.int64(rent[base + t, 1]), bits


# --------------------------------------------------------------------------- indexed heap
@njit(cache=True, inline="always", error_model="numpy")
def _sift_up(hk, hv, pos, i, key, val):
    while i > 0:
        par = (i - 1) >> 1
        pk = hk[par]
        if pk <= key:
            break
        pv = hv[par]
        hk[i] = pk
        hv[i] = pv
        pos[pv] = i
        i = par
    hk[i] = key
    hv[i] = val
    pos[val] = i


@njit(cache=True, inline="always", error_model="numpy")
def _pop_root(hk, hv, pos, size):
    """Remove the root: move the hole down to a leaf, then sift the last entry up."""
    last = size - 1
    pos[hv[0]] = -1
    i = 0
    while True:
        c = 2 * i + 1
        if c >= last:
            break
        if c + 1 < last and hk[c + 1] < hk[c]:
            c += 1
        v = hv[c]
        hk[i] = hk[c]
        hv[i] = v
        pos[v] = i
        i = c
    if i != last:
        _sift_up(hk, hv, pos, i, hk[last], hv[last])


@njit(cache=True)
def clear_heap(hv, hsize, pos):
    """Forget the entries left in a heap (after a march stopped at ``stop_value``)."""
    for t in range(hsize):
        pos[hv[t]] = -1


# --------------------------------------------------------------------------- local solve
@njit(cache=True, inline="always", error_model="numpy")
def _frozen(yi, yj, si, sj, a, b, c):
    """Distance in pixels from the seed ``s`` in the metric ``[[a, b], [b, c]]``."""
    di = yi - si
    dj = yj - sj
    return np.sqrt(max(a * di * di + 2.0 * b * di * dj + c * dj * dj, 0.0))


@njit(cache=True, inline="always", error_model="numpy")
def _factor_corr(yi, yj, qi, qj, si, sj, a, b, c, spacing):
    """Source-factorisation correction of the difference ``U(y) - U(q)``.

    With ``t(x) = |x - s|_{H(s)}`` the exact distance to the seed ``s`` for the
    metric ``H(s) = [[a, b], [b, c]]`` frozen at the seed, the upwind difference
    is corrected by ``t(y) - t(q) - <∇t(y), y - q>`` (≤ 0, t is convex), which
    removes the O(h/r) error of the fronts' curvature near the seed; it
    vanishes for a plane wave. Scalars only: array arguments would cost
    reference counting in the innermost loop.
    """
    ai = yi - si
    aj = yj - sj
    gi = a * ai + b * aj
    gj = b * ai + c * aj
    ty2 = ai * gi + aj * gj
    if ty2 <= 0.0:
        return 0.0
    ty = np.sqrt(ty2)
    tq = _frozen(qi, qj, si, sj, a, b, c)
    return spacing * (ty - tq - (gi * (yi - qi) + gj * (yj - qj)) / ty)


@njit(cache=True, inline="always", error_model="numpy")
def _root(m0, w0, m1, w1, m2, w2):
    """Largest root of ``Σ w_k (U - m_k)_+² = 1`` for sorted ``m0 <= m1 <= m2``.

    Terms with ``w = 0`` are absent. (The labels come from the per-label
    solve where fronts meet, :func:`_solve_per_label`, not from this root.)
    """
    a = w0
    b = w0 * m0
    c = w0 * m0 * m0 - 1.0
    val = m0 + 1.0 / np.sqrt(w0)
    if w1 > 0.0 and val > m1:
        a += w1
        b += w1 * m1
        c += w1 * m1 * m1
        val = (b + np.sqrt(max(b * b - a * c, 0.0))) / a
        if w2 > 0.0 and val > m2:
            a += w2
            b += w2 * m2
            c += w2 * m2 * m2
            val = (b + np.sqrt(max(b * b - a * c, 0.0))) / a
    return val


# --------------------------------------------------------------------------- fallback edges
@njit(cache=True, inline="always", error_model="numpy")
def edge_tensor(offsets, yo, weights, yw):
    """``(d00, d01, d11, det)`` of ``D/h² = Σ w_k v_k v_kᵀ`` rebuilt from the stencil at ``y``.

    The 8-neighbour fallback edge ``e`` then costs ``sqrt(eᵀ (D/h²)⁻¹ e)`` =
    ``h |e|_H`` (:func:`edge_length`). Called for FALLBACK pixels only.
    """
    d00 = 0.0
    d01 = 0.0
    d11 = 0.0
    for k in range(3):
        v0 = offsets[yo, k, 0]
        v1 = offsets[yo, k, 1]
        d00 += weights[yw, k] * v0 * v0
        d01 += weights[yw, k] * v0 * v1
        d11 += weights[yw, k] * v1 * v1
    return d00, d01, d11, d00 * d11 - d01 * d01


@njit(cache=True, inline="always", error_model="numpy")
def edge_length(d00, d01, d11, det, ei, ej):
    """Length of the edge ``(ei, ej)`` in the tensor of :func:`edge_tensor` (the adjugate)."""
    return np.sqrt((d11 * ei * ei - 2.0 * d01 * ei * ej + d00 * ej * ej) / det)
