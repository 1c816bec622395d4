"""Geodesic Voronoi diagram and Delaunay complex (issue 3, DESIGN §4)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.linalg import sqrtm
from scipy.spatial import Delaunay

from anigeo import Metric, fast_marching, voronoi_diagram
from anigeo.marching.propagation import SEED_RADIUS
from anigeo.voronoi.diagram import VoronoiDiagram

N = 513
METRICS = {
    "euclidean": np.eye(2),
    "oblique": np.array([[4.0, 1.2], [1.2, 1.0]]),
    "stretched": np.diag([1.0, 9.0]),
}


def seeds_apart(rng, k, n, dmin):
    pts: list[np.ndarray] = []
    while len(pts) < k:
        p = rng.uniform(2, n - 3, 2)
        if all(np.hypot(*(p - q)) >= dmin for q in pts):
            pts.append(p)
    return np.array(pts)


class ExactMaps:
    """Exact distance and label maps of a constant metric, with the Propagation read API.

    Lets the extraction be checked on its own, apart from fast-marching errors.
    """

    def __init__(self, H, seeds, n):
        self.metric = Metric.constant(H, (n, n))
        self.seeds = np.asarray(seeds, float)
        self.n_seeds = len(seeds)
        self.shape = (n, n)
        self.domain = None
        self.spacing = 1.0
        ii, jj = np.mgrid[0:n, 0:n]
        x = np.stack([ii[..., None] - self.seeds[:, 0], jj[..., None] - self.seeds[:, 1]], -1)
        d = np.sqrt(np.einsum("...k,kl,...l->...", x, H, x))
        self.distance = d.min(-1)
        self.labels = np.argmin(d, -1).astype(np.int32)
        # The whole map is exact, so a geodesic may go straight from any ball.
        self.seed_balls = np.full(self.n_seeds, SEED_RADIUS)
        self.stencil = SimpleNamespace(reach=1.0)


def circumcentre(a, b, c):
    A = np.array([b - a, c - a])
    return np.linalg.solve(A, 0.5 * np.array([(b - a) @ (b + a), (c - a) @ (c + a)]))


def delaunay_agreement(diagram, seeds, H, n, margin=10):
    """(eligible reference triangles, missing, extra) against scipy after the map H^1/2."""
    R = np.real(sqrtm(H))
    Y = seeds @ R.T

    def eligible(t):
        cc = circumcentre(*Y[list(t)])
        r = np.linalg.norm(Y[t[0]] - cc)
        cx = np.linalg.solve(R, cc)
        if not (margin <= cx[0] <= n - 1 - margin and margin <= cx[1] <= n - 1 - margin):
            return False
        others = np.delete(Y, list(t), 0)
        return np.min(np.abs(np.linalg.norm(others - cc, axis=1) - r) / r) > 0.01

    ours = {tuple(t) for t in np.sort(diagram.triangles, 1).tolist()}
    ref = {tuple(t) for t in np.sort(Delaunay(Y).simplices, 1).tolist()}
    ref_e = [t for t in ref if eligible(t)]
    ours_e = [t for t in ours if eligible(t)]
    missing = [t for t in ref_e if t not in ours]
    extra = [t for t in ours_e if t not in ref]
    return len(ref_e), missing, extra


def gabriel_errors(diagram, seeds, H, margin=0.01):
    """Relative errors of 2 U(w_ij) on edges whose mapped midpoint is nearest to i, j."""
    Y = seeds @ np.real(sqrtm(H)).T
    errs = []
    for (a, b), length in zip(diagram.edges, diagram.edge_lengths, strict=True):
        mid = 0.5 * (Y[a] + Y[b])
        r = 0.5 * np.linalg.norm(Y[a] - Y[b])
        d = np.linalg.norm(Y - mid, axis=1)
        d[[a, b]] = np.inf
        if d.min() > r * (1 + margin):
            errs.append((length - 2 * r) / (2 * r))
    return np.array(errs)


# --------------------------------------------------------------------------- extraction alone
@pytest.mark.parametrize("name", list(METRICS))
def test_exact_maps_delaunay_and_lengths(name):
    """On exact maps the extraction recovers the Delaunay triangulation and the lengths."""
    H = METRICS[name]
    seeds = seeds_apart(np.random.default_rng(0), 30, N, 8)
    d = voronoi_diagram(ExactMaps(H, seeds, N))
    n_ref, missing, extra = delaunay_agreement(d, seeds, H, N)
    assert n_ref >= 25
    assert missing == [] and extra == []
    errs = gabriel_errors(d, seeds, H)
    assert errs.size >= 30
    assert np.abs(errs).max() < 0.02


def test_exact_maps_triangles_ccw_and_planar():
    H = METRICS["oblique"]
    seeds = seeds_apart(np.random.default_rng(3), 30, 257, 8)
    d = voronoi_diagram(ExactMaps(H, seeds, 257))
    s = d.seeds
    a, b, c = (s[d.triangles[:, k]] for k in range(3))
    cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    assert (cross > 0).all()
    assert d.is_planar_triangulation()
    assert d.isolated_seeds().size == 0
    assert d.overlapping_triangles().shape == (0, 2)
    # the edges are sorted, unique, i < j, and edge_index finds every one
    e = d.edges
    assert (e[:, 0] < e[:, 1]).all()
    assert (np.lexsort((e[:, 1], e[:, 0])) == np.arange(len(e))).all()
    assert all(d.edge_index(i, j) == r for r, (i, j) in enumerate(e))
    assert all(d.edge_index(j, i) == r for r, (i, j) in enumerate(e))
    assert d.edge_index(0, 0) == -1
    # every triangle side is an edge, degrees match
    for t in d.triangles:
        for k in range(3):
            assert d.edge_index(t[k], t[(k + 1) % 3]) >= 0
    assert d.degree().sum() == 2 * len(e)
    # double points lie on the interface: the distance there is 1/2 the length
    assert np.all(np.isfinite(d.double_points))
    assert d.vertices.shape == (len(d.triangles), 2)
    assert d.vertex_distances.shape == (len(d.triangles),)


# --------------------------------------------------------------------------- with fast marching
@pytest.mark.parametrize("name", list(METRICS))
def test_fast_marching_delaunay_matches_scipy(name):
    """Issue 3: constant metric, 30 seeds >= 8 px apart on 513², vs scipy after H^1/2."""
    H = METRICS[name]
    seeds = seeds_apart(np.random.default_rng(0), 30, N, 8)
    d = voronoi_diagram(fast_marching(Metric.constant(H, (N, N)), seeds))
    # Voronoi vertices within ~50 px of the grid's edge feel its one-sided
    # stencils (diag(1, 9) flips one quad 3% from cocircular at 39 px).
    n_ref, missing, extra = delaunay_agreement(d, seeds, H, N, margin=48)
    assert n_ref >= 25
    assert not missing and not extra, (
        f"{len(missing)} of {n_ref} eligible triangles missing, {len(extra)} extra"
    )


@pytest.mark.parametrize("name", list(METRICS))
def test_fast_marching_edge_lengths(name):
    """Issue 3: edge lengths within 2 % of the exact metric distance (Gabriel edges)."""
    H = METRICS[name]
    seeds = seeds_apart(np.random.default_rng(0), 30, N, 8)
    d = voronoi_diagram(fast_marching(Metric.constant(H, (N, N)), seeds))
    errs = gabriel_errors(d, seeds, H)
    assert errs.size >= 30
    assert np.abs(errs).max() < 0.02, f"max |error| {np.abs(errs).max():.3f}"


def test_domain_boundary_cells_and_double_points():
    n = 129
    ii, jj = np.mgrid[0:n, 0:n]
    dom = (ii - 64) ** 2 + (jj - 64) ** 2 < 60**2
    dom &= ~((ii - 64) ** 2 + (jj - 64) ** 2 < 12**2)  # a hole
    seeds = np.array([[64, 20], [64, 108], [20, 64], [108, 64], [64, 40], [30, 30]], float)
    prop = fast_marching(Metric.isotropic(np.ones((n, n))), seeds, domain=dom)
    d = voronoi_diagram(prop)
    # the outer four cells and the one next to the hole touch the boundary...
    assert d.boundary_cells.shape == (6,)
    assert d.boundary_cells[:5].all()
    # ...and a reference count from the label map agrees
    from scipy import ndimage

    border = dom & ~ndimage.binary_erosion(dom, border_value=0)
    ref = np.zeros(6, bool)
    ref[np.unique(prop.labels[border])] = True
    assert np.array_equal(d.boundary_cells, ref)
    # boundary double points: on the boundary, one per pair, pairs are edges
    assert len(d.boundary_edges) >= 6
    assert d.boundary_double_points.shape == (len(d.boundary_edges), 2)
    for (a, b), w, u in zip(
        d.boundary_edges, d.boundary_double_points, d.boundary_distances, strict=True
    ):
        assert d.edge_index(a, b) >= 0
        p = np.floor(w).astype(int)
        near = border[p[0] : p[0] + 2, p[1] : p[1] + 2]
        assert near.any()
        assert u >= d.edge_lengths[d.edge_index(a, b)] / 2 - 1e-9


def test_bad_input():
    with pytest.raises(TypeError, match="prop"):
        voronoi_diagram(np.zeros((4, 4)))
    prop = fast_marching(Metric.isotropic(np.ones((40, 40))), [[5, 5], [30, 30], [5, 30]])
    d = voronoi_diagram(prop)
    assert isinstance(d, VoronoiDiagram)
    with pytest.raises(ValueError, match="not a Delaunay edge"):
        d.edge_path(0, 0)
    prop.add_seed((30, 5))
    with pytest.raises(RuntimeError, match="changed"):
        d.edge_path(0, 1)


def test_overlap_detection():
    seeds = np.array([[0.0, 0.0], [0.0, 10.0], [10.0, 10.0], [10.0, 0.0]])
    d = voronoi_diagram(ExactMaps(np.eye(2), seeds + 5, 40))
    assert d.is_planar_triangulation()
    # fold one triangle over its neighbour: same side of the shared edge
    t = d.triangles.copy()
    shared = set(t[0]) & set(t[1])
    a, b = sorted(shared)
    c0 = (set(t[0]) - shared).pop()
    c1 = (set(t[1]) - shared).pop()
    d.triangles = np.array([t[0], [a, b, c0]])
    assert c1 != c0
    assert d.overlapping_triangles().tolist() == [[0, 1]]
    assert not d.is_planar_triangulation()


def test_sparse_seeds_report_isolated():
    n = 101
    prop = fast_marching(Metric.isotropic(np.ones((n, n))), [[50, 10], [50, 90]])
    d = voronoi_diagram(prop)
    assert d.edges.tolist() == [[0, 1]]
    assert d.triangles.shape == (0, 3)
    assert d.isolated_seeds().tolist() == [0, 1]
    assert not d.is_planar_triangulation()
    assert abs(d.edge_lengths[0] - 80) < 0.5


# --------------------------------------------------------------------------- incremental
ARRAYS = (
    "edges",
    "double_points",
    "edge_lengths",
    "vertices",
    "vertex_distances",
    "triangles",
    "boundary_cells",
    "boundary_edges",
    "boundary_double_points",
    "boundary_distances",
)


def _metric(n, kind):
    ii, jj = np.mgrid[0:n, 0:n]
    if kind == 0:
        return Metric.isotropic(1.0 + 0.5 * np.sin(ii / 7.0) * np.cos(jj / 5.0))
    return Metric.from_eigen(np.pi * jj / (n - 1), 9.0, 1.0)


def _assert_same(a, b):
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        assert np.array_equal(x, y), name


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    kind=st.integers(0, 1),
    use_domain=st.booleans(),
    ops=st.lists(
        st.tuples(
            st.sampled_from(["add", "add", "add", "undo", "sync"]),
            st.floats(0, 1),
            st.floats(0, 1),
        ),
        min_size=1,
        max_size=10,
    ),
)
def test_incremental_equals_scratch(kind, use_domain, ops):
    n = 48
    metric = _metric(n, kind)
    ii, jj = np.mgrid[0:n, 0:n]
    dom = ((ii - 24) ** 2 + (jj - 24) ** 2 < 23**2) if use_domain else None
    prop = fast_marching(metric, [[24.0, 24.0], [10.3, 30.2]], domain=dom)
    voronoi_diagram(prop)
    for op, u, v in ops:
        if op == "add":
            p = (u * (n - 1), v * (n - 1))
            if dom is not None and not dom[int(round(p[0])), int(round(p[1]))]:
                continue
            prop.add_seed(p, keep_undo=u > 0.3)
        elif op == "undo" and prop.can_undo:
            prop.undo()
        elif op == "sync":
            voronoi_diagram(prop)
    inc = voronoi_diagram(prop)
    scratch = voronoi_diagram(prop.copy())
    _assert_same(inc, scratch)


def test_incremental_many_insertions():
    """A long run of local insertions, the diagram synced after each one."""
    n = 96
    metric = _metric(n, 1)
    prop = fast_marching(metric, [[48.0, 48.0]])
    rng = np.random.default_rng(7)
    for _ in range(40):
        prop.add_seed(rng.uniform(0, n - 1, 2), keep_undo=False)
        inc = voronoi_diagram(prop)
    _assert_same(inc, voronoi_diagram(prop.copy()))
    assert inc.n_seeds == 41


@pytest.mark.parametrize("share", [0.0, np.inf])
def test_incremental_paths_equal_scratch(monkeypatch, share):
    """Random add_seed/undo runs, the diagram always updated incrementally (or always
    rebuilt), equal an extraction from scratch after every call, bit for bit."""
    import anigeo.voronoi.diagram as V

    monkeypatch.setattr(V, "_REBUILD_SHARE", share)
    n = 80
    ii, jj = np.mgrid[0:n, 0:n]
    dom = (ii - 40) ** 2 + (jj - 40) ** 2 < 38**2
    rng = np.random.default_rng(11)
    for metric, domain in ((_metric(n, 1), None), (_metric(n, 0), dom)):
        prop = fast_marching(metric, [[40.0, 40.0], [20.5, 50.2]], domain=domain)
        for _ in range(30):
            for _ in range(rng.integers(0, 4)):
                p = rng.uniform(0, n - 1, 2)
                if domain is None or domain[int(round(p[0])), int(round(p[1]))]:
                    prop.add_seed(p, keep_undo=rng.uniform() < 0.8)
            for _ in range(rng.integers(0, 3)):
                if prop.can_undo and rng.uniform() < 0.4:
                    prop.undo()
            _assert_same(voronoi_diagram(prop), voronoi_diagram(prop.copy()))


def _reference_best(cands):
    """Best candidate per code as the aggregation rule says: smallest value (NaN
    last), ties to the smallest key; codes ascending."""
    if not cands:
        e = np.empty(0)
        return np.empty(0, np.int64), e, np.empty((0, 2))
    key = np.array(list(cands), np.int64)
    code = np.array([cands[k][0] for k in key.tolist()], np.int64)
    val = np.array([cands[k][1] for k in key.tolist()])
    pos = np.array([cands[k][2:] for k in key.tolist()])
    order = np.lexsort((key, val, code))
    first = np.ones(order.size, bool)
    first[1:] = code[order][1:] != code[order][:-1]
    best = order[first]
    return code[best], val[best], pos[best]


def test_store_matches_reference():
    """The candidate store under random replacements, resets and masks (hash table
    growth and deletions, free-list reuse, ties and NaN values)."""
    from anigeo.voronoi.diagram import _Store

    rng = np.random.default_rng(5)
    n_anchors, per = 400, 3
    st = _Store(per * n_anchors)
    ref: dict[int, tuple] = {}
    n_codes = 600
    codes_pool = (rng.integers(0, 5000, n_codes) << 32) | rng.integers(0, 5000, n_codes)
    for step in range(400):
        if step % 97 == 0:
            st.reset()
            ref.clear()
            anchors = np.arange(n_anchors, dtype=np.int64)
            removal = np.empty(0, np.int64)
        else:
            anchors = rng.choice(n_anchors, rng.integers(1, 60), replace=False).astype(np.int64)
            removal = anchors
        slots = (per * anchors[:, None] + np.arange(per)).ravel()
        key = rng.permutation(slots[rng.uniform(size=slots.size) < 0.6])
        m = key.size
        # few distinct codes per step so that groups share candidates; values with ties
        code = codes_pool[rng.integers(0, rng.integers(1, n_codes), m)]
        val = rng.choice([0.5, 1.0, 1.0, 2.0, np.nan], m) + rng.integers(0, 2, m)
        pi, pj = rng.uniform(0, 9, m), rng.uniform(0, 9, m)
        mask = None if rng.uniform() < 0.5 else rng.uniform(size=m) < 0.7
        # pad the inputs: only the first m are read
        pad = lambda a: np.concatenate([a, a[:3]])  # noqa: E731
        st.update(
            removal, per, pad(key), pad(code), pad(val), pad(pi), pad(pj), m,
            None if mask is None else pad(mask),
        )  # fmt: skip
        for s in slots.tolist():
            ref.pop(s, None)
        for t in range(m):
            if mask is None or mask[t]:
                ref[int(key[t])] = (int(code[t]), val[t], pi[t], pj[t])
        rc, rv, rp = _reference_best(ref)
        sc, sv, sp = st.best()
        assert np.array_equal(sc, rc)
        assert np.array_equal(sv, rv, equal_nan=True)
        assert np.array_equal(sp, rp)
        assert st.n_alive == len(ref)
        assert np.array_equal(st.best_code, rc)


# --------------------------------------------------------------------------- CLI and demo
def test_cli_voronoi(tmp_path, capsys):
    import json

    from anigeo.cli import main
    from anigeo.io import save_metric

    n = 64
    save_metric(tmp_path / "m.npz", _metric(n, 1))
    out = tmp_path / "out"
    assert main(["voronoi", str(tmp_path / "m.npz"), "--sample", "12", "--out", str(out)]) == 0
    doc = json.loads((out / "voronoi.json").read_text())
    assert len(doc["seeds"]) == 12 and len(doc["edges"]) == len(doc["edge_lengths"]) > 0
    assert (out / "voronoi.png").stat().st_size > 0
    (tmp_path / "s.csv").write_text("10,10\n50,20\n30,55\n")
    assert (
        main(
            [
                "voronoi",
                str(tmp_path / "m.npz"),
                "--seeds",
                str(tmp_path / "s.csv"),
                "--out",
                str(out),
                "--overwrite",
            ]
        )
        == 0
    )
    assert json.loads((out / "voronoi.json").read_text())["triangles"] != []
    (tmp_path / "bad.csv").write_text("100,10\n")
    capsys.readouterr()
    assert main(["voronoi", str(tmp_path / "m.npz"), "--seeds", str(tmp_path / "bad.csv")]) == 2
    assert "outside the grid" in capsys.readouterr().err
    assert main(["voronoi", str(tmp_path / "m.npz")]) == 2


def test_demo_quick(tmp_path):
    from anigeo.demos.fig_03_voronoi import FIGURES

    for _name, fn in FIGURES:
        for p in fn(tmp_path, True):
            assert p.stat().st_size > 0


@settings(deadline=None)
@given(st.integers(3, 25), st.integers(0, 60), st.integers(0, 2**31 - 1))
def test_overlapping_triangles_equals_naive(n, m, seed):
    # random triangles on a small integer lattice: shared edges, groups of two
    # and more, collinear thirds (side 0), exact signs
    import naive

    from anigeo.voronoi.diagram import VoronoiDiagram

    rng = np.random.default_rng(seed)
    seeds = rng.integers(0, 6, (n, 2)).astype(float)
    T = np.array([rng.choice(n, 3, replace=False) for _ in range(m)], np.int64).reshape(-1, 3)
    vd = object.__new__(VoronoiDiagram)
    vd.triangles, vd.seeds = T, seeds
    got = vd.overlapping_triangles()
    assert got.dtype == np.int64 and got.shape[1] == 2
    assert got.tolist() == [list(p) for p in naive.overlapping_pairs(T, seeds)]
