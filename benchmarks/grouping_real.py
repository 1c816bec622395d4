"""Grouping on real images: a retinal vessel map with gaps, and dashed real outlines.

Three parts, each for the anisotropic, isotropic and Euclidean metrics, with
Table 1 as printed (``stop_ratio=None``) and with the library's default
stopping rule:

1. **Vessel map, natural gaps.** ``skimage.data.retina()`` (green channel at
   40 %, 564 x 564), a Sato ridge filter and Otsu's threshold: a binary
   vessel map whose vessels break where the filter fades. Points and
   fragments come from ``fragment_endpoints(..., pairs=True)`` as with
   ``anigeo group --auto``. No ground truth: the table counts the gap-fills
   (kept edges that are not fragments), those longer than 25 px, the longest,
   and the closed curves (a vessel tree has none; a closed curve is a fake loop).
2. **Vessel map, cut gaps.** The same map with 30 gaps of 6-14 px cut at
   random along vessels (away from junctions and ends, seeded): the two end
   points at each cut are a true pair. Recall: the share of cuts bridged;
   precision: the share of gap-fills at cut end points that bridge their cut.
3. **Dashed outlines.** The outline of ``skimage.data.horse()`` (one closed
   curve with legs and ears) and of the coins of ``skimage.data.coins()``
   (24 closed curves, some close to each other), drawn dashed or as dots
   like :mod:`anigeo.grouping.scenes` at spacings 12, 18 and 24 px: edge F1
   and exact-curve rate against the outlines' order.

``--set tune`` (seeds 100-101 for the cuts and the outlines) was looked at
when the defaults were chosen; ``--set test`` (seeds 0-2) was not.

Usage::

    python benchmarks/grouping_real.py [--set test] [--parts 1,2,3]
    python benchmarks/grouping_real.py --parts 3 --outlines coins --renders dots --spacings 18,24
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from anigeo.grouping.grouping import fragment_endpoints, group
from anigeo.grouping.scenes import RENDERINGS, scene_from_curves, score

METHODS = ("anisotropic", "isotropic", "euclidean")
EXTRA = {"anisotropic": {}, "isotropic": {"iso_kind": "bright"}, "euclidean": {}}
STOPS = (("Table 1", {"stop_ratio": None}), ("default", {}))
SETS = {"tune": 100, "test": 0}


def vessel_map() -> np.ndarray:
    """Binary vessel map (float 0/1) of the retina image, 564 x 564."""
    import skimage.data
    import skimage.filters
    import skimage.transform

    green = skimage.data.retina()[..., 1].astype(float) / 255.0
    g = skimage.transform.rescale(green, 0.4, anti_aliasing=True)
    ii, jj = np.mgrid[: g.shape[0], : g.shape[1]]
    c = (np.array(g.shape) - 1) / 2
    fov = (ii - c[0]) ** 2 + (jj - c[1]) ** 2 < (0.46 * g.shape[0]) ** 2
    ridge = skimage.filters.sato(g, sigmas=[1, 2], black_ridges=True)
    ridge[~fov] = 0
    return (ridge > skimage.filters.threshold_otsu(ridge[fov])).astype(float)


def _run(img, pts, method, frag, stop_kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return group(img, pts, metric=method, fragments=frag, **EXTRA[method], **stop_kw)


def gap_stats(g, pairs) -> dict:
    frag = {tuple(map(int, p)) for p in pairs}
    gaps = [(a, b) for a, b in g.edges.tolist() if (a, b) not in frag]
    d = np.array([np.linalg.norm(g.points[a] - g.points[b]) for a, b in gaps])
    return {
        "gap_fills": len(gaps),
        "over_25px": int((d > 25).sum()) if d.size else 0,
        "longest": float(d.max()) if d.size else 0.0,
        "closed": sum(c.closed for c in g.curves),
    }


def part_natural(img) -> None:
    pts, pairs = fragment_endpoints(img, pairs=True)
    print(f"\n## 1. vessel map, natural gaps: {len(pts)} end points, {len(pairs)} fragments")
    print("| method | rule | fragments declared | gap-fills | > 25 px | longest px | closed |")
    print("|---|---|---|---|---|---|---|")
    for m in METHODS:
        for name, kw in STOPS:
            for declared in (False, True):
                t0 = time.perf_counter()
                g = _run(img, pts, m, pairs if declared else None, kw)
                s = gap_stats(g, pairs)
                print(
                    f"| {m} | {name} | {'yes' if declared else 'no'} | {s['gap_fills']} | "
                    f"{s['over_25px']} | {s['longest']:.0f} | {s['closed']} |"
                    f" <!-- {time.perf_counter() - t0:.1f} s -->"
                )


def cut_gaps(mask, rng, count=30):
    """``mask`` with ``count`` gaps cut along its skeleton: the image, the cut centres, radii."""
    import skimage.morphology
    from scipy import ndimage

    skel = skimage.morphology.skeletonize(mask)
    nb = ndimage.convolve(skel.astype(int), np.ones((3, 3), int), mode="constant") - 1
    special = skel & ((nb == 1) | (nb >= 3))
    far = ndimage.distance_transform_edt(~special) >= 14
    cand = np.argwhere(skel & far)
    rng.shuffle(cand)
    centres, radii = [], []
    for c in cand:
        if all(np.hypot(*(c - q)) > 40 for q in centres):
            centres.append(c)
            radii.append(rng.uniform(3.0, 7.0))
        if len(centres) == count:
            break
    out = mask.copy()
    ii, jj = np.mgrid[: mask.shape[0], : mask.shape[1]]
    for c, r in zip(centres, radii, strict=True):
        out[(ii - c[0]) ** 2 + (jj - c[1]) ** 2 <= r * r] = False
    return out.astype(float), np.array(centres, float), np.array(radii)


def part_cuts(img, seeds) -> None:
    print("\n## 2. vessel map, cut gaps (30 per seed), fragments declared")
    print("| method | rule | cuts | bridged (recall) | precision at cut ends | > 25 px | closed |")
    print("|---|---|---|---|---|---|---|")
    totals = {}
    for seed in seeds:
        rng = np.random.default_rng(seed)
        cut, centres, radii = cut_gaps(img > 0.5, rng)
        pts, pairs = fragment_endpoints(cut, pairs=True)
        truth = []
        for c, r in zip(centres, radii, strict=True):
            near = np.flatnonzero(np.linalg.norm(pts - c, axis=1) <= r + 4)
            if near.size == 2:
                truth.append(tuple(sorted(map(int, near))))
        ends = {p for t in truth for p in t}
        for m in METHODS:
            for name, kw in STOPS:
                g = _run(cut, pts, m, pairs, kw)
                fr = {tuple(map(int, p)) for p in pairs}
                gaps = {(a, b) for a, b in g.edges.tolist() if (a, b) not in fr}
                at_ends = {e for e in gaps if e[0] in ends or e[1] in ends}
                s = gap_stats(g, pairs)
                t = totals.setdefault((m, name), [0, 0, 0, 0, 0, 0])
                t[0] += len(truth)
                t[1] += len(gaps & set(truth))
                t[2] += len(at_ends)
                t[3] += len(at_ends & set(truth))
                t[4] += s["over_25px"]
                t[5] += s["closed"]
    for (m, name), (n, hit, ne, good, long_, closed) in totals.items():
        prec = good / ne if ne else 1.0
        print(f"| {m} | {name} | {n} | {hit / n:.3f} | {prec:.3f} | {long_} | {closed} |")


def outlines():
    """(name, curves, closed, shape) of the real outlines."""
    import skimage.data
    import skimage.filters
    import skimage.measure
    from scipy import ndimage

    horse = ~skimage.data.horse()
    hc = max(skimage.measure.find_contours(horse.astype(float), 0.5), key=len)
    coins = skimage.data.coins() / 255.0
    sm = ndimage.gaussian_filter(coins, 2)
    mask = ndimage.binary_fill_holes(sm > skimage.filters.threshold_otsu(sm))
    lab, n = ndimage.label(mask)
    sizes = np.bincount(lab.ravel())
    cc = []
    for k in range(1, n + 1):
        if sizes[k] < 800:
            continue
        cs = skimage.measure.find_contours((lab == k).astype(float), 0.5)
        c = max(cs, key=len)
        if np.allclose(c[0], c[-1]) and c[:, 0].min() > 2 and c[:, 0].max() < coins.shape[0] - 3:
            cc.append(c[:-1])
    return [
        ("horse", [hc[:-1]], [True], horse.shape),
        ("coins", cc, [True] * len(cc), coins.shape),
    ]


def part_outlines(seeds, spacings=(12, 18, 24), renders=RENDERINGS, names=None) -> None:
    print("\n## 3. dashed outlines: edge F1 / exact-curve rate")
    shapes = [s for s in outlines() if names is None or s[0] in names]
    for name, curves, closed, shape in shapes:
        print(f"\n### {name} ({len(curves)} closed curve(s), {shape[0]} x {shape[1]} px)")
        heads = [f"{sp} px {r}" for sp in spacings for r in renders]
        print(f"| method | {' | '.join(heads)} |")
        print("|---" * (len(heads) + 1) + "|")
        for m in METHODS:
            cells = []
            for sp in spacings:
                for r in renders:
                    tp = npred = ntrue = ce = nc = 0
                    for seed in seeds:
                        sc = scene_from_curves(
                            curves, closed, shape, spacing=float(sp), render=r, seed=seed
                        )
                        g = _run(sc.image, sc.points, m, None, {})
                        s = score(sc, g.edges)
                        tp, npred, ntrue = tp + s["tp"], npred + s["n_pred"], ntrue + s["n_true"]
                        ce, nc = ce + s["curves_exact"], nc + s["n_curves"]
                    p, rc = tp / max(npred, 1), tp / max(ntrue, 1)
                    f1 = 2 * p * rc / (p + rc) if p + rc else 0.0
                    cells.append(f"{f1:.3f} / {ce / nc:.2f}")
            print(f"| {m} | {' | '.join(cells)} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", choices=sorted(SETS), default="test")
    ap.add_argument("--parts", default="1,2,3")
    ap.add_argument("--spacings", default="12,18,24", help="Part 3: point spacings, px.")
    ap.add_argument("--renders", default=",".join(RENDERINGS), help="Part 3: renderings.")
    ap.add_argument("--outlines", default="horse,coins", help="Part 3: which outlines.")
    args = ap.parse_args(argv)
    parts = {int(p) for p in args.parts.split(",")}
    seeds = list(range(SETS[args.set], SETS[args.set] + (2 if args.set == "tune" else 3)))
    t0 = time.perf_counter()
    print(f"# grouping on real images, set {args.set} (seeds {seeds})")
    if parts & {1, 2}:
        img = vessel_map()
        if 1 in parts:
            part_natural(img)
        if 2 in parts:
            part_cuts(img, seeds)
    if 3 in parts:
        part_outlines(
            seeds,
            spacings=tuple(int(v) for v in args.spacings.split(",")),
            renders=tuple(args.renders.split(",")),
            names=set(args.outlines.split(",")),
        )
    print(f"\n# total time {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
