"""``anigeo group``: perceptual grouping of points on an image (paper §3, Table 1)."""

from __future__ import annotations

from pathlib import Path

import click

from ..grouping.grouping import STOP_RATIO
from ..tasks import run_group
from .core import echo_result, overwrite_option, show_progress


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
    "iso_floor",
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
def group_cmd(image_path, out, overwrite, **options):
    """Link points into non-crossing open or closed curves along the image's fragments.

    IMAGE is a gray image of sparse, broken curves. The points come from
    --points FILE (columns i,j, row,col or x,y, in pixels) or, with --auto, from the end
    points of the image's fragments.
    """
    out = Path(out)
    names = {"svg": "curves.svg", "curves": "curves.json", "picture": "overlay.png"}
    result = run_group(
        image_path,
        {role: out / name for role, name in names.items()},
        overwrite=overwrite,
        progress=show_progress(),
        **options,
    )
    echo_result(result)


COMMANDS = [group_cmd]
