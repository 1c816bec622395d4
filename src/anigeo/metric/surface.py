"""Metrics of surfaces given as height maps or parametrisations (first fundamental form).

See docs/design.md, "Surface metrics".
"""

from __future__ import annotations

import numpy as np

from .._validate import first_index, grid_spacing, image_array, keyword_only
from .tensor import Metric

__all__ = ["surface_metric", "parametric_surface_metric"]


# --------------------------------------------------------------------------- surfaces
@keyword_only("spacing", after=1)
def surface_metric(z, *, spacing: float = 1.0) -> Metric:
    """First fundamental form of a height field: ``H = Id + ∇z ∇zᵀ`` (paper Fig. 1, right).

    Parameters
    ----------
    z : array_like, shape (n0, n1)
        Heights, in the same physical unit as ``spacing``.
    spacing : float
        Physical size of a pixel. ``∇z`` is taken per physical unit (central
        differences, second-order one-sided at the border), so lengths are
        physical when the metric is used with ``fast_marching(..., spacing=spacing)``.

    Returns
    -------
    Metric, shape (n0, n1)
        The length ``sqrt(dxᵀ H dx)`` of a step ``dx`` in the plane is the
        length of its lift on the surface ``(i, j, z(i, j))``. Exact for
        planes.

    Examples
    --------
    On the plane ``z = j``, a step along ``j`` is ``√2`` times longer:

    >>> import numpy as np
    >>> from anigeo import surface_metric
    >>> z = np.broadcast_to(np.arange(40.0), (30, 40))
    >>> H = surface_metric(z)
    >>> float(H.h00[10, 10]), float(H.h11[10, 10])
    (1.0, 2.0)
    """
    zz = image_array(z, "z", channels=False)
    h = grid_spacing(spacing)
    gi, gj = np.gradient(zz, h, edge_order=2 if min(zz.shape) >= 3 else 1)
    return Metric._from_components(1.0 + gi * gi, gi * gj, 1.0 + gj * gj, "surface metric")


@keyword_only("spacing", after=1)
def parametric_surface_metric(X, *, spacing: float = 1.0) -> Metric:
    """First fundamental form of a parametrised surface ``(i, j) → X(i, j) ∈ R³``.

    ``H = [[X_i·X_i, X_i·X_j], [X_i·X_j, X_j·X_j]]`` with ``X_i = ∂X/∂i``
    (central differences, per physical unit ``spacing`` of the parameter grid).

    Parameters
    ----------
    X : array_like, shape (n0, n1, 3)
        Points of the surface; ``X = (i, j, z)`` gives :func:`surface_metric`.
    spacing : float
        Physical size of a parameter pixel.

    Returns
    -------
    Metric, shape (n0, n1)

    Raises
    ------
    ValueError
        Non-finite points, or a singular parametrisation (``X_i`` and ``X_j``
        parallel or zero, e.g. at the poles of a latitude-longitude sphere):
        the message names the first such pixel.

    Examples
    --------
    A cylinder of radius 10 around the ``i`` axis, ``j`` the angle in steps of
    0.05 rad: an angular step is half a unit long.

    >>> import numpy as np
    >>> from anigeo import parametric_surface_metric
    >>> i, j = np.indices((30, 40), dtype=float)
    >>> X = np.stack([i, 10 * np.cos(0.05 * j), 10 * np.sin(0.05 * j)], axis=-1)
    >>> H = parametric_surface_metric(X)
    >>> round(float(H.h00[15, 20]), 3), round(float(H.h11[15, 20]), 3)
    (1.0, 0.25)
    """
    arr = image_array(X, "X")
    if arr.ndim != 3 or arr.shape[2] != 3:
        raise ValueError(f"X must have shape (n0, n1, 3), got {arr.shape}")
    h = grid_spacing(spacing)
    order = 2 if min(arr.shape[:2]) >= 3 else 1
    xi, xj = np.gradient(arr, h, axis=(0, 1), edge_order=order)
    g00 = np.einsum("...k,...k->...", xi, xi)
    g01 = np.einsum("...k,...k->...", xi, xj)
    g11 = np.einsum("...k,...k->...", xj, xj)
    det = g00 * g11 - g01 * g01
    bad = ~(det > 1e-12 * np.maximum(g00 * g11, np.finfo(float).tiny))
    if bad.any():
        raise ValueError(
            f"X is a singular parametrisation at pixel {first_index(bad)} "
            "(X_i and X_j parallel or zero): its first fundamental form is not definite"
        )
    return Metric._from_components(g00, g01, g11, "surface metric")
