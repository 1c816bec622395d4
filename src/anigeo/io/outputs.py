"""Writing outputs safely: output sets, one-file atomic writes, arrays.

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
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np


class Terminated(BaseException):
    """Raised in place of the default SIGTERM action while an :class:`OutputSet` is open.

    It derives from ``BaseException``, as ``KeyboardInterrupt`` does, so that
    ``except Exception`` clauses in readers and libraries do not swallow it.

    Examples
    --------
    >>> from anigeo.io import Terminated
    >>> Terminated(15).signum, str(Terminated(15)), issubclass(Terminated, Exception)
    (15, 'terminated by signal 15', False)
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

        Examples
        --------
        >>> import pathlib, tempfile
        >>> from anigeo.io import OutputSet
        >>> with tempfile.TemporaryDirectory() as d:
        ...     out = pathlib.Path(d, "sub", "a.txt")
        ...     with OutputSet([out]) as outs:
        ...         tmp = outs.path(out)  # sub/.a.txt.*.part.txt, sub/ made by the set
        ...         _ = tmp.write_text("done")
        ...     print(tmp.parent == out.parent, tmp.suffix, tmp.exists(), out.read_text())
        True .txt False done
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

        Examples
        --------
        >>> import os, tempfile
        >>> from anigeo.io import OutputSet
        >>> with tempfile.TemporaryDirectory() as d:
        ...     with OutputSet() as outs:
        ...         stage = outs.stage_dir(d)
        ...         _ = [(stage / f"frame{k}.txt").write_text("x") for k in range(2)]
        ...     print(sorted(os.listdir(d)))
        ['frame0.txt', 'frame1.txt']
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

    Examples
    --------
    An error in the block leaves the target as it was:

    >>> import pathlib, tempfile
    >>> from anigeo.io import atomic_write
    >>> with tempfile.TemporaryDirectory() as d:
    ...     target = pathlib.Path(d, "a.txt")
    ...     with atomic_write(target) as tmp:
    ...         _ = tmp.write_text("old")
    ...     try:
    ...         with atomic_write(target) as tmp:
    ...             _ = tmp.write_text("new")
    ...             raise RuntimeError("failed")
    ...     except RuntimeError:
    ...         print(target.read_text(), [p.name for p in target.parent.iterdir()])
    old ['a.txt']
    """
    with OutputSet([path], overwrite=True, signals=False) as outs:
        yield outs.path(path, suffix)


def save_array(path, array) -> None:
    """Write an array as ``.npy`` atomically (see :func:`atomic_write`).

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from anigeo.io import save_array
    >>> with tempfile.TemporaryDirectory() as d:
    ...     save_array(f"{d}/labels.npy", [[0, 1], [1, 1]])
    ...     np.load(f"{d}/labels.npy").tolist()
    [[0, 1], [1, 1]]
    """
    with atomic_write(path, suffix=".npy") as tmp:
        np.save(tmp, np.asarray(array))


def refuse_overwrite(inputs, outputs) -> None:
    """Raise ValueError if an output path is one of the input files (compared resolved).

    Examples
    --------
    >>> from anigeo.io import refuse_overwrite
    >>> refuse_overwrite(["image.png", None], ["out/distance.png", "./image.png"])
    Traceback (most recent call last):
    ...
    ValueError: output './image.png' would overwrite the input 'image.png'
    """
    ins = {Path(p).resolve(): p for p in inputs if p}
    for o in outputs:
        if Path(o).resolve() in ins:
            raise ValueError(
                f"output {str(o)!r} would overwrite the input {ins[Path(o).resolve()]!r}"
            )
