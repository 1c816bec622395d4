"""``anigeo warmup``: compile the numba kernels of every command ahead of the first run."""

from __future__ import annotations

import os

import click

from ..tasks.compiling import warmup
from .core import show_progress


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


@click.command("warmup")
@click.option(
    "--jobs",
    type=click.IntRange(min=1),
    default=None,
    help="Processes to compile in (default: 2, or 1 on a single core).",
)
def warmup_cmd(jobs):
    """Compile the numba kernels of every command now, once for all later runs.

    Runs each command on a tiny input. On a fresh install this takes
    15-60 s; afterwards the kernels load from numba's cache (beside the
    installed modules, or in NUMBA_CACHE_DIR) and every command starts at
    once. Run it again after upgrading anigeo or numba.
    """
    jobs = jobs or min(2, _cores())
    seconds = warmup(jobs=jobs, progress=show_progress())
    times = ", ".join(f"{name} {s:.1f} s" for name, s in seconds.items())
    click.echo(f"kernels ready in the numba cache ({times}, in {jobs} process(es))")


COMMANDS = [warmup_cmd]
