"""Input checks shared by the modules (masks), so each error reads the same."""

from __future__ import annotations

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
