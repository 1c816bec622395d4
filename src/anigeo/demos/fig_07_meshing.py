"""Meshing of planar domains (paper Figs. 7, 8 and 9)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..meshing.domain import Domain
from ..meshing.mesher import mesh
from ..metric import Metric
from ..plot import mesh as plot_mesh
from ..plot import save_figure


def _square(n: int) -> Domain:
    h = 1.0 / (n - 1)
    return Domain.from_polygons([[(0, 0), (0, 1), (1, 1), (1, 0)]], (n, n), h)


def fig7_rho(out: Path, quick: bool) -> list[Path]:
    """The square from its four corners, refined with decreasing ρ*."""
    n = 61 if quick else 201
    dom = _square(n)
    ii, jj = np.mgrid[0:n, 0:n] / (n - 1)
    # A field graded about the centre, stretched 3:1 along the circles: the
    # quality bound alone makes the mesh grade toward the centre, with more
    # points as rho* decreases (a uniform field is met by the corners alone).
    r = np.hypot(ii - 0.5, jj - 0.5)
    metric = Metric.from_eigen(
        np.arctan2(jj - 0.5, ii - 0.5), 1 / (0.01 + 0.4 * r) ** 2, 1 / (0.03 + 1.2 * r) ** 2
    )
    rhos = (2.0, 1.6, 1.4, 1.2) if not quick else (2.0, 1.2)
    fig, axes = plt.subplots(1, len(rhos), figsize=(3.2 * len(rhos), 3.4))
    for ax, r in zip(np.atleast_1d(axes), rhos, strict=True):
        m = mesh(dom, metric, rho=r, max_points=3000)
        plot_mesh(m, ax, title=f"ρ* = {r}: {m.n_points} points")
    return [save_figure(fig, out / "fig07_meshing_rho.png")]


def fig8_farthest(out: Path, quick: bool) -> list[Path]:
    """Farthest-point strategy (U* = 1/√3, unit edges) with several tensor fields."""
    n = 61 if quick else 201
    h = 1.0 / (n - 1)
    dom = _square(n)
    ii, jj = np.mgrid[0:n, 0:n] * h
    s = 0.12 if quick else 0.06
    fields = {
        "isotropic": Metric.constant(np.eye(2) / s**2, (n, n)),
        "constant 30°": Metric.from_eigen(np.pi / 6, 1 / (s / 2) ** 2, 1 / (2 * s) ** 2, (n, n)),
        "circular": Metric.from_eigen(
            np.arctan2(jj - 0.5, ii - 0.5), 1 / (s / 2) ** 2, 1 / (2 * s) ** 2
        ),
        "boundary layer": Metric.from_eigen(
            0.0, 1 / (s / 6 + s * np.abs(ii - 0.5)) ** 2, 1 / (2 * s) ** 2
        ),
    }
    fig, axes = plt.subplots(1, len(fields), figsize=(3.2 * len(fields), 3.4))
    for ax, (name, metric) in zip(axes, fields.items(), strict=True):
        m = mesh(dom, metric, size="unit", max_points=4000)
        plot_mesh(m, ax, metric=metric, ellipses=3, title=f"{name}: {m.n_points} points")
    return [save_figure(fig, out / "fig08_meshing_farthest.png")]


def fig9_horse(out: Path, quick: bool) -> list[Path]:
    """The horse silhouette of scikit-image with a medial-axis field."""
    import skimage.data

    step = 4 if quick else 2
    mask = ~skimage.data.horse()[::step, ::step].astype(bool)
    dom = Domain.from_mask(mask)
    try:
        from ..metric import medial_axis_metric

        metric = medial_axis_metric(mask)
        label = "medial-axis field"
    except ImportError:  # design module not available: isotropic stand-in
        metric = Metric.constant(np.eye(2) / 16, mask.shape)
        label = "isotropic field"
    m = mesh(dom, metric, size="unit", rho=1.6, max_points=6000)
    fig, ax = plt.subplots(figsize=(7, 7 * mask.shape[0] / mask.shape[1]))
    plot_mesh(m, ax, background=mask, title=f"horse, {label}: {m.n_points} points")
    return [save_figure(fig, out / "fig09_meshing_horse.png")]


FIGURES = [
    ("fig07_meshing_rho", fig7_rho),
    ("fig08_meshing_farthest", fig8_farthest),
    ("fig09_meshing_horse", fig9_horse),
]
