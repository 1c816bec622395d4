"""anigeo: anisotropic geodesics on 2D grids (Bougleux, Peyré & Cohen, ECCV 2008)."""

from ._version import __version__ as __version__  # re-exported: anigeo.__version__
from .batches import BatchEntry, BatchReport, batch
from .grouping import Curve, Grouping, fragment_endpoints, group
from .marching import Propagation, fast_marching, geodesic, path_length
from .meshing import Domain, Mesh, MeshOptions, MeshQuality, MeshStats, mesh, mesh_quality
from .metric import (
    Metric,
    TensorField,
    boundary_distance_metric,
    complete_tensor_field,
    confidence_region,
    eigen_mapping,
    grouping_metric,
    image_size_metric,
    isotropic_image_metric,
    medial_axis_metric,
    parametric_surface_metric,
    structure_tensor,
    surface_metric,
    width_bounded_metric,
)
from .voronoi import VoronoiDiagram, farthest_point_sampling, voronoi_diagram

__all__ = ["Metric", "TensorField", "Propagation", "fast_marching"]
__all__ += ["VoronoiDiagram", "voronoi_diagram", "geodesic", "path_length"]  # paper §2
__all__ += ["farthest_point_sampling"]
__all__ += ["group", "Grouping", "Curve", "fragment_endpoints"]  # grouping (paper §3)
__all__ += ["Domain", "Mesh", "mesh", "mesh_quality"]  # meshing (paper §4)
__all__ += ["MeshOptions", "MeshStats", "MeshQuality"]
__all__ += ["batch", "BatchReport", "BatchEntry"]  # many inputs on Dask
__all__ += [  # metric design (paper §3)
    "structure_tensor",
    "confidence_region",
    "complete_tensor_field",
    "eigen_mapping",
    "grouping_metric",
    "isotropic_image_metric",
    "image_size_metric",
    "medial_axis_metric",
    "boundary_distance_metric",
    "surface_metric",
    "parametric_surface_metric",
    "width_bounded_metric",
]
