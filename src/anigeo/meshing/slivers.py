"""Which triangles the quality bound ``ρ*`` is waived for (docs/design.md, Meshing).

Refinement cannot meet ``ρ*`` everywhere: in the wedge of an input corner
sharper than ``θ_min = arcsin(1 / (2ρ*))`` (Ruppert's small-input-angle
problem), below the grid's resolution, and, with a size target, where the
triangles are already far finer than asked or the metric distorts faster
than the mesh can follow (near a singular point of the metric). Refining
those cascades toward the grid without curing them, so the refiner skips
them and the stats count them (``slivers_exempt``).
"""

from __future__ import annotations

import math

import numpy as np

from .quality import _tri_lengths

#: Radius of the zone about an input corner sharper than θ_min where the
#: straight-edge test is waived, as a fraction of the corner's shorter input edge.
CORNER_ZONE = 0.125

#: Triangles whose shortest edge is below this many pixels are beyond what the
#: grid Voronoi resolves: the straight-edge test is waived for them.
GRID_EDGE = 3.0

#: With a size target, triangles whose metric edges are all below this fraction
#: of it are not refined for quality (see :meth:`_Exemptions.small`).
SMALL = 0.5

#: Metric distortion over a triangle above which it is not refined for quality
#: (see :meth:`_Exemptions.distorted`).
DISTORTION = 4.0


class _Exemptions:
    """The exemption rules of one run; ``P`` below is the refiner's point array (pixels).

    ``corner_angles`` and ``corner_edges`` (corner seed -> metric angle in
    degrees, shorter input edge in pixels) are the boundary's, filled when
    its seeds are placed. The sharp corners' zones are frozen when the
    straight-edge checks start (:meth:`start_straight_checks`).
    """

    def __init__(self, sampler, h: float, rho, size, corner_angles: dict, corner_edges: dict):
        self.sampler = sampler
        self.h = h
        self.rho = rho
        self.size = size
        self.corner_angles = corner_angles
        self.corner_edges = corner_edges
        self.straight = False
        self.corner_zones: dict[int, float] = {}

    def sharp_corners(self) -> list[int]:
        """Corner seeds whose metric interior angle is below ``θ_min = arcsin(1 / (2ρ*))``."""
        if self.rho is None:
            return []
        theta = math.degrees(math.asin(min(1.0, 1.0 / (2.0 * self.rho))))
        return [idx for idx, ang in self.corner_angles.items() if ang < theta]

    def start_straight_checks(self, P: np.ndarray, is_bnd) -> None:
        """Second phase: also hold every triangle's straight-edge ratio to ``ρ*``.

        Each sharp corner's zone is the disk reaching its nearest boundary seed
        as Table 2's loop left it, or ``CORNER_ZONE`` times its shorter input edge
        if that is larger: refining the wedge of a corner sharper than
        ``θ_min`` cannot meet the bound and would cascade toward the corner
        (Ruppert's small-input-angle problem), so triangles touching the zone are
        exempt from the straight-edge test (their geodesic ρ is still tested).
        """
        self.straight = True
        bnd = np.flatnonzero(np.asarray(is_bnd))
        for idx in self.sharp_corners():
            others = bnd[bnd != idx]
            d = np.hypot(*(P[others] - P[idx]).T) if others.size else np.array([0.0])
            self.corner_zones[idx] = max(float(d.min()), CORNER_ZONE * self.corner_edges[idx])

    def grid_limited(self, P: np.ndarray, T: np.ndarray) -> np.ndarray:
        """Triangles with an edge shorter than ``GRID_EDGE`` pixels (below grid resolution)."""
        X = P[T]
        e = np.hypot(*(X - X[:, [1, 2, 0]]).transpose(2, 0, 1))
        return e.min(axis=1) < GRID_EDGE

    def small(self, P: np.ndarray, T: np.ndarray) -> np.ndarray:
        """Triangles whose edges are all shorter than ``SMALL · size`` in the metric.

        With a size target, such a triangle is already far finer than asked, and
        a quality bound it still breaks comes from a metric that turns or
        grades faster than the mesh scale (the centre of a circular field):
        refining it would cascade to the grid's resolution without curing it.
        """
        if self.size is None or len(T) == 0:
            return np.zeros(len(T), dtype=bool)
        sq, _, _ = _tri_lengths(P, T, self.sampler)
        return np.sqrt(np.maximum(sq, 0)).max(axis=1) * self.h < SMALL * self.size

    def distorted(self, P: np.ndarray, T: np.ndarray) -> np.ndarray:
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
        h00, h01, h11 = self.sampler(P[T].reshape(-1, 2))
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

    def exempt(self, P: np.ndarray, T: np.ndarray, unresolved=None, grid=None) -> np.ndarray:
        """Triangles at an input corner sharper than ``θ_min`` (they cannot meet ρ*).

        That is, incident to such a corner or with a vertex in its zone
        (:meth:`start_straight_checks`); also triangles below the grid's
        resolution (:meth:`grid_limited`), where the pixel grid cannot place
        a better point; and ``unresolved`` ones (:meth:`small` or
        :meth:`distorted`, computed here unless the caller has them; so is
        ``grid``, :meth:`grid_limited`).
        """
        if unresolved is None:
            unresolved = self.small(P, T) | self.distorted(P, T)
        out = (self.grid_limited(P, T) if grid is None else grid) | unresolved
        for idx in self.sharp_corners():
            out |= (T == idx).any(axis=1)
            r = self.corner_zones.get(idx)
            if r:
                d = np.hypot(P[T][..., 0] - P[idx, 0], P[T][..., 1] - P[idx, 1])
                out |= (d <= r).any(axis=1)
        return out
