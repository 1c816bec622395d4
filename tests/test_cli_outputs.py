"""Output sets of the CLI: complete or absent, never overwritten unless asked, SIGTERM
cleaned up; points-file headers; corrupt inputs give one line."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import skimage.io

import anigeo
from anigeo import Metric
from anigeo.cli import main
from anigeo.io import OutputSet, Terminated, read_points_csv, save_metric

SRC = Path(anigeo.__file__).resolve().parents[1]


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (hidden ones included) with its content."""
    if not folder.exists():
        return {}
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("anigeo: error:"), err
    return err


# -- the mechanism ----------------------------------------------------------------------


def test_output_set_commits_all_together(tmp_path):
    out = tmp_path / "new" / "deeper"
    with OutputSet([out / "a.npy", out / "b.txt"]) as outs:
        np.save(outs.path(out / "a.npy"), np.arange(3))
        outs.path(out / "b.txt").write_text("b")
        # nothing is in place before the block ends, only the temporaries
        assert not (out / "a.npy").exists() and not (out / "b.txt").exists()
        assert all(p.name.startswith(".") for p in out.iterdir())
    assert sorted(p.name for p in out.iterdir()) == ["a.npy", "b.txt"]
    np.testing.assert_array_equal(np.load(out / "a.npy"), np.arange(3))
    umask = os.umask(0)
    os.umask(umask)
    assert (out / "b.txt").stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's 0600


def test_output_set_error_removes_temporaries_and_new_folders(tmp_path):
    (tmp_path / "keep.txt").write_text("mine")
    out = tmp_path / "new" / "deeper"
    with pytest.raises(RuntimeError, match="boom"), OutputSet([out / "a.txt"]) as outs:
        outs.path(out / "a.txt").write_text("half")
        raise RuntimeError("boom")
    assert snapshot(tmp_path) == {"keep.txt": b"mine"}
    assert not (tmp_path / "new").exists()


def test_output_set_keeps_existing_folder_and_its_files(tmp_path):
    (tmp_path / "other.txt").write_text("x")
    with pytest.raises(ValueError), OutputSet([tmp_path / "a.txt"]) as outs:
        outs.path(tmp_path / "a.txt").write_text("half")
        raise ValueError
    assert snapshot(tmp_path) == {"other.txt": b"x"}


def test_output_set_refuses_existing_and_inputs_before_the_block(tmp_path):
    (tmp_path / "a.txt").write_text("old")
    with pytest.raises(ValueError, match=r"'.*a\.txt' already exists.*--overwrite"):
        OutputSet([tmp_path / "b.txt", tmp_path / "a.txt"])
    with pytest.raises(ValueError, match="would overwrite the input"):
        OutputSet([tmp_path / "a.txt"], inputs=[tmp_path / "a.txt"], overwrite=True)
    with OutputSet([tmp_path / "a.txt"], overwrite=True) as outs:
        outs.path(tmp_path / "a.txt").write_text("new")
    assert (tmp_path / "a.txt").read_text() == "new"


def test_output_set_refuses_an_output_made_meanwhile(tmp_path):
    with pytest.raises(ValueError, match="already exists"):
        with OutputSet([tmp_path / "a.txt", tmp_path / "b.txt"]) as outs:
            outs.path(tmp_path / "a.txt").write_text("a")
            outs.path(tmp_path / "b.txt").write_text("b")
            (tmp_path / "b.txt").write_text("another process")
    assert snapshot(tmp_path) == {"b.txt": b"another process"}


def test_output_set_fails_when_an_output_is_not_written(tmp_path):
    with pytest.raises(RuntimeError, match=r"b\.txt"):
        with OutputSet([tmp_path / "a.txt", tmp_path / "b.txt"]) as outs:
            outs.path(tmp_path / "a.txt").write_text("a")
    assert snapshot(tmp_path) == {}


def test_output_set_failed_rename_puts_old_files_back(tmp_path):
    (tmp_path / "a.txt").write_text("old a")
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "x").write_text("a folder where a file should go")
    with pytest.raises(OSError):
        with OutputSet([tmp_path / "a.txt", tmp_path / "b"], overwrite=True) as outs:
            outs.path(tmp_path / "a.txt").write_text("new a")
            outs.path(tmp_path / "b").write_text("new b")
    assert snapshot(tmp_path) == {"a.txt": b"old a", "b/x": b"a folder where a file should go"}


@pytest.mark.parametrize(
    "sig, exc", [(signal.SIGTERM, Terminated), (signal.SIGINT, KeyboardInterrupt)]
)
def test_output_set_signal_unwinds_through_cleanup(tmp_path, sig, exc):
    # A shell starts a background job with SIGINT ignored, and an ignored
    # signal stays ignored (the test below): handle it here as a terminal would.
    outer = signal.getsignal(sig)
    if outer is signal.SIG_IGN:
        signal.signal(sig, signal.default_int_handler if sig == signal.SIGINT else signal.SIG_DFL)
    try:
        before = signal.getsignal(sig)
        with pytest.raises(exc), OutputSet([tmp_path / "a.txt", tmp_path / "b.txt"]) as outs:
            outs.path(tmp_path / "a.txt").write_text("a")
            os.kill(os.getpid(), sig)
            time.sleep(5)  # the handler interrupts this
            outs.path(tmp_path / "b.txt").write_text("b")
        assert snapshot(tmp_path) == {}
        assert signal.getsignal(sig) is before
    finally:
        signal.signal(sig, outer)


def test_output_set_leaves_an_ignored_signal_ignored(tmp_path):
    before = signal.signal(signal.SIGTERM, signal.SIG_IGN)  # as under nohup
    try:
        with OutputSet([tmp_path / "a.txt"]) as outs:
            assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
            outs.path(tmp_path / "a.txt").write_text("a")
        assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGTERM, before)
    assert (tmp_path / "a.txt").read_text() == "a"


def test_output_set_stage_dir_refuses_an_existing_undeclared_file(tmp_path):
    (tmp_path / "extra.png").write_text("old")
    with pytest.raises(ValueError, match=r"extra\.png' already exists"):
        with OutputSet([tmp_path / "a.png"]) as outs:
            stage = outs.stage_dir(tmp_path)
            (stage / "a.png").write_text("a")
            (stage / "extra.png").write_text("new")
    assert snapshot(tmp_path) == {"extra.png": b"old"}


# -- every command: failures leave the folder as it was; existing outputs refused ----------


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    img = np.zeros((30, 36), np.uint8)
    img[5:25, 10] = 255
    img[5:25, 26] = 255
    skimage.io.imsave(d / "img.png", img, check_contrast=False)
    mask = np.zeros((30, 36), np.uint8)
    mask[3:27, 3:33] = 255
    skimage.io.imsave(d / "mask.png", mask, check_contrast=False)
    (d / "seeds.csv").write_text("i,j\n5,5\n20,30\n")
    (d / "points.csv").write_text("i,j\n5,10\n24,10\n5,26\n24,26\n")
    np.save(d / "row.npy", np.ones((1, 20)))
    return d


def command(name: str, d: Path, out: Path) -> tuple[list[str], list[Path]]:
    """Arguments of a small successful run of ``name`` writing into ``out``, and its outputs."""
    if name == "distance":
        names = ["distance.npy", "labels.npy", "distance.png"]
        args = ["distance", str(d / "img.png"), "--seeds", str(d / "seeds.csv"), "--out", str(out)]
    elif name == "voronoi":
        names = ["voronoi.png", "voronoi.json"]
        args = ["voronoi", str(d / "img.png"), "--seeds", str(d / "seeds.csv"), "--out", str(out)]
    elif name == "group":
        names = ["curves.svg", "curves.json", "overlay.png"]
        args = ["group", str(d / "img.png"), "--points", str(d / "points.csv"), "--out", str(out)]
        args += ["--metric", "isotropic"]
    elif name == "mesh":
        names = ["m.vtk", "m.vtk.png"]
        args = ["mesh", str(d / "mask.png"), "--rho", "2", "--out", str(out / "m.vtk")]
    else:
        raise AssertionError(name)
    return args, [out / n for n in names]


COMMAND_NAMES = ["distance", "voronoi", "group", "mesh"]


@pytest.mark.parametrize("name", COMMAND_NAMES)
def test_failure_at_the_last_write_leaves_the_folder_as_it_was(
    tmp_path, inputs, name, monkeypatch, capsys
):
    """The picture is each command's last or next-to-last file: fail right after it."""
    import anigeo.plot

    real = anigeo.plot.save_figure

    def save_then_fail(fig, path, **kw):
        real(fig, path, **kw)
        raise OSError("No space left on device")

    monkeypatch.setattr(anigeo.plot, "save_figure", save_then_fail)
    out = tmp_path / "out"
    out.mkdir()
    (out / "unrelated.txt").write_text("keep me")
    args, _ = command(name, inputs, out)
    assert main(args) == 2
    assert "No space left on device" in one_error_line(capsys)
    assert snapshot(out) == {"unrelated.txt": b"keep me"}


@pytest.mark.parametrize("name", COMMAND_NAMES)
def test_failure_removes_the_output_folders_it_made(tmp_path, inputs, name, monkeypatch, capsys):
    import anigeo.plot

    def fail(fig, path, **kw):
        raise OSError("No space left on device")

    monkeypatch.setattr(anigeo.plot, "save_figure", fail)
    args, _ = command(name, inputs, tmp_path / "a" / "b")
    assert main(args) == 2
    one_error_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_distance_on_a_one_row_image_writes_nothing(tmp_path, inputs, capsys):
    """It once left distance.npy and labels.npy behind (the picture failed)."""
    out = tmp_path / "out"
    assert main(["distance", str(inputs / "row.npy"), "--seed", "0,3", "--out", str(out)]) == 2
    one_error_line(capsys)
    assert not out.exists()


@pytest.mark.parametrize("name", COMMAND_NAMES)
def test_existing_outputs_refused_then_replaced_with_overwrite(tmp_path, inputs, name, capsys):
    out = tmp_path / "out"
    out.mkdir()
    args, outputs = command(name, inputs, out)
    existing = outputs[-1]
    existing.write_bytes(b"previous run")
    assert main(args) == 2
    err = one_error_line(capsys)
    assert f"{str(existing)!r} already exists" in err and "--overwrite" in err
    assert snapshot(out) == {existing.name: b"previous run"}
    for flag in ("--overwrite", "--force"):
        assert main([*args, flag]) == 0, capsys.readouterr().err
        assert all(p.is_file() for p in outputs)
        assert existing.read_bytes() != b"previous run"
        assert sorted(snapshot(out)) == sorted(p.name for p in outputs)  # no temporaries
        existing.write_bytes(b"previous run")


def test_overwrite_never_replaces_an_input(tmp_path, inputs, capsys):
    img = tmp_path / "distance.png"
    img.write_bytes((inputs / "img.png").read_bytes())
    args = ["distance", str(img), "--seed", "1,1", "--out", str(tmp_path), "--overwrite"]
    assert main(args) == 2
    assert "would overwrite the input" in one_error_line(capsys)
    assert snapshot(tmp_path) == {"distance.png": (inputs / "img.png").read_bytes()}


def fake_figures(fail_second: bool):
    def first(out, quick):
        (out / "fake_a.png").write_bytes(b"a")
        return [out / "fake_a.png"]

    def second(out, quick):
        (out / "fake_b.png").write_bytes(b"b")
        if fail_second:
            raise ValueError("figure failed")
        return [out / "fake_b.png"]

    return lambda: [("fake_a", first), ("fake_b", second)]


def test_demo_failure_adds_no_figure(tmp_path, monkeypatch, capsys):
    import anigeo.demos

    monkeypatch.setattr(anigeo.demos, "all_figures", fake_figures(fail_second=True))
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["demo", "--out", str(tmp_path)]) == 2
    assert "figure failed" in one_error_line(capsys)
    assert snapshot(tmp_path) == {"notes.txt": b"mine"}


def test_demo_refuses_existing_figures_unless_overwrite(tmp_path, monkeypatch, capsys):
    import anigeo.demos

    monkeypatch.setattr(anigeo.demos, "all_figures", fake_figures(fail_second=False))
    (tmp_path / "fake_b.png").write_bytes(b"old")
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["demo", "--out", str(tmp_path)]) == 2
    assert "fake_b.png' already exists" in one_error_line(capsys)
    assert snapshot(tmp_path) == {"fake_b.png": b"old", "notes.txt": b"mine"}
    assert main(["demo", "--out", str(tmp_path), "--overwrite"]) == 0
    assert snapshot(tmp_path) == {"fake_a.png": b"a", "fake_b.png": b"b", "notes.txt": b"mine"}


# -- SIGTERM in a real process -------------------------------------------------------------


def spawn(code: str, args: list[str], stderr) -> subprocess.Popen:
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), env.get("PYTHONPATH", "")])
    return subprocess.Popen(
        [sys.executable, "-c", code, *args], env=env, stdout=subprocess.DEVNULL, stderr=stderr
    )


def wait_for(pred, proc, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.05)
    return False


SLOW_PICTURE = r"""
import sys, time
from pathlib import Path
import anigeo.plot
real = anigeo.plot.save_figure
def slow(fig, path, **kw):
    real(fig, path, **kw)
    Path(sys.argv[1]).write_text(str(path))
    time.sleep(120)
anigeo.plot.save_figure = slow
from anigeo.cli import main
sys.exit(main(sys.argv[2:]))
"""


def test_sigterm_between_mesh_and_picture_leaves_nothing(tmp_path, inputs):
    """The window where a mesh once stayed without its PNG: both are temporaries then."""
    sentinel = tmp_path / "picture-written"
    out = tmp_path / "new" / "m.vtk"
    args = ["mesh", str(inputs / "mask.png"), "--rho", "2", "--out", str(out)]
    with open(tmp_path / "stderr", "w") as err:
        proc = spawn(SLOW_PICTURE, [str(sentinel), *args], err)
        try:
            assert wait_for(sentinel.exists, proc, 300), (tmp_path / "stderr").read_text()
            parts = sorted(p.name for p in out.parent.iterdir())
            assert len(parts) == 2 and all(p.startswith(".m.vtk.") for p in parts), parts
            proc.send_signal(signal.SIGTERM)
            rc = proc.wait(60)
        finally:
            proc.kill()
            proc.wait()
    assert rc == 128 + signal.SIGTERM  # our handler ran, not the default action
    assert "terminated" in (tmp_path / "stderr").read_text()
    assert not out.parent.exists()  # no temporaries, and the folder it made is gone


# the progress bar (shown on a terminal only) tells when the meshing has started
CLI_ON_A_TERMINAL = r"""
import sys
sys.stderr.isatty = lambda: True
from anigeo.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_sigterm_during_a_real_mesh_run(tmp_path):
    n = 300
    ii, jj = np.mgrid[0:n, 0:n]
    r2 = (ii - n / 2) ** 2 + (jj - n / 2) ** 2
    mask = ((r2 < (0.45 * n) ** 2) & (r2 > (0.15 * n) ** 2)).astype(np.uint8) * 255
    skimage.io.imsave(tmp_path / "big.png", mask, check_contrast=False)
    outdir = tmp_path / "out"
    outdir.mkdir()
    out = outdir / "m.vtk"
    errfile = tmp_path / "stderr"
    with open(errfile, "w") as err:
        proc = spawn(
            CLI_ON_A_TERMINAL,
            ["mesh", str(tmp_path / "big.png"), "--size", "3", "--out", str(out)],
            err,
        )
        try:
            started = wait_for(lambda: "anigeo mesh" in errfile.read_text(), proc, 300)
            time.sleep(1.0)
            if not started or proc.poll() is not None:
                pytest.skip("the mesh finished before it could be interrupted")
            proc.send_signal(signal.SIGTERM)
            rc = proc.wait(120)
        finally:
            proc.kill()
            proc.wait()
    assert rc == 128 + signal.SIGTERM, errfile.read_text()[-500:]
    assert sorted(p.name for p in outdir.iterdir()) == []


def test_a_signal_wrapped_by_a_compiled_call_exits_as_the_signal(monkeypatch, capsys):
    """SIGTERM handled while numba's dispatcher runs surfaces as SystemError "from"
    the handler's Terminated (seen once in CI): exit 143 with its one line, not
    "internal error" and 1; SIGINT the same way exits 130."""
    import anigeo.cli as cli_pkg
    from anigeo.io import Terminated

    def wrapped(cause):
        def run(*args, **kwargs):
            try:
                raise cause
            except BaseException as exc:
                raise SystemError("returned a result with an exception set") from exc

        return run

    monkeypatch.setattr(cli_pkg.cli, "main", wrapped(Terminated(signal.SIGTERM)))
    assert cli_pkg.main(["distance"]) == 128 + signal.SIGTERM
    assert capsys.readouterr().err.strip() == "anigeo: terminated by signal 15"
    monkeypatch.setattr(cli_pkg.cli, "main", wrapped(KeyboardInterrupt()))
    assert cli_pkg.main(["distance"]) == 130
    monkeypatch.setattr(cli_pkg.cli, "main", wrapped(RuntimeError("a bug")))
    assert cli_pkg.main(["distance"]) == 1
    assert "internal error (SystemError)" in capsys.readouterr().err


# -- points files ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, expected",
    [
        ("i,j\n1,2\n3.5,4\n", [[1, 2], [3.5, 4]]),
        ("row,col\n1,2\n3.5,4\n", [[1, 2], [3.5, 4]]),
        ("x,y\n2,1\n4,3.5\n", [[1, 2], [3.5, 4]]),  # i = y, j = x
        ("j,i\n2,1\n4,3.5\n", [[1, 2], [3.5, 4]]),  # by name, not by position
        ("X;Y\n2;1\n4;3.5\n", [[1, 2], [3.5, 4]]),
        ('"row","col"\n1,2\n3.5,4\n', [[1, 2], [3.5, 4]]),
        ("\ufeffi,j\n1,2\n3.5,4\n", [[1, 2], [3.5, 4]]),  # byte order mark
        ("1,2\n3.5,4\n", [[1, 2], [3.5, 4]]),  # no header: line 1 is a point
        ("1 2\n3.5   4\n", [[1, 2], [3.5, 4]]),
        ("1\t2\n3.5\t4\n", [[1, 2], [3.5, 4]]),
        ("1;2\n3.5; 4\n", [[1, 2], [3.5, 4]]),
        ("i j\n1 2\n3.5 4\n", [[1, 2], [3.5, 4]]),
        ("# seeds\n\ni, j\n 1 , 2 \n\n3.5,4\n", [[1, 2], [3.5, 4]]),
        ("1e1,-2\n", [[10, -2]]),
    ],
)
def test_points_file_headers_and_delimiters(tmp_path, text, expected):
    p = tmp_path / "pts.csv"
    p.write_text(text, encoding="utf-8")
    np.testing.assert_array_equal(read_points_csv(p), expected)


@pytest.mark.parametrize(
    "content, needle",
    [
        (b"a,b\n1,2\n", "line 1: unknown header 'a,b'"),
        (b"x,j\n1,2\n", "line 1: unknown header 'x,j'"),
        (b"i,j,k\n1,2,3\n", "line 1: need two columns"),
        (b"i,j\n1,2\n3,4,5\n", "line 3: need two columns"),
        (b"1,2\n3\n", "line 2: need two columns"),
        (b"1,2\n3,,4\n", "line 2: need two columns"),
        (b"i,j\n1,2\n3,abc\n", "line 3: not two numbers"),
        (b"1,abc\n", "line 1: not two numbers"),
        (b"i,j\n1,2\ni,j\n", "line 3: not two numbers"),
        (b"i,j\nnan,2\n", "line 2: values must be finite"),
        (b"1,2\n3,inf\n", "line 2: values must be finite"),
        (b"", "holds no point"),
        (b"# nothing\n\n", "holds no point"),
        (b"i,j\n", "holds no point"),
        (b"i,j\n1,\xff2\n", "cannot read"),
    ],
)
def test_points_file_errors_name_file_and_line(tmp_path, content, needle):
    p = tmp_path / "pts.csv"
    p.write_bytes(content)
    with pytest.raises(ValueError) as info:
        read_points_csv(p, "--seeds")
    msg = str(info.value)
    assert needle in msg and f"--seeds file {str(p)!r}" in msg, msg


def test_distance_reads_x_y_seeds_transposed(tmp_path):
    save_metric(tmp_path / "m.npz", Metric.constant(np.eye(2), (20, 30)))
    (tmp_path / "s.csv").write_text("x y\n25 3\n")
    out = tmp_path / "o"
    args = ["distance", str(tmp_path / "m.npz"), "--seeds", str(tmp_path / "s.csv")]
    assert main([*args, "--out", str(out)]) == 0
    d = np.load(out / "distance.npy")
    assert d[3, 25] == 0 and np.unravel_index(np.argmin(d), d.shape) == (3, 25)


# -- corrupt inputs ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def corrupt(tmp_path_factory):
    d = tmp_path_factory.mktemp("corrupt")
    (d / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\xff\xfe garbage" * 20)
    (d / "bad.npy").write_bytes(b"\x93NUMPY\xff\xfe garbage" * 10)
    (d / "notzip.npz").write_bytes(b"PK\x03\x04 garbage \xff" * 10)
    save_metric(d / "good.npz", Metric.constant(np.eye(2), (20, 20)))
    b = bytearray((d / "good.npz").read_bytes())
    for k in range(80, 200):  # inside the first member's compressed data
        b[k] ^= 0x5A
    (d / "member.npz").write_bytes(bytes(b))
    (d / "bad.json").write_bytes(b'{"shape": [10, 10], "rings": \xff\xfe}')
    (d / "bad.csv").write_bytes(b"i,j\n1,\xff2\n")
    (d / "ok.csv").write_text("i,j\n2,2\n8,8\n")
    np.save(d / "img.npy", np.zeros((20, 20)))
    np.save(d / "mask.npy", np.ones((20, 20)))
    return d


@pytest.mark.parametrize(
    "args, culprit",
    [
        (["distance", "{d}/bad.png", "--seed", "1,1"], "bad.png"),
        (["distance", "{d}/bad.npy", "--seed", "1,1"], "bad.npy"),
        (["distance", "{d}/notzip.npz", "--seed", "1,1"], "notzip.npz"),
        (["distance", "{d}/member.npz", "--seed", "1,1"], "member.npz"),
        (["distance", "{d}/img.npy", "--seeds", "{d}/bad.csv"], "bad.csv"),
        (["distance", "{d}/img.npy", "--seed", "1,1", "--domain", "{d}/bad.png"], "bad.png"),
        (["voronoi", "{d}/img.npy", "--seeds", "{d}/bad.csv"], "bad.csv"),
        (["group", "{d}/img.npy", "--points", "{d}/bad.csv"], "bad.csv"),
        (
            ["group", "{d}/img.npy", "--points", "{d}/ok.csv", "--metric", "{d}/member.npz"],
            "member",
        ),
        (["mesh", "{d}/bad.json"], "bad.json"),
        (["mesh", "{d}/bad.png"], "bad.png"),
        (["mesh", "{d}/mask.npy", "--metric", "{d}/member.npz"], "member.npz"),
    ],
)
def test_corrupt_inputs_one_line_exit_2_nothing_written(tmp_path, corrupt, capsys, args, culprit):
    args = [a.replace("{d}", str(corrupt)) for a in args]
    out = tmp_path / "out"
    args += ["--out", str(out / "m.vtk") if args[0] == "mesh" else str(out)]
    assert main(args) == 2
    assert culprit in one_error_line(capsys)
    assert not out.exists()
