"""Pictures of anigeo results with matplotlib (PNG files for the CLI and the demo)."""

from .maps import boundaries, distance, save_figure
from .mesh import mesh

__all__ = ["distance", "boundaries", "save_figure", "mesh"]
