"""Numba kernel of :mod:`.coarse`: the per-pixel edge or cell measure behind ``k`` and ``f``.

One pass over the mask writing one value per domain pixel, with the
floating-point expressions of the NumPy formulation it replaced (so the
quantiles, hence ``k`` and ``f``, are the same bit for bit): that form
gathered the three components over the mask and built five or six
temporaries of the domain's size, 1.4 s of a 3201² mesh call
(docs/design.md, Meshing, "Cost"). Nothing here checks its input.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def pixel_measures(h00, h01, h11, mask, size, spacing, cell_area):
    """One value per pixel of ``mask``, in flat order, shape (n_inside,).

    ``cell_area`` False: the target edge's pixel length in the strongest
    direction, ``size / (spacing sqrt(λmax))``. True: the pixel area of a
    unit cell, ``size / (spacing sqrt(det H))`` with ``size`` and
    ``spacing`` already squared by the caller (as the NumPy form did) and
    ``det`` floored at 1e-300. ``h00, h01, h11`` (n0, n1) float64 and
    ``mask`` (n0, n1) bool, C-contiguous.
    """
    a = h00.ravel()
    b = h01.ravel()
    c = h11.ravel()
    m = mask.ravel()
    n = 0
    for p in range(m.shape[0]):
        if m[p]:
            n += 1
    out = np.empty(n, np.float64)
    k = 0
    for p in range(m.shape[0]):
        if not m[p]:
            continue
        x = a[p]
        y = b[p]
        z = c[p]
        if cell_area:
            out[k] = size / (spacing * np.sqrt(max(x * z - y * y, 1e-300)))
        else:
            lmax = 0.5 * (x + z) + np.sqrt(0.25 * (x - z) ** 2 + y * y)
            out[k] = size / (spacing * np.sqrt(max(lmax, 1e-300)))
        k += 1
    return out


@njit(cache=True)
def stretch_shortfalls(h00, h01, h11, mask, size, spacing, k, k0, k1, min_edge, min_area, stride):
    """Pixels of ``mask`` whose unit cell the ``(k0, k1)`` grid resolves worse than ``(k, k)``.

    On the grid of every ``k0``-th row and ``k1``-th column a pixel's unit
    cell has its shortest edge ``size / sqrt(λmax(G))`` and its area
    ``size² / sqrt(det G)`` in grid pixels, ``G = spacing² K H K`` with
    ``K = diag(k0, k1)``. A pixel falls short where its edge is under
    ``min_edge`` and under its edge on the square grid of factor ``k``, or its
    area under ``min_area`` and under its area there (to a relative 1e-9).
    Returns ``(short, n)``, over every ``stride``-th row of the mask.
    """
    n0, n1 = mask.shape
    s2 = spacing * spacing
    e2 = (size / min_edge) ** 2  # an edge is under min_edge where λmax > size² / min_edge²
    a2 = (size * size / min_area) ** 2  # an area is under min_area where det > (size² / min_area)²
    tol = 1.0 + 1e-9
    short = 0
    n = 0
    for i in range(0, n0, stride):
        for j in range(n1):
            if not mask[i, j]:
                continue
            n += 1
            x = h00[i, j]
            y = h01[i, j]
            z = h11[i, j]
            # the square grid's G is k² s² H: its λmax and det scale as k² and k⁴
            lam = 0.5 * (x + z) + np.sqrt(0.25 * (x - z) ** 2 + y * y)
            det = x * z - y * y
            lam_sq = s2 * k * k * lam
            det_sq = s2 * s2 * k**4 * det
            x *= s2 * k0 * k0
            y *= s2 * k0 * k1
            z *= s2 * k1 * k1
            lam_st = 0.5 * (x + z) + np.sqrt(0.25 * (x - z) ** 2 + y * y)
            det_st = x * z - y * y
            if lam_st > max(e2, lam_sq) * tol or det_st > max(a2, det_sq) * tol:
                short += 1
    return short, n
