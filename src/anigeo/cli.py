"""Command-line interface: ``anigeo COMMAND ...`` over the Python API.

Commands live in the modules ``anigeo._cli_*`` (one per topic); each defines
``COMMANDS``, a list of click commands registered here. Errors in the input
print one line on stderr and exit with status 2, never a traceback.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

import click

import anigeo


class UsageFailure(Exception):
    """An input error to report on one line (exit status 2)."""


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(anigeo.__version__, prog_name="anigeo")
def cli() -> None:
    """anigeo: anisotropic geodesics, Voronoi diagrams, grouping and meshing on 2D grids."""


def _register() -> None:
    pkg = importlib.import_module("anigeo")
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_cli_"):
            mod = importlib.import_module(f"anigeo.{info.name}")
            for cmd in mod.COMMANDS:
                cli.add_command(cmd)


_register()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``anigeo`` script; returns the exit status."""
    try:
        cli.main(args=argv, prog_name="anigeo", standalone_mode=False)
    except click.exceptions.Exit as exc:
        return int(exc.exit_code)
    except click.exceptions.Abort:
        print("anigeo: aborted", file=sys.stderr)
        return 130
    except click.ClickException as exc:  # usage errors: bad option, missing argument
        print(f"anigeo: error: {exc.format_message()}", file=sys.stderr)
        return 2
    except (ValueError, TypeError, UsageFailure, OSError) as exc:
        msg = " ".join(str(exc).split())
        print(f"anigeo: error: {msg}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
