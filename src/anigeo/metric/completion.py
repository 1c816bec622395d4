"""Completion of a sparse tensor field by Laplace interpolation (paper §3).

See docs/design.md, "Laplace completion".

The tensor components are harmonic outside the confidence region, equal to
the field inside it, with Neumann conditions on the grid's border; solved by
a geometric multigrid (alone or as a CG preconditioner) or by pyamg / SuperLU.
"""

from __future__ import annotations

import time

import numpy as np

from .._validate import positive_number
from ._common import _as_field, _psd
from .tensor import TensorField

__all__ = ["complete_tensor_field", "COMPLETION_SOLVERS"]

#: Solvers of :func:`complete_tensor_field`; ``"auto"`` is ``"mgcg"``.
COMPLETION_SOLVERS = ("auto", "mgcg", "mg", "rs", "sa", "direct")


# --------------------------------------------------------------------------- completion
def _laplace_system(region: np.ndarray):
    """The Laplacian restricted to the unknowns (pixels outside ``region``).

    Uses the 4-neighbour graph Laplacian of the grid: a border pixel simply has
    fewer neighbours, which is the reflecting (Neumann) condition. Returns the
    sparse matrix ``A`` (SPD when the region is not empty), the flat indices
    of the unknowns, and the couplings ``(row, known pixel)`` feeding the
    right-hand side.
    """
    import scipy.sparse as sp

    n0, n1 = region.shape
    N = n0 * n1
    unk = ~region.ravel()
    idx = np.full(N, -1, dtype=np.int64)
    m = int(unk.sum())
    idx[unk] = np.arange(m)
    flat = np.arange(N, dtype=np.int64).reshape(n0, n1)
    p = np.concatenate([flat[:-1, :].ravel(), flat[:, :-1].ravel()])
    q = np.concatenate([flat[1:, :].ravel(), flat[:, 1:].ravel()])
    deg = np.bincount(p, minlength=N) + np.bincount(q, minlength=N)
    up, uq = unk[p], unk[q]
    both = up & uq
    ip, iq = idx[p[both]], idx[q[both]]
    diag = np.arange(m)
    rows = np.concatenate([ip, iq, diag])
    cols = np.concatenate([iq, ip, diag])
    vals = np.concatenate([-np.ones(2 * ip.size), deg[unk].astype(np.float64)])
    A = sp.csr_matrix((vals, (rows, cols)), shape=(m, m))
    s1 = up & ~uq
    s2 = uq & ~up
    rhs_rows = np.concatenate([idx[p[s1]], idx[q[s2]]])
    rhs_known = np.concatenate([q[s1], p[s2]])
    return A, np.flatnonzero(unk), rhs_rows, rhs_known


#: Coarsening stops when a level has at most this many points; the coarsest
#: level is solved with a dense pseudo-inverse.
MG_COARSEST = 400


class _Multigrid:
    """Geometric multigrid for the masked graph Laplacian, three right-hand sides at once.

    Vertex-centred coarsening, bilinear prolongation ``P``, restriction ``Pᵀ``
    and Galerkin coarse operators (see :mod:`anigeo.metric._kernels`). The
    V-cycle is symmetric, so it is used either as the iteration itself
    (``"mg"``) or as the preconditioner of conjugate gradients (``"mgcg"``).
    """

    def __init__(self, unknown: np.ndarray, *, nu: int = 1):
        from . import _kernels as K

        self.K = K
        self.nu = int(nu)
        self.unknown = np.ascontiguousarray(unknown)
        shape = self.unknown.shape
        self.stencils: list[np.ndarray] = []  # coarse levels 1, 2, ...
        self.active: list[np.ndarray] = [self.unknown]
        S_prev = None
        while shape[0] * shape[1] > MG_COARSEST and max(shape) > 1:
            shape = ((shape[0] + 1) // 2, (shape[1] + 1) // 2)
            S = np.empty(shape + (9,))
            if S_prev is None:
                K.galerkin_fine(self.unknown, shape[0], shape[1], S)
            else:
                K.galerkin_coarse(S_prev, shape[0], shape[1], S)
            K.clean_stencil(S, 1e-13)
            self.stencils.append(S)
            self.active.append(S[..., 4] != 0.0)
            S_prev = S
        if S_prev is None:  # tiny grid: the fine level is the coarsest
            S_prev = np.empty(shape + (9,))
            self._fine_as_stencil(S_prev)
            self.coarsest_is_fine = True
        else:
            self.coarsest_is_fine = False
        M = K.stencil_matrix(S_prev)
        self.coarse_pinv = np.linalg.pinv(M, rcond=1e-13, hermitian=True)
        self.shapes = [self.unknown.shape] + [S.shape[:2] for S in self.stencils]
        n = len(self.shapes)
        # Work arrays per level: x (solution), b (right-hand side), r (residual).
        self.x = [None] + [np.empty(s + (3,)) for s in self.shapes[1:]]
        self.b = [None] + [np.empty(s + (3,)) for s in self.shapes[1:]]
        self.r = [np.empty(s + (3,)) for s in self.shapes]
        self.sq = np.empty(3)
        self.levels = n

    def _fine_as_stencil(self, S: np.ndarray) -> None:
        """The fine masked Laplacian as a 9-point stencil (tiny grids only)."""
        u = self.unknown
        n0, n1 = u.shape
        S[...] = 0.0
        deg = np.full((n0, n1), 4.0)
        deg[0, :] -= 1
        deg[-1, :] -= 1
        deg[:, 0] -= 1
        deg[:, -1] -= 1
        S[..., 4] = np.where(u, deg, 0.0)
        S[1:, :, 1] = -(u[1:, :] & u[:-1, :]).astype(np.float64)
        S[:-1, :, 7] = -(u[:-1, :] & u[1:, :]).astype(np.float64)
        S[:, 1:, 3] = -(u[:, 1:] & u[:, :-1]).astype(np.float64)
        S[:, :-1, 5] = -(u[:, :-1] & u[:, 1:]).astype(np.float64)

    def _coarsest(self, b: np.ndarray, x: np.ndarray) -> None:
        x[...] = (self.coarse_pinv @ b.reshape(-1, 3)).reshape(x.shape)

    def vcycle(self, b: np.ndarray, x: np.ndarray, zero_start: bool) -> None:
        """Improve ``x`` for ``A x = b`` by one V-cycle (``x`` ignored if ``zero_start``)."""
        K = self.K
        if self.coarsest_is_fine:
            self._coarsest(b, x)
            x[~self.unknown] = 0.0
            return
        u = self.unknown
        for s in range(self.nu):
            K.fine_rbgs(u, x, b, 0, zero_start and s == 0)
        K.fine_residual(u, x, b, self.r[0], self.sq)
        K.restrict(self.r[0], self.b[1])
        self._coarse_cycle(1)
        K.prolong_add(self.x[1], x, u)
        for _ in range(self.nu):
            K.fine_rbgs(u, x, b, 1, False)

    def _coarse_cycle(self, lev: int) -> None:
        K = self.K
        x, b = self.x[lev], self.b[lev]
        if lev == self.levels - 1:
            self._coarsest(b, x)
            return
        S = self.stencils[lev - 1]
        for s in range(self.nu):
            K.coarse_gs(S, x, b, True, s == 0)
        K.coarse_residual(S, x, b, self.r[lev])
        K.restrict(self.r[lev], self.b[lev + 1])
        self._coarse_cycle(lev + 1)
        K.prolong_add(self.x[lev + 1], x, self.active[lev])
        for _ in range(self.nu):
            K.coarse_gs(S, x, b, False, False)

    def solve(self, b: np.ndarray, *, tol: float, maxiter: int, cg: bool):
        """Solve ``A x = b`` for the 3 components to relative residual ``tol``.

        Returns ``x``, the iterations per component (the first one where its
        residual reached ``tol``) and the final true relative residuals.
        """
        K = self.K
        u = self.unknown
        nb = np.empty(3)
        K.dot3(b, b, nb)
        nb = np.sqrt(nb)
        scale = np.where(nb > 0, nb, 1.0)
        its = np.zeros(3, dtype=np.int64)
        done = nb == 0
        x = np.zeros_like(b)
        sq = np.empty(3)
        if cg:
            r = b.copy()
            z = np.empty_like(b)
            q = np.empty_like(b)
            self.vcycle(r, z, True)
            p = z.copy()
            rz = np.empty(3)
            K.dot3(r, z, rz)
            pq = np.empty(3)
            for it in range(1, maxiter + 1):
                K.fine_apply(u, p, q, pq)
                alpha = np.where(done | (pq <= 0), 0.0, rz / np.where(pq > 0, pq, 1.0))
                K.cg_step(x, r, p, q, alpha, sq)
                its[~done] = it
                done |= np.sqrt(sq) <= tol * scale
                if done.all():
                    break
                self.vcycle(r, z, True)
                rz_new = np.empty(3)
                K.dot3(r, z, rz_new)
                beta = np.where(done | (rz <= 0), 0.0, rz_new / np.where(rz > 0, rz, 1.0))
                K.cg_direction(p, z, beta)
                rz = rz_new
        else:
            for it in range(1, maxiter + 1):
                self.vcycle(b, x, it == 1)
                K.fine_residual(u, x, b, self.r[0], sq)
                its[~done] = it
                done |= np.sqrt(sq) <= tol * scale
                if done.all():
                    break
        K.fine_residual(u, x, b, self.r[0], sq)
        return x, its, np.sqrt(sq) / scale


def complete_tensor_field(
    T,
    region,
    *,
    solver: str = "auto",
    tol: float = 1e-6,
    maxiter: int = 200,
    return_info: bool = False,
):
    """Dense tensor field ``T^d`` by diffusion of ``T`` from a region (paper §3).

    Each component ``T00, T01, T11`` solves Laplace's equation ``ΔT^d = 0``
    outside ``region`` with the Dirichlet values ``T^d = T`` on ``region`` and
    reflecting (Neumann) conditions on the image border: the steady state of
    the heat diffusion of the paper. The operator is the 4-neighbour graph
    Laplacian of the grid (a border pixel has fewer neighbours: Neumann),
    restricted to the pixels outside ``region``; the three components share it
    and are solved together.

    Parameters
    ----------
    T : TensorField, shape (n0, n1)
    region : array_like bool, shape (n0, n1)
        Pixels where ``T`` is trusted, e.g. :func:`confidence_region`.
    solver : {"auto", "mgcg", "mg", "rs", "sa", "direct"}
        ``"mgcg"``: conjugate gradients preconditioned by one V-cycle of a
        geometric multigrid (numba; Galerkin coarse grids, bilinear
        prolongation, Gauss-Seidel smoothing, the three components in one
        pass), the fastest measured (about 1 s at 1024², 4 s at 2048² on 2 shared
        cores, see ``benchmarks/completion.py``); ``"mg"``: the same V-cycles as the
        iteration itself (no CG); ``"rs"``: pyamg Ruge-Stüben AMG as a CG
        preconditioner, one hierarchy for the three components; ``"sa"``:
        pyamg smoothed aggregation; ``"direct"``: scipy's sparse LU (SuperLU),
        exact but slow and memory hungry beyond ~500² unknowns. ``"auto"`` is
        ``"mgcg"``.
    tol : float
        Relative residual ``|b - A x| / |b|`` of the iterative solvers, per
        component. Each component is solved for its deviation from the mean
        Dirichlet value, so a field constant on the region is reproduced
        exactly and ``tol`` is relative to the field's variation, not to its
        offset. The default 1e-6 gives errors of a few 1e-6 of that variation
        with ``"mgcg"`` and ``"rs"`` (measured at 1024² against a 1e-12 solve;
        about 3e-7 on the 64²-128² tests against ``spsolve``). ``"mg"`` stops at
        the same residual with a larger error in the smooth modes (3e-4 at
        1024²): give it a tol 100 times smaller.
    maxiter : int
        Iteration cap of the iterative solvers (CG iterations or V-cycles).
    return_info : bool
        Also return a dict ``{"solver", "unknowns", "iterations" (per component),
        "residuals" (final relative residual per component, recomputed from
        the solution), "setup_s", "solve_s", "assembly_s"}``; for the
        multigrid solvers ``"levels"`` too.

    Returns
    -------
    TensorField, shape (n0, n1)  (and the info dict when ``return_info``)
        Equal to ``T`` on ``region``. The harmonic extension of PSD data is a
        convex combination of it, so the result is PSD (rounding is projected
        away).

    Raises
    ------
    ValueError
        Empty region (nothing to diffuse: lower the threshold, e.g. a larger
        ``eps`` in :func:`confidence_region`), shape mismatch, unknown solver.
        A region covering every pixel returns ``T`` unchanged.
    RuntimeError
        An iterative solver ended above ``10 tol`` after ``maxiter`` iterations.

    Examples
    --------
    Tensors known on the first and last columns only; the harmonic
    completion blends them linearly in between:

    >>> import numpy as np
    >>> from anigeo import TensorField, complete_tensor_field
    >>> data = np.zeros((30, 41, 3))
    >>> data[:, 0, 0] = 1.0  # T00 = 1 on the left column
    >>> data[:, -1, 2] = 1.0  # T11 = 1 on the right one
    >>> region = np.zeros((30, 41), bool)
    >>> region[:, [0, -1]] = True
    >>> Td = complete_tensor_field(TensorField(data), region)
    >>> round(float(Td.h00[7, 20]), 3), round(float(Td.h11[7, 20]), 3)
    (0.5, 0.5)
    """
    T = _as_field(T)
    reg = np.asarray(region)
    if reg.dtype != bool:
        raise TypeError(f"region must be a boolean array, got dtype {reg.dtype}")
    if reg.shape != T.shape:
        raise ValueError(f"region has shape {reg.shape}, the tensor field {T.shape}")
    if solver not in COMPLETION_SOLVERS:
        names = ", ".join(repr(s) for s in COMPLETION_SOLVERS)
        raise ValueError(f"solver must be one of {names}, got {solver!r}")
    tol = positive_number(tol, "tol")
    if not reg.any():
        raise ValueError(
            "region is empty: no pixel to diffuse from (the image may be flat or too noisy; "
            "raise eps in confidence_region or pass a non-empty region)"
        )
    info = {"solver": "none", "unknowns": 0, "iterations": [], "residuals": []}
    info.update(assembly_s=0.0, setup_s=0.0, solve_s=0.0)
    comps = [T.h00, T.h01, T.h11]
    if reg.all():
        out = TensorField._from_components(*comps, "completed field")
        return (out, info) if return_info else out
    if solver == "auto":
        solver = "mgcg"
    # Deviation from the mean Dirichlet value: the system for a constant field has b = 0.
    means = np.array([float(c[reg].mean()) for c in comps])
    if solver in ("mg", "mgcg"):
        out = _complete_multigrid(comps, reg, means, solver, tol, maxiter, info)
    else:
        out = _complete_sparse(comps, reg, means, solver, tol, maxiter, info)
    if solver != "direct" and max(info["residuals"]) > 10 * tol:
        raise RuntimeError(
            f"completion did not converge: relative residuals {info['residuals']} > tol={tol} "
            f"after maxiter={maxiter}"
        )
    field = TensorField._from_components(*_psd(*out), "completed field")
    return (field, info) if return_info else field


def _complete_multigrid(comps, reg, means, solver, tol, maxiter, info):
    """The ``"mg"`` / ``"mgcg"`` paths of :func:`complete_tensor_field`."""
    from . import _kernels as K

    t0 = time.perf_counter()
    unknown = ~reg
    values = np.stack(comps, axis=-1)
    b = np.empty_like(values)
    K.dirichlet_rhs(unknown, values, means, b)
    t1 = time.perf_counter()
    mg = _Multigrid(unknown)
    t2 = time.perf_counter()
    x, its, res = mg.solve(b, tol=tol, maxiter=maxiter, cg=solver == "mgcg")
    x += means
    out = [np.where(unknown, x[..., k], comps[k]) for k in range(3)]
    info.update(solver=solver, unknowns=int(unknown.sum()), levels=mg.levels)
    info.update(assembly_s=t1 - t0, setup_s=t2 - t1, solve_s=time.perf_counter() - t2)
    info["iterations"] = [int(k) for k in its]
    info["residuals"] = [float(v) for v in res]
    return out


def _complete_sparse(comps, reg, means, solver, tol, maxiter, info):
    """The pyamg (``"rs"``, ``"sa"``) and SuperLU (``"direct"``) completion paths."""
    t0 = time.perf_counter()
    A, unknown, rhs_rows, rhs_known = _laplace_system(reg)
    m = A.shape[0]
    info.update(solver=solver, unknowns=m)
    t1 = time.perf_counter()
    info["assembly_s"] = t1 - t0

    if solver == "direct":
        from scipy.sparse.linalg import splu

        lu = splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A")
        t2 = time.perf_counter()

        def solve(b):
            return lu.solve(b), 0
    else:
        import pyamg

        # One forward Gauss-Seidel sweep before and one backward sweep after keeps
        # the V-cycle symmetric (needed by CG) at half the cost of symmetric sweeps.
        smooth = {
            "presmoother": ("gauss_seidel", {"sweep": "forward"}),
            "postsmoother": ("gauss_seidel", {"sweep": "backward"}),
        }
        if solver == "rs":
            ml = pyamg.ruge_stuben_solver(A, **smooth)
        else:
            ml = pyamg.smoothed_aggregation_solver(A, symmetry="hermitian", **smooth)
        t2 = time.perf_counter()

        def solve(b):
            res: list[float] = []
            x = ml.solve(b, tol=tol, maxiter=maxiter, accel="cg", residuals=res)
            return x, len(res) - 1

    info["setup_s"] = t2 - t1
    out = []
    for comp, c in zip(comps, means, strict=True):
        flat = comp.ravel()
        b = np.bincount(rhs_rows, weights=flat[rhs_known] - c, minlength=m)
        full = np.array(flat, copy=True)
        nb = float(np.linalg.norm(b))
        if nb == 0.0:
            x, its, rel = np.zeros(m), 0, 0.0
        else:
            x, its = solve(b)
            rel = float(np.linalg.norm(b - A @ x) / nb)
        full[unknown] = c + x
        info["iterations"].append(int(its))
        info["residuals"].append(rel)
        out.append(full.reshape(comp.shape))
    info["solve_s"] = time.perf_counter() - t2
    return out
