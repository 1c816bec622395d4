"""The record of a batch: one entry per input, written as ``DIR/batch-report.json``.

See docs/design.md, "Tasks and batches".
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..io import atomic_write

#: The report's file name in the batch's output folder.
REPORT_NAME = "batch-report.json"


@dataclass
class BatchEntry:
    """What became of one input of a batch.

    Attributes
    ----------
    input : str
        The input file, as given (after glob expansion).
    status : str
        ``"ok"`` (its outputs are complete) or ``"failed"``.
    error : str or None
        Why it failed, in one line.
    seconds : float
        Time the task took on its worker (0 for a skipped input).
    outputs : list of str
        Its files, ``DIR/<stem>.<ext>`` and the PNG.
    figures : dict
        The task's key figures (see the ``run_*`` functions of
        :mod:`anigeo.tasks`); for a skipped input, those of the report
        that made it, if any.
    warnings : list of str
        Warnings the task raised, in words.
    skipped : bool
        Its outputs existed already, complete, and were kept.

    Examples
    --------
    >>> from anigeo.batches import BatchEntry
    >>> e = BatchEntry("cells/a.png", "failed", error="image file 'cells/a.png' does not exist")
    >>> e.to_dict()["status"], e.skipped
    ('failed', False)
    """

    input: str
    status: str
    error: str | None = None
    seconds: float = 0.0
    outputs: list[str] = field(default_factory=list)
    figures: dict = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    skipped: bool = False

    def to_dict(self) -> dict:
        """The entry as JSON types.

        Examples
        --------
        >>> from anigeo.batches import BatchEntry
        >>> sorted(BatchEntry("a.png", "ok").to_dict())[:3]
        ['error', 'figures', 'input']
        """
        return asdict(self)


@dataclass
class BatchReport:
    """What a batch did: its settings and one :class:`BatchEntry` per input, in input order.

    Attributes
    ----------
    command : str
        ``"distance"``, ``"voronoi"``, ``"group"`` or ``"mesh"``.
    options : dict
        The command's options, as given.
    out : str
        The output folder.
    workers : int
        Worker processes (0: run in the calling process, one input after the other).
    scheduler : str or None
        Address of the Dask scheduler, None for a LocalCluster or no Dask.
    seconds : float
        Wall-clock time of the whole batch, cluster start included.
    entries : list of BatchEntry
    version : str
        anigeo's version.

    Examples
    --------
    >>> from anigeo.batches import BatchEntry, BatchReport
    >>> r = BatchReport("mesh", {}, "out", 2, None, 1.5,
    ...                 [BatchEntry("a.png", "ok"), BatchEntry("b.png", "failed", "bad mask")])
    >>> r.counts(), [e.input for e in r.failed]
    ({'ok': 1, 'failed': 1, 'skipped': 0}, ['b.png'])
    """

    command: str
    options: dict
    out: str
    workers: int
    scheduler: str | None
    seconds: float
    entries: list[BatchEntry]
    version: str = ""

    @property
    def failed(self) -> list[BatchEntry]:
        """The entries that failed."""
        return [e for e in self.entries if e.status != "ok"]

    def counts(self) -> dict:
        """Inputs ``ok`` (skipped ones included), ``failed`` and ``skipped``.

        Examples
        --------
        >>> from anigeo.batches import BatchEntry, BatchReport
        >>> entries = [BatchEntry("a", "ok", skipped=True)]
        >>> BatchReport("distance", {}, "o", 0, None, 0.0, entries).counts()
        {'ok': 1, 'failed': 0, 'skipped': 1}
        """
        ok = sum(e.status == "ok" for e in self.entries)
        return {
            "ok": ok,
            "failed": len(self.entries) - ok,
            "skipped": sum(e.skipped for e in self.entries),
        }

    def to_dict(self) -> dict:
        """The report as JSON types, as written to ``batch-report.json``.

        Examples
        --------
        >>> from anigeo.batches import BatchReport
        >>> d = BatchReport("mesh", {"rho": 1.5}, "out", 2, None, 3.0, []).to_dict()
        >>> d["counts"], d["options"]
        ({'ok': 0, 'failed': 0, 'skipped': 0}, {'rho': 1.5})
        """
        d = asdict(self)
        d["counts"] = self.counts()
        d["entries"] = [e.to_dict() for e in self.entries]
        return d

    def write(self, path) -> None:
        """Write the report as JSON, atomically (a reader sees the old one or the new one).

        Examples
        --------
        >>> import json, tempfile
        >>> from anigeo.batches import BatchReport
        >>> with tempfile.TemporaryDirectory() as d:
        ...     BatchReport("mesh", {}, d, 0, None, 0.0, []).write(f"{d}/batch-report.json")
        ...     json.load(open(f"{d}/batch-report.json"))["command"]
        'mesh'
        """
        with atomic_write(path) as tmp:
            tmp.write_text(json.dumps(self.to_dict(), indent=1, default=_jsonable))


def _jsonable(value):
    """Options given from Python (paths, tuples of numbers) as JSON types."""
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"cannot write {type(value).__name__} to the report")


def previous_entries(path) -> dict[str, dict]:
    """The entries of an earlier report at ``path``, by input; empty if none or unreadable.

    Examples
    --------
    >>> from anigeo.batches.report import previous_entries
    >>> previous_entries("no/such/batch-report.json")
    {}
    """
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
        return {str(e["input"]): e for e in doc["entries"]}
    except (OSError, ValueError, KeyError, TypeError):
        return {}
