"""Voronoi cells with the Delaunay graph drawn as geodesic curves (paper Figs. 3, 4)."""

from __future__ import annotations

import matplotlib.colors
import numpy as np
from matplotlib.collections import LineCollection

from .._validate import instance, label_map
from .maps import boundaries, grid_axes, new_axes


def cell_colors(n: int, seed: int = 0) -> np.ndarray:
    """``n`` pastel RGB colours in a fixed random order, shape (n, 3)."""
    rng = np.random.default_rng(seed)
    hsv = np.stack([rng.permutation(n) / max(n, 1), np.full(n, 0.35), np.full(n, 0.95)], -1)
    return matplotlib.colors.hsv_to_rgb(hsv) if n else np.empty((0, 3))


def delaunay_graph(
    diagram,
    ax=None,
    *,
    labels=None,
    geodesic: bool = True,
    show_cells: bool = True,
    show_vertices: bool = False,
    edge_color: str = "k",
    linewidth: float = 0.8,
    title: str | None = None,
):
    """Draw Voronoi cells and the Delaunay graph of a :class:`~anigeo.VoronoiDiagram`.

    Parameters
    ----------
    diagram : VoronoiDiagram
        From ``anigeo.voronoi_diagram(prop)``; with ``geodesic=True`` the propagation must not
        have changed since (edges are traced with :meth:`VoronoiDiagram.edge_path`).
    ax : matplotlib Axes, optional
    labels : int ndarray, shape (n0, n1), optional
        Label map to colour (default: the diagram's propagation's labels).
    geodesic : bool
        Edges as their geometric realizations (two geodesics through the
        double point); False draws straight segments.
    show_cells : bool
        Colour the cells and draw their boundaries.
    show_vertices : bool
        Mark the Voronoi vertices.
    edge_color, linewidth : matplotlib styles of the edges.
    title : str, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> from anigeo.plot import delaunay_graph
    >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
    >>> prop = anigeo.fast_marching(metric, [[8, 8], [8, 32], [32, 8], [32, 32], [20, 21]])
    >>> vd = anigeo.voronoi_diagram(prop)
    >>> ax = delaunay_graph(vd)  # in a new pyplot-free figure
    >>> len(ax.collections[0].get_segments()), len(ax.images)  # one curve per edge; the cells
    (8, 1)
    """
    from ..voronoi.diagram import VoronoiDiagram

    instance(diagram, VoronoiDiagram, "diagram")
    if labels is not None:
        labels = label_map(labels, "labels", diagram.shape)
    n0, n1 = diagram.shape
    if ax is None:
        ax = new_axes((5, 5 * n0 / max(n1, 1) + 0.3))
    if show_cells:
        lab = np.asarray(diagram._prop.labels if labels is None else labels)
        rgb = np.ones(lab.shape + (3,))
        cols = cell_colors(diagram.n_seeds)
        inside = lab >= 0
        rgb[inside] = cols[lab[inside]]
        rgb[boundaries(lab)] = 0.45
        ax.imshow(rgb, interpolation="nearest")
    segs = []
    for i, j in diagram.edges:
        if geodesic:
            path = diagram.edge_path(int(i), int(j))
        else:
            path = diagram.seeds[[i, j]]
        segs.append(path[:, ::-1])  # (i, j) -> (x, y) = (j, i)
    ax.add_collection(LineCollection(segs, colors=edge_color, linewidths=linewidth))
    s = diagram.seeds
    ax.plot(s[:, 1], s[:, 0], "o", ms=3, mfc="red", mec="k", mew=0.5)
    if show_vertices and diagram.vertices.shape[0]:
        v = diagram.vertices
        ax.plot(v[:, 1], v[:, 0], "s", ms=2, mfc="none", mec="b", mew=0.6)
    return grid_axes(ax, (n0, n1), title)
