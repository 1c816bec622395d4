"""Numba kernel of a full propagation: one march from the seeds on a fresh state.

docs/design.md, "Full propagations". Nothing here checks its input; pixels are
addressed by their linear index ``p = i * n1 + j`` and carry the state bits of
:mod:`._scheme`.

A full propagation accepts every pixel once, in increasing order, so an
accepted value is final and the values that reach a pixel arrive sorted. The
Selling update of :func:`._kernels.selling_update` then need not be redone
from all the neighbours at each arrival: the largest root of
``Σ w_k (U - m_k)_+² = 1`` is the one :func:`._scheme._root` finds when the
terms are added in increasing ``m_k``, which is the order they come in. Each
pixel in the front keeps that root's sums ``(a, b, c)``, its current root and
the offsets already seen in a *slot*; the first neighbour accepted along an
offset gives that offset's ``m_k`` (the second comes later, so it is not
smaller). One arrival costs a few reads of the pixel's own data instead of
reading the states and values of its six neighbours, and the numbers are
those of the general march (:func:`._kernels.march`) up to the order of a
sum when two values are equal.

The general update runs instead, at every arrival, where the incremental form
does not hold: on FALLBACK pixels (8-neighbour edges, blocked offsets), inside
a factorised seed ball (the corrected values do not arrive sorted), and, with
several seeds, on a pixel reached by two labels or from a pixel whose
per-label distance differs (VDIFF), where the label comes from the per-label
solve; such a pixel stays on the general update until it is accepted.
A seed pixel (the exact values of a seed's ball, SEEDPIX) is not such a
place: its start value is the slot's key, the terms arrive sorted as
anywhere else, and the key stays the smaller of the two, the general
update's ``min(old, cand)``; the slot's SEEDV flag keeps the SEEDPIX bit
until an arrival lowers the value. With many seeds close together (the
mesher's packed start) the balls cover most of the grid, and the general
update there made that march about twice as slow.

Slots are a dense pool ``0 .. nlive - 1`` (the heap holds slot numbers, so a
sift moves entries of the small pool, not of per-pixel arrays); ``slot[p]``
is the slot of a pixel in the front, -1 otherwise, so it is all -1 again when
the march ends, as the general march's position array must be.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._kernels import selling_update
from ._scheme import (
    _NB8,
    ACCEPTED,
    DONE,
    FALLBACK,
    HEAP_FULL,
    NEARFB,
    OUTSIDE,
    SEEDPIX,
    STATUS,
    STOPPED,
    TRIAL,
    VDIFF,
    _pop_root,
    _rev_next,
    _rev_start,
    _sift_up,
)

GENERAL = 8  # slot flag: this pixel takes the general update until accepted
SEEDV = 16  # slot flag: the slot's value is still a seed's exact start value (SEEDPIX)

# slot[p] below 0: no slot (the pixel is not in the front)
FREE = -1  # far, ordinary stencil
FREE_FB = -4  # far, FALLBACK pixel
DONE_PX = -2  # accepted
OUT_PX = -3  # outside the domain


@njit(cache=True, inline="always", error_model="numpy")
def _new_slot(y, key, flag, lab, slot, hk, hv, spos, spix, sacc, sflag, slab, hsize):
    """Put pixel ``y`` in the front with value ``key`` in slot ``hsize``; returns hsize + 1."""
    slot[y] = hsize
    spix[hsize] = y
    sflag[hsize] = flag
    slab[hsize] = lab
    sacc[hsize, 3] = np.inf
    _sift_up(hk, hv, spos, hsize, key, hsize)
    return hsize + 1


@njit(cache=True, inline="always")
def _keep_stencil(s, y, sacc, offsets, ostride, weights, wstride):
    """Copy pixel ``y``'s weights and offsets (as codes ``256 di + dj``) into slot ``s``."""
    for k in range(3):
        sacc[s, 4 + k] = weights[y * wstride, k]
        sacc[s, 7 + k] = np.float64(offsets[y * ostride, k, 0]) * 256.0 + offsets[y * ostride, k, 1]


@njit(cache=True)
def _grown(a, cap):
    b = np.empty((cap,) + a.shape[1:], dtype=a.dtype)
    b[: a.shape[0]] = a
    return b


@njit(cache=True, inline="always")
def _seed_bit(flag):
    """The SEEDPIX state bit of a slot with ``flag``: set while it holds a seed's value."""
    return SEEDPIX if flag & SEEDV else 0


@njit(cache=True, inline="always")
def _sync(s, key, dist, vdist, labels, state, spix, slab, sflag, multi):
    """Write an incremental slot's value, label and bits into the per-pixel arrays."""
    y = spix[s]
    dist[y] = key
    labels[y] = slab[s]
    if multi:
        vdist[y] = key
    state[y] = (state[y] & ~STATUS & ~VDIFF & ~SEEDPIX) | TRIAL | _seed_bit(sflag[s])


@njit(cache=True, error_model="numpy", nogil=True)
def march_full(
    n0,
    n1,
    dist,
    vdist,
    labels,
    state,
    slot,
    offsets,
    ostride,
    weights,
    wstride,
    rmask,
    rtab,
    rptr,
    rent,
    blocked,
    bstride,
    start_pix,
    start_val,
    start_lab,
    stop_value,
    seed_pos,
    seed_h,
    spacing,
    seed_r2,
    multi,
    rec,
):
    """Full propagation from ``start_pix`` on a fresh state (``dist = inf``, ``slot = -1``).

    ``multi`` says that several seeds may meet: without it ``vdist`` is not
    read nor written (pass ``dist``) and no pixel gets VDIFF, since a single
    seed's per-label distance is its distance. When ``rec`` is not empty the
    accepted pixels are written to it in order (the second-order pass sweeps
    it). The heap and the slot pool are allocated here and grow on demand.

    During the march ``slot`` also says what the per-pixel state would
    (FREE, FREE_FB, DONE_PX, OUT_PX), and a pixel on the incremental update
    keeps its value and label in its slot until it is accepted: an arrival
    reads two per-pixel arrays (``slot``, the stencil) and writes none.

    Returns
    -------
    (code, npop) : DONE or STOPPED, and the number of pixels accepted.
    """
    factor_on = False
    for k in range(seed_r2.shape[0]):
        if seed_r2[k] > 0.0:
            factor_on = True
    n = n0 * n1
    for p in range(n):
        sp = state[p]
        if (sp & STATUS) == OUTSIDE:
            slot[p] = OUT_PX
        elif sp & FALLBACK:
            slot[p] = FREE_FB
    cap = 4 * (n0 + n1) + 64 + 2 * start_pix.shape[0]
    hk = np.empty(cap)
    hv = np.empty(cap, dtype=np.int32)  # heap entries are slot numbers
    spos = np.empty(cap, dtype=np.int32)  # heap position of each slot
    spix = np.empty(cap, dtype=np.int64)  # pixel of each slot
    # a, b, c and the root (terms added in order), the weights, the offsets' codes
    sacc = np.empty((cap, 10))
    sflag = np.empty(cap, dtype=np.uint8)  # bit k: offset k seen; GENERAL
    slab = np.empty(cap, dtype=np.int32)  # label (of the first arrival)
    hsize = 0
    for t in range(start_pix.shape[0]):
        p = start_pix[t]
        v = start_val[t]
        if slot[p] == OUT_PX or not (v < dist[p]):
            continue
        # A seed pixel's arrays hold its value, as the general march has them.
        # Its arrivals still take the incremental update (SEEDV): the ball's
        # exact values are popped in order like any other, so they arrive
        # sorted, and the smaller of the start value and the root of the
        # terms seen so far is the general update's min(old, cand). Only a
        # FALLBACK pixel or a factorised run needs the general update there.
        dist[p] = v
        if multi:
            vdist[p] = v
        labels[p] = start_lab[t]
        state[p] = (state[p] & ~STATUS & ~VDIFF) | TRIAL | SEEDPIX
        s = slot[p]
        if s >= 0:
            slab[s] = start_lab[t]
            _sift_up(hk, hv, spos, spos[s], v, s)
        else:
            flag = GENERAL if factor_on or s == FREE_FB else SEEDV
            hsize = _new_slot(
                p, v, flag, start_lab[t], slot, hk, hv, spos, spix, sacc, sflag, slab, hsize
            )
            _keep_stencil(hsize - 1, p, sacc, offsets, ostride, weights, wstride)

    npop = 0
    while True:
        code, hsize, npop = _march_loop(
            n0,
            n1,
            dist,
            vdist,
            labels,
            state,
            slot,
            offsets,
            ostride,
            weights,
            wstride,
            rmask,
            rtab,
            rptr,
            rent,
            blocked,
            bstride,
            stop_value,
            seed_pos,
            seed_h,
            spacing,
            seed_r2,
            factor_on,
            multi,
            rec,
            hk,
            hv,
            spos,
            spix,
            sacc,
            sflag,
            slab,
            hsize,
            npop,
        )
        if code != HEAP_FULL:
            break
        cap = 2 * hk.shape[0]
        hk, hv, spos = _grown(hk, cap), _grown(hv, cap), _grown(spos, cap)
        spix = _grown(spix, cap)
        sacc, sflag, slab = _grown(sacc, cap), _grown(sflag, cap), _grown(slab, cap)
    for p in range(n):
        if slot[p] != FREE:
            slot[p] = FREE
    return (STOPPED if hsize > 0 else DONE), npop


@njit(cache=True, error_model="numpy")
def _march_loop(
    n0,
    n1,
    dist,
    vdist,
    labels,
    state,
    slot,
    offsets,
    ostride,
    weights,
    wstride,
    rmask,
    rtab,
    rptr,
    rent,
    blocked,
    bstride,
    stop_value,
    seed_pos,
    seed_h,
    spacing,
    seed_r2,
    factor_on,
    multi,
    rec,
    hk,
    hv,
    spos,
    spix,
    sacc,
    sflag,
    slab,
    hsize,
    npop,
):
    """The pops of :func:`march_full` until the front is empty, stopped, or the pool full.

    A function of its own so that no array is reassigned inside the loop (numba
    would count references on every iteration); returns ``(code, hsize, npop)``
    with code DONE, STOPPED or HEAP_FULL (nothing touched: grow and call again).
    """
    while hsize > 0:
        u = hk[0]
        sx = hv[0]
        x = spix[sx]
        if u > stop_value:
            for t in range(hsize):
                if not (sflag[t] & GENERAL):
                    _sync(t, hk[spos[t]], dist, vdist, labels, state, spix, slab, sflag, multi)
            return STOPPED, hsize, npop
        bits, base, nrev = _rev_start(x, rmask, rptr)
        sxs = state[x]
        nfb = 8 if sxs & NEARFB else 0
        if hsize + nrev + nfb > hk.shape[0]:
            return HEAP_FULL, hsize, npop
        fx = sflag[sx]
        lx = slab[sx]
        if fx & GENERAL:
            xvdiff = sxs & VDIFF
            state[x] = (sxs & ~STATUS) | ACCEPTED
        else:
            xvdiff = 0
            dist[x] = u
            labels[x] = lx
            if multi:
                vdist[x] = u
            state[x] = (sxs & ~STATUS & ~VDIFF & ~SEEDPIX) | ACCEPTED | _seed_bit(fx)
        _pop_root(hk, hv, spos, hsize)
        hsize -= 1
        # Free the slot: the last one moves into it, so the pool stays dense.
        slot[x] = DONE_PX
        if sx != hsize:
            spix[sx] = spix[hsize]
            spos[sx] = spos[hsize]
            sflag[sx] = sflag[hsize]
            slab[sx] = slab[hsize]
            for c in range(10):
                sacc[sx, c] = sacc[hsize, c]
            slot[spix[sx]] = sx
            hv[spos[sx]] = sx
        if rec.shape[0] > 0:
            rec[npop] = x
        npop += 1
        xi = x // n1
        xj = x - xi * n1
        for t in range(nrev + nfb):
            if t < nrev:
                di, dj, bits = _rev_next(bits, base, t, rmask, rtab, rent)
            else:
                di = _NB8[t - nrev, 0]
                dj = _NB8[t - nrev, 1]
            yi = xi + di
            yj = xj + dj
            if yi < 0 or yi >= n0 or yj < 0 or yj >= n1:
                continue
            y = yi * n1 + yj
            s = slot[y]
            if s == DONE_PX or s == OUT_PX:
                continue
            # An 8-neighbour edge only reaches a FALLBACK pixel; a Selling
            # neighbour also comes through the reverse table.
            general = s == FREE_FB or (s >= 0 and (sflag[s] & GENERAL) != 0)
            if t >= nrev and not (general and (state[y] & FALLBACK)):
                continue
            if not general and factor_on:
                if multi:
                    general = True
                else:
                    ei = yi - seed_pos[0, 0]
                    ej = yj - seed_pos[0, 1]
                    general = ei * ei + ej * ej <= seed_r2[0]
            if not general and multi:
                general = xvdiff != 0 or (s >= 0 and slab[s] != lx)
            old = hk[spos[s]] if s >= 0 else np.inf
            if general:
                if s >= 0 and not (sflag[s] & GENERAL):
                    # From here on the arrays hold this pixel's value.
                    _sync(s, old, dist, vdist, labels, state, spix, slab, sflag, multi)
                    sflag[s] |= GENERAL
                cand, vcand, lab = selling_update(
                    yi,
                    yj,
                    n0,
                    n1,
                    dist,
                    vdist,
                    labels,
                    state,
                    offsets,
                    ostride,
                    weights,
                    wstride,
                    blocked,
                    bstride,
                    factor_on,
                    seed_pos,
                    seed_h,
                    spacing,
                    seed_r2,
                )
                # The general march's test and write (docs/design.md, "Local updates").
                if cand < old * (1.0 - 1e-13) or (multi and vcand < vdist[y] * (1.0 - 1e-13)):
                    key = min(cand, old)
                    dist[y] = key
                    labels[y] = lab
                    ns = state[y] & ~STATUS
                    if key < old:
                        ns &= ~SEEDPIX
                    if multi:
                        vdist[y] = max(vcand, key)
                        if vdist[y] != key:
                            ns |= VDIFF
                        else:
                            ns &= ~VDIFF
                    state[y] = ns | TRIAL
                    if s >= 0:
                        slab[s] = lab
                        _sift_up(hk, hv, spos, spos[s], key, s)
                    else:
                        hsize = _new_slot(
                            y, key, GENERAL, lab, slot, hk, hv, spos, spix, sacc, sflag, slab, hsize
                        )
                continue
            # Incremental update: x is y's neighbour along offset k, and the
            # first one accepted along it gives m_k = U(x). A slot keeps its
            # pixel's stencil: later arrivals read the pool, not the arrays.
            k = 0
            if s >= 0:
                code = np.float64(di * 256 + dj)
                for kk in range(3):
                    ck = sacc[s, 7 + kk]
                    if ck == code or ck == -code:
                        k = kk
                        break
                w = sacc[s, 4 + k]
            else:
                yo = y * ostride
                for kk in range(3):
                    o0 = offsets[yo, kk, 0]
                    o1 = offsets[yo, kk, 1]
                    if (o0 == -di and o1 == -dj) or (o0 == di and o1 == dj):
                        k = kk
                        break
                w = np.float64(weights[y * wstride, k])
            if w == 0.0:  # a shared stencil's reverse table lists its zero-weight offset
                continue
            if s >= 0:
                f = sflag[s]
                if (f >> k) & 1:
                    continue
                sflag[s] = f | (1 << k)
                if f & 7 == 0:  # no term yet: a seed pixel
                    a = w
                    b = w * u
                    c = w * u * u - 1.0
                    val = u + 1.0 / np.sqrt(w)
                else:
                    val = sacc[s, 3]
                    if not (val > u):
                        continue
                    a = sacc[s, 0] + w
                    b = sacc[s, 1] + w * u
                    c = sacc[s, 2] + w * u * u
                    val = (b + np.sqrt(max(b * b - a * c, 0.0))) / a
                sacc[s, 0] = a
                sacc[s, 1] = b
                sacc[s, 2] = c
                sacc[s, 3] = val
                if val < old * (1.0 - 1e-13):
                    sflag[s] &= ~SEEDV
                    _sift_up(hk, hv, spos, spos[s], val, s)
            else:
                a = w
                b = w * u
                c = w * u * u - 1.0
                val = u + 1.0 / np.sqrt(w)
                hsize = _new_slot(
                    y, val, 1 << k, lx, slot, hk, hv, spos, spix, sacc, sflag, slab, hsize
                )
                s = hsize - 1
                sacc[s, 0] = a
                sacc[s, 1] = b
                sacc[s, 2] = c
                sacc[s, 3] = val
                _keep_stencil(s, y, sacc, offsets, ostride, weights, wstride)
    return DONE, hsize, npop
