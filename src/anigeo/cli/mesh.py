"""``anigeo mesh``: anisotropic triangle mesh of a mask image or polygons (paper §4)."""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

from ..io import OutputSet, load_image, load_metric, meshio_format
from ..metric import Metric
from .core import overwrite_option, show_progress


def load_domain(path: str, spacing: float):
    """A Domain from a mask image (nonzero = inside) or a polygon JSON file.

    The JSON holds ``{"shape": [n0, n1], "rings": [[[i, j], ...], ...]}`` with
    optional ``"spacing"`` (overrides ``--spacing``) and ``"smooth"`` (indices of
    rings standing for smooth curves); ring vertices are physical ``(i, j)``.
    """
    from ..meshing.domain import Domain

    p = Path(path)
    if not p.is_file():
        raise ValueError(f"DOMAIN file {path!r} does not exist")
    if p.suffix.lower() == ".json":
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ValueError(f"DOMAIN {path!r} is not valid JSON: {exc}") from None
        if not isinstance(data, dict) or "rings" not in data or "shape" not in data:
            raise ValueError(f"DOMAIN {path!r} must be a JSON object with 'shape' and 'rings'")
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
}


def build_metric(spec: str, domain, spacing: float, medial=None) -> Metric:
    """The metric of ``--metric SPEC``; ``medial`` holds the medial options given."""
    medial = {k: v for k, v in (medial or {}).items() if v is not None}
    if medial and spec != "medial":
        names = ", ".join(o for o, a in MEDIAL_OPTIONS.items() if a in medial)
        raise ValueError(f"{names} only apply to --metric medial, got --metric {spec!r}")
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
    if spec.lower().endswith(".npz"):
        m = load_metric(spec)
        if m.shape != domain.shape:
            raise ValueError(f"--metric {spec!r} has shape {m.shape}, the domain {domain.shape}")
        return m
    raise ValueError(f"--metric must be uniform, image:PATH, medial or FILE.npz, got {spec!r}")


def parse_size(text):
    if text is None or text == "unit":
        return text
    try:
        v = float(text)
    except ValueError:
        raise ValueError(f"--size must be a positive number or 'unit', got {text!r}") from None
    if not v > 0:
        raise ValueError(f"--size must be a positive number or 'unit', got {text!r}")
    return v


@click.command("mesh")
@click.argument("domain_path", metavar="DOMAIN", type=click.Path())
@click.option(
    "--metric",
    "metric_spec",
    default="uniform",
    show_default=True,
    help="uniform | image:PATH | medial | FILE.npz",
)
@click.option(
    "--aspect",
    type=float,
    default=None,
    help="--metric medial: length ratio along / across the axis, >= 1 (default 3).",
)
@click.option(
    "--across",
    type=float,
    default=None,
    help="--metric medial: unit lengths across the local width (default 4).",
)
@click.option(
    "--min-size",
    "min_size",
    type=float,
    default=None,
    help="--metric medial: floor of the unit length across, physical units (default 1).",
)
@click.option(
    "--scale-axis",
    "scale_axis",
    type=float,
    default=None,
    help="--metric medial: scale-axis factor s >= 1; a medial ball gives way to a "
    "larger one whose centre is less than s times the radius gap away, so raster "
    "steps and noise do not set the size (default 1.35; 1: plain medial axis).",
)
@click.option("--rho", type=float, default=None, help="Quality bound ρ* (default √2).")
@click.option("--size", "size", default=None, help="Target metric edge length, or 'unit'.")
@click.option("--spacing", default=1.0, show_default=True, help="Physical size of a pixel.")
@click.option("--max-points", default=20000, show_default=True, help="Cap on the points.")
@click.option(
    "--time-limit", default=600.0, show_default=True, help="Refinement budget in seconds."
)
@click.option(
    "--smooth",
    type=int,
    default=None,
    help="Optimisation iterations after the refinement (default 8 with --size, else 0).",
)
@click.option(
    "--boundary-tol",
    "boundary_tol",
    type=float,
    default=1.0,
    show_default=True,
    help="Largest distance of a boundary chord from its curve, pixels (0: off).",
)
@click.option(
    "--out", "out", required=True, type=click.Path(), help="Mesh file (.vtk .vtu .msh .obj ...)."
)
@click.option(
    "--msh-version",
    "msh_version",
    type=click.Choice(["2.2", "4.1"]),
    default="2.2",
    show_default=True,
    help="gmsh file version of a .msh --out.",
)
@overwrite_option
def mesh_cmd(
    domain_path,
    metric_spec,
    aspect,
    across,
    min_size,
    scale_axis,
    rho,
    size,
    spacing,
    max_points,
    time_limit,
    smooth,
    boundary_tol,
    out,
    msh_version,
    overwrite,
):
    """Anisotropic triangle mesh of DOMAIN (mask image or polygon JSON).

    Writes the mesh (format from --out's extension, image the same way up;
    in .msh, .vtk and .vtu boundary edges tagged per curve and triangles per
    component) and a PNG picture beside it, named after it (mesh.vtk ->
    mesh.vtk.png); the two appear together or not at all.
    """
    import warnings

    from ..meshing import mesh as run_mesh
    from ..meshing import mesh_quality
    from ..plot import mesh as plot_mesh
    from ..plot import save_figure

    size = parse_size(size)
    if smooth is not None and smooth < 0:
        raise ValueError(f"--smooth must be >= 0 iterations, got {smooth}")
    if not boundary_tol >= 0:
        raise ValueError(f"--boundary-tol must be >= 0 pixels (0: off), got {boundary_tol}")
    if size is None and rho is None and metric_spec != "uniform":
        size = "unit"  # designed metrics ask for unit edges
    out = Path(out)
    meshio_format(out)  # fail on a bad extension before the work
    png_path = out.with_name(out.name + ".png")
    outs = OutputSet(
        [out, png_path],
        inputs=[domain_path, metric_spec.split(":", 1)[-1]],
        overwrite=overwrite,
    )
    with outs:
        domain = load_domain(domain_path, spacing)
        medial = dict(aspect=aspect, across=across, min_size=min_size, scale_axis=scale_axis)
        metric = build_metric(metric_spec, domain, domain.spacing, medial)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            m = run_mesh(
                metric,
                domain,
                rho=rho,
                size=size,
                max_points=max_points,
                time_limit=time_limit,
                progress=show_progress(),
                smooth=smooth,
                boundary_tol=None if boundary_tol == 0 else boundary_tol,
            )
        m.write(outs.path(out), msh_version=msh_version)
        from ..plot import subplots

        fig, ax = subplots(figsize=(6, 6 * domain.shape[0] / max(domain.shape[1], 1) + 0.3))
        plot_mesh(
            m, ax, background=domain.mask, title=f"{m.n_points} points, {m.n_triangles} triangles"
        )
        save_figure(fig, outs.path(png_path))
        q = mesh_quality(m, metric)
    for w in caught:
        click.echo(f"warning: {w.message}", err=True)
    click.echo(
        f"wrote {out} and {png_path}: {m.n_points} points, {m.n_triangles} triangles, "
        f"mean Q {q.q_mean:.3f}, min angle {q.angle_min:.1f}° in the metric; "
        f"{m.stats.repair_summary()}"
    )


COMMANDS = [mesh_cmd]
