"""Metric design for grouping: the §3 chain at a scale the image can carry.

See docs/design.md, "Grouping". The paper's chain (structure tensor,
confidence region, completion, eigen mapping; :func:`anigeo.grouping_metric`)
needs orientation in the image at the tensor's scale: dashes give it, a
drawing of isolated dots does not (the tensor of a dot is isotropic and the
confidence region is empty). :func:`design_metric` measures that orientation
where it matters, at the points, and when it is missing first takes a scale
from the point spacing (blurred dots become ridges), then blends toward the
isotropic metric, with an :class:`OrientationWarning`: as far as the
tensor's anisotropy at the points falls short, or the metric's anisotropy
along the chords the points themselves trace (dots too far apart to merge
into ridges leave each dot's own ring in the tensor, anisotropic at the
points yet running across the curves). It never raises on a valid image.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..metric import Metric, grouping_metric, isotropic_image_metric, structure_tensor
from .fragments import GroupingWarning
from .graph import CONTINUATION_ANGLE, MIN_COHERENCE, point_orientations, point_spacing

__all__ = [
    "OrientationWarning",
    "MetricDesign",
    "design_metric",
    "RELIABLE_ANISOTROPY",
    "ISOTROPIC_ANISOTROPY",
    "ALONG_ISOTROPIC",
    "DATA_SCALE",
]

#: Median anisotropy ``α(T)`` at the points (the larger of two poolings, σ and
#: 2σ; 0 at points on no image feature) from which the image's orientation is
#: used as it is. Measured at the default scale on tuning scenes (seed 100):
#: dashes 0.52-0.99 (short dashes at 12 px spacing the lowest), fragment tips
#: 0.57-0.61 (a broken line, the vessel map), dots 0.07-0.09, dots in clutter
#: 0.41-0.48.
RELIABLE_ANISOTROPY = 0.5

#: Median anisotropy at or below which the metric is the isotropic one; the
#: isotropic share grows linearly in between. Not tuned: no tuning scene falls
#: between the two after the data scale (a safety margin, not a fit).
ISOTROPIC_ANISOTROPY = 0.25

#: Anisotropy of the metric along the chords the points trace (signed, see
#: ``MetricDesign.along``; only when the image had no orientation at the
#: given scale) at or below which the metric is the isotropic one; from
#: RELIABLE_ANISOTROPY down to it the isotropic share grows linearly.
#: Measured on dotted tuning scenes (seed 100, 12-28 px): separated,
#: parallel, tangent, curvy and many 0.48-0.85, the horse outline 0.64-0.84;
#: sparse and touching 0.27-0.69; the coin outlines 0.71-0.74 at 12 px,
#: 0.29-0.32 at 18 px, 0.21-0.24 at 24 px. Tuned on the tuning seeds (0.25,
#: 0.35, 0.45 tried; docs/design.md, "Grouping").
ALONG_ISOTROPIC = 0.35

#: Data scale: ``sigma_grad = DATA_SCALE x`` the spacing of the points along
#: their curves (:func:`~anigeo.grouping.graph.point_spacing`: the median
#: distance to the second nearest point, unless a close parallel curve
#: crowds the points), ``sigma`` half of it. Tuned on the dot renderings of
#: the tuning seeds (0.4, 0.5, 0.6 tried: F1 0.910, 0.924, 0.924; exact
#: curves 0.63, 0.55, 0.49; 0.4 has the best sum).
DATA_SCALE = 0.4


class OrientationWarning(GroupingWarning):
    """The image holds no reliable orientation at the given scale; the metric was adapted."""


@dataclass
class MetricDesign:
    """What :func:`design_metric` did.

    Attributes
    ----------
    sigma, sigma_grad : float
        The structure tensor's scale used, pixels.
    anisotropy : float
        Median anisotropy of the structure tensor at the points at that scale.
    isotropic_share : float
        Weight of the isotropic metric in the blend, in [0, 1] (0: the §3 chain).
    note : str or None
        The warning issued, if any.
    along : float or None
        When the image had no reliable orientation at the given scale: the
        median anisotropy of the anisotropic metric along the chords the
        points trace (signed, on the scale of ``anisotropy``; negative where
        the metric favours crossing them), which bounds the blend too. None
        otherwise, or when the points trace no chord.
    """

    sigma: float
    sigma_grad: float
    anisotropy: float
    isotropic_share: float
    note: str | None = None
    along: float | None = None


def _on_features(img, points, sigma) -> np.ndarray:
    """Whether each point lies on an image feature (within 1 px), either polarity.

    A feature pixel of the image smoothed by ``sigma`` stands out from the
    median by more than 3 robust standard deviations (1.4826 MAD). Points on
    dashes or dots do; points on noise or a flat image do not, and there the
    anisotropy of the tensor, however large, says nothing.
    """
    from scipy import ndimage

    f = ndimage.gaussian_filter(img, max(float(sigma), 0.5))
    med = float(np.median(f))
    mad = 1.4826 * float(np.median(np.abs(f - med)))
    feature = ndimage.maximum_filter(np.abs(f - med) > max(3.0 * mad, 1e-12), size=3)
    ij = np.clip(np.rint(points).astype(np.int64), 0, np.array(img.shape) - 1)
    return feature[ij[:, 0], ij[:, 1]]


def _anisotropy_at(img, points, sigma, sigma_grad, support) -> float:
    """Median anisotropy of the structure tensor at the points; 0 off the features.

    At each point the larger of the tensor's anisotropy pooled over ``sigma``
    and over ``2 sigma``: at the tip of a fragment (``fragment_endpoints``)
    the wider pooling reaches the fragment's flanks, while a dot stays
    isotropic at any pooling.
    """
    from scipy import ndimage

    vals = np.zeros(points.shape[0])
    for s in (sigma, 2.0 * sigma):
        alpha = structure_tensor(img, sigma=s, sigma_grad=sigma_grad).anisotropy()
        vals = np.maximum(vals, ndimage.map_coordinates(alpha, points.T, order=1, mode="nearest"))
    return float(np.median(np.where(support, vals, 0.0)))


def _point_chords(points) -> np.ndarray:
    """Chords the points themselves trace: from each point to its nearest neighbour on each side.

    A side is one half of the point's own axis (:func:`point_orientations`,
    where its coherence reaches ``MIN_COHERENCE``); a neighbour counts when
    its chord makes at most ``CONTINUATION_ANGLE`` with that axis, the
    chords good continuation would let through. Shape (C, 2), index pairs
    ``i < j``, each once.
    """
    from scipy.spatial import cKDTree

    axis, coherence = point_orientations(points)
    k = min(points.shape[0], 9)
    d, idx = cKDTree(points).query(points, k=k)
    u = points[idx[:, 1:]] - points[:, None, :]
    cos = np.einsum("nkd,nd->nk", u, axis) / np.maximum(d[:, 1:], 1e-300)
    aligned = (np.abs(cos) >= np.cos(np.radians(CONTINUATION_ANGLE))) & (
        coherence >= MIN_COHERENCE
    )[:, None]
    chords = []
    for side in (cos > 0, cos < 0):
        ok = aligned & side
        has = ok.any(axis=1)
        first = ok.argmax(axis=1)  # neighbours come nearest first
        rows = np.flatnonzero(has)
        chords.append(np.stack([rows, idx[rows, 1 + first[rows]]], axis=1))
    c = np.sort(np.concatenate(chords), axis=1)
    return np.unique(c, axis=0) if c.size else c.reshape(0, 2)


def _anisotropy_along(H: Metric, points) -> float | None:
    """Median anisotropy of ``H`` along the chords the points trace, signed; None without chords.

    At three points of each chord (its quarters), ``1 - 2 uᵀHu / tr H`` for
    the chord's direction ``u``: ``α(H) cos 2θ`` with ``θ`` the angle between
    the chord and ``H``'s cheap axis, on the scale of ``α``. 1 where travel
    along the chord is as cheap as ``H`` allows, 0 for an isotropic ``H``,
    negative where ``H`` favours crossing it. Averaged over the chord, then
    the median over the chords.
    """
    from scipy import ndimage

    c = _point_chords(points)
    if c.shape[0] == 0:
        return None
    a, b = points[c[:, 0]], points[c[:, 1]]
    u = (b - a) / np.maximum(np.linalg.norm(b - a, axis=1, keepdims=True), 1e-300)
    vals = np.zeros(c.shape[0])
    for t in (0.25, 0.5, 0.75):
        x = (a + t * (b - a)).T
        h00, h01, h11 = (
            ndimage.map_coordinates(f, x, order=1, mode="nearest") for f in (H.h00, H.h01, H.h11)
        )
        along = h00 * u[:, 0] ** 2 + 2.0 * h01 * u[:, 0] * u[:, 1] + h11 * u[:, 1] ** 2
        vals += (1.0 - 2.0 * along / np.maximum(h00 + h11, 1e-300)) / 3.0
    return float(np.median(vals))


def _normalised(H: Metric) -> np.ndarray:
    """Components of ``H`` divided by its mean area scale ``sqrt(det H)``."""
    lam1, lam2, _ = H.eigen()
    scale = float(np.mean(np.sqrt(np.abs(lam1 * lam2))))
    return np.stack([H.h00, H.h01, H.h11], axis=-1) / max(scale, 1e-300)


def design_metric(
    img,
    points,
    *,
    sigma: float,
    sigma_grad: float | None,
    eps: float,
    eta: float,
    iso_floor: float,
    iso_kind: str,
    adapt: bool = True,
) -> tuple[Metric, MetricDesign]:
    """The anisotropic grouping metric of an image, adapted when it has no orientation.

    Parameters
    ----------
    img : ndarray float, shape (n0, n1)
        Validated gray image.
    points : ndarray float, shape (N, 2)
        Validated points, pixels.
    sigma, sigma_grad, eps, eta : float
        Of :func:`anigeo.grouping_metric` (``sigma_grad`` None: its default).
    iso_floor, iso_kind
        Of :func:`anigeo.isotropic_image_metric`, for the blend.
    adapt : bool
        False: the §3 chain at the given scale, as the paper (it raises
        ``ValueError`` when the confidence region is empty).

    Returns
    -------
    Metric
    MetricDesign

    Examples
    --------
    A row of isolated dots: no orientation at 1.5 px, so the scale comes from
    their spacing (10 px), with a warning.

    >>> import warnings
    >>> import numpy as np
    >>> from anigeo.grouping.design import design_metric
    >>> image = np.zeros((40, 80))
    >>> points = np.array([[20.0, j] for j in range(10, 71, 10)])
    >>> image[20, 10:71:10] = 1.0
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     H, how = design_metric(image, points, sigma=1.5, sigma_grad=1.5, eps=0.05,
    ...                            eta=0.005, iso_floor=0.05, iso_kind="gradient")
    >>> how.sigma_grad, how.isotropic_share, caught[0].category.__name__
    (4.0, 0.0, 'OrientationWarning')
    """
    sg = 1.0 if sigma_grad is None else float(sigma_grad)
    chain = {"eps": eps, "eta": eta}
    support = _on_features(img, points, sigma)
    if not adapt:
        H = grouping_metric(img, sigma=sigma, sigma_grad=sg, **chain)
        return H, MetricDesign(sigma, sg, _anisotropy_at(img, points, sigma, sg, support), 0.0)
    rho = rho_given = _anisotropy_at(img, points, sigma, sg, support)
    s_use, sg_use, notes = sigma, sg, []
    if rho < RELIABLE_ANISOTROPY:
        gap = point_spacing(points)
        sg_data = DATA_SCALE * gap
        if sg_data > sg:
            rho_data = _anisotropy_at(img, points, 0.5 * sg_data, sg_data, support)
            if rho_data > rho:
                notes.append(
                    f"used sigma_grad={sg_data:.3g}, sigma={0.5 * sg_data:.3g} px from the point "
                    f"spacing ({gap:.3g} px; median anisotropy {rho_data:.2f} there)"
                )
                s_use, sg_use, rho = 0.5 * sg_data, sg_data, rho_data
    span = RELIABLE_ANISOTROPY - ISOTROPIC_ANISOTROPY
    share = float(np.clip((RELIABLE_ANISOTROPY - rho) / span, 0.0, 1.0))
    H_aniso = None
    if share < 1.0:
        try:
            H_aniso = grouping_metric(img, sigma=s_use, sigma_grad=sg_use, **chain)
        except ValueError as exc:  # an empty confidence region, a flat image
            share = 1.0
            notes.append(f"the anisotropic chain failed ({exc})")
    along = None
    if H_aniso is not None and rho_given < RELIABLE_ANISOTROPY:
        # The tensor of dots at the data scale can be anisotropic at the
        # points and still run across the curves (each dot's own ring, a
        # confidence region off the curves): what counts is how the metric
        # runs along the chords the points trace (docs/design.md, "Grouping").
        along = _anisotropy_along(H_aniso, points)
        if along is not None and along < RELIABLE_ANISOTROPY:
            span_along = RELIABLE_ANISOTROPY - ALONG_ISOTROPIC
            share_along = float(np.clip((RELIABLE_ANISOTROPY - along) / span_along, 0.0, 1.0))
            if share_along > share:
                notes.append(f"the metric's anisotropy along the points' chords is {along:.2f}")
                share = share_along
    if share > 0:
        notes.append(
            "used the isotropic metric"
            if share == 1.0
            else f"blended {share:.0%} toward the isotropic metric"
        )
    H = H_aniso
    if share > 0:
        H_iso = isotropic_image_metric(
            img, floor=iso_floor, kind=iso_kind, sigma=s_use, sigma_grad=sg_use
        )
        if H_aniso is None:
            H = H_iso
        else:
            H = Metric((1 - share) * _normalised(H_aniso) + share * _normalised(H_iso))
    note = None
    if notes:
        off = float(np.mean(~support))
        where = f"; {off:.0%} of the points lie on no image feature" if off >= 0.05 else ""
        note = (
            f"the image has no reliable orientation at the points at sigma_grad={sg:g} px "
            f"(median anisotropy {rho_given:.2f}, below {RELIABLE_ANISOTROPY}{where}): "
            + "; ".join(notes)
        )
        warnings.warn(note, OrientationWarning, stacklevel=3)
    return H, MetricDesign(s_use, sg_use, rho, share, note, along)
