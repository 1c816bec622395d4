"""Varying metrics whose geodesic distance is known in closed form.

They measure the scheme's accuracy where it matters (image-derived metrics
vary) and its order under refinement; the tests and ``benchmarks/fast_marching.py``
use them (docs/design.md, "Second order").

- **Pull-backs** ``H = Jᵀ J`` of the Euclidean metric by a diffeomorphism
  ``φ`` of the unit square with Jacobian ``J``: the distance is
  ``|φ(x) - φ(s)|`` wherever the straight segment between ``φ(s)`` and
  ``φ(x)`` stays in ``φ(square)``, which holds on the inner half of the grid
  for the maps here.
- **A spherical cap** seen from above: the height field
  ``z = sqrt(R² - x² - y²)`` over the disc of radius ``0.7 R`` (a cap smaller
  than a hemisphere, so geodesically convex); the distance is the great-circle
  distance ``R arccos(p·q / R²)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..metric import Metric

__all__ = ["ExactCase", "pullback", "sphere_cap", "PULLBACKS"]


@dataclass(frozen=True)
class ExactCase:
    """A metric on a grid with its exact distance from one seed.

    Attributes
    ----------
    metric : Metric
        Shape ``(n, n)``.
    spacing : float
        Pixel size ``h``; distances are in these physical units.
    seed : ndarray float64, shape (2,)
        Seed in pixel units (between pixel centres).
    exact : ndarray float64, shape (n, n)
        Exact distance from the seed, physical units.
    inner : ndarray bool, shape (n, n)
        Where errors are measured (away from the grid's edge).
    domain : ndarray bool, shape (n, n), or None
    """

    metric: Metric
    spacing: float
    seed: np.ndarray
    exact: np.ndarray
    inner: np.ndarray
    domain: np.ndarray | None = None

    def errors(self, distance) -> tuple[float, float]:
        """Mean and largest ``|U - exact|`` on :attr:`inner`, relative to the largest exact there.

        ``distance`` is an ``(n, n)`` array or a :class:`Propagation`.
        """
        d = np.asarray(getattr(distance, "distance", distance))[self.inner]
        e = self.exact[self.inner]
        err = np.abs(d - e) / e.max()
        return float(err.mean()), float(err.max())


#: The maps ``φ(u) = M (u0 + a sin(f u1), u1 + b sin(f u0))``: name -> (M, a, b, f).
#: "shear6" is a shear and a 6:1 stretch; the others change the orientation,
#: the stretch and the frequency.
PULLBACKS = {
    "shear6": (
        np.array([[np.cos(0.4), -np.sin(0.4)], [np.sin(0.4), np.cos(0.4)]])
        @ np.diag([6.0, 1.0])
        @ np.array([[1.0, 0.5], [0.0, 1.0]]),
        0.1,
        0.1,
        2 * np.pi,
    ),
    "shear4": (
        np.array([[np.cos(-1.0), -np.sin(-1.0)], [np.sin(-1.0), np.cos(-1.0)]])
        @ np.diag([1.0, 4.0])
        @ np.array([[1.0, 0.0], [-0.7, 1.0]]),
        0.05,
        -0.07,
        3 * np.pi,
    ),
    "stretch10": (
        np.array([[np.cos(2.0), -np.sin(2.0)], [np.sin(2.0), np.cos(2.0)]]) @ np.diag([10.0, 1.0]),
        -0.06,
        0.08,
        2.5 * np.pi,
    ),
}


def pullback(n: int, name: str = "shear6") -> ExactCase:
    """The pull-back of the Euclidean metric by the map :data:`PULLBACKS` ``[name]``.

    Parameters
    ----------
    n : int
        Grid size; the unit square is sampled with spacing ``1 / (n - 1)``.
    name : str
        A key of :data:`PULLBACKS`.

    Returns
    -------
    ExactCase
        Seed near the centre, between pixels; errors measured on the inner half.

    Examples
    --------
    >>> import anigeo
    >>> from anigeo.marching.exact import pullback
    >>> case = pullback(129)
    >>> errors = [
    ...     case.errors(anigeo.fast_marching(case.metric, case.seed, order=k, spacing=case.spacing))
    ...     for k in (1, 2)
    ... ]
    >>> [round(mean, 4) for mean, worst in errors]  # mean relative error, order 1 and 2
    [0.0122, 0.0027]
    """
    if name not in PULLBACKS:
        raise ValueError(f"name must be one of {sorted(PULLBACKS)}, got {name!r}")
    M, a, b, f = PULLBACKS[name]
    h = 1.0 / (n - 1)
    u0, u1 = np.meshgrid(np.arange(n) * h, np.arange(n) * h, indexing="ij")

    def phi(p0, p1):
        q0 = p0 + a * np.sin(f * p1)
        q1 = p1 + b * np.sin(f * p0)
        return M[0, 0] * q0 + M[0, 1] * q1, M[1, 0] * q0 + M[1, 1] * q1

    Jp = np.zeros((n, n, 2, 2))
    Jp[..., 0, 0] = 1.0
    Jp[..., 0, 1] = a * f * np.cos(f * u1)
    Jp[..., 1, 0] = b * f * np.cos(f * u0)
    Jp[..., 1, 1] = 1.0
    J = np.einsum("ab,ijbc->ijac", M, Jp)
    H = np.einsum("ijba,ijbc->ijac", J, J)
    seed = np.array([(n - 1) * 0.5 + 0.37, (n - 1) * 0.5 - 0.21])
    f0, f1 = phi(u0, u1)
    g0, g1 = phi(seed[0] * h, seed[1] * h)
    q = n // 4
    inner = np.zeros((n, n), bool)
    inner[q : n - q, q : n - q] = True
    return ExactCase(Metric(H), h, seed, np.hypot(f0 - g0, f1 - g1), inner)


def sphere_cap(n: int, radius: float = 1.0) -> ExactCase:
    """The surface metric of a spherical cap of half-width ``0.7 radius``, seen from above.

    Parameters
    ----------
    n : int
        Grid size over ``[-0.7 R, 0.7 R]²``; the domain is the disc of radius
        ``0.7 R``, errors are measured within ``0.5 R``.
    radius : float
        Sphere radius ``R`` (physical units).

    Returns
    -------
    ExactCase

    Examples
    --------
    >>> import anigeo
    >>> from anigeo.marching.exact import sphere_cap
    >>> case = sphere_cap(65)
    >>> prop = anigeo.fast_marching(
    ...     case.metric, case.seed, spacing=case.spacing, domain=case.domain
    ... )
    >>> bool(case.errors(prop.distance)[0] < 0.01)
    True
    """
    R = float(radius)
    half = 0.7 * R
    h = 2 * half / (n - 1)
    x = -half + h * np.arange(n)
    X, Y = np.meshgrid(x, x, indexing="ij")
    r2 = X * X + Y * Y
    domain = r2 <= half * half
    Z2 = np.maximum(R * R - r2, 1e-12 * R * R)
    # H = I + ∇z ∇zᵀ with ∇z = -(x, y) / z, exactly (no finite differences).
    H = np.zeros((n, n, 2, 2))
    H[..., 0, 0] = 1.0 + X * X / Z2
    H[..., 0, 1] = H[..., 1, 0] = X * Y / Z2
    H[..., 1, 1] = 1.0 + Y * Y / Z2
    seed = np.array([(n - 1) * 0.45 + 0.31, (n - 1) * 0.55 - 0.17])
    sx, sy = -half + h * seed[0], -half + h * seed[1]
    sz = np.sqrt(R * R - sx * sx - sy * sy)
    cosang = (X * sx + Y * sy + np.sqrt(Z2) * sz) / (R * R)
    exact = R * np.arccos(np.clip(cosang, -1.0, 1.0))
    inner = r2 <= (0.5 * R) ** 2
    return ExactCase(Metric(H), h, seed, exact, inner, domain)
