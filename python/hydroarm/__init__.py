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
import os
from typing import Any, Dict, List, Optional, Union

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


def _arm_from_params(params: Dict[str, Any]) -> Arm:
    return Arm(**params)


_DEFAULT_PARAMS: Dict[str, Union[float, str]] = _native.Arm().params()
