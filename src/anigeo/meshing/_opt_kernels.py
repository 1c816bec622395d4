"""Numba kernels of the mesh optimisation (quality flips and metric smoothing).

Points are in pixel coordinates ``(i, j)``; the metric is the grid's, sampled
bilinearly and scaled so that a target edge has length 1. A triangle's
quality is ``Q = 4√3 sqrt(det M) area / Σ l²`` with ``M`` the metric at its
centroid (the measure of :func:`anigeo.mesh_quality`). Every move keeps every
triangle positively oriented, so a valid triangulation stays valid.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SQRT3_4 = 4.0 * math.sqrt(3.0)
#: A boundary slide may take a chord this share of the chord bound from the
#: curve, or as far as the farther of its two chords was (tuned on the horse).
SLIDE_TOL = 0.75


@njit(cache=True, inline="always")
def _metric_at(H, x, y):
    """Bilinear ``(h00, h01, h11)`` of the grid metric ``H`` at pixel ``(x, y)``.

    ``H`` is ``(h00, h01, h11, c)``: the metric's (n0, n1) components and the
    factor ``c`` they are scaled by, applied to each sample before it is
    weighted (the same numbers as a scaled copy of the grid, without one).
    """
    A0, A1, A2, sc = H
    n0, n1 = A0.shape[0], A0.shape[1]
    x = min(max(x, 0.0), n0 - 1.0)
    y = min(max(y, 0.0), n1 - 1.0)
    i = min(int(x), n0 - 2) if n0 > 1 else 0
    j = min(int(y), n1 - 2) if n1 > 1 else 0
    fx = x - i if n0 > 1 else 0.0
    fy = y - j if n1 > 1 else 0.0
    i1 = i + 1 if n0 > 1 else i
    j1 = j + 1 if n1 > 1 else j
    w00 = (1 - fx) * (1 - fy)
    w01 = (1 - fx) * fy
    w10 = fx * (1 - fy)
    w11 = fx * fy
    a = (
        w00 * (A0[i, j] * sc)
        + w01 * (A0[i, j1] * sc)
        + w10 * (A0[i1, j] * sc)
        + w11 * (A0[i1, j1] * sc)
    )
    b = (
        w00 * (A1[i, j] * sc)
        + w01 * (A1[i, j1] * sc)
        + w10 * (A1[i1, j] * sc)
        + w11 * (A1[i1, j1] * sc)
    )
    c = (
        w00 * (A2[i, j] * sc)
        + w01 * (A2[i, j1] * sc)
        + w10 * (A2[i1, j] * sc)
        + w11 * (A2[i1, j1] * sc)
    )
    return a, b, c


@njit(cache=True)
def _quality(H, ax, ay, bx, by, cx, cy):
    """Metric quality Q of triangle (a, b, c); <= 0 when it is not counter-clockwise."""
    area2 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    if area2 <= 0.0:
        return area2  # a negative number: any valid triangle is better
    m0, m1, m2 = _metric_at(H, (ax + bx + cx) / 3.0, (ay + by + cy) / 3.0)
    det = m0 * m2 - m1 * m1
    if det <= 0.0:
        return 0.0
    s = 0.0
    ux, uy = bx - ax, by - ay
    s += m0 * ux * ux + 2.0 * m1 * ux * uy + m2 * uy * uy
    ux, uy = cx - bx, cy - by
    s += m0 * ux * ux + 2.0 * m1 * ux * uy + m2 * uy * uy
    ux, uy = ax - cx, ay - cy
    s += m0 * ux * ux + 2.0 * m1 * ux * uy + m2 * uy * uy
    return SQRT3_4 * math.sqrt(det) * 0.5 * area2 / s


@njit(cache=True)
def _tri_q(P, H, T, t):
    a, b, c = T[t, 0], T[t, 1], T[t, 2]
    return _quality(H, P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1])


@njit(cache=True)
def neighbours(T, n_points):
    """``Nb[t, k]``: the triangle across the edge of ``t`` opposite its vertex ``k`` (-1: none)."""
    m = T.shape[0]
    keys = np.empty(3 * m, dtype=np.int64)
    for t in range(m):
        for k in range(3):
            u, v = T[t, (k + 1) % 3], T[t, (k + 2) % 3]
            lo, hi = min(u, v), max(u, v)
            keys[3 * t + k] = lo * n_points + hi
    order = np.argsort(keys)
    Nb = -np.ones((m, 3), dtype=np.int64)
    r = 0
    while r < 3 * m - 1:
        e0, e1 = order[r], order[r + 1]
        if keys[e0] == keys[e1]:
            Nb[e0 // 3, e0 % 3] = e1 // 3
            Nb[e1 // 3, e1 % 3] = e0 // 3
            r += 2
        else:
            r += 1
    return Nb


@njit(cache=True)
def _slot(T, t, u, v):
    """Local index of the vertex of ``t`` opposite the edge ``{u, v}`` (-1 if absent)."""
    for k in range(3):
        a, b = T[t, (k + 1) % 3], T[t, (k + 2) % 3]
        if (a == u and b == v) or (a == v and b == u):
            return k
    return -1


@njit(cache=True)
def stamps(m, n):
    """Fresh version stamps of :func:`optimise` for ``m`` triangles and ``n`` points.

    ``(tver (m,), vver (n,), fail (m, 3), seen (3, n), clock (1,), tq (m,),
    tqs (m,))``: a
    triangle's ``tver`` and a point's ``vver`` take the next ``clock`` when the
    triangle, or one of the triangles around the point, flips or has a point
    moved; ``fail[t, k]`` is the clock at which the flip of edge ``k`` of
    ``t`` was last refused and ``seen[p, v]`` the one at which pass ``p``
    (smoothing, max-min, max-mean) last left ``v`` where it was; ``tq[t]``
    is the Q of ``t`` computed at clock ``tqs[t]`` (for the flips). A decision
    depends only on the triangles it reads, so one whose stamp is not older
    than those triangles' (or the star's) would be taken again the same way:
    :func:`flip_pass` and the point passes skip it (docs/design.md, Meshing).
    """
    tver = np.zeros(m, dtype=np.int64)
    vver = np.zeros(n, dtype=np.int64)
    fail = -np.ones((m, 3), dtype=np.int64)
    seen = -np.ones((3, n), dtype=np.int64)
    clock = np.zeros(1, dtype=np.int64)
    tq = np.zeros(m)
    tqs = -np.ones(m, dtype=np.int64)
    return tver, vver, fail, seen, clock, tq, tqs


@njit(cache=True)
def _tri_q_kept(P, H, T, t, st, skip):
    """:func:`_tri_q`, kept in ``st`` until ``t`` changes (with ``skip``)."""
    tver, clock, tq, tqs = st[0], st[4], st[5], st[6]
    if not skip:
        return _tri_q(P, H, T, t)
    if tqs[t] < tver[t]:
        tq[t] = _tri_q(P, H, T, t)
        tqs[t] = clock[0]
    return tq[t]


@njit(cache=True)
def _touch_star(T, ptr, idx, sl, st, v, q_new):
    """Stamp the triangles around ``v`` and their points after ``v`` moved.

    ``q_new``: the triangles' Q at the new position, in star order (the
    move's own evaluation), kept for the flips (:func:`_tri_q_kept`).
    """
    tver, vver, clock, tq, tqs = st[0], st[1], st[4], st[5], st[6]
    clock[0] += 1
    c = clock[0]
    for r in range(ptr[v], ptr[v + 1]):
        t = idx[r]
        tver[t] = c
        tq[t] = q_new[r - ptr[v]]
        tqs[t] = c
        for k in range(3):
            vver[T[t, k]] = c
    # _constrain of a boundary neighbour reads v's position and arc length
    # (a boundary edge of the star already, stamped here for any loop shape)
    prv, nxt = sl[2], sl[3]
    if prv[v] >= 0:
        vver[prv[v]] = c
    if nxt[v] >= 0:
        vver[nxt[v]] = c


@njit(cache=True)
def flip_pass(P, H, T, Nb, max_sweeps, st, skip):
    """Flip interior edges while the smaller Q of the two triangles grows. Returns flips.

    ``st``: the :func:`stamps`, kept up to date; with ``skip``, an edge whose
    flip was refused since its two triangles last changed is not tried again
    (the same flips, in the same order, as without).
    """
    m = T.shape[0]
    flips = 0
    tver, vver, fail, clock, tq, tqs = st[0], st[1], st[2], st[4], st[5], st[6]
    for _sweep in range(max_sweeps):
        changed = 0
        for t in range(m):
            for k in range(3):
                s = Nb[t, k]
                if s < 0 or s < t:
                    continue
                if skip and fail[t, k] >= tver[t] and fail[t, k] >= tver[s]:
                    continue
                w, u, v = T[t, k], T[t, (k + 1) % 3], T[t, (k + 2) % 3]
                ks = _slot(T, s, u, v)
                if ks < 0:
                    continue
                x = T[s, ks]
                q_old = min(_tri_q_kept(P, H, T, t, st, skip), _tri_q_kept(P, H, T, s, st, skip))
                q1 = _quality(H, P[w, 0], P[w, 1], P[u, 0], P[u, 1], P[x, 0], P[x, 1])
                if q1 <= q_old * (1.0 + 1e-9):
                    fail[t, k] = clock[0]
                    continue
                q2 = _quality(H, P[x, 0], P[x, 1], P[v, 0], P[v, 1], P[w, 0], P[w, 1])
                if min(q1, q2) <= q_old * (1.0 + 1e-9) or min(q1, q2) <= 0.0:
                    fail[t, k] = clock[0]
                    continue
                # outer neighbours before the flip
                n_tv = Nb[t, (k + 2) % 3]  # across (w, u): opposite v in t
                n_tu = Nb[t, (k + 1) % 3]  # across (v, w): opposite u in t
                n_su = Nb[s, (ks + 2) % 3] if T[s, (ks + 2) % 3] == u else Nb[s, (ks + 1) % 3]
                n_sv = Nb[s, (ks + 1) % 3] if T[s, (ks + 1) % 3] == v else Nb[s, (ks + 2) % 3]
                # t' = (w, u, x), s' = (x, v, w)
                T[t, 0], T[t, 1], T[t, 2] = w, u, x
                T[s, 0], T[s, 1], T[s, 2] = x, v, w
                Nb[t, 0], Nb[t, 1], Nb[t, 2] = n_sv, s, n_tv
                Nb[s, 0], Nb[s, 1], Nb[s, 2] = n_tu, t, n_su
                if n_sv >= 0:
                    j = _slot(T, n_sv, u, x)
                    Nb[n_sv, j] = t
                if n_tu >= 0:
                    j = _slot(T, n_tu, v, w)
                    Nb[n_tu, j] = s
                clock[0] += 1
                tver[t] = clock[0]
                tver[s] = clock[0]
                # q1, q2 are t' and s' with their corners in T's new order
                tq[t], tqs[t] = q1, clock[0]
                tq[s], tqs[s] = q2, clock[0]
                vver[w] = clock[0]
                vver[u] = clock[0]
                vver[v] = clock[0]
                vver[x] = clock[0]
                changed += 1
                break  # t changed: its other edges are seen in the next sweep
        flips += changed
        if changed == 0:
            break
    return flips


@njit(cache=True)
def _incidence(T, n_points):
    cnt = np.zeros(n_points + 1, dtype=np.int64)
    for t in range(T.shape[0]):
        for k in range(3):
            cnt[T[t, k] + 1] += 1
    for v in range(n_points):
        cnt[v + 1] += cnt[v]
    ptr = cnt.copy()
    idx = np.empty(3 * T.shape[0], dtype=np.int64)
    fill = cnt[:-1].copy()
    for t in range(T.shape[0]):
        for k in range(3):
            v = T[t, k]
            idx[fill[v]] = t
            fill[v] += 1
    return ptr, idx


@njit(cache=True)
def _gather(P, T, ptr, idx, v, xy, slot):
    """The star of ``v`` copied out: ``xy[r]`` its triangle ``r``'s corners, ``slot[r]`` v's.

    ``xy`` (degree, 6) holds ``(ax, ay, bx, by, cx, cy)`` in the triangle's own
    vertex order, so that :func:`_local_q` passes :func:`_quality` the same
    numbers at every candidate position without reading ``T`` and ``P``
    again.
    """
    for r in range(ptr[v + 1] - ptr[v]):
        t = idx[ptr[v] + r]
        for k in range(3):
            w = T[t, k]
            if w == v:
                slot[r] = k
            xy[r, 2 * k] = P[w, 0]
            xy[r, 2 * k + 1] = P[w, 1]


@njit(cache=True)
def _star_now(P, H, ptr, idx, v, xy, slot, deg, st, skip):
    """``(min Q, mean Q)`` of the star of ``v`` where ``v`` is (:func:`_gather` copied it out).

    With ``skip``, each triangle's Q is read from ``st`` where it is kept and
    kept there otherwise (:func:`_tri_q_kept`): the same numbers, as the
    same corners in the same order, without the metric reads; the mean is
    summed in star order. It reads the copied star rather than calling
    :func:`_tri_q_kept` on ``T`` and ``P``: that was 1.25× the optimiser's
    time on case b at s = 8 (three alternating in-process pairs).
    """
    tver, clock, tq, tqs = st[0], st[4], st[5], st[6]
    qmin = 1e300
    qsum = 0.0
    px, py = P[v, 0], P[v, 1]
    for r in range(deg):
        t = idx[ptr[v] + r]
        if skip and tqs[t] >= tver[t]:
            q = tq[t]
        else:
            k = slot[r]
            ax, ay = (px, py) if k == 0 else (xy[r, 0], xy[r, 1])
            bx, by = (px, py) if k == 1 else (xy[r, 2], xy[r, 3])
            cx, cy = (px, py) if k == 2 else (xy[r, 4], xy[r, 5])
            q = _quality(H, ax, ay, bx, by, cx, cy)
            if skip:
                tq[t] = q
                tqs[t] = clock[0]
        qmin = min(qmin, q)
        qsum += q
    return qmin, qsum / max(deg, 1)


@njit(cache=True)
def _star_buffers(d):
    """Scratch ``(xy (d, 6), slot (d,))`` for :func:`_gather` of stars of up to ``d`` triangles."""
    return np.empty((d, 6)), np.empty(d, dtype=np.int64)


@njit(cache=True)
def _local_q(H, xy, slot, deg, px, py, lt, le, lm, qbuf):
    """``(min Q, mean Q, False)`` of the star of ``deg`` triangles with its centre at ``(px, py)``.

    The star is as :func:`_gather` copied it out; each Q goes to ``qbuf``, in
    star order. Cut short, returning ``(q, q, True)`` with ``q`` the last Q,
    at the first Q ``q < lt`` or ``q <= le`` (the smallest Q is then below
    ``lt``, or at most ``le``) or once the mean cannot exceed ``lm`` even if
    every Q not yet evaluated were 1 (no Q exceeds 1, Weitzenböck's
    inequality; the margins cover rounding): the callers pass bounds under
    which they refuse the move, so the rest of the star is not evaluated.
    """
    qmin = 1e300
    qsum = 0.0
    need = lm * deg - 1e-9 * (abs(lm) * deg + 1.0)
    for r in range(deg):
        k = slot[r]
        ax, ay = (px, py) if k == 0 else (xy[r, 0], xy[r, 1])
        bx, by = (px, py) if k == 1 else (xy[r, 2], xy[r, 3])
        cx, cy = (px, py) if k == 2 else (xy[r, 4], xy[r, 5])
        q = _quality(H, ax, ay, bx, by, cx, cy)
        if q < lt or q <= le:
            return q, q, True
        qbuf[r] = q
        qmin = min(qmin, q)
        qsum += q
        if qsum + (deg - 1 - r) * (1.0 + 1e-9) < need:
            return q, q, True
    return qmin, qsum / max(deg, 1), False


@njit(cache=True)
def _curve_seg(C, o, m, r):
    """Segment ``k`` of curve (offset ``o``, ``m`` vertices) holding arc length ``0 <= r < L``."""
    lo, hi = 0, m - 1
    while lo < hi:  # the last k with C[o + k] <= r
        mid = (lo + hi + 1) // 2
        if C[o + mid] <= r:
            lo = mid
        else:
            hi = mid - 1
    return lo


@njit(cache=True)
def _chord_dev(V, C, TOL, o, m, ua, ub, ax, ay, bx, by):
    """``(distance, bound)`` of the chord from ``a`` (arc length ``ua``) to ``b`` (``ub > ua``).

    The curve is straight between its vertices, so the chord's distance from
    the sub-curve is its largest distance from the vertices strictly between
    ``ua`` and ``ub``; the bound is the smallest ``TOL`` among them (the
    refinement's rule, :func:`.boundary._fit_chords`).
    """
    L = C[o + m]
    ux, uy = bx - ax, by - ay
    uu = max(ux * ux + uy * uy, 1e-300)
    wrap = math.floor(ua / L)
    k = _curve_seg(C, o, m, ua - wrap * L) + 1
    if k == m:
        k = 0
        wrap += 1
    dmax = 0.0
    lim = 1e300
    for _ in range(m):
        u = wrap * L + C[o + k]
        if u >= ub:
            break
        if u > ua:
            wx, wy = V[o + k, 0] - ax, V[o + k, 1] - ay
            t = min(max((wx * ux + wy * uy) / uu, 0.0), 1.0)
            dx, dy = wx - t * ux, wy - t * uy
            dmax = max(dmax, math.sqrt(dx * dx + dy * dy))
            lim = min(lim, TOL[o + k])
        k += 1
        if k == m:
            k = 0
            wrap += 1
    return dmax, lim


@njit(cache=True)
def _constrain(P, sl, v, x, y):
    """``(x, y, s, ok)`` for vertex ``v`` asked to move to ``(x, y)``.

    An interior vertex moves as asked. A boundary vertex with ``cid[v] >= 0``
    (not an input corner) slides along its input curve: to the curve point
    nearest ``(x, y)`` at an arc length ``s`` within the middle 90% of the
    arc between its boundary neighbours ``prv[v]`` and ``nxt[v]`` (which slide
    too), and only (``ok``) if both its new chords keep to the chord bound
    and the farther of them is no farther from the curve than the farther
    old one.
    Boundary points therefore stay on the curves, in order, and the boundary
    within ``boundary_tol`` of them.
    """
    cid, S, prv, nxt, V, C, TOL, O, R, G = sl
    c = cid[v]
    if c < 0:
        return x, y, 0.0, True
    o = O[c]
    m = O[c + 1] - o - 1  # the curve's vertices; V[o + m] repeats V[o]
    L = C[o + m]
    a, b = prv[v], nxt[v]
    sv = S[v]
    lo = sv - (sv - S[a]) % L
    hi = sv + (S[b] - sv) % L
    if hi - lo <= 0.0 or (hi - lo) >= L:
        return P[v, 0], P[v, 1], sv, False
    u0 = lo + 0.05 * (hi - lo)
    u1 = hi - 0.05 * (hi - lo)
    wrap = math.floor(u0 / L)
    k = _curve_seg(C, o, m, u0 - wrap * L)
    best = 1e300
    bu = sv
    bx, by = P[v, 0], P[v, 1]
    for _ in range(m + 1):
        start = wrap * L + C[o + k]
        if start >= u1:
            break
        seg = C[o + k + 1] - C[o + k]
        if seg > 0.0:
            ta = max(u0 - start, 0.0)
            tb = min(u1 - start, seg)
            ex, ey = (V[o + k + 1, 0] - V[o + k, 0]) / seg, (V[o + k + 1, 1] - V[o + k, 1]) / seg
            t = (x - V[o + k, 0]) * ex + (y - V[o + k, 1]) * ey
            t = min(max(t, ta), tb)
            qx, qy = V[o + k, 0] + t * ex, V[o + k, 1] + t * ey
            d = (qx - x) * (qx - x) + (qy - y) * (qy - y)
            if d < best:
                best = d
                bu = start + t
                bx, by = qx, qy
        k += 1
        if k == m:
            k = 0
            wrap += 1
    # Distances from the shape R (the refinement's rule), the slide along V.
    d1, l1 = _chord_dev(R, C, TOL, o, m, lo, bu, P[a, 0], P[a, 1], bx, by)
    d2, l2 = _chord_dev(R, C, TOL, o, m, bu, hi, bx, by, P[b, 0], P[b, 1])
    if d1 > l1 or d2 > l2:
        return P[v, 0], P[v, 1], sv, False
    # Nor farther from the curve than the two chords were: the bound is what
    # the refinement may reach, and chords grown to it cut convex walls (IoU).
    e1, _ = _chord_dev(R, C, TOL, o, m, lo, sv, P[a, 0], P[a, 1], P[v, 0], P[v, 1])
    e2, _ = _chord_dev(R, C, TOL, o, m, sv, hi, P[v, 0], P[v, 1], P[b, 0], P[b, 1])
    if max(d1, d2) > max(e1, e2, SLIDE_TOL * min(l1, l2)) + 1e-9:
        return P[v, 0], P[v, 1], sv, False
    if nxt[b] == a and not _holds(P[a, 0], P[a, 1], bx, by, P[b, 0], P[b, 1], G[c, 0], G[c, 1]):
        return P[v, 0], P[v, 1], sv, False
    return bx, by, bu % L, True


@njit(cache=True)
def _holds(ax, ay, bx, by, cx, cy, gx, gy):
    """Whether the triangle ``a b c`` holds ``g`` strictly inside (either orientation).

    A loop of three points (a hole or speck of a pixel or two) keeps one of
    its curve's pixel centres (:func:`.optimise._keeper`): every chord of so
    small a curve is within the chord bound, and slides could otherwise turn
    it into a sliver beside its pixels.
    """
    d1 = (bx - ax) * (gy - ay) - (by - ay) * (gx - ax)
    d2 = (cx - bx) * (gy - by) - (cy - by) * (gx - bx)
    d3 = (ax - cx) * (gy - cy) - (ay - cy) * (gx - cx)
    return (d1 > 0.0 and d2 > 0.0 and d3 > 0.0) or (d1 < 0.0 and d2 < 0.0 and d3 < 0.0)


@njit(cache=True)
def _edge_len(H, ax, ay, bx, by):
    ex, ey = ax - bx, ay - by
    m0, m1, m2 = _metric_at(H, 0.5 * (ax + bx), 0.5 * (ay + by))
    return math.sqrt(max(m0 * ex * ex + 2.0 * m1 * ex * ey + m2 * ey * ey, 1e-300))


@njit(cache=True)
def smooth_pass(P, H, T, fixed, sl, ptr, idx, q_floor, unit, st, skip):
    """Move each free vertex toward the point where its edges have the target length.

    The target is 1 (``unit``) or the mean metric length of the star's edges.
    For each edge ``(v, w)`` of the star, the point at the target metric
    distance from ``w`` toward ``v`` is a target; ``v`` moves to their mean
    (steps 1, 1/2, 1/4) if the star's smallest Q does not drop, or stays at
    least ``q_floor`` while the star's mean Q grows. Returns the number of moved
    vertices. ``st``, ``skip``: as in :func:`flip_pass`, for the stars.
    """
    moved = 0
    vver, seen, clock = st[1], st[3], st[4]
    qbuf = np.empty(_max_degree(ptr))
    xy, slot = _star_buffers(qbuf.shape[0])
    ew = np.empty(2 * qbuf.shape[0], dtype=np.int64)
    el = np.empty(2 * qbuf.shape[0])
    for v in range(P.shape[0]):
        if fixed[v] or ptr[v + 1] == ptr[v]:
            continue
        if skip and seen[0, v] >= vver[v]:
            continue
        px, py = P[v, 0], P[v, 1]
        deg = ptr[v + 1] - ptr[v]
        _gather(P, T, ptr, idx, v, xy, slot)
        # The star's edges in star order, two per triangle: each inner edge
        # comes twice, its length (the same numbers) is computed once.
        cnt = 0
        for r in range(deg):
            for k in range(3):
                if k == slot[r]:
                    continue
                w = T[idx[ptr[v] + r], k]
                ew[cnt] = w
                e = 0
                while e < cnt and ew[e] != w:
                    e += 1
                el[cnt] = el[e] if e < cnt else _edge_len(H, px, py, P[w, 0], P[w, 1])
                cnt += 1
        target = 1.0
        if not unit:
            tot = 0.0
            for e in range(cnt):
                tot += el[e]
            target = tot / cnt
        tx = 0.0
        ty = 0.0
        for e in range(cnt):
            w = ew[e]
            ll = el[e] / target
            tx += P[w, 0] + (px - P[w, 0]) / ll
            ty += P[w, 1] + (py - P[w, 1]) / ll
        tx /= cnt
        ty /= cnt
        qmin0, qmean0 = _star_now(P, H, ptr, idx, v, xy, slot, deg, st, skip)
        boundary = sl[0][v] >= 0
        # a Q this low (or not positive) fails both acceptance tests below
        lt = min(qmin0, max(q_floor, 0.8 * qmin0)) if skip else -np.inf
        le = 0.0 if skip else -np.inf
        step = 1.0
        hit = False
        for _ in range(3):
            nx, ny = px + step * (tx - px), py + step * (ty - py)
            ns, ok = 0.0, True  # what _constrain returns for an interior point
            if boundary:
                nx, ny, ns, ok = _constrain(P, sl, v, nx, ny)
            if ok:
                qmin1, qmean1, cut = _local_q(H, xy, slot, deg, nx, ny, lt, le, -np.inf, qbuf)
                if (
                    not cut
                    and qmin1 > 0.0
                    and (
                        qmin1 >= qmin0
                        or (qmin1 >= q_floor and qmean1 > qmean0 and qmin1 >= 0.8 * qmin0)
                    )
                ):
                    P[v, 0], P[v, 1] = nx, ny
                    sl[1][v] = ns
                    moved += 1
                    hit = True
                    _touch_star(T, ptr, idx, sl, st, v, qbuf)
                    break
            step *= 0.5
        if not hit:
            seen[0, v] = clock[0]
    return moved


@njit(cache=True)
def _pattern_search(P, H, sl, v, use_mean, cuts, dirs, xy, slot, deg, q0, qbuf, qbest):
    """Best position of vertex ``v`` by a pattern search on its star's quality.

    Eight directions, the step starting at a quarter of the shortest star edge
    (pixels) and halved when no direction improves, five levels. The
    objective is the star's smallest Q, or (``use_mean``) its mean Q with the
    smallest Q never below its current value. With ``cuts``, a candidate's
    star is evaluated only until a Q or the mean so far rules it out
    (:func:`_local_q`). ``dirs`` (8, 2): :func:`_directions`; ``xy``,
    ``slot``: the star of ``deg`` triangles, :func:`_gather`; ``q0`` its
    ``(min Q, mean Q)`` where ``v`` is; ``qbuf`` scratch and ``qbest`` the
    star's Q at the returned position (when moved), as :func:`_local_q`
    fills them. Returns ``(x, y, s, moved)``.
    """
    px, py = P[v, 0], P[v, 1]
    qmin0, qmean0 = q0
    start = qmean0 if use_mean else qmin0
    emin = 1e300
    for r in range(deg):
        for k in range(3):
            if k != slot[r]:
                emin = min(emin, math.hypot(xy[r, 2 * k] - px, xy[r, 2 * k + 1] - py))
    step = 0.25 * emin
    best = start
    bx, by, bs = px, py, sl[1][v]
    cx, cy, cs = px, py, bs
    boundary = sl[0][v] >= 0
    for _level in range(5):
        improved = False
        for d in range(8):
            nx, ny = bx + step * dirs[d, 0], by + step * dirs[d, 1]
            ns, ok = 0.0, True  # what _constrain returns for an interior point
            if boundary:
                nx, ny, ns, ok = _constrain(P, sl, v, nx, ny)
            if not ok:
                continue
            lt, le, lm = -np.inf, -np.inf, -np.inf
            if cuts:
                if use_mean:
                    lt = qmin0
                    lm = best * (1.0 + 1e-6)
                else:
                    le = best * (1.0 + 1e-6)
            q1, m1, cut = _local_q(H, xy, slot, deg, nx, ny, lt, le, lm, qbuf)
            if cut:
                continue
            score = m1 if use_mean else q1
            if (not use_mean or q1 >= qmin0) and score > best * (1.0 + 1e-6):
                best = score
                cx, cy, cs = nx, ny, ns
                improved = True
                for r in range(deg):
                    qbest[r] = qbuf[r]
        if improved:
            bx, by, bs = cx, cy, cs
        else:
            step *= 0.5
    return bx, by, bs, best > start


@njit(cache=True)
def _max_degree(ptr):
    """The largest star (triangles around one point) of the incidence ``ptr``, at least 1."""
    d = 1
    for v in range(ptr.shape[0] - 1):
        d = max(d, ptr[v + 1] - ptr[v])
    return d


@njit(cache=True)
def _directions():
    """The pattern search's eight unit steps (8, 2), ``(cos, sin)`` of multiples of 45°."""
    dirs = np.empty((8, 2))
    for d in range(8):
        ang = d * (math.pi / 4.0)
        dirs[d, 0] = math.cos(ang)
        dirs[d, 1] = math.sin(ang)
    return dirs


@njit(cache=True)
def maxmean_pass(P, H, T, fixed, sl, ptr, idx, st, skip):
    """Pattern search raising each free vertex's star mean Q, its smallest Q never lower.

    Returns the number of moved vertices. ``st``, ``skip``: as in :func:`smooth_pass`.
    """
    moved = 0
    vver, seen, clock = st[1], st[3], st[4]
    dirs = _directions()
    qbuf = np.empty(_max_degree(ptr))
    qbest = np.empty_like(qbuf)
    xy, slot = _star_buffers(qbuf.shape[0])
    for v in range(P.shape[0]):
        if fixed[v] or ptr[v + 1] == ptr[v]:
            continue
        if skip and seen[2, v] >= vver[v]:
            continue
        deg = ptr[v + 1] - ptr[v]
        _gather(P, T, ptr, idx, v, xy, slot)
        q0 = _star_now(P, H, ptr, idx, v, xy, slot, deg, st, skip)
        x, y, sv, ok = _pattern_search(
            P, H, sl, v, True, skip, dirs, xy, slot, deg, q0, qbuf, qbest
        )
        if ok:
            P[v, 0], P[v, 1] = x, y
            sl[1][v] = sv
            moved += 1
            _touch_star(T, ptr, idx, sl, st, v, qbest)
        else:
            seen[2, v] = clock[0]
    return moved


@njit(cache=True)
def maxmin_pass(P, H, T, fixed, sl, ptr, idx, q_below, st, skip):
    """Pattern search raising the smallest Q of each free star that has one below ``q_below``.

    Returns the number of moved vertices. ``st``, ``skip``: as in :func:`smooth_pass`.
    """
    moved = 0
    vver, seen, clock = st[1], st[3], st[4]
    dirs = _directions()
    qbuf = np.empty(_max_degree(ptr))
    qbest = np.empty_like(qbuf)
    xy, slot = _star_buffers(qbuf.shape[0])
    for v in range(P.shape[0]):
        if fixed[v] or ptr[v + 1] == ptr[v]:
            continue
        if skip and seen[1, v] >= vver[v]:
            continue
        deg = ptr[v + 1] - ptr[v]
        _gather(P, T, ptr, idx, v, xy, slot)
        q0 = _star_now(P, H, ptr, idx, v, xy, slot, deg, st, skip)
        if q0[0] >= q_below:
            seen[1, v] = clock[0]
            continue
        x, y, sv, ok = _pattern_search(
            P, H, sl, v, False, skip, dirs, xy, slot, deg, q0, qbuf, qbest
        )
        if ok:
            P[v, 0], P[v, 1] = x, y
            sl[1][v] = sv
            moved += 1
            _touch_star(T, ptr, idx, sl, st, v, qbest)
        else:
            seen[1, v] = clock[0]
    return moved


@njit(cache=True)
def _mean_q(P, H, T, st, skip):
    """Mean Q of the triangles, each read from ``st`` where it is kept (:func:`_tri_q_kept`)."""
    s = 0.0
    for t in range(T.shape[0]):
        s += _tri_q_kept(P, H, T, t, st, skip)
    return s / max(T.shape[0], 1)


@njit(cache=True)
def optimise(P, H, T, fixed, sl, iterations, q_floor, unit, q_below, tol, skip=True):
    """Alternate quality flips and smoothing; returns (flips, moves). Edits P and T in place.

    Each iteration: flips, length-equalising smoothing, flips, a max-min
    pattern search on the vertices of triangles with Q below ``q_below``, and
    a pattern search raising each star's mean Q (its smallest never lower).
    At most ``iterations`` of them, and at least half: after that the loop
    stops after one that raised the mean Q of the triangles by less than
    ``tol`` (0: never early). The first iterations are not monotone on a
    small mesh (flips and smoothing reshuffle the stars), so an early small
    gain is not taken for convergence. ``skip``: skip the decisions that
    would be taken again unchanged (:func:`stamps`; False: the plain passes,
    the same result, the reference of tests/test_mesh_opt.py).
    """
    n = P.shape[0]
    flips = 0
    moves = 0
    st = stamps(T.shape[0], n)
    q_prev = _mean_q(P, H, T, st, skip) if tol > 0.0 else 0.0
    # flip_pass keeps Nb up to date, and only flips change T: with skip it is
    # built once (the plain passes rebuild it, and the tests compare the two)
    Nb = neighbours(T, n)
    for _it in range(iterations):
        if not skip:
            Nb = neighbours(T, n)
        flips += flip_pass(P, H, T, Nb, 50, st, skip)
        ptr, idx = _incidence(T, n)
        moves += smooth_pass(P, H, T, fixed, sl, ptr, idx, q_floor, unit, st, skip)
        if not skip:
            Nb = neighbours(T, n)
        flips += flip_pass(P, H, T, Nb, 50, st, skip)
        ptr, idx = _incidence(T, n)
        moves += maxmin_pass(P, H, T, fixed, sl, ptr, idx, q_below, st, skip)
        moves += maxmean_pass(P, H, T, fixed, sl, ptr, idx, st, skip)
        if tol > 0.0:
            q = _mean_q(P, H, T, st, skip)
            if q - q_prev < tol and 2 * (_it + 1) >= iterations:
                break
            q_prev = q
    if not skip:
        Nb = neighbours(T, n)
    flips += flip_pass(P, H, T, Nb, 50, st, skip)
    return flips, moves
