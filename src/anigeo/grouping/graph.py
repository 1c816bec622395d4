"""The graph side of grouping: Table 1, its stopping rules, curves, merged points.

See docs/design.md, "Grouping". Everything here works on point indices and
edge lengths; the metric, the marching and the image live elsewhere.

* :func:`greedy_selection`: Table 1 of the paper (edges by increasing
  length, kept while both ends have degree < 2), with the additions of
  :func:`anigeo.group`: edges declared beforehand (fragments), nodes that
  may take more than two edges (merged points) and a stopping rule.
* :func:`point_orientations`: the local orientation of the points themselves,
  for the good-continuation tests of :func:`greedy_selection`.
* :func:`chain_curves`: a graph of maximal degree 2 as ordered chains and cycles.
* :func:`euclidean_delaunay_edges`: the Euclidean baseline's candidates.
* :func:`merge_close_points` and :func:`split_merged`: points closer than
  the grid resolves become one node, and the node's edges are handed back to
  its points.
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = [
    "STOP_RULES",
    "CONTINUATION_ANGLE",
    "TURN_ANGLE",
    "ORIENTATION_RADIUS",
    "MIN_COHERENCE",
    "COCIRCULARITY_ANGLE",
    "greedy_selection",
    "point_orientations",
    "point_spacing",
    "chain_curves",
    "euclidean_delaunay_edges",
    "merge_close_points",
    "split_merged",
]

#: Stopping rules of :func:`greedy_selection` (see its ``stop_rule``).
STOP_RULES = ("local", "median")

#: The ``"local"`` rule also drops kept edges longer than this many times the
#: median kept length: two far-apart ends that are each other's nearest
#: candidates pass any local test. Chosen on the vessel map of
#: benchmarks/grouping_real.py (gap-fills over 25 px 11 -> 2, the longest
#: 173 -> 40 px; cut gaps bridged 0.983 either way); no effect on the tuning
#: scenes' anisotropic scores (1.5 to infinity tried).
LOCAL_CAP = 2.0

#: Good continuation (``points=`` of :func:`greedy_selection`; ``continuation``
#: of :func:`anigeo.group`), not in
#: the paper. An edge is refused when its chord makes more than this angle
#: (degrees) with the local orientation of the points at *both* its ends
#: (:func:`point_orientations`): the cross links between parallel or touching
#: curves run across both curves, an edge bridging a bend runs along one of
#: them at least. Chosen on the tuning seeds of benchmarks/grouping.py
#: with ORIENTATION_RADIUS (docs/design.md "Grouping").
CONTINUATION_ANGLE = 40.0

#: ... and when, at an end that already has an edge, it turns by more than
#: this angle (degrees) from that edge's direction (90, 100, 120 tried: equal
#: within 0.001 F1; 100 keeps the curvy scenes' 60° turns well inside).
TURN_ANGLE = 100.0

#: Coherence ``(l1 - l2) / (l1 + l2)`` of the neighbours' moment from which
#: a point's orientation is trusted by the continuation test (0 to 0.5 tried:
#: below it, at the ends of short curves, the axis is a guess).
MIN_COHERENCE = 0.3

#: Radius of :func:`point_orientations`, in point spacings (1 to 2 tried; 1
#: misses the neighbours along a curve when the nearest ones are on a
#: parallel curve, 1.75 and more reach the other curve of a sparse scene).
ORIENTATION_RADIUS = 1.4

#: ... or when the two ends' orientations are not the tangents of one circle
#: through them, by more than this angle (degrees), where both ends'
#: coherence reaches COCIRCULARITY_COHERENCE: a link across two parallel
#: curves makes the same angle with both ends' axes, on opposite sides, so
#: it passes the 40° test when the curves' points are staggered. Chosen on
#: the tuning seeds with the coherence floor (40-70° and 0.3-0.6 tried,
#: docs/design.md "Grouping").
COCIRCULARITY_ANGLE = 60.0
COCIRCULARITY_COHERENCE = 0.4

#: :func:`point_spacing`: two neighbours are on opposite sides of a point
#: when they make at least this angle (degrees) there (a turn of 60° or
#: less, the curviest scenes' turns), at even distances within a factor
#: SPACING_EVEN, sought among SPACING_NEIGHBOURS nearest neighbours (sets of
#: no more points keep the plain median); a point is crowded when its
#: nearest neighbour lies off that pair, more than
#: SPACING_CROWDED times closer than the pair; the pairs count when at least
#: SPACING_CROWDED_SHARE of the points are crowded (the outer curves of a
#: stack of parallel curves, two thirds of its points with three). Set by
#: the geometry of the scenes (parallel curves closer than a third of the
#: spacing), not tuned; docs/design.md, "Grouping".
SPACING_OPPOSITE = 120.0
SPACING_EVEN = 1.5
SPACING_CROWDED = 1.5
SPACING_CROWDED_SHARE = 0.25
SPACING_NEIGHBOURS = 12


# --------------------------------------------------------------------------- geometry
def point_spacing(points, *, crowding: bool = True) -> float:
    """Spacing of the points along their curves: a median distance, pixels (0 for one point).

    The median over the points of the distance to the second nearest point
    (first if only two), unless many points are crowded by a parallel curve.
    The two-sided pair of ``p`` is the two neighbours ``q``, ``r`` on
    opposite sides of it (the angle ``qpr`` at least
    :data:`SPACING_OPPOSITE`) at even distances (within a factor
    :data:`SPACING_EVEN`) with the smallest ``max(|pq|, |pr|)``; ``p`` is
    crowded when its nearest point lies off that pair, more than
    :data:`SPACING_CROWDED` times closer than the pair. Along one curve
    the nearest points are the pair and nothing changes; beside a close
    parallel curve the nearest and second nearest points are across, on the
    other curve, and the pair runs along the curve. When at least
    :data:`SPACING_CROWDED_SHARE` of the points are crowded, the median is
    taken over the points that have a pair, of the pair's distance at the
    crowded ones and of the second nearest distance at the others (a curve
    end has no pair, and its second nearest point is across).

    Parameters
    ----------
    points : array_like float, shape (N, 2)
        Pixels.
    crowding : bool
        False: the plain median distance to the second nearest point (for
        points that are not samples along curves, e.g. fragment ends, two of
        which face each other across every gap).

    Examples
    --------
    >>> from anigeo.grouping.graph import point_spacing
    >>> point_spacing([[0, 0], [0, 10], [0, 20], [0, 30], [0, 40]])  # ends: 20, others: 10
    10.0

    Two rows 3 px apart, their points 10 px apart along each row and
    staggered by 5 px: the two nearest points are across (5.8 px), the
    spacing is the one along the rows.

    >>> rows = [[i, j + 5 * (i > 0)] for i in (0, 3) for j in range(0, 100, 10)]
    >>> point_spacing(rows)
    10.0
    """
    from scipy.spatial import cKDTree

    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if pts.shape[0] < 2:
        return 0.0
    k = min(pts.shape[0], SPACING_NEIGHBOURS + 1)
    d, idx = cKDTree(pts).query(pts, k=k)
    d, u = d[:, 1:], pts[idx[:, 1:]] - pts[:, None, :]
    second = d[:, min(1, d.shape[1] - 1)]
    if not crowding or pts.shape[0] <= SPACING_NEIGHBOURS:
        # With so few points the two-sided pairs of a point span the whole set.
        return float(np.median(second))
    unit = u / np.maximum(d, 1e-300)[..., None]
    opposite = np.einsum("nad,nbd->nab", unit, unit) <= np.cos(np.radians(SPACING_OPPOSITE))
    far = np.maximum(d[:, :, None], d[:, None, :])
    even = far <= SPACING_EVEN * np.minimum(d[:, :, None], d[:, None, :])
    pair = np.where(opposite & even, far, np.inf).reshape(d.shape[0], -1)
    best = pair.argmin(axis=1)
    two_sided = pair[np.arange(d.shape[0]), best]
    # The nearest neighbour (slot 0) off the pair: across. Not "the two nearest
    # off the pair": beside one parallel curve with staggered points the second
    # nearest is often the nearer one of the pair (uneven spacing, jitter).
    q, r = best // d.shape[1], best % d.shape[1]
    crowded = (
        np.isfinite(two_sided) & (np.minimum(q, r) > 0) & (SPACING_CROWDED * d[:, 0] < two_sided)
    )
    if crowded.mean() >= SPACING_CROWDED_SHARE:
        paired = np.isfinite(two_sided)
        return float(np.median(np.where(crowded, two_sided, second)[paired]))
    return float(np.median(second))


def point_orientations(points, radius: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Local orientation of a point set at each point: the axis of its neighbours.

    The principal axis of the second moment ``sum w u uᵀ`` of the offsets
    ``u`` to the neighbours within ``radius``, weighted by a Gaussian of
    width ``radius / 2``. The moment is taken about the point (not the
    neighbours' mean) so that the far neighbours along a curve outweigh near
    ones on a parallel curve: at spacing ``s`` along and ``d < s`` across,
    the axis stays along the curve. It needs no image, so it holds for dots
    as for dashes.

    Parameters
    ----------
    points : array_like float, shape (N, 2)
        Pixels.
    radius : float, optional
        Pixels (default :data:`ORIENTATION_RADIUS` x :func:`point_spacing`).

    Returns
    -------
    axis : ndarray float64, shape (N, 2)
        Unit vectors ``(i, j)`` (sign arbitrary); ``(0, 0)`` for a point with
        no neighbour within ``radius``.
    coherence : ndarray float64, shape (N,)
        ``(l1 - l2) / (l1 + l2)`` of the moment's eigenvalues, in [0, 1]: 1
        for neighbours on a line through the point, 0 for none or no axis.

    Examples
    --------
    Two rows of points 4 px apart, 10 px apart along the rows: the axis runs
    along the row (``j``), not toward the nearest neighbour on the other row;
    at the rows' ends it leans 13° toward that row.

    >>> import numpy as np
    >>> from anigeo.grouping.graph import point_orientations
    >>> rows = [[i, j] for i in (0, 4) for j in range(0, 60, 10)]
    >>> axis, coherence = point_orientations(rows)
    >>> np.abs(axis).round(2)[:3].tolist(), coherence.round(2)[:3].tolist()
    ([[0.23, 0.97], [0.0, 1.0], [0.0, 1.0]], [0.63, 0.7, 0.7])
    """
    from scipy.spatial import cKDTree

    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    out = np.zeros_like(pts)
    coherence = np.zeros(pts.shape[0])
    if pts.shape[0] < 2:
        return out, coherence
    r = ORIENTATION_RADIUS * point_spacing(pts) if radius is None else float(radius)
    tree = cKDTree(pts)
    for i, js in enumerate(tree.query_ball_point(pts, r=r)):
        u = pts[js] - pts[i]
        w = np.exp(-2.0 * (u * u).sum(axis=1) / (r * r))
        a, b, c = (w * u[:, 0] ** 2).sum(), (w * u[:, 0] * u[:, 1]).sum(), (w * u[:, 1] ** 2).sum()
        if a + c > 0:
            theta = 0.5 * np.arctan2(2.0 * b, a - c)
            out[i] = np.cos(theta), np.sin(theta)
            coherence[i] = np.hypot(a - c, 2.0 * b) / (a + c)
    return out, coherence


def _continuation_refused(points, e, crowding=True) -> np.ndarray:
    """Edges whose chord makes more than CONTINUATION_ANGLE with both ends' orientation."""
    radius = ORIENTATION_RADIUS * point_spacing(points, crowding=crowding)
    t_all, coherence = point_orientations(points, radius=radius)
    t = np.where((coherence >= MIN_COHERENCE)[:, None], t_all, 0.0)
    u = points[e[:, 1]] - points[e[:, 0]]
    u = u / np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-300)
    c0 = np.cos(np.radians(CONTINUATION_ANGLE))
    # A point without a trusted axis (zero) refuses nothing.
    off_a = (np.abs((u * t[e[:, 0]]).sum(axis=1)) < c0) & t[e[:, 0]].any(axis=1)
    off_b = (np.abs((u * t[e[:, 1]]).sum(axis=1)) < c0) & t[e[:, 1]].any(axis=1)
    firm = np.where((coherence >= COCIRCULARITY_COHERENCE)[:, None], t_all, 0.0)
    return off_a & off_b | (_cocircularity_error(firm, u, e) > np.radians(COCIRCULARITY_ANGLE))


def _wrap_axis(x):
    """Angles of axes (defined modulo pi) into [-pi/2, pi/2)."""
    return (x + 0.5 * np.pi) % np.pi - 0.5 * np.pi


def _cocircularity_error(t, u, e) -> np.ndarray:
    """How far two ends' axes are from the tangents of one circle through them, radians.

    On a circular arc from ``a`` to ``b`` the chord ``u`` turns from the
    axis at ``a`` by as much as the axis at ``b`` turns from the chord;
    across two parallel curves both axes make the same angle with the chord,
    on opposite sides (an error of twice that angle). 0 where an end has no
    trusted axis (zero).
    """
    th = np.arctan2(t[:, 1], t[:, 0])
    c = np.arctan2(u[:, 1], u[:, 0])
    err = np.abs(_wrap_axis(c - th[e[:, 0]]) - _wrap_axis(th[e[:, 1]] - c))
    trusted = t[e[:, 0]].any(axis=1) & t[e[:, 1]].any(axis=1)
    return np.where(trusted, err, 0.0)


def _turns_too_much(points, nbr, a, b, cos_max) -> bool:
    """Whether going on from ``a``'s kept edges to ``b`` turns by more than the limit."""
    v = points[b] - points[a]
    nv = np.linalg.norm(v)
    for p in nbr[a]:
        w = points[a] - points[p]
        nw = np.linalg.norm(w)
        if nv > 0 and nw > 0 and float(w @ v) < cos_max * nv * nw:
            return True
    return False


# --------------------------------------------------------------------------- Table 1
def _check_edges(n_points, edges, lengths):
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    d = np.asarray(lengths, dtype=np.float64).reshape(-1)
    if d.shape[0] != e.shape[0]:
        raise ValueError(f"lengths has {d.shape[0]} entries for {e.shape[0]} edges")
    if e.size and (e.min() < 0 or e.max() >= n_points):
        raise ValueError(f"edges must index points in [0, {n_points - 1}]")
    return e, d


def greedy_selection(
    n_points: int,
    edges,
    lengths,
    *,
    stop_ratio: float | None = None,
    stop_rule: str = "local",
    capacity=None,
    fixed=None,
    points=None,
) -> np.ndarray:
    """The greedy edge selection of Table 1, optionally with a stopping rule and continuation.

    Edges are visited by increasing length (ties: lower ``i``, then lower
    ``j``); an edge is kept when both its ends have degree < 2, and their
    degrees then grow by one. With the defaults nothing else is checked,
    exactly as in the paper.

    Parameters
    ----------
    n_points : int
    edges : array_like int, shape (E, 2)
        Candidate edges (point index pairs).
    lengths : array_like float, shape (E,)
        Their lengths ``d(x_i, x_j)``.
    stop_ratio : float, optional
        Not in the paper (None: Table 1 exactly). ``"local"`` rule: an edge
        is refused when it is longer than ``stop_ratio`` times the geometric
        mean of its two ends' reference lengths; an end's reference is the
        longest edge Table 1 has already kept there (fixed edges aside), or
        else its shortest candidate edge (among those good continuation
        allows, with ``points``); kept edges longer than
        :data:`LOCAL_CAP` times the median kept length are dropped too.
        ``"median"`` rule: the kept edges longer than ``stop_ratio`` times
        the median kept length are dropped (the rule of earlier releases).
    stop_rule : {"local", "median"}
    capacity : array_like int, shape (N,), optional
        Largest degree of each point (default 2 everywhere).
    fixed : array_like int, shape (F, 2), optional
        Edges kept before the loop (they use up degree and are never
        dropped, and their lengths are never compared); a candidate joining
        two points already joined is skipped.
    points : array_like float, shape (N, 2), optional
        Not in the paper (None: no geometry is used). With the points'
        positions, good continuation: an edge is refused when its chord makes
        more than :data:`CONTINUATION_ANGLE` with the orientation of the
        points (:func:`point_orientations` over :data:`ORIENTATION_RADIUS`
        times :func:`point_spacing`, the spacing along the curves, or the
        plain one when ``fixed`` edges are given; where its coherence
        reaches :data:`MIN_COHERENCE`) at both its ends, when at an
        end that already has kept edges (fixed ones included) it turns by
        more than :data:`TURN_ANGLE` from one of them, or when its ends'
        orientations are not tangent to one circle through them by more
        than :data:`COCIRCULARITY_ANGLE`.

    Returns
    -------
    ndarray int, shape (K,)
        Indices into ``edges`` of the kept candidate edges, in their order of
        insertion (the fixed edges are not included).

    Examples
    --------
    A star centre 0 with three spokes: the two shortest spokes win, then the
    outer points link (Table 1 never stops); with a stopping rule the long
    outer links are refused.

    >>> from anigeo.grouping.graph import greedy_selection
    >>> edges = [(0, 1), (0, 2), (0, 3), (1, 3), (2, 3)]
    >>> greedy_selection(4, edges, [1.0, 1.1, 1.2, 5.0, 5.5]).tolist()
    [0, 1, 3, 4]
    >>> greedy_selection(4, edges, [1.0, 1.1, 1.2, 5.0, 5.5], stop_ratio=2).tolist()
    [0, 1]

    Two rows of points 4 px apart: the short cross link (0, 2) comes first in
    Table 1, good continuation refuses it and the rows stay apart.

    >>> pts = [[0, 0], [0, 10], [4, 0], [4, 10]]
    >>> edges, lengths = [(0, 2), (1, 3), (0, 1), (2, 3)], [4.0, 4.0, 10.0, 10.0]
    >>> greedy_selection(4, edges, lengths).tolist()
    [0, 1, 2, 3]
    >>> greedy_selection(4, edges, lengths, points=pts).tolist()
    [2, 3]
    """
    e, d = _check_edges(n_points, edges, lengths)
    if stop_rule not in STOP_RULES:
        raise ValueError(f"stop_rule must be one of {STOP_RULES}, got {stop_rule!r}")
    cap = np.full(n_points, 2, np.int64) if capacity is None else np.asarray(capacity, np.int64)
    if cap.shape != (n_points,):
        raise ValueError(f"capacity must have shape ({n_points},), got {cap.shape}")
    deg = np.zeros(n_points, dtype=np.int64)
    joined: set[tuple[int, int]] = set()
    nbr: list[list[int]] = [[] for _ in range(n_points)]
    if fixed is not None:
        f, _ = _check_edges(n_points, fixed, np.zeros(len(np.reshape(fixed, (-1, 2)))))
        for a, b in f:
            deg[a] += 1
            deg[b] += 1
            joined.add((min(a, b), max(a, b)))
            nbr[a].append(int(b))
            nbr[b].append(int(a))
        if (deg > cap).any():
            bad = int(np.flatnonzero(deg > cap)[0])
            raise ValueError(f"point {bad} is in {deg[bad]} fixed edges, more than {cap[bad]}")
    lo, hi = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    order = np.lexsort((hi, lo, d))
    cont = points is not None
    if cont:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if pts.shape[0] != n_points:
            raise ValueError(f"points has {pts.shape[0]} rows for {n_points} points")
        # Fragments (fixed edges) mean the points are fragment ends, not
        # samples along curves: their spacing is the plain one.
        crowding = fixed is None or np.size(fixed) == 0
        refused = _continuation_refused(pts, np.stack([lo, hi], axis=1), crowding)
        # The turn between a kept edge (p -> a) and (a -> b) is the angle
        # between their directions: TURN_ANGLE at cosine cos(TURN_ANGLE).
        cos_turn = float(np.cos(np.radians(TURN_ANGLE)))
    local = stop_ratio is not None and stop_rule == "local"
    if local:
        # An end's fallback reference: its shortest candidate edge (that good
        # continuation allows: the 1 px link between two touching curves
        # would otherwise make every edge along them look long).
        nearest = np.full(n_points, np.inf)
        ok = np.isfinite(d) & (lo != hi)
        if cont:
            ok &= ~refused
        np.minimum.at(nearest, lo[ok], d[ok])
        np.minimum.at(nearest, hi[ok], d[ok])
        longest = np.zeros(n_points)
        ratio = float(stop_ratio)
    kept = []
    for k in order:
        a, b = int(lo[k]), int(hi[k])
        if a == b or not np.isfinite(d[k]) or (a, b) in joined:
            continue
        if deg[a] >= cap[a] or deg[b] >= cap[b]:
            continue
        if cont and (
            refused[k]
            or _turns_too_much(pts, nbr, a, b, cos_turn)
            or _turns_too_much(pts, nbr, b, a, cos_turn)
        ):
            continue
        if local:
            ra = longest[a] if longest[a] > 0 else nearest[a]
            rb = longest[b] if longest[b] > 0 else nearest[b]
            if d[k] > ratio * np.sqrt(ra * rb):
                continue
            longest[a] = max(longest[a], d[k])
            longest[b] = max(longest[b], d[k])
        kept.append(k)
        joined.add((a, b))
        deg[a] += 1
        deg[b] += 1
        nbr[a].append(b)
        nbr[b].append(a)
    out = np.asarray(kept, dtype=np.int64)
    if stop_ratio is not None and out.size:
        # Edges come out by increasing length, so cutting the long tail of the
        # kept edges is the same as stopping the loop at that length.
        cap = float(stop_ratio) if stop_rule == "median" else LOCAL_CAP
        out = out[d[out] <= cap * float(np.median(d[out]))]
    return out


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

    Examples
    --------
    >>> from anigeo.grouping.graph import chain_curves
    >>> curves, isolated = chain_curves(6, [(3, 1), (1, 0), (4, 5)])
    >>> [(c.tolist(), closed) for c, closed in curves], isolated.tolist()
    ([([0, 1, 3], False), ([4, 5], False)], [2])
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

    Examples
    --------
    >>> from anigeo.grouping.graph import euclidean_delaunay_edges
    >>> edges, lengths = euclidean_delaunay_edges([[0, 0], [0, 4], [3, 0]])
    >>> edges.tolist(), lengths.tolist()
    ([[0, 1], [0, 2], [1, 2]], [4.0, 3.0, 5.0])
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


# --------------------------------------------------------------------------- merged points
def merge_close_points(points, min_gap: float) -> tuple[np.ndarray, np.ndarray]:
    """Group points closer than ``min_gap`` (chains of such pairs included) into nodes.

    Parameters
    ----------
    points : ndarray float, shape (N, 2)
    min_gap : float
        Pixels.

    Returns
    -------
    node : ndarray int, shape (N,)
        Node of every point; nodes are numbered by their first point.
    first : ndarray int, shape (M,)
        The first (lowest-index) point of every node: its seed. Two nodes'
        first points are at least ``min_gap`` apart.

    Examples
    --------
    >>> from anigeo.grouping.graph import merge_close_points
    >>> node, first = merge_close_points([[0, 0], [5, 5], [0, 0.3], [0, 0.6]], 0.5)
    >>> node.tolist(), first.tolist()
    ([0, 1, 0, 0], [0, 1])
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pts = np.asarray(points, dtype=np.float64)
    n = pts.shape[0]
    pairs = cKDTree(pts).query_pairs(min_gap, output_type="ndarray")
    d = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1) if pairs.size else []
    pairs = pairs[np.asarray(d) < min_gap] if pairs.size else pairs.reshape(0, 2)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    # Renumber the components by their first point, in point order.
    first_of = {}
    for k, c in enumerate(comp.tolist()):
        first_of.setdefault(c, k)
    firsts = sorted(first_of.values())
    rank = {comp[f]: m for m, f in enumerate(firsts)}
    node = np.array([rank[c] for c in comp.tolist()], dtype=np.int64)
    return node, np.asarray(firsts, dtype=np.int64)


def _turn_cost(p, a, b) -> float:
    """0 for a straight passage a -> p -> b, 2 for going back the way it came."""
    u, v = a - p, b - p
    nu, nv = np.linalg.norm(u), np.linalg.norm(v)
    if nu == 0 or nv == 0:
        return 1.0
    return 1.0 + float(u @ v) / (nu * nv)


def split_merged(points, node, node_edges, fixed_member) -> np.ndarray:
    """Hand the edges of merged nodes back to their points, two per point.

    At a node of several points the incident edges are paired into passages
    by good continuation (the pairing with the straightest turns; a fragment
    edge stays with its declared point), and each passage, or lone edge, goes
    to one point of the node.

    Parameters
    ----------
    points : ndarray float, shape (N, 2)
    node : ndarray int, shape (N,)
        From :func:`merge_close_points`.
    node_edges : ndarray int, shape (K, 2)
        Kept edges between nodes (a node of m points may have up to 2m).
    fixed_member : list of (int or None, int or None)
        For every node edge, the point that must carry each of its ends
        (fragments), or None.

    Returns
    -------
    ndarray int, shape (K, 2)
        The same edges between points.

    Examples
    --------
    Points 1 and 2 coincide where two straight curves touch: each curve goes
    straight through its own point.

    >>> import numpy as np
    >>> from anigeo.grouping.graph import split_merged
    >>> pts = np.array([[0, -5], [0, 0], [0, 0.2], [0, 5], [-5, 0], [5, 0]], float)
    >>> node = np.array([0, 1, 1, 2, 3, 4])
    >>> edges = np.array([[0, 1], [1, 2], [1, 3], [1, 4]])  # node 1 has four edges
    >>> split_merged(pts, node, edges, [(None, None)] * 4).tolist()
    [[0, 1], [1, 3], [2, 4], [2, 5]]
    """
    pts = np.asarray(points, dtype=np.float64)
    ne = np.asarray(node_edges, dtype=np.int64).reshape(-1, 2)
    members: dict[int, list[int]] = {}
    for p, m in enumerate(np.asarray(node).tolist()):
        members.setdefault(m, []).append(p)
    first = {m: v[0] for m, v in members.items()}
    out = np.array([[first[a], first[b]] for a, b in ne.tolist()], dtype=np.int64).reshape(-1, 2)
    ends: dict[int, list[tuple[int, int]]] = {}  # node -> [(edge, side)]
    for k, (a, b) in enumerate(ne.tolist()):
        ends.setdefault(a, []).append((k, 0))
        ends.setdefault(b, []).append((k, 1))
    for m, mem in members.items():
        if len(mem) == 1 or m not in ends:
            continue
        inc = ends[m]
        centre = pts[mem].mean(axis=0)
        far = [pts[first[ne[k, 1 - s]]] for k, s in inc]
        pinned = [fixed_member[k][s] for k, s in inc]
        best, best_cost = None, np.inf
        # Every assignment of the incident edges to the node's points, two at
        # most per point; a node has few points and few edges.
        if len(mem) ** len(inc) <= 4096:
            choices = itertools.product(range(len(mem)), repeat=len(inc))
        else:
            choices = iter([tuple(min(t // 2, len(mem) - 1) for t in range(len(inc)))])
        for assign in choices:
            if any(assign.count(q) > 2 for q in range(len(mem))):
                continue
            if any(p is not None and mem[q] != p for q, p in zip(assign, pinned, strict=True)):
                continue
            cost = 0.0
            for q in range(len(mem)):
                mine = [t for t, x in enumerate(assign) if x == q]
                if len(mine) == 2:
                    cost += _turn_cost(centre, far[mine[0]], far[mine[1]])
                elif len(mine) == 1:
                    cost += 1.0  # a passage broken here costs a right-angle turn
            # Ties: fill the lower points first.
            cost += 1e-9 * sum(assign)
            if cost < best_cost:
                best, best_cost = assign, cost
        if best is None:  # pinned ends over capacity cannot happen (checked upstream)
            best = tuple(min(t // 2, len(mem) - 1) for t in range(len(inc)))
        for (k, s), q in zip(inc, best, strict=True):
            out[k, s] = mem[q]
    return out
