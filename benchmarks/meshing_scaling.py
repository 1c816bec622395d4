"""Meshing cost against mesh size (issue 12): anigeo and gmsh's BAMG side by side.

Run ``python benchmarks/meshing_scaling.py [--quick] [--scales 1,2,...] [--cases bc]
[--mask 4096] [--grid-budget]``. Each row is one case of ``benchmarks/meshing.py`` (its case
builders and gmsh driver, imported) with every size divided by ``s`` on a grid of
``n = 400 s + 1``, so that an edge keeps its pixel count and the mesh grows
like ``s²``:

- ``b``: the circular field (singular at the centre); "Q out" is the mean Q
  of the triangles whose centroid is farther than ``0.15 / s`` (one long
  edge) from the centre;
- ``c``: the boundary layer ``diag(100, 1/h(y)²)``.

Both meshers run in this process, one after the other, on the same case;
seconds are wall-clock (``time.perf_counter``) around the whole call,
anigeo's domain construction included, after a warm-up that loads numba's
caches. The machine may be shared: for a before/after comparison time one
fixed case with ``farm-bench`` instead.

``--mask N``: the horse silhouette of scikit-image upscaled to an ``N x N``
grid (bilinear, threshold 0.5), meshed at ``size="unit"`` of its
:func:`anigeo.medial_axis_metric`, in a fresh subprocess whose peak memory
is read from ``resource.getrusage`` (``ru_maxrss``); the metric's
construction and the meshing are timed separately.

``--grid-budget``: no meshing; for each case, the share of the raster's
pixels a march would visit on the refiner's uniform grid, on blocks that
each take the coarsest grid their finest edge allows (a quadtree), and on a
grid stretched along the metric (docs/design.md, "Cost").
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import meshing as base  # noqa: E402  (benchmarks/meshing.py: case builders, gmsh driver)

from anigeo import Domain, Metric, mesh, mesh_quality  # noqa: E402

RHO = 1.2  # as benchmarks/meshing.py


def _measures(P, T, case, s):
    from anigeo.meshing.quality import _metric_sampler, _tri_measures

    return _tri_measures(
        np.asarray(P, float),
        np.asarray(T, np.int64),
        _metric_sampler(base.sampler_xy(case, s), 1.0),
    )


def row(case: str, s: int, run_gmsh: bool = True) -> dict:
    n = 400 * s + 1
    ideal = base.ideal_count(case, scale=s)
    P, T, ta, st = base.run_anigeo(case, n, RHO, "unit", scale=s, max_points=200000)
    q = mesh_quality((P, T), base.sampler_xy(case, s))
    _, _, qt = _measures(P, T, case, s)
    qout = qt
    if case == "b":
        c = P[T].mean(axis=1)
        qout = qt[np.hypot(c[:, 0] - 0.5, c[:, 1] - 0.5) > 0.15 / s]
    out = {
        "case": case,
        "s": s,
        "tris": q.n_triangles,
        "ideal": ideal,
        "q": q.q_mean,
        "q_out": float(qout.mean()),
        "p5": q.angle_p5,
        "amin": q.angle_min,
        "sec": ta,
        "stop": st.stop,
    }
    if run_gmsh:
        G, GT, tg = base.run_gmsh(case, scale=s)
        out.update(
            g_tris=len(GT), g_sec=tg, g_q=mesh_quality((G, GT), base.sampler_xy(case, s)).q_mean
        )
    return out


def horse_mask(n: int) -> np.ndarray:
    import skimage.data as data
    import skimage.transform as tr

    m = (~data.horse()).astype(float)
    m = np.pad(m, 4)
    k = (n - 8) / max(m.shape)
    up = tr.resize(m, (round(m.shape[0] * k), round(m.shape[1] * k)), order=1, anti_aliasing=False)
    out = np.zeros((n, n), dtype=bool)
    out[4 : 4 + up.shape[0], 4 : 4 + up.shape[1]] = up >= 0.5
    return out


def mask_child(n: int, phase: str, path: str) -> None:
    """Runs in a fresh subprocess: one phase, its figures as one JSON line on stdout.

    ``metric``: build the medial metric of the mask and save it to ``path``;
    ``mesh``: load it, warm numba's caches on a small mesh, then mesh the mask.
    """
    import anigeo

    mask = horse_mask(n)
    out = {"n": n, "pixels": int(mask.sum())}
    if phase == "metric":
        t0 = time.perf_counter()
        metric = anigeo.medial_axis_metric(mask)
        out["sec"] = time.perf_counter() - t0
        np.savez(path, h00=metric.h00, h01=metric.h01, h11=metric.h11)
    else:
        d = np.load(path)
        metric = Metric(np.stack([d["h00"], d["h01"], d["h11"]], axis=-1))
        del d
        _warm()
        t0 = time.perf_counter()
        m = mesh(metric, mask, size="unit", max_points=500000, time_limit=None)
        out["sec"] = time.perf_counter() - t0
        q = mesh_quality(m, metric)
        det = metric.h00 * metric.h11 - metric.h01**2
        out["ideal"] = float(np.sqrt(np.maximum(det, 0))[mask].sum() / (math.sqrt(3) / 4))
        out.update(tris=m.n_triangles, q=q.q_mean, p5=q.angle_p5, amin=q.angle_min)
        out["stop"] = m.stats.stop
    out["peak_gib"] = _peak_gib()
    print(json.dumps(out))


def _peak_gib() -> float:
    """This process's peak resident memory, GiB.

    ``VmHWM`` of ``/proc/self/status`` where there is one: Linux keeps
    ``ru_maxrss`` across ``execve``, so a child forked from a parent that
    had grown to 2 GiB (after the s = 8 rows) reported 2 GiB whatever it did.
    """
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 2**20  # KiB -> GiB
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20


def run_mask(n: int) -> None:
    """The mask row: metric and mesh each in a fresh process (time and peak memory apiece)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "metric.npz")
        res = {}
        for phase in ("metric", "mesh"):
            cmd = [sys.executable, os.path.abspath(__file__), "--mask-child", str(n), phase, path]
            run = subprocess.run(cmd, capture_output=True, text=True, check=False)
            if run.returncode != 0:
                print(f"mask {n}: {phase} child failed\n{run.stderr[-2000:]}")
                return
            res[phase] = json.loads(run.stdout.strip().splitlines()[-1])
    a, b = res["metric"], res["mesh"]
    print(
        f"\nhorse mask {n}² ({a['pixels']} px inside), medial metric, size='unit': "
        f"{b['tris']} triangles ({b['tris'] / b['ideal']:.2f} ideal), Q {b['q']:.3f}, "
        f"p5 {b['p5']:.1f}, min {b['amin']:.1f}, stop {b['stop']}\n"
        f"  medial_axis_metric: {a['sec']:.1f} s, peak RSS {a['peak_gib']:.2f} GiB; "
        f"mesh: {b['sec']:.1f} s, peak RSS {b['peak_gib']:.2f} GiB "
        "(wall; each a fresh process, the mesh after a warm-up that loads numba's caches)"
    )


def grid_budget(case: str, s: int = 2, blocks=(16, 64)) -> dict:
    """Pixels a grid that follows the metric would march, as a share of the raster.

    For the case at scale ``s`` (grid ``400 s + 1``): the refiner's uniform
    grid (:func:`anigeo.meshing.coarse.grid_factor`, every ``k``-th pixel,
    share ``1 / k²``); blocks of ``T x T`` raster pixels each at the
    coarsest power-of-two factor that keeps ``PX_PER_EDGE`` coarse pixels on
    the block's shortest edge (an isotropic quadtree, interfaces free); and a
    grid stretched along the metric, ``⌊e_min / 5⌋ ⌊e_max / 5⌋`` raster pixels
    per grid point with ``e_min, e_max`` the edge's pixel lengths along the
    two eigen-directions (the share no axis-aligned grid beats).
    """
    from anigeo.meshing.coarse import PX_PER_EDGE, grid_factor

    n = 400 * s + 1
    x = np.linspace(0.0, 1.0, n)
    X, Y = np.meshgrid(x, x)  # x = j h, y = i h, as base.run_anigeo
    a, b, c = base.metric_xy(case, X, Y, scale=s)
    root = np.sqrt(0.25 * (a - c) ** 2 + b * b)
    px = 1.0 / (n - 1)
    e_min = 1.0 / (px * np.sqrt(0.5 * (a + c) + root))
    e_max = 1.0 / (px * np.sqrt(np.maximum(0.5 * (a + c) - root, 1e-300)))
    m = Metric(np.stack([c, b, a], axis=-1))
    k = grid_factor(m, np.ones((n, n), bool), 1.0, px)
    out = {"uniform": 1.0 / k**2}
    for t in blocks:
        q = n // t
        e = e_min[: q * t, : q * t].reshape(q, t, q, t).min(axis=(1, 3))
        f = 2.0 ** np.floor(np.log2(np.maximum(e / PX_PER_EDGE, 1.0)))
        out[f"blocks {t}"] = float(np.mean(1.0 / f**2))
    kk = np.maximum(1, np.floor(e_min / PX_PER_EDGE)) * np.maximum(1, np.floor(e_max / PX_PER_EDGE))
    out["stretched"] = float(np.mean(1.0 / kk))
    return out


def _warm():
    warm = Domain.from_polygons([[(0, 0), (0, 1), (1, 1), (1, 0)]], (41, 41), spacing=1 / 40)
    mesh(Metric.constant(np.eye(2) * 16, (41, 41)), warm, size="unit")
    import scipy.spatial  # noqa: F401  (the mesh repair's first import)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="s <= 4 only")
    ap.add_argument("--scales", default=None, help="comma-separated s (default 1..8)")
    ap.add_argument("--cases", default="bc")
    ap.add_argument("--mask", type=int, default=4096, help="mask grid side (0: skip)")
    ap.add_argument("--no-gmsh", action="store_true")
    ap.add_argument(
        "--grid-budget",
        action="store_true",
        help="print the pixels a metric-following grid would march (no meshing) and exit",
    )
    ap.add_argument("--mask-child", nargs=3, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.mask_child:
        n, phase, path = args.mask_child
        mask_child(int(n), phase, path)
        return
    if args.grid_budget:
        for case in args.cases:
            shares = ", ".join(f"{k} {v:.3f}" for k, v in grid_budget(case).items())
            print(f"{case}: share of the raster's pixels marched: {shares}")
        return
    if args.scales:
        scales = [int(v) for v in args.scales.split(",")]
    else:
        scales = list(range(1, 5 if args.quick else 9))
    _warm()
    print(
        f"rho*={RHO}, size='unit', grid n = 400 s + 1; wall-clock seconds, both meshers "
        "in this process; Q out: mean Q farther than 0.15/s from the centre (case b)"
    )
    hdr = (
        f"{'case':4} {'s':>2} {'tris':>6} {'/ideal':>6} {'Qmean':>6} {'Q out':>6} {'p5':>5} "
        f"{'min':>5} {'sec':>7} {'g tris':>6} {'g Q':>6} {'g sec':>6} {'ratio':>6} "
        f"{'s/1k tri':>8} stop"
    )
    print(hdr, flush=True)
    rows = []
    for case in args.cases:
        for s in scales:
            r = row(case, s, not args.no_gmsh)
            rows.append(r)
            g = (
                f"{r['g_tris']:6d} {r['g_q']:6.3f} {r['g_sec']:6.2f} {r['sec'] / r['g_sec']:6.2f}"
                if "g_sec" in r
                else f"{'-':>6} {'-':>6} {'-':>6} {'-':>6}"
            )
            print(
                f"{case:4} {s:2d} {r['tris']:6d} {r['tris'] / r['ideal']:6.2f} {r['q']:6.3f} "
                f"{r['q_out']:6.3f} {r['p5']:5.1f} {r['amin']:5.1f} {r['sec']:7.2f} {g} "
                f"{1000 * r['sec'] / r['tris']:8.3f} {r['stop']}",
                flush=True,
            )
    for case in args.cases:
        per = {r["s"]: r["sec"] / r["tris"] for r in rows if r["case"] == case}
        if 2 in per and max(per) > 2:
            top = max(per)
            print(f"{case}: time per triangle at s={top} / s=2 = {per[top] / per[2]:.2f}")
    if args.mask:
        run_mask(args.mask)


if __name__ == "__main__":
    main()
