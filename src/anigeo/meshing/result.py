"""The :class:`Mesh` that :func:`anigeo.mesh` returns: points, triangles, boundary loops, stats."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io import write_mesh
from .check import _tri_area2, check_triangulation
from .domain import signed_area
from .options import MeshStats

__all__ = ["Mesh"]


@dataclass(eq=False)
class Mesh:
    """A triangle mesh of a planar domain.

    Attributes
    ----------
    points : ndarray float64, shape (N, 2)
        Vertices in physical ``(i, j) · spacing`` coordinates.
    triangles : ndarray int64, shape (M, 3)
        Vertex indices, counter-clockwise in the ``(i, j)`` axes (positive
        ``(b-a)_i (c-a)_j - (b-a)_j (c-a)_i``).
    boundary_loops : list of ndarray int64
        For each boundary curve, its mesh points in order (domain on the left).
    spacing : float
        Physical pixel size of the grid the mesh was built on.
    shape : (int, int) or None
        Grid shape ``(n0, n1)`` (used by :meth:`write` to flip the image axes).
    stats : MeshStats
        What the run did: insertions, rejections, splits, repair, stop
        reason, seconds (``stats.to_dict()`` for JSON).
    curved_edges : dict or None
        ``{(a, b): polyline (k, 2)}`` geodesic realisations of the edges
        (physical coordinates), when requested.

    Examples
    --------
    A unit mesh of a 40 x 40 grid for the metric ``I / 25``:

    >>> import numpy as np
    >>> import anigeo
    >>> metric = anigeo.Metric.constant(np.eye(2) / 25, (40, 40))
    >>> m = anigeo.mesh(metric, np.ones((40, 40), bool), size="unit")
    >>> m.n_triangles > 50, m.stats.stop, len(m.boundary_loops)
    (True, 'converged', 1)

    Two triangles of the unit square, built by hand:

    >>> sq = Mesh(np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]),
    ...           np.array([[0, 3, 2], [0, 2, 1]]), [np.array([0, 3, 2, 1])])
    >>> sq.n_points, sq.n_triangles, sq.area()
    (4, 2, 1.0)
    """

    points: np.ndarray
    triangles: np.ndarray
    boundary_loops: list = field(default_factory=list)
    spacing: float = 1.0
    shape: tuple | None = None
    stats: MeshStats = field(default_factory=MeshStats)
    curved_edges: dict | None = None

    @property
    def n_points(self) -> int:
        """Number of points ``N``."""
        return int(self.points.shape[0])

    @property
    def n_triangles(self) -> int:
        """Number of triangles ``M``."""
        return int(self.triangles.shape[0])

    @property
    def boundary_edges(self) -> np.ndarray:
        """Directed boundary edges, shape (B, 2): consecutive boundary points of each loop.

        Examples
        --------
        >>> _square().boundary_edges.tolist()
        [[0, 3], [3, 2], [2, 1], [1, 0]]
        """
        if not self.boundary_loops:
            return np.empty((0, 2), dtype=np.int64)
        return np.concatenate(
            [np.stack([lp, np.roll(lp, -1)], axis=1) for lp in self.boundary_loops]
        ).astype(np.int64)

    @property
    def boundary_edge_curves(self) -> np.ndarray:
        """Boundary curve of each boundary edge, shape (B,) int64.

        Row ``e`` of :attr:`boundary_edges` lies on boundary curve
        ``boundary_edge_curves[e]``: the index of its loop in
        :attr:`boundary_loops`, which for a mesh from :func:`anigeo.mesh` is the
        index of the curve in ``domain.curves`` (holes included).
        :meth:`write` tags boundary lines with it.

        Examples
        --------
        A square with a square hole: four edges on the outer curve 0, four on
        the hole, curve 1:

        >>> import numpy as np
        >>> import anigeo
        >>> d = anigeo.Domain.from_polygons([[(0, 0), (0, 30), (30, 30), (30, 0)],
        ...                           [(10, 10), (10, 20), (20, 20), (20, 10)]], (31, 31))
        >>> [int(c.is_hole) for c in d.curves]
        [0, 1]
        >>> m = anigeo.mesh(anigeo.Metric.constant(np.eye(2), d.shape), d, rho=2)
        >>> curves = m.boundary_edge_curves
        >>> curves.shape == (len(m.boundary_edges),), np.unique(curves).tolist()
        (True, [0, 1])
        >>> _square().boundary_edge_curves.tolist()
        [0, 0, 0, 0]
        """
        sizes = [len(lp) for lp in self.boundary_loops]
        return np.repeat(np.arange(len(sizes), dtype=np.int64), sizes)

    @property
    def triangle_components(self) -> np.ndarray:
        """Connected component of the domain each triangle belongs to, shape (M,) int64.

        Numbered as :class:`~anigeo.Domain` numbers them (``BoundaryCurve.component``):
        component ``c`` is the one whose outer boundary loop (positive signed
        area) comes ``c``-th in :attr:`boundary_loops`; an outer curve and its
        holes are one component. Triangles are connected through shared
        vertices. :meth:`write` tags triangles with it.

        Examples
        --------
        Two disjoint squares of a mask: component 0 is the one whose outer
        curve comes first in ``domain.curves``:

        >>> import numpy as np
        >>> import anigeo
        >>> mask = np.zeros((30, 50), bool)
        >>> mask[5:25, 5:20] = mask[5:25, 30:45] = True
        >>> d = anigeo.Domain.from_mask(mask)
        >>> m = anigeo.mesh(anigeo.Metric.constant(np.eye(2) / 25, d.shape), d, size="unit")
        >>> comp = m.triangle_components
        >>> comp.shape == (m.n_triangles,), np.unique(comp).tolist()
        (True, [0, 1])
        >>> [c.component for c in d.curves]  # the left square's curve comes first
        [0, 1]
        >>> j = m.points[m.triangles, 1].mean(axis=1)  # centroids' column
        >>> bool((j[comp == 0] < 25).all() and (j[comp == 1] > 25).all())
        True
        """
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        t = np.asarray(self.triangles, dtype=np.int64)
        if len(t) == 0:
            return np.empty(0, dtype=np.int64)
        n = max(self.n_points, int(t.max()) + 1)
        e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]]])
        g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
        _, vcomp = connected_components(g, directed=False)
        # Rank the vertex components: by their first outer loop, then by first triangle.
        rank = {}
        for lp in self.boundary_loops:
            lp = np.asarray(lp, dtype=np.int64)
            if len(lp) and signed_area(self.points[lp]) > 0:
                rank.setdefault(int(vcomp[lp[0]]), len(rank))
        for c in vcomp[t[:, 0]]:
            rank.setdefault(int(c), len(rank))
        lut = np.zeros(int(vcomp.max()) + 1, dtype=np.int64)
        for c, r in rank.items():
            lut[c] = r
        return lut[vcomp[t[:, 0]]]

    @property
    def on_boundary(self) -> np.ndarray:
        """Whether each point lies on the domain boundary, shape (N,) bool.

        Examples
        --------
        >>> int(_square().on_boundary.sum())
        4
        """
        out = np.zeros(self.n_points, dtype=bool)
        for lp in self.boundary_loops:
            out[lp] = True
        return out

    def edges(self) -> np.ndarray:
        """Undirected edges ``a < b``, shape (E, 2), sorted.

        Examples
        --------
        >>> _square().edges().tolist()
        [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
        """
        t = self.triangles
        e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        return np.unique(np.sort(e, axis=1), axis=0)

    def area(self) -> float:
        """Total triangle area, physical units squared.

        Examples
        --------
        >>> _square().area()
        1.0
        """
        return float(np.sum(_tri_area2(self.points, self.triangles)) / 2.0)

    def check(self) -> None:
        """Verify that the mesh is a valid triangulation of its boundary polygon.

        The conditions are those of :func:`~anigeo.meshing.check_triangulation`
        (docs/design.md, Meshing).

        Raises
        ------
        MeshError
            Naming the first failed condition.

        Examples
        --------
        >>> _square().check()  # valid: returns None
        """
        check_triangulation(self.points, self.triangles, self.boundary_loops)

    def image_xy(self) -> np.ndarray:
        """Points as ``(x, y) = (j, n0 - 1 - i) · spacing`` (image the same way up).

        Examples
        --------
        >>> sq = _square()
        >>> sq.shape = (2, 2)
        >>> sq.image_xy().tolist()
        [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]
        """
        h = self.spacing
        n0 = self.shape[0] if self.shape is not None else 1
        return np.stack([self.points[:, 1], (n0 - 1) * h - self.points[:, 0]], axis=1)

    def write(self, path, *, curved: bool = False, msh_version: str = "2.2") -> Path:
        """Write the mesh with meshio (format from the extension: .vtk .vtu .msh .obj ...).

        Same as :func:`anigeo.io.write_mesh` ``(self, path, curved=curved,
        msh_version=msh_version)``: image axes flipped to ``(x, y, 0)``,
        written atomically, boundary edges as line cells tagged with their
        curve (:attr:`boundary_edge_curves`) and triangles with their component
        (:attr:`triangle_components`) in .msh, .vtk and .vtu.

        Parameters
        ----------
        path : str or Path
        curved : bool
            Also write the geodesic edge polylines (:attr:`curved_edges`, which
            ``mesh(..., curved_edges=True)`` fills) as ``line`` cells.
        msh_version : {"2.2", "4.1"}
            gmsh file version of a ``.msh`` path (ignored for other formats).

        Returns
        -------
        Path

        Examples
        --------
        >>> import tempfile, pathlib
        >>> with tempfile.TemporaryDirectory() as d:
        ...     print(_square().write(pathlib.Path(d) / "square.vtk").name)
        square.vtk
        """
        return write_mesh(self, path, curved=curved, msh_version=msh_version)


def _square() -> Mesh:
    # The unit square in two triangles, for the examples above.
    P = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]])
    return Mesh(P, np.array([[0, 3, 2], [0, 2, 1]]), [np.array([0, 3, 2, 1])])
