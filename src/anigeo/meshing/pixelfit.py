"""Boundary points of a mask mesh fitted to the pixels, within the half-pixel band.

A mask's contour (:meth:`.Domain.from_mask`) passes halfway between inside
and outside pixel centres: the mask says where the wall is only to half a
pixel, and the traced polyline is one curve of that band among many. A mesh
whose boundary points all lie *on* it has chords inscribed in every convex
stretch and circumscribed in every concave one, so it loses area on convex
walls and gains it on concave ones, one-sidedly: on 20 px coins at 8 px
edges the rasterised mesh misses 1.6 % of the mask (IoU 0.984). Shorter
chords would fix that only by crushing the elements next to the wall.

:func:`fit_to_pixels` moves each boundary point that is not an input corner
along the wall's normal so that its two chords, together, cut off as much of
the curve as they add (the signed area between each chord and its
sub-curve, over the chord's length, is that chord's mean offset; the point
moves by the mean of its two chords' offsets), by at most :data:`FIT_BAND`
pixels. That keeps it inside the band: the nearest pixel centre is
``0.5 / √2 ≈ 0.354`` px from the contour (a staircase corner), so a point
moved by less crosses no pixel centre. A move is kept only if its triangles
keep their orientation and their smallest metric angle does not fall by more
than :data:`FIT_ANGLE_DROP` below :data:`FIT_ANGLE_KEEP`, and no other curve
is within :data:`FIT_CLEARANCE`.

Everything here is in pixel units (docs/design.md, Meshing, "Boundary fit").
"""

from __future__ import annotations

import numpy as np

__all__ = ["FIT_BAND", "fit_to_pixels"]

#: Largest move of a boundary point across its contour, pixels: inside the
#: half-pixel band (a pixel centre is at least 0.354 px from the contour, at
#: a staircase corner).
FIT_BAND = 0.35
#: A move may lower the smallest metric angle of a triangle by this many
#: degrees at most, unless it stays above :data:`FIT_ANGLE_KEEP` (the fit is
#: about area, not worth a worse element).
FIT_ANGLE_DROP = 1.0
FIT_ANGLE_KEEP = 30.0
#: Pixels another boundary curve must keep from a point for it to move (two
#: contours of a mask meet within a pixel where components touch diagonally).
FIT_CLEARANCE = 1.0


def _offsets(curve, s0, s1, a, b) -> float:
    """Mean offset (pixels) of ``curve`` between arc lengths ``s0`` and ``s1`` from chord ``a b``.

    Positive where the curve lies to the right of ``a → b``: outside the
    domain, which is on the curve's left. The integral of the offset along
    the chord's direction (the signed area between chord and sub-curve)
    divided by the chord's length.
    """
    L = curve.length
    cum = curve.vertex_params
    m = len(cum)
    s0 %= L
    span = (s1 - s0) % L
    # The vertices strictly inside the arc, in order (it may wrap past s = 0).
    i0 = int(np.searchsorted(cum, s0, side="right"))
    i1 = int(np.searchsorted(cum, s0 + span, side="left"))
    idx = np.arange(i0, i1)
    if s0 + span > L:
        idx = np.concatenate([idx[idx < m], np.arange(0, np.searchsorted(cum, s0 + span - L))])
    pts = np.vstack([a, curve.points[idx % m], b])
    u = b - a
    c = float(np.hypot(*u))
    if c <= 1e-12:
        return 0.0
    u = u / c
    right = np.array([u[1], -u[0]])  # (i, j) with i down: the right of u
    w = pts - a
    t = w @ u
    d = w @ right
    return float(np.sum(np.diff(t) * (d[1:] + d[:-1]) / 2) / c)


def _judge(P, T, sampler):
    """Smallest metric angle (degrees) and signed double area of each triangle of ``T``."""
    from .quality import _tri_measures

    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    return _tri_measures(P, T, sampler)[1].min(axis=1), area2


def fit_to_pixels(P, T, loops, curves, corners, sampler, shape) -> tuple[np.ndarray, int]:
    """Boundary points of a mask mesh moved across their contours to balance the chords' area.

    Parameters
    ----------
    P : ndarray float64, shape (n, 2)
        Mesh points, pixel units.
    T : ndarray int64, shape (t, 3)
        Triangles, counter-clockwise as :meth:`.Mesh.check` wants them.
    loops : list of ndarray int64
        Boundary point indices of each curve in order along it
        (``loops[k]`` on ``curves[k]``).
    curves : list of BoundaryCurve
        The mask's contours (:meth:`.Domain.from_mask`), pixel units.
    corners : ndarray float64, shape (c, 2)
        Points that must not move (input corners), pixel units.
    sampler : callable
        Maps points (k, 2), pixel units, to the metric ``(h00, h01, h11)``,
        each (k,): the angles are judged in the metric.
    shape : (int, int)
        The grid: points stay within half a pixel of its pixel centres.

    Returns
    -------
    (ndarray float64 (n, 2), int)
        The points (a copy) and how many moved.
    """
    from scipy.spatial import cKDTree

    from .optimise import _arc_lengths

    P = np.array(P, dtype=np.float64)
    T = np.asarray(T, dtype=np.int64)
    if not len(loops) or not len(T):
        return P, 0
    fixed = np.zeros(len(P), dtype=bool)
    if len(corners):
        # A corner is a mesh point to round-off.
        for h in cKDTree(P).query_ball_point(np.asarray(corners, float).reshape(-1, 2), 1e-9):
            fixed[h] = True
    target = P.copy()
    move = np.zeros(len(P), dtype=bool)
    # All curves' vertices in one tree, each with its curve: a point is held
    # when a vertex of another curve lies within FIT_CLEARANCE.
    tree = cKDTree(np.concatenate([c.points for c in curves]))
    owner = np.repeat(np.arange(len(curves)), [len(c.points) for c in curves])
    for k, lp in enumerate(loops):
        lp = np.asarray(lp, dtype=np.int64)
        if k >= len(curves) or len(lp) < 3:
            continue
        cv = curves[k]
        # (strictly closer than FIT_CLEARANCE: the ball includes its radius)
        near = tree.query_ball_point(P[lp], np.nextafter(FIT_CLEARANCE, 0.0))
        crowded = [bool((owner[hits] != k).any()) if hits else False for hits in near]
        s = _arc_lengths(cv, P[lp])
        off = np.array(
            [
                _offsets(cv, s[i], s[(i + 1) % len(lp)], P[lp[i]], P[lp[(i + 1) % len(lp)]])
                for i in range(len(lp))
            ]
        )
        for i, v in enumerate(lp):
            if fixed[v]:
                continue
            a, b = lp[i - 1], lp[(i + 1) % len(lp)]
            # Outward normal at v: the right of the boundary's direction a → b.
            u = P[b] - P[a]
            n = np.hypot(*u)
            if n <= 1e-12:
                continue
            right = np.array([u[1], -u[0]]) / n
            delta = float(np.clip((off[i - 1] + off[i]) / 2, -FIT_BAND, FIT_BAND))
            if abs(delta) < 1e-6:
                continue
            if crowded[i]:
                continue
            target[v] = P[v] + delta * right
            move[v] = True
    # The grid's border is a wall with no pixel beyond it: stay on the grid.
    np.clip(target[:, 0], -0.5, shape[0] - 0.5, out=target[:, 0])
    np.clip(target[:, 1], -0.5, shape[1] - 0.5, out=target[:, 1])
    # Jacobi: every move is judged against its neighbours' moves, then kept or undone.
    out = np.where(move[:, None], target, P)
    ang0, area0 = _judge(P, T, sampler)
    for _ in range(3):
        ang1, area1 = _judge(out, T, sampler)
        bad = (np.sign(area1) != np.sign(area0)) | (np.abs(area1) < 1e-12)
        bad |= (ang1 < ang0 - FIT_ANGLE_DROP) & (ang1 < FIT_ANGLE_KEEP)
        if not bad.any():
            break
        undo = np.unique(T[bad].ravel())
        undo = undo[move[undo]]
        if not undo.size:
            break
        out[undo] = P[undo]
        move[undo] = False
    return out, int(move.sum())
