"""Metric design (paper §3, eqs. 8-9; DESIGN §6): numbers that can fail."""

from __future__ import annotations

import numpy as np
import pytest

from anigeo import (
    Metric,
    TensorField,
    boundary_distance_metric,
    complete_tensor_field,
    confidence_region,
    eigen_mapping,
    fast_marching,
    grouping_metric,
    isotropic_image_metric,
    medial_axis_metric,
    parametric_surface_metric,
    structure_tensor,
    surface_metric,
)


def _line_image(n, theta, width=1.0):
    ii, jj = np.mgrid[0:n, 0:n].astype(float)
    c = (n - 1) / 2
    d = np.array([np.cos(theta), np.sin(theta)])
    dist = np.abs(-(ii - c) * d[1] + (jj - c) * d[0])
    return np.exp(-(dist**2) / (2 * width**2)), dist, np.hypot(ii - c, jj - c), d


# --------------------------------------------------------------------------- eq. 8
@pytest.mark.parametrize("deg", [0.0, 30.0, 75.0, 120.0])
def test_structure_tensor_of_a_line_points_along_it(deg):
    img, dist, rad, d = _line_image(129, np.deg2rad(deg))
    T = structure_tensor(img, sigma=2.0, sigma_grad=1.0)
    _, _, e1 = T.eigen()
    near = (dist < 3) & (rad < 50)
    err = np.degrees(np.arccos(np.minimum(1.0, np.abs(e1[near] @ d))))
    assert err.max() < 2.0
    assert (T.anisotropy()[near] > 0.95).all()


def test_structure_tensor_colour_sums_channels():
    img, *_ = _line_image(64, 0.4)
    g = structure_tensor(img, sigma=1.5)
    c = structure_tensor(np.stack([img, 0.5 * img, 0 * img], axis=-1), sigma=1.5)
    np.testing.assert_allclose(c.h01, 1.25 * g.h01, rtol=1e-12, atol=1e-15)


def test_structure_tensor_rejects_bad_images():
    img = np.zeros((8, 8))
    img[3, 5] = np.nan
    with pytest.raises(ValueError, match=r"non-finite.*\(3, 5\)"):
        structure_tensor(img)
    with pytest.raises(ValueError, match="at least 2x2"):
        structure_tensor(np.ones((1, 1)))
    with pytest.raises(ValueError, match="at least 2x2"):
        structure_tensor(np.ones((1, 30)))
    with pytest.raises(ValueError, match="sigma"):
        structure_tensor(np.ones((8, 8)), sigma=-1)
    with pytest.raises(TypeError, match="numeric"):
        structure_tensor(np.array([["a", "b"], ["c", "d"]]))


# --------------------------------------------------------------------------- completion
def _field(h00, h01, h11):
    return TensorField(np.stack([h00, h01, h11], axis=-1))


@pytest.mark.parametrize("solver", ["direct", "rs", "sa", "mg", "mgcg"])
def test_constant_on_region_completes_to_constant(solver):
    rng = np.random.default_rng(0)
    n = 96
    region = rng.random((n, n)) < 0.01
    H = np.array([3.0, -1.2, 0.7])
    noise = rng.random((n, n, 3)) * 5  # outside the region T is garbage
    data = np.where(region[..., None], H, noise * np.array([1, 0, 1]))
    Td = complete_tensor_field(TensorField(data), region, solver=solver)
    err = np.abs(Td.components() - H).max() / np.abs(H).max()
    assert err < 1e-8


@pytest.mark.parametrize("solver", ["direct", "rs", "mg", "mgcg"])
def test_linear_profile_between_bands_and_flat_beyond(solver):
    # Dirichlet bands at columns 20 and 60; Neumann elsewhere: the exact
    # solution is linear between the bands and constant outside them.
    n0, n1 = 40, 90
    region = np.zeros((n0, n1), bool)
    region[:, 20] = region[:, 60] = True
    v = np.zeros((n0, n1))
    v[:, 20], v[:, 60] = 1.0, 5.0
    Td = complete_tensor_field(_field(v, 0 * v, v), region, solver=solver, tol=1e-10)
    j = np.arange(n1)
    exact = np.interp(j, [20, 60], [1.0, 5.0])  # np.interp is flat beyond the ends
    assert np.abs(Td.h00 - exact[None, :]).max() < 1e-6
    # No pull toward the border: the values at the far border equal the band's.
    assert np.abs(Td.h11[:, -1] - 5.0).max() < 1e-6 and np.abs(Td.h11[:, 0] - 1.0).max() < 1e-6


@pytest.mark.parametrize("solver", ["rs", "mgcg"])
def test_central_constant_region_stays_constant_to_the_border(solver):
    n = 80
    region = np.zeros((n, n), bool)
    region[30:50, 30:50] = True
    one = np.ones((n, n))
    Td = complete_tensor_field(_field(2 * one, 0.5 * one, one), region, solver=solver)
    np.testing.assert_allclose(Td.components(), np.broadcast_to([2.0, 0.5, 1.0], (n, n, 3)))


def _direct_completion(region, values):
    """Reference: the Laplace system assembled by hand and solved by ``spsolve``."""
    import scipy.sparse as sp
    from scipy.sparse.linalg import spsolve

    n0, n1 = region.shape
    idx = -np.ones((n0, n1), dtype=np.int64)
    unk = np.argwhere(~region)
    idx[~region] = np.arange(len(unk))
    rows, cols, vals = [], [], []
    rhs = np.zeros((len(unk), values.shape[-1]))
    for r, (i, j) in enumerate(unk):
        deg = 0
        for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)):
            if not (0 <= a < n0 and 0 <= b < n1):
                continue  # Neumann: the border pixel has fewer neighbours
            deg += 1
            if region[a, b]:
                rhs[r] += values[a, b]
            else:
                rows.append(r), cols.append(idx[a, b]), vals.append(-1.0)
        rows.append(r), cols.append(r), vals.append(float(deg))
    A = sp.csc_matrix((vals, (rows, cols)), shape=(len(unk),) * 2)
    out = values.copy()
    out[~region] = spsolve(A, rhs).reshape(len(unk), -1)
    return out


@pytest.mark.parametrize("solver", ["mgcg", "mg", "rs"])
@pytest.mark.parametrize("shape", [(64, 64), (97, 128), (128, 75)])
def test_iterative_solvers_match_a_direct_solve(solver, shape):
    # Random Dirichlet pixels, a curve touching the top border and a block in a
    # corner; odd and even sizes exercise the multigrid's coarsening at the border.
    rng = np.random.default_rng(shape[0] * shape[1])
    n0, n1 = shape
    region = rng.random(shape) < 0.01
    ii, jj = np.mgrid[0:n0, 0:n1]
    region |= np.abs(jj - 0.4 * n1 - 0.2 * (ii - 10) ** 2 / n0) < 1.0  # parabola from the top
    region[-6:, -4:] = True  # corner block
    a = rng.random(shape) + 1.0
    c = rng.random(shape) + 1.0
    h01 = 0.5 * np.sqrt(a * c) * np.cos(3 * ii / n0)
    T = _field(a, h01, c)
    exact = _direct_completion(region, T.components())
    Td, info = complete_tensor_field(T, region, solver=solver, tol=1e-8, return_info=True)
    span = exact.max(axis=(0, 1)) - exact.min(axis=(0, 1))
    err = np.abs(Td.components() - exact).max(axis=(0, 1)) / span
    assert err.max() < 1e-6, (err, info)
    assert max(info["residuals"]) <= 1e-8
    # Neumann: the normal difference at the free part of the border is small
    # compared to the field's variation (no pull toward the border).
    free = ~region[:, 0] & ~region[:, 1]
    assert np.abs(Td.h00[free, 0] - Td.h00[free, 1]).max() < 0.2 * span[0]


def test_multigrid_default_tolerance_error_bound():
    # tol=1e-6 (default): max error within a few 1e-6 of the variation, and
    # the reported residual is the recomputed one.
    rng = np.random.default_rng(7)
    n = 120
    region = rng.random((n, n)) < 0.005
    region[0, :] = False
    region[:, 60] = True
    T = _field(rng.random((n, n)) + 1, np.zeros((n, n)), rng.random((n, n)) + 1)
    exact = _direct_completion(region, T.components())
    Td, info = complete_tensor_field(T, region, return_info=True)
    assert info["solver"] == "mgcg" and info["levels"] >= 3
    assert max(info["residuals"]) <= 1e-6
    err = np.abs(Td.components() - exact).max() / np.ptp(exact[..., [0, 2]])
    assert err < 1e-5


@pytest.mark.parametrize("shape", [(2, 2), (2, 9), (1000, 3), (5, 7)])
def test_multigrid_thin_and_tiny_grids(shape):
    region = np.zeros(shape, bool)
    region[0, 0] = region[-1, -1] = True
    v = np.zeros(shape)
    v[0, 0], v[-1, -1] = 1.0, 3.0
    T = _field(v, 0 * v, v)
    exact = _direct_completion(region, T.components())
    for solver in ("mgcg", "mg"):
        Td = complete_tensor_field(T, region, solver=solver, tol=1e-10)
        np.testing.assert_allclose(Td.components(), exact, atol=1e-8)


def test_completion_bad_inputs_and_full_region():
    T = structure_tensor(np.zeros((16, 16)), sigma=1.0)
    with pytest.raises(ValueError, match="region is empty"):
        complete_tensor_field(T, np.zeros((16, 16), bool))
    with pytest.raises(ValueError, match="shape"):
        complete_tensor_field(T, np.ones((8, 8), bool))
    with pytest.raises(TypeError, match="boolean"):
        complete_tensor_field(T, np.ones((16, 16)))
    full = complete_tensor_field(T, np.ones((16, 16), bool))
    np.testing.assert_array_equal(full.components(), T.components())


def test_confidence_region_and_empty_grouping():
    img, dist, rad, _ = _line_image(64, 0.3)
    T = structure_tensor(img, sigma=2.0)
    reg = confidence_region(T, eps=0.05)
    assert reg[(dist < 2) & (rad < 20)].all()
    assert not confidence_region(structure_tensor(np.zeros((9, 9)))).any()
    with pytest.raises(ValueError, match="flat"):
        grouping_metric(np.zeros((32, 32)))
    rng = np.random.default_rng(1)
    with pytest.raises(ValueError, match="confidence region is empty"):
        grouping_metric(rng.random((32, 32)), sigma=4.0, eps=1e-6)


# --------------------------------------------------------------------------- eq. 9
def test_eigen_mapping_and_grouping_metric_are_cheap_along_curves():
    img, dist, rad, d = _line_image(96, np.deg2rad(40))
    H = grouping_metric(img, sigma=2.0, eta=0.05)
    assert isinstance(H, Metric)
    near = (dist < 2) & (rad < 30)
    hd = np.einsum("...i,...ij,...j->...", np.broadcast_to(d, H.shape + (2,)), H.tensors, d)
    dp = np.array([-d[1], d[0]])
    hp = np.einsum("...i,...ij,...j->...", np.broadcast_to(dp, H.shape + (2,)), H.tensors, dp)
    assert (hp[near] / hd[near]).min() > 10  # across the line costs ≥ √10 × more
    # eq. 9 exactly on a hand-made tensor
    T = _field(np.full((2, 2), 4.0), np.zeros((2, 2)), np.full((2, 2), 1.0))
    M = eigen_mapping(T, eta=0.5)
    np.testing.assert_allclose(M.h00, 1 / 4.5)
    np.testing.assert_allclose(M.h11, 1 / 1.5)
    with pytest.raises(ValueError, match="eta"):
        eigen_mapping(T, eta=0)


def test_isotropic_image_metric_kinds():
    img, dist, rad, _ = _line_image(64, 0.2)
    for kind in ("gradient", "bright"):
        H = isotropic_image_metric(img, floor=0.05, kind=kind)
        w = np.sqrt(H.h00)
        assert np.allclose(H.h01, 0) and np.allclose(H.h00, H.h11)
        assert w[(dist < 0.5) & (rad < 20)].max() < 0.2 * w[dist > 15].min()
    with pytest.raises(ValueError, match="kind"):
        isotropic_image_metric(img, floor=0.1, kind="nope")
    with pytest.raises(ValueError, match="floor"):
        isotropic_image_metric(img, floor=0)


# --------------------------------------------------------------------------- domains
def test_medial_axis_metric_stretches_along_a_band():
    n0, n1 = 60, 200
    mask = np.zeros((n0, n1), bool)
    mask[20:40, 10:190] = True  # a horizontal band: axis along j
    H = medial_axis_metric(mask, aspect=3.0)
    lam1, lam2, e1 = H.eigen()
    mid = np.zeros_like(mask)
    # (the sizes are graded from the band's ends, by 0.3 per pixel: 50 px in,
    # the unit length along reaches its 15 px)
    mid[22:38, 60:140] = True
    # the expensive direction (e1 of H) is across the band, i.e. along i
    assert np.abs(e1[mid][:, 0]).min() > np.cos(np.deg2rad(2))
    np.testing.assert_allclose(np.sqrt(lam1[mid] / lam2[mid]), 3.0, rtol=0.05)
    # default across-size: 2R / 4 with half-width R ≈ 10 px
    np.testing.assert_allclose(1 / np.sqrt(lam1[mid]), 5.0, rtol=0.15)
    with pytest.raises(ValueError, match="empty"):
        medial_axis_metric(np.zeros((10, 10), bool))


def test_boundary_distance_metric_grades_from_walls():
    mask = np.ones((50, 50), bool)
    H = boundary_distance_metric(mask, h_min=1.0, h_max=6.0, growth=0.5)
    h = 1 / np.sqrt(H.h00)
    # d is measured to the wall half a pixel beyond the border row: d = 0.5 there
    assert h[0, 25] == pytest.approx(1.25) and h[25, 25] == pytest.approx(6.0)
    Ha = boundary_distance_metric(mask, h_min=1.0, h_max=6.0, growth=0.5, aspect=3.0)
    lam1, lam2, e1 = Ha.eigen()
    assert abs(e1[5, 25, 0]) > 0.99  # near the top wall the small length is along i
    with pytest.raises(ValueError, match="h_max"):
        boundary_distance_metric(mask, h_min=3, h_max=2)
    with pytest.raises(ValueError, match="no wall"):
        boundary_distance_metric(mask, border_is_wall=False)


def test_from_function_vectorised_and_per_pixel():
    import math

    a = Metric.from_function(lambda i, j: (0.1 * i, 4.0 + 0 * j, 1.0), (5, 7))
    b = Metric.from_function(lambda i, j: (0.1 * i, 4.0, 1.0), (5, 7), vectorized=False)
    c = Metric.from_function(lambda i, j: [[1.0 + math.sin(i) ** 2, 0.0], [0.0, 2.0]], (5, 7))
    np.testing.assert_allclose(a.components(), b.components(), atol=1e-14)
    assert c.h00[1, 3] == pytest.approx(1 + math.sin(1) ** 2)
    with pytest.raises(ValueError, match="positive definite"):
        Metric.from_function(lambda i, j: np.array([[1.0, 2.0], [2.0, 1.0]]), (3, 3))


# --------------------------------------------------------------------------- surfaces
def test_surface_metric_of_a_plane_is_exact():
    a, b = 0.7, -1.3
    ii, jj = np.mgrid[0:20, 0:30].astype(float)
    H = surface_metric(a * ii + b * jj, spacing=0.5)
    # z per physical unit: a/0.5 and b/0.5
    ga, gb = a / 0.5, b / 0.5
    assert np.abs(H.h00 - (1 + ga * ga)).max() < 1e-12
    assert np.abs(H.h01 - ga * gb).max() < 1e-12
    assert np.abs(H.h11 - (1 + gb * gb)).max() < 1e-12
    X = np.stack([ii * 0.5, jj * 0.5, a * ii + b * jj], axis=-1)
    P = parametric_surface_metric(X, spacing=0.5)
    np.testing.assert_allclose(P.components(), H.components(), atol=1e-12)


def test_parametric_surface_metric_rejects_singular_points():
    ii, jj = np.mgrid[0:10, 0:10].astype(float)
    X = np.stack([ii, 0 * jj, 0 * ii], axis=-1)  # X_j = 0 everywhere
    with pytest.raises(ValueError, match=r"singular.*\(0, 0\)"):
        parametric_surface_metric(X)
    with pytest.raises(ValueError, match=r"\(n0, n1, 3\)"):
        parametric_surface_metric(np.zeros((5, 5, 2)))
    with pytest.raises(ValueError, match="non-finite"):
        surface_metric(np.full((4, 4), np.nan))


N_HEMI, R_HEMI = 513, 240.0


@pytest.fixture(scope="module")
def hemisphere():
    c = (N_HEMI - 1) // 2
    ii, jj = np.mgrid[0:N_HEMI, 0:N_HEMI].astype(float)
    r = np.hypot(ii - c, jj - c)
    z = np.sqrt(np.maximum(R_HEMI**2 - r**2, 0.0))
    H = surface_metric(z)
    U = fast_marching(H, [c, c]).distance
    exact = R_HEMI * np.arcsin(np.minimum(r, R_HEMI) / R_HEMI)
    return H, U, r, exact


def test_hemisphere_metric_integrates_to_the_arc_length(hemisphere):
    # ∫ sqrt(e_rᵀ H e_r) dr along the radius i = c, j > c equals R·arcsin(r/R).
    H, _, r, exact = hemisphere
    c = (N_HEMI - 1) // 2
    k = int(0.8 * R_HEMI)
    speed = np.sqrt(H.h11[c, c : c + k + 1])
    arc = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]))])
    rel = np.abs(arc[10:] - exact[c, c + 10 : c + k + 1]) / exact[c, c + 10 : c + k + 1]
    assert rel.max() < 1e-3


def test_hemisphere_geodesic_distance_from_the_top(hemisphere):
    # DESIGN §6 / issue 4: within 1% of R·arcsin(r/R) for r < 0.8 R at 513².
    _, U, r, exact = hemisphere
    inside = (r > 0) & (r < 0.8 * R_HEMI)
    rel = np.abs(U[inside] - exact[inside]) / exact[inside]
    assert rel.max() < 0.01


def test_medial_axis_metric_is_reproducible():
    # skimage's medial_axis breaks ties at random without a seed; the horse gave
    # a different metric (and mesh) on every run.
    import skimage.data

    mask = ~skimage.data.horse()[::2, ::2].astype(bool)
    a, b = medial_axis_metric(mask), medial_axis_metric(mask)
    for x, y in ((a.h00, b.h00), (a.h01, b.h01), (a.h11, b.h11)):
        np.testing.assert_array_equal(x, y)
