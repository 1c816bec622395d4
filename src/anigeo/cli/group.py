"""``anigeo group``: perceptual grouping of points on an image (paper §3, Table 1)."""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

from ..grouping.grouping import STOP_RATIO
from ..io import OutputSet, load_image, load_metric, read_points_csv
from .core import overwrite_option


def _stop_ratio(value: str) -> float | None:
    if value.strip().lower() == "none":
        return None
    try:
        return float(value)
    except ValueError:
        raise ValueError(f"--stop-ratio must be a number or 'none', got {value!r}") from None


@click.command("group")
@click.argument("image_path", metavar="IMAGE", type=click.Path())
@click.option(
    "--points", "points_file", type=click.Path(), help="Points file (i,j / row,col / x,y)."
)
@click.option(
    "--auto",
    is_flag=True,
    help="Find the points as the end points of the image's fragments, and link the two "
    "ends of each fragment (fragment_endpoints(..., pairs=True)).",
)
@click.option(
    "--metric",
    "metric",
    default="anisotropic",
    show_default=True,
    help="anisotropic, isotropic, euclidean, or a metric file .npz of the image's shape.",
)
@click.option(
    "--out",
    "out",
    default="anigeo-group",
    show_default=True,
    type=click.Path(),
    help="Output folder: curves.svg, curves.json, overlay.png.",
)
@click.option("--sigma", default=1.5, show_default=True, help="Structure tensor pooling, px.")
@click.option(
    "--sigma-grad", default=1.5, show_default=True, help="Smoothing before the gradient, px."
)
@click.option("--eps", default=0.05, show_default=True, help="Confidence threshold epsilon.")
@click.option("--eta", default=0.005, show_default=True, help="eta of psi(mu) = 1/(eta+|mu|).")
@click.option(
    "--iso-floor",
    "--epsilon",
    "epsilon",
    default=0.05,
    show_default=True,
    help="Cost floor of the isotropic metric (--epsilon: old name).",
)
@click.option(
    "--threshold",
    default=None,
    type=float,
    help="--auto: threshold of the smoothed image (default: Otsu).",
)
@click.option(
    "--stop-ratio",
    default=str(STOP_RATIO),
    show_default=True,
    help="Not in the paper: refuse edges longer than this times the edges already at "
    "their ends (leaves far-apart free ends open); 'none': Table 1 exactly.",
)
@click.option(
    "--dpi",
    default=None,
    type=int,
    help="overlay.png at image size x dpi/100 (default: 800 px or more on the longer side).",
)
@click.option("--invert", is_flag=True, help="--auto: fragments are dark on a bright background.")
@overwrite_option
def group_cmd(
    image_path,
    points_file,
    auto,
    metric,
    out,
    sigma,
    sigma_grad,
    eps,
    eta,
    epsilon,
    threshold,
    stop_ratio,
    dpi,
    invert,
    overwrite,
):
    """Link points into non-crossing open or closed curves along the image's fragments.

    IMAGE is a gray image of sparse, broken curves. The points come from
    --points FILE (columns i,j, row,col or x,y, in pixels) or, with --auto, from the end
    points of the image's fragments.
    """
    import warnings

    from ..grouping.grouping import fragment_endpoints, group
    from ..plot import save_figure
    from ..plot.grouping import grouping_figure, grouping_svg

    if bool(points_file) == bool(auto):
        raise ValueError("give exactly one of --points FILE or --auto")
    stop_ratio = _stop_ratio(stop_ratio)
    if dpi is not None and not 10 <= dpi <= 2400:
        raise ValueError(f"--dpi must lie in [10, 2400], got {dpi}")
    out = Path(out)
    is_npz = metric.lower().endswith(".npz")
    outs = OutputSet(
        [out / name for name in ("curves.svg", "curves.json", "overlay.png")],
        inputs=[image_path, points_file, metric if is_npz else None],
        overwrite=overwrite,
    )
    with outs, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        img = load_image(image_path, as_gray=True)
        colour = load_image(image_path, as_gray=False)
        if colour.ndim == 3 and np.ptp(colour, axis=2).max() > 1e-3:
            warnings.warn(
                f"{image_path} is a colour image: grouped on its gray levels", stacklevel=1
            )
        fragments = None
        if auto:
            pts, fragments = fragment_endpoints(img, threshold=threshold, invert=invert, pairs=True)
            if pts.shape[0] < 2:
                raise ValueError(
                    f"--auto found {pts.shape[0]} fragment end point(s) in {image_path!r}; "
                    "need two (try --threshold or --invert, or give --points)"
                )
        else:
            pts = read_points_csv(points_file, "--points")
        if is_npz:
            metric_arg = load_metric(metric)
            if metric_arg.shape != img.shape:
                raise ValueError(f"--metric has shape {metric_arg.shape}, the image {img.shape}")
        elif metric in ("anisotropic", "isotropic", "euclidean"):
            metric_arg = metric
        else:
            raise ValueError(
                f"--metric must be anisotropic, isotropic, euclidean or a .npz file, got {metric!r}"
            )
        g = group(
            img,
            pts,
            metric=metric_arg,
            fragments=fragments,
            sigma=sigma,
            sigma_grad=sigma_grad,
            eps=eps,
            eta=eta,
            iso_floor=epsilon,
            stop_ratio=stop_ratio,
        )

        outs.path(out / "curves.svg").write_text(grouping_svg(g, img.shape))
        data = g.to_dict()
        data["image"] = str(image_path)
        data["shape"] = list(img.shape)
        data["parameters"] = {
            "sigma": sigma,
            "sigma_grad": sigma_grad,
            "eps": eps,
            "eta": eta,
            "epsilon": epsilon,
            "stop_ratio": stop_ratio,
        }
        outs.path(out / "curves.json").write_text(json.dumps(data, indent=1))
        n_closed = sum(c.closed for c in g.curves)
        n_gaps = len(g.gap_fills()) if fragments is not None else None
        gaps = "" if n_gaps is None else f", {n_gaps} gap-fills dashed"
        fig, dpi = grouping_figure(
            g,
            img,
            dpi=dpi,
            title=f"{g.method}: {len(g.curves)} curves ({n_closed} closed), "
            f"{g.n_points} points{gaps}",
        )
        save_figure(fig, outs.path(out / "overlay.png"), dpi=dpi, tight=False)
    # fragment_endpoints and group check the same image: say each thing once.
    for message in dict.fromkeys(" ".join(str(w.message).split()) for w in caught):
        click.echo(f"warning: {message}", err=True)
    iso = int(np.asarray(g.isolated).size)
    filled = "" if n_gaps is None else f", {n_gaps} gap-fills"
    click.echo(
        f"wrote {out}/curves.svg, curves.json, overlay.png: {len(g.curves)} curves "
        f"({n_closed} closed) from {g.n_points} points, {iso} isolated{filled}"
    )


COMMANDS = [group_cmd]
