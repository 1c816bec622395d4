"""Perceptual grouping of sparse points into curves (paper §3, Table 1).

``grouping`` links points by geodesic Delaunay edges into non-crossing open or
closed curves; ``scenes`` synthesises dashed-curve images with known answers,
the built-in data of the demo. See docs/design.md, "Grouping".
"""

from .grouping import Curve, Grouping, fragment_endpoints, group

__all__ = ["group", "Grouping", "Curve", "fragment_endpoints"]
