"""``anigeo.batch``: one command over many inputs on Dask, each input on its own.

See docs/design.md, "Tasks and batches".
"""

from __future__ import annotations

import glob
import inspect
import os
import time
from collections.abc import Callable
from pathlib import Path

from .._version import __version__
from ..io import meshio_format
from ..tasks import TASKS
from ..tasks.compiling import on_first_compile
from .report import REPORT_NAME, BatchEntry, BatchReport, previous_entries

#: Seconds between two writes of the report while a batch runs.
REPORT_EVERY = 5.0

#: Dask event topic on which workers say that they started compiling kernels.
COMPILING_TOPIC = "anigeo-compiling"

NEEDS_DASK = "anigeo batch needs dask.distributed: pip install 'anigeo[batch]'"

_TASK_ARGS = ("outputs", "overwrite", "progress")

#: Options that name a file (mesh's and group's --metric may: FILE.npz, image:PATH).
FILE_OPTIONS = ("seeds_file", "points_file", "domain", "metric")

#: In a file option, the input's stem: ``--points 'points/{stem}.csv'``.
STEM = "{stem}"


def cores() -> int:
    """Processors this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def expand_inputs(inputs) -> list[str]:
    """Files and glob patterns -> the files, in the order given, each once.

    A pattern (``*``, ``?`` or ``[``) expands to its matches, sorted; a pattern
    matching nothing, a missing file or a folder is a ``ValueError``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from anigeo.batches.runner import expand_inputs
    >>> with tempfile.TemporaryDirectory() as d:
    ...     for name in ("b.png", "a.png", "c.txt"):
    ...         _ = pathlib.Path(d, name).write_text("x")
    ...     [pathlib.Path(p).name for p in expand_inputs([f"{d}/*.png", f"{d}/c.txt"])]
    ['a.png', 'b.png', 'c.txt']
    """
    if isinstance(inputs, (str, Path)):
        inputs = [inputs]
    files: list[str] = []
    for item in inputs:
        item = str(item)
        if any(c in item for c in "*?["):
            matches = sorted(glob.glob(item))
            if not matches:
                raise ValueError(f"INPUTS pattern {item!r} matches no file")
        else:
            matches = [item]
        for m in matches:
            if not Path(m).is_file():
                raise ValueError(f"input {m!r} is not a file")
            if m not in files:
                files.append(m)
    if not files:
        raise ValueError("give at least one input file or pattern")
    return files


def _check_names(task, options: dict) -> None:
    params = inspect.signature(task.run).parameters
    known = [p for p in list(params)[1:] if p not in _TASK_ARGS]
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise TypeError(
            f"{task.name} has no option {', '.join(unknown)}; its options: {', '.join(known)}"
        )


def options_for(options: dict, stem: str) -> dict:
    """The options of one input: ``{stem}`` in a file option replaced by the input's stem.

    Examples
    --------
    >>> from anigeo.batches.runner import options_for
    >>> options_for({"points_file": "points/{stem}.csv", "eps": 0.05}, "frame007")
    {'points_file': 'points/frame007.csv', 'eps': 0.05}
    """
    return {
        k: v.replace(STEM, stem) if k in FILE_OPTIONS and isinstance(v, str) else v
        for k, v in options.items()
    }


def _plan(task, files: list[str], out: Path, fmt: str, options: dict) -> list[dict]:
    """One job per input: its files by role; stems must be distinct and clash with no input."""
    jobs, by_stem = [], {}
    report = (out / REPORT_NAME).resolve()
    named = [v for f in files for v in options_for(options, Path(f).stem).values() if _is_path(v)]
    inputs = {Path(p).resolve(): p for p in [*files, *named] if p}
    for f in files:
        stem = Path(f).stem
        if stem in by_stem:
            raise ValueError(
                f"inputs {by_stem[stem]!r} and {f!r} have the same name {stem!r}: their outputs "
                "would be the same files (run them as two batches into two folders)"
            )
        by_stem[stem] = f
        outputs = task.batch_outputs(out, stem, fmt)
        for p in outputs.values():
            r = p.resolve()
            if r in inputs:
                raise ValueError(f"output {str(p)!r} would overwrite the input {inputs[r]!r}")
            if r == report:
                raise ValueError(f"output {str(p)!r} would overwrite the batch's report")
        jobs.append(
            {
                "input": f,
                "outputs": {k: str(v) for k, v in outputs.items()},
                "options": {k: _absolute(k, v) for k, v in options_for(options, stem).items()},
            }
        )
    return jobs


def _is_path(value) -> bool:
    return isinstance(value, (str, Path)) and bool(str(value))


def _absolute(key: str, value):
    """A file option with its path made absolute: workers may run in another folder, or
    on another machine. ``--metric`` names a file only as ``FILE.npz`` or ``image:PATH``."""
    if key not in FILE_OPTIONS or not isinstance(value, (str, Path)):
        return value
    text = str(value)
    if key == "metric":
        if text.startswith("image:"):
            return "image:" + _absolute("domain", text[len("image:") :])
        if not text.lower().endswith(".npz"):
            return value
    return str(Path(text).resolve()) if Path(text).is_file() else value


def run_one(job: dict) -> dict:
    """Run one input's task and describe the outcome as a :class:`BatchEntry` dict.

    Never raises for the input's sake: an error of any kind becomes a failed
    entry, so that one bad input does not stop the batch. Runs on a Dask
    worker (or in the calling process without Dask).
    """
    task = TASKS[job["command"]]
    outputs = {role: Path(p) for role, p in job["outputs"].items()}
    entry = {"input": job["input"], "outputs": list(job["outputs"].values())}
    t0 = time.perf_counter()
    try:
        with on_first_compile(_tell_client_compiling):
            result = task.run(
                job["path"], outputs, overwrite=job["overwrite"], progress=False, **job["options"]
            )
    except Exception as exc:  # noqa: BLE001 - any failure is the input's entry, not the batch's end
        text = " ".join(str(exc).split())
        if not isinstance(exc, (ValueError, TypeError, OSError)):
            text = f"internal error ({type(exc).__name__}): {text}"
        entry.update(status="failed", error=text)
    else:
        entry.update(status="ok", figures=result.figures, warnings=result.warnings)
    entry["seconds"] = time.perf_counter() - t0
    return entry


def _tell_client_compiling() -> None:
    try:
        from distributed import get_worker

        get_worker().log_event(COMPILING_TOPIC, {"pid": os.getpid()})
    except (ImportError, ValueError):  # not on a worker: the caller's own listener speaks
        pass


def batch(
    command: str,
    inputs,
    out,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    overwrite: bool = False,
    progress: bool = False,
    on_compile: Callable[[], None] | None = None,
    **options,
) -> BatchReport:
    """Run ``anigeo COMMAND`` over many inputs on Dask; one entry per input in the report.

    Each input ``DIR/../<stem>.<suffix>`` gets its own files in ``out``,
    ``<stem>.<ext>`` and its picture ``<stem>.<ext>.png`` (distance:
    ``.npz`` of ``distance`` and ``labels``; voronoi: ``.json``; group:
    ``.json`` and ``.svg``; mesh: ``.vtk`` or ``format``), written together
    or not at all, so that an input whose files all exist is complete: a
    second run skips it (unless ``overwrite``). A failing input is recorded
    and the others go on. The report, ``out/batch-report.json``, is
    rewritten every few seconds while the batch runs and at its end.

    Parameters
    ----------
    command : {"distance", "voronoi", "group", "mesh"}
    inputs : str, Path or sequence of them
        Files and glob patterns (``"cells/*.png"``). Inputs must have
        distinct stems.
    out : str or Path
        Output folder (made if missing).
    workers : int, optional
        Worker processes of the LocalCluster started for the batch
        (default: the processors available); ``0`` runs the inputs one after
        the other in this process, without Dask.
    scheduler : str, optional
        Address of a running Dask scheduler (``"tcp://host:8786"``) to use
        instead; its workers need anigeo and must see the input and output
        paths (a shared file system).
    overwrite : bool
        Recompute every input, replacing its files.
    progress : bool
        Show a bar counting the inputs.
    on_compile : callable, optional
        Called once if a worker starts compiling numba kernels (cold cache).
    **options
        The command's options, named as the keywords of
        :func:`anigeo.tasks.run_distance`, ``run_voronoi``, ``run_group``,
        ``run_mesh`` (``seed=["10,5"]``, ``metric="medial"``, ``rho=1.5``, ...);
        for ``mesh`` also ``format``, the meshes' file extension
        (default ``"vtk"``). A file option (``seeds_file``, ``points_file``,
        ``domain``, a ``metric`` file) may hold ``{stem}``, replaced by each
        input's stem: ``points_file="points/{stem}.csv"``.

    Returns
    -------
    BatchReport

    Raises
    ------
    ValueError, TypeError
        Before any input runs: an unknown command or option, an option
        wrong for every input, a pattern matching nothing, two inputs with
        one stem, an output that is an input.
    ImportError
        ``workers != 0`` without dask.distributed installed.

    Examples
    --------
    Without Dask (``workers=0``); a missing seed file would fail before any
    input, a bad input fails alone:

    >>> import tempfile
    >>> import numpy as np
    >>> import anigeo
    >>> with tempfile.TemporaryDirectory() as d:
    ...     np.save(f"{d}/a.npy", np.zeros((20, 20)))
    ...     _ = open(f"{d}/b.npy", "w").write("not an array")
    ...     report = anigeo.batch("distance", f"{d}/*.npy", f"{d}/out", workers=0, seed=["0,3"])
    ...     again = anigeo.batch("distance", f"{d}/*.npy", f"{d}/out", workers=0, seed=["0,3"])
    >>> report.counts(), report.entries[1].error[:18]
    ({'ok': 1, 'failed': 1, 'skipped': 0}, 'cannot read image ')
    >>> [(e.status, e.skipped) for e in again.entries]
    [('ok', True), ('failed', False)]
    """
    t_start = time.perf_counter()
    if command not in TASKS:
        raise ValueError(f"command must be one of {', '.join(TASKS)}, got {command!r}")
    task = TASKS[command]
    fmt = "vtk"
    if command == "mesh":
        fmt = str(options.pop("format", "vtk")).lstrip(".")
        meshio_format(f"x.{fmt}")
    if workers is not None and not (isinstance(workers, int) and workers >= 0):
        raise ValueError(f"workers must be an integer >= 0, got {workers!r}")
    if scheduler is not None and workers is not None:
        raise ValueError("give workers or scheduler, not both")
    _check_names(task, options)
    # options wrong whatever the input fail here, before any input runs; options
    # naming a file per input ({stem}) are checked on the first input's
    templated = any(STEM in str(options[k]) for k in FILE_OPTIONS if k in options)
    if not templated:
        task.check(**options)
    use_dask = scheduler is not None or workers != 0
    if use_dask:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ImportError(NEEDS_DASK) from None
    files = expand_inputs(inputs)
    out = Path(out)
    if templated:
        task.check(**options_for(options, Path(files[0]).stem))
    jobs = _plan(task, files, out, fmt, options)
    old = previous_entries(out / REPORT_NAME)
    entries: dict[str, dict] = {}
    todo = []
    for job in jobs:
        paths = [Path(p) for p in job["outputs"].values()]
        have = [p for p in paths if os.path.lexists(p)]
        if have and not overwrite:
            if len(have) == len(paths):
                before = old.get(job["input"], {})
                figures = before.get("figures", {}) if before.get("status") == "ok" else {}
                entries[job["input"]] = dict(
                    input=job["input"],
                    status="ok",
                    outputs=list(job["outputs"].values()),
                    figures=figures,
                    skipped=True,
                )
                continue
            missing = [str(p) for p in paths if p not in have]
            entries[job["input"]] = dict(
                input=job["input"],
                status="failed",
                outputs=list(job["outputs"].values()),
                error=f"output {str(have[0])!r} exists but {missing[0]!r} does not: "
                "remove it or give --overwrite",
            )
            continue
        job.update(
            command=command,
            path=str(Path(job["input"]).resolve()),
            outputs={k: str(Path(v).resolve()) for k, v in job["outputs"].items()},
            overwrite=overwrite,
        )
        job["shown_outputs"] = [str(p) for p in paths]
        todo.append(job)

    # a scheduler's workers are counted once the client sees them
    n_workers = [0 if not use_dask else (workers if workers is not None else cores())]

    def report_now() -> BatchReport:
        rows = []
        for job in jobs:
            e = entries.get(job["input"])
            if e is None:
                e = dict(input=job["input"], status="failed", error="not run yet")
            rows.append(BatchEntry(**e))
        return BatchReport(
            command,
            dict(options, **({"format": fmt} if command == "mesh" else {})),
            str(out),
            n_workers[0],
            scheduler,
            time.perf_counter() - t_start,
            rows,
            __version__,
        )

    from tqdm import tqdm

    bar = tqdm(
        total=len(jobs),
        initial=len(entries),
        desc=f"anigeo batch {command}",
        unit="input",
        disable=not progress,
    )
    last_write = [time.monotonic()]

    def done(job, entry) -> None:
        entry["outputs"] = job["shown_outputs"]
        entries[job["input"]] = entry
        bar.update(1)
        n_failed = sum(e["status"] != "ok" for e in entries.values())
        if n_failed:
            bar.set_postfix(failed=n_failed)
        if time.monotonic() - last_write[0] > REPORT_EVERY:
            out.mkdir(parents=True, exist_ok=True)
            report_now().write(out / REPORT_NAME)
            last_write[0] = time.monotonic()

    try:
        if not todo:
            pass
        elif not use_dask:
            with on_first_compile(on_compile or (lambda: None)):
                for job in todo:
                    done(job, run_one(job))
        else:
            n_workers[0] = _run_on_dask(todo, scheduler, n_workers[0], on_compile, done)
    finally:
        bar.close()
        for job in todo:
            if job["input"] not in entries:
                entries[job["input"]] = dict(
                    input=job["input"],
                    status="failed",
                    error="not run: the batch was interrupted",
                    outputs=job["shown_outputs"],
                )
        out.mkdir(parents=True, exist_ok=True)
        report = report_now()
        report.write(out / REPORT_NAME)
    return report


def _run_on_dask(todo, scheduler, n_workers, on_compile, done) -> int:
    """Run the jobs on a new LocalCluster of ``n_workers`` or on ``scheduler``; the workers."""
    import logging

    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        # one task per process, and numba's parallel loops sized to the process's share
        share = str(max(1, cores() // max(n_workers, 1)))
        cluster = LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            # no dashboard; its HTTP server still listens, on a free port rather
            # than 8787, which another cluster may hold
            dashboard_address=":0",
            silence_logs=logging.ERROR,
            env={"NUMBA_NUM_THREADS": share},
        )
    try:
        with Client(cluster if cluster is not None else scheduler) as client:
            said = []

            def compiling(_event) -> None:
                if not said and on_compile is not None:
                    said.append(True)
                    on_compile()

            client.subscribe_topic(COMPILING_TOPIC, compiling)
            n_workers = len(client.scheduler_info().get("workers", {})) or n_workers
            futures = {}
            for job in todo:
                fut = client.submit(run_one, job, pure=False)
                futures[fut] = job
            for fut in as_completed(futures):
                job = futures[fut]
                try:
                    entry = fut.result()
                except Exception as exc:  # noqa: BLE001 - a worker died, the task was cancelled
                    text = " ".join(str(exc).split())
                    entry = dict(
                        input=job["input"],
                        status="failed",
                        error=f"the worker running it failed ({type(exc).__name__}): {text}",
                    )
                done(job, entry)
    finally:
        if cluster is not None:
            cluster.close()
    return n_workers


__all__ = ["batch", "expand_inputs", "run_one"]
