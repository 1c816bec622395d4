"""Constrained Delaunay triangulation of mesh seeds in the local metric (mesh repair).

Used by :func:`anigeo.mesh` when the raw geodesic Delaunay complex of the final
seeds is not a valid triangulation (the grid Voronoi diagram misses a vertex
where cells are only a few pixels wide, or overlapping triangles remain). The
repair keeps every seed and every boundary edge and only changes the
connectivity:

1. Delaunay triangulation (qhull) of the seeds mapped by ``√M̄`` (``M̄`` the
   mean metric at the seeds), with four far points so that no seed is on the
   convex hull;
2. recovery of each boundary edge by edge flips (Sloan's algorithm);
3. removal of the triangles outside the boundary polygon;
4. Lawson flips in the local metric: an interior edge is flipped when the
   opposite vertex lies inside the circumcircle measured in the mean tensor of
   the quadrilateral's four vertices. For a constant metric this ends in the
   metric Delaunay triangulation; for a varying one the number of flips is
   capped (the triangulation stays valid at every step).

qhull, the removal of the outside triangles and the error messages are here;
steps 2 and 4 are the numba kernels of :mod:`._cdt_kernels`, which reproduce
the first, pure-Python version (``tests/naive.py``) triangle for triangle,
including the order in which crossing edges and Lawson candidates are visited
(docs/design.md, Meshing, step 7). Every loop is bounded; failures raise
:class:`~.check.MeshError` naming the cause.
"""

from __future__ import annotations

import numpy as np

from ._cdt_kernels import FLIP_LIMIT, OK, SEED_ON_EDGE, lawson_flips, recover_segments
from .check import MeshError, _tri_area2


def metric_cdt(P, loops, H, inside_fn, *, max_flip_factor: int = 30):
    """Constrained Delaunay triangulation of ``P`` in the local metric.

    Parameters
    ----------
    P : ndarray, shape (N, 2)
        Points (physical ``(i, j)`` coordinates); each must be a boundary seed
        or lie strictly inside the boundary polygon.
    loops : list of int arrays
        Boundary loops, domain on the left; their consecutive pairs are kept as edges.
    H : ndarray, shape (N, 3)
        Metric ``(h00, h01, h11)`` at each point.
    inside_fn : callable
        ``points (m, 2) -> bool (m,)``, inside the boundary polygon.
    max_flip_factor : int
        Lawson flips are capped at this many times the number of edges.

    Returns
    -------
    T : ndarray int64, shape (M, 3)
        Counter-clockwise triangles.
    info : dict
        ``segment_flips``, ``lawson_flips``, ``flip_cap_reached``.

    Raises
    ------
    MeshError
        Naming the cause (a boundary edge not recovered, coinciding seeds...).
    """
    P = np.ascontiguousarray(P, dtype=np.float64)
    n = len(P)
    XA, S = mapped_delaunay(P, H)
    seg_a, seg_b = [], []
    for lp in loops:
        lp = [int(v) for v in lp]
        seg_a += lp
        seg_b += lp[1:] + lp[:1]
    seg_a = np.array(seg_a, dtype=np.int64)
    seg_b = np.array(seg_b, dtype=np.int64)
    seg_flips, code, k = recover_segments(XA, S, seg_a, seg_b, _flip_eps(XA))
    if code != OK:
        e = (int(seg_a[k]), int(seg_b[k]))
        if code == FLIP_LIMIT:
            raise MeshError(f"mesh repair could not recover boundary edge {e} by flips")
        if code == SEED_ON_EDGE:
            raise MeshError(f"mesh repair could not recover boundary edge {e}: a seed lies on it")
        raise MeshError(f"mesh repair: an edge crossing boundary edge {e} bounds one triangle")
    # Keep the triangles inside the polygon (exact once every boundary edge is an edge).
    T = S[(S < n).all(axis=1)]
    cen = P[T].mean(axis=1)
    T = np.ascontiguousarray(T[inside_fn(cen)])
    # Lawson flips in the local metric, on the physical coordinates.
    Hf = np.ascontiguousarray(H, dtype=np.float64)
    flips, capped = lawson_flips(P, T, Hf, seg_a, seg_b, _flip_eps(P), int(max_flip_factor))
    return T, {
        "segment_flips": int(seg_flips),
        "lawson_flips": int(flips),
        "flip_cap_reached": bool(capped),
    }


def mapped_delaunay(P: np.ndarray, H: np.ndarray):
    """Step 1: qhull's Delaunay triangulation of ``P`` mapped by ``√M̄`` plus four far points.

    Parameters
    ----------
    P : ndarray float64, shape (N, 2)
        Points (physical ``(i, j)`` coordinates).
    H : ndarray, shape (N, 3)
        Metric ``(h00, h01, h11)`` at each point; ``M̄`` is their mean.

    Returns
    -------
    XA : ndarray float64, shape (N + 4, 2)
        The mapped points (``|x L|² = x M̄ xᵀ``, metric units) and the corners
        of a box four spans wide around them.
    S : ndarray int64, shape (M, 3)
        Counter-clockwise triangles of ``XA``, in qhull's order.
    """
    from scipy.spatial import Delaunay

    Hm = H.mean(axis=0)
    M0 = np.array([[Hm[0], Hm[1]], [Hm[1], Hm[2]]])
    try:
        L = np.linalg.cholesky(M0)
    except np.linalg.LinAlgError:
        L = np.eye(2)
    X = P @ L  # |x L|^2 = x M0 x^T
    lo, hi = X.min(axis=0), X.max(axis=0)
    span = float(max(hi - lo))
    if not span > 0:
        raise MeshError("mesh repair needs points that span an area")
    c = (lo + hi) / 2
    r = 4.0 * span
    box = c + r * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    XA = np.vstack([X, box])
    try:
        dt = Delaunay(XA)
    except Exception as exc:  # qhull errors carry long messages
        raise MeshError(
            f"mesh repair: Delaunay triangulation failed ({type(exc).__name__})"
        ) from None
    S = np.asarray(dt.simplices, dtype=np.int64)
    if len(np.unique(S)) != len(XA):
        raise MeshError("mesh repair: some seeds coincide (qhull dropped them)")
    S = np.where((_tri_area2(XA, S) < 0)[:, None], S[:, [0, 2, 1]], S)
    return XA, S


def _flip_eps(X: np.ndarray) -> float:
    """Orientation threshold of a flip's convexity test, relative to the points' span."""
    span = max(float(np.ptp(X[:, 0])), float(np.ptp(X[:, 1])), 1e-300)
    return 1e-12 * span * span
