"""Splitting of the poor triangles the optimiser leaves with no interior vertex.

Where a part of the domain is about one element wide (a horse's leg under
the medial metric, the gap between two coins), the refinement can leave
triangles whose three vertices all lie on the boundary: an "ear" at a bend
(two boundary edges, an angle of 120-135° between them) or a triangle that
spans the part. The optimiser cannot help them: boundary points only slide
along their curve, and no flip raises the smaller quality of the pair.
After the optimiser, each such triangle with a metric angle below
``EAR_ANGLE`` gets a Steiner point at the midpoint of the interior edge
opposite its largest angle (both triangles of that edge are split in two),
if that angle is at least ``2 EAR_ANGLE`` (halving a sharp corner would make
it worse), and the optimiser runs again to move it. docs/design.md, Meshing, step 8.
"""

from __future__ import annotations

import numpy as np

from ._opt_kernels import neighbours
from .quality import _tri_measures

#: Triangles with all three vertices on the boundary and a metric angle below
#: this (degrees; issue 11's 5th-percentile target) are split.
EAR_ANGLE = 30.0


def split_ears(P: np.ndarray, T: np.ndarray, loops, sampler, angle: float = EAR_ANGLE):
    """Split an interior edge of each poor all-boundary triangle at its midpoint.

    Parameters
    ----------
    P : ndarray, shape (n, 2)
        Points, physical ``(i, j)`` units.
    T : ndarray of int64, shape (m, 3)
        Counter-clockwise triangles.
    loops : list of ndarray int64
        Boundary loops (indices into ``P``); they are unchanged, since the
        new points are interior.
    sampler : callable
        ``points (k, 2) physical -> (h00, h01, h11)``, the metric.
    angle : float
        Degrees: triangles whose smallest metric angle is below it qualify.

    Returns
    -------
    P : ndarray, shape (n + k, 2)
        The points, then the ``k`` midpoints.
    T : ndarray of int64, shape (m + 2k, 3)
        The triangles, each split one replaced by its two halves.
    """
    T = np.asarray(T, dtype=np.int64)
    if len(T) == 0:
        return P, T
    on_b = np.zeros(len(P), dtype=bool)
    for lp in loops:
        on_b[np.asarray(lp, dtype=np.int64)] = True
    _, ang, _ = _tri_measures(P, T, sampler)
    worst = ang.min(axis=1)
    cand = np.flatnonzero(on_b[T].all(axis=1) & (worst < angle))
    if len(cand) == 0:
        return P, T
    n = len(P)
    across = neighbours(T, n)  # the triangle across the edge opposite vertex k
    used = np.zeros(len(T), dtype=bool)
    new_pts, halves, drop = [], [], []
    for t in cand[np.argsort(worst[cand], kind="stable")]:  # worst first: deterministic
        # The split halves the angle opposite the edge: only one of at least
        # 2 EAR_ANGLE (a sharp corner's angle halved would be worse).
        k = int(np.argmax(np.where(across[t] >= 0, ang[t], -1.0)))
        if used[t] or across[t, k] < 0 or ang[t, k] < 2 * angle:
            continue
        s = int(across[t, k])
        if used[s]:
            continue
        used[t] = used[s] = True
        w, a, b = T[t, k], T[t, (k + 1) % 3], T[t, (k + 2) % 3]
        x = int(T[s][(T[s] != a) & (T[s] != b)][0])  # s is (x, b, a) counter-clockwise
        m = n + len(new_pts)
        new_pts.append(0.5 * (P[a] + P[b]))
        halves += [(w, a, m), (w, m, b), (x, b, m), (x, m, a)]
        drop += [t, s]
    if not new_pts:
        return P, T
    keep = np.ones(len(T), dtype=bool)
    keep[drop] = False
    P = np.vstack([P, np.asarray(new_pts)])
    T = np.vstack([T[keep], np.asarray(halves, dtype=np.int64)])
    return P, T
