"""Input checks shared by every package: masks, numbers, points, images, spacing.

A base module: it imports nothing from anigeo, so every package may use it.
Each check returns the normalised value and raises a TypeError or ValueError
whose message names the argument (docs/design.md, "Conventions").
"""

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


#: Smallest grid side, in pixels, of an image or a mask: a 2x2 grid
#: is the smallest with a finite difference along both axes and one 2x2 block
#: (the Voronoi vertex candidate), so every stage has something to work on.
MIN_GRID_SIDE = 2


def grid_size(shape, name: str) -> None:
    """Raise unless the grid ``shape`` is at least :data:`MIN_GRID_SIDE` pixels each way.

    The one size rule for images and masks: 2x2 pixels or more.

    Raises
    ------
    ValueError
        Naming ``name`` and its shape.
    """
    if shape[0] < MIN_GRID_SIDE or shape[1] < MIN_GRID_SIDE:
        side = MIN_GRID_SIDE
        raise ValueError(f"{name} must be at least {side}x{side} pixels, got shape {tuple(shape)}")


def first_index(bad: np.ndarray) -> tuple[int, ...]:
    """Index (as a tuple of ints) of the first True entry of ``bad``, for messages."""
    return tuple(int(v) for v in np.unravel_index(int(np.flatnonzero(bad)[0]), bad.shape))


def image_array(image, name: str = "image", *, channels: bool = True) -> np.ndarray:
    """A float64 array ``(n0, n1)`` or ``(n0, n1, c)``, finite, at least 2x2 pixels.

    Booleans become 0/1; ``channels=False`` accepts 2-D arrays only. The size
    rule is :func:`grid_size`'s.

    Raises
    ------
    TypeError
        Non-numeric or complex data.
    ValueError
        Another number of dimensions, fewer than 2x2 pixels, or a NaN / inf
        (the message gives the first such pixel). All messages name ``name``.
    """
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
    if channels and arr.ndim not in (2, 3):
        raise ValueError(f"{name} must have shape (n0, n1) or (n0, n1, channels), got {arr.shape}")
    if not channels and arr.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array (n0, n1), got shape {arr.shape}")
    if arr.ndim == 3 and arr.shape[2] < 1:
        raise ValueError(f"{name} must have at least one channel, got shape {arr.shape}")
    grid_size(arr.shape, name)
    fin = np.isfinite(arr) if arr.ndim == 2 else np.isfinite(arr).all(axis=2)
    if not fin.all():
        raise ValueError(f"{name} has a non-finite value (NaN or inf) at pixel {first_index(~fin)}")
    return arr


def grid_mask(mask, name: str = "mask") -> np.ndarray:
    """:func:`as_bool_mask` of at least 2x2 pixels (the :func:`grid_size` rule)."""
    m = as_bool_mask(mask, name)
    grid_size(m.shape, name)
    return m


def domain_mask(domain, shape, name: str = "domain") -> np.ndarray | None:
    """A non-empty boolean mask of the grid ``shape``, or None (the whole grid) for None.

    ``domain`` is a mask or an ``anigeo.Domain`` (its mask, :func:`region_mask`).

    Raises
    ------
    TypeError, ValueError
        Another shape or dtype, or no True pixel; the message names ``name``.
    """
    domain = region_mask(domain)
    if domain is None:
        return None
    d = np.asarray(domain)
    if d.shape != tuple(shape):
        raise ValueError(f"{name} has shape {d.shape}, expected the grid shape {tuple(shape)}")
    d = as_bool_mask(d, name)
    if not d.any():
        raise ValueError(f"{name} is empty (no True pixel)")
    return d


_COUNT_WORDS = {1: "one", 2: "two", 3: "three"}


def grid_points(
    points,
    shape,
    *,
    name: str = "seeds",
    domain: np.ndarray | None = None,
    min_count: int = 1,
    min_gap: float = 0.0,
    region: str = "grid",
    single: bool = True,
) -> np.ndarray:
    """Points ``(k, 2)`` (or one ``(2,)``) as float64, in pixel units, inside the grid.

    Parameters
    ----------
    points : array_like
        ``(i, j)`` pairs; a single pair ``(2,)`` becomes ``(1, 2)`` when
        ``single``.
    shape : (n0, n1)
        The grid: every point lies in ``[0, n0 - 1] x [0, n1 - 1]``.
    name : str
        Argument name used in the messages.
    domain : bool ndarray, optional
        When given, each point's nearest pixel must be in it.
    min_count : int
        Fewest points accepted (0: an empty ``(0, 2)`` array is accepted).
    min_gap : float
        When > 0, two points closer than this (pixels) are an error: the
        grid cannot tell them apart.
    region : str
        What the grid is called in the messages ("grid", "image").
    single : bool
        Whether one pair ``(2,)`` stands for ``(1, 2)``; a polyline wants
        ``(L, 2)`` itself.

    Raises
    ------
    TypeError, ValueError
        Naming ``name`` and the first offending index (or pair of indices).
    """
    try:
        pts = np.array(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of (i, j) pairs, got {points!r}") from None
    if single and pts.ndim == 1 and pts.shape[0] == 2:
        pts = pts[None, :]
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"{name} must have shape (k, 2), got {pts.shape}")
    if pts.shape[0] < min_count:
        if min_count == 1:
            raise ValueError(f"{name} is empty: give at least one (i, j) point")
        word = _COUNT_WORDS.get(min_count, str(min_count))
        raise ValueError(f"{name}: give at least {word} points, got {pts.shape[0]}")
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}[{k}] = ({pts[k, 0]:g}, {pts[k, 1]:g}) is not finite")
    n0, n1 = shape
    out = (pts[:, 0] < 0) | (pts[:, 0] > n0 - 1) | (pts[:, 1] < 0) | (pts[:, 1] > n1 - 1)
    if out.any():
        k = int(np.flatnonzero(out)[0])
        raise ValueError(
            f"{name}[{k}] = ({pts[k, 0]:g}, {pts[k, 1]:g}) lies outside the {region} "
            f"[0, {n0 - 1}] x [0, {n1 - 1}]"
        )
    if domain is not None:
        near = np.rint(pts).astype(np.int64)
        off = ~domain[near[:, 0], near[:, 1]]
        if off.any():
            k = int(np.flatnonzero(off)[0])
            raise ValueError(
                f"{name}[{k}] = ({pts[k, 0]:g}, {pts[k, 1]:g}) lies outside the domain"
            )
    if min_gap > 0 and pts.shape[0] > 1:
        _check_gap(pts, min_gap, name)
    return pts


def _check_gap(pts: np.ndarray, min_gap: float, name: str) -> None:
    from scipy.spatial import cKDTree

    pairs = cKDTree(pts).query_pairs(min_gap, output_type="ndarray")
    if not pairs.size:
        return
    # The first pair in index order, whatever order the tree found them in.
    pairs = np.sort(pairs, axis=1)
    a, b = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))][0]
    gap = float(np.linalg.norm(pts[a] - pts[b]))
    what = "are duplicates" if gap == 0 else f"are only {gap:.3g} px apart"
    raise ValueError(
        f"{name}[{a}] and {name}[{b}] {what}: give distinct points at least {min_gap} px apart"
    )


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


def region_mask(domain):
    """The boolean mask of a ``domain`` argument: an ``anigeo.Domain`` or a mask.

    Every function taking a ``domain`` accepts both (docs/design.md,
    "Conventions"); a Domain is recognised by its ``mask`` attribute, since
    the meshing package that defines it comes after the callers.
    """
    if domain is not None and not isinstance(domain, np.ndarray) and hasattr(domain, "mask"):
        return domain.mask
    return domain
