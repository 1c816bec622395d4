"""The numba kernels' first compilation: say when it starts, or do it ahead (``anigeo warmup``).

numba compiles a kernel the first time it is called and keeps the machine
code in its on-disk cache (``__pycache__`` beside the module, or
``NUMBA_CACHE_DIR``); later processes load it from there. Compiling all
that a command needs takes 15-60 s on the first run, loading it well under
a second. numba announces each cache miss, just before compiling, with a
``numba:compile`` event (:mod:`numba.core.event`): :func:`on_first_compile`
listens to it, so the CLI speaks exactly when compiling is going to
happen, never on a warm cache.

Compiling at install time is not offered: a wheel cannot carry the cache
(it holds code for one CPU, and its index is keyed on the installed
sources' timestamps, which pip does not keep) and pip runs no code after
installing. :func:`warmup` runs a tiny case of every command instead.

See docs/design.md, "First run".
"""

from __future__ import annotations

import contextlib
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

#: What the CLI says, once, when the first kernel starts compiling.
COMPILING = (
    "anigeo: compiling the numba kernels, on the first run only (15-60 s; "
    "later runs load them from the cache, and `anigeo warmup` compiles them all ahead)"
)


@contextlib.contextmanager
def on_first_compile(callback: Callable[[], None]) -> Iterator[None]:
    """Call ``callback()`` once, when numba starts compiling for the first time in the block.

    A kernel loaded from the cache calls nothing; so does one already
    compiled in this process.

    Examples
    --------
    >>> import numba
    >>> from anigeo.tasks.compiling import on_first_compile
    >>> said = []
    >>> f = numba.njit(lambda x: x + 1)  # no cache: compiles on its first call
    >>> with on_first_compile(lambda: said.append("compiling")):
    ...     f(1), f(2), f(3.0)  # two compilations (int, float), one call back
    (2, 3, 4.0)
    >>> said
    ['compiling']
    """
    from numba.core import event

    class _Once(event.Listener):
        fired = False

        def on_start(self, ev):
            if not self.fired:
                self.fired = True
                callback()

        def on_end(self, ev):
            pass

    listener = _Once()
    event.register("numba:compile", listener)
    try:
        yield
    finally:
        event.unregister("numba:compile", listener)


def _warmup_inputs(folder: Path) -> dict[str, Path]:
    """Tiny inputs that take every command through its kernels."""
    n = 48
    ii, jj = np.mgrid[0:n, 0:n].astype(float)
    lines = np.zeros((n, n))
    lines[12, 6:42] = lines[34, 6:42] = 1.0
    image = folder / "lines.npy"
    np.save(image, lines)
    points = folder / "points.csv"
    points.write_text("i,j\n12,8\n12,24\n12,40\n34,8\n34,24\n34,40\n")
    r2 = (ii - n / 2) ** 2 + (jj - n / 2) ** 2
    disk = folder / "ring.npy"
    np.save(disk, ((r2 < 20**2) & (r2 > 7**2)).astype(float))
    return {"image": image, "points": points, "ring": disk}


def _repair_once() -> None:
    """One constrained repair (the mesher's fallback, docs/design.md "Meshing").

    The ring's meshes are valid as built, so their run leaves the repair's
    kernels (about 10 s to compile) to a user's first mesh that needs one.
    """
    from ..meshing.assemble import metric_cdt

    t = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    loop = np.stack([10.0 + 8.0 * np.cos(t), 10.0 + 8.0 * np.sin(t)], axis=1)
    inner = np.array([[8.0, 9.0], [12.0, 11.0], [10.0, 13.0], [9.5, 6.5]])
    P = np.vstack([loop, inner])
    H = np.tile([1.0, 0.2, 2.0], (len(P), 1))
    metric_cdt(P, [np.arange(len(loop))], H, lambda q: ((q - 10.0) ** 2).sum(axis=1) < 7.9**2)


def warmup_cases() -> list[tuple[str, Callable[[Path], object]]]:
    """``(name, case)``: each case runs one command on a tiny input in the given folder."""
    from . import run_distance, run_group, run_mesh, run_voronoi

    def distance(d):
        f = _warmup_inputs(d)
        run_distance(f["image"], {"arrays": d / "one.npz"}, seed=["20,20"])  # source factorisation
        run_distance(f["image"], {"arrays": d / "two.npz"}, seed=["5,5", "40,40"])

    def voronoi(d):
        f = _warmup_inputs(d)
        run_voronoi(f["image"], {"graph": d / "v.json"}, sample=8)
        run_voronoi(f["image"], {"graph": d / "w.json"}, sample=8, candidates="vertex")

    def group(d):
        f = _warmup_inputs(d)
        run_group(f["image"], {"curves": d / "g.json"}, points_file=f["points"])
        run_group(f["image"], {"curves": d / "h.json"}, auto=True, metric="isotropic")

    def mesh(d):
        f = _warmup_inputs(d)
        run_mesh(f["ring"], {"mesh": d / "m.vtk"}, rho=1.5)
        run_mesh(f["ring"], {"mesh": d / "n.vtk"}, metric="medial")
        _repair_once()
        # The tiled march's one kernel of its own (the meshes above are too small for tiles).
        from ..marching.tiles import tile_entries

        tile_entries(np.zeros(1, dtype=np.int64), 4, 4, 2, 1)
        # ... and the stretched grid's test, which the ring's fine grid skips.
        from ..meshing.coarse import stretch_shortfalls

        one = np.ones((2, 2))
        stretch_shortfalls(one, 0 * one, one, one > 0, 1.0, 1.0, 1.0, 1.0, 2.0, 5.0, 16.0, 1)

    return [("distance", distance), ("voronoi", voronoi), ("group", group), ("mesh", mesh)]


def run_warmup_case(name: str) -> float:
    """Run the warm-up case ``name`` in a temporary folder; its seconds."""
    case = dict(warmup_cases())[name]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="anigeo-warmup-") as d:
        case(Path(d))
    return time.perf_counter() - t0


def warmup(*, jobs: int = 1, progress: bool = False) -> dict[str, float]:
    """Compile (or load) every kernel the commands use, by running each on a tiny input.

    Parameters
    ----------
    jobs : int
        Processes to compile in. The cases share most kernels, which each
        process compiles again: on an idle 2-core machine 2 processes took
        61 s against 94 s for one (26% more processor time), and more
        rarely help.
    progress : bool
        Show a bar over the cases.

    Returns
    -------
    dict
        Seconds of each case (``"distance"``, ``"voronoi"``, ``"group"``,
        ``"mesh"``), each in its process.

    Examples
    --------
    >>> from anigeo.tasks.compiling import warmup
    >>> sorted(warmup())  # a second or two once the cache is warm
    ['distance', 'group', 'mesh', 'voronoi']
    """
    from tqdm import tqdm

    names = [name for name, _ in warmup_cases()]
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    seconds = {}
    bar = tqdm(total=len(names), desc="anigeo warmup", unit="command", disable=not progress)
    with bar:
        if jobs == 1:
            for name in names:
                seconds[name] = run_warmup_case(name)
                bar.update(1)
        else:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor, as_completed

            # spawn: a fresh interpreter per process, as a new `anigeo` run would be
            ctx = multiprocessing.get_context("spawn")
            # the heaviest cases first, so that the others find their shared kernels cached
            order = ["group", "mesh", "voronoi", "distance"]
            with ProcessPoolExecutor(max_workers=min(jobs, len(names)), mp_context=ctx) as pool:
                futures = {pool.submit(run_warmup_case, n): n for n in order}
                for fut in as_completed(futures):
                    seconds[futures[fut]] = fut.result()
                    bar.update(1)
    return {name: seconds[name] for name in names}
