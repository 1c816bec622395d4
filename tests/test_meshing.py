"""Meshing (Table 2): validity on several domains, the ρ* angle bound, determinism,
degenerate inputs, quality measures and output files."""

import math

import numpy as np
import pytest

from anigeo import Metric, width_bounded_metric
from anigeo.meshing import Domain, Mesh, MeshError, check_triangulation, mesh, mesh_quality


def unit_square(n=61):
    h = 1 / (n - 1)
    return Domain.from_polygons([[(0, 0), (0, 1), (1, 1), (1, 0)]], (n, n), spacing=h)


def test_square_constant_metric_valid_and_angle_bound():
    dom = unit_square()
    metric = Metric.constant(np.diag([1 / 0.15**2, 1 / 0.3**2]), dom.shape)
    rho = math.sqrt(2)
    m = mesh(metric, dom, rho=rho)
    m.check()
    assert m.stats.stop == "converged"
    q = mesh_quality(m, metric)
    # θ_min = arcsin(1 / (2ρ*)) ≈ 20.7° for ρ* = √2; the grid Voronoi blurs ρ
    # slightly, so allow a few degrees on the very worst triangle.
    bound = math.degrees(math.asin(1 / (2 * rho)))
    assert q.angle_p5 >= bound
    assert q.angle_min >= bound - 5
    # The four corners are points, the boundary edges follow the square.
    corners = {(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)}
    assert corners <= {tuple(np.round(p, 12)) for p in m.points[m.on_boundary]}
    assert m.area() == pytest.approx(1.0)


def test_disk_hole_unit_size():
    n = 81
    ii, jj = np.mgrid[0:n, 0:n]
    mask = (ii - 40) ** 2 + (jj - 40) ** 2 > 15**2
    dom = Domain.from_mask(mask)
    metric = Metric.constant(np.eye(2) / 36, mask.shape)
    m = mesh(metric, dom, size="unit")
    m.check()
    assert len(m.boundary_loops) == 2
    q = mesh_quality(m, metric)
    assert q.q_mean > 0.92
    assert q.angle_min > 25
    assert 0.9 < q.edge_mean < 1.2
    assert q.edge_in_range > 0.9


def test_two_components_anisotropic():
    mask = np.zeros((50, 90), bool)
    mask[5:45, 5:40] = True
    mask[5:45, 50:85] = True
    dom = Domain.from_mask(mask)
    metric = Metric.from_eigen(0.5, 1 / 3.0**2, 1 / 9.0**2, shape=mask.shape)
    m = mesh(metric, dom, rho=1.5, size="unit")
    m.check()
    assert len(m.boundary_loops) == 2


def test_horse_valid():
    import skimage.data

    mask = ~skimage.data.horse()[::5, ::5].astype(bool)
    dom = Domain.from_mask(mask)
    metric = Metric.constant(np.eye(2) / 9, mask.shape)
    m = mesh(metric, dom, rho=1.5, size="unit")
    m.check()
    # The straight mesh covers the traced contour's area to within its chords,
    # with a unit count near the ideal ∫ sqrt(det H) / (√3/4) of the metric meshed
    # (3 px edges, and finer in the legs, 2-4 px wide: the width bound) and usable shapes.
    a = m.points[m.triangles]
    e1, e2 = a[:, 1] - a[:, 0], a[:, 2] - a[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum()
    assert abs(area - dom.area) <= 0.01 * dom.area
    metric = width_bounded_metric(metric, mask)
    det = metric.h00 * metric.h11 - metric.h01**2
    ideal = np.sqrt(det)[mask].sum() / (np.sqrt(3) / 4)
    assert dom.area / (np.sqrt(3) / 4 * 9) < 0.7 * ideal  # the bound matters here
    assert 0.7 * ideal <= m.n_triangles <= 1.3 * ideal
    q = mesh_quality(m, metric)
    assert q.q_mean >= 0.85 and q.angle_p5 >= 25


def test_deterministic():
    dom = unit_square(41)
    metric = Metric.from_eigen(0.3, 1 / 0.1**2, 1 / 0.25**2, shape=dom.shape)
    a = mesh(metric, dom, size="unit")
    b = mesh(metric, dom, size="unit")
    assert np.array_equal(a.points, b.points)
    assert np.array_equal(a.triangles, b.triangles)


def test_max_points_stops_with_warning_and_valid_mesh():
    dom = unit_square(41)
    metric = Metric.constant(np.eye(2) * 400, dom.shape)
    with pytest.warns(RuntimeWarning, match="max_points"):
        m = mesh(metric, dom, size="unit", max_points=30)
    m.check()
    assert m.stats.stop == "max_points"
    assert m.n_points <= 30


def test_one_pixel_domain():
    mask = np.zeros((7, 7), bool)
    mask[3, 3] = True
    m = mesh(Metric.constant(np.eye(2), mask.shape), Domain.from_mask(mask), size="unit")
    m.check()  # documented: the diamond of its contour, 3 boundary points, 1 triangle
    assert (m.n_points, m.n_triangles) == (3, 1)


def test_bad_arguments():
    dom = unit_square(21)
    metric = Metric.constant(np.eye(2), dom.shape)
    with pytest.raises(ValueError, match="rho"):
        mesh(metric, dom, rho=0.2)
    with pytest.raises(ValueError, match="size"):
        mesh(metric, dom, size="huge")
    with pytest.raises(ValueError, match="shape"):
        mesh(Metric.constant(np.eye(2), (5, 5)), dom)
    with pytest.raises(TypeError, match="domain"):
        mesh(metric, "square")
    with pytest.raises(TypeError, match="metric"):
        mesh(dom, np.eye(2))
    with pytest.raises(ValueError, match="empty"):
        Domain.from_mask(np.zeros((4, 4), bool))


def test_check_catches_invalid():
    P = np.array([[0, 0], [0, 1], [1, 1], [1, 0]], float)  # CCW in (i, j): (0,0)->(0,1)->(1,1)
    loop = [np.array([0, 3, 2, 1])]
    # Orientation in (i, j): cross((0,1)-(0,0), (1,1)-(0,0)) = 0*1 - 1*1 < 0 -> (0,3,2,1) is CCW.
    good = np.array([[0, 3, 2], [0, 2, 1]])
    check_triangulation(P, good, loop)
    with pytest.raises(MeshError):
        check_triangulation(P, good[:1], loop)  # half the square missing
    with pytest.raises(MeshError):
        check_triangulation(P, good[:, ::-1], loop)  # clockwise
    with pytest.raises(MeshError):
        check_triangulation(P, np.vstack([good, [[0, 3, 2]]]), loop)  # overlap


def test_quality_of_equilateral_is_one():
    P = np.array([[0, 0], [1, 0], [0.5, math.sqrt(3) / 2]])
    q = mesh_quality((P, np.array([[0, 1, 2]])), np.eye(2))
    assert q.q_mean == pytest.approx(1.0)
    assert q.angle_min == pytest.approx(60.0)
    assert q.edge_in_range == 1.0


def test_write_keeps_orientation(tmp_path):
    import meshio

    mask = np.zeros((30, 40), bool)
    mask[3:27, 3:37] = True
    # fit_pixels=False: boundary points on the traced contour, whose top row is at i = 2.5.
    m = mesh(
        Metric.constant(np.eye(2) / 25, mask.shape),
        Domain.from_mask(mask),
        size="unit",
        fit_pixels=False,
    )
    for ext in (".vtk", ".vtu", ".msh", ".obj"):
        p = m.write(tmp_path / f"m{ext}")
        back = meshio.read(p)
        tri = back.cells_dict["triangle"]
        xy = back.points[:, :2]
        a, b, c = xy[tri[:, 0]], xy[tri[:, 1]], xy[tri[:, 2]]
        cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
        assert (cross > 0).all()
        # Image rows grow downward; y must grow upward: top row i = 3 maps to the largest y.
        assert xy[:, 1].max() == pytest.approx(29 - 2.5)
    with pytest.raises(ValueError, match="extension"):
        m.write(tmp_path / "m.unknownext")
    assert not list(tmp_path.glob(".*part*"))


def test_mesh_class_roundtrip_props():
    P = np.array([[0, 0], [0, 1], [1, 1], [1, 0]], float)
    m = Mesh(P, np.array([[0, 3, 2], [0, 2, 1]]), [np.array([0, 3, 2, 1])])
    m.check()
    assert m.boundary_edges.shape == (4, 2)
    assert m.on_boundary.all()
    assert m.edges().shape == (5, 2)


def test_time_limit_stops_with_warning_and_valid_mesh():
    dom = unit_square(81)
    metric = Metric.constant(np.eye(2) * 900, dom.shape)
    # Far under the whole mesh's time (about 0.06 s on an idle machine, where
    # 0.05 s sometimes converged first): the first check stops it.
    with pytest.warns(RuntimeWarning, match="time_limit"):
        m = mesh(metric, dom, size="unit", time_limit=1e-4)
    m.check()
    assert m.stats.stop == "time_limit"
    with pytest.raises(ValueError, match="time_limit"):
        mesh(metric, dom, size="unit", time_limit=-1)


def test_repair_is_metric_cdt_and_valid(monkeypatch):
    # Cells of about 3 pixels: the grid Voronoi misses vertices, the raw complex is
    # invalid and the constrained Delaunay triangulation in the metric replaces it.
    # (mesh() would refine such cells on a finer grid, where the complex is valid:
    # kept on the user's grid here, for the repair.)
    import skimage.data

    import anigeo.meshing.api as api

    monkeypatch.setattr(api, "fine_factor", lambda *a: 1)

    mask = ~skimage.data.horse()[::5, ::5].astype(bool)
    dom = Domain.from_mask(mask)
    metric = Metric.constant(np.eye(2) / 9, mask.shape)
    m = mesh(metric, dom, size="unit")
    m.check()
    assert not m.stats.raw_valid  # else the repair below is not exercised at all
    assert m.stats.repair == "metric_cdt"
    assert m.stats.repaired_triangles < m.n_triangles
    words = m.stats.repair_summary()
    assert "not a valid triangulation" in words and m.stats.raw_error in words
    assert f"{m.stats.repaired_triangles} of {m.n_triangles} triangles differ" in words


def test_metric_cdt_constant_metric_is_metric_delaunay():
    from scipy.spatial import Delaunay

    from anigeo.meshing._cdt import metric_cdt
    from anigeo.meshing.assemble import _in_loops

    rng = np.random.default_rng(3)
    box = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    P = np.vstack([box, rng.uniform(0.05, 0.95, (60, 2))])
    loops = [np.arange(4)]
    M = np.array([[9.0, 2.0], [2.0, 1.0]])
    H = np.tile([M[0, 0], M[0, 1], M[1, 1]], (len(P), 1))
    T, info = metric_cdt(P, loops, H, lambda q: _in_loops(q, P, loops))
    check_triangulation(P, T, loops)
    assert not info["flip_cap_reached"]
    # the Delaunay triangulation of the points mapped by sqrt(M) (a convex domain)
    ref = Delaunay(P @ np.linalg.cholesky(M)).simplices
    assert {tuple(sorted(t)) for t in T.tolist()} == {tuple(sorted(t)) for t in ref.tolist()}


def _square_metrics(n=201):
    ii, jj = np.mgrid[0:n, 0:n] / (n - 1)
    lam1 = 1 / (0.02 + 0.2 * jj) ** 2
    return {
        "graded": Metric.from_eigen(np.pi / 2 * ii, lam1, lam1 / 9),
        "constant 30°": Metric.from_eigen(np.pi / 6, 1 / 0.05**2, 1 / 0.15**2, (n, n)),
    }


@pytest.mark.parametrize("name", ["graded", "constant 30°"])
def test_rho_refinement_checks_every_output_triangle(name):
    # Issue 6: with the graded field, Table 2's geodesic ρ alone stopped at 10
    # points, a fan from one corner with 3 of 8 triangles below θ_min (min 18°
    # for ρ* = 1.2): geodesically round triangles that are straight-edge slivers.
    from anigeo.meshing.quality import _metric_sampler, _tri_measures, straight_rho

    dom = unit_square(201)
    metric = _square_metrics()[name]
    counts = []
    for rho in (1.5, 1.2):
        m = mesh(metric, dom, rho=rho, max_points=3000)
        m.check()
        assert m.stats.stop == "converged"
        sampler = _metric_sampler(metric, m.spacing)
        _, ang, _ = _tri_measures(m.points, m.triangles, sampler)
        theta = math.degrees(math.asin(1 / (2 * rho)))
        assert np.mean(ang.min(axis=1) < theta) <= 0.02
        # the square's corners are not sharper than θ_min in these metrics: none exempt
        assert straight_rho(m.points, m.triangles, sampler).max() <= rho * (1 + 1e-6)
        counts.append(m.n_points)
    if name == "graded":
        assert counts[1] > counts[0]
    else:  # four metric-good triangles already meet ρ* = 1.2 (min angle about 41°)
        assert counts[1] >= counts[0]


@pytest.mark.parametrize(
    "params",
    [
        # issue 10's fuzz: a staircase corner between two half-pixel samples
        '{"n0": 27, "n1": 34, "source": "mask", "layout": "two_holes", "vertices": 9, '
        '"field": "constant", "ratio": 7.438744, "edge_px": 5.370016, "mode": "rho", '
        '"seed": 2030730817}',
        # an encroachment split whose two new chords strayed from the curve
        '{"n0": 24, "n1": 21, "source": "mask", "layout": "one", "vertices": 9, '
        '"field": "piecewise", "ratio": 1.124149, "edge_px": 6.059662, "mode": "rho", '
        '"seed": 1346768117}',
    ],
)
def test_boundary_tol_holds_from_chord_to_curve(params):
    """boundary_tol = 1 px bounds the final boundary loops' distance to the curves."""
    import json

    from properties import check_mesh

    out = check_mesh(json.loads(params))
    assert out["mesh.loops"] is None, out["mesh.loops"]


def test_speckled_mask_meshes():
    # A one-pixel speck in diagonal contact with a notch of the main component:
    # the chord that skips the notch (within boundary_tol) ran through the
    # speck's seed and the repair could not recover it (MeshError).
    from scipy import ndimage

    rng = np.random.default_rng(36)
    n = int(rng.integers(20, 50))
    mask = ndimage.gaussian_filter(rng.random((n, n)), 2) > 0.5
    band = (mask ^ ndimage.binary_erosion(mask)) | (ndimage.binary_dilation(mask) ^ mask)
    mask ^= band & (rng.random(mask.shape) < 0.3)
    metric = Metric.constant(np.eye(2) / float(rng.uniform(2, 6)) ** 2, mask.shape)
    dom = Domain.from_mask(mask)
    m = mesh(metric, dom, size="unit", max_points=3000)
    m.check()
    assert len(m.boundary_loops) == len(dom.curves)


@pytest.mark.parametrize("size", [None, "unit"])
def test_triangle_tests_memo_equals_recomputation(monkeypatch, size):
    # The refiner reuses the last diagram's per-triangle tests for the triangles
    # it still has; each step's arrays must equal a measurement from scratch.
    from anigeo.meshing import refine

    seen = []
    memo = refine._Mesher._triangle_tests

    def checked(self, vor, T):
        rs, tiny, grid = memo(self, vor, T)
        P = self._pts
        assert np.array_equal(rs, refine.straight_rho(P, T, self.sampler))
        assert np.array_equal(tiny, self.rules.small(P, T) | self.rules.distorted(P, T))
        assert np.array_equal(grid, self.rules.grid_limited(P, T))
        seen.append(self._tri_memo is not None)
        return rs, tiny, grid

    monkeypatch.setattr(refine._Mesher, "_triangle_tests", checked)
    n = 121
    i, j = np.mgrid[:n, :n]
    # a circular field: eigenvalues that vary, so triangles keep failing ρ*
    r = np.hypot(i - 60.0, j - 60.0) + 5.0
    th = np.arctan2(j - 60.0, i - 60.0)
    metric = Metric.from_eigen(th, 1 / (0.2 * r) ** 2, 1 / (0.6 * r) ** 2)
    mask = np.ones((n, n), bool)
    mesh(metric, Domain.from_mask(mask), rho=1.3, size=size, max_points=3000)
    assert len(seen) >= 3
