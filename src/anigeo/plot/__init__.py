"""Pictures of anigeo results with matplotlib (PNG files for the CLI and the demo).

No matplotlib backend is chosen or changed here (docs/design.md, "Plotting").
"""

from .graphs import delaunay_graph
from .grouping import grouping_figure, grouping_overlay
from .maps import boundaries, distance, save_figure, subplots
from .mesh import mesh
from .tensors import tensors

__all__ = ["distance", "boundaries", "save_figure", "subplots", "mesh"]
__all__ += ["tensors"]
__all__ += ["grouping_overlay", "grouping_figure"]
__all__ += ["delaunay_graph"]
