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
