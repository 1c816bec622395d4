"""Metrics: SPD tensor fields, and their design from images, domains and surfaces.

The first stage of the data flow (docs/design.md, "Data flow"): every later package takes
a :class:`Metric`. ``tensor`` holds the fields; ``image`` the structure tensor
and the grouping chain of paper §3 (eqs. 8-9); ``completion`` the Laplace
completion of sparse fields; ``shape`` the medial-axis and boundary-distance
metrics for meshing; ``surface`` first fundamental forms.
"""

from .completion import COMPLETION_SOLVERS, complete_tensor_field
from .image import (
    confidence_region,
    eigen_mapping,
    grouping_metric,
    image_size_metric,
    isotropic_image_metric,
    structure_tensor,
)
from .shape import boundary_distance_metric, medial_axis_metric
from .surface import parametric_surface_metric, surface_metric
from .tensor import Metric, TensorField
from .width import width_bounded_metric

__all__ = [
    "Metric",
    "TensorField",
    "structure_tensor",
    "confidence_region",
    "complete_tensor_field",
    "COMPLETION_SOLVERS",
    "eigen_mapping",
    "grouping_metric",
    "isotropic_image_metric",
    "image_size_metric",
    "medial_axis_metric",
    "boundary_distance_metric",
    "width_bounded_metric",
    "surface_metric",
    "parametric_surface_metric",
]
