"""Pictures of perceptual groupings: image, points and curves, one distinct colour per curve.

Sizes follow the image: lines and markers are given in image pixels and
converted to points from the axes' size, so a picture of a 2000 px image
does not bury thin curves under markers, and one of a 100 px image still
shows them. Curves that lie next to each other get colours far apart (in
CIELAB); gap-fills (kept edges that are not declared fragments) are dashed.
"""

from __future__ import annotations

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from .._validate import image_like, instance
from .maps import grid_axes, new_axes

__all__ = ["grouping_overlay", "grouping_figure", "grouping_svg", "curve_colors"]

#: Curve width, point diameter and point edge, in image pixels (at least
#: :data:`MIN_SIZE_PT` points each, so that small images stay readable).
LINE_PX, POINT_PX, EDGE_PX = 1.0, 3.0, 0.35
MIN_SIZE_PT = (0.9, 3.0, 0.4)


def curve_colors(k: int) -> list[tuple[float, float, float]]:
    """``k`` distinct RGB colours: tab10 without its gray, then golden-angle hues.

    Examples
    --------
    >>> from anigeo.plot.grouping import curve_colors
    >>> len(curve_colors(3)), len(set(curve_colors(40)))
    (3, 40)
    """
    import colorsys

    tab = matplotlib.colormaps["tab10"]
    base = [tuple(float(c) for c in tab(i)[:3]) for i in range(10) if i != 7]
    if k <= len(base):
        return base[:k]
    out = []
    for i in range(k):
        h = (i * 0.6180339887) % 1.0
        s, v = (0.9, 1.0) if i % 3 != 2 else (0.65, 0.8)
        out.append(tuple(float(c) for c in colorsys.hsv_to_rgb(h, s, v)))
    return out


def _neighbours(grouping) -> set[tuple[int, int]]:
    """Pairs of curves with Delaunay-neighbour points (cells that touch)."""
    lab = grouping.labels()
    out = set()
    for a, b in np.asarray(grouping.candidate_edges).tolist():
        la, lb = int(lab[a]), int(lab[b])
        if la >= 0 and lb >= 0 and la != lb:
            out.add((min(la, lb), max(la, lb)))
    return out


def assign_colors(grouping) -> list[tuple[float, float, float]]:
    """One distinct colour per curve, neighbouring curves as far apart as the palette allows.

    Greedy: the curves with most neighbours first, each taking the unused
    colour farthest (CIELAB) from its coloured neighbours.

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> from anigeo.plot.grouping import assign_colors
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0
    >>> g = anigeo.group(image, [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]])
    >>> a, b = assign_colors(g)
    >>> a != b
    True
    """
    from skimage.color import rgb2lab

    k = len(grouping.curves)
    if k == 0:
        return []
    palette = curve_colors(max(k, 9))
    lab = rgb2lab(np.asarray(palette)[None])[0]
    nbrs: list[set[int]] = [set() for _ in range(k)]
    for a, b in _neighbours(grouping):
        nbrs[a].add(b)
        nbrs[b].add(a)
    order = sorted(range(k), key=lambda c: (-len(nbrs[c]), c))
    colour = [-1] * k
    free = list(range(len(palette)))
    for c in order:
        done = [colour[n] for n in nbrs[c] if colour[n] >= 0]
        if done:
            dist = np.linalg.norm(lab[free][:, None, :] - lab[done][None, :, :], axis=2).min(axis=1)
            pick = free[int(np.argmax(dist))]
        else:
            pick = free[0]
        colour[c] = pick
        free.remove(pick)
    return [palette[i] for i in colour]


def _points_per_pixel(ax, shape) -> float:
    """Size of one image pixel in typographic points, in the drawn axes."""
    fig = ax.figure
    w, h = fig.get_size_inches()
    pos = ax.get_position()
    n0, n1 = shape
    return 72.0 * min(w * pos.width / max(n1, 1), h * pos.height / max(n0, 1))


def grouping_overlay(
    grouping,
    ax=None,
    *,
    image=None,
    show_points: bool = True,
    show_candidates: bool = False,
    show_voronoi: bool = False,
    linewidth: float | None = None,
    title: str | None = None,
):
    """Draw a :class:`~anigeo.grouping.Grouping` over its image.

    Curves get distinct colours (:func:`assign_colors`); gap-fills, the
    kept edges that are not declared fragments, are dashed when fragments
    were given. Line widths and marker sizes are in image pixels
    (:data:`LINE_PX`, :data:`POINT_PX`), converted from the axes' size.

    Parameters
    ----------
    grouping : Grouping
    ax : matplotlib Axes, optional
        A new figure is made when omitted.
    image : ndarray (n0, n1), optional
        Gray background (the grouped image).
    show_points : bool
        Draw the points (hollow circles; isolated points as red crosses).
    show_candidates : bool
        Draw every Delaunay candidate edge as a thin gray straight segment.
    show_voronoi : bool
        Draw the geodesic Voronoi cell boundaries (geodesic methods only).
    linewidth : float, optional
        Width of the curves, points (default: one image pixel, 0.9 pt at least).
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
    >>> grouping = anigeo.group(image, points, metric="isotropic")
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
    ppp = _points_per_pixel(ax, (n0, n1))
    lw = max(LINE_PX * ppp, MIN_SIZE_PT[0]) if linewidth is None else float(linewidth)
    ms = max(POINT_PX * ppp, MIN_SIZE_PT[1])
    mew = max(EDGE_PX * ppp, MIN_SIZE_PT[2])
    if show_voronoi and grouping.propagation is not None:
        from .maps import boundaries

        b = boundaries(grouping.propagation.labels)
        over = np.zeros(b.shape + (4,))
        over[b] = (0.75, 0.75, 0.75, 0.45)  # neutral: curves carry the colours
        ax.imshow(over, interpolation="nearest")
    if show_candidates:
        for a, b in grouping.candidate_edges:
            ax.plot(pts[[a, b], 1], pts[[a, b], 0], "-", color="0.6", lw=0.5 * lw, zorder=2)
    colors = assign_colors(grouping)
    gaps = set()
    if len(grouping.fragments):
        gaps = {(int(a), int(b)) for a, b in grouping.gap_fills()}
    lab = grouping.labels()
    for c, col in zip(grouping.curves, colors, strict=True):
        p = c.polyline
        if not gaps:
            ax.plot(p[:, 1], p[:, 0], "-", color=col, lw=lw, zorder=3)
            continue
        for a, b in c.edges().tolist():
            q = grouping.edge_paths.get((a, b), pts[[a, b]])
            style = (0, (2.0, 1.6)) if (a, b) in gaps else "-"
            ax.plot(q[:, 1], q[:, 0], linestyle=style, color=col, lw=lw, zorder=3)
    if show_points:
        from matplotlib import patheffects

        on = lab >= 0
        # A white ring outlined in black reads on dark and bright backgrounds alike.
        ring = [patheffects.withStroke(linewidth=2.5 * mew, foreground="k")]
        ax.plot(
            pts[on, 1],
            pts[on, 0],
            "o",
            ms=ms,
            mfc="none",
            mec="w",
            mew=mew,
            zorder=4,
            path_effects=ring,
        )
        iso = grouping.isolated
        if iso.size:
            ax.plot(pts[iso, 1], pts[iso, 0], "x", ms=ms, color="r", mew=1.5 * mew, zorder=5)
    return grid_axes(ax, (n0, n1), title)


def default_dpi(shape) -> int:
    """Smallest multiple of 100 that draws an image of ``shape`` at 800 px or more (2400 at most).

    Examples
    --------
    >>> from anigeo.plot.grouping import default_dpi
    >>> default_dpi((192, 192)), default_dpi((564, 564)), default_dpi((1411, 1411))
    (500, 200, 100)
    """
    return min(2400, 100 * max(1, int(np.ceil(800.0 / max(int(shape[0]), int(shape[1]), 1)))))


def grouping_figure(grouping, image, *, dpi: int | None = None, title: str | None = None):
    """A figure of exactly the image's shape scaled by ``dpi / 100``, and the dpi to save it at.

    The axes fill the figure (no margins), so the saved PNG is
    ``round(n1 * dpi / 100)`` by ``round(n0 * dpi / 100)`` pixels; the title is
    written inside, top left. Save with ``save_figure(fig, path, dpi=dpi, tight=False)``.

    Parameters
    ----------
    grouping : Grouping
    image : ndarray (n0, n1)
    dpi : int, optional
        Default :func:`default_dpi`: 800 px or more on the longer side.
    title : str, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
    dpi : int

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> from anigeo.plot.grouping import grouping_figure
    >>> image = np.zeros((30, 40))
    >>> image[8, 3:37] = 1.0
    >>> g = anigeo.group(image, [[8, 4], [8, 14], [8, 24], [8, 34]], metric="isotropic")
    >>> fig, dpi = grouping_figure(g, image, dpi=300)
    >>> [round(v * dpi) for v in fig.get_size_inches()]  # width, height in pixels
    [120, 90]
    """
    from ..grouping.grouping import Grouping

    instance(grouping, Grouping, "grouping")
    img = image_like(image, np.shape(image)[:2], "image")
    n0, n1 = img.shape[:2]
    if dpi is not None and not (isinstance(dpi, (int, np.integer)) and 10 <= dpi <= 2400):
        raise ValueError(f"dpi must lie in [10, 2400], got {dpi!r}")
    dpi = default_dpi((n0, n1)) if dpi is None else int(dpi)
    fig = Figure(figsize=(n1 / 100.0, n0 / 100.0), dpi=dpi)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    grouping_overlay(grouping, ax, image=img)
    ax.set_axis_off()
    if title:
        ax.text(
            0.01,
            0.99,
            title,
            transform=ax.transAxes,
            va="top",
            ha="left",
            fontsize=max(3.0, min(9.0, 0.022 * n1)),
            color="k",
            bbox={"facecolor": "w", "alpha": 0.75, "lw": 0, "pad": 1.5},
        )
    return fig, dpi


def grouping_svg(grouping, shape, *, stroke: float = 1.2, point_radius: float = 1.5) -> str:
    """The curves and points of a grouping as an SVG document (text).

    The SVG user units are pixels: ``x = j``, ``y = i``, view box
    ``[-0.5, n1 - 0.5] x [-0.5, n0 - 0.5]``, so it overlays the image exactly.
    Colours are those of :func:`assign_colors`; gap-fills (when fragments
    were declared) are drawn again on top as dashed white lines, class
    ``gap-fill``.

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

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> from anigeo.plot.grouping import grouping_svg
    >>> image = np.zeros((30, 40))
    >>> image[8, 3:37] = 1.0
    >>> g = anigeo.group(image, [[8, 4], [8, 14], [8, 24], [8, 34]], metric="isotropic")
    >>> svg = grouping_svg(g, image.shape)
    >>> svg.count("<polyline"), svg.count("<circle")
    (1, 4)
    """
    n0, n1 = int(shape[0]), int(shape[1])
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{n1}" height="{n0}" '
        f'viewBox="-0.5 -0.5 {n1} {n0}">',
        f"<!-- anigeo grouping: method {grouping.method}, {len(grouping.curves)} curves, "
        f"{grouping.n_points} points -->",
    ]
    colors = assign_colors(grouping)
    for k, (c, col) in enumerate(zip(grouping.curves, colors, strict=True)):
        rgb = "#" + "".join(f"{int(round(255 * v)):02x}" for v in col)
        coords = " ".join(f"{q[1]:.2f},{q[0]:.2f}" for q in c.polyline)
        out.append(
            f'<polyline id="curve{k}" data-closed="{str(c.closed).lower()}" points="{coords}" '
            f'fill="none" stroke="{rgb}" stroke-width="{stroke}" stroke-linejoin="round"/>'
        )
    if len(grouping.fragments):
        dash = f"{2 * stroke:g} {2 * stroke:g}"
        for a, b in grouping.gap_fills().tolist():
            q = grouping.edge_paths.get((a, b), grouping.points[[a, b]])
            coords = " ".join(f"{p[1]:.2f},{p[0]:.2f}" for p in q)
            out.append(
                f'<polyline class="gap-fill" points="{coords}" fill="none" stroke="white" '
                f'stroke-width="{0.6 * stroke:g}" stroke-dasharray="{dash}"/>'
            )
    out.append('<g id="points" fill="none" stroke="white" stroke-width="0.4">')
    for p in grouping.points:
        out.append(f'<circle cx="{p[1]:.2f}" cy="{p[0]:.2f}" r="{point_radius}"/>')
    out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"
