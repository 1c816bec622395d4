"""`anigeo batch` and `anigeo.batch`: one command over many inputs, on a real LocalCluster.

The cluster tests start worker processes (2 workers, a handful of tiny
inputs) and compare their files byte for byte with runs in this process and
with the single commands; the others run without Dask (``workers=0``).
"""

from __future__ import annotations

import functools
import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest
import skimage.io

import anigeo
from anigeo.batches import REPORT_NAME
from anigeo.cli import main

SRC = str(Path(anigeo.__file__).resolve().parents[1])


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Three small masks (a rectangle, a ring, an L) and a file that is no image."""
    d = tmp_path_factory.mktemp("batch-inputs")
    ii, jj = np.mgrid[0:30, 0:36]
    r2 = (ii - 15) ** 2 + (jj - 18) ** 2
    masks = {
        "rect": (ii > 3) & (ii < 26) & (jj > 4) & (jj < 31),
        "ring": (r2 < 13**2) & (r2 > 5**2),
        "ell": ((ii > 3) & (ii < 26) & (jj > 4) & (jj < 12)) | ((ii > 18) & (ii < 26) & (jj > 4)),
    }
    for name, m in masks.items():
        skimage.io.imsave(d / f"{name}.png", (255 * m).astype(np.uint8), check_contrast=False)
    (d / "broken.png").write_bytes(b"not a picture")
    return d


def _workers_see_this_anigeo(monkeypatch):
    # spawned workers import anigeo from PYTHONPATH: the same sources as this process
    old = os.environ.get("PYTHONPATH", "")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([SRC, old]) if old else SRC)


def _files(entry) -> dict[str, bytes]:
    return {Path(p).name: Path(p).read_bytes() for p in entry.outputs}


# -- on a real cluster ----------------------------------------------------------------------


def test_local_cluster_results_equal_sequential_runs(tmp_path, inputs, monkeypatch):
    _workers_see_this_anigeo(monkeypatch)
    args = ([str(inputs / "*.png")], tmp_path)
    par = anigeo.batch("mesh", args[0], args[1] / "par", workers=2, rho=2.0, format="msh")
    seq = anigeo.batch("mesh", args[0], args[1] / "seq", workers=0, rho=2.0, format="msh")
    assert par.workers == 2 and seq.workers == 0
    assert [e.input for e in par.entries] == [
        str(inputs / f"{n}.png") for n in ("broken", "ell")
    ] + [str(inputs / f"{n}.png") for n in ("rect", "ring")]
    assert par.counts() == seq.counts() == {"ok": 3, "failed": 1, "skipped": 0}
    for a, b in zip(par.entries, seq.entries, strict=True):
        assert (a.status, a.error, a.figures, a.warnings) == (
            b.status,
            b.error,
            b.figures,
            b.warnings,
        )
        if a.status == "ok":
            assert _files(a) == _files(b)  # the mesh and its picture, byte for byte
            assert a.figures["triangles"] >= 4 and a.seconds > 0
    assert "cannot read image" in par.entries[0].error
    # the same files as the single command
    single = tmp_path / "single" / "ring.msh"
    assert main(["mesh", str(inputs / "ring.png"), "--rho", "2", "--out", str(single)]) == 0
    assert single.read_bytes() == (tmp_path / "par" / "ring.msh").read_bytes()
    report = json.loads((tmp_path / "par" / REPORT_NAME).read_text())
    assert report["counts"] == {"ok": 3, "failed": 1, "skipped": 0}
    assert report["options"]["rho"] == 2.0 and report["options"]["format"] == "msh"


def _compile_something():
    """Runs on a worker: compile a fresh kernel under the batch's listener."""
    import numba

    from anigeo.batches.runner import _tell_client_compiling
    from anigeo.tasks.compiling import on_first_compile

    with on_first_compile(_tell_client_compiling):
        return numba.njit(lambda x: 2 * x)(21) + numba.njit(lambda x: x)(0.0)


def test_cli_batch_on_a_scheduler_equals_the_single_command(tmp_path, inputs, monkeypatch, capsys):
    import time

    from distributed import Client, LocalCluster

    from anigeo.batches.runner import COMPILING_TOPIC

    _workers_see_this_anigeo(monkeypatch)
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster:
        out = tmp_path / "maps"
        args = ["batch", "distance", str(inputs / "r*.png"), str(inputs / "ell.png")]
        args += ["--out", str(out), "--seed", "15,20", "--scheduler", cluster.scheduler_address]
        assert main(args) == 0
        line = capsys.readouterr().out
        assert "3 of 3 inputs done, 0 failed" in line and cluster.scheduler_address in line
        # a worker that compiles says so once, through a Dask event (the notice's path)
        heard = []
        with Client(cluster) as client:
            client.subscribe_topic(COMPILING_TOPIC, heard.append)
            # cloudpickle sends the function by value: workers cannot import this module
            fn = _compile_something
            fn.__module__ = "__main__"
            assert client.submit(fn, pure=False).result() == 42
            end = time.monotonic() + 10
            while not heard and time.monotonic() < end:
                time.sleep(0.05)
        assert len(heard) == 1
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [REPORT_NAME] + [f"{n}.npz{s}" for n in ("ell", "rect", "ring") for s in ("", ".png")]
    )
    for name in ("rect", "ring", "ell"):
        single = tmp_path / name
        args = ["distance", str(inputs / f"{name}.png"), "--seed", "15,20", "--out", str(single)]
        assert main(args) == 0
        with np.load(out / f"{name}.npz") as z:
            assert np.array_equal(z["distance"], np.load(single / "distance.npy"))
            assert np.array_equal(z["labels"], np.load(single / "labels.npy"))
    report = json.loads((out / REPORT_NAME).read_text())
    assert report["scheduler"] == cluster.scheduler_address and report["workers"] == 2
    assert [e["figures"]["seeds"] for e in report["entries"]] == [1, 1, 1]


# -- without Dask: the same batch in this process ------------------------------------------


def _run(capsys, *args) -> tuple[int, str, str]:
    rc = main(["batch", *args, "--workers", "0"])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_failing_input_does_not_stop_the_batch(tmp_path, inputs, capsys):
    out = tmp_path / "o"
    rc, stdout, err = _run(
        capsys, "distance", str(inputs / "*.png"), "--out", str(out), "--seed", "15,20"
    )
    assert rc == 1
    assert "3 of 4 inputs done, 1 failed" in stdout
    assert len(err.strip().splitlines()) == 1
    assert err.startswith("anigeo: 1 of 4 inputs failed (first: ") and "broken.png" in err
    report = json.loads((out / REPORT_NAME).read_text())
    by_name = {Path(e["input"]).name: e for e in report["entries"]}
    assert by_name["broken.png"]["status"] == "failed"
    assert "cannot read image" in by_name["broken.png"]["error"]
    assert not (out / "broken.npz").exists() and not (out / "broken.npz.png").exists()
    for name in ("ell.png", "rect.png", "ring.png"):
        e = by_name[name]
        assert e["status"] == "ok" and e["error"] is None and e["seconds"] > 0
        assert e["figures"]["seeds"] == 1 and e["figures"]["max_distance"] > 0
        assert all(Path(p).is_file() for p in e["outputs"])


def test_rerun_skips_complete_inputs(tmp_path, inputs, capsys):
    out = tmp_path / "o"
    args = ("voronoi", str(inputs / "r*.png"), "--out", str(out), "--sample", "4")
    assert _run(capsys, *args)[0] == 0
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in out.glob("r*")}
    first = json.loads((out / REPORT_NAME).read_text())
    rc, stdout, _ = _run(capsys, *args)
    assert rc == 0 and "(2 skipped: complete from an earlier run)" in stdout
    assert {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in out.glob("r*")} == before
    again = json.loads((out / REPORT_NAME).read_text())
    assert [e["skipped"] for e in again["entries"]] == [True, True]
    # the figures of a skipped input come from the report that made it
    assert [e["figures"] for e in again["entries"]] == [e["figures"] for e in first["entries"]]
    # a partial set (one file removed by hand) is not complete: named, not overwritten
    (out / "ring.json.png").unlink()
    rc, _, err = _run(capsys, *args)
    assert rc == 1 and "exists but" in err and "ring.json.png" in err
    assert (out / "ring.json").read_bytes() == before["ring.json"][0]
    # --overwrite computes everything again
    rc, stdout, _ = _run(capsys, *args, "--overwrite")
    assert rc == 0 and "2 of 2 inputs done, 0 failed" in stdout and "skipped" not in stdout
    assert (out / "ring.json.png").is_file()


def test_interrupted_batch_keeps_a_report_and_the_rerun_finishes(tmp_path, inputs, monkeypatch):
    from anigeo.tasks import TASKS, Task

    real = TASKS["distance"]
    calls = []

    @functools.wraps(real.run)  # the same options
    def interrupt_second(path, outputs, **kw):
        calls.append(path)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real.run(path, outputs, **kw)

    monkeypatch.setitem(
        TASKS, "distance", Task("distance", interrupt_second, real.check, real.roles)
    )
    out = tmp_path / "o"
    files = [str(inputs / f"{n}.png") for n in ("rect", "ring", "ell")]
    with pytest.raises(KeyboardInterrupt):
        anigeo.batch("distance", files, out, workers=0, seed=["15,20"])
    report = json.loads((out / REPORT_NAME).read_text())
    assert [e["status"] for e in report["entries"]] == ["ok", "failed", "failed"]
    assert report["entries"][2]["error"] == "not run: the batch was interrupted"
    assert sorted(p.name for p in out.iterdir()) == [REPORT_NAME, "rect.npz", "rect.npz.png"]
    monkeypatch.setitem(TASKS, "distance", real)
    again = anigeo.batch("distance", files, out, workers=0, seed=["15,20"])
    assert [(e.status, e.skipped) for e in again.entries] == [
        ("ok", True),
        ("ok", False),
        ("ok", False),
    ]


@pytest.mark.parametrize(
    "args, needle",
    [
        (["distance", "{d}/nothing*.png", "--seed", "1,1"], "matches no file"),
        (["distance", "{d}/rect.png", "--seed", "1"], "--seed must be 'i,j'"),
        (["distance", "{d}/rect.png"], "at least one seed"),
        (["voronoi", "{d}/rect.png"], "exactly one of --seeds FILE or --sample N"),
        (["group", "{d}/rect.png", "--auto", "--metric", "curvy"], "--metric must be"),
        (["mesh", "{d}/rect.png", "--rho", "0.2"], "--rho must be a number > 0.5"),
        (["mesh", "{d}/rect.png", "--max-points", "2"], "--max-points must be >= 3"),
        (["mesh", "{d}/rect.png", "--format", "xyz"], "xyz"),
        (["mesh", "{d}/rect.png", "--aspect", "2"], "--aspect only apply to --metric medial"),
        (["mesh", "{d}/rect.png", "{d}/copy/rect.png"], "have the same name 'rect'"),
        (["mesh", "{d}/rect.png", "--workers", "2", "--scheduler", "tcp://x:1"], "not both"),
        (["nosuch", "{d}/rect.png"], "No such command"),
    ],
)
def test_usage_errors_fail_before_any_input(tmp_path, inputs, capsys, args, needle):
    (tmp_path / "copy").mkdir()
    (tmp_path / "copy" / "rect.png").write_bytes((inputs / "rect.png").read_bytes())
    (tmp_path / "rect.png").write_bytes((inputs / "rect.png").read_bytes())
    out = tmp_path / "out"
    args = [a.replace("{d}", str(tmp_path)) for a in args]
    assert main(["batch", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("anigeo: error:"), err
    assert needle in err
    assert not out.exists()


def test_an_output_that_is_an_input_is_refused(tmp_path, capsys):
    metric = anigeo.Metric.constant(np.eye(2), (12, 12))
    anigeo.io.save_metric(tmp_path / "m.npz", metric)
    rc = main(
        ["batch", "distance", str(tmp_path / "m.npz"), "--seed", "2,2", "--out", str(tmp_path)]
    )
    assert rc == 2
    assert "would overwrite the input" in capsys.readouterr().err


def test_without_dask_the_batch_says_what_to_install(tmp_path, inputs, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    out = tmp_path / "o"
    rc = main(["batch", "distance", str(inputs / "rect.png"), "--seed", "2,2", "--out", str(out)])
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "pip install 'anigeo[batch]'" in err
    assert not out.exists()
    with pytest.raises(ImportError, match=r"anigeo\[batch\]"):
        anigeo.batch("distance", str(inputs / "rect.png"), out, seed=["2,2"])
    # workers=0 needs no Dask
    assert (
        anigeo.batch("distance", str(inputs / "rect.png"), out, workers=0, seed=["2,2"]).counts()[
            "ok"
        ]
        == 1
    )


def test_unknown_option_names_the_options(tmp_path, inputs):
    with pytest.raises(TypeError, match=r"mesh has no option colour; its options: metric"):
        anigeo.batch("mesh", str(inputs / "rect.png"), tmp_path, workers=0, colour="red")


def test_file_options_travel_as_absolute_paths(tmp_path, monkeypatch):
    from anigeo.batches.runner import _absolute

    monkeypatch.chdir(tmp_path)
    for name in ("s.csv", "m.npz", "img.png", "medial"):
        (tmp_path / name).write_text("x")
    assert _absolute("seeds_file", "s.csv") == str(tmp_path / "s.csv")
    assert _absolute("domain", "img.png") == str(tmp_path / "img.png")
    assert _absolute("metric", "m.npz") == str(tmp_path / "m.npz")
    assert _absolute("metric", "image:img.png") == f"image:{tmp_path / 'img.png'}"
    assert _absolute("metric", "medial") == "medial"  # a metric's name, not the file
    assert _absolute("seed", ["1,1"]) == ["1,1"] and _absolute("rho", 1.5) == 1.5
    assert _absolute("points_file", "missing.csv") == "missing.csv"  # the task names it


def test_file_options_per_input_through_stem(tmp_path, capsys):
    img = np.zeros((20, 24))
    img[10, 2:22] = 1.0
    for name, pts in (("a", "10,3\n10,12\n10,20\n"), ("b", "10,4\n10,18\n")):
        np.save(tmp_path / f"{name}.npy", img)
        (tmp_path / f"{name}.csv").write_text(pts)
    out = tmp_path / "o"
    args = ["batch", "group", str(tmp_path / "*.npy"), "--out", str(out), "--workers", "0"]
    assert main([*args, "--points", str(tmp_path / "{stem}.csv"), "--metric", "euclidean"]) == 0
    report = json.loads((out / REPORT_NAME).read_text())
    assert [e["figures"]["points"] for e in report["entries"]] == [3, 2]
    assert report["options"]["points_file"].endswith("{stem}.csv")
    # a missing per-input file fails that input only
    (tmp_path / "b.csv").unlink()
    assert main([*args, "--points", str(tmp_path / "{stem}.csv"), "--overwrite"]) == 1
    assert "b.csv" in capsys.readouterr().err
