"""Distance maps, Voronoi cell boundaries and seeds."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .._validate import image_like, instance, label_map  # noqa: E402
from ..io import atomic_write  # noqa: E402


def boundaries(labels: np.ndarray) -> np.ndarray:
    """Boolean mask of pixels whose 4-neighbour carries another label (Voronoi edges).

    Parameters
    ----------
    labels : int ndarray, shape (n0, n1)

    Returns
    -------
    bool ndarray, shape (n0, n1)
    """
    lab = label_map(labels)
    b = np.zeros(lab.shape, dtype=bool)
    dv = (lab[1:, :] != lab[:-1, :]) & (lab[1:, :] >= 0) & (lab[:-1, :] >= 0)
    dh = (lab[:, 1:] != lab[:, :-1]) & (lab[:, 1:] >= 0) & (lab[:, :-1] >= 0)
    b[1:, :] |= dv
    b[:, 1:] |= dh
    return b


def finish_axes(ax, title: str | None = None):
    """No ticks, and the title in the house size; returns ``ax``."""
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def grid_axes(ax, shape, title: str | None = None):
    """Frame a grid of ``shape = (n0, n1)`` pixels the way up of an image; returns ``ax``."""
    ax.set_xlim(-0.5, shape[1] - 0.5)
    ax.set_ylim(shape[0] - 0.5, -0.5)
    ax.set_aspect("equal")
    return finish_axes(ax, title)


def distance(
    prop,
    ax=None,
    *,
    show_voronoi: bool = True,
    show_seeds: bool = True,
    levels: int = 0,
    cmap: str = "viridis",
    background=None,
    title: str | None = None,
):
    """Draw a propagation's distance map, Voronoi boundaries and seeds.

    Parameters
    ----------
    prop : Propagation
    ax : matplotlib Axes, optional
        Drawn into a new figure when omitted.
    show_voronoi, show_seeds : bool
    levels : int
        Number of iso-distance contour lines (0: none).
    background : ndarray (n0, n1), optional
        Gray image shown under a semi-transparent distance map.
    title : str, optional

    Returns
    -------
    matplotlib Axes
    """
    from ..marching.propagation import Propagation

    instance(prop, Propagation, "prop")
    if background is not None:
        background = image_like(background, prop.shape, "background")
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 5 * prop.shape[0] / max(prop.shape[1], 1) + 0.3))
    d = np.array(prop.distance, dtype=float)
    d[~np.isfinite(d)] = np.nan
    if background is not None:
        ax.imshow(background, cmap="gray", interpolation="nearest")
        ax.imshow(d, cmap=cmap, alpha=0.6, interpolation="nearest")
    else:
        ax.imshow(d, cmap=cmap, interpolation="nearest")
    if levels and np.isfinite(d).any():
        ax.contour(np.nan_to_num(d, nan=np.nanmax(d)), levels=levels, colors="w", linewidths=0.5)
    if show_voronoi and prop.n_seeds > 1:
        b = boundaries(prop.labels)
        overlay = np.zeros(b.shape + (4,))
        overlay[b] = (1.0, 1.0, 1.0, 1.0)
        ax.imshow(overlay, interpolation="nearest")
    if show_seeds:
        s = prop.seeds
        ax.plot(s[:, 1], s[:, 0], "o", ms=3, mfc="red", mec="k", mew=0.5)
    return grid_axes(ax, prop.shape, title)


def save_figure(fig, path, dpi: int = 110) -> Path:
    """Save a figure to PNG atomically and close it."""
    from matplotlib.figure import Figure

    if not isinstance(fig, Figure):
        raise TypeError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
    path = Path(path)
    with atomic_write(path) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format=path.suffix.lstrip(".") or "png")
    plt.close(fig)
    return path
