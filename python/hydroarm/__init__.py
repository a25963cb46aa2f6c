"""hydroarm: kinematics and dynamics of hydraulic manipulators with local closed loops.

Serial arms in a vertical plane, optionally on a slewing base, each joint
driven by one hydraulic cylinder, directly (a triangle loop) or through a
four-bar linkage (an excavator's bucket). An arm is data: a description
(TOML, JSON or a dict) compiled by the Rust core; this package is its numpy
front. The default arm is the one of My & Hoan (2019) (``Arm()``, the
``"my-hoan-2019"`` preset); the others ship as :data:`PRESETS`.

Coordinates (all SI, angles in radians), per arm (:attr:`Arm.n` of them):

- ``q``: the slew angle (rad, if the arm slews), then each cylinder's stroke
  (m): the active coordinates every method takes
  (:attr:`Arm.coordinate_names`; the paper's arm: ``(theta1, d4, d7)``).
- ``z``: the dependent angles that the loop closures fix
  (:attr:`Arm.dependent_names`).
- forces ``tau``: the slew torque (N·m), each cylinder's force (N, positive
  extends the stroke).

The API (every method of :class:`Arm`; shapes for one state, a batch adds a
leading ``N``):

- building: ``Arm()`` (the paper's arm), ``Arm.preset(name)``,
  ``Arm.from_file``, ``Arm.from_dict``, ``arm.description``, ``arm.to_file``,
  ``arm.with_payload(mass)``, ``arm.summary()``; the paper's flat
  parameters: ``hydroarm.paper.arm(**flat)``, ``paper.params(arm)``,
  ``paper.replace(arm, **flat)``;
- kinematics: ``closure(q)`` → (nz,), ``fk(q)`` → (3,), ``tool_pitch(q)``,
  ``pose(q)`` → (4, 4), ``points(q)`` → dict of (3,), ``jacobian(q)`` →
  (3, n), ``jacobian_dot(q, qd)``, ``ee_velocity(q, qd)`` → (3,),
  ``ee_acceleration(q, qd, qdd)`` → (3,), ``transmission_angles(q)``;
- inverse kinematics: ``ik(E, pitch=None)`` → (k, n) all solutions,
  ``ik_near(E, q_prev)`` → (n,), ``ik_path(P)`` → (N, n);
- dynamics: ``inverse_dynamics(q, qd, qdd)`` → (n,), ``forward_dynamics(q,
  qd, tau)`` → (n,), ``constraint_forces`` → (nz,), ``pin_forces`` → dict of
  (3,), ``mass_matrix(q)`` → (n, n), ``coriolis(q, qd)``, ``gravity(q)`` →
  (n,), ``energy(q, qd)`` → dict;
- simulation: ``simulate(q0, qd0, t_end, tau)`` → :class:`Simulation`;
- hydraulics (docs/model.md §10; every preset has the data):
  ``has_hydraulics``, ``hydraulic_inverse_dynamics(q, qd, qdd)`` → dict of
  pressures (Pa), flows (m³/s), forces (N), power (W), per cylinder (K,)
  and for the pump; ``simulate(q0, qd0, t_end, valves=spool)`` → a
  valve-driven :class:`ValveSimulation` (pressures, flows, the energy
  integrals :data:`ENERGY_NAMES`); ``hydraulic_state``, ``hydraulic_rhs``
  (the valve-driven right-hand side, for other integrators);
- the paper's arm, inputs and force law: :mod:`hydroarm.paper`, its cases
  :mod:`hydroarm.paper_cases`; the presets: :mod:`hydroarm.presets`;
  workspaces :mod:`hydroarm.workspace`; hydraulic post-processing
  :mod:`hydroarm.hydraulics`; sampled trajectories :mod:`hydroarm.trajectory`.

Batches: every per-state method takes one state, shape ``(n,)`` per
argument, or a batch, shape ``(N, n)``. Batches run with the GIL released,
split over the machine's cores when large. If any state of a batch fails,
the call raises the error of the failing state with the lowest index; the
message starts with ``state {i}:`` and the exception's ``index`` attribute
is ``i`` (``None`` for an unbatched call). With ``errors="nan"`` the failing
states' rows are NaN instead, and the call returns ``(result, status)``:
``status`` holds each state's error class name, ``""`` where it succeeded.

Errors: every model error is a :class:`HydroarmError`, which is a
``ValueError``; see :mod:`hydroarm.errors`. Input that is not an array of
real numbers is a ``TypeError``.

Example::

    >>> import hydroarm
    >>> arm = hydroarm.Arm()
    >>> arm.inverse_dynamics([0, 0.1, 0.1], [0, 0, 0], [0, 0, 0])  # doctest: +SKIP
    array([   0.        , 1194.27553..., 1029.23485...])
    >>> hydroarm.Arm.preset("compact-excavator").coordinate_names
    ('slew', 'boom_cylinder', 'stick_cylinder', 'bucket_cylinder')
"""

from __future__ import annotations

from . import _native, errors, paper, presets
from ._deprecated import __getattr__  # noqa: F401  (PEP 562: moved names still resolve, with a warning)
from .arm import ERRORS, FORCE_PROFILES, Arm
from .errors import (
    ClosureError,
    DeadPointError,
    HydroarmError,
    InputError,
    OptionError,
    ParameterError,
    ParameterFileError,
    ReachError,
    ReliefError,
    SolverError,
)
from .presets import PRESETS
from .simulation import ENERGY_NAMES, Crossing, Simulation, ValveSimulation

__version__: str = _native.__version__

__all__ = [
    "Arm",
    "PRESETS",
    "HydroarmError",
    "ParameterError",
    "ParameterFileError",
    "InputError",
    "ClosureError",
    "DeadPointError",
    "ReachError",
    "SolverError",
    "OptionError",
    "ReliefError",
    "FORCE_PROFILES",
    "ERRORS",
    "Simulation",
    "Crossing",
    "ValveSimulation",
    "ENERGY_NAMES",
    "errors",
    "paper",
    "presets",
    "__version__",
]
