"""Numba kernels of the mesh repair (:mod:`._cdt`): segment recovery and Lawson flips.

A triangulation is the triangle array ``T`` (M, 3) int64, rows changed in
place by flips, and a map from directed edges to triangles that behaves as a
Python ``dict`` keyed by ``(u, v)``, because the repair's output depends on
the map's iteration order (docs/design.md, Meshing, step 7 "Repair"):

- an open-addressing table (linear probing), one row ``(key, log position,
  triangle, flags)`` per key ``u * np_ + v`` (one cache line per probe): the
  log position is ``-1`` when the edge is absent, the flags (queued,
  constrained) serve the Lawson pass; keys are never removed, so no probe
  tombstones are needed;
- an append-only edge log: inserting an absent key appends, assigning to a
  present key keeps its position, deleting marks the entry dead. Walking the
  live entries of the log is walking the dict.

Counters live in ``cnt`` (keys used, log length) so that helpers can update
them; the tables grow (doubling) in the top-level loops only, before a flip.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_MIX = np.int64(-7046029254386353131)  # 2^64 / golden ratio, as int64
QUEUED = 1
CONSTRAINED = 2

# error codes of recover_segments
OK = 0
FLIP_LIMIT = 1
SEED_ON_EDGE = 2
NOT_INTERIOR = 3


@njit(cache=True)
def _slot(tab, key):
    mask = tab.shape[0] - 1
    h = key * _MIX
    i = (h ^ (h >> 29)) & mask
    while tab[i, 0] != -1 and tab[i, 0] != key:
        i = (i + 1) & mask
    return i


@njit(cache=True)
def _new_table(m):
    cap = 16
    while cap < 2 * m + 16:
        cap *= 2
    return np.full((cap, 4), -1, dtype=np.int64)


@njit(cache=True)
def _grow_table(tab):
    t2 = _new_table(tab.shape[0])
    for i in range(tab.shape[0]):
        if tab[i, 0] != -1:
            t2[_slot(t2, tab[i, 0])] = tab[i]
    return t2


@njit(cache=True)
def _grow_log(lu, lv, alive):
    m = lu.size
    lu2 = np.empty(2 * m, dtype=np.int64)
    lv2 = np.empty(2 * m, dtype=np.int64)
    al2 = np.zeros(2 * m, dtype=np.bool_)
    lu2[:m] = lu
    lv2[:m] = lv
    al2[:m] = alive
    return lu2, lv2, al2


@njit(cache=True)
def _key_slot(tab, cnt, key):
    """Slot of ``key``, inserted (absent from the dict, no flags) if new."""
    s = _slot(tab, key)
    if tab[s, 0] != key:
        tab[s, 0] = key
        tab[s, 1] = -1
        tab[s, 2] = 0
        tab[s, 3] = 0
        cnt[0] += 1
    return s


@njit(cache=True)
def _find(tab, np_, u, v):
    """Slot of the directed edge ``(u, v)`` if it is in the dict, else -1."""
    key = u * np_ + v
    s = _slot(tab, key)
    if tab[s, 0] == key and tab[s, 1] >= 0:
        return s
    return -1


@njit(cache=True)
def _set(tab, lu, lv, alive, cnt, np_, u, v, t):
    """``E[(u, v)] = t`` with dict semantics (a new key goes to the end)."""
    s = _key_slot(tab, cnt, u * np_ + v)
    if tab[s, 1] < 0:
        i = cnt[1]
        lu[i] = u
        lv[i] = v
        alive[i] = True
        tab[s, 1] = i
        cnt[1] = i + 1
    tab[s, 2] = t


@njit(cache=True)
def _delete(tab, alive, np_, u, v):
    s = _slot(tab, u * np_ + v)
    alive[tab[s, 1]] = False
    tab[s, 1] = -1


@njit(cache=True)
def _build(T, np_):
    m = T.shape[0]
    tab = _new_table(3 * m)
    size = max(3 * m, 16)
    lu = np.empty(size, dtype=np.int64)
    lv = np.empty(size, dtype=np.int64)
    alive = np.zeros(size, dtype=np.bool_)
    cnt = np.zeros(2, dtype=np.int64)
    for k in range(m):
        a, b, c = T[k, 0], T[k, 1], T[k, 2]
        _set(tab, lu, lv, alive, cnt, np_, a, b, k)
        _set(tab, lu, lv, alive, cnt, np_, b, c, k)
        _set(tab, lu, lv, alive, cnt, np_, c, a, k)
    return tab, lu, lv, alive, cnt


@njit(cache=True)
def _third(T, t, u, v):
    a, b, c = T[t, 0], T[t, 1], T[t, 2]
    if a != u and a != v:
        return a
    if b != u and b != v:
        return b
    return c


@njit(cache=True)
def _orient(X, a, b, c):
    return (X[b, 0] - X[a, 0]) * (X[c, 1] - X[a, 1]) - (X[b, 1] - X[a, 1]) * (X[c, 0] - X[a, 0])


@njit(cache=True)
def _crosses(X, p, q, a, b):
    """Whether segments ``p-q`` and ``a-b`` cross at a point interior to both."""
    if p == q or p == a or p == b or q == a or q == b or a == b:
        return False
    o1 = _orient(X, a, b, p)
    o2 = _orient(X, a, b, q)
    o3 = _orient(X, p, q, a)
    o4 = _orient(X, p, q, b)
    return o1 * o2 < 0 and o3 * o4 < 0


@njit(cache=True)
def _flip(X, T, tab, lu, lv, alive, cnt, np_, eps, u, v, t1, t2, w, x):
    """Replace the edge ``u-v`` of triangles ``t1 = (u, v, w)``, ``t2 = (v, u, x)``
    by ``w-x``; False (nothing changed) if the quadrilateral is not convex."""
    if _orient(X, w, u, x) <= eps or _orient(X, x, v, w) <= eps:
        return False
    _delete(tab, alive, np_, u, v)
    _delete(tab, alive, np_, v, u)
    T[t1, 0], T[t1, 1], T[t1, 2] = w, u, x
    T[t2, 0], T[t2, 1], T[t2, 2] = x, v, w
    _set(tab, lu, lv, alive, cnt, np_, w, u, t1)
    _set(tab, lu, lv, alive, cnt, np_, u, x, t1)
    _set(tab, lu, lv, alive, cnt, np_, x, w, t1)
    _set(tab, lu, lv, alive, cnt, np_, x, v, t2)
    _set(tab, lu, lv, alive, cnt, np_, v, w, t2)
    _set(tab, lu, lv, alive, cnt, np_, w, x, t2)
    return True


@njit(cache=True)
def recover_segments(X, T, seg_a, seg_b, eps):
    """Make each ``seg_a[k]-seg_b[k]`` an edge of ``T`` by Sloan's edge flips.

    Parameters
    ----------
    X : ndarray float64, shape (N, 2)
        Vertex coordinates (the mapped seeds and the four far points).
    T : ndarray int64, shape (M, 3)
        Counter-clockwise triangles; flipped in place.
    seg_a, seg_b : ndarray int64, shape (S,)
        Boundary edges, recovered in this order.
    eps : float
        Orientation threshold of a flip's convexity test (area units²).

    Returns
    -------
    flips : int
        Edge flips made.
    code : int
        ``OK``, or why segment ``k`` was not recovered: ``FLIP_LIMIT`` (the
        iteration bound ``50 × crossings + 1000`` was hit), ``SEED_ON_EDGE``
        (no crossing left, the edge still missing), ``NOT_INTERIOR`` (a
        crossing edge bounds one triangle only).
    k : int
        Index of the failed segment (``-1`` if none).
    """
    np_ = X.shape[0]
    tab, lu, lv, alive, cnt = _build(T, np_)
    qu = np.empty(1024, dtype=np.int64)
    qv = np.empty(1024, dtype=np.int64)
    flips = 0
    for k in range(seg_a.size):
        a, b = seg_a[k], seg_b[k]
        if _find(tab, np_, a, b) >= 0 or _find(tab, np_, b, a) >= 0:
            continue
        # The crossing edges in the dict's order: the order of the flips depends on it.
        nq = 0
        for i in range(cnt[1]):
            if alive[i]:
                u, v = lu[i], lv[i]
                if u < v and _crosses(X, u, v, a, b):
                    if nq == qu.size:
                        qu = np.concatenate((qu, np.empty(qu.size, dtype=np.int64)))
                        qv = np.concatenate((qv, np.empty(qv.size, dtype=np.int64)))
                    qu[nq] = u
                    qv[nq] = v
                    nq += 1
        limit = 50 * nq + 1000
        if qu.size < nq + limit + 1:
            # a FIFO with at most one push per iteration: no wrap-around needed
            qu2 = np.empty(nq + limit + 1, dtype=np.int64)
            qv2 = np.empty(nq + limit + 1, dtype=np.int64)
            qu2[:nq] = qu[:nq]
            qv2[:nq] = qv[:nq]
            qu, qv = qu2, qv2
        head = 0
        it = 0
        while head < nq:
            it += 1
            if it > limit:
                return flips, FLIP_LIMIT, k
            u, v = qu[head], qv[head]
            head += 1
            s1 = _find(tab, np_, u, v)
            if s1 < 0:
                continue
            s2 = _find(tab, np_, v, u)
            if s2 < 0:
                return flips, NOT_INTERIOR, k
            if 2 * cnt[0] + 16 > tab.shape[0]:
                tab = _grow_table(tab)
            if cnt[1] + 2 > lu.size:
                lu, lv, alive = _grow_log(lu, lv, alive)
            t1, t2 = tab[s1, 2], tab[s2, 2]
            w = _third(T, t1, u, v)
            x = _third(T, t2, u, v)
            if _flip(X, T, tab, lu, lv, alive, cnt, np_, eps, u, v, t1, t2, w, x):
                flips += 1
                if _crosses(X, w, x, a, b):
                    qu[nq] = w
                    qv[nq] = x
                    nq += 1
            else:
                qu[nq] = u
                qv[nq] = v
                nq += 1
        if _find(tab, np_, a, b) < 0 and _find(tab, np_, b, a) < 0:
            return flips, SEED_ON_EDGE, k
    return flips, OK, -1


@njit(cache=True)
def _push(tab, cnt, su, sv, ns, np_, a, b):
    """Queue the undirected edge ``a-b`` unless queued or constrained; new stack size."""
    lo, hi = min(a, b), max(a, b)
    s = _key_slot(tab, cnt, lo * np_ + hi)
    if tab[s, 3] == 0:
        tab[s, 3] = QUEUED
        su[ns] = lo
        sv[ns] = hi
        ns += 1
    return ns


@njit(cache=True)
def lawson_flips(P, T, H, con_a, con_b, eps, max_flip_factor):
    """Lawson flips of the unconstrained interior edges of ``T`` in the local metric.

    An edge ``u-v`` of triangles ``(u, v, w)`` and ``(v, u, q)`` is flipped when
    ``q`` lies inside the circumcircle of ``(u, v, w)`` measured in the mean of
    the four vertices' tensors (beyond ``1e-9`` of the determinant's scale).

    Parameters
    ----------
    P : ndarray float64, shape (N, 2)
        Vertex coordinates (physical ``(i, j)``).
    T : ndarray int64, shape (M, 3)
        Counter-clockwise triangles; flipped in place.
    H : ndarray float64, shape (N, 3)
        Metric ``(h00, h01, h11)`` at each vertex.
    con_a, con_b : ndarray int64, shape (S,)
        Constrained (boundary) edges, never flipped.
    eps : float
        Orientation threshold of a flip's convexity test (area units²).
    max_flip_factor : int
        Flips are capped at this many times the initial number of queued edges, plus 100.

    Returns
    -------
    flips : int
    capped : bool
        Whether the cap stopped the flips.
    """
    np_ = P.shape[0]
    tab, lu, lv, alive, cnt = _build(T, np_)
    for k in range(con_a.size):
        lo, hi = min(con_a[k], con_b[k]), max(con_a[k], con_b[k])
        if 2 * cnt[0] + 16 > tab.shape[0]:
            tab = _grow_table(tab)
        s = _key_slot(tab, cnt, lo * np_ + hi)
        tab[s, 3] = CONSTRAINED
    su = np.empty(max(cnt[1], 16), dtype=np.int64)
    sv = np.empty(max(cnt[1], 16), dtype=np.int64)
    ns = 0
    for i in range(cnt[1]):
        u, v = lu[i], lv[i]
        if u < v and _find(tab, np_, v, u) >= 0:
            s = _slot(tab, u * np_ + v)
            if tab[s, 3] == 0:
                tab[s, 3] = QUEUED
                su[ns] = u
                sv[ns] = v
                ns += 1
    cap = max_flip_factor * max(ns, 1) + 100
    flips = 0
    while ns > 0:
        ns -= 1
        u, v = su[ns], sv[ns]
        s = _slot(tab, u * np_ + v)
        tab[s, 3] &= ~QUEUED
        s1 = _find(tab, np_, u, v)
        s2 = _find(tab, np_, v, u)
        if s1 < 0 or s2 < 0:
            continue
        t1, t2 = tab[s1, 2], tab[s2, 2]
        w = _third(T, t1, u, v)
        q = _third(T, t2, u, v)
        # evaluated in the reference's order so that the results match bit for bit
        m00 = (H[u, 0] + H[v, 0] + H[w, 0] + H[q, 0]) / 4
        m01 = (H[u, 1] + H[v, 1] + H[w, 1] + H[q, 1]) / 4
        m11 = (H[u, 2] + H[v, 2] + H[w, 2] + H[q, 2]) / 4
        adx, ady = P[u, 0] - P[q, 0], P[u, 1] - P[q, 1]
        bdx, bdy = P[v, 0] - P[q, 0], P[v, 1] - P[q, 1]
        cdx, cdy = P[w, 0] - P[q, 0], P[w, 1] - P[q, 1]
        al = m00 * adx * adx + 2 * m01 * adx * ady + m11 * ady * ady
        bl = m00 * bdx * bdx + 2 * m01 * bdx * bdy + m11 * bdy * bdy
        cl = m00 * cdx * cdx + 2 * m01 * cdx * cdy + m11 * cdy * cdy
        det = (
            adx * (bdy * cl - cdy * bl) - ady * (bdx * cl - cdx * bl) + al * (bdx * cdy - bdy * cdx)
        )
        scale = (al + bl + cl) * (abs(adx * bdy - ady * bdx) + abs(bdx * cdy - bdy * cdx))
        if det <= 1e-9 * scale:
            continue
        if flips >= cap:
            return flips, True
        if 2 * cnt[0] + 16 > tab.shape[0]:
            tab = _grow_table(tab)
        if cnt[1] + 2 > lu.size:
            lu, lv, alive = _grow_log(lu, lv, alive)
        if ns + 4 > su.size:
            su = np.concatenate((su, np.empty(su.size, dtype=np.int64)))
            sv = np.concatenate((sv, np.empty(sv.size, dtype=np.int64)))
        if _flip(P, T, tab, lu, lv, alive, cnt, np_, eps, u, v, t1, t2, w, q):
            flips += 1
            ns = _push(tab, cnt, su, sv, ns, np_, w, u)
            ns = _push(tab, cnt, su, sv, ns, np_, u, q)
            ns = _push(tab, cnt, su, sv, ns, np_, q, v)
            ns = _push(tab, cnt, su, sv, ns, np_, v, w)
    return flips, False
