"""Perceptual grouping of sparse points along curves (paper §3, Table 1): the API.

See docs/design.md, "Grouping". The work is split along the data flow:
:mod:`.design` builds the metric (the §3 chain, adapted when the image has no
orientation), :mod:`.graph` holds Table 1, its stopping rules and the curves,
:mod:`.fragments` the fragments of an image; this module validates the input
and joins them.

Given an image of noisy, broken curves and points on them, :func:`group`
builds a metric from the image, the geodesic Delaunay complex of the points
under that metric, and keeps Delaunay edges in order of increasing geodesic
length ``d(x_i, x_j)`` while both ends have degree < 2 (Table 1). The kept
edges form non-intersecting open or closed curves; each edge is realized by
the geodesic from ``x_i`` through the double point ``w_ij`` to ``x_j``.

Metrics:

``"anisotropic"``
    The full §3 chain (:func:`anigeo.grouping_metric`): structure
    tensor, confidence region, Laplace completion, eigenvalue mapping
    ``ψ(μ) = 1 / (η + |μ|)``. Geodesics prefer to run along the curves, so
    points link with good continuation. Where the image has no orientation
    at the points (dots), the scale comes from the point spacing, then the
    metric blends toward the isotropic one (:func:`.design.design_metric`).
``"isotropic"``
    Cohen's minimal-path baseline (:func:`anigeo.isotropic_image_metric`):
    ``H = W² Id`` with a cost ``W`` low on bright curve pixels.
``"euclidean"``
    The Euclidean Delaunay triangulation (``scipy.spatial.Delaunay``) with
    straight edges and Euclidean lengths: the greedy algorithm without any
    image information.
a :class:`~anigeo.metric.Metric`
    Any user-built metric of the image's shape, through the geodesic pipeline.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .._validate import grid_points, grid_spacing, image_array, renamed_arguments
from ..marching import fast_marching, geodesic
from ..metric import Metric
from ..voronoi import voronoi_diagram
from . import graph
from .design import MetricDesign, design_metric
from .fragments import ImageContentWarning, fragment_endpoints, sparse_curve_check
from .graph import chain_curves, euclidean_delaunay_edges, greedy_selection

__all__ = [
    "Curve",
    "Grouping",
    "group",
    "greedy_selection",
    "chain_curves",
    "euclidean_delaunay_edges",
    "fragment_endpoints",
    "STOP_RATIO",
    "STOP_RULE",
]

METHODS = ("anisotropic", "isotropic", "euclidean")

#: Points closer than this (pixels) cannot be told apart on the grid: their
#: seeds would fall in the same pixel and one Voronoi cell could vanish. With
#: ``close_points="merge"`` they become one node (docs/design.md, "Grouping").
MIN_POINT_DISTANCE = 0.5

#: Default stopping rule of :func:`group` (not in the paper; ``stop_ratio=None``
#: is Table 1 exactly). Chosen on the tuning seeds of benchmarks/grouping.py.
STOP_RULE = "local"
STOP_RATIO = 1.75

CLOSE_POINTS = ("merge", "raise")


@dataclass
class Curve:
    """One grouped curve.

    Attributes
    ----------
    indices : ndarray int, shape (m,)
        Point indices in their order along the curve. For a closed curve the
        last point links back to the first (not repeated).
    closed : bool
    polyline : ndarray float64, shape (L, 2)
        Geometric realization ``(i, j)`` in pixels: the geodesic edge paths
        joined end to end (straight segments for the Euclidean method); a
        closed curve ends where it starts.
    length : float
        Sum of the geodesic lengths ``d(x_i, x_j)`` of its edges, physical units.

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
    >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
    >>> curve = anigeo.group(image, points, metric="isotropic").curves[1]
    >>> curve.indices.tolist(), curve.closed, curve.n_points, round(curve.length, 1)
    ([3, 4, 5], False, 3, 15.3)
    """

    indices: np.ndarray
    closed: bool
    polyline: np.ndarray
    length: float

    @property
    def n_points(self) -> int:
        return int(self.indices.shape[0])

    def edges(self) -> np.ndarray:
        """Consecutive pairs ``(a, b)`` with ``a < b``, shape (m - 1, 2) or (m, 2) if closed.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> image = np.zeros((30, 30))
        >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
        >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
        >>> grouping = anigeo.group(image, points, metric="isotropic")
        >>> grouping.curves[1].edges().tolist()
        [[3, 4], [4, 5]]
        """
        seq = np.r_[self.indices, self.indices[:1]] if self.closed else self.indices
        pairs = np.stack([seq[:-1], seq[1:]], axis=1)
        return np.sort(pairs, axis=1)


@dataclass
class Grouping:
    """Result of :func:`group`.

    Attributes
    ----------
    points : ndarray float64, shape (N, 2)
        The input points ``(i, j)``, pixels.
    method : str
        ``"anisotropic"``, ``"isotropic"``, ``"euclidean"`` or ``"metric"``.
    candidate_edges : ndarray int, shape (E, 2)
        The Delaunay edges ``(i, j)``, ``i < j``, sorted by increasing length
        (between the first points of merged nodes, see ``nodes``).
    candidate_lengths : ndarray float64, shape (E,)
        Their lengths ``d(x_i, x_j)``, physical units (pixels x ``spacing``;
        for the Euclidean method, Euclidean lengths x ``spacing``).
    edges : ndarray int, shape (K, 2)
        The kept edges, ``i < j``, in their order of insertion: the fragments
        first, then Table 1's.
    lengths : ndarray float64, shape (K,)
        Their geodesic lengths, physical units.
    curves : list of Curve
        The connected components of the kept edges with at least two points.
    isolated : ndarray int
        Indices of points left with no kept edge.
    metric : Metric or None
        The metric used (None for the Euclidean method).
    propagation : Propagation or None
        The fast marching from all points (None for the Euclidean method).
    edge_paths : dict
        ``(i, j) -> (L, 2)`` geodesic polyline from ``x_i`` to ``x_j`` of each
        kept edge (only when paths were computed).
    fragments : ndarray int, shape (F, 2)
        The declared fragments kept as edges, ``i < j`` (the rest of
        ``edges`` are gap-fills, :meth:`gap_fills`).
    nodes : ndarray int, shape (N,)
        Node (seed of the marching) of every point: points closer than 0.5 px
        share one, numbered by their first point.
    design : MetricDesign or None
        How the anisotropic metric was built (scale, isotropic share).

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
    >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
    >>> grouping = anigeo.group(image, points, metric="isotropic")
    >>> grouping.method, grouping.n_points, len(grouping.curves), grouping.isolated.tolist()
    ('isotropic', 6, 2, [])
    >>> grouping.candidate_edges.shape[0] > grouping.edges.shape[0]
    True
    """

    points: np.ndarray
    method: str
    candidate_edges: np.ndarray
    candidate_lengths: np.ndarray
    edges: np.ndarray
    lengths: np.ndarray
    curves: list[Curve]
    isolated: np.ndarray
    metric: Metric | None = None
    propagation: object | None = None
    edge_paths: dict = field(default_factory=dict, repr=False)
    fragments: np.ndarray = field(default_factory=lambda: np.empty((0, 2), np.int64))
    nodes: np.ndarray | None = None
    design: MetricDesign | None = None

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    def gap_fills(self) -> np.ndarray:
        """The kept edges that are not declared fragments, shape (G, 2), in insertion order.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> image = np.zeros((30, 30))
        >>> image[8, 3:27] = 1.0
        >>> points = [[8, 3], [8, 12], [8, 15], [8, 26]]  # two fragments, a 3 px gap
        >>> g = anigeo.group(image, points, metric="isotropic", fragments=[(0, 1), (2, 3)])
        >>> g.edges.tolist(), g.gap_fills().tolist()
        ([[0, 1], [2, 3], [1, 2]], [[1, 2]])
        """
        frag = {(int(a), int(b)) for a, b in self.fragments}
        keep = [k for k, (a, b) in enumerate(self.edges.tolist()) if (a, b) not in frag]
        return self.edges[keep].reshape(-1, 2)

    def degree(self) -> np.ndarray:
        """Degree of every point in the kept graph, shape (N,), values in {0, 1, 2}.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> image = np.zeros((30, 30))
        >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
        >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
        >>> anigeo.group(image, points, metric="isotropic").degree().tolist()
        [1, 2, 1, 1, 2, 1]
        """
        return np.bincount(self.edges.ravel(), minlength=self.n_points)

    def edge_set(self) -> set[tuple[int, int]]:
        """The kept edges as a set of ``(i, j)`` pairs with ``i < j``.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> image = np.zeros((30, 30))
        >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
        >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
        >>> sorted(anigeo.group(image, points, metric="isotropic").edge_set())
        [(0, 1), (1, 2), (3, 4), (4, 5)]
        """
        return {(int(a), int(b)) for a, b in self.edges}

    def labels(self) -> np.ndarray:
        """Curve index of every point, shape (N,), ``-1`` for isolated points.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> image = np.zeros((30, 30))
        >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
        >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
        >>> anigeo.group(image, points, metric="isotropic").labels().tolist()
        [0, 0, 0, 1, 1, 1]
        """
        lab = np.full(self.n_points, -1, dtype=np.int64)
        for k, c in enumerate(self.curves):
            lab[c.indices] = k
        return lab

    def to_dict(self) -> dict:
        """JSON-ready summary: points, kept edges and lengths, curves with polylines.

        Examples
        --------
        >>> import json
        >>> import numpy as np
        >>> import anigeo
        >>> image = np.zeros((30, 30))
        >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
        >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
        >>> d = anigeo.group(image, points, metric="isotropic").to_dict()
        >>> sorted(d)
        ['curves', 'edges', 'fragments', 'isolated', 'lengths', 'method', 'points']
        >>> len(d["curves"]), d["curves"][0]["closed"]
        (2, False)
        >>> len(json.dumps(d)) > 0
        True
        """
        return {
            "method": self.method,
            "points": self.points.tolist(),
            "edges": self.edges.tolist(),
            "lengths": [float(v) for v in self.lengths],
            "fragments": self.fragments.tolist(),
            "isolated": [int(v) for v in self.isolated],
            "curves": [
                {
                    "indices": [int(v) for v in c.indices],
                    "closed": bool(c.closed),
                    "length": float(c.length),
                    "polyline": np.round(c.polyline, 3).tolist(),
                }
                for c in self.curves
            ],
        }


# --------------------------------------------------------------------------- inputs
def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and bool(np.isfinite(v))


def _fragment_pairs(fragments, n_points: int) -> np.ndarray:
    """Validated fragments: (F, 2) int, ``i < j``, each point in at most two."""
    if fragments is None:
        return np.empty((0, 2), dtype=np.int64)
    try:
        arr = np.asarray(fragments)
    except (TypeError, ValueError):
        raise TypeError(f"fragments must be pairs of point indices, got {fragments!r}") from None
    if arr.size == 0:
        return np.empty((0, 2), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"fragments must have shape (F, 2), got {arr.shape}")
    if arr.dtype.kind not in "iu":
        if arr.dtype.kind != "f" or not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
            raise TypeError(f"fragments must hold integer point indices, got dtype {arr.dtype}")
    f = arr.astype(np.int64)
    bad = (f < 0) | (f >= n_points)
    if bad.any():
        k = int(np.flatnonzero(bad.any(axis=1))[0])
        raise ValueError(
            f"fragments[{k}] = {f[k].tolist()} is not a pair of indices in [0, {n_points - 1}]"
        )
    loop = f[:, 0] == f[:, 1]
    if loop.any():
        k = int(np.flatnonzero(loop)[0])
        raise ValueError(f"fragments[{k}] = {f[k].tolist()} joins a point to itself")
    f = np.sort(f, axis=1)
    seen: set[tuple[int, int]] = set()
    for k, pair in enumerate(map(tuple, f.tolist())):
        if pair in seen:
            raise ValueError(f"fragments[{k}] = {list(pair)} is given twice")
        seen.add(pair)
    deg = np.bincount(f.ravel(), minlength=n_points)
    if (deg > 2).any():
        p = int(np.flatnonzero(deg > 2)[0])
        raise ValueError(f"fragments: point {p} ends {deg[p]} fragments, at most 2 can meet")
    return f


def _build_metric(img, pts, method, sigma, sigma_grad, eps, eta, iso_floor, iso_kind, adapt):
    from ..metric import isotropic_image_metric

    if method == "anisotropic":
        return design_metric(
            img,
            pts,
            sigma=sigma,
            sigma_grad=sigma_grad,
            eps=eps,
            eta=eta,
            iso_floor=iso_floor,
            iso_kind=iso_kind,
            adapt=adapt,
        )
    kw = {"sigma": sigma}
    if sigma_grad is not None:
        kw["sigma_grad"] = sigma_grad
    return isotropic_image_metric(img, floor=iso_floor, kind=iso_kind, **kw), None


def _pair_geodesic(H: Metric, a, b, spacing: float):
    """Geodesic path (a -> b) and length between two points that are not Delaunay neighbours.

    A fragment need not be a Delaunay edge; one march from ``a`` on a box
    around both points (a margin of half their distance, 16 px at least)
    gives it.
    """
    from scipy import ndimage

    a, b = np.asarray(a, float), np.asarray(b, float)
    pad = max(16.0, 0.5 * float(np.linalg.norm(a - b)))
    lo = np.maximum(np.floor(np.minimum(a, b) - pad), 0).astype(int)
    hi = np.minimum(np.ceil(np.maximum(a, b) + pad), np.array(H.shape) - 1).astype(int)
    box = (slice(lo[0], hi[0] + 1), slice(lo[1], hi[1] + 1))
    sub = Metric(np.stack([H.h00[box], H.h01[box], H.h11[box]], axis=-1))
    prop = fast_marching(sub, a - lo, spacing=spacing)
    length = float(ndimage.map_coordinates(prop.distance, (b - lo)[:, None], order=1)[0])
    path = geodesic(prop, b - lo)[::-1] + lo
    return path, length


def _join_paths(indices, closed, paths) -> np.ndarray:
    seq = list(indices) + ([indices[0]] if closed else [])
    parts = []
    for a, b in zip(seq[:-1], seq[1:], strict=True):
        p = paths.get((a, b))
        if p is None:
            p = paths[(b, a)][::-1]
        parts.append(p if not parts else p[1:])
    return np.concatenate(parts) if parts else np.empty((0, 2))


# --------------------------------------------------------------------------- public
@renamed_arguments(epsilon="iso_floor")
def group(
    image,
    points,
    *,
    metric="anisotropic",
    fragments=None,
    sigma: float = 1.5,
    sigma_grad: float | None = 1.5,
    eps: float = 0.05,
    eta: float = 0.005,
    iso_floor: float = 0.05,
    iso_kind: str = "gradient",
    spacing: float = 1.0,
    stop_ratio: float | None = STOP_RATIO,
    stop_rule: str = STOP_RULE,
    continuation: bool | None = None,
    adapt: bool = True,
    close_points: str = "merge",
    paths: bool = True,
    on_step=None,
) -> Grouping:
    """Group points into non-intersecting open or closed curves (paper Table 1).

    Parameters
    ----------
    image : array_like, shape (n0, n1)
        Gray image of the (noisy, broken) curves; only used to build the
        metric (its polarity does not matter to the anisotropic metric). An
        image that does not look like sparse curves (a photo, text) gives an
        :class:`~anigeo.grouping.ImageContentWarning`.
    points : array_like, shape (N, 2)
        Points ``(i, j)`` in pixels, N ≥ 2, inside the image.
    metric : {"anisotropic", "isotropic", "euclidean"} or Metric
        See the module docstring. A :class:`Metric` must have the image's shape.
    fragments : array_like int, shape (F, 2), optional
        Pairs of point indices that must be linked: the two ends of a
        fragment seen in the image (``fragment_endpoints(..., pairs=True)``).
        They are kept before Table 1 runs and use up their ends' degree;
        their geodesics are traced too. A point ends at most two fragments.
    sigma : float
        Width of the Gaussian pooling the structure tensor (eq. 8), pixels;
        also the pooling of the isotropic baseline's gradient cost.
    sigma_grad : float, optional
        Pre-smoothing of the image before its gradient, pixels (None: the
        design module's default). The defaults of ``sigma``, ``sigma_grad``
        and ``eta`` were tuned on :mod:`anigeo.grouping.scenes` (dashes of 10 px, gaps
        of 8 px, strokes of about 2 px); ``eps`` is the paper's.
    eps : float
        Confidence threshold: ``Ω_α = {α(T) > 1 - eps}`` (paper: 0.05).
    eta : float
        ``η`` of the eigenvalue mapping ``ψ(μ) = 1 / (η + |μ|)`` (eq. 9), in the
        units of the (normalised) structure tensor; smaller is more anisotropic.
    iso_floor : float
        Floor of the isotropic cost ``W`` (``metric="isotropic"``, and the
        anisotropic metric's fallback; ``floor`` of
        :func:`anigeo.isotropic_image_metric`). Formerly ``epsilon``, which
        still works this release, with a warning.
    iso_kind : {"gradient", "bright", "dark"}
        Cost of the isotropic metric (see :func:`anigeo.isotropic_image_metric`):
        low on strong pooled gradients (polarity free), or on bright / dark pixels.
    spacing : float
        Physical pixel size; geodesic lengths are in these units.
    stop_ratio : float or None
        Not in the paper: None is Table 1 exactly, which never stops, so the
        free ends of open curves always end up linked to some other free end.
        With a ratio (default :data:`STOP_RATIO`), the ``"local"`` rule
        refuses an edge longer than ``stop_ratio`` times the geometric mean
        of its ends' reference lengths (the longest edge already kept at an
        end, fragments aside, or else its shortest candidate edge) or twice
        the median kept length; the
        ``"median"`` rule drops the kept edges longer than ``stop_ratio``
        times their median. The default was chosen on a benchmark
        (docs/design.md, "Grouping").
    stop_rule : {"local", "median"}
    continuation : bool, optional
        Not in the paper: good continuation in Table 1's loop
        (:func:`~anigeo.grouping.graph.greedy_selection` with the points). An
        edge is refused when its chord crosses the local orientation of the
        points at both its ends (by more than 40°; the orientation is the
        principal axis of each point's neighbours within 1.4 point spacings,
        the spacing along the curves even beside close parallel curves, so
        it needs no image and holds for dots), when it turns by more
        than 100° from an edge already kept at one of its ends, or when its
        ends' orientations are not tangent to one circle through them (by
        more than 60°). It keeps the
        greedy order from linking across parallel, nearly tangent or touching
        curves. None (default): on with a stopping rule, off with
        ``stop_ratio=None`` (Table 1 as printed).
    adapt : bool
        Not in the paper (``metric="anisotropic"``). When the image has no
        reliable orientation at the points at ``sigma_grad`` (median
        anisotropy of the structure tensor below 0.5, e.g. isolated dots),
        take the tensor's scale from the point spacing, and where that is not
        enough either (at the points, or along the chords the points trace:
        ``Grouping.design.along``) blend toward the isotropic metric, with an
        :class:`~anigeo.grouping.OrientationWarning`; an image never makes
        the metric fail. False: the §3 chain as printed (an empty
        confidence region is a ``ValueError``).
    close_points : {"merge", "raise"}
        Points closer than 0.5 px (duplicates included) cannot be told apart
        on the grid. ``"merge"``: they become one node of the marching and of
        Table 1, which may take two edges per point; the node's edges are then
        handed to its points by good continuation (curves that touch there
        each keep their own point). ``"raise"``: a ``ValueError``.
    paths : bool
        Extract each kept edge's geodesic path (needed for the curves'
        polylines; False leaves the polylines as straight point chains).
    on_step : callable, optional
        Called with the name of each step as it starts (``"metric"``,
        ``"marching"``, ``"paths"``), e.g. to show progress.

    Returns
    -------
    Grouping

    Raises
    ------
    ValueError, TypeError
        For a bad image, points (outside the image, fewer than two), fragments,
        metric name or shape, or parameters.

    Examples
    --------
    Points on two parallel lines: the anisotropic metric follows the lines.
    Table 1 on the Euclidean triangulation links across them at their ends;
    good continuation (on by default) refuses that link, since it crosses
    the points' orientation at both ends.

    >>> import numpy as np
    >>> import anigeo
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
    >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
    >>> aniso = anigeo.group(image, points)
    >>> [c.indices.tolist() for c in aniso.curves], [c.closed for c in aniso.curves]
    ([[0, 1, 2], [3, 4, 5]], [False, False])
    >>> euclid = anigeo.group(image, points, metric="euclidean", continuation=False)
    >>> [c.indices.tolist() for c in euclid.curves]
    [[0, 1, 2, 5, 4, 3]]
    >>> [c.indices.tolist() for c in anigeo.group(image, points, metric="euclidean").curves]
    [[0, 1, 2], [3, 4, 5]]

    Table 1 as printed (``stop_ratio=None``) always links free ends, here
    closing one loop over both lines:

    >>> [c.closed for c in anigeo.group(image, points, metric="euclidean", stop_ratio=None).curves]
    [True]
    """
    img = image_array(image, channels=False)
    if close_points not in CLOSE_POINTS:
        raise ValueError(f"close_points must be one of {CLOSE_POINTS}, got {close_points!r}")
    merge = close_points == "merge"
    pts = grid_points(
        points,
        img.shape,
        name="points",
        min_count=2,
        min_gap=0.0 if merge else MIN_POINT_DISTANCE,
        region="image",
    )
    if isinstance(metric, Metric):
        if metric.shape != img.shape:
            raise ValueError(f"metric has shape {metric.shape}, the image {img.shape}")
        method, H = "metric", metric
    elif isinstance(metric, str) and metric in METHODS:
        method, H = metric, None
    else:
        raise ValueError(f"metric must be one of {METHODS} or an anigeo.Metric, got {metric!r}")
    for name, v in (("sigma", sigma), ("eta", eta), ("iso_floor", iso_floor)):
        if not (_is_number(v) and v > 0):
            raise ValueError(f"{name} must be a positive number, got {v!r}")
    spacing = grid_spacing(spacing)
    if not (_is_number(eps) and 0 < eps < 1):
        raise ValueError(f"eps must lie in (0, 1), got {eps!r}")
    if sigma_grad is not None and not (_is_number(sigma_grad) and sigma_grad >= 0):
        raise ValueError(f"sigma_grad must be a number >= 0 or None, got {sigma_grad!r}")
    if stop_ratio is not None and not (_is_number(stop_ratio) and stop_ratio > 0):
        raise ValueError(f"stop_ratio must be a positive number or None, got {stop_ratio!r}")
    if stop_rule not in graph.STOP_RULES:
        raise ValueError(f"stop_rule must be one of {graph.STOP_RULES}, got {stop_rule!r}")
    if continuation is None:
        continuation = stop_ratio is not None
    elif not isinstance(continuation, (bool, np.bool_)):
        raise ValueError(f"continuation must be True, False or None, got {continuation!r}")
    if iso_kind not in ("gradient", "bright", "dark"):
        raise ValueError(f"iso_kind must be 'gradient', 'bright' or 'dark', got {iso_kind!r}")
    frag = _fragment_pairs(fragments, pts.shape[0])
    if method in ("anisotropic", "isotropic"):
        reasons = sparse_curve_check(img)
        if reasons:
            warnings.warn(
                f"the image does not look like sparse curves: {'; '.join(reasons)}",
                ImageContentWarning,
                stacklevel=3,
            )

    step = on_step or (lambda name: None)
    # Nodes: points closer than the grid resolves share one seed.
    if merge:
        node, first = graph.merge_close_points(pts, MIN_POINT_DISTANCE)
    else:
        node, first = np.arange(pts.shape[0]), np.arange(pts.shape[0])
    seeds = pts[first]
    n_nodes = first.shape[0]
    capacity = 2 * np.bincount(node, minlength=n_nodes)
    frag = frag[node[frag[:, 0]] != node[frag[:, 1]]]  # a fragment inside a node is a point
    fixed = node[frag].reshape(-1, 2)

    prop, vor, design = None, None, None
    if method == "euclidean":
        if n_nodes >= 2:
            cand, clen = euclidean_delaunay_edges(seeds)
        else:
            cand, clen = np.empty((0, 2), np.int64), np.empty(0)
        clen = clen * float(spacing)
    else:
        if H is None:
            step("metric")
            H, design = _build_metric(
                img, pts, method, sigma, sigma_grad, eps, eta, iso_floor, iso_kind, adapt
            )
        step("marching")
        prop = fast_marching(H, seeds, spacing=spacing, order=1)  # as tuned (design.md)
        vor = voronoi_diagram(prop)
        cand = np.asarray(vor.edges, dtype=np.int64).reshape(-1, 2)
        clen = np.asarray(vor.edge_lengths, dtype=np.float64).reshape(-1)
    order = np.lexsort((cand[:, 1], cand[:, 0], clen))
    cand, clen = cand[order], clen[order]
    kept = greedy_selection(
        n_nodes,
        cand,
        clen,
        stop_ratio=stop_ratio,
        stop_rule=stop_rule,
        capacity=capacity,
        fixed=fixed,
        points=seeds if continuation else None,
    )

    # Node edges: the fragments first, then Table 1's; lengths and paths of each.
    cand_index = {(int(a), int(b)): k for k, (a, b) in enumerate(cand.tolist())}
    node_edges = np.concatenate([fixed, cand[kept]]).astype(np.int64).reshape(-1, 2)
    pinned = [(int(p), int(q)) for p, q in frag] + [(None, None)] * kept.size
    if np.any(capacity > 2):
        point_edges = graph.split_merged(pts, node, node_edges, pinned)
    else:
        point_edges = first[node_edges].reshape(-1, 2)
    lengths = np.empty(node_edges.shape[0])
    edge_paths: dict = {}
    failed = []
    if method != "euclidean" and paths:
        step("paths")
    for k, ((u, v), (x, y)) in enumerate(
        zip(node_edges.tolist(), point_edges.tolist(), strict=True)
    ):
        ci = cand_index.get((min(u, v), max(u, v)))
        path = None
        if ci is not None:
            lengths[k] = clen[ci]
        elif method == "euclidean":
            lengths[k] = float(np.linalg.norm(pts[x] - pts[y])) * spacing
        else:
            path, lengths[k] = _pair_geodesic(H, pts[x], pts[y], spacing)
        if path is None and (method == "euclidean" or not paths):
            path = pts[[x, y]]
        elif path is None:
            try:
                path = np.asarray(vor.edge_path(u, v), dtype=np.float64)
            except (ValueError, RuntimeError) as exc:
                # Keep the grouping (it only needs the lengths); draw this edge
                # through its double point instead, and say so.
                w = np.asarray(vor.double_points[vor.edge_index(u, v)], dtype=np.float64)
                path = np.stack([seeds[u], w, seeds[v]])
                failed.append(f"({x}, {y}): {exc}")
            # A merged node's seed is its first point: end the path at the point itself.
            path = path.copy()
            path[0], path[-1] = pts[x], pts[y]
        if x > y:
            x, y, path = y, x, path[::-1]
        edge_paths[(x, y)] = path
        point_edges[k] = (x, y)
    if failed:
        warnings.warn(
            f"geodesic path extraction failed for {len(failed)} kept edge(s), drawn as straight "
            f"segments through their double point; first: {failed[0]}",
            RuntimeWarning,
            stacklevel=3,
        )
    edges = point_edges
    length_of = {(int(a), int(b)): float(d) for (a, b), d in zip(edges, lengths, strict=True)}
    chains, isolated = chain_curves(pts.shape[0], edges)
    curves = []
    for idx, closed in chains:
        seq = np.r_[idx, idx[:1]] if closed else idx
        total = sum(
            length_of[(min(a, b), max(a, b))]
            for a, b in zip(seq[:-1].tolist(), seq[1:].tolist(), strict=True)
        )
        curves.append(Curve(idx, closed, _join_paths(idx.tolist(), closed, edge_paths), total))
    return Grouping(
        pts,
        method,
        first[cand].reshape(-1, 2),
        clen,
        edges,
        lengths,
        curves,
        isolated,
        H,
        prop,
        edge_paths,
        fragments=np.sort(frag, axis=1).reshape(-1, 2),
        nodes=node,
        design=design,
    )
