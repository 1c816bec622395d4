"""Reading inputs and writing outputs safely (images, metrics, points, arrays, meshes).

Every command writes its outputs through one :class:`OutputSet` (``outputs``):
temporaries in the destination folders, renamed into place together once all
of them are written, removed on an error, SIGINT or SIGTERM, so that a failed
or interrupted command leaves its outputs complete or absent. ``inputs``
reads images, metrics and point lists; ``meshes`` writes meshes with meshio.

See docs/design.md, "Input and output".
"""

from .inputs import load_image, load_metric, parse_point, read_points_csv, save_metric
from .meshes import meshio_format, write_mesh
from .outputs import OutputSet, Terminated, atomic_write, refuse_overwrite, save_array

__all__ = [
    "OutputSet",
    "Terminated",
    "atomic_write",
    "load_image",
    "load_metric",
    "save_metric",
    "read_points_csv",
    "parse_point",
    "save_array",
    "refuse_overwrite",
    "write_mesh",
    "meshio_format",
]
