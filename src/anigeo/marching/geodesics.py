"""Geodesic curves by descent of the distance map (paper eq. 5; docs/design.md, "Geodesics").

From a point ``x``, ``γ' = -H⁻¹∇U / |H⁻¹∇U|`` is integrated with ``∇U`` from
differences of the distance map taken inside each cell (:func:`descent_field`;
the propagation's upwind flow is quantised to the stencil directions and bends
paths by more than a pixel), interpolated bilinearly from the pixels of the
target seed's cell only, with midpoint steps of at most half a pixel.

The path stays in the domain, each step checked exactly: a point is inside
when its nearest pixel is a domain pixel or the mask, interpolated
bilinearly, is at least 1/2 there (inside the half-pixel contour that
:meth:`anigeo.Domain.from_mask` traces), so seeds are inside and walls one
pixel thin are not. A step that would cut a wall's corner
slides along the wall, and where no step can move, the path goes on by
discrete descent of ``U`` over the cell's pixels. Within the seed's exact
ball (:attr:`Propagation.seed_balls`, where fast marching uses the exact
local distance and which stays clear of walls) the geodesic is the straight
segment to the seed, once that segment lies in the domain; the path ends
exactly at the seed. The number of steps is bounded by the Euclidean length a
curve of metric length ``U(x)`` can have, so it never loops.
"""

from __future__ import annotations

import functools
import warnings
import weakref

import numpy as np

from .._validate import grid_points, grid_spacing, instance, keyword_only
from ..metric import Metric
from . import _geodesic_kernels as K

__all__ = ["geodesic", "descent_field", "path_length"]

_EIG_RANGE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

#: How many traced points ahead a straightening shortcut may reach (at the
#: default step of 1/2 px, 32 px): bounds the cost per point.
SHORTCUT_WINDOW = 64
#: The scan ahead for a shortcut stops after this many longer chords in a row.
SHORTCUT_PATIENCE = 8


def _eig_range(metric: Metric) -> tuple[float, float]:
    """Smallest and largest eigenvalue of ``H`` over the grid (cached per metric)."""
    v = _EIG_RANGE.get(metric)
    if v is None:
        a, b, c = metric.h00, metric.h01, metric.h11
        mid, rad = 0.5 * (a + c), np.sqrt(0.25 * (a - c) ** 2 + b * b)
        v = (float(max((mid - rad).min(), 1e-300)), float((mid + rad).max()))
        _EIG_RANGE[metric] = v
    return v


@functools.cache
def _offsets(reach: int) -> np.ndarray:
    """:func:`K.primitive_offsets` of ``reach`` (a few sizes per session)."""
    return K.primitive_offsets(reach)


def descent_field(prop) -> np.ndarray:
    """Unit field of ``-H⁻¹∇U`` per pixel, shape (n0, n1, 2), for :func:`geodesic`.

    ``∇U`` comes from central differences of ``prop.distance`` between pixels
    of the same cell (one-sided at the cell's border), so it is the gradient of
    that cell's own seed distance. Zero at unreached pixels.

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> from anigeo.marching import descent_field
    >>> prop = anigeo.fast_marching(anigeo.Metric.constant(np.eye(2), (41, 41)), [20, 20])
    >>> f = descent_field(prop)
    >>> f.shape, np.round(f[30, 30], 3).tolist()  # toward the seed along the diagonal
    ((41, 41, 2), [-0.707, -0.707])
    """
    m = prop.metric
    out = np.empty(prop.shape + (2,))
    K.descent_field(
        np.ascontiguousarray(prop.labels),
        np.ascontiguousarray(prop.distance),
        np.ascontiguousarray(m.h00),
        np.ascontiguousarray(m.h01),
        np.ascontiguousarray(m.h11),
        out,
    )
    return out


def geodesic(prop, point, *, seed: int | None = None, flow=None, step: float = 0.5) -> np.ndarray:
    """Geodesic from ``point`` to its closest seed (or to ``seed``), as a polyline.

    Parameters
    ----------
    prop : Propagation
    point : (i, j)
        Start point in pixel units, inside the grid and the domain, at a
        reached pixel.
    seed : int, optional
        Seed to descend to; the point must touch its cell (a pixel within one
        pixel of it along both axes carries that label). Default: the label of the nearest pixel.
        Used for double points, which lie between two cells.
    flow : ndarray float64, shape (n0, n1, 2), optional
        ``descent_field(prop)``, to reuse when many paths are traced on the
        same propagation (any unit field along ``-H⁻¹∇U`` works, e.g.
        ``prop.flow()``).
    step : float
        Integration step in pixels, in ``(0, 0.5]``.

    Returns
    -------
    ndarray float64, shape (L, 2)
        Points ``(i, j)`` from ``point`` to the seed position (both included).

    Raises
    ------
    TypeError
        If ``prop`` is not a propagation (or lacks its read API).
    ValueError
        If the point lies outside the grid or domain, at an unreached pixel,
        or away from the cell of ``seed``; if ``seed`` or ``step`` is invalid.

    Warns
    -----
    RuntimeWarning
        If no descent inside the domain reached the seed (the path is then
        closed by a straight segment to the seed; not seen in the fuzz runs).

    Examples
    --------
    Around the end of a wall, the path bends at its tip:

    >>> import numpy as np
    >>> import anigeo
    >>> domain = np.ones((41, 41), bool)
    >>> domain[20, :30] = False
    >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
    >>> prop = anigeo.fast_marching(metric, [10, 10], domain=domain)
    >>> path = anigeo.geodesic(prop, (30, 10))
    >>> path[0].tolist(), path[-1].tolist()
    ([30.0, 10.0], [10.0, 10.0])
    >>> from scipy import ndimage
    >>> inside = ndimage.map_coordinates(domain * 1.0, path.T, order=1)  # bilinear mask
    >>> bool(path[:, 1].max() > 29.5), bool(inside.min() >= 0.5)
    (True, True)
    >>> # two straight legs of sqrt(20² + 10²) around the wall's end: 44.72
    >>> round(anigeo.path_length(metric, path), 2), round(float(prop.distance[30, 10]), 1)
    (44.72, 44.9)
    """
    # Duck-typed like voronoi_diagram (the tests pass exact maps): name what is missing.
    need = ("shape", "domain", "labels", "distance", "seeds", "n_seeds", "metric", "spacing")
    missing = [a for a in need if not hasattr(prop, a)]
    if missing:
        raise TypeError(
            f"prop must be an anigeo.Propagation, got {type(prop).__name__} "
            f"(no attribute {missing[0]!r})"
        )
    pt = grid_points(point, prop.shape, domain=prop.domain, name="point")
    if pt.shape[0] != 1:
        raise ValueError(f"point must be a single (i, j) pair, got {pt.shape[0]} points")
    x0, x1 = (float(v) for v in pt[0])
    try:
        step = float(step)
    except (TypeError, ValueError):
        raise TypeError(f"step must be a number, got {step!r}") from None
    if not (0.0 < step <= 0.5):
        raise ValueError(f"step must lie in (0, 0.5] pixel, got {step}")
    n0, n1 = prop.shape
    lab = prop.labels
    dist = prop.distance
    ni, nj = int(np.rint(x0)), int(np.rint(x1))
    if seed is None:
        if not np.isfinite(dist[ni, nj]) or lab[ni, nj] < 0:
            raise ValueError(
                f"point {(x0, x1)} is unreachable: pixel {(ni, nj)} was not reached by any seed"
            )
        target = int(lab[ni, nj])
        u0 = float(dist[ni, nj])
    else:
        try:
            target = int(seed)
        except (TypeError, ValueError):
            raise TypeError(f"seed must be a seed index, got {seed!r}") from None
        if not 0 <= target < prop.n_seeds:
            raise ValueError(f"seed must lie in [0, {prop.n_seeds - 1}], got {seed}")
        # The pixels within one pixel of the point along each axis: a double
        # point sits on the segment between two pixels, possibly at one end.
        i0, i1 = max(int(np.ceil(x0 - 1.0)), 0), min(int(np.floor(x0 + 1.0)), n0 - 1)
        j0, j1 = max(int(np.ceil(x1 - 1.0)), 0), min(int(np.floor(x1 + 1.0)), n1 - 1)
        block_l = lab[i0 : i1 + 1, j0 : j1 + 1]
        block_u = dist[i0 : i1 + 1, j0 : j1 + 1]
        here = (block_l == target) & np.isfinite(block_u)
        if not here.any():
            raise ValueError(
                f"point {(x0, x1)} does not touch the cell of seed {target}: "
                f"no pixel around it carries that label"
            )
        u0 = float(block_u[here].max())
    if flow is None:
        flow = descent_field(prop)
    flow = np.asarray(flow, dtype=np.float64)
    if flow.shape != (n0, n1, 2):
        raise ValueError(f"flow has shape {flow.shape}, expected {(n0, n1, 2)}")
    s = prop.seeds[target]
    # A curve of metric length U is at most U / (h sqrt(λ_min)) pixels long;
    # allow 50 % slack for the discrete descent and a few pixels near the ends.
    lam_min, lam_max = _eig_range(prop.metric)
    max_px = u0 / (prop.spacing * np.sqrt(lam_min))
    max_steps = int(np.ceil((1.5 * max_px + 4.0) / step)) + 8
    # The discrete descent that may finish the path moves at least one pixel
    # per point, so the same bound holds it too.
    out = np.empty((2 * max_steps + 2, 2))
    walls = prop.domain is not None
    inside = np.ascontiguousarray(prop.domain) if walls else np.ones(prop.shape, dtype=bool)
    comps = tuple(
        np.ascontiguousarray(a) for a in (prop.metric.h00, prop.metric.h01, prop.metric.h11)
    )
    ball = _straight_ball(prop.seed_balls[target])
    m, reached = K.trace(
        np.ascontiguousarray(flow),
        np.ascontiguousarray(lab),
        np.ascontiguousarray(dist),
        inside,
        *comps,
        float(prop.spacing),
        target,
        float(s[0]),
        float(s[1]),
        x0,
        x1,
        step,
        ball,
        int(np.ceil(prop.stencil.reach)),
        max_steps,
        out,
    )
    path = _straighten(out[:m], inside, walls, comps)
    h = prop.spacing
    length = K.path_metric_length(path, *comps) * h
    if not reached or length > DETOUR_RATIO * u0 + np.sqrt(lam_max) * h:
        # The descent lost its way. Where an anisotropic metric jumps, U can lie
        # below the length of every path (design.md, "Jumps of the metric"), so
        # its gradient points along no path: the shortest path on the graph of
        # straight segments, within the cell's sublevel set of U, if shorter.
        alt = _graph_path(prop, lab, dist, inside, comps, target, s, ball, (x0, x1), u0)
        if alt is not None:
            alt = _straighten(alt, inside, walls, comps)
            alt_length = K.path_metric_length(alt, *comps) * h
            if not reached or alt_length < length:
                path, length, reached = alt, alt_length, True
    if not reached:
        warnings.warn(
            f"geodesic from {(x0, x1)} did not reach seed {target} inside the domain; "
            "closed with a straight segment",
            RuntimeWarning,
            stacklevel=2,
        )
    return _densify(path, step)


#: A descent whose metric length exceeds ``DETOUR_RATIO · U`` (plus one pixel
#: in the metric's most expensive direction) is checked against the graph
#: shortest path (:func:`_graph_path`).
DETOUR_RATIO = 1.1


def _straight_ball(ball: float) -> float:
    """Radius within which the path may run straight to the seed (strict ``<``).

    The exact ball holds the pixel centres nearer than ``ball``; a straight
    segment from a point nearer than ``ball - 1/√2`` only crosses the squares
    of such pixels, whose tensors are the seed's. The 1.5 px minimum ball is
    kept as it is: its 8 pixels always take the frozen value.
    """
    return float(ball) if ball <= 1.5 else max(float(ball) - 0.5 * np.sqrt(2.0), 1.5)


def _straighten(path: np.ndarray, inside: np.ndarray, walls: bool, comps) -> np.ndarray:
    """The polyline with its detours cut by straight in-domain chords (K.shortcut)."""
    kept = np.empty((path.shape[0], 2))
    k = K.shortcut(
        np.ascontiguousarray(path), inside, walls, *comps, SHORTCUT_WINDOW, SHORTCUT_PATIENCE, kept
    )
    return kept[:k]


def _graph_path(prop, lab, dist, inside, comps, target, s, ball, start, u0):
    """:func:`K.graph_path` on the window of the cell's pixels with ``U <= 1.05 U(start) + 1``."""
    ulim = 1.05 * u0 + prop.spacing
    sub = (lab == target) & (dist <= ulim)
    if not sub.any():
        return None
    ii = np.flatnonzero(sub.any(axis=1))
    jj = np.flatnonzero(sub.any(axis=0))
    n0, n1 = prop.shape
    pts = np.array([start, s])
    i0 = max(int(min(ii[0], np.floor(pts[:, 0].min()))) - 1, 0)
    i1 = min(int(max(ii[-1], np.ceil(pts[:, 0].max()))) + 2, n0)
    j0 = max(int(min(jj[0], np.floor(pts[:, 1].min()))) - 1, 0)
    j1 = min(int(max(jj[-1], np.ceil(pts[:, 1].max()))) + 2, n1)
    win = (slice(i0, i1), slice(j0, j1))
    offsets = _offsets(max(int(np.ceil(prop.stencil.reach)), 1))
    out = np.empty(((i1 - i0) * (j1 - j0) + 2, 2))
    cnt = K.graph_path(
        np.ascontiguousarray(dist[win]),
        np.ascontiguousarray(lab[win]),
        np.ascontiguousarray(inside[win]),
        *(np.ascontiguousarray(c[win]) for c in comps),
        target,
        float(s[0] - i0),
        float(s[1] - j0),
        ball,
        float(start[0] - i0),
        float(start[1] - j0),
        offsets,
        ulim,
        out,
    )
    if cnt == 0:
        return None
    return out[:cnt] + np.array([i0, j0], dtype=np.float64)


def _densify(path: np.ndarray, step: float) -> np.ndarray:
    """The polyline with points added so that no segment is longer than ``step``."""
    seg = np.diff(path, axis=0)
    n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / step).astype(np.int64), 1)
    idx = np.repeat(np.arange(len(seg)), n)
    frac = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    pts = path[idx] + frac[:, None] * seg[idx]
    return np.vstack([pts, path[-1:]])


@keyword_only("spacing", after=2)
def path_length(metric: Metric, path, *, spacing: float = 1.0) -> float:
    """Metric length of a polyline (paper eq. 1), ``H`` interpolated bilinearly.

    Parameters
    ----------
    metric : Metric
    path : array_like, shape (L, 2)
        Points ``(i, j)`` in pixel units.
    spacing : float
        Physical pixel size.

    Returns
    -------
    float
        ``Σ h sqrt(dᵀ H(midpoint) d)`` in physical units.

    Raises
    ------
    TypeError, ValueError
        For a metric that is not a :class:`Metric`, a bad spacing, or a path
        that is not ``(L, 2)``, not finite or off the grid.

    Examples
    --------
    >>> import anigeo
    >>> metric = anigeo.Metric.from_eigen(0.0, 4.0, 1.0, shape=(30, 30))
    >>> anigeo.path_length(metric, [[0, 0], [10, 0]]), anigeo.path_length(metric, [[0, 0], [0, 10]])
    (20.0, 10.0)
    """
    instance(metric, Metric, "metric")
    h = grid_spacing(spacing)
    p = grid_points(path, metric.shape, name="path", min_count=0, single=False)
    return float(
        K.polyline_length(
            np.ascontiguousarray(p),
            np.ascontiguousarray(metric.h00),
            np.ascontiguousarray(metric.h01),
            np.ascontiguousarray(metric.h11),
            h,
        )
    )
