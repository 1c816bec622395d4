"""Metric design from images: structure tensor, eigen mapping, the grouping chain (paper §3).

Every function returns a :class:`~anigeo.metric.TensorField` (positive
semi-definite, for the structure tensor and its completion) or a
:class:`~anigeo.metric.Metric` (symmetric positive definite) on the grid of
its input, indexed ``[i, j]`` = ``[row, column]``. Lengths are in pixels unless
a ``spacing`` is given.

The grouping chain of the paper is split in stages that can be called alone::

    T = structure_tensor(image, sigma=2.0)           # eq. 8, sparse and reliable near curves
    region = confidence_region(T, eps=0.05)          # Ω_α = {α(T) > 1 - ε}
    Td = complete_tensor_field(T, region)            # Laplace outside Ω_α, Neumann on the border
    H = eigen_mapping(Td, eta=0.05)                  # eq. 9, ψ(μ) = 1 / (η + |μ|)

and :func:`grouping_metric` runs it in one call.

See docs/design.md, "Metric design".
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .._validate import grid_spacing, image_array, positive_number, renamed_arguments
from ._common import _as_field, _gradient, _psd
from .completion import complete_tensor_field
from .tensor import Metric, TensorField

__all__ = [
    "structure_tensor",
    "confidence_region",
    "eigen_mapping",
    "grouping_metric",
    "isotropic_image_metric",
    "image_size_metric",
]


# --------------------------------------------------------------------------- eq. 8
def structure_tensor(image, *, sigma: float = 2.0, sigma_grad: float = 1.0) -> TensorField:
    """Structure tensor of an image (paper eq. 8): ``T = (v vᵀ) * G_σ``, ``v = (∇f)^⊥``.

    Parameters
    ----------
    image : array_like, shape (n0, n1) or (n0, n1, c)
        Gray or colour image (any value range; the tensor scales as its square).
        For a colour image the rank-one tensors of the channels are summed.
    sigma : float
        Width (standard deviation, pixels) of the Gaussian ``G_σ`` pooling the
        tensor components; 0 keeps the rank-one field ``v vᵀ``.
    sigma_grad : float
        Gaussian pre-smoothing of the image before its gradient, pixels
        (derivative-of-Gaussian filters); 0 uses plain central differences.

    Returns
    -------
    TensorField, shape (n0, n1)
        Positive semi-definite, in (gray level / pixel)². Its first eigenvector
        ``e1`` lies *along* the edges and lines of the image (``v`` is the
        gradient turned by 90°), with eigenvalue ``μ1`` about the squared
        gradient magnitude pooled over ``σ``.

    Raises
    ------
    ValueError
        Non-finite pixels (the message gives the first one), images smaller
        than 2x2, negative widths.

    Examples
    --------
    A bright line along ``j`` (row 15): the first eigenvector runs along it,
    ``θ = π/2`` from the ``i`` axis.

    >>> import numpy as np
    >>> from anigeo import structure_tensor
    >>> image = np.zeros((30, 30))
    >>> image[15, :] = 1.0
    >>> T = structure_tensor(image, sigma=2.0)
    >>> round(float(T.orientation()[13, 15]), 3), round(float(T.anisotropy()[13, 15]), 3)
    (1.571, 1.0)
    """
    img = image_array(image)
    s = positive_number(sigma, "sigma", allow_zero=True)
    sg = positive_number(sigma_grad, "sigma_grad", allow_zero=True)
    chans = img[..., None] if img.ndim == 2 else img
    t00 = np.zeros(img.shape[:2])
    t01 = np.zeros(img.shape[:2])
    t11 = np.zeros(img.shape[:2])
    for c in range(chans.shape[2]):
        gi, gj = _gradient(np.ascontiguousarray(chans[..., c]), sg)
        # v = (∇f)^⊥ = (-gj, gi): T0 = v vᵀ
        t00 += gj * gj
        t01 -= gi * gj
        t11 += gi * gi
    if s > 0:
        t00, t01, t11 = (ndimage.gaussian_filter(a, s, mode="reflect") for a in (t00, t01, t11))
    return TensorField._from_components(*_psd(t00, t01, t11), "structure tensor")


def confidence_region(T, eps: float = 0.05, *, min_strength: float = 0.0) -> np.ndarray:
    """High-confidence region ``Ω_α = {α(T) > 1 - ε}`` of a tensor field (paper §3).

    Parameters
    ----------
    T : TensorField
        Usually a :func:`structure_tensor`.
    eps : float
        Threshold in ``(0, 1]`` on the anisotropy ``α = (μ1 - μ2)/(μ1 + μ2)``
        (paper: 0.05).
    min_strength : float
        Also require ``tr T >= min_strength · max tr T``. 0 (the paper) keeps
        every anisotropic pixel; a small value (e.g. 1e-3) drops the faint,
        perfectly oriented Gaussian tails far from an isolated straight edge.

    Returns
    -------
    ndarray bool, shape (n0, n1)
        Zero tensors (anisotropy 0) are never in the region.

    Examples
    --------
    Around a straight edge every nonzero tensor is perfectly oriented, even
    in the faint Gaussian tails (24 of the 30 rows); ``min_strength`` keeps the
    strong part only.

    >>> import numpy as np
    >>> from anigeo import confidence_region, structure_tensor
    >>> image = np.zeros((30, 30))
    >>> image[15:, :] = 1.0
    >>> T = structure_tensor(image, sigma=2.0)
    >>> int(confidence_region(T).sum()), int(confidence_region(T, min_strength=0.01).sum())
    (720, 360)
    """
    T = _as_field(T)
    e = positive_number(eps, "eps")
    if e > 1:
        raise ValueError(f"eps must lie in (0, 1], got {eps!r}")
    ms = positive_number(min_strength, "min_strength", allow_zero=True)
    region = T.anisotropy() > 1.0 - e
    if ms > 0:
        tr = T.h00 + T.h11
        region &= tr >= ms * tr.max()
    return region


# --------------------------------------------------------------------------- eq. 9
def eigen_mapping(T, eta: float) -> Metric:
    """Metric of eq. 9: eigenvectors of ``T`` kept, eigenvalues mapped by ``ψ(μ) = 1/(η + |μ|)``.

    ``T = μ1 e1 e1ᵀ + μ2 e2 e2ᵀ  ⟹  H = ψ(μ1) e1 e1ᵀ + ψ(μ2) e2 e2ᵀ`` (the
    printed ``e1 e2ᵀ`` of the paper is a typo). For a structure tensor ``e1``
    runs along the curves and ``ψ(μ1) ≤ ψ(μ2)``, so travel along them is cheap.

    Parameters
    ----------
    T : TensorField, shape (n0, n1)
    eta : float
        ``η > 0`` in the units of ``T``; the metric's eigenvalues lie in
        ``(0, 1/η]`` and the anisotropy ratio is ``(η + μ1) / (η + μ2)``.

    Returns
    -------
    Metric, shape (n0, n1)

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo import TensorField, eigen_mapping
    >>> T = TensorField(np.broadcast_to([1.0, 0.0, 0.0], (30, 30, 3)))  # μ1 = 1 along i
    >>> lam1, lam2, _ = eigen_mapping(T, eta=0.1).eigen()
    >>> round(float(lam1[0, 0]), 3), round(float(lam2[0, 0]), 3)  # 1/η across, 1/(η + 1) along
    (10.0, 0.909)
    """
    T = _as_field(T)
    e = positive_number(eta, "eta")
    mu1, mu2, e1 = T.eigen()
    theta = np.arctan2(e1[..., 1], e1[..., 0])
    return Metric.from_eigen(theta, 1.0 / (e + np.abs(mu1)), 1.0 / (e + np.abs(mu2)))


def grouping_metric(
    image,
    *,
    sigma: float = 2.0,
    eps: float = 0.05,
    eta: float = 0.05,
    sigma_grad: float = 1.0,
    normalize: bool = True,
    min_strength: float = 0.01,
    solver: str = "auto",
) -> Metric:
    """The grouping metric of paper §3 in one call.

    :func:`structure_tensor` → :func:`confidence_region` →
    :func:`complete_tensor_field` → :func:`eigen_mapping`.

    Parameters
    ----------
    image : array_like, shape (n0, n1) or (n0, n1, c)
    sigma, sigma_grad : float
        Pooling width and gradient pre-smoothing of :func:`structure_tensor`, pixels.
    eps : float
        Confidence threshold of :func:`confidence_region` (paper: 0.05).
    eta : float
        ``η`` of ``ψ(μ) = 1/(η + |μ|)``. With ``normalize`` (default) the
        structure tensor is first divided by its largest eigenvalue over the
        image, so ``η`` is relative to the strongest feature and does not
        depend on the image's gray-level range.
    normalize : bool
        See ``eta``.
    min_strength : float
        Passed to :func:`confidence_region`. Not in the paper: on a noise-free
        image the faint Gaussian tails around an edge are perfectly oriented
        (``α ≈ 1``) and would enter ``Ω_α`` with values near 0, walling the
        curve in with an isotropic shell; dropping pixels whose trace is
        below 1% of the maximum avoids it (noisy images are unaffected:
        their tails are not anisotropic).
    solver : str
        Passed to :func:`complete_tensor_field`.

    Returns
    -------
    Metric, shape (n0, n1)

    Raises
    ------
    ValueError
        Bad image (NaN pixels, smaller than 2x2), a flat image (zero structure
        tensor) when ``normalize``, an empty confidence region.

    Examples
    --------
    Travel along a bright line is cheaper than across it, also beside it:

    >>> import numpy as np
    >>> from anigeo import grouping_metric
    >>> image = np.zeros((40, 40))
    >>> image[20, 5:35] = 1.0
    >>> H = grouping_metric(image)
    >>> H.shape, bool(H.h11[20, 20] < H.h00[20, 20]), bool(H.anisotropy()[20, 20] > 0.9)
    ((40, 40), True, True)
    """
    T = structure_tensor(image, sigma=sigma, sigma_grad=sigma_grad)
    if normalize:
        lam1 = T.eigen()[0]
        top = float(lam1.max())
        if top <= 0:
            raise ValueError("image is flat: its structure tensor vanishes everywhere")
        T = TensorField._from_components(T.h00 / top, T.h01 / top, T.h11 / top, "T")
    region = confidence_region(T, eps=eps, min_strength=min_strength)
    if not region.any():
        raise ValueError(
            f"confidence region is empty for eps={eps}: no pixel has anisotropy > {1 - eps:.3g}; "
            "raise eps or sigma"
        )
    Td = complete_tensor_field(T, region, solver=solver)
    return eigen_mapping(Td, eta)


# --------------------------------------------------------------------------- isotropic
@renamed_arguments(epsilon="floor")
def isotropic_image_metric(
    image,
    *,
    floor: float = 0.05,
    kind: str = "gradient",
    sigma: float = 2.0,
    sigma_grad: float = 1.0,
) -> Metric:
    """Isotropic metric ``H = W² Id`` from an image (Cohen's minimal paths, 2001).

    Parameters
    ----------
    image : array_like, shape (n0, n1) or (n0, n1, c)
    floor : float
        ``ε > 0``, the floor that keeps ``W`` finite and bounds the cost ratio
        (about ``1/ε`` between cheapest and dearest pixel). Formerly
        ``epsilon``, which still works this release, with a warning.
    kind : {"gradient", "bright", "dark"}
        ``"gradient"`` (edge-attracting, polarity free):
        ``W = 1 / (ε + g / max g)`` with ``g = sqrt(G_σ * |∇f|²)``, the pooled
        gradient magnitude (``sqrt`` of the trace of the structure tensor);
        pooling over ``σ`` makes the centre line of a thin stroke cheap too,
        where the plain ``|∇f|`` vanishes. ``"bright"``: ``W = ε + 1 - f̂``
        and ``"dark"``: ``W = ε + f̂``, with ``f̂`` the image rescaled to
        ``[0, 1]`` (intensity potentials: bright or dark curves attract).
    sigma : float
        Pooling width for ``"gradient"``, pixels (0: ``g = |∇f|``).
    sigma_grad : float
        Pre-smoothing before the gradient, pixels.

    Returns
    -------
    Metric, shape (n0, n1)
        The distance solves ``|∇U| = W``: ``W`` is a cost per pixel of length.

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo import isotropic_image_metric
    >>> image = np.zeros((30, 30))
    >>> image[15, :] = 1.0
    >>> H = isotropic_image_metric(image, kind="bright")
    >>> bool(H.h00[15, 10] < H.h00[5, 10]), float(H.anisotropy().max())
    (True, 0.0)
    """
    img = image_array(image)
    e = positive_number(floor, "floor")
    if kind == "gradient":
        T = structure_tensor(img, sigma=sigma, sigma_grad=sigma_grad)
        g = np.sqrt(T.h00 + T.h11)
        top = float(g.max())
        W = 1.0 / (e + (g / top if top > 0 else g))
    elif kind in ("bright", "dark"):
        f = img if img.ndim == 2 else img.mean(axis=2)
        lo, hi = float(f.min()), float(f.max())
        fh = (f - lo) / (hi - lo) if hi > lo else np.zeros_like(f)
        W = e + (1.0 - fh if kind == "bright" else fh)
    else:
        raise ValueError(f"kind must be 'gradient', 'bright' or 'dark', got {kind!r}")
    return Metric.isotropic(W)


def image_size_metric(
    image,
    *,
    h_min: float | None = None,
    h_max: float | None = None,
    sigma: float = 2.0,
    spacing: float = 1.0,
) -> Metric:
    """A metric for meshing that approximates an image: short edges across its edges.

    ``H = Id / h_max² + (1/h_min² - 1/h_max²) G / max tr G`` with
    ``G = ∇f ∇fᵀ`` pooled over ``sigma`` (``tr(T) Id - T`` for the structure
    tensor ``T`` of eq. 8, whose first eigenvector runs along the edges): unit
    length ``h_max`` in flat regions and along edges, down to ``h_min``
    across the strongest edge (exactly ``h_min`` where ``G`` is rank one).

    Parameters
    ----------
    image : array_like, shape (n0, n1) or (n0, n1, c)
    h_min, h_max : float, optional
        Unit lengths across the strongest edge and in flat parts, physical
        units; by default two pixels and an eighth of the image's larger side.
    sigma : float
        Pooling of the gradient tensor, pixels.
    spacing : float
        Physical size of a pixel; the metric is per physical unit.

    Returns
    -------
    Metric, shape (n0, n1)

    Examples
    --------
    A vertical edge (between columns 19 and 20): unit length ``h_min`` across
    it, ``h_max`` along it and far from it.

    >>> import numpy as np
    >>> from anigeo import image_size_metric
    >>> image = np.zeros((40, 40))
    >>> image[:, 20:] = 1.0
    >>> H = image_size_metric(image, h_min=1.0, h_max=5.0)
    >>> lam1, lam2, e1 = H.eigen()
    >>> unit = 1 / np.sqrt(np.array([lam1[20, 19], lam2[20, 19], lam1[20, 2]]))
    >>> np.round(unit, 3).tolist(), np.abs(e1[20, 19]).round(3).tolist()  # e1 across the edge
    ([1.0, 5.0, 5.0], [0.0, 1.0])
    """
    img = image_array(image)
    sp = grid_spacing(spacing)
    hi = max(img.shape[:2]) / 8 * sp if h_max is None else positive_number(h_max, "h_max")
    lo = 2.0 * sp if h_min is None else positive_number(h_min, "h_min")
    if hi < lo:
        raise ValueError(f"h_max must be >= h_min, got h_min={lo!r}, h_max={hi!r}")
    T = structure_tensor(img, sigma=sigma)
    tr = T.h00 + T.h11
    g00, g01, g11 = tr - T.h00, -T.h01, tr - T.h11
    scale = max(float((g00 + g11).max()), 1e-300)
    k = (1 / lo**2 - 1 / hi**2) / scale
    base = 1 / hi**2
    return Metric(np.stack([base + k * g00, k * g01, base + k * g11], axis=-1))
