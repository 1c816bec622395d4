"""Fields of symmetric 2x2 tensors on a grid: :class:`TensorField` and :class:`Metric`.

Tensors are stored as three float64 arrays ``H00, H01, H11`` of the grid's shape,
in the ``(i, j)`` = ``(row, column)`` axes. A :class:`Metric` is a
:class:`TensorField` whose tensors are all symmetric positive definite; it defines
the length of a curve as ``∫ sqrt(γ'ᵀ H(γ) γ') dt`` (paper eq. 1). See
docs/design.md, "Metrics" and "Indexing and units".
"""

from __future__ import annotations

import numpy as np

from ._tensor_kernels import first_bad_tensor, pixel_step_lengths

__all__ = ["TensorField", "Metric"]


def _as_grid_shape(shape, name: str = "shape") -> tuple[int, int]:
    try:
        shp = tuple(int(s) for s in shape)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a pair of positive integers, got {shape!r}") from exc
    if len(shp) != 2 or min(shp) < 1:
        raise ValueError(f"{name} must be a pair of positive integers, got {shape!r}")
    return shp


def _index_str(flat_index: int, shape: tuple[int, ...]) -> str:
    return str(tuple(int(v) for v in np.unravel_index(flat_index, shape)))


def _components_from_array(data, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    arr = np.asarray(data)
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
        raise TypeError(f"{name} must be a numeric array, got dtype {arr.dtype}")
    if np.iscomplexobj(arr):
        raise TypeError(f"{name} must be real, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    if arr.ndim == 4 and arr.shape[2:] == (2, 2):
        bad = ~np.isfinite(arr).all(axis=(2, 3))
        if bad.any():
            idx = _index_str(np.flatnonzero(bad)[0], bad.shape)
            raise ValueError(f"{name} has a non-finite tensor at pixel {idx}")
        h00, h01, h10, h11 = arr[..., 0, 0], arr[..., 0, 1], arr[..., 1, 0], arr[..., 1, 1]
        scale = np.maximum(np.abs(h00) + np.abs(h11), np.finfo(float).tiny)
        asym = np.abs(h01 - h10) > 1e-10 * scale
        if asym.any():
            idx = _index_str(np.flatnonzero(asym)[0], asym.shape)
            raise ValueError(f"{name} is not symmetric at pixel {idx} (H01 != H10)")
        return h00, 0.5 * (h01 + h10), h11
    if arr.ndim == 3 and arr.shape[2] == 3:
        return arr[..., 0], arr[..., 1], arr[..., 2]
    raise ValueError(
        f"{name} must have shape (n0, n1, 2, 2) or (n0, n1, 3) (H00, H01, H11), got {arr.shape}"
    )


class TensorField:
    """A field of symmetric 2x2 tensors (positive semi-definite allowed).

    Parameters
    ----------
    data : array_like
        Shape ``(n0, n1, 2, 2)`` (full tensors, must be symmetric) or
        ``(n0, n1, 3)`` holding ``(H00, H01, H11)`` in the ``(i, j)`` axes.

    Notes
    -----
    Components are available as the float64 arrays :attr:`h00`, :attr:`h01`,
    :attr:`h11`, each of shape ``(n0, n1)``.

    Examples
    --------
    A rank-one field (a structure tensor may be one), positive semi-definite:

    >>> import numpy as np
    >>> from anigeo import TensorField
    >>> data = np.zeros((30, 40, 3))
    >>> data[..., 0] = 2.0  # H00
    >>> T = TensorField(data)
    >>> T.shape, T.tensors.shape
    ((30, 40), (30, 40, 2, 2))
    >>> float(T.anisotropy()[0, 0])
    1.0
    """

    _kind = "tensor field"
    # The validation of _set: semi-definite up to rounding (rank-one tensors
    # v vᵀ have a determinant of rounding size ~1e-16 tr²), see first_bad_tensor.
    _definite = False
    _positive = "positive semi-definite"

    def __init__(self, data, *, _name: str = "data"):
        h00, h01, h11 = _components_from_array(data, _name)
        self._set(h00, h01, h11, _name)

    def _set(self, h00, h01, h11, name):
        h00 = np.ascontiguousarray(h00, dtype=np.float64)
        h01 = np.ascontiguousarray(h01, dtype=np.float64)
        h11 = np.ascontiguousarray(h11, dtype=np.float64)
        if h00.ndim != 2 or h00.shape != h01.shape or h00.shape != h11.shape:
            raise ValueError(f"{name} components must be 2-D arrays of one shape")
        # One pass, no grid-sized temporaries (docs/design.md, "Metrics").
        nonfinite, bad = first_bad_tensor(h00, h01, h11, self._definite)
        if nonfinite >= 0:
            idx = _index_str(nonfinite, h00.shape)
            raise ValueError(f"{name} has a non-finite tensor at pixel {idx}")
        if bad >= 0:
            idx = _index_str(bad, h00.shape)
            raise ValueError(f"{name} is not {self._positive} at pixel {idx}")
        self.h00, self.h01, self.h11 = h00, h01, h11
        for a in (self.h00, self.h01, self.h11):
            a.flags.writeable = False

    @classmethod
    def _from_components(cls, h00, h01, h11, name="data"):
        obj = cls.__new__(cls)
        obj._set(h00, h01, h11, name)
        return obj

    # ------------------------------------------------------------------ shape
    @property
    def shape(self) -> tuple[int, int]:
        """Grid shape ``(n0, n1)``."""
        return self.h00.shape

    @property
    def tensors(self) -> np.ndarray:
        """Full tensors as a new ``(n0, n1, 2, 2)`` float64 array."""
        out = np.empty(self.shape + (2, 2))
        out[..., 0, 0] = self.h00
        out[..., 0, 1] = self.h01
        out[..., 1, 0] = self.h01
        out[..., 1, 1] = self.h11
        return out

    def components(self) -> np.ndarray:
        """Components ``(H00, H01, H11)`` stacked as a new ``(n0, n1, 3)`` array.

        Examples
        --------
        >>> from anigeo import Metric
        >>> Metric.constant([[4.0, 1.0], [1.0, 2.0]], (30, 30)).components()[0, 0].tolist()
        [4.0, 1.0, 2.0]
        """
        return np.stack([self.h00, self.h01, self.h11], axis=-1)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(shape={self.shape})"

    # ------------------------------------------------------------ spectral
    def eigen(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eigen-decomposition ``H = λ1 e1 e1ᵀ + λ2 e2 e2ᵀ`` (paper eq. 1).

        Returns
        -------
        lam1, lam2 : ndarray, shape (n0, n1)
            Eigenvalues with ``lam1 >= lam2``.
        e1 : ndarray, shape (n0, n1, 2)
            Unit eigenvector of ``lam1`` in the ``(i, j)`` axes (sign arbitrary);
            ``e2 = (-e1[..., 1], e1[..., 0])``. Where the tensor is isotropic,
            ``e1 = (1, 0)``.

        Examples
        --------
        >>> import numpy as np
        >>> from anigeo import Metric
        >>> lam1, lam2, e1 = Metric.from_eigen(np.pi / 2, 9.0, 1.0, shape=(30, 30)).eigen()
        >>> round(float(lam1[0, 0]), 6), round(float(lam2[0, 0]), 6)
        (9.0, 1.0)
        >>> np.round(np.abs(e1[0, 0]), 6).tolist()  # along j: (cos θ, sin θ) for θ = π/2
        [0.0, 1.0]
        """
        a, c, b = self.h00, self.h01, self.h11
        half_tr = 0.5 * (a + b)
        r = np.hypot(0.5 * (a - b), c)
        lam1 = half_tr + r
        lam2 = half_tr - r
        theta = 0.5 * np.arctan2(2.0 * c, a - b)
        e1 = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        return lam1, lam2, e1

    def anisotropy(self) -> np.ndarray:
        """Anisotropy ``α = (λ1 - λ2) / (λ1 + λ2)`` in ``[0, 1]`` (paper eq. 2), shape (n0, n1).

        Zero tensors have anisotropy 0.

        Examples
        --------
        >>> from anigeo import Metric
        >>> H = Metric.from_eigen(0.0, 3.0, 1.0, shape=(30, 30))
        >>> round(float(H.anisotropy()[5, 5]), 6)  # (3 - 1) / (3 + 1)
        0.5
        """
        a, c, b = self.h00, self.h01, self.h11
        tr = a + b
        num = np.sqrt((a - b) ** 2 + 4.0 * c * c)
        with np.errstate(invalid="ignore", divide="ignore"):
            alpha = np.where(tr > 0, num / np.where(tr > 0, tr, 1.0), 0.0)
        return np.clip(alpha, 0.0, 1.0)

    def orientation(self) -> np.ndarray:
        """Angle θ of ``e1 = (cos θ, sin θ)`` in radians, in ``(-π/2, π/2]``, shape (n0, n1).

        Examples
        --------
        >>> from anigeo import Metric
        >>> round(float(Metric.from_eigen(0.3, 4.0, 1.0, shape=(30, 30)).orientation()[0, 0]), 6)
        0.3
        """
        return 0.5 * np.arctan2(2.0 * self.h01, self.h00 - self.h11)


class Metric(TensorField):
    """A Riemannian metric: a field of symmetric positive definite 2x2 tensors.

    Parameters
    ----------
    data : array_like
        Shape ``(n0, n1, 2, 2)`` or ``(n0, n1, 3)`` (``H00, H01, H11``).

    Raises
    ------
    ValueError
        If a tensor is non-finite, asymmetric or not positive definite; the
        message names the first bad pixel.

    Notes
    -----
    A metric with eigenvalues ``1/h1², 1/h2²`` gives unit length to a step of
    ``h1`` along ``e1`` and ``h2`` along ``e2``. Travel is cheapest along the
    eigenvector of the *smallest* eigenvalue (``e2`` with this class's ordering
    ``λ1 >= λ2``), so geodesics tend to follow it. The paper's remark that
    geodesics follow ``e1`` refers to its grouping metric (eq. 9), whose first
    eigenvector carries the smaller value ``ψ(μ1)``.

    Examples
    --------
    >>> import numpy as np
    >>> from anigeo import Metric
    >>> H = np.zeros((30, 40, 2, 2))
    >>> H[..., 0, 0], H[..., 1, 1] = 4.0, 1.0
    >>> metric = Metric(H)
    >>> metric
    Metric(shape=(30, 40))
    >>> Metric(np.zeros((30, 40, 3)))
    Traceback (most recent call last):
    ...
    ValueError: metric is not positive definite at pixel (0, 0)
    """

    _kind = "metric"
    _definite = True
    _positive = "positive definite"

    def __init__(self, data):
        super().__init__(data, _name="metric")

    # ----------------------------------------------------------- builders
    @classmethod
    def constant(cls, H, shape) -> Metric:
        """The same tensor ``H`` (2x2 SPD array_like) at every pixel of a grid ``shape``.

        Examples
        --------
        >>> from anigeo import Metric
        >>> H = Metric.constant([[1.0, 0.0], [0.0, 4.0]], (30, 40))
        >>> H.shape, float(H.h11[0, 0])
        ((30, 40), 4.0)
        """
        shp = _as_grid_shape(shape)
        h = np.asarray(H, dtype=np.float64)
        if h.shape != (2, 2):
            raise ValueError(f"H must be a 2x2 matrix, got shape {h.shape}")
        if not np.isfinite(h).all():
            raise ValueError("H must be finite")
        if abs(h[0, 1] - h[1, 0]) > 1e-12 * (abs(h[0, 0]) + abs(h[1, 1])):
            raise ValueError("H must be symmetric")
        if not (h[0, 0] > 0 and np.linalg.det(h) > 0):
            raise ValueError("H must be positive definite")
        off = 0.5 * (h[0, 1] + h[1, 0])
        return cls._from_components(
            np.full(shp, h[0, 0]), np.full(shp, off), np.full(shp, h[1, 1]), "H"
        )

    @classmethod
    def isotropic(cls, W, shape=None) -> Metric:
        """Isotropic metric ``H = W² Id`` from a cost per unit length ``W > 0``.

        Parameters
        ----------
        W : array_like, shape (n0, n1), or scalar
            Cost per unit length (a slowness). The distance map then solves the
            eikonal equation ``|∇U| = W`` (paper eq. 6; the paper writes the
            metric as ``W Id`` with its own ``W`` being our ``W²``).
        shape : pair of int, optional
            Grid shape, required when ``W`` is a scalar.

        Examples
        --------
        A cost twice as high in the right half of the grid:

        >>> import numpy as np
        >>> from anigeo import Metric
        >>> W = np.ones((30, 40))
        >>> W[:, 20:] = 2.0
        >>> H = Metric.isotropic(W)
        >>> float(H.h00[0, 0]), float(H.h00[0, 39]), float(H.h01.max())
        (1.0, 4.0, 0.0)
        """
        w = np.asarray(W, dtype=np.float64)
        if w.ndim == 0:
            if shape is None:
                raise ValueError("shape is required when W is a scalar")
            w = np.full(_as_grid_shape(shape), float(w))
        elif w.ndim != 2:
            raise ValueError(f"W must be a 2-D array, got shape {w.shape}")
        if shape is not None and w.shape != _as_grid_shape(shape):
            raise ValueError(f"W has shape {w.shape}, expected {tuple(shape)}")
        bad = ~(np.isfinite(w) & (w > 0))
        if bad.any():
            idx = _index_str(np.flatnonzero(bad)[0], w.shape)
            raise ValueError(f"W must be finite and > 0; bad value at pixel {idx}")
        w2 = w * w
        return cls._from_components(w2, np.zeros_like(w2), w2.copy(), "W")

    @classmethod
    def from_eigen(cls, theta, lam1, lam2, shape=None) -> Metric:
        """Metric ``λ1 e1 e1ᵀ + λ2 e2 e2ᵀ`` with ``e1 = (cos θ, sin θ)`` in the ``(i, j)`` axes.

        Parameters
        ----------
        theta : array_like or float
            Angle of ``e1`` in radians, measured from the ``i`` axis toward ``j``.
        lam1, lam2 : array_like or float
            Eigenvalues (> 0) along ``e1`` and ``e2``.
        shape : pair of int, optional
            Grid shape; required when all three arguments are scalars.

        Scalars and arrays broadcast to the grid.

        Examples
        --------
        Eigenvalue 100 across the ``i`` axis and 1 along ``j``: travel along
        ``j`` is ten times cheaper.

        >>> from anigeo import Metric
        >>> H = Metric.from_eigen(0.0, 100.0, 1.0, shape=(30, 40))
        >>> H.at((3, 4)).tolist()
        [[100.0, 0.0], [0.0, 1.0]]
        """
        th, l1, l2 = (np.asarray(v, dtype=np.float64) for v in (theta, lam1, lam2))
        if shape is None:
            try:
                shp = np.broadcast_shapes(th.shape, l1.shape, l2.shape)
            except ValueError as exc:
                raise ValueError(f"theta, lam1, lam2 do not broadcast: {exc}") from None
            if len(shp) != 2:
                raise ValueError("shape is required unless theta, lam1 or lam2 is a 2-D array")
        else:
            shp = _as_grid_shape(shape)
        for name, v in (("theta", th), ("lam1", l1), ("lam2", l2)):
            try:
                np.broadcast_to(v, shp)
            except ValueError:
                raise ValueError(f"{name} of shape {v.shape} does not broadcast to {shp}") from None
            if not np.isfinite(v).all():
                raise ValueError(f"{name} must be finite")
        for name, v in (("lam1", l1), ("lam2", l2)):
            if (v <= 0).any():
                idx = _index_str(np.flatnonzero(np.broadcast_to(v, shp) <= 0)[0], shp)
                raise ValueError(f"{name} must be > 0; bad value at pixel {idx}")
        c, s = np.cos(th), np.sin(th)
        h00 = np.broadcast_to(l1 * c * c + l2 * s * s, shp)
        h01 = np.broadcast_to((l1 - l2) * c * s, shp)
        h11 = np.broadcast_to(l1 * s * s + l2 * c * c, shp)
        return cls._from_components(h00, h01, h11, "metric")

    @classmethod
    def from_function(cls, f, shape, *, vectorized: bool | None = None) -> Metric:
        """Metric from a user function of the pixel indices ``f(i, j)``.

        Parameters
        ----------
        f : callable
            ``f(i, j)`` returns either the tensor ``H`` (a 2x2 array_like) or a
            3-tuple ``(θ, λ1, λ2)`` for :meth:`from_eigen`.
        shape : pair of int
            Grid shape ``(n0, n1)``.
        vectorized : bool, optional
            ``True``: call ``f`` once on the float64 index grids ``i, j`` of
            shape ``(n0, n1)`` (``np.indices``); it must return a tuple of
            three arrays broadcasting to the grid, or ``H`` of shape
            ``(n0, n1, 2, 2)`` or ``(2, 2, n0, n1)`` (as built by
            ``np.array([[a, b], [b, c]])``; for a 2x2 grid the first reading
            wins), or one constant 2x2 ``H``. ``False``: call ``f(i, j)`` with
            Python ints at every pixel (slow: about a microsecond per pixel
            plus the cost of ``f``). ``None`` (default): try the vectorised
            call and fall back to the per-pixel loop if it raises or returns
            an unusable shape.

        Returns
        -------
        Metric

        Examples
        --------
        Directions turning with the column index, as ``(θ, λ1, λ2)``:

        >>> import numpy as np
        >>> from anigeo import Metric
        >>> H = Metric.from_function(lambda i, j: (np.pi * j / 40, 4.0, 1.0), (30, 40))
        >>> round(float(H.orientation()[0, 10]), 6), round(float(H.determinant()[0, 10]), 6)
        (0.785398, 4.0)
        """
        shp = _as_grid_shape(shape)
        if not callable(f):
            raise TypeError(f"f must be callable, got {type(f).__name__}")
        if vectorized is None or vectorized:
            ii, jj = np.indices(shp, dtype=np.float64)
            try:
                r = f(ii, jj)
            except Exception as exc:  # noqa: BLE001 - any failure means "not vectorisable"
                if vectorized:
                    raise ValueError(f"f(i, j) on index grids failed: {exc}") from exc
                r = None
            # A result of the right shape is final: its errors (not SPD...) are the user's.
            out = None if r is None else cls._from_output(r, shp)
            if out is not None:
                return out
            if vectorized:
                raise ValueError(
                    "f(i, j) on index grids must return (theta, lam1, lam2) or H of shape "
                    f"{shp + (2, 2)} or {(2, 2) + shp}"
                )
        h = np.empty(shp + (2, 2))
        for i in range(shp[0]):
            for j in range(shp[1]):
                r = f(i, j)
                if isinstance(r, tuple) and len(r) == 3:
                    th, l1, l2 = (float(v) for v in r)
                    c, s = np.cos(th), np.sin(th)
                    h[i, j] = [[l1 * c * c + l2 * s * s, (l1 - l2) * c * s],
                               [(l1 - l2) * c * s, l1 * s * s + l2 * c * c]]  # fmt: skip
                else:
                    a = np.asarray(r, dtype=np.float64)
                    if a.shape != (2, 2):
                        raise ValueError(
                            f"f({i}, {j}) must return a 2x2 matrix or (theta, lam1, lam2), "
                            f"got shape {a.shape}"
                        )
                    h[i, j] = a
        return cls(h)

    @classmethod
    def _from_output(cls, r, shp) -> Metric | None:
        """Interpret a vectorised ``f(i, j)`` result; None if its shape does not fit."""
        if isinstance(r, tuple) and len(r) == 3:
            return cls.from_eigen(*r, shape=shp)
        a = np.asarray(r, dtype=np.float64)
        if a.shape == shp + (2, 2):
            return cls(a)
        if a.shape == (2, 2) + shp:
            return cls(np.moveaxis(a, (0, 1), (2, 3)))
        if a.shape == (2, 2):
            return cls.constant(a, shp)
        return None

    # ------------------------------------------------------------ transforms
    def inverse(self) -> Metric:
        """The field of inverse tensors ``H⁻¹`` (the dual metric ``D`` of eq. 4).

        Examples
        --------
        >>> from anigeo import Metric
        >>> D = Metric.constant([[4.0, 0.0], [0.0, 2.0]], (30, 30)).inverse()
        >>> float(D.h00[0, 0]), float(D.h11[0, 0])
        (0.25, 0.5)
        """
        det = self.h00 * self.h11 - self.h01 * self.h01
        return Metric._from_components(self.h11 / det, -self.h01 / det, self.h00 / det, "metric")

    def determinant(self) -> np.ndarray:
        """``det H`` per pixel, shape (n0, n1).

        Examples
        --------
        >>> from anigeo import Metric
        >>> float(Metric.constant([[4.0, 1.0], [1.0, 2.0]], (30, 30)).determinant()[0, 0])
        7.0
        """
        return self.h00 * self.h11 - self.h01 * self.h01

    def with_anisotropy(self, alpha) -> Metric:
        """Same eigenvectors and determinant, anisotropy (eq. 2) set to ``alpha``.

        Parameters
        ----------
        alpha : float or array_like, shape (n0, n1)
            Target anisotropy in ``[0, 1)``; 0 gives the isotropic metric
            ``sqrt(det H) Id``.

        Examples
        --------
        >>> from anigeo import Metric
        >>> H = Metric.from_eigen(0.4, 9.0, 1.0, shape=(30, 30))
        >>> iso = H.with_anisotropy(0.0)
        >>> round(float(iso.h00[0, 0]), 6), round(abs(float(iso.h01[0, 0])), 6)
        (3.0, 0.0)
        >>> round(float(H.with_anisotropy(0.5).anisotropy()[0, 0]), 6)
        0.5
        """
        a = np.asarray(alpha, dtype=np.float64)
        if not np.isfinite(a).all() or (a < 0).any() or (a >= 1).any():
            raise ValueError("alpha must lie in [0, 1)")
        a = np.broadcast_to(a, self.shape)
        _, _, e1 = self.eigen()
        ratio = (1.0 + a) / (1.0 - a)
        lam2 = np.sqrt(self.determinant() / ratio)
        lam1 = ratio * lam2
        return Metric.from_eigen(np.arctan2(e1[..., 1], e1[..., 0]), lam1, lam2)

    def at(self, point) -> np.ndarray:
        """The 2x2 tensor at the pixel nearest to ``point = (i, j)``.

        Examples
        --------
        >>> import numpy as np
        >>> from anigeo import Metric
        >>> W = np.arange(1.0, 31.0)[:, None] * np.ones((30, 40))
        >>> Metric.isotropic(W).at((2.4, 7.6)).tolist()  # pixel (2, 8), W = 3
        [[9.0, 0.0], [0.0, 9.0]]
        """
        i, j = (int(np.clip(np.rint(v), 0, n - 1)) for v, n in zip(point, self.shape, strict=True))
        return np.array([[self.h00[i, j], self.h01[i, j]], [self.h01[i, j], self.h11[i, j]]])


def pixel_steps(metric: Metric, mask: np.ndarray, size: float, spacing: float):
    """How a one-pixel step in the strongest direction compares with ``size``, over ``mask``.

    Parameters
    ----------
    metric : Metric
        Tensor field of shape ``(n0, n1)``.
    mask : ndarray of bool, shape (n0, n1)
        Pixels to count.
    size : float
        A metric length (an edge the mesher is asked for).
    spacing : float
        Pixel size ``h``, physical units.

    Returns
    -------
    inside, short : int
        Pixels of ``mask``, and those where ``size < h sqrt(λmax)``.
    lo, hi : float
        Least and greatest ``h sqrt(λmax)`` on ``mask`` (metric units; ``inf``
        and ``-inf`` on an empty mask).
    """
    mask = np.ascontiguousarray(mask, dtype=bool)
    if mask.shape != metric.shape:
        raise ValueError(f"mask has shape {mask.shape}, the metric {metric.shape}")
    inside, short, lo, hi = pixel_step_lengths(
        metric.h00, metric.h01, metric.h11, mask, float(size), float(spacing)
    )
    return int(inside), int(short), float(lo), float(hi)
