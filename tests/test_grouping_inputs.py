"""Grouping inputs beyond the paper: fragments, merged close points, images without
orientation, images that are not curves (issue 13)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from anigeo.grouping import ImageContentWarning, OrientationWarning
from anigeo.grouping.design import (
    DATA_SCALE,
    ISOTROPIC_ANISOTROPY,
    RELIABLE_ANISOTROPY,
    _anisotropy_along,
    _point_chords,
    point_spacing,
)
from anigeo.grouping.fragments import fragment_endpoints, sparse_curve_check
from anigeo.grouping.graph import merge_close_points, split_merged
from anigeo.grouping.grouping import group
from anigeo.grouping.scenes import dashed_image, make_scene, scene_from_curves, score
from anigeo.metric import Metric


def quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


# --------------------------------------------------------------------------- fragments
@pytest.fixture(scope="module")
def broken_line():
    """A bright line cut by three gaps (5, 6, 7 px) into four fragments, and their ends."""
    img = np.zeros((40, 120))
    cuts = [(30, 35), (60, 66), (90, 97)]
    img[20, 5:115] = 1.0
    for a, b in cuts:
        img[20, a:b] = 0.0
    pts, frag = fragment_endpoints(img, sigma=0, pairs=True)
    return img, pts, frag


def test_fragment_endpoints_pairs_the_ends_of_each_fragment(broken_line):
    _, pts, frag = broken_line
    assert pts[:, 1].tolist() == [5, 29, 35, 59, 66, 89, 97, 114]
    assert frag.tolist() == [[0, 1], [2, 3], [4, 5], [6, 7]]
    # A branching skeleton: its two farthest ends are paired, the third stays free.
    img = np.zeros((40, 60))
    img[20, 5:55] = 1.0
    img[5:20, 30] = 1.0
    pts, frag = fragment_endpoints(img, sigma=0, pairs=True)
    assert len(pts) == 3 and frag.shape == (1, 2)
    far = pts[frag[0]]
    assert sorted(far[:, 1].tolist()) == [5.0, 54.0]


@pytest.mark.parametrize("metric", ["anisotropic", "isotropic", "euclidean"])
def test_fragments_are_kept_and_gaps_filled(broken_line, metric):
    img, pts, frag = broken_line
    g = quiet(group, img, pts, metric=metric, fragments=frag)
    assert g.edges[: len(frag)].tolist() == frag.tolist(), "fragments come first"
    assert g.gap_fills().tolist() == [[1, 2], [3, 4], [5, 6]]
    assert len(g.curves) == 1 and g.curves[0].indices.tolist() == list(range(8))
    gap_lengths = g.lengths[len(frag) :]
    if metric == "euclidean":
        np.testing.assert_allclose(gap_lengths, [6, 7, 8])
    assert np.all(np.isfinite(g.lengths)) and np.all(g.lengths > 0)
    assert g.to_dict()["fragments"] == frag.tolist()
    # Without the fragments, Table 1 links the same chain here; with a
    # fragment declared between the chain's ends it must close a loop.
    loop = quiet(group, img, pts, metric=metric, fragments=[*frag.tolist(), (0, 7)])
    assert len(loop.curves) == 1 and loop.curves[0].closed


def test_a_fragment_need_not_be_a_delaunay_edge(broken_line):
    img, pts, _ = broken_line
    cand = {tuple(e) for e in quiet(group, img, pts, paths=False).candidate_edges.tolist()}
    a, b = next((0, j) for j in range(7, 0, -1) if (0, j) not in cand)
    # Points a and b are not Delaunay neighbours: the fragment is traced on its own.
    g = quiet(group, img, pts, metric="anisotropic", fragments=[(a, b)])
    assert (a, b) in g.edge_set()
    path = g.edge_paths[(a, b)]
    assert np.allclose(path[0], pts[a]) and np.allclose(path[-1], pts[b], atol=1.0)
    # The geodesic runs along the line and costs what the chain of Delaunay edges does.
    assert np.abs(path[:, 0] - 20).max() < 2
    length = g.lengths[g.edges.tolist().index([a, b])]
    index = {tuple(e): k for k, e in enumerate(g.candidate_edges.tolist())}
    chain = sum(g.candidate_lengths[index[(k, k + 1)]] for k in range(a, b))
    assert length == pytest.approx(chain, rel=0.1)


@pytest.mark.parametrize(
    ("fragments", "match"),
    [
        ([(0, 8)], r"fragments\[0\] = \[0, 8\] is not a pair of indices in \[0, 7\]"),
        ([(0, 1), (2, 2)], r"fragments\[1\] = \[2, 2\] joins a point to itself"),
        ([(0, 1), (1, 0)], r"fragments\[1\] = \[0, 1\] is given twice"),
        ([(0, 1), (0, 2), (0, 3)], "point 0 ends 3 fragments"),
        ([0, 1, 2], r"fragments must have shape \(F, 2\)"),
        ([(0.5, 1)], "integer point indices"),
    ],
)
def test_bad_fragments(broken_line, fragments, match):
    img, pts, _ = broken_line
    with pytest.raises((ValueError, TypeError), match=match):
        group(img, pts, metric="euclidean", fragments=fragments)


# --------------------------------------------------------------------------- close points
def test_merge_close_points_chains_and_first_points():
    pts = [[0, 0], [9, 9], [0, 0.4], [0, 0.8], [20, 20], [20.1, 20.1]]
    node, first = merge_close_points(pts, 0.5)
    assert node.tolist() == [0, 1, 0, 0, 2, 2] and first.tolist() == [0, 1, 4]


def test_touching_curves_keep_their_own_points():
    # Two straight dashed lines crossing at (40, 40), each with a point there,
    # 0.2 px apart: one node of the marching, two passages in the result.
    h = [(40.0, float(j)) for j in range(10, 71, 10)]
    v = [(float(i), 40.2) for i in range(10, 71, 10)]
    pts = np.array(h + v)
    dashes = [np.array([[40.0, j - 2.0 + 0.4 * t] for t in range(11)]) for j in range(10, 71, 10)]
    dashes += [np.array([[i - 2.0 + 0.4 * t, 40.2] for t in range(11)]) for i in range(10, 71, 10)]
    img = dashed_image(81, dashes, noise=0.02, rng=np.random.default_rng(1))
    g = quiet(group, img, pts, metric="anisotropic")
    assert g.nodes[3] == g.nodes[10] and len(set(g.nodes.tolist())) == 13
    assert g.degree().max() <= 2
    line = np.r_[np.zeros(7, int), np.ones(7, int)]
    cross = [e for e in g.edge_set() if line[e[0]] != line[e[1]]]
    assert not cross, f"each line goes straight through its own point: {cross}"
    assert sorted(len(c.indices) for c in g.curves) == [7, 7]
    with pytest.raises(ValueError, match="0.2 px apart"):
        group(img, pts, close_points="raise")


def test_split_merged_respects_pinned_fragment_ends():
    pts = np.array([[0, -5], [0, 0], [0, 0.2], [0, 5]], float)
    node = np.array([0, 1, 1, 2])
    edges = np.array([[0, 1], [1, 2]])
    # Straight through one point, unless the fragment pins an end to point 2.
    assert split_merged(pts, node, edges, [(None, None)] * 2).tolist() == [[0, 1], [1, 3]]
    pinned = split_merged(pts, node, edges, [(None, 2), (None, None)])
    assert pinned.tolist() == [[0, 2], [2, 3]]


# --------------------------------------------------------------------------- orientation
def test_dots_take_the_scale_from_the_spacing():
    sc = make_scene("tangent", seed=2, render="dots")
    with pytest.warns(OrientationWarning, match="from the point spacing"):
        g = group(sc.image, sc.points)
    assert g.design.sigma_grad == pytest.approx(DATA_SCALE * point_spacing(sc.points))
    assert g.design.isotropic_share == 0.0
    iso = group(sc.image, sc.points, metric="isotropic", iso_kind="bright")
    f_aniso, f_iso = score(sc, g.edges)["f1"], score(sc, iso.edges)["f1"]
    # Dotted curves that come closer than their spacing: orientation separates them.
    # (the co-circularity test lifts the isotropic metric here from below 0.5 to 0.61)
    assert f_aniso > 0.9 and f_aniso > f_iso + 0.3, (f_aniso, f_iso)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        paper = group(sc.image, sc.points, adapt=False)  # the chain as printed
    assert paper.design.sigma_grad == 1.5
    assert score(sc, paper.edges)["f1"] < f_aniso
    with pytest.raises(ValueError, match="image is flat"):
        group(np.zeros((40, 40)), [[5, 5], [30, 30]], adapt=False)


def test_point_chords_join_consecutive_points():
    rng = np.random.default_rng(3)
    order = rng.permutation(7)
    row = np.zeros((7, 2))
    row[order, 1] = 10.0 * np.arange(7)  # a row along j, in shuffled order
    chords = {tuple(sorted((int(order[k]), int(order[k + 1])))) for k in range(6)}
    assert set(map(tuple, _point_chords(row).tolist())) == chords


@pytest.mark.parametrize(("axis", "expected"), [(0, 0.5), (1, -0.5), (None, 0.0)])
def test_anisotropy_along_the_chords_is_exact(axis, expected):
    # H = diag(1, 3): travel along i costs 1, along j 3, at 45 degrees 2;
    # 1 - 2 u'Hu / tr H is then 0.5, -0.5 and 0.
    comp = np.zeros((60, 60, 3))
    comp[..., 0], comp[..., 2] = 1.0, 3.0
    s = np.arange(5.0) * 10 + 5
    pts = {0: np.stack([s, np.full(5, 30.0)], 1), 1: np.stack([np.full(5, 30.0), s], 1)}
    pts[None] = np.stack([s, s], 1)
    assert _anisotropy_along(Metric(comp), pts[axis]) == pytest.approx(expected, abs=1e-12)
    # The corners of a square have no axis (two neighbours at a right angle): no chord.
    square = np.array([[10.0, 10.0], [10.0, 20.0], [20.0, 10.0], [20.0, 20.0]])
    assert _anisotropy_along(Metric(comp), square) is None


def test_dots_whose_metric_crosses_their_chords_blend_to_isotropic():
    # Six small dotted circles 6 px apart, 7-8 dots each: at the data scale the
    # tensor sees each dot's own ring, anisotropic at the points but running
    # across the circles; a gentle dotted wave at the same spacing keeps the chain.
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    rings = [
        np.stack([52 + 50 * ci + 22 * np.cos(t), 52 + 50 * cj + 22 * np.sin(t)], 1)
        for ci in range(2)
        for cj in range(3)
    ]
    sc = scene_from_curves(rings, [True] * 6, (154, 254), spacing=18.0, render="dots")
    with pytest.warns(OrientationWarning, match="along the points' chords"):
        g = group(sc.image, sc.points)
    assert g.design.along < ISOTROPIC_ANISOTROPY and g.design.isotropic_share == 1.0
    # The test at the points alone would blend less than 10 % toward isotropic.
    span = RELIABLE_ANISOTROPY - ISOTROPIC_ANISOTROPY
    assert g.design.anisotropy > RELIABLE_ANISOTROPY - 0.1 * span
    u = np.linspace(0, 1, 400)
    wave = np.stack([60 + 30 * np.sin(2 * np.pi * u), 20 + 160 * u], 1)
    sc = scene_from_curves([wave], [False], (120, 200), spacing=18.0, render="dots")
    g = quiet(group, sc.image, sc.points)
    assert g.design.along > RELIABLE_ANISOTROPY and g.design.isotropic_share == 0.0
    assert score(sc, g.edges)["f1"] > 0.9


def test_dashes_keep_the_paper_chain():
    sc = make_scene("tangent", seed=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g = group(sc.image, sc.points)
    assert (g.design.sigma, g.design.sigma_grad, g.design.isotropic_share) == (1.5, 1.5, 0.0)
    assert g.design.anisotropy > 0.5


@pytest.mark.parametrize("image", ["flat", "noise", "one dot"])
def test_no_orientation_falls_back_to_isotropic(image):
    rng = np.random.default_rng(0)
    img = {
        "flat": np.zeros((40, 40)),
        "noise": rng.random((40, 40)),
        "one dot": dashed_image(40, [np.array([[20.0, 20.0]])]),
    }[image]
    pts = [[5.0, 5.0], [5.0, 30.0], [30.0, 12.0], [33.0, 33.0]]
    with pytest.warns(OrientationWarning, match="isotropic"):
        g = quiet_content(group, img, pts)
    assert g.design.isotropic_share == 1.0
    assert g.degree().max() <= 2 and len(g.curves) >= 1


def quiet_content(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImageContentWarning)
        return fn(*args, **kwargs)


# --------------------------------------------------------------------------- image content
def test_sparse_curve_check():
    for cat in ("clutter", "many"):
        for render in ("dashes", "dots"):
            assert sparse_curve_check(make_scene(cat, seed=0, render=render).image) == []
    half = np.zeros((80, 80))
    half[:, :40] = 1.0
    reasons = sparse_curve_check(half)
    assert len(reasons) == 2 and "51%" in reasons[0]
    # Dark curves on white: fine with either polarity left open, not with the wrong one.
    drawing = 1.0 - make_scene("separated", seed=0).image
    assert sparse_curve_check(drawing) == []
    assert sparse_curve_check(drawing, invert=False)
    assert sparse_curve_check(drawing, invert=True) == []


def test_photo_like_images_warn():
    ii, jj = np.mgrid[0:96, 0:96]
    photo = 0.5 + 0.4 * np.sin(ii / 9.0) * np.cos(jj / 13.0)
    pts = [[10.0, 10.0], [50.0, 60.0], [80.0, 20.0]]
    with pytest.warns(ImageContentWarning, match="does not look like sparse curves"):
        quiet_orientation(group, photo, pts, metric="isotropic")
    with pytest.warns(ImageContentWarning, match="would cover"):
        fragment_endpoints(photo)
    sc = make_scene("clutter", seed=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ImageContentWarning)
        group(sc.image, sc.points, metric="isotropic")
        fragment_endpoints(sc.image)


def quiet_orientation(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrientationWarning)
        return fn(*args, **kwargs)
