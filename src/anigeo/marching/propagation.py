"""Riemannian fast marching: distance maps, Voronoi labels, local updates.

The scheme is the causal Eulerian discretisation built on Selling's
decomposition of ``D = H⁻¹`` (Mirebeau 2019): at each pixel ``D = Σ ρ_k v_k v_kᵀ``
with three integer offsets ``v_k``, and ``U`` solves
``Σ ρ_k max(0, U - min(U(x ± v_k)))² = h²``. It is monotone and causal for every
anisotropy, so a Dijkstra-like ordering is exact for the discrete system and
the error does not blow up with the anisotropy ratio. docs/design.md, "Fast
marching", has a subsection per device used here.
"""

from __future__ import annotations

import numpy as np

from .._validate import domain_mask, grid_points, grid_spacing, instance, positive_number
from ..metric import Metric
from . import _full_kernels as FK
from . import _kernels as K
from . import _order2_kernels as O2
from . import _seed_kernels as SK
from . import tiles as TL
from .stencil import Stencil, clear_stencil_cache, get_stencil  # noqa: F401  (re-exported)

__all__ = [
    "fast_marching",
    "Propagation",
    "Stencil",
    "SEED_RADIUS",
    "FACTORING_FRACTION",
    "FACTORING_METRIC_TOL",
    "ORDER2_TAU",
    "DEFAULT_ORDER",
]

#: Pixels within this many pixels of a seed get the exact local distance
#: ``sqrt((x - s)ᵀ H(s) (x - s))`` of the metric frozen at the seed, as their
#: starting value; the ball shrinks to avoid pixels outside the domain and
#: pixels whose tensor differs from H(s) by more than :data:`SEED_METRIC_TOL`.
SEED_RADIUS = 12.0

#: Relative change of the tensor (Frobenius norm) beyond which the frozen
#: metric of a seed is not trusted for its starting values.
SEED_METRIC_TOL = 0.05

#: Default radius of the source factorisation, as a fraction of the grid's
#: larger side: fixed in physical size, so the error still falls at first order
#: under grid refinement, with a constant about 4x smaller than without it.
FACTORING_FRACTION = 0.125

#: Largest departure of the metric from its value at the seed, as the largest
#: ``|log λ|`` over the eigenvalues ``λ`` of ``H(s)⁻¹ H(x)``, inside the ball
#: where the source factorisation is used (log 1.5: eigenvalues within a factor
#: 1.5); the ball shrinks to stay clear of pixels beyond it (docs/design.md,
#: "Source factorisation").
FACTORING_METRIC_TOL = float(np.log(1.5))

#: The second-order difference along an offset is used only where the second
#: difference of ``U`` there is at most this fraction of the first (the
#: solution is smooth at the stencil's scale); first order elsewhere: near the
#: seed, at Voronoi edges and behind walls (docs/design.md, "Second order").
ORDER2_TAU = 0.5

#: Order of the scheme when :func:`fast_marching` is not told, for one seed.
#: Several seeds default to order 1: where fronts of different seeds meet, a
#: second-order difference may straddle the Voronoi edge's kink, and on random
#: smooth fields with 2 to 7 seeds 4 of 61 maps broke the 1-Lipschitz bound
#: between neighbours (worst 2.9 steps, order 1: 1.28); docs/design.md, "Second order".
DEFAULT_ORDER = 2


# --------------------------------------------------------------------------- propagation
_EMPTY_I64 = np.empty(0, dtype=np.int64)


def _stable_order(val: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.argsort(val, kind="stable")`` and ``val`` in that order, the same arrays.

    Numpy's stable sort of doubles (a merge sort) took 2.1-2.7 s for the
    7.8 M start entries of the mesher's packed start (case c at s = 8), its
    default sort with the runs of ties put back in index order 1.1-1.8 s; a
    radix sort of the bit patterns (:func:`._seed_kernels.stable_argsort`)
    gives the same permutation in 0.4x that time.
    """
    return SK.stable_argsort(np.ascontiguousarray(val, dtype=np.float64))


class Propagation:
    """Result of a fast marching: distance map, Voronoi labels, seeds, and local updates.

    Built by :func:`fast_marching`; see there for the parameters.

    Attributes
    ----------
    distance : ndarray float64, shape (n0, n1)
        Geodesic distance to the closest seed in physical units; ``inf`` where
        unreached (outside the domain or not connected to a seed). Read-only.
    labels : ndarray int32, shape (n0, n1)
        Index (into :attr:`seeds`) of the closest seed; ``-1`` where unreached.
    seeds : ndarray float64, shape (k, 2)
        Seed positions ``(i, j)`` in pixel units.
    metric : Metric
    domain : ndarray bool, shape (n0, n1), or None
    spacing : float
        Physical grid step ``h``.
    factoring : float
        Requested radius (pixels) of the source factorisation around the seed;
        0 when the propagation has several seeds (see :func:`fast_marching`).
    factoring_radius : float
        Radius (pixels) where the factorisation was actually used: the
        requested one, shrunk where the metric departs from its value at the
        seed; 0 when it is off.

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
    >>> prop = anigeo.fast_marching(metric, [[5, 5], [35, 35]])
    >>> prop
    Propagation(shape=(41, 41), seeds=2, reached=1681, spacing=1.0)
    >>> int(prop.labels[0, 0]), int(prop.labels[40, 40]), prop.distance.flags.writeable
    (0, 1, False)
    """

    def __init__(
        self,
        metric: Metric,
        domain,
        spacing: float,
        stencil: Stencil,
        factoring,
        order: int = 1,
        order_default: bool = False,
    ):
        self.metric = metric
        self.domain = domain
        self.spacing = spacing
        self.factoring = factoring
        self.order = order
        self._order_default = order_default  # chosen by fast_marching: follows the seed count
        self._stencil = stencil
        n = metric.shape[0] * metric.shape[1]
        self._dist = np.full(n, np.inf)
        # Per-label distances: equal to _dist except near Voronoi edges, where each
        # seed's own front is kept apart to decide the labels. A single seed's are
        # its distances: then None until a local update needs them (_vd).
        self._vdist = None
        self._lab = np.full(n, -1, dtype=np.int32)
        self._state = stencil.state0.copy()
        self._pos = np.full(n, -1, dtype=np.int32)
        cap = 4 * (metric.shape[0] + metric.shape[1]) + 64
        self._hk = np.empty(cap)
        self._hv = np.empty(cap, dtype=np.int64)
        self._seeds = np.empty((0, 2))
        self._seed_h = np.empty((0, 3))
        self._seed_r2 = np.empty(0)
        self._seed_ball = np.empty(0)
        self._history: list[tuple] = []
        self._last_changed = _EMPTY_I64
        # Order 2: the second-order values, swept in the causal order of the
        # first-order ones (_dist), which keep deciding labels and local updates.
        self._dist2 = self._dist if order == 1 else np.full(n, np.inf)
        self._done = np.empty(0, dtype=np.int64)  # resweep scratch, grown on demand

    # ----------------------------------------------------------------- views
    @property
    def shape(self) -> tuple[int, int]:
        """Grid shape ``(n0, n1)``."""
        return self.metric.shape

    @property
    def distance(self) -> np.ndarray:
        v = self._dist2.reshape(self.shape)
        v.flags.writeable = False
        return v

    @property
    def labels(self) -> np.ndarray:
        v = self._lab.reshape(self.shape)
        v.flags.writeable = False
        return v

    @property
    def seeds(self) -> np.ndarray:
        return self._seeds.copy()

    @property
    def seed_balls(self) -> np.ndarray:
        """Radius in pixels, per seed, of the ball given the exact local distance.

        Shape (k,). Inside it the distance is ``|x - s|`` in the metric frozen at
        the seed and the geodesic is a straight segment; the ball stays clear
        of pixels outside the domain and of pixels where the metric departs
        from its value at the seed (at least 1.5 px, see ``SEED_RADIUS``).
        """
        return self._seed_ball.copy()

    @property
    def factoring_radius(self) -> float:
        if self.factoring <= 0 or self._seed_r2.size == 0:
            return 0.0
        return float(np.sqrt(self._seed_r2[0]))

    @property
    def n_seeds(self) -> int:
        return self._seeds.shape[0]

    @property
    def stencil(self) -> Stencil:
        """The Selling stencils and reverse table used by this propagation."""
        return self._stencil

    @property
    def can_undo(self) -> bool:
        """Whether :meth:`undo` has an insertion to revert."""
        return bool(self._history)

    def changed_pixels(self) -> np.ndarray:
        """Linear indices of the pixels whose distance the last march changed.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
        >>> prop = anigeo.fast_marching(metric, [[5, 5], [35, 35]])
        >>> n = prop.add_seed((5, 35))
        >>> prop.changed_pixels().size == n
        True
        """
        return self._last_changed.copy()

    def max_distance(self) -> tuple[float, tuple[int, int]]:
        """Largest finite distance and the pixel ``(i, j)`` where it is reached.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> prop = anigeo.fast_marching(anigeo.Metric.constant(np.eye(2), (30, 40)), [0, 0])
        >>> d, pixel = prop.max_distance()
        >>> round(d, 1), pixel  # exact: sqrt(29² + 39²) = 48.60 (order 1 gives 49.1)
        (48.6, (29, 39))
        """
        d = np.where(np.isfinite(self._dist2), self._dist2, -np.inf)
        p = int(np.argmax(d))
        return float(d[p]), tuple(int(v) for v in np.unravel_index(p, self.shape))

    def flow(self) -> np.ndarray:
        """Unit geodesic flow field, shape (n0, n1, 2): direction of ``-H⁻¹∇U``.

        Built from the upwind terms of the scheme (docs/design.md, "Monotone
        update"): following it from a pixel descends the distance toward its
        closest seed. The terms run along the stencil offsets, so the direction
        is quantised; :func:`anigeo.marching.descent_field` is the smoother
        field that :func:`anigeo.geodesic` follows.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> prop = anigeo.fast_marching(anigeo.Metric.constant(np.eye(2), (41, 41)), [20, 20])
        >>> f = prop.flow()
        >>> f.shape, np.round(f[20, 30], 3).tolist()  # toward the seed, along -j
        ((41, 41, 2), [0.0, -1.0])
        """
        st = self._stencil
        out = np.empty(self.shape + (2,))
        K.upwind_flow(*self.shape, self._dist2, self._state, *st.kernel_args, out)
        return out

    def copy(self) -> Propagation:
        """Independent copy (the stencil is shared, it is read-only).

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
        >>> prop = anigeo.fast_marching(metric, [[5, 5], [35, 35]])
        >>> trial = prop.copy()
        >>> _ = trial.add_seed((20, 20))
        >>> trial.n_seeds, prop.n_seeds
        (3, 2)
        """
        new = Propagation.__new__(Propagation)
        new.__dict__.update(self.__dict__)
        for name in (
            "_dist",
            "_lab",
            "_state",
            "_pos",
            "_hk",
            "_hv",
            "_seeds",
            "_seed_h",
            "_seed_r2",
            "_seed_ball",
        ):
            setattr(new, name, getattr(self, name).copy())
        new._vdist = None if self._vdist is None else self._vdist.copy()
        new._dist2 = new._dist if self.order == 1 else self._dist2.copy()
        new._done = np.empty(0, dtype=np.int64)  # resweep scratch, not state
        new._history = list(self._history)
        return new

    def __repr__(self) -> str:
        reached = int(np.isfinite(self._dist).sum())
        return (
            f"Propagation(shape={self.shape}, seeds={self.n_seeds}, reached={reached}, "
            f"spacing={self.spacing})"
        )

    # ----------------------------------------------------------------- marching
    def _seed_start(self, pts: np.ndarray, first_label: int, fresh: bool = False):
        m = self.metric
        inside = self._inside_flat()
        # Once for all seeds: a component that is a strided view ravels into a copy.
        h00, h01, h11 = (np.ascontiguousarray(c).ravel() for c in (m.h00, m.h01, m.h11))
        args = (
            np.asarray(pts, dtype=np.float64).reshape(-1, 2),
            first_label,
            SEED_RADIUS,
            SEED_METRIC_TOL,
            *self.shape,
            inside,
            h00,
            h01,
            h11,
            self.spacing,
        )
        # Several seeds may claim a pixel: the smallest exact value wins, ties to the
        # lower label, whatever the order of insertion. The labels ascend in this
        # order already, so a stable sort on the values is lexsort((lab, val)).
        if fresh and len(pts) > 1:
            # On a fresh state (the distances all inf, the labels -1) the march
            # skips every other claim of a pixel: they are never listed (the
            # mesher's packed start: 6.6 M claims for 2.5 M pixels, case b at
            # s = 8), the distances and labels serving as scratch.
            pix, val, lab, balls = SK.first_seed_pixels(*args, self._dist, self._lab)
        else:
            pix, val, lab, balls = SK.all_seed_pixels(*args)
        order, val = _stable_order(val)
        # The tensor at each seed's nearest pixel, as Metric.at reads it.
        pts = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        ii = np.clip(np.rint(pts[:, 0]), 0, self.shape[0] - 1).astype(np.int64)
        jj = np.clip(np.rint(pts[:, 1]), 0, self.shape[1] - 1).astype(np.int64)
        hs = np.stack([m.h00[ii, jj], m.h01[ii, jj], m.h11[ii, jj]], axis=1).astype(np.float64)
        return pix[order], val, lab[order], hs, balls

    def _inside_flat(self) -> np.ndarray:
        if self.domain is None:
            if not hasattr(self, "_all_inside"):
                self._all_inside = np.ones(self._dist.shape[0], dtype=bool)
            return self._all_inside
        return self.domain.ravel()

    def _vd(self) -> np.ndarray:
        """The per-label distances, made from the distances when a single seed left them out."""
        if self._vdist is None:
            self._vdist = self._dist.copy()
        return self._vdist

    def _march(self, pix, val, lab):
        """Run the general kernel with a log, growing the heap and the log when it asks.

        Returns the log ``(idx, dist, vdist, label, state)`` of the changed pixels.
        """
        st = self._stencil
        n_extra = pix.shape[0]
        if self._hk.shape[0] < n_extra + 64:
            self._grow_heap(n_extra + 64)
        cap = max(256, 2 * n_extra)
        li, ld, lv = np.empty(cap, np.int64), np.empty(cap), np.empty(cap)
        ll, ls = np.empty(cap, np.int32), np.empty(cap, np.uint8)
        hsize, nlog = 0, 0
        seed_r2 = self._factored_r2()
        while True:
            code, hsize, nlog, _ = K.march(
                *self.shape,
                self._dist,
                self._vd(),
                self._lab,
                self._state,
                self._pos,
                *st.march_args(),
                self._hk,
                self._hv,
                hsize,
                pix,
                val,
                lab,
                True,
                li,
                ld,
                lv,
                ll,
                ls,
                nlog,
                np.inf,
                self._seeds,
                self._seed_h,
                self.spacing,
                seed_r2,
                _EMPTY_I64,
                0,
            )
            pix, val, lab = pix[:0], val[:0], lab[:0]  # resumed runs start nothing new
            if code == K.HEAP_FULL:
                self._grow_heap(2 * self._hk.shape[0])
            elif code == K.LOG_FULL:
                m = 2 * li.shape[0]
                li, ld, lv = np.resize(li, m), np.resize(ld, m), np.resize(lv, m)
                ll, ls = np.resize(ll, m), np.resize(ls, m)
            else:
                break
        K.clear_logged(self._state, li, nlog)
        return tuple(a[:nlog].copy() for a in (li, ld, lv, ll, ls))

    def _march_full(self, pix, val, lab, stop_value: float, rec=_EMPTY_I64) -> int:
        """Run the full-propagation kernel on the fresh state; returns the pixels accepted.

        They are written in order to ``rec`` when it is not empty.
        """
        st = self._stencil
        multi = self.n_seeds > 1
        if multi:
            self._vdist = np.full(self._dist.shape[0], np.inf)
        else:
            self._vdist = None  # a single seed's per-label distance is its distance
        _, npop = FK.march_full(
            *self.shape,
            self._dist,
            self._vdist if multi else self._dist,
            self._lab,
            self._state,
            self._pos,
            *st.march_args(),
            pix,
            val,
            lab,
            stop_value,
            self._seeds,
            self._seed_h,
            self.spacing,
            self._factored_r2(),
            multi,
            rec,
        )
        return npop

    def _grow_heap(self, cap: int) -> None:
        # Entries past the live size are garbage, so only the buffers grow.
        self._hk = np.resize(self._hk, cap)
        self._hv = np.resize(self._hv, cap)

    def _run_full(self, pts: np.ndarray, stop_value: float = np.inf, tiles: bool = False) -> None:
        pix, val, lab, hs, balls = self._seed_start(pts, 0, fresh=True)
        self._seeds = pts.copy()
        self._seed_h = hs
        self._seed_ball = balls
        if self.factoring > 0:
            m, st = self.metric, self._stencil
            radii = [
                SK.factoring_radius(
                    float(si),
                    float(sj),
                    float(self.factoring),
                    FACTORING_METRIC_TOL,
                    st.reach,
                    *self.shape,
                    m.h00.ravel(),
                    m.h01.ravel(),
                    m.h11.ravel(),
                    *h,
                )
                for (si, sj), h in zip(pts, hs, strict=True)
            ]
            self._seed_r2 = np.square(np.array(radii, dtype=np.float64))
        if tiles and TL.tiled_possible(self, stop_value):
            TL.march_tiled(self, pix, val, lab)
        elif self.order == 1:
            self._march_full(pix, val, lab, stop_value)
        else:
            rec = np.empty(self._dist.shape[0], dtype=np.int64)
            nrec = self._march_full(pix, val, lab, stop_value, rec)
            # Pixels left in the front (stop_value) keep their tentative value.
            self._dist2[:] = self._dist
            O2.update_pixels(rec[:nrec], *self.shape, self._dist, self._dist2, *self._order2_args())
        self._last_changed = _EMPTY_I64

    def _order2_args(self) -> tuple:
        """The arguments the second-order kernels take after ``(dist1, dist2)``."""
        st = self._stencil
        return (
            self._lab,
            self._state,
            *st.kernel_args,
            st.order2_mask,
            ORDER2_TAU,
            self._seeds,
            self._seed_h,
            self.spacing,
            self._factored_r2(),
        )

    def _factored_r2(self) -> np.ndarray:
        """Squared factorisation radius per seed, as the kernels read it (0: plain scheme)."""
        return self._seed_r2 if self.factoring > 0 else np.zeros(self.n_seeds)

    def _resweep(self, changed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Second-order values after a local update; returns their log ``(idx, old)``."""
        st = self._stencil
        cap = max(256, 4 * changed.shape[0])
        while True:
            if self._done.shape[0] < cap:
                self._done = np.empty(cap, dtype=np.int64)
            if self._hk.shape[0] < cap:
                self._grow_heap(cap)
            li, lv = np.empty(cap, np.int64), np.empty(cap)
            nlog, ok = O2.resweep(
                changed,
                *self.shape,
                self._dist,
                self._dist2,
                *self._order2_args(),
                *st.reverse_args,
                self._hk,
                self._hv,
                self._pos,
                self._done,
                li,
                lv,
            )
            if ok:
                return li[:nlog].copy(), lv[:nlog].copy()
            cap *= 2

    def add_seed(self, point, *, keep_undo: bool = True) -> int:
        """Insert a seed and update the distance map locally (paper §2).

        The march starts from the new seed alone, on the current distances, and
        only pixels whose distance decreases enter its front; its cost follows
        the number of changed pixels, not the grid size. The result equals a
        full :func:`fast_marching` with all seeds (up to round-off).

        Parameters
        ----------
        point : (i, j)
            New seed in pixel units, inside the grid and the domain.
        keep_undo : bool
            Keep the changed pixels' previous values so that :meth:`undo` can
            revert this insertion. With False, earlier history is dropped too
            (sampling many seeds then holds no memory).

        Returns
        -------
        int
            Number of pixels whose distance changed.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.from_eigen(0.3, 4.0, 1.0, shape=(41, 41))
        >>> prop = anigeo.fast_marching(metric, [[5, 5], [35, 35]])
        >>> n = prop.add_seed((8, 33))
        >>> 0 < n < 41 * 41, prop.n_seeds, int(prop.labels[8, 33])
        (True, 3, 2)
        >>> full = anigeo.fast_marching(metric, prop.seeds)  # the same as marching from scratch
        >>> same_labels = bool((prop.labels == full.labels).all())
        >>> bool(np.allclose(prop.distance, full.distance)), same_labels
        (True, True)
        """
        pt = grid_points(point, self.shape, domain=self.domain, name="point")
        if pt.shape[0] != 1:
            raise ValueError(f"point must be a single (i, j) pair, got {pt.shape[0]} points")
        snapshot = None
        # A defaulted order follows the seed count, as fast_marching would choose
        # it: the first insertion turns a one-seed order-2 run into order 1.
        switch = self._order_default and self.order == 2
        if self.factoring > 0 or switch:
            snapshot = tuple(a.copy() for a in (self._dist, self._vd(), self._lab, self._state))
            d2 = None if self.order == 1 else self._dist2.copy()
            snapshot += (self.factoring, d2, self.order)
        if switch:
            self.order = 1
            self._dist2 = self._dist
        if self.factoring > 0:
            # Factorised single-seed values are not the fixed point of the plain
            # scheme that several seeds use: redo the first seed plainly (once,
            # O(grid)), keeping the factorised state for undo.
            self._dist.fill(np.inf)
            self._lab.fill(-1)
            self._state[:] = self._stencil.state0
            self.factoring = 0.0
            self._run_full(self._seeds)
        pix, val, lab, hs, balls = self._seed_start(pt, self.n_seeds)
        self._seeds = np.vstack([self._seeds, pt])
        self._seed_h = np.vstack([self._seed_h, hs])
        self._seed_ball = np.concatenate([self._seed_ball, balls])
        log = self._march(pix, val, lab)
        self._last_changed = log[0]
        if self.order == 2:
            log2 = self._resweep(log[0])
            self._last_changed = np.union1d(log[0], log2[0])
        else:
            log2 = None
        log = log + (log2, snapshot)
        if snapshot is not None:
            self._last_changed = np.arange(self._dist.shape[0])
        if keep_undo:
            self._history.append(log)
        else:
            self._history.clear()
        return int(self._last_changed.shape[0])

    def undo(self) -> None:
        """Revert the last :meth:`add_seed` exactly (bit for bit).

        Raises
        ------
        RuntimeError
            If there is no insertion to revert.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
        >>> prop = anigeo.fast_marching(metric, [[5, 5], [35, 35]])
        >>> before = prop.distance.copy()
        >>> _ = prop.add_seed((20, 20))
        >>> prop.undo()
        >>> bool(np.array_equal(prop.distance, before)), prop.n_seeds, prop.can_undo
        (True, 2, False)
        """
        if not self._history:
            raise RuntimeError("nothing to undo: no add_seed(keep_undo=True) since the last march")
        entry = self._history.pop()
        li, ld, lv, ll, ls, log2, snapshot = entry
        if log2 is not None:
            self._dist2[log2[0][::-1]] = log2[1][::-1]
        K.restore(self._dist, self._vd(), self._lab, self._state, li, ld, lv, ll, ls)
        self._seeds = self._seeds[:-1].copy()
        self._seed_h = self._seed_h[:-1].copy()
        self._seed_ball = self._seed_ball[:-1].copy()
        self._last_changed = li
        if snapshot is not None:  # back to the factorised or order-2 single-seed state
            d, v, lab, st, self.factoring, d2, order = snapshot
            self._dist[:], self._vdist[:], self._lab[:], self._state[:] = d, v, lab, st
            if order == 2:
                self.order = 2
                self._dist2 = d2.copy()
            self._last_changed = np.arange(self._dist.shape[0])


def fast_marching(
    metric: Metric,
    seeds,
    *,
    domain=None,
    spacing: float = 1.0,
    factoring: float | None = None,
    stop_value: float | None = None,
    order: int | None = None,
    tiles: bool = False,
) -> Propagation:
    """Geodesic distance map and Voronoi labels of ``seeds`` under a Riemannian metric.

    Solves ``sqrt(∇Uᵀ H(x)⁻¹ ∇U) = 1`` with ``U = 0`` at the seeds (paper eq. 4)
    by Selling-decomposition fast marching (docs/design.md, "Fast marching").

    Parameters
    ----------
    metric : Metric
        SPD tensor field ``H`` of shape ``(n0, n1)``.
    seeds : array_like, shape (k, 2) or (2,)
        Seed points ``(i, j)`` in pixel units; they may lie between pixel
        centres but must lie in ``[0, n0-1] x [0, n1-1]`` and their nearest
        pixel in the domain.
    domain : Domain or bool ndarray, shape (n0, n1), optional
        Pixels that may be entered (a :class:`anigeo.Domain` gives its mask).
        Pixels outside are ``inf`` / label ``-1``.
        Paths are 4-connected at least; a stencil offset whose segment
        crosses an outside pixel is never used (the pixel gets the
        8-neighbour update instead), so walls one pixel thin block too.
    spacing : float
        Physical size ``h`` of a pixel; distances are in these units. Within
        ``[1e-12, 1e12]`` (``anigeo._validate.SPACING_RANGE``).
    factoring : float, optional
        Radius in pixels around the seed where the source factorisation is used
        (the upwind differences are corrected by the exact distance of the
        metric frozen at the seed), which removes most of the first-order error
        caused by the curvature of the fronts near the seed. The correction is
        only consistent where the metric stays close to its value at the seed,
        so the radius shrinks to stay clear (by the longest stencil offset) of
        the nearest pixel whose tensor departs from it by more than
        :data:`FACTORING_METRIC_TOL`; across a jump of the metric at the seed
        nothing is factorised (:attr:`Propagation.factoring_radius` says how
        much was). It applies to a
        single seed only: with several seeds the correction would depend on the
        Voronoi labels, and the result on the order of the seeds, so several
        seeds use the plain scheme (and :meth:`Propagation.add_seed` on a
        factorised propagation first redoes its seed plainly, once). Default
        ``FACTORING_FRACTION * max(n0, n1)`` for one seed; 0 turns it off.
    stop_value : float, optional
        Stop the front at this distance (for pictures of the propagation);
        pixels beyond keep ``inf`` or a tentative value. A number >= 0
        (``inf``, like None, does not stop).
    order : {1, 2}, optional
        Order of the scheme; default :data:`DEFAULT_ORDER` (2) for one seed, 1
        for several. Order 1 is the monotone Selling scheme; order 2 sweeps
        second-order one-sided differences along the offsets in the causal
        order that order 1 found, where the solution is smooth (first order
        near seeds and walls), and costs about 1.3x the time. On a smooth
        varying metric its error falls like ``h²`` instead of ``h``
        (docs/design.md, "Second order"). With several seeds, order 2 is more
        accurate on average but may break the 1-Lipschitz bound next to a
        Voronoi edge, hence the default. The labels are order 1's in both cases.
    tiles : bool
        March many seeds tile by tile, each tile with a halo checked against
        its neighbours (:mod:`anigeo.marching.tiles`; docs/design.md, "Cost"
        in Meshing): less time on large grids, the same distances up to
        round-off, but labels at exact ties (pixels equally far from two
        seeds) may differ from the one-grid march's, and so may local updates
        compared with a full recomputation there. Used with several seeds,
        order 1, no ``stop_value`` and grids of at least
        ``MIN_TILES * TILE²`` pixels; otherwise ignored.

    Returns
    -------
    Propagation
        With ``distance`` (float64, physical units), ``labels`` (int32) and
        ``seeds``; ``add_seed`` / ``undo`` update it locally.

    Raises
    ------
    TypeError, ValueError
        For a bad metric, seeds, domain or spacing; the message names the
        argument and the first offending entry.

    Examples
    --------
    Eigenvalue 4 along ``i`` (``θ = 0``), 1 along ``j``: ``i`` steps cost double.

    >>> import numpy as np
    >>> import anigeo
    >>> metric = anigeo.Metric.from_eigen(0.0, 4.0, 1.0, shape=(41, 41))
    >>> prop = anigeo.fast_marching(metric, [20, 20])
    >>> round(float(prop.distance[20, 30]), 2), round(float(prop.distance[30, 20]), 2)
    (10.0, 20.0)

    A wall with a gap: the front goes around it.

    >>> domain = np.ones((41, 41), bool)
    >>> domain[20, :35] = False
    >>> prop = anigeo.fast_marching(metric.with_anisotropy(0.0), [10, 10], domain=domain)
    >>> bool(prop.distance[30, 10] > 40), bool(np.isinf(prop.distance[20, 10]))
    (True, True)
    """
    metric = instance(metric, Metric, "metric")
    h = grid_spacing(spacing)
    dom = domain_mask(domain, metric.shape)
    pts = grid_points(seeds, metric.shape, domain=dom)
    if factoring is None:
        factoring = FACTORING_FRACTION * max(metric.shape) if pts.shape[0] == 1 else 0.0
    try:
        factoring = float(factoring)
    except (TypeError, ValueError):
        raise TypeError(f"factoring must be a radius in pixels, got {factoring!r}") from None
    if not (factoring >= 0):
        raise ValueError(f"factoring must be a radius >= 0 in pixels, got {factoring!r}")
    if factoring > 0 and pts.shape[0] > 1:
        raise ValueError("factoring applies to a single seed; pass factoring=0 with several seeds")
    stop = np.inf
    if stop_value is not None:
        stop = positive_number(stop_value, "stop_value", allow_zero=True, allow_inf=True)
    defaulted = order is None
    if order is None:
        order = DEFAULT_ORDER if pts.shape[0] == 1 else 1
    if isinstance(order, bool) or order not in (1, 2):
        raise ValueError(f"order must be 1 or 2, got {order!r}")
    if not isinstance(tiles, (bool, np.bool_)):
        raise TypeError(f"tiles must be True or False, got {tiles!r}")
    stencil = get_stencil(metric, dom, h)
    prop = Propagation(metric, dom, h, stencil, factoring, int(order), order_default=defaulted)
    prop._run_full(pts, stop, tiles=bool(tiles))
    return prop
