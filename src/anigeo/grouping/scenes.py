"""Synthetic perceptual-grouping scenes with ground truth (benchmark and tests of §3).

A scene is a gray image of smooth random curves, open or closed, drawn as
dashes (gaps between them) on a noisy background, with one point at the
centre of each dash. The ground truth is the order of the points along each
curve, hence the set of true consecutive pairs a grouping should recover.

Categories (:data:`CATEGORIES`):

``"separated"``
    Two or three curves far apart (more than twice the point spacing).
``"parallel"``
    Two or three parallel curves (offsets of one another) closer to each other
    than the gap between their dashes: the Euclidean nearest neighbour of a
    point lies on the other curve.
``"tangent"``
    Two crossing-free curves that become nearly tangent: two closed curves
    almost touching, or an open curve and a curve that peels away from it
    quadratically; the minimal separation is below the dash gap.
``"sparse"``
    Two curves sampled with a large spacing (about twice the usual), short
    dashes and stronger bending between points.
``"clutter"``
    Well separated curves under heavy pixel noise and many short random
    strokes that carry no point.
``"curvy"``
    One or two curves of high curvature: open curves whose radius of
    curvature comes down to about the point spacing (turns of up to ~60°
    between consecutive points), or star-shaped closed curves with 3-5 lobes.
``"many"``
    Five to nine short open curves (3-8 points each) a little more than one
    spacing apart, each sampled at its own spacing (0.8-1.25 times the
    nominal one): many free ends that Table 1 would link to each other.
``"touching"``
    Two curves that touch (a tangential contact, 0-1 px apart, no crossing),
    with a point of each at the contact: the two points are often closer than
    the grid resolves (0.5 px).

Every scene can be rendered with dashes (``render="dashes"``, the default)
or as isolated dots at the dash centres (``render="dots"``), which carry no
orientation: the same points, the same ground truth.

Everything is drawn from a seeded :class:`numpy.random.Generator`, so
``make_scene(category, seed=s)`` is reproducible.

All lengths are in pixels; points are ``(i, j)`` = ``(row, col)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from .scoring import hausdorff, score

__all__ = [
    "CATEGORIES",
    "RENDERINGS",
    "Scene",
    "scene_from_curves",
    "make_scene",
    "scene_set",
    "dashed_image",
    "score",
    "hausdorff",
]

CATEGORIES = (
    "separated",
    "parallel",
    "tangent",
    "sparse",
    "clutter",
    "curvy",
    "many",
    "touching",
)

#: Image renderings of a scene's curves (``make_scene(render=...)``).
RENDERINGS = ("dashes", "dots")


@dataclass
class Scene:
    """A synthetic grouping scene with its ground truth.

    Attributes
    ----------
    image : ndarray float64, shape (n, n)
        Gray levels in ``[0, 1]``: bright dashes on a dark, noisy background.
    points : ndarray float64, shape (N, 2)
        Points ``(i, j)`` in pixels, one per dash (jittered), in random order.
    curves : list of ndarray int
        For each true curve, the indices into ``points`` in their order along it.
    closed : list of bool
        Whether each true curve is closed.
    polylines : list of ndarray float64, shape (L, 2)
        Each true curve sampled every 0.5 px between its first and last point
        (the whole loop for a closed curve).
    category : str
    seed : int
    spacing : float
        Arc length between consecutive points, pixels.
    info : dict
        Generator parameters (dash length, gap, separation, noise, ...).
    """

    image: np.ndarray
    points: np.ndarray
    curves: list[np.ndarray]
    closed: list[bool]
    polylines: list[np.ndarray]
    category: str
    seed: int
    spacing: float
    info: dict = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    def true_edges(self) -> set[tuple[int, int]]:
        """The true consecutive pairs ``(i, j)``, ``i < j``, closing pair included."""
        out: set[tuple[int, int]] = set()
        for idx, cl in zip(self.curves, self.closed, strict=True):
            seq = list(idx) + ([idx[0]] if cl and len(idx) > 2 else [])
            for a, b in zip(seq[:-1], seq[1:], strict=True):
                out.add((min(int(a), int(b)), max(int(a), int(b))))
        return out


# --------------------------------------------------------------------------- curves
def _smooth_curvature(rng, length: float, kmax: float, n_modes: int = 3):
    """Curvature ``κ(s)``, ``s`` in ``[0, length]``: a few low-frequency sines, ``|κ| ≤ kmax``."""
    amps = rng.uniform(-1, 1, n_modes)
    amps *= kmax / max(np.abs(amps).sum(), 1e-9)
    freqs = rng.uniform(0.3, 1.5, n_modes) * 2 * np.pi / length
    phases = rng.uniform(0, 2 * np.pi, n_modes)

    def kappa(s):
        s = np.asarray(s)[..., None]
        return (amps * np.sin(freqs * s + phases)).sum(axis=-1)

    return kappa


def _open_curve(rng, start, theta0, length, kmax, ds=0.25, kappa=None):
    """Arc-length sampled open curve (M, 2) and its unit normals, from a curvature law.

    ``kappa``: the law ``κ(s)`` (default: :func:`_smooth_curvature` of ``kmax``).
    """
    s = np.arange(0.0, length + ds, ds)
    law = _smooth_curvature(rng, length, kmax) if kappa is None else kappa
    kappa = law(s)
    theta = theta0 + np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * ds)])
    tang = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    steps = 0.5 * (tang[1:] + tang[:-1]) * ds
    xy = np.asarray(start, float) + np.concatenate([[[0.0, 0.0]], np.cumsum(steps, axis=0)])
    normal = np.stack([-tang[:, 1], tang[:, 0]], axis=1)
    return xy, normal


def _closed_curve(rng, centre, radius, wobble=0.08, ds=0.25):
    """Smooth star-shaped closed curve ``r(φ) = R(1 + Σ a_k cos(kφ + φ_k))``, sampled every ~ds."""
    n = max(int(2 * np.pi * radius * 1.3 / ds), 64)
    phi = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = np.ones_like(phi)
    for k in (2, 3):
        r += rng.uniform(-wobble, wobble) * np.cos(k * phi + rng.uniform(0, 2 * np.pi))
    xy = np.asarray(centre, float) + radius * r[:, None] * np.stack(
        [np.cos(phi), np.sin(phi)], axis=1
    )
    return _resample(xy, ds, closed=True)


def _resample(xy, ds, closed=False):
    """Resample a polyline at (nearly) constant arc-length step ``ds``."""
    pts = np.vstack([xy, xy[:1]]) if closed else xy
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = s[-1]
    m = max(int(round(total / ds)), 2)
    t = np.linspace(0, total, m, endpoint=not closed)
    return np.stack([np.interp(t, s, pts[:, 0]), np.interp(t, s, pts[:, 1])], axis=1)


def _arclength(xy, closed=False):
    pts = np.vstack([xy, xy[:1]]) if closed else xy
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])


def _inside(xy, n, margin):
    return bool((xy.min() >= margin) and (xy.max() <= n - 1 - margin))


def _min_dist(a, b):
    return float(cKDTree(b).query(a)[0].min())


class _Placed(list):
    """Curves placed so far, with one k-d tree of all their samples."""

    _tree, _count = None, 0

    def clear_of(self, xy, dist) -> bool:
        """Whether every placed curve stays farther than ``dist`` from ``xy``."""
        if not self:
            return True
        if self._tree is None or self._count != len(self):
            self._tree, self._count = cKDTree(np.concatenate(self)), len(self)
        d, _ = self._tree.query(xy, distance_upper_bound=dist * 1.0000001)
        return bool(np.all(d > dist))


# --------------------------------------------------------------------------- drawing
def dashed_image(
    shape, dashes: list[np.ndarray], *, width: float = 0.8, noise: float = 0.0, rng=None
) -> np.ndarray:
    """Draw polylines as bright strokes with Gaussian cross-section, plus pixel noise.

    Parameters
    ----------
    shape : int or (int, int)
        Image shape ``(n0, n1)`` in pixels (an int: a square image).
    dashes : list of ndarray, shape (M, 2)
        Densely sampled strokes (steps ≤ 0.5 px), pixel coordinates.
    width : float
        Standard deviation of the stroke profile, pixels.
    noise : float
        Standard deviation of the additive Gaussian noise (gray levels);
        the result is clipped to ``[0, 1]``.
    rng : numpy Generator, optional
        Needed when ``noise > 0``.

    Returns
    -------
    ndarray float64, shape (n0, n1)
    """
    shp = (int(shape), int(shape)) if np.ndim(shape) == 0 else tuple(int(v) for v in shape)
    mask = np.zeros(shp, dtype=bool)
    for d in dashes:
        ij = np.rint(d).astype(int)
        ok = (ij >= 0).all(axis=1) & (ij < np.array(shp)).all(axis=1)
        mask[ij[ok, 0], ij[ok, 1]] = True
    dist = ndimage.distance_transform_edt(~mask)
    img = np.exp(-(dist**2) / (2 * width**2))
    if noise > 0:
        img = img + rng.normal(0.0, noise, img.shape)
    return np.clip(img, 0.0, 1.0)


def _dash_points(xy, closed, spacing, dash, rng, jitter, anchor=None):
    """Points every ``spacing`` along a curve and the dash (sub-polyline) centred on each.

    ``anchor`` (an arc length) puts one dash centre there. Returns the points
    (K, 2), the dashes, their centres on the curve (K, 2), and the true
    polyline between the first and last point (whole loop if closed).
    """
    s = _arclength(xy, closed)
    total = s[-1]
    if closed:
        k = max(int(round(total / spacing)), 3)
        step = total / k
        phase = rng.uniform(0, step)
        if anchor is not None:
            phase = float(anchor) % step
        centres = phase + step * np.arange(k)
    else:
        k = max(int((total - dash) // spacing) + 1, 2)
        span = (k - 1) * spacing
        first = dash / 2 + rng.uniform(0, max(total - dash - span, 0.0))
        if anchor is not None:
            # The anchored centre, then as many steps either way as fit.
            lo, hi = dash / 2, total - dash / 2
            first = float(anchor) - spacing * np.floor((float(anchor) - lo) / spacing)
            k = max(int((hi - first) // spacing) + 1, 2)
        centres = first + spacing * np.arange(k)
    pts_loop = np.vstack([xy, xy[:1]]) if closed else xy

    def at(t):
        t = np.mod(t, total) if closed else np.clip(t, 0, total)
        return np.stack([np.interp(t, s, pts_loop[:, 0]), np.interp(t, s, pts_loop[:, 1])], -1)

    on_curve = at(centres)
    pts = on_curve + rng.normal(0.0, jitter, (len(centres), 2))
    dashes = [at(np.arange(c - dash / 2, c + dash / 2 + 1e-9, 0.4)) for c in centres]
    if closed:
        true_line = at(np.arange(0, total, 0.5))
    else:
        true_line = at(np.arange(centres[0], centres[-1] + 1e-9, 0.5))
    return pts, dashes, on_curve, true_line


# --------------------------------------------------------------------------- layouts
def _random_open(rng, n, margin, length, kmax):
    start = rng.uniform(margin, n - 1 - margin, 2)
    theta0 = rng.uniform(0, 2 * np.pi)
    return _open_curve(rng, start, theta0, length, kmax)


def _place(count, draw, ok, what, tries=200):
    """``count`` curves by rejection sampling: ``draw() -> (xy, closed)``, kept when
    ``ok(xy, closed, placed)``; all drawn again when one does not fit in ``tries``."""
    for _ in range(400):
        curves, closed = _Placed(), []
        for _c in range(count):
            for _t in range(tries):
                xy, cl = draw()
                if ok(xy, cl, curves):
                    curves.append(xy)
                    closed.append(cl)
                    break
        if len(curves) == count:
            return list(curves), closed
    raise RuntimeError(f"could not lay out {what}; enlarge the image")


def _layout_separated(rng, n, count, spacing, min_sep, margin, closed_prob=0.4):
    """``count`` curves pairwise farther apart than ``min_sep`` (rejection sampling)."""

    def draw():
        if rng.random() < closed_prob:
            r = rng.uniform(0.12, 0.2) * n
            return _closed_curve(rng, rng.uniform(margin + r, n - 1 - margin - r, 2), r), True
        length = rng.uniform(0.45, 0.75) * n
        return _random_open(rng, n, margin, length, kmax=1.0 / (0.35 * n))[0], False

    def ok(xy, cl, placed):
        return _inside(xy, n, margin) and placed.clear_of(xy, min_sep)

    return _place(count, draw, ok, "separated curves")


def _layout_parallel(rng, n, count, sep, margin):
    """``count`` offset copies of one gently bending open curve, ``sep`` pixels apart."""
    for _ in range(400):
        length = rng.uniform(0.55, 0.8) * n
        base, normal = _random_open(rng, n, margin, length, kmax=1.0 / (0.5 * n))
        shift = -0.5 * (count - 1) * sep
        curves = [base + (shift + k * sep) * normal for k in range(count)]
        if all(_inside(c, n, margin) for c in curves):
            return [_resample(c, 0.25) for c in curves], [False] * count
    raise RuntimeError("could not lay out parallel curves")


def _layout_tangent(rng, n, gap, margin):
    """Two crossing-free curves nearly tangent, minimal distance ``gap`` pixels (≥ 0)."""
    for _ in range(400):
        if rng.random() < 0.5:
            # Two closed curves (circles with a slight wobble) almost touching.
            r1, r2 = rng.uniform(0.15, 0.22, 2) * n
            ang = rng.uniform(0, 2 * np.pi)
            u = np.array([np.cos(ang), np.sin(ang)])
            c1 = np.array([n / 2, n / 2]) - u * (r2 + gap / 2)
            c2 = c1 + u * (r1 + r2 + gap)
            a = _closed_curve(rng, c1, r1, wobble=0.0)
            b = _closed_curve(rng, c2, r2, wobble=0.0)
            curves, closed = [a, b], [True, True]
        else:
            # An open curve and a second one peeling away quadratically from it.
            length = rng.uniform(0.6, 0.8) * n
            base, normal = _random_open(rng, n, margin, length, kmax=1.0 / (0.5 * n))
            s = _arclength(base)
            s0 = rng.uniform(0.35, 0.65) * s[-1]
            beta = rng.uniform(0.004, 0.01)
            off = gap + beta * (s - s0) ** 2
            other = base + off[:, None] * normal
            curves, closed = [base, _resample(other, 0.25)], [False, False]
        if all(_inside(c, n, margin) for c in curves):
            if abs(_min_dist(curves[0], curves[1]) - gap) < max(0.5 * gap, 0.3):
                return curves, closed
    raise RuntimeError("could not lay out tangent curves")


def _clutter_strokes(rng, n, count, length=(4.0, 9.0)):
    out = []
    for _ in range(count):
        c = rng.uniform(0, n - 1, 2)
        ang = rng.uniform(0, np.pi)
        half = 0.5 * rng.uniform(*length)
        t = np.arange(-half, half + 1e-9, 0.4)
        out.append(c + t[:, None] * np.array([np.cos(ang), np.sin(ang)]))
    return out


def _self_avoiding(xy, spacing, closed=False) -> bool:
    """No two parts of a curve come within 1.2 spacings unless they are within 2 along it."""
    s = _arclength(xy, closed)[: xy.shape[0]]
    pairs = cKDTree(xy).query_pairs(1.2 * spacing, output_type="ndarray")
    if pairs.size == 0:
        return True
    sep = np.abs(s[pairs[:, 0]] - s[pairs[:, 1]])
    if closed:
        sep = np.minimum(sep, s[-1] - sep)
    return bool((sep <= 2.0 * spacing).all())


def _layout_curvy(rng, n, spacing, margin):
    """One or two high-curvature curves, farther than two spacings apart."""
    count = int(rng.integers(1, 3))

    def draw():
        if rng.random() < 0.35:
            lobes = int(rng.integers(3, 6))
            r = rng.uniform(0.2, 0.3) * n
            centre = rng.uniform(margin + 1.4 * r, n - 1 - margin - 1.4 * r, 2)
            amp = rng.uniform(0.18, 0.3)
            phi = np.linspace(0, 2 * np.pi, max(int(2 * np.pi * r * 2 / 0.25), 64))[:-1]
            rad = r * (1 + amp * np.cos(lobes * phi + rng.uniform(0, 2 * np.pi)))
            ring = centre + rad[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=1)
            return _resample(ring, 0.25, closed=True), True
        # A meander θ(s) = θ0 + A sin(2πs/λ + φ): |κ| up to 2πA/λ, i.e. turns of
        # 0.6-1.1 rad (35-63°) per spacing at the bends.
        amp = rng.uniform(0.8, 1.4)
        wavelength = 2 * np.pi * amp * spacing / rng.uniform(0.6, 1.1)
        phase = rng.uniform(0, 2 * np.pi)
        k = 2 * np.pi / wavelength

        def law(t):
            return amp * k * np.cos(k * t + phase)

        length = rng.uniform(7.0, 12.0) * spacing
        start = rng.uniform(margin, n - 1 - margin, 2)
        return _open_curve(rng, start, rng.uniform(0, 2 * np.pi), length, 0.0, kappa=law)[0], False

    def ok(xy, cl, placed):
        return (
            _inside(xy, n, margin)
            and _self_avoiding(xy, spacing, cl)
            and placed.clear_of(xy, 2.0 * spacing)
        )

    return _place(count, draw, ok, "curvy curves")


def _layout_many(rng, n, spacing, margin):
    """Five to nine short open curves, pairwise more than 1.1 spacings apart."""
    count = int(rng.integers(5, 10))

    def draw():
        length = rng.uniform(2.6, 7.5) * spacing
        return _random_open(rng, n, margin, length, kmax=1.0 / (3.0 * spacing))[0], False

    def ok(xy, cl, placed):
        return _inside(xy, n, margin) and placed.clear_of(xy, 1.1 * spacing)

    return _place(count, draw, ok, "many open curves", tries=300)


def _contact(a, b) -> tuple[float, float]:
    """Arc lengths on ``a`` and ``b`` of their closest pair of samples."""
    d, j = cKDTree(b).query(a)
    i = int(np.argmin(d))
    return float(_arclength(a)[i]), float(_arclength(b)[int(j[i])])


# --------------------------------------------------------------------------- public
def make_scene(
    category: str,
    *,
    seed: int = 0,
    size: int | None = None,
    spacing: float = 18.0,
    dash: float | None = None,
    noise: float = 0.05,
    jitter: float = 0.3,
    render: str = "dashes",
) -> Scene:
    """Draw one random scene of a category.

    Parameters
    ----------
    category : str
        One of :data:`CATEGORIES`.
    seed : int
        Seed of the random generator (the scene is a function of the arguments).
    size : int, optional
        Image side ``n``, pixels (≥ 96). Default: 192 px at a spacing of 18 px,
        in proportion at other spacings (so the curves hold as many points).
    spacing : float
        Arc length between consecutive points, pixels (doubled for ``"sparse"``).
    dash : float, optional
        Dash length, pixels; the gap between dashes is ``spacing - dash``.
        Default: ``spacing * 5 / 9`` (10 px at 18 px).
    noise : float
        Pixel noise standard deviation (gray levels; 0.35 for ``"clutter"``).
    jitter : float
        Standard deviation of the point positions around the dash centres, px.
    render : {"dashes", "dots"}
        Draw each point's stretch of curve as a dash, or only a dot at the dash
        centre (no orientation in the image). The points and the ground truth
        do not depend on it.

    Returns
    -------
    Scene

    Examples
    --------
    >>> from anigeo.grouping.scenes import make_scene
    >>> a = make_scene("many", seed=1)
    >>> b = make_scene("many", seed=1, render="dots")
    >>> a.image.shape, len(a.curves), bool((a.points == b.points).all())
    ((192, 192), 8, True)
    """
    if category not in CATEGORIES:
        raise ValueError(f"category must be one of {CATEGORIES}, got {category!r}")
    if render not in RENDERINGS:
        raise ValueError(f"render must be one of {RENDERINGS}, got {render!r}")
    if not (np.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing must be a positive number of pixels, got {spacing!r}")
    if size is None:
        size = max(96, int(round(192 * spacing / 18.0)))
    if dash is None:
        dash = spacing * 5.0 / 9.0
    if int(size) < 96:
        raise ValueError(f"size must be >= 96 pixels, got {size}")
    if not 0 < dash < spacing:
        raise ValueError(f"need 0 < dash < spacing, got dash={dash}, spacing={spacing}")
    n = int(size)
    rng = np.random.default_rng([int(seed), CATEGORIES.index(category)])
    margin = 8.0
    gap = spacing - dash
    info = {"dash": dash, "gap": gap, "noise": noise, "jitter": jitter, "render": render}
    clutter = []
    anchors = None
    factors = None
    if category == "separated":
        curves, closed = _layout_separated(
            rng, n, int(rng.integers(2, 4)), spacing, 2.2 * spacing, margin
        )
    elif category == "parallel":
        sep = rng.uniform(0.55, 0.8) * gap
        info["separation"] = sep
        curves, closed = _layout_parallel(rng, n, int(rng.integers(2, 4)), sep, margin)
    elif category == "tangent":
        tg = rng.uniform(0.5, 0.8) * gap
        info["separation"] = tg
        curves, closed = _layout_tangent(rng, n, tg, margin)
    elif category == "sparse":
        spacing = 2.0 * spacing
        dash = 0.6 * dash
        info.update(dash=dash, gap=spacing - dash)
        curves, closed = _layout_separated(rng, n, 2, spacing, 1.3 * spacing, margin, 0.5)
    elif category == "clutter":
        noise = max(noise, 0.35)
        info["noise"] = noise
        curves, closed = _layout_separated(
            rng, n, int(rng.integers(2, 4)), spacing, 2.2 * spacing, margin
        )
        clutter = _clutter_strokes(rng, n, count=int(0.004 * n * n))
        info["clutter_strokes"] = len(clutter)
    elif category == "curvy":
        curves, closed = _layout_curvy(rng, n, spacing, margin)
    elif category == "many":
        curves, closed = _layout_many(rng, n, spacing, margin)
        factors = rng.uniform(0.8, 1.25, len(curves))
    else:  # touching
        tg = rng.uniform(0.0, 1.0)
        info["separation"] = tg
        curves, closed = _layout_tangent(rng, n, tg, margin)
        anchors = _contact(curves[0], curves[1])
    info["spacings"] = [
        spacing * float(f) for f in (np.ones(len(curves)) if factors is None else factors)
    ]
    return _draw(curves, closed, n, spacing, rng, info, category, seed, clutter, anchors)


def _draw(curves, closed, shape, spacing, rng, info, category, seed, clutter=(), anchors=None):
    """Points, dashes (or dots), image and ground truth of laid-out curves.

    ``info`` holds the drawing's ``dash``, ``noise``, ``jitter``, ``render``
    and per-curve ``spacings``; ``anchors`` an arc length per curve where a
    point must fall.
    """
    steps = info["spacings"]
    dash, noise, jitter, render = (info[k] for k in ("dash", "noise", "jitter", "render"))
    all_pts, all_dashes, all_dots, lines, groups = [], [], [], [], []
    k0 = 0
    for c, (xy, cl) in enumerate(zip(curves, closed, strict=True)):
        anchor = None if anchors is None else anchors[c]
        pts, dashes, centres, line = _dash_points(
            xy, cl, steps[c], dash * steps[c] / spacing, rng, jitter, anchor
        )
        all_pts.append(pts)
        all_dashes.extend(dashes)
        all_dots.extend(centres[:, None, :])
        lines.append(line)
        groups.append(np.arange(k0, k0 + len(pts)))
        k0 += len(pts)
    shp = (int(shape), int(shape)) if np.ndim(shape) == 0 else tuple(int(v) for v in shape)
    points = np.clip(np.concatenate(all_pts), 0.0, np.array(shp, float) - 1.0)
    # Random point order so that nothing can lean on the index order.
    perm = rng.permutation(points.shape[0])
    inv = np.empty_like(perm)
    inv[perm] = np.arange(perm.size)
    points = points[perm]
    groups = [inv[g] for g in groups]
    strokes = all_dashes if render == "dashes" else all_dots
    image = dashed_image(shp, strokes + list(clutter), noise=noise, rng=rng)
    return Scene(image, points, groups, list(closed), lines, category, int(seed), spacing, info)


def scene_from_curves(
    curves,
    closed,
    shape,
    *,
    spacing: float,
    dash: float | None = None,
    noise: float = 0.05,
    jitter: float = 0.3,
    render: str = "dashes",
    seed: int = 0,
) -> Scene:
    """A scene of given curves (a drawing's contours, say), drawn like :func:`make_scene`'s.

    Parameters
    ----------
    curves : list of array_like, shape (M, 2)
        Polylines ``(i, j)`` in pixels, densely sampled or not (they are
        resampled every 0.25 px).
    closed : list of bool
        Whether each polyline is a closed curve.
    shape : int or (int, int)
        Image shape, pixels.
    spacing, dash, noise, jitter, render
        As :func:`make_scene`.
    seed : int
        Seed of the points' phase and jitter, the point order and the noise.

    Returns
    -------
    Scene
        Category ``"custom"``.

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo.grouping.scenes import scene_from_curves
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> circle = 50 + 30 * np.stack([np.cos(t), np.sin(t)], axis=1)
    >>> sc = scene_from_curves([circle], [True], 100, spacing=15.0)
    >>> sc.n_points, sc.closed, sc.image.shape
    (13, [True], (100, 100))
    """
    if render not in RENDERINGS:
        raise ValueError(f"render must be one of {RENDERINGS}, got {render!r}")
    if not (np.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing must be a positive number of pixels, got {spacing!r}")
    dash = spacing * 5.0 / 9.0 if dash is None else float(dash)
    if not 0 < dash < spacing:
        raise ValueError(f"need 0 < dash < spacing, got dash={dash}, spacing={spacing}")
    if len(curves) != len(closed) or not curves:
        raise ValueError("give one closed flag per curve, and at least one curve")
    lines = [
        _resample(np.asarray(c, dtype=np.float64).reshape(-1, 2), 0.25, closed=bool(cl))
        for c, cl in zip(curves, closed, strict=True)
    ]
    rng = np.random.default_rng([int(seed), len(CATEGORIES)])
    info = {
        "dash": dash,
        "gap": spacing - dash,
        "noise": noise,
        "jitter": jitter,
        "render": render,
        "spacings": [float(spacing)] * len(lines),
    }
    return _draw(lines, [bool(c) for c in closed], shape, spacing, rng, info, "custom", seed)


def scene_set(per_category: int = 20, *, seed: int = 0, categories=CATEGORIES, **kwargs):
    """``per_category`` scenes of each category, seeds ``seed, seed + 1, ...``.

    Returns
    -------
    list of Scene
        Grouped by category in the order of ``categories``.
    """
    out = []
    for cat in categories:
        for k in range(int(per_category)):
            out.append(make_scene(cat, seed=seed + k, **kwargs))
    return out
