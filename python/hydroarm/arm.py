"""The class :class:`Arm`: one hydraulic arm, built once, immutable and thread-safe.

Every number is computed by the native core; this module checks shapes,
names the entries of results and builds dicts. Shapes are the arm's own:
``n`` active coordinates (:attr:`Arm.n`: the slew angle if the arm slews,
then one stroke per cylinder), ``nz`` dependent coordinates
(:attr:`Arm.dependent_names`), one transmission angle per triangle
(:attr:`Arm.triangle_names`).
"""

from __future__ import annotations

import errno
import json
import os
import warnings
from typing import Any, Callable, Dict, Iterable, List, Optional, Union

import numpy as np

from . import _native
from ._convert import as_real_array, as_scalars, as_state, as_states, batch_result, description_json
from ._native import InputError, OptionError, ParameterError
from .simulation import Simulation, ValveSimulation

__all__ = ["Arm", "FORCE_PROFILES", "ERRORS"]

PathLike = Union[str, "os.PathLike[str]"]

#: Built-in force profiles of :meth:`Arm.simulate`: ``"paper"`` (the paper's
#: forces, :data:`hydroarm.paper.FORCE_PROFILE`; an arm with the paper's
#: coordinates only), ``"zero"``, ``"hold"`` (the gravity forces at q0,
#: constant).
FORCE_PROFILES: "tuple[str, ...]" = tuple(_native.Arm.force_profiles())

#: The default of every ``errors``. ``errors is _RAISE`` (the default, or
#: the literal ``"raise"``, which Python interns) lets a real-time method try
#: its native single-state call first (``_native.Arm.*_one``): one state
#: that succeeds is answered there, without the conversions below; any
#: other input, and every failure, takes the general path, so errors and
#: messages are the general path's. An equal string that is not this object
#: takes the general path alone, with the same result.
_RAISE = "raise"

#: The values of every batch method's ``errors``: ``"raise"`` (the default)
#: raises the error of the lowest failing state; ``"nan"`` fills a failing
#: state's rows with NaN and returns ``(result, status)``, ``status`` the
#: name of each state's error class (``""`` where it succeeded).
ERRORS: "tuple[str, str]" = ("raise", "nan")


def _rebuild(text: str, params: Optional[Dict[str, Any]]) -> "Arm":
    """Unpickles an arm: from its flat parameters where it has them (so they
    are kept), else from its description."""
    if params is not None:
        from . import paper

        return paper.arm(**params)
    return Arm._wrap(_native.Arm.from_json(text))


class Arm:
    """A hydraulic arm of the class of docs/model.md, immutable and thread-safe.

    ``Arm()`` is the paper's arm (the ``"my-hoan-2019"`` preset). Any arm
    comes from a description: :meth:`preset`, :meth:`from_file`,
    :meth:`from_dict`; the paper's arm with other flat parameters from
    :func:`hydroarm.paper.arm` (``Arm(**flat)`` still builds it, with a
    ``DeprecationWarning``).

    States: ``q`` has the arm's ``n`` entries (:attr:`coordinate_names`):
    the slew angle (rad) if the arm slews, then each cylinder's stroke (m).
    Every per-state method takes one state, shape ``(n,)`` per argument, or
    a batch, shape ``(N, n)``, and then returns arrays with a leading ``N``
    axis; a ``(n,)`` argument next to batched ones is used for every row.
    Batches run without the GIL; a large one (4096 states or more) on the
    module's pool of worker threads, shared by every call and every Python
    thread, one per core this process may use (``RAYON_NUM_THREADS`` sets
    another number before the first large batch), with the same result to
    the bit for any number. One state of :meth:`inverse_dynamics`,
    :meth:`forward_dynamics`, :meth:`gravity`, :meth:`coriolis`,
    :meth:`mass_matrix`, :meth:`fk`, :meth:`jacobian` or
    :meth:`ee_velocity`, as ``(n,)`` float64 arrays or lists of numbers, is
    read and computed in one native call that keeps the GIL (under a
    microsecond).
    If a state of a batch fails, the call raises the error of the failing
    state with the lowest index; its message starts with ``state {i}:`` and
    the exception's ``index`` is ``i``. With ``errors="nan"`` a failing
    state's rows are NaN instead and the call returns ``(result, status)``,
    ``status`` ``()`` or ``(N,)``: the name of each state's error class
    (e.g. ``"ClosureError"``), ``""`` where it succeeded (:data:`ERRORS`).

    Raises:
        ParameterError, TypeError: (deprecated flat parameters) as
            :func:`hydroarm.paper.arm`.
    """

    __slots__ = ("_native", "_n", "_cache")

    def __init__(self, **params: Any) -> None:
        from . import paper

        if params:
            shown = ", ".join(f"{k}={v!r}" for k, v in params.items())
            warnings.warn(
                f"hydroarm.Arm({shown}) is deprecated: use hydroarm.paper.arm({shown})",
                DeprecationWarning,
                stacklevel=2,
            )
        self._set(paper.arm(**params)._native)

    def _set(self, native: _native.Arm) -> None:
        self._native = native
        self._n: int = native.n()
        self._cache: Dict[str, Any] = {}

    @classmethod
    def _wrap(cls, native: _native.Arm) -> "Arm":
        arm = cls.__new__(cls)
        arm._set(native)
        return arm

    # ---- building arms --------------------------------------------------

    @classmethod
    def preset(cls, name: str) -> "Arm":
        """A preset arm by name (:data:`hydroarm.PRESETS`).

        ``Arm.preset("my-hoan-2019") == Arm()``.

        Raises:
            ParameterError: an unknown name (the message lists the presets).
        """
        return cls._wrap(_native.Arm.preset(name))

    @classmethod
    def from_file(cls, path: PathLike) -> "Arm":
        """Loads an arm from a file, ``.toml`` or ``.json`` by extension.

        The file is an arm description (it has ``links``; see
        :attr:`description`) or the paper's flat parameters (a name left out
        takes the paper's value).

        Raises:
            FileNotFoundError: no such file.
            ParameterFileError: unknown extension, unreadable or malformed
                file, unknown field.
            ParameterError: a value that breaks a rule of the model; its
                ``name`` is the field's path (e.g. ``links[1].cylinder.from``).
        """
        path = os.fspath(path)
        if not os.path.exists(path):
            raise FileNotFoundError(errno.ENOENT, os.strerror(errno.ENOENT), path)
        return cls._wrap(_native.Arm.load(path))

    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> "Arm":
        """An arm from a description as a dict (the structure of a TOML description file).

        ``Arm.from_dict(arm.description) == arm`` for every arm. A dict of
        the paper's flat parameters (no ``links``) is accepted too.

        Raises:
            ParameterFileError: an unknown or missing field, or a value of
                the wrong type.
            ParameterError: a value that breaks a rule of the model; its
                ``name`` is the field's path.
            TypeError: ``d`` is not a dict, or holds something other than
                numbers, strings, lists and dicts.
        """
        return cls._wrap(_native.Arm.from_json(description_json(d)))

    @classmethod
    def from_toml(cls, text: str) -> "Arm":
        """An arm from TOML text: a description or flat parameters (as :meth:`from_file`)."""
        return cls._wrap(_native.Arm.from_toml(text))

    @classmethod
    def from_json(cls, text: str) -> "Arm":
        """An arm from JSON text: a description or flat parameters (as :meth:`from_file`)."""
        return cls._wrap(_native.Arm.from_json(text))

    def to_file(self, path: PathLike, *, as_description: bool = False) -> None:
        """Saves the arm to ``path``, TOML or JSON by its extension.

        An arm of the paper's flat parameters (:attr:`params` not ``None``)
        is saved as a flat parameter file, as before descriptions existed;
        any other arm, or any arm with ``as_description=True``, as its
        description. ``Arm.from_file(path) == arm`` afterwards, and a flat
        file keeps :attr:`params`.

        Raises:
            ParameterFileError: unknown extension or the file cannot be written.
        """
        from . import paper

        if self.params is not None and not as_description:
            paper.to_file(self, path)
        else:
            self._native.save(os.fspath(path))

    def to_toml(self, *, as_description: bool = False) -> str:
        """The arm as TOML text: its flat parameters where it has them (unless
        ``as_description``), else its description (see :meth:`to_file`)."""
        from . import paper

        if self.params is not None and not as_description:
            return paper.to_toml(self)
        return self._native.to_toml()

    def to_json(self, *, as_description: bool = False) -> str:
        """The arm as JSON text: its flat parameters where it has them (unless
        ``as_description``), else its description (see :meth:`to_file`)."""
        from . import paper

        if self.params is not None and not as_description:
            return paper.to_json(self)
        return self._native.to_json()

    @property
    def description(self) -> Dict[str, Any]:
        """The arm's validated description as a new dict, as given (the
        structure of a TOML description file: ``name``, ``tool``, ``slew``,
        ``base``, ``links``, ``payload``, …; lengths m, masses kg,
        inertias kg·m², angles rad). Optional fields at their defaults are
        left out. ``Arm.from_dict(arm.description) == arm``."""
        return json.loads(self._native.to_json())

    @property
    def params(self) -> Optional[Dict[str, Union[float, str]]]:
        """The paper's flat parameters by name (a new dict), for an arm built
        from them; ``None`` for any other arm: :func:`hydroarm.paper.params`."""
        from . import paper

        return paper.params(self)

    def replace(self, **params: Any) -> "Arm":
        """Deprecated: :func:`hydroarm.paper.replace` (``paper.replace(arm, **flat)``),
        which this calls after a ``DeprecationWarning``."""
        from . import paper

        warnings.warn(
            "Arm.replace(**flat) is deprecated: use hydroarm.paper.replace(arm, **flat)",
            DeprecationWarning,
            stacklevel=2,
        )
        return paper.replace(self, **params)

    def with_payload(self, mass: float, inertia: Optional[Dict[str, float]] = None) -> "Arm":
        """A new arm with a payload at the tool point (replacing any payload).

        Args:
            mass: payload mass, kg (≥ 0).
            inertia: the payload's inertia about the tool point in the tool
                link's axes, kg·m², as the description's
                ``{"zz": …, "xx": …, "yy": …, "xy": …}`` (``zz`` required;
                ``xx`` defaults to 0, ``yy`` to ``zz``, ``xy`` to 0); by
                default none (a point mass).

        Returns:
            The new arm; its :attr:`params` is ``None`` (a payload is not a
            flat parameter).

        Raises:
            ParameterError: a negative or non-finite mass, an inertia that is
                not a rigid body's, an unknown key of ``inertia``.
        """
        if inertia is None:
            return Arm._wrap(self._native.with_payload(float(mass)))
        keys = ("zz", "xx", "yy", "xy")
        unknown = [k for k in inertia if k not in keys]
        if unknown or "zz" not in inertia:
            err = ParameterError(
                f"payload.inertia = {inertia!r} is invalid: its keys are zz (required), xx, yy, xy"
            )
            err.name, err.value = "payload.inertia", repr(inertia)
            raise err
        opt = lambda k: None if inertia.get(k) is None else float(inertia[k])  # noqa: E731
        return Arm._wrap(
            self._native.with_payload(
                float(mass), float(inertia["zz"]), opt("xx"), opt("yy"), float(inertia.get("xy", 0.0))
            )
        )

    # ---- what the arm is ------------------------------------------------

    def _cached(self, key: str, make: Callable[[], Any]) -> Any:
        try:
            return self._cache[key]
        except KeyError:
            value = self._cache[key] = make()
            return value

    @property
    def name(self) -> str:
        """The description's name (e.g. ``"compact-excavator"``)."""
        return self._native.name()

    @property
    def n(self) -> int:
        """n, the number of active coordinates (one stroke per cylinder, plus the slew angle if the arm slews)."""
        return self._n

    @property
    def links(self) -> int:
        """K, the number of links (and cylinders, and loops)."""
        return self._native.links()

    @property
    def slews(self) -> bool:
        """Whether the arm slews (q then starts with the slew angle, rad)."""
        return self._native.slews()

    @property
    def warnings(self) -> List[str]:
        """What validation warned about, as ``"field: message"`` (e.g. a stroke
        range that reaches past where its loop closes, in a description that
        allows it: the paper's arm has one)."""
        return self._native.warnings()

    @property
    def coordinate_names(self) -> "tuple[str, ...]":
        """The names of q's n entries, e.g. ``("theta1", "d4", "d7")`` for the paper's arm."""
        return self._cached("coordinate_names", lambda: tuple(self._native.coordinate_names()))

    @property
    def limit_names(self) -> "tuple[str, ...]":
        """The names of the limits, in a simulation's event order (the slew's
        ``{name}_min``, ``{name}_max`` (if it slews), each stroke's
        ``{coordinate}_min``, ``{coordinate}_max``, then each loop's
        ``{loop}_dead_point``)."""
        return self._cached("limit_names", lambda: tuple(self._native.limit_names()))

    @property
    def stroke_limit_names(self) -> "tuple[str, ...]":
        """The slew and stroke limits (:attr:`limit_names` without the dead
        points): the limits ``simulate(terminal=...)`` can make terminal."""
        return self.limit_names[: len(self.limit_names) - self.links]

    @property
    def point_names(self) -> "tuple[str, ...]":
        """The names of the points of :meth:`points`, in its order (base
        first, then link by link; within a frame alphabetical)."""
        return self._cached("point_names", lambda: tuple(self._native.point_names()))

    @property
    def loop_names(self) -> "tuple[str, ...]":
        """The names of the loops, link order (loop k drives link k)."""
        return self._cached("loop_names", lambda: tuple(self._native.loop_names()))

    @property
    def link_names(self) -> "tuple[str, ...]":
        """The names of the links, base out."""
        return self._cached("link_names", lambda: tuple(self._native.link_names()))

    @property
    def cylinder_names(self) -> "tuple[str, ...]":
        """The names of the cylinders, link order."""
        return self._cached("cylinder_names", lambda: tuple(self._native.cylinder_names()))

    @property
    def pin_names(self) -> "tuple[str, ...]":
        """The names of the loops' pins, in the order the core computes their
        forces: per direct loop the rod's and the barrel's pin; per four-bar
        the coupler pin, the barrel's pin, the linkage pin and the rocker
        pivot. A point that is a pin of two loops appears twice."""
        return self._cached("pin_names", lambda: tuple(self._native.pin_names()))

    @property
    def triangle_names(self) -> "tuple[str, ...]":
        """The names of the triangles, the entries of :meth:`transmission_angles`:
        each loop's name, and ``{loop}_coupler`` after a four-bar's."""
        return self._cached("triangle_names", lambda: tuple(self._native.triangle_names()))

    @property
    def dependent_names(self) -> "tuple[str, ...]":
        """The names of z's entries (:meth:`closure`): per loop
        ``{loop}.joint``, ``{loop}.cylinder`` and, for a four-bar,
        ``{loop}.rocker``, ``{loop}.coupler``."""
        return self._cached("dependent_names", lambda: tuple(self._native.dependent_names()))

    @property
    def tool_name(self) -> str:
        """The name of the tool point (end effector), the point :meth:`fk` returns."""
        return self._native.tool_name()

    @property
    def coordinate_limits(self) -> np.ndarray:
        """``(n, 2)``: the (lower, upper) limit of each coordinate of q: the
        slew's (rad; ±inf where unlimited), each stroke's travel (m)."""
        return np.array(self._native.coordinate_limits(), dtype=np.float64).reshape(self._n, 2)

    @property
    def assembly_domain(self) -> np.ndarray:
        """``(K, 2)``: the stroke interval (m) over which each loop can close
        at all, the other strokes at mid-travel; near both ends the loop is at
        a dead point."""
        return np.array(self._native.assembly_domain(), dtype=np.float64).reshape(self.links, 2)

    def _pin_keys(self) -> "tuple[str, ...]":
        """Keys of :meth:`pin_forces`: the pin names, with ``{loop}.{pin}``
        for a point that is a pin of several loops."""

        def make() -> "tuple[str, ...]":
            names = self.pin_names
            per_loop = [4 if link.get("linkage") else 2 for link in self.description["links"]]
            loops = [lp for lp, k in zip(self.loop_names, per_loop) for _ in range(k)]
            return tuple(
                f"{lp}.{p}" if names.count(p) > 1 else p for p, lp in zip(names, loops)
            )

        return self._cached("pin_keys", make)

    # ---- identity ---------------------------------------------------------

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Arm):
            return NotImplemented
        return self._native == other._native

    def __hash__(self) -> int:
        return hash(self._cached("json", self._native.to_json))

    def __repr__(self) -> str:
        """One line: the name, q with units, the tool point and the hydraulics (:meth:`summary` in full)."""
        coords = ", ".join(f"{name} [{unit}]" for name, unit in zip(self.coordinate_names, self._units()))
        hyd = "hydraulics" if self.has_hydraulics else "no hydraulics"
        return f"<hydroarm.Arm {self.name!r}: n = {self._n} ({coords}), tool {self.tool_name}, {hyd}>"

    def _units(self) -> "tuple[str, ...]":
        return tuple("rad" if (self.slews and i == 0) else "m" for i in range(self._n))

    def summary(self) -> str:
        """A few lines on the arm: its name, each coordinate of q with its unit
        and limits, its tool point, whether it has hydraulic data (and each
        cylinder's relief pressure), and whether it is the paper's arm of flat
        parameters (with those that differ from the paper's)."""
        from . import paper

        lines = [f"hydroarm.Arm {self.name!r}: n = {self._n}, {self.links} links, tool point {self.tool_name!r}"]
        for name, unit, (lo, hi) in zip(self.coordinate_names, self._units(), self.coordinate_limits):
            lines.append(f"  {name:<16} [{lo:.6g}, {hi:.6g}] {unit}")
        if self.has_hydraulics:
            reliefs = ", ".join(f"{c} {p * 1e-6:.4g} MPa" for c, p in zip(self.cylinder_names, self.relief_pressures))
            lines.append(f"  hydraulics: yes (relief: {reliefs})")
        else:
            lines.append("  hydraulics: no")
        flat = self.params
        if flat is not None:
            changed = [f"{k}={v!r}" for k, v in flat.items() if paper.DEFAULTS.get(k) != v]
            lines.append(f"  the paper's flat parameters: hydroarm.paper.arm({', '.join(changed)})")
        return "\n".join(lines)

    def __reduce__(self) -> Any:
        return (_rebuild, (self._native.to_json(), self.params))

    # ---- kinematics -------------------------------------------------------

    def _q(self, x: Any, name: str) -> np.ndarray:
        return as_states(x, name, self._n)

    def closure(self, q: Any, *, errors: str = "raise") -> np.ndarray:
        """The dependent angles z (rad, each in (−π, π]) that close the loops at q.

        Per loop (:attr:`dependent_names`): the joint angle of link k
        relative to link k−1 and the cylinder's angle relative to link k−1;
        a four-bar adds the rocker's and the coupler's. The paper's arm:
        ``z = (theta2, theta3, theta5, theta6)``.

        Args:
            q: ``(n,)`` or ``(N, n)``: slew angle (rad, if the arm slews) and
                strokes (m).

        Returns:
            ``(nz,)`` or ``(N, nz)``. Defined at a dead point too.

        Raises:
            ClosureError: a stroke outside its loop's assembly domain.
            InputError: NaN or infinite ``q``, or a wrong shape.
        """
        return batch_result(self._native.closure(self._q(q, "q"), errors), errors)

    def transmission_angles(self, q: Any, *, errors: str = "raise") -> np.ndarray:
        """Transmission angles μ (rad, in (−π, π]), one per triangle (:attr:`triangle_names`).

        A loop is at a dead point where ``|sin mu|`` of one of its triangles
        is below the dead-point margin.

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            ``(ntri,)`` or ``(N, ntri)``; the paper's arm: ``(mu1, mu2)``.
        """
        return batch_result(self._native.transmission_angles(self._q(q, "q"), errors), errors)

    def fk(self, q: Any, *, errors: str = "raise") -> np.ndarray:
        """The tool point E = (x, y, z) in m (forward kinematics).

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            ``(3,)`` or ``(N, 3)``.

        Raises:
            ClosureError: a stroke outside its loop's assembly domain.
        """
        if errors is _RAISE:
            r = self._native.fk_one(q)
            if r is not None:
                return r
        return batch_result(self._native.fk(self._q(q, "q"), errors), errors)

    def tool_pitch(self, q: Any, *, errors: str = "raise") -> Any:
        """The tool's pitch: the angle of the last link's x axis above the horizontal, rad in (−π, π].

        For an excavator, the bucket angle; the angle :meth:`ik` takes as
        ``pitch``.

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            a float for one state, ``(N,)`` for a batch.
        """
        return batch_result(
            self._native.tool_pitch(self._q(q, "q"), errors), errors, lambda p: float(p) if p.ndim == 0 else p
        )

    def pose(self, q: Any, *, errors: str = "raise") -> np.ndarray:
        """The tool pose ``H0E`` (homogeneous transform, paper eq. (1)).

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            ``(4, 4)`` or ``(N, 4, 4)``: rotation columns ``x_E`` (the last
            link's x axis), ``y_E`` (its in-plane normal), ``z_E`` (the arm
            plane's normal) and translation ``E`` in m.
        """
        return batch_result(self._native.pose(self._q(q, "q"), errors), errors)

    def points(self, q: Any, *, errors: str = "raise") -> Any:
        """Every named point of the arm in world coordinates, m.

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            dict name → ``(3,)`` or ``(N, 3)``, in the order of :attr:`point_names`.
        """
        return batch_result(
            self._native.points(self._q(q, "q"), errors),
            errors,
            lambda pts: {name: pts[..., i, :] for i, name in enumerate(self.point_names)},
        )

    def jacobian(self, q: Any, *, errors: str = "raise") -> np.ndarray:
        """The tool point's Jacobian ``J = dE/dq``.

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            ``(3, n)`` or ``(N, 3, n)``: row = x, y, z of E; column = a
            coordinate of q (m/rad for the slew, m/m for a stroke).

        Raises:
            DeadPointError: a loop inside its dead-point margin.
        """
        if errors is _RAISE:
            r = self._native.jacobian_one(q)
            if r is not None:
                return r
        return batch_result(self._native.jacobian(self._q(q, "q"), errors), errors)

    def jacobian_dot(self, q: Any, qd: Any, *, errors: str = "raise") -> np.ndarray:
        """The Jacobian's time derivative ``dJ/dt`` along ``qd``, so that ``Ë = J q̈ + J̇ q̇``.

        Args:
            q: ``(n,)`` or ``(N, n)``.
            qd: ``(n,)`` or ``(N, n)``: rad/s, m/s.

        Returns:
            ``(3, n)`` or ``(N, 3, n)``.
        """
        return batch_result(self._native.jacobian_dot(self._q(q, "q"), self._q(qd, "qd"), errors), errors)

    def pitch_jacobian(self, q: Any, *, errors: str = "raise") -> np.ndarray:
        """``J_p = ∂pitch/∂q``: the tool pitch's row of the task-space Jacobian
        (rad per rad of slew, rad per m of stroke; its slew entry is 0).

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            ``(n,)`` or ``(N, n)``.
        """
        return batch_result(self._native.pitch_jacobian(self._q(q, "q"), errors), errors)

    def pitch_jacobian_dot(self, q: Any, qd: Any, *, errors: str = "raise") -> np.ndarray:
        """``J̇_p`` along ``qd``, so that the pitch's acceleration is ``J_p q̈ + J̇_p q̇``.

        Args:
            q: ``(n,)`` or ``(N, n)``.
            qd: ``(n,)`` or ``(N, n)``: rad/s, m/s.

        Returns:
            ``(n,)`` or ``(N, n)``.
        """
        return batch_result(self._native.pitch_jacobian_dot(self._q(q, "q"), self._q(qd, "qd"), errors), errors)

    def ee_velocity(self, q: Any, qd: Any, *, errors: str = "raise") -> np.ndarray:
        """The tool point's velocity ``Ė = J q̇`` in m/s.

        Args:
            q: ``(n,)`` or ``(N, n)``.
            qd: ``(n,)`` or ``(N, n)``: rad/s, m/s.

        Returns:
            ``(3,)`` or ``(N, 3)``.

        Raises:
            DeadPointError: a loop inside its dead-point margin.
        """
        if errors is _RAISE:
            r = self._native.ee_velocity_one(q, qd)
            if r is not None:
                return r
        return batch_result(self._native.ee_velocity(self._q(q, "q"), self._q(qd, "qd"), errors), errors)

    def ee_acceleration(self, q: Any, qd: Any, qdd: Any, *, errors: str = "raise") -> np.ndarray:
        """The tool point's acceleration ``Ë = J q̈ + J̇ q̇`` in m/s².

        Args:
            q, qd, qdd: ``(n,)`` or ``(N, n)`` each; ``qdd`` in rad/s², m/s².

        Returns:
            ``(3,)`` or ``(N, 3)``.
        """
        return batch_result(self._native.ee_acceleration(self._q(q, "q"), self._q(qd, "qd"), self._q(qdd, "qdd"), errors), errors)

    # ---- inverse kinematics -----------------------------------------------

    def _pitch(self, pitch: Any) -> Optional[np.ndarray]:
        return None if pitch is None else as_scalars(pitch, "pitch")

    def ik(self, target: Any, pitch: Any = None, *, errors: str = "raise") -> Any:
        """Every inverse-kinematics solution q that puts the tool point at ``target``.

        Both sides of the slew axis, both elbows and every linkage branch are
        tried; a solution is kept only in the configured assembly modes and
        inside the stroke and slew limits, its slew angle the one inside the
        limits nearest 0. In closed form for one or two links, and for three
        links with ``pitch``; a chain with no closed form (three links
        without a pitch, more links) is solved by damped least squares from
        mid-travel, which finds one solution.

        Args:
            target: ``E = (x, y, z)`` in m, ``(3,)``, or ``(N, 3)`` targets.
            pitch: the tool's pitch (rad, :meth:`tool_pitch`) for arms of
                three or more links: a number, or ``(N,)`` with ``(N, 3)``
                targets; ``None`` to leave it free.

        Returns:
            ``(k, n)`` with ``k >= 1`` rows q (each ``(n,)``) for one target;
            for ``(N, 3)`` targets a list of ``N`` such arrays.

        Raises:
            ReachError: no solution; its ``reason`` attribute (and the
                message) says why (:data:`hydroarm.errors.REACH_REASONS`).
            OptionError: a pitch for an arm of one or two links (their
                pitch is fixed by the point).
            InputError: NaN or infinite target or pitch, or a wrong shape.
        """
        n = self._n

        def unpack(row: np.ndarray) -> np.ndarray:
            # a failed target (errors="nan") has no solutions: k is NaN
            k = 0 if np.isnan(row[0]) else int(row[0])
            return row[1:].reshape(-1, n)[:k].copy()

        def unpack_all(packed: np.ndarray) -> Any:
            return unpack(packed) if packed.ndim == 1 else [unpack(row) for row in packed]

        packed = self._native.ik(as_states(target, "target", 3), self._pitch(pitch), errors)
        return batch_result(packed, errors, unpack_all)

    def ik_near(self, target: Any, q_prev: Any, pitch: Any = None, *, errors: str = "raise") -> np.ndarray:
        """The inverse-kinematics solution for ``target`` nearest the configuration ``q_prev``.

        Nearest in the Euclidean distance of q (rad² + m²) with the slew
        angle compared modulo 2π; its slew angle is the representative inside
        the limits nearest ``q_prev``'s, so a path that winds on does not jump
        by 2π. On the slew axis (where the slew angle is undetermined)
        ``q_prev``'s is kept. Damped least squares (chains with no closed
        form) starts from ``q_prev``.

        Args:
            target: ``(3,)`` or ``(N, 3)``: E in m.
            q_prev: ``(n,)`` or ``(N, n)``.
            pitch: as :meth:`ik`: a number or ``(N,)``, or ``None``.

        Returns:
            ``(n,)`` or ``(N, n)``.

        Raises:
            ReachError: no solution (see :meth:`ik`).
        """
        return batch_result(self._native.ik_near(as_states(target, "target", 3), self._q(q_prev, "q_prev"), self._pitch(pitch), errors), errors)

    def ik_path(self, targets: Any, q0: Optional[Any] = None, pitches: Optional[Any] = None) -> np.ndarray:
        """Inverse kinematics along a path of tool-point targets, following one branch.

        The first point is solved by :meth:`ik_near` from ``q0``, or without
        ``q0`` by :meth:`ik` taking the solution with the smallest ``|slew
        angle|``; every later point by :meth:`ik_near` from the one before.
        Sequential by nature (each point continues the last), run without
        the GIL.

        Args:
            targets: ``(N, 3)``: E in m at each point of the path.
            q0: ``(n,)``, optional: the configuration to continue from.
            pitches: ``(N,)``, optional: the tool's pitch (rad) at each point
                (arms of three or more links).

        Returns:
            ``(N, n)``: q per point.

        Raises:
            ReachError: a point has no solution; the message starts with
                ``point {i}:`` and the exception's ``index`` is ``i``.
        """
        t = as_real_array(targets, "targets")
        if t.ndim != 2 or t.shape[1] != 3:
            raise InputError(f"targets must have shape (N, 3): a path of points, got {t.shape}")
        q = None if q0 is None else as_state(q0, "q0", self._n)
        p = None
        if pitches is not None:
            p = as_real_array(pitches, "pitches")
            if p.shape != (len(t),):
                raise InputError(f"pitches must have shape ({len(t)},), one per target, got {p.shape}")
        return self._native.ik_path(t, q, p)

    # ---- dynamics ---------------------------------------------------------

    def inverse_dynamics(self, q: Any, qd: Any, qdd: Any, *, errors: str = "raise") -> np.ndarray:
        """The actuator forces τq that give the motion: ``M̄ q̈ + C̄ q̇ + Ḡ`` (paper eq. (22)).

        τq has one entry per coordinate: the slew torque (N·m), each
        cylinder's force (N, positive extends the stroke).

        Args:
            q: ``(n,)`` or ``(N, n)``: rad, m.
            qd: ``(n,)`` or ``(N, n)``: rad/s, m/s.
            qdd: ``(n,)`` or ``(N, n)``: rad/s², m/s².

        Returns:
            ``(n,)`` or ``(N, n)``.

        Raises:
            ClosureError: a stroke outside its loop's assembly domain.
            DeadPointError: a loop inside its dead-point margin.
            InputError: NaN or infinite input, or a wrong shape.
            SolverError: a result that overflows.
        """
        if errors is _RAISE:
            r = self._native.inverse_dynamics_one(q, qd, qdd)
            if r is not None:
                return r
        return batch_result(self._native.inverse_dynamics(self._q(q, "q"), self._q(qd, "qd"), self._q(qdd, "qdd"), errors), errors)

    def forward_dynamics(self, q: Any, qd: Any, tau: Any, *, errors: str = "raise") -> np.ndarray:
        """The accelerations q̈ (rad/s², m/s²) under the actuator forces ``tau``.

        Solves ``M̄ q̈ = tau − C̄ q̇ − Ḡ`` (paper eq. (22)).

        Args:
            q: ``(n,)`` or ``(N, n)``.
            qd: ``(n,)`` or ``(N, n)``.
            tau: ``(n,)`` or ``(N, n)``: N·m for the slew, N per cylinder.

        Returns:
            ``(n,)`` or ``(N, n)``.

        Raises:
            DeadPointError, ClosureError, InputError: as :meth:`inverse_dynamics`.
            SolverError: ``M̄`` is not positive definite.
        """
        if errors is _RAISE:
            r = self._native.forward_dynamics_one(q, qd, tau)
            if r is not None:
                return r
        return batch_result(self._native.forward_dynamics(self._q(q, "q"), self._q(qd, "qd"), self._q(tau, "tau"), errors), errors)

    def constraint_forces(self, q: Any, qd: Any, qdd: Any, *, errors: str = "raise") -> np.ndarray:
        """Loop-closure multipliers λ (N) of ``M s̈ + C ṡ + g + Φsᵀ λ = τ`` for the motion.

        Per loop, in link k−1's axes: two for a direct loop (the cut at the
        rod's pin), four for a four-bar (the cuts at the linkage pin and at
        the coupler pin). The paper's arm: ``(lambda1, lambda2)`` of loop 1
        in the arm plane's (ρ, h) axes, ``(lambda3, lambda4)`` of loop 2 in
        the boom's (along, across) axes. Up to sign, the pins' forces.

        Args:
            q, qd, qdd: ``(n,)`` or ``(N, n)`` each, as :meth:`inverse_dynamics`.

        Returns:
            ``(nz,)`` or ``(N, nz)``.
        """
        return batch_result(self._native.constraint_forces(self._q(q, "q"), self._q(qd, "qd"), self._q(qdd, "qdd"), errors), errors)

    def pin_forces(self, q: Any, qd: Any, qdd: Any, *, errors: str = "raise") -> Any:
        """The forces (N, world axes) at every pin of every loop for the motion.

        Per direct loop: at the rod's pin the force on the driven link, at
        the barrel's pin the force on the link that carries it. Per
        four-bar: at the coupler pin the force on the driven link, at the
        barrel's pin the force on its link, at the linkage pin the force the
        cylinder's rod exerts on the rocker, at the rocker pivot the force on
        the link that carries it. The paper's arm: ``"C"`` (on the boom, by
        cylinder 1), ``"A"``, ``"G"`` (on the arm, by cylinder 2), ``"H"``.

        Args:
            q, qd, qdd: ``(n,)`` or ``(N, n)`` each, as :meth:`inverse_dynamics`.

        Returns:
            dict pin name (:attr:`pin_names`; ``{loop}.{pin}`` for a point
            that is a pin of several loops) → ``(3,)`` or ``(N, 3)``.
        """
        return batch_result(
            self._native.pin_forces(self._q(q, "q"), self._q(qd, "qd"), self._q(qdd, "qdd"), errors),
            errors,
            lambda f: {key: f[..., i, :] for i, key in enumerate(self._pin_keys())},
        )

    def mass_matrix(self, q: Any, *, errors: str = "raise") -> np.ndarray:
        """The projected mass matrix ``M̄ = Rᵀ M R`` of paper eq. (22), symmetric positive definite.

        Units by entry: kg·m² (slew row and column), kg (the strokes' block);
        the slew decouples (M̄ is block-diagonal).

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            ``(n, n)`` or ``(N, n, n)``.

        Raises:
            DeadPointError: a loop inside its dead-point margin.
        """
        if errors is _RAISE:
            r = self._native.mass_matrix_one(q)
            if r is not None:
                return r
        return batch_result(self._native.mass_matrix(self._q(q, "q"), errors), errors)

    def coriolis(self, q: Any, qd: Any, *, errors: str = "raise") -> np.ndarray:
        """The velocity terms ``C̄ q̇`` of paper eq. (22) (N·m, N).

        Args:
            q, qd: ``(n,)`` or ``(N, n)`` each.

        Returns:
            ``(n,)`` or ``(N, n)``.
        """
        if errors is _RAISE:
            r = self._native.coriolis_one(q, qd)
            if r is not None:
                return r
        return batch_result(self._native.coriolis(self._q(q, "q"), self._q(qd, "qd"), errors), errors)

    def gravity(self, q: Any, *, errors: str = "raise") -> np.ndarray:
        """The gravity terms ``Ḡ = Rᵀ g(s)`` of paper eq. (22) (N·m, N): the forces that hold the arm still.

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            ``(n,)`` or ``(N, n)``.
        """
        if errors is _RAISE:
            r = self._native.gravity_one(q)
            if r is not None:
                return r
        return batch_result(self._native.gravity(self._q(q, "q"), errors), errors)

    def payload_derivative(self, q: Any, qd: Any, qdd: Any, *, errors: str = "raise") -> np.ndarray:
        """∂τ/∂m_p: the generalized forces one more kilogram of payload at the tool point needs
        (N·m/kg for the slew, N/kg per cylinder), ``Jᵀ (Ë + g ẑ)``.

        Inverse dynamics is affine in the payload mass (its inertia about the tool
        point fixed), so ``τ(m_p + Δm) = τ(m_p) + Δm · payload_derivative``
        exactly: for robust control and for identifying an unknown load.

        Args:
            q, qd, qdd: ``(n,)`` or ``(N, n)`` each.

        Returns:
            ``(n,)`` or ``(N, n)``.
        """
        return batch_result(self._native.payload_derivative(self._q(q, "q"), self._q(qd, "qd"), self._q(qdd, "qdd"), errors), errors)

    def _leading(self, args: "tuple[tuple[Any, str], ...]") -> "tuple[list[np.ndarray], tuple[int, ...]]":
        """States of any leading shape ``(..., n)`` as ``(N, n)`` batches (a
        ``(n,)`` one stays one state, used for every row) and the leading
        shape they broadcast to."""
        arrays = [as_real_array(x, name) for x, name in args]
        for a, (_, name) in zip(arrays, args):
            if a.ndim == 0 or a.shape[-1] != self._n:
                raise InputError(f"{name} must have shape (..., {self._n}), got {a.shape}")
        lead: "tuple[int, ...]" = ()
        try:
            lead = np.broadcast_shapes(*(a.shape[:-1] for a in arrays))
        except ValueError:
            shapes = ", ".join(f"{name} {a.shape}" for a, (_, name) in zip(arrays, args))
            raise InputError(f"leading shapes do not broadcast: {shapes}") from None
        out = [a if a.ndim == 1 else np.ascontiguousarray(np.broadcast_to(a, lead + a.shape[-1:]).reshape(-1, self._n)) for a in arrays]
        return out, lead

    def inertial_parameter_names(self) -> List[str]:
        """The names of the inertial parameters π (docs/model.md §12), the regressor's columns.

        Per body, loop by loop (``{link}``, ``{cylinder}.barrel``,
        ``{cylinder}.rod``, ``{loop}.rocker``, ``{loop}.coupler``): ``.m``
        (kg), ``.mcx``, ``.mcy`` (kg·m, the first moments in the body's frame),
        ``.izz_o`` (kg·m², about the frame's origin) and, for a slewing arm,
        ``.s0_o``, ``.sa_o``, ``.sb_o`` (kg·m², the slew's second moments about
        the origin); a slewing arm ends with ``base.slew_moment`` (kg·m²).

        Returns:
            P names, the order of :meth:`inertial_parameters` and of the regressor's columns.
        """
        return list(self._native.inertial_parameter_names())

    def inertial_parameters(self) -> "tuple[List[str], np.ndarray]":
        """The arm's own inertial parameters π about each body's frame origin (docs/model.md §12).

        Returns:
            ``(names, values)``: :meth:`inertial_parameter_names` and a
            ``(P,)`` array, so that ``τ = Y π`` (:meth:`regressor`).
        """
        return self.inertial_parameter_names(), self._native.inertial_parameters()

    def _broadcast(self, call: Any, args: "tuple[tuple[Any, str], ...]", make: Any, errors: str) -> Any:
        """A native batch call over states of any leading shape: the inputs
        flattened to ``(N, n)`` (``_leading``), ``call(*arrays)``'s values
        turned by ``make(values, lead)``, the status of ``errors="nan"``
        shaped as the leading shape."""
        arrays, lead = self._leading(args)
        result = batch_result(call(*arrays), errors, lambda values: make(values, lead))
        if errors == "nan":
            values, status = result
            return values, np.asarray(status).reshape(lead)
        return result

    def _packed_derivatives(self, native: Any, args: "tuple[tuple[Any, str], ...]", keys: "tuple[str, str, str, str]", errors: str) -> Any:
        """A native derivatives call over states of any leading shape, its
        packed ``(..., n, 1 + 3n)`` rows split into a dict of arrays."""
        n = self._n

        def split(a: np.ndarray, lead: "tuple[int, ...]") -> Dict[str, np.ndarray]:
            a = a.reshape(lead + (n, 1 + 3 * n))
            return {
                keys[0]: a[..., 0].copy(),
                keys[1]: a[..., 1 : 1 + n].copy(),
                keys[2]: a[..., 1 + n : 1 + 2 * n].copy(),
                keys[3]: a[..., 1 + 2 * n :].copy(),
            }

        return self._broadcast(lambda *a: native(*a, errors), args, split, errors)

    def inverse_dynamics_derivatives(self, q: Any, qd: Any, qdd: Any, *, errors: str = "raise") -> Any:
        """Exact first derivatives of inverse dynamics (docs/model.md §13).

        One pass of the real-time Newton–Euler (or Kane) code over dual
        numbers: no step size, exact to rounding; ``∂τ/∂q̈`` is the
        projected mass matrix M̄. Rows are τ's entries, columns q's (the
        slew's column of ``dtau_dq`` is zero: the arm turns as a whole).

        Args:
            q, qd, qdd: ``(n,)``, ``(N, n)`` or ``(..., n)`` each (leading shapes broadcast).

        Returns:
            dict with ``"tau"`` ``(..., n)`` and ``"dtau_dq"``, ``"dtau_dqd"``,
            ``"dtau_dqdd"`` ``(..., n, n)``; with ``errors="nan"`` the tuple
            ``(dict, status)``.

        Raises:
            as :meth:`inverse_dynamics` at the same state (the same error).
        """
        args = ((q, "q"), (qd, "qd"), (qdd, "qdd"))
        return self._packed_derivatives(self._native.inverse_dynamics_derivatives, args, ("tau", "dtau_dq", "dtau_dqd", "dtau_dqdd"), errors)

    def forward_dynamics_derivatives(self, q: Any, qd: Any, tau: Any, *, errors: str = "raise") -> Any:
        """Exact first derivatives of forward dynamics (docs/model.md §13).

        ``M̄ q̈ = τ − b(q, q̇)`` differentiated at the solved q̈, from one dual
        pass: ``∂q̈/∂x = −M̄⁻¹ (∂b/∂x + (∂M̄/∂x) q̈)`` and ``∂q̈/∂τ = M̄⁻¹``.
        ``qdd`` is :meth:`forward_dynamics`'s to the bit.

        Args:
            q, qd, tau: ``(n,)``, ``(N, n)`` or ``(..., n)`` each (leading shapes broadcast).

        Returns:
            dict with ``"qdd"`` ``(..., n)`` and ``"dqdd_dq"``, ``"dqdd_dqd"``,
            ``"dqdd_dtau"`` ``(..., n, n)``; with ``errors="nan"`` the tuple
            ``(dict, status)``.

        Raises:
            as :meth:`forward_dynamics` at the same state (the same error).
        """
        args = ((q, "q"), (qd, "qd"), (tau, "tau"))
        return self._packed_derivatives(self._native.forward_dynamics_derivatives, args, ("qdd", "dqdd_dq", "dqdd_dqd", "dqdd_dtau"), errors)

    def linearize(self, q: Any, qd: Any, tau: Any, dt: float = 0.0, *, errors: str = "raise") -> Any:
        """The linearised force-driven arm at ``(q, q̇, τ)`` (docs/model.md §13.1).

        For the state ``x = (q, q̇)`` and the input ``u = τ``:
        ``A = ∂f/∂x = [[0, I], [∂q̈/∂q, ∂q̈/∂q̇]]``, ``B = [[0], [M̄⁻¹]]`` from the
        exact forward-dynamics derivatives, and the exact zero-order-hold
        pair over the period ``dt`` (s): ``A_d = e^{A dt}``,
        ``B_d = ∫₀^dt e^{A s} ds B`` (``dt = 0``: ``A_d = I``, ``B_d = 0``) —
        what a discrete LQR or MPC about an operating point designs with.

        Args:
            q, qd, tau: ``(n,)``, ``(N, n)`` or ``(..., n)`` each (leading shapes broadcast).
            dt: the sampling period, s (≥ 0).

        Returns:
            dict with ``"A"``, ``"A_d"`` ``(..., 2n, 2n)``, ``"B"``, ``"B_d"``
            ``(..., 2n, n)`` and ``"dt"``; with ``errors="nan"`` the tuple
            ``(dict, status)``.

        Raises:
            as :meth:`forward_dynamics` at the same state; ``dt`` negative or not finite.
        """
        n = self._n

        def split(a: np.ndarray, lead: "tuple[int, ...]") -> Dict[str, Any]:
            a = a.reshape(lead + (2 * n, 6 * n))
            return {
                "A": a[..., : 2 * n].copy(),
                "B": a[..., 2 * n : 3 * n].copy(),
                "A_d": a[..., 3 * n : 5 * n].copy(),
                "B_d": a[..., 5 * n :].copy(),
                "dt": float(dt),
            }

        args = ((q, "q"), (qd, "qd"), (tau, "tau"))
        return self._broadcast(lambda *a: self._native.linearize(*a, float(dt), errors), args, split, errors)

    def regressor(self, q: Any, qd: Any, qdd: Any, *, errors: str = "raise") -> Any:
        """The regressor of inverse dynamics, ``τ = Y(q, q̇, q̈) π`` (docs/model.md §12).

        Each column is exact (by linearity, on the arm's own dynamics
        route): N·m or N per kg, kg·m or kg·m² of its parameter.

        Args:
            q, qd, qdd: ``(n,)``, ``(N, n)`` or ``(..., n)`` each (leading shapes broadcast).

        Returns:
            dict ``{"Y": (..., n, P) array, "names": P names}``; with
            ``errors="nan"`` the tuple ``(dict, status)``.

        Raises:
            as :meth:`inverse_dynamics` at the same state.
        """
        names = self.inertial_parameter_names()

        def named(y: np.ndarray, lead: "tuple[int, ...]") -> Dict[str, Any]:
            return {"Y": y.reshape(lead + y.shape[-2:]), "names": names}

        args = ((q, "q"), (qd, "qd"), (qdd, "qdd"))
        return self._broadcast(lambda *a: self._native.regressor(*a, errors), args, named, errors)

    def identify(
        self,
        q: Any,
        qd: Any,
        qdd: Any,
        tau: Any,
        *,
        payload: bool = False,
        weights: Any = None,
        rank_tolerance: Optional[float] = None,
        reference: Any = None,
    ) -> Dict[str, Any]:
        """Least squares for the inertial parameters π, or the payload mass, from measured motions (docs/model.md §12).

        ``W τ = W Y π`` over every sample (W the weights), solved by an SVD
        of the column-equilibrated stack: its rank, the identifiable
        combinations ``c_i·π`` (unit rows) with their estimates and standard
        errors, and the estimate closest to ``reference`` (default 0: the
        minimum-norm solution). With ``payload=True``: the payload mass
        ``m_p`` (kg) on top of the arm as it is, from
        ``τ − τ_arm = m_p ∂τ/∂m_p`` (:meth:`payload_derivative`).

        Args:
            q, qd, qdd, tau: ``(n,)``, ``(N, n)`` or ``(..., n)`` each, the samples (leading shapes broadcast).
            payload: identify the payload mass instead of π.
            weights: ``(n,)``, per coordinate ``1/σ_i`` (σ_i the noise on τ_i).
            rank_tolerance: singular values at or below this times the largest count as 0 (default 1e-10).
            reference: ``(P,)``, the π that the unidentifiable part keeps (e.g. the arm's own).

        Returns:
            dict with ``names``, ``estimate`` (π̂, or ``[m_p]``), ``rank``,
            ``combinations`` (rank × P), ``values``, ``standard_errors``,
            ``identifiable`` (each parameter alone), ``singular_values``,
            ``residual`` (‖W(τ − Yπ̂)‖), ``sigma`` (its standard deviation
            per row), ``samples``, ``rows``; with ``payload`` also ``m_p``
            and ``m_p_standard_error``.

        Raises:
            InputError: a wrong shape or a non-finite entry (``state i:`` names the sample).
            ClosureError, DeadPointError: a sample's state, as :meth:`inverse_dynamics`.
            OptionError: bad weights, rank tolerance or reference; no samples.
            SolverError: with ``payload``, samples that do not excite it.
        """
        (qa, qda, qdda, taua), _ = self._leading(((q, "q"), (qd, "qd"), (qdd, "qdd"), (tau, "tau")))
        w = None if weights is None else [float(x) for x in as_real_array(weights, "weights").ravel()]
        ref = None if reference is None else [float(x) for x in as_real_array(reference, "reference").ravel()]
        return dict(self._native.identify(qa, qda, qdda, taua, payload, w, rank_tolerance, ref))

    def energy(self, q: Any, qd: Any, *, errors: str = "raise") -> Any:
        """Kinetic, potential and total energy (J) of the state.

        The potential is ``g Σ m_i h_i`` with heights from the base frame's ground.

        Args:
            q, qd: ``(n,)`` or ``(N, n)`` each.

        Returns:
            dict ``{"kinetic", "potential", "total"}`` of floats (one state)
            or ``(N,)`` arrays (a batch).
        """
        def named(e: np.ndarray) -> Dict[str, Any]:
            if e.ndim == 1:
                return {"kinetic": float(e[0]), "potential": float(e[1]), "total": float(e[2])}
            return {"kinetic": e[:, 0], "potential": e[:, 1], "total": e[:, 2]}

        return batch_result(self._native.energy(self._q(q, "q"), self._q(qd, "qd"), errors), errors, named)

    # ---- hydraulics -------------------------------------------------------

    @property
    def has_hydraulics(self) -> bool:
        """Whether the arm has hydraulic data (a ``hydraulics`` circuit and every
        cylinder's ``hydraulics`` table, docs/model.md §10; every preset has
        them). The hydraulic methods raise :class:`OptionError` without."""
        return self._native.has_hydraulics()

    @property
    def relief_pressures(self) -> np.ndarray:
        """``(K,)``: each cylinder's relief pressure p_rel, Pa (absolute), link
        order, from the description (``links[k].cylinder.hydraulics.relief_pressure``).

        Raises:
            OptionError: the arm has no hydraulic data.
        """
        self._need_hydraulics()
        return np.array(self._native.relief_pressures(), dtype=np.float64)

    @property
    def hydraulic_layout(self) -> Dict[str, Optional[int]]:
        """Where each part of the packed valve-driven state y sits (a new dict).

        ``n`` and ``k`` (n coordinates, K cylinders); y is ``q`` at
        ``[0, n)``, ``qd`` at ``[n, 2n)``, ``p_a`` at ``[pa, pa + k)``, ``p_b``
        at ``[pb, pb + k)``, the supply pressure at ``ps`` (a constant-flow
        pump only; else ``None``), the energy integrals (J,
        :data:`hydroarm.ENERGY_NAMES` order) at ``[e, e + 9)``; ``len`` is
        y's length.

        Raises:
            OptionError: the arm has no hydraulic data.
        """
        return self._native.hydraulic_layout()

    @property
    def valve_event_names(self) -> "tuple[str, ...]":
        """The events of a valve-driven :meth:`simulate`, in order: the arm's
        :attr:`limit_names`, then per cylinder ``{cylinder}_a_relief`` and
        ``{cylinder}_b_relief`` (the line's pressure reaching the cylinder's
        relief pressure)."""
        return self._cached("valve_event_names", lambda: tuple(self._native.valve_event_names()))

    def _need_hydraulics(self) -> None:
        if not self.has_hydraulics:
            # The core's own error (an OptionError naming `hydraulics`).
            self._native.hydraulic_layout()

    def hydraulic_inverse_dynamics(
        self, q: Any, qd: Any, qdd: Any, on_relief: str = "flag", *, errors: str = "raise"
    ) -> Any:
        """The pressures, flows and power the motion (q, qd, qdd) needs (docs/model.md §10.3).

        Each cylinder's force is its rigid-body force (:meth:`inverse_dynamics`)
        plus friction; the circuit is meter-in: the valve meters oil into the
        loaded chamber, the other returns at the back pressure p_r, so that
        ``p_a·A_A − p_b·A_B = force`` with one chamber at p_r. The flows are
        ``q_a = A_A·ḋ`` into the cap side and ``q_b = A_B·ḋ`` out of the rod
        side, the power ``p_a·q_a − p_b·q_b = force·ḋ``. The pump feeds each
        moving cylinder's inflow chamber: its flow is their sum, its pressure
        the highest of theirs (the tank pressure when nothing moves).

        Args:
            q: ``(n,)`` or ``(N, n)``: rad, m.
            qd: ``(n,)`` or ``(N, n)``: rad/s, m/s.
            qdd: ``(n,)`` or ``(N, n)``: rad/s², m/s².
            on_relief: ``"flag"`` (default): a loaded chamber above its
                cylinder's relief pressure is flagged in ``"over_relief"``;
                ``"raise"``: it raises :class:`ReliefError`.

        Returns:
            dict of arrays; for one state ``()`` (a float) and ``(K,)``
            (cylinders in link order), a batch adds a leading ``N``:
            ``"slew_torque"`` ``()`` N·m (0 for a fixed base); ``"rigid"``,
            ``"friction"``, ``"force"`` ``(K,)`` N; ``"p_a"``, ``"p_b"``
            ``(K,)`` Pa (absolute); ``"q_a"``, ``"q_b"`` ``(K,)`` m³/s;
            ``"power"`` ``(K,)`` W; ``"total_power"`` ``()`` W;
            ``"pump_flow"`` ``()`` m³/s; ``"pump_pressure"`` ``()`` Pa;
            ``"pump_power"`` ``()`` W; ``"loaded_chamber"`` ``(K,)`` str, the
            chamber that holds the load: ``"a"`` where the force is ≥ 0,
            ``"b"`` where it is < 0 (the other is at the back pressure);
            ``"p_loaded"`` ``(K,)`` Pa, that chamber's pressure;
            ``"over_relief"`` ``(K,)`` bool (``p_loaded`` exceeds that
            cylinder's :attr:`relief_pressures`). With ``errors="nan"``
            (see :class:`Arm`), a failed state's numbers are NaN, its
            ``loaded_chamber`` ``""``.

        Raises:
            ReliefError: with ``on_relief="raise"``, a state over relief; its
                ``cylinder`` (name), ``chamber`` (``"A"`` or ``"B"``),
                ``pressure`` and ``relief`` (Pa) and ``index`` (the state of
                a batch) say where.
            OptionError: the arm has no hydraulic data, or an unknown
                ``on_relief``.
            ClosureError, DeadPointError, InputError: as :meth:`inverse_dynamics`.
        """
        if on_relief not in ("flag", "raise"):
            raise OptionError(f"on_relief must be 'flag' or 'raise', got {on_relief!r}")
        from .hydraulics import inverse_dynamics_dict

        packed = self._native.hydraulic_inverse_dynamics(
            self._q(q, "q"), self._q(qd, "qd"), self._q(qdd, "qdd"), on_relief == "raise", errors
        )
        k = self.links
        return batch_result(packed, errors, lambda p: inverse_dynamics_dict(p, k))

    # ---- load charts and digging forces (docs/model.md §11) ---------------

    @property
    def carrier(self) -> Optional[Dict[str, Any]]:
        """The description's ``carrier`` table (mass, centre of mass, ground
        friction, tipping lines; docs/model.md §11.1) as a new dict, or ``None``
        for an arm without one (it then never tips)."""
        return self.description.get("carrier")

    @property
    def tipping_line_names(self) -> "tuple[str, ...]":
        """Names of the carrier's tipping lines, description order (empty without a carrier)."""
        return self._cached("tipping_line_names", lambda: tuple(self._native.tipping_line_names()))

    def center_of_mass(self, q: Any, *, errors: str = "raise") -> Any:
        """Mass and centre of mass of everything that turns with the slew at q
        (docs/model.md §11.2): the base (upper carriage), the links, cylinders,
        linkages and the description's payload; not the carrier.

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            A dict ``{"mass": kg, "com": (3,) m, world}``; for a batch ``(N,)`` and ``(N, 3)``.
        """
        def named(p: np.ndarray) -> Dict[str, Any]:
            return {"mass": float(p[0]) if p.ndim == 1 else p[:, 0], "com": p[..., 1:4]}

        return batch_result(self._native.center_of_mass(self._q(q, "q"), errors), errors, named)

    def _capacity(self, packed: Any, shape: "tuple[int, ...]", errors: str) -> Any:
        from .capacity import capacity_dict

        out = batch_result(packed, errors, lambda p: capacity_dict(
            np.asarray(p), shape, self.n, self.cylinder_names, self.tipping_line_names))
        return (out[0], out[1].reshape(shape)) if errors == "nan" else out

    def lift_capacity(self, reach: Any, height: Any, *, slew: Any = 0.0, pitch: Any = None,
                      errors: str = "raise") -> Any:
        """Lift capacity (ISO 10567) at points of the arm plane (docs/model.md §11.3).

        For the tool point at ``reach`` from the slew axis and ``height`` above the
        ground, with the plane turned to ``slew`` in the carrier frame (0 over the
        front, π/2 over the left side), over every inverse-kinematics pose in front
        of the axis the one with the largest rated capacity; without ``pitch`` an
        arm of three or more links is free to choose the tool pitch.

        Args:
            reach, height: m; any shapes that broadcast together (with ``slew``
                and ``pitch``).
            slew: rad (a fixed-base arm takes only 0).
            pitch: rad, the tool pitch (arms of three or more links), or None: free.

        Returns:
            A dict over the broadcast shape S (for one point Python numbers and strings).
            ``"capacity"`` kg, the rated capacity ``min(0.87·hydraulic, 0.75·tipping)``;
            ``"hydraulic"`` kg, the largest extra point mass at the tool point every
            cylinder holds at rest within its relief pressure (meter-in: the loaded
            chamber at relief, the other at the back pressure; 0 where the arm cannot
            hold itself); ``"tipping"`` kg, the tipping load (``inf`` without a carrier
            or where nothing tips); ``"rated_by"`` ``"hydraulic"`` or ``"tipping"``;
            ``"cylinder"`` (int, -1 none), ``"cylinder_name"`` and ``"chamber"``
            (``"a"`` cap side, ``"b"`` rod side) whose relief binds the hydraulic
            capacity; ``"line"`` the tipping line that binds (``""`` none);
            ``"pitch"`` rad; ``"tool"`` S + (3,) m; ``"q"`` S + (n,). With
            ``errors="nan"``: ``(dict, status)`` as elsewhere (see :class:`Arm`), a
            failed point's numbers NaN and names ``""``.

        Raises:
            ReachError: no pose reaches a point (the reason of the nearest).
            OptionError: reach ≤ 0, a slew for a fixed base, no hydraulic data.
        """
        arrays = [as_real_array(reach, "reach"), as_real_array(height, "height"), as_real_array(slew, "slew")]
        if pitch is not None:
            arrays.append(as_real_array(pitch, "pitch"))
        try:
            b = np.broadcast_arrays(*arrays)
        except ValueError:
            raise InputError("reach, height, slew and pitch must broadcast together, got shapes "
                             + ", ".join(str(a.shape) for a in arrays)) from None
        shape = b[0].shape
        # One point as (1,): its error then names no index.
        cols = [np.ascontiguousarray(a.reshape(1) if a.ndim == 0 else a.reshape(-1, 1)) for a in b]
        packed = self._native.lift_capacity(cols[0], cols[1], cols[2], cols[3] if pitch is not None else None, errors)
        return self._capacity(packed, shape, errors)

    def capacity_at_pose(self, q: Any, *, errors: str = "raise") -> Any:
        """Lift capacity at given poses (docs/model.md §11.3), no inverse kinematics.

        Args:
            q: ``(n,)`` or ``(N, n)``.

        Returns:
            the dict of :meth:`lift_capacity`, over ``()`` (one pose) or ``(N,)``.

        Raises:
            OptionError: no hydraulic data. ClosureError, DeadPointError,
                InputError: as :meth:`gravity`.
        """
        qa = self._q(q, "q")
        shape = () if qa.ndim == 1 else (qa.shape[0],)
        return self._capacity(self._native.capacity_at_pose(qa, errors), shape, errors)

    def digging_force(self, q: Any, cylinder: Union[int, str], *, direction: int = 1,
                      errors: str = "raise") -> Any:
        """Digging force (ISO 6015) of one cylinder at poses (docs/model.md §11.4).

        Args:
            q: ``(n,)`` or ``(N, n)``.
            cylinder: index (0-based) or name of the digging cylinder (an excavator's
                bucket cylinder: breakout force; its stick cylinder: tearout force).
            direction: +1 the cylinder extends (cap side at relief), -1 it retracts.

        Returns:
            A dict, a batch with a leading N. ``"hydraulic"`` N, ISO 6015's calculated
            force: the cylinder's force at relief over the tool point's speed per
            unit stroke rate, the other strokes locked, weights not counted;
            ``"force"`` N, the least of that and the limits of the other cylinders
            holding the reaction (weights counted), tipping and slipping;
            ``"limit"`` ``"hydraulic"``, ``"holding:<cylinder>"``,
            ``"tipping:<line>"`` or ``"slipping"``; ``"direction"`` (3,) the unit
            vector of the force the tool applies to the ground; ``"tool"`` (3,) m.

        Raises:
            OptionError: an unknown cylinder, a direction other than ±1, no hydraulic
                data, a pose where the cylinder does not move the tool point.
        """
        from .capacity import digging_dict

        names = self.cylinder_names
        if isinstance(cylinder, str):
            if cylinder not in names:
                raise OptionError(f"unknown cylinder {cylinder!r}; this arm has: {', '.join(names)}")
            k = names.index(cylinder)
        elif isinstance(cylinder, (int, np.integer)) and not isinstance(cylinder, bool) and 0 <= int(cylinder) < len(names):
            k = int(cylinder)
        else:
            raise OptionError(f"cylinder must be a name or an index in [0, {len(names) - 1}], got {cylinder!r}")
        if direction not in (1, -1) or isinstance(direction, bool):
            raise OptionError(f"direction must be +1 (extend) or -1 (retract), got {direction!r}")
        qa = self._q(q, "q")
        shape = () if qa.ndim == 1 else (qa.shape[0],)
        packed = self._native.digging_force(qa, k, int(direction), errors)
        return batch_result(packed, errors, lambda p: digging_dict(
            np.asarray(p), shape, names, self.tipping_line_names))

    def hydraulic_state(
        self, q: Any, qd: Any, p_a: Any, p_b: Any, p_s: Optional[float] = None
    ) -> np.ndarray:
        """The packed valve-driven state y (see :attr:`hydraulic_layout`), energy integrals at zero.

        Args:
            q: ``(n,)``: rad, m.
            qd: ``(n,)``: rad/s, m/s.
            p_a, p_b: ``(K,)``: the cap-side and rod-side chamber pressures, Pa (absolute, > 0).
            p_s: the supply pressure, Pa, for an arm with a constant-flow
                pump (``hydraulics.pump_flow``); by default its
                ``supply_pressure``. Refused for a constant-pressure supply.

        Returns:
            ``(L,)``, L = ``hydraulic_layout["len"]``.

        Raises:
            OptionError: the arm has no hydraulic data, or ``p_s`` without a pump state.
            InputError: a wrong shape or a non-finite value.
        """
        k = self.links
        return self._native.hydraulic_state(
            as_state(q, "q", self._n),
            as_state(qd, "qd", self._n),
            as_state(p_a, "p_a", k),
            as_state(p_b, "p_b", k),
            None if p_s is None else float(p_s),
        )

    def hydraulic_rhs(
        self, y: Any, spool: Any, slew_torque: Any = 0.0, end_stops: bool = True, *, errors: str = "raise"
    ) -> Any:
        """dy/dt of the valve-driven model (docs/model.md §10.4), for checks with other integrators.

        The state y packs q ``(n,)``, qd ``(n,)``, the chamber pressures, the
        supply pressure (a constant-flow pump only) and the energy integrals
        (:attr:`hydraulic_layout`, :meth:`hydraulic_state`). Each cylinder's
        spool u is clamped to [−1, 1]: u > 0 opens P → A and B → T, u < 0
        opens P → B and A → T. ``fun = lambda t, y: arm.hydraulic_rhs(y,
        spool(t))`` is the right-hand side that a valve-driven
        :meth:`simulate` integrates, for scipy's ``solve_ivp``.

        Args:
            y: ``(L,)`` or ``(N, L)``.
            spool: ``(K,)`` or ``(N, K)``: spool positions, 1 (fully open).
            slew_torque: N·m, a number or ``(N,)`` (ignored for a fixed base).
            end_stops: whether the end-stop cushions act.

        Returns:
            ``(L,)`` or ``(N, L)``: dy/dt: q̇ (rad/s, m/s), q̈ (rad/s², m/s²),
            ṗ_A and ṗ_B ``(K,)`` each and ṗ_S (Pa/s), the energy rates (W).

        Raises:
            OptionError: the arm has no hydraulic data.
            SolverError: a pressure ≤ 0 or a chamber volume ≤ 0 (a state the model cannot take).
            ClosureError, DeadPointError, InputError: as :meth:`forward_dynamics`.
        """
        length: int = self._cached("hydraulic_len", lambda: self._native.hydraulic_layout()["len"])
        raw = self._native.hydraulic_rhs(
            as_states(y, "y", length),
            as_states(spool, "spool", self.links),
            as_scalars(slew_torque, "slew_torque"),
            bool(end_stops),
            errors,
        )
        return batch_result(raw, errors)

    # ---- simulation -------------------------------------------------------

    def simulate(
        self,
        q0: Any,
        qd0: Any,
        t_end: float,
        tau: Union[None, str, float, Callable[[float, np.ndarray, np.ndarray], Any], Any] = None,
        rtol: Optional[float] = None,
        atol: Union[None, float, Any, Dict[str, float]] = None,
        t_eval: Optional[Any] = None,
        terminal: Union[None, bool, str, Iterable[str]] = None,
        *,
        t0: float = 0.0,
        max_step: Optional[float] = None,
        min_step: Optional[float] = None,
        first_step: Optional[float] = None,
        max_steps: Optional[int] = None,
        fixed_step: Optional[float] = None,
        end_stops: Optional[bool] = None,
        valves: Union[None, Any, Callable[..., Any]] = None,
        p0: Optional[Any] = None,
        method: Optional[str] = None,
    ) -> Simulation:
        """Integrates the forward dynamics from ``(q0, qd0)`` over ``[t0, t_end]``.

        Two models. **Force-driven** (no ``valves``): ``tau`` gives the
        actuator forces τq and the state is ``y = (q, qd)``. **Valve-driven**
        (``valves`` given; docs/model.md §10.4): the cylinders' forces come
        from their chamber pressures, the pressures from the valves' flows,
        and ``valves`` commands the spools; the state adds the pressures and
        the energy integrals, and the result is a :class:`ValveSimulation`.

        Dormand–Prince 5(4) (``method="RK45"``) or the L-stable Rosenbrock
        RODAS 4(3) (``"RODAS"``, for the stiff valve-driven model), with error
        control in the manner of scipy's ``solve_ivp`` (RMS norm, ``scale =
        atol + max(|y|, |y_new|)·rtol``); the loops are closed in closed form
        at every evaluation, so nothing drifts. Each time a coordinate crosses
        a slew or stroke limit (:attr:`stroke_limit_names`), leaving or
        re-entering, the crossing is recorded in :attr:`Simulation.events`; it
        ends the run only if ``terminal`` names it. A loop's dead point
        (``{loop}_dead_point``: ``|sin mu|`` falls to the margin) always ends the
        run, at the located time; the run never integrates through it. A
        valve-driven run also records each line's pressure reaching its
        relief pressure (``{cylinder}_a_relief``, ``{cylinder}_b_relief``;
        :attr:`valve_event_names`).

        Every option left ``None`` takes the core's default
        (:func:`hydroarm.simulation.defaults` lists them; the numbers below
        are checked against it).

        Args:
            q0: ``(n,)``: q at ``t0`` (rad, m).
            qd0: ``(n,)``: its rate (rad/s, m/s).
            t_end: end time, s.
            tau: force-driven: the force law τq (N·m for the slew, N per
                cylinder), required: a callable ``tau(t, q, qd)`` returning n
                numbers (``q``, ``qd``: fresh ``(n,)`` arrays); the name of a
                built-in profile (:data:`FORCE_PROFILES`): ``"paper"`` (the
                paper's forward-dynamics forces, :func:`hydroarm.paper.forces`;
                the paper's arm only), ``"zero"``, or ``"hold"`` (the gravity
                forces at ``q0``, :meth:`gravity`, held constant); or ``(n,)``
                constant forces. A profile or constant runs without the GIL.
                An exception raised by the callable ends the run and
                propagates unchanged. A NaN or infinite force ends it with
                status ``"non_finite_force"``. Valve-driven: the slew torque
                only (N·m; an arm that slews), a number or a callable
                ``tau(t, q, qd) -> float``; by default 0.
            rtol: relative tolerance, in [0, 1]; the core's default 1e-8
                (force-driven) or 1e-6 (valve-driven).
            atol: absolute tolerance. Force-driven: a number or ``2n`` numbers
                (per component of ``(q, qd)``), the core's default 1e-10.
                Valve-driven: a number (on q and qd) or a dict with any of
                ``"q"`` (on q and qd: rad, m, rad/s, m/s; default 1e-9),
                ``"p"`` (on the pressures, Pa; default 1e-2) and ``"e"`` (on
                the energy integrals, J; default 1e-6).
            t_eval: ``(M,)`` output times within the span, increasing; by
                default every accepted step is an output point.
            terminal: which events end the run: ``True`` for every slew and
                stroke limit (and, valve-driven, every relief event), a name
                or a list of names, ``None``/``False`` for none.
            t0: start time, s.
            max_step, min_step, first_step: step-size bounds and the first
                step (s); by default unbounded, 0 and chosen automatically. A
                step that would have to fall below ``min_step`` ends the run
                with status ``"step_underflow"``. Valve-driven runs take
                ``max_step`` only.
            max_steps: budget of accepted steps (status
                ``"max_steps_exceeded"``); the core's default 100 000
                (force-driven) or 1 000 000 (valve-driven).
            fixed_step: a fixed step size (s) without error control, for
                convergence studies (force-driven only).
            end_stops: whether a cylinder that runs past an end of its travel
                feels the end-stop cushion (a spring and damper, N, added to
                its force), as a real cylinder does; it needs the arm's
                hydraulic data (every preset has it) and does nothing
                without. ``False`` lets the strokes run free past their
                limits, as the paper's model does (its forward-dynamics case
                falls through ``d4_min`` and ``d7_min`` into loop 2's dead
                point only then). The core's default: ``True``.
            valves: the spools (valve-driven model): ``(K,)`` constant spool
                positions in [−1, 1] (run without the GIL), or a callable
                ``valves(t, q, qd, p_a, p_b)`` (fresh ``(n,)``, ``(n,)``,
                ``(K,)``, ``(K,)`` arrays; pressures in Pa) returning ``(K,)``
                spool positions or a tuple ``(spool (K,), slew_torque)``. u > 0
                opens P → A and B → T (extends), u < 0 opens P → B and A → T.
                An exception raised by the callable propagates unchanged.
            p0: valve-driven: the initial chamber pressures ``(p_a (K,), p_b
                (K,))`` in Pa, or ``(p_a, p_b, p_s)`` with the supply pressure
                of a constant-flow pump; by default the meter-in holding
                pressures at q0 (:meth:`hydraulic_inverse_dynamics` at
                ``(q0, 0, 0)``) and the circuit's supply pressure.
            method: the integrator, ``"RK45"`` (the core's default),
                ``"RODAS"``, or ``"auto"`` (RK45 until its stiffness test
                fires, then RODAS to the end; ``switched_at`` of the result
                says when). RK45's stiffness test (Hairer's: every 1000
                accepted steps, then every step while it finds h·λ > 3.25)
                ends a stiff run with reason ``"stiff"`` and a message that
                names RODAS, instead of creeping through millions of steps.

        Returns:
            A :class:`~hydroarm.Simulation` with ``(m, n)`` arrays ``q``,
            ``qd``; valve-driven, a :class:`~hydroarm.ValveSimulation` (a
            Simulation with the pressures, flows, forces and energies, ``(m,
            K)`` per cylinder).

        Raises:
            InputError, ClosureError, DeadPointError: an invalid initial
                state (non-finite, out of the assembly domain, at a dead point).
            OptionError: an invalid option or event name, an unknown profile
                name, ``"paper"`` for an arm that is not the paper's; with
                ``valves``: an arm without hydraulic data, ``tau`` for an arm
                that does not slew, an option only the force-driven model has.
            TypeError: ``tau`` or ``valves`` is neither callable nor numbers
                (nor, for ``tau``, a profile name), or returns something else.
        """
        n = self._n
        q0 = as_state(q0, "q0", n)
        qd0 = as_state(qd0, "qd0", n)
        span = (float(t0), float(t_end))
        # Every option as given, None for the core's default: the native
        # module parses and the core checks them.
        options = dict(rtol=rtol, atol=atol, t_eval=t_eval, terminal=terminal, max_step=max_step,
                       max_steps=max_steps, end_stops=end_stops, method=method)  # fmt: skip
        options.update(min_step=min_step, first_step=first_step, fixed_step=fixed_step)
        if t_eval is not None:
            options["t_eval"] = as_real_array(t_eval, "t_eval")
        if valves is not None:
            self._need_hydraulics()
            if not callable(valves):
                valves = as_state(valves, "valves", self.links)
            raw = self._native.simulate_valves(q0, qd0, span, valves, self._pressures(p0), tau, **options)
            return ValveSimulation(raw, self.valve_event_names, self.cylinder_names)
        if tau is None:
            raise TypeError(
                f"simulate() needs tau (the force law) or valves (the valve-driven model); tau may be a "
                f"callable tau(t, q, qd), one of {FORCE_PROFILES}, or {n} constant forces"
            )
        if not isinstance(tau, str) and not callable(tau):
            tau = as_real_array(tau, "tau")
            if tau.ndim == 1:
                tau = as_state(tau, "tau", n)
        return Simulation(self._native.simulate(q0, qd0, span, tau, **options), self.limit_names)

    def _pressures(self, p0: Optional[Any]) -> Optional["tuple[list, list, Optional[float]]"]:
        """``p0`` of a valve-driven :meth:`simulate` as lists, shapes checked."""
        if p0 is None:
            return None
        k = self.links
        if isinstance(p0, np.ndarray) and p0.ndim == 2:
            p0 = tuple(p0)
        if not isinstance(p0, (tuple, list)) or len(p0) not in (2, 3):
            raise InputError("p0 must be (p_a, p_b) or (p_a, p_b, p_s): the chamber pressures (K,) each, Pa")
        p_s = None if len(p0) == 2 or p0[2] is None else float(p0[2])
        return as_state(p0[0], "p0[0] (p_a)", k).tolist(), as_state(p0[1], "p0[1] (p_b)", k).tolist(), p_s
