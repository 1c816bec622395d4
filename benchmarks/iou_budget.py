"""Where the IoU of a mask mesh is lost, and how much of it a smooth boundary could keep.

For each mask of ``benchmarks/meshing_real.py``, the IoU against the mask
(pixel centres inside, as that benchmark counts them) of boundaries that
need no mesh:

- ``smooth s``: the contour smoothed along its arc by a Gaussian of ``s``
  px (:func:`anigeo.meshing.boundary.smoothed_contour`; the chords are held
  near the one of ``SHAPE_SIGMA`` = 2 px), rasterised;
- ``shape``: the vertices the chords are measured against
  (:func:`~anigeo.meshing.boundary.shape_vertices`), rasterised;
- ``src``: the mask an upscaled or noisy mask was made from.

With ``--metrics``, each mesh's mismatched pixels (inside the mesh but not
the mask, ``+``, or the other way, ``-``) are sorted, first match wins:
a speck or hole of at most 12 px; a one-pixel bump or notch (a pixel a 3 x 3
majority flips: boundary noise, or the corner of a coarser staircase); a
thin part (removed by an opening with a disk of radius 3); then the smooth
shape (``SHAPE_SIGMA``) decides: ``skipped`` where it agrees with the mesh
(the staircase the mesh is meant to smooth), ``chord`` where it agrees with
the mask (the chords' own error). Shares are of the mesh's union with the
mask, so they add up to ``1 - IoU``.

Run: ``python benchmarks/iou_budget.py --masks coins2x,horse_noisy --metrics medial``
"""

from __future__ import annotations

import argparse
import warnings

import meshing_real as R
import numpy as np
from scipy import ndimage
from skimage.draw import polygon

from anigeo import Domain, mesh
from anigeo.meshing.boundary import SHAPE_SIGMA, chord_floors, shape_vertices, smoothed_contour

#: Largest component (pixels) counted as a speck or a hole.
SPECK_PX = 12


def rasterise(rings, shape) -> np.ndarray:
    """Pixels (bool) whose centre is inside an odd number of the closed rings (k_i, 2)."""
    out = np.zeros(shape, dtype=bool)
    for p in rings:
        f = np.zeros(shape, dtype=bool)
        f[polygon(p[:, 0], p[:, 1], shape=shape)] = True
        out ^= f
    return out


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / (a | b).sum())


def references(mask: np.ndarray, src) -> dict:
    curves = Domain.from_mask(mask).curves
    out = {
        f"smooth {s:g}": rasterise([smoothed_contour(c, s)[1] for c in curves], mask.shape)
        for s in (1.0, 1.5, SHAPE_SIGMA)
    }
    floors = chord_floors(mask, [c.points for c in curves])
    out["shape"] = rasterise(
        [shape_vertices(c, f) for c, f in zip(curves, floors, strict=True)], mask.shape
    )
    if src is not None:
        out["src"] = src
    return out


def classes(mask: np.ndarray) -> list[tuple[str, np.ndarray]]:
    lab, n = ndimage.label(mask)
    speck = np.isin(lab, 1 + np.flatnonzero(ndimage.sum(mask, lab, range(1, n + 1)) <= SPECK_PX))
    lab, n = ndimage.label(~mask)
    hole = np.isin(lab, 1 + np.flatnonzero(ndimage.sum(~mask, lab, range(1, n + 1)) <= SPECK_PX))
    major = ndimage.uniform_filter(mask.astype(float), 3) > 0.5
    yy, xx = np.mgrid[-3:4, -3:4]
    thin = mask & ~ndimage.binary_opening(mask, yy**2 + xx**2 <= 9)
    thin |= ndimage.binary_dilation(thin) & ~mask
    return [("speck/hole", speck | hole), ("1px", mask ^ major), ("thin", thin)]


def budget(cov: np.ndarray, mask: np.ndarray, smooth: np.ndarray) -> str:
    union = (cov | mask).sum()
    parts = []
    for sign, bad in (("+", cov & ~mask), ("-", mask & ~cov)):
        rest = bad.copy()
        for name, where in classes(mask) + [("skipped", smooth == cov)]:
            k = rest & where
            rest &= ~k
            parts.append(f"{sign}{name} {100 * k.sum() / union:.2f}%")
        parts.append(f"{sign}chord {100 * rest.sum() / union:.2f}%")
    return "  ".join(parts)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--masks", default="coins2x,horse_noisy,horse2x_noisy,blobs_noisy")
    ap.add_argument("--metrics", default="", help="comma-separated: also mesh and sort the loss")
    args = ap.parse_args(argv)
    for name, (mask, image) in R.masks(args.masks.split(",")).items():
        refs = references(mask, R.source_mask(name))
        print(f"{name}: " + "  ".join(f"{k} {iou(v, mask):.4f}" for k, v in refs.items()))
        for kind in filter(None, args.metrics.split(",")):
            metric = R.make_metric(kind, mask, image, 8.0)
            if metric is None:
                continue
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                m = mesh(metric, Domain.from_mask(mask), size="unit", min_across=R.WIDTH_ACROSS)
            cov = R.coverage(m.points, m.triangles, mask.shape)
            smooth = refs[f"smooth {SHAPE_SIGMA:g}"]
            print(f"  {kind:8s} IoU {iou(cov, mask):.4f}  " + budget(cov, mask, smooth))


if __name__ == "__main__":
    main()
