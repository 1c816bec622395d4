"""Numba kernel of :mod:`.assemble`: each seed's distance to the nearest boundary chord.

The NumPy form took every (point, chord) pair in blocks of 512 points, with
four temporaries per block (0.5 s for 16,000 seeds and 2,000 chords); this is
the same expressions, one pair at a time, without them. Nothing here checks
its input.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def chord_distances(P, sa, sb):
    """Euclidean distance from each point of ``P`` (N, 2) to the nearest chord ``(sa[k], sb[k])``.

    A chord a point ends is ignored (its distance would be 0); ``inf`` when
    every chord is. Shape (N,).
    """
    n = P.shape[0]
    m = sa.shape[0]
    ax = np.empty(m)
    ay = np.empty(m)
    bx = np.empty(m)
    by = np.empty(m)
    ll = np.empty(m)
    for k in range(m):
        ax[k] = P[sa[k], 0]
        ay[k] = P[sa[k], 1]
        bx[k] = P[sb[k], 0] - ax[k]
        by[k] = P[sb[k], 1] - ay[k]
        ll[k] = max(bx[k] * bx[k] + by[k] * by[k], 1e-300)
    out = np.empty(n)
    for p in range(n):
        px = P[p, 0]
        py = P[p, 1]
        best = np.inf
        for k in range(m):
            if sa[k] == p or sb[k] == p:
                continue
            t = ((px - ax[k]) * bx[k] + (py - ay[k]) * by[k]) / ll[k]
            t = min(max(t, 0.0), 1.0)
            dx = px - (ax[k] + t * bx[k])
            dy = py - (ay[k] + t * by[k])
            d = np.sqrt(dx * dx + dy * dy)
            if d < best:
                best = d
        out[p] = best
    return out
