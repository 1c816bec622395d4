"""Geodesic Voronoi diagrams, Delaunay complexes and farthest point sampling (paper §2).

``diagram`` extracts cells, double points, vertices and the Delaunay complex
from a propagation's labels, incrementally after local updates; ``sampling``
inserts seeds at the farthest point with local updates. See docs/design.md,
"Voronoi diagram" and "Farthest point sampling".
"""

from .diagram import VoronoiDiagram, voronoi_diagram
from .sampling import farthest_point_sampling

__all__ = ["VoronoiDiagram", "voronoi_diagram", "farthest_point_sampling"]
