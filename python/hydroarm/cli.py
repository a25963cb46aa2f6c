"""The ``hydroarm`` command line.

    hydroarm paper --out DIR                   the paper's whole analysis (its arm only): figures, CSVs, report.md
    hydroarm ik [IN.csv] [-o OUT.csv]          tool-point positions x, y, z [, pitch] -> q
    hydroarm id [IN.csv] [-o OUT.csv]          q, qd, qdd (or t on the paper's path) -> the forces tau
    hydroarm simulate [options] [-o OUT.csv]   forward dynamics -> t, q, qd (and the limit crossings)
    hydroarm workspace --out DIR               the tool point's workspace in the arm's plane: envelope,
                                               maximum reach, height and depth (workspace.csv, .png)
    hydroarm hydraulics --out DIR [--trajectory T.csv]
                                               pressures, flows and power along a trajectory (hydraulics.csv,
                                               summary.csv, summary.md, hydraulics.png)
    hydroarm chart --out DIR                   load charts (ISO 10567), digging forces (ISO 6015), force,
                                               pressure and pin-load maps (CSVs, PNGs, report.md)
    hydroarm params                            print the arm (flat parameters or --as-description)
    hydroarm study SPEC.toml --out DIR         a design study (study.csv, report.md; docs/studies.md)
    hydroarm --version

Every command takes ``--arm NAME|FILE``: a preset (``hydroarm.PRESETS``:
my-hoan-2019, the default; compact-excavator; patu-655-crane) or a ``.toml``
/ ``.json`` file (an arm description or the paper's flat parameters);
``--params FILE`` is the same for a file. ``--arm`` may also come before the
command. CSV columns are named from the arm's coordinates with their units
(``theta1_rad, d4_m, d7_m`` for the paper's arm, ``slew_rad,
boom_cylinder_m, …`` for others). Input CSV columns are read by their
header's names, in any order (:mod:`hydroarm.csv_input`), or, without a
header, by position in the order each command's help gives.

Every number comes from the native module. Errors are reported on stderr as
``hydroarm <command>: error: …`` with exit status 1 (bad input data, a state
the arm cannot take) or 2 (bad command line: an unknown option, a value out
of range, the wrong count of numbers); 3 is a defect of hydroarm's (reported
without a traceback). An arm file's warnings (a body with no mass, lengths
that look like millimetres) go to stderr as ``hydroarm <command>: warning: …``.
"""

from __future__ import annotations

import argparse
import difflib
import io
import math
import os
import sys
import time
from typing import Any, Callable, List, Optional, Sequence, TextIO, Tuple

import numpy as np

__all__ = ["main", "build_parser"]

from .cli_common import (  # noqa: F401  (re-exported: the commands' shared names)
    PROG,
    ArmChoice,
    CliError,
    UsageError,
    _count,
    _count4,
    _floats,
    _load_arm,
    _make_dir,
    _numbers,
    _out_dir,
    _per_coordinate,
    _positive,
)
from .cli_chart import add_parser as add_chart_parser
from .cli_study import add_parser as add_study_parser
from .csv_input import Column, CsvError, Table, map_columns, parse_table


def _open_in(path: Optional[str], stdin: TextIO) -> Tuple[TextIO, str, bool]:
    if path is None or path == "-":
        return stdin, "<stdin>", False
    try:
        return open(path, "r", newline=""), os.path.basename(path), True
    except OSError as e:
        raise CliError(f"cannot read {path}: {e.strerror}") from None


def read_table(path: Optional[str], stdin: TextIO, widths: Sequence[int],
               what: str = "", shown: Optional[Sequence[int]] = None) -> Table:
    """Reads a numeric CSV (:mod:`hydroarm.csv_input`: comma, semicolon, tab
    or blank separated; ``#`` comments; an optional header row) whose rows
    have one of ``widths`` columns (the error names ``shown`` of them, by
    default all, and ``what`` they are)."""
    f, name, close = _open_in(path, stdin)
    try:
        try:
            text = f.read()
        except (OSError, UnicodeDecodeError) as e:
            raise CliError(f"cannot read {name}: {e}") from None
    finally:
        if close:
            f.close()
    try:
        table = parse_table(text, name)
    except CsvError as e:
        raise CliError(str(e)) from None
    width = table.data.shape[1]
    if width not in widths:
        want = " or ".join(str(x) for x in (widths if shown is None else shown))
        raise CliError(f"{name}: expected {want} columns per row{f' ({what})' if what else ''}, got {width} "
                       f"(columns separated by {table.separator})")
    return table


def _columns_by_name(table: Table, columns: Sequence[Column], what: str) -> List[Optional[int]]:
    """The column of each of ``columns`` in a headed ``table`` (CliError naming the expected ones)."""
    try:
        return map_columns(table, columns, what)
    except CsvError as e:
        raise CliError(str(e)) from None


def _q_columns(arm: Any, order: int = 0) -> List[Column]:
    """The columns of q (``order`` 0), its rates (1) or accelerations (2), named as the output names them."""
    from .columns import coordinate_units

    out = []
    for name, unit in zip(arm.coordinate_names, coordinate_units(arm)):
        if order == 0:
            out.append(Column(name, unit))
        else:
            word, tail = ("dot", "_per_s") if order == 1 else ("ddot", "_per_s2")
            out.append(Column(f"{name}{'' if name[-1:].isdigit() else '_'}{word}", unit + tail))
    return out


def _write_table(out: Optional[str], stdout: TextIO, header: Sequence[str], data: np.ndarray,
                 status: Optional[Sequence[str]] = None) -> None:
    """Writes a headed CSV; ``status``: a last, text column (one entry per row)."""
    buf = io.StringIO()
    buf.write(",".join(header) + "\n")
    for i, row in enumerate(np.atleast_2d(data) if len(data) else []):
        buf.write(",".join("%.15g" % v for v in row) + ("" if status is None else "," + status[i]) + "\n")
    if out is None or out == "-":
        stdout.write(buf.getvalue())
    else:
        try:
            with open(out, "w", newline="") as f:
                f.write(buf.getvalue())
        except OSError as e:
            raise CliError(f"cannot write {out}: {e.strerror}") from None


def _with_time(e: Exception, t: np.ndarray) -> CliError:
    """A batch error (its message starts ``state {i}:``) restated with the sample's time."""
    i = getattr(e, "index", None)
    msg = str(e)
    if isinstance(i, (int, np.integer)) and 0 <= i < len(t):
        prefix = f"state {i}: "
        msg = f"sample {i} (t = {t[i]:.6g} s): " + (msg[len(prefix):] if msg.startswith(prefix) else msg)
    return CliError(msg)


# ----------------------------------------------------------------- commands

def _need_paper_arm(choice: ArmChoice, command: str) -> None:
    from .paper import is_paper_arm

    if not is_paper_arm(choice.arm):
        arm = choice.arm
        raise CliError(
            f"`hydroarm {command}` is the paper's analysis and runs on the paper's arm only (the preset my-hoan-2019 "
            f"or a file of its flat parameters); {choice.option or 'this arm'} is {arm.name!r}, an arm description "
            f"with q = ({', '.join(arm.coordinate_names)}). For any arm: hydroarm workspace, hydraulics, simulate, ik, id"
        )


def cmd_paper(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    import hydroarm
    from . import paper_cases, report

    t_start = time.perf_counter()
    stages = 9 if not args.no_figures else 8
    k = [0]

    def say(line: str) -> None:
        k[0] += 1
        if not args.quiet:
            stderr.write(f"{PROG} paper: [{k[0]}/{stages}] {line} ({time.perf_counter() - t_start:.2f} s)\n")
            stderr.flush()

    choice = _load_arm(args)
    _need_paper_arm(choice, "paper")
    arm = choice.arm
    out = args.out
    _out_dir(out)
    if not args.no_figures:
        from .figures import require_matplotlib

        require_matplotlib()  # fail before computing anything

    res = paper_cases.run(arm, params_source=choice.source, n=args.samples, rtol=args.rtol, atol=args.atol, progress=say)
    _make_dir(out)  # only now: a failed analysis leaves no empty folder behind
    arm.to_file(os.path.join(out, report.PARAMS_FILE))
    csvs = report.write_all_csv(res, out)
    say(f"data: {len(csvs)} CSV files")
    figs: List[str] = []
    if not args.no_figures:
        from . import figures

        figs = [os.path.basename(p) for p in figures.write_all(res, out)]
        say(f"figures: {len(figs)} PNG files")
    cmd = "hydroarm paper --out DIR" + (f" {choice.option}" if choice.option else "")
    report.write_report(res, out, figures=figs, command=cmd, version=hydroarm.__version__,
                        wall_s=time.perf_counter() - t_start)
    say(f"report: {report.REPORT_FILE}")
    if not args.quiet:
        stdout.write(_summary(res, out, time.perf_counter() - t_start))
    return 0


def _summary(res: Any, out: str, wall: float) -> str:
    from .paper_cases import CASE_MASSES, CASE_MASSLESS

    N = res.numbers
    lines = [f"wrote {out} in {wall:.1f} s"]
    for case, label in ((CASE_MASSLESS, "m3=m4=m6=m7=0"), (CASE_MASSES, "cylinder masses")):
        p = N["peaks"][case]
        lines.append(
            f"  peak |tau1|, |F4|, |F7| ({label}): {p['tau1'][0]:.4g} N·m, {p['F4'][0]:.6g} N, {p['F7'][0]:.6g} N"
        )
    ch = N["peak_change_percent"]
    lines.append(f"  change from the cylinder masses: tau1 {ch['tau1']:+.1f} %, F4 {ch['F4']:+.1f} %, F7 {ch['F7']:+.1f} %")
    cr = ", ".join(f"{n} at {t:.4g} s ({d:+d})" for n, t, d in N["fd_crossings"]) or "none"
    lines.append(f"  forward dynamics: crossings {cr}; ends: "
                 + (f"{N['fd_event']} at t = {N['fd_t_event_s']:.4f} s" if N["fd_event"] else f"t = {N['fd_t_final_s']:g} s"))
    lift = ", ".join(f"{n} lifts off at {t:.4g} s" for n, t in sorted(N["fd_stops_lift_off_s"].items(), key=lambda x: x[1]))
    lines.append(f"  forward dynamics with end stops: {lift or 'no stroke lifts off its stop'}; ends: "
                 + (f"{N['fd_stops_event']} at t = {N['fd_stops_t_event_s']:.4f} s" if N["fd_stops_event"]
                    else f"t = {N['fd_stops_t_final_s']:g} s"))
    lines.append(f"  IK recovery error max|q_ik - q_input| = {N['ik_error_max']:.3g}")
    lines.append(f"  round-trip error max|q_sim - q_path| = {N['roundtrip_error_max']:.3g} over [0, {N['roundtrip_t_final_s']:g}] s")
    return "\n".join(lines) + "\n"


def _ik_layout(arm: Any, header: Optional[List[str]], width: int) -> Tuple[bool, bool]:
    """(has t, has pitch) of a header-less ik input of ``width`` columns."""
    if arm.links < 3:
        return width == 4, False
    if width == 5:
        return True, True
    return False, width == 4


_TIME = Column("t", "s", ("time",), optional=True)


def _ik_input(arm: Any, table: Table) -> Tuple[Optional[np.ndarray], np.ndarray, Optional[np.ndarray]]:
    """(t or None, the points (N, 3), the pitches or None) of an ik input: by
    the header's names, else by position (t,x,y,z[,pitch])."""
    data = table.data
    if table.header is None:
        has_t, has_pitch = _ik_layout(arm, None, data.shape[1])
        t = data[:, 0] if has_t else None
        P = data[:, 1:4] if has_t else data[:, 0:3]
        return t, P, (data[:, -1] if has_pitch else None)
    if arm.links < 3 and any(c.strip().lower().startswith("pitch") for c in table.header):
        raise CliError(f"{table.name}: a pitch column is for arms of three or more links; {arm.name} has "
                       f"{arm.links} (its tool's pitch follows from the point)")
    cols = [_TIME, Column("x", "m"), Column("y", "m"), Column("z", "m")]
    if arm.links >= 3:
        cols.append(Column("pitch", "rad", optional=True))
    idx = _columns_by_name(table, cols, f"an ik input of {arm.name}")
    t = None if idx[0] is None else data[:, idx[0]]
    P = data[:, idx[1:4]]
    pitch = data[:, idx[4]] if len(idx) > 4 and idx[4] is not None else None
    return t, P, pitch


def _unreachable(arm: Any, e: Exception, i: int, line: int, p: np.ndarray) -> str:
    """One unreachable point in the user's words: point and line counted
    from 1, the arm's own tool point named."""
    msg = str(e)
    why = msg.split("is unreachable: ", 1)[1] if "is unreachable: " in msg else msg
    return (f"point {i + 1} (line {line}): target {arm.tool_name} = ({p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}) m "
            f"is unreachable: {why}")


def _ik_rows(arm: Any, P: np.ndarray, pitch: Optional[np.ndarray]) -> Tuple[np.ndarray, List[Optional[Exception]]]:
    """q along the path (Arm.ik_path), NaN at the points it cannot reach, and
    each point's error (None where solved): after a point it cannot reach the
    path goes on from the last point it reached."""
    import hydroarm

    N = len(P)
    Q = np.full((N, arm.n), np.nan)
    errors: List[Optional[Exception]] = [None] * N
    start, q0 = 0, None
    while start < N:
        pit = None if pitch is None else pitch[start:]
        try:
            Q[start:] = np.atleast_2d(arm.ik_path(P[start:], q0=q0, pitches=pit))
            break
        except hydroarm.ReachError as e:
            j = getattr(e, "index", None)
            if not isinstance(j, (int, np.integer)) or not 0 <= j < N - start:
                raise
            j = int(j)
            if j > 0:  # the points before it, on the same branch as before
                Q[start:start + j] = np.atleast_2d(arm.ik_path(
                    P[start:start + j], q0=q0, pitches=None if pitch is None else pitch[start:start + j]))
                q0 = Q[start + j - 1]
            errors[start + j] = e
            start += j + 1
    return Q, errors


def cmd_ik(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    import hydroarm
    from .columns import coordinate_columns

    arm = _load_arm(args).arm
    widths = (3, 4, 5) if arm.links >= 3 else (3, 4)
    what = "x,y,z or t,x,y,z" + (" or x,y,z,pitch or t,x,y,z,pitch" if arm.links >= 3 else "")
    table = read_table(args.input, sys.stdin if args.stdin is None else args.stdin, widths, what)
    t, P, pitch = _ik_input(arm, table)
    lines = table.lines
    given = (["t_s"] if t is not None else []) + ["x_m", "y_m", "z_m"] + (["pitch_rad"] if pitch is not None else [])
    data = np.column_stack([c for c in (t, P, pitch) if c is not None])
    qcols = coordinate_columns(arm)
    if args.all:
        rows = []
        for i, p in enumerate(P):
            try:
                sols = np.atleast_2d(arm.ik(p) if pitch is None else arm.ik(p, pitch=float(pitch[i])))
            except hydroarm.ReachError as e:
                raise CliError(_unreachable(arm, e, i, int(lines[i]), p)) from None
            for k, q in enumerate(sols):
                rows.append([i + 1, k + 1] + list(data[i]) + list(q))
        hdr = ["point", "solution"] + given + qcols
        _write_table(args.output, stdout, hdr, np.array(rows, dtype=float).reshape(-1, len(hdr)))
        return 0
    Q, errors = _ik_rows(arm, P, pitch)
    failed = [i for i, e in enumerate(errors) if e is not None]
    keep = [i for i in range(len(P)) if not (args.skip_failed and errors[i] is not None)]
    status = [("ok" if errors[i] is None else str(getattr(errors[i], "reason", None) or "unreachable")) for i in keep]
    _write_table(args.output, stdout, given + qcols + ["status"], np.column_stack([data, Q])[keep], status=status)
    if not failed:
        return 0
    kind = "skipped" if args.skip_failed else "error"
    for i in failed[:20]:
        stderr.write(f"{PROG} ik: {kind}: {_unreachable(arm, errors[i], i, int(lines[i]), P[i])}\n")
    if len(failed) > 20:
        stderr.write(f"{PROG} ik: ... and {len(failed) - 20} more\n")
    done = "left out of the output" if args.skip_failed else "written with q = nan and their status"
    stderr.write(f"{PROG} ik: {len(failed)} of {len(P)} points unreachable ({done})\n")
    return 0 if args.skip_failed else 1


def cmd_id(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    from . import paper
    from .columns import coordinate_columns, force_columns, rate_columns
    from .paper import is_paper_arm

    arm = _load_arm(args).arm
    n = arm.n
    on_paper = is_paper_arm(arm)
    if args.input is None and args.paper_path:
        if not on_paper:
            raise CliError(f"--paper-path: the paper's path is for the paper's arm only; {arm.name} is another arm")
        t = np.linspace(0.0, paper.T_END, args.samples)
        data = t.reshape(-1, 1)
    else:
        what = f"q, qd, qdd: {n} numbers each" + ("; or t on the paper's path" if on_paper else "")
        # one column t is the paper's path: read it for any arm, to say so below
        table = read_table(args.input, sys.stdin if args.stdin is None else args.stdin, (1, 3 * n), what,
                           shown=None if on_paper else (3 * n,))
        data = table.data
        if table.header is not None:
            if data.shape[1] == 1 and 3 * n != 1:
                _columns_by_name(table, [Column("t", "s", ("time",))], "the paper's path")
            else:
                cols = _q_columns(arm, 0) + _q_columns(arm, 1) + _q_columns(arm, 2)
                data = data[:, _columns_by_name(table, cols, f"an id input of {arm.name}")]
    tau_cols = force_columns(arm)
    if data.shape[1] == 1 and 3 * n != 1:
        if not on_paper:
            raise CliError(f"one column t (the paper's path) is for the paper's arm only; {arm.name} needs "
                           f"{3 * n} columns q, qd, qdd")
        t = data[:, 0]
        q, qd, qdd = paper.fk_inputs(t)
        tau = arm.inverse_dynamics(q, qd, qdd)
        hdr = ["t_s"] + coordinate_columns(arm) + tau_cols
        table = np.column_stack([t, q, tau])
    else:
        q, qd, qdd = data[:, 0:n], data[:, n:2 * n], data[:, 2 * n:3 * n]
        tau = arm.inverse_dynamics(q, qd, qdd)
        hdr = coordinate_columns(arm) + rate_columns(arm, 1) + rate_columns(arm, 2) + tau_cols
        table = np.column_stack([data, tau])
    _write_table(args.output, stdout, hdr, table)
    return 0


def _tau_profile(spec: Optional[str], arm: Any) -> Tuple[Any, str]:
    from .paper import is_paper_arm

    on_paper = is_paper_arm(arm)
    if spec is None:
        spec = "paper" if on_paper else "hold"
    if spec == "paper":
        if not on_paper:
            raise CliError(f"--tau paper: the paper's forces are for the paper's arm only; {arm.name} is another arm: "
                           f"use zero, hold or {arm.n} constants ({', '.join(arm.coordinate_names)})")
        return "paper", "the paper's forces (tau1 = 1.5 sin 2t, F4 = 50(20+t), F7 = 30(20-t))"
    if spec == "zero":
        return "zero", "zero forces"
    if spec == "hold":
        return "hold", "the forces that hold the arm at q0 (gravity), constant"
    try:
        v = _floats(spec, arm.n, "--tau")
    except argparse.ArgumentTypeError as e:
        # a bad command line, as a wrong-length --q0: exit status 2
        raise UsageError(f"{e} ({', '.join(arm.coordinate_names)}); or use --tau "
                       + ("paper, " if on_paper else "") + "zero or hold") from None
    return v, f"constant forces {tuple(v.tolist())}"


def _default_state(arm: Any) -> Tuple[np.ndarray, np.ndarray]:
    """The paper's initial state for its arm; else the slew at 0 (within its
    limits) and every stroke at the middle of where it can go, at rest."""
    from . import paper
    from .paper import is_paper_arm
    from .workspace import stroke_box

    if is_paper_arm(arm):
        return paper.fd_initial_state()
    q = np.zeros(arm.n)
    box = stroke_box(arm)
    q[arm.n - arm.links:] = box.mean(axis=1)
    if arm.slews:
        lo, hi = np.asarray(arm.coordinate_limits, dtype=float)[0]
        q[0] = min(max(0.0, lo), hi)
    return q, np.zeros(arm.n)


def cmd_simulate(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    from .columns import coordinate_columns, rate_columns

    arm = _load_arm(args).arm
    n = arm.n
    q0d, qd0d = _default_state(arm)
    q0 = q0d if args.q0 is None else _per_coordinate(args.q0, arm, "--q0")
    qd0 = qd0d if args.qd0 is None else _per_coordinate(args.qd0, arm, "--qd0")
    tau, words = _tau_profile(args.tau, arm)
    terminal: Any = None
    if args.terminal:
        terminal = True if args.terminal == "all" else [s.strip() for s in args.terminal.split(",") if s.strip()]
    t_eval = None
    if args.dt is not None:
        m = int(math.floor(args.t_end / args.dt + 1e-9)) + 1
        # within [0, t_end]: m * dt may round past the end time
        t_eval = np.minimum(np.arange(m) * args.dt, args.t_end)
    res = arm.simulate(q0, qd0, args.t_end, tau, rtol=args.rtol, atol=args.atol, t_eval=t_eval, terminal=terminal,
                       end_stops=not args.no_end_stops)
    tt = np.asarray(res.t, dtype=float)
    table = np.column_stack([tt, np.asarray(res.q).reshape(-1, n), np.asarray(res.qd).reshape(-1, n)])
    t_final = float(res.t_final)
    if len(tt) == 0 or t_final > tt[-1] + 1e-12:  # with --dt: the state where the run ended, too
        table = np.vstack([table, np.r_[t_final, np.asarray(res.q_final), np.asarray(res.qd_final)]])
    hdr = ["t_s"] + coordinate_columns(arm) + rate_columns(arm, 1)
    _write_table(args.output, stdout, hdr, table)
    events = list(getattr(res, "events", None) or [])
    ev_rows = []  # (name, kind, t, direction)
    for i, e in enumerate(events):
        last = i == len(events) - 1
        kind = "terminal" if (res.event is not None and last and str(e.name) == str(res.event)) else "crossing"
        ev_rows.append((str(e.name), kind, float(e.t), int(e.direction)))
    if res.event is not None and not any(k == "terminal" for _, k, _, _ in ev_rows):
        ev_rows.append((str(res.event), "terminal", float(res.t_event), 0))
    if args.events:
        try:
            with open(args.events, "w", newline="") as f:
                f.write("name,kind,t_s,direction\n")
                f.writelines(f"{nm},{k},{t:.15g},{d:+d}\n" for nm, k, t, d in ev_rows)
        except OSError as e:
            raise CliError(f"cannot write {args.events}: {e.strerror}") from None
    if not args.quiet:
        stderr.write(f"{PROG} simulate: {arm.name}, {words}, from q0 = {tuple(np.asarray(q0).tolist())}, "
                     f"qd0 = {tuple(np.asarray(qd0).tolist())}\n")
        for nm, k, t, d in ev_rows:
            if k == "crossing":
                stderr.write(f"{PROG} simulate: crossed {nm} at t = {t:.6g} s (direction {d:+d})\n")
        stderr.write(f"{PROG} simulate: {getattr(res, 'message', '')}\n")
    status = getattr(res, "status", 0)
    return 1 if isinstance(status, (int, np.integer)) and status < 0 else 0


def cmd_params(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    import hydroarm

    choice = _load_arm(args)
    arm = choice.arm
    desc = bool(args.as_description) or arm.params is None
    to_stdout = args.output is None or args.output == "-"
    as_json = args.json if to_stdout else os.path.splitext(args.output)[1].lower() == ".json"
    preset = choice.option.split(" ", 1)[1] if choice.option.startswith("--arm ") else None
    if preset not in hydroarm.PRESETS:
        preset = None
    if preset is not None and desc and not as_json:
        # a preset's description as shipped: its sources and assumptions
        # are in the file's comments, which its `source` points to
        text = hydroarm.presets.text(preset)
    elif to_stdout or preset is not None:
        text = arm.to_json(as_description=desc) if as_json else arm.to_toml(as_description=desc)
        if preset is not None:  # JSON has no comments: point to the shipped file
            text = text.replace("see the comments of this file",
                                f"see the comments of the preset's TOML file: hydroarm params --arm {preset}")
    else:
        arm.to_file(args.output, as_description=desc)
        return 0
    text = text if text.endswith("\n") else text + "\n"
    if to_stdout:
        stdout.write(text)
        return 0
    try:
        with open(args.output, "w", encoding="utf-8", newline="") as f:
            f.write(text)
    except OSError as e:
        raise CliError(f"cannot write {args.output}: {e.strerror}") from None
    return 0


#: The most grid states ``workspace --samples`` may ask for: some 70 times
#: the default (about 30 000), a few hundred MB.
MAX_WORKSPACE_STATES = 2_000_000
#: Bytes per grid state the workspace holds at its peak: the strokes, q, the
#: tool point and the closure and envelope work arrays, 8-byte floats (an
#: estimate, measured within a factor 2 on the presets).
WORKSPACE_BYTES_PER_STATE = 400


def _check_workspace_size(arm: Any, samples: Optional[int]) -> None:
    """Refuses a --samples whose grid (samples ** strokes states) would not fit, before allocating it."""
    if samples is None:
        return
    k = arm.links
    states = float(samples) ** k
    if states <= MAX_WORKSPACE_STATES:
        return
    most = int(math.floor(MAX_WORKSPACE_STATES ** (1.0 / k) + 1e-9))
    gb = states * WORKSPACE_BYTES_PER_STATE / 1e9
    raise UsageError(f"--samples {samples}: {samples}^{k} = {states:.3g} grid states for the {k} strokes of "
                     f"{arm.name} would need about {gb:.3g} GB of memory; at most {most} per stroke for this arm "
                     f"({MAX_WORKSPACE_STATES:.0e} states)")


def cmd_workspace(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    from . import report, workspace
    from .figures import WORKSPACE_FIGURE, require_matplotlib, write_workspace_figure

    t_start = time.perf_counter()
    choice = _load_arm(args)
    arm = choice.arm
    _out_dir(args.out)
    require_matplotlib()  # the envelope's triangulation is matplotlib's, too
    _check_workspace_size(arm, args.samples)
    ws = workspace.workspace(arm, samples=args.samples)
    _make_dir(args.out)
    files = [os.path.basename(p) for p in report.write_workspace(ws, arm, args.out)]
    if not args.no_figure:
        files.append(os.path.basename(write_workspace_figure(ws, arm, os.path.join(args.out, WORKSPACE_FIGURE),
                                                             dpi=args.dpi)))
    if not args.quiet:
        ex = ws.extremes
        k = arm.links
        axis, foot, plane = (("the slew axis", "the foot of the slew axis", "slew at 0") if arm.slews else
                             ("x = 0", "the world origin", "fixed base"))
        lines = [
            f"workspace of {arm.name} ({choice.source}), tool point {ws.tool}, {plane}: {len(ws.points)} stroke "
            f"states ({ws.samples} per stroke) and the box's edges; envelope resolution {ws.spacing:.3g} m",
            f"  max reach  {ex['max_reach']['value']:.4f} m from {axis}, at (x, z) = "
            f"({ex['max_reach']['x']:.4f}, {ex['max_reach']['z']:.4f}) m",
            f"  max height {ex['max_height']['value']:.4f} m, at x = {ex['max_height']['x']:.4f} m",
        ]
        d = ex["max_depth"]
        if d["value"] > 0:
            lines.append(f"  max depth  {d['value']:.4f} m below z = {ws.ground:g} ({foot}), at x = {d['x']:.4f} m")
        else:
            lines.append(f"  max depth  none: the tool point stays {-d['value']:.4f} m or more above z = {ws.ground:g} "
                         f"({foot})")
        strokes = ", ".join(f"{nm} [{lo:.4g}, {hi:.4g}] m" for nm, (lo, hi) in
                            zip(arm.coordinate_names[arm.n - k:], ws.box))
        lines.append(f"  strokes sampled: {strokes}")
        lines.append(f"wrote {', '.join(files)} to {args.out} in {time.perf_counter() - t_start:.1f} s")
        stdout.write("\n".join(lines) + "\n")
    return 0


def read_trajectory(path: str, arm: Any, stdin: TextIO) -> Tuple[np.ndarray, np.ndarray]:
    """Reads a trajectory CSV: ``t, <coordinate names...>`` (the header is
    optional, its names in any order and they may carry units: ``t_s``,
    ``slew_rad``, …; without one the columns are in that order), times
    strictly increasing. Returns ``(t (N,), q (N, n))``."""
    names = list(arm.coordinate_names)
    table = read_table(path, stdin, (arm.n + 1,), "t, " + ", ".join(names))
    fname = table.name
    data = table.data
    if table.header is not None:
        cols = [Column("t", "s", ("time",))] + _q_columns(arm, 0)
        data = data[:, _columns_by_name(table, cols, f"a trajectory of {arm.name}")]
    t = data[:, 0]
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if len(bad):
        i = int(bad[0]) + 1
        raise CliError(f"{fname}: the times must increase strictly; line {int(table.lines[i])} has t = {t[i]:g} s "
                       f"after t = {t[i - 1]:g} s")
    if len(t) < 4:
        raise CliError(f"{fname}: a trajectory needs at least 4 times, got {len(t)}")
    return t, data[:, 1:]


def cmd_hydraulics(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    import hydroarm
    from . import hydraulics, report, trajectory
    from .figures import HYDRAULICS_FIGURE, require_matplotlib, write_hydraulics_figure

    t_start = time.perf_counter()
    choice = _load_arm(args)
    arm = choice.arm
    if not arm.has_hydraulics:
        raise CliError(f"{arm.name} has no hydraulic data (a [hydraulics] circuit and every cylinder's "
                       "[links.cylinder.hydraulics]; docs/model.md §10.1)")
    _out_dir(args.out)
    if not args.no_figure:
        require_matplotlib()
    if args.trajectory is not None:
        if args.samples is not None or args.duration is not None:
            raise UsageError("--samples and --duration shape the built-in trajectory; not with --trajectory")
        t, q = read_trajectory(args.trajectory, arm, sys.stdin if args.stdin is None else args.stdin)
        name = "<stdin>" if args.trajectory == "-" else os.path.basename(args.trajectory)
        try:
            traj = trajectory.trajectory_from_samples(t, q, args.derivatives or "spline", source=f"the file `{name}`")
        except ValueError as e:
            raise CliError(f"{name}: {e}") from None
    else:
        traj = trajectory.demo_trajectory(arm, samples=args.samples or 401, duration=args.duration)
        if args.derivatives:
            traj = trajectory.trajectory_from_samples(traj.t, traj.q, args.derivatives,
                                                    source=traj.source + " (sampled)")
        traj.source = "the built-in trajectory: " + traj.source
    try:
        run = hydraulics.hydraulics(arm, traj)
    except hydroarm.HydroarmError as e:
        raise _with_time(e, traj.t) from None
    _make_dir(args.out)
    figure = None if args.no_figure else HYDRAULICS_FIGURE
    cmd = "hydroarm hydraulics --out DIR" + (f" {choice.option}" if choice.option else "") + (
        f" --trajectory {os.path.basename(args.trajectory)}" if args.trajectory else "")
    files = [os.path.basename(p) for p in report.write_hydraulics(
        run, arm, args.out, figure=figure, command=cmd, version=hydroarm.__version__, arm_source=choice.source)]
    if args.trajectory is None:
        from .columns import coordinate_columns

        files.append(os.path.basename(report.write_csv(
            os.path.join(args.out, report.TRAJECTORY_FILE),
            [("t_s", traj.t)] + [(c, traj.q[:, j]) for j, c in enumerate(coordinate_columns(arm))])))
    if figure:
        files.append(os.path.basename(write_hydraulics_figure(run, os.path.join(args.out, figure))))
    if not args.quiet:
        stdout.write(_hydraulics_summary(run, files, args.out, time.perf_counter() - t_start))
    return 0


def _hydraulics_summary(run: Any, files: List[str], out: str, wall: float) -> str:
    tr = run.traj
    p = run.pump_summary
    lines = [
        f"hydraulics of {run.arm_name} along {tr.source}: {len(tr.t)} samples on "
        f"[{tr.t[0]:g}, {tr.t[-1]:g}] s",
        f"  rates and accelerations: {tr.derivatives}",
    ]
    for c in run.cylinder_summary:
        over = (f"  OVER RELIEF ({c['relief_pressure_Pa'] / 1e6:.4g} MPa) from t = {c['over_relief_from_s']:.4g} s"
                if c["over_relief"] else "")
        lines.append(f"  {c['name']}: peak {c['peak_pressure_Pa'] / 1e6:.4g} MPa at t = {c['peak_pressure_t_s']:.4g} s, "
                     f"peak inflow {c['peak_flow_m3_per_s'] * 6e4:.4g} L/min, peak |power| "
                     f"{abs(c['peak_power_W']) / 1e3:.4g} kW{over}")
    lines.append(f"  pump: peak flow {p['peak_flow'] * 6e4:.4g} L/min, peak pressure {p['peak_pressure'] / 1e6:.4g} MPa, "
                 f"peak power {p['peak_power'] / 1e3:.4g} kW; energy used (∫ pump power dt) {p['energy_J'] / 1e3:.6g} kJ")
    over = [c["name"] for c in run.cylinder_summary if c["over_relief"]]
    if over:
        lines.append(f"  over relief: {', '.join(over)} (reported, not refused: the motion is not possible as asked)")
    lines.append(f"wrote {', '.join(files)} to {out} in {wall:.1f} s")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------- parser

def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG,
        description="Kinematics, dynamics and hydraulics of hydraulic manipulators with local closed loops "
        "(the paper's arm of My & Hoan, 2019, by default). All units SI, angles in rad.",
        epilog="Start with:  hydroarm paper --out paper-out   (figures, CSVs and report.md of the paper's cases); "
        "hydroarm --arm compact-excavator workspace --out ws",
    )
    p.add_argument("--version", action="store_true", help="print hydroarm's version and exit")
    p.add_argument("--arm", dest="global_arm", metavar="NAME|FILE",
                   help="the arm of every command (as each command's --arm)")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    def common(sp: argparse.ArgumentParser) -> None:
        sp.add_argument("--arm", metavar="NAME|FILE",
                        help="the arm: a preset (my-hoan-2019, the default; compact-excavator; patu-655-crane) or a "
                        ".toml/.json file (an arm description or the paper's flat parameters)")
        sp.add_argument("--params", metavar="FILE", help="the arm's file (.toml or .json), as --arm FILE")

    def out_dir(sp: argparse.ArgumentParser) -> None:  # --out DIR, then the arm
        sp.add_argument("--out", "-o", required=True, metavar="DIR", help="output folder (created if missing)")
        common(sp)

    def csv_io(sp: argparse.ArgumentParser, reads: bool = True) -> None:  # [IN.csv] --output OUT.csv, then the arm
        if reads:
            sp.add_argument("input", nargs="?", metavar="IN.csv", help="input CSV (default or '-': stdin)")
        sp.add_argument("--output", "-o", metavar="OUT.csv", help="output CSV (default: stdout)")
        common(sp)

    def tolerances(sp: argparse.ArgumentParser, of: str = "") -> None:
        sp.add_argument("--rtol", type=_positive, default=1e-8, help=f"relative tolerance{of} (default 1e-8)")
        sp.add_argument("--atol", type=_positive, default=1e-10, help=f"absolute tolerance{of} (default 1e-10)")

    def quiet(sp: argparse.ArgumentParser, what: str) -> None:
        sp.add_argument("--quiet", "-q", action="store_true", help=what)

    sp = sub.add_parser("paper", help="reproduce the paper: Figs. 2-12 (and 9b), one CSV per figure, report.md",
                        description="Runs every case of the paper (docs/model.md §9) on the paper's arm (or a file of "
                        "its flat parameters) and writes the figures (PNG), one CSV per figure, params.toml and "
                        "report.md into DIR. Fig. 9 is the paper's forward-dynamics case without end stops, as the "
                        "paper's model has none; Fig. 9b is the same case with the cylinders' end stops.")
    out_dir(sp)
    sp.add_argument("--samples", type=_count, default=1001, metavar="N",
                    help="samples on [0, 10] s for the kinematic and inverse-dynamic cases (default 1001)")
    tolerances(sp, " of the simulations")
    sp.add_argument("--no-figures", action="store_true", help="write the CSVs and the report only (no matplotlib needed)")
    quiet(sp, "no progress lines or summary")
    sp.set_defaults(func=cmd_paper)

    sp = sub.add_parser("ik", help="inverse kinematics: CSV of x,y,z (m) in, q out",
                        description="Reads tool-point positions, one per row, under a header that names the "
                        "columns, in any order, units allowed: x, y, z (m; or x_m, y_m, z_m), optionally t (s) and, "
                        "for an arm of three or more links, pitch (the tool's pitch, rad). Without a header the "
                        "columns are taken by position: x,y,z or t,x,y,z, and for three or more links also "
                        "x,y,z,pitch (four columns) or t,x,y,z,pitch. Rows are taken as a path: the solution "
                        "follows one continuous branch (Arm.ik_path). Writes every row with q in the arm's "
                        "coordinates and a last column status: ok, or why the point cannot be reached (q is then "
                        "nan, the point is reported on stderr with its line, and the exit status is 1; or "
                        "--skip-failed). With --all, every solution of every point (Arm.ik).")
    csv_io(sp)
    sp.add_argument("--all", action="store_true", help="every solution of each point, with point and solution "
                    "numbers (from 1, as the points' error messages count them)")
    sp.add_argument("--skip-failed", action="store_true",
                    help="leave the points it cannot reach out of the output (they are reported on stderr with "
                    "their line numbers) and exit 0")
    sp.set_defaults(func=cmd_ik)

    sp = sub.add_parser("id", help="inverse dynamics: CSV of q,qd,qdd (or t, paper's path) in, forces out",
                        description="Reads rows of 3n columns: q, its rates, its accelerations (rad, m, rad/s, m/s, "
                        "rad/s^2, m/s^2; n = the arm's coordinates), under a header that names them as the output "
                        "does (theta1_rad, d4_m, ..., theta1dot_rad_per_s, ..., theta1ddot_rad_per_s2, ...; units "
                        "optional; any order) or, without a header, in that order; for the paper's arm also rows "
                        "of one column t (s): its path theta1 = pi t/18, d4 = 0.1 + 0.005 t, d7 = 0.1 + 0.02 t at "
                        "those times. "
                        "Writes the forces: the slew torque (N m) and each cylinder's force (N).")
    csv_io(sp)
    sp.add_argument("--paper-path", action="store_true", help="no input: the paper's path at --samples times on [0, 10] s")
    sp.add_argument("--samples", type=_count, default=101, metavar="N", help="with --paper-path: number of times (default 101)")
    sp.set_defaults(func=cmd_id)

    sp = sub.add_parser("simulate", help="forward dynamics: options in, CSV of t,q,qd out",
                        description="Integrates the equations of motion (Arm.simulate). Defaults: for the paper's "
                        "arm its forward-dynamics case, q0 = (0, 0.1, 0.1), qd0 = 0, the paper's forces; for another "
                        "arm the slew at 0 and each stroke mid-way, at rest, under the forces that hold it there. "
                        "Limit crossings and the end are reported on stderr (and with --events in a CSV). The run "
                        "stops at a loop's dead point. The cylinders' end stops act unless --no-end-stops "
                        "(the paper's model has none: its run ends at loop 2's dead point).")
    csv_io(sp, reads=False)
    sp.add_argument("--q0", type=_numbers("--q0"), metavar="Q1,Q2,...",
                    help="initial q, one number per coordinate (rad, m); paper's arm default 0,0.1,0.1")
    sp.add_argument("--qd0", type=_numbers("--qd0"), metavar="V1,V2,...",
                    help="initial qd, one number per coordinate (rad/s, m/s); default 0")
    sp.add_argument("--t-end", type=_positive, default=10.0, metavar="T", help="end time, s (default 10)")
    sp.add_argument("--tau", default=None, metavar="paper|zero|hold|F1,F2,...",
                    help="applied forces: 'paper' (the paper's arm only; its default), 'zero', 'hold' (the gravity "
                    "forces at q0, constant; the default of other arms) or one constant per coordinate (N m, N)")
    sp.add_argument("--dt", type=_positive, metavar="DT",
                    help="output step, s (default: the solver's own steps); the last row is where the run ended")
    tolerances(sp)
    sp.add_argument("--terminal", metavar="NAMES|all",
                    help="make limit crossings end the run: 'all', or names such as d4_min,d7_max")
    sp.add_argument("--no-end-stops", action="store_true",
                    help="no end-stop cushions: a stroke may run past its travel (the paper's model)")
    sp.add_argument("--events", metavar="EVENTS.csv", help="write the crossings and the terminal event to this CSV")
    quiet(sp, "nothing on stderr")
    sp.set_defaults(func=cmd_simulate)

    sp = sub.add_parser("workspace", help="the tool point's workspace in the arm's plane: envelope, reach, height, depth",
                        description="Samples the strokes on a grid over their travel (where the loops close), slew "
                        "at 0, and the edges of the stroke box (one stroke run over its travel, the others at a "
                        "limit). Writes workspace.csv (the envelope: x, z of the tool point, m, a closed polygon), "
                        "workspace_extremes.csv (maximum reach from the slew axis, height, depth below z = 0, each "
                        "with the state q that attains it) and workspace.png (reach against height, as an "
                        "excavator's spec sheet draws it), and prints the extremes.")
    out_dir(sp)
    sp.add_argument("--samples", type=_count, metavar="N",
                    help="grid values per stroke (default: about 30000 states in all, e.g. 31 per stroke for three)")
    sp.add_argument("--dpi", type=_count, default=100, metavar="DPI", help="the figure's resolution (default 100)")
    sp.add_argument("--no-figure", action="store_true", help="the CSVs only")
    quiet(sp, "print nothing")
    sp.set_defaults(func=cmd_workspace)

    sp = sub.add_parser("hydraulics", help="pressures, flows and power along a trajectory (meter-in)",
                        description="Hydraulic inverse dynamics (Arm.hydraulic_inverse_dynamics, docs/model.md §10.3) "
                        "along a trajectory: a CSV with the header t, <coordinate names> (q at each time; names may "
                        "carry units, t_s, slew_rad, ...; any order; without a header, in that order); its rates and "
                        "accelerations come from the not-a-knot cubic spline through the samples (or --derivatives central). Without --trajectory, the arm's "
                        "built-in trajectory: the paper's path for the paper's arm; for another arm a quintic "
                        "rest-to-rest move of each stroke from 30 % to 70 % of its travel and the slew from 0 to "
                        "0.5 rad over 4 s (written to trajectory.csv). Writes hydraulics.csv, summary.csv, "
                        "summary.md and hydraulics.png. States over a relief pressure are reported, not refused.")
    out_dir(sp)
    sp.add_argument("--trajectory", "-t", metavar="FILE.csv", help="the trajectory ('-': stdin); default: built in")
    sp.add_argument("--derivatives", choices=("spline", "central"),
                    help="rates and accelerations of q(t): the cubic spline (default) or central differences; "
                    "the built-in trajectory has exact ones unless this is given")
    sp.add_argument("--samples", type=_count4, metavar="N", help="samples of the built-in trajectory (default 401)")
    sp.add_argument("--duration", type=_positive, metavar="T",
                    help="duration of the built-in quintic move, s (default 4); for the paper's arm it replaces "
                    "its path by such a move")
    sp.add_argument("--no-figure", action="store_true", help="no hydraulics.png")
    quiet(sp, "print nothing")
    sp.set_defaults(func=cmd_hydraulics)

    add_chart_parser(sub, out_dir, quiet)

    sp = sub.add_parser("params", help="print the arm (a template for --arm FILE)",
                        description="Prints the arm as TOML (or JSON): its flat parameters where it has them (the "
                        "paper's arm), else its description; --as-description prints the description of any arm. "
                        "Or writes it to a file.")
    common(sp)
    sp.add_argument("--json", action="store_true", help="JSON instead of TOML")
    sp.add_argument("--as-description", action="store_true",
                    help="the arm's description (links, pins, cylinders, ...) even for the paper's arm")
    sp.add_argument("--output", "-o", metavar="FILE", help="write to FILE (.toml or .json by extension)")
    sp.set_defaults(func=cmd_params)
    add_study_parser(sub)
    p.commands = dict(sub.choices)  # type: ignore[attr-defined]  # for the usage of a command given a bad option
    return p


def main(argv: Optional[Sequence[str]] = None, *, stdin: Optional[TextIO] = None,
         stdout: Optional[TextIO] = None, stderr: Optional[TextIO] = None) -> int:
    """Runs the command line; returns the exit status (0 ok, 1 error, 2 usage)."""
    stdout = sys.stdout if stdout is None else stdout
    stderr = sys.stderr if stderr is None else stderr
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(None if argv is None else list(argv))
    except SystemExit as e:  # --help, usage errors
        return int(e.code) if isinstance(e.code, int) else (0 if e.code is None else 2)
    if extra:
        return _unknown_arguments(parser, args, extra, stderr)
    if args.version:
        from . import __version__

        stdout.write(f"{PROG} {__version__}\n")
        return 0
    if args.command is None:
        parser.print_help(stderr)
        return 2
    args.stdin = stdin
    args.stderr_stream = stderr
    try:
        return int(args.func(args, stdout, stderr) or 0)
    except KeyboardInterrupt:
        stderr.write(f"{PROG} {args.command}: interrupted\n")
        return 130
    except MemoryError:
        # numpy's _ArrayMemoryError is one: a size no option bound foresaw
        stderr.write(f"{PROG} {args.command}: error: out of memory: the run asks for more memory than this "
                     "machine has (fewer --samples, or a shorter input)\n")
        return 1
    except (CliError, ValueError, OSError, ImportError) as e:
        # hydroarm's exceptions are ValueError subclasses; FileNotFoundError etc. are OSError
        msg = str(e) or type(e).__name__
        if isinstance(e, FileNotFoundError) and e.filename:
            msg = f"no such file: {e.filename}"
        stage = getattr(e, "hydroarm_stage", None)
        if stage:
            msg = f"{stage}: {type(e).__name__}: {msg}"
        stderr.write(f"{PROG} {args.command}: error: {msg}\n")
        return 2 if isinstance(e, UsageError) else 1
    except Exception as e:  # a defect of hydroarm's: still no traceback for the user
        stderr.write(f"{PROG} {args.command}: internal error: {type(e).__name__}: {e} (please report it, with the "
                     "command line)\n")
        return 3


def _unknown_arguments(parser: argparse.ArgumentParser, args: argparse.Namespace, extra: Sequence[str],
                       stderr: TextIO) -> int:
    """An argument no parser takes: the usage of the command it was given to
    and the closest option of that command (exit status 2)."""
    sp = parser.commands.get(args.command) if args.command else None
    target = sp or parser
    options = [o for a in target._actions for o in a.option_strings]
    word = next((x for x in extra if x.startswith("-")), extra[0])
    close = difflib.get_close_matches(word.split("=", 1)[0], options, n=1, cutoff=0.5)
    hint = f"; did you mean {close[0]}?" if close else f"; {args.command or PROG} takes {', '.join(options)}"
    target.print_usage(stderr)
    where = f"{PROG} {args.command}" if args.command else PROG
    stderr.write(f"{where}: error: unrecognized argument{'s' if len(extra) > 1 else ''} {' '.join(extra)}{hint}\n")
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
