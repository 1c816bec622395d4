"""Element sizes bounded by the local width of a domain (beyond the paper).

See docs/design.md, "Width bound".

A metric says how long an edge may be; a mask says how wide the domain is. Where
the metric's edges are wider than the domain (a uniform 8 px size on 3 px vessels or
strokes of text) no triangle of that size fits: the refinement then splits the
boundary until its chords follow the walls, and the triangles between those tiny
chords and the large interior ones are badly shaped. :func:`width_bounded_metric`
bounds the metric's edges by ``2ρ / across``, the local width divided by ``across``
(isotropic where the metric is coarser than that, its longest edge at most three
times that elsewhere), with ``ρ`` the half-width of the piece of the
mask a pixel lies in (:func:`_part_radius`: the largest disk inside the mask
that reaches it, so that corners of 84° or more and the walls of a disk keep
the size of their piece), and the bound graded like the medial metric's sizes,
so that the mesher resolves the domain with well-shaped triangles instead.
Those disks do not see a small hole: a hole of a pixel or two is a loop of
1 px edges inside elements of the piece's size. :func:`_hole_cap` bounds the
elements on its wall by a third of its perimeter, and the gradation grows
them away from it.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .._validate import grid_mask, grid_spacing, positive_number
from ._medial_kernels import bound_width, grade_sizes, longest_edges
from .shape import _block_expand, _block_majority
from .tensor import Metric

__all__ = ["width_bounded_metric", "WIDTH_ACROSS"]

#: Default number of edges across the local width ``2ρ``: the medial metric's default
#: ``across``, chosen of 2, 3 and 4 on the text and the central vessel quarter of
#: benchmarks/meshing_real.py (uniform and image metrics; the other masks held out):
#: fewer left the IoU of the text or the vessels under 0.99 (docs/design.md).
WIDTH_ACROSS = 4.0
#: Growth of the bound away from a narrow part (the medial metric's ``gradation``).
WIDTH_GRADATION = 1.3
#: Where the metric is finer than the bound across, its longest edge is still at
#: most this many times ``hb`` (the medial metric's default ``aspect``, so that a
#: medial metric is left alone): an element much longer than a curved stroke is
#: wide cannot follow its walls. Where it is coarser, its elements become the
#: domain's, isotropic: with a 3:1 cap there the text's IoU under the image metric
#: was 0.974, 0.987 isotropic (docs/design.md).
WIDTH_ASPECT = 3.0
#: Edges at most this share longer than the bound are left alone: the part radius is
#: measured on a ladder, and a medial metric of the mask (its own radii, smoothed)
#: exceeded it by at most 0.5% on 264 pixels of a 1024² horse, and by 1.6% on one
#: pixel of the 3x horse (measured on 2 x 2 blocks).
WIDTH_TOL = 0.02
#: The bound is never below a pixel (finer edges are not resolved by the grid).
WIDTH_FLOOR = 1.0
#: On the wall of a hole the bound is at most its perimeter (pixel edges) over
#: this: the mesher keeps a hole as a loop of at least three points, and the
#: elements around it grow from those edges at the gradation's rate. Chosen of
#: 3, 4 and 5 on horse_noisy, the coins (1x, 2x), the text and the horse
#: (benchmarks/meshing_real.py); the other masks held out (docs/design.md).
WIDTH_HOLE_SIDES = 3.0


#: ``anigeo.mesh`` bounds the metric by default on grids of at most this many pixels
#: (2048²): on a 4096² grid measuring the mask costs about 1 s and a bounded copy of
#: the metric another (three fresh grid-sized arrays), 15% of a medial-metric mesh
#: there.
WIDTH_MESH_PIXELS = 2**22
#: Grids of more pixels than this are measured on a mask averaged over blocks of
#: ``f`` pixels, the fewest that bring it under this count; the bound is then
#: interpolated to the full grid.
WIDTH_PIXELS = 2**20
#: A disk of radius ``r`` inside the mask makes every pixel within ``WIDTH_REACH · r``
#: of its centre part of a piece at least ``r`` in half-width. Above √2, the
#: corner of a square takes the square's radius, not its own vanishing one
#: (a corner of angle ``θ`` does when ``sin(θ / 2) >= 1 / WIDTH_REACH``: 84° and more).
#: It is the medial metric's thin-part test (``shape.COARSE_THIN_DEPTH`` = 0.5: within
#: ``0.5 r`` of the opening of radius ``r`` is within ``1.5 r`` of its disks' centres).
WIDTH_REACH = 1.5
#: Radii of the ladder grow by this ratio; the disks of radius ``r`` are found on
#: the mask averaged over blocks of at most ``r / WIDTH_BLOCK`` pixels.
WIDTH_RATIO = np.sqrt(2.0)
WIDTH_BLOCK = 8.0


def _part_radius(m: np.ndarray, f: int, r_stop: float) -> np.ndarray:
    """Half-width ``ρ`` of the piece of the mask each pixel lies in, pixels of ``m``.

    ``ρ(x)`` is the largest radius ``r`` of a ladder (ratio ``WIDTH_RATIO``
    from 2 px) for which a disk of radius ``r`` inside the mask has its centre
    within ``WIDTH_REACH · r`` of ``x``, rounded up to the next radius of the
    ladder and at most ``r_stop``: a pixel of a strip ``w`` wide gets about
    ``w / 2``, every pixel of a disk its radius (walls included), a corner of
    84° or more the piece it ends. ``m`` is the mask averaged over ``f x f``
    blocks; radii are in pixels of the full grid. The centres of radius ``r``
    are found with one distance transform on blocks of at most
    ``r / WIDTH_BLOCK`` pixels.
    """
    rho = np.full(m.shape, 2.0)
    k_done, dk = 0, None
    for r, up in rungs(r_stop):
        k = _block_size(r, f)
        if k != k_done:  # rungs share a block size until the radius doubles
            dk, k_done = _wall_distance(m, k), k
        centres = dk * (k * f) >= r
        if not centres.any():
            break
        # Reach of the next rung: a pixel whose best disk has a radius between r and
        # the next rung is within reach of a centre of this one, so ρ rounds up.
        rho[_reached(centres, k, f, up, m.shape) & m] = up
    return rho


def rungs(r_stop: float):
    """The ladder's rungs ``(r, up)``, pixels: ``r`` from 2 by ``WIDTH_RATIO``, under ``r_stop``.

    ``up = min(r · WIDTH_RATIO, r_stop)`` is the next rung, the value a pixel
    within reach of a centre of radius ``r`` takes.
    """
    r = 2.0
    while r < r_stop:
        up = min(r * WIDTH_RATIO, r_stop)
        yield r, up
        r = up


def _wall_distance(m: np.ndarray, k: int) -> np.ndarray:
    """Distance (in blocks) from each ``k x k`` block of ``m`` to the nearest outside one.

    Distances to outside pixel centres, as the medial metric's radii.
    """
    return ndimage.distance_transform_edt(np.pad(_block_majority(m, k), 1))[1:-1, 1:-1]


def _reached(centres: np.ndarray, k: int, f: int, up: float, shape) -> np.ndarray:
    """Pixels of ``m`` (``shape``) within ``WIDTH_REACH · up`` of a centre on ``k x k`` blocks."""
    near = ndimage.distance_transform_edt(~centres) * (k * f) <= WIDTH_REACH * up
    return _block_expand(near, k, shape) if k > 1 else near


def _block_size(r: float, f: int) -> int:
    """Block side (pixels of ``m``) of the centres of radius ``r``: at most ``r / WIDTH_BLOCK``."""
    k = 1
    while 2 * k * f <= r / WIDTH_BLOCK:
        k *= 2
    return k


def _all_at_top(m: np.ndarray, f: int, r_stop: float) -> bool:
    """Whether :func:`_part_radius` gives ``r_stop`` at every pixel of ``m``.

    True when every pixel of ``m`` is within reach of a centre of the
    ladder's last rung (whose value is ``r_stop``) and every rung has centres
    (the ladder does not stop early). Tried first, the last rung alone costs
    two distance transforms on its blocks.
    """
    radii = [r for r, _ in rungs(r_stop)]
    k = _block_size(radii[-1], f)
    centres = _wall_distance(m, k) * (k * f) >= radii[-1]
    if not centres.any() or not _reached(centres, k, f, r_stop, m.shape)[m].all():
        return False
    # Within one block size the centres shrink as r grows: the largest rung of
    # each block size having centres means that every rung has them.
    top_of = {}
    for r in radii[:-1]:
        top_of[_block_size(r, f)] = r
    return all((_wall_distance(m, kk) * (kk * f) >= r).any() for kk, r in top_of.items() if kk != k)


def _hole_cap(m: np.ndarray, f: int, h_top: float):
    """Bound ``hb`` on the walls of the mask's small holes, pixels (inf elsewhere), or None.

    A hole of ``e`` pixel edges gets ``e f / WIDTH_HOLE_SIDES`` on the inside
    pixels around it (its 8-neighbours): a one-pixel hole is a loop of three
    edges of about 1.3 px, and the elements around it grow from there (graded
    with the rest of the bound). Only holes whose bound is under ``h_top``, the largest bound
    (``2 r_stop / across``), count; None when there are none. Holes are the
    components of the outside (8-connected, as the traced contours) that do
    not reach the grid's edge; ``m`` is the mask on ``f x f`` blocks.
    """
    padded = np.pad(~m, 1, constant_values=True)
    lab, n = ndimage.label(padded, structure=np.ones((3, 3)))
    if n < 2:
        return None
    # Pixel edges between each outside component and the mask (components of an
    # 8-connected outside never share an edge).
    edges = np.zeros(n + 1)
    inside = ~padded
    for a, b in ((lab[1:], inside[:-1]), (lab[:-1], inside[1:])):
        edges += np.bincount(a[b], minlength=n + 1)
    for a, b in ((lab[:, 1:], inside[:, :-1]), (lab[:, :-1], inside[:, 1:])):
        edges += np.bincount(a[b], minlength=n + 1)
    cap = f * edges / WIDTH_HOLE_SIDES
    # The frame of outside pixels joins everything that reaches the grid's edge.
    cap[0] = cap[lab[0, 0]] = np.inf
    cap[cap >= h_top] = np.inf
    if not np.isfinite(cap).any():
        return None
    out = ndimage.minimum_filter(cap[lab], size=3)[1:-1, 1:-1]
    out[~m] = np.inf
    return out


def bound_to_width(metric: Metric, mask: np.ndarray, across: float, size: float, spacing: float):
    """``(metric or its bounded copy, mask pixels scaled)``: :func:`width_bounded_metric`."""
    f = max(1, int(np.ceil(np.sqrt(mask.size / WIDTH_PIXELS))))
    m = _block_majority(mask, f)
    # Past the part radius at which the bound meets the metric's longest shortest
    # edge, and its aspect cap the longest edge, nothing is bounded: the ladder
    # stops there.
    short, long = longest_edges(metric.h00, metric.h01, metric.h11, mask, size)
    r_stop = 0.5 * across * max(short, long / WIDTH_ASPECT) / spacing
    holes = _hole_cap(m, f, 2.0 * max(r_stop, 2.0) / across)
    if holes is None and r_stop > 2.0 and _all_at_top(m, f, r_stop):
        # Every part is as wide as the metric's longest edges need: the bound
        # would be those edges, constant, and change nothing (a unit square
        # under a coarse metric took 17 distance transforms to find that out).
        return metric, 0
    hb = np.maximum(2.0 * _part_radius(m, f, max(r_stop, 2.0)) / across, WIDTH_FLOOR)
    if holes is not None:
        # Graded with the rest: the elements grow away from a hole's 1 px edges
        # at the gradation's rate.
        hb = np.maximum(np.minimum(hb, holes), WIDTH_FLOOR)
    grade_sizes(hb, np.ascontiguousarray(m), (WIDTH_GRADATION - 1.0) * f)
    # Outside the (averaged) mask the bound is that of the nearest inside pixel, so
    # that the metric sampled on the walls is the inside one. On blocks, only within
    # one block: farther, inside pixels of the full mask are in parts thinner than a
    # block, which get the floor.
    dist, idx = ndimage.distance_transform_edt(~m, return_indices=True)
    hb = hb[tuple(idx)] if f == 1 else np.where(dist <= 1.0, hb[tuple(idx)], WIDTH_FLOOR)
    hb *= spacing
    args = (metric.h00, metric.h01, metric.h11, hb, f, WIDTH_ASPECT, WIDTH_TOL, mask, size)
    none = np.empty((1, 1))
    count = bound_width(*args, False, none, none, none)
    if count == 0:
        return metric, 0
    out = [np.empty(metric.shape) for _ in range(3)]
    bound_width(*args, True, *out)
    return Metric._from_components(*out, "width-bounded metric"), int(count)


def width_bounded_metric(
    metric: Metric,
    mask,
    *,
    across: float = WIDTH_ACROSS,
    size: float = 1.0,
    spacing: float = 1.0,
) -> Metric:
    """The metric with its edges bounded by the domain's width.

    With ``hb = 2ρ / across``: where every edge of length ``size`` in
    ``metric`` (``size`` over the square root of an eigenvalue) would be
    longer than ``hb``, the metric was coarser than the domain there, and
    its elements become the domain's: the tensor becomes isotropic, of edge
    ``hb``. Elsewhere its longest edge is capped at ``3 hb`` (the medial
    metric's default aspect: an element much longer than a curved stroke is
    wide cannot follow its walls), its eigenvectors kept. ``ρ`` is the
    half-width of the piece of the mask each pixel lies in, pixels: the
    radius of the largest disk inside the mask whose centre lies within 1.5
    radii of the pixel (on a ladder of radii, ratio √2, rounded up), so that
    a strip ``w`` wide has ``ρ ≈ w / 2`` and a disk its radius up to its
    walls, and a corner of 84° or more is not a narrow part (a sharper tip
    is). On the wall of a hole (its 8-neighbours) ``hb`` is at most a
    third of the hole's perimeter in pixel edges: a one-pixel hole is a
    loop of three edges of about 1.3 px. ``hb`` is at least a pixel and grows away
    from narrow parts (and holes) by at most 0.3 per unit of distance (the
    medial metric's gradation), so that sizes change slowly enough for
    well-shaped triangles; edges within 2% of
    their bound are left alone. A medial metric of the same mask, with
    ``across`` at least this one's, keeps its shortest edges; its longest are
    capped only where its own aspect exceeds 3. On grids over 2²⁰
    pixels ``ρ`` and ``hb`` are computed on the mask averaged over blocks
    and interpolated. :func:`anigeo.mesh` applies it by default
    (``min_across``); docs/design.md, "Width bound".

    Parameters
    ----------
    metric : Metric, shape (n0, n1)
        Tensors per physical unit.
    mask : array_like bool, shape (n0, n1)
        The domain (True inside), not empty.
    across : float
        Least number of edges across the local width ``2ρ`` (> 0).
    size : float
        The metric edge length the mesh will use (1 for ``size="unit"``).
    spacing : float
        Physical size of a pixel.

    Returns
    -------
    Metric, shape (n0, n1)
        ``metric`` itself when no pixel of ``mask`` needs the bound.

    Examples
    --------
    A uniform 8 px size on a strip 5 px wide: edges of at most 2.5 px across it.

    >>> import numpy as np
    >>> from anigeo import Metric, width_bounded_metric
    >>> mask = np.zeros((20, 60), bool)
    >>> mask[8:13, 5:55] = True
    >>> H = width_bounded_metric(Metric.constant(np.eye(2) / 64, mask.shape), mask)
    >>> bool(1 / np.sqrt(H.h00[10, 30]) < 3.0 and 1 / np.sqrt(H.h11[10, 30]) < 3.0)
    True
    """
    if not isinstance(metric, Metric):
        raise TypeError(f"metric must be an anigeo.Metric, got {type(metric).__name__}")
    m = grid_mask(mask)
    if not m.any():
        raise ValueError("mask is empty (no True pixel)")
    if m.shape != metric.shape:
        raise ValueError(f"mask has shape {m.shape}, the metric {metric.shape}")
    acr = positive_number(across, "across")
    s = positive_number(size, "size")
    sp = grid_spacing(spacing)
    return bound_to_width(metric, m, acr, s, sp)[0]
