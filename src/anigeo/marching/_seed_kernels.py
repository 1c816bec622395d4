"""Numba kernels of a march's start: the seeds' exact balls and the factorisation radius.

docs/design.md, "Seeds and their exact balls" and "Source factorisation".
Nothing here checks its input; pixels are addressed by their linear index
``p = i * n1 + j``.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def factoring_radius(si, sj, radius, tol, reach, n0, n1, h00, h01, h11, a, b, c):
    """Radius around the seed ``(si, sj)`` where source factorisation is consistent.

    The factorised scheme corrects each upwind difference by the second-order
    part of ``t(x) = |x - s|_A`` with ``A = [[a, b], [b, c]]`` the metric frozen
    at the seed. That correction is consistent only where the true distance
    minus ``t`` is smooth, i.e. where the metric stays close to ``A``: across a
    jump of the metric the frozen gradient can be far from unit length in the
    local metric and the corrected values go below the true distance (even
    negative). The radius is therefore the distance from the seed to the
    nearest pixel whose tensor ``B`` departs from ``A`` by more than ``tol``
    (largest ``|log λ|`` over the eigenvalues ``λ`` of ``A⁻¹B``), less
    ``reach``, the longest stencil offset, so that every neighbour a corrected
    update reads lies in that ball too; at most ``radius``, at least 0.
    """
    det_a = a * c - b * b
    # A^-1 = [[c, -b], [-b, a]] / det_a
    lim = radius + reach
    r = int(np.ceil(lim)) + 1
    best2 = lim * lim
    ci = int(np.floor(si + 0.5))
    cj = int(np.floor(sj + 0.5))
    for i in range(max(ci - r, 0), min(ci + r + 1, n0)):
        di = i - si
        for j in range(max(cj - r, 0), min(cj + r + 1, n1)):
            dj = j - sj
            e2 = di * di + dj * dj
            if e2 >= best2:
                continue
            p = i * n1 + j
            x0, x1, x2 = h00[p], h01[p], h11[p]
            # Eigenvalues of A^-1 B from its trace and determinant.
            tr = (c * x0 - 2.0 * b * x1 + a * x2) / det_a
            dt = (x0 * x2 - x1 * x1) / det_a
            disc = np.sqrt(max(0.25 * tr * tr - dt, 0.0))
            lmax = 0.5 * tr + disc
            lmin = 0.5 * tr - disc
            if lmin <= 0.0 or max(np.log(lmax), -np.log(lmin)) > tol:
                best2 = e2
    return min(radius, max(np.sqrt(best2) - reach, 0.0))


@njit(cache=True, inline="always")
def _ball_box(si, sj, radius, n0, n1):
    """``(ci, cj, r)``: the seed's nearest pixel and the half side of the box its ball fits in."""
    ci = min(max(int(np.floor(si + 0.5)), 0), n0 - 1)
    cj = min(max(int(np.floor(sj + 0.5)), 0), n1 - 1)
    return ci, cj, int(np.ceil(radius)) + 1


@njit(cache=True, inline="always")
def _ball_r2(si, sj, ci, cj, r, radius, tol, n0, n1, inside, h00, h01, h11):
    """Squared radius of the seed's ball (:func:`seed_pixels`)."""
    c = ci * n1 + cj
    a, b, d = h00[c], h01[c], h11[c]
    hn = np.sqrt(a * a + 2.0 * b * b + d * d)
    r2 = radius * radius
    for i in range(ci - r, ci + r + 1):
        for j in range(cj - r, cj + r + 1):
            di = i - si
            dj = j - sj
            e2 = di * di + dj * dj
            if e2 >= r2:
                continue
            bad = i < 0 or i >= n0 or j < 0 or j >= n1
            if not bad:
                p = i * n1 + j
                if not inside[p]:
                    bad = True
                else:
                    x0 = h00[p] - a
                    x1 = h01[p] - b
                    x2 = h11[p] - d
                    bad = np.sqrt(x0 * x0 + 2.0 * x1 * x1 + x2 * x2) > tol * hn
            if bad and not (i < 0 or i >= n0 or j < 0 or j >= n1):
                # The grid's own edge does not shrink the ball, and the 8 nearest
                # pixels always keep the frozen value, far better than a first
                # march step from a point.
                r2 = max(e2, 2.25)
    return r2


@njit(cache=True, inline="always")
def _ball_value(di, dj, a, b, d, spacing):
    """The frozen metric's distance of the offset ``(di, dj)`` from the seed."""
    return spacing * np.sqrt(max(a * di * di + 2.0 * b * di * dj + d * dj * dj, 0.0))


@njit(cache=True)
def seed_pixels(si, sj, radius, tol, n0, n1, inside, h00, h01, h11, spacing):
    """Pixels near the seed ``(si, sj)`` with the exact local distance.

    The local distance is ``h sqrt((x - s)ᵀ H (x - s))`` with ``H`` the tensor at
    the pixel nearest to the seed, which is always included. The ball has
    radius ``radius`` pixels, shrunk to stay clear of any pixel outside the
    domain (a wall must not be crossed in a straight line) and of any pixel
    whose tensor differs from ``H`` by more than ``tol`` (relative Frobenius
    norm), so that the frozen metric is only trusted where it holds, but never
    below 1.5 px.

    Returns ``(pix, val, radius)``, ``radius`` that of the ball in pixels.
    """
    side = 2 * (int(np.ceil(radius)) + 1) + 1
    pix = np.empty(side * side, dtype=np.int64)
    val = np.empty(side * side)
    cnt, r2 = _ball_entries(si, sj, radius, tol, n0, n1, inside, h00, h01, h11, spacing, pix, val)
    return pix[:cnt], val[:cnt], np.sqrt(r2)


@njit(cache=True, inline="always")
def _ball_entries(si, sj, radius, tol, n0, n1, inside, h00, h01, h11, spacing, pix, val):
    """:func:`seed_pixels` into ``pix, val`` (room for its box); returns ``(count, r2)``."""
    ci, cj, r = _ball_box(si, sj, radius, n0, n1)
    r2 = _ball_r2(si, sj, ci, cj, r, radius, tol, n0, n1, inside, h00, h01, h11)
    c = ci * n1 + cj
    a, b, d = h00[c], h01[c], h11[c]
    cnt = 0
    for i in range(max(ci - r, 0), min(ci + r + 1, n0)):
        for j in range(max(cj - r, 0), min(cj + r + 1, n1)):
            p = i * n1 + j
            di = i - si
            dj = j - sj
            if p != c and (di * di + dj * dj >= r2 or not inside[p]):
                continue
            pix[cnt] = p
            val[cnt] = _ball_value(di, dj, a, b, d, spacing)
            cnt += 1
    return cnt, r2


@njit(cache=True)
def all_seed_pixels(pts, first_label, radius, tol, n0, n1, inside, h00, h01, h11, spacing):
    """:func:`seed_pixels` of every seed ``pts[k]``, concatenated in seed order.

    Returns ``(pix, val, lab, radii)`` with ``lab`` the label ``first_label + k``
    of each entry's seed; one call instead of one per seed (the mesher's packed
    start has tens of thousands).
    """
    m = pts.shape[0]
    cap = 64 * m + 64
    pix = np.empty(cap, dtype=np.int64)
    val = np.empty(cap)
    lab = np.empty(cap, dtype=np.int32)
    radii = np.empty(m)
    side = 2 * (int(np.ceil(radius)) + 1) + 1
    bpix = np.empty(side * side, dtype=np.int64)  # one seed's entries, reused
    bval = np.empty(side * side)
    cnt = 0
    for k in range(m):
        nb, r2 = _ball_entries(
            pts[k, 0], pts[k, 1], radius, tol, n0, n1, inside, h00, h01, h11, spacing, bpix, bval
        )
        if cnt + nb > cap:
            cap = 2 * (cnt + nb)
            pix2, val2, lab2 = np.empty(cap, dtype=np.int64), np.empty(cap), np.empty(cap, np.int32)
            pix2[:cnt] = pix[:cnt]
            val2[:cnt] = val[:cnt]
            lab2[:cnt] = lab[:cnt]
            pix, val, lab = pix2, val2, lab2
        pix[cnt : cnt + nb] = bpix[:nb]
        val[cnt : cnt + nb] = bval[:nb]
        lab[cnt : cnt + nb] = first_label + k
        cnt += nb
        radii[k] = np.sqrt(r2)
    return pix[:cnt].copy(), val[:cnt].copy(), lab[:cnt].copy(), radii


@njit(cache=True)
def first_seed_pixels(
    pts, first_label, radius, tol, n0, n1, inside, h00, h01, h11, spacing, best, own
):
    """:func:`all_seed_pixels` less the claims a fresh march skips, which it never lists.

    The march keeps, of the entries claiming a pixel, the smallest value, ties
    to the first (the lower label), and skips the others, so they need not be
    listed nor sorted. ``best`` (float64, ``inf``) and ``own`` (int32, -1) are
    per-pixel scratch arrays (a fresh propagation's distances and labels),
    left as they were. The first pass keeps, per pixel, the smallest value
    and the first seed that gives it; the second walks each seed's box again
    and emits the pixels it holds, in the order :func:`all_seed_pixels` lists
    them. The skipped claims (on the mesher's packed start 1.7 times as many
    as the kept ones) are never written: that array, its growth and its
    fresh memory cost more than the second walk (docs/design.md, Meshing,
    "Cost"). Returns
    ``(pix, val, lab, radii)``: those of :func:`all_seed_pixels`, the skipped
    claims left out.
    """
    m = pts.shape[0]
    radii = np.empty(m)
    cnt = 0
    side = 2 * (int(np.ceil(radius)) + 1) + 1
    bpix = np.empty(side * side, dtype=np.int64)  # one seed's entries, reused
    bval = np.empty(side * side)
    for k in range(m):
        nb, r2 = _ball_entries(
            pts[k, 0], pts[k, 1], radius, tol, n0, n1, inside, h00, h01, h11, spacing, bpix, bval
        )
        radii[k] = np.sqrt(r2)
        for e in range(nb):
            p = bpix[e]
            if bval[e] < best[p]:
                if own[p] < 0:
                    cnt += 1
                best[p] = bval[e]
                own[p] = k
    pix = np.empty(cnt, dtype=np.int64)
    val = np.empty(cnt)
    lab = np.empty(cnt, dtype=np.int32)
    cnt = 0
    for k in range(m):
        # A pixel seed k holds lies in its ball: its box, in the same order, suffices.
        si, sj = pts[k, 0], pts[k, 1]
        ci, cj, r = _ball_box(si, sj, radius, n0, n1)
        for i in range(max(ci - r, 0), min(ci + r + 1, n0)):
            for j in range(max(cj - r, 0), min(cj + r + 1, n1)):
                p = i * n1 + j
                if own[p] == k:
                    pix[cnt] = p
                    val[cnt] = best[p]
                    lab[cnt] = first_label + k
                    cnt += 1
    for t in range(cnt):
        best[pix[t]] = np.inf
        own[pix[t]] = -1
    return pix, val, lab, radii


RADIX_BITS = 11  # 2,048 buckets: the counts and write heads stay in the L1 cache


@njit(cache=True)
def stable_argsort(val):
    """``np.argsort(val, kind="stable")`` of float64 ``val`` (m,), and ``val`` in that order.

    A least-significant-digit radix sort of the values' bit patterns, made
    monotone (sign bit set on non-negative values, all bits flipped on
    negative ones; -0.0 taken as +0.0, every NaN as one NaN placed last, as
    numpy places them), six passes of 11 bits, each stable, so ties keep
    their index order. A pass whose digit is the same for every entry is
    skipped. Returns ``(order int64 (m,), sorted float64 (m,))``.
    """
    m = val.shape[0]
    key = np.empty(m, dtype=np.uint64)
    sign = np.uint64(1) << np.uint64(63)
    bits = val.view(np.uint64)
    for t in range(m):
        v = val[t]
        if v == 0.0:
            k = sign
        elif v != v:
            k = np.uint64(0xFFFFFFFFFFFFFFFF)
        else:
            k = bits[t]
            k = ~k if k & sign else k | sign
        key[t] = k
    order = np.arange(m)
    key2 = np.empty(m, dtype=np.uint64)
    order2 = np.empty(m, dtype=np.int64)
    nb = 1 << RADIX_BITS
    mask = np.uint64(nb - 1)
    count = np.empty(nb, dtype=np.int64)
    for shift in range(0, 64, RADIX_BITS):
        sh = np.uint64(shift)
        count[:] = 0
        for t in range(m):
            count[(key[t] >> sh) & mask] += 1
        if m == 0 or count[(key[0] >> sh) & mask] == m:
            continue
        run = 0
        for d in range(nb):
            c = count[d]
            count[d] = run
            run += c
        for t in range(m):
            d = (key[t] >> sh) & mask
            w = count[d]
            count[d] = w + 1
            key2[w] = key[t]
            order2[w] = order[t]
        key, key2 = key2, key
        order, order2 = order2, order
    srt = np.empty(m)
    for t in range(m):
        srt[t] = val[order[t]]
    return order, srt
