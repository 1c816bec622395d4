"""Numba kernel of geodesic extraction: integrate the unit flow back to a seed (eq. 5)."""

from __future__ import annotations

import numpy as np
from numba import njit

from ._scheme import _pop_root, _sift_up


@njit(cache=True, inline="always")
def _flow_at(x0, x1, flow, lab, target, n0, n1, si, sj):
    """Bilinear flow at ``(x0, x1)`` from the target cell's pixels only, normalised.

    Pixels of other cells are left out (their weights renormalised away), so
    that the path is pulled toward the target seed even on the interface.
    Returns ``(0, 0)`` when no pixel of the 2x2 stencil is in the cell, or the
    interpolated flow vanishes (at the seed); the caller then aims at the seed.
    """
    i0 = int(np.floor(x0))
    j0 = int(np.floor(x1))
    i0 = min(max(i0, 0), n0 - 2) if n0 > 1 else 0
    j0 = min(max(j0, 0), n1 - 2) if n1 > 1 else 0
    fi = x0 - i0
    fj = x1 - j0
    v0 = 0.0
    v1 = 0.0
    wsum = 0.0
    for di in range(2):
        ii = i0 + di
        if ii >= n0:
            continue
        wi = fi if di == 1 else 1.0 - fi
        for dj in range(2):
            jj = j0 + dj
            if jj >= n1:
                continue
            wj = fj if dj == 1 else 1.0 - fj
            if lab[ii, jj] != target:
                continue
            w = wi * wj
            f0 = flow[ii, jj, 0]
            f1 = flow[ii, jj, 1]
            if f0 == 0.0 and f1 == 0.0:
                continue  # seed pixel: no direction there
            v0 += w * f0
            v1 += w * f1
            wsum += w
    nrm = np.sqrt(v0 * v0 + v1 * v1)
    if wsum <= 0.0 or nrm < 1e-12:
        d0 = si - x0
        d1 = sj - x1
        nd = np.sqrt(d0 * d0 + d1 * d1)
        if nd == 0.0:
            return 0.0, 0.0
        return d0 / nd, d1 / nd
    return v0 / nrm, v1 / nrm


@njit(cache=True)
def descent_field(lab, dist, h00, h01, h11, out):
    """Unit direction of ``-H⁻¹∇U`` per pixel, ``∇U`` by differences inside the cell.

    Central differences where both neighbours along an axis carry the pixel's
    label (second order on smooth parts of ``U``), one-sided with the one that
    does, zero along an axis with neither. Differences never mix two cells, so
    the field is the gradient of the pixel's own seed distance up to the
    interface. Zero where ``U`` is not finite or the gradient vanishes.
    """
    n0 = lab.shape[0]
    n1 = lab.shape[1]
    for i in range(n0):
        for j in range(n1):
            out[i, j, 0] = 0.0
            out[i, j, 1] = 0.0
            a = lab[i, j]
            u = dist[i, j]
            if a < 0 or not np.isfinite(u):
                continue
            g0 = 0.0
            okm = i > 0 and lab[i - 1, j] == a and np.isfinite(dist[i - 1, j])
            okp = i < n0 - 1 and lab[i + 1, j] == a and np.isfinite(dist[i + 1, j])
            if okm and okp:
                g0 = 0.5 * (dist[i + 1, j] - dist[i - 1, j])
            elif okm:
                g0 = u - dist[i - 1, j]
            elif okp:
                g0 = dist[i + 1, j] - u
            g1 = 0.0
            okm = j > 0 and lab[i, j - 1] == a and np.isfinite(dist[i, j - 1])
            okp = j < n1 - 1 and lab[i, j + 1] == a and np.isfinite(dist[i, j + 1])
            if okm and okp:
                g1 = 0.5 * (dist[i, j + 1] - dist[i, j - 1])
            elif okm:
                g1 = u - dist[i, j - 1]
            elif okp:
                g1 = dist[i, j + 1] - u
            det = h00[i, j] * h11[i, j] - h01[i, j] * h01[i, j]
            v0 = -(h11[i, j] * g0 - h01[i, j] * g1) / det
            v1 = -(-h01[i, j] * g0 + h00[i, j] * g1) / det
            nrm = np.sqrt(v0 * v0 + v1 * v1)
            if nrm > 0.0:
                out[i, j, 0] = v0 / nrm
                out[i, j, 1] = v1 / nrm


@njit(cache=True, inline="always")
def _along_border(x0, x1, b0, b1, n0, n1):
    if (x0 <= 0.0 and b0 < 0.0) or (x0 >= n0 - 1.0 and b0 > 0.0):
        b0 = 0.0
    if (x1 <= 0.0 and b1 < 0.0) or (x1 >= n1 - 1.0 and b1 > 0.0):
        b1 = 0.0
    nrm = np.sqrt(b0 * b0 + b1 * b1)
    if nrm > 0.0:
        return b0 / nrm, b1 / nrm
    return 0.0, 0.0


@njit(cache=True, inline="always")
def _pix_in(x0, x1, inside, n0, n1):
    """Whether ``(x0, x1)`` lies in the domain (docs/design.md, "Conventions").

    Inside means: the nearest pixel is a domain pixel, or the mask,
    interpolated bilinearly, is at least 1/2 there (inside the half-pixel
    contour that :meth:`anigeo.Domain.from_mask` traces). Seeds and start
    points, whose nearest pixel is in the domain, are inside; so is the
    corner between two diagonal domain pixels; a one-pixel wall is not.
    """
    ci = min(max(int(np.floor(x0 + 0.5)), 0), n0 - 1)
    cj = min(max(int(np.floor(x1 + 0.5)), 0), n1 - 1)
    if inside[ci, cj]:
        return True
    i0 = min(max(int(np.floor(x0)), 0), max(n0 - 2, 0))
    j0 = min(max(int(np.floor(x1)), 0), max(n1 - 2, 0))
    i1 = min(i0 + 1, n0 - 1)
    j1 = min(j0 + 1, n1 - 1)
    ti = min(max(x0 - i0, 0.0), 1.0)
    tj = min(max(x1 - j0, 0.0), 1.0)
    f = (1.0 - ti) * ((1.0 - tj) * inside[i0, j0] + tj * inside[i0, j1])
    f += ti * ((1.0 - tj) * inside[i1, j0] + tj * inside[i1, j1])
    return f >= 0.5 - 1e-12


@njit(cache=True, inline="always")
def _piece_min(a0, a1, d0, d1, t0, t1, inside, n0, n1):
    """Smallest bilinear mask value on ``a + t d``, ``t0 <= t <= t1``, within one cell.

    The bilinear interpolant restricted to a line is quadratic in ``t``: its
    minimum is at an end or at the vertex of the parabola.
    """
    tm = 0.5 * (t0 + t1)
    i0 = min(max(int(np.floor(a0 + tm * d0)), 0), max(n0 - 2, 0))
    j0 = min(max(int(np.floor(a1 + tm * d1)), 0), max(n1 - 2, 0))
    i1 = min(i0 + 1, n0 - 1)
    j1 = min(j0 + 1, n1 - 1)
    f00 = 1.0 if inside[i0, j0] else 0.0
    f10 = 1.0 if inside[i1, j0] else 0.0
    f01 = 1.0 if inside[i0, j1] else 0.0
    f11 = 1.0 if inside[i1, j1] else 0.0
    b = f10 - f00
    c = f01 - f00
    d = f11 - f10 - f01 + f00
    # f(t) = A + B t + C t² with ti = a0 - i0 + t d0, tj = a1 - j0 + t d1
    u0 = a0 - i0
    v0 = a1 - j0
    A = f00 + b * u0 + c * v0 + d * u0 * v0
    B = b * d0 + c * d1 + d * (u0 * d1 + v0 * d0)
    C = d * d0 * d1
    lo = min(A + B * t0 + C * t0 * t0, A + B * t1 + C * t1 * t1)
    if C > 0.0:
        ts = -B / (2.0 * C)
        if t0 < ts < t1:
            lo = min(lo, A + B * ts + C * ts * ts)
    return lo


@njit(cache=True)
def segment_inside(a0, a1, b0, b1, inside):
    """Whether the whole segment ``a -> b`` lies in the domain: the bilinear mask >= 1/2.

    That region is bounded by the half-pixel contour between pixel centres,
    the curve :meth:`anigeo.Domain.from_mask` traces; the corner between two
    diagonal domain pixels is on it, a one-pixel wall is outside.

    Exact: the segment is cut where it crosses the lines of pixel centres and
    of pixel edges (a half-pixel lattice), so that each piece has one nearest
    pixel and lies in one bilinear cell; a piece is inside when its nearest
    pixel is, or when the quadratic the bilinear mask makes on it stays at
    1/2 or above.
    """
    n0 = inside.shape[0]
    n1 = inside.shape[1]
    d0 = b0 - a0
    d1 = b1 - a1
    # Next half-lattice crossings along each axis, merged in order of t.
    s0 = 0.5 if d0 > 0 else -0.5
    s1 = 0.5 if d1 > 0 else -0.5
    k0 = (np.floor(2.0 * a0) + 1.0) / 2.0 if d0 > 0 else (np.ceil(2.0 * a0) - 1.0) / 2.0
    k1 = (np.floor(2.0 * a1) + 1.0) / 2.0 if d1 > 0 else (np.ceil(2.0 * a1) - 1.0) / 2.0
    t = 0.0
    while t < 1.0:
        n0t = (k0 - a0) / d0 if d0 != 0.0 else np.inf
        n1t = (k1 - a1) / d1 if d1 != 0.0 else np.inf
        tn = min(n0t, n1t, 1.0)
        if tn > t:
            tm = 0.5 * (t + tn)
            ci = min(max(int(np.floor(a0 + tm * d0 + 0.5)), 0), n0 - 1)
            cj = min(max(int(np.floor(a1 + tm * d1 + 0.5)), 0), n1 - 1)
            if not inside[ci, cj]:
                if _piece_min(a0, a1, d0, d1, t, tn, inside, n0, n1) < 0.5 - 1e-12:
                    return False
        if n0t <= tn:
            k0 += s0
        if n1t <= tn:
            k1 += s1
        t = tn
    return True


@njit(cache=True)
def _entry_pixel(x0, x1, dist, lab, inside, target):
    """A pixel of the target cell next to ``(x0, x1)`` that the path can step to in a line.

    Among the pixel centres around the point (the 2x2 block, else the 4x4
    one), those of the target cell in the domain whose segment from the point
    stays inside; the one of lowest ``U``. ``(-1, -1)`` if none.
    """
    n0 = lab.shape[0]
    n1 = lab.shape[1]
    best = np.inf
    bi = -1
    bj = -1
    # The 2x2 pixels around the point first; where none is of the cell (the
    # path runs along a Voronoi edge), the ring around them.
    for ring in range(2):
        for i in range(max(int(np.floor(x0)) - 1, 0), min(int(np.ceil(x0)) + 1, n0 - 1) + 1):
            for j in range(max(int(np.floor(x1)) - 1, 0), min(int(np.ceil(x1)) + 1, n1 - 1) + 1):
                near = abs(i - x0) < 1.0 and abs(j - x1) < 1.0
                if near == (ring == 1):
                    continue
                if lab[i, j] != target or not inside[i, j] or not (dist[i, j] < best):
                    continue
                if (i != x0 or j != x1) and not segment_inside(x0, x1, i, j, inside):
                    continue
                best = dist[i, j]
                bi = i
                bj = j
        if bi >= 0:
            break
    return bi, bj


@njit(cache=True)
def _lower_pixel(dist, lab, inside, target, pi, pj, reach):
    """The pixel of the target cell with the lowest ``U`` below ``U(pi, pj)``, nearby.

    Among the 8 neighbours first, then, where none is lower (long stencil
    offsets put the upwind neighbour further away), in rings up to ``reach``
    pixels away whose segment stays in the domain. ``(-1, -1)`` if none.
    """
    n0 = lab.shape[0]
    n1 = lab.shape[1]
    u = dist[pi, pj]
    best = np.inf
    bi = -1
    bj = -1
    rad = 1
    while bi < 0 and rad <= max(reach, 1):
        for i in range(max(pi - rad, 0), min(pi + rad + 1, n0)):
            for j in range(max(pj - rad, 0), min(pj + rad + 1, n1)):
                if max(abs(i - pi), abs(j - pj)) != rad:
                    continue  # only the ring: nearer pixels were tried
                if lab[i, j] != target or not inside[i, j]:
                    continue
                v = dist[i, j]
                if not (v < u) or not (v < best):
                    continue
                if rad > 1 and not segment_inside(pi, pj, i, j, inside):
                    continue
                best = v
                bi = i
                bj = j
        rad += 1
    return bi, bj


@njit(cache=True, inline="always")
def _u_at(x0, x1, dist, lab, target, n0, n1):
    """``U`` at ``(x0, x1)``, bilinear over the target cell's pixels (inf if none)."""
    i0 = min(max(int(np.floor(x0)), 0), max(n0 - 2, 0))
    j0 = min(max(int(np.floor(x1)), 0), max(n1 - 2, 0))
    fi = x0 - i0
    fj = x1 - j0
    v = 0.0
    wsum = 0.0
    for di in range(2):
        ii = min(i0 + di, n0 - 1)
        wi = fi if di == 1 else 1.0 - fi
        for dj in range(2):
            jj = min(j0 + dj, n1 - 1)
            if lab[ii, jj] != target or not np.isfinite(dist[ii, jj]):
                continue
            w = wi * (fj if dj == 1 else 1.0 - fj)
            v += w * dist[ii, jj]
            wsum += w
    return v / wsum if wsum > 0.0 else np.inf


@njit(cache=True)
def trace(
    flow,
    lab,
    dist,
    inside,
    h00,
    h01,
    h11,
    spacing,
    target,
    si,
    sj,
    x0,
    x1,
    step,
    ball,
    reach,
    max_steps,
    out,
):
    """Trace ``γ' = flow(γ)`` from ``(x0, x1)`` to the seed ``(si, sj)`` of cell ``target``.

    Midpoint (RK2) steps of ``step`` pixels with the masked bilinear flow,
    kept in the domain: a step that would leave it slides along the wall (the
    flow's component along one axis), and where no step can move the path
    continues by discrete descent of ``U`` (:func:`_descend`). Within the seed's
    exact ball (radius ``ball``, where the distance is ``|x - s|_H(s)`` and the
    geodesic a straight line) the path goes straight to the seed once that
    segment lies in the domain; the last point is the seed itself. The step
    count is capped by ``max_steps`` (set from the length ``U`` allows), so the
    loop always ends.

    Parameters
    ----------
    flow : float64 (n0, n1, 2)
        Unit flow field (direction of ``-H⁻¹∇U``).
    lab : int32 (n0, n1)
        Labels; only pixels equal to ``target`` are interpolated.
    dist : float64 (n0, n1)
        Distance map, for the discrete descent.
    inside : bool (n0, n1)
        The domain.
    reach : int
        Longest stencil offset in pixels (how far the discrete descent looks).
    out : float64 (2 * max_steps + 2, 2)
        Receives the polyline.

    Returns
    -------
    (count, reached) : number of points written and whether the seed was
    reached with the whole path inside the domain.
    """
    n0 = lab.shape[0]
    n1 = lab.shape[1]
    out[0, 0] = x0
    out[0, 1] = x1
    m = 1
    p0 = np.inf  # previous position
    p1 = np.inf
    reached = False
    # The descent must make progress in U: after two steps that did not lower
    # the interpolated U enough (a cycle along the grid's border or a wall, a
    # meander), the next move is one of discrete descent.
    u_best = _u_at(x0, x1, dist, lab, target, n0, n1)
    u_here = u_best
    stall = 0
    for _ in range(max_steps):
        d0 = si - x0
        d1 = sj - x1
        r = np.sqrt(d0 * d0 + d1 * d1)
        if r < ball and segment_inside(x0, x1, si, sj, inside):
            reached = True
            break
        if r == 0.0:
            break
        h = min(step, r)
        a0, a1 = _flow_at(x0, x1, flow, lab, target, n0, n1, si, sj)
        y0 = min(max(x0 + 0.5 * h * a0, 0.0), n0 - 1.0)
        y1 = min(max(x1 + 0.5 * h * a1, 0.0), n1 - 1.0)
        b0, b1 = _flow_at(y0, y1, flow, lab, target, n0, n1, si, sj)
        if b0 == 0.0 and b1 == 0.0:
            b0, b1 = a0, a1
        # On the grid border a geodesic runs along it: drop the outward part.
        b0, b1 = _along_border(x0, x1, b0, b1, n0, n1)
        z0 = min(max(x0 + h * b0, 0.0), n0 - 1.0)
        z1 = min(max(x1 + h * b1, 0.0), n1 - 1.0)
        stalled = (z0 - x0) ** 2 + (z1 - x1) ** 2 < (0.25 * h) ** 2
        back = (z0 - p0) ** 2 + (z1 - p1) ** 2 < (0.5 * h) ** 2
        if stalled or back:
            # Stalled or stepping back where it came from (the field points out
            # of the grid, or flips between two pixels at a ridge of the
            # discrete U): step toward the seed, so that every step makes progress.
            b0 = d0 / r
            b1 = d1 / r
            z0 = x0 + h * b0
            z1 = x1 + h * b1
        ok = stall < 2
        if ok and not segment_inside(x0, x1, z0, z1, inside):
            # The bilinear flow cuts a wall's corner: slide along the wall with
            # the larger axis component of the step, then the other.
            ok = False
            for t in range(2):
                along0 = (abs(b0) >= abs(b1)) == (t == 0)
                c0 = x0 + h * b0 if along0 else x0
                c1 = x1 if along0 else x1 + h * b1
                c0 = min(max(c0, 0.0), n0 - 1.0)
                c1 = min(max(c1, 0.0), n1 - 1.0)
                moved = (c0 - x0) ** 2 + (c1 - x1) ** 2 >= (0.25 * h) ** 2
                if moved and segment_inside(x0, x1, c0, c1, inside):
                    z0 = c0
                    z1 = c1
                    ok = True
                    break
        if not ok:
            # Blocked both ways, or no progress: one move of discrete descent
            # of U from a pixel centre next to the point, then the continuous
            # descent resumes.
            pi, pj = _entry_pixel(x0, x1, dist, lab, inside, target)
            if pi < 0:
                break
            bi, bj = _lower_pixel(dist, lab, inside, target, pi, pj, reach)
            if bi < 0:
                break
            if pi != x0 or pj != x1:
                out[m, 0] = pi
                out[m, 1] = pj
                m += 1
            z0 = float(bi)
            z1 = float(bj)
        uz = _u_at(z0, z1, dist, lab, target, n0, n1)
        # Along the true geodesic U falls by the step's metric length; a step
        # losing less than a third of it runs across the geodesic (a meander
        # where the discrete flow flips, at a jump of the metric).
        ci = min(max(int(np.floor(x0 + 0.5)), 0), n0 - 1)
        cj = min(max(int(np.floor(x1 + 0.5)), 0), n1 - 1)
        e0 = z0 - x0
        e1 = z1 - x1
        ds = spacing * np.sqrt(
            max(h00[ci, cj] * e0 * e0 + 2.0 * h01[ci, cj] * e0 * e1 + h11[ci, cj] * e1 * e1, 0.0)
        )
        if uz < u_best - 1e-12 and uz <= u_here - ds / 3.0:
            u_best = uz
            stall = 0
        else:
            stall += 1
        u_here = uz
        p0 = x0
        p1 = x1
        x0 = z0
        x1 = z1
        out[m, 0] = x0
        out[m, 1] = x1
        m += 1
    if not reached:
        # Out of steps or nowhere lower nearby: finish by discrete descent,
        # which ends since U falls at every move.
        cap = out.shape[0] - 1
        pi, pj = _entry_pixel(x0, x1, dist, lab, inside, target)
        if pi >= 0 and m < cap and (pi != x0 or pj != x1):
            out[m, 0] = pi
            out[m, 1] = pj
            m += 1
        while pi >= 0 and m < cap:
            d0 = si - pi
            d1 = sj - pj
            if d0 * d0 + d1 * d1 < ball * ball and segment_inside(pi, pj, si, sj, inside):
                reached = True
                break
            pi, pj = _lower_pixel(dist, lab, inside, target, pi, pj, reach)
            if pi < 0:
                break
            out[m, 0] = pi
            out[m, 1] = pj
            m += 1
    out[m, 0] = si
    out[m, 1] = sj
    m += 1
    return m, reached


@njit(cache=True)
def polyline_length(path, h00, h01, h11, spacing):
    """Metric length ``Σ h sqrt(dᵀ H(mid) d)`` of a polyline, ``H`` bilinear at midpoints."""
    n0 = h00.shape[0]
    n1 = h00.shape[1]
    total = 0.0
    for s in range(path.shape[0] - 1):
        d0 = path[s + 1, 0] - path[s, 0]
        d1 = path[s + 1, 1] - path[s, 1]
        c0 = 0.5 * (path[s + 1, 0] + path[s, 0])
        c1 = 0.5 * (path[s + 1, 1] + path[s, 1])
        i0 = min(max(int(np.floor(c0)), 0), max(n0 - 2, 0))
        j0 = min(max(int(np.floor(c1)), 0), max(n1 - 2, 0))
        fi = min(max(c0 - i0, 0.0), 1.0)
        fj = min(max(c1 - j0, 0.0), 1.0)
        a = 0.0
        b = 0.0
        c = 0.0
        for di in range(2):
            ii = min(i0 + di, n0 - 1)
            wi = fi if di == 1 else 1.0 - fi
            for dj in range(2):
                jj = min(j0 + dj, n1 - 1)
                w = wi * (fj if dj == 1 else 1.0 - fj)
                a += w * h00[ii, jj]
                b += w * h01[ii, jj]
                c += w * h11[ii, jj]
        total += np.sqrt(max(a * d0 * d0 + 2.0 * b * d0 * d1 + c * d1 * d1, 0.0))
    return total * spacing


@njit(cache=True, inline="always")
def _segment_length(a0, a1, b0, b1, h00, h01, h11):
    """Metric length of the segment ``a -> b`` (pixels) in 1/4 px pieces.

    Each piece takes the tensor of the pixel nearest to its middle: a pixel's
    tensor holds over its square, as in the scheme, so a jump of the metric
    stays a jump (a bilinear blend of two anisotropic tensors would be cheap
    in every direction and make chords across the jump look short).
    """
    n0 = h00.shape[0]
    n1 = h00.shape[1]
    d0 = b0 - a0
    d1 = b1 - a1
    k = max(int(np.ceil(4.0 * np.sqrt(d0 * d0 + d1 * d1))), 1)
    total = 0.0
    for t in range(k):
        f = (t + 0.5) / k
        i = min(max(int(np.floor(a0 + f * d0 + 0.5)), 0), n0 - 1)
        j = min(max(int(np.floor(a1 + f * d1 + 0.5)), 0), n1 - 1)
        q = h00[i, j] * d0 * d0 + 2.0 * h01[i, j] * d0 * d1 + h11[i, j] * d1 * d1
        total += np.sqrt(max(q, 0.0)) / k
    return total


@njit(cache=True)
def shortcut(path, inside, walls, h00, h01, h11, window, patience, out):
    """Shorten a traced polyline where a straight segment inside the domain is shorter.

    From each kept point, the farthest point at most ``window`` points ahead
    whose straight segment lies in the domain (checked only if ``walls``) and
    is no longer, in the metric, than the traced part it replaces becomes the
    next kept point; the scan ahead stops after ``patience`` misses in a row. Every path
    is at least as long as the distance, so this only removes the detours a
    discrete descent makes (meanders where the flow flips at a jump of the
    metric, staircases of the pixel descent); the ends are kept. Writes the
    kept points to ``out`` and returns their number.
    """
    L = path.shape[0]
    cum = np.empty(L)
    cum[0] = 0.0
    for s in range(L - 1):
        cum[s + 1] = cum[s] + _segment_length(
            path[s, 0], path[s, 1], path[s + 1, 0], path[s + 1, 1], h00, h01, h11
        )
    out[0, 0] = path[0, 0]
    out[0, 1] = path[0, 1]
    m = 1
    i = 0
    while i < L - 1:
        nxt = i + 1
        misses = 0
        for j in range(i + 2, min(L - 1, i + window) + 1):
            traced = cum[j] - cum[i]
            direct = _segment_length(path[i, 0], path[i, 1], path[j, 0], path[j, 1], h00, h01, h11)
            if direct <= traced * (1.0 - 1e-9) and (
                not walls or segment_inside(path[i, 0], path[i, 1], path[j, 0], path[j, 1], inside)
            ):
                nxt = j
                misses = 0
            else:
                # Along a good stretch every chord is longer than the curve:
                # stop looking after a few misses in a row (the cost per point
                # stays bounded) rather than scanning the whole window.
                misses += 1
                if misses >= patience:
                    break
        out[m, 0] = path[nxt, 0]
        out[m, 1] = path[nxt, 1]
        m += 1
        i = nxt
    return m


@njit(cache=True)
def path_metric_length(path, h00, h01, h11):
    """Metric length (pixels) of a polyline, pixel tensors held over their squares."""
    total = 0.0
    for s in range(path.shape[0] - 1):
        total += _segment_length(
            path[s, 0], path[s, 1], path[s + 1, 0], path[s + 1, 1], h00, h01, h11
        )
    return total


@njit(cache=True, inline="always")
def _push(hk, hv, pos, size, key, p):
    """Insert ``p`` with ``key`` into the heap, or lower its key; returns the new size."""
    if pos[p] >= 0:
        _sift_up(hk, hv, pos, pos[p], key, p)
        return size
    _sift_up(hk, hv, pos, size, key, p)
    return size + 1


@njit(cache=True)
def graph_path(dist, lab, inside, h00, h01, h11, target, si, sj, ball, x0, x1, offsets, ulim, out):
    """Shortest path to the seed on the graph of straight pixel-to-pixel segments.

    The fallback of :func:`trace` where the descent's path is far longer than
    ``U``: Dijkstra over the pixels of the target cell with ``U <= ulim`` (a
    geodesic only descends ``U``), joined by the ``offsets`` (primitive
    integer vectors up to the stencil's reach, so that every direction the
    scheme resolves is an edge) whose segment lies in the domain, each edge
    weighted by its metric length. It starts from the pixels next to
    ``(x0, x1)``; the seed is one more node, joined to every pixel of its
    exact ball with a clear straight segment. Works on a window (the caller crops the
    arrays). Writes the polyline, ``(x0, x1)`` to the seed, into ``out`` and
    returns its length in points (0 if no path was found).
    """
    n0 = lab.shape[0]
    n1 = lab.shape[1]
    n = n0 * n1
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    pos = np.full(n, -1, dtype=np.int32)
    done = np.zeros(n, dtype=np.bool_)
    hk = np.empty(n)
    hv = np.empty(n, dtype=np.int64)
    size = 0
    for i in range(max(int(np.floor(x0)) - 1, 0), min(int(np.ceil(x0)) + 1, n0 - 1) + 1):
        for j in range(max(int(np.floor(x1)) - 1, 0), min(int(np.ceil(x1)) + 1, n1 - 1) + 1):
            if lab[i, j] != target or not inside[i, j] or not (dist[i, j] <= ulim):
                continue
            if (i != x0 or j != x1) and not segment_inside(x0, x1, i, j, inside):
                continue
            p = i * n1 + j
            c = _segment_length(x0, x1, i, j, h00, h01, h11)
            if c < g[p]:
                g[p] = c
                size = _push(hk, hv, pos, size, c, p)
    goal = -1
    best = np.inf
    while size > 0:
        p = hv[0]
        if g[p] >= best:
            break
        _pop_root(hk, hv, pos, size)
        size -= 1
        done[p] = True
        pi = p // n1
        pj = p - pi * n1
        d0 = si - pi
        d1 = sj - pj
        if d0 * d0 + d1 * d1 < ball * ball and segment_inside(pi, pj, si, sj, inside):
            # The seed is one more node, reached from every pixel of the ball:
            # the search ends when no pixel left can beat the best total.
            c = g[p] + _segment_length(pi, pj, si, sj, h00, h01, h11)
            if c < best:
                best = c
                goal = p
        for k in range(offsets.shape[0]):
            qi = pi + offsets[k, 0]
            qj = pj + offsets[k, 1]
            if qi < 0 or qi >= n0 or qj < 0 or qj >= n1:
                continue
            q = qi * n1 + qj
            if done[q] or lab[qi, qj] != target or not inside[qi, qj]:
                continue
            if not (dist[qi, qj] <= ulim):
                continue
            c = g[p] + _segment_length(pi, pj, qi, qj, h00, h01, h11)
            if c < g[q] and segment_inside(pi, pj, qi, qj, inside):
                g[q] = c
                parent[q] = p
                size = _push(hk, hv, pos, size, c, q)
    if goal < 0:
        return 0
    # Walk back from the goal, then reverse into out: (x0, x1), pixels..., seed.
    cnt = 0
    p = goal
    while p >= 0:
        cnt += 1
        p = parent[p]
    if cnt + 2 > out.shape[0]:
        return 0
    out[0, 0] = x0
    out[0, 1] = x1
    p = goal
    for t in range(cnt, 0, -1):
        out[t, 0] = p // n1
        out[t, 1] = p - (p // n1) * n1
        p = parent[p]
    out[cnt + 1, 0] = si
    out[cnt + 1, 1] = sj
    return cnt + 2


def primitive_offsets(radius: int) -> np.ndarray:
    """Integer vectors ``(a, b)``, ``max(|a|, |b|) <= radius``, with ``gcd(a, b) = 1``."""
    out = [
        (a, b)
        for a in range(-radius, radius + 1)
        for b in range(-radius, radius + 1)
        if (a, b) != (0, 0) and np.gcd(a, b) == 1
    ]
    return np.array(out, dtype=np.int64)
