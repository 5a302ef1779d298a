"""Input conversion shared by the API: arrays of float64 with the shape each field needs."""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np

from .errors import TaskError


def as_array(field: str, value: Any, ndim: int, shape: Optional[Tuple[Optional[int], ...]] = None) -> np.ndarray:
    """``value`` as a C-contiguous float64 array of ``ndim`` dimensions, or a TaskError naming ``field``."""
    try:
        arr = np.array(value, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise TaskError(f"{field}: must be numbers, got {value!r:.80} ({exc})", field=field) from None
    if arr.ndim != ndim:
        what = {0: "a number", 1: "a 1-D array (joints,)", 2: "a 2-D array"}[ndim]
        raise TaskError(f"{field}: must be {what}; got shape {arr.shape}", field=field)
    if shape is not None:
        for axis, (want, got) in enumerate(zip(shape, arr.shape)):
            if want is not None and want != got:
                raise TaskError(
                    f"{field}: expected shape {tuple('*' if s is None else s for s in shape)}, got {arr.shape}",
                    field=field,
                )
    return np.ascontiguousarray(arr)


def readonly(arr: np.ndarray) -> np.ndarray:
    arr.setflags(write=False)
    return arr
