"""Diffusion completion (paper §3) at 1024² and 2048²: solvers side by side.

The tensor field is the structure tensor of the noisy dashed-curve image of
the Fig. 5 demo, scaled up; its confidence region (ε = 0.05) is a few percent
of the pixels, so nearly every pixel is an unknown. For each size and solver
the table gives the seconds (assembly of the right-hand side / sparse matrix,
set-up of the hierarchy or factorisation, solve of the 3 components, total
wall time of the call), the iterations per component and the largest final
relative residual ``|b - A x| / |b|`` (recomputed from the solution). Run::

    python benchmarks/completion.py            # mgcg, mg, rs, sa at 1024² and 2048²
    python benchmarks/completion.py --direct   # also SuperLU at 1024² (> 15 min here)

Solvers (see :func:`anigeo.complete_tensor_field`): ``mgcg`` numba geometric
multigrid V-cycle as CG preconditioner (the default), ``mg`` the same
V-cycles alone, ``rs`` / ``sa`` pyamg Ruge-Stüben / smoothed aggregation
(one hierarchy for the 3 components) preconditioning CG. The numba kernels
are compiled (or loaded from their cache) by a small warm-up call first.

``OPENBLAS_NUM_THREADS=1`` is set here (unless already set): on a shared
machine the CG dot products are tiny and BLAS threads only add contention.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402 - after the thread setting, before numpy is imported
import time  # noqa: E402

import numpy as np  # noqa: E402

from anigeo.demos.fig_05_design import dashed_curves  # noqa: E402
from anigeo.metric import (  # noqa: E402
    complete_tensor_field,
    confidence_region,
    structure_tensor,
)


def _warm_up() -> None:
    """Compile or load the numba kernels outside the timings."""
    T = structure_tensor(dashed_curves(96), sigma=1.5, sigma_grad=1.5)
    region = confidence_region(T, eps=0.05, min_strength=0.01)
    for solver in ("mgcg", "mg"):
        complete_tensor_field(T, region, solver=solver)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024, 2048])
    ap.add_argument("--solvers", nargs="+", default=["mgcg", "mg", "rs", "sa"])
    ap.add_argument("--direct", action="store_true", help="also time SuperLU at sizes <= 1024")
    ap.add_argument("--tol", type=float, default=1e-6)
    ap.add_argument("--repeat", type=int, default=1, help="runs per solver; the fastest is shown")
    args = ap.parse_args()
    t = time.perf_counter()
    _warm_up()
    print(f"numba warm-up (compile or cache load): {time.perf_counter() - t:.2f} s")
    head = (
        f"{'size':>6} {'region%':>7} {'unknowns':>9} {'solver':>7} {'assemble':>8} "
        f"{'setup':>6} {'solve':>6} {'total s':>7} {'its/comp':>9} {'max relres':>10}"
    )
    print(head)
    print("-" * len(head))
    for n in args.sizes:
        T = structure_tensor(dashed_curves(n), sigma=1.5, sigma_grad=1.5)
        region = confidence_region(T, eps=0.05, min_strength=0.01)
        solvers = list(args.solvers) + (["direct"] if args.direct and n <= 1024 else [])
        ref = None
        for solver in solvers:
            best = None
            for _ in range(max(1, args.repeat)):
                t = time.perf_counter()
                Td, info = complete_tensor_field(
                    T, region, solver=solver, tol=args.tol, return_info=True
                )
                total = time.perf_counter() - t
                if best is None or total < best[0]:
                    best = (total, info)
            total, info = best
            comps = Td.components()
            if ref is None:
                ref = comps
                diff = ""
            else:  # agreement with the first solver, relative to the field's range
                span = float(np.ptp(ref[..., [0, 2]]))
                diff = f"  (max |diff| vs {solvers[0]}: {np.abs(comps - ref).max() / span:.1e})"
            its = "/".join(str(k) for k in info["iterations"])
            print(
                f"{n:>6} {100 * region.mean():>7.2f} {info['unknowns']:>9} {solver:>7} "
                f"{info['assembly_s']:>8.2f} {info['setup_s']:>6.2f} {info['solve_s']:>6.2f} "
                f"{total:>7.2f} {its:>9} {max(info['residuals']):>10.1e}{diff}",
                flush=True,
            )


if __name__ == "__main__":
    main()
