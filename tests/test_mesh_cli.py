"""`anigeo mesh` (mesh file + PNG, one-line errors, nothing half-written) and the quick
meshing demo figures (Figs. 7-9)."""

import json

import meshio
import numpy as np
import pytest
import skimage.io

from anigeo.cli import main


@pytest.fixture
def ring_png(tmp_path):
    ii, jj = np.mgrid[0:40, 0:50]
    r2 = (ii - 20) ** 2 + (jj - 25) ** 2
    img = ((r2 < 17**2) & (r2 > 6**2)).astype(np.uint8) * 255
    path = tmp_path / "ring.png"
    skimage.io.imsave(path, img, check_contrast=False)
    return path


def test_mesh_cli_mask_writes_mesh_and_png(tmp_path, ring_png, capsys):
    out = tmp_path / "ring.vtk"
    args = ["mesh", str(ring_png), "--size", "unit", "--spacing", "0.25", "--out", str(out)]
    assert main(args) == 0
    m = meshio.read(out)
    tri = m.cells_dict["triangle"]
    assert len(tri) > 20 and m.points.shape[1] == 3
    # the image's way up: x = j h, y = (n0 - 1 - i) h, triangles counter-clockwise
    p = m.points[:, :2]
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    assert (cross > 0).all()
    png = out.with_name(out.name + ".png")
    assert png.stat().st_size > 1000
    assert "wrote" in capsys.readouterr().out


def test_mesh_cli_polygon_json(tmp_path, capsys):
    dom = {"shape": [41, 41], "spacing": 0.025, "rings": [[[0, 0], [0, 1], [1, 1], [1, 0]]]}
    path = tmp_path / "square.json"
    path.write_text(json.dumps(dom))
    out = tmp_path / "square.msh"
    assert main(["mesh", str(path), "--rho", "1.5", "--out", str(out)]) == 0
    m = meshio.read(out)
    assert len(m.cells_dict["triangle"]) >= 2
    # boundary lines and triangles tagged, with names (tests/test_mesh_io.py has the rest)
    assert len(m.cells_dict["line"]) >= 4
    assert {k: v.tolist() for k, v in m.field_data.items()} == {
        "boundary_0": [1, 1],
        "domain_0": [1, 2],
    }
    assert out.with_name(out.name + ".png").exists()


@pytest.mark.parametrize(
    "args, needle",
    [
        (["mesh", "missing.png"], "does not exist"),
        (["mesh", "{img}", "--metric", "bogus"], "--metric must be"),
        (["mesh", "{img}", "--size", "big"], "--size must be"),
        (["mesh", "{img}", "--size", "-1"], "--size must be"),
        (["mesh", "{img}", "--rho", "0.2"], "rho must be"),
        (["mesh", "{img}", "--time-limit", "0"], "--time-limit must be"),
        (["mesh", "{img}", "--smooth", "-2"], "--smooth must be"),
        (["mesh", "{img}", "--boundary-tol", "-1"], "--boundary-tol must be"),
        (["mesh", "{img}", "--min-across", "-1"], "--min-across must be"),
        (["mesh", "{json}"], "'shape' and 'rings'"),
        (["mesh", "{img}", "--metric", "medial", "--scale-axis", "0.5"], "--scale-axis must be"),
        (["mesh", "{img}", "--metric", "medial", "--aspect", "0.5"], "--aspect must be"),
        (["mesh", "{img}", "--metric", "medial", "--min-size", "0"], "--min-size must be"),
        (["mesh", "{img}", "--metric", "medial", "--gradation", "0.9"], "--gradation must be"),
        (["mesh", "{img}", "--metric", "medial", "--sagitta", "-1"], "--sagitta must be"),
        (["mesh", "{img}", "--gradation", "1.3"], "--gradation only apply to --metric medial"),
        (["mesh", "{img}", "--boundary-tol", "fine"], "--boundary-tol must be"),
        (["mesh", "{img}", "--across", "3"], "--across only apply to --metric medial"),
        (["mesh", "{img}", "--out-ext", ".xyz"], "unknown mesh file extension"),
    ],
)
def test_mesh_cli_errors_one_line_exit_2(tmp_path, ring_png, capsys, args, needle):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"rings": []}))
    ext = ".vtk"
    if "--out-ext" in args:
        ext = args[args.index("--out-ext") + 1]
        args = args[: args.index("--out-ext")]
    out = tmp_path / "o" / f"mesh{ext}"
    out.parent.mkdir()
    args = [a.replace("{img}", str(ring_png)).replace("{json}", str(bad)) for a in args]
    assert main(args + ["--spacing", "0.25", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("anigeo: error:"), err
    assert needle in err
    assert not any(out.parent.iterdir())  # no partial mesh or picture


@pytest.mark.parametrize("fig", ["fig07", "fig08", "fig09"])
def test_demo_quick_meshing_figures(tmp_path, fig):
    assert main(["demo", "--quick", "--only", fig, "--out", str(tmp_path)]) == 0
    pngs = list(tmp_path.glob(f"{fig}*.png"))
    assert len(pngs) == 1 and pngs[0].stat().st_size > 5000


def test_mesh_cli_never_overwrites_its_input(tmp_path, ring_png, capsys):
    """`--out ring.vtk` once wrote its picture onto the input mask ring.png."""
    before = ring_png.read_bytes()
    out = ring_png.with_suffix(".vtk")
    args = ["mesh", str(ring_png), "--size", "unit", "--spacing", "0.25", "--out", str(out)]
    assert main(args) == 0
    assert ring_png.read_bytes() == before
    # an input whose name is the picture's name of --out is refused before any work
    clash = tmp_path / "m.vtk.png"
    clash.write_bytes(before)
    assert main(["mesh", str(clash), "--out", str(tmp_path / "m.vtk")]) == 2
    assert "would overwrite the input" in capsys.readouterr().err
    assert clash.read_bytes() == before and not (tmp_path / "m.vtk").exists()


def test_mesh_cli_medial_options_reach_the_metric(tmp_path, ring_png, capsys):
    """--across and --scale-axis are medial_axis_metric's arguments: more across, more triangles."""
    counts = []
    for across in ("2", "6"):
        out = tmp_path / f"ring{across}.vtk"
        args = ["mesh", str(ring_png), "--metric", "medial", "--across", across]
        args += ["--scale-axis", "1.2", "--min-size", "0.25", "--spacing", "0.25"]
        assert main(args + ["--out", str(out)]) == 0
        counts.append(len(meshio.read(out).cells_dict["triangle"]))
    assert counts[1] > 1.5 * counts[0]


def test_mesh_cli_gradation_and_sagitta_reach_the_metric(tmp_path, ring_png, capsys):
    """--gradation and --sagitta are medial_axis_metric's (0: off); --boundary-tol takes px."""
    counts = {}
    runs = {
        "default": [],
        "off": ["--gradation", "0", "--sagitta", "0"],
        "px": ["--boundary-tol", "1"],
    }
    for name, extra in runs.items():
        out = tmp_path / f"ring_{name}.vtk"
        args = ["mesh", str(ring_png), "--metric", "medial", "--min-size", "0.25"]
        assert main(args + ["--spacing", "0.25", *extra, "--out", str(out)]) == 0
        counts[name] = len(meshio.read(out).cells_dict["triangle"])
    # graded sizes and a curvature cap: more, smaller triangles than without
    assert counts["default"] > counts["off"], counts


def test_mesh_cli_fit_pixels_flag(tmp_path, ring_png, capsys):
    """--no-fit-pixels keeps the boundary nodes on the traced contour; the default moves them."""
    from mesh_validity import point_polyline_distance

    import anigeo
    from anigeo.meshing.pixelfit import FIT_BAND

    mask = skimage.io.imread(ring_png) > 0
    curves = anigeo.Domain.from_mask(mask).curves
    far = {}
    for flag in ("--fit-pixels", "--no-fit-pixels"):
        out = tmp_path / f"ring{flag}.vtk"
        assert main(["mesh", str(ring_png), "--size", "4", flag, "--out", str(out)]) == 0
        m = meshio.read(out)
        xy = m.points[np.unique(m.cells_dict["line"]), :2]
        p = np.stack([mask.shape[0] - 1 - xy[:, 1], xy[:, 0]], axis=1)  # back to (i, j)
        far[flag] = np.min([point_polyline_distance(p, c.points) for c in curves], axis=0).max()
    assert far["--no-fit-pixels"] < 1e-6
    assert 0.01 < far["--fit-pixels"] <= FIT_BAND + 1e-6


def test_mesh_cli_min_across_flag(tmp_path, ring_png, capsys):
    """The ring is 11 px wide: at --size 8 the default bound (4 edges across) refines it."""
    counts = {}
    for flag in ("4", "0"):
        out = tmp_path / f"ring{flag}.vtk"
        args = ["mesh", str(ring_png), "--size", "8", "--min-across", flag, "--out", str(out)]
        assert main(args) == 0
        counts[flag] = len(meshio.read(out).cells_dict["triangle"])
    assert counts["4"] > 2 * counts["0"]
