"""``anigeo warmup``: compile the numba kernels of every command ahead of the first run."""

from __future__ import annotations

import click

from ..batches.runner import cores
from ..tasks.common import plural
from ..tasks.compiling import warmup
from .core import show_progress


@click.command("warmup")
@click.option(
    "--jobs",
    type=click.IntRange(min=1),
    default=None,
    help="Processes to compile in (default: 2, or 1 on a single core); each compiles "
    "the kernels its commands share again, so that more rarely helps.",
)
def warmup_cmd(jobs):
    """Compile the numba kernels of every command now, once for all later runs.

    Runs each command on a tiny input. On a fresh install this takes
    15-60 s; afterwards the kernels load from numba's cache (beside the
    installed modules, or in NUMBA_CACHE_DIR) and every command starts at
    once. Run it again after upgrading anigeo or numba.
    """
    jobs = jobs or min(2, cores())
    seconds = warmup(jobs=jobs, progress=show_progress())
    times = ", ".join(f"{name} {s:.1f} s" for name, s in seconds.items())
    where = plural(jobs, "process", "processes")
    click.echo(f"kernels ready in the numba cache ({times}, in {where})")


COMMANDS = [warmup_cmd]
