"""CSV column names of an arm's coordinates, rates and forces, with their units.

For any arm: ``"rad"`` for the slew, ``"m"`` per stroke; the paper's arm
keeps the paper's names of its forces (``tau1_Nm, F4_N, F7_N``).
"""

from __future__ import annotations

from typing import Any, List

from . import paper as _paper

__all__ = ["coordinate_units", "coordinate_columns", "rate_columns", "force_columns"]


def coordinate_units(arm: Any) -> List[str]:
    """The unit of each coordinate of q: ``"rad"`` for the slew, ``"m"`` per stroke."""
    return ["rad" if (arm.slews and i == 0) else "m" for i in range(arm.n)]


def coordinate_columns(arm: Any) -> List[str]:
    """CSV column names of q, e.g. ``theta1_rad, d4_m, d7_m`` or ``slew_rad, boom_cylinder_m, …``."""
    return [f"{name}_{unit}" for name, unit in zip(arm.coordinate_names, coordinate_units(arm))]


def rate_columns(arm: Any, order: int) -> List[str]:
    """CSV column names of q̇ (``order`` 1) or q̈ (2): ``theta1dot_rad_per_s``,
    ``d4ddot_m_per_s2`` (a name that ends in a digit takes ``dot`` directly, as
    the paper's), ``boom_cylinder_dot_m_per_s``."""
    word, tail = ("dot", "_per_s") if order == 1 else ("ddot", "_per_s2")
    return [
        f"{name}{'' if name[-1:].isdigit() else '_'}{word}_{unit}{tail}"
        for name, unit in zip(arm.coordinate_names, coordinate_units(arm))
    ]



def force_columns(arm: Any) -> List[str]:
    """CSV column names of τq: the paper's ``tau1_Nm, F4_N, F7_N`` for its arm;
    else ``{slew}_torque_Nm`` and ``{cylinder coordinate}_force_N``."""
    if _paper.has_paper_coordinates(arm):
        return ["tau1_Nm", "F4_N", "F7_N"]
    return [
        f"{name}_torque_Nm" if unit == "rad" else f"{name}_force_N"
        for name, unit in zip(arm.coordinate_names, coordinate_units(arm))
    ]
