"""Numba kernels of the second-order pass (docs/design.md, "Second order").

The first-order march (:mod:`._kernels`) decides the causal order: pixel ``q``
is upwind of ``y`` when ``U1(q) < U1(y)``. The second-order values ``U2`` are
computed once per pixel, in that order, from the ``U2`` of upwind neighbours
only. The pass is an explicit sweep over a directed acyclic graph (no heap, no
fixed point), so a local update that recomputes, in the same order, exactly
the pixels whose inputs changed equals a full sweep.

Along each Selling offset ``v`` of ``y``, with ``q = y + σv`` its best upwind
neighbour, the one-sided difference is the second-order
``(3 U(y) - 4 U(q) + U(q + σv)) / 2`` when ``q + σv`` is upwind of ``q``,
reached through a clear offset of ``q``'s own stencil, and the three values
are smooth (second difference at most ``tau`` times the
first); the first-order ``U(y) - U(q)`` otherwise. In the form the solver
takes, the second-order term is ``(9/4) ρ (U - m̃)²`` with
``m̃ = (4 U(q) - U(q + σv)) / 3``. Nothing here checks its input.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._scheme import (
    _NB8,
    FALLBACK,
    NEARFB,
    OUTSIDE,
    SEEDPIX,
    STATUS,
    _factor_corr,
    _frozen,
    _pop_root,
    _rev_next,
    _rev_start,
    _root,
    _sift_up,
    edge_length,
    edge_tensor,
)


@njit(cache=True, inline="always", error_model="numpy")
def _root3(m0, w0, m1, w1, m2, w2):
    """:func:`._kernels._root` of three (value, weight) pairs in any order; inf if none."""
    if m1 < m0:
        m0, m1, w0, w1 = m1, m0, w1, w0
    if m2 < m1:
        m1, m2, w1, w2 = m2, m1, w2, w1
        if m1 < m0:
            m0, m1, w0, w1 = m1, m0, w1, w0
    if m0 == np.inf:
        return np.inf
    if m1 == np.inf:
        w1 = 0.0
    if m2 == np.inf:
        w2 = 0.0
    return _root(m0, w0, m1, w1, m2, w2)


@njit(cache=True)
def second_order_mask(n0, n1, offsets, ostride, weights, wstride, state, blocked, bstride, mask):
    """Per pixel ``y``, bit ``2k + s``: the second-order term along ``σ v_k`` may be used.

    That is when ``q = y + σv`` and ``q2 = q + σv`` lie in the grid and the
    domain, ``y`` reads ``q`` through a clear offset, and ``q``'s own stencil
    holds ``±v`` through a clear offset too, so that the segment ``q``-``q2``
    stays in the domain and a local update finds ``y`` two reverse steps away
    from ``q2`` (:func:`resweep`). Built once per stencil: the sweep then reads
    one byte at ``y`` instead of ``q``'s stencil.
    """
    for y in range(n0 * n1):
        mask[y] = 0
        if (state[y] & STATUS) == OUTSIDE:
            continue
        yi = y // n1
        yj = y - yi * n1
        yo = y * ostride
        yw = y * wstride
        for k in range(3):
            if weights[yw, k] == 0.0:
                continue
            for s in range(2):
                if (blocked[y * bstride] >> (2 * k + s)) & 1:
                    continue
                sgn = 2 * s - 1
                di = sgn * offsets[yo, k, 0]
                dj = sgn * offsets[yo, k, 1]
                qi = yi + di
                qj = yj + dj
                q2i = qi + di
                q2j = qj + dj
                if not (0 <= qi < n0 and 0 <= qj < n1 and 0 <= q2i < n0 and 0 <= q2j < n1):
                    continue
                q = qi * n1 + qj
                q2 = q2i * n1 + q2j
                if (state[q] & STATUS) == OUTSIDE or (state[q2] & STATUS) == OUTSIDE:
                    continue
                qo = q * ostride
                qw = q * wstride
                bit = -1
                for kk in range(3):
                    if weights[qw, kk] == 0.0:
                        continue
                    if offsets[qo, kk, 0] == di and offsets[qo, kk, 1] == dj:
                        bit = 2 * kk + 1
                    elif offsets[qo, kk, 0] == -di and offsets[qo, kk, 1] == -dj:
                        bit = 2 * kk
                if bit >= 0 and not ((blocked[q * bstride] >> bit) & 1):
                    mask[y] |= 1 << (2 * k + s)


@njit(cache=True, inline="always", error_model="numpy")
def _smooth(m2, m, d0, v1, tau):
    """``m̃`` if the second difference along the offset is small, else inf."""
    if m2 == np.inf:
        return np.inf
    d1 = v1 - m  # first-order estimate of U(y) - U(q)
    if d1 <= 0.0 or abs(d1 - d0) > tau * max(d1, d0):
        return np.inf
    return m2


@njit(cache=True, error_model="numpy")
def update_pixels(
    pixels, n0, n1, dist1, dist2, labels, state, offsets, ostride, weights, wstride,
    blocked, bstride, mask, tau, seed_pos, seed_h, spacing, seed_r2,
):  # fmt: skip
    """Second-order values ``U2`` of ``pixels``, in that order, from upwind ``U2``.

    One function body, no helper taking arrays: a call passing arrays costs
    reference counting on every pixel.
    """
    for t in range(pixels.shape[0]):
        y = pixels[t]
        sy = state[y]
        u1y = dist1[y]
        if (sy & STATUS) == OUTSIDE or not (u1y < np.inf) or (sy & SEEDPIX):
            dist2[y] = u1y
            continue
        yi = y // n1
        yj = y - yi * n1
        yo = y * ostride
        yw = y * wstride
        inner = not (sy & FALLBACK)
        blk = 0 if inner else blocked[y * bstride]
        lab = labels[y]
        fac = False
        si = 0.0
        sj = 0.0
        ha = 0.0
        hb = 0.0
        hc = 0.0
        ty = 0.0
        gi = 0.0
        gj = 0.0
        if lab >= 0 and seed_r2[lab] > 0.0:
            si = seed_pos[lab, 0]
            sj = seed_pos[lab, 1]
            if (yi - si) ** 2 + (yj - sj) ** 2 <= seed_r2[lab]:
                ha = seed_h[lab, 0]
                hb = seed_h[lab, 1]
                hc = seed_h[lab, 2]
                ty = _frozen(yi, yj, si, sj, ha, hb, hc)
                if ty > 0.0:
                    fac = True
                    gi = (ha * (yi - si) + hb * (yj - sj)) / ty
                    gj = (hb * (yi - si) + hc * (yj - sj)) / ty
        # Per offset k: first-order m_k, second-order m~_k (inf if unusable) and
        # the first difference U(q) - U(q2) behind it.
        a0, b0, c0 = np.inf, np.inf, 0.0
        a1, b1, c1 = np.inf, np.inf, 0.0
        a2, b2, c2 = np.inf, np.inf, 0.0
        for k in range(3):
            if weights[yw, k] == 0.0:
                continue
            best = np.inf
            bs = 0
            bsbit = 0
            bq = -1
            for s in range(2):
                sgn = 2 * s - 1
                qi = yi + sgn * offsets[yo, k, 0]
                qj = yj + sgn * offsets[yo, k, 1]
                if not inner and (
                    qi < 0 or qi >= n0 or qj < 0 or qj >= n1 or (blk >> (2 * k + s)) & 1
                ):
                    continue
                q = qi * n1 + qj
                if not (dist1[q] < u1y):  # finite: inside the domain
                    continue
                uq = dist2[q]
                if fac:
                    uq += _factor_corr(yi, yj, qi, qj, si, sj, ha, hb, hc, spacing)
                if uq < best:
                    best = uq
                    bs = sgn
                    bsbit = s
                    bq = q
            if bq < 0:
                continue
            m2 = np.inf
            dd = 0.0
            di = bs * offsets[yo, k, 0]
            dj = bs * offsets[yo, k, 1]
            qi = yi + di
            qj = yj + dj
            q2i = qi + di
            q2j = qj + dj
            # Dist1 finite implies inside the domain: no state read for q2.
            q2 = q2i * n1 + q2j
            usable = (
                (mask[y] >> (2 * k + bsbit)) & 1
                and dist1[q2] < dist1[bq]
                and dist2[q2] <= dist2[bq]
            )
            if usable:
                u2 = dist2[q2]
                uq = dist2[bq]
                dd = uq - u2
                if fac:
                    tq = _frozen(qi, qj, si, sj, ha, hb, hc)
                    tq2 = _frozen(q2i, q2j, si, sj, ha, hb, hc)
                    # The first order's correction, for the second-order difference:
                    # its value on the frozen distance t less t's exact derivative.
                    cc = spacing * (0.5 * (3.0 * ty - 4.0 * tq + tq2) + (gi * di + gj * dj))
                    m2 = (4.0 * uq - u2 + 2.0 * cc) / 3.0
                else:
                    m2 = (4.0 * uq - u2) / 3.0
            if k == 0:
                a0, b0, c0 = best, m2, dd
            elif k == 1:
                a1, b1, c1 = best, m2, dd
            else:
                a2, b2, c2 = best, m2, dd
        w0 = np.float64(weights[yw, 0])
        w1 = np.float64(weights[yw, 1])
        w2 = np.float64(weights[yw, 2])
        val = _root3(a0, w0, a1, w1, a2, w2)
        if b0 < np.inf or b1 < np.inf or b2 < np.inf:
            # Second differences against first ones, with the first-order value
            # at y: order 2 only where U is smooth at the stencil's scale.
            b0 = _smooth(b0, a0, c0, val, tau)
            b1 = _smooth(b1, a1, c1, val, tau)
            b2 = _smooth(b2, a2, c2, val, tau)
            if b0 < np.inf or b1 < np.inf or b2 < np.inf:
                val = _root3(
                    b0 if b0 < np.inf else a0,
                    2.25 * w0 if b0 < np.inf else w0,
                    b1 if b1 < np.inf else a1,
                    2.25 * w1 if b1 < np.inf else w1,
                    b2 if b2 < np.inf else a2,
                    2.25 * w2 if b2 < np.inf else w2,
                )
        if sy & FALLBACK:
            # The march's 8-neighbour edges, read from U2: where the long stencil
            # leaves the domain they may be the only upwind neighbours.
            d00, d01, d11, det = edge_tensor(offsets, yo, weights, yw)
            for tt in range(8):
                ei = _NB8[tt, 0]
                ej = _NB8[tt, 1]
                qi = yi + ei
                qj = yj + ej
                if qi < 0 or qi >= n0 or qj < 0 or qj >= n1:
                    continue
                q = qi * n1 + qj
                if (state[q] & STATUS) == OUTSIDE or not (dist1[q] < u1y):
                    continue
                c8 = dist2[q] + edge_length(d00, d01, d11, det, ei, ej)
                if c8 < val:
                    val = c8
        dist2[y] = max(val, 0.0) if val < np.inf else u1y


@njit(cache=True, inline="always")
def _push_dependents(
    y, n0, n1, dist1, state, rmask, rtab, rptr, rent, hk, hv, pos, hsize, done, ndone
):  # fmt: skip
    """Queue the pixels whose second-order update may read ``y``.

    They are ``y``'s reverse neighbours ``y + d`` and ``y + 2d`` (``d`` from the
    reverse table: a second-order term of ``z`` reads ``q2 = y`` only through
    ``q = z + σv`` whose own stencil holds ``v``, so ``q`` is a reverse neighbour
    of ``y`` and ``z = y + 2(q - y)``), and the 8-neighbours that use the
    fallback edges. Returns ``(hsize, ndone, ok)``; ``ok`` is False, with
    nothing queued, when the heap or ``done`` has no room.
    """
    yi = y // n1
    yj = y - yi * n1
    bits0, base, nrev = _rev_start(y, rmask, rptr)
    bits = bits0
    u = dist1[y]
    nfb = 8 if state[y] & NEARFB else 0
    if hsize + 2 * nrev + nfb > hk.shape[0] or ndone + 2 * nrev + nfb > done.shape[0]:
        return hsize, ndone, False
    for t in range(2 * nrev + nfb):
        if t < 2 * nrev:
            mult = 1 + (t >= nrev)
            if t == nrev:  # the second pass, at two offsets
                bits = bits0
            di, dj, bits = _rev_next(bits, base, t - nrev if t >= nrev else t, rmask, rtab, rent)
            zi = yi + mult * di
            zj = yj + mult * dj
        else:
            zi = yi + _NB8[t - 2 * nrev, 0]
            zj = yj + _NB8[t - 2 * nrev, 1]
        if zi < 0 or zi >= n0 or zj < 0 or zj >= n1:
            continue
        z = zi * n1 + zj
        if t >= 2 * nrev and not (state[z] & FALLBACK):
            continue
        if (state[z] & STATUS) == OUTSIDE or not (u < dist1[z]) or pos[z] != -1:
            continue
        _sift_up(hk, hv, pos, hsize, dist1[z], z)
        hsize += 1
        done[ndone] = z
        ndone += 1
    return hsize, ndone, True


@njit(cache=True, error_model="numpy")
def resweep(
    changed, n0, n1, dist1, dist2, labels, state, offsets, ostride, weights, wstride,
    blocked, bstride, mask, tau, seed_pos, seed_h, spacing, seed_r2, rmask, rtab,
    rptr, rent, hk, hv, pos, done, log_idx, log_val,
):  # fmt: skip
    """Recompute ``U2`` after a local first-order update that changed ``changed``.

    The pixels are recomputed in increasing ``U1``: the changed ones, those
    that read a changed pixel, and, transitively, those that read a pixel whose
    ``U2`` changed; the result equals a full :func:`sweep`. ``pos`` must be -1
    everywhere and is left so; ``done`` marks queued pixels (one slot per queued
    pixel). Each pixel whose ``U2`` changed is logged with its old value.
    Returns ``(nlog, ok)``; ``ok`` is False when ``hk`` / ``done`` / the log
    are too small (nothing is then left changed, the caller grows them and
    calls again).
    """
    hsize = 0
    ndone = 0
    nlog = 0
    ok = True
    one = np.empty(1, dtype=np.int64)
    for t in range(changed.shape[0]):
        y = changed[t]
        if pos[y] != -1 or (state[y] & STATUS) == OUTSIDE:
            continue
        if hsize + 1 > hk.shape[0] or ndone + 1 > done.shape[0]:
            ok = False
            break
        _sift_up(hk, hv, pos, hsize, dist1[y], y)
        hsize += 1
        done[ndone] = y
        ndone += 1
    # Every changed pixel's dependents, even where its U2 does not change: its
    # new U1 may make it upwind of them.
    for t in range(changed.shape[0]):
        y = changed[t]
        if not ok:
            break
        if (state[y] & STATUS) == OUTSIDE:
            continue
        hsize, ndone, ok = _push_dependents(
            y, n0, n1, dist1, state, rmask, rtab, rptr, rent, hk, hv, pos, hsize, done, ndone
        )
    while ok and hsize > 0:
        y = hv[0]
        _pop_root(hk, hv, pos, hsize)
        hsize -= 1
        pos[y] = -2  # popped: never queued again in this run
        old = dist2[y]
        one[0] = y
        update_pixels(
            one, n0, n1, dist1, dist2, labels, state, offsets, ostride, weights, wstride,
            blocked, bstride, mask, tau, seed_pos, seed_h, spacing, seed_r2,
        )  # fmt: skip
        if dist2[y] != old:
            if nlog >= log_idx.shape[0]:
                dist2[y] = old
                ok = False
                break
            log_idx[nlog] = y
            log_val[nlog] = old
            nlog += 1
            hsize, ndone, ok = _push_dependents(
                y, n0, n1, dist1, state, rmask, rtab, rptr, rent, hk, hv, pos, hsize, done, ndone
            )
    for t in range(ndone):
        pos[done[t]] = -1
    if not ok:
        for t in range(nlog - 1, -1, -1):
            dist2[log_idx[t]] = log_val[t]
        return 0, False
    return nlog, True
