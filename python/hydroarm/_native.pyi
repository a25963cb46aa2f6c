"""Type stub of the native extension ``hydroarm._native`` (use ``hydroarm``).

Every array argument is a C-contiguous float64 array of shape ``(w,)`` (one
state) or ``(N, w)`` (a batch); results have the documented trailing shape,
with a leading ``N`` for a batch. The public wrapper :class:`hydroarm.Arm`
converts lists and other dtypes first.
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
    "HydroarmError",
    "InputError",
    "OptionError",
    "PAPER_T_END",
    "ParameterError",
    "ParameterFileError",
    "ReachError",
    "SolverError",
    "__version__",
    "paper_fd_initial_state",
    "paper_fk_inputs",
    "paper_forces",
    "paper_ik_path",
]

__version__: str
PAPER_T_END: float

class HydroarmError(ValueError):
    """Base class of every hydroarm error (a ValueError)."""

    index: Optional[int]

class ParameterError(HydroarmError):
    """A model parameter is invalid, inconsistent with the others, or unknown."""

class ParameterFileError(ParameterError):
    """A parameter file cannot be read, has an unknown extension, or does not parse."""

class InputError(HydroarmError):
    """An input is NaN or infinite, or an array has the wrong shape."""

class ClosureError(HydroarmError):
    """A loop cannot close: a stroke is outside its loop's assembly domain."""

class DeadPointError(ClosureError):
    """A loop is inside its dead-point margin (|sin mu| < dead_point_margin)."""

class ReachError(HydroarmError):
    """An end-effector target has no inverse-kinematics solution."""

class SolverError(HydroarmError):
    """A numerical solve failed: no convergence, not positive definite, or overflow."""

class OptionError(HydroarmError):
    """An integrator or simulation option is invalid."""

@final
class Arm:
    """Native arm (use ``hydroarm.Arm``, which wraps it)."""

    def __new__(cls, **overrides: Union[float, str]) -> Arm: ...
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> Arm: ...
    @staticmethod
    def from_toml(text: str) -> Arm: ...
    @staticmethod
    def from_json(text: str) -> Arm: ...
    def save(self, path: Union[str, PathLike[str]]) -> None: ...
    def to_toml(self) -> str: ...
    def to_json(self) -> str: ...
    def params(self) -> Dict[str, Union[float, str]]: ...
    @staticmethod
    def param_names() -> List[str]: ...
    @staticmethod
    def point_names() -> List[str]: ...
    def assembly_domain(self) -> List[Tuple[float, float]]: ...
    def __eq__(self, value: object, /) -> bool: ...
    # kinematics
    def closure(self, q: _F64) -> _F64: ...
    def transmission_angles(self, q: _F64) -> _F64: ...
    def fk(self, q: _F64) -> _F64: ...
    def pose(self, q: _F64) -> _F64: ...
    def points(self, q: _F64) -> _F64: ...
    def jacobian(self, q: _F64) -> _F64: ...
    def jacobian_dot(self, q: _F64, qd: _F64) -> _F64: ...
    def ee_velocity(self, q: _F64, qd: _F64) -> _F64: ...
    def ee_acceleration(self, q: _F64, qd: _F64, qdd: _F64) -> _F64: ...
    # inverse kinematics
    def ik(self, target: _F64) -> _F64: ...
    def ik_near(self, target: _F64, previous_q: _F64) -> _F64: ...
    def ik_path(self, targets: _F64, q0: Optional[_F64] = None) -> _F64: ...
    # dynamics
    def inverse_dynamics(self, q: _F64, qd: _F64, qdd: _F64) -> _F64: ...
    def forward_dynamics(self, q: _F64, qd: _F64, tau: _F64) -> _F64: ...
    def constraint_forces(self, q: _F64, qd: _F64, qdd: _F64) -> _F64: ...
    def pin_forces(self, q: _F64, qd: _F64, qdd: _F64) -> _F64: ...
    def mass_matrix(self, q: _F64) -> _F64: ...
    def coriolis(self, q: _F64, qd: _F64) -> _F64: ...
    def gravity(self, q: _F64) -> _F64: ...
    def energy(self, q: _F64, qd: _F64) -> _F64: ...
    # simulation
    def simulate(
        self,
        q0: _F64,
        qd0: _F64,
        t_span: Tuple[float, float],
        tau: Union[str, Callable[[float, _F64, _F64], Any]],
        *,
        rtol: float,
        atol: List[float],
        t_eval: Optional[List[float]] = None,
        terminal: List[str] = ...,
        max_step: float = ...,
        min_step: float = 0.0,
        first_step: Optional[float] = None,
        max_steps: int = 100000,
        fixed_step: Optional[float] = None,
    ) -> Dict[str, Any]: ...
    @staticmethod
    def limit_names() -> List[str]: ...
    @staticmethod
    def force_profiles() -> List[str]: ...

def paper_fk_inputs(t: _F64) -> _F64: ...
def paper_ik_path(t: _F64) -> _F64: ...
def paper_forces(t: _F64) -> _F64: ...
def paper_fd_initial_state() -> Tuple[List[float], List[float]]: ...
