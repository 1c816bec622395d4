"""Writing triangle meshes through meshio.

See docs/design.md, "Input and output".
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .outputs import atomic_write

#: ``msh_version`` values :func:`write_mesh` takes, and the meshio format of each.
MSH_FORMATS = {"2.2": "gmsh22", "4.1": "gmsh"}

#: meshio formats that :func:`write_mesh` writes boundary lines and tags into.
TAGGED_FORMATS = ("gmsh22", "gmsh", "vtk", "vtu")


def meshio_format(path, *, msh_version: str = "2.2") -> str:
    """The meshio file format :func:`write_mesh` uses for ``path``, from its extension.

    ``.msh`` is written as gmsh 2.2 (``"gmsh22"``) by default, which more
    readers take than gmsh 4, or as gmsh 4.1 (``"gmsh"``) with
    ``msh_version="4.1"``; any other extension maps to meshio's first format
    for it (``msh_version`` is then ignored).

    Parameters
    ----------
    path : str or Path
    msh_version : {"2.2", "4.1"}
        The gmsh file version of a ``.msh`` path.

    Raises
    ------
    ValueError
        An extension meshio does not know (the message names the path), or
        another ``msh_version``.

    Examples
    --------
    >>> from anigeo.io import meshio_format
    >>> meshio_format("out/mesh.vtu"), meshio_format("mesh.MSH")
    ('vtu', 'gmsh22')
    >>> meshio_format("mesh.msh", msh_version="4.1")
    'gmsh'
    """
    import meshio

    version = str(msh_version)
    if version not in MSH_FORMATS:
        raise ValueError(f"msh_version must be '2.2' or '4.1', got {msh_version!r}")
    path = Path(path)
    ext = path.suffix.lower()
    if ext == ".msh":
        return MSH_FORMATS[version]
    fmts = meshio.extension_to_filetypes.get(ext)
    if not fmts:
        raise ValueError(f"unknown mesh file extension {ext!r} for {str(path)!r}")
    return fmts[0]


def _image_xy(points: np.ndarray, n0: int, spacing: float) -> np.ndarray:
    # (i, j) -> (x, y) = (j, n0 - 1 - i) h: the picture the same way up, triangles still ccw
    return np.stack([points[:, 1], (n0 - 1) * spacing - points[:, 0]], axis=1)


def _int_array(value, shape_tail, name) -> np.ndarray:
    a = np.asarray(value, dtype=np.int64)
    if a.shape[1:] != shape_tail:
        raise ValueError(f"mesh.{name} has shape {a.shape}")
    return a


def write_mesh(mesh, path, *, curved: bool = False, msh_version: str = "2.2") -> Path:
    """Write a triangle mesh with meshio, atomically (format from the extension).

    Coordinates are ``(x, y, 0)`` with ``(x, y) = (j, n0 - 1 - i) · spacing``,
    so a mesh of a mask image shows the same way up as the image in a mesh
    viewer; this map keeps the triangles counter-clockwise and the boundary
    edges running with the domain on their left.

    What a solver needs is tagged (docs/design.md, "Input and output"):

    - ``.msh`` (gmsh 2.2 or 4.1): the boundary edges as ``line`` cells, those
      of boundary curve ``k`` (:attr:`~anigeo.Mesh.boundary_edge_curves`) with
      physical and elementary tag ``k + 1`` (dimension 1), named
      ``boundary_k``; the triangles of component ``c``
      (:attr:`~anigeo.Mesh.triangle_components`) with tag ``c + 1``
      (dimension 2), named ``domain_c``. In meshio these are the cell data
      ``gmsh:physical`` and ``gmsh:geometrical`` and the ``field_data``
      ``{name: [tag, dim]}``. A 4.1 file has one element block per entity, so
      its triangles are ordered by component (stably), and its nodes grouped
      by entity (boundary nodes on their curve, the others on their
      component).
    - ``.vtk``, ``.vtu``: the same line cells, and two integer cell data
      arrays, ``curve`` (the boundary curve of a line, -1 for a triangle) and
      ``component`` (of a triangle, or of a line's curve); the cells keep the
      mesh's order, lines after triangles.
    - other formats (``.obj`` ...): the triangles only, untagged.

    With ``curved=True`` the geodesic polylines are extra ``line`` cells on
    their own points, tagged ``curve = component = -1`` in VTK and, in
    ``.msh``, physical tag ``K + 1`` (``K`` boundary curves, dimension 1)
    named ``curved_edges``.

    Parameters
    ----------
    mesh : anigeo.Mesh or alike
        Read for ``points`` (N, 2) physical ``(i, j)``, ``triangles`` (M, 3)
        and, when present, ``spacing``, ``shape`` (``(n0, n1)``, for the
        flip), ``boundary_edges`` (B, 2) with ``boundary_edge_curves`` (B,),
        ``triangle_components`` (M,; 0 when absent) and ``curved_edges``.
    path : str or Path
        ``.vtk``, ``.vtu``, ``.msh``, ``.obj`` ... (see :func:`meshio_format`).
    curved : bool
        Also write the geodesic edge polylines (``mesh.curved_edges``, which
        ``anigeo.mesh(..., curved_edges=True)`` fills) as ``line`` cells.
    msh_version : {"2.2", "4.1"}
        gmsh file version of a ``.msh`` path (ignored for other formats).

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        An unknown extension or ``msh_version``, a write meshio refuses, or
        ``curved=True`` without curved edges.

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

    A gmsh 4.1 file of the same triangle with its three boundary edges, read
    back with meshio:

    >>> import meshio
    >>> tri.boundary_edges = np.array([[0, 2], [2, 1], [1, 0]])
    >>> tri.boundary_edge_curves = np.zeros(3, int)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     back = meshio.read(write_mesh(tri, pathlib.Path(d) / "tri.msh", msh_version="4.1"))
    >>> sorted(back.field_data), [c.type for c in back.cells]
    (['boundary_0', 'domain_0'], ['line', 'triangle'])
    >>> [b.tolist() for b in back.cell_data["gmsh:physical"]]
    [[1, 1, 1], [1]]
    """
    import meshio

    path = Path(path)
    fmt = meshio_format(path, msh_version=msh_version)  # before any work: bad input fails first
    h = float(getattr(mesh, "spacing", 1.0))
    shape = getattr(mesh, "shape", None)
    n0 = shape[0] if shape is not None else 1
    xy = _image_xy(np.asarray(mesh.points, dtype=np.float64), n0, h)
    pts = np.column_stack([xy, np.zeros(len(xy))])
    tri = _int_array(mesh.triangles, (3,), "triangles")
    comp = getattr(mesh, "triangle_components", None)
    comp = (
        np.zeros(len(tri), np.int64)
        if comp is None
        else _int_array(comp, (), "triangle_components")
    )
    edges = getattr(mesh, "boundary_edges", None)
    edges = (
        np.empty((0, 2), np.int64) if edges is None else _int_array(edges, (2,), "boundary_edges")
    )
    curves = getattr(mesh, "boundary_edge_curves", None)
    if curves is None:
        curves = np.zeros(len(edges), np.int64)
    curves = _int_array(curves, (), "boundary_edge_curves")
    if len(comp) != len(tri) or len(curves) != len(edges):
        raise ValueError(
            f"mesh has {len(tri)} triangles and {len(comp)} triangle_components, "
            f"{len(edges)} boundary_edges and {len(curves)} boundary_edge_curves"
        )
    polylines = np.empty((0, 2), np.int64)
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
            polylines = np.concatenate(lines).astype(np.int64)
    if fmt in ("gmsh22", "gmsh"):
        m = _gmsh_mesh(meshio, pts, tri, comp, edges, curves, polylines, by_entity=fmt == "gmsh")
    elif fmt in TAGGED_FORMATS:
        m = _vtk_mesh(meshio, pts, tri, comp, edges, curves, polylines)
    else:
        cells = [("triangle", tri)] + ([("line", polylines)] if len(polylines) else [])
        m = meshio.Mesh(pts, cells)
    try:
        with atomic_write(path) as tmp:
            meshio.write(tmp, m, file_format=fmt)
    except (KeyError, meshio.WriteError) as exc:
        raise ValueError(f"cannot write mesh to {str(path)!r}: {exc}") from None
    return path


def _edge_components(tri, comp, edges, n) -> np.ndarray:
    """Component of each boundary edge: that of the triangles at its first point."""
    vcomp = np.full(n, -1, dtype=np.int64)
    vcomp[tri.ravel()] = np.repeat(comp, 3)
    return vcomp[edges[:, 0]] if len(edges) else np.empty(0, np.int64)


def _vtk_mesh(meshio, pts, tri, comp, edges, curves, polylines):
    """Triangles, boundary lines, polylines, with ``curve`` and ``component`` per block."""
    blocks = [("triangle", tri, np.full(len(tri), -1), comp)]
    if len(edges):
        blocks.append(("line", edges, curves, _edge_components(tri, comp, edges, len(pts))))
    if len(polylines):
        minus = np.full(len(polylines), -1)
        blocks.append(("line", polylines, minus, minus))
    return meshio.Mesh(
        pts,
        [(t, c) for t, c, _, _ in blocks],
        cell_data={
            "curve": [np.asarray(k, np.int64) for _, _, k, _ in blocks],
            "component": [np.asarray(k, np.int64) for _, _, _, k in blocks],
        },
    )


def _gmsh_mesh(meshio, pts, tri, comp, edges, curves, polylines, *, by_entity: bool):
    """Cells tagged ``k + 1`` per boundary curve, ``c + 1`` per component, with names.

    ``by_entity`` (gmsh 4.1): one cell block per entity, and every node on an
    entity (``gmsh:dim_tags``), which meshio's 4.1 writer needs.
    """
    n_curves = int(curves.max()) + 1 if len(curves) else 0
    blocks = []  # (cell type, cells, dim, tag)
    groups = {}  # name -> [tag, dim]
    if by_entity:
        for k in np.unique(curves):
            blocks.append(("line", edges[curves == k], 1, int(k) + 1))
    elif len(edges):
        blocks.append(("line", edges, 1, curves + 1))
    for k in np.unique(curves):
        groups[f"boundary_{k}"] = [int(k) + 1, 1]
    if len(polylines):
        blocks.append(("line", polylines, 1, n_curves + 1))
        groups["curved_edges"] = [n_curves + 1, 1]
    if by_entity:
        for c in np.unique(comp):
            blocks.append(("triangle", tri[comp == c], 2, int(c) + 1))
    else:
        blocks.append(("triangle", tri, 2, comp + 1))
    for c in np.unique(comp):
        groups[f"domain_{c}"] = [int(c) + 1, 2]
    tags = [np.broadcast_to(np.asarray(t, np.int64), (len(c),)).copy() for _, c, _, t in blocks]
    point_data = {}
    if by_entity:
        dim_tags = np.zeros((len(pts), 2), dtype=np.int64)
        # Interior nodes on their component's surface, boundary nodes on their curve;
        # a surface with no interior node gets one of its vertices, for its entity to exist.
        for _, cells, dim, tag in reversed(blocks):
            dim_tags[cells.ravel()] = (dim, tag)
        present = {tuple(r) for r in np.unique(dim_tags, axis=0)}
        for _, cells, dim, tag in blocks:
            if (dim, tag) not in present:
                dim_tags[cells[0, 0]] = (dim, tag)
        point_data["gmsh:dim_tags"] = dim_tags
    return meshio.Mesh(
        pts,
        [(t, c) for t, c, _, _ in blocks],
        cell_data={"gmsh:physical": tags, "gmsh:geometrical": [t.copy() for t in tags]},
        field_data={name: np.array(v) for name, v in groups.items()},
        point_data=point_data,
    )
