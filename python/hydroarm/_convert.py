"""Input conversion shared by the public API (private module)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._native import InputError

# Kinds of numpy dtype accepted as real numbers: signed, unsigned, float.
_REAL_KINDS = "iuf"


def as_real_array(x: Any, name: str) -> np.ndarray:
    """`x` as a C-contiguous float64 array, or a TypeError/InputError naming `name`.

    Integers and floats of any width are accepted; strings, booleans, complex
    numbers and objects are a TypeError; a ragged nested list is an InputError.
    """
    if isinstance(x, np.ndarray):
        a = x
    else:
        try:
            a = np.asarray(x)
        except (ValueError, TypeError) as e:
            raise InputError(f"{name} is not a rectangular array of numbers: {e}") from None
    if a.dtype.kind not in _REAL_KINDS:
        raise TypeError(f"{name} must hold real numbers (int or float), got dtype {a.dtype}")
    return np.asarray(a, dtype=np.float64, order="C")


def as_states(x: Any, name: str, width: int = 3) -> np.ndarray:
    """One state `(width,)` or a batch `(N, width)` as float64, shape checked."""
    a = as_real_array(x, name)
    if a.ndim not in (1, 2) or a.shape[-1] != width:
        raise InputError(f"{name} must have shape ({width},) or (N, {width}), got {a.shape}")
    return a


def as_times(t: Any) -> np.ndarray:
    """A time `t` (scalar) as shape (1,), an array of times (N,) as (N, 1)."""
    a = as_real_array(t, "t")
    if a.ndim == 0:
        return a.reshape(1)
    if a.ndim == 1:
        return a.reshape(-1, 1)
    raise InputError(f"t must be a number or a 1-D array of times, got shape {a.shape}")
