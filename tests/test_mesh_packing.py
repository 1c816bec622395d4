"""The size-target start of the mesher (issue 12): metric-disk packing and the coarse grid."""

from __future__ import annotations

import numpy as np
import pytest

import anigeo
from anigeo import Domain, Metric
from anigeo.meshing import packing
from anigeo.meshing.coarse import (
    FINE_AREA,
    PX_PER_EDGE,
    coarse_problem,
    fine_factor,
    fine_problem,
    grid_factor,
    grid_factors,
)
from anigeo.meshing.packing import pack_interior

SQUARE = [(0, 0), (0, 1), (1, 1), (1, 0)]


def _square(n):
    return Domain.from_polygons([SQUARE], (n, n), spacing=1 / (n - 1))


def test_packing_is_a_maximal_separated_set_in_a_constant_metric():
    # edges of 8 px along i and 16 px along j: the disk is an ellipse 2:1
    n = 121
    dom = Domain.from_polygons([[(0, 0), (0, n - 1), (n - 1, n - 1), (n - 1, 0)]], (n, n))
    H = np.diag([1 / 8**2, 1 / 16**2])
    metric = Metric.constant(H, (n, n))
    r = 0.78
    fixed = np.array([[0.0, 0.0], [0.0, 60.0]])
    p = pack_interior(dom, metric, r, fixed, 100000)
    jit = packing.JITTER * np.sqrt(2) * np.sqrt(1 / 8**2)  # largest metric length of a jitter
    d = p[:, None, :] - p[None, :, :]
    dm = np.sqrt(np.einsum("abi,ij,abj->ab", d, H, d))
    np.fill_diagonal(dm, np.inf)
    assert dm.min() >= r - 2 * jit
    # maximal: every pixel centre is within r (plus the jitter) of a point or a fixed seed
    ii, jj = np.mgrid[14 : n - 14 : 3, 14 : n - 14 : 3]  # off the dropped outside points
    x = np.stack([ii.ravel(), jj.ravel()], 1).astype(float)
    allp = np.vstack([p, fixed])
    e = x[:, None, :] - allp[None, :, :]
    cover = np.sqrt(np.einsum("abi,ij,abj->ab", e, H, e)).min(axis=1)
    assert cover.max() <= r + jit
    # random sequential packing of disks of diameter r saturates at 55% cover, about
    # 2.2 points per area π r² (a hexagonal lattice of spacing r has 3.6)
    per = len(p) * np.pi * r**2 * 8 * 16 / (n * n)
    assert 1.8 < per < 2.6


def test_packing_is_deterministic_and_keeps_away_from_fixed_points():
    dom = _square(81)
    metric = Metric.constant(np.eye(2) * 100.0, dom.shape)  # edges of 0.1 = 8 px
    fixed = np.array([[40.0, 40.0]])
    a = pack_interior(dom, metric, 0.78, fixed, 10000)
    b = pack_interior(dom, metric, 0.78, fixed, 10000)
    assert np.array_equal(a, b)
    assert np.hypot(*(a - fixed).T).min() >= 0.78 * 8 - 0.5
    assert pack_interior(dom, metric, 0.78, fixed, 5) is None  # over budget: no packing


def test_grid_factor_follows_the_finest_edges():
    mask = np.ones((60, 60), bool)
    m12 = Metric.constant(np.eye(2) / 12**2, mask.shape)
    assert grid_factor(m12, mask, 1.0, 1.0) == int(12 // PX_PER_EDGE)
    assert grid_factor(m12, mask, 0.5, 1.0) == 1  # 6 px edges: the user's grid
    # a boundary layer on 5% of the domain keeps the grid fine
    W = np.full(mask.shape, 1 / 12.0)
    W[:3] = 1 / 2.0
    assert grid_factor(Metric.isotropic(W), mask, 1.0, 1.0) == 1


def test_grid_factors_stretch_only_along_an_axis_the_field_is_coarse_along():
    mask = np.ones((200, 200), bool)
    # cells of 3 x 60 px: the rows stay, the columns coarsen while an edge
    # keeps its 3 px and a cell 16 px² (180 / 11)
    m = Metric.constant(np.diag([1 / 3**2, 1 / 60**2]), mask.shape)
    assert grid_factors(m, mask, 1.0, 1.0) == (1, 11)
    assert grid_factors(
        Metric.constant(np.diag([1 / 60**2, 1 / 3**2]), mask.shape), mask, 1.0, 1.0
    ) == (
        11,
        1,
    )
    # isotropic: the square grid of grid_factor
    m12 = Metric.constant(np.eye(2) / 12**2, mask.shape)
    assert grid_factors(m12, mask, 1.0, 1.0) == (2, 2)
    # a layer 2 px across along a wall, tilted by 20 degrees: no axis is coarse
    i, j = np.mgrid[:200, :200].astype(float)
    a = np.deg2rad(20)
    u = np.cos(a) * (j - 100) + np.sin(a) * (i - 100)
    h = 2.0 + 0.3 * np.abs(u)
    ln, lt = 1 / h**2, 1 / 60.0**2
    c, s = np.cos(a), np.sin(a)
    tilted = Metric(
        np.stack([lt + (ln - lt) * s * s, (ln - lt) * s * c, lt + (ln - lt) * c * c], -1)
    )
    assert grid_factors(tilted, mask, 1.0, 1.0) == (1, 1)
    # the same layer along the axis: coarse along it
    along = Metric(
        np.stack([np.full_like(h, lt), 0 * h, 1 / (2.0 + 0.3 * np.abs(j - 100)) ** 2], -1)
    )
    k0, k1 = grid_factors(along, mask, 1.0, 1.0)
    assert k1 == 1 and k0 >= 2


def test_stretched_coarse_problem_keeps_every_curve_length_in_the_metric():
    hole = [(0.3, 0.3), (0.5, 0.7), (0.7, 0.3)]
    dom = Domain.from_polygons([SQUARE, hole], (101, 101), spacing=0.01)
    H = np.array([[30.0, 4.0], [4.0, 2.0]])
    cd, cm = coarse_problem(dom, Metric.constant(H, dom.shape), (2, 5))
    assert cd.shape == (51, 21) and cd.spacing == pytest.approx(0.02)
    for c, f in zip(cd.curves, dom.curves, strict=True):
        assert np.allclose(c.points * [2, 5], f.points)
        assert np.array_equal(c.corners, f.corners) and c.is_hole == f.is_hole
        pix = np.rint(c.at(np.linspace(0, c.length, 500))).astype(int)
        assert cd.mask[pix[:, 0], pix[:, 1]].all()

        def length(pts, spacing, T):
            d = np.diff(pts, axis=0) * spacing
            return np.sqrt(np.einsum("ai,ij,aj->a", d, T, d)).sum()

        Hu = np.array([[cm.h00[3, 3], cm.h01[3, 3]], [cm.h01[3, 3], cm.h11[3, 3]]])
        assert length(c.points, cd.spacing, Hu) == pytest.approx(length(f.points, dom.spacing, H))


def test_mesh_of_a_boundary_layer_on_a_stretched_grid():
    """A channel whose walls ask for edges of 2.4 px across and 48 px along:
    the refiner marches a grid 8 times coarser along the walls, and the mesh
    keeps the quality and the count of the target."""
    n = 801
    t = np.linspace(0, 1, n)
    j = np.broadcast_to(t, (n, n))
    h = 0.003 + 0.1 * np.minimum(j, 1 - j)
    metric = Metric(np.stack([np.full((n, n), 1 / 0.06**2), 0 * j, 1 / h**2], -1))
    dom = _square(n)
    assert grid_factors(metric, dom.mask, 1.0, dom.spacing) == (8, 1)
    m = anigeo.mesh(metric, dom, size="unit")
    m.check()
    q = anigeo.mesh_quality(m, metric)
    assert q.q_mean > 0.94 and q.angle_p5 > 38 and q.angle_min > 25
    assert 0.95 < q.edge_mean < 1.06
    ideal = np.sqrt(metric.h00 * metric.h11)[dom.mask].sum() * dom.spacing**2 / (np.sqrt(3) / 4)
    assert 0.9 * ideal < m.n_triangles < 1.1 * ideal
    for c in SQUARE:  # the corners are mesh points, exactly
        assert np.hypot(*(m.points - np.array(c, float)).T).min() < 1e-12
    # boundary points lie on the square's sides, in physical units
    b = m.points[np.unique(m.boundary_edges)]
    assert np.minimum(np.abs(b), np.abs(1 - b)).min(axis=1).max() < 1e-9


def test_coarse_problem_keeps_curves_corners_and_seedable_boundary():
    hole = [(0.3, 0.3), (0.5, 0.7), (0.7, 0.3)]
    dom = Domain.from_polygons([SQUARE, hole], (101, 101), spacing=0.01)
    cd, cm = coarse_problem(dom, Metric.constant(np.eye(2), dom.shape), 3)
    assert cd.shape == (35, 35) and cm.shape == (35, 35) and cd.spacing == pytest.approx(0.03)
    for c, f in zip(cd.curves, dom.curves, strict=True):
        assert np.allclose(c.points * 3, f.points)
        assert np.array_equal(c.corners, f.corners) and c.is_hole == f.is_hole
        pix = np.rint(c.at(np.linspace(0, c.length, 500))).astype(int)
        assert cd.mask[pix[:, 0], pix[:, 1]].all()
    assert cd.area == pytest.approx(dom.area)


def test_size_target_mesh_starts_from_the_packing_on_a_coarse_grid():
    n = 241  # edges of 0.1 along i = 24 px: the refiner marches a grid 4x coarser
    metric = Metric.constant(np.diag([100.0, 25.0]), (n, n))
    dom = _square(n)
    assert grid_factor(metric, dom.mask, 1.0, dom.spacing) == 4
    m = anigeo.mesh(metric, dom, size="unit")
    m.check()
    st = m.stats
    assert st.packed > 0.5 * st.n_points and st.inserted_vertices < 0.2 * st.n_points
    q = anigeo.mesh_quality(m, metric)
    assert q.q_mean > 0.9 and q.angle_p5 > 30
    ideal = 100 / (np.sqrt(3) / 4) * 0.5  # sqrt(det) · area / unit triangle area
    assert 0.8 * ideal < m.n_triangles < 1.2 * ideal
    # the square's corners are mesh points, exactly
    for c in SQUARE:
        assert np.hypot(*(m.points - np.array(c, float)).T).min() < 1e-12


def test_coarse_grid_keeps_the_auto_chord_bound_of_the_input_grid():
    """A curved mask refined on a 4x coarser grid: the default chord bound is the
    input grid's (a share of the element size across the wall, at least 1 input
    pixel), not 4 px, and every boundary chord holds it."""
    from anigeo.meshing.boundary import CHORD_ACROSS, CHORD_FLOOR

    n, r = 241, 100.0
    y, x = np.mgrid[:n, :n]
    mask = (y - 120.2) ** 2 + (x - 119.7) ** 2 <= r * r
    metric = Metric.constant(np.eye(2) / 24.0**2, (n, n))  # unit edges of 24 px
    assert grid_factor(metric, mask, 1.0, 1.0) == 4
    m = anigeo.mesh(metric, mask, size="unit")
    m.check()
    bound = max(CHORD_ACROSS * 24.0, CHORD_FLOOR)
    a, b = m.points[m.boundary_edges].transpose(1, 0, 2)
    mid = np.hypot(*((a + b) / 2 - [120.2, 119.7]).T)
    # the sagitta of a chord of the circle, measured at its midpoint, plus the
    # half pixel by which the traced contour may differ from the circle
    assert (r - mid).max() <= bound + 0.75
    # on the coarse grid, the floor is one input pixel: a quarter of a coarse one
    from anigeo.meshing.boundary import _Boundary
    from anigeo.meshing.quality import _metric_sampler

    cdom, cmetric = coarse_problem(anigeo.Domain.from_mask(mask), metric, 4)
    bnd = _Boundary(cdom, _metric_sampler(cmetric, 4.0), 4.0, pixel=0.25)
    assert bnd.chord_tol(0, "auto", None) == 0.25
    tiny = bnd.chord_tol(0, "auto", 1e-3)  # elements far below a pixel: the floor holds
    np.testing.assert_allclose(tiny, CHORD_FLOOR * 0.25)


def test_fine_factor_follows_the_smallest_cells():
    mask = np.ones((60, 60), bool)
    # unit cells of 1 x 2 px: 2 px² each, f = ceil(sqrt(16 / 2)) = 3
    thin = Metric.constant(np.diag([1.0, 1 / 4.0]), mask.shape)
    assert fine_factor(thin, mask, 1.0, 1.0) == 3
    # a boundary layer 2 px across but 20 px along: 40 px², resolved
    layer = Metric.constant(np.diag([1 / 4.0, 1 / 400.0]), mask.shape)
    assert fine_factor(layer, mask, 1.0, 1.0) == 1
    # 4 x 4 px cells are the threshold; the physical spacing does not matter
    sq = Metric.constant(np.eye(2) / 16.0 * 100, mask.shape)
    assert fine_factor(sq, mask, 1.0, 0.1) == (1 if FINE_AREA <= 16 else 2)
    # the fine grid's size is capped
    big = np.ones((3000, 3000), bool)
    assert fine_factor(Metric.constant(np.diag([1.0, 1 / 4.0]), big.shape), big, 1.0, 1.0) == 1


def test_fine_problem_keeps_curves_and_samples_the_nearest_tensor():
    ii, jj = np.mgrid[:30, :40]
    mask = (ii - 15) ** 2 + (jj - 20) ** 2 <= 10**2
    dom = Domain.from_mask(mask)
    W = 1.0 + jj / 40.0
    fd, fm = fine_problem(dom, Metric.isotropic(W), 3)
    assert fd.shape == (88, 118) and fd.spacing == pytest.approx(1 / 3) and fd.kind == "mask"
    for c, f in zip(fd.curves, dom.curves, strict=True):
        assert np.allclose(c.points / 3, f.points)
        pix = np.rint(c.at(np.linspace(0, c.length, 500))).astype(int)
        assert fd.mask[pix[:, 0], pix[:, 1]].all()
    # fine pixel (a, b) at input position (a / 3, b / 3): the nearest input tensor
    a, b = np.mgrid[: fd.shape[0], : fd.shape[1]]
    near = np.minimum(np.floor(b / 3 + 0.5), 39)
    np.testing.assert_allclose(fm.h00, (1.0 + near / 40.0) ** 2)
    assert fd.area == pytest.approx(dom.area)  # physical units


def test_thin_masks_are_refined_on_a_finer_grid():
    """A strip 5 px wide under its medial metric (1.25 px elements): the refiner
    runs on a 3x finer grid, and the mesh keeps its shape and quality."""
    mask = np.zeros((30, 120), bool)
    mask[12:17, 5:115] = True
    metric = anigeo.medial_axis_metric(mask)
    assert fine_factor(metric, mask, 1.0, 1.0) > 1
    m = anigeo.mesh(metric, mask, size="unit")
    m.check()
    q = anigeo.mesh_quality(m, metric)
    assert q.q_mean > 0.88 and q.angle_p5 > 30
    assert m.area() == pytest.approx(mask.sum(), rel=0.02)


def test_table2_paths_do_not_pack():
    n = 61
    metric = Metric.constant(np.eye(2) * 100.0, (n, n))
    assert anigeo.mesh(metric, _square(n), rho=1.5).stats.packed == 0
    assert anigeo.mesh(metric, _square(n), size="unit", curved_edges=True).stats.packed == 0
