"""What every task shares: its result, step bars, warnings in words, plural words.

See docs/design.md, "Tasks and batches".
"""

from __future__ import annotations

import contextlib
import threading
import warnings
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path

#: Seconds a step bar waits before it appears: a task done sooner shows none.
BAR_DELAY = 1.0


@dataclass
class TaskResult:
    """What one task wrote and measured.

    Attributes
    ----------
    outputs : list of str
        The files written, in the order they were declared.
    figures : dict
        The key figures of the result (counts, lengths, quality), JSON types only.
    message : str
        One line for the user: what was written and what it holds.
    warnings : list of str
        The warnings the task raised (a mesh stopped by its point budget, a
        geodesic drawn straight), in words.

    Examples
    --------
    >>> from anigeo.tasks import TaskResult
    >>> r = TaskResult(["out/a.json"], {"curves": 2}, "wrote out/a.json: 2 curves")
    >>> r.to_dict()["figures"], r.warnings
    ({'curves': 2}, [])
    """

    outputs: list[str]
    figures: dict
    message: str
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        """The result as JSON types.

        Examples
        --------
        >>> from anigeo.tasks import TaskResult
        >>> sorted(TaskResult([], {}, "").to_dict())
        ['figures', 'message', 'outputs', 'warnings']
        """
        return asdict(self)


def plural(n: int, word: str, many: str | None = None) -> str:
    """``"1 seed"``, ``"3 seeds"``: a count with its noun.

    Examples
    --------
    >>> from anigeo.tasks.common import plural
    >>> plural(1, "seed"), plural(3, "seed"), plural(0, "vertex", "vertices")
    ('1 seed', '3 seeds', '0 vertices')
    """
    return f"{n} {word if n == 1 else (many or word + 's')}"


def wrote(paths) -> str:
    """``"wrote out/a.npy, b.npy and c.png"``: output names, their folder said once.

    Examples
    --------
    >>> from anigeo.tasks.common import wrote
    >>> wrote(["out/a.npy", "out/b.png"]), wrote(["m.vtk", "pics/m.png"])
    ('wrote out/a.npy and b.png', 'wrote m.vtk and pics/m.png')
    """
    paths = [Path(p) for p in paths]
    same = len({p.parent for p in paths}) == 1
    names = [str(p) if (k == 0 or not same) else p.name for k, p in enumerate(paths)]
    if len(names) == 1:
        return f"wrote {names[0]}"
    return f"wrote {', '.join(names[:-1])} and {names[-1]}"


class Steps:
    """A progress bar over a task's steps, named as they start.

    The bar waits :data:`BAR_DELAY` seconds before it appears, so that only
    tasks that take longer show one; the marching itself has no finer
    progress to report.

    Parameters
    ----------
    desc : str
        Left of the bar (``"anigeo distance"``).
    names : sequence of str
        The steps, in order.
    progress : bool
        Show the bar (the CLI: on a terminal only).

    Examples
    --------
    >>> from anigeo.tasks.common import Steps
    >>> with Steps("anigeo distance", ["marching", "drawing"], progress=False) as step:
    ...     step("marching")
    ...     step("drawing")
    ...     step.done
    2
    """

    def __init__(self, desc: str, names, progress: bool):
        from tqdm import tqdm

        self._names = list(names)
        self._desc = desc
        self.done = 0
        self._bar = tqdm(
            total=len(self._names),
            desc=desc,
            delay=BAR_DELAY,
            mininterval=0,  # steps are few: show each one once the delay is over
            disable=not progress,
            bar_format="{desc} |{bar}| {n_fmt}/{total_fmt} steps [{elapsed}]",
        )
        # a step can last long (a 4096² march): show the bar when the delay is
        # over, not only when the next step starts
        self._lock = threading.Lock()
        self._timer = None
        if progress:
            self._timer = threading.Timer(BAR_DELAY + 0.05, self._show)
            self._timer.daemon = True
            self._timer.start()

    def _show(self) -> None:
        with self._lock:
            if not self._bar.disable:
                self._bar.update(0)

    def __call__(self, name: str) -> None:
        """Close the step running and start ``name``."""
        if name not in self._names:
            raise KeyError(f"{name!r} is not a step of this bar")
        k = self._names.index(name)
        with self._lock:
            self._bar.set_description_str(f"{self._desc}: {name}", refresh=False)
            self._bar.update(k - self._bar.n)
        self.done = k + 1

    def __enter__(self) -> Steps:
        return self

    def __exit__(self, *exc) -> None:
        if self._timer is not None:
            self._timer.cancel()
        with self._lock:
            if exc[0] is None:
                self._bar.set_description_str(f"{self._desc}: done", refresh=False)
                self._bar.update(len(self._names) - self._bar.n)
            self._bar.close()


@contextlib.contextmanager
def recorded_warnings() -> Iterator[list[str]]:
    """Collect the ``RuntimeWarning``/``UserWarning`` messages raised in the block.

    The CLI prints them as ``warning: ...`` lines after its result; a batch
    keeps them in its report. Other categories pass as usual.

    Examples
    --------
    >>> import warnings
    >>> from anigeo.tasks.common import recorded_warnings
    >>> with recorded_warnings() as caught:
    ...     warnings.warn("stopped at max_points", RuntimeWarning)
    >>> caught
    ['stopped at max_points']
    """
    caught: list[str] = []
    with warnings.catch_warnings(record=True) as ws:
        warnings.simplefilter("always", RuntimeWarning)
        warnings.simplefilter("always", UserWarning)
        yield caught
    for w in ws:
        if issubclass(w.category, (RuntimeWarning, UserWarning)):
            caught.append(str(w.message))
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
