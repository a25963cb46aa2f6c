"""Figures of :mod:`hydroarm.charts`, in the style of manufacturers' charts:
the load chart (rated capacity over reach × height, what binds it), the
digging-force curves, and the force, pressure, pin-load and
transmission-angle maps.

matplotlib with the Agg backend; nothing is computed here beyond unit
conversion for the axes (kN, MPa, degrees, tonnes where large).
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np

from .charts import DiggingCurve, ForceMap, LoadChart
from .figures import require_matplotlib

__all__ = [
    "LOAD_CHART_FIGURE",
    "DIGGING_FIGURE",
    "MAP_FIGURES",
    "write_load_chart_figure",
    "write_digging_figure",
    "write_map_figures",
]

#: The load chart's figure: a panel per slew (over the front, over the side).
LOAD_CHART_FIGURE = "load_chart.png"
#: The digging forces' figure: a panel per digging cylinder.
DIGGING_FIGURE = "digging_forces.png"
#: The maps' figures, by what they show.
MAP_FIGURES: Dict[str, str] = {
    "force": "map_forces.png",
    "pressure": "map_pressures.png",
    "pins": "map_pin_loads.png",
    "mu": "map_transmission_angles.png",
}

_DPI = 110
#: Colours of the binding limits (tipping lines take greys).
_CYL_COLOURS = ("#8fb8de", "#f4b183", "#a9d18e", "#d5a6e0", "#f7e08c", "#9fd9d4")
_HATCH = {"A": "", "B": "//"}


def _style(plt: Any) -> None:
    plt.rcParams.update({"font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "hatch.color": "0.45",
                         "hatch.linewidth": 0.5})


def _mass_text(v: float, unit: str) -> str:
    """A capacity as a chart prints it: whole kg from 100 kg, 3 digits below; t to 2 decimals."""
    if unit == "t":
        return f"{v:.2f}"
    return f"{v:.0f}" if abs(v) >= 100 else f"{v:.3g}"


def _frame(ax: Any, boundary: np.ndarray, reach: np.ndarray, height: np.ndarray) -> None:
    """The workspace envelope, the ground line and the slew axis; equal aspect."""
    ax.plot(boundary[:, 0], boundary[:, 1], color="k", lw=1.4, label="workspace envelope")
    ax.axhline(0.0, color="0.25", lw=1.0)
    ax.axvline(0.0, color="0.5", lw=0.8, ls="-.")
    ax.set_xlim(min(reach[0], 0.0), reach[-1])
    ax.set_ylim(height[0], height[-1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("reach from the slew axis (m)")
    ax.set_ylabel("height of the tool point (m)")


def _mass_unit(vmax: float) -> Tuple[float, str]:
    return (1e-3, "t") if vmax >= 5000 else (1.0, "kg")


def _nice_levels(vmax: float, count: int = 10) -> np.ndarray:
    if not (vmax > 0 and math.isfinite(vmax)):
        return np.array([0.0, 1.0])
    raw = vmax / count
    mag = 10 ** math.floor(math.log10(raw))
    step = min((s for s in (1, 2, 2.5, 5, 10) if s * mag >= raw), default=10) * mag
    return np.arange(0.0, vmax + step, step)


def _binding_categories(labels: np.ndarray) -> List[str]:
    seen = sorted({str(v) for v in labels.ravel() if v})
    return sorted(seen, key=lambda s: (s.startswith("tipping"), s))


_TIP_STYLES = (("0.80", ".."), ("0.70", "oo"), ("0.88", "++"), ("0.62", "**"))


def _category_style(label: str, cylinders: Sequence[str]) -> Dict[str, Any]:
    if label.startswith("tipping:"):
        # a grey and a hatch per tipping line, fixed by its name
        line = label.split(":", 1)[1]
        known = ("front", "rear", "left", "right")
        i = known.index(line) if line in known else sum(map(ord, line)) % len(_TIP_STYLES)
        return dict(color=_TIP_STYLES[i][0], hatch=_TIP_STYLES[i][1])
    name, _, chamber = label.rpartition(" ")
    if name in cylinders:
        return dict(color=_CYL_COLOURS[list(cylinders).index(name) % len(_CYL_COLOURS)], hatch=_HATCH.get(chamber, "xx"))
    return dict(color="#f2f2f2", hatch="xx")


def _category_words(label: str) -> str:
    if label.startswith("tipping:"):
        return f"tipping over the {label.split(':', 1)[1]} line"
    name, _, chamber = label.rpartition(" ")
    if chamber in ("A", "B"):
        side = "cap side (A) pushing" if chamber == "A" else "rod side (B) pulling"
        return f"{name} relief, {side}"
    return "no relief binds (stroke or dead-point limit)"


def _load_panel(plt: Any, ax: Any, chart: LoadChart, name: str, unit: Tuple[float, str], vmax: float) -> List[Any]:
    import matplotlib.patches as mpatches

    res = chart.results[name]
    cap = np.asarray(res["capacity"], dtype=float)
    labels = chart.binding(name)
    cats = _binding_categories(labels)
    R, H = chart.reach, chart.height
    handles = []
    for cat in cats:
        st = _category_style(cat, chart.cylinders)
        mask = (labels == cat).astype(float)
        ax.contourf(R, H, mask, levels=[0.5, 1.5], colors=[st["color"]], hatches=[st["hatch"]], alpha=0.85)
        handles.append(mpatches.Patch(facecolor=st["color"], hatch=st["hatch"], edgecolor="0.3",
                                      label=_category_words(cat)))
    scale, uname = unit
    levels = _nice_levels(vmax * scale)
    finite = np.where(np.isfinite(cap), cap * scale, np.nan)
    if np.any(np.isfinite(finite)):
        cs = ax.contour(R, H, finite, levels=levels[1:], colors="k", linewidths=0.8)
        ax.clabel(cs, fmt=lambda v: f"{v:g}", fontsize=6.5, inline=True)
        # the capacity at a coarse lattice of points, as a chart's table gives it
        step_r = max(1, len(R) // 6)
        step_h = max(1, len(H) // 8)
        for i in range(step_h // 2, len(H), step_h):
            for j in range(step_r // 2, len(R), step_r):
                v = finite[i, j]
                if np.isfinite(v):
                    ax.text(R[j], H[i], _mass_text(v, uname), fontsize=6.5, ha="center", va="center", color="C3",
                            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.75))
    _frame(ax, chart.boundary, R, H)
    m = chart.maxima(name)
    if math.isfinite(m["capacity"]):
        ax.plot(m["reach"], m["height"], marker="*", ms=10, color="C3", ls="none",
                label=f"max {_mass_text(m['capacity'] * scale, uname)} {uname}")
    deg = math.degrees(chart.slews[name])
    ax.set_title(f"over the {name} (slew {deg:g}°): rated capacity ({uname})", fontsize=9)
    return handles


def write_load_chart_figure(chart: LoadChart, path: str, *, dpi: int = _DPI) -> str:
    """The load chart, a panel per slew: the rated capacity (ISO 10567)
    as labelled contour lines and values at a lattice of points, over areas
    coloured and hatched by what binds it (each cylinder's relief, cap side
    plain and rod side hatched; tipping dotted grey), with the workspace
    envelope and the ground line."""
    plt = require_matplotlib()
    _style(plt)
    names = list(chart.results)
    # the contour levels span most of the chart: the 95th percentile (the
    # capacity grows without bound towards the slew axis on some arms)
    finite = np.concatenate([np.asarray(chart.results[n]["capacity"], dtype=float).ravel() for n in names])
    finite = finite[np.isfinite(finite) & (finite > 0)]
    vmax = float(np.percentile(finite, 95)) if finite.size else 0.0
    unit = _mass_unit(vmax)
    fig, axes = plt.subplots(1, len(names), figsize=(5.0 * len(names) + 0.6, 6.6), squeeze=False)
    handles: Dict[str, Any] = {}
    for ax, name in zip(axes[0], names):
        for h in _load_panel(plt, ax, chart, name, unit, vmax):
            handles.setdefault(h.get_label(), h)
        ax.legend(fontsize=7, loc="upper right")
    pitch = "free (the one that maximises the capacity)" if chart.pitch is None else f"{chart.pitch:g} rad"
    fig.suptitle(f"Load chart of {chart.arm_name}: rated capacity = min(87 % hydraulic, 75 % tipping) "
                 f"[ISO 10567]\ntool pitch {pitch}", fontsize=10)
    fig.legend(handles=list(handles.values()), loc="lower center", ncol=min(3, max(1, len(handles))), fontsize=8,
               title="what binds the rated capacity", title_fontsize=8)
    fig.tight_layout(rect=(0, 0.06 + 0.035 * math.ceil(len(handles) / 3), 1, 0.93))
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


_LIMIT_MARKERS = {"hydraulic": "o", "holding": "s", "tipping": "^", "slipping": "v"}


def write_digging_figure(curves: Sequence[DiggingCurve], path: str, *, dpi: int = _DPI) -> str:
    """The digging forces of ISO 6015 against the digging cylinder's stroke,
    a panel per cylinder: the calculated (hydraulic) force dashed, the force
    the machine can apply solid, its binding limit marked per sample, the
    maxima starred."""
    plt = require_matplotlib()
    _style(plt)
    fig, axes = plt.subplots(1, len(curves), figsize=(5.6 * len(curves), 4.4), squeeze=False)
    # one colour per limit across the panels
    every = sorted({str(v) for c in curves for v in c.limit if v})
    colour = {lim: f"C{(j + 4) % 10}" for j, lim in enumerate(every)}
    for ax, c in zip(axes[0], curves):
        s_mm = c.stroke * 1e3
        ax.plot(s_mm, c.hydraulic / 1e3, color="C0", ls="--", lw=1.6, label="calculated (relief, ISO 6015)")
        ax.plot(s_mm, c.force / 1e3, color="C3", lw=1.8, label="applicable (after the other limits)")
        for lim in sorted({str(v) for v in c.limit if v}):
            m = c.limit == lim
            ax.plot(s_mm[m], c.force[m] / 1e3, ls="none", marker=_LIMIT_MARKERS.get(lim.split(":")[0], "d"),
                    ms=4.5, color=colour[lim], label=f"binds: {lim}")
        for key, col in (("hydraulic", "C0"), ("force", "C3")):
            mx = c.maxima.get(key, {})
            if mx and math.isfinite(mx["value"]):
                ax.plot(mx["stroke"] * 1e3, mx["value"] / 1e3, marker="*", ms=11, color=col, ls="none")
                ax.annotate(f"{mx['value'] / 1e3:.1f} kN", (mx["stroke"] * 1e3, mx["value"] / 1e3),
                            textcoords="offset points", xytext=(6, 6 if key == "hydraulic" else -12), fontsize=7.5,
                            color=col)
        what = "bucket breakout" if c.kind == "bucket" else "stick tearout"
        way = "extending" if c.direction > 0 else "retracting"
        ax.set_title(f"{what} force: {c.cylinder} {way} at relief", fontsize=9)
        ax.set_xlabel(f"{c.cylinder} stroke (mm)")
        ax.set_ylabel("force at the tool point (kN)")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _map_grid(plt: Any, count: int, title: str) -> Tuple[Any, np.ndarray]:
    cols = min(count, 3 if count > 4 else 2 if count > 1 else 1)
    rows = int(math.ceil(count / cols))
    height = 4.4 * rows + 0.8
    fig, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, height), squeeze=False)
    for ax in axes.ravel()[count:]:
        ax.set_visible(False)
    fig.suptitle(title, fontsize=10)
    # a fixed layout: tight_layout would draw every panel twice
    fig.subplots_adjust(left=0.07 if cols > 1 else 0.12, right=0.93, bottom=0.75 / height,
                        top=1 - 0.8 / height, wspace=0.3, hspace=0.3)
    return fig, axes.ravel()


def _map_panel(fig: Any, ax: Any, fm: ForceMap, Z: np.ndarray, label: str, title: str, cmap: str = "viridis",
               symmetric: bool = False, lines: Sequence[Tuple[float, str]] = ()) -> None:
    finite = Z[np.isfinite(Z)]
    if finite.size:
        if symmetric:
            v = float(np.max(np.abs(finite))) or 1.0
            levels = np.linspace(-v, v, 17)
        else:
            lo, hi = float(finite.min()), float(finite.max())
            levels = np.linspace(lo, hi if hi > lo else lo + 1.0, 15)
        cf = ax.contourf(fm.reach, fm.height, Z, levels=levels, cmap=cmap)
        cs = ax.contour(fm.reach, fm.height, Z, levels=levels[::2], colors="k", linewidths=0.4)
        ax.clabel(cs, fmt=lambda x: f"{x:.3g}", fontsize=6)
        cb = fig.colorbar(cf, ax=ax, shrink=0.85, label=label)
        cb.ax.locator_params(nbins=6)
        cb.ax.grid(False)
        for value, words in lines:
            if finite.min() < value < finite.max():
                ax.contour(fm.reach, fm.height, Z, levels=[value], colors="C3", linewidths=1.6)
                ax.plot([], [], color="C3", lw=1.6, label=words)
    _frame(ax, fm.boundary, fm.reach, fm.height)
    ax.grid(False)  # the contours are the grid; fewer artists to draw
    ax.locator_params(nbins=6)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper right")


def write_map_figures(fm: ForceMap, out_dir: str, *, dpi: int = _DPI) -> List[str]:
    """The maps of a :class:`~hydroarm.charts.ForceMap` (:data:`MAP_FIGURES`):
    each cylinder's holding force (kN, positive pushes), each cylinder's
    loaded-chamber pressure (MPa, its relief pressure drawn in red), every
    pin's load (kN) and every triangle's transmission angle |μ| (degrees; the
    dead points at 0° and 180°). The pressure figure is left out for an arm
    without hydraulic data."""
    import os

    plt = require_matplotlib()
    _style(plt)
    pitch = "tool pitch free (strokes nearest mid-travel)" if fm.pitch is None else f"tool pitch {fm.pitch:g} rad"
    head = f"{fm.arm_name} at rest, payload {fm.payload:g} kg, slew {math.degrees(fm.slew):g}°, {pitch}"
    paths: List[str] = []
    K = len(fm.cylinders)

    fig, axes = _map_grid(plt, K, f"Holding forces\n{head}")
    for j, c in enumerate(fm.cylinders):
        _map_panel(fig, axes[j], fm, fm.force[..., j] / 1e3, "kN", f"{c} force (kN, + pushes)", cmap="RdBu_r",
                   symmetric=True)
    paths.append(os.path.join(out_dir, MAP_FIGURES["force"]))
    fig.savefig(paths[-1], dpi=dpi)
    plt.close(fig)

    if np.any(np.isfinite(fm.relief)):
        fig, axes = _map_grid(plt, K, f"Loaded-chamber pressures (meter-in holding)\n{head}")
        for j, c in enumerate(fm.cylinders):
            side = np.where(fm.loaded_chamber[..., j] == "b", "B", "A")
            which = "A" if np.all(side[fm.reachable] == "A") else "B" if np.all(side[fm.reachable] == "B") else "A/B"
            _map_panel(fig, axes[j], fm, fm.p_loaded[..., j] / 1e6, "MPa", f"{c}: loaded chamber ({which}) pressure",
                       cmap="magma_r", lines=[(fm.relief[j] / 1e6, f"relief {fm.relief[j] / 1e6:g} MPa")])
        paths.append(os.path.join(out_dir, MAP_FIGURES["pressure"]))
        fig.savefig(paths[-1], dpi=dpi)
        plt.close(fig)

    fig, axes = _map_grid(plt, len(fm.pins), f"Pin loads (magnitude)\n{head}")
    for ax, p in zip(axes, fm.pins):
        _map_panel(fig, ax, fm, fm.pin_load[p] / 1e3, "kN", f"pin {p} (kN)", cmap="viridis")
    paths.append(os.path.join(out_dir, MAP_FIGURES["pins"]))
    fig.savefig(paths[-1], dpi=dpi)
    plt.close(fig)

    fig, axes = _map_grid(plt, len(fm.triangles), f"Transmission angles |μ| (dead points at 0° and 180°)\n{head}")
    for t, name in enumerate(fm.triangles):
        _map_panel(fig, axes[t], fm, np.degrees(np.abs(fm.mu[..., t])), "degrees", f"{name}: |μ| (°)",
                   cmap="viridis", lines=[(90.0, "90°")])
    paths.append(os.path.join(out_dir, MAP_FIGURES["mu"]))
    fig.savefig(paths[-1], dpi=dpi)
    plt.close(fig)
    return paths
