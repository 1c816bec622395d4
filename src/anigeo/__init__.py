"""anigeo: anisotropic geodesics on 2D grids (Bougleux, Peyré & Cohen, ECCV 2008)."""

from .grouping.grouping import Curve, Grouping, fragment_endpoints, group
from .marching.geodesics import geodesic, path_length
from .marching.propagation import Propagation, fast_marching
from .meshing import Mesh, MeshOptions, MeshQuality, MeshStats, mesh, mesh_quality
from .meshing.domain import Domain
from .metric import (
    Metric,
    TensorField,
    boundary_distance_metric,
    complete_tensor_field,
    confidence_region,
    eigen_mapping,
    grouping_metric,
    isotropic_image_metric,
    medial_axis_metric,
    parametric_surface_metric,
    structure_tensor,
    surface_metric,
)
from .voronoi.diagram import VoronoiDiagram, voronoi_diagram
from .voronoi.sampling import farthest_point_sampling

__all__ = ["Metric", "TensorField", "Propagation", "fast_marching"]
__all__ += ["VoronoiDiagram", "voronoi_diagram", "geodesic", "path_length"]  # paper §2
__all__ += ["farthest_point_sampling"]
__all__ += ["group", "Grouping", "Curve", "fragment_endpoints"]  # grouping (paper §3)
__all__ += ["Domain", "Mesh", "mesh", "mesh_quality"]  # meshing (paper §4)
__all__ += ["MeshOptions", "MeshStats", "MeshQuality"]
__all__ += [  # metric design (paper §3)
    "structure_tensor",
    "confidence_region",
    "complete_tensor_field",
    "eigen_mapping",
    "grouping_metric",
    "isotropic_image_metric",
    "medial_axis_metric",
    "boundary_distance_metric",
    "surface_metric",
    "parametric_surface_metric",
]
__version__ = "0.1.0"
