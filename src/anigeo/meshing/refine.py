"""Geodesic Delaunay refinement of Table 2 (paper §4): insertion, batches, trial and undo.

The refiner keeps one :class:`~anigeo.marching.Propagation` of the current
point set ``S`` and its geodesic Voronoi diagram, and inserts points with
local marches only (docs/design.md, Meshing):

1. *boundary enforcement* — encroached boundary sub-curves are split
   (:mod:`.boundary`);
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
   centroid metric (:func:`~.quality.straight_rho`, ``1 / (2 sin θ_min)``) is
   held to ``ρ*`` too, first on the geodesic Delaunay triangles, then
   (without a size target, or with ``smooth=0``) on the assembled output
   (raw complex or repair), whose slivers get their metric circumcentre (else
   centroid) by trial insertion. Where the metric varies across a triangle, a
   geodesically round triangle can be a straight-edge sliver. Exempt (:mod:`.slivers`):
   triangles at input corners sharper than ``θ_min`` (within
   ``CORNER_ZONE`` of the shorter input edge) and with an edge below
   ``GRID_EDGE`` pixels; with a size target also triangles whose metric edges
   are all below ``SMALL · S`` or over which the metric distorts by more than
   ``DISTORTION`` (near a singular point of the metric refinement cannot cure
   them and used to cascade to the grid); the stats count them (``slivers``,
   ``slivers_exempt``) and ``stop == "stalled"`` if any other sliver is left.

With a size target (and without ``curved_edges``) the run does not start
from the boundary seeds alone: :func:`~.packing.pack_interior` places most
interior points first, without a march, and all seeds are marched together
once; the steps above then correct what the packing got wrong, with cells
that are small by then, so the cost follows the mesh rather than
``N_px · log N_points`` (:func:`metric_start`; docs/design.md, Meshing, "Cost").
:func:`anigeo.mesh` also hands this class a coarser grid then (:mod:`.coarse`).

Every loop is bounded by ``max_points`` and ``time_limit`` (both stop with a
``RuntimeWarning`` and a valid mesh of the current seeds). Points are in
pixel units here; :func:`anigeo.mesh` scales them.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from ..marching import fast_marching
from ..voronoi import voronoi_diagram
from .assemble import assemble
from .boundary import _Boundary, marchable_points
from .options import MeshStats
from .packing import pack_interior
from .quality import _metric_circumcenter, _metric_sampler, straight_rho
from .slivers import SMALL, _Exemptions

#: Largest number of insertions made from one Voronoi diagram (independent
#: far-apart triangles; see ``_Mesher._refine_step``), or ``1 / BATCH_SHARE``
#: of the points if more: each diagram and its measures cost time in
#: proportion to the mesh, so a fixed batch made the loop quadratic
#: (docs/design.md, Meshing, "Cost").
BATCH = 64
BATCH_SHARE = 64


def metric_start(options) -> bool:
    """Whether a run starts from the packing on the metric's grid (:mod:`.packing`, :mod:`.coarse`).

    With a size target the early insertions of Table 2 are replaced by the
    packing and the refiner's grid follows the metric; without one (Table 2
    as printed, ``ρ*`` alone) and with ``curved_edges`` (geodesic edges of
    Table 2's own diagram on the user's grid) every point is inserted by Table 2.
    """
    return options.target is not None and not options.curved_edges


@dataclass
class Refinement:
    """What the refinement hands on: the seeds and their diagram, in pixel units.

    ``corners`` are the seeds at input corners (they never move) and
    ``sharp_corners`` those sharper than ``θ_min``, whose triangles are exempt
    from ``ρ*``.
    """

    points: np.ndarray
    loops: list
    vor: object
    corners: np.ndarray
    sharp_corners: list
    counts: MeshStats
    #: ``boundary_tol="auto"`` with a size target: the chord floor at each curve's
    #: vertices on this grid (:meth:`.boundary._Boundary.vertex_floors`), else None.
    wall_floors: list | None = None


class _Mesher:
    """One refinement run of ``domain`` in ``metric``, with checked ``MeshOptions``."""

    def __init__(self, domain, metric, options):
        self.t0 = time.perf_counter()
        self.dom = domain
        self.metric = metric
        self.opt = options
        self.h = domain.spacing
        # With a size target and smoothing, the optimiser replaces the output checks.
        self.output_checks = not (options.smooth and options.target is not None)
        # The refiner fills the counters it owns; mesh() adds the rest.
        self.counts = MeshStats()
        self.sampler = _metric_sampler(metric, 1.0)  # pixel coordinates
        self.bnd = _Boundary(domain, self.sampler, self.h, pixel=self.opt.grid_pixel)
        # Straight-edge checks start once Table 2's geodesic loop has converged.
        self.rules = _Exemptions(
            self.sampler,
            self.h,
            options.rho,
            options.target,
            self.bnd.corner_angles,
            self.bnd.corner_edges,
        )
        self.points: list[np.ndarray] = []  # exact mesh positions, pixel units
        self.is_bnd: list[bool] = []
        self._pts = np.zeros((options.max_points + 16, 2))  # self.points as an array
        self._buckets: dict = {}  # pixel (floor i, floor j) -> point indices
        self.rejected: set = set()
        self.batch = BATCH
        self.bar = None
        self.pack = metric_start(options)
        self._tri_memo = None  # (codes, straight ρ, small | distorted, grid-limited)

    # ------------------------------------------------------------- seeds
    def _new_seed(self, p, boundary: bool, curve=None, s=None, trial=False) -> int:
        idx = len(self.points)
        self.prop.add_seed(marchable_points(self.dom.mask, p)[0], keep_undo=trial)
        self.points.append(np.asarray(p, float))
        if idx >= len(self._pts):
            self._pts = np.vstack([self._pts, np.zeros_like(self._pts)])
        self._pts[idx] = p
        self._bucket_add(idx, p)
        self.is_bnd.append(boundary)
        if boundary:
            self.bnd.add(idx, curve, s)
        if self.bar is not None:
            self.bar.update(1)
        return idx

    def _new_boundary_seed(self, ci: int, s: float) -> int:
        """A boundary seed at arc length ``s`` of curve ``ci``, then the chord splits it needs.

        ``boundary_tol`` is a bound on the final boundary, not only on the
        initial seeds: the chords either side of a split are fitted again.
        """
        idx = self._new_seed(self.bnd.point_at(ci, s), True, ci, s)
        tol = self.opt.boundary_tol
        if tol is not None:
            bound = self.bnd.chord_tol(ci, tol, self.opt.target)
            for t in self.bnd.chord_splits(ci, bound).tolist():
                if self._full():
                    break
                self._new_seed(self.bnd.point_at(ci, t), True, ci, t)
                self.counts.boundary_splits += 1
        return idx

    def _init_seeds(self) -> None:
        o = self.opt
        pts, info = self.bnd.initial_seeds(o.target, o.max_points, o.boundary_tol)
        inner = np.zeros((0, 2))
        if self.pack:
            # Most interior points without a march (docs/design.md, Meshing, "Cost").
            got = pack_interior(
                self.dom, self.metric, o.radius, np.array(pts), o.max_points - len(pts) - 1
            )
            if got is not None:
                inner = got
                self.counts.packed = len(inner)
        fm_pts = marchable_points(self.dom.mask, np.concatenate([np.reshape(pts, (-1, 2)), inner]))
        # Order 1: the refinement decides from labels and Voronoi vertices, and
        # its cost is in thousands of local updates (docs/design.md, "Second order").
        self.prop = fast_marching(
            self.metric, fm_pts, domain=self.dom.mask, spacing=self.h, order=1, tiles=True
        )
        if len(pts) > len(self._pts):
            self._pts = np.zeros((len(pts) + 16, 2))
        for idx, (p, (k, s)) in enumerate(zip(pts, info, strict=True)):
            self.points.append(p)
            self._pts[idx] = p
            self._bucket_add(idx, p)
            self.is_bnd.append(True)
            self.bnd.add(idx, k, s, refresh=False)
        for p in inner:
            idx = len(self.points)
            self.points.append(p)
            if idx >= len(self._pts):
                self._pts = np.vstack([self._pts, np.zeros_like(self._pts)])
            self._pts[idx] = p
            self._bucket_add(idx, p)
            self.is_bnd.append(False)
        self.bnd.refresh()

    # ------------------------------------------------------------- boundary
    def _enforce_boundary(self) -> int:
        """Split encroached sub-curves until none is left; returns the number of splits."""
        total = 0
        while True:
            lab = self.prop.labels.ravel()[self.bnd.samp_pix]
            splits = self.bnd.encroached(lab)
            done = 0
            for ci, s in splits:
                if self._full() or self._out_of_time():
                    self.counts.boundary_splits += done
                    return total + done
                if self.bnd.has_seed_at(ci, s):
                    continue
                self._new_boundary_seed(ci, s)
                done += 1
            self.counts.boundary_splits += done
            total += done
            if done == 0:
                return total

    # ------------------------------------------------------------- insertions
    def _full(self) -> bool:
        return len(self.points) >= self.opt.max_points

    def _out_of_time(self) -> bool:
        return (
            self.opt.time_limit is not None and time.perf_counter() - self.t0 > self.opt.time_limit
        )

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
            self.counts.rejected_degenerate += 1
            return False
        idx = len(self.points)
        self._new_seed(p, False, trial=True)
        # Only pixels the march changed can have joined the new cell.
        ch = self.prop.changed_pixels()
        ch = ch[self.bnd.samp_mask[ch]]
        if ch.size == 0 or not (self.prop.labels.ravel()[ch] == idx).any():
            return True
        lab = self.prop.labels.ravel()[self.bnd.samp_pix]
        splits = self.bnd.encroached(lab, by=idx)
        # The candidate's cell reaches the boundary: revert it, split instead.
        self.prop.undo()
        self._bucket_pop(idx, self.points.pop())
        self.is_bnd.pop()
        if self.bar is not None:
            self.bar.update(-1)  # the bar counts points kept, not trials
        self.counts.rejected_encroaching += 1
        done = 0
        for ci, s in splits:
            if self._full() or self.bnd.has_seed_at(ci, s):
                continue
            self._new_boundary_seed(ci, s)
            done += 1
        self.counts.boundary_splits += done
        if done == 0:
            self.rejected.add(key)
            return False
        return True

    def _edge_length_lookup(self, vor, n_seeds):
        e = np.asarray(vor.edges, dtype=np.int64)
        key = e[:, 0] * n_seeds + e[:, 1]
        lens = np.asarray(vor.edge_lengths, dtype=np.float64)
        if (key[1:] > key[:-1]).all():
            return key, lens  # the diagram lists its edges sorted already
        order = np.argsort(key)
        return key[order], lens[order]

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

    def _triangle_tests(self, vor, T: np.ndarray):
        """Per triangle of ``vor``: straight-edge ρ, small or distorted, grid-limited.

        Each depends only on the triangle's three points, which never move
        during the refinement, and on fixed rules; a seed index is reused only
        by a trial point undone before the next diagram, never one of a
        diagram's seeds. So the values of the triangles the last diagram had
        too (the same sorted triple, hence the same row of ``triangles``) are
        taken from it, and only the new triangles are measured: the same
        numbers, at the cost of what changed (docs/design.md, Meshing, "Cost").
        """
        codes = vor._tri_codes
        memo = self._tri_memo
        if memo is None or not len(memo[0]):
            new = np.arange(len(T))
            rs, tiny, grid = np.empty(len(T)), np.empty(len(T), bool), np.empty(len(T), bool)
        else:
            pos = np.minimum(np.searchsorted(memo[0], codes), len(memo[0]) - 1)
            hit = memo[0][pos] == codes
            rs, tiny, grid = memo[1][pos], memo[2][pos], memo[3][pos]
            new = np.flatnonzero(~hit)
        if new.size:
            Tn = T[new]
            P = self._pts
            rs[new] = straight_rho(P, Tn, self.sampler)
            tiny[new] = self.rules.small(P, Tn) | self.rules.distorted(P, Tn)
            grid[new] = self.rules.grid_limited(P, Tn)
        self._tri_memo = (codes, rs, tiny, grid)
        return rs, tiny.copy(), grid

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
        if self.opt.rho is not None:
            # Table 2's geodesic ρ, and the straight-edge ratio of the same triangle
            # (what the output shows): where the metric varies over a triangle, a
            # geodesically round triangle can be a straight-edge sliver.
            rho = self._rho(vor, T, U)
            rs, tiny, grid = self._triangle_tests(vor, T)
            use = (
                np.isfinite(rs) & ~self.rules.exempt(self._pts, T, tiny, grid) & self.rules.straight
            )
            rho = np.where(use, np.maximum(rho, rs), rho)
            if self.opt.target is not None:
                tiny |= U < SMALL * self.opt.radius
            rho = np.where(tiny, 0.0, rho)
            cand = pending(np.isfinite(rho) & (rho > self.opt.rho), rho)
        if not cand and self.opt.radius is not None:
            cand = pending(U > self.opt.radius, U)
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
        batch = max(self.batch, len(self.points) // BATCH_SHARE)
        for r, (v, key) in enumerate(cand):
            # An insertion of this batch reached the vertex: its triangle is gone.
            if dist[pix[r]] < d0[r]:
                continue
            if self._full() or self._out_of_time():
                break
            tried += 1
            ok = self._try_interior(V[v], key)
            if ok:
                self.counts.inserted_vertices += 1
                done += 1
                if done >= batch:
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
            if self.opt.target is not None and dist[p] < SMALL * self.opt.radius:
                continue  # a tiny cell: left to the repair, as in _fix_overlaps
            pt = np.array(np.unravel_index(p, self.prop.shape), dtype=float)
            if ("iso", int(k)) in self.rejected:
                continue
            if self._try_interior(pt, ("iso", int(k))):
                self.counts.isolated_fixes += 1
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
        # (assemble): near a singular point of the metric (the centre of a
        # circular field) fixing them cascades to the grid's resolution.
        small = self.rules.small(self._pts, T)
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
                    self.counts.overlap_fixes += 1
                    done += 1
                    break
        return done > 0

    # ------------------------------------------------------------- main loop
    def run(self) -> Refinement:
        """Table 2's loop until every bound holds or a budget runs out (warned)."""
        self._init_seeds()
        if self.opt.progress:
            from tqdm import tqdm

            # out of max_points, the one bound known ahead; a run that converges
            # sooner closes the bar at the points it kept
            self.bar = tqdm(
                desc="anigeo mesh",
                initial=len(self.points),
                total=self.opt.max_points,
                bar_format="{desc}: {n_fmt} points, at most {total_fmt} |{bar}| [{elapsed}]",
            )
        try:
            while True:
                if self._full():
                    self.counts.stop = "max_points"
                    break
                if self._out_of_time():
                    self.counts.stop = "time_limit"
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
                if self.opt.rho is not None and not self.rules.straight:
                    self.rules.start_straight_checks(self._pts[: len(self.points)], self.is_bnd)
                    continue
                # With a size target the optimiser (mesh(smooth=...)) takes the
                # output's slivers: the output checks rerun the repair each round
                # and added 10% points on the circular field for little gain.
                if self.output_checks and self._refine_output(vor):
                    continue
                # nothing left to do, unless a step stopped early on a budget
                if self._full():
                    self.counts.stop = "max_points"
                elif self._out_of_time():
                    self.counts.stop = "time_limit"
                break
        finally:
            if self.bar is not None:
                if self.counts.stop == "converged":
                    self.bar.total = self.bar.n
                    self.bar.bar_format = "{desc}: {n_fmt} points |{bar}| [{elapsed}]"
                self.bar.close()
        vor = voronoi_diagram(self.prop)
        if self.opt.rho is not None and self.output_checks:
            # What the output keeps above ρ*: exempt triangles (sharp input corners,
            # below the grid's resolution), and any other only if a budget stopped
            # the loop or no point could be placed in it ("stalled"). With
            # smoothing, mesh() counts the slivers of the optimised mesh instead.
            _, _, bad, ex = self.output_slivers(vor)
            self.counts.slivers = int(bad.sum())
            self.counts.slivers_exempt = int((bad & ex).sum())
            if self.counts.stop == "converged" and (bad & ~ex).any():
                self.counts.stop = "stalled"
        if self.counts.stop == "max_points":
            warnings.warn(
                f"mesh: stopped at max_points={self.opt.max_points} before the bounds were met; "
                "the mesh is valid but coarser than asked",
                RuntimeWarning,
                stacklevel=4,
            )
        elif self.counts.stop == "time_limit":
            warnings.warn(
                f"mesh: stopped at time_limit={self.opt.time_limit:g} s before the bounds were met "
                f"({len(self.points)} points); the mesh is valid but coarser than asked",
                RuntimeWarning,
                stacklevel=4,
            )
        elif self.counts.stop == "stalled":
            warnings.warn(
                f"mesh: {self.counts.slivers - self.counts.slivers_exempt} triangle(s) "
                "above rho* could not be refined (no admissible point); the mesh is valid",
                RuntimeWarning,
                stacklevel=4,
            )
        return Refinement(
            points=np.asarray(self.points),
            loops=self.bnd.loops(),
            vor=vor,
            corners=np.array(
                [self.points[k] for k in self.bnd.corner_angles], dtype=np.float64
            ).reshape(-1, 2),
            sharp_corners=[self.points[k] for k in self.rules.sharp_corners()],
            counts=self.counts,
            wall_floors=(
                self.bnd.vertex_floors()
                if self.opt.boundary_tol == "auto" and self.opt.target is not None
                else None
            ),
        )

    def output_slivers(self, vor):
        """The triangles the output would have, and which of them break ρ*.

        Returns ``(points (N, 2) pixels, triangles (M, 3), bad (M,) bool, exempt (M,) bool)``:
        the triangles of :func:`~.assemble.assemble` (raw complex or repair), ``bad`` where the
        straight-edge ratio exceeds ``ρ*``.
        """
        P = np.asarray(self._pts[: len(self.points)], dtype=np.float64)
        P2, T, _, _ = assemble(P, vor, self.bnd.loops(), self.sampler)
        if len(P2) != len(P):  # the repair dropped points: map back by position
            lookup = {tuple(q): k for k, q in enumerate(P.tolist())}
            T = np.array([[lookup[tuple(P2[v].tolist())] for v in t] for t in T], np.int64)
        if self.opt.rho is None:
            z = np.zeros(len(T), dtype=bool)
            return P, T, z, z
        bad = straight_rho(P, T, self.sampler) > self.opt.rho * (1 + 1e-9)
        return P, T, bad, self.rules.exempt(self._pts, T)

    def _refine_output(self, vor) -> bool:
        """Insert a point in each output sliver left once Table 2's loop is done.

        The geodesic loop tests the triangles of the raw complex; the output may
        instead come from the repair (:mod:`._cdt`), whose triangles
        are tested here with their straight-edge metric ratio. A sliver gets its
        metric circumcentre (else its centroid) by trial insertion, so boundary
        sub-curves it would encroach are split instead. Returns True when
        something was inserted.
        """
        if self.opt.rho is None:
            return False
        self.counts.output_checks += 1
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
        self.counts.output_insertions += done
        return done > 0
