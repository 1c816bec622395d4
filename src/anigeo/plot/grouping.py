"""Pictures of perceptual groupings: image, points and curves coloured per curve."""

from __future__ import annotations

import matplotlib
import numpy as np

from .._validate import image_like, instance
from .maps import grid_axes, new_axes

__all__ = ["grouping_overlay", "grouping_svg", "curve_colors"]


def curve_colors(k: int) -> list[tuple[float, float, float]]:
    """``k`` distinct RGB colours (tab10, then tab20, then hsv), one per curve."""
    if k <= 10:
        cmap, n = matplotlib.colormaps["tab10"], 10
    elif k <= 20:
        cmap, n = matplotlib.colormaps["tab20"], 20
    else:
        cmap, n = matplotlib.colormaps["hsv"], k
    return [tuple(float(c) for c in cmap(i % n)[:3]) for i in range(k)]


def grouping_overlay(
    grouping,
    ax=None,
    *,
    image=None,
    show_points: bool = True,
    show_candidates: bool = False,
    show_voronoi: bool = False,
    linewidth: float = 1.8,
    title: str | None = None,
):
    """Draw a :class:`~anigeo.grouping.Grouping` over its image.

    Parameters
    ----------
    grouping : Grouping
    ax : matplotlib Axes, optional
        A new figure is made when omitted.
    image : ndarray (n0, n1), optional
        Gray background (the grouped image).
    show_points : bool
        Draw the points (white dots; isolated points as red crosses).
    show_candidates : bool
        Draw every Delaunay candidate edge as a thin gray straight segment.
    show_voronoi : bool
        Draw the geodesic Voronoi cell boundaries (geodesic methods only).
    linewidth : float
        Width of the curves, points.
    title : str, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> from anigeo.plot import grouping_overlay, subplots
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0
    >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
    >>> grouping = anigeo.group(image, points, metric="isotropic", stop_ratio=3)
    >>> fig, ax = subplots()
    >>> ax = grouping_overlay(grouping, ax, image=image)
    >>> len(ax.images), len(ax.lines)  # the image; two curves and the points
    (1, 3)
    """
    from ..grouping.grouping import Grouping

    instance(grouping, Grouping, "grouping")
    if image is not None:
        image = image_like(image, np.shape(image)[:2], "image")
    pts = grouping.points
    if ax is None:
        ax = new_axes((6, 6))
    if image is not None:
        ax.imshow(image, cmap="gray", interpolation="nearest")
        n0, n1 = np.shape(image)[:2]
    elif grouping.propagation is not None:
        n0, n1 = grouping.propagation.shape
    else:
        n0 = float(pts[:, 0].max()) + 1
        n1 = float(pts[:, 1].max()) + 1
    if show_voronoi and grouping.propagation is not None:
        from .maps import boundaries

        b = boundaries(grouping.propagation.labels)
        over = np.zeros(b.shape + (4,))
        over[b] = (0.75, 0.75, 0.75, 0.45)  # neutral: curves carry the colours
        ax.imshow(over, interpolation="nearest")
    if show_candidates:
        for a, b in grouping.candidate_edges:
            ax.plot(pts[[a, b], 1], pts[[a, b], 0], "-", color="0.6", lw=0.5, zorder=2)
    colors = curve_colors(len(grouping.curves))
    for c, col in zip(grouping.curves, colors, strict=True):
        p = c.polyline
        ax.plot(p[:, 1], p[:, 0], "-", color=col, lw=linewidth, zorder=3)
    if show_points:
        ax.plot(pts[:, 1], pts[:, 0], "o", ms=3.5, mfc="w", mec="k", mew=0.6, zorder=4)
        iso = grouping.isolated
        if iso.size:
            ax.plot(pts[iso, 1], pts[iso, 0], "x", ms=6, color="r", mew=1.5, zorder=5)
    return grid_axes(ax, (n0, n1), title)


def grouping_svg(grouping, shape, *, stroke: float = 1.2, point_radius: float = 1.5) -> str:
    """The curves and points of a grouping as an SVG document (text).

    The SVG user units are pixels: ``x = j``, ``y = i``, view box
    ``[-0.5, n1 - 0.5] x [-0.5, n0 - 0.5]``, so it overlays the image exactly.

    Parameters
    ----------
    grouping : Grouping
    shape : (n0, n1)
        Image shape, pixels.
    stroke : float
        Curve width, pixels.
    point_radius : float
        Point radius, pixels.

    Returns
    -------
    str
    """
    n0, n1 = int(shape[0]), int(shape[1])
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{n1}" height="{n0}" '
        f'viewBox="-0.5 -0.5 {n1} {n0}">',
        f"<!-- anigeo grouping: method {grouping.method}, {len(grouping.curves)} curves, "
        f"{grouping.n_points} points -->",
    ]
    colors = curve_colors(len(grouping.curves))
    for k, (c, col) in enumerate(zip(grouping.curves, colors, strict=True)):
        rgb = "#" + "".join(f"{int(round(255 * v)):02x}" for v in col)
        coords = " ".join(f"{q[1]:.2f},{q[0]:.2f}" for q in c.polyline)
        out.append(
            f'<polyline id="curve{k}" data-closed="{str(c.closed).lower()}" points="{coords}" '
            f'fill="none" stroke="{rgb}" stroke-width="{stroke}" stroke-linejoin="round"/>'
        )
    out.append('<g id="points" fill="white" stroke="black" stroke-width="0.4">')
    for p in grouping.points:
        out.append(f'<circle cx="{p[1]:.2f}" cy="{p[0]:.2f}" r="{point_radius}"/>')
    out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"
