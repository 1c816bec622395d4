"""Domain: boundary curves from masks and polygons, orientation, area, containment."""

import numpy as np
import pytest

from anigeo.meshing.domain import Domain, signed_area


def test_mask_square_with_hole_curves_and_area():
    m = np.zeros((20, 30), bool)
    m[2:18, 2:28] = True
    m[8:12, 10:14] = False
    d = Domain.from_mask(m, spacing=0.5)
    assert d.n_components == 1 and d.n_holes == 1
    orient = d.orientations()
    for c, o in zip(d.curves, orient, strict=True):
        assert np.sign(signed_area(c.points)) == o
    # The 0.5 contour cuts each convex pixel corner by 1/8 and adds 1/8 at concave ones.
    assert d.area == pytest.approx((m.sum() - 4 / 8 + 4 / 8) * 0.25)
    assert d.contains([[1.5, 1.5], [5.0, 6.0], [0.2, 0.2]]).tolist() == [True, False, False]


def test_mask_two_components():
    m = np.zeros((20, 40), bool)
    m[2:18, 2:18] = True
    m[2:18, 22:38] = True
    d = Domain.from_mask(m)
    assert d.n_components == 2 and d.n_holes == 0
    assert sorted(c.component for c in d.curves) == [0, 1]


def test_hole_touching_border_is_a_notch():
    # Documented: a hole open to the image border is part of the outer boundary.
    m = np.ones((20, 20), bool)
    m[0:8, 8:12] = False
    d = Domain.from_mask(m)
    assert d.n_holes == 0 and d.n_components == 1


def test_polygons_exact_corners_and_nesting():
    sq = [(0, 0), (0, 1), (1, 1), (1, 0)]  # clockwise in (i, j): reoriented
    tri = [(0.3, 0.3), (0.6, 0.3), (0.6, 0.6)]
    d = Domain.from_polygons([sq, tri], (51, 51), spacing=1 / 50)
    assert d.n_holes == 1
    assert d.area == pytest.approx(1 - 0.045)
    outer = d.boundary_curves()[0]
    assert {tuple(np.round(p, 12)) for p in outer} == {(0, 0), (0, 1), (1, 1), (1, 0)}
    assert len(d.curves[0].corners) == 4
    # Every boundary point has a marchable nearest pixel.
    for c in d.curves:
        p = np.rint(c.at(np.linspace(0, c.length, 500, endpoint=False))).astype(int)
        assert d.mask[p[:, 0], p[:, 1]].all()
    assert not d.contains([0.45, 0.4]) and d.contains([0.1, 0.9])


def test_smooth_ring_has_no_corners():
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    circle = np.stack([5 + 3 * np.cos(t), 5 + 3 * np.sin(t)], 1)
    d = Domain.from_polygons([circle], (11, 11), smooth=[0])
    assert len(d.curves[0].corners) == 0


@pytest.mark.parametrize(
    "mask, err",
    [
        (np.zeros((5, 5), bool), "empty"),
        (np.zeros((5, 5)), "boolean"),
        (np.zeros(5, bool), "2-D"),
    ],
)
def test_bad_masks(mask, err):
    with pytest.raises((ValueError, TypeError), match=err):
        Domain.from_mask(mask)


def test_one_pixel_mask_is_a_tiny_diamond():
    m = np.zeros((5, 5), bool)
    m[2, 2] = True
    d = Domain.from_mask(m)
    assert d.area == pytest.approx(0.5)


_SQ = [(1, 1), (1, 8), (8, 8), (8, 1)]


@pytest.mark.parametrize(
    "rings, err",
    [
        ([[(0, 0), (1, 1)]], "at least 3"),
        ([[(0, 0), (1, 1), (2, 2)]], "zero area"),
        ([[(0, 0), (0, 20), (5, 5)]], "outside the grid"),
        ([[(0, 0), (4, 4), (0, 7), (5, 0)]], "crosses itself"),
        ([], "empty"),
        # issue 10: duplicate, touching and self-touching rings used to be accepted
        ([_SQ, _SQ], r"rings\[1\] duplicates rings\[0\]"),
        ([_SQ, _SQ[::-1]], r"rings\[1\] duplicates rings\[0\]"),
        ([_SQ, [(8, 3), (9, 3), (9, 5), (8, 5)]], r"rings\[0\] touches rings\[1\] \(edge 2"),
        ([_SQ, [(8, 8), (9, 8), (9, 9)]], r"rings\[0\] touches rings\[1\]"),
        ([_SQ, [(1, 3), (3, 3), (3, 5)]], r"rings\[0\] touches rings\[1\]"),  # hole on border
        ([_SQ, [(5, 5), (9, 5), (9, 9), (5, 9)]], r"rings\[0\] crosses rings\[1\]"),
        ([[(0, 0), (6, 6), (0, 9), (9, 9), (6, 6), (9, 0)]], r"rings\[0\] touches itself"),
        ([[(0, 0), (0, 6), (6, 6), (6, 3), (6, 8)]], r"rings\[0\] doubles back .* vertex 3"),
        ([[(1, 1), (6, 6), (1, 6), (6, 1)]], r"rings\[0\] crosses itself"),  # zero-area bowtie
        ([_SQ, [(2, 2), (np.nan, 3), (3, 3)]], r"rings\[1\] has non-finite"),
    ],
)
def test_bad_polygons(rings, err):
    with pytest.raises(ValueError, match=err):
        Domain.from_polygons(rings, (10, 10))


def test_polygon_raster_matches_skimage():
    from skimage.draw import polygon

    from anigeo.meshing._domain_kernels import toggle_polygon

    rng = np.random.default_rng(7)
    rings = [
        np.array([[0, 0], [0, 40], [40, 40], [40, 0.0]]),
        np.array([[3, 3], [3, 30], [17, 17], [30, 30], [30, 3.0]]),
    ]
    for k in range(60):
        nv = int(rng.integers(3, 12))
        ang = np.sort(rng.uniform(0, 2 * np.pi, nv))
        r = rng.uniform(5, 30, nv)
        pts = np.stack([32 + r * np.sin(ang), 32 + r * np.cos(ang)], 1)
        rings.append(np.round(pts) if k % 2 else pts)
    for a in rings:
        ref = np.zeros((65, 65), bool)
        rr, cc = polygon(a[:, 0], a[:, 1], shape=ref.shape)
        ref[rr, cc] = True
        got = np.zeros_like(ref)
        toggle_polygon(np.ascontiguousarray(a), got)
        np.testing.assert_array_equal(got, ref)


def test_many_vertex_rings_checked_quickly():
    """Thousands of vertices: the sweep keeps the simplicity test well under a second."""
    import time

    t = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    rings = [np.stack([100 + 90 * np.cos(t), 100 + 90 * np.sin(t)], 1)]
    rings += [np.stack([100 + r * np.cos(t[::40]), 100 + r * np.sin(t[::40])], 1) for r in (20, 40)]
    t0 = time.perf_counter()
    d = Domain.from_polygons(rings, (201, 201))
    assert (d.n_components, d.n_holes) == (2, 1)
    touching = rings + [rings[2] + np.array([0.0, 0.0])]
    touching[3] = np.stack([100 + 40 * np.cos(t[20::40]), 100 + 40 * np.sin(t[20::40])], 1)
    with pytest.raises(ValueError, match=r"rings\[2\] crosses rings\[3\]"):
        Domain.from_polygons(touching, (201, 201))
    assert time.perf_counter() - t0 < 5.0
