"""The task of ``anigeo group``: perceptual grouping of points on one image (paper §3).

See docs/design.md, "Tasks and batches".
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from ..grouping.grouping import STOP_RATIO
from ..io import OutputSet, load_image, load_metric, read_points_csv
from .common import Steps, TaskResult, plural, recorded_warnings, wrote

METHODS = ("anisotropic", "isotropic", "euclidean")


def stop_ratio_value(value):
    """``--stop-ratio``: a number, or ``"none"`` / None for Table 1 exactly."""
    if value is None or (isinstance(value, str) and value.strip().lower() == "none"):
        return None
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"--stop-ratio must be a number or 'none', got {value!r}") from None


def check_group(
    *, points_file=None, auto=False, metric="anisotropic", stop_ratio=None, dpi=None, **_
) -> None:
    """Everything :func:`run_group` can check before reading an image.

    Examples
    --------
    >>> from anigeo.tasks.group import check_group
    >>> check_group(auto=True, metric="isotropic")
    >>> check_group(auto=True, metric="curvy")
    Traceback (most recent call last):
    ...
    ValueError: --metric must be anisotropic, isotropic, euclidean or a .npz file, got 'curvy'
    """
    if bool(points_file) == bool(auto):
        raise ValueError("give exactly one of --points FILE or --auto")
    if not (metric in METHODS or str(metric).lower().endswith(".npz")):
        raise ValueError(
            f"--metric must be anisotropic, isotropic, euclidean or a .npz file, got {metric!r}"
        )
    stop_ratio_value(stop_ratio)
    if dpi is not None and not 10 <= dpi <= 2400:
        raise ValueError(f"--dpi must lie in [10, 2400], got {dpi}")
    if points_file:
        read_points_csv(points_file, "--points")


def run_group(
    image_path,
    outputs: dict,
    *,
    points_file=None,
    auto: bool = False,
    metric: str = "anisotropic",
    sigma: float = 1.5,
    sigma_grad: float = 1.5,
    eps: float = 0.05,
    eta: float = 0.005,
    iso_floor: float = 0.05,
    threshold: float | None = None,
    stop_ratio: float | str | None = STOP_RATIO,
    dpi: int | None = None,
    invert: bool = False,
    overwrite: bool = False,
    progress: bool = False,
) -> TaskResult:
    r"""Link points into curves along an image's fragments (``anigeo group``).

    Parameters
    ----------
    image_path : str or Path
        Gray image of sparse, broken curves.
    outputs : dict
        By role: ``"svg"`` (the curves), ``"curves"`` (JSON of
        :meth:`anigeo.Grouping.to_dict` with the image and parameters) and
        ``"picture"`` (PNG overlay); any subset.
    points_file : str or Path, optional
        Points file (i,j / row,col / x,y); or
    auto : bool
        the end points of the image's fragments (:func:`anigeo.fragment_endpoints`).
    metric : str
        ``"anisotropic"``, ``"isotropic"``, ``"euclidean"`` or a metric ``.npz``
        of the image's shape.
    sigma, sigma_grad, eps, eta, iso_floor, stop_ratio
        As for :func:`anigeo.group` (``stop_ratio``: also ``"none"``, like
        None, for Table 1 exactly).
    dpi : int, optional
        The picture at image size x dpi/100 (10 to 2400; default 800 px or
        more on the longer side).
    threshold, invert
        ``auto``: as for :func:`anigeo.fragment_endpoints`, which also gives the
        fragments (each fragment's two ends are linked).
    overwrite, progress
        Replace existing outputs; show a step bar (after one second).

    Returns
    -------
    TaskResult
        ``figures``: ``points``, ``curves``, ``closed`` (closed curves),
        ``isolated`` (points on no curve), ``method``.

    Examples
    --------
    >>> import tempfile, pathlib, json
    >>> import numpy as np
    >>> from anigeo.tasks import run_group
    >>> image = np.zeros((30, 30))
    >>> image[8, 3:27] = image[21, 3:27] = 1.0
    >>> with tempfile.TemporaryDirectory() as d:
    ...     np.save(f"{d}/lines.npy", image)
    ...     _ = pathlib.Path(d, "p.csv").write_text("8,4\n8,12\n8,20\n21,8\n21,16\n21,24\n")
    ...     r = run_group(f"{d}/lines.npy", {"curves": pathlib.Path(d, "c.json")},
    ...                   points_file=f"{d}/p.csv", stop_ratio=3)
    >>> r.figures["curves"], r.figures["closed"], r.figures["isolated"]
    (2, 0, 0)
    """
    from ..grouping.grouping import fragment_endpoints, group

    check_group(points_file=points_file, auto=auto, metric=metric, stop_ratio=stop_ratio, dpi=dpi)
    stop_ratio = stop_ratio_value(stop_ratio)
    paths = {role: Path(p) for role, p in outputs.items()}
    is_npz = metric not in METHODS
    outs = OutputSet(
        paths.values(),
        inputs=[image_path, points_file, metric if is_npz else None],
        overwrite=overwrite,
    )
    names = ["reading", "metric", "marching", "paths", "drawing"]
    with recorded_warnings() as caught, Steps("anigeo group", names, progress) as step, outs:
        step("reading")
        img = load_image(image_path, as_gray=True)
        colour = load_image(image_path, as_gray=False)
        if colour.ndim == 3 and np.ptp(colour, axis=2).max() > 1e-3:
            warnings.warn(
                f"{image_path} is a colour image: grouped on its gray levels", stacklevel=1
            )
        fragments = None
        if auto:
            pts, fragments = fragment_endpoints(img, threshold=threshold, invert=invert, pairs=True)
            if pts.shape[0] < 2:
                raise ValueError(
                    f"--auto found {plural(pts.shape[0], 'fragment end point')} in "
                    f"{str(image_path)!r}; need two (try --threshold or --invert, or give --points)"
                )
        else:
            pts = read_points_csv(points_file, "--points")
        metric_arg = metric
        if is_npz:
            metric_arg = load_metric(metric)
            if metric_arg.shape != img.shape:
                raise ValueError(f"--metric has shape {metric_arg.shape}, the image {img.shape}")
        g = group(
            img,
            pts,
            metric=metric_arg,
            fragments=fragments,
            sigma=sigma,
            sigma_grad=sigma_grad,
            eps=eps,
            eta=eta,
            iso_floor=iso_floor,
            stop_ratio=stop_ratio,
            on_step=step,
        )
        n_closed = sum(c.closed for c in g.curves)
        n_gaps = len(g.gap_fills()) if fragments is not None else None
        step("drawing")
        if "svg" in paths:
            from ..plot.grouping import grouping_svg

            outs.path(paths["svg"]).write_text(grouping_svg(g, img.shape))
        if "curves" in paths:
            data = g.to_dict()
            data["image"] = str(image_path)
            data["shape"] = list(img.shape)
            data["parameters"] = {
                "sigma": sigma,
                "sigma_grad": sigma_grad,
                "eps": eps,
                "eta": eta,
                "epsilon": iso_floor,
                "stop_ratio": stop_ratio,
            }
            outs.path(paths["curves"]).write_text(json.dumps(data, indent=1))
        if "picture" in paths:
            from ..plot import save_figure
            from ..plot.grouping import grouping_figure

            gaps = "" if n_gaps is None else f", {plural(n_gaps, 'gap-fill')} dashed"
            title = (
                f"{g.method}: {plural(len(g.curves), 'curve')} ({n_closed} closed), "
                f"{plural(g.n_points, 'point')}{gaps}"
            )
            fig, fig_dpi = grouping_figure(g, img, dpi=dpi, title=title)
            save_figure(fig, outs.path(paths["picture"]), dpi=fig_dpi, tight=False)
    figures = {
        "method": g.method,
        "points": int(g.n_points),
        "curves": len(g.curves),
        "closed": int(n_closed),
        "isolated": int(np.asarray(g.isolated).size),
        "gap_fills": n_gaps,
    }
    iso = figures["isolated"]
    message = (
        f"{wrote(paths.values())}: {plural(figures['curves'], 'curve')} "
        f"({n_closed} closed) through {plural(figures['points'], 'point')}"
        + (f", {plural(iso, 'point')} on no curve" if iso else ", every point on a curve")
        + ("" if n_gaps is None else f", {plural(n_gaps, 'gap-fill')}")
    )
    return TaskResult([str(p) for p in paths.values()], figures, message, caught)
