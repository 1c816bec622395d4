"""Geodesic Voronoi diagram and Delaunay complex of a propagation (paper §2).

See docs/design.md, "Voronoi diagram".

The diagram is read off the label map of a :class:`~anigeo.Propagation`:

- two cells are adjacent where 4-neighbour pixels carry their labels (and
  across the diagonal of a 2x2 block with three or four labels, so that every
  triangle's edges are edges);
- the **double point** ``w_ij`` is the interface point with the smallest
  distance ``U``, interpolated between the two pixels;
- a **Voronoi vertex** is a 2x2 block with three labels; a block with four is
  split into two triangles along the diagonal whose pixels are nearer their
  seeds.

Extraction is incremental: the propagation keeps a cache of every candidate
(edge or vertex) with its slot, and after ``add_seed`` / ``undo`` only the
anchors whose 4x4 window holds a changed pixel are scanned again. Each
candidate depends only on that window and the aggregation rule (smallest
distance, ties to the smallest slot) does not depend on the order of
insertion, so the incremental diagram equals the one extracted from scratch,
bit for bit. The per-group bookkeeping (members, best candidate) runs in
numba kernels (:mod:`anigeo.voronoi._kernels`), see :class:`_Store`.
"""

from __future__ import annotations

import numpy as np

from .._geometry import orient
from . import _kernels as K

__all__ = ["VoronoiDiagram", "voronoi_diagram"]

# An incremental update that changes more than this share of the grid is
# replaced by a scan from scratch (cheaper at that point). A changed pixel
# costs about 6-8 times a pixel of the full scan (16 window anchors each,
# candidate-dense new cells, removals), so the break-even is near 0.2 with
# dense seeds and 0.3-0.4 with sparse ones (401² and 1024², constant and
# mesher fields).
_REBUILD_SHARE = 0.25
# Anchors whose 4x4 window (anchor + [-1, 2]²) contains a changed pixel:
# changed pixel + [-2, 1]².
_WINDOW_LO = -2
_WINDOW_HI = 1
_SHIFT_PAIR = np.int64(32)
_SHIFT_TRI = np.int64(21)
_MASK_TRI = np.int64((1 << 21) - 1)


# --------------------------------------------------------------------------- codes
# Edge codes ``a << 32 | b`` and vertex codes ``a << 42 | b << 21 | c`` of sorted
# labels, as the scan kernel writes them.
def _pair_code(a, b):
    return (np.asarray(a, np.int64) << _SHIFT_PAIR) | np.asarray(b, np.int64)


def _pair_decode(code):
    code = np.asarray(code, np.int64)
    return np.stack([code >> _SHIFT_PAIR, code & np.int64(0xFFFFFFFF)], axis=-1)


def _tri_decode(code):
    code = np.asarray(code, np.int64)
    return np.stack(
        [code >> (2 * _SHIFT_TRI), (code >> _SHIFT_TRI) & _MASK_TRI, code & _MASK_TRI], axis=-1
    )


# --------------------------------------------------------------------------- candidate store
_NO_MASK = np.empty(0, bool)


class _Store:
    """Candidates of one kind, keyed by slot, with the best candidate of each group.

    A group is a seed pair (edges, boundary edges) or a seed triple (vertices);
    its best candidate is the one with the smallest distance, ties to the
    smallest slot key. The bookkeeping (per-group linked lists of candidates,
    a hash table from group code to group id, free lists) lives in arrays that
    the kernels of :mod:`anigeo.voronoi._kernels` update; this class checks
    sizes and grows the candidate arrays.
    """

    def __init__(self, n_slots: int):
        self.n_slots = n_slots
        self.slot = np.full(n_slots, -1, np.int32)
        self.ci = np.empty((16, 4), np.int64)
        self.cf = np.empty((16, 3))
        self.grp = np.empty((16, 5), np.int64)
        self.htab = np.full((32, 2), -1, np.int64)
        self.meta = np.zeros(K.N_META, np.int64)
        self.meta[K.M_FREE] = -1
        self.meta[K.M_GFREE] = -1
        self.order = np.empty(0, np.int64)
        self._best = None

    # candidate fields, indexed by candidate id (best_idx)
    @property
    def val(self) -> np.ndarray:
        return self.cf[:, K.VAL]

    @property
    def pi(self) -> np.ndarray:
        return self.cf[:, K.PI]

    @property
    def pj(self) -> np.ndarray:
        return self.cf[:, K.PJ]

    @property
    def n_alive(self) -> int:
        return int(self.meta[K.M_ALIVE])

    def reset(self):
        """Drop every candidate."""
        K.store_reset(self.ci, self.slot, self.htab, self.meta)
        self.order = np.empty(0, np.int64)
        self._best = None

    def update(self, anchors, per: int, key, code, val, pi, pj, m: int, mask=None):
        """Drop the candidates of the anchors' slots and add ``key[:m], ...`` (where ``mask``).

        Slots of anchor ``a`` are ``per * a + d``, ``d < per``; the new keys
        must be among them.
        """
        n_new = m if mask is None else int(np.count_nonzero(mask[:m]))
        need = self.n_alive + n_new
        cap = self.ci.shape[0]
        if need > cap:
            top = int(self.meta[K.M_TOP])
            new = max(need, 2 * cap)
            ci = np.empty((new, 4), np.int64)
            cf = np.empty((new, 3))
            ci[:top] = self.ci[:top]
            cf[:top] = self.cf[:top]
            self.ci, self.cf = ci, cf
        self.grp, self.htab, self.order = K.store_update(
            anchors,
            per,
            key,
            code,
            val,
            pi,
            pj,
            _NO_MASK if mask is None else mask,
            mask is not None,
            m,
            self.ci,
            self.cf,
            self.slot,
            self.grp,
            self.htab,
            self.meta,
            self.order,
        )
        self._best = None

    def _best_arrays(self):
        if self._best is None:
            g = self.order.shape[0]
            code = np.empty(g, np.int64)
            idx = np.empty(g, np.int64)
            K.store_best(self.grp, self.order, code, idx)
            self._best = (code, idx)
        return self._best

    @property
    def best_code(self) -> np.ndarray:
        """Code of each group, ascending."""
        return self._best_arrays()[0]

    @property
    def best_idx(self) -> np.ndarray:
        """Candidate id of each group's best candidate, in :attr:`best_code` order."""
        return self._best_arrays()[1]

    def best(self):
        """``(codes, values, positions (G, 2))`` of the best candidate of each group."""
        code, b = self._best_arrays()
        return (
            code.copy(),
            self.val[b],
            np.stack([self.pi[b], self.pj[b]], axis=-1),
        )


# --------------------------------------------------------------------------- cache
def _flat_labels(prop) -> np.ndarray:
    return prop.labels.reshape(-1)


def _flat_distance(prop) -> np.ndarray:
    return prop.distance.reshape(-1)


class _Scan:
    """Output arrays of :func:`~anigeo._voronoi_kernels.scan`, kept and grown across scans."""

    def __init__(self, cap_e: int = 4096, cap_v: int = 1024):
        self._alloc(cap_e, cap_v)

    def _alloc(self, cap_e, cap_v):
        self.ekey = np.empty(cap_e, np.int64)
        self.ecode = np.empty(cap_e, np.int64)
        self.ev = np.empty(cap_e)
        self.epi = np.empty(cap_e)
        self.epj = np.empty(cap_e)
        self.ebf = np.empty(cap_e, bool)
        self.vkey = np.empty(cap_v, np.int64)
        self.vcode = np.empty(cap_v, np.int64)
        self.vv = np.empty(cap_v)
        self.vpi = np.empty(cap_v)
        self.vpj = np.empty(cap_v)

    def _grow(self, ne, nv, done, total):
        old = (self.ekey, self.ecode, self.ev, self.epi, self.epj, self.ebf)
        oldv = (self.vkey, self.vcode, self.vv, self.vpi, self.vpj)
        cap_e, cap_v = self.ekey.shape[0], self.vkey.shape[0]
        # at least double, or to the count extrapolated from the anchors done
        scale = 1.25 * total / max(done, 1)
        if ne + 3 > cap_e:
            cap_e = max(2 * cap_e, min(int(scale * ne), 3 * total) + 3)
        if nv + 2 > cap_v:
            cap_v = max(2 * cap_v, min(int(scale * nv), 2 * total) + 2)
        self._alloc(cap_e, cap_v)
        for dst, src in zip(
            (self.ekey, self.ecode, self.ev, self.epi, self.epj, self.ebf), old, strict=True
        ):
            dst[:ne] = src[:ne]
        for dst, src in zip(
            (self.vkey, self.vcode, self.vv, self.vpi, self.vpj), oldv, strict=True
        ):
            dst[:nv] = src[:nv]

    def run(self, prop, geo, anchors, full: bool):
        """Scan the anchors (every pixel with ``full``); returns the candidate counts."""
        n0, n1 = prop.shape
        args = (
            n0,
            n1,
            _flat_labels(prop),
            _flat_distance(prop),
            geo.bnd,
            geo.h00,
            geo.h01,
            geo.h11,
            float(prop.spacing),
            anchors,
            full,
        )
        total = n0 * n1 if full else anchors.shape[0]
        s, ne, nv = 0, 0, 0
        while True:
            s, ne, nv = K.scan(
                *args,
                s,
                ne,
                nv,
                self.ekey,
                self.ecode,
                self.ev,
                self.epi,
                self.epj,
                self.ebf,
                self.vkey,
                self.vcode,
                self.vv,
                self.vpi,
                self.vpj,
            )
            if s == total:
                return ne, nv
            self._grow(ne, nv, s, total)


_NO_ANCHORS = np.empty(0, np.int64)


class _Geometry:
    """Per-(metric, domain) arrays the scan reads: flat tensors and boundary pixels."""

    def __init__(self, prop):
        n0, n1 = prop.shape
        m = prop.metric
        self.metric = m
        self.domain = prop.domain
        self.h00 = np.ascontiguousarray(m.h00, dtype=np.float64).ravel()
        self.h01 = np.ascontiguousarray(m.h01, dtype=np.float64).ravel()
        self.h11 = np.ascontiguousarray(m.h11, dtype=np.float64).ravel()
        inside = np.ones(n0 * n1, bool) if prop.domain is None else prop.domain.ravel()
        self.inside = np.ascontiguousarray(inside)
        self.bnd = np.empty(n0 * n1, bool)
        K.boundary_pixels(n0, n1, self.inside, self.bnd)


class _Cache:
    """Diagram state of one propagation: pixel snapshot, candidate stores, boundary counts."""

    def __init__(self, prop):
        self.geo = _Geometry(prop)
        self.spacing = float(prop.spacing)
        self.shape = prop.shape
        n = prop.shape[0] * prop.shape[1]
        self.mark = np.zeros(n, np.uint8)
        self.buf = _Scan()
        self.edges = _Store(3 * n)
        self.bedges = _Store(3 * n)
        self.verts = _Store(2 * n)
        self.rebuild(prop)

    def matches(self, prop) -> bool:
        return (
            self.geo.metric is prop.metric
            and self.geo.domain is prop.domain
            and self.spacing == float(prop.spacing)
            and self.shape == prop.shape
        )

    def rebuild(self, prop):
        lab = _flat_labels(prop)
        self.lab = lab.copy()
        self.dist = _flat_distance(prop).copy()
        buf = self.buf
        ne, nv = buf.run(prop, self.geo, _NO_ANCHORS, full=True)
        for st in (self.edges, self.bedges, self.verts):
            st.reset()
        self._insert(_NO_ANCHORS, ne, nv)
        on = self.geo.bnd & (lab >= 0)
        self.bcount = np.bincount(lab[on], minlength=prop.n_seeds).astype(np.int64)

    def _insert(self, anchors, ne, nv):
        b = self.buf
        e = (b.ekey, b.ecode, b.ev, b.epi, b.epj)
        self.edges.update(anchors, 3, *e, ne)
        self.bedges.update(anchors, 3, *e, ne, mask=b.ebf)
        self.verts.update(anchors, 2, b.vkey, b.vcode, b.vv, b.vpi, b.vpj, nv)

    def update(self, prop, changed: np.ndarray):
        """Bring the cache up to date given the pixels that changed since the snapshot."""
        n0, n1 = self.shape
        n = n0 * n1
        if changed.size == 0:
            return
        if changed.size > _REBUILD_SHARE * n:
            self.rebuild(prop)
            return
        lab = _flat_labels(prop)
        top = K.max_label(changed, lab, self.lab) + 1
        if self.bcount.size < top:
            self.bcount = np.concatenate([self.bcount, np.zeros(top - self.bcount.size, np.int64)])
        K.apply_changes(
            changed, lab, _flat_distance(prop), self.lab, self.dist, self.geo.bnd, self.bcount
        )
        buf = np.empty(changed.size * (_WINDOW_HI - _WINDOW_LO + 1) ** 2, np.int64)
        m = K.dilate(n0, n1, changed, _WINDOW_LO, _WINDOW_HI, self.mark, buf)
        # (in any order: the result does not depend on it, and sorting costs
        # more than it saves)
        anchors = buf[:m]
        ne, nv = self.buf.run(prop, self.geo, anchors, full=False)
        self._insert(anchors, ne, nv)

    def sync(self, prop, changed: np.ndarray | None = None):
        """Update from the propagation; ``changed`` if the caller knows the changed pixels."""
        if changed is None:
            buf = np.empty(self.lab.shape[0], np.int64)
            m = K.diff_pixels(_flat_labels(prop), _flat_distance(prop), self.lab, self.dist, buf)
            changed = buf[:m]
        else:
            changed = np.ascontiguousarray(changed, dtype=np.int64)
        self.update(prop, changed)


def _cache_of(prop, changed=None) -> _Cache:
    c = getattr(prop, "_voronoi_cache", None)
    # A copy of a propagation shares the cache object; the snapshot comparison
    # in sync() keeps it right, but give the copy its own to stay cheap.
    if c is not None and (getattr(prop, "_voronoi_owner", None) != id(prop) or not c.matches(prop)):
        c = None
    if c is None:
        c = _Cache(prop)
        prop._voronoi_cache = c
        prop._voronoi_owner = id(prop)
    else:
        c.sync(prop, changed)
    return c


# --------------------------------------------------------------------------- diagram
class VoronoiDiagram:
    """Geodesic Voronoi diagram of a propagation's seeds and its dual Delaunay complex.

    Built by :func:`voronoi_diagram`. A diagram is a snapshot: its arrays
    describe the propagation at extraction time.

    Attributes
    ----------
    n_seeds : int
    seeds : ndarray float64, shape (k, 2)
        Seed positions ``(i, j)`` in pixel units.
    edges : ndarray int64, shape (E, 2)
        Delaunay edges: pairs ``(i, j)`` of adjacent cells, ``i < j``, rows sorted
        lexicographically.
    double_points : ndarray float64, shape (E, 2)
        Subpixel position ``(i, j)`` of the double point ``w_ij`` of each edge:
        the interface point with the smallest distance.
    edge_lengths : ndarray float64, shape (E,)
        ``2 U(w_ij)`` in physical units. It equals ``d(x_i, x_j)`` when the
        geodesic from ``x_i`` to ``x_j`` crosses the common interface (always
        for Gabriel edges); otherwise it is an upper bound.
    vertices : ndarray float64, shape (V, 2)
        Subpixel Voronoi vertices (one per triple of cells; when the same
        triple meets at several blocks, the one with the smallest distance).
    vertex_distances : ndarray float64, shape (V,)
        ``U`` at each vertex, physical units.
    triangles : ndarray int64, shape (V, 3)
        Seed indices of the Delaunay triangle dual to each vertex,
        counter-clockwise by seed positions in the ``(i, j)`` axes:
        ``(b-a)_i (c-a)_j - (b-a)_j (c-a)_i > 0`` (collinear seeds give 0).
        Rows are ordered by their sorted triple.
    boundary_cells : ndarray bool, shape (k,)
        Cells containing a boundary pixel: a domain pixel with a 4-neighbour
        outside the domain or off the grid (with no domain, the grid border).
    boundary_edges : ndarray int64, shape (B, 2)
        Pairs ``(i, j)``, ``i < j``, sorted, whose interface reaches the boundary.
    boundary_double_points : ndarray float64, shape (B, 2)
        For each row of :attr:`boundary_edges`, the point of ``C_i ∩ C_j``
        where the Voronoi edge meets the boundary: the interface crossing with
        the smallest distance among the pixel pairs that include a boundary
        pixel (so within one pixel of the boundary). An interface that meets
        the boundary at both ends reports the end nearer to the seeds.
    boundary_distances : ndarray float64, shape (B,)
        ``U`` at those points, physical units.

    Examples
    --------
    Four seeds at the corners of a square and one near its centre:

    >>> import numpy as np
    >>> import anigeo
    >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
    >>> prop = anigeo.fast_marching(metric, [[8, 8], [8, 32], [32, 8], [32, 32], [20, 21]])
    >>> vd = anigeo.voronoi_diagram(prop)
    >>> vd
    VoronoiDiagram(seeds=5, edges=8, triangles=4, planar=True)
    >>> vd.edges.tolist()
    [[0, 1], [0, 2], [0, 4], [1, 3], [1, 4], [2, 3], [2, 4], [3, 4]]
    >>> vd.triangles.tolist()  # counter-clockwise in the (i, j) axes
    [[0, 4, 1], [0, 2, 4], [1, 4, 3], [2, 3, 4]]
    >>> round(float(vd.edge_lengths[vd.edge_index(3, 4)]), 1)  # |(12, 11)| = 16.3
    16.2
    >>> vd.boundary_cells.tolist()
    [True, True, True, True, False]
    """

    def __init__(self, prop, cache: _Cache):
        self._prop = prop
        self.n_seeds = prop.n_seeds
        self.seeds = prop.seeds
        self.shape = prop.shape
        self.spacing = float(prop.spacing)
        code, val, pos = cache.edges.best()
        self.edges = _pair_decode(code).reshape(-1, 2)
        self._edge_codes = code
        self.edge_lengths = 2.0 * val
        self.double_points = pos.reshape(-1, 2)
        code, val, pos = cache.bedges.best()
        self.boundary_edges = _pair_decode(code).reshape(-1, 2)
        self.boundary_double_points = pos.reshape(-1, 2)
        self.boundary_distances = val
        code, val, pos = cache.verts.best()
        self._tri_codes = code  # one per row of triangles, ascending
        tri = _tri_decode(code).reshape(-1, 3)
        s = self.seeds
        if tri.shape[0]:
            a, b, c = s[tri[:, 0]], s[tri[:, 1]], s[tri[:, 2]]
            cross = orient(a, b, c)
            flip = cross < 0
            tri[flip] = tri[flip][:, [0, 2, 1]]
        self.triangles = tri
        self.vertices = pos.reshape(-1, 2)
        self.vertex_distances = val
        bc = np.zeros(self.n_seeds, bool)
        nb = min(cache.bcount.size, self.n_seeds)
        bc[:nb] = cache.bcount[:nb] > 0
        self.boundary_cells = bc
        self._stamp = _stamp(prop)
        self._flow = None

    def __repr__(self) -> str:
        return (
            f"VoronoiDiagram(seeds={self.n_seeds}, edges={self.edges.shape[0]}, "
            f"triangles={self.triangles.shape[0]}, planar={self.is_planar_triangulation()})"
        )

    # ----------------------------------------------------------------- queries
    def edge_index(self, i: int, j: int) -> int:
        """Row of the edge ``{i, j}`` in :attr:`edges`, or -1 when the cells are not adjacent.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
        >>> prop = anigeo.fast_marching(metric, [[8, 8], [8, 32], [32, 8], [32, 32], [20, 21]])
        >>> vd = anigeo.voronoi_diagram(prop)
        >>> vd.edge_index(4, 0), vd.edge_index(0, 3)
        (2, -1)
        """
        i, j = int(i), int(j)
        if i == j or min(i, j) < 0:
            return -1
        a, b = min(i, j), max(i, j)
        c = (np.int64(a) << _SHIFT_PAIR) | np.int64(b)
        r = int(np.searchsorted(self._edge_codes, c))
        if r < self._edge_codes.size and self._edge_codes[r] == c:
            return r
        return -1

    def degree(self) -> np.ndarray:
        """Number of Delaunay edges at each seed, shape (k,) int64.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
        >>> prop = anigeo.fast_marching(metric, [[8, 8], [8, 32], [32, 8], [32, 32], [20, 21]])
        >>> vd = anigeo.voronoi_diagram(prop)
        >>> vd.degree().tolist()
        [3, 3, 3, 3, 4]
        """
        return np.bincount(self.edges.ravel(), minlength=self.n_seeds).astype(np.int64)

    def isolated_seeds(self) -> np.ndarray:
        """Indices of the seeds of degree ≤ 1 (the complex is not a triangulation there).

        Examples
        --------
        Two seeds have one edge each, so both are isolated:

        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
        >>> prop = anigeo.fast_marching(metric, [[5, 5], [35, 35]])
        >>> anigeo.voronoi_diagram(prop).isolated_seeds().tolist()
        [0, 1]
        """
        return np.flatnonzero(self.degree() <= 1)

    def _half_edges(self):
        """Per triangle side: (pair code, triangle index, side of the third vertex)."""
        t = self.triangles
        if t.shape[0] == 0:
            e = np.empty(0, np.int64)
            return e, e, np.empty(0)
        s = self.seeds
        codes, tids, sides = [], [], []
        for k in range(3):
            a, b, c = t[:, k], t[:, (k + 1) % 3], t[:, (k + 2) % 3]
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            codes.append(_pair_code(lo, hi))
            tids.append(np.arange(t.shape[0]))
            sides.append(np.sign(orient(s[lo], s[hi], s[c])))
        return np.concatenate(codes), np.concatenate(tids), np.concatenate(sides)

    def overlapping_triangles(self) -> np.ndarray:
        """Pairs of triangles sharing an edge whose straight embeddings overlap.

        Two triangles that share the edge ``(i, j)`` overlap when their third
        vertices lie strictly on the same side of the line ``x_i x_j`` (in the
        ``(i, j)`` pixel plane).

        Returns
        -------
        ndarray int64, shape (P, 2)
            Triangle rows ``(t1, t2)``, ``t1 < t2``, sorted lexicographically.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
        >>> prop = anigeo.fast_marching(metric, [[8, 8], [8, 32], [32, 8], [32, 32], [20, 21]])
        >>> vd = anigeo.voronoi_diagram(prop)
        >>> vd.overlapping_triangles().shape
        (0, 2)
        """
        codes, tids, sides = self._half_edges()
        if codes.size == 0:
            return np.empty((0, 2), np.int64)
        order = np.argsort(codes, kind="stable")
        codes, tids, sides = codes[order], tids[order], sides[order]
        cuts = np.flatnonzero(codes[1:] != codes[:-1]) + 1
        starts = np.concatenate([[0], cuts])
        ends = np.concatenate([cuts, [codes.size]])
        # An edge of two triangles (nearly all of them) at once; larger groups one by one.
        x = starts[ends - starts == 2]
        x = x[sides[x] * sides[x + 1] > 0]
        a, b = tids[x], tids[x + 1]
        pairs = [np.stack([np.minimum(a, b), np.maximum(a, b)], axis=1).astype(np.int64)]
        more = []
        for s, e in zip(starts[ends - starts > 2], ends[ends - starts > 2], strict=True):
            for x in range(s, e):
                for y in range(x + 1, e):
                    if sides[x] * sides[y] > 0:
                        more.append((min(tids[x], tids[y]), max(tids[x], tids[y])))
        pairs.append(np.array(more, np.int64).reshape(-1, 2))
        out = np.concatenate(pairs)
        if not len(out):
            return np.empty((0, 2), np.int64)
        return np.unique(out, axis=0)

    def is_planar_triangulation(self) -> bool:
        """Whether the straight embedding of the complex is a valid planar triangulation.

        Local checks: at least one triangle; no isolated seed; every triangle
        has positive area (counter-clockwise); every triangle side is a
        Delaunay edge and every edge is a side of one or two triangles, on
        opposite sides when two; no pair of adjacent triangles overlaps.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
        >>> prop = anigeo.fast_marching(metric, [[8, 8], [8, 32], [32, 8], [32, 32], [20, 21]])
        >>> vd = anigeo.voronoi_diagram(prop)
        >>> vd.is_planar_triangulation()
        True
        """
        if self.triangles.shape[0] == 0 or self.isolated_seeds().size:
            return False
        s = self.seeds
        t = self.triangles
        if (orient(s[t[:, 0]], s[t[:, 1]], s[t[:, 2]]) <= 0).any():
            return False
        codes, _, _ = self._half_edges()
        uniq, count = np.unique(codes, return_counts=True)
        if (count > 2).any():
            return False
        if uniq.size != self._edge_codes.size or not np.array_equal(uniq, self._edge_codes):
            return False
        return self.overlapping_triangles().shape[0] == 0

    # ----------------------------------------------------------------- geodesics
    def _check_fresh(self):
        if _stamp(self._prop) != self._stamp:
            raise RuntimeError(
                "the propagation changed since this diagram was extracted; call voronoi() again"
            )

    def edge_path(self, i: int, j: int) -> np.ndarray:
        """Geometric realization of the Delaunay edge ``(i, j)``: ``x_i`` → ``w_ij`` → ``x_j``.

        The union of the two geodesics (eq. 5) from the double point to each
        seed, each traced inside its own cell.

        Returns
        -------
        ndarray float64, shape (L, 2)
            Polyline ``(i, j)`` in pixel units, from ``seeds[i]`` to ``seeds[j]``.

        Raises
        ------
        ValueError
            If ``i`` and ``j`` are not adjacent.
        RuntimeError
            If the propagation changed since the extraction.

        Examples
        --------
        >>> import numpy as np
        >>> import anigeo
        >>> metric = anigeo.Metric.constant(np.eye(2), (41, 41))
        >>> prop = anigeo.fast_marching(metric, [[8, 8], [8, 32], [32, 8], [32, 32], [20, 21]])
        >>> vd = anigeo.voronoi_diagram(prop)
        >>> path = vd.edge_path(0, 4)
        >>> path[0].tolist(), path[-1].tolist()
        ([8.0, 8.0], [20.0, 21.0])
        >>> bool(abs(anigeo.path_length(metric, path) - vd.edge_lengths[vd.edge_index(0, 4)]) < 0.5)
        True
        """
        from ..marching.geodesics import descent_field, geodesic

        r = self.edge_index(i, j)
        if r < 0:
            raise ValueError(f"edge ({i}, {j}) is not a Delaunay edge (cells not adjacent)")
        self._check_fresh()
        if self._flow is None:
            self._flow = descent_field(self._prop)
        w = self.double_points[r]
        gi = geodesic(self._prop, w, seed=int(i), flow=self._flow)
        gj = geodesic(self._prop, w, seed=int(j), flow=self._flow)
        return np.concatenate([gi[::-1], gj[1:]], axis=0)


def _stamp(prop):
    # Cheap identity of a propagation state for edge_path(): seed count and the
    # last seed. (A full comparison is what voronoi() does.)
    s = prop.seeds
    return (prop.n_seeds, tuple(s[-1]) if s.shape[0] else None)


def voronoi_diagram(prop) -> VoronoiDiagram:
    """Geodesic Voronoi diagram and Delaunay complex of a propagation (paper §2).

    The first call scans the whole label map; later calls on the same
    propagation (after :meth:`~Propagation.add_seed` or
    :meth:`~Propagation.undo`) rescan only the pixels within two pixels of
    those that changed, found by comparing with a snapshot of the labels and
    distances (a single pass over memory), so any sequence of insertions and
    undos between two calls is handled. The result equals an extraction from
    scratch.

    Parameters
    ----------
    prop : Propagation
        Or any object with the same read-only attributes (``labels``,
        ``distance``, ``seeds``, ``n_seeds``, ``shape``, ``metric``, ``domain``,
        ``spacing``; ``flow()`` for :meth:`VoronoiDiagram.edge_path`).

    Returns
    -------
    VoronoiDiagram

    Examples
    --------
    After a local update only the changed part of the label map is rescanned:

    >>> import numpy as np
    >>> import anigeo
    >>> metric = anigeo.Metric.from_eigen(0.5, 4.0, 1.0, shape=(41, 41))
    >>> prop = anigeo.fast_marching(metric, [[8, 8], [8, 32], [32, 8], [32, 32]])
    >>> vd = anigeo.voronoi_diagram(prop)
    >>> _ = prop.add_seed((20, 21))
    >>> vd2 = anigeo.voronoi_diagram(prop)
    >>> vd.n_seeds, vd2.n_seeds, int(vd2.degree()[4])
    (4, 5, 4)
    """
    missing = [a for a in _PROP_API if not hasattr(prop, a)]
    if missing:
        raise TypeError(
            f"prop must be an anigeo.Propagation, got {type(prop).__name__} "
            f"(no attribute {missing[0]!r})"
        )
    return VoronoiDiagram(prop, _cache_of(prop))


# What the extraction reads. Any object exposing these (read-only) is accepted,
# which lets the tests run the extraction on exact distance and label maps.
_PROP_API = ("labels", "distance", "seeds", "n_seeds", "shape", "metric", "domain", "spacing")
