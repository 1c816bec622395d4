"""Numba kernel of :mod:`.check`: the edge and Euler conditions of a triangulation, sort-free.

:func:`~.check.check_triangulation` states its conditions with ``np.unique``,
``np.isin`` and ``np.setdiff1d`` on int64 edge keys (sorts of ``3M``
keys, and a row-wise ``unique`` of the undirected edges: 1.4 s of a
72,000-triangle mesh call). Here the directed edges are bucketed by their
first vertex (a counting sort, O(M)), each bucket is a handful of entries,
and the components come from a union-find. The kernel only says whether
every condition holds; on a failure the caller runs the NumPy statement of
the conditions, which names the first one that fails, so the messages are
unchanged. Nothing here checks its input.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _root(parent, a):
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@njit(cache=True)
def edges_and_euler_hold(t, n, ba, bb, loop_first):
    """Whether the triangles ``t`` (M, 3) of ``n`` points pass the edge and Euler conditions.

    The conditions of :func:`~.check.check_triangulation` after orientation:
    no directed edge twice; the edges without their reverse are exactly the
    boundary edges ``(ba[k], bb[k])``; every point used; per connected
    component ``V - E + F = 2 - L``, ``L`` the loops whose first point
    (``loop_first``) lies in it. Indices are in ``[0, n)``.
    """
    m = t.shape[0]
    deg = np.zeros(n + 1, np.int64)
    for r in range(m):
        for s in range(3):
            deg[t[r, s] + 1] += 1
    for v in range(n):
        deg[v + 1] += deg[v]
    dst = np.empty(3 * m, np.int64)
    fill = deg[:n].copy()
    for r in range(m):
        for s in range(3):
            a = t[r, s]
            dst[fill[a]] = t[r, (s + 1) % 3]
            fill[a] += 1
    # flag per directed edge: 1 without reverse, 2 also a boundary edge
    flag = np.zeros(3 * m, np.uint8)
    for a in range(n):
        lo, hi = deg[a], deg[a + 1]
        if lo == hi:
            return False  # a point of no triangle
        for x in range(lo, hi):
            b = dst[x]
            for y in range(x + 1, hi):
                if dst[y] == b:
                    return False  # a directed edge used twice
            rev = False
            for y in range(deg[b], deg[b + 1]):
                if dst[y] == a:
                    rev = True
                    break
            if not rev:
                flag[x] = 1
    for k in range(ba.shape[0]):
        a, b = ba[k], bb[k]
        hit = False
        for x in range(deg[a], deg[a + 1]):
            if dst[x] == b:
                hit = flag[x] != 0
                if hit:
                    flag[x] = 2
                break
        if not hit:
            return False  # a boundary edge missing, or inside
    parent = np.arange(n)
    for r in range(m):
        for s in range(2):
            ra = _root(parent, t[r, s])
            rb = _root(parent, t[r, s + 1])
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    chi = np.zeros(n, np.int64)
    for v in range(n):
        chi[_root(parent, v)] += 1
    for a in range(n):
        c = _root(parent, a)
        for x in range(deg[a], deg[a + 1]):
            if flag[x] == 1:
                return False  # an edge of one triangle that is no boundary edge
            # an undirected edge once: from its smaller end, or alone
            if flag[x] != 0 or a < dst[x]:
                chi[c] -= 1
    for r in range(m):
        chi[_root(parent, t[r, 0])] += 1
    for k in range(loop_first.shape[0]):
        chi[_root(parent, loop_first[k])] += 1
    for v in range(n):
        if parent[v] == v and chi[v] != 2:
            return False
    return True
