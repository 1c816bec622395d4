"""Assembly of the output triangles: the raw geodesic Delaunay complex, or its repair.

The output uses straight edges and must be a valid triangulation of the
polygon of boundary seeds (:func:`~.check.check_triangulation`). When the raw
geodesic Delaunay complex is not (the grid Voronoi can miss a vertex where
cells are only a few pixels wide), the seeds are triangulated instead by a
constrained Delaunay triangulation in the local metric (:mod:`._cdt`); the
stats say so (``repair``) and count the triangles that differ from the raw
complex (``repaired_triangles``). See docs/design.md, Meshing.
"""

from __future__ import annotations

import numpy as np

from ._assemble_kernels import chord_distances
from ._cdt import metric_cdt
from .check import MeshError, _tri_area2, check_triangulation


def _raw_triangles(P: np.ndarray, vor) -> np.ndarray:
    """Geodesic Delaunay triangles, deduplicated and oriented by the exact points."""
    T = np.asarray(vor.triangles, dtype=np.int64).reshape(-1, 3)
    if len(T) == 0:
        return T
    T = T[(T[:, 0] != T[:, 1]) & (T[:, 1] != T[:, 2]) & (T[:, 0] != T[:, 2])]
    S = np.sort(T, axis=1)
    # The diagram's rows come one per sorted triple, in increasing order: then
    # there is nothing to drop, and no row-wise unique (a sort of M rows) to pay.
    if not _strictly_increasing(S):
        _, first = np.unique(S, axis=0, return_index=True)
        T = T[np.sort(first)]
    a2 = _tri_area2(P, T)
    T = np.where((a2 < 0)[:, None], T[:, [0, 2, 1]], T)
    return T[np.abs(a2) > 1e-12]


def _strictly_increasing(S: np.ndarray) -> bool:
    """Whether the rows of ``S`` (M, 3) increase strictly in lexicographic order."""
    a, b = S[:-1], S[1:]
    gt = (b[:, 0] > a[:, 0]) | (
        (b[:, 0] == a[:, 0]) & ((b[:, 1] > a[:, 1]) | ((b[:, 1] == a[:, 1]) & (b[:, 2] > a[:, 2])))
    )
    return bool(gt.all())


def _in_loops(points: np.ndarray, P: np.ndarray, loops) -> np.ndarray:
    from matplotlib.path import Path as MplPath

    inside = np.zeros(len(points), dtype=bool)
    for lp in loops:
        inside ^= MplPath(P[lp], closed=False).contains_points(points)
    return inside


def assemble(P: np.ndarray, vor, loops, sampler):
    """Final triangles: the raw geodesic Delaunay complex if valid, else the metric CDT.

    Returns ``(points, triangles, loops, info)``; the repair drops interior
    seeds that lie outside the polygon of boundary seeds (between a boundary
    chord and the curve), which no triangulation of that polygon can use.
    ``info`` holds the :class:`~.options.MeshStats` fields of the assembly.
    """
    T = _raw_triangles(P, vor)
    info = {"raw_triangles": int(len(T)), "repair": None, "repaired_triangles": 0}
    info["dropped_points"] = 0
    try:
        check_triangulation(P, T, loops)
        info["raw_valid"] = True
        return P, T, loops, info
    except MeshError as exc:
        info["raw_valid"] = False
        info["raw_error"] = str(exc)

    n = len(P)
    on_b = np.zeros(n, dtype=bool)
    for lp in loops:
        on_b[np.asarray(lp)] = True
    keep = on_b | (_in_loops(P, P, loops) & (_chord_distance(P, loops) > 1e-9 * _span(P)))
    if not keep.all():
        new = np.cumsum(keep) - 1
        P = P[keep]
        loops = [new[np.asarray(lp)] for lp in loops]
        info["dropped_points"] = int(n - keep.sum())
        T = T[keep[T].all(axis=1)]
        T = new[T] if len(T) else T
    h00, h01, h11 = sampler(P)
    H = np.stack([h00, h01, h11], axis=1)
    T2, flips = metric_cdt(P, loops, H, lambda q: _in_loops(q, P, loops))
    check_triangulation(P, T2, loops)
    kept = int(np.isin(_triple_keys(T2, len(P)), _triple_keys(T, len(P))).sum())
    info["repair"] = "metric_cdt"
    info["repaired_triangles"] = int(len(T2) - kept)
    info.update(flips)
    return P, T2, loops, info


def _triple_keys(T: np.ndarray, n: int) -> np.ndarray:
    """One key per triangle of ``T`` (M, 3) on ``n`` points, equal exactly for the same vertex set.

    The sorted triple in base ``n`` (one int64 while ``n³`` fits), else its
    row's bytes: a set test by :func:`numpy.isin` instead of Python tuples
    (about 0.25 s per 30,000 triangles).
    """
    S = np.sort(np.asarray(T, dtype=np.int64).reshape(-1, 3), axis=1)
    if n < 2_000_000:
        return (S[:, 0] * n + S[:, 1]) * n + S[:, 2]
    return np.ascontiguousarray(S).view(np.dtype((np.void, 24))).ravel()


def _span(P: np.ndarray) -> float:
    return max(float(np.ptp(P, axis=0).max()), 1e-300)


def _chord_distance(P: np.ndarray, loops) -> np.ndarray:
    """Euclidean distance from each point to the nearest boundary chord, shape (N,).

    A seed's distance to its own chords is 0: the chords it ends are ignored.
    """
    seg = np.concatenate([np.stack([lp, np.roll(lp, -1)], axis=1) for lp in loops])
    seg = seg.astype(np.int64)
    return chord_distances(np.ascontiguousarray(P, dtype=np.float64), seg[:, 0], seg[:, 1])


def curved_edges(mesh_, vor, h: float) -> dict:
    """``{(a, b): polyline (k, 2)}``: each mesh edge's geodesic in ``vor``, physical units.

    An edge the diagram has no path for keeps its straight segment.
    """
    out = {}
    if not hasattr(vor, "edge_path"):
        return out
    for a, b in mesh_.edges().tolist():
        try:
            poly = np.asarray(vor.edge_path(a, b), dtype=np.float64) * h
        except (KeyError, ValueError, IndexError):
            poly = mesh_.points[[a, b]]
        out[(a, b)] = poly
    return out
