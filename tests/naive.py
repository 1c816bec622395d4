"""Slow, plainly written references for the fast-marching tests (numpy and heapq, no numba).

Each function re-derives one part of the library from its definition, the
obvious way, for grids of a few hundred pixels:

- :func:`selling` — Selling's reduction of a 2x2 SPD ``D`` to an obtuse
  superbase and the decomposition ``D = Σ ρ_k v_k v_kᵀ``;
- :func:`fast_marching` — the Selling scheme ``Σ_k ρ_k max(0, U - min(U(x ± v_k)))² = h²``
  solved by a textbook Dijkstra on a :mod:`heapq`, with the library's
  treatment of a mask (an offset whose segment leaves the domain is not used,
  and such pixels also get the 8-neighbour update ``U(q) + h |x - q|_H``);
- :func:`voronoi_labels` — the geodesic Voronoi labels by brute force, the
  argmin over one single-seed distance map per seed;
- :func:`metric_cdt` — the mesh repair (constrained Delaunay triangulation in
  the local metric) with a dict of directed edges and lists, as first written.

Two details follow the library on purpose, so that the comparison can be made
to 1e-9 rather than to the scheme's error: the weights ``ρ_k / h²`` are rounded
to float32 as the library stores them, and the pixels near a seed start from
the exact distance of the metric frozen at the seed, in the same ball
(``anigeo.marching.SEED_RADIUS``, shrunk as ``_seed_kernels.seed_pixels`` does).
The references cover the plain scheme only: ``factoring=0`` and seeds at
pixel centres.
"""

from __future__ import annotations

import heapq
import itertools
from collections import deque
from fractions import Fraction

import numpy as np

SEED_RADIUS = 12.0  # anigeo.marching.SEED_RADIUS
SEED_METRIC_TOL = 0.05  # anigeo.marching.propagation.SEED_METRIC_TOL
SEED_MIN_R2 = 2.25  # the ball always holds the 8 pixels around the seed

NEIGHBOURS_8 = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)]


# --------------------------------------------------------------------------- Selling
def selling(D, tol: float = 1e-13):
    """Selling's obtuse superbase of ``D`` and its decomposition.

    Starting from the superbase ``(e0, e1, e2) = ((1, 0), (0, 1), (-1, -1))``,
    any pair with ``e_iᵀ D e_j > 0`` is replaced by ``(-e_i, e_j, e_i - e_j)``
    until every pair is obtuse. Then ``D = Σ ρ_k v_k v_kᵀ`` with, for each
    pair ``(i, j)``, ``ρ = -e_iᵀ D e_j`` and ``v`` perpendicular to the third
    vector ``e_k``.

    Parameters
    ----------
    D : (2, 2) array_like, SPD
    tol : float
        Products below ``tol · trace(D)`` count as obtuse (round-off).

    Returns
    -------
    offsets : list of three (int, int)
    rho : list of three floats, >= 0
    """
    D = np.asarray(D, dtype=np.float64)
    e = [np.array([1, 0]), np.array([0, 1]), np.array([-1, -1])]
    eps = tol * (D[0, 0] + D[1, 1])

    def dot(u, v):
        return float(u @ D @ v)

    changed = True
    while changed:
        changed = False
        for i, j in ((0, 1), (1, 2), (0, 2)):
            if dot(e[i], e[j]) > eps:
                k = 3 - i - j
                e[i], e[k] = -e[i], e[i] - e[j]
                changed = True
                break
    offsets, rho = [], []
    for k in range(3):
        i, j = [t for t in range(3) if t != k]
        rho.append(max(0.0, -dot(e[i], e[j])))
        offsets.append((int(-e[k][1]), int(e[k][0])))
    return offsets, rho


def stencil_set(offsets, rho, *, rel: float = 1e-12):
    """``{(±v, ρ)}`` with each offset up to sign, dropping the terms with ``ρ ≈ 0``.

    Offsets of zero weight are not determined by ``D`` (the reduction may stop
    at either of two superbases), so a comparison of decompositions skips them.
    """
    top = max(rho)
    out = set()
    for v, r in zip(offsets, rho, strict=True):
        if r <= rel * top:
            continue
        v = tuple(int(x) for x in v)
        out.add((max(v, (-v[0], -v[1])), r))
    return out


# --------------------------------------------------------------------------- scheme
def _inverse(h):
    """``H⁻¹`` of a 2x2 symmetric matrix by the adjugate."""
    a, b, c = h[0, 0], h[0, 1], h[1, 1]
    det = a * c - b * b
    return np.array([[c / det, -b / det], [-b / det, a / det]])


def _stencils(H, spacing):
    """Per pixel: the three offsets and the weights ``ρ_k / h²`` (float32, as stored)."""
    n0, n1 = H.shape[:2]
    inv_h2 = 1.0 / (spacing * spacing)
    offs, wts = {}, {}
    for i, j in itertools.product(range(n0), range(n1)):
        o, r = selling(_inverse(H[i, j]))
        offs[i, j] = o
        wts[i, j] = [float(np.float32(rk * inv_h2)) for rk in r]
    return offs, wts


def _inside(mask, i, j):
    n0, n1 = mask.shape
    return 0 <= i < n0 and 0 <= j < n1 and bool(mask[i, j])


def segment_leaves_domain(mask, start, step) -> bool:
    """Whether the segment ``start → start + step`` leaves the union of the domain's pixels.

    A pixel is its closed unit square around its centre. The segment stays in
    the domain iff the parameter intervals where it lies in the squares of
    domain pixels cover ``[0, 1]``; computed with fractions, exactly.
    """
    (i, j), (di, dj) = start, step
    n0, n1 = mask.shape
    pieces = []
    for a in range(min(i, i + di), max(i, i + di) + 1):
        for b in range(min(j, j + dj), max(j, j + dj) + 1):
            if not _inside(mask, a, b):
                continue
            lo, hi = Fraction(0), Fraction(1)
            for x, d, c in ((i, di, a), (j, dj, b)):
                if d == 0:
                    if abs(x - c) > Fraction(1, 2):
                        lo, hi = Fraction(1), Fraction(0)
                    continue
                t0 = (c - Fraction(1, 2) - x) / d
                t1 = (c + Fraction(1, 2) - x) / d
                lo, hi = max(lo, min(t0, t1)), min(hi, max(t0, t1))
            if lo <= hi:
                pieces.append((lo, hi))
    reach = Fraction(0)
    for lo, hi in sorted(pieces):
        if lo > reach:
            return True
        reach = max(reach, hi)
    return reach < 1


def _neighbourhoods(mask, offs, wts):
    """Per inside pixel: the stencil neighbours it may read, and whether it falls back.

    A stencil end outside the grid or the domain cannot be read; an end whose
    straight segment leaves the domain is not read either. Such a pixel is a
    FALLBACK pixel: it also takes the 8-neighbour update.
    """
    reads, fallback = {}, {}
    n0, n1 = mask.shape
    for i, j in itertools.product(range(n0), range(n1)):
        if not mask[i, j]:
            continue
        usable, fb = [], False
        for (vi, vj), w in zip(offs[i, j], wts[i, j], strict=True):
            ends = []
            if w != 0.0:
                for s in (-1, 1):
                    q = (i + s * vi, j + s * vj)
                    if not _inside(mask, *q):
                        fb = True
                    elif segment_leaves_domain(mask, (i, j), (s * vi, s * vj)):
                        fb = True
                    else:
                        ends.append(q)
            usable.append((w, ends))
        reads[i, j] = usable
        fallback[i, j] = fb
    return reads, fallback


def _largest_root(terms):
    """Largest ``U`` with ``Σ w (U - m)_+² = 1`` over the terms ``(m, w)``, ``w > 0``.

    With the terms sorted by ``m``, the root uses the first ``j`` of them,
    the smallest ``j`` whose root does not exceed the next ``m``.
    """
    terms = sorted(terms)
    for n in range(1, len(terms) + 1):
        use = terms[:n]
        m0 = use[0][0]
        # In t = U - m0 the coefficients stay small (no cancellation).
        a = sum(w for _, w in use)
        b = sum(w * (m - m0) for m, w in use)
        c = sum(w * (m - m0) ** 2 for m, w in use) - 1.0
        u = m0 + (b + np.sqrt(max(b * b - a * c, 0.0))) / a
        if n == len(terms) or u <= terms[n][0]:
            return u
    raise AssertionError("no terms")


def _edge_length(offs, wts, di, dj):
    """``h |e|_H`` of a fallback edge ``e = (di, dj)``, as the kernel computes it.

    D/h² is rebuilt from the stored weights: ``|e|² = eᵀ (D/h²)⁻¹ e = h² eᵀ H e``.
    Each term ``w v_a v_b`` is rounded to float32 as the kernel computes it
    (float32 weight times int8 offsets), a 6e-8 relative error that a 1e-9
    comparison would otherwise see.
    """

    def term(w, a, b):
        return float(np.float32(np.float32(w) * np.float32(a)) * np.float32(b))

    d00 = d01 = d11 = 0.0
    for (v0, v1), w in zip(offs, wts, strict=True):
        d00 += term(w, v0, v0)
        d01 += term(w, v0, v1)
        d11 += term(w, v1, v1)
    det = d00 * d11 - d01 * d01
    # (D/h²)⁻¹ by the adjugate, as the kernel writes it.
    return float(np.sqrt((d11 * di * di - 2.0 * d01 * di * dj + d00 * dj * dj) / det))


def _update(x, U, accepted, reads, fallback, offs, wts, mask):
    """The scheme's value at ``x`` from its accepted neighbours (inf if none)."""
    terms = []
    for w, ends in reads[x]:
        vals = [U[q] for q in ends if accepted[q]]
        if vals:
            terms.append((min(vals), w))
    best = _largest_root(terms) if terms else np.inf
    if fallback[x]:
        for di, dj in NEIGHBOURS_8:
            q = (x[0] + di, x[1] + dj)
            if _inside(mask, *q) and accepted[q]:
                best = min(best, U[q] + _edge_length(offs[x], wts[x], di, dj))
    return best


def _seed_ball(H, mask, seed, spacing):
    """Starting values near a seed at a pixel centre: ``h |x - s|`` in the metric ``H(s)``.

    The ball has radius :data:`SEED_RADIUS`, shrunk to the nearest pixel
    outside the domain or whose tensor departs from ``H(s)`` by more than
    :data:`SEED_METRIC_TOL` (relative Frobenius norm), but not below 1.5 px;
    the grid's own edge does not shrink it.
    """
    n0, n1 = mask.shape
    si, sj = seed
    Hs = H[si, sj]
    size = np.sqrt(np.sum(Hs * Hs))
    r2 = SEED_RADIUS**2
    for i, j in itertools.product(range(n0), range(n1)):
        e2 = (i - si) ** 2 + (j - sj) ** 2
        far = not mask[i, j] or np.sqrt(np.sum((H[i, j] - Hs) ** 2)) > SEED_METRIC_TOL * size
        if far and e2 < r2:
            r2 = max(e2, SEED_MIN_R2)
    out = {}
    for i, j in itertools.product(range(n0), range(n1)):
        e = np.array([i - si, j - sj], dtype=np.float64)
        if (i, j) == (si, sj) or (mask[i, j] and e @ e < r2):
            out[i, j] = spacing * float(np.sqrt(max(e @ Hs @ e, 0.0)))
    return out


def fast_marching(H, seeds, *, mask=None, spacing: float = 1.0) -> np.ndarray:
    """Distance map of the Selling scheme by a plain Dijkstra (``inf`` where unreached).

    Parameters
    ----------
    H : ndarray (n0, n1, 2, 2)
        The metric, SPD at every pixel.
    seeds : sequence of (int, int)
        Seeds at pixel centres, inside ``mask``.
    mask : bool ndarray (n0, n1), optional
        The domain (default: the whole grid).
    spacing : float
        Physical size ``h`` of a pixel.
    """
    H = np.asarray(H, dtype=np.float64)
    n0, n1 = H.shape[:2]
    mask = np.ones((n0, n1), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    offs, wts = _stencils(H, spacing)
    reads, fallback = _neighbourhoods(mask, offs, wts)
    # Who reads whom: the pixels to update when one is accepted.
    readers = {x: set() for x in reads}
    for x, usable in reads.items():
        for _, ends in usable:
            for q in ends:
                readers[q].add(x)
        if fallback[x]:
            for di, dj in NEIGHBOURS_8:
                q = (x[0] + di, x[1] + dj)
                if q in readers:
                    readers[q].add(x)
    U = {x: np.inf for x in reads}
    for s in seeds:
        for x, v in _seed_ball(H, mask, tuple(s), spacing).items():
            U[x] = min(U[x], v)
    accepted = dict.fromkeys(reads, False)
    heap = [(u, x) for x, u in U.items() if np.isfinite(u)]
    heapq.heapify(heap)
    while heap:
        u, x = heapq.heappop(heap)
        if accepted[x] or u > U[x]:
            continue  # stale entry
        accepted[x] = True
        for y in readers[x]:
            if accepted[y]:
                continue
            cand = _update(y, U, accepted, reads, fallback, offs, wts, mask)
            if cand < U[y]:
                U[y] = cand
                heapq.heappush(heap, (cand, y))
    out = np.full((n0, n1), np.inf)
    for x, u in U.items():
        out[x] = u
    return out


def voronoi_labels(H, seeds, *, mask=None, spacing: float = 1.0):
    """Brute-force geodesic Voronoi labels: argmin over one distance map per seed.

    Returns
    -------
    labels : int ndarray (n0, n1)
        Index of the nearest seed; -1 where no seed is reached.
    gap : ndarray (n0, n1)
        Second smallest minus smallest distance (``inf`` with one seed, 0
        where unreached): how far each pixel is from a tie.
    """
    maps = np.stack([fast_marching(H, [s], mask=mask, spacing=spacing) for s in seeds])
    order = np.sort(maps, axis=0)
    labels = np.where(np.isfinite(order[0]), np.argmin(maps, axis=0), -1)
    gap = np.full(order[0].shape, np.inf)
    if len(seeds) > 1:
        with np.errstate(invalid="ignore"):  # inf - inf where no seed is reached
            gap = np.where(np.isfinite(order[0]), order[1] - order[0], 0.0)
    return labels, gap


def second_order(H, seeds, U1, labels, *, mask=None, spacing: float = 1.0, tau: float = 0.5):
    """The second-order pass, written plainly, on a given first-order result.

    ``U1`` and ``labels`` are the library's order-1 distance map and labels
    (taking them as input keeps the ``U1(q) < U1(y)`` tests, which decide who
    is upwind, identical; the labels only say which seed's frozen metric a
    factorised pixel uses, and this reference does not factorise). Pixels
    are visited by increasing ``U1``; along each offset the best upwind
    neighbour ``q`` gives the first-order term, and the second-order
    ``(9/4) w (U - (4 U(q) - U(q2)) / 3)²`` replaces it when
    ``q2 = q + (q - y)`` is upwind of ``q`` through ``q``'s own clear offset,
    has a smaller ``U2``, and the second difference is at most ``tau`` times
    the first (with the first-order value at ``y``).
    """
    H = np.asarray(H, dtype=np.float64)
    n0, n1 = H.shape[:2]
    mask = np.ones((n0, n1), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    offs, wts = _stencils(H, spacing)
    reads, fallback = _neighbourhoods(mask, offs, wts)
    start = {}
    for s in seeds:
        for x, v in _seed_ball(H, mask, tuple(s), spacing).items():
            start[x] = min(start.get(x, np.inf), v)
    U2 = {}
    order = sorted((U1[x], x) for x in reads if np.isfinite(U1[x]))
    for u1y, y in order:
        # A start value the march did not lower (it lowers by at least 1e-13
        # relative; the two codes round the start value differently).
        if y in start and abs(start[y] - u1y) <= 1e-14 * u1y:
            U2[y] = u1y
            continue
        first, second = [], []
        for w, ends in reads[y]:
            best, bq = np.inf, None
            for q in ends:
                if U1[q] < u1y and U2[q] < best:
                    best, bq = U2[q], q
            if bq is None:
                continue
            first.append((best, w))
            step = (bq[0] - y[0], bq[1] - y[1])
            q2 = (bq[0] + step[0], bq[1] + step[1])
            own = [ends for (v, (ww, ends)) in zip(offs[bq], reads[bq], strict=True)
                   if ww != 0.0 and tuple(v) in (step, (-step[0], -step[1]))]  # fmt: skip
            ok = bool(own) and q2 in own[0]
            ok = ok and U1[q2] < U1[bq] and U2[q2] <= U2[bq]
            second.append((4.0 * U2[bq] - U2[q2]) / 3.0 if ok else None)
            second[-1] = (second[-1], U2[bq] - U2[q2] if ok else 0.0)
        val = _largest_root(first) if first else np.inf
        if any(m2 is not None for m2, _ in second):
            terms = []
            for (m, w), (m2, d0) in zip(first, second, strict=True):
                d1 = val - m
                smooth = m2 is not None and d1 > 0 and abs(d1 - d0) <= tau * max(d1, d0)
                terms.append((m2, 2.25 * w) if smooth else (m, w))
            val = _largest_root(terms)
        if fallback[y]:
            for di, dj in NEIGHBOURS_8:
                q = (y[0] + di, y[1] + dj)
                if _inside(mask, *q) and U1[q] < u1y:
                    val = min(val, U2[q] + _edge_length(offs[y], wts[y], di, dj))
        U2[y] = max(val, 0.0) if np.isfinite(val) else u1y
    out = np.full((n0, n1), np.inf)
    for x, u in U2.items():
        out[x] = u
    return out


def graded_sizes(h, inside, slope):
    """Size gradation by plain relaxation: lower every inside pixel from its 8
    inside neighbours, ``h(y) + slope·|x - y|`` (steps 1 and √2), until no value
    changes (reference of :func:`anigeo.metric._medial_kernels.grade_sizes`)."""
    h = np.array(h, dtype=np.float64)
    n0, n1 = h.shape
    changed = True
    while changed:
        changed = False
        for i in range(n0):
            for j in range(n1):
                if not inside[i, j]:
                    continue
                for di in (-1, 0, 1):
                    for dj in (-1, 0, 1):
                        ni, nj = i + di, j + dj
                        if (di, dj) == (0, 0) or not (0 <= ni < n0 and 0 <= nj < n1):
                            continue
                        if not inside[ni, nj]:
                            continue
                        step = slope * (1.4142135623730951 if di and dj else 1.0)
                        v = h[ni, nj] + step
                        if v < h[i, j]:
                            h[i, j] = v
                            changed = True
    return h


# --------------------------------------------------------------------------- mesh repair
def _cdt_third(tri, u, v):
    a, b, c = tri
    if a != u and a != v:
        return a
    if b != u and b != v:
        return b
    return c


class _CdtTriangulation:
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
        return t1, t2, _cdt_third(self.T[t1], u, v), _cdt_third(self.T[t2], u, v)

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


def _cdt_recover_segment(tr: _CdtTriangulation, a: int, b: int) -> int:
    from anigeo.meshing.check import MeshError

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
    """The mesh repair as first written in Python: reference of
    :func:`anigeo.meshing._cdt.metric_cdt`, which must return the same
    triangles in the same order and the same info dict. Only qhull's step is
    shared (numba does not replace it)."""
    from anigeo.meshing._cdt import mapped_delaunay  # qhull: the same call, not ported

    P = np.asarray(P, dtype=np.float64)
    n = len(P)
    XA, S = mapped_delaunay(P, H)
    tr = _CdtTriangulation(XA, S)
    seg_flips = 0
    constrained = set()
    for lp in loops:
        lp = [int(v) for v in lp]
        for a, b in zip(lp, lp[1:] + lp[:1], strict=True):
            seg_flips += _cdt_recover_segment(tr, a, b)
            constrained.add((min(a, b), max(a, b)))
    # Keep the triangles inside the polygon (exact once every boundary edge is an edge).
    T = np.array(tr.T, dtype=np.int64)
    real = (T < n).all(axis=1)
    T = T[real]
    cen = P[T].mean(axis=1)
    T = T[inside_fn(cen)]
    # Lawson flips in the local metric, on the physical coordinates.
    tr = _CdtTriangulation(P, T)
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


def overlapping_pairs(triangles, seeds) -> list[tuple[int, int]]:
    """Pairs ``(t1, t2)``, ``t1 < t2``, of triangles sharing an edge, third vertices on one side.

    The definition of :meth:`anigeo.VoronoiDiagram.overlapping_triangles`, with
    a dict of edges and exact orientation signs; sorted, without repeats.
    """
    by_edge: dict = {}
    for k, t in enumerate(np.asarray(triangles).tolist()):
        for s in range(3):
            a, b, c = t[s], t[(s + 1) % 3], t[(s + 2) % 3]
            lo, hi = min(a, b), max(a, b)
            (x0, y0), (x1, y1), (x2, y2) = (np.asarray(seeds)[v].tolist() for v in (lo, hi, c))
            side = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
            by_edge.setdefault((lo, hi), []).append((k, (side > 0) - (side < 0)))
    out = set()
    for group in by_edge.values():
        for (k1, s1), (k2, s2) in itertools.combinations(group, 2):
            if s1 * s2 > 0:
                out.add((min(k1, k2), max(k1, k2)))
    return sorted(out)


def first_claims(pix, val) -> np.ndarray:
    """Which start entries a fresh march keeps: per pixel the smallest value, ties to the first.

    ``pix, val`` (m,) in their listed order; a bool mask over them, from one
    dict of each pixel's best entry (the reference of
    :func:`anigeo.marching._seed_kernels.first_seed_pixels`).
    """
    best: dict = {}
    pl, vl = np.asarray(pix).tolist(), np.asarray(val).tolist()
    for t, (p, v) in enumerate(zip(pl, vl, strict=True)):
        if p not in best or v < vl[best[p]]:
            best[p] = t
    keep = np.zeros(len(pix), dtype=bool)
    keep[list(best.values())] = True
    return keep
