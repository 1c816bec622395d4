"""Perceptual grouping of sparse points into curves (paper §3, Table 1).

The modules follow the data flow: ``design`` builds the metric from the image
(the §3 chain, adapted when the image has no orientation), ``graph`` holds
Table 1, its stopping rules and the curves, ``fragments`` reads fragments and
their end points off an image, and ``grouping`` is the API joining them.
``scenes`` synthesises dashed-curve images with known answers, the built-in
data of the demo and the benchmark, and ``scoring`` scores a grouping against
them. See docs/design.md, "Grouping".
"""

from .design import OrientationWarning
from .fragments import GroupingWarning, ImageContentWarning, fragment_endpoints
from .grouping import Curve, Grouping, group

__all__ = ["group", "Grouping", "Curve", "fragment_endpoints"]
__all__ += ["GroupingWarning", "OrientationWarning", "ImageContentWarning"]
