"""The tasks of ``anigeo distance`` and ``anigeo voronoi``: a metric and seeds in, maps out.

See docs/design.md, "Tasks and batches".
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .._validate import grid_spacing
from ..io import OutputSet, load_image, load_metric, parse_point, read_points_csv
from ..marching.propagation import fast_marching
from ..metric import Metric, isotropic_image_metric
from .common import Steps, TaskResult, plural, recorded_warnings, wrote


def load_metric_input(path, floor: float, invert: bool) -> Metric:
    """A ``.npz`` metric, or an image turned into the isotropic cost metric."""
    if Path(path).suffix.lower() == ".npz":
        return load_metric(path)
    # W = floor + f, with f the gray image rescaled to [0, 1] (1 - f with --invert).
    kind = "bright" if invert else "dark"
    return isotropic_image_metric(load_image(path, as_gray=True), floor=floor, kind=kind)


def gather_seeds(seed=(), seeds_file=None) -> np.ndarray:
    """Seeds from ``--seed I,J`` texts (or number pairs) and a points file, shape (n, 2)."""
    pts = [parse_point(s, "--seed") if isinstance(s, str) else _pair(s) for s in seed]
    if seeds_file:
        pts.extend(map(tuple, read_points_csv(seeds_file, "--seeds")))
    if not pts:
        raise ValueError("give at least one seed with --seed i,j or --seeds FILE.csv")
    return np.array(pts, dtype=float)


def _pair(p) -> tuple[float, float]:
    try:
        i, j = (float(v) for v in p)
    except (TypeError, ValueError):
        raise ValueError(f"--seed must be 'i,j' (two numbers), got {p!r}") from None
    return i, j


def load_metric_and_domain(path, floor: float, invert: bool, domain=None):
    """The metric of ``path`` and the optional mask of the file ``domain`` (nonzero = inside)."""
    metric = load_metric_input(path, floor, invert)
    mask = None
    if domain:
        mask = load_image(domain, as_gray=True) > 0.5
        if mask.shape != metric.shape:
            raise ValueError(f"--domain has shape {mask.shape}, the metric {metric.shape}")
    return metric, mask


def check_metric_options(floor, spacing) -> None:
    """The checks of --floor and --spacing that need no input."""
    if not floor > 0:
        raise ValueError(f"--floor must be > 0, got {floor}")
    try:
        grid_spacing(spacing)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"--spacing: {exc}") from None


def check_distance(*, seed=(), seeds_file=None, floor=0.01, spacing=1.0, **_) -> None:
    """Everything :func:`run_distance` can check before reading an input.

    Examples
    --------
    >>> from anigeo.tasks.distance import check_distance
    >>> check_distance(seed=["3,4"])
    >>> check_distance()
    Traceback (most recent call last):
    ...
    ValueError: give at least one seed with --seed i,j or --seeds FILE.csv
    """
    check_metric_options(floor, spacing)
    gather_seeds(seed, seeds_file)


def run_distance(
    input_path,
    outputs: dict,
    *,
    seed=(),
    seeds_file=None,
    floor: float = 0.01,
    invert: bool = False,
    spacing: float = 1.0,
    domain=None,
    order: int | None = None,
    overwrite: bool = False,
    progress: bool = False,
) -> TaskResult:
    """Geodesic distance map and Voronoi labels of seeds on one input (``anigeo distance``).

    Parameters
    ----------
    input_path : str or Path
        A gray image (the isotropic cost ``W = floor + f``, ``f`` in [0, 1],
        ``1 - f`` with ``invert``) or a metric ``.npz``.
    outputs : dict
        Files to write, by role: ``"distance"`` and ``"labels"`` (``.npy``,
        shape (n0, n1)), ``"arrays"`` (one ``.npz`` holding both) and
        ``"picture"`` (PNG); any subset. Written together or not at all.
    seed : sequence of str or of (i, j)
        Seeds in pixels (``"i,j"`` texts as on the command line, or pairs).
    seeds_file : str or Path, optional
        Points file of more seeds.
    floor, invert, spacing
        As ``--floor``, ``--invert``, ``--spacing``.
    domain : str or Path, optional
        Mask image (nonzero = inside) restricting the propagation.
    order : {1, 2}, optional
        Order of the fast marching scheme (:func:`anigeo.fast_marching`;
        default 2 for one seed, 1 for several).
    overwrite : bool
        Replace existing outputs.
    progress : bool
        Show a step bar (after one second).

    Returns
    -------
    TaskResult
        ``figures``: ``seeds``, ``shape``, ``max_distance`` (physical units,
        largest finite distance), ``unreached`` (pixels).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from anigeo.tasks import run_distance
    >>> with tempfile.TemporaryDirectory() as d:
    ...     np.save(f"{d}/img.npy", np.zeros((20, 30)))
    ...     r = run_distance(f"{d}/img.npy", {"arrays": pathlib.Path(d, "img.npz")}, seed=["5,5"])
    ...     sorted(np.load(f"{d}/img.npz"))
    ['distance', 'labels']
    >>> r.figures["seeds"], r.figures["unreached"], round(r.figures["max_distance"], 3)
    (1, 0, 0.278)
    """
    check_metric_options(floor, spacing)
    if order is not None and (isinstance(order, bool) or order not in (1, 2)):
        raise ValueError(f"--order must be 1 or 2, got {order!r}")
    paths = {role: Path(p) for role, p in outputs.items()}
    outs = OutputSet(paths.values(), inputs=[input_path, seeds_file, domain], overwrite=overwrite)
    names = ["reading", "marching", "drawing"]
    with recorded_warnings() as caught, Steps("anigeo distance", names, progress) as step, outs:
        step("reading")
        metric, mask = load_metric_and_domain(input_path, floor, invert, domain)
        seeds = gather_seeds(seed, seeds_file)
        step("marching")
        prop = fast_marching(metric, seeds, domain=mask, spacing=spacing, order=order)
        if "distance" in paths:
            np.save(outs.path(paths["distance"]), prop.distance)
        if "labels" in paths:
            np.save(outs.path(paths["labels"]), prop.labels)
        if "arrays" in paths:
            np.savez_compressed(
                outs.path(paths["arrays"]), distance=prop.distance, labels=prop.labels
            )
        if "picture" in paths:
            step("drawing")
            from ..plot import distance as plot_distance
            from ..plot import save_figure, subplots

            fig, ax = subplots(figsize=(6, 6))
            title = f"geodesic distance from {plural(prop.n_seeds, 'seed')}"
            plot_distance(prop, ax, levels=12, title=title)
            save_figure(fig, outs.path(paths["picture"]))
    finite = np.isfinite(prop.distance)
    figures = {
        "seeds": int(prop.n_seeds),
        "shape": list(prop.shape),
        "max_distance": float(prop.distance[finite].max()),
        "unreached": int((~finite).sum()),
    }
    unreached = figures["unreached"]
    reach = "every pixel reached" if not unreached else f"{plural(unreached, 'pixel')} unreached"
    message = (
        f"{wrote(paths.values())}: {plural(figures['seeds'], 'seed')}, "
        f"largest distance {figures['max_distance']:.4g}, {reach}"
    )
    return TaskResult([str(p) for p in paths.values()], figures, message, caught)


def check_voronoi(*, seeds_file=None, sample=None, floor=0.01, spacing=1.0, **_) -> None:
    """Everything :func:`run_voronoi` can check before reading an input.

    Examples
    --------
    >>> from anigeo.tasks.distance import check_voronoi
    >>> check_voronoi(sample=0)
    Traceback (most recent call last):
    ...
    ValueError: --sample must be >= 1, got 0
    """
    check_metric_options(floor, spacing)
    if (seeds_file is None) == (sample is None):
        raise ValueError("give exactly one of --seeds FILE or --sample N")
    if sample is not None and sample < 1:
        raise ValueError(f"--sample must be >= 1, got {sample}")
    if seeds_file is not None:
        gather_seeds((), seeds_file)


def planarity_words(d) -> str:
    """Whether the straight Delaunay triangles form a planar triangulation, and if not why."""
    if d.is_planar_triangulation():
        return "drawn straight, the triangles form a valid planar triangulation"
    why = []
    n_over = len(d.overlapping_triangles())
    n_iso = len(d.isolated_seeds())
    if not len(d.triangles):
        why.append("there is no triangle")
    if n_over:
        why.append(f"{plural(n_over, 'pair')} of triangles overlap")
    if n_iso:
        why.append(f"{plural(n_iso, 'seed')} with at most one edge")
    if not why:
        why.append("some triangle sides are not Delaunay edges or are misoriented")
    return "drawn straight, the triangles are not a planar triangulation (" + "; ".join(why) + ")"


def run_voronoi(
    input_path,
    outputs: dict,
    *,
    seeds_file=None,
    sample: int | None = None,
    candidates: str = "pixel",
    floor: float = 0.01,
    invert: bool = False,
    spacing: float = 1.0,
    domain=None,
    straight: bool = False,
    overwrite: bool = False,
    progress: bool = False,
) -> TaskResult:
    """Voronoi cells and Delaunay graph of seeds on one input (``anigeo voronoi``).

    Parameters
    ----------
    input_path : str or Path
        A gray image or a metric ``.npz``, as for :func:`run_distance`.
    outputs : dict
        By role: ``"picture"`` (PNG of cells and edges) and ``"graph"``
        (JSON: seeds, edges and their lengths, triangles, Voronoi vertices).
    seeds_file : str or Path, optional
        Points file of the seeds; or
    sample : int, optional
        this many seeds placed by farthest point sampling.
    candidates : {"pixel", "vertex"}
        ``sample``: insert at the farthest pixel or Voronoi vertex.
    floor, invert, spacing, domain
        As for :func:`run_distance`.
    straight : bool
        Draw the Delaunay edges straight instead of as geodesics.
    overwrite, progress
        As for :func:`run_distance` (the sampling has a bar of its own).

    Returns
    -------
    TaskResult
        ``figures``: ``seeds``, ``edges``, ``triangles``, ``planar`` (the
        straight triangles form a valid planar triangulation),
        ``overlapping_pairs``, ``isolated_seeds``.

    Examples
    --------
    >>> import tempfile, pathlib, json
    >>> import numpy as np
    >>> from anigeo.tasks import run_voronoi
    >>> with tempfile.TemporaryDirectory() as d:
    ...     np.save(f"{d}/img.npy", np.zeros((40, 40)))
    ...     r = run_voronoi(f"{d}/img.npy", {"graph": pathlib.Path(d, "g.json")}, sample=8)
    ...     len(json.loads(pathlib.Path(d, "g.json").read_text())["seeds"])
    8
    >>> r.figures["seeds"], r.figures["planar"]
    (8, True)
    """
    check_voronoi(seeds_file=seeds_file, sample=sample, floor=floor, spacing=spacing)
    from ..voronoi import voronoi_diagram

    paths = {role: Path(p) for role, p in outputs.items()}
    outs = OutputSet(paths.values(), inputs=[input_path, seeds_file, domain], overwrite=overwrite)
    with recorded_warnings() as caught, outs:
        metric, mask = load_metric_and_domain(input_path, floor, invert, domain)
        if sample is not None:
            from ..voronoi.sampling import farthest_point_sampling

            prop = farthest_point_sampling(
                metric,
                sample,
                domain=mask,
                spacing=spacing,
                candidates=candidates,
                progress=progress,
            )
        else:
            seeds = gather_seeds((), seeds_file)
            prop = fast_marching(metric, seeds, domain=mask, spacing=spacing)
        d = voronoi_diagram(prop)
        planar = bool(d.is_planar_triangulation())
        if "picture" in paths:
            from ..plot import save_figure, subplots
            from ..plot.graphs import delaunay_graph

            fig, ax = subplots(figsize=(7, 7 * metric.shape[0] / max(metric.shape[1], 1) + 0.3))
            title = (
                f"{plural(d.n_seeds, 'seed')}, {plural(len(d.edges), 'Delaunay edge')}, "
                f"{plural(len(d.triangles), 'triangle')}"
            )
            delaunay_graph(d, ax, geodesic=not straight, title=title)
            save_figure(fig, outs.path(paths["picture"]))
        if "graph" in paths:
            doc = {
                "shape": list(metric.shape),
                "spacing": float(spacing),
                "seeds": d.seeds.tolist(),
                "edges": d.edges.tolist(),
                "edge_lengths": d.edge_lengths.tolist(),
                "double_points": d.double_points.tolist(),
                "triangles": d.triangles.tolist(),
                "vertices": d.vertices.tolist(),
                "vertex_distances": d.vertex_distances.tolist(),
                "isolated_seeds": d.isolated_seeds().tolist(),
                "overlapping_triangles": d.overlapping_triangles().tolist(),
                "planar_triangulation": planar,
            }
            outs.path(paths["graph"]).write_text(json.dumps(doc, indent=1))
    figures = {
        "seeds": int(d.n_seeds),
        "edges": len(d.edges),
        "triangles": len(d.triangles),
        "planar": planar,
        "overlapping_pairs": len(d.overlapping_triangles()),
        "isolated_seeds": len(d.isolated_seeds()),
    }
    message = (
        f"{wrote(paths.values())}: {plural(figures['seeds'], 'seed')}, "
        f"{plural(figures['edges'], 'Delaunay edge')}, "
        f"{plural(figures['triangles'], 'triangle')}; {planarity_words(d)}"
    )
    return TaskResult([str(p) for p in paths.values()], figures, message, caught)
