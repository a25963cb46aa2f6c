"""The result of :meth:`hydroarm.Arm.simulate`: :class:`Simulation` and its
limit crossings, :class:`Crossing`; a valve-driven run's
:class:`ValveSimulation` and the names of its energy integrals,
:data:`ENERGY_NAMES`."""

from __future__ import annotations

from typing import Any, Dict, List, NamedTuple, Optional, Sequence

import numpy as np

from . import _native
from ._native import OptionError

__all__ = ["Simulation", "Crossing", "ValveSimulation", "ENERGY_NAMES", "defaults"]

#: The energy integrals of a valve-driven run (J, :attr:`ValveSimulation.energies`),
#: in the state's order: ``"pump"`` (the pump's work), ``"throttling"``
#: (across the valve edges and relief valves), ``"tank"`` (carried to tank
#: at the tank pressure), ``"compression"`` (∫ Σ p V ṗ/β(p)), ``"leakage"``,
#: ``"piston"`` (∫ Σ (p_A A_A − p_B A_B) ḋ), ``"friction"``, ``"end_stops"``
#: (∫ Σ −F_stop ḋ), ``"slew"`` (∫ τ1 θ̇1). They balance (docs/model.md §10.4):
#: pump = throttling + tank + compression + leakage + piston, and
#: piston + slew = Δ(kinetic + potential) + friction + end_stops.
ENERGY_NAMES: "tuple[str, ...]" = tuple(_native.ENERGY_NAMES)


def defaults(valves: bool = False) -> Dict[str, Any]:
    """The core's default options of :meth:`hydroarm.Arm.simulate` (a new dict):
    what an option left ``None`` takes.

    Force-driven: ``rtol``, ``atol``, ``max_step``, ``min_step``,
    ``first_step``, ``max_steps``, ``fixed_step``, ``end_stops``, ``method``.
    Valve-driven (``valves=True``): ``rtol``, ``atol`` (a dict: ``"q"`` on q
    and qd, ``"p"`` on the pressures, ``"e"`` on the energy integrals),
    ``max_step``, ``max_steps``, ``end_stops``, ``method``.
    """
    return _native.valve_sim_defaults() if valves else _native.sim_defaults()


class Crossing(NamedTuple):
    """One limit crossing of a simulation (or the dead point that ended it).

    Attributes:
        name: the limit, one of the arm's ``limit_names``, e.g. ``"d7_min"``,
            ``"bucket_cylinder_max"`` or ``"loop2_dead_point"``.
        t: when, s (the last time on the old side, within the event tolerance).
        direction: +1 if the coordinate (or ``|sin mu|`` for a dead point) was
            increasing through the limit, −1 if decreasing.
        q: ``(n,)`` there.
        qd: ``(n,)`` there.
    """

    name: str
    t: float
    direction: int
    q: np.ndarray
    qd: np.ndarray

    @property
    def direction_word(self) -> str:
        """The direction in words: ``"upward"`` (+1), ``"downward"`` (−1)."""
        return {1: "upward", -1: "downward"}.get(int(self.direction), "either way")


class Simulation:
    """The result of :meth:`hydroarm.Arm.simulate`, in the manner of scipy's ``solve_ivp``.

    Attributes:
        t: ``(m,)`` output times, s.
        q: ``(m, n)`` the active coordinates at the output times (rad, m).
        qd: ``(m, n)`` their rates.
        energy: dict ``{"kinetic", "potential", "total"}`` of ``(m,)`` arrays, J.
        residual: ``(m,)`` ``|f(s)|∞`` of the loop-closure equations, m.
        events: every recorded limit crossing in time order, as :class:`Crossing`.
        event: ``None``, or the name of the terminal event that ended the run
            (e.g. ``"loop2_dead_point"``).
        t_event: when it did, s, or ``None``.
        status: 0 the end time was reached, 1 a terminal event ended the run,
            −1 the run failed (see ``reason``, ``message``).
        reason: ``"completed"``, ``"stopped"``, ``"non_finite_force"``,
            ``"force_law_failed"``, ``"model_failed"``,
            ``"non_finite_derivative"``, ``"step_underflow"``,
            ``"max_steps_exceeded"`` or ``"stiff"`` (RK45's stiffness test
            fired: use ``method="RODAS"`` or ``"auto"``).
        message: a sentence saying how the run ended.
        success: ``status >= 0``.
        t_final: the last time reached, s.
        q_final: ``(n,)`` the active coordinates at ``t_final``.
        qd_final: ``(n,)`` their rates at ``t_final``.
        nfev: the number of force-law evaluations.
        n_accepted: the number of accepted steps.
        n_rejected: the number of rejected steps.
        switched_at: with ``method="auto"``, the time (s) from which RODAS
            took the steps (RK45's stiffness test fired there); ``None``
            where RK45 took them all.
        end_stops: whether the end-stop cushions acted on the run (asked for,
            and the arm has hydraulic data).
        end_stop_forces: ``(m, K)`` the cushions' force on each cylinder at
            the output times (N, positive extends), or ``None`` without end
            stops: what they added to the force law.
        limit_names: the arm's limit names (the names :meth:`crossings` takes).
    """

    __slots__ = (
        "t", "q", "qd", "energy", "residual", "events", "event", "t_event", "status",
        "reason", "message", "success", "t_final", "q_final", "qd_final", "nfev",
        "n_accepted", "n_rejected", "switched_at", "end_stops", "end_stop_forces", "limit_names",
    )  # fmt: skip

    def __init__(self, raw: Dict[str, Any], limit_names: Sequence[str]) -> None:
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
        self.switched_at: Optional[float] = raw["switched_at"]
        self.end_stops: bool = raw["end_stops"]
        self.end_stop_forces: Optional[np.ndarray] = raw["end_stop_forces"]
        self.limit_names: "tuple[str, ...]" = tuple(limit_names)

    def crossings(self, name: str) -> List[Crossing]:
        """The recorded crossings of the limit ``name`` (one of :attr:`limit_names`).

        Raises:
            OptionError: a name that is not one of the arm's limits.
        """
        if name not in self.limit_names:
            raise OptionError(f"unknown limit {name!r}; the limits are: {', '.join(self.limit_names)}")
        return [c for c in self.events if c.name == name]

    def __repr__(self) -> str:
        return (
            f"Simulation(status={self.status}, reason={self.reason!r}, event={self.event!r}, "
            f"t_final={self.t_final!r}, n={len(self.t)}, events={len(self.events)}, nfev={self.nfev})"
        )


class ValveSimulation(Simulation):
    """The result of a valve-driven :meth:`hydroarm.Arm.simulate` (``valves=`` given).

    Everything :class:`Simulation` has (``q``, ``qd``, ``energy``,
    ``residual``, ``events``, ``status``, …; ``end_stop_forces`` is
    ``end_stop`` when the cushions act), and per output time, ``(m, K)``
    per cylinder in link order, ``(m,)`` otherwise:

    Attributes:
        p_a: ``(m, K)`` cap-side chamber pressures, Pa (absolute).
        p_b: ``(m, K)`` rod-side chamber pressures, Pa (absolute).
        dp_a: ``(m, K)`` their rates ṗ_A, Pa/s.
        dp_b: ``(m, K)`` their rates ṗ_B, Pa/s.
        q_a: ``(m, K)`` net valve flow into the cap side (Q_PA − Q_AT), m³/s.
        q_b: ``(m, K)`` net valve flow into the rod side (Q_PB − Q_BT), m³/s.
        q_relief_a: ``(m, K)`` the cap-side line's relief flow to tank, m³/s.
        q_relief_b: ``(m, K)`` the rod-side line's relief flow to tank, m³/s.
        q_makeup_a: ``(m, K)`` the make-up (anti-cavitation) flow from tank into the
            cap-side line, m³/s (0 without make-up valves).
        q_makeup_b: ``(m, K)`` the same into the rod-side line.
        force: ``(m, K)`` the pressure force p_A A_A − p_B A_B, N.
        friction: ``(m, K)`` the friction force (same sign as ḋ), N.
        end_stop: ``(m, K)`` the end-stop cushion's force (+ extends), N.
        power: ``(m, K)`` hydraulic power at the piston, force·ḋ, W.
        spool: ``(m, K)`` the spool positions as applied (clamped to [−1, 1]).
        pump_flow: ``(m,)`` the pump's flow, m³/s.
        p_supply: ``(m,)`` the supply pressure, Pa.
        energies: dict :data:`ENERGY_NAMES` → ``(m,)`` energy integrals since t0, J.
        y_final: ``(L,)`` the packed state at ``t_final`` (:attr:`hydroarm.Arm.hydraulic_layout`).
        p_a_final: ``(K,)`` the cap-side chamber pressures at ``t_final``, Pa.
        p_b_final: ``(K,)`` the rod-side chamber pressures at ``t_final``, Pa.
        cylinder_names: the cylinders, the columns of the ``(m, K)`` arrays.
        event_names: the arm's :attr:`~hydroarm.Arm.valve_event_names`
            (also ``limit_names``: the names :meth:`crossings` takes).
    """

    __slots__ = (
        "p_a", "p_b", "dp_a", "dp_b", "q_a", "q_b", "q_relief_a", "q_relief_b", "q_makeup_a", "q_makeup_b", "force", "friction",
        "end_stop", "power", "spool", "pump_flow", "p_supply", "energies", "y_final", "p_a_final",
        "p_b_final", "cylinder_names", "event_names",
    )  # fmt: skip

    def __init__(self, raw: Dict[str, Any], event_names: Sequence[str], cylinder_names: Sequence[str]) -> None:
        super().__init__(raw, event_names)
        for key in (
            "p_a", "p_b", "dp_a", "dp_b", "q_a", "q_b", "q_relief_a", "q_relief_b", "q_makeup_a", "q_makeup_b", "force", "friction",
            "end_stop", "power", "spool", "pump_flow", "p_supply",
        ):  # fmt: skip
            setattr(self, key, raw[key])
        self.energies: Dict[str, np.ndarray] = {
            name: raw["energies"][:, j] for j, name in enumerate(ENERGY_NAMES)
        }
        self.y_final: np.ndarray = raw["y_final"]
        k = len(cylinder_names)
        n = len(self.q_final)
        self.p_a_final: np.ndarray = self.y_final[2 * n : 2 * n + k]
        self.p_b_final: np.ndarray = self.y_final[2 * n + k : 2 * n + 2 * k]
        self.cylinder_names: "tuple[str, ...]" = tuple(cylinder_names)
        self.event_names: "tuple[str, ...]" = tuple(event_names)

    def crossings(self, name: str) -> List[Crossing]:
        """The recorded crossings of the event ``name`` (one of :attr:`event_names`:
        a limit, a dead point, or a line's ``{cylinder}_a_relief`` / ``{cylinder}_b_relief``).

        Raises:
            OptionError: a name that is not one of the arm's valve-driven events.
        """
        if name not in self.event_names:
            raise OptionError(f"unknown event {name!r}; the events are: {', '.join(self.event_names)}")
        return [c for c in self.events if c.name == name]

    def __repr__(self) -> str:
        return "Valve" + super().__repr__()
