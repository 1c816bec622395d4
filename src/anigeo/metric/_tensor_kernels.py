"""Numba kernels of the validation of a tensor field (:class:`anigeo.metric.TensorField`).

See docs/design.md, "Metrics".

One pass over the three components finds the first non-finite tensor and the
first tensor that fails the positivity test, with the same floating-point
expressions as the NumPy formulation it replaces, so that a field passes
exactly when it passed before. Without the temporaries of that formulation
(a determinant, a trace and several masks, each the grid's size) the
check of a 4096² metric no longer costs a gigabyte of fresh memory.

:func:`pixel_step_lengths` measures, the same way, how long a pixel is in a
metric, for the mesher's check that a target size is resolved.

Nothing here checks its input: :meth:`anigeo.metric.TensorField._set` and
:func:`anigeo.meshing.options.check_mesh_size` do.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def first_bad_tensor(h00, h01, h11, definite):
    """Flat indices ``(non-finite, not positive)`` of the first failing tensors, -1 if none.

    ``h00, h01, h11`` (n0, n1) float64 C-contiguous. ``definite``: the
    :class:`Metric` test ``h00 > 0, h11 > 0, det > 1e-14 h00 h11``; else the
    :class:`TensorField` one (semi-definite up to rounding,
    ``h00, h11 >= -1e-12 tr`` and ``det >= -1e-12 tr²``, ``tr = |h00| + |h11|``).
    The positivity test is applied to finite tensors only.
    """
    a = h00.ravel()
    b = h01.ravel()
    c = h11.ravel()
    first_nonfinite = -1
    first_bad = -1
    for p in range(a.shape[0]):
        x = a[p]
        y = b[p]
        z = c[p]
        if not (np.isfinite(x) and np.isfinite(y) and np.isfinite(z)):
            if first_nonfinite < 0:
                first_nonfinite = p
            continue
        if first_bad >= 0:
            continue
        det = x * z - y * y
        if definite:
            ok = x > 0 and z > 0 and det > 1e-14 * (x * z)
        else:
            tr = abs(x) + abs(z)
            ok = not (x < -1e-12 * tr or z < -1e-12 * tr or det < -1e-12 * tr * tr)
        if not ok:
            first_bad = p
    return first_nonfinite, first_bad


@njit(cache=True)
def pixel_step_lengths(h00, h01, h11, mask, size, spacing):
    """``(inside, short, lo, hi)`` of the metric length of a one-pixel step on ``mask``.

    The step is taken along the strongest direction: ``spacing sqrt(λmax)``,
    with the expressions of the NumPy formulation of
    :func:`anigeo.meshing.options.check_mesh_size` it replaced. ``inside``
    counts the pixels of ``mask`` (n0, n1) bool, ``short`` those where
    ``size`` is below that length, ``lo`` / ``hi`` are its extremes on
    ``mask`` (``inf`` / ``-inf`` if the mask is empty). One pass without the
    gathered copies and temporaries of the NumPy form (five arrays of the
    mask's size: about a second on a 3201² grid).
    """
    a = h00.ravel()
    b = h01.ravel()
    c = h11.ravel()
    m = mask.ravel()
    inside = 0
    short = 0
    lo = np.inf
    hi = -np.inf
    for p in range(a.shape[0]):
        if not m[p]:
            continue
        x = a[p]
        z = c[p]
        lam = 0.5 * (x + z) + np.sqrt(0.25 * (x - z) ** 2 + b[p] * b[p])
        step = spacing * np.sqrt(lam)
        inside += 1
        if size < step:
            short += 1
        lo = min(lo, step)
        hi = max(hi, step)
    return inside, short, lo, hi
