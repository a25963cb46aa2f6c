"""Type stub of the native extension ``hydroarm._native`` (use ``hydroarm``).

Every array argument is a C-contiguous float64 array of shape ``(w,)`` (one
state) or ``(N, w)`` (a batch), w the arm's n for states, 3 for targets, 1
for times and pitches; results have the documented trailing shape, with a
leading ``N`` for a batch. The public wrapper :class:`hydroarm.Arm` converts
lists and other dtypes first.
"""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Tuple, Union, final

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]

__all__ = [
    "Arm",
    "ClosureError",
    "DeadPointError",
    "ENERGY_NAMES",
    "ERROR_CLASSES",
    "HydroarmError",
    "InputError",
    "OptionError",
    "PAPER_T_END",
    "ParameterError",
    "ParameterFileError",
    "ReachError",
    "ReliefError",
    "SolverError",
    "__version__",
    "paper_arm",
    "paper_fd_initial_state",
    "paper_fk_inputs",
    "paper_forces",
    "paper_ik_path",
    "paper_param_names",
    "paper_params",
    "paper_params_json",
    "paper_params_toml",
    "paper_save_params",
    "preset_names",
    "preset_text",
    "sim_defaults",
    "valve_sim_defaults",
]

__version__: str
PAPER_T_END: float
#: Names of the valve-driven model's energy integrals, state order.
ENERGY_NAMES: Tuple[str, ...]
#: Error-class names by code: "" (no error) first; the codes of a batch run
#: with errors="nan".
ERROR_CLASSES: Tuple[str, ...]
#: A batch method's result: the array, or with errors="nan" (array, codes).
_Batch = Any

class HydroarmError(ValueError):
    """Base class of every hydroarm error (a ValueError)."""

    index: Optional[int]

class ParameterError(HydroarmError):
    """A model parameter or a field of an arm description is invalid, inconsistent with the others, or unknown."""

    name: Optional[str]
    value: Any

class ParameterFileError(ParameterError):
    """A parameter or description file cannot be read, has an unknown extension, or does not parse."""

class InputError(HydroarmError):
    """An input is NaN or infinite, or an array has the wrong shape."""

    name: Optional[str]
    entry: Optional[int]
    value: Any
    expected: Optional[int]

class ClosureError(HydroarmError):
    """A loop cannot close: a stroke is outside its loop's assembly domain."""

    loop: Optional[int]
    loop_name: Optional[str]
    stroke: Optional[str]
    value: Optional[float]
    triangle: Optional[str]
    min: Optional[float]
    max: Optional[float]
    sin_mu: Optional[float]
    margin: Optional[float]

class DeadPointError(ClosureError):
    """A loop is inside its dead-point margin (|sin mu| < dead_point_margin)."""

class ReachError(HydroarmError):
    """An end-effector target has no inverse-kinematics solution."""

    reason: Optional[str]
    target: Optional[Tuple[float, float, float]]

class SolverError(HydroarmError):
    """A numerical solve failed: no convergence, not positive definite, or overflow."""

class OptionError(HydroarmError):
    """An integrator, simulation or inverse-kinematics option is invalid."""

class ReliefError(HydroarmError):
    """A motion needs a chamber pressure above its cylinder's relief pressure: the circuit cannot give it."""

    cylinder: Optional[str]
    chamber: Optional[str]
    pressure: Optional[float]
    relief: Optional[float]

@final
class Arm:
    """Native arm (use ``hydroarm.Arm``, which wraps it)."""

    @staticmethod
    def preset(name: str) -> Arm: ...
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> Arm: ...
    @staticmethod
    def from_toml(text: str) -> Arm: ...
    @staticmethod
    def from_json(text: str) -> Arm: ...
    def with_payload(
        self,
        mass: float,
        zz: Optional[float] = None,
        xx: Optional[float] = None,
        yy: Optional[float] = None,
        xy: float = 0.0,
    ) -> Arm: ...
    def save(self, path: Union[str, PathLike[str]]) -> None: ...
    def to_toml(self) -> str: ...
    def to_json(self) -> str: ...
    def name(self) -> str: ...
    def n(self) -> int: ...
    def links(self) -> int: ...
    def slews(self) -> bool: ...
    def warnings(self) -> List[str]: ...
    def coordinate_names(self) -> List[str]: ...
    def limit_names(self) -> List[str]: ...
    def point_names(self) -> List[str]: ...
    def loop_names(self) -> List[str]: ...
    def link_names(self) -> List[str]: ...
    def cylinder_names(self) -> List[str]: ...
    def pin_names(self) -> List[str]: ...
    def triangle_names(self) -> List[str]: ...
    def dependent_names(self) -> List[str]: ...
    def tool_name(self) -> str: ...
    def coordinate_limits(self) -> List[Tuple[float, float]]: ...
    def assembly_domain(self) -> List[Tuple[float, float]]: ...
    def __eq__(self, other: object, /) -> bool: ...
    # kinematics
    def closure(self, q: _F64, errors: Optional[str] = None) -> _Batch: ...
    def transmission_angles(self, q: _F64, errors: Optional[str] = None) -> _Batch: ...
    def fk(self, q: _F64, errors: Optional[str] = None) -> _Batch: ...
    def tool_pitch(self, q: _F64, errors: Optional[str] = None) -> _Batch: ...
    def pose(self, q: _F64, errors: Optional[str] = None) -> _Batch: ...
    def points(self, q: _F64, errors: Optional[str] = None) -> _Batch: ...
    def jacobian(self, q: _F64, errors: Optional[str] = None) -> _Batch: ...
    def jacobian_dot(self, q: _F64, qd: _F64, errors: Optional[str] = None) -> _Batch: ...
    def ee_velocity(self, q: _F64, qd: _F64, errors: Optional[str] = None) -> _Batch: ...
    def ee_acceleration(self, q: _F64, qd: _F64, qdd: _F64, errors: Optional[str] = None) -> _Batch: ...
    # dynamics
    def inverse_dynamics(self, q: _F64, qd: _F64, qdd: _F64, errors: Optional[str] = None) -> _Batch: ...
    def forward_dynamics(self, q: _F64, qd: _F64, tau: _F64, errors: Optional[str] = None) -> _Batch: ...
    def constraint_forces(self, q: _F64, qd: _F64, qdd: _F64, errors: Optional[str] = None) -> _Batch: ...
    def pin_forces(self, q: _F64, qd: _F64, qdd: _F64, errors: Optional[str] = None) -> _Batch: ...
    def mass_matrix(self, q: _F64, errors: Optional[str] = None) -> _Batch: ...
    def coriolis(self, q: _F64, qd: _F64, errors: Optional[str] = None) -> _Batch: ...
    def gravity(self, q: _F64, errors: Optional[str] = None) -> _Batch: ...
    def energy(self, q: _F64, qd: _F64, errors: Optional[str] = None) -> _Batch: ...
    # inverse kinematics
    def ik(self, target: _F64, pitch: Optional[_F64] = None, errors: Optional[str] = None) -> _Batch: ...
    def ik_near(self, target: _F64, q_prev: _F64, pitch: Optional[_F64] = None, errors: Optional[str] = None) -> _Batch: ...
    def ik_path(self, targets: _F64, q0: Optional[_F64] = None, pitches: Optional[_F64] = None) -> _F64: ...
    # simulation
    def simulate(
        self,
        q0: _F64,
        qd0: _F64,
        t_span: Tuple[float, float],
        tau: Union[str, _F64, Callable[[float, _F64, _F64], Any]],
        **options: Any,
    ) -> Dict[str, Any]: ...
    # hydraulics
    def has_hydraulics(self) -> bool: ...
    def hydraulic_layout(self) -> Dict[str, Optional[int]]: ...
    def valve_event_names(self) -> List[str]: ...
    def relief_pressures(self) -> List[float]: ...
    def hydraulic_inverse_dynamics(
        self, q: _F64, qd: _F64, qdd: _F64, raise_on_relief: bool = False, errors: Optional[str] = None
    ) -> _Batch:
        """Packed per state, width 1 + 11K + 4: slew_torque, then rigid,
        friction, force, p_a, p_b, q_a, q_b, power, over_relief (0/1),
        p_loaded, loaded_b (0 for chamber A, 1 for B), K each, then
        total_power, pump_flow, pump_pressure, pump_power."""
    def hydraulic_state(
        self, q: _F64, qd: _F64, p_a: _F64, p_b: _F64, p_s: Optional[float] = None
    ) -> _F64: ...
    def hydraulic_rhs(
        self, y: _F64, spool: _F64, slew_torque: _F64, end_stops: bool = True, errors: Optional[str] = None
    ) -> _Batch: ...
    def simulate_valves(
        self,
        q0: _F64,
        qd0: _F64,
        t_span: Tuple[float, float],
        valves: Union[_F64, Callable[[float, _F64, _F64, _F64, _F64], Any]],
        p0: Optional[Tuple[List[float], List[float], Optional[float]]] = None,
        tau: Union[None, float, Callable[[float, _F64, _F64], float]] = None,
        **options: Any,
    ) -> Dict[str, Any]: ...
    @staticmethod
    def methods() -> List[str]: ...
    @staticmethod
    def force_profiles() -> List[str]: ...

def preset_names() -> List[str]: ...
def preset_text(name: str) -> str: ...
def sim_defaults() -> Dict[str, Any]: ...
def valve_sim_defaults() -> Dict[str, Any]: ...
def paper_arm(**overrides: Union[float, str]) -> Arm: ...
def paper_params(arm: Arm) -> Optional[Dict[str, Union[float, str]]]: ...
def paper_param_names() -> List[str]: ...
def paper_save_params(arm: Arm, path: Union[str, PathLike[str]]) -> None: ...
def paper_params_toml(arm: Arm) -> str: ...
def paper_params_json(arm: Arm) -> str: ...
def paper_fk_inputs(t: _F64) -> _Batch: ...
def paper_ik_path(t: _F64) -> _Batch: ...
def paper_forces(t: _F64) -> _Batch: ...
def paper_fd_initial_state() -> Tuple[List[float], List[float]]: ...
