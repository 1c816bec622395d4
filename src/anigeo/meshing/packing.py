"""A first interior point set for a size target: greedy metric-disk packing.

Table 2 inserts one point at a time, each by a local march of its new cell;
the first insertions have cells as large as the domain, so the marched
pixels add up to about ``N_px · log N_points`` (issue 12). With a size target
``S`` most of those points can be placed without any march: the refiner
stops when every Voronoi vertex is within ``U* = 0.78 S`` of its seeds, and a
*maximal* set of points at least ``U*`` apart covers the domain within
``U*`` as well, so it meets that bound from the start.

The packing works on an occupancy raster of the grid. The boundary seeds'
disks ``{x : (x - q)ᵀ M(q) (x - q) < (α U*)²}`` (``M(q)`` the metric at the
pixel of ``q``) are painted first; then the domain's pixels are visited in a
fixed pseudo-random order and each one not yet covered becomes a point and
paints its disk (the j-interval of each row of the ellipse, no test per
pixel; at least the 8 neighbours, so that where a target edge spans under a
pixel the points stay about 2 px apart). Points are then moved off their
pixel centres by up to :data:`JITTER` px: rows of exactly collinear points
made degenerate geodesic triangles. The cost is the painted area, about the
domain's pixels times the disks' overlap, and no march at all; the refiner
then marches all seeds together once and only corrects what the
local-metric disks got wrong (Voronoi vertices still above ``U*``,
triangles above ``ρ*``, encroached boundary), with cells that are small by
then.

Random order gives a maximal Poisson-disk sample: its Delaunay triangles have
circumradius at most ``U*`` and edges at least ``U*``, so ``ρ ≤ 1`` (angles
of at least 30°) in a constant metric; the optimiser then raises the mean
quality. ``α = 1`` (:data:`PACK_RADIUS`) follows from that argument, not
from a benchmark: on the circular field at ``s = 2`` it gave 1.06 times the
ideal count and the refiner inserted 4% of the points.
"""

from __future__ import annotations

import numpy as np

from ._packing_kernels import pack_disks

#: Disk radius of the packing, as a fraction of ``U*``.
PACK_RADIUS = 1.0

#: Largest offset (pixels) of a point from its pixel centre.
JITTER = 0.3

#: Seed of the pixel order (the packing, hence the mesh, is deterministic).
PACK_SEED = 12


def pack_interior(domain, metric, radius: float, fixed: np.ndarray, budget: int) -> np.ndarray:
    """Interior points (k, 2), pixel units, of a greedy packing of metric disks.

    Parameters
    ----------
    domain : Domain
        The region; only pixels of ``domain.mask`` whose centre lies inside
        the boundary curves become points.
    metric : Metric
        Physical-unit tensors on the domain's grid.
    radius : float
        ``U*`` in metric units; the disks have radius ``PACK_RADIUS · radius``.
    fixed : ndarray, shape (m, 2)
        Points already placed (the boundary seeds), pixel units.
    budget : int
        Most points to return; ``None`` is returned when the packing would
        need more (the caller then refines from the boundary alone).

    Returns
    -------
    ndarray float64, shape (k, 2), or None

    Examples
    --------
    A 60 x 60 square in an isotropic metric of size 6 px: about one point per
    disk of radius ``0.78 · 6`` px.

    >>> import numpy as np
    >>> from anigeo import Domain, Metric
    >>> dom = Domain.from_polygons([[(0, 0), (0, 59), (59, 59), (59, 0)]], (60, 60))
    >>> metric = Metric.constant(np.eye(2) / 6**2, dom.shape)
    >>> p = pack_interior(dom, metric, 0.78, np.zeros((0, 2)), 10000)
    >>> 60 < len(p) < 200
    True
    """
    mask = domain.mask
    n0, n1 = mask.shape
    h = domain.spacing
    r = PACK_RADIUS * radius / h  # the metric in pixel units is H h²
    blocked = ~mask
    order = np.flatnonzero(mask.ravel())
    rng = np.random.default_rng(PACK_SEED)
    rng.shuffle(order)
    got = pack_disks(
        order,
        n1,
        blocked,
        np.ascontiguousarray(metric.h00),
        np.ascontiguousarray(metric.h01),
        np.ascontiguousarray(metric.h11),
        r * r,
        np.ascontiguousarray(fixed, dtype=np.float64).reshape(-1, 2),
        int(budget),
    )
    if len(got) and got[-1] < 0:
        return None
    pts = np.stack([got // n1, got % n1], axis=1).astype(np.float64)
    # Off the pixel centres (each keeps its pixel): points of one row or column
    # would be collinear, and the geodesic complex's triangles degenerate.
    pts += rng.uniform(-JITTER, JITTER, pts.shape)
    if len(pts):
        pts = pts[domain.contains(pts * h)]
    return pts
