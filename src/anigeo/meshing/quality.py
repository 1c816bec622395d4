"""Mesh quality in a metric: lengths, angles and Q per triangle (docs/design.md, Meshing).

:func:`mesh_quality` is the public summary; the per-triangle measures and the
straight-edge ratio :func:`straight_rho` are what the refinement and the
optimiser test their triangles with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import triangle_arrays
from ..metric import Metric
from ._record import DictAccess
from .result import Mesh

__all__ = ["MeshQuality", "mesh_quality", "straight_rho"]


def _metric_sampler(metric, spacing: float):
    """Return ``f(points (n, 2) physical) -> (h00, h01, h11)`` arrays of shape (n,)."""
    if isinstance(metric, Metric):
        n0, n1 = metric.shape

        def f(p):
            i = np.clip(np.rint(p[:, 0] / spacing), 0, n0 - 1).astype(np.int64)
            j = np.clip(np.rint(p[:, 1] / spacing), 0, n1 - 1).astype(np.int64)
            return metric.h00[i, j], metric.h01[i, j], metric.h11[i, j]

        return f
    if callable(metric):

        def g(p):
            H = np.asarray(metric(p), dtype=np.float64)
            if H.shape != (len(p), 2, 2):
                raise ValueError(f"metric(points) must return shape (n, 2, 2), got {H.shape}")
            return H[:, 0, 0], 0.5 * (H[:, 0, 1] + H[:, 1, 0]), H[:, 1, 1]

        return g
    try:
        H = np.asarray(metric, dtype=np.float64)
    except (TypeError, ValueError):
        H = None
    if H is None or H.shape != (2, 2):
        raise TypeError("metric must be a Metric, a callable points -> (n, 2, 2), or a 2x2 array")

    def c(p):
        n = len(p)
        return np.full(n, H[0, 0]), np.full(n, 0.5 * (H[0, 1] + H[1, 0])), np.full(n, H[1, 1])

    return c


def _ip(h, u, v):
    h00, h01, h11 = h
    return (
        h00 * u[:, 0] * v[:, 0]
        + h01 * (u[:, 0] * v[:, 1] + u[:, 1] * v[:, 0])
        + (h11 * u[:, 1] * v[:, 1])
    )


def _tri_lengths(P: np.ndarray, T: np.ndarray, sampler):
    """Squared metric edge lengths (M, 3), the centroid metric ``(h00, h01, h11)`` and corners."""
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    h = sampler((a + b + c) / 3.0)
    sq = np.stack([_ip(h, x, x) for x in (b - a, c - b, a - c)], axis=1)
    return sq, h, (a, b, c)


def _tri_measures(P: np.ndarray, T: np.ndarray, sampler):
    """Metric edge lengths (M, 3), angles (M, 3) in degrees and Q (M,) per triangle."""
    sq, h, (a, b, c) = _tri_lengths(P, T, sampler)
    h00, h01, h11 = h
    lens = np.sqrt(np.maximum(sq, 0))
    ang = []
    for u, v in ((b - a, c - a), (c - b, a - b), (a - c, b - c)):
        cosv = _ip(h, u, v) / np.maximum(np.sqrt(_ip(h, u, u) * _ip(h, v, v)), 1e-300)
        ang.append(np.degrees(np.arccos(np.clip(cosv, -1, 1))))
    ang = np.stack(ang, axis=1)
    area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    det = np.maximum(h00 * h11 - h01 * h01, 0)
    q = 4 * math.sqrt(3) * np.sqrt(det) * area / np.maximum(sq.sum(axis=1), 1e-300)
    return lens, ang, q


def straight_rho(P: np.ndarray, T: np.ndarray, sampler) -> np.ndarray:
    """Straight-edge circumradius-to-shortest-edge ratio of triangles in the centroid metric.

    With ``M`` the metric at the centroid (as in :func:`mesh_quality`), the
    triangle's circumradius ``R = l0 l1 l2 / (4 sqrt(det M) area)`` and its
    shortest metric edge ``l_min`` give ``R / l_min = 1 / (2 sin θ_min)``,
    ``θ_min`` its smallest metric angle; so ``straight_rho <= ρ*`` is the angle
    bound ``θ_min >= arcsin(1 / (2ρ*))``.

    Parameters
    ----------
    P : ndarray, shape (N, 2)
        Points (any consistent unit: the ratio is scale-free).
    T : ndarray int, shape (M, 3)
    sampler : callable
        ``points (n, 2) -> (h00, h01, h11)``, as from ``_metric_sampler``.

    Returns
    -------
    ndarray float64, shape (M,)
        ``inf`` for degenerate triangles.
    """
    if len(T) == 0:
        return np.zeros(0)
    sq, (h00, h01, h11), (a, b, c) = _tri_lengths(P, T, sampler)
    lens = np.sqrt(np.maximum(sq, 0))
    area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    area_m = np.sqrt(np.maximum(h00 * h11 - h01 * h01, 0)) * area
    lmin = lens.min(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = lens.prod(axis=1) / (4.0 * area_m) / lmin
    return np.where(np.isfinite(r) & (area_m > 0) & (lmin > 0), r, np.inf)


def _metric_circumcenter(tri: np.ndarray, h00: float, h01: float, h11: float) -> np.ndarray:
    """Circumcentre of the triangle ``tri`` (3, 2) in the constant metric ``(h00, h01, h11)``."""
    a = tri[0]
    u, v = tri[1] - a, tri[2] - a
    M = np.array([[h00, h01], [h01, h11]])
    # x = a + w with (w - u)ᵀ M (w - u) = wᵀ M w = (w - v)ᵀ M (w - v): 2 uᵀ M w = uᵀ M u, same for v
    A = 2.0 * np.array([u @ M, v @ M])
    rhs = np.array([u @ M @ u, v @ M @ v])
    try:
        return a + np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        return tri.mean(axis=0)


@dataclass(frozen=True)
class MeshQuality(DictAccess):
    """Summary of a mesh's quality in a metric, from :func:`mesh_quality`.

    Lengths and angles are measured in each triangle's centroid metric
    (docs/design.md, Meshing). Dict-style access ``q["q_mean"]`` still works
    in this release, with a :class:`DeprecationWarning`.

    Attributes
    ----------
    n_points, n_triangles : int
    edge_in_range : float
        Share of the metric edge lengths in ``[1/√2, √2]`` (each triangle's
        three edges, so an interior edge counts twice).
    edge_mean, edge_std : float
        Mean and standard deviation of those lengths.
    angle_min, angle_p5, angle_mean : float
        Smallest, 5th percentile and mean of the per-triangle smallest metric
        angle, degrees.
    q_min, q_mean : float
        Smallest and mean ``Q = 4√3 sqrt(det M) area / Σ l²`` (1 for a
        metric-equilateral triangle).

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo.meshing import mesh_quality
    >>> P = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 3**0.5 / 2]])
    >>> q = mesh_quality((P, np.array([[0, 1, 2]])), np.eye(2))
    >>> round(q.q_mean, 6), round(q.angle_min, 6)
    (1.0, 60.0)
    >>> sorted(q.to_dict())[:3]
    ['angle_mean', 'angle_min', 'angle_p5']
    """

    n_points: int
    n_triangles: int
    edge_in_range: float
    edge_mean: float
    edge_std: float
    angle_min: float
    angle_p5: float
    angle_mean: float
    q_min: float
    q_mean: float


def mesh_quality(mesh, metric) -> MeshQuality:
    """Quality of a mesh measured in a metric (docs/design.md, Meshing).

    For each triangle, ``M`` is the metric at its centroid; edge lengths are
    ``sqrt(eᵀ M e)`` (each triangle's three edges, so an interior edge counts
    twice), angles ``arccos(uᵀ M v / (|u|_M |v|_M))``, and
    ``Q = 4√3 sqrt(det M) area / Σ l²`` (1 for a metric-equilateral triangle).

    Parameters
    ----------
    mesh : Mesh, or (points (N, 2), triangles (M, 3)) in physical coordinates
    metric : Metric (sampled at the nearest pixel, using ``mesh.spacing``),
        callable ``points (n, 2) -> (n, 2, 2)``, or a constant 2x2 array.

    Raises
    ------
    TypeError, ValueError
        A metric of another grid shape than the mesh's, mesh points off the
        metric's grid, malformed points or triangles.

    Returns
    -------
    MeshQuality
        Counts, edge lengths, angles (degrees) and Q; ``to_dict()`` for JSON.

    Examples
    --------
    A unit mesh of a 40 x 40 square for the metric ``I / 25`` (unit edges
    about 5 pixels long):

    >>> import numpy as np
    >>> import anigeo
    >>> metric = anigeo.Metric.constant(np.eye(2) / 25, (40, 40))
    >>> m = anigeo.mesh(metric, np.ones((40, 40), bool), size="unit")
    >>> q = anigeo.mesh_quality(m, metric)
    >>> q.n_triangles == m.n_triangles, q.q_mean > 0.9, 0.8 < q.edge_mean < 1.2
    (True, True, True)
    """
    if isinstance(mesh, Mesh):
        P, T, h = mesh.points, mesh.triangles, mesh.spacing
        grid = None if mesh.shape is None else tuple(mesh.shape)
        if isinstance(metric, Metric) and grid is not None and metric.shape != grid:
            raise ValueError(f"metric has shape {metric.shape}, the mesh's grid {grid}")
    elif isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        P, T, h = *mesh, 1.0
    else:
        raise TypeError(f"mesh must be a Mesh or (points, triangles), got {type(mesh).__name__}")
    P, T = triangle_arrays(P, T)
    if isinstance(metric, Metric):
        # Sampling clips to the grid: points beyond it would silently take the border's metric.
        n = np.array(metric.shape) - 0.5
        if ((P / h < -0.5) | (P / h > n)).any():
            raise ValueError(f"mesh points lie outside the metric's grid {metric.shape}")
    lens, ang, q = _tri_measures(P, T, _metric_sampler(metric, h))
    l = lens.ravel()
    amin = ang.min(axis=1)
    return MeshQuality(
        n_points=int(len(P)),
        n_triangles=int(len(T)),
        edge_in_range=float(np.mean((l >= 1 / math.sqrt(2)) & (l <= math.sqrt(2)))),
        edge_mean=float(l.mean()),
        edge_std=float(l.std()),
        angle_min=float(amin.min()),
        angle_p5=float(np.percentile(amin, 5)),
        angle_mean=float(amin.mean()),
        q_min=float(q.min()),
        q_mean=float(q.mean()),
    )
