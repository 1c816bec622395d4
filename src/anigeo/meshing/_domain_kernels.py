"""Numba kernels of :mod:`anigeo.domain`: rasterising a polygon onto the pixel grid."""

from __future__ import annotations

import numpy as np
from numba import njit

#: A pixel centre this close (pixels) to a polygon edge counts as on it.
EDGE_EPS = 1e-7


@njit(cache=True)
def toggle_polygon(ring, out):
    """XOR into ``out`` (n0, n1) the pixels whose centre is inside or on ``ring``.

    ``ring`` (m, 2) holds pixel coordinates ``(i, j)``, the last vertex joined
    to the first. Inside is the even-odd rule on each row (a scanline over the
    edges' crossings); centres within ``EDGE_EPS`` of an edge are inside too,
    as with scikit-image's ``draw.polygon``, so that a polygon on whole pixel
    coordinates keeps its boundary pixels.
    """
    n0, n1 = out.shape
    m = ring.shape[0]
    lo = max(int(np.ceil(ring[:, 0].min() - EDGE_EPS)), 0)
    hi = min(int(np.floor(ring[:, 0].max() + EDGE_EPS)), n0 - 1)
    xs = np.empty(m, dtype=np.float64)
    row = np.zeros(n1, dtype=np.bool_)
    for i in range(lo, hi + 1):
        y = float(i)
        # crossings of the row with the edges (half-open in i: each crossing once)
        k = 0
        for a in range(m):
            b = a - 1 if a > 0 else m - 1
            ya, yb = ring[a, 0], ring[b, 0]
            if (ya <= y < yb) or (yb <= y < ya):
                xs[k] = ring[a, 1] + (y - ya) * (ring[b, 1] - ring[a, 1]) / (yb - ya)
                k += 1
        row[:] = False
        if k >= 2:
            xk = np.sort(xs[:k])
            for p in range(0, k - 1, 2):
                c0 = max(int(np.ceil(xk[p])), 0)
                c1 = min(int(np.ceil(xk[p + 1])) - 1, n1 - 1)  # [x0, x1): x1 itself is on an edge
                for c in range(c0, c1 + 1):
                    row[c] = True
        # centres on an edge
        for a in range(m):
            b = a - 1 if a > 0 else m - 1
            ya, yb = ring[a, 0], ring[b, 0]
            if min(ya, yb) - EDGE_EPS > y or max(ya, yb) + EDGE_EPS < y:
                continue
            xa, xb = ring[a, 1], ring[b, 1]
            if abs(yb - ya) <= EDGE_EPS:  # horizontal edge on this row: the whole span
                c0 = max(int(np.ceil(min(xa, xb) - EDGE_EPS)), 0)
                c1 = min(int(np.floor(max(xa, xb) + EDGE_EPS)), n1 - 1)
                for c in range(c0, c1 + 1):
                    row[c] = True
                continue
            t = (y - ya) / (yb - ya)
            t = min(max(t, 0.0), 1.0)
            x = xa + t * (xb - xa)
            c = int(np.rint(x))
            if 0 <= c < n1 and abs(x - c) <= EDGE_EPS:
                row[c] = True
        for c in range(n1):
            if row[c]:
                out[i, c] = not out[i, c]
