"""Single source of the random cases and property checks of issue 10.

Used by the hypothesis suite (``tests/test_properties*.py``) and by the fuzz
benchmark (``benchmarks/fuzz.py``, which puts ``tests/`` on ``sys.path`` and
imports this module). Nothing here depends on pytest or hypothesis at import
time, so the benchmark runs without them.

How a case is made
------------------
Every case family has a parameter *space* (:class:`Space`): a few named
parameters with their ranges, plus a ``seed`` integer that drives everything
else (field details, mask shapes, seed positions). The same space gives

- :meth:`Space.draw`, parameters drawn from a seeded ``numpy.random.Generator``
  (the fuzz benchmark), and
- :meth:`Space.strategy`, a hypothesis strategy of the same dictionaries
  (the tests, which can then shrink sizes and ratios, not only the seed).

A ``make_*`` function turns a parameter dictionary into the case, and a
``check_*`` function runs the library on it and returns ``{property: message
or None}`` (None: the property holds). A failure is reproduced from its
printed parameters alone: ``check_fm(dict(...))``.

Tolerances
----------
Each bound below says how it was set: what the scheme achieves on today's
code with ``factoring=0`` (the plain scheme, which the issue found clean), and
how far the known bugs fall outside it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

# --------------------------------------------------------------------------- spaces


@dataclass(frozen=True)
class Int:
    """An integer parameter in ``[lo, hi]`` (both included)."""

    lo: int
    hi: int


@dataclass(frozen=True)
class Float:
    """A float parameter in ``[lo, hi]``, drawn uniformly in ``log`` if ``log``."""

    lo: float
    hi: float
    log: bool = False


@dataclass(frozen=True)
class Choice:
    """One of a fixed tuple of values."""

    options: tuple


class Space:
    """Named parameters of a case family, drawable by numpy or by hypothesis.

    Parameters
    ----------
    **params : Int, Float or Choice
        The parameters; a ``seed`` ``Int(0, 2**31 - 1)`` is always added.
    """

    def __init__(self, **params):
        self.params = dict(params)
        self.params["seed"] = Int(0, 2**31 - 1)

    def draw(self, rng: np.random.Generator) -> dict:
        """Parameters drawn from ``rng`` (the fuzz benchmark's cases).

        Parameters
        ----------
        rng : numpy.random.Generator

        Returns
        -------
        dict
            Plain Python values (printable, so a failure can be replayed).
        """
        out = {}
        for name, p in self.params.items():
            if isinstance(p, Int):
                out[name] = int(rng.integers(p.lo, p.hi + 1))
            elif isinstance(p, Float):
                if p.log:
                    v = math.exp(rng.uniform(math.log(p.lo), math.log(p.hi)))
                else:
                    v = rng.uniform(p.lo, p.hi)
                out[name] = round(float(v), 6)
            else:
                out[name] = p.options[int(rng.integers(len(p.options)))]
        return out

    def strategy(self):
        """A hypothesis strategy of the same parameter dictionaries.

        Returns
        -------
        hypothesis.strategies.SearchStrategy
        """
        from hypothesis import strategies as st

        parts = {}
        for name, p in self.params.items():
            if isinstance(p, Int):
                parts[name] = st.integers(p.lo, p.hi)
            elif isinstance(p, Float):
                # Rounded like draw(), so a printed case replays exactly.
                parts[name] = st.floats(p.lo, p.hi).map(lambda v: round(v, 6))
            else:
                parts[name] = st.sampled_from(p.options)
        return st.fixed_dictionaries(parts)


# --------------------------------------------------------------------------- fields


def random_metric(shape, kind: str, ratio: float, rng: np.random.Generator):
    """A random SPD field with eigenvalue ratio ``λmax/λmin`` up to ``ratio`` per pixel.

    Parameters
    ----------
    shape : (int, int)
    kind : {"constant", "smooth", "piecewise", "pixel"}
        ``"smooth"``: orientation, ratio and scale vary like low sines;
        ``"piecewise"``: 2 to 4 regions (Voronoi cells of random points), each
        constant, with jumps across region borders; ``"pixel"``: every pixel
        drawn independently (the hardest case for the stencils).
    ratio : float
        Largest anisotropy ``λ1/λ2`` (≥ 1) at any pixel.
    rng : numpy.random.Generator

    Returns
    -------
    anigeo.Metric
    """
    n0, n1 = shape
    lr = math.log(ratio)
    if kind == "constant":
        th = rng.uniform(0, np.pi)
        return _eigen(
            np.full(shape, th), np.full(shape, ratio), np.full(shape, rng.uniform(0.5, 2))
        )
    if kind == "smooth":
        ii, jj = np.mgrid[0:n0, 0:n1].astype(float)
        f = rng.uniform(0.05, 0.4, 6)
        ph = rng.uniform(0, 2 * np.pi, 6)
        th = rng.uniform(0, np.pi) + rng.uniform(0, 2) * np.sin(f[0] * ii + ph[0]) * np.cos(
            f[1] * jj + ph[1]
        )
        r = np.exp(lr * (0.5 + 0.5 * np.sin(f[2] * ii + f[3] * jj + ph[2])))
        s = np.exp(0.7 * np.sin(f[4] * ii + ph[4]) * np.cos(f[5] * jj + ph[5]))
        return _eigen(th, r, s)
    if kind == "piecewise":
        k = int(rng.integers(2, 5))
        centres = rng.uniform(0, 1, (k, 2)) * [n0 - 1, n1 - 1]
        ii, jj = np.mgrid[0:n0, 0:n1]
        reg = np.argmin(
            (ii[..., None] - centres[:, 0]) ** 2 + (jj[..., None] - centres[:, 1]) ** 2, -1
        )
        th = rng.uniform(0, np.pi, k)[reg]
        r = np.exp(rng.uniform(0, lr, k))[reg]
        r[reg == 0] = ratio  # the largest ratio is always present
        s = np.exp(rng.uniform(-1, 1, k))[reg]
        return _eigen(th, r, s)
    if kind == "pixel":
        th = rng.uniform(0, np.pi, shape)
        r = np.exp(rng.uniform(0, lr, shape))
        s = np.exp(rng.uniform(-1, 1, shape))
        return _eigen(th, r, s)
    raise ValueError(f"unknown field kind {kind!r}")


def _eigen(theta, r, s):
    """Metric with eigenvalues ``s·r`` along θ and ``s`` across it."""
    from anigeo import Metric

    return Metric.from_eigen(theta, s * r, s)


def random_mask(shape, kind: str, rng: np.random.Generator):
    """A random domain mask, or None.

    Parameters
    ----------
    shape : (int, int)
    kind : {"none", "holes", "blobs"}
        ``"holes"``: the grid minus 1 to 3 disks and walls (walls 1 to 4 px
        thick, so some are thinner than long stencil offsets); ``"blobs"``:
        a thresholded smoothed noise, often several components and holes.
    rng : numpy.random.Generator

    Returns
    -------
    ndarray bool or None
        Never empty.
    """
    n0, n1 = shape
    if kind == "none":
        return None
    ii, jj = np.mgrid[0:n0, 0:n1]
    if kind == "holes":
        m = np.ones(shape, bool)
        for _ in range(int(rng.integers(1, 4))):
            if rng.random() < 0.5:
                ci, cj = rng.uniform(0, n0 - 1), rng.uniform(0, n1 - 1)
                r = rng.uniform(1.5, max(2.0, min(n0, n1) / 4))
                m &= (ii - ci) ** 2 + (jj - cj) ** 2 > r * r
            else:
                t = int(rng.integers(1, 5))
                if rng.random() < 0.5:
                    j0 = int(rng.integers(0, max(1, n1 - t)))
                    i0, i1 = sorted(rng.integers(0, n0 + 1, 2))
                    m[i0:i1, j0 : j0 + t] = False
                else:
                    i0 = int(rng.integers(0, max(1, n0 - t)))
                    j0, j1 = sorted(rng.integers(0, n1 + 1, 2))
                    m[i0 : i0 + t, j0:j1] = False
    elif kind == "blobs":
        f = ndimage.gaussian_filter(rng.standard_normal(shape), rng.uniform(1.0, 3.0))
        m = f > np.quantile(f, rng.uniform(0.1, 0.5))
    else:
        raise ValueError(f"unknown mask kind {kind!r}")
    if not m.any():
        m[int(rng.integers(n0)), int(rng.integers(n1))] = True
    return m


def random_seeds(shape, mask, k: int, rng: np.random.Generator, subpixel: bool):
    """``k`` seeds (fewer if the domain is smaller) in distinct domain pixels.

    With ``subpixel`` each seed moves by up to 0.45 px from its pixel centre
    (staying in the grid), so its nearest pixel is unchanged.
    """
    inside = np.argwhere(np.ones(shape, bool) if mask is None else mask)
    pick = rng.choice(len(inside), size=min(k, len(inside)), replace=False)
    pts = inside[pick].astype(float)
    if subpixel:
        pts += rng.uniform(-0.45, 0.45, pts.shape)
        pts = np.clip(pts, 0, np.array(shape) - 1)
    return pts


def eig_range(metric, mask=None) -> tuple[float, float]:
    """Global ``(λmin, λmax)`` of a metric over the grid (or the mask's pixels)."""
    lam1, lam2, _ = metric.eigen()
    if mask is not None:
        lam1, lam2 = lam1[mask], lam2[mask]
    return float(lam2.min()), float(lam1.max())


def nearest_seed_distance(shape, seeds) -> np.ndarray:
    """Euclidean distance (pixels) from every pixel centre to its nearest seed."""
    ii, jj = np.mgrid[0 : shape[0], 0 : shape[1]].astype(float)
    d = np.full(shape, np.inf)
    for s in seeds:
        d = np.minimum(d, np.hypot(ii - s[0], jj - s[1]))
    return d


# --------------------------------------------------------------------------- fast marching

FM_SPACE = Space(
    n0=Int(8, 40),
    n1=Int(8, 40),
    field=Choice(("constant", "smooth", "piecewise", "pixel")),
    ratio=Float(1.0, 100.0, log=True),
    mask=Choice(("none", "none", "holes", "blobs")),
    n_seeds=Choice((1, 1, 2, 3, 5)),
    factoring=Choice(("default", 0.0)),
    subpixel=Choice((False, False, True)),
)


def make_fm(p: dict):
    """The fast marching case of parameters ``p`` (see :data:`FM_SPACE`).

    Returns
    -------
    metric : anigeo.Metric
    mask : ndarray bool or None
    seeds : ndarray, shape (k, 2)
    factoring : float or None
        None for the library's default.
    """
    rng = np.random.default_rng(p["seed"])
    shape = (p["n0"], p["n1"])
    metric = random_metric(shape, p["field"], p["ratio"], rng)
    mask = random_mask(shape, p["mask"], rng)
    seeds = random_seeds(shape, mask, p["n_seeds"], rng, p["subpixel"])
    fac = None if p["factoring"] == "default" else float(p["factoring"])
    return metric, mask, seeds, fac


#: Lower bound ``U ≥ √λmin · (LOWER_C · d − LOWER_A)`` with ``d`` the Euclidean
#: distance (px) to the nearest seed. Measured on 3,000 plain-scheme cases
#: (``factoring=0``): one seed never goes below ``1.000 √λmin d``; with several
#: seeds a pixel whose upwind neighbours come from two seeds is updated as if
#: one plane wave came from both, an additive deficit of at most 0.29 px
#: (ratio 0.857 at d = 2). So c = 0.9 with no additive slack for one seed, and
#: 0.5 px of slack with several. The factorisation bug of issue 10 gives
#: negative values and ratios below 0.8.
LOWER_C = 0.9
LOWER_A_MULTI = 0.5

#: Upper bound ``U ≤ UPPER_C · √λmax · d`` without a mask (a straight line is
#: a path). The first-order scheme overestimates: 1.085 at worst in 3,000
#: cases (piecewise fields, next to a jump), hence 1.15.
UPPER_C = 1.15

#: A pixel's label ``l`` is consistent when the single-seed distance of seed
#: ``l`` there is within ``LABEL_TOL · (S + √λmax)`` of ``S``, the smallest
#: single-seed distance (the multi-seed U equals S to 1e-14). Measured: 0.092
#: at worst over 1,800 multi-seed cases, 0.059 at the 99th percentile; a label
#: pointing at a wrong cell is off by a whole cell size.
LABEL_TOL = 0.2

#: add_seed against a full recompute: distances relative to the largest one.
LOCAL_RTOL = 1e-9


def _fail(cond: bool, msg: str):
    return None if cond else msg


def _where(mask: np.ndarray) -> str:
    k = np.argwhere(mask)
    return f"{len(k)} px, first at {tuple(int(v) for v in k[0])}" if len(k) else "none"


def fm_basic_checks(prop, metric, mask, seeds) -> dict:
    """The invariants every propagation must satisfy, as ``{property: message or None}``.

    Parameters
    ----------
    prop : anigeo.Propagation
    metric : anigeo.Metric
    mask : ndarray bool or None
    seeds : ndarray, shape (k, 2)

    Returns
    -------
    dict
        Keys ``fm.nonneg`` (no NaN, U ≥ 0), ``fm.seed_zero`` (U at a seed's
        nearest pixel ≤ its exact frozen-metric distance, 0 at a pixel
        centre), ``fm.labels`` (-1 exactly where U = inf, reached labels
        are seed indices, a seed's pixel carries its own label),
        ``fm.lower`` and, without a mask, ``fm.upper`` (see
        :data:`LOWER_C`, :data:`UPPER_C`).
    """
    U = np.asarray(prop.distance)
    lab = np.asarray(prop.labels)
    k = len(seeds)
    out = {}
    fin = np.isfinite(U)
    bad = np.isnan(U) | (fin & (U < 0))
    out["fm.nonneg"] = _fail(
        not bad.any(),
        f"U < 0 or NaN at {_where(bad)}, min {np.nanmin(np.where(fin, U, np.inf)):.4g}",
    )
    near = np.rint(seeds).astype(int)
    msgs = []
    for s, (i, j) in zip(seeds, near, strict=True):
        H = metric.at((i, j))
        e = np.array([i, j]) - s
        exact = math.sqrt(max(float(e @ H @ e), 0.0))
        if not (U[i, j] <= exact * (1 + 1e-9) + 1e-12):
            msgs.append(f"U{(int(i), int(j))} = {U[i, j]:.4g} > {exact:.4g}")
    out["fm.seed_zero"] = msgs[0] if msgs else None
    msgs = []
    if not np.array_equal(lab == -1, ~fin):
        msgs.append(f"label -1 not exactly where U = inf: {_where((lab == -1) != ~fin)}")
    if ((lab < -1) | (lab >= k)).any():
        msgs.append(f"label outside [-1, {k - 1}] at {_where((lab < -1) | (lab >= k))}")
    centred = np.abs(seeds - near).max(axis=1) == 0
    for idx in np.flatnonzero(centred):
        i, j = near[idx]
        if lab[i, j] != idx:
            msgs.append(f"seed {idx}'s pixel {(int(i), int(j))} has label {lab[i, j]}")
    out["fm.labels"] = msgs[0] if msgs else None
    lmin, lmax = eig_range(metric)
    d = nearest_seed_distance(U.shape, seeds)
    slack = 0.0 if k == 1 else LOWER_A_MULTI
    lo = math.sqrt(lmin) * np.maximum(LOWER_C * d - slack, 0.0)
    bad = fin & (U < lo - 1e-12)
    if bad.any():
        r = np.where(bad, U / np.maximum(math.sqrt(lmin) * d, 1e-300), np.inf)
        w = np.unravel_index(np.argmin(r), r.shape)
        out["fm.lower"] = (
            f"U < √λmin({LOWER_C}·d - {slack}) at {_where(bad)}; worst "
            f"U/(√λmin d) = {r[w]:.3f} at {tuple(int(v) for v in w)} (d = {d[w]:.2f})"
        )
    else:
        out["fm.lower"] = None
    if mask is None:
        hi = UPPER_C * math.sqrt(lmax) * d
        bad = ~fin | (U > hi + 1e-12)
        if bad.any():
            r = np.where(fin, U / np.maximum(math.sqrt(lmax) * d, 1e-300), np.inf)
            r = np.where(bad, r, -np.inf)
            w = np.unravel_index(np.argmax(r), r.shape)
            out["fm.upper"] = (
                f"U > {UPPER_C}·√λmax·d (or inf) at {_where(bad)}; worst "
                f"U/(√λmax d) = {r[w]:.3f} at {tuple(int(v) for v in w)}"
            )
        else:
            out["fm.upper"] = None
    return out


def single_seed_distances(metric, mask, seeds) -> np.ndarray:
    """Plain-scheme distance of each seed alone, shape (k, n0, n1)."""
    from anigeo import fast_marching

    return np.stack(
        [np.asarray(fast_marching(metric, s, domain=mask, factoring=0).distance) for s in seeds]
    )


def label_consistency(prop, metric, singles) -> str | None:
    """None if every reached pixel's label is a seed nearly as close as the closest.

    Parameters
    ----------
    prop : anigeo.Propagation
    metric : anigeo.Metric
    singles : ndarray, shape (k, n0, n1)
        :func:`single_seed_distances` of the propagation's seeds.

    Returns
    -------
    str or None
        The first inconsistent pixel (see :data:`LABEL_TOL`).
    """
    lab = np.asarray(prop.labels)
    fin = np.isfinite(prop.distance) & (lab >= 0) & (lab < len(singles))
    S = singles.min(axis=0)
    own = np.take_along_axis(singles, np.clip(lab, 0, len(singles) - 1)[None], 0)[0]
    lmax = eig_range(metric)[1]
    bad = fin & ~(own <= S + LABEL_TOL * (S + math.sqrt(lmax)))
    if not bad.any():
        return None
    w = tuple(int(v) for v in np.argwhere(bad)[0])
    return (
        f"label {lab[w]} at {w}: its seed is {own[w]:.4g} away, the closest {S[w]:.4g} "
        f"({_where(bad)})"
    )


def check_fm(p: dict) -> dict:
    """Run one fast marching case and check it: ``{property: message or None}``.

    Parameters
    ----------
    p : dict
        Parameters from :data:`FM_SPACE`.

    Returns
    -------
    dict
        :func:`fm_basic_checks`, plus ``fm.label_cells`` with several seeds
        (:func:`label_consistency`). Keys are prefixed ``fm1.`` for one seed
        with the default factorisation, so the table separates that path.
    """
    from anigeo import fast_marching

    metric, mask, seeds, fac = make_fm(p)
    prop = fast_marching(metric, seeds, domain=mask, factoring=fac)
    out = fm_basic_checks(prop, metric, mask, seeds)
    if len(seeds) > 1:
        out["fm.label_cells"] = label_consistency(
            prop, metric, single_seed_distances(metric, mask, seeds)
        )
    if prop.factoring > 0:
        out = {"fm1." + k[3:]: v for k, v in out.items()}
    return out


LOCAL_SPACE = Space(
    n0=Int(8, 40),
    n1=Int(8, 40),
    field=Choice(("constant", "smooth", "piecewise", "pixel")),
    ratio=Float(1.0, 100.0, log=True),
    mask=Choice(("none", "holes", "blobs")),
    n_seeds=Int(2, 6),
    start=Int(1, 2),
    subpixel=Choice((False, True)),
)


def check_local(p: dict) -> dict:
    """``add_seed`` against a full recompute, and ``undo`` bit for bit.

    The march starts from the first ``start`` seeds (one seed: the default
    factorisation, which the first ``add_seed`` redoes plainly), inserts the
    others one at a time, compares with ``fast_marching`` of all seeds, then
    undoes every insertion.

    Parameters
    ----------
    p : dict
        Parameters from :data:`LOCAL_SPACE`.

    Returns
    -------
    dict
        ``local.distance`` (same reached set, distances within
        :data:`LOCAL_RTOL` of the largest), ``local.labels`` (labels of the
        updated propagation consistent, see :func:`label_consistency`: they
        may differ from the full recompute next to Voronoi edges, README
        "Limitations"), ``local.undo`` (each undo restores the state before
        its insertion exactly: distance, labels, seeds, factoring).
    """
    from anigeo import fast_marching

    rng = np.random.default_rng(p["seed"])
    shape = (p["n0"], p["n1"])
    metric = random_metric(shape, p["field"], p["ratio"], rng)
    mask = random_mask(shape, p["mask"], rng)
    seeds = random_seeds(shape, mask, p["n_seeds"], rng, p["subpixel"])
    start = min(p["start"], len(seeds))
    out = {}
    prop = fast_marching(metric, seeds[:start], domain=mask)
    states = []
    for s in seeds[start:]:
        states.append((prop.distance.copy(), prop.labels.copy(), prop.seeds.copy(), prop.factoring))
        prop.add_seed(s)
    full = fast_marching(metric, seeds, domain=mask)
    a, b = np.asarray(prop.distance), np.asarray(full.distance)
    fa, fb = np.isfinite(a), np.isfinite(b)
    if not np.array_equal(fa, fb):
        out["local.distance"] = f"reached sets differ at {_where(fa != fb)}"
    elif fb.any():
        err = np.abs(a[fb] - b[fb]).max()
        scale = max(b[fb].max(), 1e-300)
        out["local.distance"] = _fail(
            err <= LOCAL_RTOL * scale, f"max |local - full| = {err:.3g} ({err / scale:.2g} rel)"
        )
    else:
        out["local.distance"] = None
    if len(seeds) > start:
        out["local.labels"] = label_consistency(
            prop, metric, single_seed_distances(metric, mask, seeds)
        )
    msg = None
    for k in range(len(states) - 1, -1, -1):
        prop.undo()
        d, lab, sd, fac = states[k]
        same = (
            np.array_equal(prop.distance, d, equal_nan=True)
            and np.array_equal(prop.labels, lab)
            and np.array_equal(prop.seeds, sd)
            and prop.factoring == fac
        )
        if not same and msg is None:
            diff = np.asarray(prop.distance) != d
            msg = f"undo of insertion {k} differs from the state before it: {_where(diff)}"
    out["local.undo"] = msg
    return out


# --------------------------------------------------------------------------- geodesics

GEO_SPACE = Space(
    n0=Int(10, 40),
    n1=Int(10, 40),
    field=Choice(("constant", "smooth", "piecewise")),
    ratio=Float(1.0, 100.0, log=True),
    mask=Choice(("none", "holes", "holes", "blobs")),
    n_seeds=Choice((1, 1, 2, 3)),
    subpixel=Choice((False, True)),
)

#: Geodesic metric length against U(target): ``|L - U| ≤ GEO_RTOL · U +
#: GEO_ATOL_PX · √λmax`` (the brief's 5 % + 2 px). Two errors add up: the
#: first-order U (up to 8.5 % over the straight distance in the fast marching
#: cases, and a pixel or so of metric length near a seed) and the descent,
#: whose gradient is differenced inside cells. Measured without a mask at
#: ratios below 3: |L - U| ≤ 1.41 px·√λmax. At ratios 30-100 today's descent
#: gives paths up to 29 px·√λmax (6.5 U) too long: that is a failure, not noise.
GEO_RTOL = 0.05
GEO_ATOL_PX = 2.0


def inside_fraction(mask: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of the domain's indicator at ``pts`` (n, 2).

    The definition of "inside" used by the geodesic properties: a point is
    inside when this is ≥ 0.5, i.e. it lies on the domain's side of the
    half-pixel contour between pixel centres (the curve ``Domain.from_mask``
    uses). A path moving diagonally between two pixels that touch at a
    corner stays at 0.5 or above; crossing a one-pixel wall drops to 0.
    """
    f = mask.astype(float)
    n0, n1 = mask.shape
    x = np.clip(pts[:, 0], 0, n0 - 1)
    y = np.clip(pts[:, 1], 0, n1 - 1)
    i0 = np.clip(np.floor(x).astype(int), 0, max(n0 - 2, 0))
    j0 = np.clip(np.floor(y).astype(int), 0, max(n1 - 2, 0))
    i1, j1 = np.minimum(i0 + 1, n0 - 1), np.minimum(j0 + 1, n1 - 1)
    tx, ty = x - i0, y - j0
    return (
        f[i0, j0] * (1 - tx) * (1 - ty)
        + f[i1, j0] * tx * (1 - ty)
        + f[i0, j1] * (1 - tx) * ty
        + f[i1, j1] * tx * ty
    )


def is_inside(mask: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Whether each point of ``pts`` (n, 2) lies in the domain of ``mask``.

    The definition used by the geodesic properties (docs/design.md,
    "Conventions"): inside when the nearest pixel is a domain pixel, or when
    :func:`inside_fraction` is ≥ 0.5 (the domain's side of the half-pixel
    contour). Seeds, whose nearest pixel is in the domain, are inside; so is
    the corner between two diagonal domain pixels; a one-pixel wall is not.
    """
    n0, n1 = mask.shape
    ci = np.clip(np.floor(pts[:, 0] + 0.5).astype(int), 0, n0 - 1)
    cj = np.clip(np.floor(pts[:, 1] + 0.5).astype(int), 0, n1 - 1)
    return mask[ci, cj] | (inside_fraction(mask, pts) >= 0.5 - 1e-9)


def densify(path: np.ndarray, step: float = 0.1) -> np.ndarray:
    """The polyline's points plus points every ``step`` px along its segments."""
    pts = [path[:1]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        m = max(int(np.ceil(np.hypot(*(b - a)) / step)), 1)
        t = np.arange(1, m + 1)[:, None] / m
        pts.append(a + t * (b - a))
    return np.concatenate(pts)


def metric_length(metric, path: np.ndarray, spacing: float = 1.0) -> float:
    """``Σ h sqrt(dᵀ H(midpoint) d)`` with H at the midpoint's nearest pixel.

    Independent of :func:`anigeo.path_length` (which interpolates H).
    """
    d = np.diff(path, axis=0)
    mid = np.rint(0.5 * (path[1:] + path[:-1])).astype(int)
    mid[:, 0] = np.clip(mid[:, 0], 0, metric.shape[0] - 1)
    mid[:, 1] = np.clip(mid[:, 1], 0, metric.shape[1] - 1)
    a = metric.h00[mid[:, 0], mid[:, 1]]
    b = metric.h01[mid[:, 0], mid[:, 1]]
    c = metric.h11[mid[:, 0], mid[:, 1]]
    q = a * d[:, 0] ** 2 + 2 * b * d[:, 0] * d[:, 1] + c * d[:, 1] ** 2
    return float(spacing * np.sqrt(np.maximum(q, 0)).sum())


def make_geo(p: dict):
    """The geodesic case of ``p`` (:data:`GEO_SPACE`): propagation and target.

    Returns
    -------
    prop : anigeo.Propagation
    target : ndarray, shape (2,)
        A reached point (subpixel with ``p["subpixel"]``), inside the domain
        in the sense of :func:`is_inside`.
    ratio : float
        The anisotropy ratio of the field.
    """
    from anigeo import fast_marching

    ratio = p["ratio"]
    rng = np.random.default_rng(p["seed"])
    shape = (p["n0"], p["n1"])
    metric = random_metric(shape, p["field"], ratio, rng)
    mask = random_mask(shape, p["mask"], rng)
    seeds = random_seeds(shape, mask, p["n_seeds"], rng, p["subpixel"])
    prop = fast_marching(metric, seeds, domain=mask)
    reached = np.argwhere(np.isfinite(prop.distance))
    t = reached[int(rng.integers(len(reached)))].astype(float)
    if p["subpixel"]:
        t2 = np.clip(t + rng.uniform(-0.45, 0.45, 2), 0, np.array(shape) - 1)
        if mask is None or (mask[tuple(np.rint(t2).astype(int))] and is_inside(mask, t2[None])[0]):
            t = t2
    return prop, t, ratio


def check_geo(p: dict) -> dict:
    """Trace ``anigeo.geodesic`` to a random reached point and check it.

    Returns
    -------
    dict
        ``geo.inside``: every polyline point and every point 0.1 px apart on
        its segments is inside (:func:`is_inside`); ``geo.length``:
        metric length within ``GEO_RTOL · U + GEO_ATOL_PX · √λmax`` of
        ``U(target)``; ``geo.ends``: the path starts at the target and ends
        at a seed.
    """
    from anigeo import geodesic

    prop, t, _ = make_geo(p)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        path = np.asarray(geodesic(prop, t), dtype=float)
    out = {}
    ends = np.allclose(path[0], t) and np.abs(prop.seeds - path[-1]).max(axis=1).min() < 1e-9
    out["geo.ends"] = _fail(bool(ends), f"path runs {path[0]} -> {path[-1]}")
    if prop.domain is not None:
        dense = densify(path)
        bad = ~is_inside(prop.domain, dense)
        if bad.any():
            out["geo.inside"] = (
                f"{bad.sum()} of {len(dense)} samples outside, first {dense[bad][0].round(2)} "
                f"(target {t.round(2)})"
            )
        else:
            out["geo.inside"] = None
    u = float(prop.distance[tuple(np.rint(t).astype(int))])
    L = metric_length(prop.metric, path, prop.spacing)
    lmax = eig_range(prop.metric)[1]
    # The scheme's own error at the target, |U - U_fine|, from a march on a
    # grid REFINE times finer (tensors and mask held over each pixel's square,
    # as the coarse scheme and metric_length read them): on coarse, strongly
    # anisotropic grids U itself can be far from any path's length.
    u_fine = refined_distance(prop, t)
    scheme = abs(u - u_fine) if np.isfinite(u_fine) else 0.0
    atol = GEO_ATOL_PX * math.sqrt(lmax) * prop.spacing
    tol = GEO_RTOL * u + atol + scheme
    ok = abs(L - u) <= tol
    msg = (
        f"length {L:.4g} vs U {u:.4g}, U on a {REFINE}x finer grid {u_fine:.4g} "
        f"(tol {tol:.3g}, target {t.round(2)})"
    )
    if not ok and L > u:
        # Where an anisotropic metric jumps, the scheme's U lies below the
        # length of every path (docs/design.md, "Jumps of the metric"): then
        # the path is held to the shortest path on a fine graph instead.
        ref = (
            graph_distance(
                prop.metric,
                prop.seeds[int(prop.labels[tuple(np.rint(t).astype(int))])],
                t,
                prop.domain,
            )
            * prop.spacing
        )
        ok = L <= (1 + GEO_RTOL) * ref + atol
        msg += f", shortest path on a {GRAPH_REFINE}x graph {ref:.4g}"
    out["geo.length"] = _fail(ok, msg)
    return out


#: Refinement and reach (fine pixels) of :func:`graph_distance`'s graph.
GRAPH_REFINE = 4
GRAPH_REACH = 4


def graph_distance(metric, source, target, mask=None) -> float:
    """Length (pixels) of the shortest path from ``source`` to ``target`` on a fine graph.

    An upper bound on the infimum of path lengths that converges to it: nodes
    on a lattice ``GRAPH_REFINE`` times finer than the pixels, joined by every
    primitive offset up to ``GRAPH_REACH`` fine pixels, each edge weighted by
    its length under the tensor of the pixel each of 24 sample points falls in
    (tensors held over their pixel squares, as the scheme reads them); edges
    with a sample outside the domain (:func:`is_inside`) are dropped. Slow
    (scipy's Dijkstra on ~50 edges per fine node); for small grids.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    n0, n1 = metric.shape
    r = GRAPH_REFINE
    f0, f1 = n0 * r, n1 * r
    xs = (np.arange(f0) + 0.5) / r - 0.5
    ys = (np.arange(f1) + 0.5) / r - 0.5
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    idx = np.arange(f0 * f1).reshape(f0, f1)
    q = GRAPH_REACH
    offsets = [
        (a, b)
        for a in range(-q, q + 1)
        for b in range(-q, q + 1)
        if (a, b) != (0, 0) and math.gcd(abs(a), abs(b)) == 1
    ]
    ns = 24
    rows, cols, wts = [], [], []
    for a, b in offsets:
        src = (slice(max(0, -a), f0 - max(0, a)), slice(max(0, -b), f1 - max(0, b)))
        dst = (slice(max(0, a), f0 - max(0, -a)), slice(max(0, b), f1 - max(0, -b)))
        px, py = X[src], Y[src]
        dx, dy = a / r, b / r
        w = np.zeros(px.shape)
        keep = np.ones(px.shape, dtype=bool)
        for tt in (np.arange(ns) + 0.5) / ns:
            qx, qy = px + tt * dx, py + tt * dy
            ci = np.clip(np.floor(qx + 0.5).astype(int), 0, n0 - 1)
            cj = np.clip(np.floor(qy + 0.5).astype(int), 0, n1 - 1)
            e = metric.h00[ci, cj] * dx * dx + 2 * metric.h01[ci, cj] * dx * dy
            e = e + metric.h11[ci, cj] * dy * dy
            w += np.sqrt(np.maximum(e, 0.0)) / ns
            if mask is not None:
                pts = np.stack([qx.ravel(), qy.ravel()], axis=1)
                keep &= is_inside(mask, pts).reshape(px.shape)
        rows.append(idx[src][keep])
        cols.append(idx[dst][keep])
        wts.append(w[keep])
    graph = coo_matrix(
        (np.concatenate(wts), (np.concatenate(rows), np.concatenate(cols))),
        shape=(f0 * f1, f0 * f1),
    ).tocsr()

    def node(p):
        i = int(np.clip(np.floor((p[0] + 0.5) * r), 0, f0 - 1))
        j = int(np.clip(np.floor((p[1] + 0.5) * r), 0, f1 - 1))
        return idx[i, j]

    d = dijkstra(graph, indices=node(np.asarray(source, float)))
    # The nodes nearest the two points are up to half a fine pixel off them.
    return float(d[node(np.asarray(target, float))])


#: Refinement of the reference march that measures the scheme's error.
REFINE = 4


def refined_distance(prop, t: np.ndarray) -> float:
    """``U(t)`` of the same problem on a grid ``REFINE`` times finer.

    Each pixel becomes ``REFINE x REFINE`` pixels with its tensor and mask
    value; pixel centre ``i`` of the coarse grid sits at ``REFINE i + (REFINE -
    1) / 2`` on the fine one, whose spacing is ``spacing / REFINE``.
    """
    from anigeo import Metric, fast_marching

    r = REFINE
    comps = [
        np.repeat(np.repeat(a, r, 0), r, 1)
        for a in (prop.metric.h00, prop.metric.h01, prop.metric.h11)
    ]
    fine = Metric(np.stack(comps, axis=-1))
    mask = None
    if prop.domain is not None:
        mask = np.repeat(np.repeat(prop.domain, r, 0), r, 1)
    off = (r - 1) / 2.0
    seeds = prop.seeds * r + off
    fp = fast_marching(fine, seeds, domain=mask, spacing=prop.spacing / r, factoring=0)
    ti, tj = (int(round(v * r + off)) for v in t)
    return float(fp.distance[min(ti, fine.shape[0] - 1), min(tj, fine.shape[1] - 1)])


# --------------------------------------------------------------------------- sampling

SAMPLING_SPACE = Space(
    n0=Int(6, 20),
    n1=Int(6, 20),
    field=Choice(("constant", "smooth", "piecewise", "pixel")),
    ratio=Float(1.0, 30.0, log=True),
    mask=Choice(("none", "holes", "blobs")),
    candidates=Choice(("pixel", "vertex")),
    fraction=Float(0.02, 1.5, log=True),
)


def check_sampling(p: dict) -> dict:
    """``farthest_point_sampling`` with ``count`` from 2 % to 150 % of the domain's pixels.

    Returns
    -------
    dict
        ``sampling.count``: exactly ``count`` seeds whenever ``count`` ≤ the
        number of domain pixels (every pixel can be a seed), and above that
        either ``count`` seeds or a ValueError naming ``count``;
        ``sampling.distinct``: no two seeds equal; ``sampling.inside``: every
        seed's nearest pixel is in the domain.
    """
    from anigeo import farthest_point_sampling

    rng = np.random.default_rng(p["seed"])
    shape = (p["n0"], p["n1"])
    metric = random_metric(shape, p["field"], p["ratio"], rng)
    mask = random_mask(shape, p["mask"], rng)
    npix = int(np.prod(shape) if mask is None else mask.sum())
    count = max(1, int(round(p["fraction"] * npix)))
    out = {}
    try:
        prop = farthest_point_sampling(metric, count, domain=mask, candidates=p["candidates"])
    except ValueError as exc:
        ok = count > npix and "count" in str(exc)
        out["sampling.count"] = _fail(ok, f"count={count} of {npix} px raised {exc!r}")
        return out
    except Exception as exc:  # noqa: BLE001 - any other exception is the failure reported
        out["sampling.count"] = f"count={count} of {npix} px raised {type(exc).__name__}: {exc}"
        return out
    seeds = prop.seeds
    out["sampling.count"] = _fail(
        len(seeds) == count, f"asked {count} ({npix} px in the domain), got {len(seeds)}"
    )
    n_distinct = len(np.unique(seeds, axis=0))
    out["sampling.distinct"] = _fail(
        n_distinct == len(seeds), f"{len(seeds)} seeds, {n_distinct} distinct (count={count})"
    )
    if mask is not None:
        near = np.rint(seeds).astype(int)
        bad = ~mask[near[:, 0], near[:, 1]]
        out["sampling.inside"] = _fail(not bad.any(), f"{bad.sum()} seeds outside the domain")
    return out


# --------------------------------------------------------------------------- domains, meshing


def star_ring(centre, rmin, rmax, m, rng) -> np.ndarray:
    """A star-shaped polygon (simple by construction): m vertices at sorted angles."""
    # Jittered but ordered angles, gaps below 2·2π/m: the ring stays simple and star-shaped.
    ang = np.linspace(0, 2 * np.pi, m, endpoint=False) + rng.uniform(0, 0.5, m) * (2 * np.pi / m)
    r = rng.uniform(rmin, rmax, m)
    return np.stack([centre[0] + r * np.cos(ang), centre[1] + r * np.sin(ang)], axis=1)


def _inner_radius(ring: np.ndarray, centre) -> float:
    """Distance from ``centre`` to the polygon's boundary."""
    from mesh_validity import point_polyline_distance

    return float(point_polyline_distance(np.asarray(centre, float)[None], ring)[0])


DOMAIN_SPACE = Space(
    n0=Int(16, 40),
    n1=Int(16, 40),
    layout=Choice(("one", "hole", "two", "two_holes", "duplicate", "touching", "crossing")),
    vertices=Int(4, 12),
)


def make_polygons(p: dict):
    """Rings of the domain case ``p`` (:data:`DOMAIN_SPACE`) and their ground truth.

    Returns
    -------
    rings : list of ndarray
    truth : dict or None
        ``{"components", "holes", "area"}`` for a valid layout; None for the
        invalid ones (``duplicate``: a ring given twice; ``touching``: a hole
        sharing a vertex with its outer ring; ``crossing``: two rings that
        cross), which ``Domain.from_polygons`` must refuse.
    """
    from mesh_validity import _ring_area

    rng = np.random.default_rng(p["seed"])
    n0, n1 = p["n0"], p["n1"]
    m = p["vertices"]
    lay = p["layout"]
    two = lay in ("two", "two_holes")
    # Side by side along the longer axis, or one ring in the middle.
    boxes = (
        [((0, 0), (n0 - 1, (n1 - 1) / 2)), ((0, (n1 - 1) / 2), (n0 - 1, n1 - 1))]
        if two
        else [((0, 0), (n0 - 1, n1 - 1))]
    )
    rings, holes = [], []
    for (a0, b0), (a1, b1) in boxes:
        c = np.array([(a0 + a1) / 2, (b0 + b1) / 2])
        R = 0.5 * min(a1 - a0, b1 - b0) - 0.6
        outer = star_ring(c, 0.55 * R, R, m, rng)
        rings.append(outer)
        if lay in ("hole", "two_holes", "touching"):
            rin = _inner_radius(outer, c)
            hole = star_ring(c, 0.25 * rin, 0.6 * rin, max(3, m // 2), rng)
            if lay == "touching":
                # Push one hole vertex onto the outer ring's nearest vertex.
                k = int(np.argmin(np.hypot(*(outer - hole[0]).T)))
                hole[0] = outer[k]
            holes.append(hole)
            rings.append(hole)
    if lay == "duplicate":
        rings.append(rings[0].copy())
    if lay == "crossing":
        rings.append(rings[0] + np.array([0.3, 0.2]) * (rings[0].max(0) - rings[0].min(0)) * 0.3)
        rings[-1] = np.clip(rings[-1], 0, [n0 - 1, n1 - 1])
    if lay in ("duplicate", "touching", "crossing"):
        return rings, None
    area = sum(abs(_ring_area(r)) for r in rings) - 2 * sum(abs(_ring_area(h)) for h in holes)
    truth = {"components": len(boxes), "holes": len(holes), "area": area}
    return rings, truth


def check_domain(p: dict) -> dict:
    """``Domain.from_polygons``: valid rings give the true topology, invalid ones a ValueError.

    Returns
    -------
    dict
        ``domain.polygons``.
    """
    from anigeo import Domain

    rings, truth = make_polygons(p)
    try:
        dom = Domain.from_polygons(rings, (p["n0"], p["n1"]))
    except ValueError as exc:
        return {"domain.polygons": _fail(truth is None, f"valid rings refused: {exc}")}
    if truth is None:
        return {
            "domain.polygons": f"{p['layout']} rings accepted: components {dom.n_components}, "
            f"holes {dom.n_holes}, area {dom.area:.4g}"
        }
    ok = (
        dom.n_components == truth["components"]
        and dom.n_holes == truth["holes"]
        and abs(dom.area - truth["area"]) <= 1e-9 * truth["area"]
    )
    return {
        "domain.polygons": _fail(
            ok,
            f"components {dom.n_components}, holes {dom.n_holes}, area {dom.area:.6g}; "
            f"expected {truth}",
        )
    }


MESH_SPACE = Space(
    n0=Int(16, 36),
    n1=Int(16, 36),
    source=Choice(("polygons", "polygons", "mask", "speckled")),
    layout=Choice(("one", "hole", "two", "two_holes")),
    vertices=Int(4, 10),
    field=Choice(("constant", "smooth", "piecewise")),
    ratio=Float(1.0, 10.0, log=True),
    edge_px=Float(3.0, 8.0),
    mode=Choice(("size", "rho")),
)

#: Mesher budget in the property cases: enough for the small grids, and
#: reaching it is a valid outcome (stop "max_points" / "time_limit").
MESH_MAX_POINTS = 300
MESH_TIME_LIMIT = 10.0


def mask_topology(mask: np.ndarray) -> tuple[int, int]:
    """Components and holes of a mask as ``Domain.from_mask`` reads it.

    Its 0.5 contours make diagonal-only contacts separate, so the domain is
    4-connected and the complement 8-connected (holes: complement components
    not connected to the outside of the grid).
    """
    _, n_comp = ndimage.label(mask)
    bg, n_bg = ndimage.label(np.pad(~mask, 1, constant_values=True), structure=np.ones((3, 3)))
    return int(n_comp), int(n_bg - 1)


def make_mesh_case(p: dict):
    """Domain, metric and ground truth of the meshing case ``p`` (:data:`MESH_SPACE`).

    The metric is scaled so that a unit metric length is ``edge_px`` pixels
    across its weakest direction (``edge_px / sqrt(ratio)`` along the
    strongest), so ``size=1`` meshes have a few dozen to a few hundred points.

    Returns
    -------
    domain : anigeo.Domain
    metric : anigeo.Metric
    truth : dict
        ``components``, ``holes``, ``area`` (pixel units), ``curve_tol``,
        ``area_tol`` for :func:`mesh_validity.check_mesh`.
    """
    from anigeo import Domain, Metric

    rng = np.random.default_rng(p["seed"])
    shape = (p["n0"], p["n1"])
    if p["source"] == "polygons":
        rings, truth = make_polygons({**p, "seed": int(rng.integers(2**31))})
        dom = Domain.from_polygons(rings, shape)
        truth["curve_tol"] = 1e-6
        truth["area_tol"] = 1e-9 * truth["area"]
    else:
        mask = random_mask(shape, "blobs", rng)
        if p["source"] == "speckled":
            # Flip a third of the pixels on either side of the contour: specks,
            # pinholes and diagonal contacts next to notches (noisy segmentations).
            band = (mask ^ ndimage.binary_erosion(mask)) | (ndimage.binary_dilation(mask) ^ mask)
            mask = mask ^ (band & (rng.random(shape) < 0.3))
        else:
            lab, n = ndimage.label(mask)
            sizes = np.bincount(lab.ravel())[1:]
            mask = np.isin(lab, 1 + np.flatnonzero(sizes >= 4))  # specks: "speckled"
        if not mask.any():
            mask[shape[0] // 2 - 2 : shape[0] // 2 + 2, shape[1] // 2 - 2 : shape[1] // 2 + 2] = 1
        dom = Domain.from_mask(mask)
        comp, holes = mask_topology(mask)
        area = dom.area
        perim = sum(c.length for c in dom.curves)
        # Chords lie within boundary_tol = 1 px of the contours they replace
        # (without a size target; with one, see below).
        truth = {
            "components": comp,
            "holes": holes,
            "area": area,
            "curve_tol": 1.0 + 1e-6,
            "area_tol": 1.0 * perim,
        }
    base = random_metric(shape, p["field"], p["ratio"], rng)
    k = 1.0 / p["edge_px"] ** 2
    metric = Metric(base.components() * k)
    if p["source"] != "polygons" and p["mode"] == "size":
        # boundary_tol="auto" with size=1: a share of the element size across the
        # curve, at most that share of the weakest direction's unit length.
        from anigeo.meshing.boundary import CHORD_ACROSS, CHORD_FLOOR

        lam = metric.eigen()
        weakest = float(np.sqrt(1.0 / np.minimum(lam[0], lam[1]).min()))
        tol = max(CHORD_FLOOR, CHORD_ACROSS * weakest)
        truth["curve_tol"] = tol + 1e-6
        truth["area_tol"] = tol * perim
    return dom, metric, truth


def check_mesh(p: dict) -> dict:
    """Mesh a random domain under a random metric and check it independently.

    Returns
    -------
    dict
        ``mesh.terminates`` (returns within the time limit plus 20 s, with a
        stop reason, and raises nothing on a valid domain), then the keys of
        :func:`mesh_validity.check_mesh`.
    """
    import time

    from mesh_validity import check_mesh as validity

    from anigeo import mesh

    dom, metric, truth = make_mesh_case(p)
    kw = {"size": 1.0} if p["mode"] == "size" else {"rho": math.sqrt(2)}
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            m = mesh(metric, dom, max_points=MESH_MAX_POINTS, time_limit=MESH_TIME_LIMIT, **kw)
    except ValueError as exc:
        if "below what the grid resolves" in str(exc):
            # A size target the grid cannot hold is refused up front, by design
            # (issue 10): that is a clear answer, not a failure to terminate.
            return {"mesh.terminates": None}
        return {"mesh.terminates": f"mesh raised ValueError: {exc}"}
    except Exception as exc:  # noqa: BLE001 - any exception on a valid domain is the failure
        return {"mesh.terminates": f"mesh raised {type(exc).__name__}: {exc}"}
    dt = time.perf_counter() - t0
    out = {
        "mesh.terminates": _fail(
            dt <= MESH_TIME_LIMIT + 20 and m.stats.stop is not None,
            f"took {dt:.1f} s, stats {m.stats.stop}",
        )
    }
    h = dom.spacing
    contains = dom.contains if dom.kind == "polygons" else None
    out.update(
        validity(
            m.points / h,
            m.triangles,
            [c.points for c in dom.curves],
            area=truth["area"],
            n_components=truth["components"],
            n_holes=truth["holes"],
            curve_tol=truth["curve_tol"],
            area_tol=truth["area_tol"],
            contains=None if contains is None else (lambda q: contains(q * h)),
        )
    )
    return out


# --------------------------------------------------------------------------- grouping

GROUP_SPACE = Space(
    n0=Int(20, 40),
    n1=Int(20, 40),
    n_lines=Int(0, 3),
    n_clutter=Int(0, 12),
    metric=Choice(("anisotropic", "isotropic", "field", "euclidean")),
    ratio=Float(1.0, 30.0, log=True),
    noise=Float(0.0, 0.2),
    render=Choice(("dashes", "dots", "flat")),
    n_close=Int(0, 3),
    n_fragments=Int(0, 3),
    stop=Choice(("default", "none", "median")),
)


def segments_cross(p: np.ndarray, q: np.ndarray) -> bool:
    """Whether polylines ``p`` and ``q`` (L, 2) have a proper crossing."""
    a0, a1 = p[:-1, None, :], p[1:, None, :]
    b0, b1 = q[None, :-1, :], q[None, 1:, :]

    def orient(x, y, z):
        return (y[..., 0] - x[..., 0]) * (z[..., 1] - x[..., 1]) - (y[..., 1] - x[..., 1]) * (
            z[..., 0] - x[..., 0]
        )

    d1, d2 = orient(a0, a1, b0), orient(a0, a1, b1)
    d3, d4 = orient(b0, b1, a0), orient(b0, b1, a1)
    return bool(np.any((d1 * d2 < 0) & (d3 * d4 < 0)))


def make_group(p: dict):
    """Image, points, metric and keywords of the grouping case ``p`` (:data:`GROUP_SPACE`).

    Straight dashed lines (dash centres as points; drawn as dashes, as dots or
    not at all) plus random clutter points, ``n_close`` points within 0.5 px
    of another (duplicates included), and ``n_fragments`` random pairs
    declared as fragments (each point in at most two).
    """
    from anigeo.grouping.scenes import dashed_image

    rng = np.random.default_rng(p["seed"])
    shape = (p["n0"], p["n1"])
    pts, dashes = [], []
    for _ in range(p["n_lines"]):
        a = rng.uniform(1, np.array(shape) - 2)
        b = rng.uniform(1, np.array(shape) - 2)
        n = max(2, int(np.hypot(*(b - a)) // 6))
        u = (b - a) / max(np.hypot(*(b - a)), 1e-9)
        for t in np.linspace(0, 1, n):
            c = a + t * (b - a)
            pts.append(c)
            half = 1.5 if p["render"] == "dashes" else 0.0
            dashes.append(c + np.arange(-half, half + 0.1, 0.4)[:, None] * u)
    for _ in range(p["n_clutter"]):
        pts.append(rng.uniform(0, np.array(shape) - 1))
    while len(pts) < 2:
        pts.append(rng.uniform(0, np.array(shape) - 1))
    for _ in range(p["n_close"]):
        q = pts[int(rng.integers(len(pts)))]
        pts.append(q + (rng.uniform(-0.3, 0.3, 2) if rng.random() < 0.7 else 0.0))
    pts = np.clip(np.array(pts), 0, np.array(shape) - 1)
    img = dashed_image(shape, dashes if p["render"] != "flat" else [], noise=p["noise"], rng=rng)
    metric = p["metric"]
    if metric == "field":
        metric = random_metric(shape, "smooth", p["ratio"], rng)
    frag, deg = [], np.zeros(len(pts), int)
    for _ in range(p["n_fragments"]):
        a, b = (int(v) for v in rng.choice(len(pts), 2, replace=False))
        if deg[a] < 2 and deg[b] < 2 and (min(a, b), max(a, b)) not in frag:
            frag.append((min(a, b), max(a, b)))
            deg[a] += 1
            deg[b] += 1
    kw = {"fragments": frag}
    if p["stop"] == "none":
        kw["stop_ratio"] = None  # Table 1 exactly
    elif p["stop"] == "median":
        kw["stop_rule"] = "median"
    return img, pts, metric, kw


def check_group(p: dict) -> dict:
    """``anigeo.group``: no exception, degree ≤ 2, fragments kept, no crossing paths.

    Every valid case must run (issue 13: an image without orientation, a flat
    image, close points and fragments included).

    Returns
    -------
    dict
        ``group.degree`` (every point in at most two kept edges),
        ``group.fragments`` (every declared fragment between two nodes is kept),
        ``group.crossing`` (no proper crossing between the paths of two kept
        edges that share no node (merged points are one node, where curves
        may touch), nor between two curves' polylines away from such nodes;
        fragments, traced on their own, are left out).
    """
    from anigeo import group

    img, pts, metric, kw = make_group(p)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        g = group(img, pts, metric=metric, **kw)
    deg = np.bincount(np.asarray(g.edges, dtype=np.int64).ravel(), minlength=len(pts))
    out = {"group.degree": _fail(deg.max(initial=0) <= 2, f"a point has degree {deg.max()}")}
    kept = g.edge_set()
    lost = [f for f in kw["fragments"] if g.nodes[f[0]] != g.nodes[f[1]] and f not in kept]
    out["group.fragments"] = _fail(not lost, f"declared fragments {lost} not kept")
    msg = None
    frag = set(kw["fragments"])
    items = [
        (tuple(map(int, e)), np.asarray(g.edge_paths[tuple(map(int, e))]))
        for e in g.edges
        if tuple(map(int, e)) not in frag
    ]
    for x in range(len(items)):
        for y in range(x + 1, len(items)):
            (ea, pa), (eb, pb) = items[x], items[y]
            if {int(g.nodes[v]) for v in ea} & {int(g.nodes[v]) for v in eb}:
                continue
            if segments_cross(pa, pb):
                msg = f"paths of edges {ea} and {eb} cross"
                break
        if msg:
            break
    merged = np.bincount(g.nodes)[g.nodes] > 1
    if msg is None and not merged.any() and not frag:
        for x, c in enumerate(g.curves):
            for c2 in g.curves[x + 1 :]:
                if segments_cross(np.asarray(c.polyline), np.asarray(c2.polyline)):
                    msg = f"curves {c.indices.tolist()} and {c2.indices.tolist()} cross"
                    break
            if msg:
                break
    out["group.crossing"] = msg
    return out


# --------------------------------------------------------------------------- registry

#: Case families: name -> (parameter space, check, default share of the fuzz cases).
FAMILIES = {
    "fm": (FM_SPACE, check_fm, 4000),
    "local": (LOCAL_SPACE, check_local, 1500),
    "geo": (GEO_SPACE, check_geo, 1500),
    "sampling": (SAMPLING_SPACE, check_sampling, 1000),
    "domain": (DOMAIN_SPACE, check_domain, 600),
    "group": (GROUP_SPACE, check_group, 800),
    "mesh": (MESH_SPACE, check_mesh, 600),
}


def run_case(family: str, p: dict) -> dict:
    """Run one case; an exception becomes a failure of ``<family>.no_exception``.

    Parameters
    ----------
    family : str
        A key of :data:`FAMILIES`.
    p : dict
        Its parameters.

    Returns
    -------
    dict
        ``{property: message or None}``.
    """
    check = FAMILIES[family][1]
    try:
        return check(p)
    except Exception as exc:  # noqa: BLE001 - the fuzz reports crashes as failures
        return {f"{family}.no_exception": f"{type(exc).__name__}: {exc}"}
