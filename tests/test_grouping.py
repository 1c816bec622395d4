"""Perceptual grouping (paper §3, Table 1): greedy selection, curves, metrics, inputs, CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from anigeo import Metric
from anigeo.grouping import graph
from anigeo.grouping.graph import point_orientations
from anigeo.grouping.grouping import (
    chain_curves,
    euclidean_delaunay_edges,
    fragment_endpoints,
    greedy_selection,
    group,
)
from anigeo.grouping.scenes import dashed_image, make_scene, score

# Parameters of the tests' metric design, the same as the benchmark's.
PARAMS = {"sigma": 1.5, "sigma_grad": 1.5, "eps": 0.05, "eta": 0.005}


def dashes_along(p0, p1, spacing, dash):
    """Points every ``spacing`` px on segment p0 -> p1 (dash centres) and their dashes."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    u = (p1 - p0) / np.linalg.norm(p1 - p0)
    n = int(np.linalg.norm(p1 - p0) // spacing) + 1
    centres = p0 + spacing * np.arange(n)[:, None] * u
    t = np.arange(-dash / 2, dash / 2 + 1e-9, 0.4)
    return centres, [c + t[:, None] * u for c in centres]


@pytest.fixture(scope="module")
def parallel_lines():
    """Two parallel dashed lines 5 px apart; dashes 10 px, gaps 8 px (> 5 px)."""
    rng = np.random.default_rng(3)
    a, da = dashes_along((40, 12), (40, 150), 18.0, 10.0)
    b, db = dashes_along((45, 12), (45, 150), 18.0, 10.0)
    img = dashed_image((90, 162), da + db, noise=0.03, rng=rng)
    return img, a, b


def segments_cross(p, q) -> bool:
    """Whether two polylines (L, 2) have a proper crossing between their segments."""
    a0, a1 = p[:-1, None, :], p[1:, None, :]
    b0, b1 = q[None, :-1, :], q[None, 1:, :]

    def orient(x, y, z):
        return (y[..., 0] - x[..., 0]) * (z[..., 1] - x[..., 1]) - (y[..., 1] - x[..., 1]) * (
            z[..., 0] - x[..., 0]
        )

    d1, d2 = orient(a0, a1, b0), orient(a0, a1, b1)
    d3, d4 = orient(b0, b1, a0), orient(b0, b1, a1)
    return bool(np.any((d1 * d2 < 0) & (d3 * d4 < 0)))


# --------------------------------------------------------------------------- Table 1
def test_greedy_selection_follows_table1():
    # A star centre 0 with three spokes: the two shortest spokes win, then the
    # outer points link.
    edges = [(0, 1), (0, 2), (0, 3), (1, 3), (2, 3)]
    lengths = [1.0, 2.0, 3.0, 4.0, 5.0]
    kept = greedy_selection(4, edges, lengths)
    assert kept.tolist() == [0, 1, 3, 4]
    # Equal lengths: ties broken by the lower index pair, whatever the input order.
    kept = greedy_selection(3, [(1, 2), (0, 2), (0, 1)], [1.0, 1.0, 1.0])
    assert kept.tolist() == [2, 1, 0]
    with pytest.raises(ValueError, match="lengths"):
        greedy_selection(3, [(0, 1)], [1.0, 2.0])


def test_chain_curves_open_closed_isolated():
    curves, isolated = chain_curves(8, [(3, 1), (1, 0), (4, 5), (5, 6), (6, 4)])
    assert isolated.tolist() == [2, 7]
    (open_idx, open_cl), (loop_idx, loop_cl) = curves
    assert not open_cl and open_idx.tolist() == [0, 1, 3]
    assert loop_cl and loop_idx.tolist() == [4, 5, 6]
    with pytest.raises(ValueError, match="degree 3"):
        chain_curves(4, [(0, 1), (0, 2), (0, 3)])


def test_euclidean_delaunay_collinear_points():
    pts = np.array([[0.0, 5.0], [0.0, 1.0], [0.0, 3.0]])
    e, d = euclidean_delaunay_edges(pts)
    assert {tuple(x) for x in e.tolist()} == {(1, 2), (0, 2)}
    assert np.allclose(d, 2.0)


# --------------------------------------------------------------------------- metrics
def test_parallel_dashed_lines_anisotropic_right_euclidean_wrong(parallel_lines):
    img, a, b = parallel_lines
    pts = np.vstack([a, b])
    na = len(a)
    line = np.r_[np.zeros(na, int), np.ones(len(b), int)]
    true = {(k, k + 1) for k in range(na - 1)} | {(na + k, na + k + 1) for k in range(len(b) - 1)}
    ends = {0, na - 1, na, len(pts) - 1}

    g = group(img, pts, metric="anisotropic", stop_ratio=None, **PARAMS)
    kept = g.edge_set()
    assert true <= kept, "every consecutive pair along a line is linked"
    cross = {e for e in kept if line[e[0]] != line[e[1]]}
    # Table 1 never stops: the only cross-line edges join the lines' free ends.
    assert cross and all(e[0] in ends and e[1] in ends for e in cross)
    # The default stopping rule leaves at most one U-turn between the lines' ends.
    default = group(img, pts, metric="anisotropic", **PARAMS).edge_set()
    assert true <= default and len(default - true) <= 1

    ge = group(img, pts, metric="euclidean", continuation=False)
    wrong = {e for e in ge.edge_set() if line[e[0]] != line[e[1]]}
    interior_wrong = {e for e in wrong if not (e[0] in ends and e[1] in ends)}
    assert len(interior_wrong) >= na // 2, "Euclidean links across the lines"
    assert any(len(set(line[c.indices])) == 2 for c in ge.curves)
    # Good continuation (the default) refuses the links across the lines,
    # even without the image: the points' own orientation runs along them.
    gc = group(img, pts, metric="euclidean")
    assert gc.edge_set() == true


def test_stop_rules_leave_far_ends_open():
    rng = np.random.default_rng(4)
    a, da = dashes_along((20, 10), (20, 100), 18.0, 10.0)
    b, db = dashes_along((70, 10), (70, 100), 18.0, 10.0)
    img = dashed_image((90, 112), da + db, noise=0.03, rng=rng)
    pts = np.vstack([a, b])
    g = group(img, pts, metric="anisotropic", stop_ratio=None, **PARAMS)
    assert len(g.curves) == 1 and g.curves[0].closed  # Table 1 links the free ends
    lines = [list(range(len(a))), list(range(len(a), len(pts)))]
    for kw in ({}, {"stop_rule": "median", "stop_ratio": 3.0}, {"stop_ratio": 3.0}):
        g2 = group(img, pts, metric="anisotropic", **kw, **PARAMS)
        assert [c.indices.tolist() for c in g2.curves] == lines, kw
        assert not any(c.closed for c in g2.curves)


@pytest.mark.parametrize("metric", ["anisotropic", "isotropic", "euclidean"])
def test_stop_ratio_none_is_table1_exactly(metric):
    # The kept edges are Table 1 run on the returned candidates, in its order.
    sc = make_scene("many", seed=3)
    g = group(sc.image, sc.points, metric=metric, stop_ratio=None, paths=False, **PARAMS)
    kept = greedy_selection(sc.n_points, g.candidate_edges, g.candidate_lengths)
    assert g.edges.tolist() == g.candidate_edges[kept].tolist()
    deg = g.degree()
    # Table 1 never stops: no two free ends (degree < 2) are left Delaunay neighbours.
    free = {(a, b) for a, b in g.candidate_edges.tolist() if deg[a] < 2 and deg[b] < 2}
    assert not (free - g.edge_set())
    # The default stops, and leaves more than one open curve.
    default = group(sc.image, sc.points, metric=metric, paths=False, **PARAMS)
    assert len(default.edges) < len(g.edges)
    assert sum(not c.closed for c in default.curves) >= 2


def test_local_stop_rule_refuses_long_links():
    # A chain 0-1-2, a chain 3-4, and a link 2-3 between their ends.
    edges = [(0, 1), (1, 2), (3, 4), (2, 3)]
    unit = [1.0, 1.0, 1.0, 1.9]
    assert greedy_selection(5, edges, unit).tolist() == [0, 1, 2, 3]
    assert greedy_selection(5, edges, unit, stop_ratio=1.75).tolist() == [0, 1, 2]
    assert greedy_selection(5, edges, unit, stop_ratio=2.0).tolist() == [0, 1, 2, 3]
    # An end's reference is its longest kept edge; the two ends' geometric mean counts.
    mixed = [2.0, 2.0, 1.0, 3.0]  # ends 2 and 3: sqrt(2 x 1) = 1.41
    assert greedy_selection(5, edges, mixed, stop_ratio=2.0).tolist() == [2, 0, 1]
    assert greedy_selection(5, edges, mixed, stop_ratio=2.2).tolist() == [2, 0, 1, 3]
    # However lenient the ratio, kept edges over LOCAL_CAP (2) x their median go.
    far = [1.0, 1.0, 1.0, 5.0]
    assert greedy_selection(5, edges, far, stop_ratio=6.0).tolist() == [0, 1, 2]
    # The median rule of earlier releases: a cut of the kept lengths.
    kept = greedy_selection(5, edges, far, stop_ratio=6, stop_rule="median")
    assert kept.tolist() == [0, 1, 2, 3]
    assert greedy_selection(5, edges, far, stop_ratio=3, stop_rule="median").tolist() == [0, 1, 2]
    # Fixed edges use up degree and are never compared.
    kept = greedy_selection(5, edges, [2.0, 2.0, 2.0, 5.0], stop_ratio=2.0, fixed=[(1, 2)])
    assert kept.tolist() == [0, 2]
    with pytest.raises(ValueError, match="stop_rule"):
        greedy_selection(5, edges, unit, stop_ratio=2.0, stop_rule="global")
    with pytest.raises(ValueError, match="point 1 is in 3 fixed edges"):
        greedy_selection(5, edges, unit, fixed=[(0, 1), (1, 2), (1, 3)])


def test_continuation_refuses_cross_links_and_sharp_turns():
    # Two rows 4 px apart, 10 px along: the cross links are shorter than the
    # links along the rows and cross both ends' orientation.
    pts = np.array([[i, j] for i in (0.0, 4.0) for j in range(0, 60, 10)])
    axis, coherence = point_orientations(pts)
    assert np.abs(axis[:, 1]).min() > 0.97 and coherence.min() > 0.5  # ends lean in a little
    cross = [(k, k + 6) for k in range(6)]
    along = [(k, k + 1) for k in range(5)] + [(k + 6, k + 7) for k in range(5)]
    edges = cross + along
    lengths = [4.0] * 6 + [10.0] * 10
    assert set(range(6)) <= set(greedy_selection(12, edges, lengths).tolist())
    kept = greedy_selection(12, edges, lengths, points=pts, stop_ratio=1.75)
    assert sorted(kept.tolist()) == list(range(6, 16))
    # A turn: from the kept edge 0 -> 1 (along j), on to 2 at 120 degrees
    # (refused), or to 3 at 60 degrees (kept). Point 4 gives 1 a neighbour
    # so that the orientation test alone would pass both.
    c, s = np.cos(np.radians(60)), np.sin(np.radians(60))
    p = np.array([[0, -10], [0, 0], [10 * s, -10 * c], [10 * s, 10 * c], [0, 10]])
    e = [(0, 1), (1, 2), (1, 3)]
    assert greedy_selection(5, e, [1.0, 2.0, 3.0], points=p).tolist() == [0, 2]
    assert greedy_selection(5, e, [1.0, 2.0, 3.0]).tolist() == [0, 1]
    with pytest.raises(ValueError, match="points has 4 rows for 5 points"):
        greedy_selection(5, e, [1.0, 2.0, 3.0], points=p[:4])


def test_cocircularity_refuses_staggered_cross_links_keeps_arcs():
    # Two rows 6 px apart, points 18 px along, the second row shifted by
    # 8 px: the cross link makes 37° with both rows' axes, within the 40°
    # test, but on opposite sides of the chord (co-circularity error 74°).
    pts = np.array([[i, j + 8.0 * i / 6.0] for i in (0.0, 6.0) for j in range(0, 90, 18)])
    axis, _ = point_orientations(pts, radius=25.0)
    u = pts[6] - pts[1]
    u /= np.linalg.norm(u)
    assert abs(u @ axis[1]) > np.cos(np.radians(40)) and abs(u @ axis[6]) > np.cos(np.radians(40))
    err = graph._cocircularity_error(axis, u[None], np.array([[1, 6]]))[0]
    assert np.degrees(err) > graph.COCIRCULARITY_ANGLE
    assert np.degrees(err) == pytest.approx(2 * np.degrees(np.arctan2(6, 8)), abs=3)
    # Along a circle (12 points, 30° apart) every chord is co-circular: error 0.
    t = np.radians(np.arange(0, 360, 30))
    ring = 30 * np.stack([np.cos(t), np.sin(t)], axis=1)
    axis, _ = point_orientations(ring)
    e = np.array([(k, (k + 1) % 12) for k in range(12)])
    v = ring[e[:, 1]] - ring[e[:, 0]]
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    np.testing.assert_allclose(graph._cocircularity_error(axis, v, e), 0.0, atol=1e-9)


def test_spacing_and_continuation_beside_parallel_rows():
    # Three rows 5 px apart, their points 18 px along and aligned across:
    # the second nearest point is across (10 px), the spacing the one along.
    rows = np.array([[i, j] for i in (0.0, 5.0, 10.0) for j in range(0, 126, 18)])
    assert graph.point_spacing(rows) == pytest.approx(18.0)
    axis, coherence = point_orientations(rows)
    assert np.abs(axis[:, 1]).min() > 0.93 and coherence.min() > 0.3  # the ends lean in
    # Euclidean Table 1 takes the 5 px links across first; with continuation
    # the rows come out, each exactly.
    img = np.zeros((40, 160))
    truth = {(k, k + 1) for r in range(3) for k in range(7 * r, 7 * r + 6)}
    g = group(img, rows + [10.0, 15.0], metric="euclidean")
    assert g.edge_set() == truth
    # Along one curve it is the distance between consecutive points.
    line = np.array([[0.0, j] for j in range(0, 200, 10)], float)
    assert graph.point_spacing(line) == 10.0


def test_spacing_beside_one_staggered_parallel_curve():
    # Two dotted curves 6.6 px apart, 24 px along, staggered: the nearest point
    # is across but the second nearest is often the nearer one along, so a
    # point is crowded by its nearest neighbour alone (0.81 x 24 px before).
    sc = make_scene("parallel", seed=100, spacing=24, render="dots")
    along = np.concatenate(
        [np.linalg.norm(np.diff(sc.points[c], axis=0), axis=1) for c in sc.curves]
    )
    assert len(sc.curves) == 2
    assert graph.point_spacing(sc.points) == pytest.approx(np.median(along), rel=0.03)


def test_continuation_helps_touching_curves():
    # Dots of two touching curves, no image information (Euclidean): good
    # continuation stops Table 1 from bouncing back at the contact.
    for seed in range(3):
        sc = make_scene("touching", seed=seed, render="dots")
        off = score(sc, group(sc.image, sc.points, metric="euclidean", continuation=False).edges)
        on = score(sc, group(sc.image, sc.points, metric="euclidean").edges)
        assert on["f1"] > off["f1"] + 0.02, seed
    with pytest.raises(ValueError, match="continuation must be"):
        group(sc.image, sc.points, metric="euclidean", continuation="yes")
    # Table 1 with continuation, on request, is no longer Table 1.
    t1 = group(sc.image, sc.points, metric="euclidean", stop_ratio=None)
    t1c = group(sc.image, sc.points, metric="euclidean", stop_ratio=None, continuation=True)
    assert t1c.edge_set() != t1.edge_set()


@pytest.mark.parametrize("category", ["tangent", "parallel"])
def test_degree_at_most_two_and_no_crossing(category):
    sc = make_scene(category, seed=1)
    for metric in ("anisotropic", "isotropic"):
        g = group(sc.image, sc.points, metric=metric, **PARAMS)
        assert g.degree().max() <= 2
        assert sum(c.n_points for c in g.curves) + g.isolated.size == sc.n_points
        for k, c in enumerate(g.curves):
            assert c.polyline.ndim == 2 and c.polyline.shape[1] == 2
            for c2 in g.curves[k + 1 :]:
                assert not segments_cross(c.polyline, c2.polyline), metric


def test_metric_instance_and_scores():
    sc = make_scene("separated", seed=2)
    H = Metric.constant(np.eye(2), sc.image.shape)
    g = group(sc.image, sc.points, metric=H)
    assert g.method == "metric" and g.propagation is not None
    s = score(sc, g.edges, [(c.indices, c.polyline) for c in g.curves])
    assert s["recall"] == 1.0  # well separated curves: even Euclidean geodesics link them
    assert np.isfinite(s["hausdorff"])


# --------------------------------------------------------------------------- inputs
@pytest.mark.parametrize(
    ("points", "match"),
    [
        ([[10.0, 10.0]], "at least two points"),
        ([[10.0, 10.0], [-1.0, 3.0]], r"points\[1\] .* outside the image"),
        ([[10.0, 10.0], [5.0, 64.0]], r"points\[1\] .* outside the image"),
        ([[10.0, 10.0], [np.nan, 3.0]], "not finite"),
        ([1.0, 2.0, 3.0], "shape"),
    ],
)
def test_bad_points(points, match):
    img = np.zeros((40, 64))
    with pytest.raises(ValueError, match=match):
        group(img, points, metric="euclidean")


@pytest.mark.parametrize(
    ("points", "match"),
    [
        ([[10.0, 10.0], [30.0, 20.0], [10.0, 10.0]], r"points\[0\] and points\[2\] are duplicates"),
        ([[10.0, 10.0], [10.2, 10.1]], "0.224 px apart"),
    ],
)
def test_close_points_raise_on_request(points, match):
    img = np.zeros((40, 64))
    with pytest.raises(ValueError, match=match):
        group(img, points, metric="euclidean", close_points="raise")
    g = group(img, points, metric="euclidean")  # the default merges them
    assert g.nodes.max() == len(points) - 2


def test_bad_metric_and_parameters():
    img = np.zeros((40, 64))
    pts = [[10.0, 10.0], [20.0, 30.0]]
    with pytest.raises(ValueError, match="metric must be one of"):
        group(img, pts, metric="riemann")
    with pytest.raises(ValueError, match="metric has shape"):
        group(img, pts, metric=Metric.constant(np.eye(2), (10, 10)))
    with pytest.raises(ValueError, match="eta"):
        group(img, pts, eta=0.0)
    with pytest.raises(ValueError, match="image must be a 2-D"):
        group(np.zeros((4, 4, 3)), pts)
    with pytest.raises(ValueError, match="sigma must be a positive number"):
        group(img, pts, sigma="wide")
    with pytest.raises(ValueError, match="stop_ratio"):
        group(img, pts, metric="euclidean", stop_ratio=-1)
    with pytest.raises(ValueError, match="stop_rule"):
        group(img, pts, metric="euclidean", stop_rule="global")
    with pytest.raises(ValueError, match="close_points"):
        group(img, pts, metric="euclidean", close_points="snap")
    with pytest.raises(ValueError, match="iso_kind"):
        group(img, pts, metric="isotropic", iso_kind="edges")


def test_fragment_endpoints_finds_dash_ends():
    _, d1 = dashes_along((20, 10), (20, 11), 18.0, 20.0)
    _, d2 = dashes_along((50, 40), (51, 41), 18.0, 16.0)
    img = dashed_image(80, d1 + d2, width=1.0)
    ends = fragment_endpoints(img)
    assert ends.shape == (4, 2)
    expected = np.array([[20.0, 0.5], [20.0, 20.5], [44.8, 34.8], [56.2, 46.2]])
    dist = np.linalg.norm(ends[:, None] - expected[None], axis=2).min(axis=0)
    assert dist.max() < 3.0
    assert fragment_endpoints(np.zeros((20, 20)) + 0.5, threshold=0.9).shape == (0, 2)
    # The polarity-free variant: end points of the confident, strong tensor region.
    conf = fragment_endpoints(img, source="confidence")
    near = np.concatenate(d1 + d2)
    assert conf.shape[0] >= 4
    assert np.linalg.norm(conf[:, None] - near[None], axis=2).min(axis=1).max() < 5.0
    with pytest.raises(ValueError, match="source"):
        fragment_endpoints(img, source="edges")


# --------------------------------------------------------------------------- CLI
def test_cli_group_writes_outputs(tmp_path, parallel_lines):
    import skimage.io

    from anigeo.cli import main

    img, a, b = parallel_lines
    im_path = tmp_path / "lines.png"
    skimage.io.imsave(im_path, (255 * img).astype(np.uint8), check_contrast=False)
    csv = tmp_path / "pts.csv"
    csv.write_text("i,j\n" + "\n".join(f"{p[0]},{p[1]}" for p in np.vstack([a, b])))
    out = tmp_path / "out"
    args = ["group", str(im_path), "--points", str(csv), "--out", str(out)]
    args += ["--sigma", "1.5", "--eta", "0.005"]
    assert main(args) == 0
    data = json.loads((out / "curves.json").read_text())
    assert data["method"] == "anisotropic" and len(data["points"]) == len(a) + len(b)
    assert all(len(c["polyline"]) >= 2 for c in data["curves"])
    assert (out / "curves.svg").read_text().startswith("<?xml")
    assert (out / "overlay.png").stat().st_size > 1000
    args = ["group", str(im_path), "--auto", "--metric", "euclidean", "--out", str(out)]
    assert main([*args, "--overwrite"]) == 0
    assert not list(out.glob(".*part*")), "no temporary file left behind"


def test_cli_group_errors(tmp_path, capsys):
    from anigeo.cli import main

    img = tmp_path / "x.npy"
    np.save(img, np.zeros((20, 20)))
    assert main(["group", str(img), "--out", str(tmp_path / "o")]) == 2
    assert "exactly one of --points" in capsys.readouterr().err
    csv = tmp_path / "p.csv"
    csv.write_text("1,1\n30,1\n")
    assert main(["group", str(img), "--points", str(csv), "--metric", "euclidean"]) == 2
    err = capsys.readouterr().err
    assert "outside the image" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert main(["group", str(img), "--points", str(csv), "--metric", "bogus"]) == 2
    capsys.readouterr()
    csv.write_text("1,1\n3,1\n")
    for bad in (["--stop-ratio", "often"], ["--dpi", "5"]):
        assert main(["group", str(img), "--points", str(csv), *bad]) == 2
        err = capsys.readouterr().err
        assert bad[0] in err and len(err.strip().splitlines()) == 1


def test_demo_fig6_quick(tmp_path):
    from anigeo.demos.fig_06_grouping import FIGURES

    ((name, fn),) = FIGURES
    paths = fn(tmp_path, True)
    assert paths and all(p.exists() and p.stat().st_size > 1000 for p in paths)
