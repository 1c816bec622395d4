"""Anisotropic meshing of planar domains by geodesic Delaunay refinement (paper §4, Table 2).

The modules follow the data flow (docs/design.md, Meshing):

- ``domain``: the region, as a mask for the marching and exact boundary curves;
- ``options``: the checked knobs (:class:`MeshOptions`) and the run's counters
  (:class:`MeshStats`);
- ``boundary``: boundary seeds, graded corners, chord tolerance, encroachment;
- ``refine``: Table 2's geodesic Delaunay refinement (insertion, batches,
  trial and undo), with ``slivers``: where the quality bound is waived;
- ``assemble``: the output triangles, raw or repaired by the metric CDT (``_cdt``);
- ``optimise``: flips and smoothing (numba kernels in ``_opt_kernels``);
- ``ears``: a Steiner point in poor triangles with no interior vertex, then
  a second optimisation;
- ``check``, ``quality``: validity of a triangulation, quality in a metric;
- ``result``, ``api``: the :class:`Mesh` and :func:`mesh` (:func:`mesh_with_metric`
  also returns the metric it meshed in).
"""

from .api import mesh, mesh_with_metric
from .check import MeshError, check_triangulation
from .domain import Domain
from .options import MeshOptions, MeshStats
from .quality import MeshQuality, mesh_quality
from .result import Mesh

__all__ = [
    "Domain",
    "Mesh",
    "MeshError",
    "MeshOptions",
    "MeshQuality",
    "MeshStats",
    "check_triangulation",
    "mesh",
    "mesh_quality",
    "mesh_with_metric",
]
