"""``mesh(metric, domain, ...)``: refinement, assembly, optimisation, in that order.

Each stage is a module of its own (docs/design.md, Meshing): the boundary
seeds (:mod:`.boundary`), Table 2's refinement (:mod:`.refine`), the assembly
or repair of the triangles (:mod:`.assemble`), the optimisation
(:mod:`.optimise`), again after any ear split (:mod:`.ears`). This function
checks the inputs, runs the stages and completes, at the end, the
:class:`~.options.MeshStats` the refiner counted into.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import replace

import numpy as np

from .._validate import (
    as_bool_mask,
    grid_spacing,
    instance,
    positive_number,
    renamed_arguments,
)
from ..metric import Metric
from ..metric.width import WIDTH_ACROSS, WIDTH_MESH_PIXELS, bound_to_width
from .assemble import assemble
from .assemble import curved_edges as edge_paths
from .boundary import chord_floors
from .coarse import coarse_problem, fine_factor, fine_problem, grid_factor, grid_factors
from .domain import Domain
from .ears import split_ears
from .optimise import optimise
from .options import TIME_LIMIT, MeshOptions, check_mesh_size
from .pixelfit import fit_to_pixels
from .quality import _metric_sampler, straight_rho
from .refine import _Mesher, metric_start
from .result import Mesh

__all__ = ["mesh", "mesh_with_metric"]


#: ``mesh()`` warns when the width bound multiplies the ideal triangle count by more.
WIDTH_WARN_RATIO = 2.0


def _ideal_ratio(metric: Metric, given: Metric, mask: np.ndarray) -> float:
    """``∫ sqrt(det H) / ∫ sqrt(det H_given)`` over the mask: the ideal counts' ratio."""

    def area(m):
        return float(np.sqrt(np.maximum(m.h00 * m.h11 - m.h01**2, 0.0))[mask].sum())

    return area(metric) / max(area(given), 1e-300)


def _is_domain_like(value) -> bool:
    return isinstance(value, (Domain, np.ndarray)) and not isinstance(value, Metric)


def _as_domain(domain, spacing) -> Domain:
    """``domain`` as a :class:`Domain`: a boolean mask becomes ``Domain.from_mask``."""
    if isinstance(domain, Domain):
        if spacing is not None and grid_spacing(spacing) != domain.spacing:
            raise ValueError(
                f"spacing={spacing!r} differs from the domain's spacing {domain.spacing!r}: "
                "spacing is for a mask domain only"
            )
        return domain
    if isinstance(domain, (np.ndarray, list, tuple)):
        mask = as_bool_mask(domain, "domain")
        return Domain.from_mask(mask, spacing=1.0 if spacing is None else spacing)
    raise TypeError(
        f"domain must be an anigeo.Domain or a boolean mask, got {type(domain).__name__}"
    )


@renamed_arguments(max_radius="max_distance")
def mesh(
    metric: Metric,
    domain,
    *,
    spacing: float | None = None,
    rho: float | None = None,
    max_distance: float | None = None,
    size=None,
    max_points: int = 100000,
    time_limit: float | None = TIME_LIMIT,
    progress: bool = False,
    curved_edges: bool = False,
    smooth: int | None = None,
    boundary_tol: float | str | None = "auto",
    fit_pixels: bool = True,
    min_across: float | None = WIDTH_ACROSS,
) -> Mesh:
    """Anisotropic triangle mesh of a planar domain by geodesic Delaunay refinement.

    The paper's §4 and Table 2, then an optional optimisation; the stages and
    their bounds are described in docs/design.md, Meshing.

    Parameters
    ----------
    metric : Metric
        Tensor field on the domain's grid (shape ``domain.shape``), in physical
        units: a segment ``e`` (physical ``(i, j)`` units) has length ``sqrt(eᵀ H e)``.
    domain : Domain or ndarray of bool
        From :meth:`Domain.from_mask` or :meth:`Domain.from_polygons`, or a
        boolean mask of the grid (``Domain.from_mask(mask, spacing=spacing)``).
        The old order ``mesh(domain, metric)`` still works in this release,
        with a :class:`DeprecationWarning`.
    spacing : float, optional
        Physical pixel size of a mask ``domain`` (default 1); a
        :class:`Domain` carries its own (giving another is an error).
    rho : float, optional
        Quality bound ``ρ*`` on ``U(V) / min(d_ij, d_jk, d_ki)``; the smallest
        metric angle tends to ``arcsin(1 / (2ρ*))`` (√2 gives about 20.7°).
        Values below 1 may not terminate before ``max_points``.
    max_distance : float, optional
        Size bound ``U*`` (metric distance units): refine until every Voronoi
        vertex is within ``U*`` of its seeds (farthest-point strategy).
        Formerly ``max_radius`` (still accepted, with a warning).
    size : float or "unit", optional
        Target metric edge length ``S`` (``"unit"``: S = 1, so edges have metric
        length about 1 for a metric with eigenvalues ``1/h²``). Sets ``U* = 0.78 S``
        (mean edges about ``S``; the paper's ``S/√3`` leaves them at about
        ``0.75 S``, see :data:`~.options.UNIT_RADIUS`), starts the boundary with
        seeds ``S`` apart and turns on the optimisation. Ignored when
        ``max_distance`` is given. An edge of length ``S`` must span at least a
        pixel somewhere (in the metric's strongest direction), else ValueError;
        where it spans less the edges stay at about a pixel, and a
        ``RuntimeWarning`` and ``stats.size_unresolved`` (share of the
        domain's pixels) say so.
    max_points : int
        Hard cap on the number of points; reaching it stops the refinement with
        a ``RuntimeWarning`` (the result is still a valid mesh, but an
        unfinished refinement is poor and slow to repair: the full 512² vessel
        map of benchmarks/meshing_real.py needs 20,000–21,000 points, and
        under a 20,000 cap its meshes took 345–562 s, mean Q 0.82–0.84,
        against 33–51 s and 0.947–0.951 converged).
    time_limit : float or None
        Wall-clock budget of the refinement in seconds (None: no limit). When
        it runs out the refinement stops with a ``RuntimeWarning`` and the
        current seeds are triangulated (``stats.stop == "time_limit"``).
    progress : bool
        Show a tqdm progress bar (points inserted).
    curved_edges : bool
        Also store the geodesic realisation of each mesh edge (``Mesh.curved_edges``).
        These exist for Table 2's own mesh only: ``smooth`` then defaults to 0,
        and asking for both is an error.
    smooth : int or None
        Most optimisation iterations after the refinement (quality flips,
        metric smoothing, max-min search; interior points move, boundary
        points slide); past half of them they stop after one that raises the
        mean Q by less than ``optimise.SMOOTH_TOL`` (0.001).
        None: ``SMOOTH`` (8) with a size target, 0 (Table 2's output as is) otherwise.
        If the optimised mesh has poor triangles with no interior vertex
        (:mod:`.ears`), they get a Steiner point and the optimisation runs
        once more.
    boundary_tol : float, "auto" or None
        Largest distance, in pixels, between a boundary chord and its curve
        (both ways: every point of the chord is within it of the curve, and
        every point of the curve within it of the chord): the initial boundary
        seeds are split until it holds, and again after every later split of
        the boundary, so the output's boundary loops keep it. ``"auto"`` (the
        default): with a size target, ``CHORD_ACROSS`` (10%) of the target
        element size across the curve (``S / sqrt(nᵀ H n)``, ``n`` the
        normal), at least ``CHORD_FLOOR`` (1 px), so that the same shape at
        a finer raster gets the same mesh up to scale; one pixel without a
        size target. None: no such test (boundary seeds only from corners,
        ``size`` and encroachment).
    fit_pixels : bool
        On a mask domain (:meth:`Domain.from_mask`), move each boundary point
        across its contour, by at most ``FIT_BAND`` (0.35 px), so that its two
        chords cut off as much of the mask as they add: the contour is known
        only to half a pixel, and chords inscribed in it lose area on every
        convex wall (IoU and area of the rasterised mesh against the mask;
        docs/design.md, Meshing, "Boundary fit"). The points then lie within
        0.35 px of the contour rather than on it, inside the band between
        inside and outside pixel centres. No effect on polygon domains.
    min_across : float or None
        With a size target, at least about this many edges across the
        domain's local width: where the metric's shortest edge of length
        ``size`` would exceed ``hb = 2ρ / min_across`` (``ρ`` the half-width
        of the piece of the mask a pixel lies in; ``hb`` at least a pixel and
        graded), :func:`anigeo.width_bounded_metric` makes the metric there
        isotropic of edge ``hb``, and elsewhere caps its longest edge at
        ``3 hb`` (beyond the paper: a uniform size wider than the strokes of
        a mask cannot be met; docs/design.md, "Width bound").
        ``stats.width_bounded`` is the share of the domain's pixels changed,
        and a ``RuntimeWarning`` says when the bound more than doubles the
        ideal triangle count (``WIDTH_WARN_RATIO``);
        :func:`anigeo.mesh_quality` of the result is best taken in the
        bounded metric (:func:`mesh_with_metric` returns it). A medial metric
        of the same mask (``across`` >= this) keeps its shortest edges (0
        pixels of a 1024² horse change). Applied on grids of
        at most ``WIDTH_MESH_PIXELS`` (2048²) pixels; on larger ones, or with
        None, the metric is meshed as given (call
        :func:`anigeo.width_bounded_metric` first to bound it).

    Returns
    -------
    Mesh
        Checked with :meth:`Mesh.check`; ``stats`` (:class:`MeshStats`) tells
        what the run did. Without ``rho``, ``max_distance`` and ``size``,
        ``rho = √2``.

    Raises
    ------
    TypeError, ValueError
        Bad domain, metric or parameters (the message names the argument).

    See Also
    --------
    MeshOptions : the checked knobs; mesh_quality : the result's quality.

    Examples
    --------
    A unit mesh of a disk on a 40 x 40 grid, for a metric stretched 2:1:

    >>> import numpy as np
    >>> import anigeo
    >>> i, j = np.mgrid[:40, :40]
    >>> disk = (i - 19.5) ** 2 + (j - 19.5) ** 2 < 18**2
    >>> metric = anigeo.Metric.constant(np.diag([1 / 3**2, 1 / 6**2]), disk.shape)
    >>> m = anigeo.mesh(metric, disk, size="unit")
    >>> m.stats.stop, m.n_triangles > 30
    ('converged', True)
    >>> q = anigeo.mesh_quality(m, metric)
    >>> q.q_mean > 0.85
    True
    """
    if not isinstance(metric, Metric) and _is_domain_like(metric) and isinstance(domain, Metric):
        warnings.warn(
            "mesh(domain, metric) is deprecated: the metric comes first, mesh(metric, domain)",
            DeprecationWarning,
            stacklevel=3,  # past renamed_arguments' wrapper
        )
        metric, domain = domain, metric
    return _mesh(
        metric,
        domain,
        stacklevel=4,  # _mesh, mesh, renamed_arguments' wrapper, the caller
        spacing=spacing,
        rho=rho,
        max_distance=max_distance,
        size=size,
        max_points=max_points,
        time_limit=time_limit,
        progress=progress,
        curved_edges=curved_edges,
        smooth=smooth,
        boundary_tol=boundary_tol,
        fit_pixels=fit_pixels,
        min_across=min_across,
    )[0]


def mesh_with_metric(metric: Metric, domain, **options) -> tuple[Mesh, Metric]:
    """:func:`mesh` and the metric it meshed in (the width-bounded one, ``min_across``).

    Same arguments as :func:`mesh`; the second result is ``metric`` itself when
    the width bound left it alone. For callers that measure the mesh in the
    metric it was made for (``anigeo mesh``'s figures) without bounding it again.
    """
    return _mesh(metric, domain, stacklevel=3, **options)


def _mesh(
    metric,
    domain,
    *,
    stacklevel,
    spacing=None,
    rho=None,
    max_distance=None,
    size=None,
    max_points=100000,
    time_limit=TIME_LIMIT,
    progress=False,
    curved_edges=False,
    smooth=None,
    boundary_tol="auto",
    fit_pixels=True,
    min_across=WIDTH_ACROSS,
) -> tuple[Mesh, Metric]:
    """The body of :func:`mesh`; warnings name the frame ``stacklevel`` up (the caller's)."""
    t0 = time.perf_counter()
    instance(metric, Metric, "metric")
    if not isinstance(fit_pixels, (bool, np.bool_)):
        raise TypeError(f"fit_pixels must be True or False, got {fit_pixels!r}")
    if min_across is not None:
        min_across = positive_number(min_across, "min_across")
    domain = _as_domain(domain, spacing)
    if metric.shape != domain.shape:
        raise ValueError(f"metric has shape {metric.shape}, the domain {domain.shape}")
    opts = MeshOptions(
        rho=rho,
        max_distance=max_distance,
        size=size,
        max_points=max_points,
        time_limit=time_limit,
        progress=progress,
        curved_edges=curved_edges,
        smooth=smooth,
        boundary_tol=boundary_tol,
    )
    unresolved = bounded = None
    if opts.target is not None and min_across is not None and domain.mask.size <= WIDTH_MESH_PIXELS:
        given = metric
        metric, nb = bound_to_width(metric, domain.mask, min_across, opts.target, domain.spacing)
        bounded = nb / max(int(domain.mask.sum()), 1)
        grown = _ideal_ratio(metric, given, domain.mask) if nb else 1.0
        if grown > WIDTH_WARN_RATIO:
            warnings.warn(
                f"the metric's edges are wider than the domain on {100 * bounded:.1f}% of it: "
                f"bounded by its width (min_across={min_across:g}) it asks for {grown:.1f}x "
                "as many triangles (stats.width_bounded; min_across=None meshes it as given)",
                RuntimeWarning,
                stacklevel=stacklevel,
            )
    if opts.target is not None:
        unresolved = check_mesh_size(opts.target, metric, domain.mask, domain.spacing)
        if unresolved > 0:
            warnings.warn(
                f"size={opts.target:g} is below a pixel on {100 * unresolved:.1f}% of the "
                "domain: edges there stay at about a pixel (stats.size_unresolved)",
                RuntimeWarning,
                stacklevel=stacklevel,
            )
    rdom, rmetric, ropts = domain, metric, opts
    stretch = None  # the refiner grid's (k0, k1) where its pixels are not square
    if metric_start(opts):
        k = grid_factor(metric, domain.mask, opts.target, domain.spacing)
        f = fine_factor(metric, domain.mask, opts.target, domain.spacing) if k == 1 else 1
        if f > 1:
            rdom, rmetric = fine_problem(domain, metric, f)
            ropts = replace(opts, grid_pixel=float(f))
        else:
            k0, k1 = grid_factors(metric, domain.mask, opts.target, domain.spacing, k)
            if k0 != k1:
                stretch = (k0, k1)
            if max(k0, k1) > 1:
                rdom, rmetric = coarse_problem(domain, metric, stretch or k)
                # an input pixel, in the refiner's: its smaller side where the grid is stretched
                ropts = replace(opts, grid_pixel=1.0 / max(k0, k1))
    ref = _Mesher(rdom, rmetric, ropts).run()
    h, rh = domain.spacing, rdom.spacing
    if stretch:
        # the refiner's pixel p is the input's point p · (k0, k1) (coarse_problem)
        rh = h * np.array(stretch, dtype=np.float64)
    sampler = _metric_sampler(metric, h)
    P, T, loops, assembly = assemble(ref.points * rh, ref.vor, ref.loops, sampler)
    counts = {}
    flips = moves = None
    if opts.smooth:
        rest = (loops, metric, h, opts.target, opts.smooth, ref.corners * rh)
        floors = None
        if opts.boundary_tol == "auto" and opts.target is not None:
            # the refiner's floors where it ran on this grid; else from the mask
            floors = (
                ref.wall_floors
                if rdom is domain
                else chord_floors(domain.mask, [c.points for c in domain.curves])
            )
        rest += (domain.curves, opts.boundary_tol, floors)
        P, T, flips, moves = optimise(P, T, *rest)
        # Triangles the optimiser could not mend for want of an interior vertex.
        P2, T2 = split_ears(P, T, loops, sampler)
        if len(P2) > len(P):
            # The whole mesh again: moving only the new points' stars was
            # tried and left less (horse3x medial 19.5° against 21.5°).
            P, T, f2, m2 = optimise(P2, T2, *rest)
            flips, moves = flips + f2, moves + m2
    fitted = None
    if fit_pixels and domain.kind == "mask":
        Q, fitted = fit_to_pixels(
            P / h,
            T,
            loops,
            domain.curves,
            ref.corners * rh / h,
            _metric_sampler(metric, 1.0),
            domain.shape,
        )
        P = Q * h
    if opts.smooth:
        if opts.rho is not None and opts.target is not None:
            # The refiner counted the slivers of its own output; count the optimised mesh's.
            bad = straight_rho(P, T, sampler) > opts.rho * (1 + 1e-9)
            at = np.zeros(len(T), dtype=bool)
            for c in ref.sharp_corners:
                hit = np.flatnonzero(np.hypot(*(P - c * rh).T) < 1e-9 * max(h, 1e-300))
                at |= np.isin(T, hit).any(axis=1)
            counts["slivers"] = int(bad.sum())
            counts["slivers_exempt"] = int((bad & at).sum())
    stats = replace(
        ref.counts,
        **counts,
        **assembly,
        size_unresolved=unresolved,
        width_bounded=bounded,
        smooth_flips=flips,
        smooth_moves=moves,
        boundary_fitted=fitted,
        n_points=int(len(P)),
        n_triangles=int(len(T)),
        seconds=time.perf_counter() - t0,
    )
    out = Mesh(P, T, loops, h, domain.shape, stats)
    if curved_edges:
        out.curved_edges = edge_paths(out, ref.vor, rh)
    out.check()
    return out, metric
