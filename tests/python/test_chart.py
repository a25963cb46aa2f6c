"""Load charts, digging forces and maps (issue 20), checked through the plain
API and independent sums, not through the chart code:

- at every charted point of a coarse grid, the holding pressures at the
  reported hydraulic capacity (``with_payload`` + ``hydraulic_inverse_dynamics``
  at rest) meet the binding chamber's relief to 1e-9 relative and no other
  chamber is over its relief; a bisection over the payload on the
  ``over_relief`` flags, at poses from ``ik`` (fixed pitch), agrees;
- the upper structure's centre of mass summed here from ``points`` and the
  description's masses (``Arm.center_of_mass`` checked against it and
  against the potential energy), and the moment of every weight about the
  reported tipping line is zero at the reported tipping load (1e-9 of the
  payload's moment), no other line being past tipping;
- digging forces at relief equal the virtual-work balance at the bucket tip
  (the relief force over ``|∂tool/∂d|`` from ``jacobian``) to 1e-9;
- the maps equal ``hydraulic_inverse_dynamics``, ``pin_forces`` and
  ``transmission_angles`` at the poses they report, which put the tool point
  on the grid;
- ``hydroarm chart`` end to end on a small grid.

Grids are small: the file runs in a few seconds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hydroarm
from cli_run import EXC, read_csv, run_cli
from conftest import preset
from hydroarm import charts

REL = 1e-9  # relative tolerance of the balances
P_BACK_DEFAULT = 1e5  # the circuit's back pressure when the description gives none (its tank pressure's default)

needs_native = pytest.mark.skipif(
    not hasattr(hydroarm.Arm, "lift_capacity"),
    reason="the native module has no lift_capacity / digging_force yet (issue 20's core part)",
)


def grid_of(a, n):
    """A coarse reach × height grid over the arm's workspace envelope, computed here (fk over the stroke box)."""
    k = a.links
    lim = a.coordinate_limits[a.n - k:]
    dom = a.assembly_domain
    box = np.column_stack([np.maximum(lim[:, 0], dom[:, 0]), np.minimum(lim[:, 1], dom[:, 1])])
    axes = [np.linspace(lo, hi, 7) for lo, hi in box]
    S = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, k)
    q = np.zeros((len(S), a.n))
    q[:, a.n - k:] = S
    E, _ = a.fk(q, errors="nan")
    rho = np.abs(E[:, 0][np.isfinite(E[:, 0])])
    z = E[:, 2][np.isfinite(E[:, 2])]
    return np.linspace(0.15 * rho.max(), 0.95 * rho.max(), n), np.linspace(z.min(), z.max(), n)


_WS: dict = {}


def ws_of(a):
    """A coarse workspace (the maps' envelope and the side the arm works on), once per arm."""
    from hydroarm.workspace import workspace

    if a.name not in _WS:
        _WS[a.name] = workspace(a, samples=9 if a.links == 3 else 25, edge_samples=41)
    return _WS[a.name]


def areas(a):
    """(A_A, A_B) per cylinder from the description, m²."""
    hyd = [link["cylinder"]["hydraulics"] for link in a.description["links"]]
    AA = np.array([math.pi * h["bore"] ** 2 / 4 for h in hyd])
    AB = AA - np.array([math.pi * h["rod_diameter"] ** 2 / 4 for h in hyd])
    return AA, AB


def back_pressure(a):
    c = a.description["hydraulics"]
    return c.get("back_pressure", c.get("tank_pressure", P_BACK_DEFAULT))


# ------------------------------------------------------------------ the maps

@pytest.mark.parametrize("name, pitch", [(EXC, None), (EXC, -2.0), ("my-hoan-2019", None), ("patu-655-crane", None)])
def test_force_map_equals_the_plain_api(name, pitch):
    a = preset(name)
    reach, height = grid_of(a, 7)
    payload = 120.0
    # the tool point's direction from the slew axis; the paper's arm works behind its column
    slew = 0.3 + (math.pi if name == "my-hoan-2019" else 0.0)
    fm = charts.force_map(a, reach, height, payload=payload, pitch=pitch, slew=slew, workspace=ws_of(a))
    assert fm.force.shape == (7, 7, a.links) and fm.reachable.sum() >= 5
    i, j = np.nonzero(fm.reachable)
    q = fm.q[i, j]
    # the pose puts the tool point on the grid, in the direction slew
    E = a.fk(q)
    np.testing.assert_allclose(E[:, 0], reach[j] * math.cos(slew), rtol=0, atol=1e-9)
    np.testing.assert_allclose(E[:, 1], reach[j] * math.sin(slew), rtol=0, atol=1e-9)
    np.testing.assert_allclose(E[:, 2], height[i], rtol=0, atol=1e-9)
    if pitch is not None:
        np.testing.assert_allclose(a.tool_pitch(q), pitch, atol=1e-9)
    lim = a.coordinate_limits
    assert np.all(q >= lim[:, 0] - 1e-9) and np.all(q <= lim[:, 1] + 1e-9)
    loaded = a.with_payload(payload)
    zero = np.zeros_like(q)
    h = loaded.hydraulic_inverse_dynamics(q, zero, zero)
    for key in ("force", "p_a", "p_b", "p_loaded"):
        np.testing.assert_allclose(getattr(fm, key)[i, j], h[key], rtol=1e-12, atol=0, err_msg=key)
    np.testing.assert_array_equal(fm.loaded_chamber[i, j], h["loaded_chamber"])
    np.testing.assert_allclose(fm.pressure_ratio[i, j], h["p_loaded"] / a.relief_pressures, rtol=1e-12)
    pf = loaded.pin_forces(q, zero, zero)
    assert set(fm.pin_load) == set(pf)
    for p, f in pf.items():
        np.testing.assert_allclose(fm.pin_load[p][i, j], np.linalg.norm(f, axis=1), rtol=1e-12, atol=0, err_msg=p)
    np.testing.assert_allclose(fm.mu[i, j], a.transmission_angles(q), rtol=1e-12, atol=0)
    # where it is not reachable, every number is NaN
    assert np.all(np.isnan(fm.force[~fm.reachable])) and np.all(np.isnan(fm.pin_load[fm.pins[0]][~fm.reachable]))


def test_force_map_free_pitch_puts_the_strokes_nearest_mid_travel():
    # the chosen pose beats every pose of a pitch sweep done here (closed-form ik per pitch)
    a = preset(EXC)
    reach, height = np.array([1.5, 2.5]), np.array([-0.5, 1.0])
    fm = charts.force_map(a, reach, height, workspace=ws_of(a))
    box = np.column_stack([np.maximum(a.coordinate_limits[1:, 0], a.assembly_domain[:, 0]),
                           np.minimum(a.coordinate_limits[1:, 1], a.assembly_domain[:, 1])])
    mid, half = box.mean(1), 0.5 * (box[:, 1] - box[:, 0])

    def cost(q):
        return np.sum(((q[1:] - mid) / half) ** 2)

    for i, h in enumerate(height):
        for j, r in enumerate(reach):
            assert fm.reachable[i, j]
            best = min((cost(s) for p in np.linspace(-math.pi, math.pi, 181)
                        for s in a.ik([r, 0, h], p, errors="nan")[0] if abs(s[0]) < 1), default=math.inf)
            assert cost(fm.q[i, j]) <= best + 1e-6


def test_force_map_refuses_bad_input():
    a = preset(EXC)
    with pytest.raises(ValueError, match="payload"):
        charts.force_map(a, [1.0], [0.0], payload=-1.0)
    with pytest.raises(ValueError, match="reach"):
        charts.force_map(a, [np.nan], [0.0])


def test_force_map_csv_has_units_and_the_numbers(tmp_path):
    a = preset("my-hoan-2019")
    reach, height = grid_of(a, 4)
    fm = charts.force_map(a, reach, height, payload=5.0, slew=math.pi, workspace=ws_of(a))
    path = charts.write_force_map_csv(fm, a, str(tmp_path / "m.csv"))
    header, rows = read_csv(path)
    assert header[:3] == ["reach_m", "height_m", "reachable"] and header[-1] == "status"
    assert "cylinder1_p_a_Pa" in header and "C_load_N" in header and "loop2_mu_rad" in header
    assert len(rows) == 16
    col = header.index("cylinder2_force_N")
    np.testing.assert_allclose([float(r[col]) for r in rows], fm.force[..., 1].reshape(-1), rtol=1e-14)


# ------------------------------------------------------------ center of mass

def plane_com(a, q):
    """(mass, world centre) of every body that turns with the slew, summed here
    from ``points`` and the description's masses and frames (docs/model.md §1.4, §2.4, §4.3)."""
    d = a.description
    th = float(q[0]) if a.slews else 0.0
    pts = {k: np.asarray(v) for k, v in a.points(q).items()}
    P = {k: np.array([v[0] * math.cos(th) + v[1] * math.sin(th), v[2]]) for k, v in pts.items()}

    def body_com(b):
        if not b or not b.get("mass"):
            return 0.0, np.zeros(2)
        if "length" in b:
            return b["mass"], np.array([b["length"] / 2, 0.0])
        return b["mass"], np.asarray(b.get("com", [0.0, 0.0]), dtype=float)

    def rot(phi, v):
        c, s = math.cos(phi), math.sin(phi)
        return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])

    def angle(v):
        return math.atan2(v[1], v[0])

    parts = []
    m, c = body_com(d["base"])
    parts.append((m, np.asarray(d["base"].get("origin", [0.0, 0.0])) + c))
    for link in d["links"]:
        o = P[link["pivot"]]
        name, local = next((k, v) for k, v in link["points"].items() if np.hypot(*v) > 1e-6)
        phi = angle(P[name] - o) - angle(local)
        m, c = body_com(link)
        parts.append((m, o + rot(phi, c)))
        cyl = link["cylinder"]
        frm, to = P[cyl["from"]], P[cyl["to"]]
        for body, origin, towards in ((cyl.get("barrel"), frm, to), (cyl.get("rod"), to, frm)):
            m, c = body_com(body)
            parts.append((m, origin + rot(angle(towards - origin), c)))
        lk = link.get("linkage")
        if lk:
            J, H, K = P[lk["rocker_pivot"]], P[lk["pin"]], P[lk["coupler_pin"]]
            for body, origin, towards in ((lk.get("rocker"), J, H), (lk.get("coupler"), H, K)):
                m, c = body_com(body)
                parts.append((m, origin + rot(angle(towards - origin), c)))
    M = sum(m for m, _ in parts)
    rho, h = sum(m * c for m, c in parts) / M
    return M, np.array([rho * math.cos(th), rho * math.sin(th), h])


@needs_native
@pytest.mark.parametrize("name", [EXC, "patu-655-crane", "my-hoan-2019"])
def test_center_of_mass_is_the_sum_of_the_bodies(name):
    a = preset(name)
    rng = np.random.default_rng(3)
    k = a.links
    for _ in range(4):
        q = np.zeros(a.n)
        q[0] = rng.uniform(-2, 2)
        lo, hi = a.coordinate_limits[a.n - k:, 0], a.coordinate_limits[a.n - k:, 1]
        q[a.n - k:] = rng.uniform(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo))
        try:
            a.jacobian(q)
        except hydroarm.HydroarmError:
            continue  # the paper's arm's d4 travel reaches past its loop's domain
        M, com = plane_com(a, q)
        c = a.center_of_mass(q)
        assert c["mass"] == pytest.approx(M, rel=1e-12)
        np.testing.assert_allclose(c["com"], com, rtol=0, atol=1e-9)
        # and the potential energy is m g z_com
        pe = a.energy(q, np.zeros(a.n))["potential"]
        assert pe == pytest.approx(M * a.description.get("g", 9.81) * com[2], rel=1e-9)


# ------------------------------------------------------------ the load chart

def chart_points(a, res):
    """Flat (index, q, hydraulic, cylinder, chamber) of the finite points of a lift_capacity result."""
    hyd = np.asarray(res["hydraulic"], dtype=float).reshape(-1)
    q = np.asarray(res["q"], dtype=float).reshape(-1, a.n)
    cyl = np.asarray(res["cylinder"]).reshape(-1)
    ch = np.asarray(res["chamber"]).astype(str).reshape(-1)
    ok = np.isfinite(hyd)
    return np.nonzero(ok)[0], q[ok], hyd[ok], cyl[ok], ch[ok]


def check_hydraulic_capacity(a, res):
    """At the reported capacity the binding chamber is at its relief (1e-9), none above."""
    idx, q, hyd, cyl, ch = chart_points(a, res)
    assert len(idx) >= 5
    relief = a.relief_pressures
    lim = a.coordinate_limits
    assert np.all(q >= lim[:, 0] - 1e-9) and np.all(q <= lim[:, 1] + 1e-9)
    margin = a.description.get("dead_point_margin", 0.01)
    assert np.all(np.abs(np.sin(a.transmission_angles(q))) >= margin * (1 - 1e-12))
    assert np.all(hyd >= 0)
    for qi, m, j, c in zip(q, hyd, cyl, ch):
        h = a.with_payload(m).hydraulic_inverse_dynamics(qi, np.zeros(a.n), np.zeros(a.n))
        if m == 0.0:
            # clamped at 0: the binding chamber is at or over its relief with no payload
            # (the arm cannot hold itself there), or no relief binds (a stroke or dead-point limit)
            if j >= 0:
                p = h["p_a"][j] if c == "a" else h["p_b"][j]
                assert p >= relief[j] * (1 - REL), (qi, j, c, p)
            continue
        assert np.all(h["p_loaded"] <= relief * (1 + REL)), (qi, m, h["p_loaded"])
        assert j >= 0, (qi, m)  # a positive capacity is bound by a relief
        p = h["p_a"][j] if c == "a" else h["p_b"][j]
        assert h["loaded_chamber"][j] == c
        assert p == pytest.approx(relief[j], rel=REL), (qi, m, j, c)
    # rated capacity per ISO 10567
    cap = np.asarray(res["capacity"], dtype=float).reshape(-1)[idx]
    tip = np.asarray(res["tipping"], dtype=float).reshape(-1)[idx]
    np.testing.assert_allclose(cap, np.minimum(0.87 * hyd, 0.75 * tip), rtol=1e-12)
    rated = np.asarray(res["rated_by"]).astype(str).reshape(-1)[idx]
    assert set(rated) <= {"hydraulic", "tipping"}
    assert np.all((rated == "tipping") == (0.75 * tip < 0.87 * hyd))


def bisect_capacity(a, q, hi=1e5, tol=1e-6):
    """The largest payload (kg) at pose q that no chamber is over relief with, by bisection on the flags."""
    zero = np.zeros(a.n)
    if a.hydraulic_inverse_dynamics(q, zero, zero)["over_relief"].any():
        return 0.0
    lo = 0.0
    while hi - lo > tol * max(1.0, hi):
        mid = 0.5 * (lo + hi)
        if a.with_payload(mid).hydraulic_inverse_dynamics(q, zero, zero)["over_relief"].any():
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


@needs_native
@pytest.mark.parametrize("name, pitch, slew", [(EXC, None, 0.0), (EXC, None, math.pi / 2), (EXC, -2.0, 0.0),
                                               ("my-hoan-2019", None, math.pi), ("patu-655-crane", None, 0.0)])
def test_lift_capacity_meets_the_binding_relief(name, pitch, slew):
    a = preset(name)
    reach, height = grid_of(a, 5 if pitch is None else 6)
    res = a.lift_capacity(reach[None, :], height[:, None], slew=slew, pitch=pitch, errors="nan")
    res = charts._unpack(res)[0]
    check_hydraulic_capacity(a, res)
    # the same numbers at the reported poses, without inverse kinematics
    ok = np.isfinite(np.asarray(res["capacity"], dtype=float))
    at = a.capacity_at_pose(np.asarray(res["q"])[ok])
    for key in ("capacity", "hydraulic", "tipping"):
        np.testing.assert_allclose(np.asarray(at[key], dtype=float), np.asarray(res[key], dtype=float)[ok],
                                   rtol=1e-12, err_msg=key)
    # the chart's wrapper gives the same numbers
    lc = charts.load_chart(a, reach, height, slews={"x": slew}, pitch=pitch, workspace=ws_of(a))
    for key in ("capacity", "hydraulic", "tipping"):
        np.testing.assert_array_equal(lc.results["x"][key], np.asarray(res[key]), err_msg=key)
    assert set(np.unique(lc.binding("x"))) - {""}


@needs_native
@pytest.mark.parametrize("name, pitch, slew", [(EXC, -2.0, 0.0), ("my-hoan-2019", None, math.pi)])
def test_lift_capacity_agrees_with_a_bisection_at_poses_from_ik(name, pitch, slew):
    # independent of the reported pose: ik (pitch fixed, or two links) finds
    # every pose here, in front of the slew axis or behind it; the capacity is the best of them
    a = preset(name)
    reach, height = grid_of(a, 6)
    res = charts._unpack(a.lift_capacity(reach[None, :], height[:, None], slew=slew, pitch=pitch, errors="nan"))[0]
    hyd = np.asarray(res["hydraulic"], dtype=float)
    checked = 0
    for i, h in enumerate(height):
        for j, r in enumerate(reach):
            sols = a.ik([r * math.cos(slew), r * math.sin(slew), h], pitch, errors="nan")[0]
            if not np.isfinite(hyd[i, j]):
                continue
            assert len(sols), (r, h)
            best = max(bisect_capacity(a, s) for s in sols)
            assert hyd[i, j] == pytest.approx(best, rel=1e-5, abs=1e-4), (r, h)
            checked += 1
    assert checked >= 5


def tipping_moments(a, q, payload, carrier):
    """Per tipping line the stabilising moment (N·m) of every weight: the upper
    structure (summed here), the carrier and the payload at the tool point."""
    g = a.description.get("g", 9.81)
    M, com = plane_com(a, q)
    tool = a.fk(q)
    out = {}
    for line in carrier["tipping_lines"]:
        pa, pb = np.asarray(line["a"], dtype=float), np.asarray(line["b"], dtype=float)
        u = (pb - pa) / np.linalg.norm(pb - pa)

        def arm_of(p):  # the moment of a unit weight at p about the line, through a to b
            return (p[0] - pa[0]) * u[1] - (p[1] - pa[1]) * u[0]

        sign = math.copysign(1.0, arm_of(np.zeros(2)))  # the machine stands on the side of the slew axis
        total = (M * arm_of(com) + carrier["mass"] * arm_of(carrier["com"]) + payload * arm_of(tool)) * g * sign
        out[line["name"]] = (total, abs(payload * arm_of(tool) * g))
    return out


@needs_native
@pytest.mark.parametrize("slew", [0.0, math.pi / 2])
def test_tipping_moment_is_zero_at_the_tipping_load(slew):
    a = preset(EXC)
    carrier = charts.carrier_of(a)
    assert carrier is not None and carrier["tipping_lines"]
    reach, height = grid_of(a, 5)
    res = charts._unpack(a.lift_capacity(reach[None, :], height[:, None], slew=slew, errors="nan"))[0]
    tip = np.asarray(res["tipping"], dtype=float).reshape(-1)
    line = np.asarray(res["line"]).astype(str).reshape(-1)
    q = np.asarray(res["q"], dtype=float).reshape(-1, a.n)
    cap = np.asarray(res["capacity"], dtype=float).reshape(-1)
    checked = 0
    for t, ln, qi, c in zip(tip, line, q, cap):
        if not np.isfinite(c):
            continue
        # at the rated capacity no line is past tipping
        for name, (m, s) in tipping_moments(a, qi, c, carrier).items():
            assert m >= -REL * s, (qi, c, name, m)
        if not np.isfinite(t):
            assert ln == ""
            continue
        mom = tipping_moments(a, qi, t, carrier)
        total, scale = mom[ln]
        assert abs(total) <= REL * scale, (qi, t, ln, mom)
        for other, (m_other, s_other) in mom.items():
            assert m_other >= -REL * max(s_other, scale), (other, mom)
        assert t == pytest.approx(tipping_load(a, qi, carrier), rel=REL)
        checked += 1
    assert checked >= 3


def tipping_load(a, q, carrier):
    """The tipping load (kg) at pose q from the moment sums here: per line the
    payload that zeroes the stabilising moment, the least over the lines the
    payload tips the machine about (inf if none)."""
    base = tipping_moments(a, q, 0.0, carrier)
    unit = tipping_moments(a, q, 1.0, carrier)
    best = math.inf
    for name, (m0, _) in base.items():
        dm = unit[name][0] - m0
        if dm < 0:
            best = min(best, max(-m0 / dm, 0.0))
    return best


@needs_native
def test_free_pitch_capacity_is_the_best_of_a_pitch_sweep():
    # the free pitch's rated capacity is at least that of every pitch of a sweep
    # done here: ik per pitch, the hydraulic capacity by bisection, the tipping
    # load by the moment sums (the sweep is coarse: it may only fall short)
    a = preset(EXC)
    carrier = charts.carrier_of(a)
    reach, height = np.array([1.6, 2.6]), np.array([-0.8, 0.8])
    res = charts._unpack(a.lift_capacity(reach[None, :], height[:, None], errors="nan"))[0]
    cap = np.asarray(res["capacity"], dtype=float)
    for i, h in enumerate(height):
        for j, r in enumerate(reach):
            best = 0.0
            for p in np.linspace(-math.pi, math.pi, 25, endpoint=False):
                for s in a.ik([r, 0.0, h], p, errors="nan")[0]:
                    try:
                        tip = tipping_load(a, s, carrier)
                        rated = min(0.87 * bisect_capacity(a, s, tol=1e-7), 0.75 * tip)
                    except hydroarm.HydroarmError:
                        continue  # a pose inside the dead-point margin
                    best = max(best, rated)
            assert best > 0, (r, h)
            assert cap[i, j] >= best * (1 - 1e-6), (r, h, cap[i, j], best)


# ------------------------------------------------------------ digging forces

@needs_native
def test_digging_forces_at_relief_are_the_virtual_work_balance():
    a = preset(EXC)
    curves = charts.digging_curves(a, samples=9)
    assert [c.kind for c in curves] == ["bucket", "stick"]
    AA, AB = areas(a)
    pr = back_pressure(a)
    relief = a.relief_pressures
    k = a.links
    for c in curves:
        j = c.index
        ok = np.isfinite(c.hydraulic)
        assert ok.sum() >= 7
        J = a.jacobian(c.q[ok])[:, :, a.n - k + j]  # ∂tool/∂d_j, the others locked
        speed = np.linalg.norm(J, axis=1)
        F_relief = relief[j] * AA[j] - pr * AB[j]  # cap side at relief, rod side at the back pressure
        np.testing.assert_allclose(c.hydraulic[ok] * speed, F_relief, rtol=REL)
        np.testing.assert_allclose(c.force_direction[ok], J / speed[:, None], rtol=0, atol=1e-9)
        np.testing.assert_allclose(c.tool[ok], a.fk(c.q[ok]), rtol=0, atol=1e-12)
        assert np.all(c.force[ok] <= c.hydraulic[ok] * (1 + 1e-12))
        hyd = c.limit[ok] == "hydraulic"
        np.testing.assert_allclose(c.force[ok][hyd], c.hydraulic[ok][hyd], rtol=1e-12)
        for lim in c.limit[ok]:
            assert lim == "hydraulic" or lim == "slipping" or lim.split(":")[0] in ("holding", "tipping"), lim
        mx = c.maxima["hydraulic"]
        assert mx["value"] == pytest.approx(np.nanmax(c.hydraulic))


# ------------------------------------------------------------ the command line

@needs_native
def test_chart_command_end_to_end(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "chart"
    rc, so, se = run_cli("chart", "--arm", "my-hoan-2019", "--out", str(out), "--grid", "7", "--payload", "5",
                         "--dpi", "40")
    assert rc == 0, se
    assert se == ""  # no progress bar off a terminal
    # the paper's arm works behind its column: its charts are over the rear and the side
    for f in ("load_chart_rear.csv", "load_chart_side.csv", "load_table_rear.csv", "force_map.csv", "report.md",
              "load_chart.png", "map_forces.png", "map_pressures.png", "map_pin_loads.png",
              "map_transmission_angles.png"):
        assert (out / f).is_file(), f
    with open(out / "load_chart.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "ISO 10567" in report and "rated capacity" in report.lower()
    header, rows = read_csv(out / "load_chart_side.csv")
    R = np.array([float(r[0]) for r in rows])
    H = np.array([float(r[1]) for r in rows])
    cap = np.array([float(r[header.index("capacity_kg")]) for r in rows])
    a = preset("my-hoan-2019")
    direct = charts._unpack(a.lift_capacity(R, H, slew=math.pi / 2, errors="nan"))[0]  # "side"
    # reach and height come back from the CSV rounded to 15 digits, which a capacity
    # near a limit's switch amplifies by about 100: 1e-10
    np.testing.assert_allclose(cap, np.asarray(direct["capacity"], dtype=float), rtol=1e-10, equal_nan=True)
    assert "digging" not in " ".join(p.name for p in out.iterdir())  # no bucket: no digging forces


@needs_native
def test_chart_command_digging_and_no_figures(tmp_path):
    out = tmp_path / "chart"
    rc, so, se = run_cli("chart", "--arm", EXC, "--out", str(out), "--grid", "5", "--samples", "5",
                         "--no-figures", "--pitch", "-2")
    assert rc == 0, se
    assert "bucket digging force" in so
    header, rows = read_csv(out / "digging_bucket.csv")
    assert header[0] == "stroke_m" and "hydraulic_N" in header and "limit" in header
    assert len(rows) == 5
    assert not any(p.suffix == ".png" for p in out.iterdir())


def test_progress_bar_only_on_a_terminal():
    import io

    from hydroarm.cli_chart import _Progress

    pytest.importorskip("tqdm")

    class Tty(io.StringIO):
        def isatty(self):
            return True

    off, on = io.StringIO(), Tty()
    for stream in (off, on):
        bar = _Progress(stream, 10, quiet=False)
        bar(10)
        bar.close()
    assert off.getvalue() == "" and "hydroarm chart" in on.getvalue() and "/10" in on.getvalue()
    quiet = Tty()
    _Progress(quiet, 10, quiet=True).close()
    assert quiet.getvalue() == ""


def test_chart_command_refuses_a_pitch_for_two_links(tmp_path):
    rc, so, se = run_cli("chart", "--out", str(tmp_path / "x"), "--pitch", "0.5")
    assert rc == 1 and "pitch" in se
