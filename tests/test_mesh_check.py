"""The sort-free check of a triangulation against the NumPy statement of its conditions.

:func:`anigeo.meshing.check_triangulation` decides with a kernel
(:mod:`anigeo.meshing._check_kernels`) and runs the NumPy statement only on a
failure; here both decide every case, valid meshes and broken copies of
them, and must agree (and name the same failure).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import Delaunay

from anigeo.meshing import MeshError, check
from anigeo.meshing.domain import signed_area


def _verdict(P, T, loops, fast: bool):
    saved = check._fast_pass
    if not fast:
        check._fast_pass = lambda *a: False
    try:
        check.check_triangulation(P, T, loops)
        return None
    except MeshError as exc:
        return str(exc)
    finally:
        check._fast_pass = saved


def _grid_mesh(n0, n1, hole, rng):
    """A jittered grid of the rectangle, optionally with a square hole; (P, T, loops)."""
    i, j = np.mgrid[:n0, :n1]
    P = np.stack([i.ravel(), j.ravel()], axis=1).astype(float)
    P += (
        rng.uniform(-0.2, 0.2, P.shape)
        * ((i.ravel() % (n0 - 1) > 0) & (j.ravel() % (n1 - 1) > 0))[:, None]
    )
    T = Delaunay(P).simplices.astype(np.int64)
    c = P[T].mean(axis=1)
    if hole:
        lo, hi = 1.0, 2.0
        T = T[~((c[:, 0] > lo) & (c[:, 0] < hi) & (c[:, 1] > lo) & (c[:, 1] < hi))]
    a2 = check._tri_area2(P, T)
    T = np.where((a2 < 0)[:, None], T[:, [0, 2, 1]], T)
    # the boundary loops: the directed edges without their reverse, chained
    d = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    s = {tuple(e) for e in d.tolist()}
    nxt = {a: b for a, b in s if (b, a) not in s}
    loops, seen = [], set()
    for a in sorted(nxt):
        if a in seen:
            continue
        lp = [a]
        seen.add(a)
        while nxt[lp[-1]] != a:
            lp.append(nxt[lp[-1]])
            seen.add(lp[-1])
        lp = np.array(lp, np.int64)
        loops.append(lp)
    assert sum(signed_area(P[lp]) for lp in loops) > 0
    return P, T, loops


@settings(deadline=None)  # the first example compiles the kernel
@given(
    st.integers(4, 9),
    st.integers(4, 9),
    st.booleans(),
    st.integers(0, 2**31 - 1),
    st.sampled_from(
        ["none", "drop", "dup", "flip_loop", "unused", "island", "loop_cut", "swap", "twice"]
    ),
)
def test_fast_check_agrees_with_numpy_statement(n0, n1, hole, seed, how):
    rng = np.random.default_rng(seed)
    P, T, loops = _grid_mesh(n0, n1, hole and min(n0, n1) >= 5, rng)
    assert _verdict(P, T, loops, True) is None
    if how == "drop":
        T = np.delete(T, rng.integers(len(T)), axis=0)
    elif how == "dup":
        T = np.vstack([T, T[rng.integers(len(T))][[1, 2, 0]]])
    elif how == "flip_loop":
        k = rng.integers(len(loops))
        loops = [lp[::-1] if q == k else lp for q, lp in enumerate(loops)]
    elif how == "unused":
        P = np.vstack([P, [[0.5, 0.5]]])
    elif how == "island":
        # a second copy of the mesh, not joined, without its loops: Euler or edges fail
        off = len(P)
        P = np.vstack([P, P + [100.0, 0.0]])
        T = np.vstack([T, T + off])
    elif how == "loop_cut":
        loops = [lp[:-1] if q == 0 else lp for q, lp in enumerate(loops)]
    elif how == "twice":
        loops = loops + [loops[0]]
    elif how == "swap":
        # the Euler condition alone: the same mesh, its loops given to the copy
        off = len(P)
        P = np.vstack([P, P + [100.0, 0.0]])
        T = np.vstack([T, T + off])
        loops = loops + [lp + off for lp in loops]
    fast, ref = _verdict(P, T, loops, True), _verdict(P, T, loops, False)
    assert fast == ref
    assert (ref is None) == (how in ("none", "swap"))


def test_euler_failure_is_caught():
    # an annulus given one loop of each ring but the triangles of the full square
    rng = np.random.default_rng(1)
    P, T, loops = _grid_mesh(6, 6, True, rng)
    assert len(loops) == 2
    full = _grid_mesh(6, 6, False, np.random.default_rng(1))
    with pytest.raises(MeshError):
        check.check_triangulation(full[0], full[1], loops)
