"""A full propagation from many seeds, marched tile by tile, each tile's halo checked.

docs/design.md, "Full propagations" (tiled). With thousands of seeds (the
mesher's packed start) a march's cost per pixel is set by the size of the
region it marches at once, not by the number of seeds: each pop reads the
pool entries and slot rows of fronts spread over the whole grid, out of
cache (on case c of ``benchmarks/meshing_scaling.py`` at s = 4, 1,690 ns
per pixel on the 1601² grid against 363-625 on tiles of 128²-400²).

So the grid is cut into ``TILE x TILE`` tiles; each is marched by
:func:`._full_kernels.march_full` on its own pixels plus a halo of
``HALO`` pixels, with the start entries that fall there, and only its own
pixels are written back (tiles run in threads: they are independent). The
crop's outer ring, as wide as the longest stencil offset, is made a wall
where the crop cuts the grid, so that no stencil reads past it. A tile's
march holds the scheme's values where everything they depend on lies in its
region; the check is that its values within a stencil's reach of the tile
agree with the neighbouring tiles' own there. The distance ``U`` of a pixel
depends on its neighbours' ``U`` only (not on their labels), so when every
tile passes, every pixel satisfies the scheme with its neighbours and the
whole is its unique fixed point: the one-grid march's distances, up to the
order of a sum. A tile that fails is marched again with its halo doubled,
and its neighbours checked again. Labels and per-label distances at exact
ties (two seeds at the same distance) follow the order of pops, which the
tiles do not share with the one-grid march, and may differ there.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit

from . import _full_kernels as FK
from ._scheme import OUTSIDE, STATUS

#: Side of a tile, pixels: the cost per pixel rises with the region marched
#: at once (363 ns/px on 128², 558 on 256², 625 on 400² tiles of case c's
#: start, 1,690 on its whole 1601² grid), the halo's share falls with it.
TILE = 256

#: Halo around each tile, pixels (at least twice the wall ring). Exactness does
#: not depend on it, only how many tiles are marched again with a wider one:
#: 4 of 49 on case c's start at s = 4, 2 of 169 at s = 8.
HALO = 32

#: Grids with fewer pixels than this many tiles march in one piece.
MIN_TILES = 4

#: Threads marching tiles at once (the tiles are independent).
THREADS = min(4, os.cpu_count() or 1)

_E_I64 = np.empty(0, dtype=np.int64)


@njit(cache=True)
def tile_entries(pix, n0, n1, tile, halo):
    """Start entries of each tile's region (the tile and its halo), in their order.

    ``pix`` (m,) are linear pixel indices of the start entries. Returns
    ``(ptr, idx)``: the entries of region ``r = ti * nt1 + tj`` are
    ``idx[ptr[r] : ptr[r + 1]]`` (ascending, so in the entries' order); an
    entry within ``halo`` of a tile's border belongs to up to four regions.
    """
    nt0 = -(-n0 // tile)
    nt1 = -(-n1 // tile)
    cnt = np.zeros(nt0 * nt1 + 1, dtype=np.int64)
    for t in range(pix.shape[0]):
        i = pix[t] // n1
        j = pix[t] - i * n1
        for ti in range(max((i - halo) // tile, 0), min((i + halo) // tile, nt0 - 1) + 1):
            for tj in range(max((j - halo) // tile, 0), min((j + halo) // tile, nt1 - 1) + 1):
                cnt[ti * nt1 + tj + 1] += 1
    for r in range(nt0 * nt1):
        cnt[r + 1] += cnt[r]
    idx = np.empty(cnt[nt0 * nt1], dtype=np.int64)
    fill = cnt[:-1].copy()
    for t in range(pix.shape[0]):
        i = pix[t] // n1
        j = pix[t] - i * n1
        for ti in range(max((i - halo) // tile, 0), min((i + halo) // tile, nt0 - 1) + 1):
            for tj in range(max((j - halo) // tile, 0), min((j + halo) // tile, nt1 - 1) + 1):
                r = ti * nt1 + tj
                idx[fill[r]] = t
                fill[r] += 1
    return cnt, idx


def _crop(a, stride, n0, n1, rows, cols):
    """Pixels ``rows x cols`` of a per-pixel array (shape ``(n0 n1, ...)``), or ``a`` if shared."""
    if stride == 0 or a.shape[0] != n0 * n1:
        return a
    return np.ascontiguousarray(a.reshape((n0, n1) + a.shape[1:])[rows, cols]).reshape(
        (-1,) + a.shape[1:]
    )


def _wall_ring(state, ring: int, top: bool, bottom: bool, left: bool, right: bool) -> None:
    """Make the ``ring`` outer rows and columns of a crop's states OUTSIDE where it is cut."""
    keep = np.uint8(~STATUS & 0xFF)
    for sl in (
        (slice(0, ring), slice(None)) if top else None,
        (slice(state.shape[0] - ring, None), slice(None)) if bottom else None,
        (slice(None), slice(0, ring)) if left else None,
        (slice(None), slice(state.shape[1] - ring, None)) if right else None,
    ):
        if sl is not None:
            state[sl] = (state[sl] & keep) | np.uint8(OUTSIDE)


def tiled_possible(prop, stop_value: float) -> bool:
    """Whether :func:`march_tiled` applies: several seeds, order 1, no stop, no CSR table."""
    n0, n1 = prop.shape
    st = prop._stencil
    return (
        prop.n_seeds > 1
        and prop.order == 1
        and prop.factoring == 0
        and np.isinf(stop_value)
        and st.rmask.shape[0] > 0
        and n0 * n1 >= MIN_TILES * TILE * TILE
    )


def march_tiled(prop, pix, val, lab) -> int:
    """Full propagation of ``prop`` from its start entries, tile by tile, halos checked.

    ``pix, val, lab`` (m,) are the start entries as :meth:`Propagation._seed_start`
    gives them. Fills ``prop``'s distances, per-label distances, labels and
    states as :meth:`Propagation._march_full` would (see the module
    docstring for what may differ); returns the number of tile marches run.
    """
    tile = TILE
    n0, n1 = prop.shape
    st = prop._stencil
    # A pixel's stencil reads up to ``ring`` pixels away, unchecked unless the
    # pixel is FALLBACK (the grid's border is): inside a crop the outer ring is
    # made a wall, never marched, so the reads stay in the crop and count nothing.
    ring = int(np.ceil(st.reach))
    halo = max(HALO, 2 * ring)
    # Every pixel is written by its own tile: no fill (fresh memory is slow to touch).
    prop._vdist = np.empty(n0 * n1)
    nt0, nt1 = -(-n0 // tile), -(-n1 // tile)
    ptr, idx = tile_entries(pix, n0, n1, tile, halo)
    # The tiles' halos overlap pixels already written back: crop the fresh states.
    state0 = prop._state.copy()
    pi, pj = pix // n1, pix % n1
    halos = np.full((nt0, nt1), halo, dtype=np.int64)
    # The largest regions first, so that the threads end together.
    tiles = sorted(
        ((ti, tj) for ti in range(nt0) for tj in range(nt1)),
        key=lambda t: -_area(_region(t[0], t[1], tile, halo, n0, n1)),
    )

    def run(t):
        e = idx[ptr[t[0] * nt1 + t[1]] : ptr[t[0] * nt1 + t[1] + 1]]
        return _march_tile(prop, state0, t[0], t[1], tile, halo, ring, pi, pj, e, val, lab)

    # Tiles write disjoint pixels and march_full releases the GIL: threads.
    workers = min(THREADS, len(tiles))
    if workers > 1:
        with ThreadPoolExecutor(workers) as pool:
            seen = dict(zip(tiles, pool.map(run, tiles), strict=True))
    else:
        seen = {t: run(t) for t in tiles}
    runs = len(tiles)
    # A tile's values are the scheme's where its halo's values next to it are
    # the neighbours' own: then every tile satisfies the scheme with its
    # neighbours, and the whole is the one fixed point. Else the halo doubles.
    check = set(seen)
    dist = prop._dist.reshape(n0, n1)
    while check:
        redo = []
        for t in sorted(check):
            bounds, tdist = seen[t]
            if not _halo_agrees(bounds, tdist, dist, ring):
                redo.append(t)
        check = set()
        for ti, tj in redo:
            halos[ti, tj] *= 2
            h = int(halos[ti, tj])
            _, _, _, _, r0, r1, c0, c1 = _region(ti, tj, tile, h, n0, n1)
            e = np.flatnonzero((pi >= r0) & (pi < r1) & (pj >= c0) & (pj < c1))
            seen[ti, tj] = _march_tile(prop, state0, ti, tj, tile, h, ring, pi, pj, e, val, lab)
            runs += 1
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    if 0 <= ti + di < nt0 and 0 <= tj + dj < nt1:
                        check.add((ti + di, tj + dj))
    return runs


def _region(ti, tj, tile, halo, n0, n1):
    """``(i0, i1, j0, j1, r0, r1, c0, c1)``: tile ``(ti, tj)``'s rows and columns, its region's."""
    i0, j0 = ti * tile, tj * tile
    i1, j1 = min(i0 + tile, n0), min(j0 + tile, n1)
    r0, r1 = max(i0 - halo, 0), min(i1 + halo, n0)
    return i0, i1, j0, j1, r0, r1, max(j0 - halo, 0), min(j1 + halo, n1)


def _area(bounds) -> int:
    """Pixels of a region given by :func:`_region`'s bounds."""
    return (bounds[5] - bounds[4]) * (bounds[7] - bounds[6])


def _march_tile(prop, state0, ti, tj, tile, halo, ring, pi, pj, e, val, lab):
    """March tile ``(ti, tj)`` with its halo from start entries ``e``; write its own pixels.

    Returns ``((i0, i1, j0, j1, r0, r1, c0, c1), tdist)``: the tile, its
    region and the region's distances, shape ``(r1 - r0, c1 - c0)``.
    """
    n0, n1 = prop.shape
    offsets, ostride, weights, wstride, rmask, rtab, rptr, rent, blocked, bstride = (
        prop._stencil.march_args()
    )
    bounds = _region(ti, tj, tile, halo, n0, n1)
    i0, i1, j0, j1, r0, r1, c0, c1 = bounds
    rows, cols = slice(r0, r1), slice(c0, c1)
    m0, m1 = r1 - r0, c1 - c0
    tdist = np.full(m0 * m1, np.inf)
    tvd = np.full(m0 * m1, np.inf)
    tlab = np.full(m0 * m1, -1, dtype=np.int32)
    # A copy even when the region is the whole grid (the march writes it).
    tstate = state0.reshape(n0, n1)[rows, cols].copy().reshape(-1)
    _wall_ring(tstate.reshape(m0, m1), ring, r0 > 0, r1 < n0, c0 > 0, c1 < n1)
    tslot = np.full(m0 * m1, -1, dtype=prop._pos.dtype)
    FK.march_full(
        m0,
        m1,
        tdist,
        tvd,
        tlab,
        tstate,
        tslot,
        _crop(offsets, ostride, n0, n1, rows, cols),
        ostride,
        _crop(weights, wstride, n0, n1, rows, cols),
        wstride,
        _crop(rmask, 1, n0, n1, rows, cols),
        rtab,
        rptr,
        rent,
        _crop(blocked, bstride, n0, n1, rows, cols),
        bstride,
        (pi[e] - r0) * m1 + (pj[e] - c0),
        val[e],
        lab[e],
        np.inf,
        prop._seeds,
        prop._seed_h,
        prop.spacing,
        prop._factored_r2(),
        True,
        _E_I64,
    )
    own = (slice(i0 - r0, i1 - r0), slice(j0 - c0, j1 - c0))
    for src, dst in (
        (tdist, prop._dist),
        (tvd, prop._vdist),
        (tlab, prop._lab),
        (tstate, prop._state),
    ):
        dst.reshape(n0, n1)[i0:i1, j0:j1] = src.reshape(m0, m1)[own]
    return bounds, tdist.reshape(m0, m1)


def _halo_agrees(bounds, tdist, dist, ring) -> bool:
    """Whether a tile's region holds the neighbours' own distances within ``ring`` of it."""
    i0, i1, j0, j1, r0, r1, c0, c1 = bounds
    n0, n1 = dist.shape
    a0, a1 = max(i0 - ring, 0), min(i1 + ring, n0)
    b0, b1 = max(j0 - ring, 0), min(j1 + ring, n1)
    mine = tdist[a0 - r0 : a1 - r0, b0 - c0 : b1 - c0]
    theirs = dist[a0:a1, b0:b1]
    fin = np.isfinite(theirs)
    if not np.array_equal(fin, np.isfinite(mine)):
        return False
    d = np.abs(mine[fin] - theirs[fin])
    return bool((d <= 1e-12 * np.maximum(theirs[fin], 1.0)).all())
