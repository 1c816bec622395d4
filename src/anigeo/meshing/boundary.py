"""Boundary seeds: initial placement, graded corners, chord tolerance, encroachment.

Stage 0 and 1 of the refinement (docs/design.md, Meshing). At least one seed
goes on each curve (polygon corners always). With a size target ``S`` every
piece between corners starts with seeds ``S`` apart in the metric, graded
geometrically toward corners sharper than ``GRADED_CORNER`` in the metric
(:func:`_piece_params`), and any boundary is split (Douglas-Peucker) until each
chord lies within ``boundary_tol`` pixels of its curve (:func:`_fit_chords`);
the default ``"auto"`` bound is :data:`CHORD_ACROSS` of the target element size
*across* the curve (:meth:`_Boundary.chord_tol`), never below
:data:`CHORD_FLOOR` pixels, so that the boundary follows the metric and not
the raster. On a mask contour the chords are measured against the shape its
staircase steps around (:func:`shape_vertices`), not against the steps or
boundary noise.
A boundary sub-curve ``θ_ij`` between consecutive boundary seeds is
*encroached* when a sample of it belongs to another cell than ``C_i`` or
``C_j``; it is split at the point of ``θ_ij ∩ C_k`` nearest its arc midpoint.

Everything here is in pixel units.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["GRADED_CORNER", "marchable_points"]

#: Input corners below this metric angle (degrees) get graded boundary seeds.
GRADED_CORNER = 60.0

#: ``boundary_tol="auto"`` with a size target: a chord's sagitta may reach this
#: fraction of the target element size across the curve, ``S / (h sqrt(nᵀ H n))``
#: pixels with ``n`` the curve's normal. Across, not along: an element long
#: along the wall (a medial metric's aspect 3) would let chords cut corners by
#: a share of its length, and the area lost with them (IoU) is a matter of the
#: size across. The value was tuned on the horse's medial meshes (native to
#: 5x: 0.05 follows the raster at 1x and 2x, 0.15 loses IoU 0.99).
CHORD_ACROSS = 0.1
#: ... but never below this many pixels: a finer bound makes the chords follow
#: a mask's staircase (the raster, not the shape), and the short boundary
#: edges that follows cost quality (coins at a uniform 8 px: mean Q 0.890 with
#: 0.5 px, 0.923 with 1 px; the horse's medial mesh 0.875 against 0.910).
CHORD_FLOOR = 1.0
#: ... scaled down where the mask is thin: by ``ρ / CHORD_WIDTH`` where the
#: half-width ``ρ`` (pixels, :func:`part_radius_at`) of the part a boundary
#: point ends is below this (:func:`chord_floor`). A sagitta ``s`` cuts about
#: ``s / ρ`` of such a part's area, so on 3 px strokes a 1 px floor loses
#: pixels at every step the chords skip (scanned text at a uniform 8 px,
#: width-bounded to 1-2 px elements: IoU 0.986; 0.9936 with 6, 0.9971 with 8),
#: while elements there are a pixel or two wide and following the raster
#: costs them little. Tuned on the text only.
CHORD_WIDTH = 8.0
#: ... but not below half a pixel: the contour passes 0.35-0.5 px from the
#: pixel centres on either side, so chords within half a pixel of it keep
#: them on their side along a straight run.
CHORD_FLOOR_MIN = 0.5
#: Half-width (pixels) of the arc over which the curve's normal is taken for
#: :data:`CHORD_ACROSS`: wide enough to see past one staircase step.
NORMAL_SPAN = 2.0


#: :func:`shape_vertices`: the Gaussian (input pixels of arc length) that
#: smooths a mask contour to the shape its staircase steps around; wide enough
#: to average the two-pixel steps of a mask upscaled twice and bumps of boundary
#: noise a pixel or two wide.
SHAPE_SIGMA = 2.0
#: ... and how far (input pixels) a contour vertex may lie from that smoothed
#: curve and be kept: a one-pixel staircase's vertices lie within it (but at
#: corners), a two-pixel one's and noise bumps' beyond. Tuned on coins2x and
#: horse_noisy (0.3-0.5, clamped or falling off as below) and held to the
#: first six masks' IoU 0.99 (0.4 lost it on the coins' and blobs' medial
#: meshes, 0.989).
SHAPE_BAND = 0.5
#: Resampling step (input pixels of arc length) of the smoothing.
SHAPE_STEP = 0.25


def shape_vertices(curve, floor=CHORD_FLOOR, pixel: float = 1.0) -> np.ndarray:
    """The vertices of ``curve`` on the shape its staircase steps around: (m, 2), pixels.

    For a mask contour (``curve.raster``): with ``g`` the point of the curve
    smoothed along its arc length (a Gaussian of :data:`SHAPE_SIGMA` input
    pixels) at a vertex ``p``, ``d = |p - g|`` and ``b`` = :data:`SHAPE_BAND`,
    a vertex within ``b`` of ``g`` stays and one farther is pulled toward
    ``g`` to ``b² / d`` from it (the farther, the likelier noise), by the
    share ``w`` of that pull, with ``w``
    going from 1 where the chord floor ``floor`` (pixels of this grid, a
    number or one per vertex, :func:`chord_floor`) is :data:`CHORD_FLOOR`
    input pixels to 0 where it is :data:`CHORD_FLOOR_MIN`: on thin parts the
    chords follow the raster. Chords are held to this curve
    (:func:`_fit_chords`, the optimiser's slides) while the mesh points stay
    on ``curve.points`` (docs/design.md, Meshing, "Boundary chords"). A
    polygon's vertices are returned as they are.
    """
    pts = curve.points
    if not curve.raster:
        return pts
    s, g = smoothed_contour(curve, SHAPE_SIGMA, pixel)
    at = curve.vertex_params
    r = pts - np.stack([np.interp(at, s, g[:, d], period=curve.length) for d in (0, 1)], 1)
    d = np.hypot(r[:, 0], r[:, 1])
    w = np.clip(
        (np.broadcast_to(floor, d.shape) / pixel - CHORD_FLOOR_MIN)
        / (CHORD_FLOOR - CHORD_FLOOR_MIN),
        0.0,
        1.0,
    )
    band = SHAPE_BAND * pixel
    # Beyond the band the farther the likelier noise: keep band² / d of it.
    keep = np.where(d > band, band * band / np.maximum(d, 1e-300), d)
    pull = w * (d - keep) / np.maximum(d, 1e-300)
    return pts - pull[:, None] * r


def smoothed_contour(curve, sigma: float = SHAPE_SIGMA, pixel: float = 1.0):
    """``curve`` smoothed along its arc length: arc lengths (n,) and points (n, 2), pixels.

    The curve resampled every :data:`SHAPE_STEP` input pixels (``pixel`` of
    this grid each) and smoothed by a Gaussian of ``sigma`` input pixels, at
    most a sixteenth of the curve's length (a curve a few Gaussians long would
    be smoothed to a point). :func:`shape_vertices` measures the staircase
    against it; ``benchmarks/iou_budget.py`` rasterises it.
    """
    from scipy.ndimage import gaussian_filter1d

    cum = np.append(curve.vertex_params, curve.length)
    length = float(cum[-1])
    sig = min(sigma * pixel, length / 16)
    n = max(int(math.ceil(length / (SHAPE_STEP * pixel))), 8)
    s = np.arange(n) * (length / n)
    ring = np.vstack([curve.points, curve.points[:1]])
    g = [
        gaussian_filter1d(np.interp(s, cum, ring[:, d]), sig * n / length, mode="wrap")
        for d in (0, 1)
    ]
    return s, np.stack(g, 1)


def marchable_points(mask: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Marchable stand-ins (k, 2) for ``pts``: the same point if its nearest pixel is inside.

    Boundary points of a mask lie halfway between an inside and an outside
    pixel; the fast marching takes the nearest pixel as the seed's home, so
    such a seed is nudged (by at most half a pixel) toward the nearest
    inside pixel centre among the 4 x 4 around it. The mesh keeps the exact
    point.
    """
    n0, n1 = mask.shape
    p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
    q = np.stack([np.clip(p[:, 0], 0.0, n0 - 1.0), np.clip(p[:, 1], 0.0, n1 - 1.0)], axis=1)
    r = np.rint(q).astype(np.int64)
    ok = mask[r[:, 0], r[:, 1]] & (q == p).all(axis=1)
    out = q.copy()
    bad = np.flatnonzero(~ok)
    if bad.size:
        base = np.floor(q[bad]).astype(np.int64)
        best = np.full(bad.size, np.inf)
        pick = np.zeros((bad.size, 2), dtype=np.int64)
        for di in (-1, 0, 1, 2):
            for dj in (-1, 0, 1, 2):
                c = base + (di, dj)
                valid = (c[:, 0] >= 0) & (c[:, 0] < n0) & (c[:, 1] >= 0) & (c[:, 1] < n1)
                cc = np.where(valid[:, None], c, 0)
                valid &= mask[cc[:, 0], cc[:, 1]]
                dd = np.where(valid, np.hypot(*(c - p[bad]).T), np.inf)
                better = dd < best
                best[better] = dd[better]
                pick[better] = c[better]
        if not np.isfinite(best).all():
            k = int(bad[np.flatnonzero(~np.isfinite(best))[0]])
            raise ValueError(f"boundary point {tuple(p[k])} has no domain pixel within 2 pixels")
        f = pick + np.clip(q[bad] - pick, -0.45, 0.45)
        out[bad] = np.stack([np.clip(f[:, 0], 0, n0 - 1), np.clip(f[:, 1], 0, n1 - 1)], axis=1)
    return out


def part_radius_at(mask: np.ndarray, pts: np.ndarray, r_max: float) -> np.ndarray:
    """Half-width ``ρ`` (pixels, shape (k,)) of the part of ``mask`` each point lies in or ends.

    The rule of :func:`anigeo.metric.width._part_radius` (the largest ladder
    radius ``r`` with a disk of radius ``r`` inside the mask centred within
    ``WIDTH_REACH · r`` of the point, rounded up, at least 2 and at most
    ``r_max``), evaluated at points rather than on the grid: the nearest
    centre of radius ``r`` from outside their set lies on its rim (a pixel
    step, at most √2, nearer the point is not a centre, so the distance to
    the wall there is under ``r + √2``; the rim taken is ``[r, r + 2)``), so
    one distance transform and a k-d tree of each rung's rim answer it.
    """
    from scipy import ndimage
    from scipy.spatial import cKDTree

    from ..metric.width import WIDTH_REACH, rungs

    p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
    rho = np.full(len(p), 2.0)
    if r_max <= 2.0 or not len(p):
        return np.minimum(rho, max(r_max, 0.0))
    d = ndimage.distance_transform_edt(np.pad(mask, 1))[1:-1, 1:-1]
    ij = np.rint(p).astype(np.int64)
    on = (ij >= 0).all(axis=1) & (ij[:, 0] < mask.shape[0]) & (ij[:, 1] < mask.shape[1])
    depth = np.zeros(len(p))
    depth[on] = d[ij[on, 0], ij[on, 1]]
    for r, up in rungs(r_max):
        rim = np.argwhere((d >= r) & (d < r + 2.0))
        if not len(rim):
            break
        # (the bound is strict in cKDTree, inclusive in the grid rule)
        reach = np.nextafter(WIDTH_REACH * up, np.inf)
        dist, _ = cKDTree(rim).query(p, distance_upper_bound=reach)
        rho[np.isfinite(dist) | (depth >= r)] = up  # near a centre, or one itself
    return rho


def chord_floor(mask: np.ndarray, pts: np.ndarray, pixel: float = 1.0) -> np.ndarray:
    """The chord bound's floor at points of the boundary of ``mask``: pixels of its grid, (k,).

    :data:`CHORD_FLOOR` input pixels (``pixel`` of this grid each), times
    ``min(1, ρ / CHORD_WIDTH)`` with ``ρ`` the half-width of the part
    (:func:`part_radius_at`, in input pixels), at least
    :data:`CHORD_FLOOR_MIN` input pixels. On grids over
    ``WIDTH_MESH_PIXELS`` (where :func:`anigeo.mesh` does not bound the metric
    by the width either) the floor is :data:`CHORD_FLOOR` everywhere.
    """
    from ..metric.width import WIDTH_MESH_PIXELS

    full = np.full(len(np.asarray(pts).reshape(-1, 2)), CHORD_FLOOR * pixel)
    if mask.size > WIDTH_MESH_PIXELS:
        return full
    rho = part_radius_at(mask, pts, CHORD_WIDTH * pixel)
    return np.minimum(full, CHORD_FLOOR * np.maximum(rho / CHORD_WIDTH, CHORD_FLOOR_MIN * pixel))


def chord_floors(mask: np.ndarray, point_sets, pixel: float = 1.0) -> list[np.ndarray]:
    """:func:`chord_floor` of each of a list of (k_i, 2) point sets, with one distance transform."""
    at = np.cumsum([0] + [len(p) for p in point_sets])
    fl = chord_floor(mask, np.concatenate(point_sets), pixel)
    return [fl[a:b] for a, b in zip(at[:-1], at[1:], strict=True)]


def chord_bound(
    curve, s: np.ndarray, sampler, h: float, size: float, floor=CHORD_FLOOR
) -> np.ndarray:
    """``boundary_tol="auto"`` at arc lengths ``s`` (m,) of ``curve``: pixels, shape (m,).

    :data:`CHORD_ACROSS` of the element size across the curve,
    ``size / (h sqrt(nᵀ H n))`` pixels with ``n`` the normal over
    :data:`NORMAL_SPAN`, at least ``floor`` pixels (one per sample, or a number:
    :func:`chord_floor` of the input grid, ``MeshOptions.grid_pixel`` on
    another one); ``sampler`` maps pixel
    points to the metric ``(h00, h01, h11)``, ``size`` is the target edge
    length (metric units). The refinement fits its chords to it and the
    optimiser's boundary slides keep to it.
    """
    span = min(NORMAL_SPAN, curve.length / 8)
    t = curve.at(s + span) - curve.at(s - span)
    t /= np.maximum(np.hypot(*t.T), 1e-12)[:, None]
    h00, h01, h11 = sampler(curve.at(s))
    # n = (-t1, t0): nᵀ H n
    nhn = h00 * t[:, 1] ** 2 - 2 * h01 * t[:, 0] * t[:, 1] + h11 * t[:, 0] ** 2
    across = size / (h * np.sqrt(np.maximum(nhn, 1e-300)))
    return np.maximum(CHORD_ACROSS * across, floor)


#: Pixels a chord must keep from every other boundary curve: where two curves
#: of a mask pass within ``boundary_tol`` of each other (a speck next to a
#: notch, components in diagonal contact), a chord that skips the notch can
#: run through the other curve's seeds and no triangulation has both.
CHORD_CLEARANCE = 0.25


def _fit_chords(
    s: np.ndarray,
    pts: np.ndarray,
    length: float,
    seeds: np.ndarray,
    tol,
    others=None,
    ref=None,
) -> np.ndarray:
    """Add boundary seeds until every chord lies within ``tol`` pixels of its sub-curve.

    ``tol`` is a number or one bound per sample (m,); each sub-curve is held
    to the smallest bound among its samples.

    ``s`` (m,) and ``pts`` (m, 2) sample one closed curve of arc length
    ``length`` (pixels); ``seeds`` are the arc lengths of its seeds. Each
    sub-curve whose farthest sample is more than ``tol`` from its chord gets
    that sample as a seed (Douglas-Peucker), until none is left. Returns the
    sorted arc lengths. With ``others``, a ``scipy.spatial.cKDTree`` of the
    other curves' points, a sub-curve whose chord passes within :data:`CHORD_CLEARANCE` of one of
    them is split the same way.

    This bounds the distance from the samples to their chord. When the
    samples include every vertex of the polyline (:meth:`_Curve.fit_samples`)
    it bounds the distance from every point of the sub-curve, and then the
    other way too: the sub-curve runs from one end of the chord to the other,
    so its nearest-point projection onto the chord covers the chord, and each
    chord point is the projection of a curve point within ``tol`` of it.

    With ``ref`` (m, 2), the samples' points on the curve's shape
    (:func:`shape_vertices`), the distance is that of ``ref``
    from the chord between the seeds' points on the curve: the chords follow
    the shape, not the staircase.
    """
    seeds = np.unique(np.asarray(seeds, dtype=np.float64) % length)
    for _ in range(64):
        k = len(seeds)
        sub = (np.searchsorted(seeds, s, side="right") - 1) % k  # sub-curve of each sample
        ends = np.stack([np.interp(seeds, s, pts[:, d], period=length) for d in (0, 1)], 1)
        p0, u = ends[sub], ends[(sub + 1) % k] - ends[sub]
        w = (pts if ref is None else ref) - p0
        t = np.clip((w * u).sum(1) / np.maximum((u * u).sum(1), 1e-300), 0.0, 1.0)
        dev = np.hypot(*(w - t[:, None] * u).T)
        order = np.lexsort((dev, sub))  # by sub-curve, then deviation: the last is the worst
        last = order[np.flatnonzero(np.append(np.diff(sub[order]) != 0, True))]
        if np.ndim(tol) == 0:
            add = last[dev[last] > tol]
        else:
            lim = np.full(k, np.inf)
            np.minimum.at(lim, sub, tol)
            add = last[dev[last] > lim[sub[last]]]
        if others is not None:
            add = np.union1d(add, _crowded(last, sub, dev, ends, others))
        add = np.union1d(add, _crossing(last, sub, dev, ends))
        if add.size == 0:
            break
        seeds = np.unique(np.concatenate([seeds, s[add]]))
    return seeds


def _crossing(last, sub, dev, ends) -> np.ndarray:
    """The worst samples of the sub-curves whose chords cross another chord of the curve.

    Two chords each within the tolerance of their own sub-curve can still
    cross where the curve folds back on itself closer than twice the
    tolerance (the two walls of a narrow slot): the boundary polygon is then
    not simple, and no triangulation of it exists.
    """
    k = len(ends)
    if k < 4:
        return np.zeros(0, dtype=np.int64)
    from scipy.spatial import cKDTree

    a, b = ends, np.roll(ends, -1, axis=0)
    mid, half = 0.5 * (a + b), 0.5 * np.hypot(*(b - a).T)
    near = cKDTree(mid).query_ball_point(mid, half + half.max())
    ci = np.repeat(np.arange(k), [len(n) for n in near])
    cj = np.concatenate([np.asarray(n, dtype=np.int64) for n in near])
    keep = (cj > ci) & (cj != (ci + 1) % k) & (ci != (cj + 1) % k)
    ci, cj = ci[keep], cj[keep]
    if ci.size == 0:
        return np.zeros(0, dtype=np.int64)

    def side(p, q, r):
        return np.sign(
            (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])
        )

    hit = (side(a[ci], b[ci], a[cj]) * side(a[ci], b[ci], b[cj]) < 0) & (
        side(a[cj], b[cj], a[ci]) * side(a[cj], b[cj], b[ci]) < 0
    )
    bad = np.union1d(ci[hit], cj[hit])
    worst = {int(sub[i]): int(i) for i in last}
    return np.asarray(
        [worst[c] for c in bad.tolist() if c in worst and dev[worst[c]] > 0], dtype=np.int64
    )


def _crowded(last, sub, dev, ends, tree) -> np.ndarray:
    """The worst samples of the sub-curves whose chord passes too near ``tree``'s points."""
    a, b = ends, np.roll(ends, -1, axis=0)
    mid, half = 0.5 * (a + b), 0.5 * np.hypot(*(b - a).T)
    others = tree.data
    out = []
    worst = {int(sub[i]): i for i in last}
    for c, near in enumerate(tree.query_ball_point(mid, half + CHORD_CLEARANCE)):
        if not near or c not in worst or dev[worst[c]] <= 0.0:
            continue
        q = others[near]
        u = b[c] - a[c]
        t = np.clip(((q - a[c]) @ u) / max(float(u @ u), 1e-300), 0.0, 1.0)
        if np.hypot(*(q - a[c] - t[:, None] * u).T).min() < CHORD_CLEARANCE:
            out.append(worst[c])
    return np.asarray(out, dtype=np.int64)


def _piece_params(length: float, size: float, ga: float | None, gb: float | None) -> np.ndarray:
    """Metric offsets of the boundary seeds on one straight piece, its start corner first.

    ``length`` is the piece's metric length and ``size`` the target spacing. At
    an end whose corner is sharp (``g = 2 sin(α/2)``, the length of a rung
    across the wedge per unit distance from the corner) the seeds are graded
    geometrically by ``1 + g`` up to distance ``size / g``, where rungs reach
    the target: the wedge is then filled by well-shaped triangles between
    rungs, not by slivers between far seeds on its two sides. In between the
    spacing is uniform, about ``size``.
    """

    def rungs(g):
        if g is None:
            return np.zeros(0)
        top = min(size / g, 0.5 * length)
        j = int(math.floor(math.log(max(top / (0.5 * size), 1.0)) / math.log1p(g)))
        return top / (1.0 + g) ** np.arange(min(j, 12), -1, -1)  # ascending, last = top

    ra, rb = rungs(ga), rungs(gb)
    lo = ra[-1] if ra.size else 0.0
    hi = length - rb[-1] if rb.size else length
    k = max(1, int(round((hi - lo) / size)))
    mid = lo + (hi - lo) * np.arange(1, k) / k
    t = np.concatenate([[0.0], ra, [lo], mid, [hi], length - rb[-2::-1]])
    t = np.sort(t[t < length])  # the end corner belongs to the next piece
    tol = 1e-9 * max(length, 1.0)
    return t[np.concatenate([[True], np.diff(t) > tol])]


class _Curve:
    """Boundary seeds on one curve, sorted by arc length, and the curve's samples."""

    def __init__(self, curve, index: int, first_sample: int, step: float):
        self.curve = curve
        self.index = index
        n = max(int(math.ceil(curve.length / step)), 8)
        self.s = np.linspace(0.0, curve.length, n, endpoint=False)
        self.pts = curve.at(self.s)
        self.first = first_sample
        self.params: list[float] = []  # arc lengths of boundary seeds, sorted
        self.seeds: list[int] = []  # matching seed indices
        self._fit = None
        self._shape = None
        self._tol = None  # per fit sample, for boundary_tol="auto" (_Boundary.chord_tol)

    def fit_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Samples and polyline vertices together, sorted by arc length (for :func:`_fit_chords`).

        Between two consecutive ones the curve is straight, so a chord's
        distance from them is its distance from the curve, and a chord end
        interpolated between them is on the curve. The half-pixel samples
        alone can step over a staircase corner of a mask contour.
        """
        if self._fit is None:
            s = np.concatenate([self.s, self.curve.vertex_params])
            p = np.concatenate([self.pts, self.curve.points])
            s, first = np.unique(s, return_index=True)
            self._fit = (s, p[first])
        return self._fit

    def fit_shape(self, floor, pixel: float) -> np.ndarray:
        """The fit samples' points on the curve's shape (:func:`shape_vertices`), (k, 2).

        The same arc lengths on the polyline through the shape's vertices
        (which has the curve's vertex arc lengths); the fit samples themselves
        on a polygon. ``floor``: :func:`chord_floor` at the vertices.
        """
        if self._shape is None:
            s, p = self.fit_samples()
            c = self.curve
            if c.raster:
                q, v = shape_vertices(c, floor, pixel), c.vertex_params
                p = np.stack([np.interp(s, v, q[:, d], period=c.length) for d in (0, 1)], 1)
            self._shape = p
        return self._shape


class _Boundary:
    """The boundary seeds of every curve and the curve samples that watch for encroachment.

    ``sampler`` maps pixel points to the metric ``(h00, h01, h11)``, ``h`` is
    the pixel size. The samples (every half pixel of arc length) are shared
    by all curves: ``samp_a`` / ``samp_b`` are the two seeds ending the
    sub-curve each sample lies on, ``samp_pix`` the pixel the marching labels
    it by.
    """

    def __init__(self, domain, sampler, h: float, pixel: float = 1.0):
        self.mask = domain.mask
        self.sampler = sampler
        self.h = h
        self.pixel = pixel  # the input grid's pixel, in this grid's pixels (MeshOptions.grid_pixel)
        self.corner_angles: dict[int, float] = {}  # corner seed -> metric interior angle, deg
        self.corner_edges: dict[int, float] = {}  # corner seed -> shorter input edge, px
        self.curves: list[_Curve] = []
        self._other_trees: dict = {}
        self._floors = None  # chord_floor at each curve's fit samples, when first needed
        self._vfloors = None  # ... and at its polyline vertices
        first = 0
        for k, c in enumerate(domain.curves):
            cv = _Curve(c, k, first, step=0.5)
            first += len(cv.s)
            self.curves.append(cv)
        self.samp_pts = np.concatenate([c.pts for c in self.curves])
        self.samp_curve = np.concatenate(
            [np.full(len(c.s), k, dtype=np.int64) for k, c in enumerate(self.curves)]
        )
        self.samp_pix = self._pixel_of(self.samp_pts)
        self.samp_a = np.zeros(len(self.samp_pts), dtype=np.int64)
        self.samp_b = np.zeros(len(self.samp_pts), dtype=np.int64)
        self.samp_mask = np.zeros(domain.mask.size, dtype=bool)
        self.samp_mask[self.samp_pix] = True

    def _others(self, ci: int):
        """A k-d tree of the samples and vertices of every curve but ``ci``, or None.

        Built once per curve: boundary insertions add seeds, not curve points.
        """
        if len(self.curves) < 2:
            return None
        tree = self._other_trees.get(ci)
        if tree is None:
            from scipy.spatial import cKDTree

            pts = [c.fit_samples()[1] for k, c in enumerate(self.curves) if k != ci]
            tree = self._other_trees[ci] = cKDTree(np.concatenate(pts))
        return tree

    def _pixel_of(self, pts: np.ndarray) -> np.ndarray:
        """Flat index of the pixel :func:`marchable_points` seeds for each point."""
        r = np.rint(marchable_points(self.mask, pts)).astype(np.int64)
        return r[:, 0] * self.mask.shape[1] + r[:, 1]

    def loops(self) -> list[np.ndarray]:
        """Seed indices of each curve in order: the boundary loops of the mesh."""
        return [np.asarray(cv.seeds, dtype=np.int64) for cv in self.curves]

    def chord_tol(self, ci: int, tol, size):
        """The chord bound of curve ``ci``: ``tol`` input pixels, or one per sample for ``"auto"``.

        Returned in pixels of this grid (input pixels times ``pixel``).

        ``"auto"`` with a target edge length ``size`` (metric units):
        :data:`CHORD_ACROSS` of the element size across the curve at each
        sample, ``size / (h sqrt(nᵀ H n))`` pixels, at least
        :func:`chord_floor`; without ``size``, one pixel.
        """
        if tol != "auto":
            return tol * self.pixel  # pixels of the input grid
        if size is None:
            return self.pixel
        cv = self.curves[ci]
        if cv._tol is None:
            s = cv.fit_samples()[0]
            floor = self._fit_floors()[ci]
            cv._tol = chord_bound(cv.curve, s, self.sampler, self.h, size, floor=floor)
        return cv._tol

    def _fit_floors(self) -> list[np.ndarray]:
        """:func:`chord_floor` at each curve's fit samples, pixels of this grid (computed once)."""
        if self._floors is None:
            fits = [c.fit_samples()[1] for c in self.curves]
            self._floors = chord_floors(self.mask, fits, self.pixel)
        return self._floors

    def _shape(self, ci: int) -> np.ndarray:
        """Curve ``ci``'s fit samples on its shape (:meth:`_Curve.fit_shape`)."""
        cv = self.curves[ci]
        # Only a mask contour's shape reads the floors (a distance transform).
        floor = self.vertex_floors()[ci] if cv.curve.raster else CHORD_FLOOR * self.pixel
        return cv.fit_shape(floor, self.pixel)

    def vertex_floors(self) -> list[np.ndarray]:
        """:func:`chord_floor` at each curve's polyline vertices (they are among its fit samples).

        For the optimiser's slides on the same grid, without a second distance
        transform of the mask. Computed once.
        """
        if self._vfloors is None:
            self._vfloors = [
                fl[np.searchsorted(cv.fit_samples()[0], cv.curve.vertex_params)]
                for fl, cv in zip(self._fit_floors(), self.curves, strict=True)
            ]
        return self._vfloors

    def chord_splits(self, ci: int, tol) -> np.ndarray:
        """Arc lengths of the seeds curve ``ci`` needs for every chord to be within ``tol``.

        After a split the two new chords need not hold the bound the old one
        did (a sub-curve of a sub-curve can stray further from its chord), so
        each boundary insertion is followed by these.
        """
        cv = self.curves[ci]
        have = np.asarray(cv.params, dtype=np.float64)
        fit = _fit_chords(
            *cv.fit_samples(), cv.curve.length, have, tol, self._others(ci), self._shape(ci)
        )
        return np.setdiff1d(fit, have)

    def point_at(self, ci: int, s: float) -> np.ndarray:
        """The point of curve ``ci`` at arc length ``s``."""
        return self.curves[ci].curve.at(s)

    def has_seed_at(self, ci: int, s: float) -> bool:
        """Whether curve ``ci`` already has a seed at arc length ``s`` (to 1e-6 px)."""
        return any(abs(s - q) < 1e-6 for q in self.curves[ci].params)

    def add(self, idx: int, ci: int, s: float, refresh: bool = True) -> None:
        """Record seed ``idx`` at arc length ``s`` of curve ``ci``."""
        cv = self.curves[ci]
        pos = int(np.searchsorted(cv.params, s))
        cv.params.insert(pos, float(s))
        cv.seeds.insert(pos, idx)
        if refresh:
            self._refresh_curve(ci)

    def _refresh_curve(self, k: int) -> None:
        """Endpoint seeds (a, b) of the sub-curve holding each sample of curve ``k``."""
        cv = self.curves[k]
        sl = slice(cv.first, cv.first + len(cv.s))
        if not cv.seeds:
            self.samp_a[sl] = -1
            self.samp_b[sl] = -1
            return
        par = np.asarray(cv.params)
        pos = np.searchsorted(par, cv.s, side="right") - 1  # -1 wraps to the last seed
        seeds = np.asarray(cv.seeds)
        self.samp_a[sl] = seeds[pos % len(seeds)]
        self.samp_b[sl] = seeds[(pos + 1) % len(seeds)]

    def initial_seeds(self, size, max_points: int, tol) -> tuple[list, list]:
        """The first boundary seeds: their points and ``(curve, s)``, seed ``k`` in row ``k``.

        With a target edge length ``size`` they start ``size`` apart (unless
        that leaves less than half of ``max_points`` for the interior), else at
        the corners (three per curve without corners); with ``tol`` they are
        split until every chord is within ``tol`` pixels of its curve
        (:meth:`chord_tol`). Records
        the metric angle and shorter input edge of each corner seed.
        """
        pts, info = [], []
        unit = None
        if size is not None:
            unit = [self._unit_params(cv, size) for cv in self.curves]
            if sum(len(u) for u in unit) > max_points // 2:
                unit = None  # leave room for the interior: start sparse, stop at max_points
        for k, cv in enumerate(self.curves):
            c = cv.curve
            if unit is not None:
                svals = unit[k]
            elif len(c.corners):
                svals = c.vertex_params[c.corners]
            else:
                # At least one seed per curve (Table 2); three make the first
                # boundary polygon non-degenerate.
                svals = np.array([0.0, c.length / 3, 2 * c.length / 3])
            if tol is not None:
                bound = self.chord_tol(k, tol, size)
                svals = _fit_chords(
                    *cv.fit_samples(), c.length, svals, bound, self._others(k), self._shape(k)
                )
            for s in svals:
                pts.append(c.at(float(s)))
                info.append((k, float(s)))
        for idx, (k, s) in enumerate(info):
            c = self.curves[k].curve
            if len(c.corners) and np.abs(c.vertex_params[c.corners] - s).min() < 1e-9:
                self.corner_angles[idx] = self._corner_angle(c, float(s))
                k = int(np.argmin(np.abs(c.vertex_params - float(s))))
                cp = c.points
                self.corner_edges[idx] = float(
                    min(
                        np.hypot(*(cp[k] - cp[k - 1])),
                        np.hypot(*(cp[(k + 1) % len(cp)] - cp[k])),
                    )
                )
        return pts, info

    def refresh(self) -> None:
        """Recompute every sample's sub-curve (after :meth:`add` with ``refresh=False``)."""
        for k in range(len(self.curves)):
            self._refresh_curve(k)

    def _unit_params(self, cv: _Curve, size: float) -> np.ndarray:
        """Arc lengths of boundary seeds ``size`` apart in the metric, corners included.

        Each piece between consecutive corners (the whole curve if it has none)
        is cut into ``max(1, round(L / size))`` parts of equal metric length
        ``L / k`` (at least three parts on a curve without corners), so that
        boundary edges start at the target length instead of being reached by
        encroachment splits from a few seeds.
        """
        c = cv.curve
        s = np.append(cv.s, c.length)
        pts = np.vstack([cv.pts, cv.pts[:1]])
        mid = 0.5 * (pts[1:] + pts[:-1])
        e = pts[1:] - pts[:-1]
        h00, h01, h11 = self.sampler(mid)
        dl = np.sqrt(
            np.maximum(h00 * e[:, 0] ** 2 + 2 * h01 * e[:, 0] * e[:, 1] + h11 * e[:, 1] ** 2, 0)
        )
        cum = np.concatenate([[0.0], np.cumsum(dl * self.h)])  # metric length at s
        # twice around, so that the piece from the last corner to the first is one piece
        s2 = np.concatenate([s, s[1:] + c.length])
        cum2 = np.concatenate([cum, cum[1:] + cum[-1]])
        if len(c.corners):
            cuts = np.sort(c.vertex_params[c.corners])
            cuts = np.append(cuts, cuts[0] + c.length)
        else:
            cuts = np.array([0.0, c.length])
        out = []
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            la, lb = np.interp([a, b], s2, cum2)
            if len(c.corners):
                ga = self._corner_grading(c, a)
                gb = self._corner_grading(c, b % c.length)
                t = _piece_params(lb - la, size, ga, gb)
            else:
                k = max(3, int(round((lb - la) / size)))
                t = (lb - la) * np.arange(k) / k
            out.append(np.interp(la + t, cum2, s2))
        return np.unique(np.concatenate(out) % c.length)

    def _corner_grading(self, curve, s: float) -> float | None:
        """Rung ratio ``2 sin(α/2)`` of a corner of metric angle ``α`` under 60°, else None."""
        ang = self._corner_angle(curve, s)
        if ang >= GRADED_CORNER:
            return None
        return 2.0 * math.sin(math.radians(ang) / 2.0)

    def _corner_angle(self, curve, s: float) -> float:
        """Interior angle (degrees) of the domain at the curve vertex of arc length ``s``.

        Measured in the metric at the vertex; reflex corners give more than 180°.
        """
        k = int(np.argmin(np.abs(curve.vertex_params - s)))
        pts = curve.points
        p, q, r = pts[k - 1], pts[k], pts[(k + 1) % len(pts)]
        u, v = r - q, p - q
        h00, h01, h11 = (float(x[0]) for x in self.sampler(q[None]))

        def ip(x, y):
            return h00 * x[0] * y[0] + h01 * (x[0] * y[1] + x[1] * y[0]) + h11 * x[1] * y[1]

        cosv = ip(u, v) / max(math.sqrt(ip(u, u) * ip(v, v)), 1e-300)
        ang = math.degrees(math.acos(max(-1.0, min(1.0, cosv))))
        turn = (q - p)[0] * (r - q)[1] - (q - p)[1] * (r - q)[0]  # > 0: convex (left turn)
        return ang if turn > 0 else 360.0 - ang

    def sub_curve_split(self, k_samples: np.ndarray, owner_sample: int):
        """Split parameter for the sub-curve holding sample ``owner_sample``.

        ``k_samples`` are the sample indices of that sub-curve lying in the
        encroaching cell; the one nearest the sub-curve's arc midpoint wins.
        Returns ``(curve, s)`` or None when the sub-curve is too short to split.
        """
        ci = int(self.samp_curve[owner_sample])
        cv = self.curves[ci]
        L = cv.curve.length
        a, b = int(self.samp_a[owner_sample]), int(self.samp_b[owner_sample])
        ia, ib = cv.seeds.index(a), cv.seeds.index(b)
        sa = cv.params[ia]
        sb = cv.params[ib] if ib != ia else sa + L
        if sb <= sa:
            sb += L
        length = sb - sa
        if length < max(1.0, self.pixel):  # below a pixel (of this grid and of the mask) cells blur
            return None
        mid = sa + length / 2
        ss = cv.s[k_samples - cv.first]
        ss = np.where(ss < sa - 1e-9, ss + L, ss)
        ok = (ss > sa + 0.25 * min(length, 2.0)) & (ss < sb - 0.25 * min(length, 2.0))
        if ok.any():
            ss = ss[ok]
            s = float(ss[np.argmin(np.abs(ss - mid))])
        else:
            s = mid
        return ci, s % L

    def encroached(self, labels_at_samples: np.ndarray, by: int | None = None):
        """Splits ``[(curve, s)]`` for encroached sub-curves (one per sub-curve)."""
        lab = labels_at_samples
        if by is None:
            enc = (lab != self.samp_a) & (lab != self.samp_b) & (lab >= 0)
        else:
            enc = lab == by
        if not enc.any():
            return []
        hits = np.flatnonzero(enc)
        splits, seen = [], set()
        for smp in hits:
            key = (int(self.samp_a[smp]), int(self.samp_b[smp]), int(self.samp_curve[smp]))
            if key in seen:
                continue
            seen.add(key)
            same = hits[
                (self.samp_a[hits] == key[0])
                & (self.samp_b[hits] == key[1])
                & (self.samp_curve[hits] == key[2])
                & (lab[hits] == lab[smp])
            ]
            sp = self.sub_curve_split(same, int(smp))
            if sp is not None:
                splits.append(sp)
        return splits
