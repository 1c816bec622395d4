"""Input checks shared by the modules (masks, numbers, spacing), so each error reads the same."""

from __future__ import annotations

import functools
import warnings

import numpy as np


def as_bool_mask(mask, name: str) -> np.ndarray:
    """``mask`` as a C-contiguous 2-D boolean array; 0/1 integer arrays are accepted.

    Raises
    ------
    TypeError
        For any other dtype (the message names ``name``).
    ValueError
        If the array is not 2-D.
    """
    m = np.asarray(mask)
    if m.dtype != bool:
        if np.issubdtype(m.dtype, np.integer) and m.size and np.isin(m, (0, 1)).all():
            m = m.astype(bool)
        else:
            raise TypeError(f"{name} must be a boolean mask (or 0/1 integers), got dtype {m.dtype}")
    if m.ndim != 2:
        raise ValueError(f"{name} must be 2-D, got shape {m.shape}")
    return np.ascontiguousarray(m)


#: Accepted physical grid steps. The stencil weights ``ρ/h²`` are float32 and
#: the distances scale with ``h``: within this range ``h²``, ``1/h²`` and the
#: weights keep about 14 orders of magnitude of headroom for the metric's own
#: eigenvalues, where ``spacing=1e-200`` used to make ``1/h²`` divide by zero.
SPACING_RANGE = (1e-12, 1e12)


def positive_number(
    value, name: str, *, allow_zero: bool = False, allow_inf: bool = False
) -> float:
    """``value`` as a float that is > 0 (or >= 0), finite unless ``allow_inf``.

    Raises
    ------
    TypeError
        If ``value`` is not a real number (booleans and strings included).
    ValueError
        If it is NaN, negative, zero (unless ``allow_zero``) or infinite
        (unless ``allow_inf``); the message names ``name``.
    """
    if isinstance(value, (bool, np.bool_, str, bytes)):
        # float() would take "1" and True: both are almost always a misplaced argument.
        raise TypeError(f"{name} must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {value!r}") from None
    rel = ">= 0" if allow_zero else "> 0"
    if np.isnan(v) or v < 0 or (v == 0 and not allow_zero) or (np.isinf(v) and not allow_inf):
        finite = "" if allow_inf else "finite and "
        raise ValueError(f"{name} must be {finite}{rel}, got {value!r}")
    return v


def grid_spacing(value, name: str = "spacing") -> float:
    """A physical pixel size: a positive finite number within :data:`SPACING_RANGE`.

    Raises
    ------
    TypeError, ValueError
        The message names ``name`` and, for a value out of range, the range.
    """
    h = positive_number(value, name)
    lo, hi = SPACING_RANGE
    if not lo <= h <= hi:
        raise ValueError(
            f"{name} = {h:g} is outside [{lo:g}, {hi:g}]: rescale the physical unit "
            "(h², 1/h² and the float32 stencil weights must stay finite)"
        )
    return h


def triangle_arrays(points, triangles) -> tuple[np.ndarray, np.ndarray]:
    """``points (N, 2)`` float64, finite, and ``triangles (M, 3)`` int64 indexing them, M >= 1.

    Raises
    ------
    TypeError, ValueError
        Naming ``points`` or ``triangles``.
    """
    try:
        P = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"points must be an (N, 2) array of numbers, got {points!r}") from None
    if P.ndim != 2 or P.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {P.shape}")
    if not np.isfinite(P).all():
        k = int(np.flatnonzero(~np.isfinite(P).all(axis=1))[0])
        raise ValueError(f"points[{k}] is not finite")
    T = np.asarray(triangles)
    if T.dtype == object or not (T.size == 0 or np.issubdtype(T.dtype, np.integer)):
        raise TypeError(f"triangles must be an (M, 3) array of integers, got dtype {T.dtype}")
    if T.ndim != 2 or T.shape[1] != 3 or T.shape[0] == 0:
        raise ValueError(f"triangles must have shape (M, 3) with M >= 1, got {T.shape}")
    if T.min() < 0 or T.max() >= len(P):
        raise ValueError(f"triangles must index points in [0, {len(P) - 1}]")
    return P, T.astype(np.int64)


def check_mesh_size(size: float, metric, mask: np.ndarray, spacing: float) -> float:
    """Share of ``mask`` where a metric edge of length ``size`` is shorter than a pixel.

    An edge of metric length ``S`` is ``S / (h sqrt(λmax))`` pixels long in
    the metric's strongest direction. Below one pixel the grid Voronoi cannot
    separate its end points, and the mesher's edges stop at about a pixel
    whatever ``S`` asks (the issue 10 repro), so a target that no pixel of the
    domain resolves is an error; the share where it is not resolved is
    returned for the caller to report.

    Raises
    ------
    ValueError
        If ``size`` is below a pixel at every pixel of ``mask``; the message
        gives the smallest size the grid resolves somewhere and everywhere.
    """
    a, b, c = metric.h00[mask], metric.h01[mask], metric.h11[mask]
    lam = 0.5 * (a + c) + np.sqrt(0.25 * (a - c) ** 2 + b * b)
    one_px = spacing * np.sqrt(lam)  # metric length of a one-pixel step, strongest direction
    short = size < one_px
    if short.all():
        lo, hi = f"{one_px.min():.3g}", f"{one_px.max():.3g}"
        more = "" if lo == hi else f" (>= {hi} to resolve it everywhere)"
        raise ValueError(
            f"size={size:g} is below what the grid resolves: an edge of that metric length "
            f"is shorter than a pixel everywhere in the domain; give size >= {lo}{more} "
            "or a finer grid"
        )
    return float(short.mean())


def instance(value, cls, name: str):
    """``value`` itself if it is an instance of ``cls``; TypeError naming ``name`` otherwise."""
    if not isinstance(value, cls):
        raise TypeError(f"{name} must be an anigeo.{cls.__name__}, got {type(value).__name__}")
    return value


def image_like(value, shape, name: str) -> np.ndarray:
    """A 2-D (or RGB ``(n0, n1, 3|4)``) picture of the grid ``shape``, for backgrounds.

    Raises
    ------
    TypeError, ValueError
        Non-numeric data or another shape; the message names ``name``.
    """
    a = np.asarray(value)
    if a.dtype == object or not (a.dtype == bool or np.issubdtype(a.dtype, np.number)):
        raise TypeError(f"{name} must be a numeric image, got dtype {a.dtype}")
    ok = a.shape[:2] == tuple(shape) and (a.ndim == 2 or (a.ndim == 3 and a.shape[2] in (3, 4)))
    if not ok:
        raise ValueError(f"{name} has shape {a.shape}, expected the grid shape {tuple(shape)}")
    return a


def label_map(value, name: str = "labels", shape=None) -> np.ndarray:
    """A 2-D integer label map (of the grid ``shape`` when given)."""
    a = np.asarray(value)
    if not np.issubdtype(a.dtype, np.integer):
        raise TypeError(f"{name} must be an integer label map, got dtype {a.dtype}")
    if a.ndim != 2 or (shape is not None and a.shape != tuple(shape)):
        want = "2-D" if shape is None else f"of shape {tuple(shape)}"
        raise ValueError(f"{name} must be {want}, got shape {a.shape}")
    return a


# --------------------------------------------------------------------------- deprecations
def renamed_arguments(**renames: str):
    """Decorator: keyword arguments renamed in this release still work, with a warning.

    ``@renamed_arguments(max_radius="max_distance")`` lets a caller pass the
    old name ``max_radius``; a :class:`DeprecationWarning` names the new one.
    Passing both is a TypeError. The aliases go in the next release
    (docs/design.md, "Deprecation policy").
    """

    def wrap(func):
        @functools.wraps(func)
        def inner(*args, **kwargs):
            for old, new in renames.items():
                if old in kwargs:
                    if new in kwargs:
                        raise TypeError(
                            f"{func.__name__}() got both {old!r} and its new name {new!r}"
                        )
                    warnings.warn(
                        f"{func.__name__}({old}=...) is deprecated: use {new}=...",
                        DeprecationWarning,
                        stacklevel=2,
                    )
                    kwargs[new] = kwargs.pop(old)
            return func(*args, **kwargs)

        return inner

    return wrap


def keyword_only(*names: str, after: int):
    """Decorator: ``names``, once positional after the first ``after`` arguments, now keywords.

    A call that still passes them positionally works, with a
    :class:`DeprecationWarning`; the positional form goes in the next release.
    """

    def wrap(func):
        @functools.wraps(func)
        def inner(*args, **kwargs):
            if len(args) > after:
                extra = args[after:]
                if len(extra) > len(names):
                    raise TypeError(
                        f"{func.__name__}() takes {after} positional arguments "
                        f"but {len(args)} were given"
                    )
                for name, value in zip(names, extra, strict=False):
                    if name in kwargs:
                        raise TypeError(f"{func.__name__}() got multiple values for {name!r}")
                    kwargs[name] = value
                warnings.warn(
                    f"{func.__name__}(): pass {', '.join(names[: len(extra)])} by keyword "
                    "(positional use is deprecated)",
                    DeprecationWarning,
                    stacklevel=2,
                )
                args = args[:after]
            return func(*args, **kwargs)

        return inner

    return wrap
