"""Fast marching benchmark: anigeo against scikit-fmm, and the costs that matter.

Prints one table; every figure comes from this run:

- isotropic unit speed, one seed at the centre, vs ``skfmm.distance`` at 512²,
  1024², 2048² (time ratio; anigeo's time includes building its stencil);
- the rotating field ``θ(i, j) = π j / (n - 1)``, κ = 10, same sizes, in ns per
  pixel with the stencil construction included;
- 100 local insertions (``add_seed``) vs full recomputations at 1024²;
- peak extra memory per pixel of a 2048² rotating-field run (fresh process), for
  the order-1 unfactorised run of the rotating rows and for the defaults
  (order 2, factorised); the metric itself is the input and is not counted;
- wall time of a second ``anigeo distance`` process on a 512² image (numba's
  cache makes the compiled kernels load instead of compile);
- a second table: mean relative error on varying metrics with known distances
  (:mod:`anigeo.marching.exact`) at 257², 513², 1025², order 1, order 2, and
  order 2 with the single-seed factorisation, the observed order, and the time
  of order 2 against order 1 in the same run. HFM's published figures on its
  own pull-back (a shear and a 6:1 stretch with sinusoidal terms) are printed
  as the reference: HFM is not installable by pip, so it does not run here.
  ``ORDER2_TAU`` was chosen on "shear6"; the other metrics are held out.

Run: ``python benchmarks/fast_marching.py [--sizes 512,1024,2048] [--full-runs 20]``
(``--only-rotating``: the rotating rows and the memory only).
Times are the best of ``--repeat`` runs of process CPU time.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import anigeo
from anigeo import Metric, fast_marching

FM = sys.modules["anigeo.marching.propagation"]


def best_time(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        FM.clear_stencil_cache()
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def rotating(n, kappa=10.0):
    theta = np.broadcast_to(np.pi * np.arange(n) / (n - 1), (n, n))
    return Metric.from_eigen(theta, kappa**2, 1.0)


def isotropic_rows(sizes, repeat):
    import skfmm

    rows = []
    for n in sizes:
        c = n // 2
        m = Metric.isotropic(np.ones((n, n)))
        phi = np.ones((n, n))
        phi[c, c] = -1.0
        ts = best_time(lambda phi=phi: skfmm.distance(phi), repeat)  # order 2 by default
        for order in (1, 2):
            ta = best_time(
                lambda m=m, c=c, o=order: fast_marching(m, [c, c], factoring=0, order=o), repeat
            )
            rows.append(
                (
                    f"isotropic {n}², order {order}",
                    f"{ta:.3f} s",
                    f"skfmm {ts:.3f} s",
                    f"{ta / ts:.2f}",
                )
            )
    return rows


def rotating_rows(sizes, repeat):
    rows = []
    for n in sizes:
        m = rotating(n)
        t = best_time(
            lambda m=m, n=n: fast_marching(m, [n / 2, n / 2], factoring=0, order=1), repeat
        )
        rows.append(
            (f"rotating κ=10 {n}², order 1", f"{t:.3f} s", f"{t / n / n * 1e9:.0f} ns/px", "")
        )
    return rows


def insertion_rows(n, full_runs):
    rng = np.random.default_rng(0)
    m = rotating(n)
    base = rng.uniform(0, n - 1, (50, 2))
    new = rng.uniform(0, n - 1, (100, 2))
    p = fast_marching(m, base, order=1)
    t = time.process_time()
    changed = sum(p.add_seed(s, keep_undo=False) for s in new)
    t_local = time.process_time() - t
    seeds = np.vstack([base, new])
    t = time.process_time()
    for k in range(full_runs):
        fast_marching(m, seeds[: 50 + 1 + k * (100 // full_runs)], order=1)  # stencil cached
    t_full = (time.process_time() - t) / full_runs * 100
    return [
        (
            f"100 insertions {n}²",
            f"{t_local:.3f} s",
            f"100 full {t_full:.2f} s",
            f"{t_full / t_local:.1f}x cheaper",
        ),
        ("  pixels changed per insertion", f"{changed / 100:.0f}", f"of {n * n}", ""),
    ]


MEM_SCRIPT = r"""
import sys, numpy as np
import anigeo
from anigeo import Metric, fast_marching
n = int(sys.argv[1])
order, factoring = eval(sys.argv[2]), eval(sys.argv[3])
fast_marching(Metric.isotropic(np.ones((64, 64))), [3, 3])  # load the kernels
fast_marching(Metric.from_eigen(np.zeros((64, 64)), 100.0, 1.0), [[3, 3], [40, 40]])
theta = np.broadcast_to(np.pi * np.arange(n) / (n - 1), (n, n))
m = Metric.from_eigen(theta, 100.0, 1.0)
def status(key):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith(key))
open("/proc/self/clear_refs", "w").write("5")  # reset the peak RSS to the current RSS
base = status("VmRSS:")
p = fast_marching(m, [n / 2, n / 2], order=order, factoring=factoring)
print((status("VmHWM:") - base) / (n * n))
"""


def memory_row(n):
    """Peak RSS growth per pixel of one ``fast_marching`` call in a fresh process.

    Counted: everything the call allocates, i.e. the stencil (built inside, the
    cache being empty), the propagation's arrays and its outputs (distance,
    labels). Not counted: the metric's three float64 components, which exist
    before the call (the input).
    """
    rows = []
    for order, factoring, what in (("1", "0", "order 1, factoring 0"), ("None", "None", "default")):
        out = subprocess.run(
            [sys.executable, "-c", MEM_SCRIPT, str(n), order, factoring],
            capture_output=True,
            text=True,
            check=True,
        )
        per_px = float(out.stdout.strip().splitlines()[-1])
        target = "(target ≤ 64; outputs included)" if order == "1" else "(outputs included)"
        rows.append((f"peak extra memory {n}², {what}", f"{per_px:.0f} B/px", target, ""))
    return rows


def cli_row():
    import skimage.io

    with tempfile.TemporaryDirectory() as tmp:
        img = Path(tmp) / "img.png"
        rng = np.random.default_rng(0)
        skimage.io.imsave(img, (rng.random((512, 512)) * 255).astype(np.uint8))
        cmd = [sys.executable, "-m", "anigeo.cli", "distance", str(img), "--seed", "256,256"]
        cmd += ["--out", str(Path(tmp) / "o"), "--overwrite"]  # run twice into one folder
        env = dict(os.environ)
        subprocess.run(cmd, check=True, capture_output=True, env=env)  # fills the cache
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, env=env)
        wall = time.perf_counter() - t
    return [("second `anigeo distance` 512²", f"{wall:.2f} s wall", "(target < 3 s)", "")]


#: HFM (Mirebeau's HamiltonFastMarching, through agd), as measured on its pull-back
#: in the issue that asked for order 2: n -> (order 1, order 2, order 2 factorised).
HFM_PUBLISHED = {257: (1.8e-2, 3.2e-3, 1.9e-3), 513: (9.6e-3, 1.5e-3, 2.5e-4),
                 1025: (4.9e-3, 7.3e-4, 5.6e-5)}  # fmt: skip


def _march_time(case, order, repeat):
    best = np.inf
    for _ in range(repeat):  # the stencil and its second-order mask stay cached
        t = time.process_time()
        fast_marching(case.metric, case.seed, spacing=case.spacing, domain=case.domain,
                      order=order, factoring=0)  # fmt: skip
        best = min(best, time.process_time() - t)
    return best


def varying_rows(sizes, repeat):
    from anigeo.marching.exact import PULLBACKS, pullback, sphere_cap

    rows = [("metric", "n", "order 1", "order 2", "order 2 + fact.", "time 2 / 1")]
    for n in sizes:
        o1, o2, o2f = HFM_PUBLISHED.get(n, (np.nan,) * 3)
        rows.append(("HFM, published (its pull-back)", str(n), f"{o1:.1e}", f"{o2:.1e}",
                     f"{o2f:.1e}", ""))  # fmt: skip
    errs = {}
    for name in [*PULLBACKS, "sphere"]:
        for n in sizes:
            case = sphere_cap(n) if name == "sphere" else pullback(n, name)
            kw = dict(spacing=case.spacing, domain=case.domain)
            e = [case.errors(fast_marching(case.metric, case.seed, order=1, factoring=0, **kw))[0],
                 case.errors(fast_marching(case.metric, case.seed, order=2, factoring=0, **kw))[0],
                 case.errors(fast_marching(case.metric, case.seed, order=2, **kw))[0]]  # fmt: skip
            errs[name, n] = e
            ratio = _march_time(case, 2, repeat) / _march_time(case, 1, repeat)
            tag = "tuned" if name == "shear6" else "held out"
            rows.append((f"{name} ({tag})", str(n), *(f"{v:.1e}" for v in e), f"{ratio:.2f}"))
        lo, hi = sizes[0], sizes[-1]
        obs = [np.log2(errs[name, lo][k] / errs[name, hi][k]) / np.log2((hi - 1) / (lo - 1))
               for k in range(3)]  # fmt: skip
        rows.append((f"  observed order {lo}→{hi}", "", *(f"{v:.2f}" for v in obs), ""))
    return rows


def print_table(rows):
    widths = [max(len(r[k]) for r in rows) for k in range(len(rows[0]))]
    for k, r in enumerate(rows):
        print("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
        if k == 0:
            print("  ".join("-" * w for w in widths))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="512,1024,2048")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--full-runs", type=int, default=20)
    ap.add_argument("--varying-sizes", default="257,513,1025")
    ap.add_argument("--only-varying", action="store_true", help="Only the second table.")
    ap.add_argument(
        "--only-rotating", action="store_true", help="Only the rotating-field rows and the memory."
    )
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    fast_marching(rotating(64), [[3, 3], [40, 40]])  # compile or load the kernels
    print(f"anigeo {anigeo.__version__}, numpy {np.__version__}, {os.cpu_count()} cores")
    if args.only_rotating:
        rows = [("case", "anigeo", "peer / detail", "ratio")]
        print_table(rows + rotating_rows(sizes, args.repeat) + memory_row(max(sizes)))
        return
    if not args.only_varying:
        print_table(first_rows(sizes, args))
        print()
    vsizes = [int(s) for s in args.varying_sizes.split(",")]
    print("mean relative error on the inner half (sphere: within 0.5 R), one seed")
    print_table(varying_rows(vsizes, args.repeat))


def first_rows(sizes, args):
    rows = [("case", "anigeo", "peer / detail", "ratio")]
    rows += isotropic_rows(sizes, args.repeat)
    rows += rotating_rows(sizes, args.repeat)
    rows += insertion_rows(1024, args.full_runs)
    rows += memory_row(max(sizes))
    rows += cli_row()
    return rows


if __name__ == "__main__":
    main()
