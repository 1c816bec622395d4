"""The public API's naming and units conventions (docs/design.md, "Conventions").

Renamed arguments keep working this release with a DeprecationWarning, and
give the same results as the new names.
"""

import numpy as np
import pytest
from skimage import data

import anigeo


def _image(n=40):
    ii, jj = np.mgrid[0:n, 0:n]
    return np.exp(-(((ii - n / 2) ** 2 + (jj - n / 3) ** 2) / 60.0))


def test_isotropic_floor_was_epsilon():
    img = _image()
    new = anigeo.isotropic_image_metric(img, floor=0.1)
    with pytest.warns(DeprecationWarning, match="floor"):
        old = anigeo.isotropic_image_metric(img, epsilon=0.1)
    assert np.array_equal(new.h00, old.h00)
    with pytest.raises(TypeError, match="both"):
        anigeo.isotropic_image_metric(img, epsilon=0.1, floor=0.1)


def test_group_iso_floor_was_epsilon():
    img = _image()
    pts = np.array([[10.0, 10.0], [12.0, 20.0], [20.0, 25.0], [30.0, 12.0]])
    new = anigeo.group(img, pts, metric="isotropic", iso_floor=0.2)
    with pytest.warns(DeprecationWarning, match="iso_floor"):
        old = anigeo.group(img, pts, metric="isotropic", epsilon=0.2)
    assert np.array_equal(new.edges, old.edges)
    assert np.array_equal(new.lengths, old.lengths)


def test_spacing_is_keyword_only_with_a_transition():
    m = anigeo.Metric.constant(np.eye(2), (10, 10))
    path = np.array([[0.0, 0.0], [3.0, 4.0]])
    assert anigeo.path_length(m, path, spacing=2.0) == pytest.approx(10.0)
    with pytest.warns(DeprecationWarning, match="spacing"):
        assert anigeo.path_length(m, path, 2.0) == pytest.approx(10.0)
    z = np.add.outer(np.arange(8.0), np.zeros(8))
    with pytest.warns(DeprecationWarning, match="spacing"):
        old = anigeo.surface_metric(z, 0.5)
    assert np.array_equal(old.h00, anigeo.surface_metric(z, spacing=0.5).h00)


def test_domain_may_be_a_domain_or_a_mask():
    mask = np.ones((24, 24), bool)
    mask[4:20, 12] = False
    dom = anigeo.Domain.from_mask(mask)
    m = anigeo.Metric.from_eigen(np.full((24, 24), 0.3), 9.0, 1.0)
    a = anigeo.fast_marching(m, [[2.0, 2.0]], domain=dom)
    b = anigeo.fast_marching(m, [[2.0, 2.0]], domain=mask)
    assert np.array_equal(a.distance, b.distance)
    s1 = anigeo.farthest_point_sampling(m, 6, domain=dom)
    s2 = anigeo.farthest_point_sampling(m, 6, domain=mask)
    assert np.array_equal(s1.seeds, s2.seeds)


@pytest.mark.parametrize("h", [0.5, 2.0])
def test_size_metrics_are_per_physical_unit(h):
    """With sizes given in physical units, the metric scales as 1 / spacing²."""
    mask = data.horse() == 0
    a = anigeo.medial_axis_metric(mask)
    b = anigeo.medial_axis_metric(mask, spacing=h, min_size=h)
    assert np.allclose(b.h00 * h * h, a.h00) and np.allclose(b.h11 * h * h, a.h11)
    c = anigeo.boundary_distance_metric(mask, h_min=2.0, h_max=10.0)
    d = anigeo.boundary_distance_metric(mask, h_min=2.0 * h, h_max=10.0 * h, spacing=h)
    assert np.allclose(d.h00 * h * h, c.h00)


def test_image_size_metric_bounds_its_unit_lengths():
    img = _image(60)
    H = anigeo.image_size_metric(img, h_min=2.0, h_max=8.0)
    lam1, lam2, _ = H.eigen()
    # tr H = 2 / h_max² + (1 / h_min² - 1 / h_max²) tr G / max tr G
    assert (lam1 + lam2).max() == pytest.approx(1 / 4.0 + 1 / 64.0, rel=1e-9)
    assert lam1.max() <= 1 / 4.0 and lam2.min() == pytest.approx(1 / 64.0, rel=1e-9)
