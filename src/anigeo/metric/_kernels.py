"""Numba kernels of the geometric multigrid of the Laplace completion.

See docs/design.md, "Laplace completion".

Nothing here checks its input: :func:`anigeo.metric.complete_tensor_field` does.

The fine problem is the 4-neighbour graph Laplacian of the grid restricted to
the unknown pixels (``unknown[i, j]`` True): at an unknown pixel ``p`` with
``deg(p)`` grid neighbours (2, 3 or 4: a border pixel has fewer, which is the
reflecting Neumann condition), ``(A x)_p = deg(p) x_p - sum_q x_q`` where the
sum runs over the *unknown* neighbours. Every vector is stored on the whole
grid, shape ``(n0, n1, 3)`` (the three tensor components side by side, so one
pass over the mask serves all three), and is 0 on the Dirichlet pixels, so the
sum may run over all grid neighbours.

Coarse grids are vertex-centred: coarse point ``I`` sits on fine point ``2I``,
a grid of ``n`` points has ``(n + 1) // 2`` coarse points. The prolongation
``P`` is bilinear (tensor product of the 1-D weights of :func:`_pw`); at the
far border of an even-sized axis the last fine point copies its only coarse
neighbour, so ``P`` maps constants to constants (Neumann by reflection). The
restriction is ``Pᵀ`` (full weighting) and the coarse operators are Galerkin
``A_c = Pᵀ A P``: 9-point stencils stored as ``(nc0, nc1, 9)`` with offset
``(di, dj)`` at index ``3 (di + 1) + (dj + 1)``. Coarse points whose stencil
has a zero diagonal (their whole support is Dirichlet) are inactive.

Smoothers: red-black Gauss-Seidel on the fine 5-point level, lexicographic
Gauss-Seidel on the 9-point coarse levels; forward (red, black) before the
coarse correction and backward (black, red) after, so that the V-cycle is a
symmetric operator and can precondition conjugate gradients.
"""

from __future__ import annotations

import numpy as np
from numba import njit

NCOMP = 3


@njit(cache=True, inline="always")
def _coarse_pair(f, nc):
    """Coarse neighbours ``(a, b)`` of fine index ``f`` and the weight of ``a``.

    Even fine points sit on a coarse point; odd ones halfway between two, except
    past the last coarse point, where the nearest one is copied (this keeps
    constants exact and gives the reflecting border).
    """
    if f % 2 == 0:
        return f // 2, f // 2, 1.0
    a = (f - 1) // 2
    if a + 1 >= nc:
        return a, a, 1.0
    return a, a + 1, 0.5


@njit(cache=True, inline="always")
def _pw(f, c, n, nc):
    """Weight of coarse point ``c`` in the 1-D prolongation to fine point ``f``."""
    if f < 0 or f >= n:
        return 0.0
    a, b, wa = _coarse_pair(f, nc)
    if c == a:
        return wa if a != b else 1.0
    return 1.0 - wa if c == b else 0.0


# --------------------------------------------------------------------------- fine level
@njit(cache=True)
def dirichlet_rhs(unknown, values, means, b):
    """``b_p = sum over Dirichlet neighbours q of (values_q - means)``, 0 on Dirichlet pixels."""
    n0, n1 = unknown.shape
    for i in range(n0):
        for j in range(n1):
            for k in range(NCOMP):
                b[i, j, k] = 0.0
            if not unknown[i, j]:
                continue
            if i > 0 and not unknown[i - 1, j]:
                for k in range(NCOMP):
                    b[i, j, k] += values[i - 1, j, k] - means[k]
            if i < n0 - 1 and not unknown[i + 1, j]:
                for k in range(NCOMP):
                    b[i, j, k] += values[i + 1, j, k] - means[k]
            if j > 0 and not unknown[i, j - 1]:
                for k in range(NCOMP):
                    b[i, j, k] += values[i, j - 1, k] - means[k]
            if j < n1 - 1 and not unknown[i, j + 1]:
                for k in range(NCOMP):
                    b[i, j, k] += values[i, j + 1, k] - means[k]


@njit(cache=True)
def fine_residual(unknown, x, b, r, sq):
    """``r = b - A x`` on the unknowns (0 elsewhere); ``sq[k] = |r_k|²``."""
    n0, n1 = unknown.shape
    for k in range(NCOMP):
        sq[k] = 0.0
    for i in range(n0):
        for j in range(n1):
            if not unknown[i, j]:
                for k in range(NCOMP):
                    r[i, j, k] = 0.0
                continue
            deg = 0.0
            for k in range(NCOMP):
                r[i, j, k] = b[i, j, k]
            if i > 0:
                deg += 1.0
                for k in range(NCOMP):
                    r[i, j, k] += x[i - 1, j, k]
            if i < n0 - 1:
                deg += 1.0
                for k in range(NCOMP):
                    r[i, j, k] += x[i + 1, j, k]
            if j > 0:
                deg += 1.0
                for k in range(NCOMP):
                    r[i, j, k] += x[i, j - 1, k]
            if j < n1 - 1:
                deg += 1.0
                for k in range(NCOMP):
                    r[i, j, k] += x[i, j + 1, k]
            for k in range(NCOMP):
                v = r[i, j, k] - deg * x[i, j, k]
                r[i, j, k] = v
                sq[k] += v * v


@njit(cache=True)
def fine_apply(unknown, x, y, xy):
    """``y = A x`` on the unknowns (0 elsewhere); ``xy[k] = x_k · y_k``."""
    n0, n1 = unknown.shape
    for k in range(NCOMP):
        xy[k] = 0.0
    for i in range(n0):
        for j in range(n1):
            if not unknown[i, j]:
                for k in range(NCOMP):
                    y[i, j, k] = 0.0
                continue
            deg = 0.0
            for k in range(NCOMP):
                y[i, j, k] = 0.0
            if i > 0:
                deg += 1.0
                for k in range(NCOMP):
                    y[i, j, k] -= x[i - 1, j, k]
            if i < n0 - 1:
                deg += 1.0
                for k in range(NCOMP):
                    y[i, j, k] -= x[i + 1, j, k]
            if j > 0:
                deg += 1.0
                for k in range(NCOMP):
                    y[i, j, k] -= x[i, j - 1, k]
            if j < n1 - 1:
                deg += 1.0
                for k in range(NCOMP):
                    y[i, j, k] -= x[i, j + 1, k]
            for k in range(NCOMP):
                v = y[i, j, k] + deg * x[i, j, k]
                y[i, j, k] = v
                xy[k] += x[i, j, k] * v


@njit(cache=True)
def fine_rbgs(unknown, x, b, first, zero_start):
    """Two half-sweeps of red-black Gauss-Seidel for ``A x = b`` on the fine level.

    ``first`` is the colour (``(i + j) % 2``) swept first: 0 (red) for the
    forward smoother, 1 for the backward one. With ``zero_start`` ``x`` is
    taken as 0 on entry (its content is ignored and overwritten), which saves
    the read of the first half-sweep.
    """
    n0, n1 = unknown.shape
    for half in range(2):
        colour = first if half == 0 else 1 - first
        for i in range(n0):
            j0 = (colour + i) % 2
            if zero_start and half == 0:
                # x = 0 on entry: the first colour gets b / deg, the other colour 0.
                for j in range(1 - j0, n1, 2):
                    for k in range(NCOMP):
                        x[i, j, k] = 0.0
            for j in range(j0, n1, 2):
                if not unknown[i, j]:
                    for k in range(NCOMP):
                        x[i, j, k] = 0.0
                    continue
                deg = 0.0
                s0 = b[i, j, 0]
                s1 = b[i, j, 1]
                s2 = b[i, j, 2]
                if zero_start and half == 0:
                    if i > 0:
                        deg += 1.0
                    if i < n0 - 1:
                        deg += 1.0
                    if j > 0:
                        deg += 1.0
                    if j < n1 - 1:
                        deg += 1.0
                else:
                    if i > 0:
                        deg += 1.0
                        s0 += x[i - 1, j, 0]
                        s1 += x[i - 1, j, 1]
                        s2 += x[i - 1, j, 2]
                    if i < n0 - 1:
                        deg += 1.0
                        s0 += x[i + 1, j, 0]
                        s1 += x[i + 1, j, 1]
                        s2 += x[i + 1, j, 2]
                    if j > 0:
                        deg += 1.0
                        s0 += x[i, j - 1, 0]
                        s1 += x[i, j - 1, 1]
                        s2 += x[i, j - 1, 2]
                    if j < n1 - 1:
                        deg += 1.0
                        s0 += x[i, j + 1, 0]
                        s1 += x[i, j + 1, 1]
                        s2 += x[i, j + 1, 2]
                inv = 1.0 / deg
                x[i, j, 0] = s0 * inv
                x[i, j, 1] = s1 * inv
                x[i, j, 2] = s2 * inv


# --------------------------------------------------------------------------- coarse levels
@njit(cache=True)
def _parents(n, nc):
    """1-D prolongation table: fine point ``f`` = ``w[f, 0] c[f, 0] + w[f, 1] c[f, 1]``."""
    c = np.zeros((n, 2), dtype=np.int64)
    w = np.zeros((n, 2))
    for f in range(n):
        a, b, wa = _coarse_pair(f, nc)
        c[f, 0] = a
        c[f, 1] = b
        w[f, 0] = wa
        w[f, 1] = 1.0 - wa
    return c, w


@njit(cache=True, inline="always")
def _scatter(S, c0, w0, c1, w1, f0, f1, g0, g1, a):
    """Add ``P[f, I] a P[g, J]`` to ``S[I, J - I]`` for the coarse parents of ``f`` and ``g``."""
    for s0 in range(2):
        wi0 = w0[f0, s0]
        if wi0 == 0.0:
            continue
        I0 = c0[f0, s0]
        for s1 in range(2):
            wi1 = w1[f1, s1]
            if wi1 == 0.0:
                continue
            I1 = c1[f1, s1]
            wa = wi0 * wi1 * a
            for t0 in range(2):
                v0 = w0[g0, t0]
                if v0 == 0.0:
                    continue
                J0 = c0[g0, t0]
                for t1 in range(2):
                    v1 = w1[g1, t1]
                    if v1 == 0.0:
                        continue
                    J1 = c1[g1, t1]
                    S[I0, I1, 3 * (J0 - I0 + 1) + (J1 - I1 + 1)] += wa * v0 * v1


@njit(cache=True)
def galerkin_fine(unknown, nc0, nc1, S):
    """Coarse stencil ``S = Pᵀ A P`` of the fine masked 5-point Laplacian, shape (nc0, nc1, 9)."""
    n0, n1 = unknown.shape
    c0, w0 = _parents(n0, nc0)
    c1, w1 = _parents(n1, nc1)
    S[...] = 0.0
    for f0 in range(n0):
        for f1 in range(n1):
            if not unknown[f0, f1]:
                continue
            deg = 0.0
            if f0 > 0:
                deg += 1.0
                if unknown[f0 - 1, f1]:
                    _scatter(S, c0, w0, c1, w1, f0, f1, f0 - 1, f1, -1.0)
            if f0 < n0 - 1:
                deg += 1.0
                if unknown[f0 + 1, f1]:
                    _scatter(S, c0, w0, c1, w1, f0, f1, f0 + 1, f1, -1.0)
            if f1 > 0:
                deg += 1.0
                if unknown[f0, f1 - 1]:
                    _scatter(S, c0, w0, c1, w1, f0, f1, f0, f1 - 1, -1.0)
            if f1 < n1 - 1:
                deg += 1.0
                if unknown[f0, f1 + 1]:
                    _scatter(S, c0, w0, c1, w1, f0, f1, f0, f1 + 1, -1.0)
            _scatter(S, c0, w0, c1, w1, f0, f1, f0, f1, deg)


@njit(cache=True)
def galerkin_coarse(A, nc0, nc1, S):
    """Coarse stencil ``S = Pᵀ A P`` of a 9-point stencil ``A`` of shape (n0, n1, 9)."""
    n0, n1 = A.shape[0], A.shape[1]
    c0, w0 = _parents(n0, nc0)
    c1, w1 = _parents(n1, nc1)
    S[...] = 0.0
    for f0 in range(n0):
        for f1 in range(n1):
            for d0 in range(-1, 2):
                g0 = f0 + d0
                if g0 < 0 or g0 >= n0:
                    continue
                for d1 in range(-1, 2):
                    g1 = f1 + d1
                    if g1 < 0 or g1 >= n1:
                        continue
                    a = A[f0, f1, 3 * (d0 + 1) + (d1 + 1)]
                    if a != 0.0:
                        _scatter(S, c0, w0, c1, w1, f0, f1, g0, g1, a)


@njit(cache=True)
def clean_stencil(S, rtol):
    """Make points with a diagonal below ``rtol`` times the largest inactive (all-zero rows).

    Also zeroes the couplings *to* inactive points, so that the stencil stays
    symmetric. Returns the number of active points.
    """
    n0, n1 = S.shape[0], S.shape[1]
    top = 0.0
    for i in range(n0):
        for j in range(n1):
            top = max(top, S[i, j, 4])
    lim = rtol * top
    for i in range(n0):
        for j in range(n1):
            if S[i, j, 4] <= lim:
                for t in range(9):
                    S[i, j, t] = 0.0
    active = 0
    for i in range(n0):
        for j in range(n1):
            if S[i, j, 4] == 0.0:
                continue
            active += 1
            for d0 in range(-1, 2):
                for d1 in range(-1, 2):
                    q0 = i + d0
                    q1 = j + d1
                    t = 3 * (d0 + 1) + (d1 + 1)
                    if q0 < 0 or q0 >= n0 or q1 < 0 or q1 >= n1 or S[q0, q1, 4] == 0.0:
                        S[i, j, t] = 0.0 if t != 4 else S[i, j, t]
    return active


@njit(cache=True)
def coarse_gs(S, x, b, forward, zero_start):
    """One lexicographic Gauss-Seidel sweep for ``S x = b`` (forward or backward).

    With ``zero_start`` ``x`` is taken as 0 on entry (it is overwritten).
    """
    n0, n1 = S.shape[0], S.shape[1]
    if zero_start:
        for i in range(n0):
            for j in range(n1):
                for k in range(NCOMP):
                    x[i, j, k] = 0.0
    for ii in range(n0):
        i = ii if forward else n0 - 1 - ii
        for jj in range(n1):
            j = jj if forward else n1 - 1 - jj
            d = S[i, j, 4]
            if d == 0.0:
                for k in range(NCOMP):
                    x[i, j, k] = 0.0
                continue
            s0 = b[i, j, 0]
            s1 = b[i, j, 1]
            s2 = b[i, j, 2]
            for d0 in range(-1, 2):
                q0 = i + d0
                if q0 < 0 or q0 >= n0:
                    continue
                for d1 in range(-1, 2):
                    q1 = j + d1
                    if q1 < 0 or q1 >= n1 or (d0 == 0 and d1 == 0):
                        continue
                    a = S[i, j, 3 * (d0 + 1) + (d1 + 1)]
                    s0 -= a * x[q0, q1, 0]
                    s1 -= a * x[q0, q1, 1]
                    s2 -= a * x[q0, q1, 2]
            inv = 1.0 / d
            x[i, j, 0] = s0 * inv
            x[i, j, 1] = s1 * inv
            x[i, j, 2] = s2 * inv


@njit(cache=True)
def coarse_residual(S, x, b, r):
    """``r = b - S x`` (0 on inactive points)."""
    n0, n1 = S.shape[0], S.shape[1]
    for i in range(n0):
        for j in range(n1):
            if S[i, j, 4] == 0.0:
                for k in range(NCOMP):
                    r[i, j, k] = 0.0
                continue
            s0 = b[i, j, 0]
            s1 = b[i, j, 1]
            s2 = b[i, j, 2]
            for d0 in range(-1, 2):
                q0 = i + d0
                if q0 < 0 or q0 >= n0:
                    continue
                for d1 in range(-1, 2):
                    q1 = j + d1
                    if q1 < 0 or q1 >= n1:
                        continue
                    a = S[i, j, 3 * (d0 + 1) + (d1 + 1)]
                    s0 -= a * x[q0, q1, 0]
                    s1 -= a * x[q0, q1, 1]
                    s2 -= a * x[q0, q1, 2]
            r[i, j, 0] = s0
            r[i, j, 1] = s1
            r[i, j, 2] = s2


@njit(cache=True)
def restrict(r, rc):
    """``rc = Pᵀ r`` (full weighting), ``r`` of shape (n0, n1, 3), ``rc`` (nc0, nc1, 3)."""
    n0, n1 = r.shape[0], r.shape[1]
    nc0, nc1 = rc.shape[0], rc.shape[1]
    for I0 in range(nc0):
        for I1 in range(nc1):
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            for f0 in range(2 * I0 - 1, 2 * I0 + 2):
                w0 = _pw(f0, I0, n0, nc0)
                if w0 == 0.0:
                    continue
                for f1 in range(2 * I1 - 1, 2 * I1 + 2):
                    w1 = _pw(f1, I1, n1, nc1)
                    if w1 == 0.0:
                        continue
                    w = w0 * w1
                    s0 += w * r[f0, f1, 0]
                    s1 += w * r[f0, f1, 1]
                    s2 += w * r[f0, f1, 2]
            rc[I0, I1, 0] = s0
            rc[I0, I1, 1] = s1
            rc[I0, I1, 2] = s2


@njit(cache=True)
def prolong_add(xc, x, active):
    """``x += P xc`` on the points where ``active`` (the others are left untouched)."""
    n0, n1 = x.shape[0], x.shape[1]
    nc0, nc1 = xc.shape[0], xc.shape[1]
    for f0 in range(n0):
        a0, b0, wa0 = _coarse_pair(f0, nc0)
        wb0 = 1.0 - wa0
        for f1 in range(n1):
            if not active[f0, f1]:
                continue
            a1, b1, wa1 = _coarse_pair(f1, nc1)
            wb1 = 1.0 - wa1
            for k in range(NCOMP):
                x[f0, f1, k] += wa0 * (wa1 * xc[a0, a1, k] + wb1 * xc[a0, b1, k]) + wb0 * (
                    wa1 * xc[b0, a1, k] + wb1 * xc[b0, b1, k]
                )


@njit(cache=True)
def stencil_matrix(S):
    """Dense matrix of a 9-point stencil (for the coarsest level), rows in C order."""
    n0, n1 = S.shape[0], S.shape[1]
    M = np.zeros((n0 * n1, n0 * n1))
    for i in range(n0):
        for j in range(n1):
            p = i * n1 + j
            for d0 in range(-1, 2):
                for d1 in range(-1, 2):
                    q0 = i + d0
                    q1 = j + d1
                    if 0 <= q0 < n0 and 0 <= q1 < n1:
                        M[p, q0 * n1 + q1] += S[i, j, 3 * (d0 + 1) + (d1 + 1)]
    return M


# --------------------------------------------------------------------------- CG vector updates
@njit(cache=True)
def cg_step(x, r, p, q, alpha, sq):
    """``x += α p``, ``r -= α q`` per component; ``sq[k] = |r_k|²`` afterwards."""
    n0, n1 = x.shape[0], x.shape[1]
    for k in range(NCOMP):
        sq[k] = 0.0
    for i in range(n0):
        for j in range(n1):
            for k in range(NCOMP):
                a = alpha[k]
                x[i, j, k] += a * p[i, j, k]
                v = r[i, j, k] - a * q[i, j, k]
                r[i, j, k] = v
                sq[k] += v * v


@njit(cache=True)
def dot3(a, b, out):
    """``out[k] = a_k · b_k``."""
    n0, n1 = a.shape[0], a.shape[1]
    for k in range(NCOMP):
        out[k] = 0.0
    for i in range(n0):
        for j in range(n1):
            for k in range(NCOMP):
                out[k] += a[i, j, k] * b[i, j, k]


@njit(cache=True)
def cg_direction(p, z, beta):
    """``p = z + β p`` per component."""
    n0, n1 = p.shape[0], p.shape[1]
    for i in range(n0):
        for j in range(n1):
            for k in range(NCOMP):
                p[i, j, k] = z[i, j, k] + beta[k] * p[i, j, k]
