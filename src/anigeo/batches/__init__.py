"""Batches: one command over many inputs on Dask (``anigeo batch``, :func:`anigeo.batch`).

``runner`` plans the outputs of every input (``DIR/<stem>.<ext>`` and its
PNG), skips those done by an earlier run, runs the rest as tasks of
:mod:`anigeo.tasks` on a ``dask.distributed`` LocalCluster or scheduler
(or in this process), and ``report`` records each input's status, error,
time and key figures in ``DIR/batch-report.json``. dask.distributed is the
optional extra ``anigeo[batch]``.

See docs/design.md, "Tasks and batches".
"""

from .report import REPORT_NAME, BatchEntry, BatchReport
from .runner import batch, expand_inputs

__all__ = ["batch", "BatchReport", "BatchEntry", "REPORT_NAME", "expand_inputs"]
