"""CSV files and ``report.md`` for a :class:`hydroarm.analysis.PaperResults`.

Pure Python; every number written here was computed by the native module.
"""

from __future__ import annotations

import math
import os
from typing import Any, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from .analysis import CASE_MASSES, CASE_MASSLESS, PaperResults
from .figures import EXTRA_FIGURES, FIGURES

__all__ = ["CSV_FILES", "EXTRA_CSV_FILES", "REPORT_FILE", "PARAMS_FILE", "write_csv", "write_all_csv", "write_report"]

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
#: Extra CSVs: the forward-dynamics events and the round trip.
EXTRA_CSV_FILES: Tuple[str, ...] = ("fig09_events.csv", "roundtrip.csv")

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
    return paths


# ---------------------------------------------------------------- report.md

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
    add("| inverse dynamics | the forward-kinematics inputs, once with m3 = m4 = m6 = m7 = 0 and once with the "
        "cylinder masses (paper §3.2) | 10–12 | `fig10_tau1.csv`, `fig11_F4.csv`, `fig12_F7.csv` |")
    add("| round trip | forward dynamics driven by the inverse-dynamics forces of the path, from the path's "
        "initial state, compared with the path | — | `roundtrip.csv` |")
    add("")
    add(
        f"Forward dynamics is `Arm.simulate` (rtol and atol as passed to it; the run stops at a loop's dead "
        f"point); stroke and slew limits are recorded as crossings, not made terminal. The parameters used are "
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
    for name, caption in FIGURES + EXTRA_FIGURES:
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
        "q̇(0) = 0 is MODEL.md's choice)."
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
        "rods (MODEL.md §4), and the paper's black/grey curves of Figs. 10–12 are drawn black (no cylinder "
        "masses) and grey dashed (with them)."
    )
    add("")

    add("## Files")
    add("")
    add("| file | contents |")
    add("|---|---|")
    add(f"| `{REPORT_FILE}` | this report |")
    add(f"| `{PARAMS_FILE}` | the arm's parameters (hydroarm parameter file) |")
    for name, caption in FIGURES + EXTRA_FIGURES:
        if name in have:
            add(f"| `{name}` | {caption} |")
    for name, (_, caption) in zip(CSV_FILES, FIGURES):
        add(f"| `{name}` | data of {caption.split(':')[0]} |")
    add(f"| `{EXTRA_CSV_FILES[0]}` | the crossings and the terminal event of Fig. 9 |")
    add(f"| `{EXTRA_CSV_FILES[1]}` | the round trip: simulated and path coordinates |")
    add("")
    path = os.path.join(out_dir, REPORT_FILE)
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(L))
    return path
