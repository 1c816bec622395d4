"""Isotropic vs anisotropic perceptual grouping (paper Fig. 6, §3 Table 1)."""

from __future__ import annotations

from pathlib import Path

from ..grouping.grouping import group
from ..grouping.scenes import make_scene, score
from ..plot import save_figure, subplots
from ..plot.grouping import grouping_overlay

#: Metric-design parameters, the same as the grouping benchmark's; Table 1 as
#: printed (no stopping rule), as in the paper's figure.
PARAMS = {"sigma": 1.5, "sigma_grad": 1.5, "eps": 0.05, "eta": 0.005, "stop_ratio": None}

#: The scene: dashed curves closer to each other than their dash gaps, where
#: the isotropic metric links across them (a fixed seed of the benchmark's
#: "parallel" category; its image is small enough for quick mode as is).
SCENE = {"category": "parallel", "seed": 6}


def fig6_grouping(out: Path, quick: bool) -> list[Path]:
    """Image and points; isotropic (Cohen 2001) grouping; anisotropic grouping."""
    sc = make_scene(SCENE["category"], seed=SCENE["seed"], size=160 if quick else 192)
    fig, axes = subplots(1, 3, figsize=(15, 5.4))
    axes[0].imshow(sc.image, cmap="gray", interpolation="nearest")
    axes[0].plot(sc.points[:, 1], sc.points[:, 0], "o", ms=3.5, mfc="w", mec="k", mew=0.6)
    axes[0].set_xticks([])
    axes[0].set_yticks([])
    axes[0].set_title(f"image and {sc.n_points} points", fontsize=9)
    for ax, metric in zip(axes[1:], ("isotropic", "anisotropic"), strict=True):
        g = group(sc.image, sc.points, metric=metric, **PARAMS)
        s = score(sc, g.edges)
        grouping_overlay(
            g,
            ax,
            image=sc.image,
            show_voronoi=True,
            title=(
                f"{metric}: {len(g.curves)} curves, edge F1 {s['f1']:.2f} "
                f"({s['tp']}/{s['n_true']} true pairs)"
            ),
        )
    # Zoom on the points: the interesting part is where the curves run close.
    lo = sc.points.min(axis=0) - 20
    hi = sc.points.max(axis=0) + 20
    for ax in axes:
        ax.set_xlim(max(lo[1], -0.5), min(hi[1], sc.image.shape[1] - 0.5))
        ax.set_ylim(min(hi[0], sc.image.shape[0] - 0.5), max(lo[0], -0.5))
    fig.suptitle("Fig. 6 - perceptual grouping (Table 1) with isotropic and anisotropic metrics")
    fig.tight_layout()
    return [save_figure(fig, out / "fig6_grouping.png")]


FIGURES = [("fig6_grouping", fig6_grouping)]
