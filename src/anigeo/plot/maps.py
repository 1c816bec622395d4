"""Distance maps, Voronoi cell boundaries and seeds; the figure helpers of ``anigeo.plot``.

Nothing in ``anigeo.plot`` selects a matplotlib backend: a drawing function
given no ``ax`` draws into a new :class:`matplotlib.figure.Figure`, which is
not registered with pyplot, and :func:`save_figure` renders it to a file
through the Agg canvas that matplotlib picks for the file's format. So the
CLI and ``anigeo demo`` run without a display, and an interactive session
keeps its backend (pass ``ax`` from ``plt.subplots()`` to draw in a window).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .._validate import image_like, instance, label_map
from ..io import atomic_write


def boundaries(labels: np.ndarray) -> np.ndarray:
    """Boolean mask of pixels whose 4-neighbour carries another label (Voronoi edges).

    Parameters
    ----------
    labels : int ndarray, shape (n0, n1)

    Returns
    -------
    bool ndarray, shape (n0, n1)

    Examples
    --------
    Two cells split between columns 19 and 20: the boundary is one column.

    >>> import numpy as np
    >>> from anigeo.plot import boundaries
    >>> labels = np.zeros((30, 40), np.int32)
    >>> labels[:, 20:] = 1
    >>> b = boundaries(labels)
    >>> int(b.sum()), bool(b[:, 20].all())
    (30, True)
    """
    lab = label_map(labels)
    b = np.zeros(lab.shape, dtype=bool)
    dv = (lab[1:, :] != lab[:-1, :]) & (lab[1:, :] >= 0) & (lab[:-1, :] >= 0)
    dh = (lab[:, 1:] != lab[:, :-1]) & (lab[:, 1:] >= 0) & (lab[:, :-1] >= 0)
    b[1:, :] |= dv
    b[:, 1:] |= dh
    return b


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=(5, 5), **kwargs):
    """A new figure and its axes, outside pyplot (no backend is chosen or changed).

    Parameters
    ----------
    nrows, ncols : int
        Grid of axes, as :meth:`matplotlib.figure.Figure.subplots`.
    figsize : (float, float)
        Size in inches.
    **kwargs
        Passed to :meth:`~matplotlib.figure.Figure.subplots` (``squeeze``,
        ``sharex``, ...).

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : Axes or ndarray of Axes

    Examples
    --------
    >>> from anigeo.plot import subplots
    >>> fig, axes = subplots(1, 3, figsize=(6, 2))
    >>> len(axes), len(fig.axes)
    (3, 3)
    """
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def new_axes(figsize) -> object:
    """Axes of a new pyplot-free :class:`~matplotlib.figure.Figure` of ``figsize`` inches."""
    return Figure(figsize=figsize).add_subplot()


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

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> from anigeo.plot import distance, subplots
    >>> prop = anigeo.fast_marching(anigeo.Metric.constant(np.eye(2), (30, 30)), [[5, 5], [24, 20]])
    >>> fig, ax = subplots()
    >>> ax = distance(prop, ax, levels=4, title="distance")
    >>> len(ax.images), len(ax.lines), ax.get_title()  # map and cell boundaries; seeds
    (2, 1, 'distance')
    """
    from ..marching.propagation import Propagation

    instance(prop, Propagation, "prop")
    if background is not None:
        background = image_like(background, prop.shape, "background")
    if ax is None:
        ax = new_axes((5, 5 * prop.shape[0] / max(prop.shape[1], 1) + 0.3))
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


def save_figure(fig, path, dpi: int = 110, *, tight: bool = True) -> Path:
    """Save a figure atomically (PNG unless the suffix names another format) and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        From :func:`subplots`, ``ax.figure`` of a drawing, or pyplot.
    path : str or Path
        Destination; written complete or not at all (:func:`anigeo.io.atomic_write`).
    dpi : int
        Resolution.
    tight : bool
        Crop the figure to its drawn content (``bbox_inches="tight"``);
        False keeps its size, ``figsize x dpi`` pixels.

    Returns
    -------
    Path
        ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from anigeo.plot import save_figure, subplots
    >>> fig, ax = subplots()
    >>> _ = ax.plot([0, 1], [0, 1])
    >>> with tempfile.TemporaryDirectory() as d:
    ...     out = save_figure(fig, pathlib.Path(d) / "line.png")
    ...     print(out.name, out.stat().st_size > 0)
    line.png True
    """
    if not isinstance(fig, Figure):
        raise TypeError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
    path = Path(path)
    with atomic_write(path) as tmp:
        fig.savefig(
            tmp,
            dpi=dpi,
            bbox_inches="tight" if tight else None,
            format=path.suffix.lstrip(".") or "png",
        )
    # Only a figure that pyplot manages needs closing (to free it); looking pyplot
    # up in sys.modules avoids importing it, which would resolve a backend.
    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None:
        pyplot.close(fig)
    return path
