"""anigeo: anisotropic geodesics on 2D grids (Bougleux, Peyré & Cohen, ECCV 2008)."""

from .domain import Domain
from .fast_marching import Propagation, fast_marching
from .meshing import Mesh, mesh, mesh_quality
from .metric import Metric, TensorField

__all__ = ["Metric", "TensorField", "Propagation", "fast_marching"]
__all__ += ["Domain", "Mesh", "mesh", "mesh_quality"]  # meshing (paper §4)
__version__ = "0.1.0"
