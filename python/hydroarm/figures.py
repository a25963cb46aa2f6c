"""Figures 2–12 of the paper (and 9b), drawn from a :class:`hydroarm.paper_cases.PaperResults`;
the figures of ``hydroarm workspace`` and ``hydroarm hydraulics`` for any arm.

matplotlib with the Agg backend; nothing is computed here beyond unit
conversion for the axes and the drawing of the arm from the points that
``Arm.points`` gives.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Tuple

import numpy as np

from .hydraulics import HydraulicsRun
from .paper_cases import CASE_MASSES, CASE_MASSLESS, PaperResults
from .workspace import Workspace

__all__ = [
    "FIGURES",
    "EXTRA_FIGURES",
    "FIG09B",
    "WORKSPACE_FIGURE",
    "HYDRAULICS_FIGURE",
    "draw_arm",
    "require_matplotlib",
    "write_all",
    "write_workspace_figure",
    "write_hydraulics_figure",
]

#: File name and caption of every figure, in the paper's order.
FIGURES: Tuple[Tuple[str, str], ...] = (
    ("fig02_E.png", "Fig. 2: end-effector position E(t)"),
    ("fig03_path.png", "Fig. 3: path of E in the workspace"),
    ("fig04_Edot.png", "Fig. 4: end-effector velocity dE/dt"),
    ("fig05_ik_q.png", "Fig. 5: θ1, d4, d7 from inverse kinematics"),
    ("fig06_ik_theta2_theta5.png", "Fig. 6: θ2, θ5 from inverse kinematics"),
    ("fig07_config_t0.png", "Fig. 7: the arm at t = 0"),
    ("fig08_config_t10.png", "Fig. 8: the arm at t = 10 s"),
    ("fig09_forward_dynamics.png", "Fig. 9: forward dynamics under the paper's forces"),
    ("fig10_tau1.png", "Fig. 10: slew torque τ1"),
    ("fig11_F4.png", "Fig. 11: cylinder-1 force F4"),
    ("fig12_F7.png", "Fig. 12: cylinder-2 force F7"),
)
#: The paper's forward-dynamics case with the cylinders' end stops (not in the paper).
FIG09B: Tuple[str, str] = (
    "fig09b_forward_dynamics_end_stops.png",
    "Fig. 9b: forward dynamics under the paper's forces, with the cylinders' end stops",
)
#: Figures that are not in the paper.
EXTRA_FIGURES: Tuple[Tuple[str, str], ...] = (
    ("roundtrip_error.png", "Round trip: forward dynamics under the inverse-dynamics forces of the path"),
    FIG09B,
)
#: The figure of ``hydroarm workspace``.
WORKSPACE_FIGURE = "workspace.png"
#: The figure of ``hydroarm hydraulics``.
HYDRAULICS_FIGURE = "hydraulics.png"

_DPI = 110
_CASE_STYLE = {
    CASE_MASSLESS: dict(color="black", lw=1.8, ls="-", label="m3 = m4 = m6 = m7 = 0"),
    CASE_MASSES: dict(color="0.55", lw=2.4, ls="--", label="with cylinder masses"),
}


def require_matplotlib() -> Any:
    """Imports matplotlib with the Agg backend, or raises ImportError saying how to get it."""
    try:
        import matplotlib
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "the figures need matplotlib: pip install 'hydroarm[figures]' (or pip install matplotlib); "
            "`hydroarm paper --no-figures` writes the CSVs and the report without them"
        ) from e
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, out_dir: str, name: str) -> str:
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=_DPI)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _case_label(r: PaperResults, case: str) -> str:
    if case == CASE_MASSLESS:
        return "m3 = m4 = m6 = m7 = 0"
    m = r.case_params[case]
    return "m3 = {m3:g}, m4 = {m4:g}, m6 = {m6:g}, m7 = {m7:g} kg".format(**m)


def write_all(r: PaperResults, out_dir: str) -> List[str]:
    """Draws every figure of :data:`FIGURES` into ``out_dir``; returns the paths."""
    plt = require_matplotlib()
    plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3})
    paths = [
        _fig02(plt, r, out_dir),
        _fig03(plt, r, out_dir),
        _fig04(plt, r, out_dir),
        _fig05(plt, r, out_dir),
        _fig06(plt, r, out_dir),
        _fig_config(plt, r, out_dir, 0),
        _fig_config(plt, r, out_dir, 1),
        _fig09(plt, r, out_dir),
    ]
    for j in range(len(FIGURES) - 8):
        paths.append(_fig_force(plt, r, out_dir, j))
    paths.append(_fig_roundtrip(plt, r, out_dir))
    paths.append(_fig09b(plt, r, out_dir))
    return paths


def _against_time(plt: Any, out: str, k: int, t: np.ndarray, curves: List[Tuple[np.ndarray, Dict[str, Any]]],
                  ylabel: str, title_suffix: str = "") -> str:
    """Figure ``k`` of :data:`FIGURES`: each curve (values, ``plot``'s
    keywords) against the time ``t``, in one panel."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for y, style in curves:
        ax.plot(t, y, **style)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(FIGURES[k][1] + title_suffix)
    ax.legend()
    fig.tight_layout()
    return _save(fig, out, FIGURES[k][0])


def _fig02(plt: Any, r: PaperResults, out: str) -> str:
    curves = [(r.E[:, j], {"color": c, "lw": 1.8, "label": f"${lab}$"})
              for j, (lab, c) in enumerate(zip(("x_E", "y_E", "z_E"), ("C0", "C1", "C2")))]
    return _against_time(plt, out, 0, r.t, curves, "position of E (m)")


def _fig03(plt: Any, r: PaperResults, out: str) -> str:
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    E = r.E
    ax.plot(E[:, 0], E[:, 1], E[:, 2], color="C0", lw=2, label="path of E, t = 0 … 10 s")
    ax.plot(E[:, 0], E[:, 1], 0.0 * E[:, 2], color="C0", lw=1, ls=":", label="its shadow on the floor z = 0")
    fmt = lambda p: ", ".join(f"{v + 0.0:.3f}" for v in p)  # noqa: E731  (+0.0: no "-0.000")
    ax.scatter(*E[0], color="green", s=40, label=f"t = 0: ({fmt(E[0])}) m")
    ax.scatter(*E[-1], color="red", s=40, label=f"t = {r.t[-1]:g} s: ({fmt(E[-1])}) m")
    l1 = float(r.params["l1"])
    ax.plot([0, 0], [0, 0], [0, l1], color="0.4", lw=4, label="column (slew axis z)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(FIGURES[1][1])
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return _save(fig, out, FIGURES[1][0])


def _fig04(plt: Any, r: PaperResults, out: str) -> str:
    curves = [(r.Edot[:, j], {"lw": 1.8, "label": f"${lab}$"})
              for j, lab in enumerate(("\\dot x_E", "\\dot y_E", "\\dot z_E"))]
    return _against_time(plt, out, 2, r.t, curves, "velocity of E (m/s)")


def _fig05(plt: Any, r: PaperResults, out: str) -> str:
    fig, axes = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True)
    labels = (("$\\theta_1$", "rad"), ("$d_4$", "m"), ("$d_7$", "m"))
    for j, (ax, (lab, unit)) in enumerate(zip(axes, labels)):
        ax.plot(r.t, r.q_ik[:, j], color="C0", lw=2.2, label=f"{lab} from inverse kinematics")
        ax.plot(r.t, r.q_in[:, j], color="k", lw=1, ls="--", label=f"{lab} input of §2.2")
        if j == 0:
            ax.plot(
                r.t, r.theta1_paper_formula, color="C3", lw=1.2, ls=":",
                label="paper's eq. (8): arcsin(A/√(1+A²)) — wrong past π/2",
            )
            ax.axhline(np.pi / 2, color="0.5", lw=0.8)
        ax.set_ylabel(f"{lab} ({unit})")
        ax.legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("time t (s)")
    axes[0].set_title(FIGURES[3][1])
    fig.tight_layout()
    return _save(fig, out, FIGURES[3][0])


def _fig06(plt: Any, r: PaperResults, out: str) -> str:
    curves = [(np.degrees(r.z_ik[:, 0]), {"color": "C0", "lw": 2, "label": "$\\theta_2$ (boom)"}),
              (np.degrees(r.z_ik[:, 2]), {"color": "C1", "lw": 2, "label": "$\\theta_5$ (arm, relative to boom)"})]
    return _against_time(plt, out, 4, r.t, curves, "angle (deg)")


def _in_plane(p: np.ndarray, theta1: float) -> Tuple[float, float]:
    """(rho, h) of a world point in the arm plane at slew angle theta1."""
    return float(p[0] * np.cos(theta1) + p[1] * np.sin(theta1)), float(p[2])


def _fig_config(plt: Any, r: PaperResults, out: str, which: int) -> str:
    tc = sorted(r.configs)[which]
    name, caption = FIGURES[5 + which]
    pts = r.configs[tc]
    q = r.config_q[tc]
    z = r.config_z[tc]
    th1 = float(q[0])
    P = r.params
    side = {k: np.array(_in_plane(v, th1)) for k, v in pts.items()}
    top = {k: np.array([v[0], v[1]]) for k, v in pts.items()}
    O3 = np.zeros(3)

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5.6), gridspec_kw={"width_ratios": [1.35, 1]})

    def draw(ax: Any, P2: Dict[str, np.ndarray], base: np.ndarray, planar: bool) -> None:
        def seg(a: np.ndarray, b: np.ndarray, **kw: Any) -> None:
            ax.plot([a[0], b[0]], [a[1], b[1]], solid_capstyle="round", **kw)

        def along(a: np.ndarray, b: np.ndarray, length: float, from_end: bool = False) -> Tuple[np.ndarray, np.ndarray]:
            # the sub-segment of length `length` of a->b, from a (or ending at b)
            u = (b - a) / max(np.linalg.norm(b - a), 1e-12)
            return (b - length * u, b) if from_end else (a, a + length * u)

        # column; boom B-H-C-F and arm F-G-E (in the top view all of them lie
        # on one line: the arm is drawn wide beneath, the boom narrower on top)
        seg(base, P2["B"], color="0.35", lw=9, label="column (link 1)")
        seg(P2["F"], P2["E"], color="C2", lw=6 if planar else 10, zorder=1, label="arm (link 5)")
        seg(P2["B"], P2["F"], color="C0", lw=7 if planar else 5, zorder=2, label="boom (link 2)")
        if planar:
            # cylinders, barrel (thick) and rod (thin) drawn along their axis
            b1 = along(P2["A"], P2["C"], float(P["l3"]))
            r1 = along(P2["A"], P2["C"], float(P["l4"]), from_end=True)
            b2 = along(P2["H"], P2["G"], float(P["l6"]))
            r2 = along(P2["H"], P2["G"], float(P["l7"]), from_end=True)
            # barrels thick and light, rods thin and dark on top: the part of
            # the rod inside the barrel shows through
            seg(*b1, color="C1", lw=9, zorder=3, label="cylinder barrels (links 3, 6)")
            seg(*b2, color="C1", lw=9, zorder=3)
            seg(*r1, color="0.15", lw=2.5, zorder=4, label="cylinder rods (links 4, 7)")
            seg(*r2, color="0.15", lw=2.5, zorder=4)
        else:
            seg(P2["A"], P2["C"], color="C1", lw=2, zorder=3, label="cylinders (A-C, H-G)")
            seg(P2["H"], P2["G"], color="C1", lw=2, zorder=3)
        for k, v in P2.items():
            if k == "E":
                ax.plot(*v, marker="*", ms=14, color="C3", zorder=5)
            else:
                ax.plot(*v, marker="o", ms=7, mfc="white", mec="k", zorder=5)

    draw(ax, side, np.array([0.0, 0.0]), True)
    ax.axhline(0.0, color="k", lw=1)
    # pin labels, nudged apart
    offsets = {"A": (-14, -4), "B": (-14, 6), "C": (6, -12), "H": (-4, 8), "F": (6, 6), "G": (6, 6), "E": (8, -4)}
    for k, v in side.items():
        ax.annotate(k, v, xytext=offsets.get(k, (6, 6)), textcoords="offset points", fontsize=11, weight="bold")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("ρ: distance along the arm plane's axis e_r (m)")
    ax.set_ylabel("height h (m)")
    ax.set_title("side view in the arm plane")
    ax.legend(fontsize=8, loc="best")

    draw(bx, top, O3[:2], False)
    for k in ("F", "E"):
        bx.annotate(k, top[k], xytext=(6, 6), textcoords="offset points", fontsize=11, weight="bold")
    bx.annotate("O (slew axis)", (0, 0), xytext=(6, -14), textcoords="offset points", fontsize=9)
    reach = max(float(np.max(np.abs(np.array(list(top.values()))))), 0.2) * 1.25
    # the slew angle: from the x axis to the arm plane's axis e_r
    rr = 0.3 * reach
    bx.plot([0, 1.5 * rr], [0, 0], color="C4", lw=1, ls="--")
    arc = np.linspace(0.0, th1, 60)
    bx.plot(rr * np.cos(arc), rr * np.sin(arc), color="C4", lw=1.2)
    mid = 0.5 * th1
    bx.annotate(f"θ1 = {np.degrees(th1):.1f}°", (rr * np.cos(mid), rr * np.sin(mid)), xytext=(6, 12),
                textcoords="offset points", color="C4", fontsize=9)
    bx.set_xlim(-reach, reach)
    bx.set_ylim(-reach, reach)
    bx.set_aspect("equal")
    bx.set_xlabel("x (m)")
    bx.set_ylabel("y (m)")
    bx.set_title("top view")
    bx.legend(fontsize=8, loc="lower right")

    fig.suptitle(
        f"{caption}: θ1 = {np.degrees(q[0]):.1f}°, d4 = {q[1]:.3f} m, d7 = {q[2]:.3f} m; "
        f"θ2 = {np.degrees(z[0]):.1f}°, θ5 = {np.degrees(z[2]):.1f}°"
    )
    fig.tight_layout()
    return _save(fig, out, name)


def _fig09(plt: Any, r: PaperResults, out: str) -> str:
    fd = r.fd
    P = r.params
    fig, axes = plt.subplots(4, 1, figsize=(7.5, 9.5), sharex=True)
    labels = (("$\\theta_1$", "rad"), ("$d_4$", "m"), ("$d_7$", "m"))
    limits = {
        0: (("theta1_min", P["theta1_min"]), ("theta1_max", P["theta1_max"])),
        1: (("d4_min", P["d4_min"]), ("d4_max", P["d4_max"])),
        2: (("d7_min", P["d7_min"]), ("d7_max", P["d7_max"])),
    }
    coord_of = {"theta1": 0, "d4": 1, "d7": 2}
    for j, (ax, (lab, unit)) in enumerate(zip(axes[:3], labels)):
        ax.plot(fd.t, fd.q[:, j], color="C0", lw=2, label=f"{lab}(t)")
        lo = min(float(np.min(fd.q[:, j])), 0.0 if j == 0 else 0.0)
        hi = max(float(np.max(fd.q[:, j])), 0.0)
        span = max(hi - lo, 1e-3)
        for lname, val in limits[j]:
            if lo - 0.5 * span <= float(val) <= hi + 0.5 * span:
                ax.axhline(float(val), color="C3", lw=1, ls="--", label=f"stroke limit {lname} = {float(val):g} {unit}")
        ax.set_ylabel(f"{lab} ({unit})")
    axes[3].plot(fd.t, fd_sin(r, 0), color="C0", lw=2, label="|sin μ1| (loop 1)")
    axes[3].plot(fd.t, fd_sin(r, 1), color="C1", lw=2, label="|sin μ2| (loop 2)")
    axes[3].axhline(float(P["dead_point_margin"]), color="C3", lw=1, ls="--", label=f"dead-point margin {float(P['dead_point_margin']):g}")
    axes[3].set_ylabel("|sin μ| (1)")
    axes[3].set_xlabel("time t (s)")
    # crossings: marker on the coordinate's panel, vertical line on every panel
    for c in fd.crossings:
        j = next((v for k, v in coord_of.items() if c.name.startswith(k + "_")), None)
        for ax in axes:
            ax.axvline(c.t, color="0.5", lw=0.8, ls=":")
        if j is not None and c.q is not None:
            axes[j].plot(c.t, c.q[j], marker="v" if c.direction < 0 else "^", ms=10, color="C3", zorder=5,
                         label=f"crosses {c.name} ({c.direction_word}) at t = {c.t:.4g} s")
    if fd.event:
        te = fd.t_event if fd.t_event is not None else fd.t_final
        for ax in axes:
            ax.axvline(te, color="k", lw=1.2, ls="-.")
        for j in range(3):
            axes[j].plot(fd.t[-1], fd.q[-1, j], marker="X", ms=11, color="k", zorder=6,
                         label=f"{fd.event}: run ends, t = {te:.4f} s" if j == 2 else None)
        k = 1 if "loop2" in fd.event else 0
        axes[3].plot(fd.t[-1], fd_sin(r, k)[-1], marker="X", ms=11, color="k", zorder=6,
                     label=f"{fd.event} at t = {te:.4f} s")
    for ax in axes:
        ax.legend(fontsize=7.5, loc="best")
    axes[0].set_title(
        "Fig. 9: forward dynamics, τ1 = 1.5 sin 2t N·m, F4 = 50(20+t) N, F7 = 30(20−t) N\n"
        f"from q(0) = ({r.fd_q0[0]:g}, {r.fd_q0[1]:g}, {r.fd_q0[2]:g}), q̇(0) = 0", fontsize=10,
    )
    fig.tight_layout()
    return _save(fig, out, FIGURES[7][0])


def fd_sin(r: PaperResults, k: int) -> np.ndarray:
    return r.fd_sin_mu[:, k]


def _fig_force(plt: Any, r: PaperResults, out: str, j: int) -> str:
    sym, unit = (("$\\tau_1$", "N·m"), ("$F_4$", "N"), ("$F_7$", "N"))[j]
    curves = [(r.tau[case][:, j], {**_CASE_STYLE[case], "label": _case_label(r, case)})
              for case in (CASE_MASSLESS, CASE_MASSES)]
    return _against_time(plt, out, 8 + j, r.t, curves, f"{sym} ({unit})", " along the path of §2.2")


def _fig_roundtrip(plt: Any, r: PaperResults, out: str) -> str:
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for sim, path, ls, what in ((r.roundtrip, r.roundtrip_q_path, "-", "started on the path"),
                                (r.perturbed, r.perturbed_q_path, "--",
                                 f"started {r.numbers['perturbation_m']:g} m off in d7")):
        n = min(len(sim.t), len(path))
        err = np.abs(sim.q[:n] - path[:n])
        for j, (lab, unit) in enumerate((("θ1", "rad"), ("d4", "m"), ("d7", "m"))):
            ax.semilogy(sim.t[:n], np.maximum(err[:, j], 1e-17), color=f"C{j}", ls=ls, lw=1.5,
                        label=f"{lab} ({unit}), {what}")
        if sim.event:
            ax.axvline(sim.t_final, color="k", ls="-.", lw=1, label=f"{sim.event} at t = {sim.t_final:.3f} s ({what})")
    lam = r.numbers.get("growth_rate_per_s")
    if lam:
        ax.text(0.02, 0.97, f"open loop, a deviation grows ≈ exp({lam:.2f} t/s)", transform=ax.transAxes,
                va="top", fontsize=9)
    ax.set_ylim(1e-17, 10)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("|q_sim − q_path| (rad or m)")
    ax.set_title(EXTRA_FIGURES[0][1], fontsize=10)
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    fig.tight_layout()
    return _save(fig, out, EXTRA_FIGURES[0][0])


def _fig09b(plt: Any, r: PaperResults, out: str) -> str:
    """Fig. 9b: the case of Fig. 9 with the end stops: q(t) with the stroke
    limits, the lift-offs and the end, and the cushions' forces."""
    S = r.fd_stops
    P = r.params
    fig, axes = plt.subplots(4, 1, figsize=(7.5, 9.5), sharex=True)
    labels = (("$\\theta_1$", "rad"), ("$d_4$", "m"), ("$d_7$", "m"))
    limits = {1: (P["d4_min"], P["d4_max"]), 2: (P["d7_min"], P["d7_max"])}
    for j, (ax, (lab, unit)) in enumerate(zip(axes[:3], labels)):
        ax.plot(S.t, S.q[:, j], color="C0", lw=2, label=f"{lab}(t)")
        if j in limits:
            ax.axhline(float(limits[j][0]), color="C3", lw=1, ls="--",
                       label=f"end stop at the stroke's lower limit, {float(limits[j][0]):g} {unit}")
        ax.set_ylabel(f"{lab} ({unit})")
    coord_of = {"d4": 1, "d7": 2}
    lift = r.numbers.get("fd_stops_lift_off_s", {})
    for c in S.crossings:
        base = c.name.rsplit("_", 1)[0]
        j = coord_of.get(base)
        if j is None or c.q is None or c.t <= 0:
            continue
        for ax in axes:
            ax.axvline(c.t, color="0.5", lw=0.8, ls=":")
        word = "lifts off its stop" if base in lift and c.direction > 0 else f"crosses {c.name}"
        axes[j].plot(c.t, c.q[j], marker="^" if c.direction > 0 else "v", ms=10, color="C3", zorder=5,
                     label=f"{base} {word} at t = {c.t:.4g} s")
    names = ("cylinder 1 (d4)", "cylinder 2 (d7)")
    for k in range(min(2, r.fd_stops_force.shape[1])):
        axes[3].plot(S.t, r.fd_stops_force[:, k], color=f"C{k}", lw=2, label=f"end-stop force on {names[k]}")
    axes[3].set_ylabel("end-stop force (N)")
    axes[3].set_xlabel("time t (s)")
    if S.event:
        te = S.t_event if S.t_event is not None else S.t_final
        for ax in axes:
            ax.axvline(te, color="k", lw=1.2, ls="-.")
        for j in range(3):
            axes[j].plot(S.t[-1], S.q[-1, j], marker="X", ms=11, color="k", zorder=6,
                         label=f"{S.event}: run ends, t = {te:.4f} s" if j == 1 else None)
    for ax in axes:
        ax.legend(fontsize=7.5, loc="best")
    axes[0].set_title(
        "Fig. 9b: the forces of Fig. 9 with the cylinders' end stops\n"
        f"from q(0) = ({r.fd_q0[0]:g}, {r.fd_q0[1]:g}, {r.fd_q0[2]:g}), q̇(0) = 0: the arm rests on the stops",
        fontsize=10,
    )
    fig.tight_layout()
    return _save(fig, out, FIG09B[0])


# ------------------------------------------------------------ any arm

def _hull(pts: np.ndarray) -> np.ndarray:
    """Convex hull of 2-D points (Andrew's monotone chain), counter-clockwise."""
    P = sorted(set(map(tuple, np.round(pts, 12))))
    if len(P) <= 2:
        return np.array(P)

    def half(seq: List[Tuple[float, float]]) -> List[Tuple[float, float]]:
        h: List[Tuple[float, float]] = []
        for p in seq:
            while len(h) >= 2 and ((h[-1][0] - h[-2][0]) * (p[1] - h[-2][1])
                                   - (h[-1][1] - h[-2][1]) * (p[0] - h[-2][0])) <= 0:
                h.pop()
            h.append(p)
        return h

    lower, upper = half(P), half(P[::-1])
    return np.array(lower[:-1] + upper[:-1])


def draw_arm(ax: Any, arm: Any, q: np.ndarray, *, color: str = "0.35", alpha: float = 0.35,
             label: str = "") -> None:
    """Draws the arm at q in its plane (ρ, h): each link as the hull of its
    points, each cylinder as the line between its pins, each four-bar's rocker
    and coupler; the base as the hull of its points and the foot of the slew
    axis."""
    pts = {k: np.asarray(v, dtype=float) for k, v in arm.points(q).items()}
    th = float(q[0]) if arm.slews else 0.0
    c, s_ = np.cos(th), np.sin(th)
    plane = {k: np.array([v[0] * c + v[1] * s_, v[2]]) for k, v in pts.items()}
    d = arm.description
    base = [plane[k] for k in d["base"].get("points", {}) if k in plane] + [np.zeros(2)]
    hb = _hull(np.array(base))
    ax.fill(hb[:, 0], hb[:, 1], color=color, alpha=alpha * 0.7, lw=0)
    first = True
    for link in d["links"]:
        names = [link["pivot"]] + list(link.get("points", {}))
        P = np.array([plane[k] for k in names if k in plane])
        h = _hull(P)
        if len(h) >= 3:
            ax.fill(h[:, 0], h[:, 1], color=color, alpha=alpha, lw=0.8, ec=color,
                    label=label if first else None)
        else:
            ax.plot(h[:, 0], h[:, 1], color=color, lw=4, alpha=alpha, label=label if first else None)
        first = False
        cyl = link["cylinder"]
        a, b = plane.get(cyl["from"]), plane.get(cyl["to"])
        if a is not None and b is not None:
            ax.plot([a[0], b[0]], [a[1], b[1]], color="C1", lw=3, alpha=0.8, solid_capstyle="round")
        lk = link.get("linkage")
        if lk:
            chain = [plane.get(lk[k]) for k in ("rocker_pivot", "pin", "coupler_pin")]
            if all(p is not None for p in chain):
                ax.plot([p[0] for p in chain], [p[1] for p in chain], color=color, lw=1.5, alpha=0.9)
    tool = plane.get(arm.tool_name)
    if tool is not None:
        ax.plot(*tool, marker="o", ms=5, color="C3", zorder=6)


def write_workspace_figure(ws: Workspace, arm: Any, path: str, *, dpi: int = 100) -> str:
    """Draws the workspace (:class:`~hydroarm.workspace.Workspace`) as an
    excavator spec sheet does: reach (horizontal) against height, the
    envelope, the ground line, the slew axis, the extremes, and the arm at the
    pose of maximum reach."""
    plt = require_matplotlib()
    plt.rcParams.update({"font.size": 9, "axes.grid": True, "grid.alpha": 0.3})
    fig, ax = plt.subplots(figsize=(7, 6.2))
    B = ws.boundary
    ax.fill(B[:, 0], B[:, 1], color="C0", alpha=0.12, lw=0)
    ax.plot(B[:, 0], B[:, 1], color="C0", lw=2, label=f"envelope of the tool point {ws.tool}")
    ax.axhline(ws.ground, color="0.25", lw=1.2)
    ax.axvline(0.0, color="0.5", lw=0.8, ls="-.")
    ex = ws.extremes
    draw_arm(ax, arm, ex["max_reach"]["q"], label="the arm at maximum reach")
    marks = (("max_reach", "maximum reach", "v"), ("max_height", "maximum height", "^"),
             ("max_depth", "maximum depth", "s"))
    for key, words, mk in marks:
        e = ex[key]
        if key == "max_depth" and e["value"] <= 0:
            continue
        ax.plot(e["x"], e["z"], marker=mk, ms=8, color="C3", ls="none", zorder=7,
                label=f"{words} {e['value']:.3f} m")
    r = ex["max_reach"]
    ax.annotate("", xy=(r["x"], ws.ground), xytext=(0.0, ws.ground),
                arrowprops=dict(arrowstyle="<->", color="C3", lw=1))
    ax.set_aspect("equal", adjustable="datalim")
    if arm.slews:
        ax.set_xlabel("reach x from the slew axis (m)")
        ax.set_ylabel("height z above the slew axis' foot (m)")
        ax.set_title(f"Workspace of {ws.arm_name} in its plane, slew at 0", fontsize=10)
    else:
        ax.set_xlabel("reach x (m)")
        ax.set_ylabel("height z (m)")
        ax.set_title(f"Workspace of {ws.arm_name} in its plane", fontsize=10)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def write_hydraulics_figure(run: HydraulicsRun, path: str, *, dpi: int = _DPI) -> str:
    """Pressures, flows and powers against time along the trajectory of a
    :class:`~hydroarm.hydraulics.HydraulicsRun`: each cylinder's p_a (solid),
    p_b (dashed) and relief pressure (dotted), the flows q_a, q_b and the
    pump's, the powers and the pump's; states over relief shaded."""
    plt = require_matplotlib()
    plt.rcParams.update({"font.size": 9, "axes.grid": True, "grid.alpha": 0.3})
    h = run.h
    t = run.traj.t
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for j, name in enumerate(run.cylinders):
        col = f"C{j}"
        axes[0].plot(t, h["p_a"][:, j] / 1e6, color=col, lw=1.8, label=f"{name}: p_a")
        axes[0].plot(t, h["p_b"][:, j] / 1e6, color=col, lw=1.2, ls="--", label=f"{name}: p_b")
        axes[1].plot(t, h["q_a"][:, j] * 6e4, color=col, lw=1.8, label=f"{name}: q_a into A")
        axes[1].plot(t, h["q_b"][:, j] * 6e4, color=col, lw=1.2, ls="--", label=f"{name}: q_b out of B")
        axes[2].plot(t, h["power"][:, j] / 1e3, color=col, lw=1.6, label=f"{name}")
        over = h["over_relief"][:, j]
        if over.any():
            for ax in axes:
                ax.fill_between(t, 0, 1, where=over, color="C3", alpha=0.12, transform=ax.get_xaxis_transform(),
                                label=f"{name} over relief" if ax is axes[0] else None)
    for v in sorted(set(np.round(run.relief, 3).tolist())):
        who = [c for c, r in zip(run.cylinders, run.relief) if round(float(r), 3) == v]
        axes[0].axhline(v / 1e6, color="C3", lw=1, ls=":",
                        label=f"relief {v / 1e6:g} MPa" + ("" if len(who) == len(run.cylinders) else f" ({', '.join(who)})"))
    axes[0].plot(t, h["pump_pressure"] / 1e6, color="k", lw=1, label="pump")
    axes[1].plot(t, h["pump_flow"] * 6e4, color="k", lw=1, label="pump")
    axes[2].plot(t, h["pump_power"] / 1e3, color="k", lw=1, label="pump")
    axes[0].set_ylabel("pressure (MPa, absolute)")
    axes[1].set_ylabel("flow (L/min)")
    axes[2].set_ylabel("power (kW)")
    axes[2].set_xlabel("time t (s)")
    axes[0].set_title(f"Hydraulic inverse dynamics of {run.arm_name} (meter-in)", fontsize=10)
    for ax in axes:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
