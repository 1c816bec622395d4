"""Pictures of groupings that read (issue 13): sizes follow the image, colours differ."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from skimage.color import rgb2lab

from anigeo.grouping.grouping import group
from anigeo.grouping.scenes import make_scene
from anigeo.plot import grouping_figure, grouping_overlay, save_figure, subplots
from anigeo.plot.grouping import _neighbours, assign_colors, curve_colors, grouping_svg


def quiet_group(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return group(*args, **kwargs)


@pytest.mark.parametrize(
    ("shape", "dpi", "size"),
    [((90, 162), 200, (324, 180)), ((50, 40), 100, (40, 50)), ((192, 192), None, (960, 960))],
)
def test_png_has_the_image_shape_times_dpi(tmp_path, shape, dpi, size):
    import skimage.io

    img = np.zeros(shape)
    img[shape[0] // 2, 3 : shape[1] - 3] = 1.0
    pts = [[shape[0] // 2, j] for j in range(4, shape[1] - 4, 9)]
    g = group(img, pts, metric="isotropic")
    fig, used = grouping_figure(g, img, dpi=dpi, title="a title")
    path = save_figure(fig, tmp_path / "o.png", dpi=used, tight=False)
    png = skimage.io.imread(path)
    assert (png.shape[1], png.shape[0]) == size


def test_markers_and_lines_scale_with_the_image():
    sizes = {}
    for n in (60, 600):
        img = np.zeros((n, n))
        img[n // 2, 2 : n - 2] = 1.0
        pts = [[n // 2, j] for j in np.linspace(3, n - 3, 6)]
        g = group(img, pts, metric="isotropic")
        fig, ax = subplots(figsize=(6, 6))
        grouping_overlay(g, ax, image=img)
        curve, points = ax.lines[0], ax.lines[-1]
        sizes[n] = (curve.get_linewidth(), points.get_markersize())
    # Ten times the pixels in the same axes: a tenth of the size, down to the floors.
    assert sizes[60][1] == pytest.approx(10 * sizes[600][1]) or sizes[600][1] == 3.0
    assert sizes[60][0] > sizes[600][0] and sizes[60][1] > sizes[600][1]
    assert sizes[600][1] == pytest.approx(3.0)  # 3 image px is below the 3 pt floor here


def test_neighbouring_curves_get_distant_colours():
    sc = make_scene("many", seed=4)
    g = quiet_group(sc.image, sc.points)
    colors = assign_colors(g)
    assert len(set(colors)) == len(g.curves), "one distinct colour per curve"
    lab = rgb2lab(np.asarray(colors)[None])[0]
    pairs = _neighbours(g)
    assert pairs
    near = min(np.linalg.norm(lab[a] - lab[b]) for a, b in pairs)
    # The palette's closest two colours are 28 apart in CIELAB, its median pair 84:
    # neighbours never get the closest ones.
    all_pairs = [np.linalg.norm(lab[a] - lab[b]) for a in range(len(lab)) for b in range(a)]
    assert near > 1.2 * min(all_pairs), (near, min(all_pairs))
    assert len(set(curve_colors(100))) == 100


def test_gap_fills_are_dashed(tmp_path):
    img = np.zeros((40, 120))
    img[20, 5:115] = 1.0
    img[20, 40:47] = 0.0
    pts = [[20, 5], [20, 39], [20, 47], [20, 114]]
    g = group(img, pts, metric="isotropic", fragments=[(0, 1), (2, 3)])
    fig, ax = subplots()
    grouping_overlay(g, ax, image=img)
    styles = [line.get_linestyle() for line in ax.lines[:-1]]
    assert styles.count("-") == 2 and styles.count("--") == 1
    svg = grouping_svg(g, img.shape)
    assert svg.count('class="gap-fill"') == 1


def test_cli_group_auto_declares_fragments_and_dpi(tmp_path, capsys):
    import skimage.io

    from anigeo.cli import main

    img = np.zeros((60, 140))
    img[30, 5:135] = 1.0
    for a, b in [(35, 41), (70, 77), (100, 108)]:
        img[30, a:b] = 0.0
    path = tmp_path / "broken.png"
    skimage.io.imsave(path, (255 * img).astype(np.uint8), check_contrast=False)
    out = tmp_path / "o"
    assert main(["group", str(path), "--auto", "--out", str(out), "--dpi", "300"]) == 0
    data = json.loads((out / "curves.json").read_text())
    assert len(data["fragments"]) == 4 and len(data["curves"]) == 1
    png = skimage.io.imread(out / "overlay.png")
    assert png.shape[:2] == (180, 420)
    std = capsys.readouterr()
    assert "3 gap-fills" in std.out and std.err == ""
    # A colour photo-like image: two one-line warnings, still a result.
    ii, jj = np.mgrid[0:80, 0:80]
    photo = np.stack([0.5 + 0.4 * np.sin(ii / 7.0), 0.5 + 0.4 * np.cos(jj / 9.0), 0.3 + 0 * ii], -1)
    skimage.io.imsave(tmp_path / "photo.png", (255 * photo).astype(np.uint8), check_contrast=False)
    args = ["group", str(tmp_path / "photo.png"), "--auto", "--out", str(tmp_path / "p")]
    assert main(args) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert any("colour image" in e for e in err)
    assert any("does not look like sparse curves" in e for e in err)
    assert all(e.startswith("warning: ") for e in err)
