"""A written mesh carries what a solver needs (issue 11): boundary lines tagged per
curve, triangles tagged per component, physical names, in .msh 2.2 / 4.1 and VTK."""

import json
import warnings

import meshio
import numpy as np
import pytest
from mesh_validity import point_polyline_distance
from scipy.spatial import cKDTree

import anigeo
from anigeo.cli import main
from anigeo.io import meshio_format, write_mesh
from anigeo.meshing.result import _square

FORMATS = [("mesh.msh", "2.2"), ("mesh.msh", "4.1"), ("mesh.vtk", "2.2"), ("mesh.vtu", "2.2")]


@pytest.fixture(scope="module")
def holed():
    """A 15 x 15 square with a 5 x 5 hole (two rings, physical units, 0.5 px), ~100 triangles."""
    rings = [[(0, 0), (0, 15), (15, 15), (15, 0)], [(5, 5), (5, 10), (10, 10), (10, 5)]]
    d = anigeo.Domain.from_polygons(rings, (31, 31), spacing=0.5)
    m = anigeo.mesh(anigeo.Metric.constant(np.eye(2) / 4, d.shape), d, size="unit")
    return d, m


@pytest.fixture(scope="module")
def two_parts():
    """Two disjoint rectangles of a mask, the right one with a hole: two components."""
    mask = np.zeros((30, 60), bool)
    mask[5:25, 4:22] = True
    mask[4:26, 30:56] = True
    mask[12:18, 40:46] = False
    d = anigeo.Domain.from_mask(mask)
    m = anigeo.mesh(anigeo.Metric.constant(np.eye(2) / 16, d.shape), d, size="unit")
    return d, m


@pytest.fixture(params=["holed", "two_parts"])
def case(request):
    return request.getfixturevalue(request.param)


def test_tags_follow_the_domain(case):
    d, m = case
    edges, curves = m.boundary_edges, m.boundary_edge_curves
    assert curves.shape == (len(edges),) and curves.dtype == np.int64
    assert np.unique(curves).tolist() == list(range(len(d.curves)))
    # Both ends of each edge on its curve: on a mask's contour, within the
    # half-pixel band the boundary fit may move them in (pixelfit.FIT_BAND).
    from anigeo.meshing.pixelfit import FIT_BAND

    tol = FIT_BAND + 1e-9 if d.kind == "mask" else 1e-6
    for k, c in enumerate(d.curves):
        ends = m.points[edges[curves == k].ravel()] / d.spacing
        assert point_polyline_distance(ends, c.points).max() < tol
    comp = m.triangle_components
    assert comp.shape == (m.n_triangles,) and comp.dtype == np.int64
    assert np.unique(comp).tolist() == list(range(d.n_components))
    centroids = m.points[m.triangles].mean(axis=1) / d.spacing
    for c in d.curves:  # a component's triangles lie inside its outer curve, no other
        if c.is_hole:
            continue
        from matplotlib.path import Path as MplPath

        inside = MplPath(c.points).contains_points(centroids)
        assert np.array_equal(inside, comp == c.component)


def test_hand_built_mesh_tags():
    sq = _square()
    assert sq.boundary_edge_curves.tolist() == [0, 0, 0, 0]
    assert sq.triangle_components.tolist() == [0, 0]
    empty = anigeo.Mesh(np.zeros((0, 2)), np.zeros((0, 3), np.int64))
    assert empty.boundary_edge_curves.shape == (0,) and empty.triangle_components.shape == (0,)


def _read_back(m, path):
    """The file read with meshio, and the index in ``m.points`` of each point read."""
    back = meshio.read(path)
    xy = m.image_xy()
    dist, idx = cKDTree(xy).query(back.points[:, :2])
    assert dist.max() < 1e-9 * max(1.0, np.abs(xy).max())
    assert len(np.unique(idx)) == len(idx) == m.n_points
    return back, idx


def _cells(back, idx, cell_type, key):
    """Cells of one type (original point indices) and their ``key`` cell data, in file order."""
    cells, data = [], []
    for block, values in zip(back.cells, back.cell_data[key], strict=True):
        if block.type == cell_type:
            cells.append(idx[block.data])
            data.append(values)
    return np.concatenate(cells), np.concatenate(data)


def _rows(cells, tags):
    """Cells as a sorted list of (cyclically normalised cell, tag) rows."""
    start = np.argmin(cells, axis=1)
    k = cells.shape[1]
    rolled = (
        np.array([np.roll(c, -s) for c, s in zip(cells, start, strict=True)]) if k > 2 else cells
    )
    return sorted(map(tuple, np.column_stack([rolled, tags]).tolist()))


@pytest.mark.parametrize("name, version", FORMATS)
def test_written_tags_read_back(case, tmp_path, capfd, name, version):
    d, m = case
    path = tmp_path / name
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m.write(path, msh_version=version)
    err = capfd.readouterr().err
    assert "Warning" not in err and "missing" not in err, err  # meshio prints, not warns
    back, idx = _read_back(m, path)
    gmsh = path.suffix == ".msh"
    line_key, tri_key = ("gmsh:physical",) * 2 if gmsh else ("curve", "component")
    lines, line_tags = _cells(back, idx, "line", line_key)
    tris, tri_tags = _cells(back, idx, "triangle", tri_key)
    offset = 1 if gmsh else 0  # gmsh tags start at 1
    assert _rows(lines, line_tags - offset) == _rows(m.boundary_edges, m.boundary_edge_curves)
    assert _rows(tris, tri_tags - offset) == _rows(m.triangles, m.triangle_components)
    if version == "2.2" or not gmsh:  # one block per type: the mesh's own order
        assert np.array_equal(lines, m.boundary_edges)
        assert np.array_equal(tris, m.triangles)
    if gmsh:
        _, geo = _cells(back, idx, "line", "gmsh:geometrical")
        assert np.array_equal(geo, line_tags)
        names = {k: v.tolist() for k, v in back.field_data.items()}
        expect = {f"boundary_{k}": [k + 1, 1] for k in range(len(d.curves))}
        expect |= {f"domain_{c}": [c + 1, 2] for c in range(d.n_components)}
        assert names == expect
    else:
        _, comp_of_lines = _cells(back, idx, "line", "component")
        _, curve_of_tris = _cells(back, idx, "triangle", "curve")
        assert (curve_of_tris == -1).all()
        of_curve = np.array([c.component for c in d.curves])
        assert np.array_equal(comp_of_lines, of_curve[line_tags])


@pytest.mark.parametrize("version", ["2.2", "4.1"])
def test_gmsh_reads_the_physical_groups(case, tmp_path, version):
    gmsh = pytest.importorskip("gmsh")
    d, m = case
    path = m.write(tmp_path / "mesh.msh", msh_version=version)
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        groups = {}
        for dim, tag in gmsh.model.getPhysicalGroups():
            count = 0
            for ent in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                _, tags, _ = gmsh.model.mesh.getElements(dim, int(ent))
                count += sum(len(t) for t in tags)
            groups[gmsh.model.getPhysicalName(dim, tag)] = (dim, tag, count)
        node_tags, _, _ = gmsh.model.mesh.getNodes()
    finally:
        gmsh.finalize()
    expect = {
        f"boundary_{k}": (1, k + 1, int(np.sum(m.boundary_edge_curves == k)))
        for k in range(len(d.curves))
    }
    expect |= {
        f"domain_{c}": (2, c + 1, int(np.sum(m.triangle_components == c)))
        for c in range(d.n_components)
    }
    assert groups == expect
    assert len(node_tags) == m.n_points


def test_obj_gets_triangles_only(holed, tmp_path, capfd):
    _, m = holed
    back = meshio.read(m.write(tmp_path / "mesh.obj"))
    assert [c.type for c in back.cells] == ["triangle"]
    assert len(back.cells[0]) == m.n_triangles
    assert "Warning" not in capfd.readouterr().err


def test_curved_edges_are_their_own_group(tmp_path, capfd):
    d = anigeo.Domain.from_polygons([[(0, 0), (0, 12), (12, 12), (12, 0)]], (13, 13))
    m = anigeo.mesh(anigeo.Metric.constant(np.eye(2), d.shape), d, rho=2, curved_edges=True)
    n_lines = sum(len(p) - 1 for p in m.curved_edges.values() if len(p) > 1)
    for version in ("2.2", "4.1"):
        back = meshio.read(m.write(tmp_path / f"c{version}.msh", curved=True, msh_version=version))
        assert back.field_data["curved_edges"].tolist() == [2, 1]
        tags = np.concatenate(
            [
                t
                for b, t in zip(back.cells, back.cell_data["gmsh:physical"], strict=True)
                if b.type == "line"
            ]
        )
        assert np.sum(tags == 2) == n_lines and np.sum(tags == 1) == len(m.boundary_edges)
    back = meshio.read(m.write(tmp_path / "c.vtk", curved=True))
    curve = np.concatenate(
        [t for b, t in zip(back.cells, back.cell_data["curve"], strict=True) if b.type == "line"]
    )
    assert np.sum(curve == -1) == n_lines and np.sum(curve == 0) == len(m.boundary_edges)
    assert "Warning" not in capfd.readouterr().err


def test_mesh_alike_without_boundary(tmp_path, capfd):
    class Tri:
        points = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
        triangles = np.array([[0, 2, 1]])

    for version in ("2.2", "4.1"):
        back = meshio.read(write_mesh(Tri(), tmp_path / f"t{version}.msh", msh_version=version))
        assert [c.type for c in back.cells] == ["triangle"]
        assert {k: v.tolist() for k, v in back.field_data.items()} == {"domain_0": [1, 2]}
    assert "Warning" not in capfd.readouterr().err


def test_msh_version_is_checked(tmp_path):
    assert meshio_format("a.msh", msh_version="4.1") == "gmsh"
    assert meshio_format("a.vtk", msh_version="4.1") == "vtk"
    with pytest.raises(ValueError, match="msh_version"):
        meshio_format("a.msh", msh_version="3")
    with pytest.raises(ValueError, match="msh_version"):
        _square().write(tmp_path / "a.msh", msh_version="4")
    assert not (tmp_path / "a.msh").exists()


def test_cli_msh_version(tmp_path, capfd):
    dom = {"shape": [31, 31], "spacing": 0.1, "rings": [[[0, 0], [0, 3], [3, 3], [3, 0]]]}
    src = tmp_path / "square.json"
    src.write_text(json.dumps(dom))
    out = tmp_path / "square.msh"
    assert main(["mesh", str(src), "--rho", "1.5", "--msh-version", "4.1", "--out", str(out)]) == 0
    assert out.read_bytes().startswith(b"$MeshFormat\n4.1")
    back = meshio.read(out)
    assert sorted(back.field_data) == ["boundary_0", "domain_0"]
    assert "Warning" not in capfd.readouterr().err


def test_gmsh_reads_a_surface_without_interior_nodes(tmp_path):
    # every node of the square is on its boundary: the surface entity still exists
    gmsh = pytest.importorskip("gmsh")
    path = _square().write(tmp_path / "square.msh", msh_version="4.1")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        assert gmsh.model.getPhysicalGroups() == [(1, 1), (2, 1)]
        _, tags, _ = gmsh.model.mesh.getElements(2, 1)
        assert sum(len(t) for t in tags) == 2
    finally:
        gmsh.finalize()
