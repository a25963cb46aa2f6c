"""CSV files and ``report.md`` for a :class:`hydroarm.paper_cases.PaperResults`; the
files of ``hydroarm workspace`` and ``hydroarm hydraulics``.

Pure Python; every number written here was computed by the native module.
"""

from __future__ import annotations

import math
import os
from typing import Any, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from .columns import coordinate_columns, rate_columns
from .hydraulics import HydraulicsRun
from .paper_cases import CASE_MASSES, CASE_MASSLESS, PaperResults
from .workspace import WORKSPACE_EXTREMES, Workspace
from .figures import EXTRA_FIGURES, FIG09B, FIGURES

__all__ = [
    "CSV_FILES",
    "EXTRA_CSV_FILES",
    "REPORT_FILE",
    "PARAMS_FILE",
    "WORKSPACE_FILES",
    "HYDRAULICS_FILES",
    "SUMMARY_COLUMNS",
    "TRAJECTORY_FILE",
    "write_csv",
    "write_all_csv",
    "write_report",
    "write_workspace",
    "write_hydraulics",
]

REPORT_FILE = "report.md"
PARAMS_FILE = "params.toml"

#: CSV written for each figure, in the paper's order.
CSV_FILES: Tuple[str, ...] = (
    "fig02_E.csv",
    "fig03_path.csv",
    "fig04_Edot.csv",
    "fig05_ik_q.csv",
    "fig06_ik_theta2_theta5.csv",
    "fig07_config_t0.csv",
    "fig08_config_t10.csv",
    "fig09_forward_dynamics.csv",
    "fig10_tau1.csv",
    "fig11_F4.csv",
    "fig12_F7.csv",
)
#: Extra CSVs: the forward-dynamics events, the round trip, and the
#: forward-dynamics case with the end stops (Fig. 9b) and its events.
EXTRA_CSV_FILES: Tuple[str, ...] = (
    "fig09_events.csv",
    "roundtrip.csv",
    "fig09b_forward_dynamics_end_stops.csv",
    "fig09b_events.csv",
)
#: What ``hydroarm workspace`` writes: the envelope, the extremes (and the figure).
WORKSPACE_FILES: Tuple[str, ...] = ("workspace.csv", "workspace_extremes.csv")
#: What ``hydroarm hydraulics`` writes (and the figure; with the built-in
#: trajectory also ``trajectory.csv``).
HYDRAULICS_FILES: Tuple[str, ...] = ("hydraulics.csv", "summary.csv", "summary.md")
#: The built-in trajectory, as ``hydroarm hydraulics --trajectory`` reads it.
TRAJECTORY_FILE = "trajectory.csv"

_FMT = "%.15g"


def write_csv(path: str, columns: Sequence[Tuple[str, Any]]) -> str:
    """Writes headed numeric columns (name includes the unit, e.g. ``t_s``)."""
    names = [c[0] for c in columns]
    data = np.column_stack([np.asarray(c[1], dtype=float).reshape(-1) for c in columns])
    with open(path, "w", newline="") as f:
        f.write(",".join(names) + "\n")
        for row in data:
            f.write(",".join(_FMT % v for v in row) + "\n")
    return path


def _write_text_csv(path: str, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    with open(path, "w", newline="") as f:
        f.write(",".join(header) + "\n")
        for row in rows:
            f.write(",".join(v if isinstance(v, str) else (_FMT % v) for v in row) + "\n")
    return path


def _config_rows(r: PaperResults, tc: float) -> List[List[Any]]:
    th1 = float(r.config_q[tc][0])
    rows: List[List[Any]] = [["O", 0.0, 0.0, 0.0, 0.0, 0.0]]
    for name, p in r.configs[tc].items():
        rho = float(p[0] * math.cos(th1) + p[1] * math.sin(th1))
        rows.append([name, float(p[0]), float(p[1]), float(p[2]), rho, float(p[2])])
    return rows


def write_all_csv(r: PaperResults, out_dir: str) -> List[str]:
    """Writes :data:`CSV_FILES` and :data:`EXTRA_CSV_FILES` into ``out_dir``."""
    t = r.t
    j = lambda name: os.path.join(out_dir, name)  # noqa: E731
    paths = []
    E_cols = [("t_s", t), ("x_E_m", r.E[:, 0]), ("y_E_m", r.E[:, 1]), ("z_E_m", r.E[:, 2])]
    paths.append(write_csv(j(CSV_FILES[0]), E_cols))
    paths.append(write_csv(j(CSV_FILES[1]), E_cols + [
        ("theta1_rad", r.q_in[:, 0]), ("d4_m", r.q_in[:, 1]), ("d7_m", r.q_in[:, 2]),
    ]))
    paths.append(write_csv(j(CSV_FILES[2]), [
        ("t_s", t), ("xdot_E_m_per_s", r.Edot[:, 0]), ("ydot_E_m_per_s", r.Edot[:, 1]),
        ("zdot_E_m_per_s", r.Edot[:, 2]),
    ]))
    paths.append(write_csv(j(CSV_FILES[3]), [
        ("t_s", t),
        ("x_E_target_m", r.ik_target[:, 0]), ("y_E_target_m", r.ik_target[:, 1]), ("z_E_target_m", r.ik_target[:, 2]),
        ("theta1_ik_rad", r.q_ik[:, 0]), ("d4_ik_m", r.q_ik[:, 1]), ("d7_ik_m", r.q_ik[:, 2]),
        ("theta1_input_rad", r.q_in[:, 0]), ("d4_input_m", r.q_in[:, 1]), ("d7_input_m", r.q_in[:, 2]),
        ("theta1_paper_eq8_rad", r.theta1_paper_formula),
    ]))
    paths.append(write_csv(j(CSV_FILES[4]), [
        ("t_s", t), ("theta2_rad", r.z_ik[:, 0]), ("theta5_rad", r.z_ik[:, 2]),
        ("theta2_deg", np.degrees(r.z_ik[:, 0])), ("theta5_deg", np.degrees(r.z_ik[:, 2])),
        ("theta3_rad", r.z_ik[:, 1]), ("theta6_rad", r.z_ik[:, 3]),
    ]))
    hdr = ["point", "x_m", "y_m", "z_m", "rho_m", "h_m"]
    for k, tc in enumerate(sorted(r.configs)):
        paths.append(_write_text_csv(j(CSV_FILES[5 + k]), hdr, _config_rows(r, tc)))
    fd = r.fd
    paths.append(write_csv(j(CSV_FILES[7]), [
        ("t_s", fd.t),
        ("theta1_rad", fd.q[:, 0]), ("d4_m", fd.q[:, 1]), ("d7_m", fd.q[:, 2]),
        ("theta1dot_rad_per_s", fd.qd[:, 0]), ("d4dot_m_per_s", fd.qd[:, 1]), ("d7dot_m_per_s", fd.qd[:, 2]),
        ("abs_sin_mu1_1", r.fd_sin_mu[:, 0]), ("abs_sin_mu2_1", r.fd_sin_mu[:, 1]),
    ]))
    names = ("tau1_Nm", "F4_N", "F7_N")
    for k in range(3):
        paths.append(write_csv(j(CSV_FILES[8 + k]), [
            ("t_s", t),
            (f"{names[k].split('_')[0]}_massless_cylinders_{names[k].split('_')[1]}", r.tau[CASE_MASSLESS][:, k]),
            (f"{names[k].split('_')[0]}_with_cylinder_masses_{names[k].split('_')[1]}", r.tau[CASE_MASSES][:, k]),
        ]))
    # events of the forward-dynamics run (crossings, then the terminal event)
    rows: List[List[Any]] = [[c.name, "crossing", c.t, float(c.direction)] for c in fd.crossings]
    if fd.event:
        rows.append([fd.event, "terminal", fd.t_event if fd.t_event is not None else fd.t_final, 0.0])
    paths.append(_write_text_csv(j(EXTRA_CSV_FILES[0]), ["name", "kind", "t_s", "direction"], rows))
    rt = r.roundtrip
    n = min(len(rt.t), len(r.roundtrip_q_path))
    paths.append(write_csv(j(EXTRA_CSV_FILES[1]), [
        ("t_s", rt.t[:n]),
        ("theta1_sim_rad", rt.q[:n, 0]), ("d4_sim_m", rt.q[:n, 1]), ("d7_sim_m", rt.q[:n, 2]),
        ("theta1_path_rad", r.roundtrip_q_path[:n, 0]), ("d4_path_m", r.roundtrip_q_path[:n, 1]),
        ("d7_path_m", r.roundtrip_q_path[:n, 2]),
    ]))
    S = r.fd_stops
    paths.append(write_csv(j(EXTRA_CSV_FILES[2]), [
        ("t_s", S.t),
        ("theta1_rad", S.q[:, 0]), ("d4_m", S.q[:, 1]), ("d7_m", S.q[:, 2]),
        ("theta1dot_rad_per_s", S.qd[:, 0]), ("d4dot_m_per_s", S.qd[:, 1]), ("d7dot_m_per_s", S.qd[:, 2]),
        ("abs_sin_mu1_1", r.fd_stops_sin_mu[:, 0]), ("abs_sin_mu2_1", r.fd_stops_sin_mu[:, 1]),
        ("end_stop_F4_N", r.fd_stops_force[:, 0]), ("end_stop_F7_N", r.fd_stops_force[:, 1]),
    ]))
    rows = [[c.name, "crossing", c.t, float(c.direction)] for c in S.crossings]
    if S.event:
        rows.append([S.event, "terminal", S.t_event if S.t_event is not None else S.t_final, 0.0])
    paths.append(_write_text_csv(j(EXTRA_CSV_FILES[3]), ["name", "kind", "t_s", "direction"], rows))
    return paths


# ---------------------------------------------------------------- report.md

def _figure_order() -> List[Tuple[str, str]]:
    """The figures in the report's order: the paper's, Fig. 9b after Fig. 9, then the extras."""
    figs = list(FIGURES)
    figs.insert(8, FIG09B)
    return figs + [f for f in EXTRA_FIGURES if f != FIG09B]


def _end_stops_paragraph(r: PaperResults) -> str:
    """The report's words on Fig. 9b, every number from the run."""
    N = r.numbers
    S = r.fd_stops
    lift = N.get("fd_stops_lift_off_s") or {}
    fall = [c for c in S.crossings if c.name.endswith("_min") and c.direction < 0]
    parts = []
    if fall:
        parts.append(
            "The cylinders' end stops (cushions at both ends of each stroke, docs/model.md §10.2) change the "
            "outcome of Fig. 9: both strokes start on their lower stop ("
            + ", ".join(f"`{c.name}` crossed downwards at t = {_g(c.t, 4)} s" for c in fall)
            + ") and, instead of folding loop 2 into its dead point, the arm comes to rest on the stops while "
            "the slew turns under τ1."
        )
    else:
        parts.append("With the cylinders' end stops (docs/model.md §10.2):")
    if lift:
        order = sorted(lift.items(), key=lambda x: x[1])
        words = [f"{name} lifts off its stop at **t = {t:.3f} s**" for name, t in order[:1]]
        words += [f"{name} at **t = {t:.3f} s**" for name, t in order[1:]]
        parts.append(", ".join(words) + ".")
        t4 = N.get("fd_F4_reaches_holding_s")
        if "d4" in lift and t4 is not None:
            parts.append(
                f"For d4 that is when the applied F4 = 50(20 + t) N reaches the {_g(r.holding[1], 6)} N that "
                f"holds the arm at q(0), at t = {t4:.3f} s."
            )
    else:
        parts.append("No stroke lifts off its stop.")
    if S.event:
        te = S.t_event if S.t_event is not None else S.t_final
        q = N.get("fd_stops_q_final") or [float("nan")] * 3
        s = N.get("fd_stops_sin_mu_final") or [float("nan")] * 2
        why = ""
        if S.event.startswith("loop1") and len(q) == 3:
            dom = float(r.arm.assembly_domain[0][1])
            why = (f": d4 = {_g(q[1], 6)} m has reached the end of the interval where loop 1 closes "
                   f"(d4 ≤ {_g(dom, 4)} m), short of the stroke's upper limit d4_max = {_g(float(r.params['d4_max']), 4)} m")
        parts.append(
            f"The run stops at `{S.event}` at **t = {te:.3f} s**, q = {_vec(q, 6)} (rad, m, m), "
            f"|sin μ1| = {_g(s[0], 4)}, |sin μ2| = {_g(s[1], 4)}{why}."
        )
    else:
        parts.append(f"The run reaches t = {_g(S.t_final, 6)} s.")
    parts.append(
        f"Solver: {S.message or '—'}; {len(S.t)} output points (the solver's steps, at most 10 ms apart), "
        f"{S.nfev if S.nfev is not None else '?'} force evaluations, {S.wall_s * 1e3:.1f} ms."
    )
    return " ".join(parts)


def _g(x: Optional[float], digits: int = 6) -> str:
    if x is None:
        return "—"
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return f"{x:.{digits}g}"


def _vec(v: Sequence[float], digits: int = 8) -> str:
    return "(" + ", ".join(_g(float(x) + 0.0, digits) for x in v) + ")"  # + 0.0: no "-0"


_UNITS = {
    "g": "m/s²", "theta1_min": "rad", "theta1_max": "rad", "d4_min": "m", "d4_max": "m",
    "d7_min": "m", "d7_max": "m", "dead_point_margin": "1 (a bound on \\|sin μ\\|)",
    "loop1_mode": "assembly mode", "loop2_mode": "assembly mode",
}


def _unit(name: str) -> str:
    if name in _UNITS:
        return _UNITS[name]
    if name.startswith("l"):
        return "m"
    if name.startswith("m") and name[1:].isdigit():
        return "kg"
    return ""


def write_report(
    r: PaperResults,
    out_dir: str,
    *,
    figures: Sequence[str] = (),
    command: str = "hydroarm paper",
    version: str = "",
    wall_s: Optional[float] = None,
) -> str:
    """Writes ``report.md`` into ``out_dir``; ``figures`` are the PNG names that exist."""
    N = r.numbers
    P = r.params
    L: List[str] = []
    add = L.append
    add("# hydroarm: reproduction of My & Hoan (2019)")
    add("")
    add(
        "C. A. My and V. M. Hoan, *Kinematic and dynamic analysis of a serial manipulator with local "
        "closed loop mechanisms*, Vietnam Journal of Mechanics (2019): every case of the paper, "
        "recomputed with hydroarm" + (f" {version}" if version else "") + f" by `{command}`."
    )
    add("")
    add(f"Arm: {r.params_source}.")
    if wall_s is not None:
        add(f"The run took {wall_s:.1f} s.")
    add("")

    add("## What was computed")
    add("")
    add(f"All on t ∈ [0, 10] s, {len(r.t)} samples, unless said otherwise.")
    add("")
    add("| case | inputs | figures | data |")
    add("|---|---|---|---|")
    add("| forward kinematics | θ1 = πt/18, d4 = 0.1 + 0.005t, d7 = 0.1 + 0.02t (paper §2.2) | 2–4 | `fig02_E.csv`, `fig03_path.csv`, `fig04_Edot.csv` |")
    add(f"| inverse kinematics | {r.ik_target_source} | 5–6 | `fig05_ik_q.csv`, `fig06_ik_theta2_theta5.csv` |")
    add("| configurations | the inverse-kinematics solution at t = 0 and t = 10 s | 7–8 | `fig07_config_t0.csv`, `fig08_config_t10.csv` |")
    add("| forward dynamics | τ1 = 1.5 sin 2t N·m, F4 = 50(20 + t) N, F7 = 30(20 − t) N from q(0) = "
        f"{_vec(r.fd_q0, 4)}, q̇(0) = 0 (paper §3.1; the paper gives no initial state) | 9 | `fig09_forward_dynamics.csv`, `fig09_events.csv` |")
    add("| forward dynamics with end stops | the same, with the cylinders' end-stop cushions (not in the paper's "
        f"model) | 9b | `{EXTRA_CSV_FILES[2]}`, `{EXTRA_CSV_FILES[3]}` |")
    add("| inverse dynamics | the forward-kinematics inputs, once with m3 = m4 = m6 = m7 = 0 and once with the "
        "cylinder masses (paper §3.2) | 10–12 | `fig10_tau1.csv`, `fig11_F4.csv`, `fig12_F7.csv` |")
    add("| round trip | forward dynamics driven by the inverse-dynamics forces of the path, from the path's "
        "initial state, compared with the path | — | `roundtrip.csv` |")
    add("")
    add(
        f"Forward dynamics is `Arm.simulate` (rtol and atol as passed to it; the run stops at a loop's dead "
        f"point); stroke and slew limits are recorded as crossings, not made terminal. Fig. 9 runs the paper's "
        f"model, which has no end stops (`end_stops=False`); Fig. 9b the same case with them. The parameters used are "
        f"also saved as `{PARAMS_FILE}`, which `hydroarm paper --params {PARAMS_FILE}` reads back."
    )
    add("")

    add("## Parameters")
    add("")
    add("| name | value | unit |")
    add("|---|---|---|")
    for k, v in P.items():
        add(f"| {k} | {v if isinstance(v, str) else _g(float(v), 10)} | {_unit(k)} |")
    add("")

    add("## Key numbers")
    add("")
    add("### Kinematics")
    add("")
    add(f"- E at t = 0: {_vec(N['E0_m'])} m; at t = 10 s: {_vec(N['E_end_m'])} m.")
    if "fk_vs_closed_form_max_m" in N:
        add(f"- Forward kinematics against the paper's closed-form E(t) of §2.3: max |E_fk − E_paper| = "
            f"{_g(N['fk_vs_closed_form_max_m'], 3)} m.")
    add(f"- Inverse-kinematics recovery error, max |q_ik − q_input| over the path: "
        f"**{_g(N['ik_error_max'], 3)}** (θ1 {_g(N['ik_error_theta1_rad'], 3)} rad, "
        f"d4 {_g(N['ik_error_d4_m'], 3)} m, d7 {_g(N['ik_error_d7_m'], 3)} m).")
    if N.get("paper_theta1_formula_fails_from_s") is not None:
        add(f"- The paper's θ1 formula of eq. (8) departs from the input from t = "
            f"{_g(N['paper_theta1_formula_fails_from_s'], 4)} s on (θ1 > π/2), by up to "
            f"{_g(N['paper_theta1_formula_max_error_rad'], 4)} rad (≈ π).")
    add("")

    add("### Forward dynamics (Fig. 9)")
    add("")
    h = N["holding_forces"]
    a = N["applied_forces_t0"]
    add(f"- Holding the arm still at q(0) takes τq = (τ1, F4, F7) = {_vec(h)} (N·m, N, N); "
        f"the paper's forces at t = 0 are {_vec(a)}.")
    fd = r.fd
    if fd.crossings:
        add("- Stroke/slew-limit crossings:")
        for c in fd.crossings:
            add(f"  - `{c.name}` at t = {_g(c.t, 6)} s, {c.direction_word} (direction {c.direction:+d})")
        add("  A stroke that leaves its travel would, in the machine, bottom out the cylinder; the model holds "
            "past the travel (the limits are the cylinders', not the equations'), so the crossings are recorded "
            "and the run goes on.")
    else:
        add("- No stroke or slew limit was crossed.")
    if fd.event:
        te = fd.t_event if fd.t_event is not None else fd.t_final
        s = N.get("fd_sin_mu_final") or [float("nan")] * 2
        add(f"- The run ends at **t = {te:.4f} s** at `{fd.event}`: |sin μ1| = {_g(s[0], 4)}, "
            f"|sin μ2| = {_g(s[1], 4)} (dead-point margin {_g(float(P['dead_point_margin']), 4)}), "
            f"q = {_vec(N['fd_q_final'], 6)} (rad, m, m), θ2 = {N['fd_theta2_final_deg']:.2f}°, "
            f"θ5 = {N['fd_theta5_final_deg']:.2f}°.")
    else:
        add(f"- The run reached t = {_g(fd.t_final, 6)} s without a dead point.")
    add(f"- Solver: status {fd.status!r}, message: {fd.message or '—'}; {len(fd.t)} output points, "
        f"{fd.nfev if fd.nfev is not None else '?'} force evaluations, {fd.wall_s * 1e3:.1f} ms.")
    add("")
    add("### Forward dynamics with the cylinders' end stops (Fig. 9b)")
    add("")
    add(_end_stops_paragraph(r))
    add("")

    add("### Inverse dynamics (Figs. 10–12)")
    add("")
    pk = N["peaks"]
    ch = N["peak_change_percent"]
    mm = r.case_params[CASE_MASSES]
    add("Peak |value| along the path and the time at which it occurs:")
    add("")
    add(f"| quantity | m3 = m4 = m6 = m7 = 0 | m3 = {mm['m3']:g}, m4 = {mm['m4']:g}, m6 = {mm['m6']:g}, "
        f"m7 = {mm['m7']:g} kg | change from the cylinder masses |")
    add("|---|---|---|---|")
    units = {"tau1": "N·m", "F4": "N", "F7": "N"}
    sym = {"tau1": "τ1", "F4": "F4", "F7": "F7"}
    for name in ("tau1", "F4", "F7"):
        a0, _, t0 = pk[CASE_MASSLESS][name]
        a1, _, t1 = pk[CASE_MASSES][name]
        add(f"| max \\|{sym[name]}\\| ({units[name]}) | {_g(a0, 6)} at t = {_g(t0, 3)} s | {_g(a1, 6)} at t = "
            f"{_g(t1, 3)} s | {ch[name]:+.1f} % |")
    add("")

    add("### Inverse → forward round trip")
    add("")
    rt = r.roundtrip
    add(f"Forward dynamics with τ(t) = inverse_dynamics(q(t), q̇(t), q̈(t)) of the §2.2 path (evaluated inside "
        f"the forces callable at each time), started on the path, asked to run to t = 10 s; it ran to "
        f"t = {_g(rt.t_final, 6)} s" + (f" and was ended by `{rt.event}`" if rt.event else "") + ".")
    add("")
    add(f"- max |q_sim − q_path| over the run: **{_g(N['roundtrip_error_max'], 3)}** "
        f"(θ1 {_g(N['roundtrip_error_theta1_rad'], 3)} rad, d4 {_g(N['roundtrip_error_d4_m'], 3)} m, "
        f"d7 {_g(N['roundtrip_error_d7_m'], 3)} m).")
    within = N.get("roundtrip_error_within") or {}
    parts = [f"[0, {h:g}] s: {_g(v, 3)}" for h, v in within.items() if v is not None]
    if parts:
        add("- max |q_sim − q_path| over " + "; ".join(parts) + ".")
    if N.get("roundtrip_t_error_above_1e-6_s") is not None:
        add(f"- The error first exceeds 1e-6 at t = {_g(N['roundtrip_t_error_above_1e-6_s'], 4)} s.")
    lam = N.get("growth_rate_per_s")
    pd = N.get("perturbed_deviation_at") or {}
    dev = "; ".join(f"t = {h:g} s: {_g(v, 3)}" for h, v in pd.items() if v is not None)
    pert = r.perturbed
    add(f"- The same run started {N['perturbation_m']:g} m off the path in d7: its deviation from the path is "
        + dev
        + (f"; that run ends at t = {_g(pert.t_final, 4)} s at `{pert.event}`" if pert.event else "")
        + ".")
    if lam:
        add(f"- Open loop the path is unstable: a deviation grows like exp({lam:.2f} t/s), ×{math.exp(lam):.0f} per "
            "second (least-squares fit of the logged deviation of the perturbed run). A cylinder that pushes with "
            "a force set in advance against a gravity-loaded linkage has negative stiffness. That the unperturbed "
            "run stays on the path shows how small the integrator's error is on this path (θ1, d4, d7 are linear "
            "in t); holding a path in practice takes feedback, which the paper does not have either.")
    if rt.crossings:
        add("- Crossings recorded on the way: " + ", ".join(
            f"`{c.name}` at t = {_g(c.t, 4)} s ({c.direction_word})" for c in rt.crossings) + ".")
    add(f"- {rt.wall_s * 1e3:.1f} ms of simulation, {getattr(rt, 'nfev', None) or 'several'} force evaluations "
        "(the forces callable calls `Arm.inverse_dynamics` at each one).")
    add("")

    add("## Figures")
    add("")
    have = set(figures)
    for name, caption in _figure_order():
        if name in have:
            add(f"![{caption}]({name})")
            add("")
            add(f"*{caption}.*")
            add("")
    if not have:
        add("(Figures were not drawn: `--no-figures`.)")
        add("")

    add("## Where this differs from the paper")
    add("")
    t_fail = N.get("paper_theta1_formula_fails_from_s")
    add(
        "1. **Inverse kinematics past θ1 = π/2.** The paper's eq. (8) gives θ1 = arcsin(A/√(1 + A²)) with "
        "A = y_E/x_E, which is atan(y_E/x_E) and so only ever lies in (−π/2, π/2). On the paper's own path "
        "ρE < 0 — the end effector is behind the slew axis — and θ1 = πt/18 passes π/2 at t = 9 s; from "
        "there the formula returns θ1 − π"
        + (f" (here from t = {_g(t_fail, 4)} s)" if t_fail is not None else "")
        + " and the rest of eq. (8)–(9) follows it onto the wrong branch. hydroarm's `ik_path` follows the "
        "continuous solution, which gives back the inputs (Fig. 5 shows the paper's formula dotted)."
    )
    add(
        "2. **Forward dynamics does not run 10 s.** With the paper's forces the arm cannot hold itself up: "
        f"holding it at q(0) takes F4 = {_g(h[1], 6)} N and F7 = {_g(h[2], 6)} N, more than the applied "
        f"{_g(a[1], 6)} N and {_g(a[2], 6)} N. Both strokes start on their lower limit and fall at once, "
        "loop 2 folds towards its dead point (d7 shrinks, θ5 → 180°) and the run stops where |sin μ2| "
        "reaches the dead-point margin"
        + (f", at t ≈ {te:.3f} s" if fd.event else "")
        + ". Past it the loop would have to flip into its other assembly mode, which the reference mode "
        "cannot take, so no simulation can honestly continue; the paper's Fig. 9, which runs to 10 s, "
        "cannot come from these forces and this initial state (the paper states none; q(0) = (0, 0.1, 0.1), "
        "q̇(0) = 0 is hydroarm's choice, docs/model.md §9.1)."
        + (f" With the cylinders' end stops, which the paper's model lacks (Fig. 9b), the arm rests on them "
           f"instead and the run goes on to `{r.fd_stops.event}` at t ≈ {r.fd_stops.t_final:.3f} s."
           if r.fd_stops.event else "")
    )
    add(
        "3. **The printed R of eq. (19) is garbled** (a ratio sin(θ2 − θ3)/sin(θ2 − θ3) that cancels, and "
        "entries missing). hydroarm uses the definition R = [I₃; −Φz⁻¹Φq], so that ṡ = R q̇ and Φs R = 0."
    )
    add(
        "4. **\"Ḡq\" in eq. (22) is a misprint for Ḡ**: the gravity term is Ḡ = Rᵀg(s), not a matrix "
        "times q."
    )
    add(
        "5. Not in the paper, and so choices: g = 9.81 m/s² (the paper gives none), the bodies are slender "
        "rods (docs/model.md §2.4), and the paper's black/grey curves of Figs. 10–12 are drawn black (no cylinder "
        "masses) and grey dashed (with them)."
    )
    add("")

    add("## Files")
    add("")
    add("| file | contents |")
    add("|---|---|")
    add(f"| `{REPORT_FILE}` | this report |")
    add(f"| `{PARAMS_FILE}` | the arm's parameters (hydroarm parameter file) |")
    for name, caption in _figure_order():
        if name in have:
            add(f"| `{name}` | {caption} |")
    for name, (_, caption) in zip(CSV_FILES, FIGURES):
        add(f"| `{name}` | data of {caption.split(':')[0]} |")
    add(f"| `{EXTRA_CSV_FILES[0]}` | the crossings and the terminal event of Fig. 9 |")
    add(f"| `{EXTRA_CSV_FILES[1]}` | the round trip: simulated and path coordinates |")
    add(f"| `{EXTRA_CSV_FILES[2]}` | data of Fig. 9b: q, q̇, \\|sin μ\\| and the end-stop forces |")
    add(f"| `{EXTRA_CSV_FILES[3]}` | the crossings and the terminal event of Fig. 9b |")
    add("")
    path = os.path.join(out_dir, REPORT_FILE)
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(L))
    return path


# ------------------------------------------------------------ any arm

def write_workspace(ws: Workspace, arm: Any, out_dir: str) -> List[str]:
    """Writes :data:`WORKSPACE_FILES` into ``out_dir``: ``workspace.csv``, the
    envelope (x, z of the tool point, m; a closed polygon, counter-clockwise,
    from the point of maximum reach), and ``workspace_extremes.csv``, per
    extreme its value (m), where (x, z) and the state q that attains it."""
    paths = [write_csv(os.path.join(out_dir, WORKSPACE_FILES[0]),
                       [("x_m", ws.boundary[:, 0]), ("z_m", ws.boundary[:, 1])])]
    header = ["name", "value_m", "x_m", "z_m"] + coordinate_columns(arm)
    rows = [[name, ws.extremes[name]["value"], ws.extremes[name]["x"], ws.extremes[name]["z"],
             *[float(v) for v in ws.extremes[name]["q"]]] for name in WORKSPACE_EXTREMES]
    paths.append(_write_text_csv(os.path.join(out_dir, WORKSPACE_FILES[1]), header, rows))
    return paths


def hydraulics_columns(run: HydraulicsRun, arm: Any) -> List[Tuple[str, np.ndarray]]:
    """The columns of ``hydraulics.csv``: t, q, q̇, q̈, the slew torque (an arm
    that slews), per cylinder p_a, p_b (Pa), q_a, q_b (m³/s), force (N, rigid
    + friction), power (W) and over_relief (1 or 0), then the pump's flow,
    pressure and power and the cylinders' total power."""
    tr = run.traj
    h = run.h
    cols: List[Tuple[str, np.ndarray]] = [("t_s", tr.t)]
    for names, data in ((coordinate_columns(arm), tr.q), (rate_columns(arm, 1), tr.qd), (rate_columns(arm, 2), tr.qdd)):
        cols += [(name, data[:, j]) for j, name in enumerate(names)]
    if run.slews:
        cols.append((f"{arm.coordinate_names[0]}_torque_Nm", h["slew_torque"]))
    for j, c in enumerate(run.cylinders):
        cols += [
            (f"{c}_p_a_Pa", h["p_a"][:, j]), (f"{c}_p_b_Pa", h["p_b"][:, j]),
            (f"{c}_q_a_m3_per_s", h["q_a"][:, j]), (f"{c}_q_b_m3_per_s", h["q_b"][:, j]),
            (f"{c}_force_N", h["force"][:, j]), (f"{c}_power_W", h["power"][:, j]),
            (f"{c}_over_relief_1", h["over_relief"][:, j].astype(float)),
        ]
    cols += [("pump_flow_m3_per_s", h["pump_flow"]), ("pump_pressure_Pa", h["pump_pressure"]),
             ("pump_power_W", h["pump_power"]), ("total_power_W", h["total_power"])]
    return cols


#: The columns of summary.csv.
SUMMARY_COLUMNS: Tuple[str, ...] = (
    "name", "peak_pressure_Pa", "peak_pressure_t_s", "relief_pressure_Pa", "over_relief", "over_relief_from_s",
    "peak_flow_m3_per_s", "peak_flow_t_s", "peak_force_N", "peak_power_W", "peak_power_t_s", "energy_J",
)


def _cell(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    return v


def write_hydraulics(run: HydraulicsRun, arm: Any, out_dir: str, *, figure: Optional[str] = None,
                     command: str = "hydroarm hydraulics", version: str = "", arm_source: str = "") -> List[str]:
    """Writes :data:`HYDRAULICS_FILES` into ``out_dir``: ``hydraulics.csv``
    (:func:`hydraulics_columns`), ``summary.csv`` (a row per cylinder and one
    for the pump, :data:`SUMMARY_COLUMNS`; ``over_relief`` is yes or no, an
    empty cell is a number that does not apply) and ``summary.md``."""
    paths = [write_csv(os.path.join(out_dir, HYDRAULICS_FILES[0]), hydraulics_columns(run, arm))]
    rows = []
    for c in run.cylinder_summary:
        rows.append([_cell(c.get(k)) for k in SUMMARY_COLUMNS])
    p = run.pump_summary
    rows.append(["pump", p["peak_pressure"], p["peak_pressure_t_s"], "", "", "", p["peak_flow"], p["peak_flow_t_s"],
                 "", p["peak_power"], p["peak_power_t_s"], p["energy_J"]])
    paths.append(_write_text_csv(os.path.join(out_dir, HYDRAULICS_FILES[1]), SUMMARY_COLUMNS, rows))
    paths.append(_write_hydraulics_md(run, os.path.join(out_dir, HYDRAULICS_FILES[2]), figure=figure,
                                      command=command, version=version, arm_source=arm_source))
    return paths


def _write_hydraulics_md(run: HydraulicsRun, path: str, *, figure: Optional[str], command: str, version: str,
                         arm_source: str) -> str:
    tr = run.traj
    p = run.pump_summary
    L: List[str] = []
    add = L.append
    add(f"# Hydraulics of {run.arm_name} along a trajectory")
    add("")
    add(f"Computed by `{command}`" + (f" (hydroarm {version})" if version else "") + ".")
    add("")
    add(f"- Arm: {arm_source or run.arm_name}.")
    add(f"- Trajectory: {tr.source}; {len(tr.t)} samples on [{_g(float(tr.t[0]), 6)}, {_g(float(tr.t[-1]), 6)}] s.")
    add(f"- Rates and accelerations: {tr.derivatives}.")
    add("- Model: hydraulic inverse dynamics (`Arm.hydraulic_inverse_dynamics`, docs/model.md §10.3): each "
        "cylinder's force is its rigid-body force plus friction; meter-in: the valve meters oil into the loaded "
        "chamber, the other returns at the back pressure; the pump feeds every moving cylinder's inflow chamber "
        "at the highest of their pressures, without valve losses. Pressures are absolute.")
    add("")
    add("| cylinder | peak pressure (MPa) | at t (s) | relief (MPa) | over relief | peak inflow (L/min) | "
        "peak \\|force\\| (kN) | peak \\|power\\| (kW) | ∫ power dt (kJ) |")
    add("|---|---|---|---|---|---|---|---|---|")
    for c in run.cylinder_summary:
        over = "no" if not c["over_relief"] else (
            f"**yes**, from t = {_g(c['over_relief_from_s'], 4)} s ({c['over_relief_samples']} of {len(tr.t)} samples)")
        add(f"| {c['name']} | {c['peak_pressure_Pa'] / 1e6:.4g} | {_g(c['peak_pressure_t_s'], 4)} | "
            f"{c['relief_pressure_Pa'] / 1e6:.4g} | {over} | {c['peak_flow_m3_per_s'] * 6e4:.4g} | "
            f"{abs(c['peak_force_N']) / 1e3:.4g} | {abs(c['peak_power_W']) / 1e3:.4g} | {c['energy_J'] / 1e3:.4g} |")
    add("")
    add(f"- Pump: peak flow {p['peak_flow'] * 6e4:.4g} L/min (t = {_g(p['peak_flow_t_s'], 4)} s), peak pressure "
        f"{p['peak_pressure'] / 1e6:.4g} MPa (t = {_g(p['peak_pressure_t_s'], 4)} s), peak power "
        f"{p['peak_power'] / 1e3:.4g} kW (t = {_g(p['peak_power_t_s'], 4)} s).")
    add(f"- **Energy used**, ∫ pump power dt (trapezoid over the samples): **{p['energy_J'] / 1e3:.6g} kJ**; "
        f"the cylinders' ∫ Σ F ḋ dt: {p['cylinder_energy_J'] / 1e3:.6g} kJ (the difference is throttled in the "
        "valves: every moving cylinder is fed at the pump's one pressure, the highest any of them needs, and work "
        "that a load does on its cylinder is not returned to the pump).")
    if run.slews:
        add(f"- Slew (not fed by this pump): peak |torque| {abs(p['peak_slew_torque_Nm']):.4g} N·m, "
            f"∫ τ θ̇ dt = {p['slew_energy_J'] / 1e3:.4g} kJ.")
    over = [c for c in run.cylinder_summary if c["over_relief"]]
    if over:
        add("- **Over relief**: " + "; ".join(
            f"{c['name']} from t = {_g(c['over_relief_from_s'], 4)} s, up to {c['peak_pressure_Pa'] / 1e6:.4g} MPa "
            f"against a relief of {c['relief_pressure_Pa'] / 1e6:.4g} MPa" for c in over)
            + ": the motion is not possible as asked (the relief valves would open).")
    else:
        add("- No cylinder's loaded chamber goes over its relief pressure.")
    add("")
    add("Peaks are over the samples; a flow is the inflow the pump feeds (q_a extending, −q_b retracting), "
        "a force or power the largest in magnitude (signed in `summary.csv`).")
    add("")
    if figure:
        add(f"![pressures, flows and powers against time]({figure})")
        add("")
    add("Files: `hydraulics.csv` (per sample: t, q, q̇, q̈, every cylinder's p_a, p_b, q_a, q_b, force, power, "
        "over_relief; the pump's flow, pressure and power), `summary.csv` (a row per cylinder and the pump)"
        + (f", `{figure}`" if figure else "") + ".")
    add("")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(L))
    return path
