"""`anigeo distance`, `anigeo demo`, and the CLI's error contract (one line, exit 2)."""

import subprocess
import sys

import numpy as np
import pytest
import skimage.io

from anigeo import Metric
from anigeo.cli import main
from anigeo.io import save_metric


@pytest.fixture
def gray_png(tmp_path):
    img = np.zeros((40, 50), np.uint8)
    img[:, 20:24] = 255  # an expensive band
    path = tmp_path / "img.png"
    skimage.io.imsave(path, img, check_contrast=False)
    return path


def test_distance_from_image(tmp_path, gray_png, capsys):
    out = tmp_path / "out"
    assert (
        main(["distance", str(gray_png), "--seed", "10,5", "--seed", "30,45", "--out", str(out)])
        == 0
    )
    d = np.load(out / "distance.npy")
    lab = np.load(out / "labels.npy")
    assert d.shape == (40, 50) and lab.shape == (40, 50)
    assert d[10, 5] == 0 and lab[10, 5] == 0 and lab[30, 45] == 1
    # W = 0.01 + gray: dark pixels cost 0.01 per pixel, the bright band ~1
    np.testing.assert_allclose(d[30, 35], 0.1, rtol=0.05)
    assert d[10, 19] < 0.2 and d[10, 22] > 0.5
    assert (out / "distance.png").stat().st_size > 1000
    assert "wrote" in capsys.readouterr().out


def test_distance_from_npz_and_csv(tmp_path):
    m = Metric.from_eigen(0.5, 9.0, 1.0, shape=(30, 30))
    save_metric(tmp_path / "m.npz", m)
    csv = tmp_path / "seeds.csv"
    csv.write_text("i,j\n3,4\n20.5,22.25\n")
    out = tmp_path / "o"
    assert main(["distance", str(tmp_path / "m.npz"), "--seeds", str(csv), "--out", str(out)]) == 0
    lab = np.load(out / "labels.npy")
    assert set(np.unique(lab)) == {0, 1}


def test_distance_order_option(tmp_path):
    """--order picks the scheme: the files equal the API's distance of that order."""
    from anigeo import fast_marching

    m = Metric.from_eigen(0.5, 9.0, 1.0, shape=(30, 30))
    save_metric(tmp_path / "m.npz", m)
    maps = {}
    for order in (1, 2):
        out = tmp_path / f"o{order}"
        args = ["distance", str(tmp_path / "m.npz"), "--seed", "15.5,14", "--out", str(out)]
        assert main([*args, "--order", str(order)]) == 0
        maps[order] = np.load(out / "distance.npy")
        api = fast_marching(m, [15.5, 14], order=order).distance
        assert np.array_equal(maps[order], api)
    assert not np.array_equal(maps[1], maps[2])


@pytest.mark.parametrize(
    "args, needle",
    [
        (["distance", "{img}", "--seed", "1,1", "--order", "3"], "--order"),
        (["distance", "missing.png", "--seed", "1,1"], "does not exist"),
        (["distance", "{img}", "--seed", "1"], "--seed must be 'i,j'"),
        (["distance", "{img}", "--seed", "100,1"], "outside the grid"),
        (["distance", "{img}"], "at least one seed"),
        (["distance", "{img}", "--seed", "1,1", "--spacing", "-1"], "spacing"),
        (["distance", "{img}", "--seed", "1,1", "--bogus"], "No such option"),
        (["demo", "--only", "nothing-matches"], "matches no figure"),
    ],
)
def test_errors_are_one_line_exit_2(tmp_path, gray_png, capsys, args, needle):
    out = tmp_path / "o"
    args = [a.replace("{img}", str(gray_png)) for a in args] + (
        ["--out", str(out)] if args[0] == "distance" else []
    )
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("anigeo: error:")
    assert needle in err
    assert not out.exists()  # nothing half-written, not even the folder


def test_script_entry_point_has_no_traceback(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "anigeo.cli",
            "distance",
            str(tmp_path / "nope.png"),
            "--seed",
            "1,1",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_demo_quick_fast_marching_figures(tmp_path):
    assert main(["demo", "--quick", "--only", "fig1_metrics", "--out", str(tmp_path)]) == 0
    assert main(["demo", "--quick", "--only", "fig4_anisotropy", "--out", str(tmp_path)]) == 0
    for name in ("fig1_metrics.png", "fig4_anisotropy.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def test_distance_never_overwrites_its_input(tmp_path, gray_png, capsys):
    img = tmp_path / "distance.png"
    img.write_bytes(gray_png.read_bytes())
    assert main(["distance", str(img), "--seed", "1,1", "--out", str(tmp_path)]) == 2
    assert "would overwrite the input" in capsys.readouterr().err
    assert img.read_bytes() == gray_png.read_bytes()
