"""Perceptual grouping of sparse points along curves (paper §3, Table 1).

See docs/design.md, "Grouping".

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
    points link with good continuation.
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

from .._validate import grid_points, grid_spacing, image_array, positive_number, renamed_arguments
from ..marching.propagation import fast_marching
from ..metric import Metric
from ..voronoi import voronoi_diagram

__all__ = [
    "Curve",
    "Grouping",
    "group",
    "greedy_selection",
    "chain_curves",
    "euclidean_delaunay_edges",
    "fragment_endpoints",
]

METHODS = ("anisotropic", "isotropic", "euclidean")

#: Points closer than this (pixels) cannot be told apart on the grid: their
#: seeds would fall in the same pixel and one Voronoi cell could vanish.
MIN_POINT_DISTANCE = 0.5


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
    >>> curve = anigeo.group(image, points, metric="isotropic", stop_ratio=3).curves[1]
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
        >>> grouping = anigeo.group(image, points, metric="isotropic", stop_ratio=3)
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
        The Delaunay edges ``(i, j)``, ``i < j``, sorted by increasing length.
    candidate_lengths : ndarray float64, shape (E,)
        Their lengths ``d(x_i, x_j)``, physical units (pixels x ``spacing``;
        for the Euclidean method, Euclidean lengths x ``spacing``).
    edges : ndarray int, shape (K, 2)
        The kept edges, ``i < j``, in their order of insertion (Table 1).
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

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
    >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
    >>> grouping = anigeo.group(image, points, metric="isotropic", stop_ratio=3)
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

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    def degree(self) -> np.ndarray:
        """Degree of every point in the kept graph, shape (N,), values in {0, 1, 2}.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> image = np.zeros((30, 30))
        >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
        >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
        >>> anigeo.group(image, points, metric="isotropic", stop_ratio=3).degree().tolist()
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
        >>> sorted(anigeo.group(image, points, metric="isotropic", stop_ratio=3).edge_set())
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
        >>> anigeo.group(image, points, metric="isotropic", stop_ratio=3).labels().tolist()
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
        >>> d = anigeo.group(image, points, metric="isotropic", stop_ratio=3).to_dict()
        >>> sorted(d), len(d["curves"]), d["curves"][0]["closed"]
        (['curves', 'edges', 'isolated', 'lengths', 'method', 'points'], 2, False)
        >>> len(json.dumps(d)) > 0
        True
        """
        return {
            "method": self.method,
            "points": self.points.tolist(),
            "edges": self.edges.tolist(),
            "lengths": [float(v) for v in self.lengths],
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


# --------------------------------------------------------------------------- Table 1
def greedy_selection(n_points: int, edges, lengths) -> np.ndarray:
    """The greedy edge selection of Table 1.

    Edges are visited by increasing length (ties: lower ``i``, then lower
    ``j``); an edge is kept when both its ends have degree < 2, and their
    degrees then grow by one. Nothing else is checked, exactly as in the paper.

    Parameters
    ----------
    n_points : int
    edges : array_like int, shape (E, 2)
        Candidate edges (point index pairs).
    lengths : array_like float, shape (E,)
        Their lengths ``d(x_i, x_j)``.

    Returns
    -------
    ndarray int, shape (K,)
        Indices into ``edges`` of the kept edges, in their order of insertion.
    """
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    d = np.asarray(lengths, dtype=np.float64).reshape(-1)
    if d.shape[0] != e.shape[0]:
        raise ValueError(f"lengths has {d.shape[0]} entries for {e.shape[0]} edges")
    if e.size and (e.min() < 0 or e.max() >= n_points):
        raise ValueError(f"edges must index points in [0, {n_points - 1}]")
    lo, hi = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    order = np.lexsort((hi, lo, d))
    deg = np.zeros(n_points, dtype=np.int64)
    kept = []
    for k in order:
        a, b = e[k]
        if a == b or not np.isfinite(d[k]):
            continue
        if deg[a] < 2 and deg[b] < 2:
            kept.append(k)
            deg[a] += 1
            deg[b] += 1
    return np.asarray(kept, dtype=np.int64)


def chain_curves(n_points: int, edges) -> tuple[list[tuple[np.ndarray, bool]], np.ndarray]:
    """Split a graph of maximal degree 2 into ordered chains and cycles.

    Parameters
    ----------
    n_points : int
    edges : array_like int, shape (K, 2)

    Returns
    -------
    curves : list of (ndarray int, bool)
        Point indices in order and whether the curve is closed. Open chains
        start at their lower-index end; cycles start at their lowest index and
        go toward its lower-index neighbour (a canonical order).
    isolated : ndarray int
        Points of degree 0.
    """
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    nbr: list[list[int]] = [[] for _ in range(n_points)]
    for a, b in e:
        nbr[a].append(int(b))
        nbr[b].append(int(a))
    if any(len(v) > 2 for v in nbr):
        bad = next(k for k, v in enumerate(nbr) if len(v) > 2)
        raise ValueError(f"point {bad} has degree {len(nbr[bad])} > 2")
    seen = np.zeros(n_points, dtype=bool)
    curves: list[tuple[np.ndarray, bool]] = []

    def walk(start, first):
        seq = [start, first]
        seen[start] = seen[first] = True
        prev, cur = start, first
        while True:
            nxt = [v for v in nbr[cur] if v != prev]
            if not nxt or nxt[0] == start:
                return seq, bool(nxt)
            prev, cur = cur, nxt[0]
            seen[cur] = True
            seq.append(cur)

    for s in range(n_points):
        if not seen[s] and len(nbr[s]) == 1:
            seq, _ = walk(s, nbr[s][0])
            curves.append((np.asarray(seq, dtype=np.int64), False))
    for s in range(n_points):
        if not seen[s] and len(nbr[s]) == 2:
            seq, closed = walk(s, min(nbr[s]))
            curves.append((np.asarray(seq, dtype=np.int64), closed))
    isolated = np.flatnonzero([len(v) == 0 for v in nbr]).astype(np.int64)
    return curves, isolated


# --------------------------------------------------------------------------- inputs
def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and bool(np.isfinite(v))


# --------------------------------------------------------------------------- Delaunay
def euclidean_delaunay_edges(points) -> tuple[np.ndarray, np.ndarray]:
    """Edges of the Euclidean Delaunay triangulation and their lengths.

    Parameters
    ----------
    points : ndarray float, shape (N, 2), N ≥ 2

    Returns
    -------
    edges : ndarray int, shape (E, 2)
        Pairs ``i < j``, sorted lexicographically.
    lengths : ndarray float64, shape (E,)
        Euclidean lengths, pixels.

    Notes
    -----
    Collinear (or two) points have no triangulation: their Delaunay graph is
    then the path through the points sorted along the line.
    """
    from scipy.spatial import Delaunay, QhullError

    pts = np.asarray(points, dtype=np.float64)
    edges = None
    if pts.shape[0] >= 3:
        try:
            tri = Delaunay(pts)
            s = tri.simplices
            e = np.concatenate([s[:, [0, 1]], s[:, [1, 2]], s[:, [2, 0]]])
            edges = np.unique(np.sort(e, axis=1), axis=0)
        except QhullError:
            edges = None
    if edges is None:  # degenerate: collinear points
        c = pts - pts.mean(axis=0)
        direction = np.linalg.svd(c, full_matrices=False)[2][0]
        order = np.argsort(c @ direction, kind="stable")
        edges = np.sort(np.stack([order[:-1], order[1:]], axis=1), axis=1)
        edges = edges[np.lexsort((edges[:, 1], edges[:, 0]))]
    lengths = np.linalg.norm(pts[edges[:, 0]] - pts[edges[:, 1]], axis=1)
    return edges.astype(np.int64), lengths


def _build_metric(img, method, sigma, sigma_grad, eps, eta, iso_floor, iso_kind) -> Metric:
    from .. import metric as design

    kw = {"sigma": sigma}
    if sigma_grad is not None:
        kw["sigma_grad"] = sigma_grad
    if method == "anisotropic":
        return design.grouping_metric(img, eps=eps, eta=eta, **kw)
    return design.isotropic_image_metric(img, floor=iso_floor, kind=iso_kind, **kw)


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
    sigma: float = 1.5,
    sigma_grad: float | None = 1.5,
    eps: float = 0.05,
    eta: float = 0.005,
    iso_floor: float = 0.05,
    iso_kind: str = "gradient",
    spacing: float = 1.0,
    stop_ratio: float | None = None,
    paths: bool = True,
    on_step=None,
) -> Grouping:
    """Group points into non-intersecting open or closed curves (paper Table 1).

    Parameters
    ----------
    image : array_like, shape (n0, n1)
        Gray image of the (noisy, broken) curves; only used to build the
        metric (its polarity does not matter to the anisotropic metric).
    points : array_like, shape (N, 2)
        Points ``(i, j)`` in pixels, N ≥ 2, inside the image, pairwise at
        least 0.5 px apart.
    metric : {"anisotropic", "isotropic", "euclidean"} or Metric
        See the module docstring. A :class:`Metric` must have the image's shape.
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
        Floor of the isotropic baseline's cost ``W`` (``metric="isotropic"``;
        ``floor`` of :func:`anigeo.isotropic_image_metric`). Formerly
        ``epsilon``, which still works this release, with a warning.
    iso_kind : {"gradient", "bright", "dark"}
        Cost of the isotropic baseline (see
        :func:`anigeo.isotropic_image_metric`): low on strong pooled
        gradients (polarity free), or on bright / dark pixels.
    spacing : float
        Physical pixel size; geodesic lengths are in these units.
    stop_ratio : float, optional
        Not in the paper (None, the default, is Table 1 exactly): also stop
        the greedy insertion at edges longer than ``stop_ratio`` times the
        median length of the edges Table 1 keeps. Table 1 never stops, so the
        free ends of open curves always end up linked to some other free end;
        a ratio of about 3 leaves such far-apart ends open.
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
        For a bad image, points (outside the image, duplicates, fewer than
        two), metric name or shape, or parameters.

    Examples
    --------
    Points on two parallel lines closer to each other than the points on
    one line: the anisotropic metric follows the lines, the Euclidean
    triangulation links across them.

    >>> import numpy as np
    >>> import anigeo
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0  # two lines, 13 px apart
    >>> points = [[8, 4], [8, 12], [8, 20], [21, 8], [21, 16], [21, 24]]
    >>> aniso = anigeo.group(image, points, stop_ratio=3)
    >>> [c.indices.tolist() for c in aniso.curves], [c.closed for c in aniso.curves]
    ([[0, 1, 2], [3, 4, 5]], [False, False])
    >>> euclid = anigeo.group(image, points, metric="euclidean", stop_ratio=3)
    >>> [c.indices.tolist() for c in euclid.curves]
    [[0, 1, 2, 5, 4, 3]]

    Table 1 as printed (no ``stop_ratio``) always links free ends, here
    closing one loop over both lines:

    >>> [c.closed for c in anigeo.group(image, points, metric="euclidean").curves]
    [True]
    """
    img = image_array(image, channels=False)
    pts = grid_points(
        points, img.shape, name="points", min_count=2, min_gap=MIN_POINT_DISTANCE, region="image"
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

    step = on_step or (lambda name: None)
    prop = None
    edge_paths: dict = {}
    if method == "euclidean":
        cand, clen = euclidean_delaunay_edges(pts)
        clen = clen * float(spacing)
    else:
        if H is None:
            step("metric")
            H = _build_metric(img, method, sigma, sigma_grad, eps, eta, iso_floor, iso_kind)
        step("marching")
        prop = fast_marching(H, pts, spacing=spacing, order=1)  # as tuned (design.md)
        vor = voronoi_diagram(prop)
        cand = np.asarray(vor.edges, dtype=np.int64).reshape(-1, 2)
        clen = np.asarray(vor.edge_lengths, dtype=np.float64).reshape(-1)
    order = np.lexsort((cand[:, 1], cand[:, 0], clen))
    cand, clen = cand[order], clen[order]
    kept = greedy_selection(pts.shape[0], cand, clen)
    if stop_ratio is not None and kept.size:
        # Edges come out by increasing length, so cutting the long tail of the
        # kept edges is the same as stopping the greedy loop at that length.
        limit = float(stop_ratio) * float(np.median(clen[kept]))
        kept = kept[clen[kept] <= limit]
    edges, lengths = cand[kept], clen[kept]

    failed = []
    if method != "euclidean" and paths:
        step("paths")
    for a, b in edges:
        a, b = int(a), int(b)
        if method == "euclidean" or not paths:
            edge_paths[(a, b)] = pts[[a, b]]
            continue
        try:
            edge_paths[(a, b)] = np.asarray(vor.edge_path(a, b), dtype=np.float64)
        except (ValueError, RuntimeError) as exc:
            # Keep the grouping (it only needs the lengths); draw this edge
            # through its double point instead, and say so.
            w = np.asarray(vor.double_points[vor.edge_index(a, b)], dtype=np.float64)
            edge_paths[(a, b)] = np.stack([pts[a], w, pts[b]])
            failed.append(f"({a}, {b}): {exc}")
    if failed:
        warnings.warn(
            f"geodesic path extraction failed for {len(failed)} kept edge(s), drawn as straight "
            f"segments through their double point; first: {failed[0]}",
            RuntimeWarning,
            stacklevel=2,
        )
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
    return Grouping(pts, method, cand, clen, edges, lengths, curves, isolated, H, prop, edge_paths)


# --------------------------------------------------------------------------- endpoints
def fragment_endpoints(
    image,
    *,
    source: str = "image",
    sigma: float = 1.0,
    threshold: float | None = None,
    invert: bool = False,
    min_size: int = 6,
    tensor_sigma: float = 2.0,
    eps: float = 0.05,
) -> np.ndarray:
    """End points of the salient fragments of an image (points for :func:`group`).

    The image is turned into a binary map of fragments, which is thinned to
    one-pixel skeletons (``skimage.morphology.skeletonize``); a skeleton
    pixel with exactly one 8-neighbour on the skeleton is an end point, and a
    skeleton reduced to a single pixel gives one point.

    Parameters
    ----------
    image : array_like, shape (n0, n1)
        Gray image.
    source : {"image", "confidence"}
        ``"image"``: threshold the gray levels after a Gaussian smoothing of
        width ``sigma`` (bright fragments; see ``invert``). ``"confidence"``:
        threshold the edge energy ``trace T`` of the structure tensor inside
        the confidence region ``{α(T) > 1 - eps}`` (polarity free; dashes
        appear as their two flanks merged by ``tensor_sigma``).
    sigma : float
        Smoothing before thresholding, pixels (``source="image"``); 0 for none.
    threshold : float, optional
        Threshold on the (smoothed) map. Default: Otsu's threshold of the map.
        For ``source="confidence"``, a fraction of the largest edge energy.
    invert : bool
        Fragments are dark on a bright background (``source="image"``).
    min_size : int
        Connected components of the binary map smaller than this many pixels
        are dropped as noise.
    tensor_sigma, eps : float
        Structure tensor pooling width (pixels, > 0) and confidence threshold
        (in (0, 1)) (``source="confidence"``).

    Returns
    -------
    ndarray float64, shape (k, 2)
        End points ``(i, j)`` in pixels, sorted by row then column. Closed
        fragments (skeletons without an end) contribute no point.

    Raises
    ------
    TypeError, ValueError
        For a bad image or parameter (negative ``sigma``, non-finite
        ``threshold``, ...); the message names the argument.

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0
    >>> anigeo.fragment_endpoints(image, sigma=0).tolist()
    [[8.0, 3.0], [8.0, 26.0], [21.0, 3.0], [21.0, 26.0]]
    """
    import skimage.filters
    import skimage.morphology
    from scipy import ndimage

    img = image_array(image, channels=False)
    if source not in ("image", "confidence"):
        raise ValueError(f"source must be 'image' or 'confidence', got {source!r}")
    sigma = positive_number(sigma, "sigma", allow_zero=True)
    tensor_sigma = positive_number(tensor_sigma, "tensor_sigma")
    eps = positive_number(eps, "eps")
    if not eps < 1:
        raise ValueError(f"eps must lie in (0, 1), got {eps!r}")
    if threshold is not None:
        try:
            threshold = float(threshold)
        except (TypeError, ValueError):
            raise TypeError(f"threshold must be a number or None, got {threshold!r}") from None
        if not np.isfinite(threshold):
            raise ValueError(f"threshold must be finite, got {threshold!r}")
    if isinstance(min_size, bool) or not isinstance(min_size, (int, np.integer)) or min_size < 0:
        raise ValueError(f"min_size must be a number of pixels >= 0, got {min_size!r}")
    if source == "image":
        f = 1.0 - img if invert else img
        if sigma > 0:
            f = ndimage.gaussian_filter(f, sigma)
        thr = skimage.filters.threshold_otsu(f) if threshold is None else threshold
        mask = f > thr
    else:  # "confidence"
        from .. import metric as design

        T = design.structure_tensor(img, sigma=tensor_sigma, sigma_grad=max(sigma, 0.5))
        region = np.asarray(design.confidence_region(T, eps=eps), dtype=bool)
        energy = T.h00 + T.h11
        if threshold is None:
            thr = skimage.filters.threshold_otsu(energy)
        else:
            thr = threshold * float(energy.max())
        mask = region & (energy > thr)
    if min_size > 1:
        # By hand rather than remove_small_objects, whose keyword changed in skimage 0.26.
        lab, _ = ndimage.label(mask, structure=np.ones((3, 3)))
        sizes = np.bincount(lab.ravel())
        keep = sizes >= int(min_size)
        keep[0] = False
        mask = keep[lab]
    skel = skimage.morphology.skeletonize(mask)
    nb = ndimage.convolve(skel.astype(np.int32), np.ones((3, 3), np.int32), mode="constant") - 1
    ends = skel & (nb <= 1)
    ij = np.argwhere(ends).astype(np.float64)
    return ij[np.lexsort((ij[:, 1], ij[:, 0]))] if ij.size else np.empty((0, 2))
