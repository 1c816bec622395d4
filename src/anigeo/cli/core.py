"""``anigeo distance`` and ``anigeo demo``."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..io import OutputSet
from ..tasks import run_distance
from ..tasks.compiling import COMPILING


def show_progress() -> bool:
    """Progress bars only on a terminal: in a pipe or a log they would be noise, and an
    error must stay the only line on stderr."""
    return sys.stderr.isatty()


def say_compiling() -> None:
    """Say, once, that numba is compiling (called on its first cache miss; see
    anigeo.tasks.compiling). On a terminal only, as the progress bars."""
    if show_progress():
        from tqdm import tqdm

        tqdm.write(COMPILING, file=sys.stderr)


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
                "floor",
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
                "domain",
                type=click.Path(),
                help="Mask image (nonzero = inside) restricting the propagation.",
            ),
        ]
    ):
        fn = opt(fn)
    return fn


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
@click.option(
    "--order",
    type=click.IntRange(1, 2),
    default=None,
    help="Order of the fast marching scheme (default: 2 for one seed, 1 for several).",
)
@metric_input_options
@overwrite_option
def distance_cmd(input_path, out, overwrite, **options):
    """Geodesic distance map and Voronoi labels from seeds.

    INPUT is a gray image (turned into the isotropic metric W = floor + f)
    or a metric saved as .npz (keys H, or H00, H01, H11).
    """
    out = Path(out)
    names = {"distance": "distance.npy", "labels": "labels.npy", "picture": "distance.png"}
    result = run_distance(
        input_path,
        {role: out / name for role, name in names.items()},
        overwrite=overwrite,
        progress=show_progress(),
        **options,
    )
    echo_result(result)


def echo_result(result) -> None:
    """A task's line on stdout, its warnings after it on stderr."""
    click.echo(result.message)
    # Several steps may check the same input (fragment_endpoints and group read
    # one image): say each thing once.
    for w in dict.fromkeys(" ".join(str(w).split()) for w in result.warnings):
        click.echo(f"warning: {w}", err=True)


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
