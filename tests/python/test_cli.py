"""The `hydroarm` command line: `hydroarm paper` reproduces the paper.

One run of `hydroarm paper` into a temporary folder serves most tests; the
files it writes are checked against the library and against fixed values of
docs/model.md.
"""

from __future__ import annotations

import io
import re
import shutil
import struct
import subprocess
import sys

import numpy as np
import pytest

import hydroarm
from cli_run import numeric, read_csv
from cli_run import run_cli as run_redirected
from hydroarm import paper
from hydroarm.paper_cases import CYLINDER_MASSES
from hydroarm.cli import main
from hydroarm.figures import EXTRA_FIGURES, FIGURES
from hydroarm.report import CSV_FILES, EXTRA_CSV_FILES, PARAMS_FILE, REPORT_FILE

try:  # the figures need the optional matplotlib (pip install 'hydroarm[figures]')
    import matplotlib  # noqa: F401

    HAVE_MPL = True
except ImportError:
    HAVE_MPL = False
needs_mpl = pytest.mark.skipif(not HAVE_MPL, reason="matplotlib is not installed (pip install 'hydroarm[figures]')")
FIG_ARGS = () if HAVE_MPL else ("--no-figures",)

E0 = (-0.43125, 0.0, 1.3136151)  # docs/model.md §6.2: E at t = 0 on the paper's path
HOLDING = (0.0, 1194.2755, 1029.2349)  # docs/model.md §6.2: holding forces at q = (0, 0.1, 0.1)
T_DEAD = 0.386  # docs/model.md §9.2: loop 2 reaches the dead-point margin


def run_cli(*argv: str, stdin: str = ""):
    out, err = io.StringIO(), io.StringIO()
    rc = main(list(argv), stdin=io.StringIO(stdin), stdout=out, stderr=err)
    return rc, out.getvalue(), err.getvalue()


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    rc, stdout, stderr = run_cli("paper", "--out", str(out), *FIG_ARGS)
    assert rc == 0, stderr
    return out, stdout, stderr


# ------------------------------------------------------------------ files

def test_every_file_written(paper_run):
    out, _, _ = paper_run
    figures = [f for f, _ in FIGURES + EXTRA_FIGURES] if HAVE_MPL else []
    expected = figures + list(CSV_FILES) + list(EXTRA_CSV_FILES) + [REPORT_FILE, PARAMS_FILE]
    assert len(FIGURES) == 11 and len(CSV_FILES) == 11
    for name in expected:
        assert (out / name).is_file(), name
        assert (out / name).stat().st_size > 0, name


@needs_mpl
def test_pngs_are_real_images(paper_run):
    out, _, _ = paper_run
    for name, _ in FIGURES + EXTRA_FIGURES:
        w, h = png_size(out / name)
        assert w >= 400 and h >= 400, (name, w, h)


def test_progress_line_per_stage(paper_run):
    _, stdout, stderr = paper_run
    lines = [ln for ln in stderr.splitlines() if ln.startswith("hydroarm paper: [")]
    assert len(lines) == (9 if HAVE_MPL else 8), stderr
    for word in ("forward kinematics", "inverse kinematics", "configurations", "forward dynamics",
                 "inverse dynamics", "round trip", "data", "report") + (("figures",) if HAVE_MPL else ()):
        assert any(word in ln for ln in lines), word
    assert "IK recovery error" in stdout and "round-trip error" in stdout


def test_csvs_are_headed_with_units(paper_run):
    out, _, _ = paper_run
    unit = re.compile(r"_(s|m|rad|deg|Nm|N|m_per_s|rad_per_s|1)$")
    for name in list(CSV_FILES) + list(EXTRA_CSV_FILES):
        header, body = read_csv(out / name)
        assert body, name
        for col in header:
            if col in ("point", "name", "kind", "direction"):
                continue
            assert unit.search(col), (name, col)
        for row in body:
            assert len(row) == len(header), name


# ------------------------------------------- CSVs against fixed values and the library

def test_E_at_t0_is_models_value(paper_run):
    out, _, _ = paper_run
    for name in ("fig02_E.csv", "fig03_path.csv"):
        header, d = numeric(out / name)
        assert header[:4] == ["t_s", "x_E_m", "y_E_m", "z_E_m"]
        assert d[0, 0] == 0.0 and d[-1, 0] == 10.0
        np.testing.assert_allclose(d[0, 1:4], E0, atol=1e-7)


def test_fk_csvs_agree_with_library(paper_run):
    out, _, _ = paper_run
    arm = hydroarm.Arm()
    _, E = numeric(out / "fig02_E.csv")
    _, V = numeric(out / "fig04_Edot.csv")
    rows = [0, 137, 500, 900, len(E) - 1]
    t = E[rows, 0]
    q, qd, _ = paper.fk_inputs(t)
    np.testing.assert_allclose(E[rows, 1:4], arm.fk(q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(V[rows, 1:4], arm.ee_velocity(q, qd), rtol=0, atol=1e-12)
    # and the paper's closed form of §2.3 is that path
    np.testing.assert_allclose(E[:, 1:4], paper.ik_path(E[:, 0]), atol=1e-9)


def test_ik_csvs_recover_the_inputs(paper_run):
    out, _, _ = paper_run
    arm = hydroarm.Arm()
    h, d = numeric(out / "fig05_ik_q.csv")
    c = {name: i for i, name in enumerate(h)}
    q_ik = d[:, [c["theta1_ik_rad"], c["d4_ik_m"], c["d7_ik_m"]]]
    q_in, _, _ = paper.fk_inputs(d[:, 0])
    np.testing.assert_allclose(q_ik, q_in, atol=1e-8)
    np.testing.assert_allclose(q_ik, arm.ik_path(paper.ik_path(d[:, 0])), atol=1e-12)
    # the paper's eq. (8) theta1 is right before t = 9 s and off by pi after
    th_paper = d[:, c["theta1_paper_eq8_rad"]]
    before, after = d[:, 0] < 8.9, d[:, 0] > 9.1
    np.testing.assert_allclose(th_paper[before], q_in[before, 0], atol=1e-9)
    np.testing.assert_allclose(q_in[after, 0] - th_paper[after], np.pi, atol=1e-9)
    h6, d6 = numeric(out / "fig06_ik_theta2_theta5.csv")
    z = arm.closure(q_in[[0, -1]])
    np.testing.assert_allclose(d6[[0, -1], 1], z[:, 0], atol=1e-8)
    np.testing.assert_allclose(d6[[0, -1], 2], z[:, 2], atol=1e-8)
    assert d6[0, 1] == pytest.approx(0.0, abs=1e-9)
    assert d6[0, 4] == pytest.approx(149.246, abs=1e-3)  # theta5 in deg, docs/model.md §3


def test_configuration_csvs(paper_run):
    out, _, _ = paper_run
    arm = hydroarm.Arm()
    for name, t in (("fig07_config_t0.csv", 0.0), ("fig08_config_t10.csv", 10.0)):
        header, body = read_csv(out / name)
        assert header == ["point", "x_m", "y_m", "z_m", "rho_m", "h_m"]
        got = {row[0]: np.array([float(v) for v in row[1:4]]) for row in body}
        assert set(got) == {"O", *hydroarm.paper.POINT_NAMES}
        pts = arm.points(paper.fk_inputs(t)[0])
        for k, v in pts.items():
            np.testing.assert_allclose(got[k], v, atol=1e-8)
    _, body = read_csv(out / "fig07_config_t0.csv")
    e = next(r for r in body if r[0] == "E")
    np.testing.assert_allclose([float(v) for v in e[1:4]], E0, atol=1e-7)
    np.testing.assert_allclose(float(e[4]), E0[0], atol=1e-7)  # rho_E < 0: behind the slew axis


def test_inverse_dynamics_csvs_agree_with_library(paper_run):
    out, _, _ = paper_run
    arm = hydroarm.Arm()
    massless = hydroarm.paper.replace(arm, **{m: 0.0 for m in CYLINDER_MASSES})
    rows = [0, 250, 777, 1000]
    for k, name in enumerate(("fig10_tau1.csv", "fig11_F4.csv", "fig12_F7.csv")):
        header, d = numeric(out / name)
        assert header[0] == "t_s" and "massless" in header[1] and "with_cylinder_masses" in header[2]
        q, qd, qdd = paper.fk_inputs(d[rows, 0])
        np.testing.assert_allclose(d[rows, 1], massless.inverse_dynamics(q, qd, qdd)[:, k], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(d[rows, 2], arm.inverse_dynamics(q, qd, qdd)[:, k], rtol=1e-12, atol=1e-9)
    # the cylinder masses change the forces (the paper's point)
    _, F4 = numeric(out / "fig11_F4.csv")
    assert np.max(np.abs(F4[:, 2] - F4[:, 1])) > 50.0


def test_forward_dynamics_csv_ends_at_the_dead_point(paper_run):
    out, _, _ = paper_run
    header, d = numeric(out / "fig09_forward_dynamics.csv")
    assert header[:4] == ["t_s", "theta1_rad", "d4_m", "d7_m"]
    np.testing.assert_allclose(d[0, 1:7], [0.0, 0.1, 0.1, 0.0, 0.0, 0.0], atol=1e-12)
    assert d[-1, 0] == pytest.approx(T_DEAD, abs=2e-3)
    assert d[-1, 0] < 1.0  # not the paper's 10 s
    assert np.all(d[1:, 2] < 0.1) and np.all(d[1:, 3] < 0.1)  # both strokes fall at once
    # |sin mu2| at the end is at the margin
    assert d[-1, header.index("abs_sin_mu2_1")] == pytest.approx(0.01, abs=1e-3)
    header, body = read_csv(out / "fig09_events.csv")
    assert header == ["name", "kind", "t_s", "direction"]
    events = [(r[0], r[1], float(r[2]), float(r[3])) for r in body]
    crossings = {(n, round(t, 9), d) for n, k, t, d in events if k == "crossing"}
    assert ("d4_min", 0.0, -1.0) in crossings and ("d7_min", 0.0, -1.0) in crossings
    terminal = [e for e in events if e[1] == "terminal"]
    assert len(terminal) == 1 and terminal[0][0] == "loop2_dead_point"
    assert terminal[0][2] == pytest.approx(T_DEAD, abs=2e-3)


def test_forward_dynamics_with_end_stops_csv(paper_run):
    # Fig. 9b: the same case with the cylinders' end stops: the arm rests on
    # them, d4 lifts off when F4 = 50(20 + t) reaches the holding force, the
    # run ends at loop 1's dead point.
    out, _, _ = paper_run
    arm = hydroarm.Arm()
    header, d = numeric(out / "fig09b_forward_dynamics_end_stops.csv")
    assert header == ["t_s", "theta1_rad", "d4_m", "d7_m", "theta1dot_rad_per_s", "d4dot_m_per_s", "d7dot_m_per_s",
                      "abs_sin_mu1_1", "abs_sin_mu2_1", "end_stop_F4_N", "end_stop_F7_N"]
    c = {name: i for i, name in enumerate(header)}
    np.testing.assert_allclose(d[0, 1:7], [0.0, 0.1, 0.1, 0.0, 0.0, 0.0], atol=1e-12)
    assert np.all(np.diff(d[:, 0]) > 0) and np.max(np.diff(d[:, 0])) <= 0.01 + 1e-12
    header_e, body = read_csv(out / "fig09b_events.csv")
    assert header_e == ["name", "kind", "t_s", "direction"]
    events = [(r[0], r[1], float(r[2]), float(r[3])) for r in body]
    lift = {n: t for n, k, t, dd in events if k == "crossing" and dd > 0 and n.endswith("_min")}
    assert set(lift) == {"d4_min", "d7_min"}
    terminal = [e for e in events if e[1] == "terminal"]
    assert len(terminal) == 1 and terminal[0][0] == "loop1_dead_point"
    assert d[-1, 0] == pytest.approx(terminal[0][2], abs=1e-12)
    # on the stops until d4 lifts off: both strokes within the cushions' give
    # of d_min (held F/k: well under 0.1 mm), then d4 rises
    rest = d[:, 0] < lift["d4_min"]
    assert np.all(np.abs(d[rest, 2] - 0.1) < 1e-4) and np.all(np.abs(d[rest, 3] - 0.1) < 1e-4)
    # d4 lifts off where the applied F4 = 50(20 + t) reaches the force that holds the arm at q(0)
    t_hold = arm.gravity([0.0, 0.1, 0.1])[1] / 50.0 - 20.0
    assert lift["d4_min"] == pytest.approx(t_hold, abs=2e-3)
    assert lift["d4_min"] < lift["d7_min"] < terminal[0][2]
    # it ends where loop 1 stops closing: d4 at the top of its assembly domain, |sin mu1| at the margin
    assert d[-1, 2] == pytest.approx(arm.assembly_domain[0, 1], abs=1e-3)
    assert d[-1, c["abs_sin_mu1_1"]] == pytest.approx(0.01, abs=1e-6)
    assert d[-1, 0] > 10 * T_DEAD  # much longer than without the stops
    # the cushions' forces obey their law: F = max(0, k (d_min - d) - c d') past d_min, 0 within the travel
    for j, (dn, vn, fn) in enumerate((("d4_m", "d4dot_m_per_s", "end_stop_F4_N"),
                                      ("d7_m", "d7dot_m_per_s", "end_stop_F7_N"))):
        stop = arm.description["links"][j]["cylinder"]["hydraulics"]["end_stop"]
        delta = arm.coordinate_limits[1 + j, 0] - d[:, c[dn]]
        law = np.where(delta > 0, np.maximum(0.0, stop["stiffness"] * delta - stop["damping"] * d[:, c[vn]]), 0.0)
        np.testing.assert_allclose(d[:, c[fn]], law, atol=1e-6)
        assert d[:, c[fn]].max() > 100.0
    # the report quotes the run's numbers
    text = (out / REPORT_FILE).read_text(encoding="utf-8")
    assert "### Forward dynamics with the cylinders' end stops (Fig. 9b)" in text
    assert f"d4 lifts off its stop at **t = {lift['d4_min']:.3f} s**" in text
    assert f"d7 at **t = {lift['d7_min']:.3f} s**" in text
    assert f"`loop1_dead_point` at **t = {terminal[0][2]:.3f} s**" in text
    if HAVE_MPL:
        assert "](fig09b_forward_dynamics_end_stops.png)" in text


def test_roundtrip_csv(paper_run):
    out, _, _ = paper_run
    header, d = numeric(out / "roundtrip.csv")
    assert d[-1, 0] == pytest.approx(10.0)
    err = np.max(np.abs(d[:, 1:4] - d[:, 4:7]))
    assert err < 1e-5
    q, _, _ = paper.fk_inputs(d[:, 0])
    np.testing.assert_allclose(d[:, 4:7], q, atol=1e-14)


def test_params_file_reads_back(paper_run):
    out, _, _ = paper_run
    assert hydroarm.Arm.from_file(out / PARAMS_FILE) == hydroarm.Arm()


# ------------------------------------------------------------- report.md

def test_report_has_the_key_numbers(paper_run):
    out, _, _ = paper_run
    text = (out / REPORT_FILE).read_text(encoding="utf-8")
    for heading in ("## What was computed", "## Parameters", "## Key numbers", "## Figures",
                    "## Where this differs from the paper"):
        assert heading in text, heading
    for name, _ in FIGURES if HAVE_MPL else ():
        assert f"]({name})" in text, name
    assert "1194.28" in text and "1029.23" in text  # holding forces
    m = re.search(r"ends at \*\*t = ([0-9.]+) s\*\* at `loop2_dead_point`", text)
    assert m and float(m.group(1)) == pytest.approx(T_DEAD, abs=2e-3)
    assert "`d4_min` at t = 0 s" in text and "`d7_min` at t = 0 s" in text
    assert re.search(r"max \|q_ik − q_input\| over the path: \*\*[0-9.e+-]+\*\*", text)
    assert re.search(r"max \|q_sim − q_path\| over the run: \*\*[0-9.e+-]+\*\*", text)
    # peak forces per mass case and the change in %, as computed from the CSVs
    _, F4 = numeric(out / "fig11_F4.csv")
    p0, p1 = np.max(np.abs(F4[:, 1])), np.max(np.abs(F4[:, 2]))
    assert f"{p0:.6g}" in text and f"{p1:.6g}" in text
    assert f"{100 * (p1 - p0) / p0:+.1f} %" in text
    for note in ("π/2", "ρE < 0", "eq. (19)", "Ḡq", "dead point"):
        assert note in text, note
    assert "/work/" not in text and "/tmp" not in text  # no machine paths


# ------------------------------------------------------- --params changes numbers

def test_report_cites_files_of_the_repository(paper_run):
    out, _, _ = paper_run
    text = (out / REPORT_FILE).read_text(encoding="utf-8")
    assert "MODEL.md" not in text
    # the model's sections it leans on: the slender rods (§2.4), the initial state (§9.1)
    assert "slender rods (docs/model.md §2.4)" in text and "docs/model.md §9.1" in text
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    refs = set(re.findall(r"\bdocs/[\w/.-]+\.md", text))
    assert refs and all((root / r).is_file() for r in refs), refs


def test_params_file_changes_the_numbers(paper_run, tmp_path):
    out0, _, _ = paper_run
    pfile = tmp_path / "heavy.toml"
    hydroarm.paper.arm(m5=80.0, l11=0.32, l10=0.38).to_file(pfile)
    out = tmp_path / "heavy"
    rc, stdout, stderr = run_cli("paper", "--out", str(out), "--params", str(pfile), "--no-figures", "-q")
    assert rc == 0, stderr
    assert not (out / FIGURES[0][0]).exists()
    arm = hydroarm.Arm.from_file(pfile)
    _, E = numeric(out / "fig02_E.csv")
    _, E_ref = numeric(out0 / "fig02_E.csv")
    assert np.max(np.abs(E[:, 1:] - E_ref[:, 1:])) > 1e-3
    np.testing.assert_allclose(E[:, 1:4], arm.fk(paper.fk_inputs(E[:, 0])[0]), atol=1e-12)
    _, F4 = numeric(out / "fig11_F4.csv")
    _, F4_ref = numeric(out0 / "fig11_F4.csv")
    assert np.max(np.abs(F4[:, 2] - F4_ref[:, 2])) > 10.0
    text = (out / REPORT_FILE).read_text(encoding="utf-8")
    assert "`heavy.toml`" in text and str(tmp_path) not in text
    assert "| m5 | 80 | kg |" in text
    assert hydroarm.Arm.from_file(out / PARAMS_FILE) == arm


# ------------------------------------------------------------ subcommands

def test_ik_subcommand():
    t = np.array([0.0, 4.0, 9.5])
    P = paper.ik_path(t)
    text = "x,y,z\n" + "".join(",".join("%.17g" % v for v in p) + "\n" for p in P)
    rc, out, err = run_cli("ik", stdin=text)
    assert rc == 0, err
    header, body = out.splitlines()[0].split(","), out.splitlines()[1:]
    assert header == ["x_m", "y_m", "z_m", "theta1_rad", "d4_m", "d7_m", "status"]
    assert all(row.split(",")[-1] == "ok" for row in body)
    q = np.array([[float(v) for v in row.split(",")[:-1]] for row in body])[:, 3:]
    np.testing.assert_allclose(q, paper.fk_inputs(t)[0], atol=1e-9)
    rc, out, err = run_cli("ik", "--all", stdin=text)
    assert rc == 0, err
    assert out.splitlines()[0].startswith("point,solution,x_m")


def test_id_subcommand(tmp_path):
    arm = hydroarm.Arm()
    rc, out, err = run_cli("id", stdin="t\n0\n2.5\n")
    assert rc == 0, err
    lines = out.splitlines()
    assert lines[0] == "t_s,theta1_rad,d4_m,d7_m,tau1_Nm,F4_N,F7_N"
    d = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    q, qd, qdd = paper.fk_inputs(d[:, 0])
    np.testing.assert_allclose(d[:, 4:], arm.inverse_dynamics(q, qd, qdd), rtol=1e-12)
    # nine columns q, qd, qdd: the holding forces
    f = tmp_path / "state.csv"
    f.write_text("0 0.1 0.1 0 0 0 0 0 0\n")
    o = tmp_path / "tau.csv"
    rc, _, err = run_cli("id", str(f), "-o", str(o))
    assert rc == 0, err
    _, d = numeric(o)
    np.testing.assert_allclose(d[0, 9:], HOLDING, atol=1e-4)


def test_simulate_subcommand_end_stops_by_default(tmp_path):
    # With the end stops (the default) the paper's case does not reach loop 2's
    # dead point: the cylinders come to rest on their stops, and the run goes on.
    o = tmp_path / "sim.csv"
    rc, _, err = run_cli("simulate", "-o", str(o), "--dt", "0.01")
    assert rc == 0, err
    _, d = numeric(o)
    assert d[-1, 0] > 10 * T_DEAD
    assert "loop2_dead_point" not in err
    lims = hydroarm.Arm().coordinate_limits
    assert d[:, 2].min() > lims[1, 0] - 0.01 and d[:, 3].min() > lims[2, 0] - 0.01


def test_simulate_subcommand(tmp_path):
    o, ev = tmp_path / "sim.csv", tmp_path / "events.csv"
    rc, _, err = run_cli("simulate", "-o", str(o), "--events", str(ev), "--dt", "0.01", "--no-end-stops")
    assert rc == 0, err
    assert "loop2_dead_point" in err and "d7_min" in err
    header, d = numeric(o)
    assert header[0] == "t_s" and d[0, 0] == 0.0
    assert d[-1, 0] <= T_DEAD + 2e-3
    _, body = read_csv(ev)
    assert body[-1][0] == "loop2_dead_point"
    # constant holding forces keep the arm (nearly) still
    rc, out, err = run_cli("simulate", "--t-end", "0.2", "--tau", ",".join(str(v) for v in HOLDING), "--dt", "0.1", "-q")
    assert rc == 0, err
    d = np.array([[float(v) for v in ln.split(",")] for ln in out.splitlines()[1:]])
    np.testing.assert_allclose(d[-1, 1:4], [0.0, 0.1, 0.1], atol=1e-5)


def test_params_subcommand(tmp_path):
    rc, out, err = run_cli("params")
    assert rc == 0, err
    assert hydroarm.Arm.from_toml(out) == hydroarm.Arm()
    rc, out, err = run_cli("params", "--json")
    assert rc == 0 and hydroarm.Arm.from_json(out) == hydroarm.Arm()


# --------------------------------------------------------------- bad input

@pytest.mark.parametrize(
    "argv, stdin, code, words",
    [
        (["paper"], "", 2, "--out"),
        (["paper", "--out", "{tmp}/x", "--params", "{tmp}/missing.toml"], "", 1, "no such file"),
        (["paper", "--out", "{tmp}/x", "--params", "{tmp}/bad.toml"], "", 1, "l11"),
        (["paper", "--out", "{tmp}/x", "--params", "{tmp}/short.toml", "--no-figures"], "", 1,
         "d4_max = [0.1, 0.4] is invalid: loop loop1 cannot close anywhere"),
        (["paper", "--out", "{tmp}/bad.toml"], "", 1, "is not a folder"),
        (["paper", "--out", "{tmp}/x", "--samples", "1"], "", 2, "at least 2"),
        (["ik"], "1,2\n3,4\n", 1, "expected 3 or 4 columns"),
        (["ik"], "x,y,z\n0.1,0.2,abc\n", 1, "line 2"),
        (["ik"], "5,5,5\n", 1, "error"),
        (["ik"], "", 1, "no data rows"),
        (["id"], "0,0.1\n", 1, "expected 1 or 9 columns"),
        (["id"], "0 0.9 0.1 0 0 0 0 0 0\n", 1, "error"),
        (["id"], "nan\n", 1, "NaN"),
        (["simulate", "--q0", "1,2"], "", 2, "--q0"),
        (["simulate", "--t-end", "-1"], "", 2, "positive"),
        (["simulate", "--tau", "bogus"], "", 2, "--tau"),  # 'zero' and 'hold' are profiles now
        (["simulate", "--tau", "1,2"], "", 2, "--tau needs 3"),  # a bad command line, as --q0 1,2
        (["bogus"], "", 2, "invalid choice"),
        ([], "", 2, "usage"),
    ],
)
def test_bad_input_exits_nonzero_with_a_message(tmp_path, argv, stdin, code, words):
    (tmp_path / "bad.toml").write_text("l11 = 0.5\n")  # breaks l10 + l11 = l1
    (tmp_path / "short.toml").write_text("l22 = 0.2\n")  # loop 1 cannot close anywhere in its stroke
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    rc, _, err = run_redirected(*argv, stdin=stdin)  # argparse writes usage errors to sys.stderr
    assert rc == code, err
    assert words in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "x").exists()  # a failed run leaves no output folder


# ------------------------------------------------------- the console script

SCRIPT = shutil.which("hydroarm")


@pytest.mark.skipif(SCRIPT is None, reason="the hydroarm console script is not installed")
def test_console_script(tmp_path):
    r = subprocess.run([SCRIPT, "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "paper" in r.stdout
    out = tmp_path / "out"
    r = subprocess.run([SCRIPT, "paper", "--out", str(out), *FIG_ARGS], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    for name, _ in FIGURES if HAVE_MPL else ():
        assert png_size(out / name)[0] >= 400
    for name in CSV_FILES + (REPORT_FILE,):
        assert (out / name).is_file()
    r = subprocess.run([SCRIPT, "paper", "--out", str(out), "--params", str(tmp_path / "nope.toml")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "error" in r.stderr and "Traceback" not in r.stderr


def test_without_matplotlib_the_error_says_how_to_get_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    rc, _, err = run_cli("paper", "--out", str(tmp_path / "x"))
    assert rc == 1 and "hydroarm[figures]" in err and "--no-figures" in err
    assert not (tmp_path / "x").exists()
