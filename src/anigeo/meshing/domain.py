"""Planar domains for meshing: a raster mask for the marching and exact boundary curves.

A :class:`Domain` holds two views of the same region (docs/design.md, Meshing):

- ``mask``, a boolean pixel mask that the fast marching may enter;
- ``curves``, the ordered boundary curves (closed polylines, holes included),
  on which the mesher puts its boundary seeds.

Orientation convention: in the ``(i, j)`` axes, with the signed area
``½ Σ (p_i q_j - p_j q_i)`` (the orientation used for triangles), outer
boundaries have positive area and holes negative, so the domain always lies
to the left of a curve. A mesh's boundary edges then run the same way as the
curves, and its triangles are counter-clockwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import as_bool_mask, grid_spacing, keyword_only

__all__ = ["Domain", "BoundaryCurve", "signed_area"]


def signed_area(ring: np.ndarray) -> float:
    """Signed area of a closed polyline ``(m, 2)`` (first point not repeated).

    Positive when counter-clockwise in the ``(i, j)`` axes, i.e. when
    ``½ Σ (p_i q_j - p_j q_i) > 0`` over consecutive points ``p, q``.
    """
    p = np.asarray(ring, dtype=np.float64)
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]))


def _points_in_ring(points: np.ndarray, ring: np.ndarray) -> np.ndarray:
    """Crossing-number test of ``points (n, 2)`` against one closed ring ``(m, 2)``."""
    from matplotlib.path import Path as MplPath

    return MplPath(ring, closed=False).contains_points(points, radius=0.0)


@dataclass(eq=False)
class BoundaryCurve:
    """One closed boundary curve of a domain, in pixel units.

    Attributes
    ----------
    points : ndarray float64, shape (m, 2)
        Vertices ``(i, j)`` in pixel units, in order, first not repeated;
        oriented with the domain on the left.
    corners : ndarray int64, shape (c,)
        Indices of vertices that must be mesh points (all vertices of a
        polygon; none for a mask contour, whose staircase vertices are not
        features).
    is_hole : bool
        Whether the curve bounds a hole (negative signed area).
    component : int
        Index of the outer curve of the connected component it belongs to.
    raster : bool
        Whether the curve is a mask contour (:meth:`Domain.from_mask`), whose
        staircase is the raster's: the mesher holds its chords to the shape
        the staircase steps around (docs/design.md, Meshing, "Boundary
        chords"), not to the vertices.

    Examples
    --------
    >>> from anigeo import Domain
    >>> c = Domain.from_polygons([[(0, 0), (0, 10), (10, 10), (10, 0)]], (11, 11)).curves[0]
    >>> c.points.tolist()  # re-oriented: the domain on the left
    [[10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [0.0, 0.0]]
    >>> c.length, c.vertex_params.tolist(), c.at(15.0).tolist()
    (40.0, [0.0, 10.0, 20.0, 30.0], [5.0, 10.0])
    """

    points: np.ndarray
    corners: np.ndarray
    is_hole: bool
    component: int = 0
    raster: bool = False
    _cum: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        seg = np.roll(self.points, -1, axis=0) - self.points
        self._cum = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])

    @property
    def length(self) -> float:
        """Perimeter in pixel units."""
        return float(self._cum[-1])

    @property
    def vertex_params(self) -> np.ndarray:
        """Arc-length parameter of each vertex, shape (m,), pixel units."""
        return self._cum[:-1].copy()

    def at(self, s) -> np.ndarray:
        """Points at arc-length parameters ``s`` (pixel units, taken modulo the length).

        Returns
        -------
        ndarray float64, shape (len(s), 2) (or (2,) for a scalar)
        """
        s_arr = np.atleast_1d(np.asarray(s, dtype=np.float64)) % self.length
        k = np.clip(np.searchsorted(self._cum, s_arr, side="right") - 1, 0, len(self.points) - 1)
        seg_len = self._cum[k + 1] - self._cum[k]
        t = np.where(seg_len > 0, (s_arr - self._cum[k]) / np.where(seg_len > 0, seg_len, 1), 0)
        p = self.points[k]
        q = self.points[(k + 1) % len(self.points)]
        out = p + t[:, None] * (q - p)
        return out[0] if np.ndim(s) == 0 else out


class Domain:
    """A planar domain: boolean mask for the marching plus boundary curves.

    Build it with :meth:`from_mask` or :meth:`from_polygons`.

    Attributes
    ----------
    mask : ndarray bool, shape (n0, n1)
        Pixels the fast marching may enter.
    shape : (int, int)
    spacing : float
        Physical size of a pixel; public coordinates are ``(i, j) · spacing``.
    curves : list of BoundaryCurve
        Boundary curves in pixel units, domain on the left.
    kind : str
        ``"mask"`` or ``"polygons"``.

    Examples
    --------
    A square with a square hole, on a 40 x 40 grid of unit pixels:

    >>> import numpy as np
    >>> from anigeo import Domain
    >>> ring = np.zeros((40, 40), bool)
    >>> ring[5:35, 5:35] = True
    >>> ring[15:25, 15:25] = False
    >>> d = Domain.from_mask(ring)
    >>> d
    Domain(kind='mask', shape=(40, 40), components=1, holes=1, area=800)
    >>> d.orientations().tolist()
    [1, -1]
    """

    def __init__(self, mask: np.ndarray, curves: list[BoundaryCurve], spacing: float, kind: str):
        self.mask = mask
        self.curves = curves
        self.spacing = float(spacing)
        self.kind = kind

    # ------------------------------------------------------------------ builders
    @classmethod
    @keyword_only("spacing", after=2)
    def from_mask(cls, mask, *, spacing: float = 1.0) -> Domain:
        """Domain of the True pixels of a mask; boundaries are subpixel contours.

        The curves are the 0.5 level lines of the mask (scikit-image
        ``find_contours`` on the zero-padded mask), so they pass halfway
        between inside and outside pixel centres and every curve is closed.
        Pixels touching only diagonally belong to different components (the
        contour separates them).

        Parameters
        ----------
        mask : array_like of bool (or 0/1 integers), shape (n0, n1)
        spacing : float
            Physical pixel size (> 0), keyword-only (positional use still
            works in this release, with a :class:`DeprecationWarning`).

        Raises
        ------
        ValueError
            Empty mask, wrong shape or dtype, bad spacing.

        Examples
        --------
        >>> import numpy as np
        >>> from anigeo import Domain
        >>> mask = np.zeros((40, 40), bool)
        >>> mask[10:30, 5:35] = True
        >>> d = Domain.from_mask(mask, spacing=0.5)
        >>> d.kind, d.n_components, d.n_holes, d.area  # 20 x 30 px, corners cut
        ('mask', 1, 0, 149.875)
        """
        from skimage.measure import find_contours

        m = _check_mask(mask)
        h = grid_spacing(spacing)
        padded = np.pad(m, 1).astype(np.float64)
        curves = []
        for c in find_contours(padded, 0.5):
            pts = c[:-1] - 1.0 if np.allclose(c[0], c[-1]) else c - 1.0
            pts = _dedupe_ring(pts)
            if len(pts) < 3 or abs(signed_area(pts)) < 1e-9:
                continue
            curves.append(pts)
        if not curves:
            raise ValueError("mask has no boundary curve (empty or degenerate mask)")
        out = cls(m, _orient_and_nest(curves, corners=False), h, "mask")
        for c in out.curves:
            c.raster = True
        return out

    @classmethod
    @keyword_only("spacing", after=3)
    def from_polygons(cls, rings, shape, *, spacing: float = 1.0, smooth=()) -> Domain:
        """Domain bounded by polygons with exact straight edges and corners.

        Parameters
        ----------
        rings : sequence of array_like, each shape (m, 2), m >= 3
            Closed polygons (first vertex not repeated) with vertices in
            physical ``(i, j) · spacing`` coordinates. Nesting decides the
            role (even-odd rule): a ring inside an odd number of others is a
            hole. Orientation of the input does not matter.
        shape : (int, int)
            Grid shape ``(n0, n1)`` of the marching; vertices must lie in
            ``[0, (n0-1) h] x [0, (n1-1) h]``.
        spacing : float
            Physical pixel size ``h``, keyword-only (positional use still
            works in this release, with a :class:`DeprecationWarning`).
        smooth : sequence of int, optional
            Indices of rings that are fine polylines standing for smooth
            curves (a circle, say): their vertices are not forced to be mesh
            points; the mesher places points on them as it needs.

        Raises
        ------
        ValueError
            A ring with fewer than 3 distinct vertices, non-finite vertices,
            zero area or vertices off the grid; a ring that crosses or touches
            itself or doubles back along an edge; two rings that cross, touch
            (a shared point, within ``TOUCH_TOL`` pixels) or repeat each other.
            The message names the ring index and the edges.

        Notes
        -----
        The marching mask holds the pixels whose centre is inside or on the
        boundary (the same pixels as scikit-image's ``draw.polygon``, by a numba
        scanline) plus the nearest pixel of every boundary point, so that
        any point of the boundary can be a seed. Every polygon vertex becomes a
        mesh point.

        Examples
        --------
        The unit square less a triangle, on a 41 x 41 grid (``h = 1/40``):

        >>> from anigeo import Domain
        >>> square = [(0, 0), (0, 1), (1, 1), (1, 0)]
        >>> hole = [(0.25, 0.25), (0.5, 0.75), (0.75, 0.25)]
        >>> d = Domain.from_polygons([square, hole], (41, 41), spacing=1 / 40)
        >>> d.n_holes, round(d.area, 4), [len(c.corners) for c in d.curves]
        (1, 0.875, [4, 3])
        """
        from ._domain_kernels import toggle_polygon

        h = grid_spacing(spacing)
        try:
            n0, n1 = (int(v) for v in shape)
        except (TypeError, ValueError):
            raise TypeError(f"shape must be a pair of integers, got {shape!r}") from None
        if n0 < 2 or n1 < 2:
            raise ValueError(f"shape must be at least (2, 2), got {shape!r}")
        if isinstance(rings, np.ndarray) and rings.ndim == 2:
            rings = [rings]
        px_rings = []
        for r, ring in enumerate(rings):
            a = np.asarray(ring, dtype=np.float64)
            if a.ndim != 2 or a.shape[1] != 2:
                raise ValueError(f"rings[{r}] must have shape (m, 2), got {a.shape}")
            if not np.isfinite(a).all():
                raise ValueError(f"rings[{r}] has non-finite vertices")
            a = a / h
            if len(a) > 1 and np.allclose(a[0], a[-1]):
                a = a[:-1]
            # A user's collinear vertices are kept: every polygon vertex is a mesh point.
            a = _dedupe_ring(a, drop_collinear=False)
            if len(a) < 3:
                raise ValueError(f"rings[{r}] needs at least 3 distinct vertices")
            if abs(signed_area(a)) < 1e-9:
                hit = _first_contact([a])  # a bowtie's lobes can cancel: say it crosses
                if hit is not None and hit[0] == "cross":
                    raise ValueError(
                        f"rings[{r}] crosses itself (edge {hit[1][1]} and edge "
                        f"{hit[2][1]}); a ring must be simple"
                    )
                raise ValueError(f"rings[{r}] has zero area")
            tol = 1e-9
            off = (a[:, 0] < -tol) | (a[:, 0] > n0 - 1 + tol) | (a[:, 1] < -tol)
            off |= a[:, 1] > n1 - 1 + tol
            if off.any():
                k = int(np.flatnonzero(off)[0])
                raise ValueError(
                    f"rings[{r}][{k}] = {tuple(a[k] * h)} lies outside the grid "
                    f"[0, {(n0 - 1) * h:g}] x [0, {(n1 - 1) * h:g}]"
                )
            a[:, 0] = np.clip(a[:, 0], 0, n0 - 1)
            a[:, 1] = np.clip(a[:, 1], 0, n1 - 1)
            px_rings.append(a)
        if not px_rings:
            raise ValueError("rings is empty: give at least one polygon")
        _check_simple(px_rings)
        mask = np.zeros((n0, n1), dtype=bool)
        for a in px_rings:
            toggle_polygon(np.ascontiguousarray(a), mask)
        smooth_set = {int(k) for k in smooth}
        bad = [k for k in smooth_set if not 0 <= k < len(px_rings)]
        if bad:
            raise ValueError(f"smooth index {bad[0]} is not a ring index (0..{len(px_rings) - 1})")
        curves = _orient_and_nest(px_rings, corners=True)
        for k in smooth_set:
            curves[k].corners = np.empty(0, dtype=np.int64)
        _mark_boundary_pixels(mask, curves)
        return cls(mask, curves, h, "polygons")

    # ------------------------------------------------------------------ queries
    @property
    def shape(self) -> tuple[int, int]:
        """Grid shape ``(n0, n1)``.

        Examples
        --------
        >>> _example().shape
        (40, 40)
        """
        return self.mask.shape

    @property
    def n_holes(self) -> int:
        """Number of hole curves.

        Examples
        --------
        >>> _example().n_holes
        1
        """
        return sum(c.is_hole for c in self.curves)

    @property
    def n_components(self) -> int:
        """Number of connected components (outer curves).

        Examples
        --------
        >>> _example().n_components
        1
        """
        return sum(not c.is_hole for c in self.curves)

    def boundary_curves(self) -> list[np.ndarray]:
        """Boundary curves in physical ``(i, j) · spacing`` coordinates, domain on the left.

        Returns
        -------
        list of ndarray float64, each shape (m, 2)

        Examples
        --------
        >>> [len(c) for c in _example().boundary_curves()]  # the contours' corners cut
        [8, 8]
        """
        return [c.points * self.spacing for c in self.curves]

    def orientations(self) -> np.ndarray:
        """+1 for each outer curve (counter-clockwise), -1 for each hole (clockwise).

        Examples
        --------
        >>> _example().orientations().tolist()
        [1, -1]
        """
        return np.array([-1 if c.is_hole else 1 for c in self.curves], dtype=np.int64)

    @property
    def area(self) -> float:
        """Area enclosed by the boundary curves, physical units squared.

        Examples
        --------
        >>> _example().area  # 30 x 30 less 10 x 10, less the contours' cut corners
        800.0
        """
        return sum(signed_area(c.points) for c in self.curves) * self.spacing**2

    def contains(self, points) -> np.ndarray:
        """Whether points lie inside the domain (even-odd rule on the curves).

        Parameters
        ----------
        points : array_like, shape (n, 2) or (2,)
            Physical ``(i, j) · spacing`` coordinates.

        Returns
        -------
        ndarray bool, shape (n,) (or a bool for one point)

        Examples
        --------
        >>> d = _example()
        >>> d.contains([10.0, 10.0]), d.contains([[20.0, 20.0], [2.0, 2.0]]).tolist()
        (True, [False, False])
        """
        p = np.asarray(points, dtype=np.float64)
        single = p.ndim == 1
        p = np.atleast_2d(p) / self.spacing
        inside = np.zeros(len(p), dtype=bool)
        for c in self.curves:
            inside ^= _points_in_ring(p, c.points)
        return bool(inside[0]) if single else inside

    def __repr__(self) -> str:
        return (
            f"Domain(kind={self.kind!r}, shape={self.shape}, components={self.n_components}, "
            f"holes={self.n_holes}, area={self.area:.6g})"
        )


# ---------------------------------------------------------------------- helpers
def _example() -> Domain:
    # A 30 x 30 square with a 10 x 10 hole on a 40 x 40 grid, for the examples above.
    m = np.zeros((40, 40), bool)
    m[5:35, 5:35] = True
    m[15:25, 15:25] = False
    return Domain.from_mask(m)


def _mark_boundary_pixels(mask: np.ndarray, curves) -> None:
    """Make every boundary point a valid seed: its nearest pixel joins ``mask`` (in place)."""
    n0, n1 = mask.shape
    for c in curves:
        p = np.rint(c.at(np.arange(0.0, c.length, 0.1))).astype(np.int64)
        mask[np.clip(p[:, 0], 0, n0 - 1), np.clip(p[:, 1], 0, n1 - 1)] = True


def _check_mask(mask) -> np.ndarray:
    m = as_bool_mask(mask, "mask")
    if not m.any():
        raise ValueError("mask is empty (no True pixel)")
    return m


def _dedupe_ring(pts: np.ndarray, drop_collinear: bool = True) -> np.ndarray:
    """Drop consecutive (and closing) duplicate vertices and, optionally, collinear midpoints."""
    pts = np.asarray(pts, dtype=np.float64)
    if len(pts) == 0:
        return pts
    keep = np.ones(len(pts), dtype=bool)
    nxt = np.roll(pts, -1, axis=0)
    keep &= np.hypot(*(nxt - pts).T) > 1e-9
    pts = pts[keep]
    if len(pts) < 3 or not drop_collinear:
        return pts
    # Collinear middle points carry no shape; removing them keeps curves short.
    prv, nxt = np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0)
    cross = (pts - prv)[:, 0] * (nxt - pts)[:, 1] - (pts - prv)[:, 1] * (nxt - pts)[:, 0]
    dot = np.sum((pts - prv) * (nxt - pts), axis=1)
    straight = (np.abs(cross) < 1e-12) & (dot > 0)
    return pts[~straight] if (~straight).sum() >= 3 else pts


def _orient_and_nest(rings: list[np.ndarray], corners: bool) -> list[BoundaryCurve]:
    """Classify rings by nesting depth (even: outer, odd: hole) and orient them."""
    n = len(rings)
    depth = np.zeros(n, dtype=np.int64)
    parent = -np.ones(n, dtype=np.int64)
    areas = np.array([abs(signed_area(r)) for r in rings])
    for a in range(n):
        probe = _interior_probe(rings[a])
        best = None
        for b in range(n):
            if a != b and _points_in_ring(probe[None], rings[b])[0]:
                depth[a] += 1
                if best is None or areas[b] < areas[best]:
                    best = b
        if best is not None:
            parent[a] = best
    curves = []
    for a, r in enumerate(rings):
        hole = bool(depth[a] % 2)
        sa = signed_area(r)
        pts = r if (sa > 0) != hole else r[::-1].copy()
        # The component of a hole is its smallest enclosing ring (an outer one).
        comp = a if not hole else int(parent[a])
        cor = np.arange(len(pts), dtype=np.int64) if corners else np.empty(0, dtype=np.int64)
        curves.append(BoundaryCurve(np.ascontiguousarray(pts), cor, hole, comp))
    # Renumber components 0..k-1 in curve order of the outer rings.
    outer_ids = {c.component for c in curves if not c.is_hole}
    remap = {old: k for k, old in enumerate(sorted(outer_ids))}
    for c in curves:
        c.component = remap.get(c.component, 0)
    return curves


def _interior_probe(ring: np.ndarray) -> np.ndarray:
    """A point just beside the ring's first edge (not on any other ring, for nesting tests)."""
    p, q = ring[0], ring[1]
    mid = 0.5 * (p + q)
    d = q - p
    nrm = np.array([-d[1], d[0]]) / max(np.hypot(*d), 1e-300)
    # A point on the ring itself is ambiguous for containment in others: step off by a
    # hair to the side that is inside this ring.
    sgn = 1.0 if signed_area(ring) > 0 else -1.0
    return mid + sgn * 1e-6 * nrm


#: Distance (pixels) below which two boundary segments count as touching.
TOUCH_TOL = 1e-9

#: Candidate segment pairs tested at once (bounds the memory of the test).
_PAIR_CHUNK = 1 << 20


def _check_simple(rings: list[np.ndarray]) -> None:
    """Reject rings that cross or touch themselves or each other, or repeat another.

    Raises
    ------
    ValueError
        Naming the ring(s) and edge(s): ``rings[r]`` doubles back, crosses or
        touches itself, or crosses, touches or duplicates ``rings[s]``.
    """
    keys = {}
    for r, a in enumerate(rings):
        key = np.round(a[np.lexsort(a.T[::-1])], 9).tobytes()  # vertex set, any start/direction
        if key in keys:
            raise ValueError(f"rings[{r}] duplicates rings[{keys[key]}]; rings must be disjoint")
        keys[key] = r
    hit = _first_contact(rings)
    if hit is None:
        return
    kind, (r1, e1), (r2, e2) = hit
    if kind == "back":
        raise ValueError(f"rings[{r1}] doubles back on itself at vertex {e2} (edges {e1}, {e2})")
    if r1 == r2:
        raise ValueError(
            f"rings[{r1}] {kind}es itself (edge {e1} and edge {e2}); a ring must be simple"
        )
    raise ValueError(
        f"rings[{r1}] {kind}es rings[{r2}] (edge {e1} of rings[{r1}] and edge {e2} of "
        f"rings[{r2}]); rings must be disjoint"
    )


def _first_contact(rings: list[np.ndarray]):
    """First pair of boundary segments that meet other than at a shared ring vertex.

    Returns ``None`` or ``(kind, (ring, edge), (ring, edge))`` with kind
    ``"cross"`` (a proper crossing), ``"touch"`` (within :data:`TOUCH_TOL`:
    a vertex on a segment, an overlap, a shared point) or ``"back"`` (two
    consecutive edges of a ring overlap: a spike).

    A sweep along ``i`` lists the pairs whose bounding boxes overlap, which
    are tested vectorised in chunks: about ``O(E log E + pairs)`` work, not a
    Python loop per pair, so rings of many thousand vertices stay cheap.
    """
    p1 = np.concatenate(rings)
    p2 = np.concatenate([np.roll(a, -1, axis=0) for a in rings])
    sizes = np.array([len(a) for a in rings])
    ring = np.repeat(np.arange(len(rings)), sizes)
    first = np.repeat(np.cumsum(sizes) - sizes, sizes)
    edge = np.arange(len(p1)) - first
    nxt = first + (edge + 1) % sizes[ring]
    tol = TOUCH_TOL
    # Spikes: a vertex where the ring turns back along its incoming edge.
    u, v = p2 - p1, p2[nxt] - p1[nxt]
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    back = (np.abs(cross) <= tol * np.hypot(*u.T) * np.hypot(*v.T)) & (np.sum(u * v, 1) < 0)
    if back.any():
        k = int(np.flatnonzero(back)[0])
        return "back", (int(ring[k]), int(edge[k])), (int(ring[k]), int(edge[nxt[k]]))
    lo, hi = np.minimum(p1, p2) - tol, np.maximum(p1, p2) + tol
    order = np.argsort(lo[:, 0], kind="stable")
    end = np.searchsorted(lo[order, 0], hi[order, 0], side="right")
    cnt = np.maximum(end - np.arange(len(order)) - 1, 0)
    cum = np.concatenate([[0], np.cumsum(cnt)])
    a0 = 0
    while a0 < len(order):
        a1 = int(np.searchsorted(cum, cum[a0] + _PAIR_CHUNK, side="right")) - 1
        a1 = min(max(a1, a0 + 1), len(order))
        c = cnt[a0:a1]
        ii = np.repeat(np.arange(a0, a1), c)
        jj = ii + 1 + np.arange(ii.size) - np.repeat(cum[a0:a1] - cum[a0], c)
        x, y = order[ii], order[jj]
        keep = (lo[x, 1] <= hi[y, 1]) & (lo[y, 1] <= hi[x, 1])
        keep &= (nxt[x] != y) & (nxt[y] != x)  # consecutive edges share their vertex
        x, y = x[keep], y[keep]
        proper, near = _segments_meet(p1[x], p2[x], p1[y], p2[y], tol)
        bad = np.flatnonzero(proper | near)
        if bad.size:
            x, y = np.minimum(x[bad], y[bad]), np.maximum(x[bad], y[bad])
            k = int(np.lexsort((y, x))[0])
            kind = "touch" if near[bad[k]] else "cross"
            return kind, (int(ring[x[k]]), int(edge[x[k]])), (int(ring[y[k]]), int(edge[y[k]]))
        a0 = a1
    return None


def _segments_meet(a, b, c, d, tol):
    """Segment pairs ``ab``, ``cd`` (arrays ``(k, 2)``): proper crossing, and within ``tol``."""

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    def to_segment(p, q, r):  # distance from p to segment qr
        qr = r - q
        t = np.sum((p - q) * qr, 1) / np.maximum(np.sum(qr * qr, 1), 1e-300)
        f = q + np.clip(t, 0.0, 1.0)[:, None] * qr
        return np.hypot(*(p - f).T)

    proper = (orient(c, d, a) * orient(c, d, b) < 0) & (orient(a, b, c) * orient(a, b, d) < 0)
    near = np.minimum(
        np.minimum(to_segment(a, c, d), to_segment(b, c, d)),
        np.minimum(to_segment(c, a, b), to_segment(d, a, b)),
    )
    return proper, near <= tol
