"""Synthetic grouping scenes: reproducibility, ground truth, category geometry, scoring."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from anigeo.grouping.scenes import (
    CATEGORIES,
    hausdorff,
    make_scene,
    scene_from_curves,
    scene_set,
    score,
)


@pytest.mark.parametrize("category", CATEGORIES)
def test_scene_ground_truth_is_consistent(category):
    sc = make_scene(category, seed=5)  # a seed whose rejection sampling is quick
    n0, n1 = sc.image.shape
    assert sc.image.dtype == np.float64 and 0 <= sc.image.min() and sc.image.max() <= 1
    assert (sc.points >= 0).all() and (sc.points[:, 0] <= n0 - 1).all()
    assert (sc.points[:, 1] <= n1 - 1).all()
    # Every point belongs to exactly one curve.
    allidx = np.sort(np.concatenate(sc.curves))
    assert allidx.tolist() == list(range(sc.n_points))
    n_true = sum(
        len(c) - 1 + (cl and len(c) > 2) for c, cl in zip(sc.curves, sc.closed, strict=True)
    )
    assert len(sc.true_edges()) == n_true
    # Consecutive points are about their curve's spacing apart along it (chord <= arc).
    assert len(sc.info["spacings"]) == len(sc.curves)
    for idx, cl, step in zip(sc.curves, sc.closed, sc.info["spacings"], strict=True):
        seq = np.r_[idx, idx[:1]] if cl else idx
        chord = np.linalg.norm(np.diff(sc.points[seq], axis=0), axis=1)
        assert chord.max() < 1.2 * step + 2
        assert chord.min() > (0.5 if category != "curvy" else 0.4) * step
    # True polylines pass near their points.
    for idx, line in zip(sc.curves, sc.polylines, strict=True):
        assert cKDTree(line).query(sc.points[idx])[0].max() < 2.0


def test_dots_share_points_and_truth_with_dashes():
    for category in ("curvy", "touching"):
        a = make_scene(category, seed=2, spacing=24)
        b = make_scene(category, seed=2, spacing=24, render="dots")
        assert np.array_equal(a.points, b.points) and a.true_edges() == b.true_edges()
        assert a.image.shape == b.image.shape == (256, 256)  # 192 px at 18 px spacing
        # Dots light far fewer pixels than dashes, and none between the dots.
        assert (b.image > 0.5).sum() < 0.4 * (a.image > 0.5).sum()


def test_new_categories_have_their_geometry():
    for seed in range(3):
        many = make_scene("many", seed=seed)
        assert 5 <= len(many.curves) <= 9 and not any(many.closed)
        assert all(2 <= len(c) <= 9 for c in many.curves)
        touch = make_scene("touching", seed=seed)
        d = cKDTree(touch.polylines[1]).query(touch.polylines[0])[0].min()
        assert d < 1.5, "the two curves touch"
        pa, pb = (touch.points[c] for c in touch.curves)
        assert cKDTree(pb).query(pa)[0].min() < 2.0, "a point of each at the contact"
        curvy = make_scene("curvy", seed=seed)
        for idx, cl in zip(curvy.curves, curvy.closed, strict=True):
            p = curvy.points[np.r_[idx, idx[:2]] if cl else idx]
            u = np.diff(p, axis=0)
            cos = (u[1:] * u[:-1]).sum(1) / np.linalg.norm(u[1:], axis=1)
            cos /= np.linalg.norm(u[:-1], axis=1)
            assert np.degrees(np.arccos(cos.min())) > 30, "turns of more than 30 degrees"


def test_scene_from_curves_and_exact_curves():
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    ring = 60 + 40 * np.stack([np.cos(t), np.sin(t)], axis=1)
    line = np.stack([np.full(100, 10.0), np.linspace(10, 110, 100)], axis=1)
    sc = scene_from_curves([ring, line], [True, False], (120, 125), spacing=16.0, seed=3)
    assert sc.category == "custom" and sc.image.shape == (120, 125)
    assert len(sc.curves[0]) == round(2 * np.pi * 40 / 16) and len(sc.curves[1]) == 6
    true = sorted(sc.true_edges())
    s = score(sc, true)
    assert s["curves_exact"] == 2 and s["n_curves"] == 2
    ring_edge = next(e for e in true if e[0] in sc.curves[0])
    s = score(sc, [e for e in true if e != ring_edge])
    assert s["curves_exact"] == 1
    line_end = sc.curves[1][-1]
    s = score(sc, [*true, (min(ring_edge[0], line_end), max(ring_edge[0], line_end))])
    assert s["curves_exact"] == 0, "an extra edge spoils both curves it touches"


def test_scenes_are_reproducible_and_seeded():
    a, b = make_scene("tangent", seed=3), make_scene("tangent", seed=3)
    assert np.array_equal(a.image, b.image) and np.array_equal(a.points, b.points)
    c = make_scene("tangent", seed=4)
    assert not np.array_equal(a.points.shape, c.points.shape) or not np.allclose(a.points, c.points)
    s = scene_set(2, seed=10, categories=("sparse", "clutter"))
    assert [x.category for x in s] == ["sparse", "sparse", "clutter", "clutter"]
    assert [x.seed for x in s] == [10, 11, 10, 11]


@pytest.mark.parametrize("category", ["parallel", "tangent"])
def test_close_categories_are_closer_than_the_gaps(category):
    for seed in range(3):
        sc = make_scene(category, seed=seed)
        a, b = sc.polylines[0], sc.polylines[1]
        d = cKDTree(b).query(a)[0].min()
        assert d < sc.info["gap"], "curves closer than their dash gaps"
        assert d > 2.0, "but they do not touch"


def test_separated_curves_are_far_apart():
    sc = make_scene("separated", seed=1)
    lines = sc.polylines
    for k in range(len(lines)):
        for m in range(k + 1, len(lines)):
            assert cKDTree(lines[m]).query(lines[k])[0].min() > 2 * sc.spacing


def test_bad_scene_arguments():
    with pytest.raises(ValueError, match="category"):
        make_scene("spiral")
    with pytest.raises(ValueError, match="size"):
        make_scene("sparse", size=40)
    with pytest.raises(ValueError, match="dash"):
        make_scene("sparse", dash=20.0, spacing=10.0)
    with pytest.raises(ValueError, match="render"):
        make_scene("sparse", render="lines")
    with pytest.raises(ValueError, match="one closed flag per curve"):
        scene_from_curves([np.zeros((3, 2))], [True, False], 100, spacing=10.0)


def test_score_and_hausdorff():
    sc = make_scene("separated", seed=0)
    true = sorted(sc.true_edges())
    curves = [
        (idx, sc.points[np.r_[idx, idx[:1]] if cl else idx])
        for idx, cl in zip(sc.curves, sc.closed, strict=True)
    ]
    s = score(sc, true, curves)
    assert s["f1"] == 1.0 and s["exact"] and s["hausdorff"] < 0.6 * sc.spacing
    s = score(sc, true[:-1])
    assert s["precision"] == 1.0 and s["recall"] < 1.0 and not s["exact"]
    s = score(sc, [])
    assert s["recall"] == 0.0 and s["f1"] == 0.0
    assert hausdorff([[0, 0], [0, 1]], [[0, 0], [3, 1]]) == pytest.approx(3.0)
