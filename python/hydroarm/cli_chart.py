"""``hydroarm chart``: load charts (ISO 10567), digging forces (ISO 6015) and
force, pressure and pin-load maps of an arm, as CSVs, figures and report.md.

Registered by :func:`hydroarm.cli.build_parser` (:func:`add_parser`); every
number comes from :mod:`hydroarm.charts`.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from typing import Any, Dict, List, TextIO, Tuple

import numpy as np

from .cli_common import CliError, _count, _load_arm, _make_dir, _out_dir

__all__ = ["add_parser", "cmd_chart", "REPORT_FILE", "grid_axes"]

REPORT_FILE = "report.md"
#: The ISO 10567 factors of the rated capacity: min(0.87 hydraulic, 0.75 tipping).
RATED_HYDRAULIC, RATED_TIPPING = 0.87, 0.75


def _nonnegative(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (v >= 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"expected a number ≥ 0, got {text!r}")
    return v


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def add_parser(sub: Any, out_dir: Any, quiet: Any) -> None:
    """Adds ``chart`` to the command line's subparsers (``out_dir``, ``quiet``:
    :func:`hydroarm.cli.build_parser`'s helpers for ``--out`` and the arm,
    and ``--quiet``)."""
    sp = sub.add_parser(
        "chart", help="load charts (ISO 10567), digging forces (ISO 6015), force/pressure/pin-load maps",
        description="Over a reach x height grid of the arm's plane (spanning its workspace): the lift capacity "
        "over the front and over the side (rated = min(87 % hydraulic, 75 % tipping), ISO 10567) and what "
        "binds it; for an arm with a bucket the bucket's breakout and the stick's tearout force over their "
        "strokes at relief (ISO 6015); the holding forces, chamber pressures, pin loads and transmission "
        "angles at rest with --payload. Writes load_chart_front.csv, load_chart_side.csv, load_table_*.csv, "
        "digging_bucket.csv, digging_stick.csv, force_map.csv, the figures and report.md.")
    out_dir(sp)
    sp.add_argument("--grid", type=_count, default=61, metavar="N", help="grid points per axis (default 61)")
    sp.add_argument("--payload", type=_nonnegative, default=0.0, metavar="KG",
                    help="the payload at the tool point for the maps, kg (default 0)")
    sp.add_argument("--pitch", type=_finite, default=None, metavar="RAD",
                    help="fix the tool pitch (rad; arms of three or more links); default free")
    sp.add_argument("--digging", choices=("auto", "yes", "no"), default="auto",
                    help="the digging forces: auto (default) where the last link is a bucket (its name says so)")
    sp.add_argument("--samples", type=_count, default=41, metavar="N",
                    help="strokes per digging-force curve (default 41)")
    sp.add_argument("--dpi", type=_count, default=110, metavar="DPI", help="the figures' resolution (default 110)")
    sp.add_argument("--no-figures", action="store_true", help="the CSVs and report.md only")
    quiet(sp, "print nothing (no summary, no progress bar)")
    sp.set_defaults(func=cmd_chart)


def grid_axes(boundary: np.ndarray, n: int) -> Tuple[np.ndarray, np.ndarray]:
    """The grid's axes spanning the workspace envelope ``(B, 2)`` (reach,
    height): reach from 2 % of the maximum (off the slew axis) or the
    envelope's nearest reach to 2 % past the maximum, height over the
    envelope's range and 2 % of it more on each side; ``n`` points each."""
    r_hi = float(np.max(boundary[:, 0]))
    r_lo = max(float(np.min(boundary[:, 0])), 0.02 * r_hi)
    h_lo, h_hi = float(np.min(boundary[:, 1])), float(np.max(boundary[:, 1]))
    pad = 0.02 * (h_hi - h_lo)
    return np.linspace(r_lo, 1.02 * r_hi, n), np.linspace(h_lo - pad, h_hi + pad, n)


def _table_axes(reach: np.ndarray, height: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """A manufacturer's table: reach and height in round steps (0.1 m to 5 m), the finest with at most 8 of each."""
    def steps(lo: float, hi: float, first_positive: bool) -> np.ndarray:
        for step in (0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0):
            a = np.arange(math.ceil(lo / step) * step, hi + 1e-9, step)
            if first_positive:
                a = a[a > 0]
            if len(a) <= 8:
                return a
        return a

    return steps(float(reach[0]), float(reach[-1]), True), steps(float(height[0]), float(height[-1]), False)


class _Progress:
    """A tqdm bar on ``stream`` when it is a terminal (and tqdm is installed); else nothing."""

    def __init__(self, stream: TextIO, total: int, quiet: bool) -> None:
        self.bar = None
        isatty = getattr(stream, "isatty", None)
        if quiet or not (callable(isatty) and isatty()):
            return
        try:
            from tqdm import tqdm
        except ImportError:
            return
        self.bar = tqdm(total=total, file=stream, unit="pt", desc="hydroarm chart", leave=False)

    def stage(self, words: str) -> None:
        if self.bar is not None:
            self.bar.set_description(words)

    def __call__(self, count: int) -> None:
        if self.bar is not None:
            self.bar.update(count)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _has_bucket(arm: Any) -> bool:
    return "bucket" in arm.link_names[-1].lower()


def cmd_chart(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    import hydroarm
    from . import charts
    from .workspace import workspace

    t_start = time.perf_counter()
    choice = _load_arm(args)
    arm = choice.arm
    _out_dir(args.out)
    if not arm.has_hydraulics:
        raise CliError(f"{arm.name} has no hydraulic data (a [hydraulics] circuit and every cylinder's "
                       "[links.cylinder.hydraulics]; docs/model.md §10.1): a load chart needs the relief pressures")
    if args.pitch is not None and arm.links < 3:
        raise CliError(f"--pitch: {arm.name} has {arm.links} links; its tool pitch follows from the tool point")
    if not hasattr(arm, "lift_capacity"):
        raise CliError("this build of hydroarm has no lift capacity (Arm.lift_capacity, issue 20's native part)")
    if not args.no_figures:
        from .figures import require_matplotlib

        require_matplotlib()
    digging = args.digging == "yes" or (args.digging == "auto" and _has_bucket(arm))
    ws = workspace(arm)
    side = 1.0 if ws.extremes["max_reach"]["x"] >= 0 else -1.0
    reach, height = grid_axes(ws.boundary * np.array([side, 1.0]), args.grid)
    # over the front and the side; an arm that works behind its slew axis (the
    # paper's) over the rear and the side, the directions its slew limits reach
    slews = ({"front": 0.0, "side": math.pi / 2} if side > 0 else {"rear": math.pi, "side": math.pi / 2}) \
        if arm.slews else {"front": 0.0}
    map_slew = 0.0 if side > 0 else math.pi
    n_points = args.grid * args.grid
    bar = _Progress(stderr, n_points * (len(slews) + 1) + (2 * args.samples if digging else 0), args.quiet)
    try:
        bar.stage("load chart")
        chart = charts.load_chart(arm, reach, height, slews=slews, pitch=args.pitch, workspace=ws, progress=bar)
        t_reach, t_height = _table_axes(reach, height)
        tables = {name: charts.load_chart(arm, t_reach, t_height, slews={name: s}, pitch=args.pitch, workspace=ws)
                  for name, s in slews.items()}
        curves: List[charts.DiggingCurve] = []
        if digging:
            bar.stage("digging forces")
            curves = charts.digging_curves(arm, samples=args.samples, progress=bar)
        bar.stage("maps")
        fm = charts.force_map(arm, reach, height, payload=args.payload, slew=map_slew, pitch=args.pitch,
                              workspace=ws, progress=bar)
    finally:
        bar.close()
    t_compute = time.perf_counter() - t_start
    _make_dir(args.out)
    out = args.out
    files: List[str] = []
    for name in slews:
        files.append(charts.write_load_chart_csv(chart, name, arm, os.path.join(out, f"load_chart_{name}.csv")))
        files.append(charts.write_load_chart_csv(tables[name], name, arm, os.path.join(out, f"load_table_{name}.csv")))
    for c in curves:
        files.append(charts.write_digging_csv(c, arm, os.path.join(out, f"digging_{c.kind}.csv")))
    files.append(charts.write_force_map_csv(fm, arm, os.path.join(out, "force_map.csv")))
    figures: List[str] = []
    if not args.no_figures:
        from . import chart_figures as cf

        figures.append(cf.write_load_chart_figure(chart, os.path.join(out, cf.LOAD_CHART_FIGURE), dpi=args.dpi))
        if curves:
            figures.append(cf.write_digging_figure(curves, os.path.join(out, cf.DIGGING_FIGURE), dpi=args.dpi))
        figures += cf.write_map_figures(fm, out, dpi=args.dpi)
    cmd = "hydroarm chart --out DIR" + (f" {choice.option}" if choice.option else "") + (
        f" --grid {args.grid}" if args.grid != 61 else "") + (f" --payload {args.payload:g}" if args.payload else "") + (
        f" --pitch {args.pitch:g}" if args.pitch is not None else "")
    files.append(write_report(os.path.join(out, REPORT_FILE), arm, chart, tables, curves, fm,
                              files=[os.path.basename(p) for p in files + figures], command=cmd,
                              version=hydroarm.__version__, arm_source=choice.source, seconds=t_compute))
    if not args.quiet:
        stdout.write(_summary(arm, chart, curves, fm, [os.path.basename(p) for p in files + figures], out,
                              time.perf_counter() - t_start))
    return 0


# ------------------------------------------------------------------ report

def _kg(v: float) -> str:
    if not math.isfinite(v):
        return "—" if math.isnan(v) else "∞"
    return f"{v:.0f}" if v >= 100 else f"{v:.3g}"


def _binding_counts(chart: Any, name: str) -> List[Tuple[str, int]]:
    labels = chart.binding(name)
    vals, counts = np.unique(labels[labels != ""], return_counts=True)
    return sorted(zip(vals.tolist(), counts.tolist()), key=lambda t: -t[1])


def _summary(arm: Any, chart: Any, curves: List[Any], fm: Any, files: List[str], out: str, wall: float) -> str:
    lines = [f"chart of {arm.name}: {len(chart.reach)} x {len(chart.height)} grid over reach "
             f"[{chart.reach[0]:.3g}, {chart.reach[-1]:.3g}] m and height [{chart.height[0]:.3g}, "
             f"{chart.height[-1]:.3g}] m"]
    for name in chart.results:
        m = chart.maxima(name)
        lines.append(f"  rated capacity over the {name}: max {_kg(m['capacity'])} kg at reach {m['reach']:.3g} m, "
                     f"height {m['height']:.3g} m ({m['binding'] or 'none'})")
    for c in curves:
        h, f = c.maxima["hydraulic"], c.maxima["force"]
        lines.append(f"  {c.kind} digging force ({c.cylinder}): max {h['value'] / 1e3:.4g} kN calculated, "
                     f"{f['value'] / 1e3:.4g} kN applicable ({f['limit']})")
    lines.append(f"  maps at {fm.payload:g} kg payload: {int(fm.reachable.sum())} of {fm.reachable.size} points reachable")
    lines.append(f"wrote {', '.join(files)} to {out} in {wall:.1f} s")
    return "\n".join(lines) + "\n"


def _table_md(chart: Any, name: str) -> List[str]:
    """The rated capacity at the table's points, a manufacturer's layout:
    heights down (highest first), reaches across; the binding limit as a
    footnote letter."""
    res = chart.results[name]
    labels = chart.binding(name)
    keys = sorted({str(v) for v in labels.ravel() if v})
    mark = {k: chr(ord("a") + i) for i, k in enumerate(keys)}
    cap = np.asarray(res["capacity"], dtype=float)
    cols = [j for j in range(len(chart.reach)) if np.isfinite(cap[:, j]).any()]  # no empty rows or columns
    L = ["| height (m) \\ reach (m) | " + " | ".join(f"{chart.reach[j]:g}" for j in cols) + " |",
         "|---|" + "---|" * len(cols)]
    for i in range(len(chart.height) - 1, -1, -1):
        if not np.isfinite(cap[i]).any():
            continue
        cells = []
        for j in cols:
            v = float(res["capacity"][i, j])
            cells.append("" if not math.isfinite(v) else f"{_kg(v)} {mark[str(labels[i, j])]}")
        L.append(f"| {chart.height[i]:g} | " + " | ".join(cells) + " |")
    L.append("")
    L.append("Binding limit: " + "; ".join(f"{m} = {k}" for k, m in mark.items()) + ".")
    return L


def write_report(path: str, arm: Any, chart: Any, tables: Dict[str, Any], curves: List[Any], fm: Any, *,
                 files: List[str], command: str, version: str, arm_source: str, seconds: float) -> str:
    """Writes ``report.md``: what was computed, the definitions (ISO 10567,
    ISO 6015 as implemented), the assumptions, the maxima and binding limits,
    a manufacturer's table per chart, and the files."""
    from . import charts
    from .chart_figures import DIGGING_FIGURE, LOAD_CHART_FIGURE, MAP_FIGURES

    L: List[str] = []
    add = L.append
    add(f"# Load chart, digging forces and maps of {arm.name}")
    add("")
    add(f"Computed by `{command}`" + (f" (hydroarm {version})" if version else "") + f" in {seconds:.1f} s.")
    add("")
    add(f"- Arm: {arm_source}; tool point {arm.tool_name}; relief pressures "
        + ", ".join(f"{c} {p / 1e6:g} MPa" for c, p in zip(arm.cylinder_names, arm.relief_pressures)) + ".")
    add(f"- Grid: {len(chart.reach)} reaches over [{chart.reach[0]:.4g}, {chart.reach[-1]:.4g}] m from the slew axis "
        f"× {len(chart.height)} heights over [{chart.height[0]:.4g}, {chart.height[-1]:.4g}] m above the foot of "
        "the slew axis (the ground), spanning the workspace envelope.")
    pitch = ("free: at each point the pitch that maximises the rated capacity (load chart) and the one that puts "
             "the strokes nearest mid-travel (maps)" if chart.pitch is None else f"fixed at {chart.pitch:g} rad")
    add(f"- Tool pitch: {pitch}.")
    add("- Slew: the direction of the load from the slew axis in the carrier's frame (0 over the front, 90° over "
        "the left side)" + (", over the rear and the side here: this arm works behind its slew axis, and over the "
        "front its slew limits do not reach" if "rear" in chart.slews else "") + "; poses with the arm in front of "
        "the axis and behind it both count.")
    carrier = charts.carrier_of(arm)
    if carrier is None:
        add("- Carrier: none in the description, so tipping is not a limit (tipping load ∞): the rated capacity is "
            "87 % of the hydraulic capacity.")
    else:
        lines = ", ".join(t["name"] for t in carrier.get("tipping_lines", []))
        add(f"- Carrier: {carrier['mass']:g} kg, centre of mass {carrier['com']} m; tipping lines: {lines}; ground "
            f"friction μ = {carrier.get('ground_friction', float('nan')):g}.")
    add("")
    add("## Definitions, as implemented")
    add("")
    add("- **Hydraulic capacity** (kg): the largest point mass at the tool point that the arm holds at rest with "
        "every cylinder within its relief pressure (meter-in holding, docs/model.md §10.3: the loaded chamber, "
        "cap side A when the cylinder pushes, rod side B when it pulls, the other at the back pressure), with the "
        "pose within the stroke limits and outside the dead-point margin (§3.2).")
    add("- **Tipping load** (kg): the point mass at the tool point at which the moment of every body's weight "
        "(upper structure, carrier, payload) about a tipping line of the carrier is zero.")
    add(f"- **Rated capacity** (ISO 10567): min({RATED_HYDRAULIC:.0%} of the hydraulic capacity, "
        f"{RATED_TIPPING:.0%} of the tipping load); `rated_by` says which.")
    add("- **Digging forces** (ISO 6015): the bucket's breakout force (the bucket cylinder at relief) and the "
        "stick's tearout force (the stick cylinder at relief), each at the bucket tip: the cylinder's relief force "
        "over the tip's speed per unit stroke rate, the other cylinders locked, weights not counted (the "
        "*calculated* force). The *applicable* force is the least of that and what the other cylinders hold (their "
        "reliefs, weights counted), tipping and slipping; its binding limit is reported.")
    add("- **Maps**: at rest, with the payload, each cylinder's holding force and chamber pressures "
        "(`Arm.hydraulic_inverse_dynamics`), every pin's load (the magnitude of `Arm.pin_forces`), the "
        "transmission angles (`Arm.transmission_angles`).")
    add("")
    add("## Load chart")
    add("")
    for name, s in chart.slews.items():
        m = chart.maxima(name)
        add(f"### Over the {name} (slew {math.degrees(s):g}°)")
        add("")
        add(f"Largest rated capacity **{_kg(m['capacity'])} kg** at reach {m['reach']:.3g} m, height "
            f"{m['height']:.3g} m ({m['binding'] or 'none'}). Points by binding limit: "
            + ", ".join(f"{k} {v}" for k, v in _binding_counts(chart, name)) + ".")
        add("")
        add("Rated capacity (kg) at a table of points:")
        add("")
        L.extend(_table_md(tables[name], name))
        add("")
    if LOAD_CHART_FIGURE in files:
        add(f"![load chart]({LOAD_CHART_FIGURE})")
        add("")
    if curves:
        add("## Digging forces (ISO 6015)")
        add("")
        add("| force | cylinder | max calculated (kN) | at stroke (m) | max applicable (kN) | at stroke (m) | "
            "binding there |")
        add("|---|---|---|---|---|---|---|")
        for c in curves:
            h, f = c.maxima["hydraulic"], c.maxima["force"]
            what = "bucket breakout" if c.kind == "bucket" else "stick tearout"
            add(f"| {what} | {c.cylinder} | {h['value'] / 1e3:.4g} | {h['stroke']:.4g} | {f['value'] / 1e3:.4g} | "
                f"{f['stroke']:.4g} | {f['limit']} |")
        add("")
        add("The other coordinates at mid-travel (slew 0); the digging cylinder extending (cap side at relief).")
        add("")
        if DIGGING_FIGURE in files:
            add(f"![digging forces]({DIGGING_FIGURE})")
            add("")
    add(f"## Maps at a payload of {fm.payload:g} kg, slew {math.degrees(fm.slew):g}°")
    add("")
    add(f"{int(fm.reachable.sum())} of {fm.reachable.size} grid points reachable.")
    add("")
    add("| cylinder | max push (kN) | max pull (kN) | max loaded pressure (MPa) | of relief | min \\|sin μ\\| |")
    add("|---|---|---|---|---|---|")
    for j, c in enumerate(fm.cylinders):
        F = fm.force[..., j]
        ok = np.isfinite(F)
        push = float(np.max(F[ok])) if ok.any() else math.nan
        pull = float(-np.min(F[ok])) if ok.any() else math.nan
        p = fm.p_loaded[..., j]
        pmax = float(np.nanmax(p)) if np.isfinite(p).any() else math.nan
        loop = arm.loop_names[j]
        tri = [t for t, name in enumerate(fm.triangles) if name in (loop, f"{loop}_coupler")]
        s = np.abs(np.sin(fm.mu[..., tri]))
        smin = float(np.nanmin(s)) if np.isfinite(s).any() else math.nan
        add(f"| {c} | {max(push, 0) / 1e3:.4g} | {max(pull, 0) / 1e3:.4g} | {pmax / 1e6:.4g} | "
            f"{pmax / fm.relief[j]:.0%} | {smin:.3f} |")
    add("")
    add("| pin | " + " | ".join(fm.pins) + " |")
    add("|---|" + "---|" * len(fm.pins))
    add("| max load (kN) | " + " | ".join(f"{np.nanmax(fm.pin_load[p]) / 1e3:.4g}" for p in fm.pins) + " |")
    add("")
    for key, words in (("force", "holding forces"), ("pressure", "pressures"), ("pins", "pin loads"),
                       ("mu", "transmission angles")):
        if MAP_FIGURES[key] in files:
            add(f"![{words}]({MAP_FIGURES[key]})")
            add("")
    add("## Files")
    add("")
    add("CSV (a row per grid point, units in the column names; NaN where a point is out of reach): "
        + ", ".join(f"`{f}`" for f in files if f.endswith(".csv")) + ". Figures: "
        + (", ".join(f"`{f}`" for f in files if f.endswith(".png")) or "none") + ".")
    add("")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(L))
    return path
