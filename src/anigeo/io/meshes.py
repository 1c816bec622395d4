"""Writing triangle meshes through meshio.

See docs/design.md, "Input and output".
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .outputs import atomic_write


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
