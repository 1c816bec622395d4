"""Metric design from images, domains and surfaces (paper §3, eqs. 8-9; DESIGN §6).

Every function returns a :class:`~anigeo.metric.TensorField` (positive
semi-definite, for the structure tensor and its completion) or a
:class:`~anigeo.metric.Metric` (symmetric positive definite) on the grid of
its input, indexed ``[i, j]`` = ``[row, column]``. Lengths are in pixels unless
a ``spacing`` is given.

The grouping chain of the paper is split in stages that can be called alone::

    T = structure_tensor(image, sigma=2.0)           # eq. 8, sparse and reliable near curves
    region = confidence_region(T, eps=0.05)          # Ω_α = {α(T) > 1 - ε}
    Td = complete_tensor_field(T, region)            # Laplace outside Ω_α, Neumann on the border
    H = eigen_mapping(Td, eta=0.05)                  # eq. 9, ψ(μ) = 1 / (η + |μ|)

and :func:`grouping_metric` runs it in one call.
"""

from __future__ import annotations

import time

import numpy as np
from scipy import ndimage

from ._validate import as_bool_mask, grid_spacing
from .metric import Metric, TensorField

__all__ = [
    "structure_tensor",
    "confidence_region",
    "complete_tensor_field",
    "eigen_mapping",
    "grouping_metric",
    "isotropic_image_metric",
    "medial_axis_metric",
    "boundary_distance_metric",
    "surface_metric",
    "parametric_surface_metric",
]

#: Solvers of :func:`complete_tensor_field`; ``"auto"`` is ``"mgcg"``.
COMPLETION_SOLVERS = ("auto", "mgcg", "mg", "rs", "sa", "direct")


# --------------------------------------------------------------------------- validation
def _first_bad(bad: np.ndarray) -> tuple[int, ...]:
    return tuple(int(v) for v in np.unravel_index(int(np.flatnonzero(bad)[0]), bad.shape))


def _as_image(image, name: str = "image", *, channels: bool = True) -> np.ndarray:
    """A float64 array ``(n0, n1)`` or ``(n0, n1, c)``, finite, at least 2x2 pixels."""
    try:
        arr = np.asarray(image)
    except Exception as exc:  # noqa: BLE001 - anything that numpy cannot read
        raise TypeError(f"{name} must be an array, got {type(image).__name__}") from exc
    if arr.dtype == bool:
        arr = arr.astype(np.float64)
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
        raise TypeError(f"{name} must be a numeric array, got dtype {arr.dtype}")
    if np.iscomplexobj(arr):
        raise TypeError(f"{name} must be real, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    ok_ndim = (2, 3) if channels else (2,)
    if arr.ndim not in ok_ndim:
        want = "(n0, n1) or (n0, n1, channels)" if channels else "(n0, n1)"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if arr.shape[0] < 2 or arr.shape[1] < 2 or (arr.ndim == 3 and arr.shape[2] < 1):
        raise ValueError(f"{name} must be at least 2x2 pixels, got shape {arr.shape}")
    fin = np.isfinite(arr) if arr.ndim == 2 else np.isfinite(arr).all(axis=2)
    if not fin.all():
        raise ValueError(f"{name} has a non-finite value (NaN or inf) at pixel {_first_bad(~fin)}")
    return arr


def _as_mask(mask, name: str = "mask") -> np.ndarray:
    m = as_bool_mask(mask, name)
    if m.shape[0] < 2 or m.shape[1] < 2:
        raise ValueError(f"{name} must be at least 2x2 pixels, got shape {m.shape}")
    return m


def _positive(value, name: str, *, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        rel = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {rel}, got {value!r}")
    return v


def _as_field(T, name: str = "T") -> TensorField:
    if not isinstance(T, TensorField):
        raise TypeError(f"{name} must be an anigeo TensorField or Metric, got {type(T).__name__}")
    return T


def _psd(h00, h01, h11) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Project tensors that are PSD up to rounding back onto the PSD cone.

    Rank-one tensors ``v vᵀ`` (a straight edge, or the unsmoothed field) have a
    determinant that rounds to about ``-1e-16 tr²``; the off-diagonal term is
    shrunk by a relative 1e-12 so that :class:`TensorField` accepts them.
    """
    h00 = np.maximum(h00, 0.0)
    h11 = np.maximum(h11, 0.0)
    lim = np.sqrt(h00 * h11) * (1.0 - 1e-12)
    return h00, np.clip(h01, -lim, lim), h11


def _gradient(f: np.ndarray, sigma_grad: float) -> tuple[np.ndarray, np.ndarray]:
    """``(∂f/∂i, ∂f/∂j)`` of a 2-D array, per pixel, after Gaussian smoothing ``sigma_grad``.

    ``mode="reflect"`` mirrors the image at its border, so the derivative
    normal to the border vanishes there (no fake edge along the frame).
    """
    if sigma_grad > 0:
        gi = ndimage.gaussian_filter(f, sigma_grad, order=(1, 0), mode="reflect")
        gj = ndimage.gaussian_filter(f, sigma_grad, order=(0, 1), mode="reflect")
    else:
        gi, gj = np.gradient(f)
    return gi, gj


# --------------------------------------------------------------------------- eq. 8
def structure_tensor(image, *, sigma: float = 2.0, sigma_grad: float = 1.0) -> TensorField:
    """Structure tensor of an image (paper eq. 8): ``T = (v vᵀ) * G_σ``, ``v = (∇f)^⊥``.

    Parameters
    ----------
    image : array_like, shape (n0, n1) or (n0, n1, c)
        Gray or colour image (any value range; the tensor scales as its square).
        For a colour image the rank-one tensors of the channels are summed.
    sigma : float
        Width (standard deviation, pixels) of the Gaussian ``G_σ`` pooling the
        tensor components; 0 keeps the rank-one field ``v vᵀ``.
    sigma_grad : float
        Gaussian pre-smoothing of the image before its gradient, pixels
        (derivative-of-Gaussian filters); 0 uses plain central differences.

    Returns
    -------
    TensorField, shape (n0, n1)
        Positive semi-definite, in (gray level / pixel)². Its first eigenvector
        ``e1`` lies *along* the edges and lines of the image (``v`` is the
        gradient turned by 90°), with eigenvalue ``μ1`` about the squared
        gradient magnitude pooled over ``σ``.

    Raises
    ------
    ValueError
        Non-finite pixels (the message gives the first one), images smaller
        than 2x2, negative widths.
    """
    img = _as_image(image)
    s = _positive(sigma, "sigma", allow_zero=True)
    sg = _positive(sigma_grad, "sigma_grad", allow_zero=True)
    chans = img[..., None] if img.ndim == 2 else img
    t00 = np.zeros(img.shape[:2])
    t01 = np.zeros(img.shape[:2])
    t11 = np.zeros(img.shape[:2])
    for c in range(chans.shape[2]):
        gi, gj = _gradient(np.ascontiguousarray(chans[..., c]), sg)
        # v = (∇f)^⊥ = (-gj, gi): T0 = v vᵀ
        t00 += gj * gj
        t01 -= gi * gj
        t11 += gi * gi
    if s > 0:
        t00, t01, t11 = (ndimage.gaussian_filter(a, s, mode="reflect") for a in (t00, t01, t11))
    return TensorField._from_components(*_psd(t00, t01, t11), "structure tensor")


def confidence_region(T, eps: float = 0.05, *, min_strength: float = 0.0) -> np.ndarray:
    """High-confidence region ``Ω_α = {α(T) > 1 - ε}`` of a tensor field (paper §3).

    Parameters
    ----------
    T : TensorField
        Usually a :func:`structure_tensor`.
    eps : float
        Threshold in ``(0, 1]`` on the anisotropy ``α = (μ1 - μ2)/(μ1 + μ2)``
        (paper: 0.05).
    min_strength : float
        Also require ``tr T >= min_strength · max tr T``. 0 (the paper) keeps
        every anisotropic pixel; a small value (e.g. 1e-3) drops the faint,
        perfectly oriented Gaussian tails far from an isolated straight edge.

    Returns
    -------
    ndarray bool, shape (n0, n1)
        Zero tensors (anisotropy 0) are never in the region.
    """
    T = _as_field(T)
    e = _positive(eps, "eps")
    if e > 1:
        raise ValueError(f"eps must lie in (0, 1], got {eps!r}")
    ms = _positive(min_strength, "min_strength", allow_zero=True)
    region = T.anisotropy() > 1.0 - e
    if ms > 0:
        tr = T.h00 + T.h11
        region &= tr >= ms * tr.max()
    return region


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
    and Galerkin coarse operators (see :mod:`anigeo._design_kernels`). The
    V-cycle is symmetric, so it is used either as the iteration itself
    (``"mg"``) or as the preconditioner of conjugate gradients (``"mgcg"``).
    """

    def __init__(self, unknown: np.ndarray, *, nu: int = 1):
        from . import _design_kernels as K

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
    tol = _positive(tol, "tol")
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
    from . import _design_kernels as K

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


# --------------------------------------------------------------------------- eq. 9
def eigen_mapping(T, eta: float) -> Metric:
    """Metric of eq. 9: eigenvectors of ``T`` kept, eigenvalues mapped by ``ψ(μ) = 1/(η + |μ|)``.

    ``T = μ1 e1 e1ᵀ + μ2 e2 e2ᵀ  ⟹  H = ψ(μ1) e1 e1ᵀ + ψ(μ2) e2 e2ᵀ`` (the
    printed ``e1 e2ᵀ`` of the paper is a typo). For a structure tensor ``e1``
    runs along the curves and ``ψ(μ1) ≤ ψ(μ2)``, so travel along them is cheap.

    Parameters
    ----------
    T : TensorField, shape (n0, n1)
    eta : float
        ``η > 0`` in the units of ``T``; the metric's eigenvalues lie in
        ``(0, 1/η]`` and the anisotropy ratio is ``(η + μ1) / (η + μ2)``.

    Returns
    -------
    Metric, shape (n0, n1)
    """
    T = _as_field(T)
    e = _positive(eta, "eta")
    mu1, mu2, e1 = T.eigen()
    theta = np.arctan2(e1[..., 1], e1[..., 0])
    return Metric.from_eigen(theta, 1.0 / (e + np.abs(mu1)), 1.0 / (e + np.abs(mu2)))


def grouping_metric(
    image,
    *,
    sigma: float = 2.0,
    eps: float = 0.05,
    eta: float = 0.05,
    sigma_grad: float = 1.0,
    normalize: bool = True,
    min_strength: float = 0.01,
    solver: str = "auto",
) -> Metric:
    """The grouping metric of paper §3 in one call.

    :func:`structure_tensor` → :func:`confidence_region` →
    :func:`complete_tensor_field` → :func:`eigen_mapping`.

    Parameters
    ----------
    image : array_like, shape (n0, n1) or (n0, n1, c)
    sigma, sigma_grad : float
        Pooling width and gradient pre-smoothing of :func:`structure_tensor`, pixels.
    eps : float
        Confidence threshold of :func:`confidence_region` (paper: 0.05).
    eta : float
        ``η`` of ``ψ(μ) = 1/(η + |μ|)``. With ``normalize`` (default) the
        structure tensor is first divided by its largest eigenvalue over the
        image, so ``η`` is relative to the strongest feature and does not
        depend on the image's gray-level range.
    normalize : bool
        See ``eta``.
    min_strength : float
        Passed to :func:`confidence_region`. Not in the paper: on a noise-free
        image the faint Gaussian tails around an edge are perfectly oriented
        (``α ≈ 1``) and would enter ``Ω_α`` with values near 0, walling the
        curve in with an isotropic shell; dropping pixels whose trace is
        below 1% of the maximum avoids it (noisy images are unaffected:
        their tails are not anisotropic).
    solver : str
        Passed to :func:`complete_tensor_field`.

    Returns
    -------
    Metric, shape (n0, n1)

    Raises
    ------
    ValueError
        Bad image (NaN pixels, smaller than 2x2), a flat image (zero structure
        tensor) when ``normalize``, an empty confidence region.
    """
    T = structure_tensor(image, sigma=sigma, sigma_grad=sigma_grad)
    if normalize:
        lam1 = T.eigen()[0]
        top = float(lam1.max())
        if top <= 0:
            raise ValueError("image is flat: its structure tensor vanishes everywhere")
        T = TensorField._from_components(T.h00 / top, T.h01 / top, T.h11 / top, "T")
    region = confidence_region(T, eps=eps, min_strength=min_strength)
    if not region.any():
        raise ValueError(
            f"confidence region is empty for eps={eps}: no pixel has anisotropy > {1 - eps:.3g}; "
            "raise eps or sigma"
        )
    Td = complete_tensor_field(T, region, solver=solver)
    return eigen_mapping(Td, eta)


# --------------------------------------------------------------------------- isotropic
def isotropic_image_metric(
    image,
    *,
    epsilon: float = 0.05,
    kind: str = "gradient",
    sigma: float = 2.0,
    sigma_grad: float = 1.0,
) -> Metric:
    """Isotropic metric ``H = W² Id`` from an image (Cohen's minimal paths, 2001).

    Parameters
    ----------
    image : array_like, shape (n0, n1) or (n0, n1, c)
    epsilon : float
        ``ε > 0``, the floor that keeps ``W`` finite and bounds the cost ratio
        (about ``1/ε`` between cheapest and dearest pixel).
    kind : {"gradient", "bright", "dark"}
        ``"gradient"`` (edge-attracting, polarity free):
        ``W = 1 / (ε + g / max g)`` with ``g = sqrt(G_σ * |∇f|²)``, the pooled
        gradient magnitude (``sqrt`` of the trace of the structure tensor);
        pooling over ``σ`` makes the centre line of a thin stroke cheap too,
        where the plain ``|∇f|`` vanishes. ``"bright"``: ``W = ε + 1 - f̂``
        and ``"dark"``: ``W = ε + f̂``, with ``f̂`` the image rescaled to
        ``[0, 1]`` (intensity potentials: bright or dark curves attract).
    sigma : float
        Pooling width for ``"gradient"``, pixels (0: ``g = |∇f|``).
    sigma_grad : float
        Pre-smoothing before the gradient, pixels.

    Returns
    -------
    Metric, shape (n0, n1)
        The distance solves ``|∇U| = W``: ``W`` is a cost per pixel of length.
    """
    img = _as_image(image)
    e = _positive(epsilon, "epsilon")
    if kind == "gradient":
        T = structure_tensor(img, sigma=sigma, sigma_grad=sigma_grad)
        g = np.sqrt(T.h00 + T.h11)
        top = float(g.max())
        W = 1.0 / (e + (g / top if top > 0 else g))
    elif kind in ("bright", "dark"):
        f = img if img.ndim == 2 else img.mean(axis=2)
        lo, hi = float(f.min()), float(f.max())
        fh = (f - lo) / (hi - lo) if hi > lo else np.zeros_like(f)
        W = e + (1.0 - fh if kind == "bright" else fh)
    else:
        raise ValueError(f"kind must be 'gradient', 'bright' or 'dark', got {kind!r}")
    return Metric.isotropic(W)


# --------------------------------------------------------------------------- domains
def _orientation_tensor(indicator: np.ndarray, sigma: float):
    """Unit-trace tensors along the strokes of a 0/1 image, smoothed over ``sigma``."""
    T = structure_tensor(indicator, sigma=sigma, sigma_grad=1.0)
    tr = T.h00 + T.h11
    scale = np.where(tr > 0, tr, 1.0)
    return T.h00 / scale, T.h01 / scale, T.h11 / scale


def _extend_nearest(values: list[np.ndarray], source: np.ndarray) -> list[np.ndarray]:
    """Give every pixel the values of its nearest ``source`` pixel."""
    _, (ii, jj) = ndimage.distance_transform_edt(~source, return_indices=True)
    return [v[ii, jj] for v in values]


def _metric_from_lengths(theta, h_along, h_across) -> Metric:
    """``H`` with unit length ``h_along`` along ``(cos θ, sin θ)``, ``h_across`` across."""
    return Metric.from_eigen(theta, 1.0 / h_along**2, 1.0 / h_across**2)


def medial_axis_metric(
    mask,
    *,
    aspect: float = 3.0,
    size: float | None = None,
    across: float = 4.0,
    sigma: float = 2.0,
    min_size: float = 1.0,
) -> Metric:
    """A metric stretched along the medial axis of a domain (paper Fig. 9).

    The axis direction ``t`` is that of the level lines of the distance to the
    boundary (the structure tensor of the distance map pooled over ``sigma``;
    in an elongated part they run parallel to the walls, hence to the medial
    axis). The local half-width ``R`` is the distance-to-boundary at the
    nearest medial-axis pixel (``skimage.morphology.medial_axis``), smoothed
    over ``sigma``. The grid border counts as boundary.
    The unit lengths are ``h_across`` across the axis and
    ``h_along = a · h_across`` along it, so a unit mesh has triangles
    stretched along the shape.

    Parameters
    ----------
    mask : array_like bool, shape (n0, n1)
        The domain (True inside), not empty.
    aspect : float
        Length ratio ``a >= 1`` between the along- and across-axis unit lengths.
        Where the axis direction is uncertain (junctions, ends: low anisotropy
        ``α`` of the smoothed tangent tensor) the ratio falls to
        ``1 + (a - 1) α``.
    size : float, optional
        Constant ``h_across`` in pixels. By default it follows the local width:
        ``h_across = 2R / across``.
    across : float
        Number of unit lengths across the local width when ``size`` is None.
    sigma : float
        Pooling of the direction field and smoothing of ``R``, pixels.
    min_size : float
        Floor of ``h_across``, pixels (thin parts of the domain).

    Returns
    -------
    Metric, shape (n0, n1)
        Defined on the whole grid (outside ``mask`` the values are meaningless
        but SPD).
    """
    from skimage.morphology import medial_axis

    m = _as_mask(mask)
    if not m.any():
        raise ValueError("mask is empty (no True pixel)")
    a = _positive(aspect, "aspect")
    if a < 1:
        raise ValueError(f"aspect must be >= 1, got {aspect!r}")
    acr = _positive(across, "across")
    s = _positive(sigma, "sigma", allow_zero=True)
    hmin = _positive(min_size, "min_size")
    # A False frame makes the grid border part of the boundary.
    padded = np.pad(m, 1, constant_values=False)
    # skimage breaks ties at random unless given a seed: fix it, so that the metric
    # (and every mesh built on it) is the same from run to run.
    skel, dist = medial_axis(padded, return_distance=True, rng=0)
    skel, dist = skel[1:-1, 1:-1], dist[1:-1, 1:-1]
    if not skel.any():  # a one-pixel-wide domain: the domain is its own axis
        skel = m.copy()
    # The axis direction is the direction of the walls, i.e. of the level lines
    # of the distance map; the skeleton itself is too broken (gaps of several
    # pixels on even widths) to give tangents.
    d = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
    t00, t01, t11 = _orientation_tensor(d, max(s, 1.0))
    (R,) = _extend_nearest([np.maximum(dist, 0.5)], skel)
    if s > 0:
        R = ndimage.gaussian_filter(R, s, mode="nearest")
    conf = TensorField._from_components(*_psd(t00, t01, t11), "axis tensor")
    alpha = conf.anisotropy()
    theta = conf.orientation()
    if size is not None:
        h_across = np.full(m.shape, _positive(size, "size"))
    else:
        h_across = 2.0 * R / acr
    h_across = np.maximum(h_across, hmin)
    h_along = h_across * (1.0 + (a - 1.0) * alpha)
    return _metric_from_lengths(theta, h_along, h_across)


def boundary_distance_metric(
    mask,
    *,
    h_min: float = 1.0,
    h_max: float = 8.0,
    growth: float = 0.2,
    aspect: float = 1.0,
    border_is_wall: bool = True,
) -> Metric:
    """A metric graded by the distance to the walls of a domain.

    The unit length across the walls is ``h(x) = min(h_max, h_min + growth · d(x))``
    with ``d`` the Euclidean distance (pixels) to the nearest pixel outside
    ``mask``: small elements near the walls, growing linearly (rate
    ``growth``) toward the interior.

    Parameters
    ----------
    mask : array_like bool, shape (n0, n1)
        The domain (True inside); it needs at least one wall pixel.
    h_min, h_max : float
        Unit lengths at the wall and far from it, pixels, ``0 < h_min <= h_max``.
    growth : float
        ``dh/dd`` (dimensionless, >= 0).
    aspect : float
        ``>= 1``. With ``aspect > 1`` the field is a boundary layer: the unit
        length *along* the wall is ``min(h_max, aspect · h)``, across it ``h``;
        the directions come from the smoothed gradient of ``d``.
    border_is_wall : bool
        Count the grid border as a wall (needed when ``mask`` has no False
        pixel).

    Returns
    -------
    Metric, shape (n0, n1)
        Isotropic ``Id / h²`` when ``aspect == 1``.
    """
    m = _as_mask(mask)
    if not m.any():
        raise ValueError("mask is empty (no True pixel)")
    lo = _positive(h_min, "h_min")
    hi = _positive(h_max, "h_max")
    if hi < lo:
        raise ValueError(f"h_max must be >= h_min, got h_min={h_min!r}, h_max={h_max!r}")
    g = _positive(growth, "growth", allow_zero=True)
    a = _positive(aspect, "aspect")
    if a < 1:
        raise ValueError(f"aspect must be >= 1, got {aspect!r}")
    if border_is_wall:
        d = ndimage.distance_transform_edt(np.pad(m, 1, constant_values=False))[1:-1, 1:-1]
    else:
        if m.all():
            raise ValueError("mask has no wall pixel (all True) and border_is_wall is False")
        d = ndimage.distance_transform_edt(m)
    h = np.minimum(hi, lo + g * d)
    if a == 1:
        return Metric.isotropic(1.0 / h)
    # The wall normal is the gradient of d; its tensor is sign-free across the medial axis.
    t00, t01, t11 = _orientation_tensor(d, 2.0)
    normal_along_e2 = TensorField._from_components(*_psd(t00, t01, t11), "wall tensor")
    # e1 of a structure tensor runs along the level lines of d, i.e. along the walls.
    theta = normal_along_e2.orientation()
    return _metric_from_lengths(theta, np.minimum(hi, a * h), h)


# --------------------------------------------------------------------------- surfaces
def surface_metric(z, spacing: float = 1.0) -> Metric:
    """First fundamental form of a height field: ``H = Id + ∇z ∇zᵀ`` (paper Fig. 1, right).

    Parameters
    ----------
    z : array_like, shape (n0, n1)
        Heights, in the same physical unit as ``spacing``.
    spacing : float
        Physical size of a pixel. ``∇z`` is taken per physical unit (central
        differences, second-order one-sided at the border), so lengths are
        physical when the metric is used with ``fast_marching(..., spacing=spacing)``.

    Returns
    -------
    Metric, shape (n0, n1)
        The length ``sqrt(dxᵀ H dx)`` of a step ``dx`` in the plane is the
        length of its lift on the surface ``(i, j, z(i, j))``. Exact for
        planes.
    """
    zz = _as_image(z, "z", channels=False)
    h = grid_spacing(spacing)
    gi, gj = np.gradient(zz, h, edge_order=2 if min(zz.shape) >= 3 else 1)
    return Metric._from_components(1.0 + gi * gi, gi * gj, 1.0 + gj * gj, "surface metric")


def parametric_surface_metric(X, spacing: float = 1.0) -> Metric:
    """First fundamental form of a parametrised surface ``(i, j) → X(i, j) ∈ R³``.

    ``H = [[X_i·X_i, X_i·X_j], [X_i·X_j, X_j·X_j]]`` with ``X_i = ∂X/∂i``
    (central differences, per physical unit ``spacing`` of the parameter grid).

    Parameters
    ----------
    X : array_like, shape (n0, n1, 3)
        Points of the surface; ``X = (i, j, z)`` gives :func:`surface_metric`.
    spacing : float
        Physical size of a parameter pixel.

    Returns
    -------
    Metric, shape (n0, n1)

    Raises
    ------
    ValueError
        Non-finite points, or a singular parametrisation (``X_i`` and ``X_j``
        parallel or zero, e.g. at the poles of a latitude-longitude sphere):
        the message names the first such pixel.
    """
    arr = _as_image(X, "X")
    if arr.ndim != 3 or arr.shape[2] != 3:
        raise ValueError(f"X must have shape (n0, n1, 3), got {arr.shape}")
    h = grid_spacing(spacing)
    order = 2 if min(arr.shape[:2]) >= 3 else 1
    xi, xj = np.gradient(arr, h, axis=(0, 1), edge_order=order)
    g00 = np.einsum("...k,...k->...", xi, xi)
    g01 = np.einsum("...k,...k->...", xi, xj)
    g11 = np.einsum("...k,...k->...", xj, xj)
    det = g00 * g11 - g01 * g01
    bad = ~(det > 1e-12 * np.maximum(g00 * g11, np.finfo(float).tiny))
    if bad.any():
        raise ValueError(
            f"X is a singular parametrisation at pixel {_first_bad(bad)} "
            "(X_i and X_j parallel or zero): its first fundamental form is not definite"
        )
    return Metric._from_components(g00, g01, g11, "surface metric")
