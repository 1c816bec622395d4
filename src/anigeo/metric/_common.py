"""Small helpers shared by the metric-design modules (the generic checks are in ``_validate``)."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .tensor import TensorField


def _as_field(T, name: str = "T") -> TensorField:
    if not isinstance(T, TensorField):
        raise TypeError(f"{name} must be an anigeo TensorField or Metric, got {type(T).__name__}")
    return T


def _psd(h00, h01, h11) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Project tensors that are PSD up to rounding back onto the PSD cone.

    Rank-one tensors ``v vᵀ`` (a straight edge, or the unsmoothed field) have a
    determinant that rounds to about ``-1e-16 tr²``; the off-diagonal term is
    shrunk by a relative 1e-12 so that :class:`TensorField` accepts them.
    """
    h00 = np.maximum(h00, 0.0)
    h11 = np.maximum(h11, 0.0)
    lim = np.sqrt(h00 * h11) * (1.0 - 1e-12)
    return h00, np.clip(h01, -lim, lim), h11


def _gradient(f: np.ndarray, sigma_grad: float) -> tuple[np.ndarray, np.ndarray]:
    """``(∂f/∂i, ∂f/∂j)`` of a 2-D array, per pixel, after Gaussian smoothing ``sigma_grad``.

    ``mode="reflect"`` mirrors the image at its border, so the derivative
    normal to the border vanishes there (no fake edge along the frame).
    """
    if sigma_grad > 0:
        gi = ndimage.gaussian_filter(f, sigma_grad, order=(1, 0), mode="reflect")
        gj = ndimage.gaussian_filter(f, sigma_grad, order=(0, 1), mode="reflect")
    else:
        gi, gj = np.gradient(f)
    return gi, gj
