"""Farthest point sampling with local fast-marching updates (paper §2 and §4).

Each new seed is put where the distance to the current seeds is largest, and
inserted with :meth:`Propagation.add_seed`, which re-marches only the new
cell. Finding the farthest point must not cost a pass over the grid per seed
either: the largest distance is kept per block of 32x32 pixels, and after an
insertion only the blocks holding changed pixels are rescanned (distances only
decrease). With ``candidates="vertex"`` the Voronoi diagram is kept up to date
incrementally instead and the candidates are its vertices.

Seeds own distinct pixels and keep half a pixel apart: the marching cannot
tell apart two seeds inside one pixel (their cells would share its value), so
a second seed there would be a duplicate in all but name; the number of seeds
a domain can take is its number of pixels.

See docs/design.md, "Farthest point sampling".
"""

from __future__ import annotations

import numbers

import numpy as np

from .._validate import domain_mask, grid_points, instance, positive_number
from ..marching.propagation import Propagation, fast_marching
from ..metric import Metric
from . import _kernels as VK

__all__ = ["farthest_point_sampling"]

_BLOCK = 32

#: Smallest distance between two seeds of a sampling, pixels. Seeds also lie in
#: distinct pixels; a free pixel centre is always this far from every seed.
MIN_SEED_GAP = 0.5


class _FarthestPixel:
    """Largest distance over the free pixels, maintained per block under decreasing updates.

    A pixel is free while it is in the domain and no seed has it as nearest
    pixel. Unreached domain pixels count as infinitely far, so that every
    connected part of the domain gets a seed.
    """

    def __init__(self, prop: Propagation):
        n0, n1 = prop.shape
        self.n1 = n1
        self.nb1 = -(-n1 // _BLOCK)
        nb = -(-n0 // _BLOCK) * self.nb1
        # A copy: taking pixels must not write into the propagation's domain.
        inside = np.ones(n0 * n1, bool) if prop.domain is None else prop.domain.ravel()
        self.free = inside.copy()
        # The seed owning each pixel, by position (nan: none), for the gap test.
        self.seed_at = np.full((n0 * n1, 2), np.nan)
        own = _seed_pixels(prop.seeds, n1)
        self.free[own] = False
        self.seed_at[own] = prop.seeds
        self.bmax = np.empty(nb)
        self.barg = np.empty(nb, np.int64)
        self.mark = np.zeros(nb, np.uint8)
        self.buf = np.empty(nb, np.int64)
        self.prop = prop
        self._refresh(np.arange(nb))

    def _distance(self) -> np.ndarray:
        # Unreached pixels are inf already; pixels outside the domain are skipped.
        return self.prop.distance.reshape(-1)

    @property
    def n_free(self) -> int:
        return int(np.count_nonzero(self.free))

    def take(self, point: np.ndarray):
        """Mark the nearest pixel of a new seed as owned and rescan its block."""
        p = int(_seed_pixels(point[None], self.n1)[0])
        self.free[p] = False
        self.seed_at[p] = point
        i, j = divmod(p, self.n1)
        self._refresh(np.array([(i // _BLOCK) * self.nb1 + j // _BLOCK], np.int64))

    def clear(self, points: np.ndarray) -> np.ndarray:
        """Whether each point ``(k, 2)`` has a free nearest pixel and no seed within the gap."""
        n0, n1 = self.prop.shape
        near = np.rint(points).astype(np.int64)
        ok = self.free[near[:, 0] * n1 + near[:, 1]]
        # A seed closer than the gap lies in one of the 3x3 pixels around.
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                i = np.clip(near[:, 0] + di, 0, n0 - 1)
                j = np.clip(near[:, 1] + dj, 0, n1 - 1)
                d = np.hypot(*(self.seed_at[i * n1 + j] - points).T)
                ok &= ~(d < MIN_SEED_GAP)  # nan (no seed there) passes
        return ok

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
            n0, n1, self._distance(), self.free, _BLOCK, self.nb1, blocks, self.bmax, self.barg
        )

    def best(self) -> tuple[float, tuple[int, int]]:
        b = int(np.argmax(self.bmax))
        p = int(self.barg[b])
        if p < 0:
            return -np.inf, (-1, -1)
        return float(self.bmax[b]), divmod(p, self.n1)


def _seed_pixels(points: np.ndarray, n1: int) -> np.ndarray:
    """Linear index of the nearest pixel of each point ``(k, 2)``."""
    near = np.rint(points).astype(np.int64)
    return near[:, 0] * n1 + near[:, 1]


def _check_apart(pts: np.ndarray, n1: int) -> None:
    """Reject start points that share a nearest pixel or lie closer than the gap."""
    if pts.shape[0] < 2:
        return
    from scipy.spatial import cKDTree

    own = _seed_pixels(pts, n1)
    _, first, inv = np.unique(own, return_index=True, return_inverse=True)
    dup = np.flatnonzero(first[inv] != np.arange(len(pts)))
    if dup.size:
        b = int(dup[0])
        a = int(first[inv[b]])
    else:
        gap, nb = cKDTree(pts).query(pts, k=2)
        b = int(np.argmin(gap[:, 1]))
        if gap[b, 1] >= MIN_SEED_GAP:
            return
        a = int(nb[b, 1])
        a, b = min(a, b), max(a, b)
    raise ValueError(
        f"start[{b}] = ({pts[b, 0]:g}, {pts[b, 1]:g}) is {np.hypot(*(pts[b] - pts[a])):.3g} px "
        f"from start[{a}] = ({pts[a, 0]:g}, {pts[a, 1]:g}): seeds must lie in distinct "
        f"pixels, at least {MIN_SEED_GAP} px apart"
    )


def _default_start(shape, domain) -> np.ndarray:
    """The grid centre, or the domain pixel nearest to it."""
    c = np.array([(shape[0] - 1) / 2.0, (shape[1] - 1) / 2.0])
    if domain is None:
        return np.rint(c)[None, :]
    ii, jj = np.nonzero(domain)
    k = int(np.argmin((ii - c[0]) ** 2 + (jj - c[1]) ** 2))
    return np.array([[ii[k], jj[k]]], dtype=float)


def _vertex_candidate(cache, prop, far) -> tuple[float, np.ndarray | None]:
    """Largest distance among Voronoi vertices and boundary double points, kept apart.

    A candidate whose nearest pixel is outside the domain (it lies in a 2x2
    block straddling the border) or already owned by a seed, or that lies
    within :data:`MIN_SEED_GAP` of a seed, is replaced by the free domain pixel
    of largest distance in its 2x2 block, or skipped if that block has none.
    """
    vals, pos = [], []
    for store in (cache.verts, cache.bedges):
        b = store.best_idx
        if b.size:
            vals.append(store.val[b])
            pos.append(np.stack([store.pi[b], store.pj[b]], axis=-1))
    if not vals:
        return -np.inf, None
    vals, pos = np.concatenate(vals), np.concatenate(pos)
    n0, n1 = prop.shape
    k = int(np.argmax(vals))
    if far.clear(pos[k : k + 1])[0]:  # the usual case: no per-candidate work
        return float(vals[k]), pos[k]
    # The 2x2 block of every candidate, its free pixels and their distances.
    i0, j0 = np.floor(pos[:, 0]).astype(np.int64), np.floor(pos[:, 1]).astype(np.int64)
    bi = np.clip(np.stack([i0, i0, i0 + 1, i0 + 1], axis=1), 0, n0 - 1)
    bj = np.clip(np.stack([j0, j0 + 1, j0, j0 + 1], axis=1), 0, n1 - 1)
    flat = bi * n1 + bj
    u = np.where(far.free[flat], prop.distance.reshape(-1)[flat], -np.inf)
    own = far.clear(pos)
    ok = own | (u > -np.inf).any(axis=1)
    if not ok.any():
        return -np.inf, None
    k = int(np.argmax(np.where(ok, vals, -np.inf)))
    if own[k]:
        return float(vals[k]), pos[k]
    c = int(np.argmax(u[k]))
    return float(vals[k]), np.array([bi[k, c], bj[k, c]], dtype=float)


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
        Total number of seeds (including ``start``), returned exactly. At most
        the number of domain pixels (seeds lie in distinct pixels, see Notes).
    max_distance : float, optional
        Stop once the largest distance is ≤ this (physical units; the paper's
        ``U*``). At least one of ``count`` and ``max_distance`` is required.
    domain : Domain or bool ndarray, shape (n0, n1), optional
        Where seeds may go (a :class:`anigeo.Domain` gives its mask).
    start : array_like, shape (2,) or (k, 2), optional
        First seed(s), pixel units, with distinct nearest pixels. Default: the
        grid centre (or the domain pixel nearest to it).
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
        For bad arguments; the message names the argument. ValueError when
        ``count`` exceeds the number of domain pixels, or when two ``start``
        points share a nearest pixel.

    Notes
    -----
    No two seeds have the same nearest pixel, and no two are closer than
    ``MIN_SEED_GAP`` (half a pixel): the marching gives all points of a pixel
    one value, so a second seed there could not get a cell of its own. A
    vertex candidate that breaks the rule gives way to the free pixel of
    largest distance among the four around it, or to the next candidate; a
    free pixel centre always keeps the gap, so ``count`` up to the number of
    domain pixels is always reached. In pixel mode seeds are at least one pixel
    apart.

    Examples
    --------
    >>> import numpy as np
    >>> import anigeo
    >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
    >>> prop = anigeo.farthest_point_sampling(metric, 10)
    >>> prop.n_seeds, prop.seeds[:3].tolist()  # the centre, then the corners
    (10, [[20.0, 20.0], [0.0, 0.0], [0.0, 40.0]])

    Until every point is within 6 of a seed (the paper's ``U*``):

    >>> prop = anigeo.farthest_point_sampling(metric, max_distance=6.0)
    >>> prop.n_seeds, bool(prop.max_distance()[0] <= 6.0)
    (41, True)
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
        max_distance = positive_number(max_distance, "max_distance")
    metric = instance(metric, Metric, "metric")
    dom = domain_mask(domain, metric.shape)
    pts = _default_start(metric.shape, dom) if start is None else start
    pts = grid_points(pts, metric.shape, domain=dom, name="start")
    if count is not None and pts.shape[0] > count:
        raise ValueError(f"start has {pts.shape[0]} points, more than count={count}")
    _check_apart(pts, metric.shape[1])
    n_pixels = metric.shape[0] * metric.shape[1] if dom is None else int(np.count_nonzero(dom))
    if count is not None and count > n_pixels:
        raise ValueError(
            f"count={count} is more than the {n_pixels} pixels of the domain: seeds must "
            "lie in distinct pixels (the grid cannot resolve two seeds in one pixel)"
        )
    # Order 1: farthest point sampling is a chain of local updates, and its
    # monotone scheme keeps each update's region the new cell.
    prop = fast_marching(metric, pts, domain=dom, spacing=spacing, order=1)

    from tqdm import tqdm

    far = _FarthestPixel(prop)
    cache = None
    if candidates == "vertex":
        from .diagram import _cache_of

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
            if pi < 0:  # every domain pixel holds a seed
                break
            point = np.array([pi, pj], dtype=float)
            if cache is not None and np.isfinite(u):
                vu, vx = _vertex_candidate(cache, prop, far)
                if vx is not None and vu > 0:
                    u, point = vu, vx
            if not u > 0:  # no free pixel is away from the seeds (never seen)
                break
            if max_distance is not None and u <= max_distance:
                break
            prop.add_seed(point, keep_undo=False)
            far.take(point)
            changed = prop.changed_pixels()
            far.update(changed)
            if cache is not None:
                cache.sync(prop, changed)
            bar.update(1)
    finally:
        bar.close()
    if count is not None and prop.n_seeds < count and (max_distance is None or u > max_distance):
        # Guard for the contract: count is honoured or the caller hears why not.
        raise ValueError(
            f"count={count}: only {prop.n_seeds} distinct seeds could be placed "
            f"({far.n_free} free pixels left, largest distance {u:g})"
        )
    return prop
