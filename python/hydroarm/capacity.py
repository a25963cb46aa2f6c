"""Lift capacity and digging forces: the native module's packed results as named arrays.

:func:`capacity_dict` and :func:`digging_dict` name the entries of the
packed rows that :meth:`hydroarm.Arm.lift_capacity`,
:meth:`hydroarm.Arm.capacity_at_pose` and :meth:`hydroarm.Arm.digging_force`
return (docs/model.md §11); every number comes from the core.
"""

from __future__ import annotations

from typing import Any, Dict, Sequence, Tuple

import numpy as np

__all__ = ["DIG_LIMITS", "RATED_BY", "capacity_dict", "digging_dict"]

#: Values of ``"rated_by"``, by the native code.
RATED_BY: "tuple[str, str]" = ("hydraulic", "tipping")
#: Values of ``"chamber"`` (the chamber whose relief binds), by the native code.
_CHAMBERS: "tuple[str, str]" = ("a", "b")
#: Kinds of a digging force's limit, by the native code; ``holding`` and
#: ``tipping`` are followed by ``:`` and the cylinder's or line's name.
DIG_LIMITS: "tuple[str, str, str, str]" = ("hydraulic", "holding", "tipping", "slipping")


def _names(codes: np.ndarray, names: Sequence[str], prefix: Sequence[str] = ()) -> np.ndarray:
    """Codes (float, -1 or NaN for none) as names, ``""`` for none."""
    table = np.asarray(list(names) + [""], dtype=object)
    idx = np.where(np.isnan(codes) | (codes < 0), len(names), np.nan_to_num(codes, nan=-1)).astype(np.int64)
    return np.asarray(table[idx], dtype=object).astype(str)


def _scalar(x: np.ndarray) -> Any:
    return x.item() if x.ndim == 0 else x


def capacity_dict(packed: np.ndarray, shape: Tuple[int, ...], n: int, cylinders: Sequence[str], lines: Sequence[str]) -> Dict[str, Any]:
    """The packed capacities ``(N, 11 + n)`` as the dict of
    :meth:`hydroarm.Arm.lift_capacity`, each entry of shape ``shape`` (plus
    ``(3,)`` for ``tool``, ``(n,)`` for ``q``); for ``shape == ()`` the
    numbers are Python floats and the names Python strings."""
    p = packed.reshape(shape + (11 + n,))
    cyl = p[..., 4]
    # Unlimited (∞) comes packed as −1: every packed number is finite.
    unlimited = lambda x: np.where(x < 0, np.inf, x)  # noqa: E731
    out: Dict[str, Any] = {
        "capacity": unlimited(p[..., 0]),
        "hydraulic": unlimited(p[..., 1]),
        "tipping": unlimited(p[..., 2]),
        "rated_by": _names(p[..., 3], RATED_BY),
        "cylinder": np.where(np.isnan(cyl), -1, cyl).astype(np.int64),
        "cylinder_name": _names(cyl, cylinders),
        "chamber": _names(p[..., 5], _CHAMBERS),
        "line": _names(p[..., 6], lines),
        "pitch": p[..., 7],
        "tool": p[..., 8:11],
        "q": p[..., 11:],
    }
    return {k: (_scalar(v) if k not in ("tool", "q") else v) for k, v in out.items()}


def digging_dict(packed: np.ndarray, shape: Tuple[int, ...], cylinders: Sequence[str], lines: Sequence[str]) -> Dict[str, Any]:
    """The packed digging forces ``(N, 10)`` as the dict of
    :meth:`hydroarm.Arm.digging_force`, each entry of shape ``shape`` (plus
    ``(3,)`` for ``direction`` and ``tool``)."""
    p = packed.reshape(shape + (10,))
    kind, index = p[..., 2], p[..., 3]
    base = _names(kind, DIG_LIMITS)
    who = np.where(kind == 1, _names(index, cylinders), np.where(kind == 2, _names(index, lines), ""))
    limit = np.char.add(base.astype(str), np.where(who != "", np.char.add(":", who.astype(str)), ""))
    out: Dict[str, Any] = {
        "hydraulic": p[..., 0],
        "force": p[..., 1],
        "limit": np.asarray(limit, dtype=str),
        "direction": p[..., 4:7],
        "tool": p[..., 7:10],
    }
    return {k: (_scalar(v) if k not in ("direction", "tool") else v) for k, v in out.items()}
