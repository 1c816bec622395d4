"""Unit-size meshing: boundary seeds, graded sharp corners, counts, and the optimiser
(quality flips and smoothing keep a valid mesh and never lower a star's quality)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anigeo import Metric
from anigeo.meshing import Domain, mesh, mesh_quality
from anigeo.meshing._opt_kernels import _tri_q, neighbours, optimise
from anigeo.meshing.boundary import _piece_params
from anigeo.meshing.quality import _metric_sampler, _tri_measures


def square(n):
    return Domain.from_polygons([[(0, 0), (0, 1), (1, 1), (1, 0)]], (n, n), spacing=1 / (n - 1))


def rotated(l1, l2, deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([l1, l2]) @ R.T


def ideal(metric_H, area=1.0):
    return math.sqrt(np.linalg.det(metric_H)) * area / (math.sqrt(3) / 4)


# ------------------------------------------------------------------ boundary seeds
def test_piece_params_uniform_and_graded():
    t = _piece_params(5.3, 1.0, None, None)
    np.testing.assert_allclose(t, np.arange(5) * 5.3 / 5)
    g = 2 * math.sin(math.radians(13) / 2)
    t = _piece_params(20.0, 1.0, g, None)
    assert t[0] == 0 and np.all(np.diff(t) > 0) and t[-1] < 20
    steps = np.diff(t)
    # geometric by 1 + g near the corner, until the rung 2 sin(α/2) r reaches the size
    k = int(np.argmax(t >= 1 / g - 1e-9))
    np.testing.assert_allclose(t[2 : k + 1] / t[1:k], 1 + g, rtol=1e-9)
    assert 0.9 <= steps[k:].mean() <= 1.1
    # graded at both ends of a short piece: symmetric
    t = _piece_params(3.0, 1.0, g, g)
    np.testing.assert_allclose(np.sort(3.0 - t[1:]), t[1:], atol=1e-9)


def test_unit_boundary_edges_have_metric_length_about_size():
    n = 201
    H = rotated(1 / 0.05**2, 1 / 0.2**2, 0.0)  # axis-aligned: corners stay 90°
    metric = Metric.constant(H, (n, n))
    for size in (1.0, 0.5):
        m = mesh(metric, square(n), size=size, smooth=0)  # the seeds as placed
        be = m.boundary_edges
        d = m.points[be[:, 1]] - m.points[be[:, 0]]
        lens = np.sqrt(np.einsum("ki,ij,kj->k", d, H, d)) / size
        # seeds start at spacing ``size`` (rounded per side); an encroachment split
        # may still halve an edge
        assert 0.9 <= np.median(lens) <= 1.1
        assert np.mean((lens >= 0.8) & (lens <= 1.25)) >= 0.9
        assert lens.min() >= 0.5
        # the optimiser slides boundary points along the input edges, never off them
        opt = mesh(metric, square(n), size=size)
        b = opt.points[opt.on_boundary]
        on_edge = (np.abs(b) < 1e-12) | (np.abs(b - 1) < 1e-12)
        assert on_edge.any(axis=1).all()
        assert not np.array_equal(b, m.points[m.on_boundary])  # some did slide
        for c in [(0, 0), (0, 1), (1, 1), (1, 0)]:
            assert (np.hypot(*(b - c).T) == 0).sum() == 1  # corners stay


# ------------------------------------------------------------------ counts and quality
@pytest.mark.parametrize("deg", [0.0, 30.0])
def test_unit_size_count_and_quality_constant_metric(deg):
    n = 201
    H = rotated(1 / 0.04**2, 1 / 0.16**2, deg)
    metric = Metric.constant(H, (n, n))
    m = mesh(metric, square(n), rho=1.2, size="unit")
    m.check()
    q = mesh_quality(m, metric)
    count = m.n_triangles / ideal(H)
    assert 0.8 <= count <= 1.3, count
    assert 0.9 <= q.edge_mean <= 1.1
    assert q.q_mean >= 0.9
    assert q.angle_p5 >= 30
    # away from the two corners sharper than 20° (30° case), no angle below 20°
    _, ang, _ = _tri_measures(m.points, m.triangles, _metric_sampler(metric, m.spacing))
    sharp = [k for k, a in m_corner_angles(H).items() if a < 20]
    corners = np.array([(0, 0), (0, 1), (1, 1), (1, 0)], float)[sharp]
    at = np.zeros(m.n_triangles, bool)
    for c in corners:
        v = np.flatnonzero(np.hypot(*(m.points - c).T) < 1e-9)
        at |= np.isin(m.triangles, v).any(axis=1)
    assert ang.min(axis=1)[~at].min() >= 20


def m_corner_angles(H):
    sq = np.array([(0, 0), (0, 1), (1, 1), (1, 0)], float)
    out = {}
    for k in range(4):
        u, v = sq[(k + 1) % 4] - sq[k], sq[k - 1] - sq[k]
        cosv = u @ H @ v / math.sqrt((u @ H @ u) * (v @ H @ v))
        out[k] = math.degrees(math.acos(cosv))
    return out


def test_circular_field_centre_does_not_cascade():
    # The circular field of issue 6 (b) is singular at the centre; quality
    # refinement used to pile up a quarter of all points within r < 0.1.
    n = 201
    h = 1 / (n - 1)
    y, x = np.mgrid[0:n, 0:n] * h - 0.5
    lr, lt = 1 / 0.03**2, 1 / 0.15**2
    r2 = x * x + y * y + 1e-12
    # (i, j) = (y, x)
    metric = Metric(
        np.stack(
            [lt + (lr - lt) * y * y / r2, (lr - lt) * x * y / r2, lt + (lr - lt) * x * x / r2], -1
        )
    )
    m = mesh(metric, square(n), rho=1.2, size="unit")
    m.check()
    total = math.sqrt(lr * lt) / (math.sqrt(3) / 4)
    assert m.n_triangles <= 1.3 * total
    r = np.hypot(*(m.points - 0.5).T)
    assert (r < 0.1).sum() <= 0.1 * len(r)


def test_smooth_zero_is_table2_and_bad_values_rejected():
    n = 101
    metric = Metric.constant(np.diag([400.0, 100.0]), (n, n))
    raw = mesh(metric, square(n), size="unit", smooth=0)
    opt = mesh(metric, square(n), size="unit")
    assert raw.stats.smooth_moves is None and opt.stats.smooth_moves > 0
    assert raw.n_points == opt.n_points
    assert mesh_quality(opt, metric).q_mean >= mesh_quality(raw, metric).q_mean
    for bad in (-1, 1.5, "x", True):
        with pytest.raises(ValueError, match="smooth"):
            mesh(metric, square(n), size="unit", smooth=bad)


# ------------------------------------------------------------------ optimiser kernels
def _grid_mesh(k, jitter, rng):
    """A k x k grid of points (pixels 0..10k), jittered inside, split into triangles."""
    ii, jj = np.mgrid[0:k, 0:k] * 10.0
    P = np.stack([ii.ravel(), jj.ravel()], 1).astype(float)
    inner = (
        (ii.ravel() > 0)
        & (ii.ravel() < 10 * (k - 1))
        & (jj.ravel() > 0)
        & (jj.ravel() < 10 * (k - 1))
    )
    T = []
    for a in range(k - 1):
        for b in range(k - 1):
            v = a * k + b
            T += [[v, v + k, v + k + 1], [v, v + k + 1, v + 1]]
    T = np.array(T, dtype=np.int64)
    base = P.copy()
    while True:
        # A jitter that folds a triangle makes no mesh at all (the optimiser
        # takes a valid one): draw again until every triangle keeps its turn.
        P = base.copy()
        P[inner] += rng.uniform(-jitter, jitter, (inner.sum(), 2))
        o = (P[T[:, 1], 0] - P[T[:, 0], 0]) * (P[T[:, 2], 1] - P[T[:, 0], 1]) - (
            P[T[:, 1], 1] - P[T[:, 0], 1]
        ) * (P[T[:, 2], 0] - P[T[:, 0], 0])
        if (o > 0).all() or (o < 0).all():
            break
    if (o < 0).all():
        T = T[:, [0, 2, 1]]
    return P, T, ~inner


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    l1=st.floats(0.005, 0.05),
    l2=st.floats(0.005, 0.05),
    deg=st.floats(0, 180),
)
def test_optimise_keeps_valid_mesh_and_boundary(seed, l1, l2, deg):
    rng = np.random.default_rng(seed)
    k = 8
    P, T, fixed = _grid_mesh(k, 3.0, rng)
    comps = rotated(l1, l2, deg)[[0, 0, 1], [0, 1, 1]]
    H = tuple(np.full((10 * k, 10 * k), c) for c in comps) + (1.0,)
    P0 = P.copy()
    edges0 = _boundary_edges(T)
    q0 = _qualities(P, H, T)
    P1, T1 = P.copy(), T.copy()
    none = -np.ones(len(P1), dtype=np.int64)
    no_slides = (
        none,
        np.zeros(len(P1)),
        none,
        none,
        np.zeros((1, 2)),
        np.zeros(1),
        np.zeros(1),
        np.zeros(1, dtype=np.int64),
        np.zeros((1, 2)),
        np.zeros((1, 2)),
    )
    P2, T2 = P.copy(), T.copy()
    out = optimise(P1, H, T1, fixed, no_slides, 5, 0.5, False, 0.8, 0.0)
    # the skipped decisions are the ones the plain passes take again unchanged
    assert optimise(P2, H, T2, fixed, no_slides, 5, 0.5, False, 0.8, 0.0, False) == out
    np.testing.assert_array_equal(P1, P2)
    np.testing.assert_array_equal(T1, T2)
    np.testing.assert_array_equal(P1[fixed], P0[fixed])
    assert _boundary_edges(T1) == edges0
    q1 = _qualities(P1, H, T1)
    assert (q1 > 0).all()  # every triangle counter-clockwise
    assert q1.min() >= q0.min() - 1e-12
    # each interior edge shared by exactly two triangles, in opposite directions
    Nb = neighbours(T1, len(P1))
    assert (Nb >= 0).sum() == 2 * (3 * len(T1) - len(edges0)) // 2
    # the same edge set size (Euler: flips and moves keep the counts)
    assert len(T1) == len(T)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_skipping_equals_the_plain_passes_with_slides(monkeypatch, seed):
    """The stamps' skips and the cut star evaluations leave every number as it was.

    Each kernel call of mesh() on a random blob (holes, a varying anisotropic
    metric, sliding contour points) runs twice, with and without skipping
    (``skip=False``: the plain passes), and the results must be equal to the bit.
    """
    import anigeo.meshing._opt_kernels as ok

    run = ok.optimise
    calls = []

    def both(P, H, T, fixed, sl, *rest):
        P0, T0, sl0 = P.copy(), T.copy(), tuple(a.copy() for a in sl)
        ref = run(P0, H, T0, fixed, sl0, *rest, False)
        out = run(P, H, T, fixed, sl, *rest)
        assert out == ref
        np.testing.assert_array_equal(P, P0)
        np.testing.assert_array_equal(T, T0)
        np.testing.assert_array_equal(sl[1], sl0[1])
        calls.append(out)
        return out

    monkeypatch.setattr(ok, "optimise", both)
    rng = np.random.default_rng(seed)
    n = 121
    ii, jj = np.mgrid[0:n, 0:n].astype(float)
    mask = np.zeros((n, n), bool)
    for ci, cj, r in rng.uniform((35, 35, 18), (85, 85, 30), (4, 3)):
        mask |= (ii - ci) ** 2 + (jj - cj) ** 2 <= r * r
    for ci, cj in rng.uniform(40, 80, (2, 2)):
        mask[(ii - ci) ** 2 + (jj - cj) ** 2 <= 9.0] = False
    theta = np.pi * (ii / n + rng.uniform()) + jj / 40.0
    h_across = 4.0 + 3.0 * jj / n
    metric = Metric.from_eigen(theta, 1.0 / (2.5 * h_across) ** 2, 1.0 / h_across**2)
    m = mesh(metric, Domain.from_mask(mask), size="unit", boundary_tol="auto")
    m.check()
    assert calls and sum(c[1] for c in calls) > 0  # points did move


def _boundary_edges(T):
    e = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    s = set(map(tuple, e.tolist()))
    return {x for x in s if (x[1], x[0]) not in s}


def _qualities(P, H, T):
    return np.array([_tri_q(P, H, T, t) for t in range(len(T))])


# ------------------------------------------------------------------ boundary fidelity
def test_boundary_chords_follow_a_mask_within_tolerance():
    from anigeo.meshing.boundary import _fit_chords

    n = 161
    ii, jj = np.mgrid[0:n, 0:n]
    disk = (ii - 80.0) ** 2 + (jj - 80.0) ** 2 <= 70.0**2
    dom = Domain.from_mask(disk, spacing=1.0)
    metric = Metric.constant(np.eye(2) / 40.0**2, (n, n))  # elements of 40 px
    for tol in (1.0, 3.0):
        m = mesh(metric, dom, size="unit", boundary_tol=tol)
        m.check()
        loop = m.boundary_loops[0]
        a, b = m.points[loop], m.points[np.roll(loop, -1)]
        mid = 0.5 * (a + b)
        # sagitta of each chord against the circle of radius 70 (the mask's contour)
        sag = 70.0 - np.hypot(*(mid - 80.0).T)
        assert sag.max() <= tol + 0.75  # the contour itself is within ~0.5 px of the circle
    coarse = mesh(metric, dom, size="unit", boundary_tol=None)
    assert len(coarse.boundary_loops[0]) < len(m.boundary_loops[0])
    # the chord fit alone: a square sampled densely, seeds at two opposite corners
    s = np.linspace(0, 4, 400, endpoint=False)
    pts = np.stack(
        [np.clip(s, 0, 1) - np.clip(s - 2, 0, 1), np.clip(s - 1, 0, 1) - np.clip(s - 3, 0, 1)], 1
    )
    out = _fit_chords(s, pts, 4.0, np.array([0.0, 2.0]), 0.01)
    np.testing.assert_allclose(out, [0.0, 1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="boundary_tol"):
        mesh(metric, dom, size="unit", boundary_tol=0)


def _disk_mesh(k, size_px, tol):
    """A disk of radius 35 native pixels drawn at ``k``x, meshed at ``size_px`` native px."""
    n = 81 * k
    ii, jj = np.mgrid[0:n, 0:n]
    disk = (ii - n / 2) ** 2 + (jj - n / 2) ** 2 <= (35.0 * k) ** 2
    metric = Metric.constant(np.eye(2) / (size_px * k) ** 2, (n, n))
    m = mesh(metric, Domain.from_mask(disk), size="unit", boundary_tol=tol)
    loop = m.boundary_loops[0]
    a, b = m.points[loop], m.points[np.roll(loop, -1)]
    sagitta = 35.0 * k - np.hypot(*(0.5 * (a + b) - n / 2).T)
    return m, len(loop), float(sagitta.max()) / k


def test_auto_chord_bound_follows_the_size_across_not_the_raster():
    from anigeo.meshing.boundary import CHORD_ACROSS

    # boundary_tol="auto": a chord's sagitta is held to CHORD_ACROSS x the element
    # size across the wall (12 px here), so the same disk at 3x gets the same boundary.
    # (At 15 px the mesh has 35-41 triangles: the packed start's grain, not the raster.)
    auto = [_disk_mesh(k, 12.0, "auto") for k in (1, 3)]
    for _, _, sag in auto:
        assert sag <= CHORD_ACROSS * 12.0 + 0.75  # + the contour's own distance to the circle
    (m1, b1, _), (m3, b3, _) = auto
    assert abs(b3 - b1) <= 2, (b1, b3)
    assert max(m1.n_triangles, m3.n_triangles) / min(m1.n_triangles, m3.n_triangles) < 1.15
    # A bound in pixels follows the raster: 27 boundary seeds at 1x, 34 at 3x.
    px = [_disk_mesh(k, 15.0, 1.0)[1] for k in (1, 3)]
    assert px[1] > 1.2 * px[0], px


def test_chords_of_a_folded_curve_do_not_cross():
    from anigeo.meshing import boundary

    # A square with a slot from the j = 0 side: the slot's upper wall dips below
    # the chord of its lower wall. Each chord is within the tolerance of its own
    # wall, but two of them crossed, the boundary polygon was not simple, and the
    # repair's constrained triangulation raised "edge ... bounds one triangle but
    # is not a boundary edge" (a 3x horse with a coarse boundary did).
    V = np.array(
        [[0, 0], [19, 0], [19, 25], [20.5, 30], [20, 27], [21, 20], [21, 0], [40, 0], [40, 40],
         [0, 40]], float,
    )  # fmt: skip
    seg = np.roll(V, -1, 0) - V
    L = np.hypot(*seg.T)
    cum = np.concatenate([[0], np.cumsum(L)])
    s = np.unique(np.concatenate([np.arange(0, cum[-1], 0.5), cum[:-1]]))
    k = np.searchsorted(cum, s, side="right") - 1
    pts = V[k] + ((s - cum[k]) / L[k])[:, None] * seg[k]

    def crossings(params):
        e = np.stack([np.interp(params, s, pts[:, d], period=cum[-1]) for d in (0, 1)], 1)
        a, b = e, np.roll(e, -1, axis=0)

        def side(p, q, r):
            return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

        n = len(e)
        return sum(
            side(a[i], b[i], a[j]) * side(a[i], b[i], b[j]) < 0
            and side(a[j], b[j], a[i]) * side(a[j], b[j], b[i]) < 0
            for i in range(n)
            for j in range(i + 2, n)
            if not (i == 0 and j == n - 1)
        )

    seeds = cum[[0, 1, 3, 4, 5, 6, 7, 8, 9]]
    out = boundary._fit_chords(s, pts, cum[-1], seeds, 1.5)
    assert crossings(out) == 0
    assert len(out) > len(seeds)
    # the seeds given already hold the tolerance (the fit without the crossing
    # test returned them as they are), and two of their chords cross
    assert crossings(seeds) == 1


def test_curved_edges_keep_the_geodesic_mesh():
    n = 81
    metric = Metric.constant(np.diag([400.0, 100.0]), (n, n))
    m = mesh(metric, square(n), size="unit", curved_edges=True)
    assert m.stats.smooth_moves is None and m.curved_edges
    for poly in list(m.curved_edges.values())[:20]:
        ends = {tuple(np.round(poly[0], 6)), tuple(np.round(poly[-1], 6))}
        assert len(ends) == 2
    with pytest.raises(ValueError, match="smooth=0"):
        mesh(metric, square(n), size="unit", curved_edges=True, smooth=3)


# ------------------------------------------------------------------ sliding on curved boundaries
def _boundary_min_angle(m):
    """Smallest Euclidean angle (degrees) of the triangles with a boundary vertex."""
    T = m.triangles[np.isin(m.triangles, np.flatnonzero(m.on_boundary)).any(axis=1)]
    p = m.points[T]
    out = []
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        w = p[:, (k + 2) % 3] - p[:, k]
        c = (u * w).sum(1) / (np.hypot(*u.T) * np.hypot(*w.T))
        out.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    return float(np.min(out))


def _polyline_distance(p, V):
    A, B = V, np.roll(V, -1, axis=0)
    u = B - A
    t = np.clip(((p[:, None] - A) * u).sum(2) / (u * u).sum(1), 0, 1)
    return np.hypot(*(A + t[..., None] * u - p[:, None]).transpose(2, 0, 1)).min(1)


def test_boundary_points_slide_along_a_mask_contour(monkeypatch):
    import anigeo.meshing.api as api
    import anigeo.meshing.optimise as opt

    # All eight iterations for both runs compared below: what is measured is
    # the slide, not where the SMOOTH_TOL stop falls for each.
    monkeypatch.setattr(opt, "SMOOTH_TOL", 0.0)
    n = 161
    ii, jj = np.mgrid[0:n, 0:n]
    disk = (ii - 80.0) ** 2 + (jj - 80.0) ** 2 <= 70.0**2
    dom = Domain.from_mask(disk)
    metric = Metric.constant(np.eye(2) / 8.0**2, (n, n))  # 8 px elements
    # fit_pixels=False: the slides alone, which keep every point on the contour
    raw = mesh(metric, dom, size="unit", smooth=0, fit_pixels=False)
    m = mesh(metric, dom, size="unit", fit_pixels=False)
    m.check()
    # the same boundary: as many points on it, each on the contour polyline
    assert len(m.boundary_loops) == 1
    assert len(m.boundary_loops[0]) == len(raw.boundary_loops[0])
    V = dom.curves[0].points
    b = m.points[m.boundary_loops[0]]
    assert _polyline_distance(b, V).max() <= 1e-9
    assert not np.allclose(b, raw.points[raw.boundary_loops[0]])  # they did slide
    # in order along the contour: the loop's arc lengths turn once around it
    from anigeo.meshing.optimise import _arc_lengths

    s = _arc_lengths(dom.curves[0], b)
    assert (np.diff(np.concatenate([s, s[:1]])) % dom.curves[0].length > 0).all()
    assert (np.diff(np.concatenate([s, s[:1]])) % dom.curves[0].length).sum() == pytest.approx(
        dom.curves[0].length
    )
    # every chord keeps to the auto bound (CHORD_FLOOR: 1 px here) of its sub-curve
    a, c = b, np.roll(b, -1, axis=0)
    u = c - a
    for k in range(len(a)):
        lo, hi = s[k], s[(k + 1) % len(s)]
        cum = dom.curves[0].vertex_params
        inside = (cum - lo) % dom.curves[0].length < (hi - lo) % dom.curves[0].length
        w = V[inside] - a[k]
        t = np.clip((w @ u[k]) / (u[k] @ u[k]), 0, 1)
        assert np.hypot(*(w - t[:, None] * u[k]).T).max(initial=0) <= 1.0 + 1e-9
    # the minimum Q does not fall below the refinement's (0.64 -> 0.86), and the
    # boundary's worst angle rises against the same optimiser with the contour
    # points held (curves=None)
    q_raw, q = mesh_quality(raw, metric), mesh_quality(m, metric)
    assert q.q_min >= q_raw.q_min
    run = api.optimise
    monkeypatch.setattr(api, "optimise", lambda *a: run(*a[:8]))
    held = mesh(metric, dom, size="unit", fit_pixels=False)
    monkeypatch.setattr(api, "optimise", run)
    assert np.allclose(held.points[held.boundary_loops[0]], raw.points[raw.boundary_loops[0]])
    # measured: 36.9 degrees held, 39.3 sliding (the smallest Q 0.864 and 0.860)
    assert _boundary_min_angle(m) >= _boundary_min_angle(held) + 1.5


def test_a_slide_that_breaks_the_mesh_is_redone_with_the_boundary_held(monkeypatch):
    import anigeo.meshing.optimise as opt
    from anigeo.meshing.check import MeshError

    n = 81
    ii, jj = np.mgrid[0:n, 0:n]
    dom = Domain.from_mask((ii - 40.0) ** 2 + (jj - 40.0) ** 2 <= 35.0**2)
    metric = Metric.constant(np.eye(2) / 8.0**2, (n, n))
    raw = mesh(metric, dom, size="unit", smooth=0)
    calls = []

    def refuse(points, triangles, loops):
        calls.append(len(points))
        raise MeshError("a chord crosses another curve")

    monkeypatch.setattr(opt, "check_triangulation", refuse)
    m = mesh(metric, dom, size="unit")
    assert len(calls) == 1  # checked once; the run without slides is not
    np.testing.assert_array_equal(m.points[m.on_boundary], raw.points[raw.on_boundary])
    assert not np.array_equal(m.points, raw.points)  # the interior was still optimised


def _covers(P, T, q) -> bool:
    """Whether some triangle of ``(P, T)`` holds the point ``q`` (its edges included)."""
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]

    def side(u, v):
        return (v[:, 0] - u[:, 0]) * (q[1] - u[:, 1]) - (v[:, 1] - u[:, 1]) * (q[0] - u[:, 0])

    s = np.stack([side(a, b), side(b, c), side(c, a)])
    return bool(((s >= 0).all(0) | (s <= 0).all(0)).any())


def test_one_pixel_holes_keep_their_pixel_after_the_slides():
    # Three mesh points on a one-pixel hole: every chord of it is within the
    # 1 px chord floor, and before the rule that keeps a pixel (_opt_kernels._holds) the
    # slides turned 3 of these 48 holes into slivers beside their pixel, which
    # the mesh then covered.
    rng = np.random.default_rng(0)
    for _ in range(6):
        m = np.zeros((48, 48), bool)
        m[4:44, 4:44] = True
        holes: set = set()
        while len(holes) < 8:
            i, j = (int(x) for x in rng.integers(7, 41, 2))
            if all(abs(i - a) > 2 or abs(j - b) > 2 for a, b in holes):
                holes.add((i, j))
        for i, j in holes:
            m[i, j] = False
        dom = Domain.from_mask(m)
        me = mesh(Metric.constant(np.eye(2) / 36.0, m.shape), dom, size="unit")
        me.check()
        assert len(me.boundary_loops) == len(dom.curves) == 9
        for h in holes:
            assert not _covers(me.points, me.triangles, np.array(h, float)), h
