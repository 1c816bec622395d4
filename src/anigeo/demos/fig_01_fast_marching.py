"""Distance maps and Voronoi diagrams (paper Figs. 1, 2 and 4, first part)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..marching.geodesics import geodesic
from ..marching.propagation import fast_marching
from ..metric import Metric
from ..plot import distance as plot_distance
from ..plot import save_figure, subplots


def _grid(quick: bool) -> int:
    return 128 if quick else 300


def _random_seeds(n: int, count: int, rng, domain=None) -> np.ndarray:
    pts = []
    while len(pts) < count:
        p = rng.uniform(0, n - 1, size=2)
        if domain is None or domain[int(round(p[0])), int(round(p[1]))]:
            pts.append(p)
    return np.array(pts)


def circular_field(n: int, alpha: float) -> Metric:
    """Tensors whose cheap direction runs along circles about the centre, anisotropy ``alpha``."""
    ii, jj = np.mgrid[0:n, 0:n].astype(float)
    c = (n - 1) / 2
    radial = np.arctan2(jj - c, ii - c)  # e1 (expensive) points away from the centre
    ratio = (1 + alpha) / (1 - alpha)
    return Metric.from_eigen(radial, ratio, 1.0)


def fig1_metrics(out: Path, quick: bool) -> list[Path]:
    """Euclidean, Euclidean on a domain with a hole, isotropic from an image."""
    import skimage.data
    import skimage.transform

    n = _grid(quick)
    rng = np.random.default_rng(1)
    ii, jj = np.mgrid[0:n, 0:n]
    c = (n - 1) / 2
    hole = (ii - c) ** 2 + (jj - 0.55 * n) ** 2 > (0.18 * n) ** 2
    img = skimage.transform.resize(skimage.data.camera().astype(float) / 255, (n, n))
    cases = [
        ("Euclidean", Metric.constant(np.eye(2), (n, n)), None, None),
        ("Euclidean, domain with a hole", Metric.constant(np.eye(2), (n, n)), hole, None),
        ("isotropic, W = 0.05 + image", Metric.isotropic(0.05 + img), None, img),
    ]
    fig, axes = subplots(2, 3, figsize=(12, 8))
    for col, (name, metric, dom, bg) in enumerate(cases):
        start = np.array([[0.2 * n, 0.2 * n]])
        p1 = fast_marching(metric, start, domain=dom)
        plot_distance(p1, axes[0, col], levels=15, show_voronoi=False, title=name)
        seeds = _random_seeds(n, 12, rng, dom)
        p2 = fast_marching(metric, seeds, domain=dom)
        plot_distance(p2, axes[1, col], background=bg, title=f"{name}: Voronoi, 12 seeds")
    fig.suptitle("Fig. 1 - metrics, distance maps and geodesic Voronoi diagrams")
    return [save_figure(fig, out / "fig1_metrics.png")]


def fig4_decreasing_anisotropy(out: Path, quick: bool) -> list[Path]:
    """Distance from the centre and Voronoi cells as the anisotropy decreases."""
    n = _grid(quick)
    rng = np.random.default_rng(4)
    seeds = _random_seeds(n, 20, rng)
    alphas = (0.95, 0.8, 0.5, 0.0)
    fig, axes = subplots(2, 4, figsize=(15, 7.8))
    # Fig. 2: geodesics from points on the boundary to the seed
    t = np.linspace(0, 1, 7)[:-1]
    ends = np.concatenate(
        [np.stack([t, 0 * t], 1), np.stack([0 * t + 1, t], 1), np.stack([1 - t, 0 * t + 1], 1)]
        + [np.stack([0 * t, 1 - t], 1)]
    ) * (n - 1)
    for col, alpha in enumerate(alphas):
        metric = circular_field(n, alpha)
        p1 = fast_marching(metric, [0.3 * n, 0.5 * n])
        plot_distance(p1, axes[0, col], levels=15, title=f"alpha = {alpha}")
        for e in ends:
            g = geodesic(p1, e)
            axes[0, col].plot(g[:, 1], g[:, 0], "r-", lw=0.8)
        p2 = fast_marching(metric, seeds)
        plot_distance(p2, axes[1, col], title=f"Voronoi, alpha = {alpha}")
    fig.suptitle("Figs. 2 and 4 - distance, geodesics and Voronoi cells with decreasing anisotropy")
    return [save_figure(fig, out / "fig4_anisotropy.png")]


FIGURES = [("fig1_metrics", fig1_metrics), ("fig4_anisotropy", fig4_decreasing_anisotropy)]
