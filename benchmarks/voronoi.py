"""Voronoi / sampling / geodesic benchmark (issue 3).

Farthest point sampling of 2,000 seeds on the rotating field
``θ(i, j) = π j / (n - 1)``, κ = 10 (``Metric.from_eigen(θ, 100, 1)``) at 1024²,
each insertion a local update. Reported in one run, as ratios to one full
fast-marching propagation of the same grid (one seed, stencils cached):

* farthest point sampling, pixel candidates (target ≤ 10x) and vertex
  candidates (diagram kept up to date incrementally after every insertion);
* Voronoi extraction from scratch of the 2,000-seed propagation;
* an incremental diagram update after one more insertion (``add_seed`` +
  ``voronoi()``, snapshot comparison included);
* geodesic extraction per path (descent field computed once, then 200 paths
  from random points), and per Delaunay edge realization.

Usage::

    python benchmarks/voronoi.py [--n 1024] [--count 2000] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from anigeo import Metric, farthest_point_sampling, fast_marching, geodesic, voronoi_diagram
from anigeo.marching.geodesics import descent_field


def _time(fn, repeat=1):
    best = np.inf
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1024)
    ap.add_argument("--count", type=int, default=2000)
    ap.add_argument("--paths", type=int, default=200)
    ap.add_argument("--skip-vertex", action="store_true", help="skip the vertex-candidate run")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    n, count = args.n, args.count
    jj = np.mgrid[0:n, 0:n][1]
    metric = Metric.from_eigen(np.pi * jj / (n - 1), 100.0, 1.0)
    centre = [(n - 1) / 2, (n - 1) / 2]

    # warm-up: compile every kernel, build the stencils once (as in any session)
    small = Metric.from_eigen(np.pi * np.mgrid[0:64, 0:64][1] / 63, 100.0, 1.0)
    for cand in ("pixel", "vertex"):
        p = farthest_point_sampling(small, 20, candidates=cand)
    d = voronoi_diagram(p)
    d.edge_path(*d.edges[0])
    fast_marching(metric, [centre])

    rows = []
    t_full, _ = _time(lambda: fast_marching(metric, [centre]), repeat=2)
    rows.append(("full propagation (1 seed)", t_full, 1.0))
    t_fps, prop = _time(lambda: farthest_point_sampling(metric, count))
    rows.append((f"farthest point sampling, {count} seeds, pixel", t_fps, t_fps / t_full))
    if not args.skip_vertex:
        t_fpv, _ = _time(lambda: farthest_point_sampling(metric, count, candidates="vertex"))
        rows.append((f"farthest point sampling, {count} seeds, vertex", t_fpv, t_fpv / t_full))
    t_vor, d = _time(lambda: voronoi_diagram(prop.copy()), repeat=2)
    rows.append(("Voronoi extraction from scratch", t_vor, t_vor / t_full))
    voronoi_diagram(prop)
    far = prop.max_distance()[1]

    def one_more():
        prop.add_seed(far)
        return voronoi_diagram(prop)

    t_inc, d2 = _time(one_more)
    rows.append(("add_seed + incremental voronoi()", t_inc, t_inc / t_full))
    prop.undo()
    d = voronoi_diagram(prop)
    t_flow, flow = _time(lambda: descent_field(prop))
    rows.append(("descent field (once per state)", t_flow, t_flow / t_full))
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, n - 1, (args.paths, 2))
    t_geo, paths = _time(lambda: [geodesic(prop, x, flow=flow) for x in pts])
    rows.append(("geodesic, per path", t_geo / len(pts), t_geo / len(pts) / t_full))
    sel = d.edges[rng.choice(len(d.edges), size=min(args.paths, len(d.edges)), replace=False)]
    d.edge_path(*sel[0])  # descent field cached in the diagram
    t_edge, _ = _time(lambda: [d.edge_path(i, j) for i, j in sel])
    rows.append(
        ("Delaunay edge realization, per edge", t_edge / len(sel), t_edge / len(sel) / t_full)
    )

    print(f"grid {n}x{n}, rotating field kappa=10, {count} seeds")
    print(
        f"diagram: {len(d.edges)} edges, {len(d.triangles)} triangles, "
        f"{len(d.isolated_seeds())} isolated, {len(d.overlapping_triangles())} overlapping pairs, "
        f"max distance {prop.max_distance()[0]:.4g}; mean path length "
        f"{np.mean([len(p) for p in paths]):.0f} points"
    )
    print(f"{'step':48s} {'time (s)':>10s} {'x full FM':>10s}")
    for name, t, r in rows:
        print(f"{name:48s} {t:10.4g} {r:10.3g}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump([{"step": a, "seconds": b, "ratio": c} for a, b, c in rows], fh, indent=1)


if __name__ == "__main__":
    main()
