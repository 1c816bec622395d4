"""The refiner's grid from the metric: coarser where edges span many pixels, finer where few.

With a size target ``S`` the refinement needs a few pixels per target edge,
not the raster the user's metric happens to be sampled on: a circular field
with 12 px per finest edge marches the same cells on a grid ``k = 2`` times
coarser at a quarter of the cost (issue 12). :func:`refinement_grid` takes
``k = ⌊e / PX_PER_EDGE⌋`` with ``e`` the :data:`EDGE_QUANTILE` quantile, over
the domain's pixels, of the target edge's pixel length in the metric's
strongest direction, ``S / (h sqrt(λ_max))``; so the finest part of the field
keeps at least ``PX_PER_EDGE`` coarse pixels per edge, and a field fine
somewhere (a boundary layer, a thin part under a medial metric) keeps
``k = 1``. The coarse domain has the same boundary curves (in coarse pixels)
and a mask rasterised from them; the coarse metric samples the tensors at
the coarse pixels. The refiner runs there; the assembly and the optimiser
take its points in physical units, with the full-resolution metric.

Where the field is coarse along one axis only (a boundary layer along a
straight wall), :func:`grid_factors` stretches that grid: every ``k0``-th
row and ``k1``-th column, the long factor as large as keeps the unit cells
resolved as on the square grid. The refiner still sees square pixels, of
``min(k0, k1) h``, and the metric ``A H A`` with ``A = diag(k0, k1) /
min(k0, k1)`` (:func:`coarse_problem`), so that its lengths are the input's;
its points map back as ``p · (k0, k1) h``.

The other way, where the smallest unit cells hold fewer than
:data:`FINE_AREA` pixels (a medial metric's 1 px elements in a 3 px vessel
or a letter's stroke), :func:`fine_factor` gives ``f > 1`` and
:func:`fine_problem` a grid ``f`` times finer: the same curves times ``f``, a
mask rasterised from them, the metric's nearest input tensor at each fine
pixel. On the thin masks of ``benchmarks/meshing_real.py`` (medial metric)
that took the mean Q from 0.86–0.87 to 0.94 and the 5th-percentile angle
from 26–29° to 37–38°, and the refinement ran faster (the grid's Voronoi
no longer splits the boundary at every contour vertex).
"""

from __future__ import annotations

import math

import numpy as np

from ..metric import Metric
from ._coarse_kernels import pixel_measures, stretch_shortfalls
from ._domain_kernels import toggle_polygon
from .domain import BoundaryCurve, Domain, _mark_boundary_pixels

#: Coarse pixels kept per target edge where the metric is finest (chosen on the
#: circular field of benchmarks/meshing.py at s = 2: 4 lowered its smallest
#: angle from 13.7° to 8.8° and its 5th percentile from 37.8° to 36.3°).
PX_PER_EDGE = 5.0

#: Share of the domain's pixels allowed finer than ``PX_PER_EDGE`` coarse pixels per edge.
EDGE_QUANTILE = 0.01

#: Where the smallest unit cells hold fewer input pixels than this (the
#: :data:`EDGE_QUANTILE` quantile over the domain of ``S² / (h² sqrt(det H))``,
#: the area of an ``S``-sided metric square), the refiner runs on a grid ``f``
#: times finer, ``f = ⌈sqrt(FINE_AREA / a)⌉`` (at most :data:`FINE_MAX`, and
#: :data:`FINE_PIXELS` fine pixels): the grid's Voronoi cells of a few pixels
#: miss vertices and shape triangles by the raster (docs/design.md, Meshing).
#: Area, not the shortest edge: a boundary layer's cells are 2 px across but
#: 20 px long, and resolved.
FINE_AREA = 16.0
FINE_MAX = 3
FINE_PIXELS = 2**24

#: A grid coarser along one axis than along the other is taken only where it
#: has at most ``1 / AXIS_GAIN`` of the pixels of the square one
#: (:func:`grid_factors`) ...
AXIS_GAIN = 2
#: ... its long factor at most ``AXIS_MAX`` times the short one ...
AXIS_MAX = 32
#: ... and at least this many pixels along its coarse axis.
AXIS_MIN_PIXELS = 16
#: :func:`grid_factors` counts its shortfalls on every row up to this many
#: domain pixels, on every ``⌈n / AXIS_SAMPLE⌉``-th row beyond.
AXIS_SAMPLE = 2**20


def _c_mask(mask) -> np.ndarray:
    return np.ascontiguousarray(mask, dtype=bool)


def fine_factor(metric: Metric, mask: np.ndarray, size: float, spacing: float) -> int:
    """Refinement factor ``f ≥ 1`` of the refiner's grid for a target edge ``size``.

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo import Metric
    >>> m = Metric.constant(np.diag([1.0, 1 / 2**2]), (50, 50))  # cells of 1 x 2 px
    >>> fine_factor(m, np.ones((50, 50), bool), 1.0, 1.0)
    3
    >>> fine_factor(Metric.constant(np.eye(2) / 5**2, (50, 50)), np.ones((50, 50), bool), 1.0, 1.0)
    1
    """
    cells = pixel_measures(
        metric.h00,
        metric.h01,
        metric.h11,
        _c_mask(mask),
        float(size) ** 2,
        float(spacing) ** 2,
        True,
    )
    if not cells.size:
        return 1
    area = float(np.quantile(cells, EDGE_QUANTILE, overwrite_input=True))
    if area >= FINE_AREA:
        return 1
    f = int(min(FINE_MAX, math.ceil(math.sqrt(FINE_AREA / max(area, 1e-300)))))
    n = mask.size
    while f > 1 and n * f * f > FINE_PIXELS:
        f -= 1
    return f


def fine_problem(domain: Domain, metric: Metric, f: int) -> tuple[Domain, Metric]:
    """The domain and metric on a grid ``f`` times finer (spacing ``h / f``).

    Fine pixel ``(a, b)`` sits at input position ``(a / f, b / f)`` and takes
    the tensor of the nearest input pixel; the curves are the domain's times
    ``f``, the mask is rasterised from them as in :func:`coarse_problem`.
    """
    n0, n1 = domain.shape
    ii = np.minimum(np.floor(np.arange((n0 - 1) * f + 1) / f + 0.5).astype(np.int64), n0 - 1)
    jj = np.minimum(np.floor(np.arange((n1 - 1) * f + 1) / f + 0.5).astype(np.int64), n1 - 1)
    return _resampled(domain, metric, ii, jj, f, 1)


def grid_factor(metric: Metric, mask: np.ndarray, size: float, spacing: float) -> int:
    """Coarsening factor ``k ≥ 1`` for a target edge ``size`` (metric units).

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo import Metric
    >>> m = Metric.constant(np.eye(2) / 12**2, (50, 50))  # edges of 12 px
    >>> grid_factor(m, np.ones((50, 50), bool), 1.0, 1.0)
    2
    """
    edge = pixel_measures(
        metric.h00, metric.h01, metric.h11, _c_mask(mask), float(size), float(spacing), False
    )
    # (the array is ours: the quantile may partition it in place, without a copy)
    e = float(np.quantile(edge, EDGE_QUANTILE, overwrite_input=True)) if edge.size else 0.0
    return max(1, int(math.floor(e / PX_PER_EDGE)))


def grid_factors(
    metric: Metric, mask: np.ndarray, size: float, spacing: float, k: int | None = None
) -> tuple[int, int]:
    """Coarsening factors ``(k0, k1)`` of the rows and columns for a target edge ``size``.

    ``(k, k)`` with ``k`` of :func:`grid_factor`, unless a grid of every
    ``k0``-th row and ``k1``-th column with ``max(k0, k1) ≥ AXIS_GAIN k``
    resolves the unit cells as well: where a field is fine across one axis
    and coarse along the other (a boundary layer along a straight wall) the
    square grid keeps the pixels the fine direction needs in both. The long
    factor ``m`` (the short one is ``k``) is the largest for which at most
    :data:`EDGE_QUANTILE` of the domain's pixels have a unit cell resolved
    worse than on the square grid: a shortest edge under :data:`PX_PER_EDGE`
    grid pixels and under its length on the square grid, or an area under
    :data:`FINE_AREA` grid pixels and under its area there (the two measures
    behind ``k`` and :func:`fine_factor`, in the stretched grid's pixels).
    That share only grows with ``m``, so ``m`` is found by bisection. Where
    :func:`fine_factor` asks for a finer grid the caller takes that instead.
    ``k``: :func:`grid_factor`'s, when the caller has it.

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo import Metric
    >>> m = Metric.constant(np.diag([1 / 3**2, 1 / 60**2]), (200, 200))  # cells 3 x 60 px
    >>> grid_factors(m, np.ones((200, 200), bool), 1.0, 1.0)
    (1, 11)
    """
    if k is None:
        k = grid_factor(metric, mask, size, spacing)
    c_mask = _c_mask(mask)
    n_in = int(c_mask.sum())
    if not n_in:
        return k, k
    stride = max(1, -(-n_in // AXIS_SAMPLE))

    def fits(axis: int, m: int) -> bool:
        if (mask.shape[axis] - 1) / m + 1 < AXIS_MIN_PIXELS:
            return False
        k0, k1 = (k, m) if axis else (m, k)
        short, n = stretch_shortfalls(
            metric.h00, metric.h01, metric.h11, c_mask, float(size), float(spacing),
            float(k), float(k0), float(k1), PX_PER_EDGE, FINE_AREA, stride,
        )  # fmt: skip
        return short <= EDGE_QUANTILE * n

    best = (k, k)
    for axis in (0, 1):
        lo, hi = AXIS_GAIN * k, AXIS_MAX * k + 1  # lo is tested first; hi is past the range
        if not fits(axis, lo):
            continue
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if fits(axis, mid) else (lo, mid)
        if lo > max(best):
            best = (k, lo) if axis else (lo, k)
    return best


def coarse_problem(domain: Domain, metric: Metric, k) -> tuple[Domain, Metric]:
    """The domain and metric on the grid of every ``k``-th pixel (spacing ``k h``).

    The grid covers the fine one (``⌈(n - 1) / k⌉ + 1`` pixels a side, the
    tensors of the last row clamped); the curves are the domain's, in coarse
    pixels, with the same corners; the mask holds the coarse pixels whose
    centre is inside, plus the nearest pixel of every boundary point (so that
    any boundary point can be a seed, as :meth:`Domain.from_polygons` does).

    ``k`` may be a pair ``(k0, k1)`` (rows, columns) from :func:`grid_factors`.
    The grid's pixels are then ``k0 h`` by ``k1 h``; the returned domain has
    square pixels of spacing ``min(k0, k1) h`` and the metric
    ``A H A``, ``A = diag(k0, k1) / min(k0, k1)``, so that every curve has the
    same length in it as in the input (docs/design.md, Meshing, "Cost"):
    coarse pixel ``p`` is input point ``p · (k0, k1)``.

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo import Domain, Metric
    >>> d = Domain.from_polygons([[(0, 0), (0, 40), (40, 40), (40, 0)]], (41, 41))
    >>> cd, cm = coarse_problem(d, Metric.constant(np.eye(2), (41, 41)), 4)
    >>> cd.shape, cd.spacing, float(cd.curves[0].points.max()), cm.shape
    ((11, 11), 4.0, 10.0, (11, 11))
    >>> cd, cm = coarse_problem(d, Metric.constant(np.eye(2), (41, 41)), (1, 4))
    >>> cd.shape, cd.spacing, float(cm.h00[0, 0]), float(cm.h11[0, 0])
    ((41, 11), 1.0, 1.0, 16.0)
    """
    k0, k1 = (int(k), int(k)) if np.ndim(k) == 0 else (int(k[0]), int(k[1]))
    n0, n1 = domain.shape
    ii = np.minimum(np.arange(-(-(n0 - 1) // k0) + 1) * k0, n0 - 1)
    jj = np.minimum(np.arange(-(-(n1 - 1) // k1) + 1) * k1, n1 - 1)
    return _resampled(domain, metric, ii, jj, 1, k0 if k0 == k1 else (k0, k1))


def _resampled(domain: Domain, metric: Metric, ii, jj, num: int, den):
    """The domain and metric on a grid of ``num / den`` pixels per input pixel.

    Grid pixel ``(a, b)`` takes the tensor of input pixel ``(ii[a], jj[b])``;
    the curves are the domain's times ``num / den`` (same corners), and the
    mask holds the pixels whose centre is inside plus the nearest pixel of
    every boundary point (so that any boundary point can be a seed). A pair
    ``den = (d0, d1)`` stretches the axes apart: the grid keeps square pixels
    of ``min(d) / num`` input pixels and the metric is scaled to match
    (:func:`coarse_problem`).
    """
    sub = np.ix_(ii, jj)
    # the gathered components are contiguous already: no (n0, n1, 3) stack to copy apart
    h00, h01, h11 = metric.h00[sub], metric.h01[sub], metric.h11[sub]
    stretched = np.ndim(den) > 0
    d = min(den) if stretched else den
    if stretched:
        a0, a1 = den[0] / d, den[1] / d
        h00 *= a0 * a0
        h01 *= a0 * a1
        h11 *= a1 * a1
        per_axis = num / np.array(den, dtype=np.float64)
    rmetric = Metric._from_components(h00, h01, h11, "metric")
    mask = np.zeros((len(ii), len(jj)), dtype=bool)
    curves = []
    for c in domain.curves:
        pts = np.ascontiguousarray(c.points * per_axis if stretched else c.points * num / den)
        toggle_polygon(pts, mask)
        curves.append(BoundaryCurve(pts, c.corners.copy(), c.is_hole, c.component, c.raster))
    _mark_boundary_pixels(mask, curves)
    return Domain(mask, curves, domain.spacing * d / num, domain.kind), rmetric
