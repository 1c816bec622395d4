"""Optimisation of the straight-edge mesh: quality flips and metric smoothing.

After the refinement (``smooth`` iterations, ``SMOOTH`` = 8 by default with a
size target; docs/design.md, Meshing): edge flips that raise the smaller
metric quality Q of the two triangles, smoothing that moves each interior
point toward where its edges have length ``S`` (kept only if its star stays
valid and its quality does not drop), a max-min pattern search on the points
of triangles with Q < ``Q_BELOW`` and one raising each star's mean Q (the
kernels of :mod:`._opt_kernels`). The points move off the geodesic Voronoi
vertices, and the triangles need no longer be the geodesic Delaunay complex;
boundary points stay, except on straight input edges, where they slide.
"""

from __future__ import annotations

import numpy as np

#: A smoothing move may lower a star's smallest Q if it stays above ``Q_FLOOR``
#: (and the mean rises); stars with a Q below ``Q_BELOW`` get the max-min
#: pattern search.
Q_FLOOR = 0.5
Q_BELOW = 0.9


def optimise(P, T, loops, metric, h: float, size, iterations: int, corners):
    """Quality flips and metric smoothing of the straight-edge mesh (interior points move).

    ``size`` is the target metric edge length, or None: each vertex then
    evens out its star's edges about their mean length instead. Boundary
    points stay, except those on a straight input edge (collinear with their
    two boundary neighbours and not an input vertex, ``corners`` (c, 2)
    physical): they slide along it. Returns new ``(points, triangles, flips, moves)``.
    """
    # numba kernels: imported on first use, so that importing anigeo stays fast
    from ._opt_kernels import optimise as run_kernels

    scale = 1.0 if size is None else 1.0 / (size * size)
    H = np.stack([metric.h00, metric.h01, metric.h11], axis=-1) * (h * h * scale)
    X = np.ascontiguousarray(P / h)
    T2 = np.ascontiguousarray(T, dtype=np.int64).copy()
    n = len(X)
    fixed = np.zeros(n, dtype=bool)
    prev = -np.ones(n, dtype=np.int64)
    nxt = -np.ones(n, dtype=np.int64)
    is_corner = np.zeros(n, dtype=bool)
    if len(corners):
        d = np.hypot(*(P[:, None, :] - corners[None, :, :]).transpose(2, 0, 1))
        is_corner = (d <= 1e-9 * max(h, 1e-300) + 1e-12 * np.abs(P).max()).any(axis=1)
    for lp in loops:
        lp = np.asarray(lp, dtype=np.int64)
        fixed[lp] = True
        if len(lp) < 3:
            continue
        a, b = np.roll(lp, 1), np.roll(lp, -1)
        u, w = X[b] - X[a], X[lp] - X[a]
        cross = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
        line = (cross <= 1e-9 * (u * u).sum(axis=1)) & ~is_corner[lp]
        prev[lp[line]] = a[line]
        nxt[lp[line]] = b[line]
        fixed[lp[line]] = False
    flips, moves = run_kernels(
        X,
        np.ascontiguousarray(H),
        T2,
        fixed,
        prev,
        nxt,
        iterations,
        Q_FLOOR,
        size is not None,
        Q_BELOW,
    )
    out = X * h
    out[fixed] = P[fixed]  # exactly as they were (no round trip through pixel units)
    return out, T2, int(flips), int(moves)
