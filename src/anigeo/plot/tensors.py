"""Tensor fields drawn as ellipses on a subsampled grid."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import EllipseCollection

from ..metric import Metric, TensorField
from .maps import grid_axes, new_axes


def tensors(
    field,
    image=None,
    ax=None,
    *,
    step: int | None = None,
    normalize: str = "global",
    color="tab:red",
    cmap: str = "gray",
    title: str | None = None,
):
    """Draw a tensor field as ellipses, one every ``step`` pixels.

    A :class:`~anigeo.metric.Metric` is drawn as its unit balls
    ``{x : xᵀ H x ≤ 1}`` (semi-axes ``1/sqrt(λ)``: long where travel is cheap);
    any other :class:`~anigeo.metric.TensorField` (a structure tensor) with
    semi-axes ``sqrt(λ)`` (long along its first eigenvector, zero for a zero
    tensor).

    Parameters
    ----------
    field : TensorField or Metric, shape (n0, n1)
    image : ndarray, shape (n0, n1) or (n0, n1, 3), optional
        Background image.
    ax : matplotlib Axes, optional
        Drawn into a new figure when omitted.
    step : int, optional
        Grid subsampling in pixels (default: about 24 ellipses along the
        longer side).
    normalize : {"global", "each"}
        ``"global"``: one scale for all ellipses, the largest fills a cell,
        so sizes compare (a sparse structure tensor looks sparse).
        ``"each"``: every ellipse fills its cell, showing shape and
        orientation only.
    color, cmap : matplotlib colours
        Ellipse edge colour, colour map of a gray background.
    title : str, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import anigeo
    >>> from anigeo.plot import subplots, tensors
    >>> metric = anigeo.Metric.from_eigen(0.3, 4.0, 1.0, shape=(30, 40))
    >>> fig, ax = subplots()
    >>> ax = tensors(metric, ax=ax, step=5)
    >>> len(ax.collections[0].get_offsets())  # 6 x 8 ellipses
    48
    """
    if not isinstance(field, TensorField):
        raise TypeError(f"field must be a TensorField or Metric, got {type(field).__name__}")
    if normalize not in ("global", "each"):
        raise ValueError(f"normalize must be 'global' or 'each', got {normalize!r}")
    n0, n1 = field.shape
    if step is None:
        step = max(1, int(round(max(n0, n1) / 24)))
    step = int(step)
    if step < 1:
        raise ValueError(f"step must be a positive integer, got {step}")
    if ax is None:
        ax = new_axes((5, 5 * n0 / max(n1, 1) + 0.3))
    if image is not None:
        ax.imshow(image, cmap=cmap, interpolation="nearest")
    half = step // 2
    ii, jj = np.mgrid[half:n0:step, half:n1:step]
    lam1, lam2, e1 = (a[ii, jj] for a in field.eigen())
    if isinstance(field, Metric):
        # unit ball: the axis along e2 (smaller eigenvalue) is the longer one
        a1, a2 = 1.0 / np.sqrt(lam1), 1.0 / np.sqrt(lam2)
    else:
        a1, a2 = np.sqrt(np.maximum(lam1, 0.0)), np.sqrt(np.maximum(lam2, 0.0))
    big = np.maximum(a1, a2)
    if normalize == "each":
        scale = np.where(big > 0, 0.9 * step / np.where(big > 0, big, 1.0), 0.0)
    else:
        top = float(big.max()) if big.size else 0.0
        scale = 0.9 * step / top if top > 0 else 0.0
    # Data coordinates are (x, y) = (j, i); the angle of the first axis (along e1)
    # is taken in data space, so it stays right with imshow's downward y axis.
    angles = np.degrees(np.arctan2(e1[..., 0], e1[..., 1]))
    coll = EllipseCollection(
        (a1 * scale).ravel(),
        (a2 * scale).ravel(),
        angles.ravel(),
        units="xy",
        offsets=np.column_stack([jj.ravel(), ii.ravel()]),
        offset_transform=ax.transData,
        facecolors="none",
        edgecolors=color,
        linewidths=0.7,
    )
    ax.add_collection(coll)
    return grid_axes(ax, (n0, n1), title)
