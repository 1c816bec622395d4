"""Metric design: Fig. 5 (sparse structure tensor → dense field → metric) and Fig. 1's surface."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..marching.propagation import fast_marching
from ..metric import (
    TensorField,
    complete_tensor_field,
    confidence_region,
    eigen_mapping,
    structure_tensor,
    surface_metric,
)
from ..plot import distance as plot_distance
from ..plot import save_figure, subplots
from ..plot import tensors as plot_tensors


def dashed_curves(n: int, seed: int = 5, noise: float = 0.06) -> np.ndarray:
    """Noisy image of three dashed curves (a circle arc, a sine, a line), gray levels in [0, 1]."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, 4000)
    curves = [
        np.stack([0.5 + 0.3 * np.cos(2.6 * np.pi * t + 0.3), 0.5 + 0.3 * np.sin(2.6 * np.pi * t)]),
        np.stack([0.15 + 0.08 * np.sin(3 * np.pi * t), 0.1 + 0.8 * t]),
        np.stack([0.9 - 0.75 * t, 0.12 + 0.1 * t]),
    ]
    mask = np.zeros((n, n), bool)
    for xy in curves:
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=1)))])
        on = (s * n / 12.0) % 1.0 < 0.7  # dashes of ~8 px every 12 px
        ij = np.clip(np.rint(xy[:, on].T * (n - 1)).astype(int), 0, n - 1)
        mask[ij[:, 0], ij[:, 1]] = True
    from scipy import ndimage

    img = np.exp(-(ndimage.distance_transform_edt(~mask) ** 2) / 1.5)
    return np.clip(img + rng.normal(0.0, noise, img.shape), 0.0, 1.0)


def fig5_design(out: Path, quick: bool) -> list[Path]:
    """Structure tensor, confidence region, diffusion completion and the eq. 9 metric."""
    n = 128 if quick else 320
    img = dashed_curves(n)
    T = structure_tensor(img, sigma=1.5, sigma_grad=1.5)
    top = float(T.eigen()[0].max())
    T = TensorField._from_components(T.h00 / top, T.h01 / top, T.h11 / top, "T")
    region = confidence_region(T, eps=0.05, min_strength=0.01)
    Td, info = complete_tensor_field(T, region, return_info=True)
    H = eigen_mapping(Td, eta=0.05)
    prop = fast_marching(H, [[0.5 * n, 0.8 * n]])
    step = max(4, n // 32)
    fig, axes = subplots(2, 3, figsize=(13, 9))
    ax = axes.ravel()
    ax[0].imshow(img, cmap="gray")
    ax[0].set_title("image f: noisy dashed curves", fontsize=9)
    plot_tensors(T, img, ax[1], step=step, title="structure tensor T (eq. 8)")
    ax[2].imshow(img, cmap="gray")
    ax[2].imshow(np.ma.masked_where(~region, region), cmap="autumn", alpha=0.9)
    ax[2].set_title(f"confidence region, alpha > 0.95 ({100 * region.mean():.1f}% px)", fontsize=9)
    plot_tensors(
        Td, img, ax[3], step=step, title=f"dense field T^d (Laplace, {info['solver']} solver)"
    )
    plot_tensors(H, img, ax[4], step=step, normalize="each", title="metric H (eq. 9), unit balls")
    plot_distance(prop, ax[5], levels=15, background=img, title="geodesic distance in H")
    for a in ax[:3]:
        a.set_xticks([])
        a.set_yticks([])
    fig.suptitle("Fig. 5 - from a sparse structure tensor to a dense anisotropic metric")
    return [save_figure(fig, out / "fig5_design.png")]


def bumps(n: int) -> np.ndarray:
    """A height field of three Gaussian bumps, in pixels."""
    ii, jj = np.mgrid[0:n, 0:n] / (n - 1)
    z = np.zeros((n, n))
    for ci, cj, s, h in ((0.35, 0.35, 0.12, 0.45), (0.65, 0.7, 0.15, 0.6), (0.7, 0.25, 0.08, 0.3)):
        z += h * np.exp(-((ii - ci) ** 2 + (jj - cj) ** 2) / (2 * s * s))
    return z * n


def fig1_surface(out: Path, quick: bool) -> list[Path]:
    """Distance on a height field from its top, with the first fundamental form."""
    n = 128 if quick else 300
    z = bumps(n)
    H = surface_metric(z)
    top = np.unravel_index(np.argmax(z), z.shape)
    prop = fast_marching(H, [top])
    fig, axes = subplots(1, 3, figsize=(13, 4.6))
    axes[0].imshow(z, cmap="terrain")
    axes[0].contour(z, levels=10, colors="k", linewidths=0.4)
    axes[0].set_title("height field z(i, j)", fontsize=9)
    axes[0].set_xticks([])
    axes[0].set_yticks([])
    plot_tensors(H, z, axes[1], step=max(6, n // 20), normalize="each", cmap="terrain")
    axes[1].set_title("H = Id + grad z grad z^T (unit balls)", fontsize=9)
    plot_distance(prop, axes[2], levels=20, title="geodesic distance on the surface from the top")
    fig.suptitle("Fig. 1 (right) - 3D surface: metric is the first fundamental form")
    return [save_figure(fig, out / "fig1_surface.png")]


FIGURES = [("fig5_design", fig5_design), ("fig1_surface", fig1_surface)]
