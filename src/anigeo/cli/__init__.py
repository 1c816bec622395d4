"""Command-line interface: ``anigeo COMMAND ...`` over the Python API.

Commands live in the modules of this package (one per topic: ``core``,
``voronoi``, ``group``, ``mesh``); each defines ``COMMANDS``, a list of click
commands registered here. Errors in the input
print one line on stderr and exit with status 2, never a traceback (an
unexpected internal error prints one line too and exits with status 1).
Outputs go through :class:`anigeo.io.OutputSet`: complete or absent.

See docs/design.md, "Command line and demos".
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import sys

import click

from .._version import __version__
from ..io import Terminated
from ..tasks.compiling import on_first_compile


class UsageFailure(Exception):
    """An input error to report on one line (exit status 2)."""


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="anigeo")
def cli() -> None:
    """anigeo: anisotropic geodesics, Voronoi diagrams, grouping and meshing on 2D grids."""


def _register() -> None:
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name == "__main__":
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        for cmd in getattr(mod, "COMMANDS", ()):
            cli.add_command(cmd)


_register()

from .core import say_compiling  # noqa: E402 - after the commands, as they import this package


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``anigeo`` script; returns the exit status."""
    try:
        with on_first_compile(say_compiling):
            # a command's ctx.exit(n) comes back as the return value here
            status = cli.main(args=argv, prog_name="anigeo", standalone_mode=False)
    except click.exceptions.Exit as exc:
        return int(exc.exit_code)
    except click.exceptions.Abort:
        print("anigeo: aborted", file=sys.stderr)
        return 130
    except click.ClickException as exc:  # usage errors: bad option, missing argument
        print(f"anigeo: error: {exc.format_message()}", file=sys.stderr)
        return 2
    except Terminated as exc:  # SIGTERM while an output set was open: it was cleaned up
        return _signal_cause(exc)
    except (ValueError, TypeError, UsageFailure, OSError) as exc:
        print(f"anigeo: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - a bug, but still one line, not a traceback
        sig = _signal_cause(exc)
        if sig is not None:  # the signal landed inside a compiled call, which wrapped it
            return sig
        if os.environ.get("ANIGEO_TRACEBACK"):
            raise
        print(
            f"anigeo: error: internal error ({type(exc).__name__}): {_one_line(exc)} "
            "(set ANIGEO_TRACEBACK=1 for the traceback)",
            file=sys.stderr,
        )
        return 1
    return status if isinstance(status, int) else 0


def _signal_cause(exc: BaseException) -> int | None:
    """The exit status of a SIGINT or SIGTERM found in ``exc``'s chain of causes, else None.

    A signal handled while numba's dispatcher runs leaves the handler's
    exception pending, and CPython raises ``SystemError`` ("returned a result
    with an exception set") from it: the signal, not a bug.
    """
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, Terminated):
            print(f"anigeo: {exc}", file=sys.stderr)
            return 128 + exc.signum
        if isinstance(exc, KeyboardInterrupt):
            print("anigeo: aborted", file=sys.stderr)
            return 130
        exc = exc.__cause__ or exc.__context__
    return None


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())
