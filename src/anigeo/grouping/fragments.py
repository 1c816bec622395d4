"""Fragments of an image as grouping input: their end points, and whether it shows curves.

See docs/design.md, "Grouping". :func:`fragment_endpoints` proposes the
points (and, with ``pairs=True``, the fragments joining them) for
:func:`anigeo.group`; :func:`sparse_curve_check` says why an image does not
look like sparse curves, the input grouping is made for.
"""

from __future__ import annotations

import warnings

import numpy as np

from .._validate import image_array, positive_number

__all__ = [
    "GroupingWarning",
    "ImageContentWarning",
    "fragment_endpoints",
    "sparse_curve_check",
    "MAX_CURVE_COVER",
    "MAX_STROKE_WIDTH",
]

#: Largest share of the image the curves' bright (or dark) side may cover.
#: Measured (Otsu mask of the image smoothed by 1 px): the benchmark scenes
#: cover 0.3-15% (clutter the most), a vessel map 5%, photos 42-97%, text 80%,
#: the Canny edges of text 25%.
MAX_CURVE_COVER = 0.2

#: Widest mean stroke, pixels (mask area over skeleton length). Measured: the
#: scenes and vessel maps 4-5 px, photos 19-44 px, text 13 px.
MAX_STROKE_WIDTH = 8.0


class GroupingWarning(RuntimeWarning):
    """Base class of the warnings of :mod:`anigeo.grouping`."""


class ImageContentWarning(GroupingWarning):
    """The image does not look like sparse curves (a photo, text, large blobs)."""


def _bright_mask(img, sigma, invert, threshold=None):
    import skimage.filters
    from scipy import ndimage

    f = 1.0 - img if invert else img
    if sigma > 0:
        f = ndimage.gaussian_filter(f, sigma)
    if threshold is None:
        if float(f.max()) <= float(f.min()):
            return np.zeros(f.shape, dtype=bool)
        threshold = skimage.filters.threshold_otsu(f)
    return f > threshold


def _drop_small(mask, min_size):
    from scipy import ndimage

    if min_size <= 1:
        return mask
    # By hand rather than remove_small_objects, whose keyword changed in skimage 0.26.
    lab, _ = ndimage.label(mask, structure=np.ones((3, 3)))
    keep = np.bincount(lab.ravel()) >= int(min_size)
    keep[0] = False
    return keep[lab]


def _mask_reasons(mask, skel) -> list[str]:
    out = []
    cover = float(mask.mean())
    if cover > MAX_CURVE_COVER:
        out.append(f"its curves would cover {cover:.0%} of it (sparse curves cover a few %)")
    if mask.any():
        width = float(mask.sum()) / max(int(skel.sum()), 1)
        if width > MAX_STROKE_WIDTH:
            out.append(f"its strokes are {width:.0f} px wide on average (curves: a few px)")
    return out


def sparse_curve_check(image, *, sigma: float = 1.0, invert: bool | None = None) -> list[str]:
    """Why an image does not look like sparse curves (an empty list: it does).

    The image smoothed by ``sigma`` is thresholded (Otsu) into its bright
    part, or its dark part with ``invert``; sparse curves cover at most
    :data:`MAX_CURVE_COVER` of the image in strokes at most
    :data:`MAX_STROKE_WIDTH` wide on average (mask area over skeleton
    length). A photo, text or large blobs fail; an image with no contrast
    passes (there is nothing to say about it).

    Parameters
    ----------
    image : array_like, shape (n0, n1)
    sigma : float
        Smoothing before the threshold, pixels (≥ 0).
    invert : bool, optional
        Curves are dark on a bright background. None: whichever side is
        sparser.

    Returns
    -------
    list of str
        Reasons, in words.

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo.grouping.fragments import sparse_curve_check
    >>> image = np.zeros((60, 60))
    >>> image[20, 5:55] = 1.0
    >>> sparse_curve_check(image)
    []
    >>> image[:, :30] = 1.0  # half of it bright
    >>> for reason in sparse_curve_check(image):
    ...     print(reason)
    its curves would cover 50% of it (sparse curves cover a few %)
    its strokes are 56 px wide on average (curves: a few px)
    """
    import skimage.morphology

    img = image_array(image, channels=False)
    sigma = positive_number(sigma, "sigma", allow_zero=True)
    sides = (False, True) if invert is None else (bool(invert),)
    best: list[str] | None = None
    for side in sides:
        mask = _drop_small(_bright_mask(img, sigma, side), 6)
        reasons = _mask_reasons(mask, skimage.morphology.skeletonize(mask))
        if best is None or len(reasons) < len(best):
            best = reasons
    return best or []


def _skeleton_pairs(skel, ends) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """For every skeleton component with two or more end pixels, its two farthest apart.

    Distances run along the skeleton (8-neighbour steps, diagonals √2).
    """
    from scipy import ndimage
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    lab, n = ndimage.label(skel, structure=np.ones((3, 3)))
    ij = np.argwhere(skel)
    index = -np.ones(skel.shape, dtype=np.int64)
    index[ij[:, 0], ij[:, 1]] = np.arange(ij.shape[0])
    rows, cols, vals = [], [], []
    n0, n1 = skel.shape
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = ij
        b = ij + (di, dj)
        ok = (b[:, 0] < n0) & (b[:, 1] >= 0) & (b[:, 1] < n1)
        a, b = a[ok], b[ok]
        hit = skel[b[:, 0], b[:, 1]]
        rows.append(index[a[hit, 0], a[hit, 1]])
        cols.append(index[b[hit, 0], b[hit, 1]])
        vals.append(np.full(int(hit.sum()), np.hypot(di, dj)))
    graph = coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(ij.shape[0],) * 2,
    ).tocsr()
    end_ij = np.argwhere(ends)
    by_comp: dict[int, list[int]] = {}
    for k, (i, j) in enumerate(end_ij):
        by_comp.setdefault(int(lab[i, j]), []).append(k)
    out = []
    for comp in sorted(by_comp):
        ks = by_comp[comp]
        if len(ks) < 2:
            continue
        if len(ks) == 2:
            a, b = ks
        else:
            src = index[end_ij[ks, 0], end_ij[ks, 1]]
            dist = dijkstra(graph, directed=False, indices=src)[:, src]
            dist[~np.isfinite(dist)] = -1
            x, y = np.unravel_index(int(np.argmax(dist)), dist.shape)
            a, b = ks[x], ks[y]
        out.append((tuple(end_ij[a]), tuple(end_ij[b])))
    return out


def fragment_endpoints(
    image,
    *,
    source: str = "image",
    sigma: float = 1.0,
    threshold: float | None = None,
    invert: bool = False,
    min_size: int = 6,
    tensor_sigma: float = 2.0,
    eps: float = 0.05,
    pairs: bool = False,
):
    """End points of the salient fragments of an image (points for :func:`group`).

    The image is turned into a binary map of fragments, which is thinned to
    one-pixel skeletons (``skimage.morphology.skeletonize``); a skeleton
    pixel with exactly one 8-neighbour on the skeleton is an end point, and a
    skeleton reduced to a single pixel gives one point. An image that does
    not look like sparse curves (:func:`sparse_curve_check`) gives an
    :class:`ImageContentWarning`.

    Parameters
    ----------
    image : array_like, shape (n0, n1)
        Gray image.
    source : {"image", "confidence"}
        ``"image"``: threshold the gray levels after a Gaussian smoothing of
        width ``sigma`` (bright fragments; see ``invert``). ``"confidence"``:
        threshold the edge energy ``trace T`` of the structure tensor inside
        the confidence region ``{α(T) > 1 - eps}`` (polarity free; dashes
        appear as their two flanks merged by ``tensor_sigma``).
    sigma : float
        Smoothing before thresholding, pixels (``source="image"``); 0 for none.
    threshold : float, optional
        Threshold on the (smoothed) map. Default: Otsu's threshold of the map.
        For ``source="confidence"``, a fraction of the largest edge energy.
    invert : bool
        Fragments are dark on a bright background (``source="image"``).
    min_size : int
        Connected components of the binary map smaller than this many pixels
        are dropped as noise.
    tensor_sigma, eps : float
        Structure tensor pooling width (pixels, > 0) and confidence threshold
        (in (0, 1)) (``source="confidence"``).
    pairs : bool
        Also return the fragments: for each skeleton with two or more end
        points, the two that lie farthest apart along it (the other end
        points of a branching skeleton stay unpaired).

    Returns
    -------
    points : ndarray float64, shape (k, 2)
        End points ``(i, j)`` in pixels, sorted by row then column. Closed
        fragments (skeletons without an end) contribute no point.
    fragments : ndarray int, shape (F, 2)
        With ``pairs``: index pairs into ``points``, lower index first, for
        ``group(..., fragments=...)``.

    Raises
    ------
    TypeError, ValueError
        For a bad image or parameter (negative ``sigma``, non-finite
        ``threshold``, ...); the message names the argument.

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0
    >>> anigeo.fragment_endpoints(image, sigma=0).tolist()
    [[8.0, 3.0], [8.0, 26.0], [21.0, 3.0], [21.0, 26.0]]
    >>> points, fragments = anigeo.fragment_endpoints(image, sigma=0, pairs=True)
    >>> fragments.tolist()
    [[0, 1], [2, 3]]
    """
    import skimage.filters
    import skimage.morphology
    from scipy import ndimage

    img = image_array(image, channels=False)
    if source not in ("image", "confidence"):
        raise ValueError(f"source must be 'image' or 'confidence', got {source!r}")
    sigma = positive_number(sigma, "sigma", allow_zero=True)
    tensor_sigma = positive_number(tensor_sigma, "tensor_sigma")
    eps = positive_number(eps, "eps")
    if not eps < 1:
        raise ValueError(f"eps must lie in (0, 1), got {eps!r}")
    if threshold is not None:
        try:
            threshold = float(threshold)
        except (TypeError, ValueError):
            raise TypeError(f"threshold must be a number or None, got {threshold!r}") from None
        if not np.isfinite(threshold):
            raise ValueError(f"threshold must be finite, got {threshold!r}")
    if isinstance(min_size, bool) or not isinstance(min_size, (int, np.integer)) or min_size < 0:
        raise ValueError(f"min_size must be a number of pixels >= 0, got {min_size!r}")
    if source == "image":
        mask = _bright_mask(img, sigma, invert, threshold)
    else:  # "confidence"
        from .. import metric as design

        T = design.structure_tensor(img, sigma=tensor_sigma, sigma_grad=max(sigma, 0.5))
        region = np.asarray(design.confidence_region(T, eps=eps), dtype=bool)
        energy = T.h00 + T.h11
        if threshold is None:
            thr = skimage.filters.threshold_otsu(energy) if energy.max() > energy.min() else 0
        else:
            thr = threshold * float(energy.max())
        mask = region & (energy > thr)
    mask = _drop_small(mask, min_size)
    skel = skimage.morphology.skeletonize(mask)
    if source == "image":
        reasons = _mask_reasons(mask, skel)
        if reasons:
            hint = ""
            if not invert and not sparse_curve_check(img, sigma=sigma, invert=True):
                hint = "; its dark side does (dark curves? invert it)"
            warnings.warn(
                f"the image does not look like sparse curves: {'; '.join(reasons)}{hint}",
                ImageContentWarning,
                stacklevel=2,
            )
    nb = ndimage.convolve(skel.astype(np.int32), np.ones((3, 3), np.int32), mode="constant") - 1
    ends = skel & (nb <= 1)
    ij = np.argwhere(ends).astype(np.float64)
    order = np.lexsort((ij[:, 1], ij[:, 0])) if ij.size else np.zeros(0, dtype=np.int64)
    points = ij[order] if ij.size else np.empty((0, 2))
    if not pairs:
        return points
    rank = {(int(i), int(j)): k for k, (i, j) in enumerate(points.astype(np.int64).tolist())}
    frag = [sorted((rank[a], rank[b])) for a, b in _skeleton_pairs(skel, ends & (nb == 1))]
    frag_arr = np.asarray(sorted(frag), dtype=np.int64).reshape(-1, 2)
    return points, frag_arr
