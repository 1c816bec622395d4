"""Anisotropic meshing of planar domains by geodesic Delaunay refinement (paper §4, Table 2).

``domain`` describes the region (mask or polygons, with its boundary curves);
``mesher`` refines, repairs and optimises the mesh. See docs/design.md,
"Meshing".
"""

from .domain import Domain
from .mesher import Mesh, mesh, mesh_quality

__all__ = ["Domain", "Mesh", "mesh", "mesh_quality"]
