"""Metrics for meshing planar domains: medial-axis and boundary-distance sizes (paper §4).

See docs/design.md, "Medial-axis and boundary-distance metrics".
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .._validate import grid_mask, grid_spacing, positive_number
from ._common import _psd
from ._medial_kernels import (
    grade_sizes,
    lengths_to_components,
    scale_axis_sources,
    upsample_blocks,
)
from .image import structure_tensor
from .tensor import Metric, TensorField

__all__ = ["medial_axis_metric", "boundary_distance_metric"]


# --------------------------------------------------------------------------- domains
def _orientation_tensor(indicator: np.ndarray, sigma: float):
    """Unit-trace tensors along the strokes of a 0/1 image, smoothed over ``sigma``."""
    T = structure_tensor(indicator, sigma=sigma, sigma_grad=1.0)
    tr = T.h00 + T.h11
    scale = np.where(tr > 0, tr, 1.0)
    return T.h00 / scale, T.h01 / scale, T.h11 / scale


def _extend_nearest(values: list[np.ndarray], source: np.ndarray) -> list[np.ndarray]:
    """Give every pixel the values of its nearest ``source`` pixel."""
    _, (ii, jj) = ndimage.distance_transform_edt(~source, return_indices=True)
    return [v[ii, jj] for v in values]


def _metric_from_lengths(theta, h_along, h_across) -> Metric:
    """``H`` with unit length ``h_along`` along ``(cos θ, sin θ)``, ``h_across`` across."""
    return Metric.from_eigen(theta, 1.0 / h_along**2, 1.0 / h_across**2)


#: The wall curvature at a wall pixel is taken on the mask smoothed over this
#: share of the local ``h_across`` (at least :data:`CURVATURE_SIGMA_MIN` px):
#: over the scale of the element, so that a corner of the shape has the same
#: curvature (in units of the shape) at any raster, and a staircase step has none.
CURVATURE_SCALE = 0.5
CURVATURE_SIGMA_MIN = 1.5
#: Scales above twice this many pixels are computed on a block-averaged mask whose
#: blocks are ``⌊σ / CURVATURE_COARSE⌋`` pixels wide (``_wall_curvature``).
CURVATURE_COARSE = 3.0


def _wall_curvature(m: np.ndarray, h_across: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The wall pixels of a mask (inside, next to outside or the grid border) and |κ| there.

    ``κ`` (1/pixels) is the curvature ``div(∇u / |∇u|)`` of the level lines of
    the mask ``u`` smoothed over about ``CURVATURE_SCALE · h_across`` pixels
    (the nearest of a geometric ladder of scales, ratio √2). A scale ``σ`` of
    more than ``2 CURVATURE_COARSE`` pixels is computed on the mask averaged
    over blocks of ``f = ⌊σ / CURVATURE_COARSE⌋`` pixels and smoothed there by
    the rest of ``σ`` (the block adds a variance ``(f² - 1) / 12``), then read
    at the wall pixels by bilinear interpolation: the smoothed mask has no
    detail finer than ``σ``, and a full-resolution Gaussian of a large ``σ``
    made this the costliest step of the metric on large masks (docs/design.md).
    """
    padded = np.pad(m, 1, constant_values=False)
    wall = (padded & ~ndimage.binary_erosion(padded))[1:-1, 1:-1]
    want = np.maximum(CURVATURE_SCALE * h_across[wall], CURVATURE_SIGMA_MIN)
    n = int(np.ceil(2 * np.log2(want.max() / CURVATURE_SIGMA_MIN))) + 1
    ladder = CURVATURE_SIGMA_MIN * np.sqrt(2.0) ** np.arange(n)
    pick = np.argmin(np.abs(np.log(want[:, None] / ladder[None, :])), axis=1)
    out = np.zeros(int(wall.sum()))
    wi, wj = np.nonzero(wall)
    f = padded.astype(np.float64)
    for k in np.unique(pick):
        sel = pick == k
        sigma = ladder[k]
        b = max(1, int(sigma // CURVATURE_COARSE))
        u = _block_mean(f, b)
        # Outside the grid counts as outside the mask (mode="constant").
        u = ndimage.gaussian_filter(u, np.sqrt(sigma**2 - (b * b - 1) / 12.0) / b, mode="constant")
        gi, gj = np.gradient(u)
        norm = np.maximum(np.hypot(gi, gj), 1e-12)
        kappa = np.gradient(gi / norm, axis=0) + np.gradient(gj / norm, axis=1)
        if b == 1:
            out[sel] = np.abs(kappa[wi[sel] + 1, wj[sel] + 1])
        else:
            # Block I covers padded pixels b I ... b I + b - 1: its centre is b I + (b - 1) / 2.
            ci = (wi[sel] + 1 - (b - 1) / 2) / b
            cj = (wj[sel] + 1 - (b - 1) / 2) / b
            kb = ndimage.map_coordinates(kappa, [ci, cj], order=1, mode="nearest")
            out[sel] = np.abs(kb) / b  # 1 / block -> 1 / pixel
    return wall, out


def _block_mean(a: np.ndarray, b: int) -> np.ndarray:
    """Means of ``a`` over ``b x b`` blocks (zero-padded at the far edges)."""
    if b == 1:
        return a
    n0 = -(-a.shape[0] // b) * b
    n1 = -(-a.shape[1] // b) * b
    p = np.zeros((n0, n1))
    p[: a.shape[0], : a.shape[1]] = a
    return p.reshape(n0 // b, b, n1 // b, b).mean(axis=(1, 3))


def _block_majority(m: np.ndarray, b: int) -> np.ndarray:
    """The mask on ``b x b`` blocks: at least half of a block inside (outside the grid: outside)."""
    if b == 1:
        return m
    n0, n1 = -(-m.shape[0] // b) * b, -(-m.shape[1] // b) * b
    p = np.zeros((n0, n1), np.uint8)
    p[: m.shape[0], : m.shape[1]] = m
    return 2 * p.reshape(n0 // b, b, n1 // b, b).sum(axis=(1, 3), dtype=np.int64) >= b * b


def _block_expand(a: np.ndarray, b: int, shape) -> np.ndarray:
    """Block values ``a`` repeated over their ``b x b`` pixels, cut to ``shape``."""
    return np.repeat(np.repeat(a, b, 0), b, 1)[: shape[0], : shape[1]]


def _graded(h: np.ndarray, inside: np.ndarray, gradation: float) -> np.ndarray:
    """``h`` with its growth bounded, ``h(x) <= h(y) + (gradation - 1) |x - y|`` (pixels)."""
    out = np.ascontiguousarray(h, dtype=np.float64).copy()
    grade_sizes(out, np.ascontiguousarray(inside), float(gradation) - 1.0)
    return out


def _scale_axis_balls(m: np.ndarray, scale: float):
    """Medial balls of a mask and, per pixel, the ball that dominates it.

    Returns ``((si, sj), rr, src)``: the medial-axis pixels, their radii
    (pixels, at least 0.5) and for every pixel the index of the ball
    maximising ``rr - |x - centre| / scale`` (-1 outside ``m``). A ball that
    is not its own pixel's maximiser is off the scale axis.
    """
    from skimage.morphology import medial_axis

    # A False frame makes the grid border part of the boundary. skimage breaks
    # ties at random unless given a seed: fix it, so that the metric (and every
    # mesh built on it) is the same from run to run.
    padded = np.pad(m, 1, constant_values=False)
    skel, dist = medial_axis(padded, return_distance=True, rng=0)
    skel, dist = skel[1:-1, 1:-1], dist[1:-1, 1:-1]
    if not skel.any():  # a one-pixel-wide domain: the domain is its own axis
        skel = m.copy()
    si, sj = np.nonzero(skel)
    rr = np.maximum(dist[si, sj], 0.5)
    src = scale_axis_sources(m, si.astype(np.int64), sj.astype(np.int64), rr, scale, 64)
    return (si, sj), rr, src


def medial_axis_metric(
    mask,
    *,
    aspect: float = 3.0,
    size: float | None = None,
    across: float = 4.0,
    sigma: float = 2.0,
    min_size: float = 1.0,
    scale_axis: float = 1.35,
    sagitta: float | None = 0.07,
    gradation: float | None = 1.3,
    spacing: float = 1.0,
) -> Metric:
    """A metric stretched along the medial axis of a domain (paper Fig. 9).

    The axis direction ``t`` is that of the level lines of the distance to the
    boundary (the structure tensor of the distance map pooled over ``sigma``;
    in an elongated part they run parallel to the walls, hence to the medial
    axis). The local half-width ``R`` is the radius of a medial ball
    (``skimage.morphology.medial_axis``): each pixel ``x`` takes the ball
    ``(q, r_q)`` that maximises ``r_q - |x - q| / s``, ``s = scale_axis``,
    then ``R`` is smoothed over ``sigma``. The small balls of the spurs that a
    raster boundary grows at every staircase step (or pixel of noise) lose to
    the ball of the part they sit in, so ``R`` does not depend on the
    resolution of the mask (the scale axis of Giesen et al., 2009: a ball is
    dropped when, both scaled by ``s``, it lies inside another). The grid
    border counts as boundary.
    The unit lengths are ``h_across`` across the axis and
    ``h_along = a · h_across`` along it, so a unit mesh has triangles
    stretched along the shape. On a curved wall (curvature ``κ``) both are
    at most ``sqrt(8 c h_across / κ)``, ``c = sagitta``: a unit edge along
    the wall then strays from it by at most ``c · h_across``, so a mesh can
    follow the wall with chords its own size (a long element on a curved
    wall either cuts the corner or is crushed by shorter boundary edges).
    The default 0.07 stays under the mesher's chord bound (0.1 of the size
    across) by a margin for the pixel staircase (docs/design.md).
    Last, both lengths are graded: they grow by at most ``gradation - 1``
    per unit of distance (Borouchaki et al. 1998's size gradation, mmg's
    ``-hgrad``), since refinement cannot keep triangles well shaped where
    the size changes faster than that.

    Parameters
    ----------
    mask : array_like bool, shape (n0, n1)
        The domain (True inside), not empty.
    aspect : float
        Length ratio ``a >= 1`` between the along- and across-axis unit lengths.
        Where the axis direction is uncertain (junctions, ends: low anisotropy
        ``α`` of the smoothed tangent tensor) the ratio falls to
        ``1 + (a - 1) α``.
    size : float, optional
        Constant ``h_across``, physical units (pixels x ``spacing``). By default
        it follows the local width: ``h_across = 2R / across``.
    across : float
        Number of unit lengths across the local width when ``size`` is None.
    sigma : float
        Pooling of the direction field and smoothing of ``R``, pixels.
    min_size : float
        Floor of ``h_across``, physical units (thin parts of the domain).
    scale_axis : float
        Scale factor ``s >= 1`` (dimensionless). A ball of radius ``r`` is
        overruled by a ball of radius ``R > r`` when their centres are less
        than ``s (R - r)`` apart: ``s = 1`` keeps the medial axis (each pixel
        takes the ball it lies deepest in), larger values also give the
        ``R`` of a thick part to thinner parts near it. The default 1.35 was
        chosen by measurement (docs/design.md): on the horse silhouette from
        1x to 5x the resolution, ideal triangle counts within 1.24x (without
        ``sagitta`` and ``gradation``, which bring it to 1.3x from 1x to 3x).
    spacing : float
        Physical size of a pixel. The metric is per physical unit (a pixel
        step ``e`` has length ``spacing · sqrt(eᵀ H e)``, as in
        :func:`anigeo.fast_marching`), so meshes at ``size="unit"`` are the
        same in pixels whatever the spacing.

    Returns
    -------
    Metric, shape (n0, n1)
        Defined on the whole grid: outside ``mask``, the tensor of the nearest
        inside pixel (a mesh samples the metric across its walls).

    Notes
    -----
    On grids of at least ``COARSE_MIN_PIXELS`` (2²⁰) pixels whose shape has
    no thin parts the metric is computed on the mask averaged over ``f x f``
    blocks, ``f`` up to ``COARSE_MAX`` (8) such that every part but at most
    ``COARSE_THIN_SHARE`` (2%) of the mask is at least ``6 f`` pixels in
    half-width; those thin parts are computed at full resolution in crops.
    The lengths and direction are interpolated to the full grid and graded
    again there (:func:`_coarse_plan`, docs/design.md). Masks with thin parts
    keep the full-resolution computation.

    Examples
    --------
    A horizontal strip 11 pixels wide: unit lengths three times longer along
    its axis (``j``) than across.

    >>> import numpy as np
    >>> from anigeo import medial_axis_metric
    >>> mask = np.zeros((31, 60), bool)
    >>> mask[10:21, 2:58] = True
    >>> H = medial_axis_metric(mask, aspect=3.0)
    >>> round(float(H.h00[15, 30] / H.h11[15, 30]), 1)  # (h_along / h_across)²
    9.0
    """
    m = grid_mask(mask)
    if not m.any():
        raise ValueError("mask is empty (no True pixel)")
    a = positive_number(aspect, "aspect")
    if a < 1:
        raise ValueError(f"aspect must be >= 1, got {aspect!r}")
    acr = positive_number(across, "across")
    s = positive_number(sigma, "sigma", allow_zero=True)
    sa = positive_number(scale_axis, "scale_axis")
    if sa < 1:
        raise ValueError(f"scale_axis must be >= 1, got {scale_axis!r}")
    sag = None if sagitta is None else positive_number(sagitta, "sagitta")
    grad = _gradation(gradation)
    sp = grid_spacing(spacing)
    hmin = positive_number(min_size, "min_size") / sp  # pixels from here on
    size_px = None if size is None else positive_number(size, "size") / sp
    f, r, crops = _coarse_plan(m, acr, size_px)
    if f == 1:
        theta, h_along, h_across = _medial_lengths(m, a, acr, s, sa, sag, grad, hmin, size_px)
        return _metric_from_lengths(theta, h_along * sp, h_across * sp)
    return _coarse_medial_metric(m, f, r, crops, a, acr, s, sa, sag, grad, hmin, size_px, sp)


def _medial_lengths(m, a, acr, s, sa, sag, grad, hmin, size_px):
    """``(θ, h_along, h_across)`` of :func:`medial_axis_metric` on the grid of ``m``, pixels."""
    padded = np.pad(m, 1, constant_values=False)
    # The axis direction is the direction of the walls, i.e. of the level lines
    # of the distance map; the skeleton itself is too broken (gaps of several
    # pixels on even widths) to give tangents.
    d = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
    t00, t01, t11 = _orientation_tensor(d, max(s, 1.0))
    (si, sj), rr, src = _scale_axis_balls(m, sa)
    # Outside the domain (and in any part the sweeps did not reach) R is that of
    # the nearest assigned pixel, so that the smoothing does not pull it down at
    # the walls.
    assigned = src >= 0
    (R,) = _extend_nearest([np.where(assigned, rr[np.maximum(src, 0)], 0.5)], assigned)
    if s > 0:
        R = ndimage.gaussian_filter(R, s, mode="nearest")
    conf = TensorField._from_components(*_psd(t00, t01, t11), "axis tensor")
    alpha = conf.anisotropy()
    theta = conf.orientation()
    if size_px is not None:
        h_across = np.full(m.shape, size_px)
    else:
        h_across = 2.0 * R / acr
    h_across = np.maximum(h_across, hmin)
    h_along = h_across * (1.0 + (a - 1.0) * alpha)
    if sag is not None:
        wall, kappa = _wall_curvature(m, h_across)
        cap = np.sqrt(8.0 * sag * h_across[wall] / np.maximum(kappa, 1e-12))
        h_across[wall] = np.minimum(h_across[wall], cap)
        h_along[wall] = np.minimum(h_along[wall], cap)
    if grad is not None:
        h_across = _graded(h_across, m, grad)
        h_along = _graded(h_along, m, grad)
    h_across = np.maximum(np.minimum(h_across, h_along), hmin)
    h_along = np.maximum(h_along, h_across)
    if not m.all():
        # Outside the domain, the tensor of the nearest inside pixel: a mesh's wall
        # points sample the metric across the wall (bilinearly), and its quality is
        # read at the pixel nearest a triangle's centroid, which may lie outside.
        c2, s2 = np.cos(2 * theta), np.sin(2 * theta)
        c2, s2, h_along, h_across = _extend_nearest([c2, s2, h_along, h_across], m)
        theta = 0.5 * np.arctan2(s2, c2)
    return theta, h_along, h_across


#: Grids of fewer pixels than this are always computed at full resolution.
COARSE_MIN_PIXELS = 2**20
#: Largest coarsening factor tried (powers of two, down from this one).
COARSE_MAX = 8
#: A coarse grid must give the shape at least this many coarse pixels per unit
#: length across (``h_across = 2R / across``) ...
COARSE_MIN_H = 3.0
#: ... and this many coarse pixels of half-width ``R``, whatever ``across``.
COARSE_MIN_R = 6.0
#: A pixel is in a thin part when it lies more than this many times ``r``
#: outside the opening of radius ``r``: the corners that the opening trims
#: (by ``0.41 r`` at a right angle) are not thin parts, tips and strips are.
COARSE_THIN_DEPTH = 0.5
#: Largest share of the mask in parts thinner than that (computed at full
#: resolution, in crops), and largest share of the grid those crops may cover.
COARSE_THIN_SHARE = 0.02
COARSE_CROP_SHARE = 0.25
#: A crop reaches this many times the thin radius ``r`` past its thin part;
#: its values are blended in within ``2 r`` of the thin part (weight 1 within ``r``).
COARSE_CROP_MARGIN = 5.0
#: Thin parts are cropped by tiles of this many times ``r``.
COARSE_CROP_TILE = 8.0


def _coarse_plan(m: np.ndarray, across: float, size_px: float | None):
    """Coarsening factor ``f`` of the medial metric (1: full resolution) and its thin parts.

    ``f`` is the largest power of two ``<= COARSE_MAX`` for which the parts
    of the mask thinner than ``r = f · max(COARSE_MIN_R, COARSE_MIN_H ·
    across / 2)`` pixels (outside its opening by a disk of radius ``r``, the
    union of the disks of that radius inside it) hold at most
    ``COARSE_THIN_SHARE`` of its pixels and their crops (reaching
    ``COARSE_CROP_MARGIN · r`` past them) at most ``COARSE_CROP_SHARE`` of the
    grid, and a constant ``size`` spans ``COARSE_MIN_H`` coarse pixels. The
    opening is taken on the mask reduced by 2 x 2 max-pooling, so that lines
    thinner than a block still count as thin. Grids of fewer than
    ``COARSE_MIN_PIXELS`` pixels keep ``f = 1`` (docs/design.md).

    Returns ``(f, r, crops)``: ``crops`` is a list of ``(slices, thin)``, a
    box of the grid and the thin pixels in it (bool, the box's shape).
    """
    if m.size < COARSE_MIN_PIXELS:
        return 1, 0.0, []
    n = int(m.sum())
    b = 2
    n0, n1 = -(-m.shape[0] // b) * b, -(-m.shape[1] // b) * b
    pooled = np.zeros((n0, n1), bool)
    pooled[: m.shape[0], : m.shape[1]] = m
    pooled = pooled.reshape(n0 // b, b, n1 // b, b).any(axis=(1, 3))
    # The grid border is a wall, as in the metric itself.
    d = ndimage.distance_transform_edt(np.pad(pooled, 1))[1:-1, 1:-1]
    r_min = max(COARSE_MIN_R, COARSE_MIN_H * across / 2.0)
    f = COARSE_MAX
    while f > 1:
        r = f * r_min / b  # pooled pixels
        core = d >= r
        if (size_px is None or size_px >= COARSE_MIN_H * f) and core.any():
            thin_b = pooled & (
                ndimage.distance_transform_edt(~core) > (1.0 + COARSE_THIN_DEPTH) * r
            )
            thin = m & _block_expand(thin_b, b, m.shape)
            if thin.sum() <= COARSE_THIN_SHARE * n:
                crops = _thin_crops(thin, thin_b, b, r, m.shape)
                if sum(c[0].size * c[1].size for c, _ in crops) <= COARSE_CROP_SHARE * m.size:
                    return f, f * r_min, crops
        f //= 2
    return 1, 0.0, []


def _thin_crops(thin, thin_b, b, r, shape):
    """Boxes around the thin parts (pooled ``thin_b``): tiles of ``COARSE_CROP_TILE · r``.

    Each tile that holds thin pixels gives the box of those pixels widened by
    ``COARSE_CROP_MARGIN · r`` (clipped to the grid) and the full grid's thin
    pixels of the tile, in that box.
    """
    tile = max(1, int(COARSE_CROP_TILE * r))
    margin = int(np.ceil(COARSE_CROP_MARGIN * r))
    crops = []
    for i0 in range(0, thin_b.shape[0], tile):
        for j0 in range(0, thin_b.shape[1], tile):
            ii, jj = np.nonzero(thin_b[i0 : i0 + tile, j0 : j0 + tile])
            if ii.size == 0:
                continue
            lo = (i0 + ii.min() - margin, j0 + jj.min() - margin)
            hi = (i0 + ii.max() + 1 + margin, j0 + jj.max() + 1 + margin)
            box = tuple(np.arange(max(0, lo[k] * b), min(hi[k] * b, shape[k])) for k in range(2))
            # Only the tile's own thin pixels: another tile's may lie near this box's edge.
            own = thin[np.ix_(*box)]
            own &= ((box[0] >= i0 * b) & (box[0] < (i0 + tile) * b))[:, None]
            own &= ((box[1] >= j0 * b) & (box[1] < (j0 + tile) * b))[None, :]
            crops.append((box, own))
    return crops


def _coarse_medial_metric(m, f, r, crops, a, acr, s, sa, sag, grad, hmin, size_px, sp) -> Metric:
    """The medial metric computed on the mask averaged over ``f x f`` blocks.

    The unit lengths and the axis direction (as ``(cos 2θ, sin 2θ)``, sign
    free) of the coarse grid's inside pixels are extended outward to the
    nearest inside pixel, so that no value from outside the domain is mixed
    in at the walls, and interpolated bilinearly to the full grid. In each
    crop around a part thinner than ``r`` pixels the metric is computed at
    full resolution and blended in (weight 1 within ``r`` of the thin part,
    0 beyond ``2 r``, and 0 where a ball of the local size would reach the
    crop's border, which cuts the thick parts beside it). Last, both
    lengths are graded again on the full grid (its mask may hold necks that
    the coarse one closed) and floored at ``min_size``.
    """
    mc = _block_majority(m, f)
    theta, h_along, h_across = _medial_lengths(
        mc, a, acr, s / f, sa, sag, grad, hmin / f, None if size_px is None else size_px / f
    )
    fields = _extend_nearest([h_along, h_across, np.cos(2 * theta), np.sin(2 * theta)], mc)
    h_along, h_across, c2, s2 = (np.empty(m.shape) for _ in range(4))
    for coarse, full, scale in zip(fields, (h_along, h_across, c2, s2), (f, f, 1, 1), strict=True):
        upsample_blocks(np.ascontiguousarray(coarse), f, float(scale), full)
    for box, thin in crops:
        sub = m[np.ix_(*box)]
        th, hl, hc = _medial_lengths(sub, a, acr, s, sa, sag, grad, hmin, size_px)
        # A crop's border is a wall of its own, which cuts the balls of the thick
        # parts beside it: its values are kept where a ball of radius about
        # across · h_across / 2 (the crop's or the coarse grid's, whichever is
        # larger), with its centre within scale_axis times that, stays clear of it.
        edge = np.ones(sub.shape, bool)
        for k, idx in enumerate(box):
            if idx[0] > 0:
                edge[(slice(None),) * k + (0,)] = False
            if idx[-1] < m.shape[k] - 1:
                edge[(slice(None),) * k + (-1,)] = False
        big = np.maximum(hc, h_across[np.ix_(*box)])
        dist = ndimage.distance_transform_edt(edge) if not edge.all() else np.inf
        clear = dist / ((1.0 + sa) * 0.5 * acr * big)
        w = np.clip(2.0 - ndimage.distance_transform_edt(~thin) / r, 0.0, 1.0)
        w *= np.clip(clear - 1.0, 0.0, 1.0)
        parts = (hl, hc, np.cos(2 * th), np.sin(2 * th))
        for full, part in zip((h_along, h_across, c2, s2), parts, strict=True):
            view = full[np.ix_(*box)]
            full[np.ix_(*box)] = view + w * (part - view)
    if grad is not None:
        inside = np.ascontiguousarray(m)
        grade_sizes(h_across, inside, float(grad) - 1.0)
        grade_sizes(h_along, inside, float(grad) - 1.0)
    # In place: each full-grid array first touched costs its pages (docs/design.md).
    lengths_to_components(h_along, h_across, c2, s2, float(hmin), float(sp), h_along, c2, s2)
    del h_across
    return Metric._from_components(h_along, c2, s2, "medial metric")


def _gradation(gradation) -> float | None:
    if gradation is None:
        return None
    g = positive_number(gradation, "gradation")
    if not g > 1:
        raise ValueError(f"gradation must be > 1 (a growth ratio) or None, got {gradation!r}")
    return g


def boundary_distance_metric(
    mask,
    *,
    h_min: float = 1.0,
    h_max: float = 8.0,
    growth: float = 0.2,
    aspect: float = 1.0,
    border_is_wall: bool = True,
    gradation: float | None = None,
    spacing: float = 1.0,
) -> Metric:
    """A metric graded by the distance to the walls of a domain.

    The unit length across the walls is ``h(x) = min(h_max, h_min + growth · d(x))``
    with ``d`` the Euclidean distance (physical units) to the wall, the 0.5
    level line of ``mask`` (that of :meth:`anigeo.Domain.from_mask`): the
    distance to the nearest pixel outside ``mask`` less half a pixel, so that
    the same shape at another resolution (and ``spacing``) gets the same
    field. Small elements near the walls, growing linearly (rate ``growth``)
    toward the interior.

    Parameters
    ----------
    mask : array_like bool, shape (n0, n1)
        The domain (True inside); it needs at least one wall pixel.
    h_min, h_max : float
        Unit lengths at the wall and far from it, physical units (pixels x
        ``spacing``), ``0 < h_min <= h_max``.
    growth : float
        ``dh/dd`` (dimensionless, >= 0).
    aspect : float
        ``>= 1``. With ``aspect > 1`` the field is a boundary layer: the unit
        length *along* the wall is ``min(h_max, aspect · h)``, across it ``h``;
        the directions come from the smoothed gradient of ``d``.
    border_is_wall : bool
        Count the grid border as a wall (needed when ``mask`` has no False
        pixel).
    gradation : float or None
        Largest growth ratio ``β > 1`` of both unit lengths over one unit
        length, as in :func:`medial_axis_metric`. None (the default): the
        lengths grow at ``growth`` across the walls and ``aspect · growth``
        along them.
    spacing : float
        Physical size of a pixel; the metric is per physical unit.

    Returns
    -------
    Metric, shape (n0, n1)
        Isotropic ``Id / h²`` when ``aspect == 1``.

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo import boundary_distance_metric
    >>> mask = np.ones((40, 40), bool)
    >>> H = boundary_distance_metric(mask, h_min=1.0, h_max=4.0, growth=0.5)
    >>> # 1/h² with h = 1 + 0.5 d: d = 0.5 px on the border row, h = h_max = 4 inside
    >>> round(float(H.h00[0, 20]), 3), float(H.h00[20, 20])
    (0.64, 0.0625)
    """
    m = grid_mask(mask)
    if not m.any():
        raise ValueError("mask is empty (no True pixel)")
    lo = positive_number(h_min, "h_min")
    hi = positive_number(h_max, "h_max")
    if hi < lo:
        raise ValueError(f"h_max must be >= h_min, got h_min={h_min!r}, h_max={h_max!r}")
    g = positive_number(growth, "growth", allow_zero=True)
    a = positive_number(aspect, "aspect")
    if a < 1:
        raise ValueError(f"aspect must be >= 1, got {aspect!r}")
    grad = _gradation(gradation)
    sp = grid_spacing(spacing)
    if border_is_wall:
        d = ndimage.distance_transform_edt(np.pad(m, 1, constant_values=False))[1:-1, 1:-1]
    else:
        if m.all():
            raise ValueError("mask has no wall pixel (all True) and border_is_wall is False")
        d = ndimage.distance_transform_edt(m)
    # From pixel centres to the wall halfway between inside and outside pixels.
    d = d - 0.5
    h = np.minimum(hi, lo + g * d * sp)
    if grad is not None:  # in pixels, through the domain
        h = _graded(h / sp, m, grad) * sp
    if a == 1:
        return Metric.isotropic(1.0 / h)
    # The wall normal is the gradient of d; its tensor is sign-free across the medial axis.
    t00, t01, t11 = _orientation_tensor(d, 2.0)
    normal_along_e2 = TensorField._from_components(*_psd(t00, t01, t11), "wall tensor")
    # e1 of a structure tensor runs along the level lines of d, i.e. along the walls.
    theta = normal_along_e2.orientation()
    h_along = np.minimum(hi, a * h)
    if grad is not None:
        h_along = np.maximum(_graded(h_along / sp, m, grad) * sp, h)
    return _metric_from_lengths(theta, h_along, h)
