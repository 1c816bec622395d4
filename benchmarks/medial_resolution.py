"""Raster independence of ``medial_axis_metric`` and ``boundary_distance_metric``.

Run ``python benchmarks/medial_resolution.py [--quick] [--no-mesh]``. Each shape
is rasterised at several resolutions with ``spacing = 1 / k`` (the same
physical shape), and for each raster the table prints:

* ``ideal``: the ideal triangle count ``∫ sqrt(det H) dA / (√3/4)`` over the
  domain, physical units, for the medial metric before this change (``R`` from
  the nearest medial-axis pixel, kept here as ``legacy_medial_metric``) and
  after it (the default ``scale_axis``);
* ``floor``: share of the domain's pixels where ``h_across`` sits at
  ``min_size``; the floor is one pixel here (``min_size = spacing``) so that
  spurs show instead of being hidden behind a physical floor;
* ``tri``: triangles of ``anigeo.mesh(H, Domain.from_mask(mask, spacing),
  size="unit")`` with the default ``min_size`` (1 physical unit) and
  ``boundary_tol`` one *native* pixel (``k`` pixels at ``k``x; a bound in
  pixels is a raster dependence of its own), column ``auto`` with the default
  ``boundary_tol="auto"`` (a share of the element size across the wall);
* ``bd``: ideal count of ``boundary_distance_metric(h_min=1, h_max=8,
  growth=0.2)``, isotropic;
* timings of the new metric and of the mesh.

Shapes: the horse (``skimage.data.horse``, bilinear upscaling thresholded at
0.5, and a nearest-neighbour 3x whose staircase is physical), a disk and an
ellipse with a slot drawn at several resolutions, the same with 30 % of the
boundary pixels (inside and outside) flipped at the raster's own scale, and
``skimage.data.coins`` (Otsu, the five largest components), which was not
used to choose ``scale_axis`` (held out). Ratios max/min per family close the
table. The horse at 3x and 5x (grids of 2^20 pixels or more) takes the
metric's coarse path (docs/design.md, "Large masks").
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from scipy import ndimage
from skimage import data, filters, transform
from skimage.morphology import medial_axis

import anigeo
from anigeo.meshing.check import MeshError
from anigeo.metric.shape import (
    _extend_nearest,
    _metric_from_lengths,
    _orientation_tensor,
    _psd,
)
from anigeo.metric.tensor import TensorField

TRI = np.sqrt(3) / 4


def legacy_medial_metric(mask, *, aspect=3.0, across=4.0, sigma=2.0, min_size=1.0, spacing=1.0):
    """The metric before the scale axis: ``R`` of the nearest medial-axis pixel."""
    hmin = min_size / spacing
    padded = np.pad(mask, 1, constant_values=False)
    skel, dist = medial_axis(padded, return_distance=True, rng=0)
    skel, dist = skel[1:-1, 1:-1], dist[1:-1, 1:-1]
    d = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
    t00, t01, t11 = _orientation_tensor(d, max(sigma, 1.0))
    (R,) = _extend_nearest([np.maximum(dist, 0.5)], skel)
    R = ndimage.gaussian_filter(R, sigma, mode="nearest")
    conf = TensorField._from_components(*_psd(t00, t01, t11), "axis tensor")
    h_across = np.maximum(2.0 * R / across, hmin)
    h_along = h_across * (1.0 + (aspect - 1.0) * conf.anisotropy())
    return _metric_from_lengths(conf.orientation(), h_along * spacing, h_across * spacing)


def ideal_count(H, mask, spacing):
    det = np.maximum(H.h00 * H.h11 - H.h01**2, 0.0)
    return float(np.sqrt(det)[mask].sum() * spacing * spacing / TRI)


def floor_share(H, mask, floor):
    lam1, lam2, _ = H.eigen()
    h_across = 1.0 / np.sqrt(np.maximum(lam1, lam2))
    return float(np.mean(h_across[mask] <= floor * (1 + 1e-6)))


# ------------------------------------------------------------------ shapes
def upscale(mask, k, order=1):
    if k == 1:
        return mask
    if order == 0:
        return np.kron(mask, np.ones((k, k), bool))
    return transform.rescale(mask.astype(float), k, order=1) > 0.5


def ellipse(n, slot):
    y, x = (np.mgrid[0:n, 0:n] + 0.5) / n
    a, b = (0.42, 0.25) if slot else (0.4, 0.4)
    m = ((x - 0.5) / a) ** 2 + ((y - 0.5) / b) ** 2 < 1
    if slot:
        m &= ~((np.abs(y - 0.5) < 0.04) & (x > 0.3))
    return m


def noisy(mask, frac=0.3, seed=0):
    """Flip ``frac`` of the pixels on either side of the boundary.

    The largest component is kept and its holes filled, so that the noise
    roughens the boundary without adding specks the mesh would have to follow.
    """
    rng = np.random.default_rng(seed)
    band = (mask ^ ndimage.binary_erosion(mask)) | (ndimage.binary_dilation(mask) ^ mask)
    m = mask ^ (band & (rng.random(mask.shape) < frac))
    lab, _ = ndimage.label(m)
    m = lab == np.argmax(np.bincount(lab.ravel())[1:]) + 1
    return ndimage.binary_fill_holes(m)


def coins():
    img = data.coins()
    m = img > filters.threshold_otsu(img)
    lab, n = ndimage.label(m)
    sizes = np.bincount(lab.ravel())[1:]
    keep = np.argsort(sizes)[::-1][:5] + 1
    return ndimage.binary_fill_holes(np.isin(lab, keep))


def families(quick):
    horse = data.horse() == 0
    ks = (1, 2, 3) if quick else (1, 2, 3, 5)
    fam = {
        "horse": [(f"{k}x", upscale(horse, k), 1.0 / k) for k in ks],
        "horse nearest": [(f"{k}x", upscale(horse, k, 0), 1.0 / k) for k in (1, 3)],
        "horse noisy": [(f"{k}x", noisy(upscale(horse, k)), 1.0 / k) for k in (1, 3)],
    }
    for name, slot in (("disk", False), ("ellipse+slot", True)):
        ns = (60, 180) if quick else (60, 180, 360)
        fam[name] = [(f"{n}²", ellipse(n, slot), 100.0 / n) for n in ns]
        fam[name + " noisy"] = [(f"{n}²", noisy(ellipse(n, slot)), 100.0 / n) for n in ns]
    c = coins()
    kc = (1, 2) if quick else (1, 2, 3)
    fam["coins (held out)"] = [(f"{k}x", upscale(c, k), 1.0 / k) for k in kc]
    return fam


def run_mesh(H, mask, spacing, tol):
    t = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            m = anigeo.mesh(
                H,
                anigeo.Domain.from_mask(mask, spacing=spacing),
                size="unit",
                max_points=100_000,
                time_limit=300.0,
                boundary_tol=tol,
            )
        except MeshError:  # the mesher's own failure, not the metric's
            return "error", time.perf_counter() - t, False
    cap = any("max_points" in str(w.message) or "time" in str(w.message) for w in caught)
    return m.n_triangles, time.perf_counter() - t, cap


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer resolutions")
    ap.add_argument("--no-mesh", action="store_true", help="ideal counts only")
    args = ap.parse_args()
    head = (
        f"{'shape':18s} {'raster':>7s} {'pixels':>9s} | {'legacy':>7s} {'floor':>6s} | "
        f"{'ideal':>6s} {'floor':>6s} {'t_met':>6s} | {'tri':>6s} {'auto':>6s} {'t_mesh':>6s} | "
        f"{'bd':>6s}"
    )
    print(head)
    print("-" * len(head))
    summary = []
    for fam, rows in families(args.quick).items():
        cols = {k: [] for k in ("legacy", "ideal", "tri", "tri1", "bd")}
        for label, mask, sp in rows:
            old = legacy_medial_metric(mask, spacing=sp, min_size=sp)
            t = time.perf_counter()
            H1 = anigeo.medial_axis_metric(mask, spacing=sp, min_size=sp)
            t_met = time.perf_counter() - t
            H = anigeo.medial_axis_metric(mask, spacing=sp)
            vals = {
                "legacy": ideal_count(old, mask, sp),
                "ideal": ideal_count(H1, mask, sp),
                "bd": ideal_count(
                    anigeo.boundary_distance_metric(
                        mask, h_min=1.0, h_max=8.0, growth=0.2, spacing=sp
                    ),
                    mask,
                    sp,
                ),
            }
            tri = tri1 = "-"
            t_mesh = 0.0
            if not args.no_mesh:
                n, t_mesh, cap = run_mesh(H, mask, sp, round(1.0 / sp))
                n1, _, cap1 = run_mesh(H, mask, sp, "auto")
                for key, val in (("tri", n), ("tri1", n1)):
                    if val != "error":
                        vals[key] = val
                tri, tri1 = f"{n}{'*' if cap else ''}", f"{n1}{'*' if cap1 else ''}"
            for k, v in vals.items():
                cols[k].append(v)
            print(
                f"{fam:18s} {label:>7s} {mask.sum():9d} | {vals['legacy']:7.0f} "
                f"{floor_share(old, mask, sp):6.1%} | {vals['ideal']:6.0f} "
                f"{floor_share(H1, mask, sp):6.1%} {t_met:5.1f}s | {tri:>6s} {tri1:>6s} "
                f"{t_mesh:5.1f}s | {vals['bd']:6.0f}",
                flush=True,
            )
        summary.append((fam, {k: max(v) / min(v) for k, v in cols.items() if v}))
    print()
    print(f"{'max/min over resolutions':24s}" + "".join(f"{k:>8s}" for k in cols))
    for fam, r in summary:
        print(f"{fam:24s}" + "".join(f"{r.get(k, float('nan')):8.2f}" for k in cols))
    print("(* hit max_points or time_limit)")


if __name__ == "__main__":
    main()
