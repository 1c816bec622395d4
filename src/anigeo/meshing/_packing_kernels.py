"""Numba kernel of :mod:`.packing`: greedy metric-disk packing on an occupancy raster."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _paint(blocked, i0, j0, a, b, c, r2):
    """Mark the pixels ``d`` with ``dᵀ M d < r2`` around ``(i0, j0)``, ``M = [[a, b], [b, c]]``.

    Row by row: for a row offset ``di`` the ``dj`` solving
    ``c dj² + 2 b di dj + a di² < r2`` form one interval.
    """
    n0, n1 = blocked.shape
    # At least the 8 neighbours: where a target edge spans under a pixel the
    # points stay about 2 px apart (1.4 px after the jitter), not one per pixel.
    for i in range(max(0, i0 - 1), min(n0, i0 + 2)):
        for j in range(max(0, j0 - 1), min(n1, j0 + 2)):
            blocked[i, j] = True
    det = a * c - b * b
    if det <= 0.0 or c <= 0.0:
        return
    ri = math.sqrt(r2 * c / det)
    lo_i = max(0, i0 - int(math.floor(ri)))
    hi_i = min(n0 - 1, i0 + int(math.floor(ri)))
    for i in range(lo_i, hi_i + 1):
        di = float(i - i0)
        disc = b * b * di * di - c * (a * di * di - r2)
        if disc < 0.0:
            continue
        s = math.sqrt(disc)
        # roots of c dj² + 2 b di dj + (a di² - r2) = 0
        x0 = (-b * di - s) / c
        x1 = (-b * di + s) / c
        lo_j = max(0, j0 + int(math.ceil(x0)))
        hi_j = min(n1 - 1, j0 + int(math.floor(x1)))
        for j in range(lo_j, hi_j + 1):
            blocked[i, j] = True


@njit(cache=True)
def pack_disks(order, n1, blocked, h00, h01, h11, r2, fixed, max_out):
    """Greedy packing: each candidate pixel not yet covered becomes a point.

    ``order`` (m,) int64 flat pixel indices, tried in that order; ``blocked``
    (n0, n1) bool, the pixels already covered (painted in place); ``fixed``
    (k, 2) float64 points (pixel units) whose disks are painted first; the
    disk of a point ``q`` is ``{x : (x - q)ᵀ M(q) (x - q) < r2}`` with ``M`` the
    pixel-unit metric at the pixel of ``q``. Returns the accepted flat
    indices, at most ``max_out`` (then the last entry is -1: the budget ran
    out).
    """
    n0 = blocked.shape[0]
    for k in range(fixed.shape[0]):
        i0 = min(max(int(round(fixed[k, 0])), 0), n0 - 1)
        j0 = min(max(int(round(fixed[k, 1])), 0), n1 - 1)
        _paint(blocked, i0, j0, h00[i0, j0], h01[i0, j0], h11[i0, j0], r2)
    out = np.empty(max_out + 1, dtype=np.int64)
    n = 0
    for t in range(order.shape[0]):
        p = order[t]
        i0 = p // n1
        j0 = p - i0 * n1
        if blocked[i0, j0]:
            continue
        if n == max_out:
            out[n] = -1
            return out[: n + 1]
        out[n] = p
        n += 1
        _paint(blocked, i0, j0, h00[i0, j0], h01[i0, j0], h11[i0, j0], r2)
    return out[:n]
