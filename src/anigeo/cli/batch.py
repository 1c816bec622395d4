"""``anigeo batch COMMAND INPUTS... --out DIR``: one command over many inputs on Dask."""

from __future__ import annotations

import sys

import click

from ..batches import REPORT_NAME, batch
from ..tasks.common import plural
from .core import distance_cmd, overwrite_option, say_compiling, show_progress
from .group import group_cmd
from .mesh import mesh_cmd
from .voronoi import voronoi_cmd

#: Parameters of a single command that a batch replaces: its input, --out, --overwrite.
_REPLACED = {"input_path", "image_path", "domain_path", "out", "overwrite"}

_SUFFIXES = {
    "distance": "<stem>.npz (arrays distance and labels) and <stem>.npz.png",
    "voronoi": "<stem>.json and <stem>.json.png",
    "group": "<stem>.json, <stem>.svg and <stem>.json.png",
    "mesh": "<stem>.vtk (or --format) and <stem>.vtk.png",
}


@click.group("batch")
def batch_group() -> None:
    """Run distance, voronoi, group or mesh over many inputs on Dask.

    anigeo batch COMMAND INPUTS... --out DIR [COMMAND options] [--workers N |
    --scheduler ADDRESS]. INPUTS are files or glob patterns; each input gets
    its own files in DIR, and DIR/batch-report.json records every input's
    status, error, time and key figures. A failing input does not stop the
    others; a second run skips the inputs whose files exist (they are
    written together or not at all). A file option (--seeds, --points,
    --domain, --metric FILE) may hold {stem}, each input's stem:
    --points 'points/{stem}.csv'. Needs dask.distributed:
    pip install 'anigeo[batch]'.
    """


def _batch_command(single: click.Command) -> click.Command:
    name = single.name
    params = [
        click.Argument(["inputs"], nargs=-1, required=True, metavar="INPUTS..."),
        click.Option(
            ["--out", "out"],
            required=True,
            type=click.Path(file_okay=False),
            help=f"Output folder: {_SUFFIXES[name]} per input, and {REPORT_NAME}.",
        ),
    ]
    params += [p for p in single.params if p.name not in _REPLACED]
    if name == "mesh":
        params.append(
            click.Option(
                ["--format", "format"],
                default="vtk",
                show_default=True,
                help="File extension of the meshes (vtk, vtu, msh, obj, ...).",
            )
        )
    params += [
        click.Option(
            ["--workers"],
            type=click.IntRange(min=0),
            default=None,
            help="Worker processes of the LocalCluster started for the batch (default: "
            "one per processor); 0 runs the inputs one after the other in this process.",
        ),
        click.Option(
            ["--scheduler"],
            metavar="ADDRESS",
            default=None,
            help="Use the Dask scheduler at ADDRESS (tcp://host:8786) instead; its workers "
            "need anigeo and must see the input and output paths.",
        ),
    ]

    @overwrite_option
    def run(inputs, out, workers, scheduler, overwrite, **options):
        try:
            report = batch(
                name,
                inputs,
                out,
                workers=workers,
                scheduler=scheduler,
                overwrite=overwrite,
                progress=show_progress(),
                # with workers=0 the tasks run here, where main()'s own listener speaks
                on_compile=say_compiling if workers != 0 else None,
                **options,
            )
        except ImportError as exc:  # no Dask: say what to install, on one line
            raise click.ClickException(str(exc)) from None
        c = report.counts()
        done = f"{c['ok']} of {len(report.entries)} inputs done"
        if c["skipped"]:
            done += f" ({c['skipped']} skipped: complete from an earlier run)"
        where = plural(report.workers, "worker process", "worker processes")
        where = where if report.workers else "this process"
        if report.scheduler:
            where = f"the scheduler at {report.scheduler}"
        click.echo(
            f"anigeo batch {name}: {done}, {c['failed']} failed, in {report.seconds:.1f} s "
            f"on {where}; report in {out}/{REPORT_NAME}"
        )
        if c["failed"]:
            first = report.failed[0]
            print(
                f"anigeo: {c['failed']} of {len(report.entries)} inputs failed "
                f"(first: {first.input}: {first.error}); see {out}/{REPORT_NAME}",
                file=sys.stderr,
            )
            click.get_current_context().exit(1)

    cmd = click.Command(
        name,
        callback=run,
        short_help=f"`anigeo {name}` on many inputs.",
        params=params + [p for p in run.__click_params__],
        help=f"Run `anigeo {name}` on every file of INPUTS (files or glob patterns); "
        f"writes {_SUFFIXES[name]} per input into --out, and {REPORT_NAME}. "
        f"The other options are those of `anigeo {name}`.",
    )
    return cmd


for _single in (distance_cmd, voronoi_cmd, group_cmd, mesh_cmd):
    batch_group.add_command(_batch_command(_single))

COMMANDS = [batch_group]
