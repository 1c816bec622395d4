"""Numba kernels of the Riemannian fast marching (docs/design.md, "Fast marching").

Nothing here checks its input: :func:`anigeo.fast_marching` does. Pixels are
addressed by their linear index ``p = i * n1 + j``.

The per-pixel state bits are those of :mod:`._scheme`. :func:`march` is the
general march, which local updates run; a full propagation runs
:func:`._full_kernels.march_full`, which calls :func:`selling_update` (the
update ``march`` inlines) on its general pixels.

Stencils (built by :mod:`._stencil_kernels`) are stored per pixel, or once for
the whole grid when every pixel has the same offsets (isotropic and constant
metrics): ``ostride`` / ``wstride`` are then 0, and the reverse table is the
common stencil itself.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._scheme import (
    _NB8,
    ACCEPTED,
    DONE,
    FALLBACK,
    HEAP_FULL,
    LOG_FULL,
    LOGGED,
    NEARFB,
    OUTSIDE,
    SEEDPIX,
    STATUS,
    STOPPED,
    TRIAL,
    VDIFF,
    _factor_corr,
    _pop_root,
    _rev_next,
    _rev_start,
    _root,
    _sift_up,
    edge_length,
    edge_tensor,
)


@njit(cache=True, inline="always", error_model="numpy")
def _solve_per_label(
    yi, yj, n0, n1, vdist, labels, state, offsets, yo, weights, yw, blk, la, lb, lc
):
    """Smallest single-label update of ``y`` among the labels ``la, lb, lc``.

    Each candidate seed's front is solved with the neighbours that carry its
    label only, from their per-label distances ``vdist``. Returns ``(V, label)``;
    ties go to the smaller label so that the
    result does not depend on the order of the updates. Called only where
    fronts meet, so passing arrays (reference counting) costs little.
    """
    best_val = np.inf
    best_lab = la
    for t in range(3):
        lab = la if t == 0 else (lb if t == 1 else lc)
        if lab < 0 or (t >= 1 and lab == la) or (t == 2 and lab == lb):
            continue
        m0 = np.inf
        m1 = np.inf
        m2 = np.inf
        w0 = 0.0
        w1 = 0.0
        w2 = 0.0
        for k in range(3):
            w = weights[yw, k]
            if w == 0.0:
                continue
            best = np.inf
            for s in range(2):
                if (blk >> (2 * k + s)) & 1:
                    continue
                sgn = 2 * s - 1
                qi = yi + sgn * offsets[yo, k, 0]
                qj = yj + sgn * offsets[yo, k, 1]
                if qi < 0 or qi >= n0 or qj < 0 or qj >= n1:
                    continue
                q = qi * n1 + qj
                if (state[q] & STATUS) != ACCEPTED or labels[q] != lab:
                    continue
                if vdist[q] < best:
                    best = vdist[q]
            if best == np.inf:
                continue
            if best < m0:
                m2, w2 = m1, w1
                m1, w1 = m0, w0
                m0, w0 = best, w
            elif best < m1:
                m2, w2 = m1, w1
                m1, w1 = best, w
            else:
                m2, w2 = best, w
        if w0 == 0.0:
            continue
        val = _root(m0, w0, m1, w1, m2, w2)
        if val < best_val or (val == best_val and lab < best_lab):
            best_val = val
            best_lab = lab
    return best_val, best_lab


@njit(cache=True, error_model="numpy")
def selling_update(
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
):
    """Selling update of ``y = (yi, yj)`` from its accepted neighbours: ``(U, V, label)``.

    ``U`` is the monotone mixed value (with the 8-neighbour fallback edges on
    a FALLBACK pixel), ``V`` the per-label distance and ``label`` the seed whose
    front arrives first (docs/design.md, "Per-label fronts"); ``U = inf`` and
    label -1 when nothing is upwind.

    This is the update :func:`march` runs, inlined there by hand: with numba's
    ``inline="always"`` (or a call) ``march`` took 1.45x (1.7x) the time on
    local updates, measured on 100 insertions at 1024². The full march calls
    it on its few general pixels; tests/test_full_march.py checks that both
    marches agree, FALLBACK pixels, walls and meeting labels included.
    """
    y = yi * n1 + yj
    sy = state[y]
    m0 = np.inf
    m1 = np.inf
    m2 = np.inf
    w0 = 0.0
    w1 = 0.0
    w2 = 0.0
    q0 = -1
    q1 = -1
    q2 = -1
    yo = y * ostride
    yw = y * wstride
    # Without the FALLBACK bit the whole stencil lies in the grid and the
    # domain, and no offset crosses a wall.
    inner = not (sy & FALLBACK)
    blk = 0 if inner else blocked[y * bstride]
    vdiff = 0
    for k in range(3):
        w = weights[yw, k]
        if w == 0.0:
            continue
        best = np.inf
        bq = -1
        for s in range(2):
            sgn = 2 * s - 1
            qi = yi + sgn * offsets[yo, k, 0]
            qj = yj + sgn * offsets[yo, k, 1]
            if not inner and (qi < 0 or qi >= n0 or qj < 0 or qj >= n1 or (blk >> (2 * k + s)) & 1):
                continue
            q = qi * n1 + qj
            sq = state[q]
            if (sq & STATUS) != ACCEPTED:
                continue
            vdiff |= sq & VDIFF
            uq = dist[q]
            if factor_on:
                lq = labels[q]
                si = seed_pos[lq, 0]
                sj = seed_pos[lq, 1]
                if (yi - si) ** 2 + (yj - sj) ** 2 <= seed_r2[lq]:
                    uq += _factor_corr(
                        yi,
                        yj,
                        qi,
                        qj,
                        si,
                        sj,
                        seed_h[lq, 0],
                        seed_h[lq, 1],
                        seed_h[lq, 2],
                        spacing,
                    )
            if uq < best:
                best = uq
                bq = q
        if bq < 0:
            continue
        if best < m0:
            m2, w2, q2 = m1, w1, q1
            m1, w1, q1 = m0, w0, q0
            m0, w0, q0 = best, w, bq
        elif best < m1:
            m2, w2, q2 = m1, w1, q1
            m1, w1, q1 = best, w, bq
        else:
            m2, w2, q2 = best, w, bq
    cand = np.inf
    vcand = np.inf
    lab = -1
    if q0 >= 0:
        cand = _root(m0, w0, m1, w1, m2, w2)
        lab = labels[q0]
        vcand = cand
        a1 = q1 >= 0 and m1 < cand
        a2 = q2 >= 0 and m2 < cand
        if (a1 and labels[q1] != lab) or (a2 and labels[q2] != lab):
            # Fronts of several seeds meet here. The value U stays the
            # monotone mixed update, but the label comes from solving each
            # seed's front alone with the per-label distances V of its own
            # neighbours: V = min_l V_l picks the first front to arrive.
            # Labelling by the dominant term of the mixed update lets a
            # label cross a Voronoi edge and drift along characteristics
            # that run nearly parallel to it.
            vcand, lab = _solve_per_label(
                yi,
                yj,
                n0,
                n1,
                vdist,
                labels,
                state,
                offsets,
                yo,
                weights,
                yw,
                blk,
                labels[q0],
                labels[q1] if q1 >= 0 else -1,
                labels[q2] if q2 >= 0 else -1,
            )
        elif not factor_on and vdiff:
            # Downstream of a Voronoi edge V and U part: one front, so the
            # same neighbours with their V values (sorted again).
            v0 = vdist[q0]
            v1 = vdist[q1] if q1 >= 0 else np.inf
            v2 = vdist[q2] if q2 >= 0 else np.inf
            u0, u1, u2 = w0, w1, w2
            if v1 < v0:
                v0, v1, u0, u1 = v1, v0, u1, u0
            if v2 < v1:
                v1, v2, u1, u2 = v2, v1, u2, u1
                if v1 < v0:
                    v0, v1, u0, u1 = v1, v0, u1, u0
            vcand = _root(v0, u0, v1, u1, v2, u2)
        if vcand < cand:
            vcand = cand
    if not inner:
        # Short 8-neighbour edges where the long stencil leaves the domain:
        # U(q) + |y - q|_H(y) bounds the distance from above, so the minimum
        # keeps the scheme monotone and reaches every connected pixel.
        d00, d01, d11, det = edge_tensor(offsets, yo, weights, yw)
        for tt in range(8):
            ei = _NB8[tt, 0]
            ej = _NB8[tt, 1]
            qi = yi + ei
            qj = yj + ej
            if qi < 0 or qi >= n0 or qj < 0 or qj >= n1:
                continue
            q = qi * n1 + qj
            if (state[q] & STATUS) != ACCEPTED:
                continue
            c8 = dist[q] + edge_length(d00, d01, d11, det, ei, ej)
            if c8 < cand:
                cand = c8
                vcand = c8
                lab = labels[q]
    return cand, vcand, lab


# --------------------------------------------------------------------------- march
@njit(cache=True, error_model="numpy")
def march(
    n0,
    n1,
    dist,
    vdist,
    labels,
    state,
    pos,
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
    hk,
    hv,
    hsize,
    start_pix,
    start_val,
    start_lab,
    log_on,
    log_idx,
    log_dist,
    log_v,
    log_lab,
    log_state,
    nlog,
    stop_value,
    seed_pos,
    seed_h,
    spacing,
    seed_r2,
    rec,
    rec_base,
):
    """Dijkstra-ordered Selling fast marching from ``start_pix`` on the current state.

    A full propagation is this march on ``dist = inf``; a local update (paper
    §2) is the same march from the new seed's pixels on a finished state: a
    pixel enters the front only if its value decreases, so the work follows
    the number of changed pixels. A pixel whose value drops after it was
    accepted goes back to the front, which makes the result the unique fixed
    point of the scheme, whatever the order in which seeds came.

    The heap ``(hk, hv)`` and the log buffers are owned by the caller; when
    one is too small the march returns HEAP_FULL or LOG_FULL before touching
    anything, and is resumed (with no start pixels) once the caller grew them.

    When ``rec`` is not empty the accepted pixels are written to it in the
    order they are accepted, from ``rec[rec_base]`` on: a causal order of the
    result, which the second-order pass sweeps (full propagations only, where
    an accepted pixel is final).

    Returns
    -------
    (code, hsize, nlog, npop)
    """
    # Source factorisation is on for a seed whose squared radius is positive.
    factor_on = False
    for k in range(seed_r2.shape[0]):
        if seed_r2[k] > 0.0:
            factor_on = True
    for s in range(start_pix.shape[0]):
        p = start_pix[s]
        v = start_val[s]
        if (state[p] & STATUS) == OUTSIDE or not (v < dist[p]):
            continue
        if log_on and not (state[p] & LOGGED):
            log_idx[nlog] = p
            log_dist[nlog] = dist[p]
            log_v[nlog] = vdist[p]
            log_lab[nlog] = labels[p]
            log_state[nlog] = state[p]
            nlog += 1
            state[p] |= LOGGED
        dist[p] = v
        vdist[p] = v
        labels[p] = start_lab[s]
        state[p] = (state[p] & ~STATUS & ~VDIFF) | TRIAL | SEEDPIX
        if pos[p] >= 0:
            _sift_up(hk, hv, pos, pos[p], v, p)
        else:
            _sift_up(hk, hv, pos, hsize, v, p)
            hsize += 1

    cap = hk.shape[0]
    logcap = log_idx.shape[0]
    npop = 0
    while hsize > 0:
        u = hk[0]
        x = hv[0]
        if u > stop_value:
            return STOPPED, hsize, nlog, npop
        bits, base, nrev = _rev_start(x, rmask, rptr)
        nfb = 8 if state[x] & NEARFB else 0
        if hsize + nrev + nfb > cap:
            return HEAP_FULL, hsize, nlog, npop
        if log_on and nlog + nrev + nfb > logcap:
            return LOG_FULL, hsize, nlog, npop
        _pop_root(hk, hv, pos, hsize)
        hsize -= 1
        state[x] = (state[x] & ~STATUS) | ACCEPTED
        if rec.shape[0] > 0:
            rec[rec_base + npop] = x
        npop += 1
        xi = x // n1
        xj = x - xi * n1
        for t in range(nrev + nfb):
            if t < nrev:
                di, dj, bits = _rev_next(bits, base, t, rmask, rtab, rent)
                yi = xi + di
                yj = xj + dj
                if yi < 0 or yi >= n0 or yj < 0 or yj >= n1:
                    continue
            else:
                yi = xi + _NB8[t - nrev, 0]
                yj = xj + _NB8[t - nrev, 1]
                if yi < 0 or yi >= n0 or yj < 0 or yj >= n1:
                    continue
            y = yi * n1 + yj
            sy = state[y]
            if (sy & STATUS) == OUTSIDE:
                continue
            # A pixel accepted in this run is final (the scheme is causal); pixels
            # accepted in an earlier run (not LOGGED yet) may still decrease.
            if (sy & STATUS) == ACCEPTED and (not log_on or (sy & LOGGED)):
                continue
            # --- Selling update of y from its accepted neighbours (inlined: a call
            # passing arrays costs reference counting on every pixel).
            m0 = np.inf
            m1 = np.inf
            m2 = np.inf
            w0 = 0.0
            w1 = 0.0
            w2 = 0.0
            q0 = -1
            q1 = -1
            q2 = -1
            yo = y * ostride
            yw = y * wstride
            # Without the FALLBACK bit the whole stencil lies in the grid and the
            # domain, and no offset crosses a wall.
            inner = not (sy & FALLBACK)
            blk = 0 if inner else blocked[y * bstride]
            vdiff = 0
            for k in range(3):
                w = weights[yw, k]
                if w == 0.0:
                    continue
                best = np.inf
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
                    sq = state[q]
                    if (sq & STATUS) != ACCEPTED:
                        continue
                    vdiff |= sq & VDIFF
                    uq = dist[q]
                    if factor_on:
                        lq = labels[q]
                        si = seed_pos[lq, 0]
                        sj = seed_pos[lq, 1]
                        if (yi - si) ** 2 + (yj - sj) ** 2 <= seed_r2[lq]:
                            uq += _factor_corr(
                                yi,
                                yj,
                                qi,
                                qj,
                                si,
                                sj,
                                seed_h[lq, 0],
                                seed_h[lq, 1],
                                seed_h[lq, 2],
                                spacing,
                            )
                    if uq < best:
                        best = uq
                        bq = q
                if bq < 0:
                    continue
                if best < m0:
                    m2, w2, q2 = m1, w1, q1
                    m1, w1, q1 = m0, w0, q0
                    m0, w0, q0 = best, w, bq
                elif best < m1:
                    m2, w2, q2 = m1, w1, q1
                    m1, w1, q1 = best, w, bq
                else:
                    m2, w2, q2 = best, w, bq
            cand = np.inf
            vcand = np.inf
            lab = -1
            if q0 >= 0:
                cand = _root(m0, w0, m1, w1, m2, w2)
                lab = labels[q0]
                vcand = cand
                a1 = q1 >= 0 and m1 < cand
                a2 = q2 >= 0 and m2 < cand
                if (a1 and labels[q1] != lab) or (a2 and labels[q2] != lab):
                    # Fronts of several seeds meet here. The value U stays the
                    # monotone mixed update, but the label comes from solving each
                    # seed's front alone with the per-label distances V of its own
                    # neighbours: V = min_l V_l picks the first front to arrive.
                    # Labelling by the dominant term of the mixed update lets a
                    # label cross a Voronoi edge and drift along characteristics
                    # that run nearly parallel to it.
                    vcand, lab = _solve_per_label(
                        yi,
                        yj,
                        n0,
                        n1,
                        vdist,
                        labels,
                        state,
                        offsets,
                        yo,
                        weights,
                        yw,
                        blk,
                        labels[q0],
                        labels[q1] if q1 >= 0 else -1,
                        labels[q2] if q2 >= 0 else -1,
                    )
                elif not factor_on and vdiff:
                    # Downstream of a Voronoi edge V and U part: one front, so the
                    # same neighbours with their V values (sorted again).
                    v0 = vdist[q0]
                    v1 = vdist[q1] if q1 >= 0 else np.inf
                    v2 = vdist[q2] if q2 >= 0 else np.inf
                    u0, u1, u2 = w0, w1, w2
                    if v1 < v0:
                        v0, v1, u0, u1 = v1, v0, u1, u0
                    if v2 < v1:
                        v1, v2, u1, u2 = v2, v1, u2, u1
                        if v1 < v0:
                            v0, v1, u0, u1 = v1, v0, u1, u0
                    vcand = _root(v0, u0, v1, u1, v2, u2)
                if vcand < cand:
                    vcand = cand
            if state[y] & FALLBACK:
                # Short 8-neighbour edges where the long stencil leaves the domain:
                # U(q) + |y - q|_H(y) bounds the distance from above, so the minimum
                # keeps the scheme monotone and reaches every connected pixel.
                d00, d01, d11, det = edge_tensor(offsets, yo, weights, yw)
                for tt in range(8):
                    ei = _NB8[tt, 0]
                    ej = _NB8[tt, 1]
                    qi = yi + ei
                    qj = yj + ej
                    if qi < 0 or qi >= n0 or qj < 0 or qj >= n1:
                        continue
                    q = qi * n1 + qj
                    if (state[q] & STATUS) != ACCEPTED:
                        continue
                    c8 = dist[q] + edge_length(d00, d01, d11, det, ei, ej)
                    if c8 < cand:
                        cand = c8
                        vcand = c8
                        lab = labels[q]
            old = dist[y]
            # The relative margin keeps round-off from re-opening unchanged pixels.
            # A pixel also changes when only its per-label distance drops: a new
            # front may win its label without lowering the mixed value U.
            if cand < old * (1.0 - 1e-13) or vcand < vdist[y] * (1.0 - 1e-13):
                if log_on and not (state[y] & LOGGED):
                    log_idx[nlog] = y
                    log_dist[nlog] = old
                    log_v[nlog] = vdist[y]
                    log_lab[nlog] = labels[y]
                    log_state[nlog] = state[y]
                    nlog += 1
                    state[y] |= LOGGED
                key = min(cand, old)
                dist[y] = key
                vdist[y] = max(vcand, key)
                labels[y] = lab
                # The VDIFF bit saves reading V of every neighbour in the update.
                # A value lowered by an update is no longer a seed's exact start.
                st = state[y] & ~STATUS
                if key < old:
                    st &= ~SEEDPIX
                if vdist[y] != key:
                    state[y] = st | TRIAL | VDIFF
                else:
                    state[y] = (st & ~VDIFF) | TRIAL
                if pos[y] >= 0:
                    _sift_up(hk, hv, pos, pos[y], key, y)
                else:
                    _sift_up(hk, hv, pos, hsize, key, y)
                    hsize += 1
    return DONE, hsize, nlog, npop


@njit(cache=True)
def clear_logged(state, log_idx, nlog):
    """Drop the LOGGED bit of the pixels logged in a finished run."""
    for t in range(nlog):
        state[log_idx[t]] &= ~LOGGED


@njit(cache=True)
def restore(dist, vdist, labels, state, log_idx, log_dist, log_v, log_lab, log_state):
    """Undo a logged march: put back each logged pixel's previous values."""
    for t in range(log_idx.shape[0] - 1, -1, -1):
        p = log_idx[t]
        dist[p] = log_dist[t]
        vdist[p] = log_v[t]
        labels[p] = log_lab[t]
        state[p] = log_state[t]


# --------------------------------------------------------------------------- flow
@njit(cache=True)
def upwind_flow(n0, n1, dist, state, offsets, ostride, weights, wstride, blocked, bstride, flow):
    """Discrete geodesic flow ``Σ_k w_k (U - m_k)_+ (±v_k)`` per pixel, normalised.

    It points from each pixel toward its upwind neighbours, i.e. along
    ``-D∇U`` (docs/design.md, "Monotone update"); zero at seeds and where nothing is upwind.
    """
    for yi in range(n0):
        for yj in range(n1):
            y = yi * n1 + yj
            yo = y * ostride
            yw = y * wstride
            f0 = 0.0
            f1 = 0.0
            u = dist[y]
            if np.isfinite(u) and (state[y] & STATUS) != OUTSIDE:
                for k in range(3):
                    w = weights[yw, k]
                    if w == 0.0:
                        continue
                    best = u
                    bs = 0
                    for s in range(2):
                        if (blocked[y * bstride] >> (2 * k + s)) & 1:
                            continue
                        sgn = 2 * s - 1
                        qi = yi + sgn * offsets[yo, k, 0]
                        qj = yj + sgn * offsets[yo, k, 1]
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
                        f0 += t * bs * offsets[yo, k, 0]
                        f1 += t * bs * offsets[yo, k, 1]
                nrm = np.sqrt(f0 * f0 + f1 * f1)
                if nrm > 0:
                    f0 /= nrm
                    f1 /= nrm
            flow[yi, yj, 0] = f0
            flow[yi, yj, 1] = f1
