"""Reading inputs and writing outputs safely (images, metrics, points, arrays).

Every command writes its outputs through one :class:`OutputSet`: temporaries
in the destination folders, renamed into place together once all of them are
written, removed on an error, SIGINT or SIGTERM. A failed or interrupted
command therefore leaves its outputs complete or absent, never a part of them.
Single-file writers use :func:`atomic_write`, a one-file set.

See docs/design.md, "Input and output".
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from .metric import Metric

__all__ = [
    "OutputSet",
    "Terminated",
    "atomic_write",
    "load_image",
    "load_metric",
    "save_metric",
    "read_points_csv",
    "parse_point",
    "save_array",
    "refuse_overwrite",
    "write_mesh",
    "meshio_format",
]


class Terminated(BaseException):
    """Raised in place of the default SIGTERM action while an :class:`OutputSet` is open.

    It derives from ``BaseException``, as ``KeyboardInterrupt`` does, so that
    ``except Exception`` clauses in readers and libraries do not swallow it.
    """

    def __init__(self, signum: int = signal.SIGTERM):
        super().__init__(f"terminated by signal {signum}")
        self.signum = int(signum)


def _signal_exception(signum: int) -> BaseException:
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)


def _hard_link_backup(path: Path) -> Path | None:
    """A second name for an existing ``path``, to put it back if a later rename fails."""
    if not os.path.lexists(path):
        return None
    backup = path.with_name(f".{path.name}.{os.getpid()}.old")
    try:
        os.link(path, backup)
    except OSError:  # no hard links on this file system: the old file cannot be restored
        return None
    return backup


def _file_mode() -> int:
    # os.umask can only be read by setting it; put it back at once
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


class OutputSet:
    """Output files written completely or not at all.

    Declare every output up front; the constructor refuses (``ValueError``) an
    output that is one of the ``inputs`` and, unless ``overwrite``, one that
    already exists, so a command fails before any work. Inside the ``with``
    block, write each output to the temporary path handed out by
    :meth:`path` (or into a folder from :meth:`stage_dir`); on a normal exit
    every temporary is renamed onto its output, and on any exception, SIGINT
    or SIGTERM every temporary is removed together with the folders the set
    created, so that the destination is left as it was.

    Parameters
    ----------
    outputs : iterable of str or Path
        The files the block must produce (each one of them, or the set fails).
    inputs : iterable of str or Path or None
        Files the command reads; an output among them is always refused,
        even with ``overwrite``. ``None`` entries are ignored.
    overwrite : bool
        Replace existing outputs instead of refusing them.
    signals : bool
        While the block runs (main thread only), turn SIGTERM into
        :class:`Terminated` and SIGINT into ``KeyboardInterrupt``, so that
        they unwind through the cleanup; during the final renames and the
        cleanup they are held back and raised once those are done.

    Examples
    --------
    Both files appear together, or neither does:

    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from anigeo.io import OutputSet
    >>> with tempfile.TemporaryDirectory() as d:
    ...     out = pathlib.Path(d)
    ...     with OutputSet([out / "a.npy", out / "b.npy"]) as outs:
    ...         np.save(outs.path(out / "a.npy"), np.zeros(3))
    ...         np.save(outs.path(out / "b.npy"), np.ones(3))
    ...     print(sorted(p.name for p in out.iterdir()))
    ...     try:
    ...         with OutputSet([out / "c.npy", out / "d.npy"]) as outs:
    ...             np.save(outs.path(out / "c.npy"), np.zeros(3))
    ...             raise RuntimeError("failed before d.npy")
    ...     except RuntimeError:
    ...         pass
    ...     print(sorted(p.name for p in out.iterdir()))
    ['a.npy', 'b.npy']
    ['a.npy', 'b.npy']
    """

    def __init__(self, outputs=(), *, inputs=(), overwrite: bool = False, signals: bool = True):
        self.overwrite = bool(overwrite)
        self.signals = bool(signals)
        self._inputs = [p for p in inputs if p]
        self._declared: dict[Path, Path] = {}
        for p in outputs:
            self._declared.setdefault(Path(p).resolve(), Path(p))
        refuse_overwrite(self._inputs, self._declared.values())
        if not self.overwrite:
            for p in self._declared.values():
                self._refuse_existing(p)
        self._temps: dict[Path, Path] = {}  # resolved output -> its temporary
        self._stages: list[tuple[Path, Path]] = []  # (staging folder, destination)
        self._made_dirs: list[Path] = []
        self._old_handlers: dict[int, object] = {}
        self._busy = False
        self._pending: int | None = None

    @staticmethod
    def _refuse_existing(p: Path) -> None:
        if os.path.lexists(p):
            raise ValueError(f"output {str(p)!r} already exists (give --overwrite to replace it)")

    # -- signals -------------------------------------------------------------
    def _on_signal(self, signum, frame) -> None:
        if self._busy:
            self._pending = signum
            return
        raise _signal_exception(signum)

    def __enter__(self) -> OutputSet:
        if self.signals and threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                # an ignored signal (nohup, a background job) stays ignored
                if signal.getsignal(sig) is not signal.SIG_IGN:
                    self._old_handlers[sig] = signal.signal(sig, self._on_signal)
        return self

    def _restore_handlers(self) -> None:
        for sig, old in self._old_handlers.items():
            # None: a handler set outside Python, which cannot be reinstalled
            signal.signal(sig, signal.SIG_DFL if old is None else old)
        self._old_handlers.clear()

    @contextlib.contextmanager
    def _critical(self) -> Iterator[None]:
        # a signal between creating a temporary and recording it would leak it
        was, self._busy = self._busy, True
        try:
            yield
        finally:
            self._busy = was
        if not self._busy and self._pending is not None and self._old_handlers:
            signum, self._pending = self._pending, None
            raise _signal_exception(signum)

    def __exit__(self, exc_type, exc, tb) -> bool:
        self._busy = True
        try:
            if exc_type is None:
                try:
                    self._commit()
                except BaseException:
                    self._discard()
                    raise
            else:
                self._discard()
        finally:
            self._busy = False
            self._restore_handlers()
        if exc_type is None and self._pending is not None:
            # the set is complete; the signal still ends the command
            raise _signal_exception(self._pending)
        return False

    # -- temporaries ---------------------------------------------------------
    def _ensure_dir(self, d: Path) -> None:
        missing = []
        while not d.exists():
            missing.append(d)
            if d.parent == d:
                break
            d = d.parent
        for m in reversed(missing):
            try:
                m.mkdir()
            except FileExistsError:  # made meanwhile by someone else: not ours to remove
                continue
            self._made_dirs.append(m)

    def path(self, output, suffix: str | None = None) -> Path:
        """The temporary file to write ``output`` to (created empty, in its folder).

        Parameters
        ----------
        output : str or Path
            One of the declared outputs.
        suffix : str, optional
            Extension of the temporary; by default the output's, so that
            writers that pick the format from the name (matplotlib, meshio,
            numpy) behave as for the output itself.

        Returns
        -------
        Path
        """
        key = Path(output).resolve()
        if key not in self._declared:
            raise KeyError(f"{str(output)!r} is not an output of this set")
        final = self._declared[key]
        with self._critical():
            old = self._temps.pop(key, None)
            if old is not None:
                with contextlib.suppress(FileNotFoundError):
                    old.unlink()
            self._ensure_dir(final.parent)
            sfx = final.suffix if suffix is None else suffix
            # the whole name, so that a leftover (after SIGKILL) tells whose it is
            fd, tmp = tempfile.mkstemp(
                prefix=f".{final.name}.", suffix=f".part{sfx}", dir=final.parent
            )
            os.close(fd)
            self._temps[key] = Path(tmp)
        return Path(tmp)

    def stage_dir(self, dest) -> Path:
        """A temporary folder inside ``dest`` whose files are moved into ``dest`` at the end.

        For writers that choose their file names themselves. Files directly in
        the folder are committed as ``dest / name``; a name that was not
        declared is checked against the inputs and existing files at the end.
        """
        dest = Path(dest)
        with self._critical():
            self._ensure_dir(dest)
            stage = Path(tempfile.mkdtemp(prefix=".anigeo-", suffix=".part", dir=dest))
            self._stages.append((stage, dest))
        return stage

    def _discard(self) -> None:
        for tmp in self._temps.values():
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        self._temps.clear()
        for stage, _dest in self._stages:
            shutil.rmtree(stage, ignore_errors=True)
        self._stages.clear()
        for d in reversed(self._made_dirs):
            with contextlib.suppress(OSError):  # not empty: someone else wrote there
                d.rmdir()
        self._made_dirs.clear()

    # -- commit --------------------------------------------------------------
    def _moves(self) -> list[tuple[Path, Path]]:
        moves = {key: (tmp, self._declared[key]) for key, tmp in self._temps.items()}
        for stage, dest in self._stages:
            for f in sorted(stage.iterdir()):
                if not f.is_file():
                    continue
                final = dest / f.name
                key = final.resolve()
                if key in moves:
                    raise ValueError(f"output {str(final)!r} was written twice")
                if key not in self._declared:
                    refuse_overwrite(self._inputs, [final])
                moves[key] = (f, final)
        missing = [str(p) for k, p in self._declared.items() if k not in moves]
        if missing:
            raise RuntimeError(f"outputs not written: {', '.join(missing)}")
        for tmp, final in moves.values():
            if not tmp.is_file():
                raise RuntimeError(f"temporary {str(tmp)!r} vanished before the commit")
            if not self.overwrite:
                # again: staged names are only known now, and another process
                # may have made a declared output since the constructor's check
                self._refuse_existing(final)
        return list(moves.values())

    def _commit(self) -> None:
        moves = self._moves()
        mode = _file_mode()
        done: list[tuple[Path, Path | None]] = []  # (output, hard-link backup of the old one)
        try:
            for tmp, final in moves:
                # mkstemp makes files private (0600); give them the usual mode
                os.chmod(tmp, mode)
                backup = _hard_link_backup(final)
                try:
                    os.replace(tmp, final)
                except BaseException:
                    if backup is not None:
                        backup.unlink()
                    raise
                done.append((final, backup))
        except BaseException:
            # put back what the set replaced, so that a failed commit changes nothing
            for final, backup in reversed(done):
                with contextlib.suppress(OSError):
                    if backup is not None:
                        os.replace(backup, final)
                    else:
                        final.unlink()
            raise
        finally:
            for _final, backup in done:
                if backup is not None:
                    with contextlib.suppress(FileNotFoundError):
                        backup.unlink()
        self._temps.clear()
        for stage, _dest in self._stages:
            shutil.rmtree(stage, ignore_errors=True)
        self._stages.clear()


@contextlib.contextmanager
def atomic_write(path, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; move it onto ``path`` on success.

    A one-file :class:`OutputSet` that replaces an existing ``path``. The
    temporary file keeps the target's extension (``suffix``), so that writers
    which pick the format from the name (matplotlib, meshio, numpy) behave as
    for the final path. On any exception the temporary file is removed and
    ``path`` is left untouched.

    Parameters
    ----------
    path : str or Path
    suffix : str, optional
        Extension of the temporary file (default: that of ``path``).

    Yields
    ------
    Path
    """
    with OutputSet([path], overwrite=True, signals=False) as outs:
        yield outs.path(path, suffix)


def load_image(path, *, as_gray: bool = True) -> np.ndarray:
    """Read an image file (or a ``.npy`` array) as float64.

    Parameters
    ----------
    path : str or Path
    as_gray : bool
        Convert colour images to gray levels in ``[0, 1]``; otherwise keep
        channels, shape ``(n0, n1, c)``.

    Returns
    -------
    ndarray float64, shape (n0, n1) or (n0, n1, c)
        Values scaled to ``[0, 1]`` for integer images.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"image file {str(path)!r} does not exist")
    if path.suffix.lower() == ".npy":
        try:
            img = np.load(path, allow_pickle=False)
        except Exception as exc:  # noqa: BLE001 - corrupt headers raise various types
            raise ValueError(f"cannot read image {str(path)!r}: {exc}") from None
    else:
        import skimage.io

        try:
            img = skimage.io.imread(str(path))
        except Exception as exc:  # noqa: BLE001 - reader errors vary by plugin
            raise ValueError(f"cannot read image {str(path)!r}: {exc}") from None
    img = np.asarray(img)
    if img.dtype == bool:
        img = img.astype(np.float64)
    elif np.issubdtype(img.dtype, np.integer):
        img = img.astype(np.float64) / float(np.iinfo(img.dtype).max)
    else:
        img = img.astype(np.float64)
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[..., :3]
    if as_gray and img.ndim == 3:
        if img.shape[2] == 3:
            import skimage.color

            img = skimage.color.rgb2gray(img)
        else:
            img = img.mean(axis=2)
    if img.ndim not in (2, 3):
        raise ValueError(f"image {str(path)!r} has unsupported shape {img.shape}")
    if not np.isfinite(img).all():
        raise ValueError(f"image {str(path)!r} has non-finite pixels")
    return img


def load_metric(path) -> Metric:
    """Read a metric saved as ``.npz``.

    Accepted keys: ``H`` (array ``(n0, n1, 2, 2)`` or ``(n0, n1, 3)``), or the
    three arrays ``H00``, ``H01``, ``H11``.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"metric file {str(path)!r} does not exist")
    try:
        # members are decompressed on access, so a corrupt member fails here
        # (zlib.error, BadZipFile ...), not in np.load
        with np.load(path, allow_pickle=False) as data:
            keys = set(data.files)
            if "H" in keys:
                arrays = [data["H"]]
            elif {"H00", "H01", "H11"} <= keys:
                arrays = [data["H00"], data["H01"], data["H11"]]
            else:
                arrays = None
    except Exception as exc:  # noqa: BLE001
        raise ValueError(f"cannot read metric file {str(path)!r}: {exc}") from None
    if arrays is None:
        raise ValueError(
            f"metric file {str(path)!r} must hold 'H' or 'H00', 'H01', 'H11'; found {sorted(keys)}"
        )
    return Metric(arrays[0] if len(arrays) == 1 else np.stack(arrays, axis=-1))


def save_metric(path, metric: Metric) -> None:
    """Write a metric as ``.npz`` with keys ``H00, H01, H11`` (readable by :func:`load_metric`)."""
    with atomic_write(path, suffix=".npz") as tmp:
        np.savez_compressed(tmp, H00=metric.h00, H01=metric.h01, H11=metric.h11)


def parse_point(text: str, name: str = "--seed") -> tuple[float, float]:
    """Parse ``"i,j"`` into a float pair."""
    parts = str(text).replace(";", ",").split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        return float(parts[0]), float(parts[1])
    except ValueError:
        raise ValueError(f"{name} must be 'i,j' (two numbers), got {text!r}") from None


# Accepted header names of a points file, each mapped to the (i, j) axis it holds.
_POINT_HEADERS = (
    {"i": 0, "j": 1},
    {"row": 0, "col": 1},
    {"y": 0, "x": 1},
)
_DELIMITERS = re.compile(r"\s*[,;]\s*|\s+")


def _split_point_line(line: str) -> list[str]:
    return _DELIMITERS.split(line.strip())


def read_points_csv(path, name: str = "points") -> np.ndarray:
    """Read ``(i, j)`` points from a text file of two columns.

    Columns are separated by commas, semicolons, tabs or spaces. Blank lines
    and lines starting with ``#`` are skipped. The first remaining line is a
    header if it is not numeric; its names decide the columns' meaning, in
    either order: ``i,j`` or ``row,col`` (the pair ``(i, j)``), or ``x,y``
    (converted: ``i = y``, ``j = x``). A file without a header is read as
    ``(i, j)`` numbers from its first line.

    Parameters
    ----------
    path : str or Path
    name : str
        What the file stands for in error messages (e.g. ``"--seeds"``).

    Returns
    -------
    ndarray float64, shape (n, 2)
        The points as ``(i, j)`` pairs, in file order.

    Raises
    ------
    ValueError
        Naming the file and the line: missing or unreadable file, a header
        other than the above, a line without exactly two columns, a value that
        is not a finite number, or no point at all.
    """
    path = Path(path)
    where = f"{name} file {str(path)!r}"
    if not path.is_file():
        raise ValueError(f"{where} does not exist")
    try:
        # utf-8-sig: spreadsheet exports often start with a byte order mark
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read {where}: {exc}") from None
    order = None  # column of i and of j; None until the first line is seen
    rows = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = _split_point_line(line)
        if len(cells) != 2:
            raise ValueError(
                f"{where} line {lineno}: need two columns (i,j), got {len(cells)}: {line.strip()!r}"
            )
        try:
            vals = [float(c) for c in cells]
        except ValueError:
            vals = None
        if order is None:
            order = (0, 1)
            if vals is None:
                order = _header_order(cells, where, lineno)
                continue
        if vals is None:
            raise ValueError(f"{where} line {lineno}: not two numbers: {line.strip()!r}")
        if not all(np.isfinite(vals)):
            raise ValueError(f"{where} line {lineno}: values must be finite: {line.strip()!r}")
        rows.append((vals[order[0]], vals[order[1]]))
    if not rows:
        raise ValueError(f"{where} holds no point")
    return np.array(rows, dtype=np.float64)


def _header_order(cells: list[str], where: str, lineno: int) -> tuple[int, int]:
    """Columns of ``i`` and ``j`` named by a header line, or a ValueError."""
    names = [c.strip("\"'").lower() for c in cells]
    for axes in _POINT_HEADERS:
        if set(names) == set(axes):
            col = {axes[n]: k for k, n in enumerate(names)}
            return col[0], col[1]
    numeric = 0
    for c in cells:
        with contextlib.suppress(ValueError):
            float(c)
            numeric += 1
    if numeric:
        raise ValueError(f"{where} line {lineno}: not two numbers: {','.join(cells)!r}")
    raise ValueError(
        f"{where} line {lineno}: unknown header {','.join(cells)!r} "
        "(expected i,j or row,col or x,y)"
    )


def save_array(path, array) -> None:
    """Write an array as ``.npy`` atomically."""
    with atomic_write(path, suffix=".npy") as tmp:
        np.save(tmp, np.asarray(array))


def refuse_overwrite(inputs, outputs) -> None:
    """Raise ValueError if an output path is one of the input files."""
    ins = {Path(p).resolve(): p for p in inputs if p}
    for o in outputs:
        if Path(o).resolve() in ins:
            raise ValueError(
                f"output {str(o)!r} would overwrite the input {ins[Path(o).resolve()]!r}"
            )


# --------------------------------------------------------------------------- meshes
def meshio_format(path) -> str:
    """The meshio file format :func:`write_mesh` uses for ``path``, from its extension.

    ``.msh`` is written as gmsh 2.2 (``"gmsh22"``), which more readers take
    than gmsh 4; any other extension maps to meshio's first format for it.

    Raises
    ------
    ValueError
        An extension meshio does not know (the message names the path).

    Examples
    --------
    >>> from anigeo.io import meshio_format
    >>> meshio_format("out/mesh.vtu"), meshio_format("mesh.MSH")
    ('vtu', 'gmsh22')
    """
    import meshio

    path = Path(path)
    ext = path.suffix.lower()
    if ext == ".msh":
        return "gmsh22"
    fmts = meshio.extension_to_filetypes.get(ext)
    if not fmts:
        raise ValueError(f"unknown mesh file extension {ext!r} for {str(path)!r}")
    return fmts[0]


def _image_xy(points: np.ndarray, n0: int, spacing: float) -> np.ndarray:
    # (i, j) -> (x, y) = (j, n0 - 1 - i) h: the picture the same way up, triangles still ccw
    return np.stack([points[:, 1], (n0 - 1) * spacing - points[:, 0]], axis=1)


def write_mesh(mesh, path, *, curved: bool = False) -> Path:
    """Write a triangle mesh with meshio, atomically (format from the extension).

    Coordinates are ``(x, y, 0)`` with ``(x, y) = (j, n0 - 1 - i) · spacing``,
    so a mesh of a mask image shows the same way up as the image in a mesh
    viewer; this map keeps the triangles counter-clockwise.

    Parameters
    ----------
    mesh : anigeo.Mesh or alike
        Read for ``points`` (N, 2) physical ``(i, j)``, ``triangles`` (M, 3)
        and, when present, ``spacing``, ``shape`` (``(n0, n1)``, for the
        flip) and ``curved_edges``.
    path : str or Path
        ``.vtk``, ``.vtu``, ``.msh``, ``.obj`` ... (see :func:`meshio_format`).
    curved : bool
        Also write the geodesic edge polylines (``mesh.curved_edges``, which
        ``anigeo.mesh(..., curved_edges=True)`` fills) as ``line`` cells.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        An unknown extension, a write meshio refuses, or ``curved=True``
        without curved edges.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> from anigeo.io import write_mesh
    >>> tri = SimpleNamespace(points=np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]),
    ...                       triangles=np.array([[0, 2, 1]]))
    >>> with tempfile.TemporaryDirectory() as d:
    ...     out = write_mesh(tri, pathlib.Path(d) / "tri.vtu")
    ...     print(out.name, out.stat().st_size > 0)
    tri.vtu True
    """
    import meshio

    path = Path(path)
    fmt = meshio_format(path)  # before any work: a bad extension fails first
    h = float(getattr(mesh, "spacing", 1.0))
    shape = getattr(mesh, "shape", None)
    n0 = shape[0] if shape is not None else 1
    xy = _image_xy(np.asarray(mesh.points, dtype=np.float64), n0, h)
    pts = np.column_stack([xy, np.zeros(len(xy))])
    cells = [("triangle", np.asarray(mesh.triangles).astype(np.int64))]
    if curved:
        curved_edges = getattr(mesh, "curved_edges", None)
        if not curved_edges:
            raise ValueError("curved=True needs a mesh built with curved_edges=True")
        extra, lines = [], []
        base = len(pts)
        for poly in curved_edges.values():
            poly = np.asarray(poly)
            if len(poly) < 2:
                continue
            q = _image_xy(poly, n0, h)
            idx = base + np.arange(len(q))
            extra.append(q)
            lines.append(np.stack([idx[:-1], idx[1:]], axis=1))
            base += len(q)
        if extra:
            e = np.concatenate(extra)
            pts = np.vstack([pts, np.column_stack([e, np.zeros(len(e))])])
            cells.append(("line", np.concatenate(lines).astype(np.int64)))
    m = meshio.Mesh(pts, cells)
    try:
        with atomic_write(path) as tmp:
            meshio.write(tmp, m, file_format=fmt)
    except (KeyError, meshio.WriteError) as exc:
        raise ValueError(f"cannot write mesh to {str(path)!r}: {exc}") from None
    return path
