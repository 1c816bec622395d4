"""Reading inputs: images, metrics and point lists (and writing metrics).

See docs/design.md, "Input and output".
"""

from __future__ import annotations

import contextlib
import re
from pathlib import Path

import numpy as np

from ..metric import Metric
from .outputs import atomic_write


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

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from anigeo.io import load_image
    >>> with tempfile.TemporaryDirectory() as d:
    ...     np.save(f"{d}/image.npy", np.array([[0, 255], [51, 102]], dtype=np.uint8))
    ...     load_image(f"{d}/image.npy").tolist()  # uint8 divided by 255
    [[0.0, 1.0], [0.2, 0.4]]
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

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from anigeo.io import load_metric
    >>> with tempfile.TemporaryDirectory() as d:
    ...     np.savez(f"{d}/H.npz", H=np.tile([2.0, 0.5, 1.0], (4, 5, 1)))
    ...     H = load_metric(f"{d}/H.npz")
    >>> H.shape, float(H.h00[0, 0]), float(H.h01[0, 0]), float(H.h11[0, 0])
    ((4, 5), 2.0, 0.5, 1.0)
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
    """Write a metric as ``.npz`` with keys ``H00, H01, H11`` (readable by :func:`load_metric`).

    Examples
    --------
    >>> import tempfile
    >>> from anigeo import Metric
    >>> from anigeo.io import load_metric, save_metric
    >>> with tempfile.TemporaryDirectory() as d:
    ...     save_metric(f"{d}/H.npz", Metric.from_eigen(0.0, 4.0, 1.0, (5, 6)))
    ...     H = load_metric(f"{d}/H.npz")
    >>> H.shape, float(H.h00[0, 0]), float(H.h11[0, 0])
    ((5, 6), 4.0, 1.0)
    """
    with atomic_write(path, suffix=".npz") as tmp:
        np.savez_compressed(tmp, H00=metric.h00, H01=metric.h01, H11=metric.h11)


def parse_point(text: str, name: str = "--seed") -> tuple[float, float]:
    """Parse ``"i,j"`` (or ``"i;j"``) into a float pair.

    Examples
    --------
    >>> from anigeo.io import parse_point
    >>> parse_point("12, 30.5"), parse_point("4;7")
    ((12.0, 30.5), (4.0, 7.0))
    >>> parse_point("12", name="--start")
    Traceback (most recent call last):
    ...
    ValueError: --start must be 'i,j' (two numbers), got '12'
    """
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
    r"""Read ``(i, j)`` points from a text file of two columns.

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

    Examples
    --------
    An ``x,y`` header swaps the columns into ``(i, j)``:

    >>> import pathlib, tempfile
    >>> from anigeo.io import read_points_csv
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = pathlib.Path(d, "seeds.csv")
    ...     _ = path.write_text("# two seeds\nx,y\n3,10\n7.5,2\n")
    ...     read_points_csv(path).tolist()
    [[10.0, 3.0], [2.0, 7.5]]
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
