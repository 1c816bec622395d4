"""Input checks and small helpers shared by the metric-design modules."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .._validate import as_bool_mask
from .tensor import TensorField


def _first_bad(bad: np.ndarray) -> tuple[int, ...]:
    return tuple(int(v) for v in np.unravel_index(int(np.flatnonzero(bad)[0]), bad.shape))


def _as_image(image, name: str = "image", *, channels: bool = True) -> np.ndarray:
    """A float64 array ``(n0, n1)`` or ``(n0, n1, c)``, finite, at least 2x2 pixels."""
    try:
        arr = np.asarray(image)
    except Exception as exc:  # noqa: BLE001 - anything that numpy cannot read
        raise TypeError(f"{name} must be an array, got {type(image).__name__}") from exc
    if arr.dtype == bool:
        arr = arr.astype(np.float64)
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
        raise TypeError(f"{name} must be a numeric array, got dtype {arr.dtype}")
    if np.iscomplexobj(arr):
        raise TypeError(f"{name} must be real, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    ok_ndim = (2, 3) if channels else (2,)
    if arr.ndim not in ok_ndim:
        want = "(n0, n1) or (n0, n1, channels)" if channels else "(n0, n1)"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if arr.shape[0] < 2 or arr.shape[1] < 2 or (arr.ndim == 3 and arr.shape[2] < 1):
        raise ValueError(f"{name} must be at least 2x2 pixels, got shape {arr.shape}")
    fin = np.isfinite(arr) if arr.ndim == 2 else np.isfinite(arr).all(axis=2)
    if not fin.all():
        raise ValueError(f"{name} has a non-finite value (NaN or inf) at pixel {_first_bad(~fin)}")
    return arr


def _as_mask(mask, name: str = "mask") -> np.ndarray:
    m = as_bool_mask(mask, name)
    if m.shape[0] < 2 or m.shape[1] < 2:
        raise ValueError(f"{name} must be at least 2x2 pixels, got shape {m.shape}")
    return m


def _positive(value, name: str, *, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        rel = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {rel}, got {value!r}")
    return v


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
