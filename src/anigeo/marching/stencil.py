"""Selling stencils of a metric on a domain, built once and shared.

See docs/design.md, "Selling decomposition".

:class:`Stencil` holds, per pixel, the obtuse superbase of ``D = H⁻¹`` and
Selling's weights, the state bits and wall flags of :mod:`._stencil_kernels`,
and the reverse table the march reads; :func:`get_stencil` caches one per
(metric, domain, spacing).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from ..metric import Metric
from . import _order2_kernels as O2
from . import _stencil_kernels as SK

__all__ = ["Stencil", "get_stencil", "clear_stencil_cache"]


@dataclass(eq=False)
class Stencil:
    """Selling stencils of a metric on a domain, with the reverse-neighbour table.

    Built once per (metric, domain, spacing) and shared by every propagation on
    them. When all pixels share the same offsets (isotropic and constant
    metrics) a single stencil is stored and the reverse table is that stencil;
    otherwise 18 bytes per pixel for the stencils and, for the reverse table,
    a 64-bit mask per pixel over the distinct offsets ``rtab`` when there are
    at most 64 of them (smooth metrics), else CSR (about 4 + 2·6 bytes per
    pixel). docs/design.md, "Dijkstra ordering and reverse table".
    """

    shape: tuple[int, int]
    spacing: float
    offsets: np.ndarray  # int8 (n or 1, 3, 2)
    weights: np.ndarray  # float32 (n or 1, 3), rho_k / h^2
    state0: np.ndarray  # uint8 (n,), FAR / OUTSIDE, FALLBACK and NEARFB bits
    rmask: np.ndarray  # uint64 (n,) bit b: y = x + rtab[b] reads x; (1,) when shared; (0,): CSR
    rtab: np.ndarray  # int8 (m, 2) the offsets y - x the bits stand for
    rptr: np.ndarray  # int32 (n + 1,) CSR row pointers when rmask is empty, else (0,)
    rent: np.ndarray  # int8 (nnz, 2) CSR entries y - x when rmask is empty
    shared: bool
    blocked: np.ndarray  # uint8 (n,) offsets crossing a wall, bit 2k + s; (1,) zero if none

    @property
    def bstride(self) -> int:
        return 0 if self.blocked.shape[0] == 1 else 1

    @property
    def ostride(self) -> int:
        return 0 if self.offsets.shape[0] == 1 else 1

    @property
    def wstride(self) -> int:
        return 0 if self.weights.shape[0] == 1 else 1

    @classmethod
    def build(cls, metric: Metric, domain: np.ndarray | None, spacing: float) -> Stencil:
        n0, n1 = metric.shape
        n = n0 * n1
        offsets = np.empty((n, 3, 2), dtype=np.int8)
        # float32 weights: a 6e-8 relative change of the metric, far below the
        # scheme's error, for 12 bytes per pixel less.
        weights = np.empty((n, 3), dtype=np.float32)
        status = np.empty(n, dtype=np.int8)
        SK.build_stencils(
            metric.h00.ravel(),
            metric.h01.ravel(),
            metric.h11.ravel(),
            spacing,
            offsets,
            weights,
            status,
        )
        bad = np.flatnonzero(status)
        if bad.size:
            idx = tuple(int(v) for v in np.unravel_index(bad[0], metric.shape))
            why = (
                "is too anisotropic for the Selling stencil (offsets longer than 127 px)"
                if status[bad[0]] == 1
                else "is too badly conditioned: its Selling decomposition misses H⁻¹"
            )
            raise ValueError(f"metric at pixel {idx} {why}")
        shared = bool(SK.all_offsets_equal(offsets))
        if shared:
            offsets = offsets[:1].copy()
            if (weights == weights[0]).all():
                weights = weights[:1].copy()
        inside = np.ones(n, dtype=bool) if domain is None else domain.ravel()
        walls = domain is not None and not inside.all()
        blocked = np.empty(n, np.uint8)
        st = cls(
            (n0, n1), spacing, offsets, weights, np.empty(n, np.uint8), None, None, None, None,
            shared, blocked,
        )  # fmt: skip
        if shared:
            # The common stencil is symmetric, so it is its own reverse.
            o = offsets[0].astype(np.int64)
            st.rtab = np.concatenate([o, -o]).astype(np.int8)
        else:
            st.rtab = SK.reverse_offsets(offsets, weights)
        nblocked = SK.init_state(
            n0, n1, inside, offsets, st.ostride, weights, st.wstride, st.state0, blocked,
            SK.offset_reach(st.rtab),
        )  # fmt: skip
        if nblocked == 0:
            st.blocked = np.zeros(1, np.uint8)
        if shared:
            st.rmask = np.full(1, 63, dtype=np.uint64)
            st.rptr, st.rent = np.zeros(0, np.int32), np.empty((0, 2), np.int8)
        else:
            if st.rtab.shape[0] > 64 and 6 * n >= 2**31:
                raise ValueError(f"grid {metric.shape} is too large for the reverse table")
            st.rmask, st.rptr, st.rent = SK.build_reverse(
                n0, n1, st.offsets, st.weights, st.state0, st.blocked, st.bstride, st.rtab, walls
            )
        return st

    @property
    def kernel_args(self) -> tuple:
        """``(offsets, ostride, weights, wstride, blocked, bstride)``, as the kernels take them."""
        return (
            self.offsets,
            self.ostride,
            self.weights,
            self.wstride,
            self.blocked,
            self.bstride,
        )

    def march_args(self) -> tuple:
        """``(offsets, ostride, weights, wstride, rmask, rtab, rptr, rent, blocked, bstride)``,
        as both march kernels take them."""
        return (
            self.offsets,
            self.ostride,
            self.weights,
            self.wstride,
            *self.reverse_args,
            self.blocked,
            self.bstride,
        )

    @property
    def reverse_args(self) -> tuple:
        """``(rmask, rtab, rptr, rent)``: the reverse table (:func:`._scheme._rev_start`)."""
        return (self.rmask, self.rtab, self.rptr, self.rent)

    @property
    def reach(self) -> float:
        """Length in pixels of the longest stencil offset (computed once)."""
        if not hasattr(self, "_reach"):
            # A kernel, not numpy: float copies of the offsets took 120 bytes per pixel.
            self._reach = float(np.sqrt(SK.longest_offset2(self.offsets)))
        return self._reach

    @property
    def order2_mask(self) -> np.ndarray:
        """uint8 (n,): the second-order terms each pixel may use (built on first use)."""
        if not hasattr(self, "_order2_mask"):
            n0, n1 = self.shape
            mask = np.empty(n0 * n1, np.uint8)
            O2.second_order_mask(
                n0,
                n1,
                self.offsets,
                self.ostride,
                self.weights,
                self.wstride,
                self.state0,
                self.blocked,
                self.bstride,
                mask,
            )
            self._order2_mask = mask
        return self._order2_mask

    @property
    def nbytes(self) -> int:
        return sum(
            a.nbytes
            for a in (self.offsets, self.weights, self.state0, self.blocked, *self.reverse_args)
        )


_STENCIL_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def get_stencil(metric: Metric, domain: np.ndarray | None, spacing: float) -> Stencil:
    """The cached :class:`Stencil` of ``(metric, domain, spacing)``, built on first use."""
    key = (spacing, None if domain is None else hash(np.packbits(domain).tobytes()))
    per_metric = _STENCIL_CACHE.setdefault(metric, {})
    st = per_metric.get(key)
    if st is None:
        st = Stencil.build(metric, domain, spacing)
        if len(per_metric) >= 2:  # bound memory: keep the two latest domains
            per_metric.pop(next(iter(per_metric)))
        per_metric[key] = st
    return st


def clear_stencil_cache() -> None:
    """Forget every cached stencil (benchmarks use it to time stencil construction)."""
    _STENCIL_CACHE.clear()
