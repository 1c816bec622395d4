"""anigeo.tasks: the first-run notice, `anigeo warmup`, progress bars and the words of results."""

from __future__ import annotations

import functools

import numba
import numpy as np
import pytest

import anigeo
import anigeo.cli.core as cli_core
import anigeo.tasks.common as common
from anigeo.cli import main
from anigeo.tasks import TASKS, Task, run_distance, run_group, run_mesh, run_voronoi
from anigeo.tasks.compiling import COMPILING, on_first_compile


@pytest.fixture
def image(tmp_path):
    img = np.zeros((24, 30))
    img[6, 3:27] = img[17, 3:27] = 1.0  # two lines
    np.save(tmp_path / "lines.npy", img)
    return tmp_path / "lines.npy"


def _compiling_distance(monkeypatch):
    """`anigeo distance` that compiles two fresh kernels first, as on a cold cache."""
    real = cli_core.run_distance

    @functools.wraps(real)
    def run(*args, **kw):
        numba.njit(lambda x: x + 1)(1)
        numba.njit(lambda x: x * 2)(1.5)
        return real(*args, **kw)

    monkeypatch.setattr(cli_core, "run_distance", run)


@pytest.mark.parametrize("terminal", [True, False])
def test_cli_says_once_that_it_compiles_on_a_terminal(
    tmp_path, image, monkeypatch, capsys, terminal
):
    monkeypatch.setattr(cli_core, "show_progress", lambda: terminal)
    _compiling_distance(monkeypatch)
    args = ["distance", str(image), "--seed", "2,2", "--out", str(tmp_path / "o")]
    assert main(args) == 0
    err = capsys.readouterr().err
    # off a terminal nothing is said, so that an error stays the only line on stderr
    assert err.count(COMPILING) == (1 if terminal else 0)
    assert "first run only" in COMPILING and "anigeo warmup" in COMPILING


def test_cli_says_nothing_when_nothing_compiles(tmp_path, image, monkeypatch, capsys):
    monkeypatch.setattr(cli_core, "show_progress", lambda: True)
    args = ["distance", str(image), "--seed", "2,2", "--out", str(tmp_path / "o")]
    assert main(args) == 0  # the kernels are compiled (or cached) by now
    assert main([*args, "--overwrite"]) == 0
    assert COMPILING not in capsys.readouterr().err


def test_first_compile_listener_is_removed_after_the_block():
    said = []
    with on_first_compile(lambda: said.append(1)):
        pass
    numba.njit(lambda x: x - 1)(3)
    assert said == []


def test_batch_without_dask_calls_on_compile_once(tmp_path, image, monkeypatch):
    real = TASKS["distance"]

    @functools.wraps(real.run)
    def run(*args, **kw):
        numba.njit(lambda x: x + 3)(1)
        return real.run(*args, **kw)

    monkeypatch.setitem(TASKS, "distance", Task("distance", run, real.check, real.roles))
    other = tmp_path / "other.npy"
    other.write_bytes(image.read_bytes())
    calls = []
    report = anigeo.batch(
        "distance",
        [image, other],
        tmp_path / "o",
        workers=0,
        seed=["2,2"],
        on_compile=lambda: calls.append(1),
    )
    assert report.counts()["ok"] == 2 and calls == [1]


def test_warmup_runs_every_command(capsys):
    assert main(["warmup", "--jobs", "1"]) == 0
    line = capsys.readouterr().out
    assert line.startswith("kernels ready in the numba cache (distance ")
    for name in ("voronoi", "group", "mesh"):
        assert f"{name} " in line


def test_step_bars_name_their_steps(tmp_path, image, monkeypatch, capsys):
    monkeypatch.setattr(common, "BAR_DELAY", 0)
    pts = tmp_path / "p.csv"
    pts.write_text("6,4\n6,14\n6,24\n17,8\n17,18\n17,26\n")
    run_group(image, {"curves": tmp_path / "c.json"}, points_file=pts, progress=True)
    err = capsys.readouterr().err
    for step in ("reading", "metric", "marching", "paths", "drawing", "done"):
        assert f"anigeo group: {step}" in err
    assert "5/5 steps" in err
    run_distance(image, {"arrays": tmp_path / "d.npz"}, seed=["2,2"], progress=True)
    err = capsys.readouterr().err
    assert "anigeo distance: marching" in err and "3/3 steps" in err
    with common.Steps("x", ["a"], progress=False) as step, pytest.raises(KeyError, match="'b'"):
        step("b")


def test_mesh_bar_counts_points_out_of_max_points(tmp_path, capsys):
    np.save(tmp_path / "sq.npy", np.ones((30, 30)))
    r = run_mesh(tmp_path / "sq.npy", {"mesh": tmp_path / "sq.vtk"}, size=4, progress=True)
    err = capsys.readouterr().err
    assert "points, at most 100000" in err
    # a run that converged closes the bar at the points it kept
    assert f"anigeo mesh: {r.figures['points']} points |██████████|" in err


def test_results_count_in_words(tmp_path, image):
    r = run_distance(image, {"arrays": tmp_path / "d.npz"}, seed=["2,2"])
    assert ": 1 seed, largest distance" in r.message and "every pixel reached" in r.message
    r = run_voronoi(image, {"graph": tmp_path / "v.json"}, sample=2)
    assert "2 seeds" in r.message
    assert "not a planar triangulation (there is no triangle; 2 seeds with at most one edge)" in (
        r.message
    )
    assert r.figures["planar"] is False and r.figures["isolated_seeds"] == 2
    np.save(tmp_path / "sq.npy", np.ones((30, 30)))
    r = run_mesh(tmp_path / "sq.npy", {"mesh": tmp_path / "sq.vtk"}, size=5)
    assert "mean quality" in r.message and "(1 is equilateral)" in r.message
    assert "repaired" not in r.message
