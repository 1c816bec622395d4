"""Perceptual grouping benchmark (paper §3, Table 1): anisotropic vs isotropic vs Euclidean.

Scenes come from :mod:`anigeo.grouping.scenes`: eight categories (far apart,
parallel, nearly tangent, sparse, clutter, high curvature, many open curves,
touching), point spacings from 12 to 28 px, each drawn with dashes and as
isolated dots (the same points). Every method sees the same scenes and points
and runs with the library's defaults (stopping rule included), except the
isotropic baseline's cost, Cohen's intensity potential (``iso_kind="bright"``,
which scored better than the gradient cost when the first benchmark was set up).

Two disjoint sets of seeds: ``--set tune`` (seeds 100-103) is where the
defaults were chosen (stopping rule and ratio, the data scale of the metric,
the anisotropy thresholds); ``--set test`` (seeds 0-7) is held out and is the
one reported. ``--sweep`` scores stopping rules and ratios on cached Table 1
candidates (one marching per scene and method).

Scores (micro-averaged over scenes): edge precision / recall / F1 of the kept
edges against the true consecutive pairs; the exact-curve rate (share of true
curves whose points carry exactly their true edges, no more, no fewer); the
share of scenes that raised; the mean wall time per scene (a rough guide: the
machine is shared).

Usage::

    python benchmarks/grouping.py [--set test] [--seeds 8] [--jobs 2] [--json out.json]
    python benchmarks/grouping.py --set tune --sweep
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from anigeo.grouping import graph
from anigeo.grouping.grouping import group
from anigeo.grouping.scenes import CATEGORIES, RENDERINGS, make_scene, score

METHODS = ("anisotropic", "isotropic", "euclidean")
SPACINGS = (12, 15, 18, 21, 24, 28)
SETS = {"tune": 100, "test": 0}

#: Per-method arguments on top of the library defaults.
EXTRA = {"anisotropic": {}, "isotropic": {"iso_kind": "bright"}, "euclidean": {}}

#: Rules and ratios scored by --sweep.
SWEEP = [("none", None)] + [
    (rule, r) for rule in graph.STOP_RULES for r in (1.5, 1.75, 2.0, 2.5, 3.0, 4.0)
]


def _job(args):
    cat, sp, render, seed, methods, stop, sweep = args
    sc = make_scene(cat, seed=seed, spacing=sp, render=render)
    truth = {"curves": [c.tolist() for c in sc.curves], "closed": sc.closed}
    out = []
    for m in methods:
        t0 = time.perf_counter()
        kw = dict(EXTRA[m])
        if stop is not None:
            kw.update(stop_ratio=stop[1], stop_rule=stop[0] if stop[0] != "none" else "local")
        err = None
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                g = group(sc.image, sc.points, metric=m, paths=False, **kw)
        except Exception as exc:  # noqa: BLE001 - a benchmark reports failures
            g, err = None, f"{type(exc).__name__}: {exc}"
        dt = time.perf_counter() - t0
        row = {"category": cat, "spacing": sp, "render": render, "seed": seed, "method": m}
        row.update(time=dt, error=err, truth=truth)
        if g is None:
            row["scores"] = {"": score(sc, [])}
        elif not sweep:
            row["scores"] = {"": score(sc, g.edges)}
        else:
            row["scores"] = {f"{r}:{v}": score(sc, _reselect(g, r, v)) for r, v in SWEEP}
        out.append(row)
    return out


def _reselect(g, rule, ratio) -> np.ndarray:
    """The kept edges of ``g``'s candidates under another stopping rule (as group does)."""
    nodes = g.nodes
    cand = nodes[g.candidate_edges]
    cap = 2 * np.bincount(nodes)
    first = np.array([np.flatnonzero(nodes == m)[0] for m in range(cap.shape[0])])
    kept = graph.greedy_selection(
        cap.shape[0],
        cand,
        g.candidate_lengths,
        stop_ratio=ratio,
        stop_rule="local" if rule == "none" else rule,
        capacity=cap,
        points=None if rule == "none" else g.points[first],
    )
    pinned = [(None, None)] * kept.size
    return graph.split_merged(g.points, nodes, cand[kept], pinned)


def run(
    seeds,
    methods,
    *,
    categories=CATEGORIES,
    spacings=SPACINGS,
    renders=RENDERINGS,
    stop=None,
    sweep=False,
    jobs=1,
):
    tasks = [
        (c, sp, r, s, methods, stop, sweep)
        for c in categories
        for sp in spacings
        for r in renders
        for s in seeds
    ]
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as ex:
            parts = list(ex.map(_job, tasks, chunksize=2))
    else:
        parts = [_job(t) for t in tasks]
    return [row for part in parts for row in part]


def aggregate(rows, key="") -> dict:
    s = [r["scores"][key] for r in rows]
    tp = sum(x["tp"] for x in s)
    npred = sum(x["n_pred"] for x in s)
    ntrue = sum(x["n_true"] for x in s)
    p = tp / npred if npred else 1.0
    r = tp / ntrue if ntrue else 1.0
    return {
        "scenes": len(rows),
        "precision": p,
        "recall": r,
        "f1": 2 * p * r / (p + r) if p + r else 0.0,
        "exact_curves": sum(x["curves_exact"] for x in s) / max(sum(x["n_curves"] for x in s), 1),
        "exact_scenes": float(np.mean([x["exact"] for x in s])) if s else 0.0,
        "errors": sum(r["error"] is not None for r in rows),
        "time": float(np.mean([r["time"] for r in rows])) if rows else 0.0,
    }


def table(rows, methods, by, key="") -> tuple[str, dict]:
    """Markdown table of F1 / exact-curve rate per value of ``by`` (and overall)."""
    values = sorted({r[by] for r in rows}, key=lambda v: (isinstance(v, str), v))
    if by == "category":
        values = [c for c in CATEGORIES if c in values]
    cols = [*values, "overall"]
    head = f"| method | {' | '.join(str(v) for v in cols)} |"
    lines = [head, "|---" * (len(cols) + 1) + "|"]
    agg = {}
    for m in methods:
        mine = [r for r in rows if r["method"] == m]
        cells = []
        for v in cols:
            sel = mine if v == "overall" else [r for r in mine if r[by] == v]
            a = aggregate(sel, key)
            agg.setdefault(str(v), {})[m] = a
            cells.append(f"{a['f1']:.3f} / {a['exact_curves']:.2f}")
        lines.append(f"| {m} | {' | '.join(cells)} |")
    return "\n".join(lines), agg


def targets(rows) -> list[str]:
    """The issue's targets, measured on ``rows``."""

    def f1(sel, m):
        return aggregate([r for r in sel if r["method"] == m])["f1"]

    out = []
    a = aggregate([r for r in rows if r["method"] == "anisotropic"])
    out.append(f"anisotropic F1 overall {a['f1']:.3f} (target >= 0.95)")
    far = [r for r in rows if r["spacing"] >= 18]
    d = f1(far, "anisotropic") - f1(far, "isotropic")
    out.append(f"anisotropic - isotropic F1 at spacings >= 18 px {d:+.3f} (target >= +0.05)")
    out.append(f"anisotropic exact-curve rate {a['exact_curves']:.3f} (target >= 0.8)")
    dots = [r for r in rows if r["render"] == "dots"]
    d = f1(dots, "anisotropic") - f1(dots, "isotropic")
    out.append(f"dots: anisotropic - isotropic F1 {d:+.3f} (target >= -0.01)")
    errs = sum(r["error"] is not None for r in rows)
    out.append(f"scenes that raised: {errs} of {len(rows)} (target 0)")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", choices=sorted(SETS), default="test")
    ap.add_argument("--seeds", type=int, default=None, help="Seeds per cell (tune 4, test 8).")
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument("--categories", default=",".join(CATEGORIES))
    ap.add_argument("--spacings", default=",".join(map(str, SPACINGS)))
    ap.add_argument("--renders", default=",".join(RENDERINGS))
    ap.add_argument("--stop-rule", default=None, choices=[*graph.STOP_RULES, "none"])
    ap.add_argument("--stop-ratio", type=float, default=None)
    ap.add_argument("--sweep", action="store_true", help="Score the stopping rules of SWEEP.")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--json", default=None, help="Write the aggregated scores here.")
    args = ap.parse_args(argv)
    n_seeds = args.seeds or (4 if args.set == "tune" else 8)
    seeds = list(range(SETS[args.set], SETS[args.set] + n_seeds))
    methods = tuple(args.methods.split(","))
    stop = None
    if args.stop_rule is not None:
        stop = (args.stop_rule, None if args.stop_rule == "none" else args.stop_ratio)
    t0 = time.perf_counter()
    rows = run(
        seeds,
        methods,
        categories=tuple(args.categories.split(",")),
        spacings=tuple(int(v) for v in args.spacings.split(",")),
        renders=tuple(args.renders.split(",")),
        stop=stop,
        sweep=args.sweep,
        jobs=args.jobs,
    )
    rule = "library defaults" if stop is None else f"stop {stop}"
    print(f"# grouping benchmark, set {args.set} (seeds {seeds[0]}-{seeds[-1]}), {rule}")
    print(f"# {len(rows) // len(methods)} scenes; cells are edge F1 / exact-curve rate")
    payload = {"set": args.set, "seeds": seeds, "stop": stop, "tables": {}}
    if args.sweep:
        print("| rule | ratio | " + " | ".join(f"{m} F1 / exact" for m in methods) + " |")
        print("|---|---|" + "---|" * len(methods))
        for r, v in SWEEP:
            key = f"{r}:{v}"
            cells = []
            for m in methods:
                a = aggregate([x for x in rows if x["method"] == m], key)
                cells.append(f"{a['f1']:.3f} / {a['exact_curves']:.3f}")
                payload["tables"].setdefault(key, {})[m] = a
            print(f"| {r} | {v} | " + " | ".join(cells) + " |")
    else:
        for by in ("spacing", "render", "category"):
            text, agg = table(rows, methods, by)
            payload["tables"][by] = agg
            print(f"\n## by {by}\n{text}")
        for render in sorted({r["render"] for r in rows}):
            for by in ("spacing", "category"):
                mine = [r for r in rows if r["render"] == render]
                text, agg = table(mine, methods, by)
                payload["tables"][f"{by}, {render}"] = agg
                print(f"\n## {render}, by {by}\n{text}")
        if {"anisotropic", "isotropic"} <= set(methods):
            print("\n## targets")
            for line in targets(rows):
                print(f"- {line}")
        errs = [r for r in rows if r["error"]]
        for r in errs[:5]:
            print(
                f"# raised: {r['method']} {r['category']} {r['spacing']} {r['render']} "
                f"seed {r['seed']}: {r['error']}"
            )
        print("\n## mean time per scene, s")
        for m in methods:
            a = aggregate([x for x in rows if x["method"] == m])
            print(f"- {m}: {a['time']:.2f}")
    print(f"# total time {time.perf_counter() - t0:.0f} s")
    if args.json:
        from anigeo.io import atomic_write

        with atomic_write(args.json) as tmp:
            tmp.write_text(json.dumps(payload, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
