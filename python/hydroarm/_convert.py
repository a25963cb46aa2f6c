"""Input conversion shared by the public API (private module).

Shapes and dtypes only: every number is computed by the native core.
"""

from __future__ import annotations

import json
import math
from typing import Any, Callable, Optional

import numpy as np

from ._native import ERROR_CLASSES, InputError, ParameterError

# Kinds of numpy dtype accepted as real numbers: signed, unsigned, float.
_REAL_KINDS = "iuf"


def as_real_array(x: Any, name: str) -> np.ndarray:
    """`x` as a C-contiguous, aligned float64 array, or a TypeError/InputError naming `name`.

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
    a = np.asarray(a, dtype=np.float64, order="C")
    # A float64 array at an odd address (np.frombuffer with an offset) is
    # kept by asarray; the native module reads aligned memory only.
    return a if a.flags.aligned else a.copy()


def as_states(x: Any, name: str, width: int) -> np.ndarray:
    """One state `(width,)` or a batch `(N, width)` as float64, shape checked."""
    a = as_real_array(x, name)
    if a.ndim not in (1, 2) or a.shape[-1] != width:
        raise InputError(f"{name} must have shape ({width},) or (N, {width}), got {a.shape}")
    return a


def as_state(x: Any, name: str, width: int) -> np.ndarray:
    """Exactly one state `(width,)` as float64, shape checked."""
    a = as_real_array(x, name)
    if a.shape != (width,):
        raise InputError(f"{name} must have shape ({width},), got {a.shape}")
    return a


def as_times(t: Any) -> np.ndarray:
    """A time `t` (scalar) as shape (1,), an array of times (N,) as (N, 1)."""
    return as_scalars(t, "t")


def as_scalars(x: Any, name: str) -> np.ndarray:
    """A number as shape (1,), a 1-D array of N numbers as (N, 1): the
    native layer's one-wide states."""
    a = as_real_array(x, name)
    if a.ndim == 0:
        return a.reshape(1)
    if a.ndim == 1:
        return a.reshape(-1, 1)
    raise InputError(f"{name} must be a number or a 1-D array, got shape {a.shape}")


def _plain(x: Any) -> Any:
    """numpy scalars and arrays inside a description as plain Python values."""
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(f"a description holds numbers, strings, lists and dicts, got {type(x).__name__}")


def _first_non_finite(x: Any, path: str) -> Optional["tuple[str, float]"]:
    if isinstance(x, float) and not math.isfinite(x):
        return path, x
    if isinstance(x, dict):
        for k, v in x.items():
            found = _first_non_finite(v, f"{path}.{k}" if path else str(k))
            if found:
                return found
    if isinstance(x, (list, tuple)):
        for i, v in enumerate(x):
            found = _first_non_finite(v, f"{path}[{i}]")
            if found:
                return found
    return None


def description_json(d: Any) -> str:
    """A description dict as JSON text for the native parser.

    JSON has no NaN or infinity: such a value is a ParameterError naming its
    field (the core would otherwise only see a syntax error).
    """
    if not isinstance(d, dict):
        raise TypeError(f"an arm description must be a dict, got {type(d).__name__}")
    plain = json.loads(json.dumps(d, default=_plain))
    found = _first_non_finite(plain, "")
    if found:
        field, value = found
        err = ParameterError(f"{field} = {value} is invalid: must be finite")
        err.name, err.value = field, repr(value)
        raise err
    return json.dumps(plain, allow_nan=False)


#: Status names by the native module's codes: "" (no error), then the error classes.
_STATUS_NAMES = np.asarray(ERROR_CLASSES)


def batch_result(result: Any, errors: str, make: Optional[Callable[[Any], Any]] = None) -> Any:
    """A batch method's result from the native call's: ``make(values)`` (or
    the values), and with ``errors="nan"`` the tuple ``(that, status)``,
    ``status`` the class name of each state's error, ``""`` where it
    succeeded. (An unknown ``errors`` was refused by the native call.)"""
    if errors == "nan":
        values, codes = result
        return (values if make is None else make(values)), _STATUS_NAMES[codes]
    return result if make is None else make(result)
