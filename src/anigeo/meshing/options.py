"""What :func:`anigeo.mesh` is asked (:class:`MeshOptions`) and what it did (:class:`MeshStats`).

Every knob of ``mesh()`` is checked once, in :class:`MeshOptions`, and the
stages read the checked values from it; every counter a run reports is a
field of :class:`MeshStats`, declared here and filled once, at the end of
``mesh()`` (docs/design.md, Meshing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..metric.tensor import pixel_steps
from ._record import DictAccess

__all__ = ["MeshOptions", "MeshStats", "UNIT_RADIUS", "SMOOTH", "TIME_LIMIT"]

#: Target circumradius of a unit equilateral triangle: U* for ``size="unit"``.
#: The paper's ``U* = S/√3`` stops refinement with seeds at least ``U*`` apart,
#: so Delaunay edges range over ``[U*, 2U*]`` with mean about ``0.75 S`` and
#: the mesh holds about 1.8 times the ideal count ``∫ sqrt(det M) / (√3/4)``;
#: 0.78 was measured to give mean edges of about ``S`` and counts of 1.0-1.1
#: times the ideal on the benchmark's fields.
UNIT_RADIUS = 0.78

#: Optimisation iterations after the refinement when a size target is given.
SMOOTH = 8

#: Default wall-clock budget of the refinement, seconds (``mesh(time_limit=...)``).
TIME_LIMIT = 600.0


@dataclass(frozen=True)
class MeshOptions:
    """The checked knobs of one :func:`anigeo.mesh` run.

    ``mesh()`` builds one from its keywords; the parameters mean what they
    mean there. Construction checks them all and resolves the defaults that
    depend on others: ``rho`` is ``√2`` when neither ``rho``,
    ``max_distance`` nor ``size`` is given, and ``smooth`` is ``SMOOTH`` (8)
    with a size target (unless ``curved_edges``), else 0.

    Parameters
    ----------
    rho : float, optional
        Quality bound ``ρ*`` (> 0.5).
    max_distance : float, optional
        Size bound ``U*``, metric distance units (> 0).
    size : float or "unit", optional
        Target metric edge length ``S`` (> 0); ignored when ``max_distance``
        is given.
    max_points : int
        Cap on the number of points (>= 3).
    time_limit : float or None
        Refinement budget, seconds (> 0), or None.
    progress : bool
        Show a tqdm progress bar.
    curved_edges : bool
        Keep the geodesic edges (then ``smooth`` must be 0).
    smooth : int or None
        Most optimisation iterations (>= 0), None for the default.
    boundary_tol : float, "auto" or None
        Largest chord-to-curve distance of the boundary, pixels (> 0);
        ``"auto"``: a share of the target element size across the curve
        (:data:`anigeo.meshing.boundary.CHORD_ACROSS`), one pixel without a
        size target; None: no bound.
    grid_pixel : float
        The input grid's pixel in pixels of the grid the refiner runs on
        (> 0): :func:`anigeo.mesh` sets ``1 / k`` when it refines on every
        ``k``-th pixel and ``f`` on a grid ``f`` times finer (docs/design.md,
        Meshing, "Cost"), so that the chord
        bounds in pixels (``boundary_tol``, the ``"auto"`` floor) stay those
        of the input grid.

    Attributes
    ----------
    radius : float or None
        The size bound ``U*`` the refinement uses (``max_distance``, else
        ``UNIT_RADIUS · S``).
    target : float or None
        The target edge length ``S`` (None with ``max_distance`` or without
        ``size``).

    Raises
    ------
    TypeError, ValueError
        A bad value; the message names the argument.

    Examples
    --------
    >>> from anigeo.meshing import MeshOptions
    >>> o = MeshOptions(size="unit")
    >>> o.target, o.radius, o.smooth, o.rho
    (1.0, 0.78, 8, None)
    >>> MeshOptions().rho == 2**0.5
    True
    >>> MeshOptions(rho=0.2)
    Traceback (most recent call last):
    ...
    ValueError: rho must be a number > 0.5 (ρ* ≥ 1 recommended), got 0.2
    """

    rho: float | None = None
    max_distance: float | None = None
    size: float | str | None = None
    max_points: int = 100000
    time_limit: float | None = TIME_LIMIT
    progress: bool = False
    curved_edges: bool = False
    smooth: int | None = None
    boundary_tol: float | str | None = "auto"
    grid_pixel: float = 1.0
    radius: float | None = field(init=False, default=None)
    target: float | None = field(init=False, default=None)

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)  # frozen: set once, here

        rho = self.rho
        if rho is not None:
            rho = float(rho)
            if not np.isfinite(rho) or rho <= 0.5:
                raise ValueError(
                    f"rho must be a number > 0.5 (ρ* ≥ 1 recommended), got {self.rho!r}"
                )
        radius = target = None
        if self.max_distance is not None:
            radius = float(self.max_distance)
            if not np.isfinite(radius) or radius <= 0:
                raise ValueError(f"max_distance must be > 0, got {self.max_distance!r}")
            put("max_distance", radius)
        elif self.size is not None:
            if isinstance(self.size, str):
                if self.size != "unit":
                    raise ValueError(f"size must be a positive number or 'unit', got {self.size!r}")
                s = 1.0
            else:
                s = float(self.size)
                if not np.isfinite(s) or s <= 0:
                    raise ValueError(f"size must be a positive number or 'unit', got {self.size!r}")
            radius = s * UNIT_RADIUS
            target = s
        if rho is None and radius is None:
            rho = math.sqrt(2.0)
        put("rho", rho)
        put("radius", radius)
        put("target", target)
        if int(self.max_points) < 3:
            raise ValueError(f"max_points must be >= 3, got {self.max_points!r}")
        put("max_points", int(self.max_points))
        if self.time_limit is not None:
            t = float(self.time_limit)
            if not t > 0:
                raise ValueError(f"time_limit must be > 0 seconds or None, got {t!r}")
            put("time_limit", t)
        if not (isinstance(self.grid_pixel, (int, float)) and 0 < self.grid_pixel):
            raise ValueError(f"grid_pixel must be > 0, got {self.grid_pixel!r}")
        if isinstance(self.boundary_tol, str):
            if self.boundary_tol != "auto":
                raise ValueError(
                    f"boundary_tol must be > 0 pixels, 'auto' or None, got {self.boundary_tol!r}"
                )
        elif self.boundary_tol is not None:
            tol = float(self.boundary_tol)
            if not np.isfinite(tol) or tol <= 0:
                raise ValueError(f"boundary_tol must be > 0 pixels or None, got {tol!r}")
            put("boundary_tol", tol)
        smooth = self.smooth
        if smooth is None:
            smooth = SMOOTH if target is not None and not self.curved_edges else 0
        elif isinstance(smooth, bool) or not isinstance(smooth, (int, np.integer)) or smooth < 0:
            raise ValueError(f"smooth must be a number of iterations >= 0, got {smooth!r}")
        if smooth and self.curved_edges:
            raise ValueError(
                "curved_edges needs Table 2's geodesic mesh, which smoothing moves: use smooth=0"
            )
        put("smooth", int(smooth))


@dataclass
class MeshStats(DictAccess):
    """What one :func:`anigeo.mesh` run did (``Mesh.stats``).

    A field that does not apply to the run is None (``slivers`` without a
    quality bound, the repair's counters when the raw complex was valid,
    the optimiser's without smoothing). Dict-style access
    ``mesh.stats["stop"]`` still works in this release, with a
    :class:`DeprecationWarning`; ``to_dict()`` gives every field.

    Attributes
    ----------
    packed : int
        Interior points placed before the refinement by the metric-disk
        packing (:mod:`.packing`; with a size target, without ``curved_edges``).
    inserted_vertices : int
        Voronoi vertices inserted by the refinement (Table 2 step 4).
    boundary_splits : int
        Encroached boundary sub-curves split.
    isolated_fixes, overlap_fixes : int
        Points inserted for seeds of degree <= 1 and for overlapping triangles.
    rejected_encroaching, rejected_degenerate : int
        Trial insertions undone because their cell reached the boundary, and
        candidates refused (outside the domain or within 0.75 px of a point).
    output_checks, output_insertions : int
        Rounds of straight-edge checks on the assembled output, and points
        they inserted.
    stop : str
        ``"converged"``, ``"max_points"``, ``"time_limit"`` or ``"stalled"``.
    size_unresolved : float or None
        With ``size``: share of the domain's pixels where a target edge is
        shorter than a pixel.
    width_bounded : float or None
        With ``size`` and ``min_across``: share of the domain's pixels where
        the metric was scaled up so that edges fit the domain's width
        (:func:`anigeo.width_bounded_metric`).
    slivers, slivers_exempt : int or None
        With ``rho``: output triangles above ``ρ*``, and how many of them are
        exempt (sharp input corners, below the grid's resolution).
    raw_triangles : int
        Triangles of the raw geodesic Delaunay complex.
    raw_valid : bool
        Whether that complex was a valid triangulation (else it was repaired).
    raw_error : str or None
        Why it was not.
    repair : str or None
        ``"metric_cdt"`` when the repair ran.
    repaired_triangles, dropped_points : int
        Triangles of the output not in the raw complex; interior seeds the
        repair dropped (outside the polygon of boundary seeds).
    segment_flips, lawson_flips : int or None
        The repair's flips (boundary recovery, metric Delaunay).
    flip_cap_reached : bool or None
        Whether the repair's Lawson flips hit their cap.
    smooth_flips, smooth_moves : int or None
        The optimiser's edge flips and accepted point moves.
    boundary_fitted : int or None
        On a mask domain with ``fit_pixels``: boundary points moved across
        their contour (at most ``FIT_BAND`` px) to balance the area their
        chords cut off and add (:mod:`.pixelfit`).
    n_points, n_triangles : int
    seconds : float
        Wall-clock time of the whole ``mesh()`` call.

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> metric = anigeo.Metric.constant(np.eye(2) / 25, (40, 40))
    >>> st = anigeo.mesh(metric, np.ones((40, 40), bool), rho=1.5).stats
    >>> st.stop, st.n_triangles > 0, st.smooth_moves is None
    ('converged', True, True)
    >>> st.to_dict()["stop"]
    'converged'
    """

    packed: int = 0
    inserted_vertices: int = 0
    boundary_splits: int = 0
    isolated_fixes: int = 0
    overlap_fixes: int = 0
    rejected_encroaching: int = 0
    rejected_degenerate: int = 0
    output_checks: int = 0
    output_insertions: int = 0
    stop: str = "converged"
    size_unresolved: float | None = None
    width_bounded: float | None = None
    slivers: int | None = None
    slivers_exempt: int | None = None
    raw_triangles: int = 0
    raw_valid: bool = True
    raw_error: str | None = None
    repair: str | None = None
    repaired_triangles: int = 0
    dropped_points: int = 0
    segment_flips: int | None = None
    lawson_flips: int | None = None
    flip_cap_reached: bool | None = None
    smooth_flips: int | None = None
    smooth_moves: int | None = None
    boundary_fitted: int | None = None
    n_points: int = 0
    n_triangles: int = 0
    seconds: float = 0.0

    def repair_summary(self) -> str:
        """What the assembly did, in words: the raw complex kept, or why and how it was repaired.

        The raw output of the refinement is the geodesic Delaunay complex, the
        triangles dual to the Voronoi vertices. Where cells are only a few
        pixels wide the grid Voronoi diagram can miss a vertex or see two, and
        that complex is then not a valid triangulation with straight edges;
        the points are re-triangulated by a constrained Delaunay triangulation
        in the local metric (docs/design.md, Meshing).

        Returns
        -------
        str

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2) / 25, (40, 40))
        >>> anigeo.mesh(metric, np.ones((40, 40), bool), rho=1.5).stats.repair_summary()
        'the geodesic Delaunay complex was a valid triangulation and is the mesh as it stands'
        """
        if self.raw_valid or self.repair is None:
            return (
                "the geodesic Delaunay complex was a valid triangulation "
                "and is the mesh as it stands"
            )
        why = f" ({self.raw_error})" if self.raw_error else ""
        out = (
            "the geodesic Delaunay complex was not a valid triangulation"
            f"{why}, as happens where Voronoi cells are only a few pixels wide; "
            "the points were re-triangulated by a constrained Delaunay triangulation "
            f"in the local metric: {self.repaired_triangles} of {self.n_triangles} "
            "triangles differ from the complex"
        )
        if self.dropped_points:
            out += (
                f", and {self.dropped_points} point(s) between a boundary chord and its "
                "curve were left out"
            )
        return out


def check_mesh_size(size: float, metric, mask: np.ndarray, spacing: float) -> float:
    """Share of ``mask`` where a metric edge of length ``size`` is shorter than a pixel.

    An edge of metric length ``S`` is ``S / (h sqrt(λmax))`` pixels long in
    the metric's strongest direction. Below one pixel the grid Voronoi cannot
    separate its end points, and the mesher's edges stop at about a pixel
    whatever ``S`` asks (the issue 10 repro), so a target that no pixel of the
    domain resolves is an error; the share where it is not resolved is
    returned for the caller to report.

    Parameters
    ----------
    size : float
        Target edge length, metric units.
    metric : Metric
        Tensor field of shape ``(n0, n1)``.
    mask : ndarray of bool, shape (n0, n1)
        The domain's pixels.
    spacing : float
        Pixel size ``h``, physical units.

    Returns
    -------
    float
        Share of ``mask`` in ``[0, 1]`` where ``size`` is below a pixel.

    Raises
    ------
    ValueError
        If ``size`` is below a pixel at every pixel of ``mask``; the message
        gives the smallest size the grid resolves somewhere and everywhere.
    """
    inside, short, lo, hi = pixel_steps(metric, mask, size, spacing)
    if inside == 0:
        return 0.0
    if short == inside:
        lo, hi = f"{lo:.3g}", f"{hi:.3g}"
        more = "" if lo == hi else f" (>= {hi} to resolve it everywhere)"
        raise ValueError(
            f"size={size:g} is below what the grid resolves: an edge of that metric length "
            f"is shorter than a pixel everywhere in the domain; give size >= {lo}{more} "
            "or a finer grid"
        )
    return short / inside
