"""A tiny stand-in for ``Propagation.voronoi()`` used by the meshing tests only.

It follows the issue-3 spec closely enough for the mesher (edges, edge lengths,
vertices, vertex distances, CCW triangles, degree, isolated seeds, overlapping
adjacent triangles) with full-grid numpy passes. It is installed only when the
library has no ``voronoi`` method yet; the library never ships it.
"""

from __future__ import annotations

import numpy as np


class FallbackVoronoi:
    def __init__(self, prop):
        lab = np.asarray(prop.labels)
        U = np.asarray(prop.distance)
        S = prop.seeds
        n = prop.n_seeds
        self.n = n
        self.seeds = S
        ka, kb, vals, mids = [], [], [], []
        for la, lb, ua, ub, off in (
            (lab[:-1, :], lab[1:, :], U[:-1, :], U[1:, :], (0.5, 0.0)),
            (lab[:, :-1], lab[:, 1:], U[:, :-1], U[:, 1:], (0.0, 0.5)),
        ):
            m = (la != lb) & (la >= 0) & (lb >= 0)
            ii, jj = np.nonzero(m)
            ka.append(np.minimum(la[m], lb[m]))
            kb.append(np.maximum(la[m], lb[m]))
            vals.append(ua[m] + ub[m])
            mids.append(np.stack([ii + off[0], jj + off[1]], axis=1))
        a, b = np.concatenate(ka).astype(np.int64), np.concatenate(kb).astype(np.int64)
        v, mid = np.concatenate(vals), np.concatenate(mids).reshape(-1, 2)
        key = a * n + b
        order = np.lexsort((v, key))
        key, v, mid = key[order], v[order], mid[order]
        first = np.r_[True, key[1:] != key[:-1]] if len(key) else np.zeros(0, bool)
        self.edges = np.stack([key[first] // n, key[first] % n], axis=1).reshape(-1, 2)
        self.edge_lengths = v[first]
        self.double_points = mid[first]
        # Voronoi vertices: 2x2 blocks with >= 3 labels, corners in cyclic order.
        A, B, C, D = lab[:-1, :-1], lab[:-1, 1:], lab[1:, 1:], lab[1:, :-1]
        blk = np.stack([A, B, C, D], axis=-1)
        ub = np.stack([U[:-1, :-1], U[:-1, 1:], U[1:, 1:], U[1:, :-1]], axis=-1)
        ok = (blk >= 0).all(axis=-1)
        s = np.sort(blk, axis=-1)
        nd = 1 + (np.diff(s, axis=-1) != 0).sum(axis=-1)
        tris, pos, dist = [], [], []
        for i, j in zip(*np.nonzero(ok & (nd == 3)), strict=True):
            u = np.unique(blk[i, j])
            tris.append(u)
            pos.append((i + 0.5, j + 0.5))
            dist.append(ub[i, j].mean())
        for i, j in zip(*np.nonzero(ok & (nd == 4)), strict=True):
            q = blk[i, j]
            for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
                tris.append(np.array(t))
                pos.append((i + 0.5, j + 0.5))
                dist.append(ub[i, j].mean())
        T = np.array(tris, dtype=np.int64).reshape(-1, 3)
        if len(T):
            p = S[T]
            cr = (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (
                p[:, 1, 1] - p[:, 0, 1]
            ) * (p[:, 2, 0] - p[:, 0, 0])
            T = np.where((cr < 0)[:, None], T[:, [0, 2, 1]], T)
        self.triangles = T
        self.vertices = np.array(pos, dtype=np.float64).reshape(-1, 2)
        self.vertex_distances = np.array(dist, dtype=np.float64)

    def degree(self):
        return np.bincount(self.edges.ravel(), minlength=self.n)

    def isolated_seeds(self):
        return np.flatnonzero(self.degree() <= 1)

    def overlapping_triangles(self):
        T = self.triangles
        if len(T) == 0:
            return np.empty((0, 2), np.int64)
        d = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
        tid = np.tile(np.arange(len(T)), 3)
        key = d[:, 0] * self.n + d[:, 1]
        order = np.argsort(key, kind="stable")
        key, tid = key[order], tid[order]
        same = np.flatnonzero(key[1:] == key[:-1])
        pairs = np.stack([tid[same], tid[same + 1]], axis=1)
        return pairs[pairs[:, 0] != pairs[:, 1]]


def install() -> bool:
    """Give Propagation a ``voronoi`` method if the library has none; True if installed."""
    from anigeo.fast_marching import Propagation

    if hasattr(Propagation, "voronoi"):
        return False
    Propagation.voronoi = lambda self: FallbackVoronoi(self)
    return True
