"""The package layering of issue 14, read from the source with :mod:`ast`.

Packages import only earlier ones in the data flow (``_validate`` and
``_geometry`` < metric < io < marching < voronoi < grouping, meshing < plot <
demos < cli; grouping and meshing are independent), never a private name of
another package, and no module grows past :data:`MAX_LINES`. Imports inside
functions count as much as those at the top: a lazy import is still a
dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "anigeo"

#: Rank of each top-level part of ``anigeo`` in the data flow. Base modules
#: (no internal imports) come first; grouping and meshing share a rank but must
#: not import each other (:func:`test_grouping_and_meshing_are_independent`).
RANK = {
    "_validate": 0,
    "_geometry": 0,
    "_version": 0,
    "metric": 1,
    "io": 2,
    "marching": 3,
    "voronoi": 4,
    "grouping": 5,
    "meshing": 5,
    "plot": 6,
    "demos": 7,
    "tasks": 8,
    "batches": 9,
    "cli": 10,
    # The facade anigeo/__init__.py imports anything below cli; sharing cli's
    # rank, neither may import the other.
    "": 10,
}

#: Modules every package may import, private names included: the shared base.
BASE = {"_validate", "_geometry", "_version"}

#: Longest module, in lines: a newcomer reads one in a sitting.
MAX_LINES = 800


def _modules() -> list[Path]:
    return sorted(SRC.rglob("*.py"))


def _module_name(path: Path) -> tuple[str, ...]:
    """``('marching', 'propagation')`` for marching/propagation.py; ``()`` for the facade."""
    parts = path.relative_to(SRC).with_suffix("").parts
    return parts[:-1] if parts[-1] == "__init__" else parts


def _is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def _imports(path: Path):
    """Every internal import of ``path`` as ``(target parts, imported names, line)``.

    ``target parts`` is the imported module relative to ``anigeo`` (``()`` for
    the facade itself); ``imported names`` the names of a ``from`` import
    (empty for ``import x``). Module-level and function-level imports alike.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    here = _module_name(path)
    package = here if _is_package(path) else here[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "anigeo":
                    yield tuple(parts[1:]), (), node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                parts = (node.module or "").split(".")
                if parts[0] != "anigeo":
                    continue
                base = tuple(parts[1:])
            else:
                up = node.level - 1
                if up > len(package):
                    raise AssertionError(f"{path}:{node.lineno}: relative import above anigeo")
                base = package[: len(package) - up]
                if node.module:
                    base += tuple(node.module.split("."))
            names = tuple(a.name for a in node.names)
            yield base, names, node.lineno


def _targets(base: tuple[str, ...], names: tuple[str, ...]):
    """The modules a ``from base import names`` reaches, with the name read from each.

    ``from . import _kernels`` imports the module ``_kernels``; ``from .x import
    f`` the name ``f`` of ``x``. A name that is a module file counts as one.
    """
    if not names:
        yield base, None
        return
    for name in names:
        sub = SRC.joinpath(*base, name)
        if sub.with_suffix(".py").is_file() or (sub / "__init__.py").is_file():
            yield base + (name,), None
        else:
            yield base, name


def _top(parts: tuple[str, ...]) -> str:
    return parts[0] if parts else ""


def _all_imports():
    for path in _modules():
        here = _module_name(path)
        for base, names, line in _imports(path):
            for target, name in _targets(base, names):
                yield path, here, target, name, line


def _where(path: Path, line: int) -> str:
    return f"{path.relative_to(SRC.parent)}:{line}"


def test_every_module_has_a_rank():
    unknown = {_top(_module_name(p)) for p in _modules()} - RANK.keys()
    assert not unknown, f"add these parts of anigeo to RANK: {sorted(unknown)}"


def test_no_module_imports_a_later_package():
    bad = []
    for path, here, target, _, line in _all_imports():
        src, dst = _top(here), _top(target)
        if src == dst:
            continue
        if RANK[dst] > RANK[src] or (RANK[dst] == RANK[src] and dst != src):
            bad.append(f"{_where(path, line)}: {'.'.join(('anigeo',) + target)}")
    assert not bad, "imports against the data flow:\n" + "\n".join(bad)


def test_nothing_imports_the_facade():
    bad = [
        f"{_where(path, line)}: from anigeo import {name}"
        for path, here, target, name, line in _all_imports()
        if target == () and here != ()
    ]
    assert not bad, "import from the submodules, not the facade:\n" + "\n".join(bad)


def test_grouping_and_meshing_are_independent():
    bad = [
        _where(path, line)
        for path, here, target, _, line in _all_imports()
        if {_top(here), _top(target)} == {"grouping", "meshing"}
    ]
    assert not bad, "grouping and meshing must not import each other:\n" + "\n".join(bad)


def test_base_modules_have_no_internal_imports():
    bad = [
        _where(path, line) for path, here, _, _, line in _all_imports() if here and here[0] in BASE
    ]
    assert not bad, "base modules import nothing from anigeo:\n" + "\n".join(bad)


def test_no_private_name_crosses_packages():
    """A leading underscore is private to its package; the base modules are shared."""
    bad = []
    for path, here, target, name, line in _all_imports():
        if _top(target) in BASE or _top(target) == _top(here):
            continue
        private = [p for p in target if p.startswith("_") and p != "__init__"]
        if name is not None and name.startswith("_"):
            private.append(name)
        if private:
            bad.append(f"{_where(path, line)}: {'.'.join(target)} ({', '.join(private)})")
    assert not bad, "private names used from another package:\n" + "\n".join(bad)


def _length_cases():
    for path in _modules():
        yield pytest.param(path, id=str(path.relative_to(SRC)))


@pytest.mark.parametrize("path", list(_length_cases()))
def test_module_length(path):
    n = len(path.read_text(encoding="utf-8").splitlines())
    assert n <= MAX_LINES, f"{path.relative_to(SRC)} has {n} lines (limit {MAX_LINES})"
