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

Every loop is bounded; failures raise :class:`~.check.MeshError`
naming the cause.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from .check import MeshError


def _third(tri, u, v):
    a, b, c = tri
    if a != u and a != v:
        return a
    if b != u and b != v:
        return b
    return c


class _Triangulation:
    """Triangles with a directed-edge map, supporting edge flips."""

    def __init__(self, X, T):
        self.x = X[:, 0].tolist()
        self.y = X[:, 1].tolist()
        self.T = [list(map(int, t)) for t in T]
        self.E = {}
        for k, (a, b, c) in enumerate(self.T):
            self.E[(a, b)] = k
            self.E[(b, c)] = k
            self.E[(c, a)] = k
        span = max(float(np.ptp(X[:, 0])), float(np.ptp(X[:, 1])), 1e-300)
        self.eps = 1e-12 * span * span

    def orient(self, a, b, c) -> float:
        x, y = self.x, self.y
        return (x[b] - x[a]) * (y[c] - y[a]) - (y[b] - y[a]) * (x[c] - x[a])

    def opposite(self, u, v):
        """Apexes ``(w, x)`` of the triangles ``(u, v, w)`` and ``(v, u, x)``."""
        t1 = self.E[(u, v)]
        t2 = self.E[(v, u)]
        return t1, t2, _third(self.T[t1], u, v), _third(self.T[t2], u, v)

    def flip(self, u, v) -> bool:
        """Replace the edge ``u-v`` by the other diagonal; False if the quad is not convex."""
        t1, t2, w, x = self.opposite(u, v)
        if self.orient(w, u, x) <= self.eps or self.orient(x, v, w) <= self.eps:
            return False
        E = self.E
        del E[(u, v)], E[(v, u)]
        self.T[t1] = [w, u, x]
        self.T[t2] = [x, v, w]
        E[(w, u)] = t1
        E[(u, x)] = t1
        E[(x, w)] = t1
        E[(x, v)] = t2
        E[(v, w)] = t2
        E[(w, x)] = t2
        return True

    def crosses(self, p, q, a, b) -> bool:
        """Whether segments ``p-q`` and ``a-b`` cross at a point interior to both."""
        if len({p, q, a, b}) < 4:
            return False
        o1 = self.orient(a, b, p)
        o2 = self.orient(a, b, q)
        o3 = self.orient(p, q, a)
        o4 = self.orient(p, q, b)
        return o1 * o2 < 0 and o3 * o4 < 0


def _recover_segment(tr: _Triangulation, a: int, b: int) -> int:
    """Make ``a-b`` an edge by flipping the edges that cross it; returns the flips."""
    if (a, b) in tr.E or (b, a) in tr.E:
        return 0
    seen = set()
    crossing = deque()
    for u, v in tr.E:
        if u < v and tr.crosses(u, v, a, b):
            crossing.append((u, v))
            seen.add((u, v))
    limit = 50 * len(crossing) + 1000
    flips = 0
    it = 0
    while crossing:
        it += 1
        if it > limit:
            raise MeshError(f"mesh repair could not recover boundary edge {(a, b)} by flips")
        u, v = crossing.popleft()
        if (u, v) not in tr.E:
            continue
        _, _, w, x = tr.opposite(u, v)
        if tr.flip(u, v):
            flips += 1
            if tr.crosses(w, x, a, b):
                crossing.append((w, x))
        else:
            crossing.append((u, v))
    if (a, b) not in tr.E and (b, a) not in tr.E:
        raise MeshError(f"mesh repair could not recover boundary edge {(a, b)}: a seed lies on it")
    return flips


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
    from scipy.spatial import Delaunay

    P = np.asarray(P, dtype=np.float64)
    n = len(P)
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
    o = (XA[S[:, 1], 0] - XA[S[:, 0], 0]) * (XA[S[:, 2], 1] - XA[S[:, 0], 1]) - (
        XA[S[:, 1], 1] - XA[S[:, 0], 1]
    ) * (XA[S[:, 2], 0] - XA[S[:, 0], 0])
    S = np.where((o < 0)[:, None], S[:, [0, 2, 1]], S)
    tr = _Triangulation(XA, S)
    seg_flips = 0
    constrained = set()
    for lp in loops:
        lp = [int(v) for v in lp]
        for a, b in zip(lp, lp[1:] + lp[:1], strict=True):
            seg_flips += _recover_segment(tr, a, b)
            constrained.add((min(a, b), max(a, b)))
    # Keep the triangles inside the polygon (exact once every boundary edge is an edge).
    T = np.array(tr.T, dtype=np.int64)
    real = (T < n).all(axis=1)
    T = T[real]
    cen = P[T].mean(axis=1)
    T = T[inside_fn(cen)]
    # Lawson flips in the local metric, on the physical coordinates.
    tr = _Triangulation(P, T)
    h00, h01, h11 = (H[:, k].tolist() for k in range(3))
    x, y = tr.x, tr.y
    stack = [e for e in tr.E if e[0] < e[1] and (e[1], e[0]) in tr.E and e not in constrained]
    queued = set(stack)
    cap = max_flip_factor * max(len(stack), 1) + 100
    flips = 0
    capped = False
    while stack:
        u, v = stack.pop()
        queued.discard((u, v))
        if (u, v) not in tr.E or (v, u) not in tr.E:
            continue
        _, _, w, q = tr.opposite(u, v)
        m00 = (h00[u] + h00[v] + h00[w] + h00[q]) / 4
        m01 = (h01[u] + h01[v] + h01[w] + h01[q]) / 4
        m11 = (h11[u] + h11[v] + h11[w] + h11[q]) / 4
        # incircle of (u, v, w) (counter-clockwise) against q, lifted with |.|_M^2
        adx, ady = x[u] - x[q], y[u] - y[q]
        bdx, bdy = x[v] - x[q], y[v] - y[q]
        cdx, cdy = x[w] - x[q], y[w] - y[q]
        al = m00 * adx * adx + 2 * m01 * adx * ady + m11 * ady * ady
        bl = m00 * bdx * bdx + 2 * m01 * bdx * bdy + m11 * bdy * bdy
        cl = m00 * cdx * cdx + 2 * m01 * cdx * cdy + m11 * cdy * cdy
        det = (
            adx * (bdy * cl - cdy * bl) - ady * (bdx * cl - cdx * bl) + al * (bdx * cdy - bdy * cdx)
        )
        scale = (al + bl + cl) * (abs(adx * bdy - ady * bdx) + abs(bdx * cdy - bdy * cdx))
        if det <= 1e-9 * scale:
            continue
        if flips >= cap:
            capped = True
            break
        if tr.flip(u, v):
            flips += 1
            for a, b in ((w, u), (u, q), (q, v), (v, w)):
                e = (min(a, b), max(a, b))
                if e not in queued and e not in constrained:
                    queued.add(e)
                    stack.append(e)
    T = np.array(tr.T, dtype=np.int64).reshape(-1, 3)
    return T, {"segment_flips": seg_flips, "lawson_flips": flips, "flip_cap_reached": capped}
