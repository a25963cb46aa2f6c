"""The paper's arm (My & Hoan, 2019) as an adapter on the general API: its flat parameters, their names and limits, its inputs and its force law.

The general API describes any arm (:class:`hydroarm.Arm`, its presets and
descriptions). The paper states its arm by flat parameters (lengths
``l1 … l7``, masses ``m1 … m7``, ``g``, limits, assembly modes): this module
builds an arm from them (:func:`arm`), reads them back (:func:`params`),
changes some (:func:`replace`) and saves them (:func:`to_file`). It also
holds the paper's inputs as functions of time (docs/model.md §6.2, §9),
vectorised over ``t``: every such function takes a time ``t`` in s, a
number or a 1-D array of ``N`` times; with an array each result gets a
leading ``N`` axis. A NaN or infinite time is an :class:`hydroarm.InputError`.
The paper's cases themselves are :mod:`hydroarm.paper_cases`.
"""

from __future__ import annotations

import difflib
import os
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from . import _native
from ._convert import as_times
from ._native import ParameterError
from .arm import Arm

__all__ = [
    "PARAMETER_NAMES",
    "POINT_NAMES",
    "LIMIT_NAMES",
    "STROKE_LIMITS",
    "COORDINATES",
    "DEFAULTS",
    "FORCE_PROFILE",
    "T_END",
    "arm",
    "params",
    "replace",
    "to_file",
    "to_toml",
    "to_json",
    "is_paper_arm",
    "has_paper_coordinates",
    "fk_inputs",
    "ik_path",
    "forces",
    "fd_initial_state",
]

#: Every flat parameter name of the paper's arm, in the model's order —
#: lengths ``l1 … l7`` (m), masses ``m1 … m7`` (kg), ``g`` (m/s²), the slew
#: and stroke limits ``theta1_min``, ``theta1_max`` (rad), ``d4_min``,
#: ``d4_max``, ``d7_min``, ``d7_max`` (m), ``dead_point_margin`` (a bound on
#: ``|sin μ|``), and ``loop1_mode``, ``loop2_mode`` (``"reference"`` or
#: ``"flipped"``).
PARAMETER_NAMES: "tuple[str, ...]" = tuple(_native.paper_param_names())

#: The paper's coordinates q, the ones its force law and inputs are stated in.
COORDINATES: "tuple[str, ...]" = ("theta1", "d4", "d7")

#: The name of the built-in force profile of :meth:`hydroarm.Arm.simulate`
#: that is the paper's forces (:func:`forces`), for an arm with the paper's
#: coordinates only.
FORCE_PROFILE = "paper"

#: End time of the paper's kinematic and inverse-dynamic cases, s.
T_END: float = _native.PAPER_T_END


def _check_names(names: "list[str]") -> None:
    for name in names:
        if name not in PARAMETER_NAMES:
            close = difflib.get_close_matches(name, PARAMETER_NAMES, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ParameterError(
                f"unknown parameter {name!r}{hint} The parameters are: {', '.join(PARAMETER_NAMES)}"
            )


def arm(**flat: Any) -> Arm:
    """The paper's arm, with flat parameters overridden by name (:data:`PARAMETER_NAMES`).

    ``arm() == hydroarm.Arm.preset("my-hoan-2019")``; e.g. ``arm(l11=0.32,
    l10=0.38, m3=0.0, g=9.80665)``. Lengths in m, masses in kg, g in m/s²,
    angles in rad.

    Raises:
        ParameterError: an unknown name (the message names it and suggests
            the closest known one), or a value that breaks a rule of the
            model (e.g. a length ≤ 0, or ``l10 + l11 != l1``).
        TypeError: a value that is not a real number (or, for the modes, not
            a string).
    """
    _check_names(list(flat))
    return Arm._wrap(_native.paper_arm(**flat))


def params(a: Arm) -> Optional[Dict[str, Union[float, str]]]:
    """The paper's flat parameters of ``a`` by name (a new dict), for an arm built
    from them (:func:`arm`, the ``"my-hoan-2019"`` preset, a flat parameter
    file); ``None`` for any other arm. ``arm(**params(a)) == a`` where it is
    not ``None``."""
    return _native.paper_params(a._native)


def replace(a: Arm, **flat: Any) -> Arm:
    """A new arm with ``a``'s flat parameters, some overridden by name.

    Raises:
        ParameterError: an unknown name, a bad value, or an arm not built
            from flat parameters (edit its description and use
            :meth:`hydroarm.Arm.from_dict` instead).
    """
    _check_names(list(flat))
    merged = params(a)
    if merged is None:
        raise ParameterError(
            f"replace() needs an arm built from the paper's flat parameters; {a.name!r} is a "
            "description: change arm.description and use Arm.from_dict"
        )
    merged.update(flat)
    return arm(**merged)


def to_file(a: Arm, path: "Union[str, os.PathLike[str]]") -> None:
    """Saves ``a``'s flat parameters to ``path``, TOML or JSON by its extension.

    Raises:
        ParameterError: an arm not built from flat parameters.
        ParameterFileError: unknown extension or the file cannot be written.
    """
    _native.paper_save_params(a._native, os.fspath(path))


def to_toml(a: Arm) -> str:
    """``a``'s flat parameters as TOML text (a ParameterError for an arm of a description)."""
    return _native.paper_params_toml(a._native)


def to_json(a: Arm) -> str:
    """``a``'s flat parameters as JSON text (a ParameterError for an arm of a description)."""
    return _native.paper_params_json(a._native)


def is_paper_arm(a: Any) -> bool:
    """Whether ``a`` is built from the paper's flat parameters: the arm that
    the paper's cases (:mod:`hydroarm.paper_cases`, its path and forces) are
    defined for."""
    return params(a) is not None


def has_paper_coordinates(a: Any) -> bool:
    """Whether ``a``'s q is the paper's :data:`COORDINATES`, which its force law is stated in."""
    return tuple(a.coordinate_names) == COORDINATES


_ARM = arm()

#: The paper's flat parameters by name, those of
#: :func:`arm` without overrides.
DEFAULTS: Dict[str, Union[float, str]] = params(_ARM) or {}

#: Names of the points of the paper's arm, in the order that
#: :meth:`hydroarm.Arm.points` returns them — A, B (the column's pins: cylinder 1's lower pivot,
#: the boom pivot), C, F, H (on the boom: cylinder 1's upper pivot, the arm
#: pivot, cylinder 2's lower pivot), E, G (on the arm: the end effector,
#: cylinder 2's upper pivot).
POINT_NAMES: "tuple[str, ...]" = _ARM.point_names

#: Names of every limit of the paper's arm, in event order — the six slew
#: and stroke limits, then the two dead points.
LIMIT_NAMES: "tuple[str, ...]" = _ARM.limit_names

#: The slew and stroke limits of the paper's arm, which
#: ``simulate(terminal=...)`` can make terminal.
STROKE_LIMITS: "tuple[str, ...]" = _ARM.stroke_limit_names


# ---- the paper's inputs ------------------------------------------------------


def fk_inputs(t: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The forward-kinematics (and inverse-dynamics) inputs of paper §2.2.

    theta1 = πt/18 rad, d4 = 0.1 + 0.005t m, d7 = 0.1 + 0.02t m.

    Args:
        t: time in s, a number or ``(N,)``.

    Returns:
        ``(q, qd, qdd)``, each ``(3,)`` or ``(N, 3)``, in (rad, m, m) and
        their first and second time derivatives.
    """
    out = _native.paper_fk_inputs(as_times(t))
    return out[..., 0:3], out[..., 3:6], out[..., 6:9]


def ik_path(t: Any) -> np.ndarray:
    """The closed-form end-effector path ``E(t)`` printed in paper §2.3, m.

    It is the forward-kinematics path of :func:`fk_inputs` for the paper's arm.

    Args:
        t: time in s, a number or ``(N,)``; the formula holds on [0, 10] s.

    Returns:
        ``(3,)`` or ``(N, 3)``.

    Raises:
        SolverError: a time at which the formula has no real value.
    """
    return _native.paper_ik_path(as_times(t))


def forces(t: Any) -> np.ndarray:
    """The applied forces of the paper's forward-dynamics case (§3.1): the
    force profile :data:`FORCE_PROFILE` of :meth:`hydroarm.Arm.simulate`.

    tau1 = 1.5 sin 2t N·m, F4 = 50(20 + t) N, F7 = 30(20 − t) N.

    Args:
        t: time in s, a number or ``(N,)``.

    Returns:
        ``(tau1, F4, F7)``: ``(3,)`` or ``(N, 3)``.
    """
    return _native.paper_forces(as_times(t))


def fd_initial_state() -> Tuple[np.ndarray, np.ndarray]:
    """Initial state of the paper's forward-dynamics case (docs/model.md §6.2, §9).

    The paper states none; ``q(0) = (0, 0.1, 0.1)``, ``qd(0) = 0``.

    Returns:
        ``(q0, qd0)``, each ``(3,)``.
    """
    q, qd = _native.paper_fd_initial_state()
    return np.array(q), np.array(qd)
