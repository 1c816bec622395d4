"""Front propagation (paper Fig. 3) and Voronoi/Delaunay with decreasing anisotropy (Fig. 4)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..marching.propagation import fast_marching
from ..metric import Metric, TensorField, eigen_mapping, structure_tensor
from ..plot import distance as plot_distance
from ..plot import save_figure, subplots
from ..plot.graphs import delaunay_graph
from ..voronoi import farthest_point_sampling, voronoi_diagram


def texture(n: int) -> np.ndarray:
    """Gray image of curved stripes (a wavy fingerprint-like texture), values in [0, 1]."""
    ii, jj = np.mgrid[0:n, 0:n] / (n - 1)
    phase = 2 * np.pi * 9 * (ii + 0.12 * np.sin(2 * np.pi * 1.3 * jj) + 0.3 * jj**2)
    return 0.5 + 0.5 * np.sin(phase)


def texture_metric(n: int) -> tuple[Metric, np.ndarray]:
    """Metric of eq. 9 from the structure tensor (eq. 8) of :func:`texture`; travel is cheap
    along the stripes."""
    f = texture(n)
    T = structure_tensor(f, sigma=max(2.0, n / 64), sigma_grad=1.0)
    comps = T.components()
    comps = comps / np.abs(comps).max()
    return eigen_mapping(TensorField(comps), eta=0.05), f


def _grid_seeds(n: int) -> np.ndarray:
    c = np.array([0.2, 0.5, 0.8]) * (n - 1)
    return np.array([(a, b) for a in c for b in c])


def fig3_front_propagation(out: Path, quick: bool) -> list[Path]:
    """Distance map of 9 seeds at four stages of the fast marching."""
    n = 96 if quick else 256
    metric, f = texture_metric(n)
    seeds = _grid_seeds(n)
    final = fast_marching(metric, seeds)
    umax = final.max_distance()[0]
    fig, axes = subplots(1, 4, figsize=(15, 4.2))
    for ax, frac in zip(axes, (0.15, 0.35, 0.6, 1.0), strict=True):
        prop = fast_marching(metric, seeds, stop_value=frac * umax) if frac < 1 else final
        plot_distance(
            prop,
            ax,
            background=f,
            show_voronoi=frac == 1.0,
            title=f"U <= {frac * umax:.3g}" if frac < 1 else "final, with Voronoi cells",
        )
    fig.suptitle("Fig. 3 - anisotropic front propagation from 9 starting points")
    return [save_figure(fig, out / "fig3_front_propagation.png")]


def fig4_voronoi_delaunay(out: Path, quick: bool) -> list[Path]:
    """Distances and Voronoi/Delaunay (geodesic edges) as the anisotropy decreases."""
    n = 96 if quick else 256
    count = 14 if quick else 40
    metric, _ = texture_metric(n)
    alphas = (0.95, 0.7, 0.4, 0.0)
    fig, axes = subplots(2, 4, figsize=(15, 7.8))
    for col, alpha in enumerate(alphas):
        m = metric.with_anisotropy(alpha)
        p1 = fast_marching(m, [(n - 1) / 2, (n - 1) / 2])
        plot_distance(p1, axes[0, col], levels=12, title=f"alpha = {alpha}")
        prop = farthest_point_sampling(m, count)
        d = voronoi_diagram(prop)
        delaunay_graph(
            d,
            axes[1, col],
            title=f"alpha = {alpha}: {len(d.triangles)} triangles, "
            f"{len(d.isolated_seeds())} isolated",
        )
    fig.suptitle("Fig. 4 - Voronoi diagrams and geodesic Delaunay graphs, decreasing anisotropy")
    return [save_figure(fig, out / "fig4_voronoi_delaunay.png")]


FIGURES = [
    ("fig3_front_propagation", fig3_front_propagation),
    ("fig4_voronoi_delaunay", fig4_voronoi_delaunay),
]
