"""Fast marching on Selling stencils, and geodesic paths by descent of the distance.

``propagation`` holds the Riemannian fast marching (:func:`fast_marching`,
:class:`Propagation` with its local updates) over the numba kernels of
``_kernels`` (the general march, which local updates run) and
``_full_kernels`` (the march of a full propagation, which adds each Selling
term once, as its neighbour is accepted); ``geodesics`` the backtracking of
paths (paper eq. 5).
See docs/design.md, "Fast marching" and "Geodesics".
"""

from .geodesics import descent_field, geodesic, path_length
from .propagation import (
    DEFAULT_ORDER,
    FACTORING_FRACTION,
    FACTORING_METRIC_TOL,
    ORDER2_TAU,
    SEED_RADIUS,
    Propagation,
    Stencil,
    fast_marching,
)

__all__ = [
    "fast_marching",
    "Propagation",
    "Stencil",
    "SEED_RADIUS",
    "FACTORING_FRACTION",
    "FACTORING_METRIC_TOL",
    "ORDER2_TAU",
    "DEFAULT_ORDER",
    "geodesic",
    "descent_field",
    "path_length",
]
