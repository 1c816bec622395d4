"""Anisotropic meshing of planar domains by geodesic Delaunay refinement (paper §4, Table 2).

The mesher keeps one :class:`~anigeo.fast_marching.Propagation` of the current
point set ``S`` and its geodesic Voronoi diagram, and inserts points with local
marches only:

0. *boundary seeds* — at least one per curve (polygon corners always). With a
   size target ``S`` every piece between corners starts with seeds ``S`` apart
   in the metric, graded geometrically toward corners sharper than 60° in the
   metric (``_piece_params``), and any boundary is split (Douglas-Peucker)
   until each chord lies within ``boundary_tol`` pixels of its curve;
1. *boundary enforcement* — a boundary sub-curve ``θ_ij`` between consecutive
   boundary seeds is encroached when a pixel of it belongs to another cell
   than ``C_i`` or ``C_j``; it is split at the point of ``θ_ij ∩ C_k`` nearest
   its midpoint (arc length);
2. *triangulation enforcement* — a seed of degree ≤ 1 gets the farthest point
   of its cell inserted;
3. *refinement* — the Voronoi vertex of largest ``ρ = U(V) / min(d_ij, d_jk,
   d_ki)`` above ``ρ*`` (or, once quality holds, of largest ``U`` above
   ``U*``) is tried: ``add_seed`` then, if its cell reaches the boundary,
   ``undo`` and split the sub-curves it would encroach instead. One diagram
   serves a batch, each candidate still checked against the live distance;
4. *final pass* — adjacent triangles that overlap get one of their Voronoi
   vertices inserted, and the loop resumes;
5. *straight-edge checks* (with ``ρ*``) — once the geodesic loop converges,
   each triangle's straight-edge circumradius-to-shortest-edge ratio in its
   centroid metric (:func:`straight_rho`, ``1 / (2 sin θ_min)``) is held to
   ``ρ*`` too, first on the geodesic Delaunay triangles, then (without a size
   target, or with ``smooth=0``) on the assembled output (raw complex or
   repair), whose slivers get their metric circumcentre (else centroid) by
   trial insertion. Where the metric varies across a triangle, a geodesically
   round triangle can be a straight-edge sliver. Exempt: triangles at input
   corners sharper than ``θ_min`` (within ``CORNER_ZONE`` of the shorter input
   edge) and with an edge below ``GRID_EDGE`` pixels; with a size target also
   triangles whose metric edges are all below ``SMALL · S`` or over which the
   metric distorts by more than ``DISTORTION`` (near a singular point of the
   metric refinement cannot cure them and used to cascade to the grid);
   ``stats`` counts them (``slivers``, ``slivers_exempt``) and ``stop ==
   "stalled"`` if any other sliver is left;
6. *optimisation* (``smooth`` iterations, 8 by default with a size target) —
   on the straight-edge output, edge flips that raise the smaller metric
   quality Q of the two triangles, smoothing that moves each interior point
   toward where its edges have length ``S`` (kept only if its star stays
   valid and its quality does not drop), a max-min pattern search on the
   points of triangles with Q < ``Q_BELOW`` and one raising each star's mean Q
   (:mod:`anigeo._mesh_opt_kernels`). The
   points move off the geodesic Voronoi vertices, and the triangles need no
   longer be the geodesic Delaunay complex; boundary points stay.

The output uses straight edges and is checked to be a valid triangulation of
the polygon of boundary seeds (DESIGN §8, :meth:`Mesh.check`). When the raw
geodesic Delaunay complex is not valid (the grid Voronoi can miss a vertex
where cells are only a few pixels wide), the seeds are triangulated instead by
a constrained Delaunay triangulation in the local metric
(:mod:`anigeo._mesh_cdt`); ``Mesh.stats`` says so (``repair``) and counts the
triangles that differ from the raw complex (``repaired_triangles``).

Every loop is bounded: the refinement by ``max_points`` and ``time_limit``
(both stop with a ``RuntimeWarning`` and a valid mesh of the current seeds),
the repair by flip counts.

Note on ``size``: the paper's ``U* = S/√3`` (the circumradius of an
equilateral triangle of side ``S``) stops refinement with seeds at least
``U*`` apart, so Delaunay edges range over ``[U*, 2U*]`` with mean about
``0.75 S`` and the mesh holds about 1.8 times the ideal count
``∫ sqrt(det M) / (√3/4)``. ``size`` therefore sets ``U* = 0.78 S``
(``UNIT_RADIUS``), measured to give mean edges of about ``S`` and counts of
1.0-1.1 times the ideal on the benchmark's fields; ``max_radius`` still sets
``U*`` directly.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import check_mesh_size, triangle_arrays
from ..marching.propagation import fast_marching
from ..metric import Metric
from ..voronoi import voronoi_diagram
from .domain import Domain, signed_area

__all__ = ["Mesh", "MeshError", "mesh", "mesh_quality", "check_triangulation"]

#: Target circumradius of a unit equilateral triangle: U* for ``size="unit"``.
UNIT_RADIUS = 0.78

#: Largest number of insertions made from one Voronoi diagram (independent
#: far-apart triangles; see ``_Mesher._refine_step``).
BATCH = 64

#: Radius of the zone about an input corner sharper than θ_min where the
#: straight-edge test is waived, as a fraction of the corner's shorter input edge.
CORNER_ZONE = 0.125

#: Triangles whose shortest edge is below this many pixels are beyond what the
#: grid Voronoi resolves: the straight-edge test is waived for them.
GRID_EDGE = 3.0

#: With a size target, triangles whose metric edges are all below this fraction
#: of it are not refined for quality (see ``_Mesher._small``).
SMALL = 0.5

#: Input corners below this metric angle (degrees) get graded boundary seeds.
GRADED_CORNER = 60.0

#: Metric distortion over a triangle above which it is not refined for quality
#: (see ``_Mesher._distorted``).
DISTORTION = 4.0

#: Optimisation iterations after the refinement when a size target is given.
SMOOTH = 8

#: Optimiser: a smoothing move may lower a star's smallest Q if it stays above
#: ``Q_FLOOR`` (and the mean rises); stars with a Q below ``Q_BELOW`` get the
#: max-min pattern search.
Q_FLOOR = 0.5
Q_BELOW = 0.9

#: Default wall-clock budget of the refinement, seconds (``mesh(time_limit=...)``).
TIME_LIMIT = 600.0


class MeshError(ValueError):
    """A triangulation fails the validity checks of DESIGN §8."""


# ============================================================================ Mesh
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
    stats : dict
        Counters of the run: insertions, rejections, splits, repaired triangles,
        stop reason, seconds.
    curved_edges : dict or None
        ``{(a, b): polyline (k, 2)}`` geodesic realisations of the edges
        (physical coordinates), when requested.
    """

    points: np.ndarray
    triangles: np.ndarray
    boundary_loops: list = field(default_factory=list)
    spacing: float = 1.0
    shape: tuple | None = None
    stats: dict = field(default_factory=dict)
    curved_edges: dict | None = None

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    @property
    def n_triangles(self) -> int:
        return int(self.triangles.shape[0])

    @property
    def boundary_edges(self) -> np.ndarray:
        """Directed boundary edges, shape (B, 2): consecutive boundary points of each loop."""
        if not self.boundary_loops:
            return np.empty((0, 2), dtype=np.int64)
        return np.concatenate(
            [np.stack([lp, np.roll(lp, -1)], axis=1) for lp in self.boundary_loops]
        ).astype(np.int64)

    @property
    def on_boundary(self) -> np.ndarray:
        """Whether each point lies on the domain boundary, shape (N,) bool."""
        out = np.zeros(self.n_points, dtype=bool)
        for lp in self.boundary_loops:
            out[lp] = True
        return out

    def edges(self) -> np.ndarray:
        """Undirected edges ``a < b``, shape (E, 2), sorted."""
        t = self.triangles
        e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        return np.unique(np.sort(e, axis=1), axis=0)

    def area(self) -> float:
        """Total triangle area, physical units squared."""
        return float(np.sum(_tri_area2(self.points, self.triangles)) / 2.0)

    def check(self) -> None:
        """Verify that the mesh is a valid triangulation of its boundary polygon (DESIGN §8).

        Raises
        ------
        MeshError
            Naming the first failed condition.
        """
        check_triangulation(self.points, self.triangles, self.boundary_loops)

    def image_xy(self) -> np.ndarray:
        """Points as ``(x, y) = (j, n0 - 1 - i) · spacing`` (image the same way up)."""
        h = self.spacing
        n0 = self.shape[0] if self.shape is not None else 1
        return np.stack([self.points[:, 1], (n0 - 1) * h - self.points[:, 0]], axis=1)

    def write(self, path, *, curved: bool = False) -> Path:
        """Write the mesh with meshio (format from the extension: .vtk .vtu .msh .obj ...).

        Coordinates are ``(x, y, 0)`` with ``(x, y) = (j, n0 - 1 - i) · spacing``, so a mesh
        of a mask image shows the same way up as the image in a mesh viewer; this
        map keeps the triangles counter-clockwise.

        Parameters
        ----------
        path : str or Path
        curved : bool
            Also write the geodesic edge polylines (:attr:`curved_edges`, which
            ``mesh(..., curved_edges=True)`` fills) as ``line`` cells.
        """
        import meshio

        from ..io import atomic_write, mesh_file_format

        path = Path(path)
        xy = self.image_xy()
        pts = np.column_stack([xy, np.zeros(len(xy))])
        cells = [("triangle", self.triangles.astype(np.int64))]
        if curved:
            if not self.curved_edges:
                raise ValueError("curved=True needs a mesh built with curved_edges=True")
            extra, lines = [], []
            base = len(pts)
            for poly in self.curved_edges.values():
                poly = np.asarray(poly)
                if len(poly) < 2:
                    continue
                q = np.stack([poly[:, 1], (self.shape[0] - 1) * self.spacing - poly[:, 0]], axis=1)
                idx = base + np.arange(len(q))
                extra.append(q)
                lines.append(np.stack([idx[:-1], idx[1:]], axis=1))
                base += len(q)
            if extra:
                e = np.concatenate(extra)
                pts = np.vstack([pts, np.column_stack([e, np.zeros(len(e))])])
                cells.append(("line", np.concatenate(lines).astype(np.int64)))
        m = meshio.Mesh(pts, cells)
        fmt = None
        if path.suffix.lower() == ".msh":
            fmt = "gmsh22"
        try:
            with atomic_write(path) as tmp:
                meshio.write(tmp, m, file_format=fmt or mesh_file_format(path))
        except (KeyError, meshio.WriteError) as exc:
            raise ValueError(f"cannot write mesh to {str(path)!r}: {exc}") from None
        return path


# ============================================================================ validity
def _tri_area2(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    a, b, c = points[tris[:, 0]], points[tris[:, 1]], points[tris[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def check_triangulation(points, triangles, loops) -> None:
    """Raise :class:`MeshError` unless ``triangles`` triangulate the polygon of ``loops``.

    Conditions (DESIGN §8): every triangle counter-clockwise with positive area;
    every directed edge used once; every interior edge used in both directions;
    the edges used once are exactly the consecutive pairs of the loops, in the
    loops' direction; every point used; total area equal to the polygon's;
    Euler characteristic ``2 - (number of loops)`` per connected component.

    Parameters
    ----------
    points : ndarray, shape (N, 2)
    triangles : ndarray int, shape (M, 3)
    loops : list of int arrays
        Boundary loops (point indices), domain on the left.
    """
    pts = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles)
    n = len(pts)
    if t.ndim != 2 or t.shape[1] != 3 or len(t) == 0:
        raise MeshError(f"triangles must have shape (M, 3) with M >= 1, got {t.shape}")
    if t.min() < 0 or t.max() >= n:
        raise MeshError("triangles reference points out of range")
    scale = max(float(np.ptp(pts, axis=0).max()), 1e-300)
    a2 = _tri_area2(pts, t)
    bad = np.flatnonzero(a2 <= 1e-14 * scale * scale)
    if bad.size:
        k = int(bad[0])
        raise MeshError(f"triangle {k} {tuple(t[k])} is not counter-clockwise (area {a2[k] / 2:g})")
    d = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]).astype(np.int64)
    key = d[:, 0] * n + d[:, 1]
    uk, cnt = np.unique(key, return_counts=True)
    if (cnt > 1).any():
        k = int(uk[cnt > 1][0])
        raise MeshError(f"directed edge {(k // n, k % n)} is used by two triangles (overlap)")
    rkey = d[:, 1] * n + d[:, 0]
    single = key[~np.isin(rkey, key)]
    bnd = [np.stack([np.asarray(lp), np.roll(np.asarray(lp), -1)], axis=1) for lp in loops]
    bnd = np.concatenate(bnd).astype(np.int64) if bnd else np.empty((0, 2), np.int64)
    bkey = bnd[:, 0] * n + bnd[:, 1]
    extra = np.setdiff1d(single, bkey)
    if extra.size:
        k = int(extra[0])
        raise MeshError(f"edge {(k // n, k % n)} bounds one triangle but is not a boundary edge")
    missing = np.setdiff1d(bkey, single)
    if missing.size:
        k = int(missing[0])
        raise MeshError(f"boundary edge {(k // n, k % n)} is not an edge of the mesh")
    used = np.zeros(n, dtype=bool)
    used[t.ravel()] = True
    if not used.all():
        k = int(np.flatnonzero(~used)[0])
        raise MeshError(f"point {k} is not a vertex of any triangle")
    poly_area = sum(signed_area(pts[np.asarray(lp)]) for lp in loops)
    area = a2.sum() / 2.0
    if abs(area - poly_area) > 1e-9 * max(abs(poly_area), 1e-300):
        raise MeshError(
            f"mesh area {area:.12g} differs from the boundary polygon's {poly_area:.12g}"
        )
    # Euler characteristic per component: V - E + F = 2 - (loops of the component).
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    und = np.unique(np.sort(d, axis=1), axis=0)
    g = coo_matrix((np.ones(len(und)), (und[:, 0], und[:, 1])), shape=(n, n))
    ncomp, comp = connected_components(g, directed=False)
    v_c = np.bincount(comp, minlength=ncomp)
    e_c = np.bincount(comp[und[:, 0]], minlength=ncomp)
    f_c = np.bincount(comp[t[:, 0]], minlength=ncomp)
    l_c = np.bincount([comp[int(np.asarray(lp)[0])] for lp in loops], minlength=ncomp)
    chi = v_c - e_c + f_c
    bad = np.flatnonzero(chi != 2 - l_c)
    if bad.size:
        c = int(bad[0])
        raise MeshError(
            f"component {c} has Euler characteristic {chi[c]}, expected {2 - l_c[c]} "
            f"for {l_c[c]} boundary loop(s)"
        )


# ============================================================================ metric helpers
def _metric_sampler(metric, spacing: float):
    """Return ``f(points (n, 2) physical) -> (h00, h01, h11)`` arrays of shape (n,)."""
    if isinstance(metric, Metric):
        n0, n1 = metric.shape

        def f(p):
            i = np.clip(np.rint(p[:, 0] / spacing), 0, n0 - 1).astype(np.int64)
            j = np.clip(np.rint(p[:, 1] / spacing), 0, n1 - 1).astype(np.int64)
            return metric.h00[i, j], metric.h01[i, j], metric.h11[i, j]

        return f
    if callable(metric):

        def g(p):
            H = np.asarray(metric(p), dtype=np.float64)
            if H.shape != (len(p), 2, 2):
                raise ValueError(f"metric(points) must return shape (n, 2, 2), got {H.shape}")
            return H[:, 0, 0], 0.5 * (H[:, 0, 1] + H[:, 1, 0]), H[:, 1, 1]

        return g
    try:
        H = np.asarray(metric, dtype=np.float64)
    except (TypeError, ValueError):
        H = None
    if H is None or H.shape != (2, 2):
        raise TypeError("metric must be a Metric, a callable points -> (n, 2, 2), or a 2x2 array")

    def c(p):
        n = len(p)
        return np.full(n, H[0, 0]), np.full(n, 0.5 * (H[0, 1] + H[1, 0])), np.full(n, H[1, 1])

    return c


def _tri_measures(P: np.ndarray, T: np.ndarray, sampler):
    """Metric edge lengths (M, 3), angles (M, 3) in degrees and Q (M,) per triangle."""
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    h00, h01, h11 = sampler((a + b + c) / 3.0)

    def ip(u, v):
        return (
            h00 * u[:, 0] * v[:, 0]
            + h01 * (u[:, 0] * v[:, 1] + u[:, 1] * v[:, 0])
            + (h11 * u[:, 1] * v[:, 1])
        )

    e = [b - a, c - b, a - c]
    sq = np.stack([ip(x, x) for x in e], axis=1)
    lens = np.sqrt(np.maximum(sq, 0))
    ang = []
    for u, v in ((b - a, c - a), (c - b, a - b), (a - c, b - c)):
        cosv = ip(u, v) / np.maximum(np.sqrt(ip(u, u) * ip(v, v)), 1e-300)
        ang.append(np.degrees(np.arccos(np.clip(cosv, -1, 1))))
    ang = np.stack(ang, axis=1)
    area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    det = np.maximum(h00 * h11 - h01 * h01, 0)
    q = 4 * math.sqrt(3) * np.sqrt(det) * area / np.maximum(sq.sum(axis=1), 1e-300)
    return lens, ang, q


def straight_rho(P: np.ndarray, T: np.ndarray, sampler) -> np.ndarray:
    """Straight-edge circumradius-to-shortest-edge ratio of triangles in the centroid metric.

    With ``M`` the metric at the centroid (as in :func:`mesh_quality`), the
    triangle's circumradius ``R = l0 l1 l2 / (4 sqrt(det M) area)`` and its
    shortest metric edge ``l_min`` give ``R / l_min = 1 / (2 sin θ_min)``,
    ``θ_min`` its smallest metric angle; so ``straight_rho <= ρ*`` is the angle
    bound ``θ_min >= arcsin(1 / (2ρ*))``.

    Parameters
    ----------
    P : ndarray, shape (N, 2)
        Points (any consistent unit: the ratio is scale-free).
    T : ndarray int, shape (M, 3)
    sampler : callable
        ``points (n, 2) -> (h00, h01, h11)``, as from ``_metric_sampler``.

    Returns
    -------
    ndarray float64, shape (M,)
        ``inf`` for degenerate triangles.
    """
    if len(T) == 0:
        return np.zeros(0)
    lens, _, _ = _tri_measures(P, T, sampler)
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    h00, h01, h11 = sampler((a + b + c) / 3.0)
    area_m = np.sqrt(np.maximum(h00 * h11 - h01 * h01, 0)) * area
    lmin = lens.min(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = lens.prod(axis=1) / (4.0 * area_m) / lmin
    return np.where(np.isfinite(r) & (area_m > 0) & (lmin > 0), r, np.inf)


def _metric_circumcenter(tri: np.ndarray, h00: float, h01: float, h11: float) -> np.ndarray:
    """Circumcentre of the triangle ``tri`` (3, 2) in the constant metric ``(h00, h01, h11)``."""
    a = tri[0]
    u, v = tri[1] - a, tri[2] - a
    M = np.array([[h00, h01], [h01, h11]])
    # x = a + w with (w - u)ᵀ M (w - u) = wᵀ M w = (w - v)ᵀ M (w - v): 2 uᵀ M w = uᵀ M u, same for v
    A = 2.0 * np.array([u @ M, v @ M])
    rhs = np.array([u @ M @ u, v @ M @ v])
    try:
        return a + np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        return tri.mean(axis=0)


def mesh_quality(mesh, metric) -> dict:
    """Quality of a mesh measured in a metric (DESIGN §8).

    For each triangle, ``M`` is the metric at its centroid; edge lengths are
    ``sqrt(eᵀ M e)`` (each triangle's three edges, so an interior edge counts
    twice), angles ``arccos(uᵀ M v / (|u|_M |v|_M))``, and
    ``Q = 4√3 sqrt(det M) area / Σ l²`` (1 for a metric-equilateral triangle).

    Parameters
    ----------
    mesh : Mesh, or (points (N, 2), triangles (M, 3)) in physical coordinates
    metric : Metric (sampled at the nearest pixel, using ``mesh.spacing``),
        callable ``points (n, 2) -> (n, 2, 2)``, or a constant 2x2 array.

    Raises
    ------
    TypeError, ValueError
        A metric of another grid shape than the mesh's, mesh points off the
        metric's grid, malformed points or triangles.

    Returns
    -------
    dict
        ``n_points, n_triangles, edge_in_range`` (share of lengths in
        ``[1/√2, √2]``), ``edge_mean, edge_std, angle_min, angle_p5,
        angle_mean`` (degrees, of the per-triangle minimum angle), ``q_min,
        q_mean``.
    """
    if isinstance(mesh, Mesh):
        P, T, h = mesh.points, mesh.triangles, mesh.spacing
        grid = None if mesh.shape is None else tuple(mesh.shape)
        if isinstance(metric, Metric) and grid is not None and metric.shape != grid:
            raise ValueError(f"metric has shape {metric.shape}, the mesh's grid {grid}")
    elif isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        P, T, h = *mesh, 1.0
    else:
        raise TypeError(f"mesh must be a Mesh or (points, triangles), got {type(mesh).__name__}")
    P, T = triangle_arrays(P, T)
    if isinstance(metric, Metric):
        # Sampling clips to the grid: points beyond it would silently take the border's metric.
        n = np.array(metric.shape) - 0.5
        if ((P / h < -0.5) | (P / h > n)).any():
            raise ValueError(f"mesh points lie outside the metric's grid {metric.shape}")
    lens, ang, q = _tri_measures(P, T, _metric_sampler(metric, h))
    l = lens.ravel()
    amin = ang.min(axis=1)
    return {
        "n_points": int(len(P)),
        "n_triangles": int(len(T)),
        "edge_in_range": float(np.mean((l >= 1 / math.sqrt(2)) & (l <= math.sqrt(2)))),
        "edge_mean": float(l.mean()),
        "edge_std": float(l.std()),
        "angle_min": float(amin.min()),
        "angle_p5": float(np.percentile(amin, 5)),
        "angle_mean": float(amin.mean()),
        "q_min": float(q.min()),
        "q_mean": float(q.mean()),
    }


# ============================================================================ mesher
def _fit_chords(
    s: np.ndarray, pts: np.ndarray, length: float, seeds: np.ndarray, tol: float
) -> np.ndarray:
    """Add boundary seeds until every chord lies within ``tol`` pixels of its sub-curve.

    ``s`` (m,) and ``pts`` (m, 2) sample one closed curve of arc length
    ``length`` (pixels); ``seeds`` are the arc lengths of its seeds. Each
    sub-curve whose farthest sample is more than ``tol`` from its chord gets
    that sample as a seed (Douglas-Peucker), until none is left. Returns the
    sorted arc lengths.
    """
    seeds = np.unique(np.asarray(seeds, dtype=np.float64) % length)
    for _ in range(64):
        k = len(seeds)
        sub = (np.searchsorted(seeds, s, side="right") - 1) % k  # sub-curve of each sample
        ends = np.stack([np.interp(seeds, s, pts[:, d], period=length) for d in (0, 1)], 1)
        p0, u = ends[sub], ends[(sub + 1) % k] - ends[sub]
        w = pts - p0
        t = np.clip((w * u).sum(1) / np.maximum((u * u).sum(1), 1e-300), 0.0, 1.0)
        dev = np.hypot(*(w - t[:, None] * u).T)
        order = np.lexsort((dev, sub))  # by sub-curve, then deviation: the last is the worst
        last = order[np.flatnonzero(np.append(np.diff(sub[order]) != 0, True))]
        add = last[dev[last] > tol]
        if add.size == 0:
            break
        seeds = np.unique(np.concatenate([seeds, s[add]]))
    return seeds


def _piece_params(length: float, size: float, ga: float | None, gb: float | None) -> np.ndarray:
    """Metric offsets of the boundary seeds on one straight piece, its start corner first.

    ``length`` is the piece's metric length and ``size`` the target spacing. At
    an end whose corner is sharp (``g = 2 sin(α/2)``, the length of a rung
    across the wedge per unit distance from the corner) the seeds are graded
    geometrically by ``1 + g`` up to distance ``size / g``, where rungs reach
    the target: the wedge is then filled by well-shaped triangles between
    rungs, not by slivers between far seeds on its two sides. In between the
    spacing is uniform, about ``size``.
    """

    def rungs(g):
        if g is None:
            return np.zeros(0)
        top = min(size / g, 0.5 * length)
        j = int(math.floor(math.log(max(top / (0.5 * size), 1.0)) / math.log1p(g)))
        return top / (1.0 + g) ** np.arange(min(j, 12), -1, -1)  # ascending, last = top

    ra, rb = rungs(ga), rungs(gb)
    lo = ra[-1] if ra.size else 0.0
    hi = length - rb[-1] if rb.size else length
    k = max(1, int(round((hi - lo) / size)))
    mid = lo + (hi - lo) * np.arange(1, k) / k
    t = np.concatenate([[0.0], ra, [lo], mid, [hi], length - rb[-2::-1]])
    t = np.sort(t[t < length])  # the end corner belongs to the next piece
    tol = 1e-9 * max(length, 1.0)
    return t[np.concatenate([[True], np.diff(t) > tol])]


class _Curve:
    """Boundary seeds on one curve, sorted by arc length, and the curve's samples."""

    def __init__(self, curve, index: int, first_sample: int, step: float):
        self.curve = curve
        self.index = index
        n = max(int(math.ceil(curve.length / step)), 8)
        self.s = np.linspace(0.0, curve.length, n, endpoint=False)
        self.pts = curve.at(self.s)
        self.first = first_sample
        self.params: list[float] = []  # arc lengths of boundary seeds, sorted
        self.seeds: list[int] = []  # matching seed indices


class _Mesher:
    def __init__(
        self,
        domain: Domain,
        metric: Metric,
        rho,
        radius,
        max_points,
        progress,
        time_limit=None,
        size=None,
        smooth=0,
        boundary_tol=None,
    ):
        self.t0 = time.perf_counter()
        self.time_limit = time_limit
        self.dom = domain
        self.metric = metric
        self.h = domain.spacing
        self.rho = rho
        self.radius = radius
        self.size = size
        # With a size target and smoothing, the optimiser replaces the output checks.
        self.output_checks = not (smooth and size is not None)
        self.boundary_tol = boundary_tol
        self.max_points = max_points
        self.progress = progress
        self.stats = {
            "inserted_vertices": 0,
            "boundary_splits": 0,
            "isolated_fixes": 0,
            "overlap_fixes": 0,
            "rejected_encroaching": 0,
            "rejected_degenerate": 0,
            "output_checks": 0,
            "output_insertions": 0,
            "stop": "converged",
        }
        self.sampler = _metric_sampler(metric, 1.0)  # pixel coordinates
        self.corner_angles: dict[int, float] = {}  # corner seed -> metric interior angle, deg
        # Straight-edge checks start once Table 2's geodesic loop has converged; the
        # sharp corners' zones (radius in pixels) are frozen then.
        self.straight = False
        self.corner_zones: dict[int, float] = {}
        self.corner_edges: dict[int, float] = {}  # corner seed -> shorter input edge, px
        self.points: list[np.ndarray] = []  # exact mesh positions, pixel units
        self.is_bnd: list[bool] = []
        self.curves = []
        first = 0
        for k, c in enumerate(domain.curves):
            cv = _Curve(c, k, first, step=0.5)
            first += len(cv.s)
            self.curves.append(cv)
        self.samp_pts = np.concatenate([c.pts for c in self.curves])
        self.samp_curve = np.concatenate(
            [np.full(len(c.s), k, dtype=np.int64) for k, c in enumerate(self.curves)]
        )
        self.samp_pix = self._pixel_of(self.samp_pts)
        self.samp_a = np.zeros(len(self.samp_pts), dtype=np.int64)
        self.samp_b = np.zeros(len(self.samp_pts), dtype=np.int64)
        self.samp_mask = np.zeros(domain.mask.size, dtype=bool)
        self.samp_mask[self.samp_pix] = True
        self._pts = np.zeros((max_points + 16, 2))  # self.points as an array
        self._buckets: dict = {}  # pixel (floor i, floor j) -> point indices
        self.rejected: set = set()
        self.batch = BATCH
        self.bar = None

    # ------------------------------------------------------------- geometry
    def _fm_points(self, pts: np.ndarray) -> np.ndarray:
        """Marchable stand-ins (k, 2) for ``pts``: the same point if its nearest pixel is inside.

        Boundary points of a mask lie halfway between an inside and an outside
        pixel; the fast marching takes the nearest pixel as the seed's home, so
        such a seed is nudged (by at most half a pixel) toward the nearest
        inside pixel centre among the 4 x 4 around it. The mesh keeps the exact
        point.
        """
        mask = self.dom.mask
        n0, n1 = mask.shape
        p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        q = np.stack([np.clip(p[:, 0], 0.0, n0 - 1.0), np.clip(p[:, 1], 0.0, n1 - 1.0)], axis=1)
        r = np.rint(q).astype(np.int64)
        ok = mask[r[:, 0], r[:, 1]] & (q == p).all(axis=1)
        out = q.copy()
        bad = np.flatnonzero(~ok)
        if bad.size:
            base = np.floor(q[bad]).astype(np.int64)
            best = np.full(bad.size, np.inf)
            pick = np.zeros((bad.size, 2), dtype=np.int64)
            for di in (-1, 0, 1, 2):
                for dj in (-1, 0, 1, 2):
                    c = base + (di, dj)
                    valid = (c[:, 0] >= 0) & (c[:, 0] < n0) & (c[:, 1] >= 0) & (c[:, 1] < n1)
                    cc = np.where(valid[:, None], c, 0)
                    valid &= mask[cc[:, 0], cc[:, 1]]
                    dd = np.where(valid, np.hypot(*(c - p[bad]).T), np.inf)
                    better = dd < best
                    best[better] = dd[better]
                    pick[better] = c[better]
            if not np.isfinite(best).all():
                k = int(bad[np.flatnonzero(~np.isfinite(best))[0]])
                raise ValueError(
                    f"boundary point {tuple(p[k])} has no domain pixel within 2 pixels"
                )
            f = pick + np.clip(q[bad] - pick, -0.45, 0.45)
            out[bad] = np.stack([np.clip(f[:, 0], 0, n0 - 1), np.clip(f[:, 1], 0, n1 - 1)], axis=1)
        return out

    def _pixel_of(self, pts: np.ndarray) -> np.ndarray:
        """Flat index of the pixel :meth:`_fm_points` seeds for each point."""
        r = np.rint(self._fm_points(pts)).astype(np.int64)
        return r[:, 0] * self.dom.mask.shape[1] + r[:, 1]

    # ------------------------------------------------------------- seeds
    def _new_seed(self, p, boundary: bool, curve=None, s=None, trial=False) -> int:
        idx = len(self.points)
        self.prop.add_seed(self._fm_points(p)[0], keep_undo=trial)
        self.points.append(np.asarray(p, float))
        if idx >= len(self._pts):
            self._pts = np.vstack([self._pts, np.zeros_like(self._pts)])
        self._pts[idx] = p
        self._bucket_add(idx, p)
        self.is_bnd.append(boundary)
        if boundary:
            cv = self.curves[curve]
            pos = int(np.searchsorted(cv.params, s))
            cv.params.insert(pos, float(s))
            cv.seeds.insert(pos, idx)
            self._refresh_curve(curve)
        if self.bar is not None:
            self.bar.update(1)
        return idx

    def _refresh_curve(self, k: int) -> None:
        """Endpoint seeds (a, b) of the sub-curve holding each sample of curve ``k``."""
        cv = self.curves[k]
        sl = slice(cv.first, cv.first + len(cv.s))
        if not cv.seeds:
            self.samp_a[sl] = -1
            self.samp_b[sl] = -1
            return
        par = np.asarray(cv.params)
        pos = np.searchsorted(par, cv.s, side="right") - 1  # -1 wraps to the last seed
        seeds = np.asarray(cv.seeds)
        self.samp_a[sl] = seeds[pos % len(seeds)]
        self.samp_b[sl] = seeds[(pos + 1) % len(seeds)]

    def _init_seeds(self) -> None:
        pts, info = [], []
        unit = None
        if self.size is not None:
            unit = [self._unit_params(cv) for cv in self.curves]
            if sum(len(u) for u in unit) > self.max_points // 2:
                unit = None  # leave room for the interior: start sparse, stop at max_points
        for k, cv in enumerate(self.curves):
            c = cv.curve
            if unit is not None:
                svals = unit[k]
            elif len(c.corners):
                svals = c.vertex_params[c.corners]
            else:
                # At least one seed per curve (Table 2); three make the first
                # boundary polygon non-degenerate.
                svals = np.array([0.0, c.length / 3, 2 * c.length / 3])
            if self.boundary_tol is not None:
                svals = _fit_chords(cv.s, cv.pts, c.length, svals, self.boundary_tol)
            for s in svals:
                pts.append(c.at(float(s)))
                info.append((k, float(s)))
        fm_pts = self._fm_points(np.array(pts))
        self.prop = fast_marching(self.metric, fm_pts, domain=self.dom.mask, spacing=self.h)
        if len(pts) > len(self._pts):
            self._pts = np.zeros((len(pts) + 16, 2))
        for idx, (k, s) in enumerate(info):
            c = self.curves[k].curve
            if len(c.corners) and np.abs(c.vertex_params[c.corners] - s).min() < 1e-9:
                self.corner_angles[idx] = self._corner_angle(c, float(s))
                k = int(np.argmin(np.abs(c.vertex_params - float(s))))
                cp = c.points
                self.corner_edges[idx] = float(
                    min(
                        np.hypot(*(cp[k] - cp[k - 1])),
                        np.hypot(*(cp[(k + 1) % len(cp)] - cp[k])),
                    )
                )
        for idx, (p, (k, s)) in enumerate(zip(pts, info, strict=True)):
            self.points.append(p)
            self._pts[idx] = p
            self._bucket_add(idx, p)
            self.is_bnd.append(True)
            cv = self.curves[k]
            pos = int(np.searchsorted(cv.params, s))
            cv.params.insert(pos, s)
            cv.seeds.insert(pos, idx)
        for k in range(len(self.curves)):
            self._refresh_curve(k)

    def _unit_params(self, cv: _Curve) -> np.ndarray:
        """Arc lengths of boundary seeds ``size`` apart in the metric, corners included.

        Each piece between consecutive corners (the whole curve if it has none)
        is cut into ``max(1, round(L / size))`` parts of equal metric length
        ``L / k`` (at least three parts on a curve without corners), so that
        boundary edges start at the target length instead of being reached by
        encroachment splits from a few seeds.
        """
        c = cv.curve
        s = np.append(cv.s, c.length)
        pts = np.vstack([cv.pts, cv.pts[:1]])
        mid = 0.5 * (pts[1:] + pts[:-1])
        e = pts[1:] - pts[:-1]
        h00, h01, h11 = self.sampler(mid)
        dl = np.sqrt(
            np.maximum(h00 * e[:, 0] ** 2 + 2 * h01 * e[:, 0] * e[:, 1] + h11 * e[:, 1] ** 2, 0)
        )
        cum = np.concatenate([[0.0], np.cumsum(dl * self.h)])  # metric length at s
        # twice around, so that the piece from the last corner to the first is one piece
        s2 = np.concatenate([s, s[1:] + c.length])
        cum2 = np.concatenate([cum, cum[1:] + cum[-1]])
        if len(c.corners):
            cuts = np.sort(c.vertex_params[c.corners])
            cuts = np.append(cuts, cuts[0] + c.length)
        else:
            cuts = np.array([0.0, c.length])
        out = []
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            la, lb = np.interp([a, b], s2, cum2)
            if len(c.corners):
                ga = self._corner_grading(c, a)
                gb = self._corner_grading(c, b % c.length)
                t = _piece_params(lb - la, self.size, ga, gb)
            else:
                k = max(3, int(round((lb - la) / self.size)))
                t = (lb - la) * np.arange(k) / k
            out.append(np.interp(la + t, cum2, s2))
        return np.unique(np.concatenate(out) % c.length)

    def _corner_grading(self, curve, s: float) -> float | None:
        """Rung ratio ``2 sin(α/2)`` of a corner of metric angle ``α`` under 60°, else None."""
        ang = self._corner_angle(curve, s)
        if ang >= GRADED_CORNER:
            return None
        return 2.0 * math.sin(math.radians(ang) / 2.0)

    def _corner_angle(self, curve, s: float) -> float:
        """Interior angle (degrees) of the domain at the curve vertex of arc length ``s``.

        Measured in the metric at the vertex; reflex corners give more than 180°.
        """
        k = int(np.argmin(np.abs(curve.vertex_params - s)))
        pts = curve.points
        p, q, r = pts[k - 1], pts[k], pts[(k + 1) % len(pts)]
        u, v = r - q, p - q
        h00, h01, h11 = (float(x[0]) for x in self.sampler(q[None]))

        def ip(x, y):
            return h00 * x[0] * y[0] + h01 * (x[0] * y[1] + x[1] * y[0]) + h11 * x[1] * y[1]

        cosv = ip(u, v) / max(math.sqrt(ip(u, u) * ip(v, v)), 1e-300)
        ang = math.degrees(math.acos(max(-1.0, min(1.0, cosv))))
        turn = (q - p)[0] * (r - q)[1] - (q - p)[1] * (r - q)[0]  # > 0: convex (left turn)
        return ang if turn > 0 else 360.0 - ang

    # ------------------------------------------------------------- boundary
    def _sub_curve_split(self, k_samples: np.ndarray, owner_sample: int):
        """Split parameter for the sub-curve holding sample ``owner_sample``.

        ``k_samples`` are the sample indices of that sub-curve lying in the
        encroaching cell; the one nearest the sub-curve's arc midpoint wins.
        Returns ``(curve, s)`` or None when the sub-curve is too short to split.
        """
        ci = int(self.samp_curve[owner_sample])
        cv = self.curves[ci]
        L = cv.curve.length
        a, b = int(self.samp_a[owner_sample]), int(self.samp_b[owner_sample])
        ia, ib = cv.seeds.index(a), cv.seeds.index(b)
        sa = cv.params[ia]
        sb = cv.params[ib] if ib != ia else sa + L
        if sb <= sa:
            sb += L
        length = sb - sa
        if length < 1.0:  # below a pixel the grid cannot tell the cells apart
            return None
        mid = sa + length / 2
        ss = cv.s[k_samples - cv.first]
        ss = np.where(ss < sa - 1e-9, ss + L, ss)
        ok = (ss > sa + 0.25 * min(length, 2.0)) & (ss < sb - 0.25 * min(length, 2.0))
        if ok.any():
            ss = ss[ok]
            s = float(ss[np.argmin(np.abs(ss - mid))])
        else:
            s = mid
        return ci, s % L

    def _encroached(self, labels_at_samples: np.ndarray, by: int | None = None):
        """Splits ``[(curve, s)]`` for encroached sub-curves (one per sub-curve)."""
        lab = labels_at_samples
        if by is None:
            enc = (lab != self.samp_a) & (lab != self.samp_b) & (lab >= 0)
        else:
            enc = lab == by
        if not enc.any():
            return []
        hits = np.flatnonzero(enc)
        splits, seen = [], set()
        for smp in hits:
            key = (int(self.samp_a[smp]), int(self.samp_b[smp]), int(self.samp_curve[smp]))
            if key in seen:
                continue
            seen.add(key)
            same = hits[
                (self.samp_a[hits] == key[0])
                & (self.samp_b[hits] == key[1])
                & (self.samp_curve[hits] == key[2])
                & (lab[hits] == lab[smp])
            ]
            sp = self._sub_curve_split(same, int(smp))
            if sp is not None:
                splits.append(sp)
        return splits

    def _enforce_boundary(self) -> int:
        """Split encroached sub-curves until none is left; returns the number of splits."""
        total = 0
        while True:
            lab = self.prop.labels.ravel()[self.samp_pix]
            splits = self._encroached(lab)
            done = 0
            for ci, s in splits:
                if self._full() or self._out_of_time():
                    self.stats["boundary_splits"] += done
                    return total + done
                cv = self.curves[ci]
                if any(abs(s - q) < 1e-6 for q in cv.params):
                    continue
                self._new_seed(cv.curve.at(s), True, ci, s)
                done += 1
            self.stats["boundary_splits"] += done
            total += done
            if done == 0:
                return total

    # ------------------------------------------------------------- insertions
    def _full(self) -> bool:
        return len(self.points) >= self.max_points

    def _out_of_time(self) -> bool:
        return self.time_limit is not None and time.perf_counter() - self.t0 > self.time_limit

    def _too_close(self, p: np.ndarray) -> bool:
        """Whether a point lies within 0.75 px of ``p`` (pixel buckets of the points)."""
        i0, j0 = int(math.floor(p[0])), int(math.floor(p[1]))
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                for k in self._buckets.get((i0 + di, j0 + dj), ()):
                    q = self._pts[k]
                    if math.hypot(q[0] - p[0], q[1] - p[1]) < 0.75:
                        return True
        return False

    def _bucket_add(self, idx: int, p) -> None:
        self._buckets.setdefault((int(math.floor(p[0])), int(math.floor(p[1]))), []).append(idx)

    def _bucket_pop(self, idx: int, p) -> None:
        self._buckets[(int(math.floor(p[0])), int(math.floor(p[1])))].remove(idx)

    def _try_interior(self, p: np.ndarray, key) -> bool:
        """Trial insertion of an interior point; split sub-curves instead if it encroaches.

        Returns True when something was inserted (the point or boundary splits).
        """
        if not self.dom.contains(p * self.h) or self._too_close(p):
            self.rejected.add(key)
            self.stats["rejected_degenerate"] += 1
            return False
        idx = len(self.points)
        self._new_seed(p, False, trial=True)
        # Only pixels the march changed can have joined the new cell.
        ch = self.prop.changed_pixels()
        ch = ch[self.samp_mask[ch]]
        if ch.size == 0 or not (self.prop.labels.ravel()[ch] == idx).any():
            return True
        lab = self.prop.labels.ravel()[self.samp_pix]
        splits = self._encroached(lab, by=idx)
        # The candidate's cell reaches the boundary: revert it, split instead.
        self.prop.undo()
        self._bucket_pop(idx, self.points.pop())
        self.is_bnd.pop()
        if self.bar is not None:
            self.bar.update(-1)  # the bar counts points kept, not trials
        self.stats["rejected_encroaching"] += 1
        done = 0
        for ci, s in splits:
            cv = self.curves[ci]
            if self._full() or any(abs(s - q) < 1e-6 for q in cv.params):
                continue
            self._new_seed(cv.curve.at(s), True, ci, s)
            done += 1
        self.stats["boundary_splits"] += done
        if done == 0:
            self.rejected.add(key)
            return False
        return True

    def _edge_length_lookup(self, vor, n_seeds):
        e = np.asarray(vor.edges, dtype=np.int64)
        key = e[:, 0] * n_seeds + e[:, 1]
        order = np.argsort(key)
        return key[order], np.asarray(vor.edge_lengths, dtype=np.float64)[order]

    def _rho(self, vor, T: np.ndarray, U: np.ndarray) -> np.ndarray:
        n = self.prop.n_seeds
        keys, lens = self._edge_length_lookup(vor, n)
        dmin = np.full(len(T), np.inf)
        for x, y in ((0, 1), (1, 2), (2, 0)):
            a, b = np.minimum(T[:, x], T[:, y]), np.maximum(T[:, x], T[:, y])
            k = a * n + b
            pos = np.clip(np.searchsorted(keys, k), 0, max(len(keys) - 1, 0))
            found = (len(keys) > 0) & (keys[pos] == k) if len(keys) else np.zeros(len(k), bool)
            d = np.where(found, lens[pos] if len(keys) else np.inf, np.inf)
            dmin = np.minimum(dmin, d)
        return U / np.maximum(dmin, 1e-300)

    def _refine_step(self, vor) -> bool:
        """Insert the worst Voronoi vertices (Table 2 step 4); False when all bounds hold.

        Vertices are taken by decreasing ``ρ`` (while some ``ρ > ρ*``), else by
        decreasing ``U`` (while some ``U > U*``). One diagram serves a batch of
        insertions: a vertex is skipped once an insertion of the batch has
        lowered the distance at its pixel (its triangle is gone), so each
        insertion is still the worst vertex of the diagram as it stands.
        """
        V = np.asarray(vor.vertices, dtype=np.float64)
        if len(V) == 0:
            return False
        U = np.asarray(vor.vertex_distances, dtype=np.float64)
        T = np.asarray(vor.triangles, dtype=np.int64)

        def pending(bad, score):
            # bad vertices by decreasing score, without those already rejected
            idx = np.flatnonzero(bad)
            idx = idx[np.argsort(-score[idx], kind="stable")]
            out = []
            for v in idx.tolist():
                key = (tuple(sorted(T[v].tolist())), round(V[v, 0], 1), round(V[v, 1], 1))
                if key not in self.rejected:
                    out.append((v, key))
            return out

        cand = []
        if self.rho is not None:
            # Table 2's geodesic ρ, and the straight-edge ratio of the same triangle
            # (what the output shows): where the metric varies over a triangle, a
            # geodesically round triangle can be a straight-edge sliver.
            rho = self._rho(vor, T, U)
            rs = straight_rho(self._pts, T, self.sampler)
            tiny = self._small(T) | self._distorted(T)
            use = np.isfinite(rs) & ~self._exempt(T, tiny) & self.straight
            rho = np.where(use, np.maximum(rho, rs), rho)
            if self.size is not None:
                tiny |= U < SMALL * self.radius
            rho = np.where(tiny, 0.0, rho)
            cand = pending(np.isfinite(rho) & (rho > self.rho), rho)
        if not cand and self.radius is not None:
            cand = pending(U > self.radius, U)
        if not cand:
            return False
        n0, n1 = self.prop.shape
        dist = self.prop.distance.reshape(-1)
        vi = np.array([v for v, _ in cand], dtype=np.int64)
        pix = np.clip(np.rint(V[vi, 0]), 0, n0 - 1).astype(np.int64) * n1 + np.clip(
            np.rint(V[vi, 1]), 0, n1 - 1
        ).astype(np.int64)
        d0 = dist[pix].copy()
        done = tried = 0
        for r, (v, key) in enumerate(cand):
            # An insertion of this batch reached the vertex: its triangle is gone.
            if dist[pix[r]] < d0[r]:
                continue
            if self._full() or self._out_of_time():
                break
            tried += 1
            ok = self._try_interior(V[v], key)
            if ok:
                self.stats["inserted_vertices"] += 1
                done += 1
                if done >= self.batch:
                    break
        # A rejected trial is progress too (its key joins ``rejected``, and the
        # diagram has finitely many vertices): go on until nothing is left to try.
        return tried > 0

    def _fix_isolated(self, vor) -> bool:
        iso = np.asarray(vor.isolated_seeds(), dtype=np.int64)
        if iso.size == 0:
            return False
        lab = self.prop.labels.ravel()
        dist = self.prop.distance.ravel()
        for k in iso:
            key = ("iso", int(k), len(self.points))
            cell = np.flatnonzero(lab == k)
            if cell.size == 0:
                continue
            p = cell[np.argmax(dist[cell])]
            if self.size is not None and dist[p] < SMALL * self.radius:
                continue  # a tiny cell: left to the repair, as in _fix_overlaps
            pt = np.array(np.unravel_index(p, self.prop.shape), dtype=float)
            if ("iso", int(k)) in self.rejected:
                continue
            if self._try_interior(pt, ("iso", int(k))):
                self.stats["isolated_fixes"] += 1
                return True
            del key
        return False

    def _fix_overlaps(self, vor) -> bool:
        pairs = np.asarray(vor.overlapping_triangles(), dtype=np.int64).reshape(-1, 2)
        if pairs.size == 0:
            return False
        V = np.asarray(vor.vertices, dtype=np.float64)
        U = np.asarray(vor.vertex_distances, dtype=np.float64)
        T = np.asarray(vor.triangles, dtype=np.int64)
        # Pairs of triangles already finer than asked are left to the repair
        # (_assemble): near a singular point of the metric (the centre of a
        # circular field) fixing them cascades to the grid's resolution.
        small = self._small(T)
        pairs = pairs[~(small[pairs[:, 0]] & small[pairs[:, 1]])]
        dist = self.prop.distance.reshape(-1)
        n0, n1 = self.prop.shape
        done = 0
        for a, b in pairs:
            for v in sorted((int(a), int(b)), key=lambda x: -U[x]):
                key = ("ov", tuple(sorted(T[v].tolist())))
                if key in self.rejected:
                    continue
                i = min(max(int(round(V[v, 0])), 0), n0 - 1)
                j = min(max(int(round(V[v, 1])), 0), n1 - 1)
                if dist[i * n1 + j] < U[v] - 1e-9 * max(U[v], 1.0):
                    break  # an insertion of this pass reached the pair
                if self._full() or self._out_of_time():
                    break
                if self._try_interior(V[v], key):
                    self.stats["overlap_fixes"] += 1
                    done += 1
                    break
        return done > 0

    # ------------------------------------------------------------- main loop
    def run(self):
        self._init_seeds()
        if self.progress:
            from tqdm import tqdm

            self.bar = tqdm(desc="anigeo mesh", unit="pt", initial=len(self.points))
        try:
            while True:
                if self._full():
                    self.stats["stop"] = "max_points"
                    break
                if self._out_of_time():
                    self.stats["stop"] = "time_limit"
                    break
                if self._enforce_boundary():
                    continue
                vor = voronoi_diagram(self.prop)
                if self._fix_isolated(vor):
                    continue
                if self._refine_step(vor):
                    continue
                if self._fix_overlaps(vor):
                    continue
                if self.rho is not None and not self.straight:
                    self._start_straight_checks()
                    continue
                # With a size target the optimiser (mesh(smooth=...)) takes the
                # output's slivers: the output checks rerun the repair each round
                # and added 10% points on the circular field for little gain.
                if self.output_checks and self._refine_output(vor):
                    continue
                # nothing left to do, unless a step stopped early on a budget
                if self._full():
                    self.stats["stop"] = "max_points"
                elif self._out_of_time():
                    self.stats["stop"] = "time_limit"
                break
        finally:
            if self.bar is not None:
                self.bar.close()
        vor = voronoi_diagram(self.prop)
        if self.rho is not None and self.output_checks:
            # What the output keeps above ρ*: exempt triangles (sharp input corners,
            # below the grid's resolution), and any other only if a budget stopped
            # the loop or no point could be placed in it ("stalled"). With
            # smoothing, mesh() counts the slivers of the optimised mesh instead.
            _, _, bad, ex = self.output_slivers(vor)
            self.stats["slivers"] = int(bad.sum())
            self.stats["slivers_exempt"] = int((bad & ex).sum())
            if self.stats["stop"] == "converged" and (bad & ~ex).any():
                self.stats["stop"] = "stalled"
        if self.stats["stop"] == "max_points":
            warnings.warn(
                f"mesh: stopped at max_points={self.max_points} before the bounds were met; "
                "the mesh is valid but coarser than asked",
                RuntimeWarning,
                stacklevel=3,
            )
        elif self.stats["stop"] == "time_limit":
            warnings.warn(
                f"mesh: stopped at time_limit={self.time_limit:g} s before the bounds were met "
                f"({len(self.points)} points); the mesh is valid but coarser than asked",
                RuntimeWarning,
                stacklevel=3,
            )
        elif self.stats["stop"] == "stalled":
            warnings.warn(
                f"mesh: {self.stats['slivers'] - self.stats['slivers_exempt']} triangle(s) "
                "above rho* could not be refined (no admissible point); the mesh is valid",
                RuntimeWarning,
                stacklevel=3,
            )
        return vor

    def _sharp_corners(self) -> list[int]:
        """Corner seeds whose metric interior angle is below ``θ_min = arcsin(1 / (2ρ*))``."""
        if self.rho is None:
            return []
        theta = math.degrees(math.asin(min(1.0, 1.0 / (2.0 * self.rho))))
        return [idx for idx, ang in self.corner_angles.items() if ang < theta]

    def _start_straight_checks(self) -> None:
        """Second phase: also hold every triangle's straight-edge ratio to ``ρ*``.

        Each sharp corner's zone is the disk reaching its nearest boundary seed
        as Table 2's loop left it, or ``CORNER_ZONE`` times its shorter input edge
        if that is larger: refining the wedge of a corner sharper than
        ``θ_min`` cannot meet the bound and would cascade toward the corner
        (Ruppert's small-input-angle problem), so triangles touching the zone are
        exempt from the straight-edge test (their geodesic ρ is still tested).
        """
        self.straight = True
        P = self._pts[: len(self.points)]
        bnd = np.flatnonzero(np.asarray(self.is_bnd))
        for idx in self._sharp_corners():
            others = bnd[bnd != idx]
            d = np.hypot(*(P[others] - P[idx]).T) if others.size else np.array([0.0])
            self.corner_zones[idx] = max(float(d.min()), CORNER_ZONE * self.corner_edges[idx])

    def _grid_limited(self, T: np.ndarray) -> np.ndarray:
        """Triangles with an edge shorter than ``GRID_EDGE`` pixels (below grid resolution)."""
        X = self._pts[T]
        e = np.hypot(*(X - X[:, [1, 2, 0]]).transpose(2, 0, 1))
        return e.min(axis=1) < GRID_EDGE

    def _small(self, T: np.ndarray) -> np.ndarray:
        """Triangles whose edges are all shorter than ``SMALL · size`` in the metric.

        With a size target, such a triangle is already far finer than asked, and
        a quality bound it still breaks comes from a metric that turns or
        grades faster than the mesh scale (the centre of a circular field):
        refining it would cascade to the grid's resolution without curing it.
        """
        if self.size is None or len(T) == 0:
            return np.zeros(len(T), dtype=bool)
        lens, _, _ = _tri_measures(self._pts, T, self.sampler)
        return lens.max(axis=1) * self.h < SMALL * self.size

    def _distorted(self, T: np.ndarray) -> np.ndarray:
        """Triangles over which the metric changes by more than ``DISTORTION``.

        For two vertex metrics ``A`` and ``B`` the distortion is the largest
        eigenvalue of ``A⁻¹B`` or ``B⁻¹A`` (the squared ratio of the lengths they
        give one vector, at its worst). Above ``DISTORTION`` no straight-edge
        triangle is well shaped in both, so a quality bound cannot be met by
        refining: near a singular point of the metric (the centre of a circular
        field) the distortion does not fall with the triangle's size, and
        refinement would cascade to the grid's resolution. Only with a size
        target (then every triangle is at most about the target size, where a
        metric turning this fast cannot be followed); without one a coarse
        triangle of a smooth field is distorted only because it is large.
        """
        if self.size is None or len(T) == 0:
            return np.zeros(len(T), dtype=bool)
        h00, h01, h11 = self.sampler(self._pts[T].reshape(-1, 2))
        h00, h01, h11 = (x.reshape(-1, 3) for x in (h00, h01, h11))
        det = np.maximum(h00 * h11 - h01 * h01, 1e-300)
        worst = np.zeros(len(T))
        for x, y in ((0, 1), (1, 2), (2, 0)):
            # tr(A⁻¹B) and det(B)/det(A) give the two eigenvalues of A⁻¹B
            tr = (h11[:, x] * h00[:, y] - 2 * h01[:, x] * h01[:, y] + h00[:, x] * h11[:, y]) / det[
                :, x
            ]
            dr = det[:, y] / det[:, x]
            disc = np.sqrt(np.maximum(tr * tr / 4 - dr, 0))
            lmax, lmin = tr / 2 + disc, np.maximum(tr / 2 - disc, 1e-300)
            worst = np.maximum(worst, np.maximum(lmax, 1 / lmin))
        return worst > DISTORTION

    def _exempt(self, T: np.ndarray, unresolved: np.ndarray | None = None) -> np.ndarray:
        """Triangles at an input corner sharper than ``θ_min`` (they cannot meet ρ*).

        That is, incident to such a corner or with a vertex in its zone
        (:meth:`_start_straight_checks`); also triangles below the grid's
        resolution (:meth:`_grid_limited`), where the pixel grid cannot place
        a better point; and ``unresolved`` ones (:meth:`_small` or
        :meth:`_distorted`, computed here unless the caller has them).
        """
        if unresolved is None:
            unresolved = self._small(T) | self._distorted(T)
        out = self._grid_limited(T) | unresolved
        P = self._pts
        for idx in self._sharp_corners():
            out |= (T == idx).any(axis=1)
            r = self.corner_zones.get(idx)
            if r:
                d = np.hypot(P[T][..., 0] - P[idx, 0], P[T][..., 1] - P[idx, 1])
                out |= (d <= r).any(axis=1)
        return out

    def output_slivers(self, vor):
        """The triangles the output would have, and which of them break ρ*.

        Returns ``(points (N, 2) pixels, triangles (M, 3), bad (M,) bool, exempt (M,) bool)``:
        the triangles of :func:`_assemble` (raw complex or repair), ``bad`` where the
        straight-edge ratio exceeds ``ρ*``.
        """
        P = np.asarray(self._pts[: len(self.points)], dtype=np.float64)
        scratch: dict = {}
        P2, T, _ = _assemble(P, vor, self.loops(), self.sampler, scratch)
        if len(P2) != len(P):  # the repair dropped points: map back by position
            lookup = {tuple(q): k for k, q in enumerate(P.tolist())}
            T = np.array([[lookup[tuple(P2[v].tolist())] for v in t] for t in T], np.int64)
        if self.rho is None:
            z = np.zeros(len(T), dtype=bool)
            return P, T, z, z
        bad = straight_rho(P, T, self.sampler) > self.rho * (1 + 1e-9)
        return P, T, bad, self._exempt(T)

    def _refine_output(self, vor) -> bool:
        """Insert a point in each output sliver left once Table 2's loop is done.

        The geodesic loop tests the triangles of the raw complex; the output may
        instead come from the repair (:mod:`anigeo._mesh_cdt`), whose triangles
        are tested here with their straight-edge metric ratio. A sliver gets its
        metric circumcentre (else its centroid) by trial insertion, so boundary
        sub-curves it would encroach are split instead. Returns True when
        something was inserted.
        """
        if self.rho is None:
            return False
        self.stats["output_checks"] += 1
        P, T, bad, exempt = self.output_slivers(vor)
        todo = np.flatnonzero(bad & ~exempt)
        if todo.size == 0:
            return False
        rs = straight_rho(P, T[todo], self.sampler)
        todo = todo[np.argsort(-rs, kind="stable")]
        done = 0
        used = set()
        for t in todo.tolist():
            tri = T[t]
            if used.intersection(tri.tolist()):
                continue
            if self._full() or self._out_of_time():
                break
            X = P[tri]
            h00, h01, h11 = (float(x[0]) for x in self.sampler(X.mean(axis=0)[None]))
            for kind, q in (("cc", _metric_circumcenter(X, h00, h01, h11)), ("g", X.mean(0))):
                key = ("out", kind, tuple(sorted(tri.tolist())))
                if key in self.rejected:
                    continue
                if self._try_interior(np.asarray(q, float), key):
                    done += 1
                    used.update(tri.tolist())
                    break
            if done >= self.batch:
                break
        self.stats["output_insertions"] += done
        return done > 0

    def loops(self) -> list[np.ndarray]:
        return [np.asarray(cv.seeds, dtype=np.int64) for cv in self.curves]


# ============================================================================ assembly / repair
def _raw_triangles(P: np.ndarray, vor) -> np.ndarray:
    """Geodesic Delaunay triangles, deduplicated and oriented by the exact points."""
    T = np.asarray(vor.triangles, dtype=np.int64).reshape(-1, 3)
    if len(T) == 0:
        return T
    T = T[(T[:, 0] != T[:, 1]) & (T[:, 1] != T[:, 2]) & (T[:, 0] != T[:, 2])]
    _, first = np.unique(np.sort(T, axis=1), axis=0, return_index=True)
    T = T[np.sort(first)]
    a2 = _tri_area2(P, T)
    T = np.where((a2 < 0)[:, None], T[:, [0, 2, 1]], T)
    return T[np.abs(a2) > 1e-12]


def _in_loops(points: np.ndarray, P: np.ndarray, loops) -> np.ndarray:
    from matplotlib.path import Path as MplPath

    inside = np.zeros(len(points), dtype=bool)
    for lp in loops:
        inside ^= MplPath(P[lp], closed=False).contains_points(points)
    return inside


def _assemble(P: np.ndarray, vor, loops, sampler, stats):
    """Final triangles: the raw geodesic Delaunay complex if valid, else the metric CDT.

    Returns ``(points, triangles, loops)``; the repair drops interior seeds that
    lie outside the polygon of boundary seeds (between a boundary chord and the
    curve), which no triangulation of that polygon can use.
    """
    T = _raw_triangles(P, vor)
    stats["raw_triangles"] = int(len(T))
    stats["repair"] = None
    stats["repaired_triangles"] = 0
    stats["dropped_points"] = 0
    try:
        check_triangulation(P, T, loops)
        stats["raw_valid"] = True
        return P, T, loops
    except MeshError as exc:
        stats["raw_valid"] = False
        stats["raw_error"] = str(exc)
    from ._cdt import metric_cdt

    n = len(P)
    on_b = np.zeros(n, dtype=bool)
    for lp in loops:
        on_b[np.asarray(lp)] = True
    keep = on_b | (_in_loops(P, P, loops) & (_chord_distance(P, loops) > 1e-9 * _span(P)))
    if not keep.all():
        new = np.cumsum(keep) - 1
        P = P[keep]
        loops = [new[np.asarray(lp)] for lp in loops]
        stats["dropped_points"] = int(n - keep.sum())
        T = T[keep[T].all(axis=1)]
        T = new[T] if len(T) else T
    h00, h01, h11 = sampler(P)
    H = np.stack([h00, h01, h11], axis=1)
    T2, info = metric_cdt(P, loops, H, lambda q: _in_loops(q, P, loops), MeshError)
    check_triangulation(P, T2, loops)
    raw = set(map(tuple, np.sort(T, axis=1).tolist())) if len(T) else set()
    kept = sum(tuple(t) in raw for t in np.sort(T2, axis=1).tolist())
    stats["repair"] = "metric_cdt"
    stats["repaired_triangles"] = int(len(T2) - kept)
    stats.update(info)
    return P, T2, loops


def _span(P: np.ndarray) -> float:
    return max(float(np.ptp(P, axis=0).max()), 1e-300)


def _chord_distance(P: np.ndarray, loops) -> np.ndarray:
    """Euclidean distance from each point to the nearest boundary chord, shape (N,)."""
    seg = np.concatenate([np.stack([lp, np.roll(lp, -1)], axis=1) for lp in loops])
    a, b = P[seg[:, 0]], P[seg[:, 1]]
    ab = b - a
    ll = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    out = np.full(len(P), np.inf)
    for lo in range(0, len(P), 512):
        p = P[lo : lo + 512][:, None, :]
        t = np.clip(np.einsum("pij,ij->pi", p - a[None], ab) / ll, 0, 1)
        d = p - (a[None] + t[..., None] * ab[None])
        dd = np.sqrt(np.einsum("pij,pij->pi", d, d))
        # a seed's distance to its own chords is 0: ignore chords it ends
        own = (np.arange(lo, lo + p.shape[0])[:, None] == seg[None, :, 0]) | (
            np.arange(lo, lo + p.shape[0])[:, None] == seg[None, :, 1]
        )
        dd[own] = np.inf
        out[lo : lo + p.shape[0]] = dd.min(axis=1)
    return out


# ============================================================================ public entry
def mesh(
    domain: Domain,
    metric: Metric,
    *,
    rho: float | None = None,
    max_radius: float | None = None,
    size=None,
    max_points: int = 20000,
    time_limit: float | None = TIME_LIMIT,
    progress: bool = False,
    curved_edges: bool = False,
    smooth: int | None = None,
    boundary_tol: float | None = 1.0,
) -> Mesh:
    """Anisotropic triangle mesh of a planar domain by geodesic Delaunay refinement.

    Parameters
    ----------
    domain : Domain
        From :meth:`Domain.from_mask` or :meth:`Domain.from_polygons`.
    metric : Metric
        Tensor field on the domain's grid (shape ``domain.shape``), in physical
        units: a segment ``e`` (physical ``(i, j)`` units) has length ``sqrt(eᵀ H e)``.
    rho : float, optional
        Quality bound ``ρ*`` on ``U(V) / min(d_ij, d_jk, d_ki)``; the smallest
        metric angle tends to ``arcsin(1 / (2ρ*))`` (√2 gives about 20.7°).
        Values below 1 may not terminate before ``max_points``.
    max_radius : float, optional
        Size bound ``U*`` (metric distance units): refine until every Voronoi
        vertex is within ``U*`` of its seeds (farthest-point strategy).
    size : float or "unit", optional
        Target metric edge length ``S`` (``"unit"``: S = 1, so edges have metric
        length about 1 for a metric with eigenvalues ``1/h²``). Sets ``U* = 0.78 S``
        (mean edges about ``S``; the paper's ``S/√3`` leaves them at about
        ``0.75 S``, see the module notes), starts the boundary with seeds ``S``
        apart and turns on the optimisation. Ignored when ``max_radius`` is given.
        An edge of length ``S`` must span at least a pixel somewhere (in the
        metric's strongest direction), else ValueError; where it spans less the
        edges stay at about a pixel, and a ``RuntimeWarning`` and
        ``stats["size_unresolved"]`` (share of the domain's pixels) say so.
    max_points : int
        Hard cap on the number of points; reaching it stops the refinement with
        a ``RuntimeWarning`` (the result is still a valid mesh).
    time_limit : float or None
        Wall-clock budget of the refinement in seconds (None: no limit). When
        it runs out the refinement stops with a ``RuntimeWarning`` and the
        current seeds are triangulated (``stats["stop"] == "time_limit"``).
    progress : bool
        Show a tqdm progress bar (points inserted).
    curved_edges : bool
        Also store the geodesic realisation of each mesh edge (``Mesh.curved_edges``).
        These exist for Table 2's own mesh only: ``smooth`` then defaults to 0,
        and asking for both is an error.
    smooth : int or None
        Optimisation iterations after the refinement (quality flips, metric
        smoothing, max-min search; interior points move, boundary points stay).
        None: ``SMOOTH`` (8) with a size target, 0 (Table 2's output as is) otherwise.
    boundary_tol : float or None
        Largest distance, in pixels, of a boundary chord from its curve: the
        initial boundary seeds are split until it holds. None: no such test
        (boundary seeds only from corners, ``size`` and encroachment).

    Returns
    -------
    Mesh
        Checked with :meth:`Mesh.check`; ``stats`` tells what the run did.
        Without ``rho``, ``max_radius`` and ``size``, ``rho = √2``.

    Raises
    ------
    TypeError, ValueError
        Bad domain, metric or parameters (the message names the argument).
    """
    t0 = time.perf_counter()
    if not isinstance(domain, Domain):
        raise TypeError(f"domain must be an anigeo.Domain, got {type(domain).__name__}")
    if not isinstance(metric, Metric):
        raise TypeError(f"metric must be an anigeo.Metric, got {type(metric).__name__}")
    if metric.shape != domain.shape:
        raise ValueError(f"metric has shape {metric.shape}, the domain {domain.shape}")
    if rho is not None:
        rho = float(rho)
        if not np.isfinite(rho) or rho <= 0.5:
            raise ValueError(f"rho must be a number > 0.5 (ρ* ≥ 1 recommended), got {rho!r}")
    radius = None
    target = None
    if max_radius is not None:
        radius = float(max_radius)
        if not np.isfinite(radius) or radius <= 0:
            raise ValueError(f"max_radius must be > 0, got {max_radius!r}")
    elif size is not None:
        if isinstance(size, str):
            if size != "unit":
                raise ValueError(f"size must be a positive number or 'unit', got {size!r}")
            s = 1.0
        else:
            s = float(size)
            if not np.isfinite(s) or s <= 0:
                raise ValueError(f"size must be a positive number or 'unit', got {size!r}")
        radius = s * UNIT_RADIUS
        target = s
        unresolved = check_mesh_size(s, metric, domain.mask, domain.spacing)
    if rho is None and radius is None:
        rho = math.sqrt(2.0)
    if int(max_points) < 3:
        raise ValueError(f"max_points must be >= 3, got {max_points!r}")
    if time_limit is not None:
        time_limit = float(time_limit)
        if not time_limit > 0:
            raise ValueError(f"time_limit must be > 0 seconds or None, got {time_limit!r}")
    if boundary_tol is not None:
        boundary_tol = float(boundary_tol)
        if not np.isfinite(boundary_tol) or boundary_tol <= 0:
            raise ValueError(f"boundary_tol must be > 0 pixels or None, got {boundary_tol!r}")
    if smooth is None:
        smooth = SMOOTH if target is not None and not curved_edges else 0
    elif isinstance(smooth, bool) or not isinstance(smooth, (int, np.integer)) or smooth < 0:
        raise ValueError(f"smooth must be a number of iterations >= 0, got {smooth!r}")
    if smooth and curved_edges:
        raise ValueError(
            "curved_edges needs Table 2's geodesic mesh, which smoothing moves: use smooth=0"
        )
    m = _Mesher(
        domain,
        metric,
        rho,
        radius,
        int(max_points),
        progress,
        time_limit,
        target,
        int(smooth),
        boundary_tol,
    )
    if target is not None:
        m.stats["size_unresolved"] = unresolved
        if unresolved > 0:
            warnings.warn(
                f"size={target:g} is below a pixel on {100 * unresolved:.1f}% of the domain: "
                "edges there stay at about a pixel (stats['size_unresolved'])",
                RuntimeWarning,
                stacklevel=2,
            )
    vor = m.run()
    h = domain.spacing
    P = np.asarray(m.points) * h
    loops = m.loops()
    sampler = _metric_sampler(metric, h)
    P, T, loops = _assemble(P, vor, loops, sampler, m.stats)
    if smooth:
        corners = np.array([m.points[k] for k in m.corner_angles], dtype=np.float64) * h
        P, T = _optimise(P, T, loops, metric, h, target, int(smooth), m.stats, corners)
        if rho is not None and target is not None:
            bad = straight_rho(P, T, sampler) > rho * (1 + 1e-9)
            corners = [m.points[k] * h for k in m._sharp_corners()]
            at = np.zeros(len(T), dtype=bool)
            for c in corners:
                hit = np.flatnonzero(np.hypot(*(P - c).T) < 1e-9 * max(h, 1e-300))
                at |= np.isin(T, hit).any(axis=1)
            m.stats["slivers"] = int(bad.sum())
            m.stats["slivers_exempt"] = int((bad & at).sum())
    m.stats["n_points"] = int(len(P))
    m.stats["n_triangles"] = int(len(T))
    m.stats["seconds"] = time.perf_counter() - t0
    out = Mesh(P, T, loops, h, domain.shape, m.stats)
    if curved_edges:
        out.curved_edges = _curved(out, vor, h)
    out.check()
    return out


def _optimise(P, T, loops, metric: Metric, h: float, size, iterations: int, stats, corners):
    """Quality flips and metric smoothing of the straight-edge mesh (interior points move).

    ``size`` is the target metric edge length, or None: each vertex then
    evens out its star's edges about their mean length instead. Boundary
    points stay, except those on a straight input edge (collinear with their
    two boundary neighbours and not an input vertex, ``corners`` (c, 2)
    physical): they slide along it. Returns new ``(points, triangles)``.
    """
    from ._opt_kernels import optimise

    scale = 1.0 if size is None else 1.0 / (size * size)
    H = np.stack([metric.h00, metric.h01, metric.h11], axis=-1) * (h * h * scale)
    X = np.ascontiguousarray(P / h)
    T2 = np.ascontiguousarray(T, dtype=np.int64).copy()
    n = len(X)
    fixed = np.zeros(n, dtype=bool)
    prev = -np.ones(n, dtype=np.int64)
    nxt = -np.ones(n, dtype=np.int64)
    is_corner = np.zeros(n, dtype=bool)
    if len(corners):
        d = np.hypot(*(P[:, None, :] - corners[None, :, :]).transpose(2, 0, 1))
        is_corner = (d <= 1e-9 * max(h, 1e-300) + 1e-12 * np.abs(P).max()).any(axis=1)
    for lp in loops:
        lp = np.asarray(lp, dtype=np.int64)
        fixed[lp] = True
        if len(lp) < 3:
            continue
        a, b = np.roll(lp, 1), np.roll(lp, -1)
        u, w = X[b] - X[a], X[lp] - X[a]
        cross = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
        line = (cross <= 1e-9 * (u * u).sum(axis=1)) & ~is_corner[lp]
        prev[lp[line]] = a[line]
        nxt[lp[line]] = b[line]
        fixed[lp[line]] = False
    flips, moves = optimise(
        X,
        np.ascontiguousarray(H),
        T2,
        fixed,
        prev,
        nxt,
        iterations,
        Q_FLOOR,
        size is not None,
        Q_BELOW,
    )
    stats["smooth_flips"] = int(flips)
    stats["smooth_moves"] = int(moves)
    out = X * h
    out[fixed] = P[fixed]  # exactly as they were (no round trip through pixel units)
    return out, T2


def _curved(mesh_: Mesh, vor, h: float) -> dict:
    out = {}
    if not hasattr(vor, "edge_path"):
        return out
    for a, b in mesh_.edges().tolist():
        try:
            poly = np.asarray(vor.edge_path(a, b), dtype=np.float64) * h
        except (KeyError, ValueError, IndexError):
            poly = mesh_.points[[a, b]]
        out[(a, b)] = poly
    return out
