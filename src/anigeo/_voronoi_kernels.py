"""Numba kernels of the geodesic Voronoi diagram (DESIGN §4).

All arrays are flat (C order, linear index ``p = i * n1 + j``). A *candidate*
is what one small pixel pattern says about the diagram:

- an **edge candidate** is a pair of neighbouring pixels ``(p, q)`` carrying two
  labels ``a != b``: a point of the interface ``C_a ∩ C_b`` with its distance.
  Slot keys ``3 p + 0`` (``q = p + (1, 0)``), ``3 p + 1`` (``q = p + (0, 1)``),
  ``3 p + 2`` (the diagonal of the 2x2 block anchored at ``p``, only in blocks
  with three or more labels, so that every triangle's edges are edges);
- a **vertex candidate** is one of the two triangles into which the 2x2 block
  anchored at ``p`` (its top-left pixel) is split, when its three pixels carry
  three distinct labels. Slot keys ``2 p + 0`` and ``2 p + 1``.

Every candidate depends only on the pixels of the 4x4 window
``anchor + [-1, 2]²``, which is what makes incremental updates exact: after a
change, recomputing the anchors within 2 pixels of the changed pixels gives
bit-for-bit the candidates of a scan from scratch.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Floor of the one-sided slopes, as a share of the metric step length: a slope
# near zero (interface almost parallel to the level lines) would put the
# crossing anywhere on the segment.
_SLOPE_FLOOR = 0.25


@njit(cache=True)
def boundary_pixels(n0, n1, inside, out):
    """Mark domain pixels with a 4-neighbour outside the domain or off the grid."""
    for i in range(n0):
        for j in range(n1):
            p = i * n1 + j
            if not inside[p]:
                out[p] = False
                continue
            b = i == 0 or j == 0 or i == n0 - 1 or j == n1 - 1
            if not b:
                b = (
                    (not inside[p - n1])
                    or (not inside[p + n1])
                    or (not inside[p - 1])
                    or (not inside[p + 1])
                )
            out[p] = b


@njit(cache=True, inline="always")
def _valid(p, lab, dist):
    return lab[p] >= 0 and np.isfinite(dist[p])


@njit(cache=True, inline="always")
def _step_len(p, di, dj, h00, h01, h11, h):
    q = h00[p] * di * di + 2.0 * h01[p] * di * dj + h11[p] * dj * dj
    return h * np.sqrt(max(q, 0.0))


@njit(cache=True)
def crossing(pi, pj, qi, qj, n0, n1, lab, dist, h00, h01, h11, h):
    """Point of the segment ``p → q`` where the distances to the two labels meet.

    Along ``e = q - p`` each side's distance is extended linearly with its
    one-sided slope (backward difference inside its own cell, else the metric
    step length ``h |e|_H``); the crossing of the two lines is the point and
    its distance. The pair is put in a canonical order first, so that the
    result does not depend on which pixel is called ``p``.

    Returns
    -------
    (t, value, ci, cj)
        Parameter along the canonical segment, distance (physical units) and
        subpixel position.
    """
    if qi * n1 + qj < pi * n1 + pj:
        pi, pj, qi, qj = qi, qj, pi, pj
    di = qi - pi
    dj = qj - pj
    p = pi * n1 + pj
    q = qi * n1 + qj
    a = lab[p]
    b = lab[q]
    up = dist[p]
    uq = dist[q]
    sp = 0.5 * (_step_len(p, di, dj, h00, h01, h11, h) + _step_len(q, di, dj, h00, h01, h11, h))
    sa = sp
    mi = pi - di
    mj = pj - dj
    if 0 <= mi < n0 and 0 <= mj < n1:
        m = mi * n1 + mj
        if lab[m] == a and np.isfinite(dist[m]):
            sa = up - dist[m]
    sb = sp
    ri = qi + di
    rj = qj + dj
    if 0 <= ri < n0 and 0 <= rj < n1:
        r = ri * n1 + rj
        if lab[r] == b and np.isfinite(dist[r]):
            sb = uq - dist[r]
    lo = _SLOPE_FLOOR * sp
    sa = min(max(sa, lo), sp)
    sb = min(max(sb, lo), sp)
    t = (uq - up + sb) / (sa + sb)
    t = min(max(t, 0.0), 1.0)
    v = max(up + t * sa, uq + (1.0 - t) * sb)
    return t, v, pi + t * di, pj + t * dj


@njit(cache=True)
def scan(
    n0,
    n1,
    lab,
    dist,
    bnd,
    h00,
    h01,
    h11,
    h,
    anchors,
    full,
    start,
    ne,
    nv,
    ekey,
    ecode,
    ev,
    epi,
    epj,
    ebf,
    vkey,
    vcode,
    vv,
    vpi,
    vpj,
):
    """Edge and vertex candidates of the given anchor pixels, in a single pass.

    Scans ``anchors[start:]`` (with ``full``, every pixel ``start, start + 1,
    ...`` and ``anchors`` is not read), appending the candidates after the
    first ``ne`` edges and ``nv`` vertices of the output arrays. An anchor has
    at most 3 edge and 2 vertex candidates: the scan stops before an anchor
    that might not fit, so that the caller can grow the arrays and resume.

    Edge codes are ``a << 32 | b`` and vertex codes ``a << 42 | b << 21 | c``
    for the sorted labels; ``ebf`` flags edges with a boundary pixel.

    Returns
    -------
    (s, ne, nv) : first anchor not scanned (the anchor count when done) and the
    number of edge and vertex candidates written so far.
    """
    total = n0 * n1 if full else anchors.shape[0]
    cap_e = ekey.shape[0]
    cap_v = vkey.shape[0]
    bi = np.empty(4, np.int64)
    bj = np.empty(4, np.int64)
    bl = np.empty(4, np.int64)
    tri = np.empty(3, np.int64)
    # with ``full``, the row and column of anchor ``s``, stepped without a division
    fi = start // n1
    fj = start - fi * n1
    for s in range(start, total):
        if ne + 3 > cap_e or nv + 2 > cap_v:
            return s, ne, nv
        if full:
            p = s
            i = fi
            j = fj
            fj += 1
            if fj == n1:
                fj = 0
                fi += 1
        else:
            p = anchors[s]
            i = p // n1
            j = p - i * n1
        # Fast path: a 2x2 block of one label has no candidate (no edge from p,
        # at most one distinct label in the block).
        if i < n0 - 1 and j < n1 - 1:
            lp = lab[p]
            if lab[p + 1] == lp and lab[p + n1] == lp and lab[p + n1 + 1] == lp:
                continue
        pv = _valid(p, lab, dist)
        # -- the two 4-neighbour slots
        for d in range(2):
            qi = i + 1 - d
            qj = j + d
            if qi >= n0 or qj >= n1 or not pv:
                continue
            q = qi * n1 + qj
            if not _valid(q, lab, dist) or lab[q] == lab[p]:
                continue
            _, v, ci, cj = crossing(i, j, qi, qj, n0, n1, lab, dist, h00, h01, h11, h)
            a = np.int64(lab[p])
            b = np.int64(lab[q])
            ekey[ne] = 3 * p + d
            ecode[ne] = (min(a, b) << 32) | max(a, b)
            ev[ne] = v
            epi[ne] = ci
            epj[ne] = cj
            ebf[ne] = bnd[p] or bnd[q]
            ne += 1
        # -- the 2x2 block anchored here
        if i >= n0 - 1 or j >= n1 - 1:
            continue
        bi[0] = i
        bj[0] = j
        bi[1] = i
        bj[1] = j + 1
        bi[2] = i + 1
        bj[2] = j + 1
        bi[3] = i + 1
        bj[3] = j
        ndist = 0
        for c in range(4):
            r = bi[c] * n1 + bj[c]
            bl[c] = lab[r] if _valid(r, lab, dist) else -1
            if bl[c] >= 0:
                new = True
                for e in range(c):
                    if bl[e] == bl[c]:
                        new = False
                if new:
                    ndist += 1
        if ndist < 3:
            continue
        # Split the block along a diagonal whose two pixels are valid; with both
        # valid, along the one whose pixels are nearer their seeds: those two
        # cells reach the block centre first, so they are the ones that touch.
        v02 = bl[0] >= 0 and bl[2] >= 0
        v13 = bl[1] >= 0 and bl[3] >= 0
        if v02 and v13:
            u02 = dist[bi[0] * n1 + bj[0]] + dist[bi[2] * n1 + bj[2]]
            u13 = dist[bi[1] * n1 + bj[1]] + dist[bi[3] * n1 + bj[3]]
            diag = 0 if u02 <= u13 else 1
        elif v02:
            diag = 0
        else:
            diag = 1
        # diagonal edge candidate
        da = 0 if diag == 0 else 1
        db = 2 if diag == 0 else 3
        if bl[da] >= 0 and bl[db] >= 0 and bl[da] != bl[db]:
            _, v, ci, cj = crossing(
                bi[da], bj[da], bi[db], bj[db], n0, n1, lab, dist, h00, h01, h11, h
            )
            ekey[ne] = 3 * p + 2
            ecode[ne] = (min(bl[da], bl[db]) << 32) | max(bl[da], bl[db])
            ev[ne] = v
            epi[ne] = ci
            epj[ne] = cj
            ebf[ne] = bnd[bi[da] * n1 + bj[da]] or bnd[bi[db] * n1 + bj[db]]
            ne += 1
        # the two triangles of the split
        for t in range(2):
            if diag == 0:
                tri[0] = 0
                tri[1] = 1 + 2 * t  # (0, 1, 2) and (0, 3, 2)
                tri[2] = 2
            else:
                tri[0] = 1
                tri[1] = 2 * t  # (1, 0, 3) and (1, 2, 3)
                tri[2] = 3
            la = bl[tri[0]]
            lb = bl[tri[1]]
            lc = bl[tri[2]]
            if la < 0 or lb < 0 or lc < 0 or la == lb or lb == lc or la == lc:
                continue
            sv = 0.0
            si = 0.0
            sj = 0.0
            for e in range(3):
                x = tri[e]
                y = tri[(e + 1) % 3]
                _, v, ci, cj = crossing(
                    bi[x], bj[x], bi[y], bj[y], n0, n1, lab, dist, h00, h01, h11, h
                )
                sv += v
                si += ci
                sj += cj
            # sorted triple
            x0 = min(la, min(lb, lc))
            x2 = max(la, max(lb, lc))
            x1 = la + lb + lc - x0 - x2
            vkey[nv] = 2 * p + t
            vcode[nv] = (x0 << 42) | (x1 << 21) | x2
            vv[nv] = sv / 3.0
            vpi[nv] = si / 3.0
            vpj[nv] = sj / 3.0
            nv += 1
    return total, ne, nv


@njit(cache=True)
def diff_pixels(lab, dist, lab0, dist0, out):
    """Linear indices where ``(lab, dist)`` differs from the snapshot ``(lab0, dist0)``."""
    m = 0
    for p in range(lab.shape[0]):
        if lab[p] != lab0[p] or dist[p] != dist0[p]:
            out[m] = p
            m += 1
    return m


@njit(cache=True)
def dilate(n0, n1, pix, lo, hi, mark, out):
    """Pixels ``pix + [lo, hi]²`` (clipped to the grid), each once.

    ``mark`` (uint8, zero on entry) is reset to zero on return.
    """
    m = 0
    for s in range(pix.shape[0]):
        p = pix[s]
        i = p // n1
        j = p - i * n1
        for ii in range(max(i + lo, 0), min(i + hi + 1, n0)):
            for jj in range(max(j + lo, 0), min(j + hi + 1, n1)):
                r = ii * n1 + jj
                if mark[r] == 0:
                    mark[r] = 1
                    out[m] = r
                    m += 1
    for s in range(m):
        mark[out[s]] = 0
    return m


@njit(cache=True)
def block_max(n0, n1, dist, inside, bs, nb1, blocks, bmax, barg):
    """Largest distance of each listed ``bs x bs`` block; unreached domain pixels count as inf.

    Pixels outside the domain are skipped; a block without domain pixels gets
    ``-inf`` and argument ``-1``.
    """
    for s in range(blocks.shape[0]):
        b = blocks[s]
        bi = b // nb1
        bj = b - bi * nb1
        best = -np.inf
        arg = -1
        for i in range(bi * bs, min((bi + 1) * bs, n0)):
            for j in range(bj * bs, min((bj + 1) * bs, n1)):
                p = i * n1 + j
                if not inside[p]:
                    continue
                u = dist[p]
                if np.isnan(u):
                    continue
                if u > best:
                    best = u
                    arg = p
        bmax[b] = best
        barg[b] = arg


@njit(cache=True)
def touched_blocks(n1, pix, bs, nb1, mark, out):
    """Distinct block indices of the pixels ``pix``; ``mark`` is reset on return."""
    m = 0
    for s in range(pix.shape[0]):
        p = pix[s]
        i = p // n1
        j = p - i * n1
        b = (i // bs) * nb1 + j // bs
        if mark[b] == 0:
            mark[b] = 1
            out[m] = b
            m += 1
    for s in range(m):
        mark[out[s]] = 0
    return m
