"""Reading inputs and writing outputs safely (images, metrics, points, arrays).

Every writer goes through :func:`atomic_write`, so an interrupted or failed
command never leaves a half-written file behind.
"""

from __future__ import annotations

import contextlib
import csv
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from .metric import Metric

__all__ = [
    "atomic_write",
    "load_image",
    "load_metric",
    "save_metric",
    "read_points_csv",
    "parse_point",
    "save_array",
    "refuse_overwrite",
]


@contextlib.contextmanager
def atomic_write(path, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; move it onto ``path`` on success.

    The temporary file keeps the target's extension (``suffix``), so that
    writers which pick the format from the name (matplotlib, meshio, numpy)
    behave as for the final path. On any exception the temporary file is
    removed and ``path`` is left untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    sfx = path.suffix if suffix is None else suffix
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".part{sfx}", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        # mkstemp makes the file private (0600); give it the usual mode
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp_path, 0o666 & ~umask)
        os.replace(tmp_path, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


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
        img = np.load(path, allow_pickle=False)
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
        data = np.load(path, allow_pickle=False)
    except Exception as exc:  # noqa: BLE001
        raise ValueError(f"cannot read metric file {str(path)!r}: {exc}") from None
    with data:
        keys = set(data.files)
        if "H" in keys:
            return Metric(data["H"])
        if {"H00", "H01", "H11"} <= keys:
            return Metric(np.stack([data["H00"], data["H01"], data["H11"]], axis=-1))
    raise ValueError(
        f"metric file {str(path)!r} must hold 'H' or 'H00', 'H01', 'H11'; found {sorted(keys)}"
    )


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


def read_points_csv(path, name: str = "points") -> np.ndarray:
    """Read ``(i, j)`` points from a CSV file: two numeric columns, optional header line."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{name} file {str(path)!r} does not exist")
    rows = []
    with open(path, newline="") as fh:
        for lineno, row in enumerate(csv.reader(fh), start=1):
            cells = [c.strip() for c in row if c.strip() != ""]
            if not cells or cells[0].startswith("#"):
                continue
            try:
                vals = [float(c) for c in cells[:2]]
            except ValueError:
                if lineno == 1 and not rows:
                    continue  # header
                raise ValueError(f"{name} file {str(path)!r} line {lineno}: not numbers") from None
            if len(vals) != 2:
                raise ValueError(f"{name} file {str(path)!r} line {lineno}: need two columns i,j")
            rows.append(vals)
    if not rows:
        raise ValueError(f"{name} file {str(path)!r} holds no point")
    return np.array(rows, dtype=np.float64)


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
