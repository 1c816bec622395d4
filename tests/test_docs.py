"""Every public callable documents itself with a numpydoc ``Examples`` section.

The examples run as doctests with the tests (``--doctest-modules`` in
pyproject.toml), so this keeps the API documented by working code as it grows.
"""

from __future__ import annotations

import functools
import inspect
import re

import anigeo
import anigeo.io
import anigeo.plot

# A numpydoc section header: the title alone on its line, underlined with dashes.
_EXAMPLES = re.compile(r"^Examples\n-{3,}[ \t]*$", re.MULTILINE)

_MODULES = (anigeo, anigeo.plot, anigeo.io)


def _has_examples(obj) -> bool:
    return bool(_EXAMPLES.search(inspect.getdoc(obj) or ""))


def _public_callables():
    """``(qualified name, object)`` for each name in the modules' ``__all__``.

    For a class, also its public methods, classmethods and staticmethods
    defined in the class itself (not inherited). Properties are left out:
    many (``Propagation.distance``, ``Mesh.n_points``, ...) are plain
    attributes documented by a one-line summary.
    """
    for module in _MODULES:
        for name in module.__all__:
            obj = getattr(module, name)
            qualname = f"{module.__name__}.{name}"
            yield qualname, obj
            if not inspect.isclass(obj):
                continue
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(member, (property, functools.cached_property)):
                    continue
                if isinstance(member, (classmethod, staticmethod)):
                    member = member.__func__
                if callable(member):
                    yield f"{qualname}.{attr}", member


def test_every_public_callable_has_examples():
    names = [name for name, _ in _public_callables()]
    assert "anigeo.io.OutputSet.path" in names and "anigeo.Metric.constant" in names
    missing = [name for name, obj in _public_callables() if not _has_examples(obj)]
    assert not missing, "no 'Examples' section in the docstring of:\n  " + "\n  ".join(missing)
