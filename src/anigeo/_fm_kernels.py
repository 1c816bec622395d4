"""Numba kernels of the Riemannian fast marching (DESIGN §3).

Nothing here checks its input: :mod:`anigeo.fast_marching` does. Pixels are
addressed by their linear index ``p = i * n1 + j``.

Per-pixel state (uint8): the low 3 bits hold the status, bit 3 marks a pixel
whose Selling stencil leaves the grid or the domain (it also gets the
8-neighbour fallback update), bit 4 marks a pixel already logged in the current
run (so that each change is logged once, for undo).
"""

from __future__ import annotations

import numpy as np
from numba import njit

FAR = 0  # never reached
TRIAL = 1  # tentative value, in the heap
ACCEPTED = 2  # final value of the current run
OUTSIDE = 3  # outside the domain: never entered
STATUS = 7
FALLBACK = 8
LOGGED = 16

_NB8_I = np.array([-1, -1, -1, 0, 0, 1, 1, 1], dtype=np.int64)
_NB8_J = np.array([-1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)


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
    sab = a0 * (d00 * b0 + d01 * b1) + a1 * (d01 * b0 + d11 * b1)
    sbc = b0 * (d00 * c0 + d01 * c1) + b1 * (d01 * c0 + d11 * c1)
    sac = a0 * (d00 * c0 + d01 * c1) + a1 * (d01 * c0 + d11 * c1)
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


@njit(cache=True)
def build_stencils(h00, h01, h11, spacing, offsets, weights):
    """Selling stencils of ``D = H⁻¹`` for every pixel.

    Parameters
    ----------
    h00, h01, h11 : float64 (n,)
        Metric components, flattened.
    spacing : float
        Grid step ``h``; the weights are ``ρ_k / h²`` so that the update solves
        ``Σ w_k (U - m_k)_+² = 1``.
    offsets : int8 (n, 3, 2), out
    weights : float64 (n, 3), out

    Returns
    -------
    int
        -1 on success; otherwise the first pixel whose decomposition failed
        (reduction did not end, offsets longer than 127, or reconstruction
        error above 1e-9 relative).
    """
    n = h00.shape[0]
    off = np.empty((3, 2), dtype=np.int64)
    wts = np.empty(3)
    inv_h2 = 1.0 / (spacing * spacing)
    for p in range(n):
        a, c, b = h00[p], h01[p], h11[p]
        det = a * b - c * c
        d00, d01, d11 = b / det, -c / det, a / det
        if _selling_one(d00, d01, d11, off, wts) < 0:
            return p
        r00 = 0.0
        r01 = 0.0
        r11 = 0.0
        for k in range(3):
            v0, v1 = off[k, 0], off[k, 1]
            if v0 > 127 or v0 < -127 or v1 > 127 or v1 < -127:
                return p
            r00 += wts[k] * v0 * v0
            r01 += wts[k] * v0 * v1
            r11 += wts[k] * v1 * v1
            offsets[p, k, 0] = v0
            offsets[p, k, 1] = v1
            weights[p, k] = wts[k] * inv_h2
        err = abs(r00 - d00) + 2.0 * abs(r01 - d01) + abs(r11 - d11)
        if err > 1e-9 * (d00 + d11):
            return p
    return -1


# --------------------------------------------------------------------------- reverse stencil
@njit(cache=True)
def init_state(n0, n1, inside, offsets, weights, state):
    """Status OUTSIDE/FAR per pixel and the FALLBACK bit where a stencil leaves the domain."""
    for i in range(n0):
        for j in range(n1):
            p = i * n1 + j
            if not inside[p]:
                state[p] = OUTSIDE
                continue
            st = FAR
            for k in range(3):
                if weights[p, k] == 0.0:
                    continue
                for sgn in (-1, 1):
                    qi = i + sgn * offsets[p, k, 0]
                    qj = j + sgn * offsets[p, k, 1]
                    if qi < 0 or qi >= n0 or qj < 0 or qj >= n1 or not inside[qi * n1 + qj]:
                        st = FAR | FALLBACK
            state[p] = st


@njit(cache=True)
def build_reverse(n0, n1, offsets, weights, state):
    """Reverse stencils: for each pixel ``x``, the pixels ``y`` whose update reads ``x``.

    Returns ``(ptr, entries)``: CSR row pointers (int64, n + 1) and the entries
    ``y - x`` as int8 pairs, so that accepting ``x`` knows whom to update.
    """
    n = n0 * n1
    ptr = np.zeros(n + 1, dtype=np.int64)
    entries = np.empty((0, 2), dtype=np.int8)
    fill = np.empty(0, dtype=np.int64)
    for phase in range(2):  # 0: count, 1: fill
        if phase == 1:
            for p in range(n):
                ptr[p + 1] += ptr[p]
            entries = np.empty((ptr[n], 2), dtype=np.int8)
            fill = ptr[:-1].copy()
        for i in range(n0):
            for j in range(n1):
                y = i * n1 + j
                sy = state[y]
                if (sy & STATUS) == OUTSIDE:
                    continue
                for t in range(14):
                    if t < 6:
                        k = t >> 1
                        if weights[y, k] == 0.0:
                            continue
                        sgn = 2 * (t & 1) - 1
                        di = sgn * offsets[y, k, 0]
                        dj = sgn * offsets[y, k, 1]
                    elif sy & FALLBACK:
                        di = _NB8_I[t - 6]
                        dj = _NB8_J[t - 6]
                    else:
                        break
                    xi = i + di
                    xj = j + dj
                    if xi < 0 or xi >= n0 or xj < 0 or xj >= n1:
                        continue
                    x = xi * n1 + xj
                    if (state[x] & STATUS) == OUTSIDE:
                        continue
                    if phase == 0:
                        ptr[x + 1] += 1
                    else:
                        e = fill[x]
                        entries[e, 0] = -di
                        entries[e, 1] = -dj
                        fill[x] = e + 1
    return ptr, entries


# --------------------------------------------------------------------------- heap
@njit(cache=True, inline="always")
def _heap_push(hk, hv, size, key, val):
    pos = size
    while pos > 0:
        parent = (pos - 1) >> 1
        if hk[parent] <= key:
            break
        hk[pos] = hk[parent]
        hv[pos] = hv[parent]
        pos = parent
    hk[pos] = key
    hv[pos] = val


@njit(cache=True, inline="always")
def _heap_pop(hk, hv, size):
    """Remove the root of a heap of ``size`` entries (the caller has read it)."""
    last = size - 1
    key = hk[last]
    val = hv[last]
    pos = 0
    while True:
        child = 2 * pos + 1
        if child >= last:
            break
        if child + 1 < last and hk[child + 1] < hk[child]:
            child += 1
        if hk[child] >= key:
            break
        hk[pos] = hk[child]
        hv[pos] = hv[child]
        pos = child
    hk[pos] = key
    hv[pos] = val


# --------------------------------------------------------------------------- local solve
@njit(cache=True, inline="always")
def _accepted(st):
    return (st & STATUS) == ACCEPTED


@njit(cache=True)
def _local_value(y, yi, yj, n0, n1, dist, labels, state, offsets, weights, res):
    """Solve the Selling update at pixel ``y`` from its accepted neighbours.

    Returns the root ``U`` of ``Σ w_k (U - m_k)_+² = 1`` (``inf`` if no neighbour
    is accepted) and writes its Voronoi label into ``res[0]``.
    """
    m0 = np.inf
    m1 = np.inf
    m2 = np.inf
    w0 = 0.0
    w1 = 0.0
    w2 = 0.0
    q0 = -1
    q1 = -1
    q2 = -1
    for k in range(3):
        w = weights[y, k]
        if w == 0.0:
            continue
        best = np.inf
        bq = -1
        for sgn in (-1, 1):
            qi = yi + sgn * offsets[y, k, 0]
            qj = yj + sgn * offsets[y, k, 1]
            if qi < 0 or qi >= n0 or qj < 0 or qj >= n1:
                continue
            q = qi * n1 + qj
            if not _accepted(state[q]):
                continue
            u = dist[q]
            if u < best:
                best = u
                bq = q
        if bq < 0:
            continue
        # insertion into the sorted triple (m0 <= m1 <= m2)
        if best < m0:
            m2, w2, q2 = m1, w1, q1
            m1, w1, q1 = m0, w0, q0
            m0, w0, q0 = best, w, bq
        elif best < m1:
            m2, w2, q2 = m1, w1, q1
            m1, w1, q1 = best, w, bq
        else:
            m2, w2, q2 = best, w, bq
    val = np.inf
    lab_q = -1
    if q0 >= 0:
        a = w0
        b = w0 * m0
        c = w0 * m0 * m0 - 1.0
        val = m0 + 1.0 / np.sqrt(w0)
        if q1 >= 0 and val > m1:
            a += w1
            b += w1 * m1
            c += w1 * m1 * m1
            disc = b * b - a * c
            val = (b + np.sqrt(max(disc, 0.0))) / a
            if q2 >= 0 and val > m2:
                a += w2
                b += w2 * m2
                c += w2 * m2 * m2
                disc = b * b - a * c
                val = (b + np.sqrt(max(disc, 0.0))) / a
        # label: neighbour with the largest term w_k (U - m_k)
        lab_q = q0
        tbest = w0 * (val - m0)
        if q1 >= 0 and m1 < val:
            t = w1 * (val - m1)
            if t > tbest:
                tbest = t
                lab_q = q1
        if q2 >= 0 and m2 < val:
            t = w2 * (val - m2)
            if t > tbest:
                lab_q = q2
    if state[y] & FALLBACK:
        # Short 8-neighbour edges where the long stencil leaves the domain:
        # U(q) + |y - q|_H(y) bounds the distance from above, so taking the
        # minimum keeps the scheme monotone and reaches every connected pixel.
        d00 = weights[y, 0] * offsets[y, 0, 0] * offsets[y, 0, 0]
        d01 = weights[y, 0] * offsets[y, 0, 0] * offsets[y, 0, 1]
        d11 = weights[y, 0] * offsets[y, 0, 1] * offsets[y, 0, 1]
        for k in range(1, 3):
            d00 += weights[y, k] * offsets[y, k, 0] * offsets[y, k, 0]
            d01 += weights[y, k] * offsets[y, k, 0] * offsets[y, k, 1]
            d11 += weights[y, k] * offsets[y, k, 1] * offsets[y, k, 1]
        det = d00 * d11 - d01 * d01
        g00 = d11 / det
        g01 = -d01 / det
        g11 = d00 / det
        for t in range(8):
            qi = yi + _NB8_I[t]
            qj = yj + _NB8_J[t]
            if qi < 0 or qi >= n0 or qj < 0 or qj >= n1:
                continue
            q = qi * n1 + qj
            if not _accepted(state[q]):
                continue
            ei = _NB8_I[t]
            ej = _NB8_J[t]
            cand = dist[q] + np.sqrt(g00 * ei * ei + 2.0 * g01 * ei * ej + g11 * ej * ej)
            if cand < val:
                val = cand
                lab_q = q
    if lab_q >= 0:
        res[0] = labels[lab_q]
    return val


# --------------------------------------------------------------------------- march
@njit(cache=True)
def march(
    n0,
    n1,
    dist,
    labels,
    state,
    offsets,
    weights,
    rptr,
    rent,
    start_pix,
    start_val,
    start_lab,
    log_on,
    log_idx,
    log_dist,
    log_lab,
    log_state,
    stop_value,
):
    """Dijkstra-ordered Selling fast marching from ``start_pix`` on the current state.

    A full propagation is this march on ``dist = inf``; a local update (paper
    §2) is the same march from the new seed's pixels on a finished state: a
    pixel enters the front only if its value decreases, so the work is
    proportional to the number of changed pixels.

    Parameters
    ----------
    start_pix, start_val, start_lab : (s,) arrays
        Seed pixels with their exact local distances and labels.
    log_on : bool
        Record each changed pixel's previous (dist, label, state) once.
    log_* : arrays
        Initial log buffers; they grow by doubling when full.
    stop_value : float
        Pixels are accepted only up to this value (``inf``: to the end); the
        front that remains is left TRIAL. Used for the front-stage figures.

    Returns
    -------
    (log_idx, log_dist, log_lab, log_state, n_logged, n_popped)
    """
    cap = 1024
    hk = np.empty(cap)
    hv = np.empty(cap, dtype=np.int64)
    hsize = 0
    nlog = 0
    res = np.empty(1, dtype=np.int32)

    for s in range(start_pix.shape[0]):
        p = start_pix[s]
        v = start_val[s]
        if (state[p] & STATUS) == OUTSIDE or not (v < dist[p]):
            continue
        if log_on and not (state[p] & LOGGED):
            if nlog == log_idx.shape[0]:
                log_idx, log_dist, log_lab, log_state = _grow_log(
                    log_idx, log_dist, log_lab, log_state
                )
            log_idx[nlog] = p
            log_dist[nlog] = dist[p]
            log_lab[nlog] = labels[p]
            log_state[nlog] = state[p]
            nlog += 1
            state[p] |= LOGGED
        dist[p] = v
        labels[p] = start_lab[s]
        # Seed pixels start as tentative values that the march may still lower,
        # so that the result is the unique fixed point U = min(U_seed, Λ(U))
        # whatever the order in which seeds were inserted.
        state[p] = (state[p] & ~STATUS) | TRIAL
        if hsize == cap:
            hk, hv, cap = _grow_heap(hk, hv, cap)
        _heap_push(hk, hv, hsize, v, p)
        hsize += 1

    npop = 0
    while hsize > 0:
        u = hk[0]
        x = hv[0]
        if u > stop_value:
            break
        _heap_pop(hk, hv, hsize)
        hsize -= 1
        if u != dist[x]:
            continue  # stale entry
        if (state[x] & STATUS) != TRIAL:
            continue
        state[x] = (state[x] & ~STATUS) | ACCEPTED
        npop += 1
        xi = x // n1
        xj = x - xi * n1
        for e in range(rptr[x], rptr[x + 1]):
            yi = xi + rent[e, 0]
            yj = xj + rent[e, 1]
            y = yi * n1 + yj
            if (state[y] & STATUS) == OUTSIDE:
                continue
            cand = _local_value(y, yi, yj, n0, n1, dist, labels, state, offsets, weights, res)
            old = dist[y]
            # The relative margin keeps round-off from re-opening unchanged pixels.
            if cand < old * (1.0 - 1e-13):
                if log_on and not (state[y] & LOGGED):
                    if nlog == log_idx.shape[0]:
                        log_idx, log_dist, log_lab, log_state = _grow_log(
                            log_idx, log_dist, log_lab, log_state
                        )
                    log_idx[nlog] = y
                    log_dist[nlog] = old
                    log_lab[nlog] = labels[y]
                    log_state[nlog] = state[y]
                    nlog += 1
                    state[y] |= LOGGED
                dist[y] = cand
                labels[y] = res[0]
                state[y] = (state[y] & ~STATUS) | TRIAL
                if hsize == cap:
                    hk, hv, cap = _grow_heap(hk, hv, cap)
                _heap_push(hk, hv, hsize, cand, y)
                hsize += 1
    if log_on:
        for t in range(nlog):
            state[log_idx[t]] &= ~LOGGED
    return log_idx, log_dist, log_lab, log_state, nlog, npop


@njit(cache=True)
def _grow_heap(hk, hv, cap):
    ncap = 2 * cap
    nk = np.empty(ncap)
    nv = np.empty(ncap, dtype=np.int64)
    nk[:cap] = hk
    nv[:cap] = hv
    return nk, nv, ncap


@njit(cache=True)
def _grow_log(log_idx, log_dist, log_lab, log_state):
    n = log_idx.shape[0]
    m = max(2 * n, 256)
    a = np.empty(m, dtype=log_idx.dtype)
    b = np.empty(m, dtype=log_dist.dtype)
    c = np.empty(m, dtype=log_lab.dtype)
    d = np.empty(m, dtype=log_state.dtype)
    a[:n] = log_idx
    b[:n] = log_dist
    c[:n] = log_lab
    d[:n] = log_state
    return a, b, c, d


@njit(cache=True)
def restore(dist, labels, state, log_idx, log_dist, log_lab, log_state, nlog):
    """Undo a logged march: put back each logged pixel's previous values."""
    for t in range(nlog - 1, -1, -1):
        p = log_idx[t]
        dist[p] = log_dist[t]
        labels[p] = log_lab[t]
        state[p] = log_state[t]


# --------------------------------------------------------------------------- seeds
@njit(cache=True)
def seed_pixels(si, sj, radius, n0, n1, inside, h00, h01, h11, spacing):
    """Pixels within ``radius`` px of the seed ``(si, sj)`` with the exact local distance.

    The local distance ``h sqrt((x - s)ᵀ H(s) (x - s))`` uses the tensor at the
    pixel nearest to the seed.
    """
    ci = min(max(int(np.floor(si + 0.5)), 0), n0 - 1)
    cj = min(max(int(np.floor(sj + 0.5)), 0), n1 - 1)
    c = ci * n1 + cj
    a, b, d = h00[c], h01[c], h11[c]
    r = int(np.ceil(radius)) + 1
    cnt = 0
    pix = np.empty((2 * r + 1) * (2 * r + 1), dtype=np.int64)
    val = np.empty((2 * r + 1) * (2 * r + 1))
    for i in range(ci - r, ci + r + 1):
        if i < 0 or i >= n0:
            continue
        for j in range(cj - r, cj + r + 1):
            if j < 0 or j >= n1:
                continue
            p = i * n1 + j
            if not inside[p]:
                continue
            di = i - si
            dj = j - sj
            if di * di + dj * dj > radius * radius and p != c:
                continue
            pix[cnt] = p
            val[cnt] = spacing * np.sqrt(max(a * di * di + 2.0 * b * di * dj + d * dj * dj, 0.0))
            cnt += 1
    return pix[:cnt], val[:cnt]


# --------------------------------------------------------------------------- flow
@njit(cache=True)
def upwind_flow(n0, n1, dist, state, offsets, weights, flow):
    """Discrete geodesic flow ``Σ_k w_k (U - m_k)_+ (±v_k)`` per pixel, normalised.

    It points from each pixel toward its upwind neighbours, i.e. along
    ``-D∇U`` (DESIGN §3.5); zero at seeds and where nothing is upwind.
    """
    for yi in range(n0):
        for yj in range(n1):
            y = yi * n1 + yj
            f0 = 0.0
            f1 = 0.0
            u = dist[y]
            if np.isfinite(u) and (state[y] & STATUS) != OUTSIDE:
                for k in range(3):
                    w = weights[y, k]
                    if w == 0.0:
                        continue
                    best = u
                    bs = 0
                    for sgn in (-1, 1):
                        qi = yi + sgn * offsets[y, k, 0]
                        qj = yj + sgn * offsets[y, k, 1]
                        if qi < 0 or qi >= n0 or qj < 0 or qj >= n1:
                            continue
                        q = qi * n1 + qj
                        if (state[q] & STATUS) == OUTSIDE:
                            continue
                        if dist[q] < best:
                            best = dist[q]
                            bs = sgn
                    if bs != 0:
                        t = w * (u - best)
                        f0 += t * bs * offsets[y, k, 0]
                        f1 += t * bs * offsets[y, k, 1]
                nrm = np.sqrt(f0 * f0 + f1 * f1)
                if nrm > 0:
                    f0 /= nrm
                    f1 /= nrm
            flow[yi, yj, 0] = f0
            flow[yi, yj, 1] = f1
