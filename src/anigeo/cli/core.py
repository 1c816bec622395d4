"""``anigeo distance`` and ``anigeo demo``."""

from __future__ import annotations

import sys
from pathlib import Path

import click
import numpy as np

from ..io import OutputSet, load_image, load_metric, parse_point, read_points_csv
from ..marching.propagation import fast_marching
from ..metric import Metric, isotropic_image_metric


def load_metric_input(path: str, epsilon: float, invert: bool) -> Metric:
    """A ``.npz`` metric, or an image turned into the isotropic cost metric."""
    if Path(path).suffix.lower() == ".npz":
        return load_metric(path)
    if epsilon <= 0:
        raise ValueError(f"--epsilon must be > 0, got {epsilon}")
    # W = epsilon + f, with f the gray image rescaled to [0, 1] (1 - f with --invert).
    kind = "bright" if invert else "dark"
    return isotropic_image_metric(load_image(path, as_gray=True), floor=epsilon, kind=kind)


def gather_seeds(seed: tuple[str, ...], seeds_file: str | None) -> np.ndarray:
    pts = [parse_point(s, "--seed") for s in seed]
    if seeds_file:
        pts.extend(map(tuple, read_points_csv(seeds_file, "--seeds")))
    if not pts:
        raise ValueError("give at least one seed with --seed i,j or --seeds FILE.csv")
    return np.array(pts, dtype=float)


def show_progress() -> bool:
    """Progress bars only on a terminal: in a pipe or a log they would be noise, and an
    error must stay the only line on stderr."""
    return sys.stderr.isatty()


def overwrite_option(fn):
    """The ``--overwrite`` / ``--force`` flag of every command that writes files."""
    return click.option(
        "--overwrite",
        "--force",
        "overwrite",
        is_flag=True,
        help="Replace existing output files (never the command's own inputs).",
    )(fn)


def metric_input_options(fn):
    """Options of the commands that read a metric: --floor, --invert, --spacing, --domain."""
    for opt in reversed(
        [
            click.option(
                "--floor",
                "--epsilon",
                "epsilon",
                default=0.01,
                show_default=True,
                help="For an image input: W = floor + gray level (--epsilon: old name).",
            ),
            click.option(
                "--invert", is_flag=True, help="For an image input: W = floor + 1 - gray level."
            ),
            click.option(
                "--spacing", default=1.0, show_default=True, help="Physical size of a pixel."
            ),
            click.option(
                "--domain",
                "domain_path",
                type=click.Path(),
                help="Mask image (nonzero = inside) restricting the propagation.",
            ),
        ]
    ):
        fn = opt(fn)
    return fn


def load_metric_and_domain(path: str, epsilon: float, invert: bool, domain_path: str | None):
    """The metric of ``path`` and the optional mask of ``domain_path`` (nonzero = inside)."""
    metric = load_metric_input(path, epsilon, invert)
    domain = None
    if domain_path:
        domain = load_image(domain_path, as_gray=True) > 0.5
        if domain.shape != metric.shape:
            raise ValueError(f"--domain has shape {domain.shape}, the metric {metric.shape}")
    return metric, domain


@click.command("distance")
@click.argument("input_path", metavar="INPUT", type=click.Path())
@click.option("--seed", "seed", multiple=True, metavar="I,J", help="Seed point (repeatable).")
@click.option(
    "--seeds", "seeds_file", type=click.Path(), help="Points file of seeds (i,j / row,col / x,y)."
)
@click.option(
    "--out",
    "out",
    default="anigeo-distance",
    show_default=True,
    type=click.Path(),
    help="Output folder: distance.npy, labels.npy, distance.png.",
)
@metric_input_options
@overwrite_option
def distance_cmd(
    input_path, seed, seeds_file, out, epsilon, invert, spacing, domain_path, overwrite
):
    """Geodesic distance map and Voronoi labels from seeds.

    INPUT is a gray image (turned into the isotropic metric W = epsilon + f)
    or a metric saved as .npz (keys H, or H00, H01, H11).
    """
    from ..plot import distance as plot_distance
    from ..plot import save_figure

    out = Path(out)
    names = ("distance.npy", "labels.npy", "distance.png")
    outs = OutputSet(
        [out / n for n in names],
        inputs=[input_path, seeds_file, domain_path],
        overwrite=overwrite,
    )
    with outs:
        metric, domain = load_metric_and_domain(input_path, epsilon, invert, domain_path)
        seeds = gather_seeds(seed, seeds_file)
        prop = fast_marching(metric, seeds, domain=domain, spacing=spacing)
        np.save(outs.path(out / "distance.npy"), prop.distance)
        np.save(outs.path(out / "labels.npy"), prop.labels)
        from ..plot import subplots

        fig, ax = subplots(figsize=(6, 6))
        plot_distance(prop, ax, levels=12, title=f"geodesic distance, {prop.n_seeds} seeds")
        save_figure(fig, outs.path(out / "distance.png"))
    finite = np.isfinite(prop.distance)
    click.echo(
        f"wrote {out}/distance.npy, labels.npy, distance.png "
        f"(max distance {prop.distance[finite].max():.4g}, {int((~finite).sum())} pixels unreached)"
    )


@click.command("demo")
@click.option(
    "--out",
    "out",
    default="anigeo-demo",
    show_default=True,
    type=click.Path(),
    help="Folder for the figures.",
)
@click.option("--quick", is_flag=True, help="Smaller grids (a fast check that everything runs).")
@click.option("--only", default=None, help="Only figures whose name contains this text.")
@overwrite_option
def demo_cmd(out, quick, only, overwrite):
    """Render the paper's figures on built-in data into a folder.

    The figures NAME.png appear together once all are rendered. If one of
    them exists already the command refuses to start, unless --overwrite;
    other files in the folder are never touched.
    """
    from tqdm import tqdm

    from ..demos import all_figures

    figs = [(n, f) for n, f in all_figures() if only is None or only in n]
    if not figs:
        raise ValueError(f"--only {only!r} matches no figure")
    out = Path(out)
    # every figure function writes NAME.png (anigeo.demos); render into a hidden
    # folder beside them so that an interrupted run adds no figure at all
    with OutputSet([out / f"{n}.png" for n, _ in figs], overwrite=overwrite) as outs:
        stage = outs.stage_dir(out)
        written = []
        for _name, fn in tqdm(figs, desc="anigeo demo", unit="figure", disable=not show_progress()):
            written.extend(out / Path(p).name for p in fn(stage, quick))
    click.echo(f"wrote {len(written)} figures into {out}/")
    for p in written:
        click.echo(f"  {p}")


COMMANDS = [distance_cmd, demo_cmd]
