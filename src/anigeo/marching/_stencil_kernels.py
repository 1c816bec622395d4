"""Numba kernels that build the Selling stencils of a metric on a domain.

See docs/design.md, "Selling decomposition".

Per pixel: the obtuse superbase of ``D = H⁻¹`` and Selling's weights
(:func:`build_stencils`), the FALLBACK / NEARFB state bits where a stencil
leaves the grid or the domain, the offsets whose segment crosses a wall
(:func:`init_state`), and the reverse table the march reads
(:func:`build_reverse`). The state bits are those of :mod:`._kernels`, which
runs the march on these stencils. Nothing here checks its input.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._scheme import _NB8, FALLBACK, FAR, NEARFB, OUTSIDE, STATUS


# --------------------------------------------------------------------------- Selling
@njit(cache=True)
def _selling_one(d00, d01, d11, off, wts):
    """Obtuse superbase of ``D`` and Selling's decomposition ``D = Σ ρ_k v_k v_kᵀ``.

    Writes the offsets ``v_k`` (3x2) into ``off`` and ``ρ_k`` into ``wts``.
    Returns the number of reduction steps, or -1 if the reduction did not end.
    """
    a0, a1, b0, b1, c0, c1 = 1, 0, 0, 1, -1, -1
    tol = 1e-13 * (d00 + d11)
    steps = 0
    sbc = sac = 0.0
    while True:
        sab = a0 * (d00 * b0 + d01 * b1) + a1 * (d01 * b0 + d11 * b1)
        if sab > tol:
            # (a, b, c) <- (-a, b, a - b)
            c0, c1 = a0 - b0, a1 - b1
            a0, a1 = -a0, -a1
        else:
            sbc = b0 * (d00 * c0 + d01 * c1) + b1 * (d01 * c0 + d11 * c1)
            if sbc > tol:
                a0, a1 = b0 - c0, b1 - c1
                b0, b1 = -b0, -b1
            else:
                sac = a0 * (d00 * c0 + d01 * c1) + a1 * (d01 * c0 + d11 * c1)
                if sac > tol:
                    b0, b1 = a0 - c0, a1 - c1
                    a0, a1 = -a0, -a1
                else:
                    break
        steps += 1
        if steps > 200:
            return -1
    # The loop ends on a superbase whose three products it has just computed.
    # rho_k = -e_i.D.e_j for the pair (i, j) not containing k; v_k = e_k^perp
    wts[0] = max(0.0, -sbc)
    off[0, 0] = -a1
    off[0, 1] = a0
    wts[1] = max(0.0, -sac)
    off[1, 0] = -b1
    off[1, 1] = b0
    wts[2] = max(0.0, -sab)
    off[2, 0] = -c1
    off[2, 1] = c0
    return steps


@njit(cache=True, parallel=True)
def build_stencils(h00, h01, h11, spacing, offsets, weights, status):
    """Selling stencils of ``D = H⁻¹`` for every pixel (two threads).

    Parameters
    ----------
    h00, h01, h11 : float64 (n,)
        Metric components, flattened.
    spacing : float
        Grid step ``h``; the weights are ``ρ_k / h²`` so that the update solves
        ``Σ w_k (U - m_k)_+² = 1``.
    offsets : int8 (n, 3, 2), out
    weights : float32 (n, 3), out
    status : int8 (n,), out
        0 where the decomposition succeeded; 1 if the reduction did not end or
        an offset is longer than 127; 2 if ``Σ ρ_k v_k v_kᵀ`` misses ``D`` by
        more than 1e-9 relative.
    """
    n = h00.shape[0]
    inv_h2 = 1.0 / (spacing * spacing)
    nchunk = 64
    for c in prange(nchunk):
        off = np.empty((3, 2), dtype=np.int64)
        wts = np.empty(3)
        for p in range(c * n // nchunk, (c + 1) * n // nchunk):
            a, cc, b = h00[p], h01[p], h11[p]
            det = a * b - cc * cc
            d00, d01, d11 = b / det, -cc / det, a / det
            status[p] = 0
            if _selling_one(d00, d01, d11, off, wts) < 0:
                status[p] = 1
                continue
            r00 = 0.0
            r01 = 0.0
            r11 = 0.0
            for k in range(3):
                v0, v1 = off[k, 0], off[k, 1]
                if v0 > 127 or v0 < -127 or v1 > 127 or v1 < -127:
                    status[p] = 1
                r00 += wts[k] * v0 * v0
                r01 += wts[k] * v0 * v1
                r11 += wts[k] * v1 * v1
                offsets[p, k, 0] = v0
                offsets[p, k, 1] = v1
                weights[p, k] = wts[k] * inv_h2
            err = abs(r00 - d00) + 2.0 * abs(r01 - d01) + abs(r11 - d11)
            if err > 1e-9 * (d00 + d11):
                status[p] = 2


@njit(cache=True)
def all_offsets_equal(offsets):
    """Whether every pixel has the same three offsets (then one stencil serves all)."""
    n = offsets.shape[0]
    for p in range(1, n):
        for k in range(3):
            if offsets[p, k, 0] != offsets[0, k, 0] or offsets[p, k, 1] != offsets[0, k, 1]:
                return False
    return True


@njit(cache=True)
def longest_offset2(offsets):
    """Largest squared length of an offset, in pixels² (no per-pixel temporary)."""
    best = 0
    for p in range(offsets.shape[0]):
        for k in range(3):
            v0 = np.int64(offsets[p, k, 0])
            v1 = np.int64(offsets[p, k, 1])
            best = max(best, v0 * v0 + v1 * v1)
    return best


# --------------------------------------------------------------------------- state, reverse
@njit(cache=True, inline="always")
def _closed_in(x0, x1, inside, n0, n1):
    """Whether ``(x0, x1)`` lies in the closed unit square of a domain pixel."""
    ia = min(max(int(np.ceil(x0 - 0.5)), 0), n0 - 1)
    ib = min(max(int(np.floor(x0 + 0.5)), 0), n0 - 1)
    ja = min(max(int(np.ceil(x1 - 0.5)), 0), n1 - 1)
    jb = min(max(int(np.floor(x1 + 0.5)), 0), n1 - 1)
    return (
        inside[ia * n1 + ja] or inside[ia * n1 + jb] or inside[ib * n1 + ja] or inside[ib * n1 + jb]
    )


@njit(cache=True)
def _crosses_wall(i, j, di, dj, inside, n0, n1, sat):
    """Whether the segment from pixel ``(i, j)`` to ``(i + di, j + dj)`` leaves the domain.

    The domain is the union of its pixels' closed squares. A summed-area table
    of the outside pixels (``sat``) answers first whether the segment's box
    holds any, so only segments near a wall are sampled (at 1/8 px).
    """
    i0, i1 = min(i, i + di), max(i, i + di)
    j0, j1 = min(j, j + dj), max(j, j + dj)
    w = n1 + 1
    cnt = (
        sat[(i1 + 1) * w + j1 + 1]
        - sat[i0 * w + j1 + 1]
        - sat[(i1 + 1) * w + j0]
        + sat[i0 * w + j0]
    )
    if cnt == 0:
        return False
    k = int(np.ceil(8.0 * np.sqrt(di * di + dj * dj)))
    for t in range(1, k):
        f = t / k
        if not _closed_in(i + f * di, j + f * dj, inside, n0, n1):
            return True
    return False


@njit(cache=True)
def _state_row(
    i, n0, n1, inside, offsets, ostride, weights, wstride, state, blocked, walls, sat, reach
):  # fmt: skip
    """:func:`init_state` on row ``i`` without NEARFB; returns its pixels with a blocked offset."""
    nblocked = 0
    # Without walls a pixel farther than ``reach`` from the border keeps its
    # whole stencil in the domain: FAR, nothing blocked, no offset to test.
    far = not walls and reach <= i < n0 - reach
    for j in range(n1):
        p = i * n1 + j
        if far and reach <= j < n1 - reach:
            state[p] = FAR
            blocked[p] = 0
            continue
        blocked[p] = 0
        if not inside[p]:
            state[p] = OUTSIDE
            continue
        st = FAR
        po = p * ostride
        pw = p * wstride
        for k in range(3):
            if weights[pw, k] == 0.0:
                continue
            for s in range(2):
                sgn = 2 * s - 1
                di = sgn * offsets[po, k, 0]
                dj = sgn * offsets[po, k, 1]
                qi = i + di
                qj = j + dj
                if qi < 0 or qi >= n0 or qj < 0 or qj >= n1 or not inside[qi * n1 + qj]:
                    st = FAR | FALLBACK
                elif (
                    walls
                    and max(abs(di), abs(dj)) > 1
                    and _crosses_wall(i, j, di, dj, inside, n0, n1, sat)
                ):
                    st = FAR | FALLBACK
                    blocked[p] |= 1 << (2 * k + s)
        state[p] = st
        if blocked[p]:
            nblocked += 1
    return nblocked


@njit(cache=True)
def _nearfb_row(i, n0, n1, state, walls, reach):
    """NEARFB on row ``i``, gathered from the 8 neighbours (rows may run in parallel)."""
    # Without walls only pixels within ``reach`` of the border are FALLBACK.
    far = not walls and reach < i < n0 - 1 - reach
    for j in range(n1):
        if far and reach < j < n1 - 1 - reach:
            continue
        p = i * n1 + j
        if (state[p] & STATUS) == OUTSIDE:
            continue
        for t in range(8):
            qi = i + _NB8[t, 0]
            qj = j + _NB8[t, 1]
            if 0 <= qi < n0 and 0 <= qj < n1 and state[qi * n1 + qj] & FALLBACK:
                state[p] |= NEARFB
                break


@njit(cache=True, parallel=True)
def init_state(n0, n1, inside, offsets, ostride, weights, wstride, state, blocked, reach):
    """OUTSIDE/FAR per pixel, FALLBACK where a stencil leaves the domain, NEARFB around those.

    A stencil leaves the domain where an offset's end lies outside it, or where
    the straight segment to that end crosses an outside pixel (a wall thinner
    than the offset): ``blocked[p]`` gets bit ``2k + s`` for offset ``k`` and
    sign ``2s - 1``, and the march never reads that neighbour. Returns the
    number of pixels with a blocked offset. Rows run in parallel (two
    threads); without outside pixels no segment crosses a wall, and the
    summed-area table is not built. ``reach`` bounds ``|di|`` and ``|dj|``
    over the offsets of nonzero weight: without walls the pixels farther from
    the border need no test.
    """
    walls = not inside.all()
    w = n1 + 1
    sat = np.zeros((n0 + 1) * w if walls else 1, dtype=np.int32)
    if walls:
        for i in range(n0):
            row = 0
            for j in range(n1):
                row += 0 if inside[i * n1 + j] else 1
                sat[(i + 1) * w + j + 1] = sat[i * w + j + 1] + row
    nblocked = 0
    # prange indices are unsigned; a signed row keeps numba's index arithmetic integer.
    for i in prange(n0):
        nblocked += _state_row(
            np.int64(i),
            n0,
            n1,
            inside,
            offsets,
            ostride,
            weights,
            wstride,
            state,
            blocked,
            walls,
            sat,
            reach,
        )
    for i in prange(n0):
        _nearfb_row(np.int64(i), n0, n1, state, walls, reach)
    return nblocked


@njit(cache=True)
def offset_reach(tab):
    """Largest ``|di|`` or ``|dj|`` of the offsets ``tab`` (int8 (m, 2)), in pixels."""
    r = 0
    for q in range(tab.shape[0]):
        r = max(r, abs(np.int64(tab[q, 0])), abs(np.int64(tab[q, 1])))
    return r


@njit(cache=True)
def reverse_offsets(offsets, weights):
    """The distinct offsets ``y - x`` a reverse table can list, in increasing ``(di, dj)``.

    They are ``±v_k`` over the pixels' offsets of nonzero weight; int8 (m, 2).
    Sorted so that a reverse list read in table order is in increasing ``y``
    (``y = x + di n1 + dj``), the order :func:`build_reverse`'s CSR has.
    """
    seen = np.zeros(255 * 255, dtype=np.bool_)
    for p in range(offsets.shape[0]):
        for k in range(3):
            if weights[p, k] != 0.0:
                v0 = np.int64(offsets[p, k, 0])
                v1 = np.int64(offsets[p, k, 1])
                seen[(v0 + 127) * 255 + v1 + 127] = True
                seen[(127 - v0) * 255 + 127 - v1] = True
    m = 0
    for q in range(seen.shape[0]):
        m += seen[q]
    tab = np.empty((m, 2), dtype=np.int8)
    m = 0
    for q in range(seen.shape[0]):
        if seen[q]:
            tab[m, 0] = q // 255 - 127
            tab[m, 1] = q % 255 - 127
            m += 1
    return tab


@njit(cache=True)
def build_reverse(n0, n1, offsets, weights, state, blocked, bstride, rtab, walls):
    """Reverse stencils: for each pixel ``x``, the pixels ``y`` whose update reads ``x``.

    ``rtab`` is :func:`reverse_offsets`. With at most 64 of them the table is
    a bit mask per pixel (uint64, n): bit ``b`` of ``rmask[x]`` says that
    ``y = x + rtab[b]`` reads ``x``; one pass, 8 bytes per pixel. Otherwise it
    is CSR: row pointers (int32, n + 1) and the entries ``y - x`` as int8
    pairs in increasing ``y``, about 16 bytes per pixel. Returns ``(rmask,
    ptr, entries)`` with the unused ones empty. The 8-neighbour fallback is
    not listed here (the NEARFB bit covers it). ``walls``: whether the domain
    has outside pixels; without, a pixel farther than the offsets' reach from
    the border needs no test.
    """
    n = n0 * n1
    use_mask = rtab.shape[0] <= 64
    bit = np.zeros(255 * 255, dtype=np.int8)
    for b in range(rtab.shape[0] if use_mask else 0):
        bit[(np.int64(rtab[b, 0]) + 127) * 255 + np.int64(rtab[b, 1]) + 127] = b
    rmask = np.zeros(n if use_mask else 0, dtype=np.uint64)
    ptr = np.zeros(0 if use_mask else n + 1, dtype=np.int32)
    entries = np.empty((0, 2), dtype=np.int8)
    fill = np.empty(0, dtype=np.int32)
    reach = offset_reach(rtab)
    first, last = (2, 3) if use_mask else (0, 2)
    for phase in range(first, last):  # 0: count, 1: fill, 2: mask
        if phase == 1:
            for p in range(n):
                ptr[p + 1] += ptr[p]
            entries = np.empty((ptr[n], 2), dtype=np.int8)
            fill = ptr[:-1].copy()
        for i in range(n0):
            far = phase == 2 and not walls and reach <= i < n0 - reach
            for j in range(n1):
                y = i * n1 + j
                if far and reach <= j < n1 - reach:
                    # Every offset lands in the grid and the domain, none is blocked.
                    for t in range(6):
                        k = t >> 1
                        if weights[y, k] != 0.0:
                            sgn = 2 * (t & 1) - 1
                            di = sgn * np.int64(offsets[y, k, 0])
                            dj = sgn * np.int64(offsets[y, k, 1])
                            b = bit[(127 - di) * 255 + 127 - dj]
                            rmask[y + di * n1 + dj] |= np.uint64(1) << np.uint64(b)
                    continue
                if (state[y] & STATUS) == OUTSIDE:
                    continue
                for t in range(6):
                    k = t >> 1
                    if weights[y, k] == 0.0 or (blocked[y * bstride] >> t) & 1:
                        continue
                    sgn = 2 * (t & 1) - 1
                    di = sgn * np.int64(offsets[y, k, 0])
                    dj = sgn * np.int64(offsets[y, k, 1])
                    xi = i + di
                    xj = j + dj
                    if xi < 0 or xi >= n0 or xj < 0 or xj >= n1:
                        continue
                    x = xi * n1 + xj
                    if (state[x] & STATUS) == OUTSIDE:
                        continue
                    if phase == 2:
                        b = bit[(127 - di) * 255 + 127 - dj]
                        rmask[x] |= np.uint64(1) << np.uint64(b)
                    elif phase == 0:
                        ptr[x + 1] += 1
                    else:
                        e = fill[x]
                        entries[e, 0] = -di
                        entries[e, 1] = -dj
                        fill[x] = e + 1
    return rmask, ptr, entries
