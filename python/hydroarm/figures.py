"""Figures 2–12 of the paper, drawn from a :class:`hydroarm.analysis.PaperResults`.

matplotlib (the ``figures`` extra) with the Agg backend; nothing is computed
here beyond unit conversion for the axes and the drawing of the arm from the
points that ``Arm.points`` gives.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Tuple

import numpy as np

from .analysis import CASE_MASSES, CASE_MASSLESS, PaperResults

__all__ = ["FIGURES", "EXTRA_FIGURES", "require_matplotlib", "write_all"]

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
#: Figures that are not in the paper.
EXTRA_FIGURES: Tuple[Tuple[str, str], ...] = (
    ("roundtrip_error.png", "Round trip: forward dynamics under the inverse-dynamics forces of the path"),
)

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
    for j, (name, _) in enumerate(FIGURES[8:]):
        paths.append(_fig_force(plt, r, out_dir, j, name))
    paths.append(_fig_roundtrip(plt, r, out_dir))
    return paths


def _fig02(plt: Any, r: PaperResults, out: str) -> str:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for j, (lab, c) in enumerate(zip(("x_E", "y_E", "z_E"), ("C0", "C1", "C2"))):
        ax.plot(r.t, r.E[:, j], color=c, lw=1.8, label=f"${lab}$")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("position of E (m)")
    ax.set_title(FIGURES[0][1])
    ax.legend()
    fig.tight_layout()
    return _save(fig, out, FIGURES[0][0])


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
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for j, lab in enumerate(("\\dot x_E", "\\dot y_E", "\\dot z_E")):
        ax.plot(r.t, r.Edot[:, j], lw=1.8, label=f"${lab}$")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("velocity of E (m/s)")
    ax.set_title(FIGURES[2][1])
    ax.legend()
    fig.tight_layout()
    return _save(fig, out, FIGURES[2][0])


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
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(r.t, np.degrees(r.z_ik[:, 0]), color="C0", lw=2, label="$\\theta_2$ (boom)")
    ax.plot(r.t, np.degrees(r.z_ik[:, 2]), color="C1", lw=2, label="$\\theta_5$ (arm, relative to boom)")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("angle (deg)")
    ax.set_title(FIGURES[4][1])
    ax.legend()
    fig.tight_layout()
    return _save(fig, out, FIGURES[4][0])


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


def _fig_force(plt: Any, r: PaperResults, out: str, j: int, name: str) -> str:
    sym, unit = (("$\\tau_1$", "N·m"), ("$F_4$", "N"), ("$F_7$", "N"))[j]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for case in (CASE_MASSLESS, CASE_MASSES):
        st = dict(_CASE_STYLE[case])
        st["label"] = _case_label(r, case)
        ax.plot(r.t, r.tau[case][:, j], **st)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(f"{sym} ({unit})")
    ax.set_title(FIGURES[8 + j][1] + " along the path of §2.2")
    ax.legend()
    fig.tight_layout()
    return _save(fig, out, name)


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
