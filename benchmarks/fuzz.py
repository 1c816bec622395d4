"""Fuzz benchmark of issue 10: the property suite's cases, many more of them.

The cases and checks are those of ``tests/properties.py`` (this script puts
``tests/`` on ``sys.path`` and imports it, so there is one source for both);
parameters are drawn from ``numpy.random.default_rng(seed)`` per family, so a
run repeats exactly. Prints one table: per property, the cases run, the
failures, and the first failing case's parameters, which replay it::

    python benchmarks/fuzz.py --replay fm '{"n0": 12, ...}'

Run: ``python benchmarks/fuzz.py [--cases N] [--seed S] [--only fm,geo]``.
``--cases`` is the total (default 10,000), shared between families in the
proportions of ``properties.FAMILIES``; a few minutes on one core (grids of
6 to 40 px).
"""

from __future__ import annotations

import argparse
import ast
import json
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import properties as P  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=None, help="total cases (default 10,000)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the case generators")
    ap.add_argument("--only", default="", help="comma-separated families")
    ap.add_argument("--replay", nargs=2, metavar=("FAMILY", "PARAMS"), help="rerun one case")
    args = ap.parse_args(argv)
    if args.replay:
        fam, text = args.replay
        try:
            params = json.loads(text)
        except json.JSONDecodeError:
            params = ast.literal_eval(text)
        for k, v in P.run_case(fam, params).items():
            print(f"{k:24s} {'ok' if v is None else 'FAIL: ' + v}")
        return 0
    fams = [f for f in P.FAMILIES if not args.only or f in args.only.split(",")]
    shares = {f: P.FAMILIES[f][2] for f in fams}
    total = sum(shares.values()) if args.cases is None else args.cases
    scale = total / sum(shares.values())
    counts = {f: max(1, round(shares[f] * scale)) for f in fams}
    runs, fails, first, skipped, secs = Counter(), Counter(), {}, Counter(), Counter()
    t_all = time.perf_counter()
    for k, fam in enumerate(fams):
        space = P.FAMILIES[fam][0]
        rng = np.random.default_rng([args.seed, k])
        t0 = time.perf_counter()
        for _ in range(counts[fam]):
            params = space.draw(rng)
            res = P.run_case(fam, params)
            if not res:
                skipped[fam] += 1
            for prop, msg in res.items():
                runs[prop] += 1
                if msg is not None:
                    fails[prop] += 1
                    first.setdefault(prop, (fam, params, msg))
        secs[fam] = time.perf_counter() - t0
        print(
            f"# {fam}: {counts[fam]} cases in {secs[fam]:.0f} s"
            + (f" ({skipped[fam]} without an applicable property)" if skipped[fam] else ""),
            file=sys.stderr,
            flush=True,
        )
    print(f"{sum(counts.values())} cases, seed {args.seed}, {time.perf_counter() - t_all:.0f} s")
    print(
        f"{'property':24s} {'cases':>6s} {'fail':>6s}  first failure (family, parameters: message)"
    )
    for prop in sorted(runs):
        line = f"{prop:24s} {runs[prop]:6d} {fails[prop]:6d}"
        if prop in first:
            fam, params, msg = first[prop]
            line += f"  {fam} {json.dumps(params)}: {msg}"
        print(line)
    print(f"total failures: {sum(fails.values())} in {sum(runs.values())} property checks")
    return 1 if fails else 0


if __name__ == "__main__":
    raise SystemExit(main())
