"""An independent validity test of triangle meshes, written for the property suite.

It shares no code with ``anigeo.meshing.check_triangulation``: it starts from
the triangles alone (the mesh's own ``boundary_loops`` are not trusted),
recovers the boundary from the edges used once, and compares it with the
domain's curves and the ground truth of the case (components and holes known
from how the case was built, not read from the ``Domain``).
"""

from __future__ import annotations

import numpy as np


def _signed_area2(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    a, b, c = points[tris[:, 0]], points[tris[:, 1]], points[tris[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _ring_area(ring: np.ndarray) -> float:
    q = np.roll(ring, -1, axis=0)
    return 0.5 * float(np.sum(ring[:, 0] * q[:, 1] - ring[:, 1] * q[:, 0]))


def point_polyline_distance(pts: np.ndarray, ring: np.ndarray) -> np.ndarray:
    """Distance of each point ``(n, 2)`` to the closed polyline ``ring (m, 2)``."""
    a = ring
    b = np.roll(ring, -1, axis=0)
    ab = b - a
    ll = np.maximum((ab**2).sum(1), 1e-300)
    ap = pts[:, None, :] - a[None]
    t = np.clip((ap * ab[None]).sum(-1) / ll[None], 0, 1)
    d = ap - t[..., None] * ab[None]
    return np.sqrt((d**2).sum(-1)).min(axis=1)


def boundary_loops(tris: np.ndarray) -> tuple[list[np.ndarray], str | None]:
    """Closed loops of the directed edges used by exactly one triangle.

    Returns
    -------
    loops : list of int arrays
    error : str or None
        Why the boundary is not a set of closed loops (a vertex with several
        outgoing boundary edges, an edge with no successor).
    """
    d = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    fwd = {(int(a), int(b)) for a, b in d}
    bnd = [(a, b) for a, b in fwd if (b, a) not in fwd]
    nxt = {}
    for a, b in bnd:
        if a in nxt:
            return [], f"boundary vertex {a} has two outgoing boundary edges (pinched)"
        nxt[a] = b
    loops, seen = [], set()
    for start in sorted(nxt):
        if start in seen:
            continue
        loop, v = [], start
        while v not in seen:
            seen.add(v)
            loop.append(v)
            if v not in nxt:
                return [], f"boundary edge into {v} has no successor (open boundary)"
            v = nxt[v]
        if v != start:
            return [], f"boundary walk from {start} closes at {v}, not at its start"
        loops.append(np.array(loop))
    return loops, None


def check_mesh(
    points,
    triangles,
    curves,
    *,
    area: float,
    n_components: int,
    n_holes: int,
    curve_tol: float,
    area_tol: float,
    contains=None,
) -> dict:
    """Validity of a mesh of a known domain, as ``{property: message or None}``.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
    triangles : ndarray int, shape (M, 3)
    curves : list of ndarray, each (m, 2)
        The domain's boundary curves, same coordinates as ``points``.
    area : float
        The domain's true area.
    n_components, n_holes : int
        Ground truth of the domain's topology.
    curve_tol : float
        Largest distance of a boundary edge (its ends and 9 points along it)
        from the curves: round-off for polygons, the chord tolerance for
        smooth or staircase curves.
    area_tol : float
        Largest ``|mesh area - area|``.
    contains : callable, optional
        ``contains(points) -> bool array``; when given, every triangle's
        centroid must be inside the domain.

    Returns
    -------
    dict
        ``mesh.orientation`` (every triangle counter-clockwise with positive
        area), ``mesh.manifold`` (every edge in at most two triangles, in
        opposite directions), ``mesh.loops`` (edges used once form closed
        loops, one per curve, each lying on one curve within ``curve_tol``),
        ``mesh.area``, ``mesh.euler`` (V - E + F = components - holes, V
        counting the points triangles use), ``mesh.inside`` (centroids).
    """
    P = np.asarray(points, dtype=float)
    T = np.asarray(triangles, dtype=np.int64)
    out = {}
    if T.ndim != 2 or T.shape[1] != 3 or len(T) == 0 or T.min() < 0 or T.max() >= len(P):
        msg = f"triangles of shape {T.shape} do not index the {len(P)} points"
        return dict.fromkeys(("mesh.orientation", "mesh.manifold", "mesh.loops"), msg)
    scale = max(float(np.ptp(P, axis=0).max()), 1e-300)
    a2 = _signed_area2(P, T)
    bad = np.flatnonzero(a2 <= 1e-12 * scale**2)
    out["mesh.orientation"] = (
        f"{bad.size} triangles not counter-clockwise, first {T[bad[0]].tolist()} "
        f"(area {a2[bad[0]] / 2:.3g})"
        if bad.size
        else None
    )
    und = np.sort(np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]]), axis=1)
    ue, cnt = np.unique(und, axis=0, return_counts=True)
    msg = None
    if (cnt > 2).any():
        msg = f"edge {ue[cnt > 2][0].tolist()} is in {cnt[cnt > 2][0]} triangles"
    else:
        d = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
        _, dc = np.unique(d, axis=0, return_counts=True)
        if (dc > 1).any():
            msg = "two triangles run along an edge in the same direction (folded)"
    out["mesh.manifold"] = msg
    loops, err = boundary_loops(T)
    if err is None and len(loops) != len(curves):
        err = f"{len(loops)} boundary loops for {len(curves)} curves"
    if err is None:
        t = np.linspace(0, 1, 11)[:, None, None]
        used_curve = set()
        for lp in loops:
            a, b = P[lp], P[np.roll(lp, -1)]
            samples = (a[None] + t * (b - a)[None]).reshape(-1, 2)
            dist = np.array([point_polyline_distance(samples, c).max() for c in curves])
            k = int(np.argmin(dist))
            if dist[k] > curve_tol:
                err = f"a boundary loop of {len(lp)} points is {dist[k]:.3g} from every curve"
                break
            used_curve.add(k)
        if err is None and len(used_curve) != len(curves):
            err = "two boundary loops lie on the same curve"
    out["mesh.loops"] = err
    total = float(a2.sum() / 2)
    out["mesh.area"] = (
        f"mesh area {total:.6g}, domain {area:.6g} (tol {area_tol:.3g})"
        if not abs(total - area) <= area_tol
        else None
    )
    used = np.unique(T)
    chi = len(used) - len(ue) + len(T)
    want = n_components - n_holes
    out["mesh.euler"] = (
        f"V - E + F = {chi}, expected {want} ({n_components} components, {n_holes} holes)"
        if chi != want
        else None
    )
    if contains is not None:
        cen = P[T].mean(axis=1)
        inside = np.asarray(contains(cen), dtype=bool)
        out["mesh.inside"] = (
            f"{(~inside).sum()} triangle centroids outside the domain, first {cen[~inside][0]}"
            if not inside.all()
            else None
        )
    return out
