"""Numba kernels of the geodesic Voronoi diagram (docs/design.md, "Voronoi diagram").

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


@njit(cache=True, inline="always")
def _row(p, n1, inv):
    """``p // n1`` for ``p >= 0`` through a float product (an integer division is slow)."""
    i = np.int64(p * inv)
    if i * n1 > p:
        i -= 1
    elif (i + 1) * n1 <= p:
        i += 1
    return i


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
    # (written as selects rather than branches: these conditions are data
    # dependent and mispredicted often)
    mi = pi - di
    mj = pj - dj
    inb = (mi >= 0) & (mi < n0) & (mj >= 0) & (mj < n1)
    m = mi * n1 + mj if inb else p
    dm = dist[m]
    sa = up - dm if inb & (lab[m] == a) & np.isfinite(dm) else sp
    ri = qi + di
    rj = qj + dj
    inb = (ri >= 0) & (ri < n0) & (rj >= 0) & (rj < n1)
    r = ri * n1 + rj if inb else q
    dr = dist[r]
    sb = uq - dr if inb & (lab[r] == b) & np.isfinite(dr) else sp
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
    inv = 1.0 / n1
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
            i = _row(p, n1, inv)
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
    inv = 1.0 / n1
    for s in range(pix.shape[0]):
        p = pix[s]
        i = _row(p, n1, inv)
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


# --------------------------------------------------------------------------- candidate stores
# A store holds the candidates of one kind (edges, boundary edges or vertices)
# and the best candidate of each group (seed pair or triple, by its code): the
# smallest value, ties to the smallest slot key (NaN values last, as a sort
# would put them). Everything is in a few arrays, so that updates run here:
#
# - candidates ``ci`` (int64, shape (cap, 4): columns KEY, GID, NXT, PRV) and
#   ``cf`` (float64, (cap, 3): VAL, PI, PJ), a row per candidate so that a
#   candidate is one cache line; each group's members form a doubly-linked list through
#   NXT/PRV; a free candidate has GID -1 and NXT links the free list;
# - ``slot`` (int32): candidate of each slot key, or -1;
# - groups ``grp`` (int64, (gcap, 5): G_CODE, G_HEAD, G_BEST, G_COUNT, G_MARK);
#   a free group's G_HEAD links the free list of group ids;
# - ``htab`` (int64, (hcap, 2): code, group id): open addressing with linear
#   probing, code -1 for an empty entry, at most half full;
# - ``meta`` (int64): counters below;
# - ``order``: the group ids sorted by code (what ``best()`` lists).
KEY = 0
GID = 1
NXT = 2
PRV = 3
VAL = 0
PI = 1
PJ = 2
G_CODE = 0
G_HEAD = 1
G_BEST = 2
G_COUNT = 3
G_MARK = 4
M_ALIVE = 0  # live candidates
M_FREE = 1  # head of the free list of candidates, or -1
M_TOP = 2  # candidate ids in use or freed are below this
M_GROUPS = 3  # live groups
M_GFREE = 4  # head of the free list of group ids, or -1
M_GTOP = 5  # group ids in use or freed are below this
N_META = 6
# group marks during an update
_CLEAN = 0
_DIRTY = 1  # its best candidate was removed: recompute from its list
_NEW = 2  # created by this update
_DEAD = 3  # emptied by this update

_FIB = np.uint64(0x9E3779B97F4A7C15)


@njit(cache=True, inline="always")
def _hash(code, shift):
    return np.int64((np.uint64(code) * _FIB) >> np.uint64(shift))


@njit(cache=True)
def _hash_shift(cap):
    bits = 0
    while (1 << bits) < cap:
        bits += 1
    return 64 - bits


@njit(cache=True)
def _hash_find(htab, code, shift):
    """Entry holding ``code``, or ``-1 - e`` with ``e`` the empty entry where it would go."""
    mask = htab.shape[0] - 1
    e = _hash(code, shift)
    while True:
        k = htab[e, 0]
        if k == code:
            return e
        if k < 0:
            return -1 - e
        e = (e + 1) & mask


@njit(cache=True)
def _hash_delete(htab, e, shift):
    """Empty entry ``e``, shifting back the entries of its probe run (no tombstones)."""
    mask = htab.shape[0] - 1
    i = e
    j = e
    while True:
        j = (j + 1) & mask
        k = htab[j, 0]
        if k < 0:
            break
        home = _hash(k, shift)
        # the entry at j may move to i unless its home lies cyclically in (i, j]
        if i <= j:
            move = home <= i or home > j
        else:
            move = home <= i and home > j
        if move:
            htab[i, 0] = k
            htab[i, 1] = htab[j, 1]
            i = j
    htab[i, 0] = -1


@njit(cache=True)
def _hash_resize(htab, cap):
    new = np.full((cap, 2), -1, np.int64)
    shift = _hash_shift(cap)
    for e in range(htab.shape[0]):
        k = htab[e, 0]
        if k >= 0:
            f = -1 - _hash_find(new, k, shift)
            new[f, 0] = k
            new[f, 1] = htab[e, 1]
    return new


@njit(cache=True, inline="always")
def _better(v, k, bv, bk):
    """Whether (value v, key k) comes before (bv, bk): smaller value, NaN last, then key."""
    if v < bv:
        return True
    if v == bv:
        return k < bk
    if bv != bv:  # bv is NaN
        return v == v or k < bk
    return False


@njit(cache=True)
def store_reset(ci, slot, htab, meta):
    """Empty the store, in time proportional to its size (not to the slot count)."""
    for c in range(meta[M_TOP]):
        if ci[c, GID] >= 0:
            slot[ci[c, KEY]] = -1
    htab[:, 0] = -1
    meta[:] = 0
    meta[M_FREE] = -1
    meta[M_GFREE] = -1


@njit(cache=True)
def store_update(
    anchors,
    per,
    ckey,
    ccode,
    cval,
    cpi,
    cpj,
    cmask,
    use_mask,
    m,
    ci,
    cf,
    slot,
    grp,
    htab,
    meta,
    order,
):
    """Replace the candidates of ``anchors`` by the new ones; keep each group's best.

    Drops the candidates of slots ``per * a + d`` (``d < per``) of every anchor
    ``a``, then adds ``ckey[t], ccode[t], ...`` for ``t < m`` (only where
    ``cmask`` with ``use_mask``), whose keys must be among those slots. Only
    the groups that lost their best candidate are scanned again. ``ci`` and
    ``cf`` must have room for the live candidates plus the new ones; ``grp``
    and ``htab`` grow here when needed.

    Returns
    -------
    (grp, htab, order) : possibly new arrays; ``order`` lists the live group
    ids by increasing code.
    """
    shift = _hash_shift(htab.shape[0])
    # -- 1. drop the old candidates
    dirty = np.empty(meta[M_GROUPS], np.int64)
    nd = 0
    for s in range(anchors.shape[0]):
        base = per * anchors[s]
        for d in range(per):
            c = slot[base + d]
            if c < 0:
                continue
            slot[base + d] = -1
            g = ci[c, GID]
            nx = ci[c, NXT]
            pv = ci[c, PRV]
            if pv >= 0:
                ci[pv, NXT] = nx
            else:
                grp[g, G_HEAD] = nx
            if nx >= 0:
                ci[nx, PRV] = pv
            grp[g, G_COUNT] -= 1
            if grp[g, G_BEST] == c and grp[g, G_MARK] == _CLEAN:
                grp[g, G_MARK] = _DIRTY
                dirty[nd] = g
                nd += 1
            ci[c, GID] = -1
            ci[c, NXT] = meta[M_FREE]
            meta[M_FREE] = c
            meta[M_ALIVE] -= 1
    # -- 2. add the new ones
    fresh = np.empty(m, np.int64)
    nf = 0
    for t in range(m):
        if use_mask and not cmask[t]:
            continue
        code = ccode[t]
        key = ckey[t]
        if slot[key] >= 0:
            raise ValueError("store_update: a new candidate's slot is taken")
        e = _hash_find(htab, code, shift)
        if e >= 0:
            g = htab[e, 1]
        else:
            if 2 * (meta[M_GROUPS] + 1) > htab.shape[0]:
                htab = _hash_resize(htab, 2 * htab.shape[0])
                shift = _hash_shift(htab.shape[0])
                e = _hash_find(htab, code, shift)
            g = meta[M_GFREE]
            if g >= 0:
                meta[M_GFREE] = grp[g, G_HEAD]
            else:
                g = meta[M_GTOP]
                if g == grp.shape[0]:
                    new = np.empty((2 * g + 16, grp.shape[1]), np.int64)
                    new[:g] = grp
                    grp = new
                meta[M_GTOP] = g + 1
            htab[-1 - e, 0] = code
            htab[-1 - e, 1] = g
            grp[g, G_CODE] = code
            grp[g, G_HEAD] = -1
            grp[g, G_BEST] = -1
            grp[g, G_COUNT] = 0
            grp[g, G_MARK] = _NEW
            meta[M_GROUPS] += 1
            fresh[nf] = g
            nf += 1
        c = meta[M_FREE]
        if c >= 0:
            meta[M_FREE] = ci[c, NXT]
        else:
            c = meta[M_TOP]
            meta[M_TOP] = c + 1
        hd = grp[g, G_HEAD]
        ci[c, KEY] = key
        ci[c, GID] = g
        ci[c, NXT] = hd
        ci[c, PRV] = -1
        if hd >= 0:
            ci[hd, PRV] = c
        grp[g, G_HEAD] = c
        grp[g, G_COUNT] += 1
        v = cval[t]
        cf[c, VAL] = v
        cf[c, PI] = cpi[t]
        cf[c, PJ] = cpj[t]
        slot[key] = c
        meta[M_ALIVE] += 1
        if grp[g, G_MARK] != _DIRTY:
            b = grp[g, G_BEST]
            if b < 0 or _better(v, key, cf[b, VAL], ci[b, KEY]):
                grp[g, G_BEST] = c
    # -- 3. groups that lost their best: drop them if empty, else rescan them
    ndead = 0
    for x in range(nd):
        g = dirty[x]
        if grp[g, G_COUNT] == 0:
            _hash_delete(htab, _hash_find(htab, grp[g, G_CODE], shift), shift)
            grp[g, G_MARK] = _DEAD
            grp[g, G_BEST] = -1
            meta[M_GROUPS] -= 1
            ndead += 1
            continue
        c = grp[g, G_HEAD]
        b = c
        while c >= 0:
            if _better(cf[c, VAL], ci[c, KEY], cf[b, VAL], ci[b, KEY]):
                b = c
            c = ci[c, NXT]
        grp[g, G_BEST] = b
        grp[g, G_MARK] = _CLEAN
    # -- 4. groups created or dropped: merge them into the order by code
    if nf or ndead:
        fc = np.empty(nf, np.int64)
        for x in range(nf):
            fc[x] = grp[fresh[x], G_CODE]
        fo = np.argsort(fc)
        out = np.empty(meta[M_GROUPS], np.int64)
        a = 0
        f = 0
        w = 0
        na = order.shape[0]
        while True:
            while a < na and grp[order[a], G_MARK] == _DEAD:
                a += 1
            if a < na and f < nf:
                if grp[order[a], G_CODE] < fc[fo[f]]:
                    out[w] = order[a]
                    a += 1
                else:
                    out[w] = fresh[fo[f]]
                    f += 1
            elif a < na:
                out[w] = order[a]
                a += 1
            elif f < nf:
                out[w] = fresh[fo[f]]
                f += 1
            else:
                break
            w += 1
        order = out
        for x in range(nf):
            grp[fresh[x], G_MARK] = _CLEAN
        for x in range(nd):
            g = dirty[x]
            if grp[g, G_MARK] == _DEAD:
                grp[g, G_MARK] = _CLEAN
                grp[g, G_HEAD] = meta[M_GFREE]
                meta[M_GFREE] = g
    return grp, htab, order


@njit(cache=True)
def store_best(grp, order, best_code, best_idx):
    """Code and best candidate of each group, in ``order``."""
    for x in range(order.shape[0]):
        g = order[x]
        best_code[x] = grp[g, G_CODE]
        best_idx[x] = grp[g, G_BEST]


@njit(cache=True)
def apply_changes(changed, lab, dist, lab0, dist0, bnd, bcount):
    """Copy the changed pixels into the snapshot ``(lab0, dist0)``; keep per-label boundary counts.

    ``bcount`` must have an entry for every label of ``lab`` and ``lab0`` at the
    changed boundary pixels.
    """
    for s in range(changed.shape[0]):
        p = changed[s]
        if bnd[p]:
            a = lab0[p]
            b = lab[p]
            if a >= 0:
                bcount[a] -= 1
            if b >= 0:
                bcount[b] += 1
        lab0[p] = lab[p]
        dist0[p] = dist[p]


@njit(cache=True)
def max_label(pix, lab, lab0):
    """Largest label of ``lab`` and ``lab0`` at ``pix`` (-1 when none)."""
    top = -1
    for s in range(pix.shape[0]):
        p = pix[s]
        top = max(top, lab[p], lab0[p])
    return top
