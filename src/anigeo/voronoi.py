"""Geodesic Voronoi diagram and Delaunay complex of a propagation (paper §2, DESIGN §4).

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
anchors within two pixels of the changed pixels are scanned again. Each
candidate depends only on a 4x4 pixel window and the aggregation rule (smallest
distance, ties to the smallest slot) does not depend on the order of
insertion, so the incremental diagram equals the one extracted from scratch,
bit for bit.
"""

from __future__ import annotations

import numpy as np

from . import _voronoi_kernels as K

__all__ = ["VoronoiDiagram", "voronoi_diagram"]

# An incremental update that changes more than this share of the grid is
# replaced by a scan from scratch (cheaper at that point).
_REBUILD_SHARE = 0.125
# Anchors whose 4x4 window (anchor + [-1, 2]²) contains a changed pixel:
# changed pixel + [-2, 1]².
_WINDOW_LO = -2
_WINDOW_HI = 1
_SHIFT_PAIR = np.int64(32)
_SHIFT_TRI = np.int64(21)
_MASK_TRI = np.int64((1 << 21) - 1)


# --------------------------------------------------------------------------- codes
def _pair_code(a, b):
    return (np.asarray(a, np.int64) << _SHIFT_PAIR) | np.asarray(b, np.int64)


def _pair_decode(code):
    code = np.asarray(code, np.int64)
    return np.stack([code >> _SHIFT_PAIR, code & np.int64(0xFFFFFFFF)], axis=-1)


def _tri_code(a, b, c):
    a, b, c = (np.asarray(v, np.int64) for v in (a, b, c))
    return (a << (2 * _SHIFT_TRI)) | (b << _SHIFT_TRI) | c


def _tri_decode(code):
    code = np.asarray(code, np.int64)
    return np.stack(
        [code >> (2 * _SHIFT_TRI), (code >> _SHIFT_TRI) & _MASK_TRI, code & _MASK_TRI], axis=-1
    )


# --------------------------------------------------------------------------- candidate store
class _Store:
    """Candidates of one kind, keyed by slot, with the best candidate of each group.

    A group is a seed pair (edges, boundary edges) or a seed triple (vertices);
    its best candidate is the one with the smallest distance, ties to the
    smallest slot key. Members of each group are kept as Python sets, built
    on the first incremental update only, so a scan from scratch stays
    vectorised.
    """

    def __init__(self, n_slots: int, key, code, val, pi, pj):
        self.n_slots = n_slots
        self._load(key, code, val, pi, pj)

    def _load(self, key, code, val, pi, pj):
        m = key.shape[0]
        cap = max(16, int(m * 1.25))
        self.key = np.empty(cap, np.int64)
        self.code = np.empty(cap, np.int64)
        self.val = np.empty(cap)
        self.pi = np.empty(cap)
        self.pj = np.empty(cap)
        self.alive = np.zeros(cap, bool)
        self.size = m
        self.n_alive = m
        for dst, src in ((self.key, key), (self.code, code), (self.val, val)):
            dst[:m] = src
        self.pi[:m] = pi
        self.pj[:m] = pj
        self.alive[:m] = True
        self.slot = np.full(self.n_slots, -1, np.int64)
        self.slot[key] = np.arange(m)
        self.members: dict[int, set[int]] | None = None
        idx = np.arange(m)
        if m:
            order = np.lexsort((key, val, code))
            c = code[order]
            first = np.ones(m, bool)
            first[1:] = c[1:] != c[:-1]
            best = idx[order][first]
        else:
            best = idx
        self.best_code = code[best].copy()
        self.best_idx = best.copy()

    def _grow(self, need: int):
        cap = self.key.shape[0]
        if need <= cap:
            return
        new = max(need, 2 * cap)
        for name in ("key", "code", "val", "pi", "pj", "alive"):
            old = getattr(self, name)
            arr = np.zeros(new, old.dtype) if name == "alive" else np.empty(new, old.dtype)
            arr[: self.size] = old[: self.size]
            setattr(self, name, arr)

    def _build_members(self):
        live = np.flatnonzero(self.alive[: self.size])
        order = live[np.argsort(self.code[live], kind="stable")]
        c = self.code[order]
        cuts = np.flatnonzero(c[1:] != c[:-1]) + 1
        starts = np.concatenate([[0], cuts]) if order.size else np.empty(0, np.int64)
        ends = np.concatenate([cuts, [order.size]]) if order.size else np.empty(0, np.int64)
        lst = order.tolist()
        self.members = {
            int(c[s]): set(lst[s:e]) for s, e in zip(starts.tolist(), ends.tolist(), strict=True)
        }

    def update(self, slots, key, code, val, pi, pj):
        """Drop the candidates of ``slots`` and add the new ones (a subset of those slots)."""
        if self.members is None:
            self._build_members()
        old = self.slot[slots]
        old = old[old >= 0]
        self.slot[self.key[old]] = -1
        self.alive[old] = False
        m = key.shape[0]
        self._grow(self.size + m)
        new = np.arange(self.size, self.size + m)
        self.key[new] = key
        self.code[new] = code
        self.val[new] = val
        self.pi[new] = pi
        self.pj[new] = pj
        self.alive[new] = True
        self.slot[key] = new
        self.size += m
        self.n_alive += m - old.size
        # Regroup the touched groups and recompute their best candidate.
        codes = np.concatenate([self.code[old], code])
        ids = np.concatenate([old, new])
        sign = np.concatenate([np.zeros(old.size, bool), np.ones(m, bool)])
        if codes.size == 0:
            return
        order = np.argsort(codes, kind="stable")
        codes, ids, sign = codes[order], ids[order], sign[order]
        cuts = np.flatnonzero(codes[1:] != codes[:-1]) + 1
        starts = np.concatenate([[0], cuts]).tolist()
        ends = np.concatenate([cuts, [codes.size]]).tolist()
        members = self.members
        dirty = np.empty(len(starts), np.int64)
        new_code, new_best = [], []
        for g, (s, e) in enumerate(zip(starts, ends, strict=True)):
            c = int(codes[s])
            dirty[g] = c
            grp = members.get(c)
            if grp is None:
                grp = members[c] = set()
            gi = ids[s:e]
            gs = sign[s:e]
            grp.difference_update(gi[~gs].tolist())
            grp.update(gi[gs].tolist())
            if not grp:
                del members[c]
                continue
            mem = np.fromiter(grp, np.int64, len(grp))
            k = mem[np.lexsort((self.key[mem], self.val[mem]))[0]]
            new_code.append(c)
            new_best.append(k)
        keep = ~np.isin(self.best_code, dirty)
        bc = np.concatenate([self.best_code[keep], np.array(new_code, np.int64)])
        bi = np.concatenate([self.best_idx[keep], np.array(new_best, np.int64)])
        order = np.argsort(bc, kind="stable")
        self.best_code = bc[order]
        self.best_idx = bi[order]
        if self.size > 4 * self.n_alive + 4096:
            self._compact()

    def _compact(self):
        live = np.flatnonzero(self.alive[: self.size])
        self._load(
            self.key[live].copy(),
            self.code[live].copy(),
            self.val[live].copy(),
            self.pi[live].copy(),
            self.pj[live].copy(),
        )

    def best(self):
        """``(codes, values, positions (G, 2))`` of the best candidate of each group."""
        b = self.best_idx
        return (
            self.best_code.copy(),
            self.val[b].copy(),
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

    def _grow(self, ne, nv):
        old = (self.ekey, self.ecode, self.ev, self.epi, self.epj, self.ebf)
        oldv = (self.vkey, self.vcode, self.vv, self.vpi, self.vpj)
        cap_e, cap_v = self.ekey.shape[0], self.vkey.shape[0]
        if ne + 3 > cap_e:
            cap_e *= 2
        if nv + 2 > cap_v:
            cap_v *= 2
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
            self._grow(ne, nv)


_NO_ANCHORS = np.empty(0, np.int64)


def _scan(prop, geo, anchors, buf: _Scan | None = None, full: bool = False):
    buf = _Scan() if buf is None else buf
    ne, nv = buf.run(prop, geo, _NO_ANCHORS if full else anchors, full)
    edges = tuple(a[:ne] for a in (buf.ekey, buf.ecode, buf.ev, buf.epi, buf.epj, buf.ebf))
    verts = tuple(a[:nv] for a in (buf.vkey, buf.vcode, buf.vv, buf.vpi, buf.vpj))
    return edges, verts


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
        self.rebuild(prop)

    def matches(self, prop) -> bool:
        return (
            self.geo.metric is prop.metric
            and self.geo.domain is prop.domain
            and self.spacing == float(prop.spacing)
            and self.shape == prop.shape
        )

    def rebuild(self, prop):
        n = self.shape[0] * self.shape[1]
        lab = _flat_labels(prop)
        dist = _flat_distance(prop)
        self.lab = lab.copy()
        self.dist = dist.copy()
        (ekey, ecode, ev, epi, epj, ebf), (vkey, vcode, vv, vpi, vpj) = _scan(
            prop, self.geo, None, self.buf, full=True
        )
        self.edges = _Store(3 * n, ekey, ecode, ev, epi, epj)
        self.bedges = _Store(3 * n, ekey[ebf], ecode[ebf], ev[ebf], epi[ebf], epj[ebf])
        self.verts = _Store(2 * n, vkey, vcode, vv, vpi, vpj)
        on = self.geo.bnd & (lab >= 0)
        self.bcount = np.bincount(lab[on], minlength=prop.n_seeds).astype(np.int64)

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
        dist = _flat_distance(prop)
        # boundary pixel counts per label
        on = self.geo.bnd[changed]
        if on.any():
            px = changed[on]
            old = self.lab[px]
            new = lab[px]
            top = max(int(new.max(initial=-1)), int(old.max(initial=-1))) + 1
            if self.bcount.size < top:
                self.bcount = np.concatenate(
                    [self.bcount, np.zeros(top - self.bcount.size, np.int64)]
                )
            np.subtract.at(self.bcount, old[old >= 0], 1)
            np.add.at(self.bcount, new[new >= 0], 1)
        self.lab[changed] = lab[changed]
        self.dist[changed] = dist[changed]
        buf = np.empty(changed.size * (_WINDOW_HI - _WINDOW_LO + 1) ** 2, np.int64)
        m = K.dilate(n0, n1, changed, _WINDOW_LO, _WINDOW_HI, self.mark, buf)
        anchors = np.sort(buf[:m])
        (ekey, ecode, ev, epi, epj, ebf), (vkey, vcode, vv, vpi, vpj) = _scan(
            prop, self.geo, anchors, self.buf
        )
        eslots = (3 * anchors[:, None] + np.arange(3)).ravel()
        vslots = (2 * anchors[:, None] + np.arange(2)).ravel()
        self.edges.update(eslots, ekey, ecode, ev, epi, epj)
        self.bedges.update(eslots, ekey[ebf], ecode[ebf], ev[ebf], epi[ebf], epj[ebf])
        self.verts.update(vslots, vkey, vcode, vv, vpi, vpj)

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

    Built by :func:`voronoi_diagram` or :meth:`Propagation.voronoi`. A diagram
    is a snapshot: its arrays describe the propagation at extraction time.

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
        tri = _tri_decode(code).reshape(-1, 3)
        s = self.seeds
        if tri.shape[0]:
            a, b, c = s[tri[:, 0]], s[tri[:, 1]], s[tri[:, 2]]
            cross = _cross(a, b, c)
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
        """Row of the edge ``{i, j}`` in :attr:`edges`, or -1 when the cells are not adjacent."""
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
        """Number of Delaunay edges at each seed, shape (k,) int64."""
        return np.bincount(self.edges.ravel(), minlength=self.n_seeds).astype(np.int64)

    def isolated_seeds(self) -> np.ndarray:
        """Indices of the seeds of degree ≤ 1 (the complex is not a triangulation there)."""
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
            sides.append(np.sign(_cross(s[lo], s[hi], s[c])))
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
        """
        codes, tids, sides = self._half_edges()
        if codes.size == 0:
            return np.empty((0, 2), np.int64)
        order = np.argsort(codes, kind="stable")
        codes, tids, sides = codes[order], tids[order], sides[order]
        cuts = np.flatnonzero(codes[1:] != codes[:-1]) + 1
        starts = np.concatenate([[0], cuts])
        ends = np.concatenate([cuts, [codes.size]])
        pairs = []
        for s, e in zip(starts[ends - starts > 1], ends[ends - starts > 1], strict=True):
            for x in range(s, e):
                for y in range(x + 1, e):
                    if sides[x] * sides[y] > 0:
                        pairs.append((min(tids[x], tids[y]), max(tids[x], tids[y])))
        if not pairs:
            return np.empty((0, 2), np.int64)
        out = np.unique(np.array(pairs, np.int64), axis=0)
        return out

    def is_planar_triangulation(self) -> bool:
        """Whether the straight embedding of the complex is a valid planar triangulation.

        Local checks: at least one triangle; no isolated seed; every triangle
        has positive area (counter-clockwise); every triangle side is a
        Delaunay edge and every edge is a side of one or two triangles, on
        opposite sides when two; no pair of adjacent triangles overlaps.
        """
        if self.triangles.shape[0] == 0 or self.isolated_seeds().size:
            return False
        s = self.seeds
        t = self.triangles
        if (_cross(s[t[:, 0]], s[t[:, 1]], s[t[:, 2]]) <= 0).any():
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
        """
        from .geodesic import descent_field, geodesic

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


def _cross(a, b, c):
    return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (
        c[..., 0] - a[..., 0]
    )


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
