"""mesh()'s API of this release: new forms, the old forms still accepted (with a warning)."""

import json
import warnings

import numpy as np
import pytest

import anigeo
from anigeo import Domain, Metric
from anigeo.io import meshio_format, write_mesh
from anigeo.meshing import MeshOptions, MeshQuality, MeshStats, mesh, mesh_quality

N = 31


def square():
    return Domain.from_polygons([[(0, 0), (0, 1), (1, 1), (1, 0)]], (N, N), spacing=1 / (N - 1))


def metric():
    return Metric.constant(np.eye(2) * 36, (N, N))


def disk():
    i, j = np.mgrid[:N, :N]
    return (i - 15) ** 2 + (j - 15) ** 2 < 13**2


def same(a, b):
    return np.array_equal(a.points, b.points) and np.array_equal(a.triangles, b.triangles)


def test_new_forms_raise_no_deprecation():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        m = mesh(metric(), square(), size="unit")
        m.stats.to_dict()
        mesh_quality(m, metric()).to_dict()
        Domain.from_mask(disk(), spacing=0.5)
        mesh(metric(), square(), max_distance=0.3)


def test_old_argument_order_warns_and_gives_the_same_mesh():
    new = mesh(metric(), square(), size="unit")
    with pytest.warns(DeprecationWarning, match=r"mesh\(metric, domain\)"):
        old = mesh(square(), metric(), size="unit")
    assert same(new, old)
    with pytest.warns(DeprecationWarning, match=r"mesh\(metric, domain\)"):
        old_mask = mesh(disk(), Metric.constant(np.eye(2) / 16, (N, N)), rho=1.5)
    assert same(old_mask, mesh(Metric.constant(np.eye(2) / 16, (N, N)), disk(), rho=1.5))


def test_mask_domain_is_from_mask_with_spacing():
    m1 = mesh(metric(), disk(), spacing=0.5, rho=1.5)
    m2 = mesh(metric(), Domain.from_mask(disk(), spacing=0.5), rho=1.5)
    assert same(m1, m2) and m1.spacing == 0.5
    with pytest.raises(ValueError, match="spacing"):
        mesh(metric(), square(), spacing=0.5)
    with pytest.raises(TypeError, match="domain"):
        mesh(metric(), np.full((N, N), 0.5))


def test_max_radius_is_renamed_max_distance():
    new = mesh(metric(), square(), max_distance=0.3)
    with pytest.warns(DeprecationWarning, match="max_distance"):
        old = mesh(metric(), square(), max_radius=0.3)
    assert same(new, old)
    with pytest.raises(TypeError, match="max_radius"):
        mesh(metric(), square(), max_radius=0.3, max_distance=0.3)


def test_positional_spacing_warns():
    with pytest.warns(DeprecationWarning, match="spacing"):
        a = Domain.from_mask(disk(), 0.5)
    assert a.spacing == 0.5 and a.area == Domain.from_mask(disk(), spacing=0.5).area
    with pytest.warns(DeprecationWarning, match="spacing"):
        b = Domain.from_polygons([[(0, 0), (0, 1), (1, 1), (1, 0)]], (N, N), 1 / (N - 1))
    assert b.spacing == square().spacing


def test_stats_attributes_and_old_dict_access():
    m = mesh(metric(), square(), size="unit")
    st = m.stats
    assert isinstance(st, MeshStats) and st.stop == "converged"
    assert st.n_triangles == m.n_triangles and st.smooth_moves > 0
    d = st.to_dict()
    json.dumps(d)
    assert d["stop"] == "converged" and set(d) >= {"raw_valid", "seconds", "inserted_vertices"}
    with pytest.warns(DeprecationWarning, match=r"MeshStats\[key\]"):
        assert st["n_points"] == m.n_points
    with pytest.warns(DeprecationWarning):
        assert "smooth_moves" in st and "no_such_key" not in st
    with pytest.warns(DeprecationWarning):
        assert st.get("stop") == "converged" and st.get("slivers", 7) == 7
    with pytest.warns(DeprecationWarning), pytest.raises(KeyError):
        st["no_such_key"]
    raw = mesh(metric(), square(), size="unit", smooth=0).stats
    with pytest.warns(DeprecationWarning):
        assert "smooth_moves" not in raw  # not applicable: None, as the old dict had no key


def test_quality_attributes_and_old_dict_access():
    m = mesh(metric(), square(), size="unit")
    q = mesh_quality(m, metric())
    assert isinstance(q, MeshQuality) and 0 < q.q_min <= q.q_mean <= 1
    assert json.loads(json.dumps(q.to_dict()))["n_triangles"] == m.n_triangles
    with pytest.warns(DeprecationWarning, match=r"MeshQuality\[key\]"):
        assert q["q_mean"] == q.q_mean


def test_options_checked_once():
    o = MeshOptions(size=2.0, rho=1.2)
    assert (o.target, o.radius, o.smooth, o.rho) == (2.0, 2.0 * 0.78, 8, 1.2)
    assert MeshOptions(max_distance=3, size="unit").target is None
    assert MeshOptions(size="unit", curved_edges=True).smooth == 0
    for bad, word in [
        (dict(rho=0.3), "rho"),
        (dict(max_distance=-1), "max_distance"),
        (dict(size="big"), "size"),
        (dict(max_points=2), "max_points"),
        (dict(time_limit=0), "time_limit"),
        (dict(boundary_tol=0), "boundary_tol"),
        (dict(smooth=-1), "smooth"),
        (dict(smooth=2, curved_edges=True), "curved_edges"),
    ]:
        with pytest.raises(ValueError, match=word):
            MeshOptions(**bad)


def test_write_mesh_in_io(tmp_path):
    import meshio

    m = mesh(metric(), square(), size="unit")
    a = write_mesh(m, tmp_path / "a.vtu")
    b = m.write(tmp_path / "b.vtu")
    assert a.read_bytes() == b.read_bytes()
    back = meshio.read(a)
    assert len(back.points) == m.n_points
    assert meshio_format("x.msh") == "gmsh22" and meshio_format("x.obj") == "obj"
    with pytest.raises(ValueError, match="extension"):
        meshio_format("x.nope")
    with pytest.raises(ValueError, match="curved"):
        write_mesh(m, tmp_path / "c.vtk", curved=True)


def test_top_level_exports():
    for name in ("MeshOptions", "MeshStats", "MeshQuality"):
        assert name in anigeo.__all__ and hasattr(anigeo, name)


def test_check_mesh_size_matches_the_numpy_formulation():
    """The one-pass kernel gives the share (and the error's bounds) of the NumPy formula."""
    from anigeo.meshing.options import check_mesh_size

    rng = np.random.default_rng(3)
    for _ in range(20):
        n0, n1 = rng.integers(1, 40, size=2)
        A = rng.normal(size=(n0, n1, 2, 2)) * rng.uniform(0.1, 3.0)
        H = A @ np.swapaxes(A, -1, -2) + 1e-3 * np.eye(2)
        metric = Metric(np.stack([H[..., 0, 0], H[..., 0, 1], H[..., 1, 1]], axis=-1))
        mask = rng.random((n0, n1)) < rng.uniform(0.2, 1.0)
        mask.flat[0] = True
        h = rng.uniform(0.1, 2.0)
        a, b, c = metric.h00[mask], metric.h01[mask], metric.h11[mask]
        one_px = h * np.sqrt(0.5 * (a + c) + np.sqrt(0.25 * (a - c) ** 2 + b * b))
        for size in np.quantile(one_px, [0.0, 0.3, 0.7]).tolist() + [one_px.max() * 1.01]:
            assert check_mesh_size(size, metric, mask, h) == float((size < one_px).mean())
        with pytest.raises(ValueError, match=f"give size >= {one_px.min():.3g}"):
            check_mesh_size(one_px.min() * 0.99, metric, mask, h)
