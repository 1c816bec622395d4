"""Farthest point sampling with local fast-marching updates (paper §2 and §4).

Each new seed is put where the distance to the current seeds is largest, and
inserted with :meth:`Propagation.add_seed`, which re-marches only the new
cell. Finding the farthest point must not cost a pass over the grid per seed
either: the largest distance is kept per block of 32x32 pixels, and after an
insertion only the blocks holding changed pixels are rescanned (distances only
decrease). With ``candidates="vertex"`` the Voronoi diagram is kept up to date
incrementally instead and the candidates are its vertices.
"""

from __future__ import annotations

import numbers

import numpy as np

from . import _voronoi_kernels as VK
from .fast_marching import Propagation, check_domain, check_metric, check_points, fast_marching
from .metric import Metric

__all__ = ["farthest_point_sampling"]

_BLOCK = 32


class _FarthestPixel:
    """Largest distance over the domain, maintained per block under decreasing updates.

    Unreached domain pixels count as infinitely far, so that every connected
    part of the domain gets a seed.
    """

    def __init__(self, prop: Propagation):
        n0, n1 = prop.shape
        self.n1 = n1
        self.nb1 = -(-n1 // _BLOCK)
        nb = -(-n0 // _BLOCK) * self.nb1
        self.inside = (
            np.ones(n0 * n1, bool) if prop.domain is None else np.ascontiguousarray(prop.domain)
        ).ravel()
        self.bmax = np.empty(nb)
        self.barg = np.empty(nb, np.int64)
        self.mark = np.zeros(nb, np.uint8)
        self.buf = np.empty(nb, np.int64)
        self.prop = prop
        self._refresh(np.arange(nb))

    def _distance(self) -> np.ndarray:
        # Unreached pixels are inf already; pixels outside the domain are skipped.
        return self.prop.distance.reshape(-1)

    def update(self, changed: np.ndarray):
        if changed.size == 0:
            return
        n1 = self.prop.shape[1]
        m = VK.touched_blocks(n1, changed, _BLOCK, self.nb1, self.mark, self.buf)
        self._refresh(self.buf[:m])

    def _refresh(self, blocks: np.ndarray):
        """Recompute the maximum and its pixel for the given blocks."""
        n0, n1 = self.prop.shape
        VK.block_max(
            n0, n1, self._distance(), self.inside, _BLOCK, self.nb1, blocks, self.bmax, self.barg
        )

    def best(self) -> tuple[float, tuple[int, int]]:
        b = int(np.argmax(self.bmax))
        p = int(self.barg[b])
        if p < 0:
            return -np.inf, (-1, -1)
        return float(self.bmax[b]), divmod(p, self.n1)


def _default_start(shape, domain) -> np.ndarray:
    """The grid centre, or the domain pixel nearest to it."""
    c = np.array([(shape[0] - 1) / 2.0, (shape[1] - 1) / 2.0])
    if domain is None:
        return np.rint(c)[None, :]
    ii, jj = np.nonzero(domain)
    k = int(np.argmin((ii - c[0]) ** 2 + (jj - c[1]) ** 2))
    return np.array([[ii[k], jj[k]]], dtype=float)


def _vertex_candidate(cache, prop) -> tuple[float, np.ndarray | None]:
    """Largest distance among Voronoi vertices and boundary double points."""
    best_u, best_x = -np.inf, None
    for store in (cache.verts, cache.bedges):
        if store.best_idx.size:
            vals = store.val[store.best_idx]
            k = int(np.argmax(vals))
            if vals[k] > best_u:
                r = store.best_idx[k]
                best_u, best_x = float(vals[k]), np.array([store.pi[r], store.pj[r]])
    if best_x is None:
        return best_u, None
    # The vertex lies in a 2x2 block that may straddle the domain border: use a
    # block pixel inside the domain when its nearest pixel is outside.
    near = np.rint(best_x).astype(int)
    if prop.domain is not None and not prop.domain[near[0], near[1]]:
        i0, j0 = np.floor(best_x).astype(int)
        blk = [
            (i, j)
            for i in (i0, i0 + 1)
            for j in (j0, j0 + 1)
            if 0 <= i < prop.shape[0] and 0 <= j < prop.shape[1] and prop.domain[i, j]
        ]
        if not blk:
            return best_u, None
        best_x = np.array(max(blk, key=lambda q: prop.distance[q]), dtype=float)
    return best_u, best_x


def farthest_point_sampling(
    metric: Metric,
    count: int | None = None,
    *,
    max_distance: float | None = None,
    domain=None,
    start=None,
    spacing: float = 1.0,
    candidates: str = "pixel",
    progress: bool = False,
) -> Propagation:
    """Seeds placed one at a time at the point farthest from the previous ones.

    Parameters
    ----------
    metric : Metric
    count : int, optional
        Total number of seeds (including ``start``).
    max_distance : float, optional
        Stop once the largest distance is ≤ this (physical units; the paper's
        ``U*``). At least one of ``count`` and ``max_distance`` is required.
    domain : bool ndarray, shape (n0, n1), optional
    start : array_like, shape (2,) or (k, 2), optional
        First seed(s), pixel units. Default: the grid centre (or the domain
        pixel nearest to it).
    spacing : float
        Physical pixel size.
    candidates : {"pixel", "vertex"}
        ``"pixel"``: the pixel of largest distance (the authors' toolbox).
        ``"vertex"``: the Voronoi vertex or boundary double point of largest
        distance (the paper's meshing variant; the diagram is updated
        incrementally), the farthest pixel while there is none. Unreached domain
        pixels (another connected part) are always taken first.
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    Propagation
        With the sampled seeds in insertion order; each insertion was a local
        update (``add_seed(..., keep_undo=False)``), so it holds no undo history.

    Raises
    ------
    TypeError, ValueError
        For bad arguments; the message names the argument.
    """
    if candidates not in ("pixel", "vertex"):
        raise ValueError(f"candidates must be 'pixel' or 'vertex', got {candidates!r}")
    if count is None and max_distance is None:
        raise ValueError("give count or max_distance (or both) to know when to stop")
    if count is not None:
        if isinstance(count, bool) or not isinstance(count, numbers.Integral):
            raise TypeError(f"count must be an integer, got {count!r}")
        if count < 1:
            raise ValueError(f"count must be >= 1, got {count}")
    if max_distance is not None:
        try:
            max_distance = float(max_distance)
        except (TypeError, ValueError):
            raise TypeError(f"max_distance must be a number, got {max_distance!r}") from None
        if not np.isfinite(max_distance) or max_distance <= 0:
            raise ValueError(f"max_distance must be a positive finite number, got {max_distance}")
    metric = check_metric(metric)
    dom = check_domain(domain, metric.shape)
    pts = _default_start(metric.shape, dom) if start is None else start
    pts = check_points(pts, metric.shape, dom, name="start")
    if count is not None and pts.shape[0] > count:
        raise ValueError(f"start has {pts.shape[0]} points, more than count={count}")
    prop = fast_marching(metric, pts, domain=dom, spacing=spacing)

    from tqdm import tqdm

    far = _FarthestPixel(prop)
    cache = None
    if candidates == "vertex":
        from .voronoi import _cache_of

        cache = _cache_of(prop)
    bar = tqdm(
        total=count,
        initial=prop.n_seeds,
        disable=not progress,
        desc="farthest point sampling",
        unit="seed",
    )
    try:
        while count is None or prop.n_seeds < count:
            u, (pi, pj) = far.best()
            point = None
            if cache is not None and np.isfinite(u):
                vu, vx = _vertex_candidate(cache, prop)
                if vx is not None:
                    u, point = vu, vx
            if point is None:
                if pi < 0:
                    break
                point = np.array([pi, pj], dtype=float)
            if not u > 0:  # every domain pixel is a seed
                break
            if max_distance is not None and u <= max_distance:
                break
            prop.add_seed(point, keep_undo=False)
            changed = prop.changed_pixels()
            far.update(changed)
            if cache is not None:
                cache.sync(prop, changed)
            bar.update(1)
    finally:
        bar.close()
    return prop
