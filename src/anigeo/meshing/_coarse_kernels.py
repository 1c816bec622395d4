"""Numba kernels of :mod:`.coarse`: the per-pixel edge and cell measures behind ``k`` and ``f``.

Each is one pass over the mask writing one value per domain pixel, with the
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
def edge_pixels(h00, h01, h11, mask, size, spacing):
    """``size / (spacing sqrt(λmax))`` at each pixel of ``mask``, in flat order, shape (n_inside,).

    ``h00, h01, h11`` (n0, n1) float64 and ``mask`` (n0, n1) bool, C-contiguous.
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
        z = c[p]
        y = b[p]
        lmax = 0.5 * (x + z) + np.sqrt(0.25 * (x - z) ** 2 + y * y)
        out[k] = size / (spacing * np.sqrt(max(lmax, 1e-300)))
        k += 1
    return out


@njit(cache=True)
def cell_area_pixels(h00, h01, h11, mask, size2, spacing2):
    """``size² / (spacing² sqrt(det H))`` at each pixel of ``mask``, flat order, shape (n_inside,).

    ``size2``, ``spacing2`` are the squares (taken by the caller, as the NumPy
    form did); ``det`` is floored at 1e-300.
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
        det = max(a[p] * c[p] - b[p] * b[p], 1e-300)
        out[k] = size2 / (spacing2 * np.sqrt(det))
        k += 1
    return out
