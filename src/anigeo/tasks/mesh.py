"""The task of ``anigeo mesh``: an anisotropic triangle mesh of one mask or polygon file.

See docs/design.md, "Tasks and batches".
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..io import OutputSet, load_image, load_metric, meshio_format
from ..metric import Metric
from .common import TaskResult, plural, recorded_warnings, wrote


def load_domain(path, spacing: float):
    """A Domain from a mask image (nonzero = inside) or a polygon JSON file.

    The JSON holds ``{"shape": [n0, n1], "rings": [[[i, j], ...], ...]}`` with
    optional ``"spacing"`` (overrides ``--spacing``) and ``"smooth"`` (indices of
    rings standing for smooth curves); ring vertices are physical ``(i, j)``.
    """
    from ..meshing.domain import Domain

    p = Path(path)
    if not p.is_file():
        raise ValueError(f"DOMAIN file {str(path)!r} does not exist")
    if p.suffix.lower() == ".json":
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ValueError(f"DOMAIN {str(path)!r} is not valid JSON: {exc}") from None
        if not isinstance(data, dict) or "rings" not in data or "shape" not in data:
            raise ValueError(f"DOMAIN {str(path)!r} must be a JSON object with 'shape' and 'rings'")
        h = float(data.get("spacing", spacing))
        return Domain.from_polygons(
            data["rings"], data["shape"], spacing=h, smooth=data.get("smooth", ())
        )
    mask = load_image(p, as_gray=True) > 0.5
    return Domain.from_mask(mask, spacing=spacing)


#: ``anigeo mesh`` options that go to :func:`anigeo.medial_axis_metric`: CLI name -> argument.
MEDIAL_OPTIONS = {
    "--aspect": "aspect",
    "--across": "across",
    "--min-size": "min_size",
    "--scale-axis": "scale_axis",
    "--sagitta": "sagitta",
    "--gradation": "gradation",
}


def build_metric(spec: str, domain, spacing: float, medial=None) -> Metric:
    """The metric of ``--metric SPEC``; ``medial`` holds the medial options given."""
    medial = {k: v for k, v in (medial or {}).items() if v is not None}
    check_metric_spec(spec, medial)
    for off in ("sagitta", "gradation"):  # 0 on the command line: off
        if medial.get(off) == 0:
            medial[off] = None
    if spec == "uniform":
        return Metric.constant(np.eye(2), domain.shape)
    if spec == "medial":
        from ..metric import medial_axis_metric

        try:
            return medial_axis_metric(domain.mask, spacing=spacing, **medial)
        except ValueError as exc:  # name the option, not the argument
            msg = str(exc)
            for opt, arg in MEDIAL_OPTIONS.items():
                if msg.startswith(arg + " "):
                    msg = opt + msg[len(arg) :]
            raise ValueError(msg) from None
    if spec.startswith("image:"):
        img = load_image(spec[len("image:") :], as_gray=True)
        if img.shape != domain.shape:
            raise ValueError(f"--metric image has shape {img.shape}, the domain {domain.shape}")
        from ..metric import image_size_metric

        return image_size_metric(img, spacing=spacing)
    m = load_metric(spec)
    if m.shape != domain.shape:
        raise ValueError(f"--metric {spec!r} has shape {m.shape}, the domain {domain.shape}")
    return m


def check_metric_spec(spec: str, medial: dict) -> None:
    """A known ``--metric`` form, and medial options only with ``--metric medial``."""
    if medial and spec != "medial":
        names = ", ".join(o for o, a in MEDIAL_OPTIONS.items() if a in medial)
        raise ValueError(f"{names} only apply to --metric medial, got --metric {spec!r}")
    known = spec in ("uniform", "medial") or spec.startswith("image:")
    if not (known or spec.lower().endswith(".npz")):
        raise ValueError(f"--metric must be uniform, image:PATH, medial or FILE.npz, got {spec!r}")


def _medial_options(aspect, across, min_size, scale_axis, sagitta, gradation) -> dict:
    """The ``--metric medial`` options by :func:`anigeo.medial_axis_metric` argument."""
    return dict(
        aspect=aspect,
        across=across,
        min_size=min_size,
        scale_axis=scale_axis,
        sagitta=sagitta,
        gradation=gradation,
    )


def parse_boundary_tol(text):
    """``--boundary-tol``: ``"auto"``, a number of pixels > 0, or 0 / None for off.

    Examples
    --------
    >>> from anigeo.tasks.mesh import parse_boundary_tol
    >>> parse_boundary_tol("auto"), parse_boundary_tol("1.5"), parse_boundary_tol(0)
    ('auto', 1.5, None)
    """
    if text is None or text == "auto":
        return text
    try:
        v = float(text)
    except (TypeError, ValueError):
        v = float("nan")
    if not v >= 0:
        raise ValueError(f"--boundary-tol must be 'auto' or >= 0 pixels (0: off), got {text!r}")
    return v or None


def parse_size(text):
    """``--size``: None, ``"unit"`` or a positive number."""
    if text is None or text == "unit":
        return text
    try:
        v = float(text)
    except ValueError:
        raise ValueError(f"--size must be a positive number or 'unit', got {text!r}") from None
    if not v > 0:
        raise ValueError(f"--size must be a positive number or 'unit', got {text!r}")
    return v


def check_mesh(
    *,
    metric="uniform",
    aspect=None,
    across=None,
    min_size=None,
    scale_axis=None,
    sagitta=None,
    gradation=None,
    rho=None,
    size=None,
    max_points=100000,
    time_limit=600.0,
    smooth=None,
    boundary_tol="auto",
    min_across=None,
    **_,
) -> None:
    """Everything :func:`run_mesh` can check before reading a domain.

    Examples
    --------
    >>> from anigeo.tasks.mesh import check_mesh
    >>> check_mesh(metric="medial", aspect=2.0, size="unit")
    >>> check_mesh(metric="uniform", aspect=2.0)
    Traceback (most recent call last):
    ...
    ValueError: --aspect only apply to --metric medial, got --metric 'uniform'
    """
    from ..meshing import MeshOptions

    size = parse_size(size)
    if min_across is not None and not min_across >= 0:
        raise ValueError(f"--min-across must be >= 0 (0: off), got {min_across}")
    if smooth is not None and smooth < 0:
        raise ValueError(f"--smooth must be >= 0 iterations, got {smooth}")
    boundary_tol = parse_boundary_tol(boundary_tol)
    medial = _medial_options(aspect, across, min_size, scale_axis, sagitta, gradation)
    check_metric_spec(metric, {k: v for k, v in medial.items() if v is not None})
    # the mesher's own checks of the rest (rho, max_points, time_limit), named as options
    try:
        MeshOptions(
            rho=rho,
            size=size,
            max_points=max_points,
            time_limit=time_limit,
            smooth=smooth,
            boundary_tol=boundary_tol,
        )
    except (TypeError, ValueError) as exc:
        msg = str(exc)
        for arg in ("rho", "max_points", "time_limit"):
            if msg.startswith(arg + " "):
                msg = "--" + arg.replace("_", "-") + msg[len(arg) :]
        raise ValueError(msg) from None


def run_mesh(
    domain_path,
    outputs: dict,
    *,
    metric: str = "uniform",
    aspect: float | None = None,
    across: float | None = None,
    min_size: float | None = None,
    scale_axis: float | None = None,
    sagitta: float | None = None,
    gradation: float | None = None,
    rho: float | None = None,
    size=None,
    spacing: float = 1.0,
    max_points: int = 100000,
    time_limit: float = 600.0,
    smooth: int | None = None,
    boundary_tol="auto",
    fit_pixels: bool = True,
    min_across: float | None = 4.0,
    msh_version: str = "2.2",
    overwrite: bool = False,
    progress: bool = False,
) -> TaskResult:
    """Anisotropic triangle mesh of one domain file (``anigeo mesh``).

    Parameters
    ----------
    domain_path : str or Path
        Mask image (nonzero = inside) or polygon JSON (:func:`load_domain`).
    outputs : dict
        By role: ``"mesh"`` (format from the suffix, as :meth:`anigeo.Mesh.write`)
        and ``"picture"`` (PNG); any subset, written together or not at all.
    metric : str
        ``"uniform"``, ``"image:PATH"``, ``"medial"`` or a metric ``.npz``.
    aspect, across, min_size, scale_axis, sagitta, gradation
        ``metric="medial"``: as for :func:`anigeo.medial_axis_metric`
        (``sagitta`` or ``gradation`` 0: off).
    rho, size, max_points, time_limit, smooth
        As for :func:`anigeo.mesh`; ``size`` may be a number text or
        ``"unit"``, and designed metrics default to ``"unit"``.
    spacing : float
        Physical size of a pixel.
    boundary_tol : "auto" or float
        Largest distance of a boundary chord from its curve: ``"auto"`` (a
        share of the element size across the curve, as :func:`anigeo.mesh`),
        or pixels (0: off).
    fit_pixels : bool
        As for :func:`anigeo.mesh`: on a mask, boundary points fitted to the
        pixels within the half-pixel band.
    min_across : float or None
        As for :func:`anigeo.mesh` (0 or None: off); the quality figures are
        then taken in the bounded metric, the one meshed.
    msh_version : {"2.2", "4.1"}
        gmsh file version of a ``.msh`` mesh.
    overwrite, progress
        Replace existing outputs; show the refinement's bar (points kept,
        out of ``max_points``).

    Returns
    -------
    TaskResult
        ``figures``: ``points``, ``triangles``, ``mean_q`` and ``min_angle``
        (degrees) in the metric, ``stop`` (why the refinement ended),
        ``repaired_triangles`` (triangles the repair changed), ``repair``
        (:meth:`anigeo.MeshStats.repair_summary`).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from anigeo.tasks import run_mesh
    >>> with tempfile.TemporaryDirectory() as d:
    ...     np.save(f"{d}/square.npy", np.ones((30, 30)))
    ...     r = run_mesh(f"{d}/square.npy", {"mesh": pathlib.Path(d, "sq.vtk")}, size=5)
    >>> r.figures["stop"], r.figures["triangles"] > 10
    ('converged', True)
    """
    from ..meshing import mesh_quality, mesh_with_metric

    size = parse_size(size)
    medial = _medial_options(aspect, across, min_size, scale_axis, sagitta, gradation)
    check_mesh(
        metric=metric,
        **medial,
        rho=rho,
        size=size,
        max_points=max_points,
        time_limit=time_limit,
        smooth=smooth,
        boundary_tol=boundary_tol,
        min_across=min_across,
    )
    across_bound = min_across or None  # 0: off
    if size is None and rho is None and metric != "uniform":
        size = "unit"  # designed metrics ask for unit edges
    paths = {role: Path(p) for role, p in outputs.items()}
    if "mesh" in paths:
        meshio_format(paths["mesh"])  # fail on a bad extension before the work
    outs = OutputSet(
        paths.values(),
        inputs=[domain_path, metric.split(":", 1)[-1]],
        overwrite=overwrite,
    )
    with recorded_warnings() as caught, outs:
        domain = load_domain(domain_path, spacing)
        H = build_metric(metric, domain, domain.spacing, medial)
        # H becomes the metric meshed (width-bounded), in which the figures are taken
        m, H = mesh_with_metric(
            H,
            domain,
            rho=rho,
            size=size,
            max_points=max_points,
            time_limit=time_limit,
            progress=progress,
            smooth=smooth,
            boundary_tol=parse_boundary_tol(boundary_tol),
            fit_pixels=fit_pixels,
            min_across=across_bound,
        )
        if "mesh" in paths:
            m.write(outs.path(paths["mesh"]), msh_version=msh_version)
        if "picture" in paths:
            from ..plot import mesh as plot_mesh
            from ..plot import save_figure, subplots

            fig, ax = subplots(figsize=(6, 6 * domain.shape[0] / max(domain.shape[1], 1) + 0.3))
            title = f"{plural(m.n_points, 'point')}, {plural(m.n_triangles, 'triangle')}"
            plot_mesh(m, ax, background=domain.mask, title=title)
            save_figure(fig, outs.path(paths["picture"]))
        q = mesh_quality(m, H)
    figures = {
        "points": int(m.n_points),
        "triangles": int(m.n_triangles),
        "mean_q": float(q.q_mean),
        "min_angle": float(q.angle_min),
        "stop": m.stats.stop,
        "repaired_triangles": int(m.stats.repaired_triangles) if not m.stats.raw_valid else 0,
        "repair": m.stats.repair_summary(),
    }
    message = (
        f"{wrote(paths.values())}: {plural(m.n_points, 'point')}, "
        f"{plural(m.n_triangles, 'triangle')}, mean quality {q.q_mean:.3f} "
        f"(1 is equilateral) and smallest angle {q.angle_min:.1f}° in the metric; "
        f"{m.stats.repair_summary()}"
    )
    return TaskResult([str(p) for p in paths.values()], figures, message, caught)
