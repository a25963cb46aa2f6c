"""What a new user of the command line trips over: CSV columns by name,
unreachable points, mistyped options, exit statuses, memory, warnings of an
arm file, and that no command ever shows a Python traceback."""

from __future__ import annotations

import contextlib
import csv
import io

import numpy as np
import pytest

import hydroarm
from cli_run import CRANE, EXC, run_cli
from hydroarm.cli import MAX_WORKSPACE_STATES, main

def rows(text: str):
    r = list(csv.reader(io.StringIO(text)))
    return r[0], r[1:]


def crane_point(q):
    return hydroarm.Arm.preset(CRANE).fk(np.asarray(q, dtype=float)).tolist()


Q_CRANE = np.array([0.3, 0.25, 0.4])  # slew, lift, tilt: inside the crane's travel


# ------------------------------------------------------------ columns by name

def test_ik_columns_are_read_by_name_not_position():
    p = crane_point(Q_CRANE)
    rc, out, err = run_cli("--arm", CRANE, "ik", stdin=f"z,y,x\n{p[2]!r},{p[1]!r},{p[0]!r}\n")
    assert rc == 0, err
    header, body = rows(out)
    assert header == ["x_m", "y_m", "z_m", "slew_rad", "lift_cylinder_m", "tilt_cylinder_m", "status"]
    got = np.array([float(v) for v in body[0][:6]])
    np.testing.assert_allclose(got[:3], p, rtol=1e-14, atol=0)  # echoed in x, y, z order (15 digits)
    np.testing.assert_allclose(got[3:], Q_CRANE, atol=1e-9)
    assert body[0][6] == "ok"
    # units in the names, another order, and t
    rc, out2, err = run_cli("--arm", CRANE, "ik", stdin=f"y_m,t_s,x_m,z_m\n{p[1]!r},7,{p[0]!r},{p[2]!r}\n")
    assert rc == 0, err
    header, body = rows(out2)
    assert header[:4] == ["t_s", "x_m", "y_m", "z_m"] and float(body[0][0]) == 7.0
    np.testing.assert_allclose([float(v) for v in body[0][4:7]], Q_CRANE, atol=1e-9)


@pytest.mark.parametrize(
    "text, words",
    [
        ("x,y,h\n1,0,1\n", "column 3 is 'h'"),
        ("x,y,z_mm\n1,0,1\n", "column 3 is 'z_mm' (its unit 'mm': z is in m)"),
        ("x,y,x\n1,0,1\n", "columns 1 and 3 are both x_m"),
        ("x,y,t\n1,0,1\n", "no column z_m"),
    ],
)
def test_ik_refuses_unknown_or_missing_columns_naming_the_expected(text, words):
    rc, _, err = run_cli("--arm", CRANE, "ik", stdin=text)
    assert rc == 1 and words in err, err
    assert "the columns of an ik input of patu-655-crane are t_s (optional), x_m, y_m, z_m, in any order" in err, err


def test_id_columns_by_name():
    arm = hydroarm.Arm.preset(CRANE)
    qd = np.array([0.1, 0.01, -0.02])
    qdd = np.array([0.0, 0.05, 0.1])
    from hydroarm.columns import coordinate_columns, rate_columns

    names = coordinate_columns(arm) + rate_columns(arm, 1) + rate_columns(arm, 2)
    values = np.r_[Q_CRANE, qd, qdd]
    order = list(reversed(range(len(names))))  # every column in reverse
    text = ",".join(names[i] for i in order) + "\n" + ",".join(repr(float(values[i])) for i in order) + "\n"
    rc, out, err = run_cli("--arm", CRANE, "id", stdin=text)
    assert rc == 0, err
    header, body = rows(out)
    assert header[:9] == names
    tau = np.array([float(v) for v in body[0][9:]])
    np.testing.assert_allclose(tau, arm.inverse_dynamics(Q_CRANE, qd, qdd), rtol=1e-12, atol=1e-9)
    # the same file without units in the names
    bare = text.replace("_rad_per_s2", "").replace("_m_per_s2", "").replace("_rad_per_s", "").replace(
        "_m_per_s", "").replace("_rad", "").replace("_m", "")
    rc, out2, err = run_cli("--arm", CRANE, "id", stdin=bare)
    assert rc == 0 and out2 == out, err
    rc, _, err = run_cli("--arm", CRANE, "id", stdin=text.replace("lift_cylinder_m,", "lift_m,", 1))
    assert rc == 1 and "column 8 is 'lift_m'; expected 'lift_cylinder' (or 'lift_cylinder_m')" in err and "in any order" in err, err


def test_hydraulics_trajectory_columns_in_any_order(tmp_path):
    arm = hydroarm.Arm.preset(EXC)
    t = np.linspace(0, 2, 9)
    q = np.column_stack([0.1 * t, 0.2 + 0.02 * t, np.full(9, 0.25), np.full(9, 0.2)])
    names = ["t_s"] + [f"{c}_{'rad' if i == 0 else 'm'}" for i, c in enumerate(arm.coordinate_names)]
    data = np.column_stack([t, q])
    f1, f2 = tmp_path / "a.csv", tmp_path / "b.csv"
    f1.write_text(",".join(names) + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in data))
    perm = [2, 0, 4, 1, 3]
    f2.write_text(",".join(names[i] for i in perm) + "\n"
                  + "".join(",".join(repr(float(r[i])) for i in perm) + "\n" for r in data))
    outs = []
    for f in (f1, f2):
        out = tmp_path / f.stem
        rc, _, err = run_cli("hydraulics", "--arm", EXC, "-t", str(f), "--out", str(out), "--no-figure", "-q")
        assert rc == 0, err
        outs.append((out / "hydraulics.csv").read_text())
    assert outs[0] == outs[1]


def test_semicolons_are_detected_and_decimal_commas_named():
    p = crane_point(Q_CRANE)
    rc, out, err = run_cli("--arm", CRANE, "ik", stdin=f"x;y;z\n{p[0]!r};{p[1]!r};{p[2]!r}\n")
    assert rc == 0, err
    np.testing.assert_allclose([float(v) for v in rows(out)[1][0][3:6]], Q_CRANE, atol=1e-9)
    rc, _, err = run_cli("--arm", CRANE, "ik", stdin="x;y;z\n1,5;0,0;3,0\n")
    assert rc == 1 and "line 2: numbers with decimal commas ('1,5;0,0;3,0'); write decimal points" in err, err
    rc, _, err = run_cli("--arm", CRANE, "ik", stdin="1;2\n")
    assert rc == 1 and "expected 3 or 4 columns per row (x,y,z or t,x,y,z), got 2 (columns separated by " \
        "semicolons)" in err, err


# ------------------------------------------------------------ unreachable points

def test_ik_writes_every_row_with_a_status():
    arm = hydroarm.Arm.preset(CRANE)
    good = [crane_point(Q_CRANE + [0.01 * i, 0.0, 0.0]) for i in range(3)]
    pts = [good[0], [50.0, 0.0, 0.0], good[1], good[2]]
    text = "# a comment line\nx,y,z\n" + "".join(",".join(repr(float(v)) for v in p) + "\n" for p in pts)
    rc, out, err = run_cli("--arm", CRANE, "ik", stdin=text)
    assert rc == 1
    header, body = rows(out)
    assert header[-1] == "status" and len(body) == 4
    assert [r[-1] for r in body] == ["ok", "out_of_reach", "ok", "ok"]
    assert all(v == "nan" for v in body[1][3:6])
    Q = np.array([[float(v) for v in r[3:6]] for r in body])
    np.testing.assert_allclose(arm.fk(Q[[0, 2, 3]]), np.array(good), atol=1e-9)
    # the point counted from 1 and its line (the comment and header are lines 1, 2); the arm's own tool point
    assert "hydroarm ik: error: point 2 (line 4): target tip = (50, 0, 0) m is unreachable: " in err, err
    assert "target E" not in err
    assert "1 of 4 points unreachable" in err
    # --skip-failed: the others only, exit 0, the failure still reported
    rc, out, err = run_cli("--arm", CRANE, "ik", "--skip-failed", stdin=text)
    assert rc == 0 and "point 2 (line 4)" in err, err
    assert [r[-1] for r in rows(out)[1]] == ["ok", "ok", "ok"]


def test_ik_all_names_the_point_and_line():
    rc, _, err = run_cli("--arm", EXC, "ik", "--all", stdin="x,y,z\n3,0,0.5\n50,0,0\n")
    assert rc == 1
    assert "point 2 (line 3): target M = (50, 0, 0) m is unreachable" in err, err


# ------------------------------------------------------------ the command line

def test_a_mistyped_option_gets_the_commands_usage_and_the_closest_option():
    rc, _, err = run_cli("simulate", "--t-edn", "2")
    assert rc == 2
    assert err.startswith("usage: hydroarm simulate"), err
    assert "hydroarm simulate: error: unrecognized arguments --t-edn 2; did you mean --t-end?" in err, err
    rc, _, err = run_cli("--arm", CRANE, "ik", "--skip-faild")
    assert rc == 2 and "did you mean --skip-failed?" in err and "usage: hydroarm ik" in err, err


def test_wrong_counts_of_numbers_share_one_exit_status():
    codes = {run_cli("simulate", opt, "1,2")[0] for opt in ("--q0", "--qd0", "--tau")}
    assert codes == {2}


def test_help_texts_show_single_percent_signs():
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        assert main(["hydraulics", "--help"]) == 0
    text = " ".join(out.getvalue().split())
    assert "30 % to 70 %" in text and "%%" not in text


def test_workspace_samples_are_bounded_before_allocating(tmp_path):
    rc, _, err = run_cli("workspace", "--arm", EXC, "--samples", "3000", "--out", str(tmp_path / "w"))
    assert rc == 2, err
    assert "--samples 3000: 3000^3 = 2.7e+10 grid states for the 3 strokes of compact-excavator would need " \
        "about 1.08e+04 GB of memory; at most 125 per stroke" in err, err
    assert not (tmp_path / "w").exists()
    assert 125 ** 3 <= MAX_WORKSPACE_STATES < 126 ** 3


def test_params_of_a_preset_is_its_shipped_file(tmp_path):
    rc, out, err = run_cli("params", "--arm", EXC)
    assert rc == 0, err
    assert out == hydroarm.presets.text(EXC)
    assert "see the comments of this file" in out and out.count("\n#") > 5  # the comments are there
    assert hydroarm.Arm.from_toml(out) == hydroarm.Arm.preset(EXC)
    f = tmp_path / "arm.json"
    rc, _, err = run_cli("params", "--arm", EXC, "-o", str(f))
    assert rc == 0, err
    text = f.read_text()
    assert "see the comments of this file" not in text and "hydroarm params --arm compact-excavator" in text
    assert hydroarm.Arm.from_json(text).description["links"] == hydroarm.Arm.preset(EXC).description["links"]


def test_an_arm_files_warnings_reach_stderr(tmp_path):
    text = hydroarm.presets.text(CRANE).replace("mass = 124.565967\n", "", 1)
    f = tmp_path / "crane.toml"
    f.write_text(text)
    arm = hydroarm.Arm.from_file(f)
    assert len(arm.warnings) == 1 and arm.warnings[0].startswith("links[0].mass: links[0] (lift_boom) gives com")
    rc, _, err = run_cli("id", "--arm", str(f), stdin="0 0.25 0.4 0 0 0 0 0 0\n")
    assert rc == 0
    assert err == f"hydroarm id: warning: crane.toml: {arm.warnings[0]}\n"
    # the preset itself, with its mass: none
    assert hydroarm.Arm.preset(CRANE).warnings == []


# --------------------------------------------------- no traceback, any command

BAD_RUNS = [
    (["paper", "--out", "{tmp}/p", "--samples", "x"], ""),
    (["paper", "--out", "{tmp}/p", "--rtol", "-1"], ""),
    (["paper", "--out", "{tmp}/p", "--arm", CRANE], ""),
    (["ik"], "x,y\n1,2\n"),
    (["ik", "{tmp}/missing.csv"], ""),
    (["ik", "--arm", "{tmp}/garbage.toml"], "1,2,3\n"),
    (["ik", "--all"], "nan,0,0\n"),
    (["ik"], "x,y,z\n\xff\xfe,1,2\n"),
    (["id"], "1,2,3\n"),
    (["id", "--paper-path", "--samples", "0"], ""),
    (["id"], "t\n-1e308\n"),
    (["simulate", "--t-end", "0"], ""),
    (["simulate", "--dt", "nan"], ""),
    (["simulate", "--terminal", "bogus"], ""),
    (["simulate", "--q0", "1e300,0,0"], ""),
    (["simulate", "--events", "{tmp}"], ""),
    (["workspace", "--out", "{tmp}/w", "--samples", "1"], ""),
    (["workspace", "--out", "{tmp}/w", "--samples", "99999999999"], ""),
    (["workspace", "--out", "{tmp}/w", "--dpi", "0"], ""),
    (["hydraulics", "--out", "{tmp}/h", "-t", "-"], "t,theta1,d4\n"),
    (["hydraulics", "--out", "{tmp}/h", "--duration", "-2"], ""),
    (["hydraulics", "--out", "{tmp}/h", "--samples", "3"], ""),
    (["chart", "--out", "{tmp}/c", "--grid", "1"], ""),
    (["chart", "--out", "{tmp}/c", "--payload", "-5"], ""),
    (["chart", "--out", "{tmp}/c", "--pitch", "nan", "--arm", EXC], ""),
    (["chart", "--out", "{tmp}/c", "--pitch", "1"], ""),
    (["chart", "--out", "{tmp}/c", "--arm", "{tmp}/garbage.toml"], ""),
    (["params", "-o", "{tmp}/nodir/x.toml"], ""),
    (["params", "--arm", "nonesuch"], ""),
    (["params", "--jsn"], ""),
    (["study", "{tmp}/none.toml", "--out", "{tmp}/s"], ""),
    (["study", "{tmp}/garbage.toml", "--out", "{tmp}/s"], ""),
    (["study", "{tmp}/garbage.toml"], ""),
    (["study", "{tmp}/garbage.toml", "--out", "{tmp}/s", "--workers", "0"], ""),
    (["--arm"], ""),
    (["frobnicate"], ""),
]


@pytest.mark.parametrize("argv, stdin", BAD_RUNS)
def test_no_command_shows_a_traceback(tmp_path, argv, stdin):
    (tmp_path / "garbage.toml").write_text("this is = not [ toml\n")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    rc, out, err = run_cli(*argv, stdin=stdin)
    assert rc in (1, 2), (rc, err)
    assert "Traceback" not in err and "internal error" not in err, err
    assert err.strip(), "an error must say something"


def test_every_subcommand_is_in_the_no_traceback_list():
    from hydroarm.cli import build_parser

    covered = {argv[0] for argv, _ in BAD_RUNS}
    assert set(build_parser().commands) <= covered
