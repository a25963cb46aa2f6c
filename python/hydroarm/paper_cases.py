"""The paper's cases (docs/model.md §9) on its arm: forward and inverse kinematics, forward and inverse dynamics and the round trip between them.

This module holds no physics: every number comes from the native module
(``Arm.fk``, ``Arm.ik_path``, ``Arm.inverse_dynamics``, ``Arm.simulate`` …)
and from :mod:`hydroarm.paper` (the paper's inputs and its arm). What it adds
is the bookkeeping: time grids, the two mass cases, peaks, errors and the
numbers the report quotes. :func:`run` returns a :class:`PaperResults`; the
writers in ``hydroarm.report`` and ``hydroarm.figures`` turn it into
files.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

from . import paper as _paper
from .simulation import Crossing

__all__ = [
    "CASE_MASSLESS",
    "CASE_MASSES",
    "CYLINDER_MASSES",
    "PERTURBATION",
    "PaperResults",
    "SimRun",
    "key_numbers",
    "run",
]

#: Offset in d7 (m) of the perturbed round trip, which shows how fast a
#: deviation from the path grows open loop.
PERTURBATION = 1e-9

#: Cylinder masses that the paper's first inverse-dynamics case sets to zero.
CYLINDER_MASSES: Tuple[str, ...] = ("m3", "m4", "m6", "m7")
#: Keys of the two mass cases of Figs. 10–12.
CASE_MASSLESS = "massless_cylinders"
CASE_MASSES = "with_cylinder_masses"

#: Geometry parameters (lengths): the paper's closed-form path E(t) of §2.3
#: belongs to the paper's lengths only.
_LENGTHS = ("l1", "l10", "l11", "l2", "l21", "l22", "l23", "l3", "l4", "l5", "l51", "l6", "l7")


@dataclass
class SimRun:
    """What the report needs from an ``Arm.simulate`` result."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    crossings: List[Crossing]
    event: Optional[str]
    t_event: Optional[float]
    status: Any
    message: str
    wall_s: float
    nfev: Optional[int] = None

    @property
    def t_final(self) -> float:
        return float(self.t[-1]) if len(self.t) else float("nan")


@dataclass
class PaperResults:
    """Every array and number of the paper's analysis for one arm."""

    arm: Any
    params: Dict[str, Any]
    params_source: str
    default_geometry: bool
    t: np.ndarray
    # forward kinematics (Figs. 2-4)
    q_in: np.ndarray
    qd_in: np.ndarray
    qdd_in: np.ndarray
    z_in: np.ndarray
    E: np.ndarray
    Edot: np.ndarray
    # inverse kinematics (Figs. 5-6)
    ik_target: np.ndarray
    ik_target_source: str
    q_ik: np.ndarray
    z_ik: np.ndarray
    theta1_paper_formula: np.ndarray
    # configurations (Figs. 7-8)
    configs: Dict[float, Dict[str, np.ndarray]]
    config_q: Dict[float, np.ndarray]
    config_z: Dict[float, np.ndarray]
    # forward dynamics (Fig. 9): the paper's model, no end stops
    fd: SimRun
    fd_sin_mu: np.ndarray
    fd_z_final: np.ndarray
    fd_q0: np.ndarray
    fd_qd0: np.ndarray
    holding: np.ndarray
    applied0: np.ndarray
    # the same case with the cylinders' end stops (Fig. 9b)
    fd_stops: SimRun
    fd_stops_sin_mu: np.ndarray
    fd_stops_force: np.ndarray  # (m, K) the cushions' force on each cylinder, N
    # inverse dynamics (Figs. 10-12)
    tau: Dict[str, np.ndarray]
    case_params: Dict[str, Dict[str, float]]
    # inverse -> forward round trip
    roundtrip: SimRun
    roundtrip_q_path: np.ndarray
    # the same, started PERTURBATION m off the path in d7: shows the open-loop instability
    perturbed: SimRun
    perturbed_q_path: np.ndarray
    numbers: Dict[str, Any] = field(default_factory=dict)
    timings: Dict[str, float] = field(default_factory=dict)


def _sim_run(arm: Any, res: Any, wall_s: float) -> SimRun:
    t = np.asarray(res.t, dtype=float)
    q = np.asarray(res.q, dtype=float).reshape(-1, 3)
    qd = np.asarray(res.qd, dtype=float).reshape(-1, 3)
    # With t_eval the output stops at the last output time before the end of
    # the run; the state where the run ended (e.g. at a dead point) is the
    # library's t_final, q_final, qd_final: append it.
    t_final = getattr(res, "t_final", None)
    if t_final is not None and (len(t) == 0 or float(t_final) > t[-1] + 1e-12):
        t = np.append(t, float(t_final))
        q = np.vstack([q, np.asarray(res.q_final, dtype=float).reshape(1, 3)])
        qd = np.vstack([qd, np.asarray(res.qd_final, dtype=float).reshape(1, 3)])
    # the terminal dead point is kept apart (event, t_event)
    crossings = [c for c in res.events if not c.name.endswith("_dead_point")]
    event = getattr(res, "event", None)
    t_event = getattr(res, "t_event", None)
    return SimRun(
        t=t,
        q=q,
        qd=qd,
        crossings=crossings,
        event=None if event is None else str(event),
        t_event=None if t_event is None else float(t_event),
        status=getattr(res, "status", None),
        message=str(getattr(res, "message", "")),
        wall_s=wall_s,
        nfev=getattr(res, "nfev", None),
    )


def _peak(t: np.ndarray, y: np.ndarray) -> Tuple[float, float, float]:
    """(max |y|, signed value there, time) of a sampled curve."""
    i = int(np.argmax(np.abs(y)))
    return float(abs(y[i])), float(y[i]), float(t[i])


def _percent(new: float, ref: float) -> float:
    return float("nan") if ref == 0 else 100.0 * (new - ref) / ref


def run(
    arm: Any,
    *,
    params_source: str = "the paper's arm (embedded default)",
    n: int = 1001,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    progress: Optional[Callable[[str], None]] = None,
) -> PaperResults:
    """Runs every case of docs/model.md §9 on ``arm`` and returns the results.

    Args:
        arm: a :class:`hydroarm.Arm`.
        params_source: words for the report on where ``arm`` came from.
        n: number of samples on [0, 10] s for the kinematic and inverse-
            dynamic cases (and the output grid of the round trip).
        rtol, atol: tolerances handed to ``Arm.simulate``.
        progress: called with one line per stage (e.g. ``print`` to stderr).

    Raises:
        hydroarm.HydroarmError: a case the arm cannot do (e.g. the path is
            out of its reach); the message says which.
    """
    say = progress or (lambda line: None)
    timings: Dict[str, float] = {}
    params = dict(_paper.params(arm) or {})
    default_geometry = all(
        math.isclose(float(params[k]), float(v), rel_tol=0, abs_tol=1e-15)
        for k, v in _default_params().items()
        if k in _LENGTHS
    )
    t_end = float(_paper.T_END)
    t = np.linspace(0.0, t_end, int(n))

    stage = [""]
    try:
        # -- 1. forward kinematics: Figs. 2-4 --------------------------------
        stage[0] = "forward kinematics (Figs. 2-4)"
        t0 = time.perf_counter()
        q_in, qd_in, qdd_in = _paper.fk_inputs(t)
        z_in = arm.closure(q_in)
        E = arm.fk(q_in)
        Edot = arm.ee_velocity(q_in, qd_in)
        timings["forward kinematics"] = time.perf_counter() - t0
        say(f"forward kinematics (Figs. 2-4): E(t) and dE/dt at {len(t)} times")

        # -- 2. inverse kinematics: Figs. 5-6 --------------------------------
        stage[0] = "inverse kinematics (Figs. 5-6)"
        t0 = time.perf_counter()
        if default_geometry:
            ik_target = _paper.ik_path(t)
            ik_source = "the closed-form path E(t) printed in the paper's §2.3"
        else:
            ik_target = E.copy()
            ik_source = (
                "the forward-kinematics path of the §2.2 inputs on this arm (the paper's "
                "closed-form E(t) of §2.3 belongs to the paper's lengths only)"
            )
        q_ik = arm.ik_path(ik_target)
        z_ik = arm.closure(q_ik)
        # The paper's eq. (8) for theta1, evaluated only to show where it fails
        # (docs/model.md §7.5, §9): arcsin(A / sqrt(1 + A^2)) with A = y/x, i.e. atan(y/x).
        with np.errstate(divide="ignore", invalid="ignore"):
            A = ik_target[:, 1] / ik_target[:, 0]
            theta1_paper = np.arcsin(A / np.sqrt(1.0 + A * A))
        timings["inverse kinematics"] = time.perf_counter() - t0
        say(f"inverse kinematics (Figs. 5-6): {len(t)} points of {('the closed-form' if default_geometry else 'the FK')} path")

        # -- 3. configurations: Figs. 7-8 ------------------------------------
        stage[0] = "configurations (Figs. 7-8)"
        t0 = time.perf_counter()
        configs: Dict[float, Dict[str, np.ndarray]] = {}
        config_q: Dict[float, np.ndarray] = {}
        config_z: Dict[float, np.ndarray] = {}
        for tc, row in ((0.0, 0), (t_end, -1)):
            qc = q_ik[row]
            config_q[tc] = qc
            config_z[tc] = arm.closure(qc)
            configs[tc] = {k: np.asarray(v, dtype=float) for k, v in arm.points(qc).items()}
        timings["configurations"] = time.perf_counter() - t0
        say("configurations (Figs. 7-8): the arm at t = 0 and t = %g s" % t_end)

        # -- 4. forward dynamics: Fig. 9 -------------------------------------
        stage[0] = "forward dynamics (Fig. 9)"
        t0 = time.perf_counter()
        fd_q0, fd_qd0 = _paper.fd_initial_state()
        holding = np.asarray(arm.inverse_dynamics(fd_q0, np.zeros(3), np.zeros(3)), dtype=float)
        applied0 = np.asarray(_paper.forces(0.0), dtype=float)

        w0 = time.perf_counter()
        # "paper": the library's built-in profile of the paper's forces (= paper.forces)
        fd_t_eval = np.linspace(0.0, t_end, 10 * (int(n) - 1) + 1)  # output every 1 ms by default
        # the paper's model has no end stops: its run ends at loop 2's dead point
        fd_res = arm.simulate(fd_q0, fd_qd0, t_end, "paper", rtol=rtol, atol=atol, t_eval=fd_t_eval, end_stops=False)
        fd = _sim_run(arm, fd_res, time.perf_counter() - w0)
        fd_sin_mu = np.abs(np.sin(np.asarray(arm.transmission_angles(fd.q), dtype=float).reshape(-1, 2)))
        fd_z_final = np.asarray(arm.closure(fd.q[-1]), dtype=float)
        # -- 4b. the same case with the cylinders' end stops: Fig. 9b -------
        stage[0] = "forward dynamics with end stops (Fig. 9b)"
        w0 = time.perf_counter()
        # No t_eval: the output is the solver's own steps, at most 10 ms apart
        # (max_step), so that every row, the state where the run ends
        # included, comes with the cushions' force.
        st_res = arm.simulate(fd_q0, fd_qd0, t_end, "paper", rtol=rtol, atol=atol, max_step=1e-2, end_stops=True)
        fd_stops = _sim_run(arm, st_res, time.perf_counter() - w0)
        fd_stops_sin_mu = np.abs(np.sin(np.asarray(arm.transmission_angles(fd_stops.q), dtype=float).reshape(-1, 2)))
        forces = getattr(st_res, "end_stop_forces", None)
        if forces is None:  # an arm without hydraulic data: no cushions acted
            fd_stops_force = np.zeros((len(fd_stops.t), arm.links))
        else:
            fd_stops_force = np.asarray(forces, dtype=float).reshape(len(fd_stops.t), arm.links)
        timings["forward dynamics"] = time.perf_counter() - t0
        end = f"{fd.event} at t = {fd.t_event:.4f} s" if fd.event else f"t = {fd.t_final:g} s"
        end_st = f"{fd_stops.event} at t = {fd_stops.t_event:.4f} s" if fd_stops.event else f"t = {fd_stops.t_final:g} s"
        say(f"forward dynamics (Figs. 9, 9b): paper's forces from q(0) = {tuple(fd_q0.tolist())}, ran to {end} "
            f"without end stops, to {end_st} with them")

        # -- 5. inverse dynamics: Figs. 10-12 --------------------------------
        stage[0] = "inverse dynamics (Figs. 10-12)"
        t0 = time.perf_counter()
        arm_massless = _paper.replace(arm, **{m: 0.0 for m in CYLINDER_MASSES})
        tau = {
            CASE_MASSLESS: np.asarray(arm_massless.inverse_dynamics(q_in, qd_in, qdd_in), dtype=float),
            CASE_MASSES: np.asarray(arm.inverse_dynamics(q_in, qd_in, qdd_in), dtype=float),
        }
        case_params = {
            CASE_MASSLESS: {m: 0.0 for m in CYLINDER_MASSES},
            CASE_MASSES: {m: float(params[m]) for m in CYLINDER_MASSES},
        }
        timings["inverse dynamics"] = time.perf_counter() - t0
        say(f"inverse dynamics (Figs. 10-12): tau1, F4, F7 at {len(t)} times, two mass cases")

        # -- 6. inverse -> forward round trip --------------------------------
        stage[0] = "round trip"
        t0 = time.perf_counter()

        def path_forces(tt: float, q: Any, qd: Any) -> np.ndarray:
            qp, qdp, qddp = _paper.fk_inputs(tt)
            return arm.inverse_dynamics(qp, qdp, qddp)

        w0 = time.perf_counter()
        rt_res = arm.simulate(q_in[0], qd_in[0], t_end, path_forces, rtol=rtol, atol=atol, t_eval=t, end_stops=False)
        roundtrip = _sim_run(arm, rt_res, time.perf_counter() - w0)
        rt_q_path = _paper.fk_inputs(roundtrip.t)[0].reshape(-1, 3)
        q0p = q_in[0] + np.array([0.0, 0.0, PERTURBATION])
        w0 = time.perf_counter()
        pt_res = arm.simulate(q0p, qd_in[0], t_end, path_forces, rtol=rtol, atol=atol, t_eval=t, end_stops=False)
        perturbed = _sim_run(arm, pt_res, time.perf_counter() - w0)
        pt_q_path = _paper.fk_inputs(perturbed.t)[0].reshape(-1, 3)
        timings["round trip"] = time.perf_counter() - t0
        say(
            "round trip (inverse -> forward dynamics): simulated the path's forces over "
            f"[0, {roundtrip.t_final:g}] s"
        )

    except Exception as e:
        # tag the error with the stage it came from (the CLI says so); the
        # exception itself goes on unchanged
        try:
            e.hydroarm_stage = stage[0]  # type: ignore[attr-defined]
        except Exception:  # pragma: no cover
            pass
        raise

    res = PaperResults(
        arm=arm,
        params=params,
        params_source=params_source,
        default_geometry=default_geometry,
        t=t,
        q_in=q_in,
        qd_in=qd_in,
        qdd_in=qdd_in,
        z_in=z_in,
        E=E,
        Edot=Edot,
        ik_target=ik_target,
        ik_target_source=ik_source,
        q_ik=q_ik,
        z_ik=z_ik,
        theta1_paper_formula=theta1_paper,
        configs=configs,
        config_q=config_q,
        config_z=config_z,
        fd=fd,
        fd_sin_mu=fd_sin_mu,
        fd_z_final=fd_z_final,
        fd_q0=fd_q0,
        fd_qd0=fd_qd0,
        holding=holding,
        applied0=applied0,
        fd_stops=fd_stops,
        fd_stops_sin_mu=fd_stops_sin_mu,
        fd_stops_force=fd_stops_force,
        tau=tau,
        case_params=case_params,
        roundtrip=roundtrip,
        roundtrip_q_path=rt_q_path,
        perturbed=perturbed,
        perturbed_q_path=pt_q_path,
        timings=timings,
    )
    res.numbers = key_numbers(res)
    return res


def _default_params() -> Dict[str, Any]:
    return dict(_paper.DEFAULTS)


def key_numbers(r: PaperResults) -> Dict[str, Any]:
    """The numbers that report.md quotes, as a flat dict (also handy in tests)."""
    out: Dict[str, Any] = {}
    # kinematics
    out["E0_m"] = r.E[0].tolist()
    out["E_end_m"] = r.E[-1].tolist()
    if r.default_geometry:
        out["fk_vs_closed_form_max_m"] = float(np.max(np.abs(r.E - r.ik_target)))
    dq = np.abs(r.q_ik - r.q_in)
    out["ik_error_max"] = float(np.max(dq))
    out["ik_error_theta1_rad"] = float(np.max(dq[:, 0]))
    out["ik_error_d4_m"] = float(np.max(dq[:, 1]))
    out["ik_error_d7_m"] = float(np.max(dq[:, 2]))
    wrong = np.abs(r.theta1_paper_formula - r.q_in[:, 0]) > 1e-6
    out["paper_theta1_formula_fails_from_s"] = float(r.t[np.argmax(wrong)]) if wrong.any() else None
    out["paper_theta1_formula_max_error_rad"] = float(np.nanmax(np.abs(r.theta1_paper_formula - r.q_in[:, 0])))
    # forward dynamics
    out["holding_forces"] = r.holding.tolist()
    out["applied_forces_t0"] = r.applied0.tolist()
    out["fd_crossings"] = [(c.name, c.t, c.direction) for c in r.fd.crossings]
    out["fd_event"] = r.fd.event
    out["fd_t_event_s"] = r.fd.t_event
    out["fd_t_final_s"] = r.fd.t_final
    out["fd_q_final"] = r.fd.q[-1].tolist() if len(r.fd.q) else None
    out["fd_sin_mu_final"] = r.fd_sin_mu[-1].tolist() if len(r.fd_sin_mu) else None
    out["fd_theta2_final_deg"] = float(np.degrees(r.fd_z_final[0]))
    out["fd_theta5_final_deg"] = float(np.degrees(r.fd_z_final[2]))
    out["fd_status"] = r.fd.status
    out["fd_message"] = r.fd.message
    # forward dynamics with end stops (Fig. 9b): the strokes rest on their
    # lower stops until they lift off (a *_min crossing upwards after t = 0)
    S = r.fd_stops
    out["fd_stops_crossings"] = [(c.name, c.t, c.direction) for c in S.crossings]
    out["fd_stops_lift_off_s"] = {
        c.name[: -len("_min")]: c.t for c in S.crossings if c.name.endswith("_min") and c.direction > 0 and c.t > 0
    }
    out["fd_stops_event"] = S.event
    out["fd_stops_t_event_s"] = S.t_event
    out["fd_stops_t_final_s"] = S.t_final
    out["fd_stops_q_final"] = S.q[-1].tolist() if len(S.q) else None
    out["fd_stops_sin_mu_final"] = r.fd_stops_sin_mu[-1].tolist() if len(r.fd_stops_sin_mu) else None
    out["fd_stops_status"] = S.status
    out["fd_stops_message"] = S.message
    # when the applied F4 of the paper first reaches the force that holds the
    # arm at q(0) (where it rests while both strokes are on their stops; the
    # slew does not change it): sampled on a 0.1 ms grid, interpolated linearly
    tt = np.linspace(0.0, float(_paper.T_END), 100001)
    gap = np.asarray(_paper.forces(tt), dtype=float)[:, 1] - float(r.holding[1])
    up = np.nonzero((gap[:-1] < 0) & (gap[1:] >= 0))[0]
    out["fd_F4_reaches_holding_s"] = (
        float(tt[up[0]] - gap[up[0]] * (tt[up[0] + 1] - tt[up[0]]) / (gap[up[0] + 1] - gap[up[0]])) if len(up) else None
    )
    # inverse dynamics
    peaks: Dict[str, Dict[str, Tuple[float, float, float]]] = {}
    for case, tau in r.tau.items():
        peaks[case] = {name: _peak(r.t, tau[:, j]) for j, name in enumerate(("tau1", "F4", "F7"))}
    out["peaks"] = peaks
    out["peak_change_percent"] = {
        name: _percent(peaks[CASE_MASSES][name][0], peaks[CASE_MASSLESS][name][0]) for name in ("tau1", "F4", "F7")
    }
    # round trip
    n = min(len(r.roundtrip.t), len(r.roundtrip_q_path))
    err = np.abs(r.roundtrip.q[:n] - r.roundtrip_q_path[:n])
    out["roundtrip_t_final_s"] = r.roundtrip.t_final
    out["roundtrip_error_max"] = float(np.max(err)) if n else float("nan")
    out["roundtrip_error_theta1_rad"] = float(np.max(err[:, 0])) if n else float("nan")
    out["roundtrip_error_d4_m"] = float(np.max(err[:, 1])) if n else float("nan")
    out["roundtrip_error_d7_m"] = float(np.max(err[:, 2])) if n else float("nan")
    # Quote the error over shorter horizons too, and when it first exceeds 1e-6.
    e = np.max(err, axis=1) if n else np.zeros(0)
    tt = r.roundtrip.t[:n]
    out["roundtrip_error_within"] = {
        h: (float(np.max(e[tt <= h + 1e-12])) if n and tt[-1] >= h - 1e-12 else None) for h in (1.0, 2.0, 5.0)
    }
    above = np.nonzero(e > 1e-6)[0]
    out["roundtrip_t_error_above_1e-6_s"] = float(tt[above[0]]) if len(above) else None
    # The perturbed run: how a deviation of PERTURBATION grows open loop, and
    # its rate (least-squares fit of log(deviation) against t while it is
    # between 10x the perturbation and 1e-2: data analysis only).
    P = r.perturbed
    m = min(len(P.t), len(r.perturbed_q_path))
    dev = np.max(np.abs(P.q[:m] - r.perturbed_q_path[:m]), axis=1)
    out["perturbation_m"] = PERTURBATION
    out["perturbed_t_final_s"] = P.t_final
    out["perturbed_event"] = P.event
    out["perturbed_deviation_at"] = {
        h: (float(np.interp(h, P.t[:m], dev)) if m and P.t[m - 1] >= h - 1e-12 else None) for h in (1.0, 2.0, 5.0, 10.0)
    }
    out["perturbed_deviation_max"] = float(np.max(dev)) if m else float("nan")
    sel = (dev > 10 * PERTURBATION) & (dev < 1e-2)
    if np.count_nonzero(sel) >= 10:
        out["growth_rate_per_s"] = float(np.polyfit(P.t[:m][sel], np.log(dev[sel]), 1)[0])
    else:
        out["growth_rate_per_s"] = None
    out["roundtrip_crossings"] = [(c.name, c.t, c.direction) for c in r.roundtrip.crossings]
    out["roundtrip_event"] = r.roundtrip.event
    return out

