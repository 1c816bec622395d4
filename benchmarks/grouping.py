"""Perceptual grouping benchmark (paper §3, Table 1): anisotropic vs isotropic vs Euclidean.

Scenes come from :mod:`anigeo.scenes` (five categories, seeded). Every method
sees the same scenes and the same points in one run; the metric-design
parameters are fixed for the whole run (no per-scene tuning).

Scores per category and overall (micro-averaged over scenes):

* edge precision / recall / F1 of the kept edges against the true
  consecutive pairs along each curve,
* the share of scenes reconstructed exactly (kept edges == true pairs),
* the mean Hausdorff distance (pixels) between each true curve and the
  recovered curve holding most of its points (geodesic polylines for the
  geodesic methods, straight chains for the Euclidean one),
* the mean wall time per scene (s), metric design and paths included: a
  rough guide only (the machine is shared; the Euclidean method does no
  image work at all).

Usage::

    python benchmarks/grouping.py [--per-category 20] [--seed 0] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from anigeo.grouping.grouping import group
from anigeo.grouping.scenes import CATEGORIES, scene_set, score

METHODS = ("anisotropic", "isotropic", "euclidean")

#: Parameters shared by every scene of the benchmark (documented in the report).
#: Tuned once on scenes of seeds 100-105 (not the benchmark's seeds 0-19), see the report.
#: The isotropic baseline uses Cohen's intensity potential W = epsilon + 1 - f (bright
#: curves), which scored better than the gradient cost on the tuning scenes.
PARAMS = {
    "sigma": 1.5,
    "sigma_grad": 1.5,
    "eps": 0.05,
    "eta": 0.005,
    "epsilon": 0.05,
    "iso_kind": "bright",
}


def run(per_category: int, seed: int, params: dict, methods=METHODS, stop_ratio=None):
    scenes = scene_set(per_category, seed=seed)
    rows = {m: [] for m in methods}
    for sc in scenes:
        for m in methods:
            t0 = time.perf_counter()
            kw = {} if m == "euclidean" else params
            try:
                g = group(sc.image, sc.points, metric=m, stop_ratio=stop_ratio, **kw)
                edges, curves, err = g.edges, [(c.indices, c.polyline) for c in g.curves], 0
            except ValueError:
                # e.g. an empty confidence region: the method returns nothing here.
                edges, curves, err = [], [], 1
            dt = time.perf_counter() - t0
            s = score(sc, edges, curves)
            s.update(category=sc.category, seed=sc.seed, time=dt, error=err)
            rows[m].append(s)
    return rows


def aggregate(rows: list[dict]) -> dict:
    tp = sum(r["tp"] for r in rows)
    npred = sum(r["n_pred"] for r in rows)
    ntrue = sum(r["n_true"] for r in rows)
    p = tp / npred if npred else 1.0
    r = tp / ntrue if ntrue else 1.0
    f1 = 2 * p * r / (p + r) if p + r else 0.0
    return {
        "scenes": len(rows),
        "precision": p,
        "recall": r,
        "f1": f1,
        "exact": float(np.mean([x["exact"] for x in rows])),
        "hausdorff": float(np.mean([x["hausdorff"] for x in rows])),
        "time": float(np.mean([x["time"] for x in rows])),
        "errors": int(sum(x["error"] for x in rows)),
    }


def table(rows: dict) -> tuple[str, dict]:
    methods = list(rows)
    cats = [c for c in CATEGORIES if any(r["category"] == c for r in rows[methods[0]])]
    out = {}
    lines = [
        "| category | method | P | R | F1 | exact | Hausdorff px | s/scene | failed |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for cat in [*cats, "overall"]:
        out[cat] = {}
        for m in methods:
            sel = rows[m] if cat == "overall" else [r for r in rows[m] if r["category"] == cat]
            a = aggregate(sel)
            out[cat][m] = a
            lines.append(
                f"| {cat} | {m} | {a['precision']:.3f} | {a['recall']:.3f} | {a['f1']:.3f} | "
                f"{a['exact']:.2f} | {a['hausdorff']:.1f} | {a['time']:.2f} | {a['errors']} |"
            )
    return "\n".join(lines), out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-category", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None, help="Write the aggregated scores here.")
    for k, v in PARAMS.items():
        ap.add_argument(f"--{k}", type=type(v), default=v)
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument(
        "--stop-ratio",
        type=float,
        default=None,
        help="Optional stop rule of anigeo.group (not in the paper; default: Table 1 exactly).",
    )
    args = ap.parse_args(argv)
    params = {k: getattr(args, k) for k in PARAMS}
    methods = tuple(args.methods.split(","))
    t0 = time.perf_counter()
    rows = run(args.per_category, args.seed, params, methods, args.stop_ratio)
    text, agg = table(rows)
    rule = "Table 1 exactly" if args.stop_ratio is None else f"stop_ratio {args.stop_ratio}"
    print(
        f"# grouping benchmark: {args.per_category} scenes per category, seed {args.seed}, {rule}"
    )
    print(f"# parameters: {params}")
    print(text)
    if "anisotropic" in agg["overall"] and "isotropic" in agg["overall"]:
        a = agg["overall"]["anisotropic"]
        print(f"# target anisotropic F1 >= 0.95 overall: {a['f1']:.3f}")
        for cat in ("parallel", "tangent"):
            if cat in agg:
                d = agg[cat]["anisotropic"]["f1"] - agg[cat]["isotropic"]["f1"]
                print(f"# target anisotropic - isotropic F1 >= 0.10 on {cat}: {d:+.3f}")
    print(f"# total time {time.perf_counter() - t0:.1f} s")
    if args.json:
        from anigeo.io import atomic_write

        with atomic_write(args.json) as tmp:
            payload = {"params": params, "stop_ratio": args.stop_ratio, "scores": agg}
            tmp.write_text(json.dumps(payload, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
