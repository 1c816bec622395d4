"""``anigeo voronoi``: geodesic Voronoi diagram and Delaunay graph of seeds (paper §2)."""

from __future__ import annotations

from pathlib import Path

import click

from ..tasks import run_voronoi
from .core import echo_result, metric_input_options, overwrite_option, show_progress


@click.command("voronoi")
@click.argument("input_path", metavar="INPUT", type=click.Path())
@click.option(
    "--seeds", "seeds_file", type=click.Path(), help="Points file of seeds (i,j / row,col / x,y)."
)
@click.option(
    "--sample",
    "sample",
    type=int,
    default=None,
    help="Place this many seeds by farthest point sampling instead.",
)
@click.option(
    "--candidates",
    type=click.Choice(["pixel", "vertex"]),
    default="pixel",
    show_default=True,
    help="--sample: farthest pixel, or farthest Voronoi vertex.",
)
@click.option(
    "--out",
    "out",
    default="anigeo-voronoi",
    show_default=True,
    type=click.Path(),
    help="Output folder: voronoi.png, voronoi.json.",
)
@metric_input_options
@click.option("--straight", is_flag=True, help="Draw Delaunay edges as straight segments.")
@overwrite_option
def voronoi_cmd(input_path, out, overwrite, **options):
    """Voronoi cells and Delaunay graph (edges drawn as geodesics) of seeds.

    INPUT is a gray image (isotropic metric W = floor + f) or a metric .npz.
    Seeds come from --seeds FILE (columns i,j, row,col or x,y) or --sample N.
    """
    out = Path(out)
    result = run_voronoi(
        input_path,
        {"picture": out / "voronoi.png", "graph": out / "voronoi.json"},
        overwrite=overwrite,
        progress=show_progress(),
        **options,
    )
    echo_result(result)


COMMANDS = [voronoi_cmd]
