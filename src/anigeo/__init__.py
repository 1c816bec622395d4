"""anigeo: anisotropic geodesics on 2D grids (Bougleux, Peyré & Cohen, ECCV 2008)."""

from .fast_marching import Propagation, fast_marching
from .metric import Metric, TensorField

__all__ = ["Metric", "TensorField", "Propagation", "fast_marching"]
__version__ = "0.1.0"
