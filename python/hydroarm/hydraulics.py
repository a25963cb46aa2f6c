"""Hydraulic results: the unpacked hydraulic inverse dynamics of a state or a batch, and their post-processing along a trajectory.

:func:`inverse_dynamics_dict` names the entries of the native module's
packed result (:meth:`hydroarm.Arm.hydraulic_inverse_dynamics` returns it);
:func:`hydraulics` takes a :class:`~hydroarm.trajectory.Trajectory` to the
peaks, relief flags and energies of the command line's ``hydraulics``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Tuple

import numpy as np

from .trajectory import Trajectory, trapezoid

__all__ = ["CHAMBERS", "HydraulicsRun", "hydraulics", "inverse_dynamics_dict"]

#: The names of a cylinder's chambers, the values of ``"loaded_chamber"``:
#: ``"a"`` the cap side, ``"b"`` the rod side.
CHAMBERS: "tuple[str, str]" = ("a", "b")

#: Per-cylinder entries of the packed result, in its order (each ``(K,)``).
_PER_CYLINDER = ("rigid", "friction", "force", "p_a", "p_b", "q_a", "q_b", "power", "over_relief", "p_loaded", "loaded_chamber")
#: The pump's and the total entries after them (each a number).
_TOTALS = ("total_power", "pump_flow", "pump_pressure", "pump_power")


def inverse_dynamics_dict(packed: np.ndarray, k: int) -> Dict[str, Any]:
    """The packed hydraulic inverse dynamics ``(1 + 11K + 4,)`` or ``(N, 1 + 11K + 4)``
    of the native module as the dict that
    :meth:`hydroarm.Arm.hydraulic_inverse_dynamics` documents: the slew
    torque, the per-cylinder entries of ``_PER_CYLINDER`` (``over_relief``
    as bool, ``loaded_chamber`` as ``CHAMBERS`` names) and the totals; for
    one state the numbers are Python floats."""
    # one state: the scalars are Python floats, as elsewhere in the API
    scalar = float if packed.ndim == 1 else (lambda a: a)
    out: Dict[str, Any] = {"slew_torque": scalar(packed[..., 0])}
    for j, key in enumerate(_PER_CYLINDER):
        out[key] = packed[..., 1 + j * k : 1 + (j + 1) * k]
    # A row of NaN (a failed state with errors="nan") is not flagged and
    # has no loaded chamber ("").
    out["over_relief"] = out["over_relief"] > 0.5
    b = out["loaded_chamber"]
    out["loaded_chamber"] = np.where(np.isnan(b), "", np.where(b > 0.5, CHAMBERS[1], CHAMBERS[0]))
    tail = 1 + len(_PER_CYLINDER) * k
    for j, key in enumerate(_TOTALS):
        out[key] = scalar(packed[..., tail + j])
    return out


@dataclass
class HydraulicsRun:
    """Hydraulic inverse dynamics along a trajectory (:func:`hydraulics`).

    Attributes:
        arm_name, cylinders: the arm's name and its cylinders' names.
        traj: the :class:`~hydroarm.trajectory.Trajectory`.
        h: :meth:`hydroarm.Arm.hydraulic_inverse_dynamics` of the batch: ``(N, K)``
            per cylinder, ``(N,)`` for the pump and the slew.
        relief: ``(K,)`` relief pressures, Pa.
        summary: per cylinder (a list of dicts, link order) and ``"pump"``:
            the numbers of summary.csv.
    """

    arm_name: str
    cylinders: Tuple[str, ...]
    slews: bool
    traj: Trajectory
    h: Dict[str, np.ndarray]
    relief: np.ndarray
    cylinder_summary: List[Dict[str, Any]]
    pump_summary: Dict[str, Any]


def hydraulics(arm: Any, traj: Trajectory) -> HydraulicsRun:
    """The pressures, flows and powers (:meth:`hydroarm.Arm.hydraulic_inverse_dynamics`)
    along ``traj``, and their peaks.

    Per cylinder: the peak loaded-chamber pressure (``p_loaded``) and when,
    whether and from when it is over the relief pressure (flagged, not
    refused), the peak inflow max(q_a, −q_b, 0) (what the pump feeds it,
    m³/s), the peak ``|power|`` (W) and ∫ power dt (J). The pump: peak flow,
    pressure and power, and the energy used ∫ pump power dt (J, trapezoid
    over the samples).

    Raises:
        OptionError: the arm has no hydraulic data.
        HydroarmError: a state of the trajectory the arm cannot take (its
            message names the state's index).
    """
    t = traj.t
    h = arm.hydraulic_inverse_dynamics(traj.q, traj.qd, traj.qdd)
    h = {key: np.asarray(v) for key, v in h.items()}
    relief = np.asarray(arm.relief_pressures, dtype=float)
    cyl: List[Dict[str, Any]] = []
    for j, name in enumerate(arm.cylinder_names):
        p = h["p_loaded"][:, j]
        inflow = np.maximum(np.maximum(h["q_a"][:, j], -h["q_b"][:, j]), 0.0)
        over = h["over_relief"][:, j]
        ip = int(np.argmax(p))
        iq = int(np.argmax(inflow))
        iw = int(np.argmax(np.abs(h["power"][:, j])))
        iF = int(np.argmax(np.abs(h["force"][:, j])))
        cyl.append({
            "name": name,
            "peak_pressure_Pa": float(p[ip]), "peak_pressure_t_s": float(t[ip]),
            "relief_pressure_Pa": float(relief[j]),
            "over_relief": bool(over.any()),
            "over_relief_from_s": float(t[int(np.argmax(over))]) if over.any() else None,
            "over_relief_samples": int(np.count_nonzero(over)),
            "peak_flow_m3_per_s": float(inflow[iq]), "peak_flow_t_s": float(t[iq]),
            "peak_force_N": float(h["force"][iF, j]), "peak_force_t_s": float(t[iF]),
            "peak_power_W": float(h["power"][iw, j]), "peak_power_t_s": float(t[iw]),
            "energy_J": trapezoid(h["power"][:, j], t),
        })
    pump: Dict[str, Any] = {}
    for key, col in (("flow", "pump_flow"), ("pressure", "pump_pressure"), ("power", "pump_power")):
        i = int(np.argmax(h[col]))
        pump[f"peak_{key}"] = float(h[col][i])
        pump[f"peak_{key}_t_s"] = float(t[i])
    pump["energy_J"] = trapezoid(h["pump_power"], t)
    pump["cylinder_energy_J"] = trapezoid(h["total_power"], t)
    if arm.slews:
        rate = traj.qd[:, 0]
        pump["slew_energy_J"] = trapezoid(h["slew_torque"] * rate, t)
        i = int(np.argmax(np.abs(h["slew_torque"])))
        pump["peak_slew_torque_Nm"] = float(h["slew_torque"][i])
    return HydraulicsRun(arm.name, tuple(arm.cylinder_names), bool(arm.slews), traj, h, relief, cyl, pump)
