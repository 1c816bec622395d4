"""Metric and TensorField: constructors, spectral quantities, validation."""

import numpy as np
import pytest

from anigeo import Metric, TensorField


def rot(t):
    return np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])


def test_array_layouts_agree():
    rng = np.random.default_rng(0)
    a = rng.uniform(1, 2, (4, 5))
    b = rng.uniform(-0.5, 0.5, (4, 5))
    c = rng.uniform(1, 2, (4, 5))
    full = np.stack([np.stack([a, b], -1), np.stack([b, c], -1)], -2)
    m1 = Metric(full)
    m2 = Metric(np.stack([a, b, c], -1))
    assert m1.shape == (4, 5)
    np.testing.assert_array_equal(m1.components(), m2.components())
    np.testing.assert_array_equal(m1.tensors, full)


def test_constant_and_isotropic():
    H = rot(0.3) @ np.diag([4.0, 1.0]) @ rot(0.3).T
    m = Metric.constant(H, (3, 7))
    assert m.shape == (3, 7)
    np.testing.assert_allclose(m.tensors[2, 6], H)
    W = np.linspace(0.5, 2, 12).reshape(3, 4)
    iso = Metric.isotropic(W)
    np.testing.assert_allclose(iso.h00, W**2)
    np.testing.assert_allclose(iso.h11, W**2)
    assert not iso.h01.any()


@pytest.mark.parametrize("theta", [0.0, 0.4, -1.2, np.pi / 2])
def test_from_eigen_and_eigen(theta):
    m = Metric.from_eigen(theta, 9.0, 1.0, shape=(2, 3))
    lam1, lam2, e1 = m.eigen()
    np.testing.assert_allclose(lam1, 9.0)
    np.testing.assert_allclose(lam2, 1.0)
    # e1 is the unit eigenvector of lam1, up to sign
    np.testing.assert_allclose(np.abs(e1 @ [np.cos(theta), np.sin(theta)]), 1.0, atol=1e-12)
    np.testing.assert_allclose(m.anisotropy(), 0.8)  # (9 - 1) / (9 + 1), eq. 2


def test_from_eigen_broadcasts_arrays():
    th = np.linspace(0, np.pi, 6)[None, :]
    m = Metric.from_eigen(th, np.full((4, 1), 2.0), 1.0)
    assert m.shape == (4, 6)
    _, _, e1 = m.eigen()
    np.testing.assert_allclose(np.abs(np.sum(e1 * np.stack([np.cos(th), np.sin(th)], -1), -1)), 1)


def test_anisotropy_formula_eq2():
    rng = np.random.default_rng(1)
    a, c = rng.uniform(1, 3, (2, 50))
    b = rng.uniform(-0.9, 0.9, 50)
    m = Metric(np.stack([a, b, c], -1)[None])
    expect = np.sqrt((a - c) ** 2 + 4 * b**2) / (a + c)
    np.testing.assert_allclose(m.anisotropy()[0], expect)


def test_with_anisotropy_keeps_eigenvectors_and_determinant():
    m = Metric.from_eigen(np.linspace(0, 3, 20).reshape(4, 5), 16.0, 1.0)
    for alpha in (0.0, 0.3, 0.9):
        w = m.with_anisotropy(alpha)
        np.testing.assert_allclose(w.anisotropy(), alpha, atol=1e-12)
        np.testing.assert_allclose(w.determinant(), m.determinant())
        if alpha > 0:
            _, _, e_m = m.eigen()
            _, _, e_w = w.eigen()
            np.testing.assert_allclose(np.abs(np.sum(e_m * e_w, -1)), 1.0, atol=1e-12)


def test_inverse():
    m = Metric.from_eigen(0.7, 25.0, 0.5, shape=(3, 3))
    prod = np.einsum("...ij,...jk->...ik", m.tensors, m.inverse().tensors)
    np.testing.assert_allclose(prod, np.broadcast_to(np.eye(2), prod.shape), atol=1e-12)


def test_tensor_field_accepts_rank_one():
    v = np.array([0.3, 0.7])
    T = TensorField(np.broadcast_to(np.outer(v, v), (2, 2, 2, 2)))
    np.testing.assert_allclose(T.anisotropy(), 1.0)


@pytest.mark.parametrize(
    "data, match",
    [
        (np.stack([np.ones((3, 3)), np.zeros((3, 3)), -np.ones((3, 3))], -1), r"pixel \(0, 0\)"),
        (np.stack([np.ones((3, 3)), 2 * np.ones((3, 3)), np.ones((3, 3))], -1), "positive"),
        (np.ones((3, 3, 4)), "shape"),
    ],
)
def test_metric_rejects_bad_tensors(data, match):
    with pytest.raises(ValueError, match=match):
        Metric(data)


@pytest.mark.parametrize("definite", [False, True])
def test_validation_kernel_equals_the_numpy_tests(definite):
    """The one-pass check flags exactly the pixels of the elementwise NumPy
    formulation, on tensors drawn at the edge of (semi-)definiteness."""
    from anigeo.metric._tensor_kernels import first_bad_tensor

    rng = np.random.default_rng(3)
    n = 20000
    v = rng.normal(size=(n, 2))
    lam = rng.choice([0.0, 1e-300, 1e-13, 1e-7, 1.0], size=(n, 2)) * rng.choice([1, -1], (n, 2))
    h00 = lam[:, 0] * v[:, 0] ** 2 + lam[:, 1] * v[:, 1] ** 2
    h01 = (lam[:, 0] - lam[:, 1]) * v[:, 0] * v[:, 1]
    h11 = lam[:, 0] * v[:, 1] ** 2 + lam[:, 1] * v[:, 0] ** 2
    det = h00 * h11 - h01 * h01
    if definite:
        bad = ~((h00 > 0) & (h11 > 0) & (det > 1e-14 * (h00 * h11)))
    else:
        tr = np.abs(h00) + np.abs(h11)
        bad = (h00 < -1e-12 * tr) | (h11 < -1e-12 * tr) | (det < -1e-12 * tr * tr)
    assert 0 < bad.sum() < n
    for k in range(0, n, 997):  # the first bad pixel from many starting points
        sl = slice(k, None)
        comps = [np.ascontiguousarray(x[sl].reshape(1, -1)) for x in (h00, h01, h11)]
        want = np.flatnonzero(bad[sl])
        assert first_bad_tensor(*comps, definite) == (-1, want[0] if want.size else -1)
    h01[5] = np.inf
    assert first_bad_tensor(h00[None], h01[None], h11[None], definite)[0] == 5


def test_metric_names_first_bad_pixel():
    d = np.tile([1.0, 0.0, 1.0], (4, 5, 1))
    d[2, 3, 1] = np.nan
    with pytest.raises(ValueError, match=r"non-finite .* pixel \(2, 3\)"):
        Metric(d)
    d[2, 3, 1] = 0.0
    d[1, 4, 2] = 0.0
    with pytest.raises(ValueError, match=r"positive definite at pixel \(1, 4\)"):
        Metric(d)
    full = np.tile(np.eye(2), (2, 2, 1, 1))
    full[1, 0, 0, 1] = 0.5
    with pytest.raises(ValueError, match=r"symmetric at pixel \(1, 0\)"):
        Metric(full)
    with pytest.raises(TypeError):
        Metric(np.array([["a"]]))


def test_builders_reject_bad_arguments():
    with pytest.raises(ValueError, match="positive definite"):
        Metric.constant([[1, 0], [0, -1]], (2, 2))
    with pytest.raises(ValueError, match="symmetric"):
        Metric.constant([[1, 0.5], [0, 1]], (2, 2))
    with pytest.raises(ValueError, match="shape"):
        Metric.constant(np.eye(2), (0, 3))
    with pytest.raises(ValueError, match=r"W must be finite and > 0; bad value at pixel \(0, 1\)"):
        Metric.isotropic(np.array([[1.0, 0.0]]))
    with pytest.raises(ValueError, match="lam2"):
        Metric.from_eigen(0.0, 1.0, -1.0, shape=(2, 2))
    with pytest.raises(ValueError, match="shape is required"):
        Metric.from_eigen(0.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="alpha"):
        Metric.constant(np.eye(2), (2, 2)).with_anisotropy(1.0)
