"""The command line on any arm: ``--arm``, ``ik``/``id``/``simulate``/``params``
with the arm's coordinates, ``workspace``, ``hydraulics``, ``--version``.

The numbers the commands write are checked against the Python API by another
route where there is one: IK output run back through FK, inverse dynamics
through forward dynamics, the workspace's extremes against brute-force
sampling of FK over the stroke box, hydraulics against
``Arm.hydraulic_inverse_dynamics`` at the written states and the energy
against a trapezoid integral computed here, the spline's derivatives against
analytic ones (and scipy's CubicSpline where scipy is installed).
"""

from __future__ import annotations

import csv
import io
import re
import shutil
import struct
import subprocess

import numpy as np
import pytest

import hydroarm
from cli_run import CRANE, EXC, numeric, read_csv, run_cli

def table(text: str):
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    if header[-1:] == ["status"]:  # ik's last, text column: every point solved here
        assert all(r[-1] == "ok" for r in body), body
        header, body = header[:-1], [r[:-1] for r in body]
    return header, np.array([[float(v) for v in r] for r in body])


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def box(arm):
    """The stroke box, computed here from the arm's limits and assembly domains."""
    k = arm.links
    lim = arm.coordinate_limits[arm.n - k:]
    dom = arm.assembly_domain
    return np.column_stack([np.maximum(lim[:, 0], dom[:, 0]), np.minimum(lim[:, 1], dom[:, 1])])


def states_in(arm, m, seed=0, slew=None, inset=0.05):
    """m states q with strokes uniform inside the box (an inset fraction off each end)."""
    rng = np.random.default_rng(seed)
    b = box(arm)
    span = b[:, 1] - b[:, 0]
    s = rng.uniform(b[:, 0] + inset * span, b[:, 1] - inset * span, (m, arm.links))
    q = np.zeros((m, arm.n))
    q[:, arm.n - arm.links:] = s
    if arm.slews:
        q[:, 0] = rng.uniform(-1.0, 1.0, m) if slew is None else slew
    return q


def bad(argv, stdin="", code=None):
    rc, out, err = run_cli(*argv, stdin=stdin)
    assert rc in ((1, 2) if code is None else (code,)), (rc, err)
    assert "Traceback" not in err
    assert err.startswith("hydroarm") or "usage" in err, err
    return err


# ----------------------------------------------------------------- --version, --arm

def test_version():
    rc, out, err = run_cli("--version")
    assert rc == 0, err
    assert out == f"hydroarm {hydroarm.__version__}\n"


def test_arm_preset_file_and_params_alias(tmp_path):
    ex = hydroarm.Arm.preset(EXC)
    f = tmp_path / "exc.toml"
    ex.to_file(f)
    fj = tmp_path / "exc.json"
    ex.to_file(fj)
    outs = []
    for argv in (["params", "--arm", EXC], ["params", "--arm", str(f)], ["params", "--params", str(fj)],
                 ["--arm", EXC, "params"]):
        rc, out, err = run_cli(*argv)
        assert rc == 0, err
        assert hydroarm.Arm.from_toml(out) == ex
        outs.append(out)
    # a preset by name prints its shipped file (with its comments); a file,
    # the arm written out: each the same however the arm is given
    assert outs[0] == outs[3] == hydroarm.presets.text(EXC)
    assert outs[1] == outs[2]
    # the paper's arm: flat parameters by default, its description on request
    rc, flat, err = run_cli("params", "--arm", "my-hoan-2019")
    assert rc == 0 and "links" not in flat and hydroarm.Arm.from_toml(flat) == hydroarm.Arm()
    rc, desc, err = run_cli("params", "--as-description")
    assert rc == 0 and "[[links]]" in desc and hydroarm.Arm.from_toml(desc) == hydroarm.Arm()
    rc, desc_json, err = run_cli("params", "--as-description", "--json")
    assert rc == 0 and '"links"' in desc_json and hydroarm.Arm.from_json(desc_json) == hydroarm.Arm()
    o = tmp_path / "paper-description.toml"
    rc, _, err = run_cli("params", "--as-description", "-o", str(o))
    assert rc == 0, err
    assert "[[links]]" in o.read_text() and hydroarm.Arm.from_file(o) == hydroarm.Arm()


@pytest.mark.parametrize(
    "argv, code, words",
    [
        (["params", "--arm", "compact-excavater"], 1, "'compact-excavater' is neither a preset"),
        (["params", "--arm", "compact-excavater"], 1, "did you mean 'compact-excavator'"),
        (["params", "--arm", "{tmp}/missing.toml"], 1, "no such file"),
        (["params", "--arm", "{tmp}/garbage.toml"], 1, "garbage.toml"),
        (["params", "--arm", "{tmp}/folder.toml"], 1, "folder.toml"),
        (["params", "--arm", "{tmp}/arm.yaml"], 1, "arm.yaml"),
        (["params", "--arm", EXC, "--params", "{tmp}/missing.toml"], 2, "give the arm once"),
        (["--arm", EXC, "params", "--arm", CRANE], 2, "give the arm once"),
        (["workspace", "--arm", "nope", "--out", "{tmp}/x"], 1, "'nope'"),
        (["hydraulics", "--arm", "nope", "--out", "{tmp}/x"], 1, "'nope'"),
        (["ik", "--arm", "nope"], 1, "'nope'"),
    ],
)
def test_bad_arm_is_named(tmp_path, argv, code, words):
    (tmp_path / "garbage.toml").write_text("this is [not toml\n")
    (tmp_path / "folder.toml").mkdir()
    (tmp_path / "arm.yaml").write_text("name: x\n")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    err = bad(argv, code=code)
    assert words in err, err
    assert not (tmp_path / "x").exists()


def test_paper_refuses_another_arm(tmp_path):
    err = bad(["paper", "--arm", EXC, "--out", str(tmp_path / "x"), "--no-figures"], code=1)
    assert "paper's arm only" in err and "'compact-excavator'" in err and "workspace" in err
    assert not (tmp_path / "x").exists()


def test_paper_takes_the_paper_preset_by_name(tmp_path):
    out = tmp_path / "p"
    rc, _, err = run_cli("paper", "--arm", "my-hoan-2019", "--out", str(out), "--no-figures", "-q", "--samples", "101")
    assert rc == 0, err
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "the preset `my-hoan-2019`" in text and "--arm my-hoan-2019" in text


# ------------------------------------------------------------------------- ik

def _ik_input(arm, q, with_t=False, with_pitch=False, header=True):
    E = arm.fk(q)
    cols = [E]
    names = ["x", "y", "z"]
    if with_t:
        cols.insert(0, np.arange(len(q), dtype=float)[:, None] * 0.1)
        names.insert(0, "t")
    if with_pitch:
        cols.append(np.asarray(arm.tool_pitch(q)).reshape(-1, 1))
        names.append("pitch")
    data = np.column_stack(cols)
    text = (",".join(names) + "\n" if header else "") + "".join(",".join("%.17g" % v for v in r) + "\n" for r in data)
    return E, text


def _smooth_path(arm, m=6):
    # a short smooth path inside the box, so that ik_path follows one branch
    b = box(arm)
    s = np.linspace(0.3, 0.6, m)[:, None]
    q = np.zeros((m, arm.n))
    q[:, arm.n - arm.links:] = b[:, 0] + s * (b[:, 1] - b[:, 0])
    if arm.slews:
        q[:, 0] = np.linspace(0.2, 0.5, m)
    return q


@pytest.mark.parametrize("with_t", [False, True])
def test_ik_with_pitch_runs_back_through_fk(with_t):
    arm = hydroarm.Arm.preset(EXC)
    q = _smooth_path(arm)
    E, text = _ik_input(arm, q, with_t=with_t, with_pitch=True, header=with_t)  # 4 columns without header: pitch
    rc, out, err = run_cli("ik", "--arm", EXC, stdin=text)
    assert rc == 0, err
    header, d = table(out)
    lead = ["t_s"] if with_t else []
    assert header == lead + ["x_m", "y_m", "z_m", "pitch_rad", "slew_rad", "boom_cylinder_m", "stick_cylinder_m",
                             "bucket_cylinder_m"]
    qo = d[:, -4:]
    np.testing.assert_allclose(arm.fk(qo), E, atol=1e-9)
    np.testing.assert_allclose(arm.tool_pitch(qo), arm.tool_pitch(q), atol=1e-9)
    lim = arm.coordinate_limits
    assert np.all(qo >= lim[:, 0] - 1e-12) and np.all(qo <= lim[:, 1] + 1e-12)
    # --all: every solution with that pitch puts the tool there
    rc, out, err = run_cli("ik", "--arm", EXC, "--all", stdin=text)
    assert rc == 0, err
    header, d = table(out)
    assert header[:2] == ["point", "solution"]
    pts = d[:, 0].astype(int) - 1  # points are counted from 1, as the error messages count them
    np.testing.assert_allclose(arm.fk(d[:, -4:]), E[pts], atol=1e-9)
    assert set(pts) == set(range(len(q)))


def test_ik_without_pitch_on_a_three_link_arm():
    arm = hydroarm.Arm.preset(EXC)
    q = _smooth_path(arm, 4)
    E, text = _ik_input(arm, q)
    rc, out, err = run_cli("ik", "--arm", EXC, stdin=text)
    assert rc == 0, err
    header, d = table(out)
    assert header[:3] == ["x_m", "y_m", "z_m"] and "pitch_rad" not in header
    np.testing.assert_allclose(arm.fk(d[:, 3:]), E, atol=1e-8)
    # four columns under a header that starts with t: t, x, y, z (no pitch)
    E, text = _ik_input(arm, q, with_t=True)
    rc, out, err = run_cli("ik", "--arm", EXC, stdin=text.replace("t,x,y,z", "t_s,x_m,y_m,z_m"))
    assert rc == 0, err
    header, d = table(out)
    assert header[:4] == ["t_s", "x_m", "y_m", "z_m"] and "pitch_rad" not in header
    np.testing.assert_allclose(arm.fk(d[:, 4:]), E, atol=1e-8)


def test_ik_two_link_arm_and_its_headers():
    arm = hydroarm.Arm.preset(CRANE)
    q = _smooth_path(arm)
    E, text = _ik_input(arm, q, with_t=True)
    rc, out, err = run_cli("--arm", CRANE, "ik", stdin=text)
    assert rc == 0, err
    header, d = table(out)
    assert header == ["t_s", "x_m", "y_m", "z_m", "slew_rad", "lift_cylinder_m", "tilt_cylinder_m"]
    np.testing.assert_allclose(arm.fk(d[:, 4:]), E, atol=1e-9)
    np.testing.assert_allclose(d[:, 4:], q, atol=1e-9)  # a two-link arm's branch is the one the path started on


def test_ik_bad_input():
    arm = hydroarm.Arm.preset(CRANE)
    _, text = _ik_input(arm, _smooth_path(arm, 2), with_pitch=True)
    assert "pitch" in bad(["ik", "--arm", CRANE], stdin=text.replace("x,y,z,pitch", "x,y,z,pitch_rad"))
    assert "expected 3 or 4 or 5 columns" in bad(["ik", "--arm", EXC], stdin="1,2\n")
    assert "expected 3 or 4 or 5 columns" in bad(["ik", "--arm", EXC], stdin="1,2,3,4,5,6\n")
    assert "expected 3 or 4 columns" in bad(["ik", "--arm", CRANE], stdin="1,2,3,4,5\n")
    assert "point 1" in bad(["ik", "--arm", EXC], stdin="50,0,0,0\n")  # far out of reach (counted from 1)


# ------------------------------------------------------------------------- id

def test_id_any_arm_against_forward_dynamics(tmp_path):
    for name in (EXC, CRANE):
        arm = hydroarm.Arm.preset(name)
        rng = np.random.default_rng(3)
        q = states_in(arm, 5, seed=3)
        qd = rng.uniform(-0.05, 0.05, q.shape)
        qdd = rng.uniform(-0.2, 0.2, q.shape)
        f = tmp_path / f"{name}.csv"
        f.write_text("".join(" ".join("%.17g" % v for v in r) + "\n" for r in np.column_stack([q, qd, qdd])))
        rc, out, err = run_cli("id", str(f), "--arm", name)
        assert rc == 0, err
        header, d = table(out)
        n = arm.n
        assert len(header) == 4 * n
        assert header[0] == "slew_rad" and header[n] == "slew_dot_rad_per_s" and header[2 * n] == "slew_ddot_rad_per_s2"
        assert header[3 * n] == "slew_torque_Nm"
        assert header[3 * n + 1:] == [f"{c}_force_N" for c in arm.coordinate_names[1:]]
        tau = d[:, 3 * n:]
        # the other route: forward dynamics under those forces gives the accelerations back
        np.testing.assert_allclose(arm.forward_dynamics(q, qd, tau), qdd, atol=1e-8)
        # at rest: the holding forces
        f.write_text(" ".join("%.17g" % v for v in np.r_[q[0], np.zeros(2 * n)]) + "\n")
        rc, out, err = run_cli("id", str(f), "--arm", name)
        assert rc == 0, err
        np.testing.assert_allclose(table(out)[1][0, 3 * n:], arm.gravity(q[0]), rtol=1e-12, atol=1e-9)


def test_id_paper_path_is_the_paper_arms_only():
    assert "paper's arm only" in bad(["id", "--arm", EXC], stdin="0\n1\n")
    assert "paper's arm only" in bad(["id", "--arm", EXC, "--paper-path"])
    assert "expected 1 or 9 columns" in bad(["id"], stdin="1,2,3,4\n")
    assert "expected 12 columns" in bad(["id", "--arm", EXC], stdin="0 0.1 0.1 0 0 0 0 0 0\n")


# ------------------------------------------------------------------- simulate

def test_simulate_another_arm_holds_still_by_default():
    arm = hydroarm.Arm.preset(EXC)
    rc, out, err = run_cli("simulate", "--arm", EXC, "--t-end", "0.5", "--dt", "0.1")
    assert rc == 0, err
    header, d = table(out)
    assert header == ["t_s", "slew_rad", "boom_cylinder_m", "stick_cylinder_m", "bucket_cylinder_m",
                      "slew_dot_rad_per_s", "boom_cylinder_dot_m_per_s", "stick_cylinder_dot_m_per_s",
                      "bucket_cylinder_dot_m_per_s"]
    q0 = np.r_[0.0, box(arm).mean(axis=1)]
    np.testing.assert_allclose(d[0, 1:5], q0, atol=1e-15)
    np.testing.assert_allclose(d[:, 1:5], np.tile(q0, (len(d), 1)), atol=1e-6)
    assert "hold" in err


def test_simulate_any_arm_options(tmp_path):
    arm = hydroarm.Arm.preset(CRANE)
    q0 = np.array([0.3, 0.2, 0.4])
    g = arm.gravity(q0)  # computed here: constant forces that hold the arm at q0
    rc, out, err = run_cli("simulate", "--arm", CRANE, "--q0", ",".join("%.17g" % v for v in q0),
                           "--qd0", "0,0,0", "--tau", ",".join("%.17g" % v for v in g), "--t-end", "0.3",
                           "--dt", "0.1", "-q")
    assert rc == 0, err
    _, d = table(out)
    np.testing.assert_allclose(d[:, 1:4], np.tile(q0, (len(d), 1)), atol=1e-6)
    # zero forces and no end stops: the booms fall through their strokes' lower limits
    ev = tmp_path / "ev.csv"
    rc, out, err = run_cli("simulate", "--arm", CRANE, "--q0", "0,0.05,0.05", "--tau", "zero", "--t-end", "2",
                           "--no-end-stops", "--events", str(ev))
    assert rc == 0, err
    _, body = read_csv(ev)
    assert body and all(r[0] in arm.limit_names for r in body)
    assert any(r[0] in ("lift_cylinder_min", "tilt_cylinder_min") for r in body)
    # with end stops (the default) the strokes stay within a cushion's give of their travel
    rc, out, err = run_cli("simulate", "--arm", CRANE, "--q0", "0,0.05,0.05", "--tau", "zero", "--t-end", "2", "-q")
    assert rc == 0, err
    _, d = table(out)
    lim = arm.coordinate_limits
    assert np.all(d[:, 2:4] > lim[1:, 0] - 0.01)


def test_simulate_bad_options():
    assert "paper's arm only" in bad(["simulate", "--arm", EXC, "--tau", "paper"], code=1)
    assert "--q0 needs 4 numbers" in bad(["simulate", "--arm", EXC, "--q0", "0,0.1,0.1"], code=2)
    assert "--qd0 needs 3 numbers" in bad(["simulate", "--arm", CRANE, "--qd0", "0,0"], code=2)
    assert "--tau needs 4" in bad(["simulate", "--arm", EXC, "--tau", "1,2,3"], code=2)  # as --q0
    assert "--q0" in bad(["simulate", "--q0", "a,b"], code=2)


# ------------------------------------------------------------------ workspace

def _workspace(tmp_path, name, *extra):
    out = tmp_path / f"ws-{name}"
    rc, stdout, err = run_cli("workspace", "--arm", name, "--out", str(out), *extra)
    assert rc == 0, err
    return out, stdout


def _extremes(out, arm):
    header, body = read_csv(out / "workspace_extremes.csv")
    cols = [f"{arm.coordinate_names[0]}_rad"] + [f"{c}_m" for c in arm.coordinate_names[1:]]
    assert header == ["name", "value_m", "x_m", "z_m"] + cols
    return {r[0]: np.array([float(v) for v in r[1:]]) for r in body}


def _brute_force(arm, m=10000, seed=7):
    """FK, slew 0, (x, z), on a grid over the stroke box (its own: 31 values per
    stroke for three strokes, 151 for two) and at m random strokes in it."""
    rng = np.random.default_rng(seed)
    b = box(arm)
    per = 31 if arm.links == 3 else 151
    grid = np.array(np.meshgrid(*[np.linspace(lo, hi, per) for lo, hi in b], indexing="ij")).reshape(arm.links, -1).T
    s = np.vstack([grid, rng.uniform(b[:, 0], b[:, 1], (m, arm.links))])
    q = np.zeros((len(s), arm.n))
    q[:, arm.n - arm.links:] = s
    E = arm.fk(q)
    return E[:, [0, 2]]


def _dist_to_polygon(P, B):
    A, C = B[:-1], B[1:]
    AB = C - A
    L2 = np.maximum((AB * AB).sum(1), 1e-300)
    out = np.empty(len(P))
    for i, p in enumerate(P):
        t = np.clip(((p - A) * AB).sum(1) / L2, 0.0, 1.0)
        out[i] = np.min(np.linalg.norm(A + t[:, None] * AB - p, axis=1))
    return out


@pytest.mark.parametrize("name, samples", [(EXC, "15"), (CRANE, "41"), ("my-hoan-2019", "41")])
def test_workspace_against_brute_force_fk(tmp_path, name, samples):
    from matplotlib.path import Path

    arm = hydroarm.Arm.preset(name)
    figure = () if name == EXC else ("--no-figure",)
    out, stdout = _workspace(tmp_path, name, "--samples", samples, *figure)
    ex = _extremes(out, arm)
    XZ = _brute_force(arm)
    # each extreme is attained: FK of its state gives its point and its value
    for key, score in (("max_reach", lambda p: np.abs(p[..., 0])), ("max_height", lambda p: p[..., 1]),
                       ("max_depth", lambda p: -p[..., 1])):
        v, x, z, q = ex[key][0], ex[key][1], ex[key][2], ex[key][3:]
        E = arm.fk(q)
        assert q[0] == 0.0 and E[1] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose([E[0], E[2]], [x, z], atol=1e-12)
        assert score(np.array([x, z])) == pytest.approx(v, abs=1e-12)
        b = box(arm)
        assert np.all(q[1:] >= b[:, 0] - 1e-12) and np.all(q[1:] <= b[:, 1] + 1e-12)
        # no sampled state beats it, and the best sampled one is close
        best = float(np.max(score(XZ)))
        assert best <= v + 1e-9, (key, best, v)
        assert v - best < 2e-3, (key, best, v)
    # printed as written (to the 4 decimals printed)
    printed = {
        "max_reach": float(re.search(r"max reach +([0-9.]+) m", stdout).group(1)),
        "max_height": float(re.search(r"max height +([-0-9.]+) m", stdout).group(1)),
    }
    m = re.search(r"max depth +([0-9.]+) m below z = 0", stdout)
    printed["max_depth"] = float(m.group(1)) if m else -float(re.search(r"stays ([0-9.]+) m or more above", stdout).group(1))
    assert (m is not None) == (ex["max_depth"][0] > 0)
    for key, v in printed.items():
        assert v == pytest.approx(ex[key][0], abs=5.1e-5), key
    res = float(re.search(r"envelope resolution ([0-9.e+-]+) m", stdout).group(1))
    # the envelope: a closed counter-clockwise polygon that holds every sampled point
    # (to its resolution) and keeps to them (every vertex near a sampled point)
    header, B = numeric(out / "workspace.csv")
    assert header == ["x_m", "z_m"]
    np.testing.assert_array_equal(B[0], B[-1])
    area = 0.5 * np.sum(B[:-1, 0] * B[1:, 1] - B[1:, 0] * B[:-1, 1])
    assert area > 0
    assert abs(B[0, 0]) == pytest.approx(ex["max_reach"][0], abs=res)
    path = Path(B)
    outside = XZ[~path.contains_points(XZ, radius=1e-9) & ~path.contains_points(XZ, radius=-1e-9)]
    if len(outside):
        assert np.max(_dist_to_polygon(outside, B)) < res
    sub = B[:: max(1, len(B) // 200)]
    near2 = np.min(((sub[:, None, :] - XZ[None, :, :]) ** 2).sum(axis=2), axis=1)
    assert np.sqrt(np.max(near2)) < res
    if not figure:
        w, h = png_size(out / "workspace.png")
        assert w >= 400 and h >= 400


def test_workspace_fixed_base_arm(tmp_path):
    d = hydroarm.Arm.preset(CRANE).description
    d.pop("slew")
    d["name"] = "crane-on-a-fixed-base"
    f = tmp_path / "fixed.toml"
    hydroarm.Arm.from_dict(d).to_file(f)
    rc, stdout, err = run_cli("workspace", "--arm", str(f), "--out", str(tmp_path / "w"), "--samples", "25",
                              "--no-figure")
    assert rc == 0, err
    assert "fixed base" in stdout and "from x = 0" in stdout
    _, body = read_csv(tmp_path / "w" / "workspace_extremes.csv")
    # the crane's plane and strokes are the slewing crane's: the same reach
    ref = _extremes(_workspace(tmp_path, CRANE, "--samples", "25", "--no-figure")[0], hydroarm.Arm.preset(CRANE))
    assert float(body[0][1]) == pytest.approx(ref["max_reach"][0], abs=1e-12)


def test_workspace_bad_options(tmp_path):
    assert "at least 2" in bad(["workspace", "--out", str(tmp_path / "x"), "--samples", "1"], code=2)
    assert "--out" in bad(["workspace"], code=2)
    (tmp_path / "file").write_text("")
    assert "is not a folder" in bad(["workspace", "--out", str(tmp_path / "file")], code=1)


def test_readme_workspace_figure_is_small():
    import os

    here = os.path.dirname(os.path.abspath(__file__))
    path = os.path.join(here, "..", "..", "docs", "img", "workspace_compact_excavator.png")
    if not os.path.exists(path):
        pytest.skip("not a checkout with docs/img")
    assert os.path.getsize(path) < 150_000
    w, h = png_size(path)
    assert 400 <= w <= 1200 and 400 <= h <= 1200


# ----------------------------------------------------------------- hydraulics

def _quintic(arm, T=4.0, m=401):
    """The built-in move, computed here from its definition (30 % -> 70 % of each
    stroke's travel, the slew 0 -> 0.5 rad, quintic rest to rest)."""
    b = box(arm)
    a = np.r_[0.0, b[:, 0] + 0.3 * (b[:, 1] - b[:, 0])]
    e = np.r_[0.5, b[:, 0] + 0.7 * (b[:, 1] - b[:, 0])]
    t = np.linspace(0.0, T, m)
    u = t / T
    s = 10 * u**3 - 15 * u**4 + 6 * u**5
    sd = (30 * u**2 - 60 * u**3 + 30 * u**4) / T
    sdd = (60 * u - 180 * u**2 + 120 * u**3) / T**2
    return t, a + s[:, None] * (e - a), sd[:, None] * (e - a), sdd[:, None] * (e - a)


def _hyd_columns(header, d, arm):
    c = {name: i for i, name in enumerate(header)}
    n = arm.n
    q = d[:, 1:1 + n]
    qd = d[:, 1 + n:1 + 2 * n]
    qdd = d[:, 1 + 2 * n:1 + 3 * n]
    return c, q, qd, qdd


@pytest.fixture(scope="module")
def excavator_hydraulics(tmp_path_factory):
    out = tmp_path_factory.mktemp("hyd")
    rc, stdout, err = run_cli("hydraulics", "--arm", EXC, "--out", str(out))
    assert rc == 0, err
    return out, stdout


def test_hydraulics_files(excavator_hydraulics):
    out, stdout = excavator_hydraulics
    for name in ("hydraulics.csv", "summary.csv", "summary.md", "hydraulics.png", "trajectory.csv"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    w, h = png_size(out / "hydraulics.png")
    assert w >= 400 and h >= 400
    unit = re.compile(r"_(s|m|rad|Nm|N|Pa|W|J|1|m_per_s|rad_per_s|m_per_s2|rad_per_s2|m3_per_s)$")
    for name in ("hydraulics.csv", "summary.csv", "trajectory.csv"):
        header, body = read_csv(out / name)
        assert body
        for col in header:
            assert col in ("name", "over_relief") or unit.search(col), (name, col)
    md = (out / "summary.md").read_text(encoding="utf-8")
    assert "cubic spline" not in md and "exact" in md  # the built-in move's own derivatives
    assert "quintic" in md and "Energy used" in md and "](hydraulics.png)" in md
    assert "/tmp" not in md and "/work" not in md


def test_hydraulics_against_the_api(excavator_hydraulics):
    out, stdout = excavator_hydraulics
    arm = hydroarm.Arm.preset(EXC)
    header, d = numeric(out / "hydraulics.csv")
    c, q, qd, qdd = _hyd_columns(header, d, arm)
    # the states are the built-in quintic move, computed here
    t, q_ref, qd_ref, qdd_ref = _quintic(arm)
    np.testing.assert_allclose(d[:, 0], t, atol=1e-14)
    np.testing.assert_allclose(q, q_ref, atol=1e-14)
    np.testing.assert_allclose(qd, qd_ref, atol=1e-14)
    np.testing.assert_allclose(qdd, qdd_ref, atol=1e-13)
    h = arm.hydraulic_inverse_dynamics(q, qd, qdd)  # at the states written
    for j, cyl in enumerate(arm.cylinder_names):
        for key, unit in (("p_a", "Pa"), ("p_b", "Pa"), ("q_a", "m3_per_s"), ("q_b", "m3_per_s"),
                          ("force", "N"), ("power", "W")):
            np.testing.assert_allclose(d[:, c[f"{cyl}_{key}_{unit}"]], h[key][:, j], rtol=1e-12, atol=1e-9)
        np.testing.assert_array_equal(d[:, c[f"{cyl}_over_relief_1"]] > 0.5, h["over_relief"][:, j])
    for key, unit in (("pump_flow", "m3_per_s"), ("pump_pressure", "Pa"), ("pump_power", "W")):
        np.testing.assert_allclose(d[:, c[f"{key}_{unit}"]], h[key], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(d[:, c["slew_torque_Nm"]], h["slew_torque"], rtol=1e-12, atol=1e-9)
    # power = p_a q_a - p_b q_b = F * d_dot for every cylinder (docs/model.md §10.3)
    k = arm.links
    np.testing.assert_allclose(h["power"], h["force"] * qd[:, 1:], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(h["power"], h["p_a"] * h["q_a"] - h["p_b"] * h["q_b"], rtol=1e-9, atol=1e-6)
    assert k == 3
    # summary: peaks and energy, recomputed here
    sh, body = read_csv(out / "summary.csv")
    rows = {r[0]: dict(zip(sh, r)) for r in body}
    assert list(rows) == list(arm.cylinder_names) + ["pump"]
    e_pump = float(np.sum(0.5 * (h["pump_power"][1:] + h["pump_power"][:-1]) * np.diff(t)))
    assert float(rows["pump"]["energy_J"]) == pytest.approx(e_pump, rel=1e-12)
    assert float(rows["pump"]["peak_flow_m3_per_s"]) == pytest.approx(h["pump_flow"].max(), rel=1e-12)
    assert float(rows["pump"]["peak_pressure_Pa"]) == pytest.approx(h["pump_pressure"].max(), rel=1e-12)
    for j, cyl in enumerate(arm.cylinder_names):
        r = rows[cyl]
        assert float(r["peak_pressure_Pa"]) == pytest.approx(np.max(np.maximum(h["p_a"][:, j], h["p_b"][:, j])), rel=1e-12)
        assert float(r["relief_pressure_Pa"]) == arm.relief_pressures[j]
        assert r["over_relief"] == "no"
        inflow = np.maximum(np.maximum(h["q_a"][:, j], -h["q_b"][:, j]), 0)
        assert float(r["peak_flow_m3_per_s"]) == pytest.approx(inflow.max(), rel=1e-12)
        e = float(np.sum(0.5 * (h["power"][1:, j] + h["power"][:-1, j]) * np.diff(t)))
        assert float(r["energy_J"]) == pytest.approx(e, rel=1e-12, abs=1e-9)
    assert f"{e_pump / 1e3:.6g} kJ" in stdout
    # the pump feeds the moving cylinders' inflow: its flow is their sum
    inflow = np.maximum(np.maximum(h["q_a"], -h["q_b"]), 0.0)
    np.testing.assert_allclose(h["pump_flow"], inflow.sum(axis=1), rtol=1e-12, atol=1e-15)


def test_hydraulics_trajectory_file_spline(tmp_path):
    arm = hydroarm.Arm.preset(CRANE)
    b = box(arm)
    mid, amp = b.mean(axis=1), 0.25 * (b[:, 1] - b[:, 0])
    w = np.array([1.3, 2.1])
    t = np.linspace(0.0, 3.0, 301)
    q = np.column_stack([0.4 * np.sin(0.7 * t), mid + amp * np.sin(w * t[:, None])])
    qd = np.column_stack([0.28 * np.cos(0.7 * t), amp * w * np.cos(w * t[:, None])])
    qdd = np.column_stack([-0.196 * np.sin(0.7 * t), -amp * w**2 * np.sin(w * t[:, None])])
    f = tmp_path / "traj.csv"
    f.write_text("t_s,slew,lift_cylinder_m,tilt_cylinder\n"
                 + "".join(",".join("%.17g" % v for v in r) + "\n" for r in np.column_stack([t, q])))
    out = tmp_path / "h"
    rc, stdout, err = run_cli("hydraulics", "--arm", CRANE, "--trajectory", str(f), "--out", str(out), "--no-figure")
    assert rc == 0, err
    assert not (out / "hydraulics.png").exists() and not (out / "trajectory.csv").exists()
    header, d = numeric(out / "hydraulics.csv")
    c, q2, qd2, qdd2 = _hyd_columns(header, d, arm)
    np.testing.assert_allclose(q2, q, rtol=1e-14, atol=1e-15)
    # the spline's derivatives against the analytic ones: h = 0.01 s, so inside
    # the second derivative is off by about h^2 q''''/12 <= 0.195 * 2.1^4 * 1e-4 / 12,
    # 3.2e-5 m/s^2 (the tilt stroke)
    np.testing.assert_allclose(qd2, qd, atol=2e-6)
    np.testing.assert_allclose(qdd2, qdd, atol=2e-3)
    np.testing.assert_allclose(qdd2[5:-5], qdd[5:-5], atol=4e-5)
    try:
        from scipy.interpolate import CubicSpline
    except ImportError:
        pass
    else:
        cs = CubicSpline(t, q)  # not-a-knot
        np.testing.assert_allclose(qd2, cs(t, 1), atol=1e-10)
        np.testing.assert_allclose(qdd2, cs(t, 2), atol=1e-8)
    # pressures: the API at the written states exactly, at the analytic ones closely
    h = arm.hydraulic_inverse_dynamics(q2, qd2, qdd2)
    for j, cyl in enumerate(arm.cylinder_names):
        np.testing.assert_allclose(d[:, c[f"{cyl}_p_a_Pa"]], h["p_a"][:, j], rtol=1e-12)
        np.testing.assert_allclose(d[:, c[f"{cyl}_p_b_Pa"]], h["p_b"][:, j], rtol=1e-12)
    h_exact = arm.hydraulic_inverse_dynamics(q, qd, qdd)
    p_ref = np.maximum(h_exact["p_a"], h_exact["p_b"])
    p_cli = np.maximum(h["p_a"], h["p_b"])
    assert np.max(np.abs(p_cli - p_ref)) < 1e-4 * np.max(p_ref)
    md = (out / "summary.md").read_text(encoding="utf-8")
    assert "not-a-knot cubic spline" in md and "`traj.csv`" in md and str(tmp_path) not in md


def test_hydraulics_spline_is_exact_for_a_cubic(tmp_path):
    arm = hydroarm.Arm.preset(EXC)
    b = box(arm)
    rng = np.random.default_rng(11)
    t = np.sort(np.r_[0.0, rng.uniform(0.0, 2.0, 30), 2.0])  # uneven steps
    u = t / 2.0
    shape = 3 * u**2 - 2 * u**3  # a cubic, rest to rest
    a = np.r_[0.0, b[:, 0] + 0.35 * (b[:, 1] - b[:, 0])]
    e = np.r_[0.3, b[:, 0] + 0.6 * (b[:, 1] - b[:, 0])]
    q = a + shape[:, None] * (e - a)
    qd = ((6 * u - 6 * u**2) / 2.0)[:, None] * (e - a)
    qdd = ((6 - 12 * u) / 4.0)[:, None] * (e - a)
    f = tmp_path / "cubic.csv"
    f.write_text("".join(" ".join("%.17g" % v for v in r) + "\n" for r in np.column_stack([t, q])))  # no header
    out = tmp_path / "h"
    rc, _, err = run_cli("hydraulics", "--arm", EXC, "-t", str(f), "--out", str(out), "--no-figure", "-q")
    assert rc == 0, err
    header, d = numeric(out / "hydraulics.csv")
    _, q2, qd2, qdd2 = _hyd_columns(header, d, arm)
    np.testing.assert_allclose(qd2, qd, atol=1e-11)
    np.testing.assert_allclose(qdd2, qdd, atol=1e-9)
    # central differences, asked for: second order, close but not exact
    rc, _, err = run_cli("hydraulics", "--arm", EXC, "-t", str(f), "--out", str(out), "--no-figure", "-q",
                         "--derivatives", "central")
    assert rc == 0, err
    _, d = numeric(out / "hydraulics.csv")
    _, _, qd3, _ = _hyd_columns(header, d, arm)
    assert 0 < np.max(np.abs(qd3 - qd)) < 0.05 * np.max(np.abs(qd))
    assert "central differences" in (out / "summary.md").read_text(encoding="utf-8")


def test_hydraulics_trajectory_from_stdin(tmp_path):
    arm = hydroarm.Arm.preset(CRANE)
    t, q, qd, qdd = _quintic(arm, T=2.0, m=81)
    text = "t,slew,lift_cylinder,tilt_cylinder\n" + "".join(
        ",".join("%.17g" % v for v in r) + "\n" for r in np.column_stack([t, q]))
    rc, stdout, err = run_cli("hydraulics", "--arm", CRANE, "-t", "-", "--out", str(tmp_path / "h"), "--no-figure",
                              stdin=text)
    assert rc == 0, err
    header, d = numeric(tmp_path / "h" / "hydraulics.csv")
    _, q2, qd2, qdd2 = _hyd_columns(header, d, arm)
    np.testing.assert_allclose(q2, q, atol=1e-15)
    # a quintic sampled every 0.025 s: the spline's rates are close to its own
    np.testing.assert_allclose(qd2, qd, atol=1e-4 * np.max(np.abs(qd)))
    assert "<stdin>" in (tmp_path / "h" / "summary.md").read_text(encoding="utf-8")


def test_hydraulics_paper_arm_runs_its_path(tmp_path):
    from hydroarm import paper

    out = tmp_path / "p"
    rc, stdout, err = run_cli("hydraulics", "--out", str(out), "--no-figure", "--samples", "101")
    assert rc == 0, err
    header, d = numeric(out / "hydraulics.csv")
    assert header[:4] == ["t_s", "theta1_rad", "d4_m", "d7_m"]
    q, qd, qdd = paper.fk_inputs(d[:, 0])
    np.testing.assert_allclose(d[:, 1:4], q, atol=1e-15)
    np.testing.assert_allclose(d[:, 4:7], qd, atol=1e-15)
    assert d[0, 0] == 0.0 and d[-1, 0] == pytest.approx(paper.T_END)
    h = hydroarm.Arm().hydraulic_inverse_dynamics(q, qd, qdd)
    c = {name: i for i, name in enumerate(header)}
    np.testing.assert_allclose(d[:, c["cylinder1_p_a_Pa"]], h["p_a"][:, 0], rtol=1e-12)
    # the trajectory it wrote reads back (its derivatives then by the spline: the path is linear in t)
    rc, _, err = run_cli("hydraulics", "--out", str(tmp_path / "again"), "-t", str(out / "trajectory.csv"),
                         "--no-figure", "-q")
    assert rc == 0, err
    _, d2 = numeric(tmp_path / "again" / "hydraulics.csv")
    np.testing.assert_allclose(d2[:, c["cylinder1_p_a_Pa"]], d[:, c["cylinder1_p_a_Pa"]], rtol=1e-9)


def test_hydraulics_over_relief_is_reported_not_fatal(tmp_path):
    arm = hydroarm.Arm.preset(EXC)
    out = tmp_path / "fast"
    rc, stdout, err = run_cli("hydraulics", "--arm", EXC, "--out", str(out), "--duration", "0.4", "--no-figure")
    assert rc == 0, err
    header, d = numeric(out / "hydraulics.csv")
    c, q, qd, qdd = _hyd_columns(header, d, arm)
    t, q_ref, _, _ = _quintic(arm, T=0.4)
    np.testing.assert_allclose(q, q_ref, atol=1e-14)
    h = arm.hydraulic_inverse_dynamics(q, qd, qdd)
    over = h["over_relief"]
    assert over.any()  # a 0.4 s move is too fast for the boom
    # the flags are the pressure against the relief pressure, checked here
    p = np.maximum(h["p_a"], h["p_b"])
    np.testing.assert_array_equal(over, p > arm.relief_pressures)
    _, body = read_csv(out / "summary.csv")
    rows = {r[0]: r for r in body}
    for j, cyl in enumerate(arm.cylinder_names):
        assert rows[cyl][4] == ("yes" if over[:, j].any() else "no")
        if over[:, j].any():
            assert float(rows[cyl][5]) == pytest.approx(t[np.argmax(over[:, j])])
            assert f"{cyl}: peak" in stdout and "OVER RELIEF" in stdout
    md = (out / "summary.md").read_text(encoding="utf-8")
    assert "**Over relief**" in md
    # on_relief="raise" agrees that the motion is not possible
    with pytest.raises(hydroarm.ReliefError):
        arm.hydraulic_inverse_dynamics(q, qd, qdd, on_relief="raise")


@pytest.mark.parametrize(
    "text, words",
    [
        ("t,slew,boom_cylinder\n0,0,0.1\n1,0,0.1\n", "expected 5 columns per row (t, slew, boom_cylinder"),
        ("t,slew,boom,stick_cylinder,bucket_cylinder\n" + "0,0,0.1,0.1,0.1\n" * 4,
         "column 3 is 'boom'; expected 'boom_cylinder'"),
        ("time_ms,slew,boom_cylinder,stick_cylinder,bucket_cylinder\n" + "0,0,0.1,0.1,0.1\n" * 4, "column 1"),
        ("0 0 0.1 0.1 0.1\n1 0 0.1 0.1 0.1\n1 0 0.1 0.1 0.1\n2 0 0.1 0.1 0.1\n", "increase strictly"),
        ("0 0 0.1 0.1 0.1\n1 0 0.1 0.1 0.1\n", "at least 4 times"),
        ("0 0 0.1 0.1 0.1\n1 0 0.1 0.1 0.1\n2 0 0.9 0.1 0.1\n3 0 0.1 0.1 0.1\n", "sample 2 (t = 2 s)"),
        ("0 0 0.1 0.1 0.1\n1 0 0.1 0.1 x\n", "line 2"),
    ],
)
def test_hydraulics_bad_trajectory(tmp_path, text, words):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    err = bad(["hydraulics", "--arm", EXC, "-t", str(f), "--out", str(tmp_path / "x"), "--no-figure"], code=1)
    assert words in err, err
    assert not (tmp_path / "x").exists()


def test_hydraulics_bad_options(tmp_path):
    f = tmp_path / "t.csv"
    f.write_text("0 0 0.1 0.1 0.1\n")
    assert "not with --trajectory" in bad(["hydraulics", "--arm", EXC, "-t", str(f), "--samples", "10", "--out",
                                          str(tmp_path / "x")], code=2)
    assert "cannot read" in bad(["hydraulics", "--arm", EXC, "-t", str(tmp_path / "none.csv"), "--out",
                                 str(tmp_path / "x")], code=1)
    assert "cannot read" in bad(["hydraulics", "--arm", EXC, "-t", str(tmp_path), "--out", str(tmp_path / "x")],
                                code=1)
    assert "invalid choice" in bad(["hydraulics", "--out", str(tmp_path / "x"), "--derivatives", "magic"], code=2)
    d = hydroarm.Arm.preset(EXC).description
    d.pop("hydraulics")
    for link in d["links"]:
        link["cylinder"].pop("hydraulics", None)
    nohyd = tmp_path / "dry.toml"
    hydroarm.Arm.from_dict(d).to_file(nohyd)
    assert "no hydraulic data" in bad(["hydraulics", "--arm", str(nohyd), "--out", str(tmp_path / "x")], code=1)
    assert not (tmp_path / "x").exists()


def test_cli_docstring_lists_every_command():
    import hydroarm.cli as cli

    for cmd in ("paper", "ik", "id", "simulate", "workspace", "hydraulics", "params", "--version", "--arm"):
        assert re.search(rf"hydroarm {re.escape(cmd)}\b", cli.__doc__) or cmd in cli.__doc__, cmd


@pytest.mark.skipif(shutil.which("hydroarm") is None, reason="the hydroarm console script is not installed")
def test_console_script_version_and_another_arm(tmp_path):
    script = shutil.which("hydroarm")
    r = subprocess.run([script, "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout == f"hydroarm {hydroarm.__version__}\n"
    r = subprocess.run([script, "--arm", EXC, "workspace", "--out", str(tmp_path / "w"), "--samples", "9",
                        "--no-figure"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "max reach" in r.stdout and (tmp_path / "w" / "workspace.csv").is_file()
    r = subprocess.run([script, "--arm", "nope", "workspace", "--out", str(tmp_path / "x")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "'nope'" in r.stderr and "Traceback" not in r.stderr
