"""One command's work on one input: the bodies of ``anigeo distance``, ``voronoi``,
``group`` and ``mesh``, shared by the single commands and by :func:`anigeo.batch`.

A task reads its input, computes, writes the files it is given by role
through one :class:`anigeo.io.OutputSet` (complete or absent) and returns a
:class:`TaskResult`: the files, the key figures and a line for the user. The
command line decides the file names (a folder for a single command,
``DIR/<stem>.<ext>`` in a batch); ``check`` runs the checks that need no
input, so that a batch fails before it starts on a bad option.
``compiling`` tells the user when numba compiles and warms the kernels up.

See docs/design.md, "Tasks and batches".
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .common import TaskResult
from .distance import check_distance, check_voronoi, run_distance, run_voronoi
from .group import check_group, run_group
from .mesh import check_mesh, run_mesh


@dataclass(frozen=True)
class Task:
    """A command as a task: how to run it, check its options, and name a batch's files.

    Attributes
    ----------
    name : str
        The command.
    run : callable
        ``run(input, outputs, *, overwrite, progress, **options) -> TaskResult``.
    check : callable
        ``check(**options)``: raises ``ValueError`` on an option that is wrong
        whatever the input.
    roles : dict
        Role of each file a batch writes per input -> its suffix after the
        input's stem (``"{fmt}"`` stands for the mesh format).

    Examples
    --------
    >>> from anigeo.tasks import TASKS
    >>> TASKS["mesh"].batch_outputs("out", "cell", fmt="msh")
    {'mesh': PosixPath('out/cell.msh'), 'picture': PosixPath('out/cell.msh.png')}
    """

    name: str
    run: object
    check: object
    roles: dict

    def batch_outputs(self, out_dir, stem: str, fmt: str = "vtk") -> dict:
        """The files of one input in a batch: ``out_dir/<stem><suffix>`` by role.

        Examples
        --------
        >>> from anigeo.tasks import TASKS
        >>> sorted(p.name for p in TASKS["group"].batch_outputs("out", "frame7").values())
        ['frame7.json', 'frame7.json.png', 'frame7.svg']
        """
        out_dir = Path(out_dir)
        return {role: out_dir / (stem + sfx.format(fmt=fmt)) for role, sfx in self.roles.items()}


#: The commands a batch can run, by name. The picture of each input is named
#: after its main file (``cell.msh`` -> ``cell.msh.png``, as ``anigeo mesh``
#: does), so that it never clashes with a PNG input of the same stem.
TASKS = {
    "distance": Task(
        "distance", run_distance, check_distance, {"arrays": ".npz", "picture": ".npz.png"}
    ),
    "voronoi": Task(
        "voronoi", run_voronoi, check_voronoi, {"graph": ".json", "picture": ".json.png"}
    ),
    "group": Task(
        "group",
        run_group,
        check_group,
        {"curves": ".json", "svg": ".svg", "picture": ".json.png"},
    ),
    "mesh": Task("mesh", run_mesh, check_mesh, {"mesh": ".{fmt}", "picture": ".{fmt}.png"}),
}

__all__ = ["TASKS", "Task", "TaskResult", "run_distance", "run_voronoi", "run_group", "run_mesh"]
