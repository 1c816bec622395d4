"""Numba kernel of the scale-axis pruning of a medial axis.

See docs/design.md, "Medial-axis and boundary-distance metrics".

The second kernel, :func:`grade_sizes`, bounds the growth of a size field
(the metric gradation); the last two bring a metric computed on a coarser
grid to the full one (:func:`upsample_blocks`, :func:`lengths_to_components`).

Nothing here checks its input: :func:`anigeo.metric.medial_axis_metric` does.

Every inside pixel ``x`` receives the medial ball ``(q, r_q)`` that maximises
``r_q - |x - q| / s`` over the axis pixels ``q`` (a cone of slope ``1/s`` on
each ball): ``r_q - |p - q| / s > r_p`` says that the ball of ``p`` scaled by
``s`` lies inside the ball of ``q`` scaled by ``s``, so ``p`` is not on the
scale axis. The maximiser is propagated as in a vector distance transform
(the source's coordinates travel, the distance is exact Euclidean to it), in
raster sweeps through inside pixels only (balls do not merge across a wall),
until nothing changes.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _offer(i, j, ni, nj, src, val, si, sj, rr, inv_s):
    """Offer the source of pixel ``(ni, nj)`` to ``(i, j)``; True if it is taken."""
    k = src[ni, nj]
    if k < 0:
        return False
    di = i - si[k]
    dj = j - sj[k]
    v = rr[k] - np.sqrt(di * di + dj * dj) * inv_s
    if v > val[i, j] + 1e-9:
        val[i, j] = v
        src[i, j] = k
        return True
    return False


@njit(cache=True)
def scale_axis_sources(inside, si, sj, rr, s, max_sweeps):
    """Index (into ``si, sj, rr``) of each pixel's dominant ball, -1 outside.

    ``inside`` is the domain, ``(si[k], sj[k])`` the axis pixels and ``rr[k]``
    their radii (pixels), ``s >= 1`` the scale factor.
    """
    n0, n1 = inside.shape
    src = np.full((n0, n1), -1, np.int64)
    val = np.full((n0, n1), -np.inf)
    for k in range(si.shape[0]):
        src[si[k], sj[k]] = k
        val[si[k], sj[k]] = rr[k]
    inv_s = 1.0 / s
    for _ in range(max_sweeps):
        changed = False
        # top to bottom: from the row above and the left, then from the right
        for i in range(n0):
            for j in range(n1):
                if not inside[i, j]:
                    continue
                for di, dj in ((-1, -1), (-1, 0), (-1, 1), (0, -1)):
                    ni, nj = i + di, j + dj
                    if 0 <= ni < n0 and 0 <= nj < n1 and inside[ni, nj]:
                        changed |= _offer(i, j, ni, nj, src, val, si, sj, rr, inv_s)
            for j in range(n1 - 2, -1, -1):
                if inside[i, j] and inside[i, j + 1]:
                    changed |= _offer(i, j, i, j + 1, src, val, si, sj, rr, inv_s)
        # bottom to top: from the row below and the right, then from the left
        for i in range(n0 - 1, -1, -1):
            for j in range(n1 - 1, -1, -1):
                if not inside[i, j]:
                    continue
                for di, dj in ((1, 1), (1, 0), (1, -1), (0, 1)):
                    ni, nj = i + di, j + dj
                    if 0 <= ni < n0 and 0 <= nj < n1 and inside[ni, nj]:
                        changed |= _offer(i, j, ni, nj, src, val, si, sj, rr, inv_s)
            for j in range(1, n1):
                if inside[i, j] and inside[i, j - 1]:
                    changed |= _offer(i, j, i, j - 1, src, val, si, sj, rr, inv_s)
        if not changed:
            break
    return src


@njit(cache=True, inline="always")
def _lower(h, inside, v, ni, nj, step):
    """``min(v, h[ni, nj] + step)`` if ``(ni, nj)`` (in the grid) is an inside pixel."""
    if inside[ni, nj]:
        w = h[ni, nj] + step
        if w < v:
            return w
    return v


@njit(cache=True)
def _grown(queue, head, count):
    """A ring buffer twice the size of the full ``queue``, its ``count`` entries from 0."""
    out = np.empty(2 * queue.shape[0], np.int64)
    for t in range(count):
        out[t] = queue[(head + t) % queue.shape[0]]
    return out, 0


_NB8 = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))


@njit(cache=True)
def grade_sizes(h, inside, slope):
    """Bound the growth of a size field in place: ``h(x) <= h(y) + slope |x - y|``.

    ``h`` (n0, n1) float64 sizes in pixels, ``inside`` (n0, n1) bool: the
    bound is propagated through inside pixels only (a size does not leak
    across a wall to another part), along paths of the 3 x 3 chamfer (steps
    1 and √2, within 8% of Euclidean lengths). The result is the min-plus
    fixed point ``h(x) = min(h(x), min_y h(y) + step(x, y))``: one forward
    and one backward raster sweep settle a convex domain; paths that bend
    around walls are finished by a FIFO of the pixels whose value still
    lowers a neighbour (label correcting), which touches only those paths
    where repeated sweeps cost a pass over the whole grid each (the
    backward sweep queues them: after it, a pixel can only lower the
    neighbours that sweep visited before it). Every path
    sums its steps from its source outward in either case, so the values do
    not depend on the order. Returns the number of pixels the FIFO lowered.
    """
    n0, n1 = h.shape
    d1 = slope
    d2 = slope * 1.4142135623730951
    for i in range(n0):
        for j in range(n1):
            if not inside[i, j]:
                continue
            v = h[i, j]
            if i > 0:
                if j > 0:
                    v = _lower(h, inside, v, i - 1, j - 1, d2)
                v = _lower(h, inside, v, i - 1, j, d1)
                if j + 1 < n1:
                    v = _lower(h, inside, v, i - 1, j + 1, d2)
            if j > 0:
                v = _lower(h, inside, v, i, j - 1, d1)
            h[i, j] = v
    # A ring buffer of pixels to relax from; a pixel is in it at most once. It
    # starts small and doubles when full: a nearly graded field queues few
    # pixels, and a buffer of the grid's size was fresh memory on every call.
    n = n0 * n1
    queue = np.empty(min(n, 4096), np.int64)
    queued = np.zeros(n, np.bool_)
    head = 0
    count = 0
    for i in range(n0 - 1, -1, -1):
        for j in range(n1 - 1, -1, -1):
            if not inside[i, j]:
                continue
            v = h[i, j]
            if i + 1 < n0:
                if j + 1 < n1:
                    v = _lower(h, inside, v, i + 1, j + 1, d2)
                v = _lower(h, inside, v, i + 1, j, d1)
                if j > 0:
                    v = _lower(h, inside, v, i + 1, j - 1, d2)
            if j + 1 < n1:
                v = _lower(h, inside, v, i, j + 1, d1)
            h[i, j] = v
            # v is final: the pixels this sweep visits later relax from it, so only
            # those it visited before can still be lowered by it. Marking it here
            # spares a third pass over the grid's neighbourhoods.
            low = False
            if i + 1 < n0:
                if j + 1 < n1 and inside[i + 1, j + 1] and v + d2 < h[i + 1, j + 1]:
                    low = True
                elif inside[i + 1, j] and v + d1 < h[i + 1, j]:
                    low = True
                elif j > 0 and inside[i + 1, j - 1] and v + d2 < h[i + 1, j - 1]:
                    low = True
            if not low and j + 1 < n1 and inside[i, j + 1] and v + d1 < h[i, j + 1]:
                low = True
            if low:
                queued[i * n1 + j] = True
    # Seeded in raster order: from the reverse order the FIFO lowered the
    # winding legs of the 4096² horse ten times as often (same fixed point).
    for p in range(n):
        if queued[p]:
            if count == queue.shape[0]:
                queue, head = _grown(queue, head, count)
            queue[(head + count) % queue.shape[0]] = p
            count += 1
    lowered = 0
    while count > 0:
        p = queue[head]
        head = (head + 1) % queue.shape[0]
        count -= 1
        queued[p] = False
        i = p // n1
        j = p - i * n1
        for t in range(8):
            ni = i + _NB8[t][0]
            nj = j + _NB8[t][1]
            step = d2 if _NB8[t][0] != 0 and _NB8[t][1] != 0 else d1
            if 0 <= ni < n0 and 0 <= nj < n1 and inside[ni, nj]:
                w = h[i, j] + step
                if w < h[ni, nj]:
                    h[ni, nj] = w
                    lowered += 1
                    q = ni * n1 + nj
                    if not queued[q]:
                        if count == queue.shape[0]:
                            queue, head = _grown(queue, head, count)
                        queue[(head + count) % queue.shape[0]] = q
                        queued[q] = True
                        count += 1
    return lowered


@njit(cache=True)
def _block_coordinates(n, nc, f):
    """Lower block index and weight of pixel centres ``0 .. n-1`` between block centres."""
    i0 = np.empty(n, np.int64)
    w = np.empty(n)
    for i in range(n):
        c = (i - (f - 1) / 2.0) / f
        c = min(max(c, 0.0), nc - 1.0)
        k = min(int(c), max(nc - 2, 0))
        i0[i] = k
        w[i] = c - k
    return i0, w


@njit(cache=True, inline="always")
def _bilinear(a, k, k1, u, m, m1, v):
    """Bilinear interpolation of ``a``: rows ``k, k1`` (weight ``u``), columns ``m, m1`` (``v``)."""
    top = a[k, m] + v * (a[k, m1] - a[k, m])
    bottom = a[k1, m] + v * (a[k1, m1] - a[k1, m])
    return top + u * (bottom - top)


@njit(cache=True, inline="always")
def _half_rad(a, b, c):
    """Mean and half-gap of the eigenvalues of ``[[a, b], [b, c]]``: ``λ = half ± rad``."""
    return 0.5 * (a + c), np.sqrt(0.25 * (a - c) * (a - c) + b * b)


@njit(cache=True)
def upsample_blocks(a, f, scale, out):
    """``scale`` times the bilinear interpolation of block values ``a`` at pixel centres.

    Block ``I`` of ``a`` covers pixels ``f I ... f I + f - 1`` of ``out``, its
    value sits at their centre ``f I + (f - 1) / 2``; past the outer block
    centres the value is held.
    """
    nc0, nc1 = a.shape
    n0, n1 = out.shape
    i0, wi = _block_coordinates(n0, nc0, f)
    j0, wj = _block_coordinates(n1, nc1, f)
    for i in range(n0):
        k = i0[i]
        k1 = min(k + 1, nc0 - 1)
        u = wi[i]
        for j in range(n1):
            m = j0[j]
            out[i, j] = scale * _bilinear(a, k, k1, u, m, min(m + 1, nc1 - 1), wj[j])


@njit(cache=True)
def lengths_to_components(h_along, h_across, c2, s2, hmin, sp, h00, h01, h11):
    """Metric components of unit lengths along and across ``θ``, given as ``(cos 2θ, sin 2θ)``.

    Lengths in pixels: ``h_across`` is floored at ``hmin`` and kept ``<=
    h_along``, both times ``sp``; the direction pair is renormalised (an
    interpolated one is shorter than 1), ``θ = 0`` where it vanishes.
    ``H = λ1 e1 e1ᵀ + λ2 e2 e2ᵀ`` with ``e1 e1ᵀ = (I + [[c, s], [s, -c]]) / 2``.
    The outputs may be the input arrays (each pixel is read before it is
    written), which spares three grid-sized arrays.
    """
    n0, n1 = h00.shape
    for i in range(n0):
        for j in range(n1):
            across = max(min(h_across[i, j], h_along[i, j]), hmin)
            along = max(h_along[i, j], across)
            c = c2[i, j]
            s = s2[i, j]
            norm = np.sqrt(c * c + s * s)
            if norm < 1e-12:
                c, s = 1.0, 0.0
            else:
                c /= norm
                s /= norm
            lam1 = 1.0 / (along * sp) ** 2
            lam2 = 1.0 / (across * sp) ** 2
            mean = 0.5 * (lam1 + lam2)
            half = 0.5 * (lam1 - lam2)
            h00[i, j] = mean + half * c
            h01[i, j] = half * s
            h11[i, j] = mean - half * c


@njit(cache=True)
def bound_width(h00, h01, h11, hb, f, aspect, tol, inside, size, write, out00, out01, out11):
    """Bound each tensor's edges by the width: shortest at most ``hb``, longest ``aspect hb``.

    ``h00, h01, h11`` (n0, n1) the metric (per physical unit); ``hb`` the
    largest element size across (physical units) on blocks of ``f x f``
    pixels, interpolated bilinearly at each pixel (:func:`upsample_blocks`);
    ``size`` the metric edge length of the mesh. With ``need = (size / hb)²``
    (the eigenvalue of an edge of ``hb``): where the larger eigenvalue is
    below ``need`` (every edge longer than ``hb``) the tensor becomes
    ``need Id``; elsewhere the smaller one is raised to at least
    ``need / aspect²``, the eigenvectors kept. Edges within the share ``tol``
    of their bound are left alone. Returns the number of ``inside`` pixels
    changed; ``out*`` (may alias the inputs) are written only if ``write``,
    so that a first call can tell whether a copy is needed at all (fresh
    grid-sized arrays cost their pages).
    """
    n0, n1 = h00.shape
    nc0, nc1 = hb.shape
    i0, wi = _block_coordinates(n0, nc0, f)
    j0, wj = _block_coordinates(n1, nc1, f)
    count = 0
    s2 = size * size
    t2 = (1.0 + tol) * (1.0 + tol)
    inv_a2 = 1.0 / (aspect * aspect)
    for i in range(n0):
        k = i0[i]
        k1 = min(k + 1, nc0 - 1)
        u = wi[i]
        for j in range(n1):
            a = h00[i, j]
            b = h01[i, j]
            c = h11[i, j]
            m = j0[j]
            h = _bilinear(hb, k, k1, u, m, min(m + 1, nc1 - 1), wj[j])
            half, rad = _half_rad(a, b, c)
            lmax = half + rad
            lmin = half - rad
            need = s2 / (h * h)
            coarse = lmax * t2 < need
            if not coarse and not lmin * t2 < need * inv_a2:
                if write:
                    out00[i, j] = a
                    out01[i, j] = b
                    out11[i, j] = c
                continue
            if inside[i, j]:
                count += 1
            if not write:
                continue
            if coarse:
                out00[i, j] = need
                out01[i, j] = 0.0
                out11[i, j] = need
                continue
            lo = need * inv_a2
            # lmax e eᵀ + lo (I - e eᵀ), e the unit eigenvector of λ_max,
            # e eᵀ = (H - λ_min I) / (λ_max - λ_min)
            w = 1.0 / (2.0 * rad)
            e00 = (a - lmin) * w
            e01 = b * w
            e11 = (c - lmin) * w
            out00[i, j] = lo + (lmax - lo) * e00
            out01[i, j] = (lmax - lo) * e01
            out11[i, j] = lo + (lmax - lo) * e11
    return count


@njit(cache=True)
def longest_edges(h00, h01, h11, inside, size):
    """Largest ``size / sqrt(λ_max)`` and ``size / sqrt(λ_min)`` over the ``inside`` pixels.

    The longest of the shortest edges and the longest edge (physical units).
    """
    short = 0.0
    long = 0.0
    n0, n1 = h00.shape
    for i in range(n0):
        for j in range(n1):
            if inside[i, j]:
                half, rad = _half_rad(h00[i, j], h01[i, j], h11[i, j])
                short = max(short, size / np.sqrt(half + rad))
                long = max(long, size / np.sqrt(max(half - rad, 1e-300)))
    return short, long
