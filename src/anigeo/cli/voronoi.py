"""``anigeo voronoi``: geodesic Voronoi diagram and Delaunay graph of seeds (paper §2)."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..io import OutputSet
from ..voronoi import voronoi_diagram
from .core import (
    gather_seeds,
    load_metric_and_domain,
    metric_input_options,
    overwrite_option,
    show_progress,
)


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
def voronoi_cmd(
    input_path,
    seeds_file,
    sample,
    candidates,
    out,
    epsilon,
    invert,
    spacing,
    domain_path,
    straight,
    overwrite,
):
    """Voronoi cells and Delaunay graph (edges drawn as geodesics) of seeds.

    INPUT is a gray image (isotropic metric W = epsilon + f) or a metric .npz.
    Seeds come from --seeds FILE (columns i,j, row,col or x,y) or --sample N.
    """
    from ..marching.propagation import fast_marching
    from ..plot import save_figure
    from ..plot.graphs import delaunay_graph
    from ..voronoi.sampling import farthest_point_sampling

    if (seeds_file is None) == (sample is None):
        raise ValueError("give exactly one of --seeds FILE or --sample N")
    if sample is not None and sample < 1:
        raise ValueError(f"--sample must be >= 1, got {sample}")
    out = Path(out)
    outs = OutputSet(
        [out / "voronoi.png", out / "voronoi.json"],
        inputs=[input_path, seeds_file, domain_path],
        overwrite=overwrite,
    )
    with outs:
        metric, domain = load_metric_and_domain(input_path, epsilon, invert, domain_path)
        if sample is not None:
            prop = farthest_point_sampling(
                metric,
                sample,
                domain=domain,
                spacing=spacing,
                candidates=candidates,
                progress=show_progress(),
            )
        else:
            seeds = gather_seeds((), seeds_file)
            prop = fast_marching(metric, seeds, domain=domain, spacing=spacing)
        d = voronoi_diagram(prop)
        from ..plot import subplots

        fig, ax = subplots(figsize=(7, 7 * metric.shape[0] / max(metric.shape[1], 1) + 0.3))
        delaunay_graph(
            d,
            ax,
            geodesic=not straight,
            title=f"{d.n_seeds} seeds, {len(d.edges)} Delaunay edges, {len(d.triangles)} triangles",
        )
        save_figure(fig, outs.path(out / "voronoi.png"))
        doc = {
            "shape": list(metric.shape),
            "spacing": float(spacing),
            "seeds": d.seeds.tolist(),
            "edges": d.edges.tolist(),
            "edge_lengths": d.edge_lengths.tolist(),
            "double_points": d.double_points.tolist(),
            "triangles": d.triangles.tolist(),
            "vertices": d.vertices.tolist(),
            "vertex_distances": d.vertex_distances.tolist(),
            "isolated_seeds": d.isolated_seeds().tolist(),
            "overlapping_triangles": d.overlapping_triangles().tolist(),
            "planar_triangulation": bool(d.is_planar_triangulation()),
        }
        outs.path(out / "voronoi.json").write_text(json.dumps(doc, indent=1))
    click.echo(
        f"wrote {out}/voronoi.png, voronoi.json ({d.n_seeds} seeds, {len(d.edges)} edges, "
        f"{len(d.triangles)} triangles, planar={d.is_planar_triangulation()})"
    )


COMMANDS = [voronoi_cmd]
