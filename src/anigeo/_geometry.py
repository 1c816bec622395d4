"""Plane geometry on arrays of 2-D points, shared by every package (no internal imports).

Points are ``(..., 2)`` arrays; every function broadcasts over the leading
axes. The numba kernels keep their own scalar arithmetic (a call on arrays
there would cost more than the product itself).
"""

from __future__ import annotations

import numpy as np


def cross(u, v) -> np.ndarray:
    """The 2-D cross product ``u₀ v₁ - u₁ v₀`` of vectors ``(..., 2)``.

    Examples
    --------
    >>> cross([1.0, 0.0], [0.0, 1.0])
    array(1.)
    """
    u, v = np.asarray(u), np.asarray(v)
    return np.asarray(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0])


def orient(a, b, c) -> np.ndarray:
    """Twice the signed area of the triangles ``(a, b, c)``: ``cross(b - a, c - a)``.

    Positive when ``c`` lies to the left of ``a → b`` in the ``(x₀, x₁)``
    plane, zero when the three points are collinear.

    Examples
    --------
    >>> orient([0.0, 0.0], [1.0, 0.0], [0.0, 1.0])
    array(1.)
    """
    a = np.asarray(a)
    return cross(np.asarray(b) - a, np.asarray(c) - a)
