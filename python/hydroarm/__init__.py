"""hydroarm: kinematics and dynamics of a hydraulic manipulator with local closed loops.

The arm of My & Hoan (2019): a slewing column, a boom and an arm, the boom and
the arm each driven by a hydraulic cylinder that closes a small loop. The
repository's ``shared/MODEL.md`` states the model; this package is a numpy
front to its Rust implementation.

Coordinates (all SI, angles in radians):

- ``q = (theta1, d4, d7)``: slew angle (rad), stroke of cylinder 1 (m),
  stroke of cylinder 2 (m): the active coordinates every function takes.
- ``z = (theta2, theta3, theta5, theta6)`` (rad): the dependent angles that
  the loop closures fix.
- forces ``tau = (tau1, F4, F7)``: slew torque (N·m), cylinder forces (N,
  positive extends the stroke).

The API (every method of :class:`Arm`; shapes for one state, a batch adds a
leading ``N``):

- parameters: ``Arm(**params)``, ``Arm.from_file``, ``arm.to_file``,
  ``arm.params`` (dict), ``arm.replace(**params)``;
- kinematics: ``closure(q)`` → (4,) z, ``fk(q)`` → (3,) E, ``pose(q)`` →
  (4, 4), ``points(q)`` → dict of (3,), ``jacobian(q)`` → (3, 3),
  ``jacobian_dot(q, qd)``, ``ee_velocity(q, qd)`` → (3,),
  ``ee_acceleration(q, qd, qdd)`` → (3,), ``transmission_angles(q)`` → (2,);
- inverse kinematics: ``ik(E)`` → (k, 3) all solutions, ``ik_near(E, q)`` →
  (3,), ``ik_path(P)`` → (N, 3);
- dynamics: ``inverse_dynamics(q, qd, qdd)`` → (3,) τ, ``forward_dynamics(q,
  qd, tau)`` → (3,) q̈, ``constraint_forces`` → (4,) λ, ``pin_forces`` → dict
  of (3,), ``mass_matrix(q)`` → (3, 3), ``coriolis(q, qd)``, ``gravity(q)`` →
  (3,), ``energy(q, qd)`` → dict;
- simulation: ``simulate(q0, qd0, t_end, tau)`` → :class:`Simulation`;
- the paper's inputs: :mod:`hydroarm.paper`.

Batches: every per-state method takes one state, shape ``(3,)`` per
argument, or a batch, shape ``(N, 3)``, and then returns arrays with a leading
``N`` axis. A ``(3,)`` argument next to batched ones is used for every row.
Batches run with the GIL released, split over the machine's cores when large.
If any state of a batch fails, the call raises the error of the failing state
with the lowest index; the message starts with ``state {i}:`` and the
exception's ``index`` attribute is ``i`` (``None`` for an unbatched call).

Errors: every model error is a :class:`HydroarmError`, which is a
``ValueError``; see the subclasses below. Input that is not an array of real
numbers is a ``TypeError``.

Example::

    >>> import hydroarm
    >>> arm = hydroarm.Arm()
    >>> arm.inverse_dynamics([0, 0.1, 0.1], [0, 0, 0], [0, 0, 0])  # doctest: +SKIP
    array([   0.        , 1194.27554..., 1029.23492...])
"""

from __future__ import annotations

import difflib
import errno
import math
import os
from typing import Any, Callable, Dict, Iterable, List, NamedTuple, Optional, Union

import numpy as np

from . import _native, paper
from ._convert import as_real_array, as_states
from ._native import (
    ClosureError,
    DeadPointError,
    HydroarmError,
    InputError,
    OptionError,
    ParameterError,
    ParameterFileError,
    ReachError,
    SolverError,
)

__version__: str = _native.__version__

__all__ = [
    "Arm",
    "HydroarmError",
    "ParameterError",
    "ParameterFileError",
    "InputError",
    "ClosureError",
    "DeadPointError",
    "ReachError",
    "SolverError",
    "OptionError",
    "PARAMETER_NAMES",
    "POINT_NAMES",
    "LIMIT_NAMES",
    "STROKE_LIMITS",
    "FORCE_PROFILES",
    "Simulation",
    "Crossing",
    "paper",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]

#: Every parameter name that :class:`Arm` accepts, in the model's order:
#: lengths ``l1 … l7`` (m), masses ``m1 … m7`` (kg), ``g`` (m/s²), the slew
#: and stroke limits ``theta1_min``, ``theta1_max`` (rad), ``d4_min``,
#: ``d4_max``, ``d7_min``, ``d7_max`` (m), ``dead_point_margin`` (a bound on
#: |sin μ|), and ``loop1_mode``, ``loop2_mode`` (``"reference"`` or
#: ``"flipped"``).
PARAMETER_NAMES: "tuple[str, ...]" = tuple(_native.Arm.param_names())

#: Names of the points that :meth:`Arm.points` returns (MODEL.md §2): A, B, C
#: (cylinder 1's pivots and the boom pivot), F (arm pivot), G, H (cylinder
#: 2's pivots) and E (end effector).
POINT_NAMES: "tuple[str, ...]" = tuple(_native.Arm.point_names())


#: Names of every limit of a simulation, in event order (MODEL.md §3):
#: the six stroke and slew limits, then the two dead points.
LIMIT_NAMES: "tuple[str, ...]" = tuple(_native.Arm.limit_names())

#: The stroke and slew limits, which ``simulate(terminal=...)`` can make terminal.
STROKE_LIMITS: "tuple[str, ...]" = tuple(n for n in LIMIT_NAMES if not n.endswith("_dead_point"))

#: Built-in force profiles of :meth:`Arm.simulate`.
FORCE_PROFILES: "tuple[str, ...]" = tuple(_native.Arm.force_profiles())


class Crossing(NamedTuple):
    """One limit crossing of a simulation (or the dead point that ended it).

    Attributes:
        name: the limit, e.g. ``"d7_min"`` or ``"loop2_dead_point"`` (:data:`LIMIT_NAMES`).
        t: when, s (the last time on the old side, within the event tolerance).
        direction: +1 if the coordinate (theta1, d4, d7, or |sin mu| for a dead
            point) was increasing through the limit, −1 if decreasing.
        q: ``(3,)`` there.
        qd: ``(3,)`` there.
    """

    name: str
    t: float
    direction: int
    q: np.ndarray
    qd: np.ndarray


class Simulation:
    """The result of :meth:`Arm.simulate`, in the manner of scipy's ``solve_ivp``.

    Attributes:
        t: ``(n,)`` output times, s.
        q: ``(n, 3)`` ``(theta1, d4, d7)`` at the output times.
        qd: ``(n, 3)`` their rates.
        energy: dict ``{"kinetic", "potential", "total"}`` of ``(n,)`` arrays, J.
        residual: ``(n,)`` |f(s)|∞ of the loop-closure equations, m.
        events: every recorded limit crossing in time order, as :class:`Crossing`.
        event: ``None``, or the name of the terminal event that ended the run
            (e.g. ``"loop2_dead_point"``).
        t_event: when it did, s, or ``None``.
        status: 0 the end time was reached, 1 a terminal event ended the run,
            −1 the run failed (see ``reason``, ``message``).
        reason: ``"completed"``, ``"stopped"``, ``"non_finite_force"``,
            ``"model_failed"``, ``"non_finite_derivative"``,
            ``"step_underflow"`` or ``"max_steps_exceeded"``.
        message: a sentence saying how the run ended.
        success: ``status >= 0``.
        t_final, q_final, qd_final: the last time reached and the state there.
        nfev, n_accepted, n_rejected: force-law evaluations, accepted and
            rejected steps.
    """

    __slots__ = (
        "t", "q", "qd", "energy", "residual", "events", "event", "t_event", "status",
        "reason", "message", "success", "t_final", "q_final", "qd_final", "nfev",
        "n_accepted", "n_rejected",
    )  # fmt: skip

    def __init__(self, raw: Dict[str, Any]) -> None:
        self.t: np.ndarray = raw["t"]
        self.q: np.ndarray = raw["q"]
        self.qd: np.ndarray = raw["qd"]
        e = raw["energy"]
        self.energy: Dict[str, np.ndarray] = {"kinetic": e[:, 0], "potential": e[:, 1], "total": e[:, 2]}
        self.residual: np.ndarray = raw["residual"]
        self.events: List[Crossing] = [Crossing(*c) for c in raw["crossings"]]
        self.event: Optional[str] = raw["event"]
        self.t_event: Optional[float] = raw["t_event"]
        self.reason: str = raw["status"]
        self.status: int = {"completed": 0, "stopped": 1}.get(self.reason, -1)
        self.message: str = raw["message"]
        self.success: bool = raw["success"]
        self.t_final: float = raw["t_final"]
        self.q_final: np.ndarray = raw["q_final"]
        self.qd_final: np.ndarray = raw["qd_final"]
        self.nfev: int = raw["nfev"]
        self.n_accepted: int = raw["n_accepted"]
        self.n_rejected: int = raw["n_rejected"]

    def crossings(self, name: str) -> List[Crossing]:
        """The recorded crossings of the limit ``name`` (see :data:`LIMIT_NAMES`)."""
        if name not in LIMIT_NAMES:
            raise OptionError(f"unknown limit {name!r}; the limits are: {', '.join(LIMIT_NAMES)}")
        return [c for c in self.events if c.name == name]

    def __repr__(self) -> str:
        return (
            f"Simulation(status={self.status}, reason={self.reason!r}, event={self.event!r}, "
            f"t_final={self.t_final!r}, n={len(self.t)}, events={len(self.events)}, nfev={self.nfev})"
        )


def _check_names(names: "list[str]") -> None:
    for name in names:
        if name not in PARAMETER_NAMES:
            close = difflib.get_close_matches(name, PARAMETER_NAMES, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ParameterError(
                f"unknown parameter {name!r}{hint} The parameters are: {', '.join(PARAMETER_NAMES)}"
            )


class Arm:
    """A hydraulic arm of the kind of MODEL.md, immutable and thread-safe.

    ``Arm()`` is the paper's arm; keyword arguments override parameters by the
    paper's names (see :data:`PARAMETER_NAMES`), e.g.
    ``Arm(l11=0.32, l10=0.38, m3=0.0, g=9.80665)``. Lengths are in m, masses in
    kg, g in m/s², angles in rad. Unnamed parameters keep the paper's values.

    Raises:
        ParameterError: an unknown name (the message names it and suggests
            the closest known one), or a value that breaks a rule of MODEL.md
            §2 (e.g. a length ≤ 0, or ``l10 + l11 != l1``).
        TypeError: a value that is not a real number (or, for the modes, not
            a string).
    """

    __slots__ = ("_native",)

    def __init__(self, **params: Any) -> None:
        _check_names(list(params))
        self._native = _native.Arm(**params)

    @classmethod
    def _wrap(cls, native: _native.Arm) -> "Arm":
        arm = cls.__new__(cls)
        arm._native = native
        return arm

    # ---- parameters ---------------------------------------------------

    @classmethod
    def from_file(cls, path: PathLike) -> "Arm":
        """Loads an arm from a parameter file, ``.toml`` or ``.json`` by extension.

        The file holds parameters by the paper's names; a name left out takes
        the paper's value, an unknown name is an error.

        Raises:
            FileNotFoundError: no such file.
            ParameterFileError: unknown extension, unreadable or malformed
                file, unknown field.
            ParameterError: a value that breaks a rule of MODEL.md §2.
        """
        path = os.fspath(path)
        if not os.path.exists(path):
            raise FileNotFoundError(errno.ENOENT, os.strerror(errno.ENOENT), path)
        return cls._wrap(_native.Arm.load(path))

    @classmethod
    def from_toml(cls, text: str) -> "Arm":
        """An arm from TOML text (same fields as a ``.toml`` parameter file)."""
        return cls._wrap(_native.Arm.from_toml(text))

    @classmethod
    def from_json(cls, text: str) -> "Arm":
        """An arm from JSON text (same fields as a ``.json`` parameter file)."""
        return cls._wrap(_native.Arm.from_json(text))

    def to_file(self, path: PathLike) -> None:
        """Saves every parameter to ``path``, TOML or JSON by its extension.

        Raises:
            ParameterFileError: unknown extension or the file cannot be written.
        """
        self._native.save(os.fspath(path))

    def to_toml(self) -> str:
        """Every parameter as TOML text."""
        return self._native.to_toml()

    def to_json(self) -> str:
        """Every parameter as JSON text."""
        return self._native.to_json()

    @property
    def params(self) -> Dict[str, Union[float, str]]:
        """Every parameter by name (a new dict): floats, and the loop modes as strings.

        ``Arm(**arm.params) == arm``.
        """
        return self._native.params()

    def replace(self, **params: Any) -> "Arm":
        """A new arm with this arm's parameters, some overridden by name."""
        _check_names(list(params))
        merged = self.params
        merged.update(params)
        return Arm(**merged)

    @property
    def assembly_domain(self) -> "tuple[tuple[float, float], tuple[float, float]]":
        """Stroke intervals ``((d4_lo, d4_hi), (d7_lo, d7_hi))`` in m over which
        loops 1 and 2 can close at all (MODEL.md §3); both ends are dead points."""
        (a, b), (c, d) = self._native.assembly_domain()
        return ((a, b), (c, d))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Arm):
            return NotImplemented
        return self._native == other._native

    def __hash__(self) -> int:
        return hash(tuple(sorted(self.params.items())))

    def __repr__(self) -> str:
        default = _DEFAULT_PARAMS
        changed = [f"{k}={v!r}" for k, v in self.params.items() if default.get(k) != v]
        return f"hydroarm.Arm({', '.join(changed)})"

    def __reduce__(self) -> Any:
        return (_arm_from_params, (self.params,))

    # ---- kinematics ---------------------------------------------------

    def closure(self, q: Any) -> np.ndarray:
        """Dependent angles ``z = (theta2, theta3, theta5, theta6)`` in rad, each in (−π, π].

        Args:
            q: ``(3,)`` or ``(N, 3)``: ``(theta1 rad, d4 m, d7 m)``.

        Returns:
            ``(4,)`` or ``(N, 4)``. Defined at a dead point too.

        Raises:
            ClosureError: a stroke outside its loop's assembly domain.
            InputError: NaN or infinite ``q``, or a wrong shape.
        """
        return self._native.closure(as_states(q, "q"))

    def transmission_angles(self, q: Any) -> np.ndarray:
        """Transmission angles ``(mu1, mu2) = (theta2 − theta3, theta5 − theta6)`` in rad.

        A loop is at a dead point where ``|sin mu| < dead_point_margin``.

        Args:
            q: ``(3,)`` or ``(N, 3)``.

        Returns:
            ``(2,)`` or ``(N, 2)``.
        """
        return self._native.transmission_angles(as_states(q, "q"))

    def fk(self, q: Any) -> np.ndarray:
        """End-effector position ``E = (x, y, z)`` in m (forward kinematics).

        Args:
            q: ``(3,)`` or ``(N, 3)``.

        Returns:
            ``(3,)`` or ``(N, 3)``.

        Raises:
            ClosureError: a stroke outside its loop's assembly domain.
        """
        return self._native.fk(as_states(q, "q"))

    def pose(self, q: Any) -> np.ndarray:
        """End-effector pose ``H0E`` (homogeneous transform, paper eq. (1)).

        Args:
            q: ``(3,)`` or ``(N, 3)``.

        Returns:
            ``(4, 4)`` or ``(N, 4, 4)``: rotation columns ``x_E, y_E, z_E``
            of MODEL.md §2 and translation ``E`` in m.
        """
        return self._native.pose(as_states(q, "q"))

    def points(self, q: Any) -> Dict[str, np.ndarray]:
        """The named points of MODEL.md §2 in world coordinates, m.

        Args:
            q: ``(3,)`` or ``(N, 3)``.

        Returns:
            dict name → ``(3,)`` or ``(N, 3)``, names ``A, B, C, F, G, H, E``
            (:data:`POINT_NAMES`) in that order.
        """
        pts = self._native.points(as_states(q, "q"))
        return {name: pts[..., i, :] for i, name in enumerate(POINT_NAMES)}

    def jacobian(self, q: Any) -> np.ndarray:
        """End-effector Jacobian ``J = dE/dq``.

        Args:
            q: ``(3,)`` or ``(N, 3)``.

        Returns:
            ``(3, 3)`` or ``(N, 3, 3)``: row = x, y, z of E; column = theta1
            (m/rad), d4, d7 (m/m).

        Raises:
            DeadPointError: a loop inside its dead-point margin.
        """
        return self._native.jacobian(as_states(q, "q"))

    def jacobian_dot(self, q: Any, qd: Any) -> np.ndarray:
        """Time derivative ``dJ/dt`` along ``qd``, so that ``Ë = J q̈ + J̇ q̇``.

        Args:
            q: ``(3,)`` or ``(N, 3)``.
            qd: ``(3,)`` or ``(N, 3)``: ``(rad/s, m/s, m/s)``.

        Returns:
            ``(3, 3)`` or ``(N, 3, 3)``.
        """
        return self._native.jacobian_dot(as_states(q, "q"), as_states(qd, "qd"))

    def ee_velocity(self, q: Any, qd: Any) -> np.ndarray:
        """End-effector velocity ``Ė = J q̇`` in m/s.

        Args:
            q: ``(3,)`` or ``(N, 3)``.
            qd: ``(3,)`` or ``(N, 3)``: ``(rad/s, m/s, m/s)``.

        Returns:
            ``(3,)`` or ``(N, 3)``.

        Raises:
            DeadPointError: a loop inside its dead-point margin.
        """
        return self._native.ee_velocity(as_states(q, "q"), as_states(qd, "qd"))

    def ee_acceleration(self, q: Any, qd: Any, qdd: Any) -> np.ndarray:
        """End-effector acceleration ``Ë = J q̈ + J̇ q̇`` in m/s².

        Args:
            q, qd, qdd: ``(3,)`` or ``(N, 3)`` each; ``qdd`` in ``(rad/s², m/s², m/s²)``.

        Returns:
            ``(3,)`` or ``(N, 3)``.
        """
        return self._native.ee_acceleration(
            as_states(q, "q"), as_states(qd, "qd"), as_states(qdd, "qdd")
        )


    # ---- inverse kinematics -------------------------------------------

    def ik(self, target: Any) -> Union[np.ndarray, List[np.ndarray]]:
        """Every inverse-kinematics solution ``q`` that puts the end effector at ``target``.

        Both sides of the slew axis and both elbows are tried; a solution is
        kept only in the configured assembly modes and inside the stroke and
        slew limits. Each solution's theta1 is the one inside the slew limits
        nearest 0.

        Args:
            target: ``E = (x, y, z)`` in m, ``(3,)``, or ``(N, 3)`` targets.

        Returns:
            ``(k, 3)`` with ``1 <= k <= 4`` rows ``(theta1 rad, d4 m, d7 m)``
            for one target, in the order (front, +elbow), (front, −elbow),
            (behind, +elbow), (behind, −elbow) among those that survive; for
            ``(N, 3)`` targets a list of ``N`` such arrays.

        Raises:
            ReachError: no solution; its ``reason`` attribute (and the
                message) says why: out of reach, strokes outside their limits,
                theta1 outside the slew range, another assembly mode, or a
                target on the slew axis (use :meth:`ik_near` there).
            InputError: NaN or infinite target, or a wrong shape.
        """
        packed = self._native.ik(as_states(target, "target"))
        cap = (packed.shape[-1] - 1) // 3

        def unpack(row: np.ndarray) -> np.ndarray:
            k = int(row[0])
            return row[1:].reshape(cap, 3)[:k].copy()

        if packed.ndim == 1:
            return unpack(packed)
        return [unpack(row) for row in packed]

    def ik_near(self, target: Any, previous_q: Any) -> np.ndarray:
        """The inverse-kinematics solution for ``target`` nearest the configuration ``previous_q``.

        Nearest in the Euclidean distance of ``q`` (rad² + m²) with theta1
        compared modulo 2π; its theta1 is the representative inside the slew
        limits nearest ``previous_q``'s, so a path that winds on does not jump by
        2π. On the slew axis (where theta1 is undetermined) ``previous_q``'s
        theta1 is kept.

        Args:
            target: ``(3,)`` or ``(N, 3)``: ``E`` in m.
            previous_q: ``(3,)`` or ``(N, 3)``: ``(theta1 rad, d4 m, d7 m)``.

        Returns:
            ``(3,)`` or ``(N, 3)``.

        Raises:
            ReachError: no solution (see :meth:`ik`).
        """
        return self._native.ik_near(as_states(target, "target"), as_states(previous_q, "previous_q"))

    def ik_path(self, targets: Any, q0: Optional[Any] = None) -> np.ndarray:
        """Inverse kinematics along a path of end-effector targets, following one branch.

        The first point is solved by :meth:`ik_near` from ``q0``, or without
        ``q0`` by :meth:`ik` taking the solution with the smallest |theta1|;
        every later point by :meth:`ik_near` from the one before. Sequential
        by nature (each point continues the last), run without the GIL.

        Args:
            targets: ``(N, 3)``: ``E`` in m at each point of the path.
            q0: ``(3,)``, optional: the configuration to continue from.

        Returns:
            ``(N, 3)``: ``(theta1 rad, d4 m, d7 m)`` per point.

        Raises:
            ReachError: a point has no solution; the message starts with
                ``point {i}:`` and the exception's ``index`` is ``i``.
        """
        t = as_real_array(targets, "targets")
        if t.ndim != 2 or t.shape[1] != 3:
            raise InputError(f"targets must have shape (N, 3): a path of points, got {t.shape}")
        if q0 is None:
            return self._native.ik_path(t)
        q = as_real_array(q0, "q0")
        if q.shape != (3,):
            raise InputError(f"q0 must have shape (3,), got {q.shape}")
        return self._native.ik_path(t, q)

    # ---- dynamics -----------------------------------------------------

    def inverse_dynamics(self, q: Any, qd: Any, qdd: Any) -> np.ndarray:
        """Actuator forces ``tau = (tau1 N·m, F4 N, F7 N)`` that give the motion.

        The left side of paper eq. (22), ``M̄ q̈ + C̄ q̇ + Ḡ``.

        Args:
            q: ``(3,)`` or ``(N, 3)``: ``(theta1 rad, d4 m, d7 m)``.
            qd: ``(3,)`` or ``(N, 3)``: ``(rad/s, m/s, m/s)``.
            qdd: ``(3,)`` or ``(N, 3)``: ``(rad/s², m/s², m/s²)``.

        Returns:
            ``(3,)`` or ``(N, 3)``.

        Raises:
            ClosureError: a stroke outside its loop's assembly domain.
            DeadPointError: a loop inside its dead-point margin.
            InputError: NaN or infinite input, or a wrong shape.
        """
        return self._native.inverse_dynamics(
            as_states(q, "q"), as_states(qd, "qd"), as_states(qdd, "qdd")
        )

    def forward_dynamics(self, q: Any, qd: Any, tau: Any) -> np.ndarray:
        """Accelerations ``q̈`` (rad/s², m/s², m/s²) under the actuator forces ``tau``.

        Solves ``M̄ q̈ = tau − C̄ q̇ − Ḡ`` (paper eq. (22)).

        Args:
            q: ``(3,)`` or ``(N, 3)``.
            qd: ``(3,)`` or ``(N, 3)``.
            tau: ``(3,)`` or ``(N, 3)``: ``(tau1 N·m, F4 N, F7 N)``.

        Returns:
            ``(3,)`` or ``(N, 3)``.

        Raises:
            DeadPointError, ClosureError, InputError: as :meth:`inverse_dynamics`.
            SolverError: ``M̄`` is not positive definite.
        """
        return self._native.forward_dynamics(
            as_states(q, "q"), as_states(qd, "qd"), as_states(tau, "tau")
        )

    def constraint_forces(self, q: Any, qd: Any, qdd: Any) -> np.ndarray:
        """Loop-closure multipliers ``lambda`` (N) of ``M s̈ + C ṡ + g + Φsᵀ λ = τ``.

        ``(lambda1, lambda2)``: loop 1 in the arm plane's (ρ, h) axes;
        ``(lambda3, lambda4)``: loop 2 in the boom's (along, across) axes.
        Up to sign, the forces that pins C and G carry (MODEL.md §5).

        Args:
            q, qd, qdd: ``(3,)`` or ``(N, 3)`` each, as :meth:`inverse_dynamics`.

        Returns:
            ``(4,)`` or ``(N, 4)``.
        """
        return self._native.constraint_forces(
            as_states(q, "q"), as_states(qd, "qd"), as_states(qdd, "qdd")
        )

    def pin_forces(self, q: Any, qd: Any, qdd: Any) -> Dict[str, np.ndarray]:
        """Forces (N, world axes) that the cylinders put on pins C and G.

        ``"C"``: the force on the boom at pin C, exerted by cylinder 1;
        ``"G"``: the force on the arm at pin G, exerted by cylinder 2. The
        pins carry the opposite forces on the cylinders' rods.

        Args:
            q, qd, qdd: ``(3,)`` or ``(N, 3)`` each, as :meth:`inverse_dynamics`.

        Returns:
            dict ``{"C": (3,) or (N, 3), "G": (3,) or (N, 3)}``.
        """
        f = self._native.pin_forces(as_states(q, "q"), as_states(qd, "qd"), as_states(qdd, "qdd"))
        return {"C": f[..., 0, :], "G": f[..., 1, :]}

    def mass_matrix(self, q: Any) -> np.ndarray:
        """Projected mass matrix ``M̄ = Rᵀ M R`` of paper eq. (22), symmetric positive definite.

        Units by entry: kg·m² (theta1 row/column), kg (d4, d7 block).

        Args:
            q: ``(3,)`` or ``(N, 3)``.

        Returns:
            ``(3, 3)`` or ``(N, 3, 3)``.

        Raises:
            DeadPointError: a loop inside its dead-point margin.
        """
        return self._native.mass_matrix(as_states(q, "q"))

    def coriolis(self, q: Any, qd: Any) -> np.ndarray:
        """Velocity terms ``C̄ q̇`` of paper eq. (22) (N·m, N, N).

        Args:
            q, qd: ``(3,)`` or ``(N, 3)`` each.

        Returns:
            ``(3,)`` or ``(N, 3)``.
        """
        return self._native.coriolis(as_states(q, "q"), as_states(qd, "qd"))

    def gravity(self, q: Any) -> np.ndarray:
        """Gravity terms ``Ḡ = Rᵀ g(s)`` of paper eq. (22) (N·m, N, N): the holding forces.

        Args:
            q: ``(3,)`` or ``(N, 3)``.

        Returns:
            ``(3,)`` or ``(N, 3)``.
        """
        return self._native.gravity(as_states(q, "q"))

    def energy(self, q: Any, qd: Any) -> Dict[str, Union[float, np.ndarray]]:
        """Kinetic, potential and total energy (J) of the state (MODEL.md §4).

        The potential is ``g Σ m_i h_i`` with heights from the base.

        Args:
            q, qd: ``(3,)`` or ``(N, 3)`` each.

        Returns:
            dict ``{"kinetic", "potential", "total"}`` of floats (one state)
            or ``(N,)`` arrays (a batch).
        """
        e = self._native.energy(as_states(q, "q"), as_states(qd, "qd"))
        if e.ndim == 1:
            return {"kinetic": float(e[0]), "potential": float(e[1]), "total": float(e[2])}
        return {"kinetic": e[:, 0], "potential": e[:, 1], "total": e[:, 2]}


    # ---- simulation ---------------------------------------------------

    def simulate(
        self,
        q0: Any,
        qd0: Any,
        t_end: float,
        tau: Union[str, Callable[[float, np.ndarray, np.ndarray], Any]],
        rtol: float = 1e-8,
        atol: Union[float, Any] = 1e-10,
        t_eval: Optional[Any] = None,
        terminal: Union[None, bool, str, Iterable[str]] = None,
        *,
        t0: float = 0.0,
        max_step: float = math.inf,
        min_step: float = 0.0,
        first_step: Optional[float] = None,
        max_steps: int = 100_000,
        fixed_step: Optional[float] = None,
    ) -> "Simulation":
        """Integrates the forward dynamics from ``(q0, qd0)`` over ``[t0, t_end]``.

        Dormand–Prince 5(4) with error control in the manner of scipy's
        ``solve_ivp`` (RMS norm, ``scale = atol + max(|y|, |y_new|)·rtol``) on
        the state ``y = (q, qd)``; the loops are closed in closed form at every
        evaluation, so nothing drifts. Each time a coordinate crosses a stroke
        or slew limit (``theta1_min``, ``theta1_max``, ``d4_min``, ``d4_max``,
        ``d7_min``, ``d7_max``), leaving or re-entering, the crossing is
        recorded in :attr:`Simulation.events`; it ends the run only if
        ``terminal`` names it. A loop's dead point (``loop1_dead_point``,
        ``loop2_dead_point``: |sin mu| falls to the margin) always ends the
        run, at the located time; the run never integrates through it.

        Args:
            q0: ``(3,)``: ``(theta1 rad, d4 m, d7 m)`` at ``t0``.
            qd0: ``(3,)``: ``(rad/s, m/s, m/s)`` at ``t0``.
            t_end: end time, s.
            tau: the force law, a callable ``tau(t, q, qd)`` returning
                ``(tau1 N·m, F4 N, F7 N)`` (``q``, ``qd``: fresh ``(3,)``
                arrays), or the name of a built-in profile: ``"paper"`` (the
                paper's forward-dynamics forces, :func:`hydroarm.paper.forces`)
                or ``"zero"``. A built-in profile runs without the GIL. An
                exception raised by the callable ends the run and propagates
                unchanged. A NaN or infinite force ends it with status
                ``"non_finite_force"``.
            rtol: relative tolerance, in [0, 1].
            atol: absolute tolerance, a number or 6 numbers (per component of
                ``(q, qd)``: rad, m, m, rad/s, m/s, m/s).
            t_eval: ``(M,)`` output times within the span, increasing; by
                default every accepted step is an output point.
            terminal: which stroke and slew limits end the run: ``True`` for
                all six, a name or a list of names, ``None``/``False`` for none.
            t0: start time, s.
            max_step, min_step, first_step: step-size bounds and the first
                step (s); by default unbounded, 0 and chosen automatically. A
                step that would have to fall below ``min_step`` ends the run
                with status ``"step_underflow"``.
            max_steps: budget of accepted steps (status ``"max_steps_exceeded"``).
            fixed_step: a fixed step size (s) without error control, for
                convergence studies.

        Returns:
            A :class:`Simulation`.

        Raises:
            InputError, ClosureError, DeadPointError: an invalid initial
                state (non-finite, out of the assembly domain, at a dead point).
            OptionError: an invalid option or limit name, or an unknown
                profile name.
            TypeError: ``tau`` is neither callable nor a profile name, or
                returns something that is not 3 numbers.
        """
        q0 = as_real_array(q0, "q0")
        qd0 = as_real_array(qd0, "qd0")
        for name, a in (("q0", q0), ("qd0", qd0)):
            if a.shape != (3,):
                raise InputError(f"{name} must have shape (3,), got {a.shape}")
        if terminal is None or terminal is False:
            names: List[str] = []
        elif terminal is True:
            names = list(STROKE_LIMITS)
        elif isinstance(terminal, str):
            names = [terminal]
        else:
            names = list(terminal)
        atol_list = [float(x) for x in np.atleast_1d(as_real_array(atol, "atol"))]
        te = None
        if t_eval is not None:
            te_arr = as_real_array(t_eval, "t_eval")
            if te_arr.ndim != 1:
                raise InputError(f"t_eval must be a 1-D array of times, got shape {te_arr.shape}")
            te = te_arr.tolist()
        raw = self._native.simulate(
            q0,
            qd0,
            (float(t0), float(t_end)),
            tau,
            rtol=float(rtol),
            atol=atol_list,
            t_eval=te,
            terminal=names,
            max_step=float(max_step),
            min_step=float(min_step),
            first_step=None if first_step is None else float(first_step),
            max_steps=int(max_steps),
            fixed_step=None if fixed_step is None else float(fixed_step),
        )
        return Simulation(raw)


def _arm_from_params(params: Dict[str, Any]) -> Arm:
    return Arm(**params)


_DEFAULT_PARAMS: Dict[str, Union[float, str]] = _native.Arm().params()
