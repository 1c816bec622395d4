"""``anigeo mesh``: anisotropic triangle mesh of a mask image or polygons (paper §4)."""

from __future__ import annotations

from pathlib import Path

import click

from ..tasks import run_mesh
from .core import echo_result, overwrite_option, show_progress


@click.command("mesh")
@click.argument("domain_path", metavar="DOMAIN", type=click.Path())
@click.option(
    "--metric",
    "metric",
    default="uniform",
    show_default=True,
    help="uniform | image:PATH | medial | FILE.npz",
)
@click.option(
    "--aspect",
    type=float,
    default=None,
    help="--metric medial: length ratio along / across the axis, >= 1 (default 3).",
)
@click.option(
    "--across",
    type=float,
    default=None,
    help="--metric medial: unit lengths across the local width (default 4).",
)
@click.option(
    "--min-size",
    "min_size",
    type=float,
    default=None,
    help="--metric medial: floor of the unit length across, physical units (default 1).",
)
@click.option(
    "--scale-axis",
    "scale_axis",
    type=float,
    default=None,
    help="--metric medial: scale-axis factor s >= 1; a medial ball gives way to a "
    "larger one whose centre is less than s times the radius gap away, so raster "
    "steps and noise do not set the size (default 1.35; 1: plain medial axis).",
)
@click.option(
    "--sagitta",
    type=float,
    default=None,
    help="--metric medial: largest distance of a unit edge along a curved wall from "
    "the wall, as a share of the unit length across (default 0.07; 0: off).",
)
@click.option(
    "--gradation",
    type=float,
    default=None,
    help="--metric medial: largest growth ratio of the unit lengths over one unit "
    "length, > 1 (default 1.3; 0: off).",
)
@click.option("--rho", type=float, default=None, help="Quality bound ρ* (default √2).")
@click.option("--size", "size", default=None, help="Target metric edge length, or 'unit'.")
@click.option("--spacing", default=1.0, show_default=True, help="Physical size of a pixel.")
@click.option("--max-points", default=100000, show_default=True, help="Cap on the points.")
@click.option(
    "--time-limit", default=600.0, show_default=True, help="Refinement budget in seconds."
)
@click.option(
    "--smooth",
    type=int,
    default=None,
    help="Most optimisation iterations after the refinement (default 8 with --size, else 0); "
    "past half of them they stop once the mean quality rises by less than 0.001.",
)
@click.option(
    "--boundary-tol",
    "boundary_tol",
    default="auto",
    show_default=True,
    help="Largest distance of a boundary chord from its curve: 'auto' (10% of the "
    "element size across the curve, at least 1 px), or pixels (0: off).",
)
@click.option(
    "--fit-pixels/--no-fit-pixels",
    "fit_pixels",
    default=True,
    show_default=True,
    help="Mask domains: move boundary points across their contour, by at most 0.3 px, "
    "so that the chords cut off as much of the mask as they add.",
)
@click.option(
    "--min-across",
    "min_across",
    type=float,
    default=4.0,
    show_default=True,
    help="With --size: at least this many edges across the mask's local width (the "
    "metric is scaled up where its edges are wider than the domain; 0: off).",
)
@click.option(
    "--out", "out", required=True, type=click.Path(), help="Mesh file (.vtk .vtu .msh .obj ...)."
)
@click.option(
    "--msh-version",
    "msh_version",
    type=click.Choice(["2.2", "4.1"]),
    default="2.2",
    show_default=True,
    help="gmsh file version of a .msh --out.",
)
@overwrite_option
def mesh_cmd(domain_path, out, overwrite, **options):
    """Anisotropic triangle mesh of DOMAIN (mask image or polygon JSON).

    Writes the mesh (format from --out's extension, image the same way up;
    in .msh, .vtk and .vtu boundary edges tagged per curve and triangles per
    component) and a PNG picture beside it, named after it (mesh.vtk ->
    mesh.vtk.png); the two appear together or not at all.
    """
    out = Path(out)
    result = run_mesh(
        domain_path,
        {"mesh": out, "picture": out.with_name(out.name + ".png")},
        overwrite=overwrite,
        progress=show_progress(),
        **options,
    )
    echo_result(result)


COMMANDS = [mesh_cmd]
