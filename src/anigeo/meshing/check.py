"""Validity of a triangulation of a polygon with holes (docs/design.md, Meshing).

:func:`check_triangulation` is the one test every mesh passes before it is
returned, and the repair (:mod:`._cdt`) raises :class:`MeshError` from here.
"""

from __future__ import annotations

import numpy as np

from ._check_kernels import edges_and_euler_hold
from .domain import signed_area

__all__ = ["MeshError", "check_triangulation"]


class MeshError(ValueError):
    """A triangulation fails the validity checks of :func:`check_triangulation`.

    A ``ValueError``, so that callers catching bad input catch it too.

    Examples
    --------
    >>> from anigeo.meshing import MeshError
    >>> issubclass(MeshError, ValueError)
    True
    """


def _tri_area2(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    a, b, c = points[tris[:, 0]], points[tris[:, 1]], points[tris[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _area_gap(pts, loops, a2):
    """``(mesh area, boundary polygon's area, whether they differ)``."""
    poly_area = sum(signed_area(pts[np.asarray(lp)]) for lp in loops)
    area = a2.sum() / 2.0
    return area, poly_area, abs(area - poly_area) > 1e-9 * max(abs(poly_area), 1e-300)


def _fast_pass(pts, t, loops, a2) -> bool:
    """Whether every condition after orientation holds, by the sort-free kernel.

    False also when the loops are not plain index arrays in range: the NumPy
    statement below then decides (and names the failure).
    """
    n = len(pts)
    lps = [np.asarray(lp) for lp in loops]
    if any(lp.ndim != 1 or lp.size == 0 or lp.dtype.kind not in "iu" for lp in lps):
        return False
    if lps:
        ba = np.concatenate(lps).astype(np.int64)
        if ba.min() < 0 or ba.max() >= n:
            return False
        bb = np.concatenate([np.roll(lp, -1) for lp in lps]).astype(np.int64)
        first = np.array([lp[0] for lp in lps], dtype=np.int64)
    else:
        ba = bb = first = np.empty(0, np.int64)
    tt = np.ascontiguousarray(t, dtype=np.int64)
    return edges_and_euler_hold(tt, n, ba, bb, first) and not _area_gap(pts, loops, a2)[2]


def check_triangulation(points, triangles, loops) -> None:
    """Raise :class:`MeshError` unless ``triangles`` triangulate the polygon of ``loops``.

    Conditions (docs/design.md, Meshing): every triangle counter-clockwise
    with positive area; every directed edge used once; every interior edge used in both directions;
    the edges used once are exactly the consecutive pairs of the loops, in the
    loops' direction; every point used; total area equal to the polygon's;
    Euler characteristic ``2 - (number of loops)`` per connected component.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
    triangles : ndarray int, shape (M, 3)
    loops : list of int arrays
        Boundary loops (point indices), domain on the left.

    Raises
    ------
    MeshError
        Naming the first failed condition.

    Examples
    --------
    Two triangles of the unit square pass; one of them alone leaves a
    boundary edge out:

    >>> import numpy as np
    >>> from anigeo.meshing import MeshError, check_triangulation
    >>> P = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]])
    >>> square = [np.array([0, 3, 2, 1])]
    >>> check_triangulation(P, np.array([[0, 3, 2], [0, 2, 1]]), square)
    >>> try:
    ...     check_triangulation(P, np.array([[0, 3, 2]]), square)
    ... except MeshError as exc:
    ...     print(exc)
    edge (2, 0) bounds one triangle but is not a boundary edge
    """
    pts = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles)
    n = len(pts)
    if t.ndim != 2 or t.shape[1] != 3 or len(t) == 0:
        raise MeshError(f"triangles must have shape (M, 3) with M >= 1, got {t.shape}")
    if t.min() < 0 or t.max() >= n:
        raise MeshError("triangles reference points out of range")
    scale = max(float(np.ptp(pts, axis=0).max()), 1e-300)
    a2 = _tri_area2(pts, t)
    bad = np.flatnonzero(a2 <= 1e-14 * scale * scale)
    if bad.size:
        k = int(bad[0])
        raise MeshError(f"triangle {k} {tuple(t[k])} is not counter-clockwise (area {a2[k] / 2:g})")
    if _fast_pass(pts, t, loops, a2):
        return
    d = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]).astype(np.int64)
    key = d[:, 0] * n + d[:, 1]
    uk, cnt = np.unique(key, return_counts=True)
    if (cnt > 1).any():
        k = int(uk[cnt > 1][0])
        raise MeshError(f"directed edge {(k // n, k % n)} is used by two triangles (overlap)")
    rkey = d[:, 1] * n + d[:, 0]
    single = key[~np.isin(rkey, key)]
    bnd = [np.stack([np.asarray(lp), np.roll(np.asarray(lp), -1)], axis=1) for lp in loops]
    bnd = np.concatenate(bnd).astype(np.int64) if bnd else np.empty((0, 2), np.int64)
    bkey = bnd[:, 0] * n + bnd[:, 1]
    extra = np.setdiff1d(single, bkey)
    if extra.size:
        k = int(extra[0])
        raise MeshError(f"edge {(k // n, k % n)} bounds one triangle but is not a boundary edge")
    missing = np.setdiff1d(bkey, single)
    if missing.size:
        k = int(missing[0])
        raise MeshError(f"boundary edge {(k // n, k % n)} is not an edge of the mesh")
    used = np.zeros(n, dtype=bool)
    used[t.ravel()] = True
    if not used.all():
        k = int(np.flatnonzero(~used)[0])
        raise MeshError(f"point {k} is not a vertex of any triangle")
    area, poly_area, differs = _area_gap(pts, loops, a2)
    if differs:
        raise MeshError(
            f"mesh area {area:.12g} differs from the boundary polygon's {poly_area:.12g}"
        )
    # Euler characteristic per component: V - E + F = 2 - (loops of the component).
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    und = np.unique(np.sort(d, axis=1), axis=0)
    g = coo_matrix((np.ones(len(und)), (und[:, 0], und[:, 1])), shape=(n, n))
    ncomp, comp = connected_components(g, directed=False)
    v_c = np.bincount(comp, minlength=ncomp)
    e_c = np.bincount(comp[und[:, 0]], minlength=ncomp)
    f_c = np.bincount(comp[t[:, 0]], minlength=ncomp)
    l_c = np.bincount([comp[int(np.asarray(lp)[0])] for lp in loops], minlength=ncomp)
    chi = v_c - e_c + f_c
    bad = np.flatnonzero(chi != 2 - l_c)
    if bad.size:
        c = int(bad[0])
        raise MeshError(
            f"component {c} has Euler characteristic {chi[c]}, expected {2 - l_c[c]} "
            f"for {l_c[c]} boundary loop(s)"
        )
