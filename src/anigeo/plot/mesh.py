"""Pictures of triangle meshes (optionally over a metric's ellipses)."""

from __future__ import annotations

import numpy as np

from .._validate import image_like, instance
from .maps import finish_axes, new_axes


def mesh(
    mesh,
    ax=None,
    metric=None,
    *,
    background=None,
    show_points: bool = True,
    curved: bool = False,
    ellipses: int = 0,
    title: str | None = None,
    linewidth: float = 0.5,
):
    """Draw a :class:`~anigeo.meshing.Mesh` in image axes (row ``i`` downward).

    Parameters
    ----------
    mesh : Mesh
    ax : matplotlib Axes, optional
        Drawn into a new figure when omitted.
    metric : Metric, optional
        With ``ellipses > 0``, unit balls of the metric (the ideal triangle
        size and orientation) are drawn on an ``ellipses x ellipses`` lattice.
    background : ndarray (n0, n1), optional
        Gray image (or mask) shown under the mesh, in pixel coordinates.
    show_points : bool
        Mark the points (boundary points in red).
    curved : bool
        Draw the geodesic edges (``mesh.curved_edges``) instead of straight ones.
    ellipses : int
    title : str, optional
    linewidth : float

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> from anigeo.plot import mesh as plot_mesh
    >>> from anigeo.plot import subplots
    >>> metric = anigeo.Metric.constant(np.eye(2), (20, 20))
    >>> m = anigeo.mesh(domain=anigeo.Domain.from_mask(np.ones((20, 20), bool)), metric=metric,
    ...                 size=6.0)
    >>> fig, ax = subplots()
    >>> ax = plot_mesh(m, ax, metric=metric, ellipses=2)
    >>> len(ax.patches), len(ax.lines) > 0  # 2 x 2 unit balls; edges and points
    (4, True)
    """
    from ..meshing import Mesh
    from ..metric import Metric

    instance(mesh, Mesh, "mesh")
    if metric is not None:
        instance(metric, Metric, "metric")
    if isinstance(ellipses, bool) or not isinstance(ellipses, (int, np.integer)) or ellipses < 0:
        raise ValueError(f"ellipses must be a number of ellipses >= 0, got {ellipses!r}")
    if background is not None and mesh.shape is not None:
        background = image_like(background, mesh.shape, "background")
    h = mesh.spacing
    P = mesh.points / h  # pixel units, to sit on images
    if ax is None:
        shp = mesh.shape or (np.ptp(P[:, 0]) + 1, np.ptp(P[:, 1]) + 1)
        ax = new_axes((5, 5 * shp[0] / max(shp[1], 1) + 0.3))
    if background is not None:
        ax.imshow(np.asarray(background, float), cmap="gray", interpolation="nearest", alpha=0.35)
    if curved and mesh.curved_edges:
        for poly in mesh.curved_edges.values():
            q = np.asarray(poly) / h
            ax.plot(q[:, 1], q[:, 0], "-", color="k", lw=linewidth)
    else:
        ax.triplot(P[:, 1], P[:, 0], mesh.triangles, color="k", lw=linewidth)
    if show_points:
        b = mesh.on_boundary
        ax.plot(P[~b, 1], P[~b, 0], ".", ms=2, color="tab:blue")
        ax.plot(P[b, 1], P[b, 0], ".", ms=3, color="tab:red")
    if metric is not None and ellipses > 0:
        from matplotlib.patches import Ellipse

        n0, n1 = metric.shape
        for i in np.linspace(0, n0 - 1, ellipses + 2)[1:-1]:
            for j in np.linspace(0, n1 - 1, ellipses + 2)[1:-1]:
                H = metric.at((i, j))
                w, v = np.linalg.eigh(H)
                # Unit ball radii 1/sqrt(λ) in physical units, shown in pixels.
                r = 1.0 / np.sqrt(w) / h
                ang = np.degrees(np.arctan2(v[0, 0], v[1, 0]))  # axis of v[:,0] in (x=j, y=i)
                ax.add_patch(
                    Ellipse(
                        (j, i), 2 * r[0], 2 * r[1], angle=ang, fc="none", ec="tab:green", lw=0.8
                    )
                )
    if mesh.shape is not None:
        ax.set_xlim(-1, mesh.shape[1])
        ax.set_ylim(mesh.shape[0], -1)
    else:
        ax.invert_yaxis()
    ax.set_aspect("equal")
    return finish_axes(ax, title)
