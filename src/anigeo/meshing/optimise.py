"""Optimisation of the straight-edge mesh: quality flips and metric smoothing.

After the refinement (at most ``smooth`` iterations, ``SMOOTH`` = 8 by default
with a size target; past half of them it stops after one that raises the mean
Q by less than ``SMOOTH_TOL``; docs/design.md, Meshing): edge flips that raise the smaller
metric quality Q of the two triangles, smoothing that moves each interior
point toward where its edges have length ``S`` (kept only if its star stays
valid and its quality does not drop), a max-min pattern search on the points
of triangles with Q < ``Q_BELOW`` and one raising each star's mean Q (the
kernels of :mod:`._opt_kernels`). The points move off the geodesic Voronoi
vertices, and the triangles need no longer be the geodesic Delaunay complex.
Boundary points other than input corners slide along their input curve
(straight edge or mask contour alike) between their boundary neighbours, each
chord kept within the mesher's ``boundary_tol`` of its sub-curve (of a mask
contour's shape, :func:`.boundary.shape_vertices`, as in the refinement); a
loop of three points keeps one of its curve's pixel centres inside (docs/design.md,
Meshing, "Holes of a pixel").
"""

from __future__ import annotations

import numpy as np

from .check import MeshError, check_triangulation

#: A smoothing move may lower a star's smallest Q if it stays above ``Q_FLOOR``
#: (and the mean rises); stars with a Q below ``Q_BELOW`` get the max-min
#: pattern search.
Q_FLOOR = 0.5
Q_BELOW = 0.9

#: Past half of the iterations, they stop after one that raised the mean Q
#: (the kernels' grid metric) by less than this. The gains shrink about
#: threefold per iteration: on benchmarks/meshing.py's fields b and c at s = 3
#: (where this was chosen) 0.054, 0.004, 0.001, 0.0004, ..., so a run stops
#: after 4 of the 8 with a mean Q within 0.001 of the 8th's and half the cost.
#: Not before half: on field b at s = 1 (592 triangles) the second iteration
#: gained 0.0005 and the third 0.003, and stopping after the second left the
#: 5th-percentile angle at 28.0° (31.3° after eight, 30.7° after four).
SMOOTH_TOL = 1e-3


def _arc_lengths(curve, pts: np.ndarray) -> np.ndarray:
    """Arc length along ``curve`` of the point of it nearest each of ``pts`` (k, 2) pixels."""
    V = curve.points
    A, B = V, np.roll(V, -1, axis=0)
    u = B - A
    uu = np.maximum((u * u).sum(1), 1e-300)
    cum = curve.vertex_params
    out = np.empty(len(pts))
    chunk = max(1, 2_000_000 // max(len(V), 1))  # bounded memory on long contours
    for r in range(0, len(pts), chunk):
        p = pts[r : r + chunk, None, :]
        t = np.clip(((p - A) * u).sum(2) / uu, 0.0, 1.0)
        d = ((A + t[..., None] * u - p) ** 2).sum(2)
        k = d.argmin(1)
        rows = np.arange(len(k))
        out[r : r + chunk] = cum[k] + t[rows, k] * np.sqrt(uu[k])
    return out % curve.length


def _slides(X, loops, curves, is_corner, tol, sampler, h, size, floors=None):
    """The boundary slides of :func:`._opt_kernels._constrain`, and which points stay fixed.

    Returns ``(fixed (n,), (cid, S, prv, nxt, V, C, TOL, O, R, G))``: each
    boundary point that is not an input corner gets its curve ``cid``, arc
    length ``S`` and boundary neighbours; ``V``, ``C`` and ``TOL`` are every
    curve's closed polyline (its first vertex repeated), arc lengths and chord
    bound per vertex (``boundary_tol``: pixels, ``"auto"``
    (:func:`.boundary.chord_bound`, its floor ``floors[k]`` at curve ``k``'s
    vertices, :func:`.boundary.chord_floor`, or 1 px), or None: no bound),
    ``O`` their offsets, ``R`` the polylines' vertices on the shape
    (:func:`.boundary.shape_vertices`), from which a chord's distance is
    taken (as the refinement's :func:`.boundary._fit_chords` does), and ``G``
    (loops, 2) the point a loop of three points keeps inside
    (:func:`_keeper`, :func:`._opt_kernels._holds`; zeros for other loops).
    """
    from .boundary import chord_bound, shape_vertices

    n = len(X)
    fixed = np.zeros(n, dtype=bool)
    cid = -np.ones(n, dtype=np.int64)
    S = np.zeros(n)
    prv = -np.ones(n, dtype=np.int64)
    nxt = -np.ones(n, dtype=np.int64)
    V, C, TOL, O, R = [], [], [], [0], []
    G = np.zeros((max(len(loops), 1), 2))
    for k, lp in enumerate(loops):
        lp = np.asarray(lp, dtype=np.int64)
        fixed[lp] = True
        cv = curves[k] if curves is not None and k < len(curves) else None
        if cv is None:
            O.append(O[-1])
            continue
        V.append(np.vstack([cv.points, cv.points[:1]]))
        floor = 1.0 if floors is None else floors[k]
        shape = shape_vertices(cv, floor)
        R.append(np.vstack([shape, shape[:1]]))
        C.append(np.append(cv.vertex_params, cv.length))
        if tol is None:
            bound = np.full(len(cv.points), np.inf)
        elif tol == "auto":
            bound = (
                chord_bound(cv, cv.vertex_params, sampler, h, size, floor)
                if size is not None
                else np.ones(len(cv.points))
            )
        else:
            bound = np.full(len(cv.points), float(tol))
        TOL.append(np.append(bound, bound[:1]))
        O.append(O[-1] + len(cv.points) + 1)
        if len(lp) < 3:
            continue
        if len(lp) == 3:
            G[k] = _keeper(cv.points)
        S[lp] = _arc_lengths(cv, X[lp])
        move = ~is_corner[lp]
        cid[lp[move]] = k
        prv[lp[move]] = np.roll(lp, 1)[move]
        nxt[lp[move]] = np.roll(lp, -1)[move]
        fixed[lp[move]] = False
    if V:
        V, C, TOL, R = (np.ascontiguousarray(np.concatenate(a)) for a in (V, C, TOL, R))
    else:  # typed placeholders for numba
        V, C, TOL, R = np.zeros((1, 2)), np.zeros(1), np.zeros(1), np.zeros((1, 2))
    return fixed, (cid, S, prv, nxt, V, C, TOL, np.asarray(O, dtype=np.int64), R, G)


def _keeper(ring: np.ndarray) -> np.ndarray:
    """The point (2,) a loop of three points on the closed polyline ``ring`` (m, 2) keeps inside.

    The pixel centre (integer point, pixel units) inside ``ring`` nearest its
    area centroid, so that a hole or speck keeps one of its pixels (a hole
    two pixels long: its centroid lies between them, and a triangle can hold
    it and neither); the centroid if no centre is inside.
    """
    from .domain import _points_in_ring

    a, b = ring, np.roll(ring, -1, axis=0)
    cr = a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]
    area = cr.sum()
    g = ring.mean(0) if abs(area) < 1e-12 else ((a + b) * cr[:, None]).sum(0) / (3.0 * area)
    lo, hi = np.ceil(ring.min(0)), np.floor(ring.max(0))
    if (hi < lo).any() or ((hi - lo + 1).prod() > 4096):
        return g
    ii, jj = np.mgrid[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1]
    c = np.stack([ii.ravel(), jj.ravel()], 1)
    c = c[_points_in_ring(c, ring)]
    if not len(c):
        return g
    return c[np.argmin(np.hypot(*(c - g).T))]


def optimise(
    P,
    T,
    loops,
    metric,
    h: float,
    size,
    iterations: int,
    corners,
    curves=None,
    boundary_tol=None,
    floors=None,
):
    """Quality flips and metric smoothing of the straight-edge mesh (interior points move).

    ``size`` is the target metric edge length, or None: each vertex then
    evens out its star's edges about their mean length instead. Boundary
    points that are not input corners (``corners`` (c, 2) physical) slide
    along their input curve, ``curves[k]`` for loop ``k`` (pixel units; None:
    they stay), between their boundary neighbours, each chord kept within
    ``boundary_tol`` (as :class:`~anigeo.meshing.MeshOptions` has it) of its
    sub-curve (the ``"auto"`` bound's floor is ``floors[k]`` at the vertices of
    curve ``k`` when given, :func:`.boundary.chord_floor`). If the result is not a
    valid triangulation of the loops (a
    chord crossed another curve), it is redone with the boundary points held.
    Returns new ``(points, triangles, flips, moves)``.
    """
    # numba kernels: imported on first use, so that importing anigeo stays fast
    from ._opt_kernels import optimise as run_kernels
    from .quality import _metric_sampler

    scale = 1.0 if size is None else 1.0 / (size * size)
    # The kernels scale each sample as they read it: no grid-sized copy
    # (about 0.5 s per 128 MB of fresh memory on the benchmark VM).
    H = (metric.h00, metric.h01, metric.h11, h * h * scale)
    X = np.ascontiguousarray(P / h)
    T2 = np.ascontiguousarray(T, dtype=np.int64).copy()
    n = len(X)
    is_corner = np.zeros(n, dtype=bool)
    if len(corners):
        d = np.hypot(*(P[:, None, :] - corners[None, :, :]).transpose(2, 0, 1))
        is_corner = (d <= 1e-9 * max(h, 1e-300) + 1e-12 * np.abs(P).max()).any(axis=1)
    sampler = _metric_sampler(metric, 1.0)
    fixed, sl = _slides(X, loops, curves, is_corner, boundary_tol, sampler, h, size, floors)
    flips, moves = run_kernels(
        X, H, T2, fixed, sl, iterations, Q_FLOOR, size is not None, Q_BELOW, SMOOTH_TOL
    )
    out = X * h
    out[fixed] = P[fixed]  # exactly as they were (no round trip through pixel units)
    if curves is not None:
        try:
            check_triangulation(out, T2, loops)
        except MeshError:
            # A slide keeps its own star valid, not the clearance from another
            # curve a chord's bound away (the refinement's CHORD_CLEARANCE):
            # if a chord crossed one, run again with the boundary points held.
            return optimise(P, T, loops, metric, h, size, iterations, corners)
    return out, T2, int(flips), int(moves)
