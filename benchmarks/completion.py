"""Diffusion completion (paper §3) at 1024² and 2048²: solver, seconds, iterations, residual.

The tensor field is the structure tensor of the noisy dashed-curve image of
the Fig. 5 demo, scaled up; its confidence region (ε = 0.05) is a few percent
of the pixels, so nearly every pixel is an unknown. Run::

    python benchmarks/completion.py            # rs and sa at 1024² and 2048²
    python benchmarks/completion.py --direct   # also scipy's SuperLU at 1024² (slow)

Set ``OPENBLAS_NUM_THREADS=1`` on a shared machine: the CG dot products are
tiny and BLAS threads only add contention.
"""

from __future__ import annotations

import argparse
import time

from anigeo.demos.fig_05_design import dashed_curves
from anigeo.design import complete_tensor_field, confidence_region, structure_tensor


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024, 2048])
    ap.add_argument("--solvers", nargs="+", default=["rs", "sa"])
    ap.add_argument("--direct", action="store_true", help="also time SuperLU at sizes <= 1024")
    ap.add_argument("--tol", type=float, default=1e-6)
    args = ap.parse_args()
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
        for solver in solvers:
            t = time.perf_counter()
            _, info = complete_tensor_field(
                T, region, solver=solver, tol=args.tol, return_info=True
            )
            total = time.perf_counter() - t
            its = "/".join(str(k) for k in info["iterations"])
            print(
                f"{n:>6} {100 * region.mean():>7.2f} {info['unknowns']:>9} {solver:>7} "
                f"{info['assembly_s']:>8.2f} {info['setup_s']:>6.2f} {info['solve_s']:>6.2f} "
                f"{total:>7.2f} {its:>9} {max(info['residuals']):>10.1e}",
                flush=True,
            )


if __name__ == "__main__":
    main()
