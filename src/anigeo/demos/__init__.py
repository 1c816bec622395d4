"""Figures of ``anigeo demo``: one module per topic, each with a ``FIGURES`` list.

Every module ``anigeo.demos.fig_*`` defines ``FIGURES``, a list of
``(name, function)`` pairs; ``function(outdir: pathlib.Path, quick: bool)``
writes ``outdir / f"{name}.png"`` (and possibly more PNG files) and returns
their paths. ``anigeo demo`` relies on that name to refuse existing figures
before it starts. ``quick`` asks for smaller grids (used by the tests).
Modules are run in name order.

See docs/design.md, "Command line and demos".
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from pathlib import Path

FigureFn = Callable[[Path, bool], list[Path]]


def all_figures() -> list[tuple[str, FigureFn]]:
    """Every registered figure, in module-name order."""
    out: list[tuple[str, FigureFn]] = []
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("fig_"):
            mod = importlib.import_module(f"{__name__}.{info.name}")
            out.extend(mod.FIGURES)
    return out
