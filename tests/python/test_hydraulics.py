"""The hydraulic layer from Python (docs/model.md §10): hydraulic inverse
dynamics, the valve-driven right-hand side and simulation, energy and flow
balances, events.

The checks recompute areas, volumes and the oil's stiffness from the
description's numbers (docs/model.md §10.1–10.2), not from the binding, and
compare the core's valve-driven integrator with scipy's implicit Radau
integrating the same right-hand side.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hydroarm

scipy_integrate = pytest.importorskip("scipy.integrate")

EXCAVATOR = hydroarm.Arm.preset("compact-excavator")
PAPER = hydroarm.Arm()
CRANE = hydroarm.Arm.preset("patu-655-crane")
PRESET_ARMS = {"my-hoan-2019": PAPER, "compact-excavator": EXCAVATOR, "patu-655-crane": CRANE}


# ---- helpers: the model's data from the description ------------------------


def cylinder_data(arm, k):
    """(A_A, A_B, V_A0, V_B0, d_min, d_max, hydraulics dict) of cylinder k."""
    c = arm.description["links"][k]["cylinder"]
    h = c["hydraulics"]
    aa = math.pi * h["bore"] ** 2 / 4.0
    ab = math.pi * (h["bore"] ** 2 - h["rod_diameter"] ** 2) / 4.0
    va0 = h["dead_volume_a"] + h["hose_volume"]
    vb0 = h["dead_volume_b"] + h["hose_volume"]
    return aa, ab, va0, vb0, c["stroke"][0], c["stroke"][1], h


def areas(arm):
    """(K,) A_A and (K,) A_B, m²."""
    data = [cylinder_data(arm, k) for k in range(arm.links)]
    return np.array([d[0] for d in data]), np.array([d[1] for d in data])


def circuit(arm):
    c = dict(arm.description["hydraulics"])
    c.setdefault("tank_pressure", 1e5)
    c.setdefault("bulk_modulus", 1.4e9)
    c.setdefault("cavitation_pressure", 1e5)
    c.setdefault("back_pressure", c["tank_pressure"])
    return c


def beta(arm, p):
    """β(p) = β_e (1 − e^(−p/p_c))."""
    c = circuit(arm)
    return c["bulk_modulus"] * (1.0 - np.exp(-p / c["cavitation_pressure"]))


def mid_travel(arm, frac=0.5):
    lim = arm.coordinate_limits
    return np.array([lo + frac * (hi - lo) if math.isfinite(lo) else 0.0 for lo, hi in lim])


def start_of(arm):
    """A working pose inside every loop's good range (the paper arm's as in the Rust tests)."""
    if arm.name == "my-hoan-2019":
        return np.array([0.0, 0.15, 0.2])
    return mid_travel(arm)


def without_hydraulics(arm):
    d = arm.description
    d.pop("hydraulics")
    for link in d["links"]:
        link["cylinder"].pop("hydraulics")
    return hydroarm.Arm.from_dict(d)


# ---- the API's surface --------------------------------------------------------


def test_every_preset_has_hydraulics_and_a_layout():
    for name, arm in PRESET_ARMS.items():
        assert arm.has_hydraulics, name
        lay = arm.hydraulic_layout
        n, k = arm.n, arm.links
        assert (lay["n"], lay["k"], lay["pa"], lay["pb"]) == (n, k, 2 * n, 2 * n + k), name
        pump = "pump_flow" in arm.description["hydraulics"]
        assert lay["ps"] == (2 * n + 2 * k if pump else None), name
        assert lay["e"] == 2 * n + 2 * k + (1 if pump else 0)
        assert lay["len"] == lay["e"] + len(hydroarm.ENERGY_NAMES)
        relief = [lk["cylinder"]["hydraulics"]["relief_pressure"] for lk in arm.description["links"]]
        np.testing.assert_array_equal(arm.relief_pressures, relief)
    assert hydroarm.ENERGY_NAMES == (
        "pump", "throttling", "tank", "compression", "leakage", "piston", "friction", "end_stops", "slew",
    )  # fmt: skip


def test_hydraulic_state_packs_and_checks():
    arm = EXCAVATOR
    lay = arm.hydraulic_layout
    q, qd = mid_travel(arm), np.array([0.1, 0.01, -0.02, 0.03])
    pa, pb = np.array([5e6, 6e6, 7e6]), np.array([1e5, 2e5, 3e5])
    y = arm.hydraulic_state(q, qd, pa, pb)
    assert y.shape == (lay["len"],)
    np.testing.assert_array_equal(y[: arm.n], q)
    np.testing.assert_array_equal(y[arm.n : 2 * arm.n], qd)
    np.testing.assert_array_equal(y[lay["pa"] : lay["pa"] + 3], pa)
    np.testing.assert_array_equal(y[lay["pb"] : lay["pb"] + 3], pb)
    np.testing.assert_array_equal(y[lay["e"] :], 0.0)
    with pytest.raises(hydroarm.InputError, match=r"p_a must have shape \(3,\)"):
        arm.hydraulic_state(q, qd, pa[:2], pb)
    with pytest.raises(hydroarm.InputError, match="p_b"):
        arm.hydraulic_state(q, qd, pa, [1e5, np.nan, 1e5])
    with pytest.raises(hydroarm.OptionError, match="constant-flow pump"):
        arm.hydraulic_state(q, qd, pa, pb, p_s=2e7)


def test_arm_without_hydraulic_data_says_so():
    arm = without_hydraulics(EXCAVATOR)
    assert not arm.has_hydraulics
    q, z = mid_travel(arm), np.zeros(arm.n)
    calls = [
        lambda: arm.hydraulic_inverse_dynamics(q, z, z),
        lambda: arm.hydraulic_layout,
        lambda: arm.relief_pressures,
        lambda: arm.hydraulic_state(q, z, [1e5] * 3, [1e5] * 3),
        lambda: arm.hydraulic_rhs(np.zeros(30), np.zeros(3)),
        lambda: arm.simulate(q, z, 0.1, valves=np.zeros(3)),
    ]
    for call in calls:
        with pytest.raises(hydroarm.OptionError, match="no hydraulic data") as e:
            call()
        assert isinstance(e.value, ValueError)
        assert e.value.name == "hydraulics"
    # The valve events are named all the same (limits, then reliefs).
    assert arm.valve_event_names[: len(arm.limit_names)] == arm.limit_names


# ---- hydraulic inverse dynamics ------------------------------------------------

SCALARS = ("slew_torque", "total_power", "pump_flow", "pump_pressure", "pump_power")
PER_CYLINDER = (
    "rigid", "friction", "force", "p_a", "p_b", "q_a", "q_b", "power", "over_relief", "p_loaded", "loaded_chamber",
)  # fmt: skip


def motion(arm, sign):
    q = start_of(arm) if arm.name == "my-hoan-2019" else mid_travel(arm, 0.55)
    if arm.name == "my-hoan-2019":
        q = np.array([0.3, 0.15, 0.2])
    n = arm.n
    qd = sign * 0.02 * (np.arange(n) + 1.0)
    qdd = 0.05 * (np.arange(n) - 1.0)
    return q, qd, qdd


def test_inverse_dynamics_shapes_one_state_and_batch():
    arm = EXCAVATOR
    k = arm.links
    q, qd, qdd = motion(arm, 1.0)
    h = arm.hydraulic_inverse_dynamics(q, qd, qdd)
    assert set(h) == set(SCALARS) | set(PER_CYLINDER)
    for key in SCALARS:
        assert np.ndim(h[key]) == 0, key
        assert isinstance(h[key], float), key
    for key in PER_CYLINDER:
        assert h[key].shape == (k,), key
    assert h["over_relief"].dtype == np.bool_
    # A batch is the states one by one, exactly.
    rng = np.random.default_rng(7)
    N = 6
    Q = q + rng.uniform(-0.02, 0.02, (N, arm.n))
    QD = rng.uniform(-0.05, 0.05, (N, arm.n))
    QDD = rng.uniform(-0.3, 0.3, (N, arm.n))
    hb = arm.hydraulic_inverse_dynamics(Q, QD, QDD)
    for key in SCALARS:
        assert hb[key].shape == (N,), key
    for key in PER_CYLINDER:
        assert hb[key].shape == (N, k), key
    for i in range(N):
        hi = arm.hydraulic_inverse_dynamics(Q[i], QD[i], QDD[i])
        for key in hi:
            np.testing.assert_array_equal(hb[key][i], hi[key], err_msg=key)
    # A (n,) argument next to batched ones is used for every row.
    hq = arm.hydraulic_inverse_dynamics(Q, qd, qdd)
    for i in range(N):
        np.testing.assert_array_equal(hq["p_a"][i], arm.hydraulic_inverse_dynamics(Q[i], qd, qdd)["p_a"])


@pytest.mark.parametrize("name", list(PRESET_ARMS))
@pytest.mark.parametrize("sign", [-1.0, 1.0])
def test_inverse_dynamics_is_meter_in(name, sign):
    arm = PRESET_ARMS[name]
    s, k = int(arm.slews), arm.links
    q, qd, qdd = motion(arm, sign)
    h = arm.hydraulic_inverse_dynamics(q, qd, qdd)
    tau = arm.inverse_dynamics(q, qd, qdd)
    aa, ab = areas(arm)
    back = circuit(arm)["back_pressure"]
    v = qd[s:]
    assert h["slew_torque"] == (tau[0] if s else 0.0)
    np.testing.assert_array_equal(h["rigid"], tau[s:])
    # The pressures give the force: p_a·A_A − p_b·A_B = rigid + friction.
    force = h["p_a"] * aa - h["p_b"] * ab
    np.testing.assert_allclose(force, h["force"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(h["rigid"] + h["friction"], h["force"], rtol=1e-12, atol=1e-9)
    assert np.all(h["friction"] * v > 0.0), "friction opposes the motion"
    # Meter-in: one chamber at the back pressure, the other loaded.
    at_back = np.isclose(h["p_a"], back, rtol=1e-12) | np.isclose(h["p_b"], back, rtol=1e-12)
    assert at_back.all(), (h["p_a"], h["p_b"])
    np.testing.assert_allclose(h["q_a"], aa * v, rtol=1e-14, atol=0)
    np.testing.assert_allclose(h["q_b"], ab * v, rtol=1e-14, atol=0)
    np.testing.assert_allclose(h["power"], h["force"] * v, rtol=1e-9)
    np.testing.assert_allclose(h["power"], h["p_a"] * h["q_a"] - h["p_b"] * h["q_b"], rtol=1e-12)
    assert h["total_power"] == pytest.approx(h["power"].sum(), rel=1e-12)
    # The pump feeds the inflow chambers: A extending, B retracting.
    inflow = np.where(v > 0, aa * v, -ab * v)
    assert h["pump_flow"] == pytest.approx(inflow.sum(), rel=1e-12)
    p_in = np.where(v > 0, h["p_a"], h["p_b"])
    assert h["pump_pressure"] == pytest.approx(p_in.max(), rel=1e-12)
    assert h["pump_power"] == pytest.approx(h["pump_pressure"] * h["pump_flow"], rel=1e-12)
    assert not h["over_relief"].any()


@pytest.mark.parametrize("name", list(PRESET_ARMS))
def test_loaded_chamber_is_the_one_that_holds_the_load(name):
    # docs/model.md §10.3: F >= 0 loads A (p_b at the back pressure), F < 0
    # loads B (p_a at the back pressure); p_loaded is that chamber's pressure.
    arm = PRESET_ARMS[name]
    rng = np.random.default_rng(11)
    N = 40
    q = mid_travel(arm) + rng.uniform(-0.02, 0.02, (N, arm.n))
    qd = rng.uniform(-0.05, 0.05, (N, arm.n))
    qdd = rng.uniform(-3.0, 3.0, (N, arm.n))
    h = arm.hydraulic_inverse_dynamics(q, qd, qdd)
    back = circuit(arm)["back_pressure"]
    aa, ab = areas(arm)
    a = h["force"] >= 0
    assert a.any() and (~a).any(), "both signs of force occur"
    np.testing.assert_array_equal(h["loaded_chamber"], np.where(a, "a", "b"))
    np.testing.assert_array_equal(h["p_loaded"], np.where(a, h["p_a"], h["p_b"]))
    np.testing.assert_allclose(np.where(a, h["p_b"], h["p_a"]), back, rtol=1e-12)
    # the loaded chamber alone carries the force against the back pressure
    carried = np.where(a, h["p_loaded"] * aa - back * ab, back * aa - h["p_loaded"] * ab)
    np.testing.assert_allclose(carried, h["force"], rtol=1e-9, atol=1e-9)
    # one state as in the batch
    one = arm.hydraulic_inverse_dynamics(q[0], qd[0], qdd[0])
    np.testing.assert_array_equal(one["loaded_chamber"], h["loaded_chamber"][0])


def test_loaded_chamber_by_sign_not_by_the_larger_pressure():
    # A small force F >= 0 loads A with p_a = (F + p_r A_B)/A_A < p_r = p_b:
    # the larger pressure is not the loaded chamber's. A light arm at rest
    # with its cylinders pushing shows it.
    light = hydroarm.paper.arm(m1=0.0, m2=0.0, m3=0.0, m4=0.0, m5=0.01, m6=0.0, m7=0.0)
    h = light.hydraulic_inverse_dynamics([0, 0.2, 0.2], [0, 0, 0], [0, 0, 0])
    lo = (h["force"] >= 0) & (h["p_a"] < h["p_b"])
    assert lo.any(), (h["force"], h["p_a"], h["p_b"])
    assert np.all(h["loaded_chamber"][lo] == "a")
    np.testing.assert_array_equal(h["p_loaded"][lo], h["p_a"][lo])


def test_inverse_dynamics_check_value_of_model_md():
    # docs/model.md §10.3: the paper's arm at rest at q = (0, 0.1, 0.1).
    h = PAPER.hydraulic_inverse_dynamics([0, 0.1, 0.1], [0, 0, 0], [0, 0, 0])
    np.testing.assert_allclose(h["p_a"], [1.0201243e6, 8.887891e5], rtol=1e-7)
    np.testing.assert_array_equal(h["p_b"], [1e5, 1e5])
    np.testing.assert_array_equal(h["loaded_chamber"], ["a", "a"])
    np.testing.assert_array_equal(h["p_loaded"], h["p_a"])
    np.testing.assert_array_equal(h["q_a"], [0.0, 0.0])
    assert h["pump_flow"] == 0.0 and h["pump_pressure"] == 1e5 and h["pump_power"] == 0.0
    aa, ab = areas(PAPER)
    np.testing.assert_allclose(aa, 1.2566371e-3, rtol=1e-7)
    np.testing.assert_allclose(ab, 8.765044e-4, rtol=1e-7)


def test_fixed_base_arm_has_no_slew_torque():
    d = EXCAVATOR.description
    d.pop("slew")
    arm = hydroarm.Arm.from_dict(d)
    assert not arm.slews and arm.n == 3
    q = mid_travel(arm)
    h = arm.hydraulic_inverse_dynamics(q, [0.01, -0.02, 0.03], [0.0, 0.1, 0.0])
    assert h["slew_torque"] == 0.0
    np.testing.assert_array_equal(h["rigid"], arm.inverse_dynamics(q, [0.01, -0.02, 0.03], [0.0, 0.1, 0.0]))
    with pytest.raises(hydroarm.OptionError, match="does not slew"):
        arm.simulate(q, np.zeros(3), 0.1, 100.0, valves=np.zeros(3))


HEAVY = EXCAVATOR.with_payload(5000.0)
HEAVY_Q = np.array([0.0, 0.3, 0.25, 0.2])


def test_over_relief_flags_each_cylinder():
    h = HEAVY.hydraulic_inverse_dynamics(HEAVY_Q, np.zeros(4), np.zeros(4))
    relief = np.array([lk["cylinder"]["hydraulics"]["relief_pressure"] for lk in HEAVY.description["links"]])
    loaded = np.maximum(h["p_a"], h["p_b"])
    np.testing.assert_array_equal(h["over_relief"], loaded > relief)
    assert h["over_relief"].any(), "5 t at the bucket tip needs more than 24 MPa"
    assert not h["over_relief"].all(), loaded  # and the bucket's cylinder does not
    # Without the payload nothing is over relief.
    assert not EXCAVATOR.hydraulic_inverse_dynamics(HEAVY_Q, np.zeros(4), np.zeros(4))["over_relief"].any()


def test_on_relief_raise_names_cylinder_and_pressure():
    z = np.zeros(4)
    h = HEAVY.hydraulic_inverse_dynamics(HEAVY_Q, z, z)
    first = int(np.flatnonzero(h["over_relief"])[0])
    name = HEAVY.cylinder_names[first]
    pressure = max(h["p_a"][first], h["p_b"][first])
    with pytest.raises(hydroarm.ReliefError) as e:
        HEAVY.hydraulic_inverse_dynamics(HEAVY_Q, z, z, on_relief="raise")
    err = e.value
    assert isinstance(err, hydroarm.HydroarmError) and isinstance(err, ValueError)
    assert err.cylinder == name
    assert err.pressure == pressure
    assert err.relief == 24.0e6
    assert err.chamber == ("A" if h["p_a"][first] >= h["p_b"][first] else "B")
    assert err.index is None
    msg = str(err)
    assert name in msg and f"{pressure * 1e-6:.4f} MPa" in msg and "24.0000 MPa" in msg, msg
    # In a batch: the lowest state over relief, named. With 1 t at the tip the
    # boom's cylinder holds the first two states below 24 MPa (about 21 and
    # 19 MPa) and not the third (about 25 MPa).
    medium = EXCAVATOR.with_payload(1000.0)
    Q = np.array([[0.0, 0.2, 0.25, 0.2], [0.0, 0.2, 0.3, 0.2], HEAVY_Q, HEAVY_Q])
    ok = medium.hydraulic_inverse_dynamics(Q[:2], z, z)
    assert not ok["over_relief"].any()
    with pytest.raises(hydroarm.ReliefError, match=r"^state 2: cylinder") as e:
        medium.hydraulic_inverse_dynamics(Q, z, z, on_relief="raise")
    assert e.value.index == 2 and e.value.cylinder == name
    # A model error at a lower index comes first, as in the loop over the states.
    Q_bad = Q.copy()
    Q_bad[1, 1] = 5.0
    with pytest.raises(hydroarm.ClosureError, match=r"^state 1:"):
        medium.hydraulic_inverse_dynamics(Q_bad, z, z, on_relief="raise")
    with pytest.raises(hydroarm.OptionError, match="on_relief"):
        HEAVY.hydraulic_inverse_dynamics(HEAVY_Q, z, z, on_relief="ignore")


# ---- the valve-driven right-hand side ---------------------------------------------


def test_rhs_batch_and_flow_law():
    arm = EXCAVATOR
    lay = arm.hydraulic_layout
    n, k = arm.n, arm.links
    q = mid_travel(arm)
    hold = arm.hydraulic_inverse_dynamics(q, np.zeros(n), np.zeros(n))
    y = arm.hydraulic_state(q, np.zeros(n), hold["p_a"], hold["p_b"])
    # Valves closed at the holding pressures: the arm stays (q̈ = 0 to
    # round-off), only leakage moves the pressures.
    dy = arm.hydraulic_rhs(y, np.zeros(k))
    assert dy.shape == (lay["len"],)
    np.testing.assert_array_equal(dy[:n], 0.0)
    assert np.abs(dy[n : 2 * n]).max() < 1e-9
    # A batch is the states one by one.
    Y = np.tile(y, (3, 1))
    Y[:, n + 1] = [0.0, 0.01, -0.01]
    U = np.array([[0.0, 0.0, 0.0], [0.5, -0.2, 0.1], [-1.5, 0.3, 0.0]])
    DY = arm.hydraulic_rhs(Y, U, [0.0, 10.0, -5.0])
    for i in range(3):
        np.testing.assert_array_equal(DY[i], arm.hydraulic_rhs(Y[i], U[i], [0.0, 10.0, -5.0][i]))
    # The spool is clamped to [−1, 1].
    U2 = U.copy()
    U2[2, 0] = -1.0
    np.testing.assert_array_equal(DY[2], arm.hydraulic_rhs(Y[2], U2[2], -5.0))
    # Cap-side flow balance from the description's numbers:
    # ṗ_A = β(p_A)/V_A (Q_PA − Q_r − Q_L − A_A ḋ), Q_PA = u K_v g(p_S − p_A).
    aa, ab, va0, vb0, d_min, d_max, h = cylinder_data(arm, 0)
    c = circuit(arm)
    u, pa, pb, d, v = U[1, 0], Y[1, lay["pa"]], Y[1, lay["pb"]], Y[1, 1], Y[1, n + 1]
    dp_lam = h["valve"].get("laminar_pressure_drop", 1e5)
    kv = h["valve"]["nominal_flow"] / math.sqrt(h["valve"]["nominal_pressure_drop"])
    dp = c["supply_pressure"] - pa
    q_pa = u * kv * dp / (dp * dp + dp_lam**2) ** 0.25
    p_rel = h["relief_pressure"]
    w = 0.01 * p_rel
    q_r = h["valve"]["nominal_flow"] / (0.1 * p_rel) * w * math.log1p(math.exp((pa - p_rel) / w))
    q_l = h.get("leakage", 0.0) * (pa - pb)
    va = va0 + aa * (d - d_min)
    want = beta(arm, pa) / va * (q_pa - q_r - q_l - aa * v)
    assert DY[1, lay["pa"]] == pytest.approx(want, rel=1e-12)


# ---- valve-driven simulation against scipy's Radau ---------------------------------

T_RUN = 0.8
T_EVAL = np.array([0.1, 0.2, 0.4, 0.6, 0.8])


def smooth_command(arm):
    """A smooth spool command that keeps its sign (no switch of metering
    edges): u_i(t) = a_i sin²(π t / 2T), plus a smooth slew torque; the
    strokes stay inside their travel over the run."""
    k = arm.links
    amp = np.array([0.35, -0.25, 0.3, -0.2, 0.2, 0.2][:k])

    def spool(t):
        return amp * math.sin(math.pi * t / (2 * T_RUN)) ** 2

    def slew_torque(t):
        return 400.0 * math.sin(2.0 * t) if arm.slews else 0.0

    return spool, slew_torque


def reference_tolerances(arm, rtol):
    """Per-component atol of y: the scale of each component times rtol
    (q, qd ~0.1 m, m/s or rad; pressures ~1e7 Pa; energies ~1e3 J)."""
    lay = arm.hydraulic_layout
    atol = np.full(lay["len"], 0.1 * rtol)
    atol[lay["pa"] : lay["e"]] = 1e7 * rtol
    atol[lay["e"] :] = 1e3 * rtol
    return atol


def radau(arm, y0, spool, slew_torque, rtol):
    fun = lambda t, y: arm.hydraulic_rhs(y, spool(t), slew_torque(t))  # noqa: E731
    sol = scipy_integrate.solve_ivp(
        fun, (0.0, T_RUN), y0, method="Radau", rtol=rtol, atol=reference_tolerances(arm, rtol), t_eval=T_EVAL
    )
    assert sol.success, sol.message
    return sol


def core_run(arm, q0, spool, slew_torque, method, rtol):
    tau = (lambda t, q, qd: slew_torque(t)) if arm.slews else None
    atol = {"q": 0.1 * rtol, "p": 1e7 * rtol, "e": 1e3 * rtol}
    sim = arm.simulate(
        q0, np.zeros(arm.n), T_RUN, tau, rtol=rtol, atol=atol, t_eval=T_EVAL,
        valves=lambda t, q, qd, pa, pb: spool(t), method=method,
    )  # fmt: skip
    assert sim.status == 0, sim.message
    return sim


def rel_err(got, want, floor):
    return float(np.max(np.abs(got - want) / np.maximum(np.abs(want), floor)))


MEASURED = {}


@pytest.mark.parametrize("name", ["compact-excavator", "my-hoan-2019"])
def test_valve_driven_run_matches_scipy_radau(name):
    arm = PRESET_ARMS[name]
    lay = arm.hydraulic_layout
    n, k = arm.n, arm.links
    q0 = start_of(arm)
    spool, slew_torque = smooth_command(arm)
    hold = arm.hydraulic_inverse_dynamics(q0, np.zeros(n), np.zeros(n))
    y0 = arm.hydraulic_state(q0, np.zeros(n), hold["p_a"], hold["p_b"])
    ref = radau(arm, y0, spool, slew_torque, 1e-10)
    rk = core_run(arm, q0, spool, slew_torque, "RK45", 1e-10)
    ro = core_run(arm, q0, spool, slew_torque, "RODAS", 1e-10)
    np.testing.assert_array_equal(rk.t, T_EVAL)
    yr = ref.y.T
    # The run moves: strokes by centimetres, pressures by MPa, no end stop.
    assert np.abs(yr[-1, int(arm.slews) : n] - q0[int(arm.slews) :]).max() > 0.01
    assert np.abs(yr[:, lay["pa"] : lay["e"]] - yr[0, lay["pa"] : lay["e"]]).max() > 1e5
    assert np.all(rk.end_stop == 0.0)
    errs = {}
    for label, sim in (("rk45", rk), ("rodas", ro)):
        # q: relative, with a 0.1 (m or rad) floor for entries near 0.
        errs[f"{label} q"] = rel_err(sim.q, yr[:, :n], 0.1)
        errs[f"{label} p"] = max(rel_err(sim.p_a, yr[:, lay["pa"] : lay["pa"] + k], 1e5),
                                 rel_err(sim.p_b, yr[:, lay["pb"] : lay["pb"] + k], 1e5))  # fmt: skip
    errs["rk45-rodas q"] = rel_err(rk.q, ro.q, 0.1)
    errs["rk45-rodas p"] = max(rel_err(rk.p_a, ro.p_a, 1e5), rel_err(rk.p_b, ro.p_b, 1e5))
    MEASURED[name] = errs
    for key, e in errs.items():
        assert e <= 1e-6, f"{name} {key}: {e:.2e}"


# ---- energy and flow balances --------------------------------------------------


def energy_run(arm, t_end=1.5):
    n, k = arm.n, arm.links
    q0 = start_of(arm)
    slews = arm.slews

    def valves(t, q, qd, pa, pb):
        u = 0.4 * np.sin(2.0 * t + np.arange(k))
        return (u, 50.0 * math.cos(t)) if slews else u

    sim = arm.simulate(q0, np.zeros(n), t_end, valves=valves)
    assert sim.status == 0, sim.message
    return sim


@pytest.mark.parametrize("name", list(PRESET_ARMS))
def test_energy_balances_over_a_valve_driven_run(name):
    arm = PRESET_ARMS[name]
    sim = energy_run(arm)
    assert isinstance(sim, hydroarm.ValveSimulation) and isinstance(sim, hydroarm.Simulation)
    e = sim.energies
    assert set(e) == set(hydroarm.ENERGY_NAMES)
    m = len(sim.t)
    for key in e:
        assert e[key].shape == (m,)
        assert e[key][0] == 0.0
    d_arm = sim.energy["total"] - sim.energy["total"][0]
    pump = e["pump"]
    assert pump[-1] > 0.0
    # The whole balance, the arm's part from its energy function
    # (independent of the integrals), at every output point.
    rest = (e["throttling"] + e["tank"] + e["compression"] + e["leakage"] + e["friction"] + e["end_stops"]
            + d_arm - e["slew"])  # fmt: skip
    assert np.abs(pump - rest).max() <= 1e-6 * pump[-1], name
    # The hydraulic side alone.
    hyd = e["throttling"] + e["tank"] + e["compression"] + e["leakage"] + e["piston"]
    assert np.abs(pump - hyd).max() <= 1e-6 * pump[-1], name
    # The mechanical side: piston + slew = ΔE + friction + end stops.
    mech = d_arm + e["friction"] + e["end_stops"] - e["slew"]
    assert np.abs(e["piston"] - mech).max() <= 1e-6 * pump[-1], name


@pytest.mark.parametrize("name", list(PRESET_ARMS))
def test_flow_balance_at_every_output_point(name):
    # Net inflow of each chamber = A ḋ (cap side; −A_B ḋ rod side) + V ṗ / β(p),
    # with the volumes and β from the description.
    arm = PRESET_ARMS[name]
    sim = energy_run(arm, t_end=1.0)
    s, k = int(arm.slews), arm.links
    assert len(sim.t) > 20
    worst = 0.0
    for i in range(k):
        aa, ab, va0, vb0, d_min, d_max, h = cylinder_data(arm, i)
        d, v = sim.q[:, s + i], sim.qd[:, s + i]
        pa, pb = sim.p_a[:, i], sim.p_b[:, i]
        leak = h.get("leakage", 0.0) * (pa - pb)
        in_a = sim.q_a[:, i] - sim.q_relief_a[:, i] - leak
        in_b = sim.q_b[:, i] - sim.q_relief_b[:, i] + leak
        ra = in_a - (aa * v + (va0 + aa * (d - d_min)) * sim.dp_a[:, i] / beta(arm, pa))
        rb = in_b - (-ab * v + (vb0 + ab * (d_max - d)) * sim.dp_b[:, i] / beta(arm, pb))
        scale = aa * np.abs(v) + np.abs(in_a) + np.abs(in_b) + 1e-9
        worst = max(worst, float(np.max(np.abs(ra) / scale)), float(np.max(np.abs(rb) / scale)))
        # The force and power columns are the pressures' own.
        np.testing.assert_allclose(sim.force[:, i], pa * aa - pb * ab, rtol=1e-12, atol=1e-6)
        np.testing.assert_allclose(sim.power[:, i], sim.force[:, i] * v, rtol=1e-12, atol=1e-9)
    assert worst <= 1e-9, f"flow balance off by {worst:.1e} (relative)"
    # The pump of a constant-pressure supply delivers what the inflow edges take.
    c = circuit(arm)
    np.testing.assert_array_equal(sim.p_supply, c["supply_pressure"])
    assert np.all(sim.pump_flow >= 0.0)


def test_valve_simulation_result_shapes():
    arm = EXCAVATOR
    n, k = arm.n, arm.links
    te = np.linspace(0.0, 0.3, 7)
    sim = arm.simulate(mid_travel(arm), np.zeros(n), 0.3, valves=[0.2, -0.1, 0.0], t_eval=te)
    m = len(te)
    np.testing.assert_array_equal(sim.t, te)
    assert sim.q.shape == sim.qd.shape == (m, n)
    for key in ("p_a", "p_b", "dp_a", "dp_b", "q_a", "q_b", "q_relief_a", "q_relief_b", "force",
                "friction", "end_stop", "power", "spool"):  # fmt: skip
        assert getattr(sim, key).shape == (m, k), key
    for key in ("pump_flow", "p_supply", "residual"):
        assert getattr(sim, key).shape == (m,), key
    np.testing.assert_array_equal(sim.spool, np.tile([0.2, -0.1, 0.0], (m, 1)))
    assert sim.residual.max() < 1e-9
    assert sim.y_final.shape == (arm.hydraulic_layout["len"],)
    np.testing.assert_array_equal(sim.q_final, sim.q[-1])
    np.testing.assert_array_equal(sim.p_a_final, sim.p_a[-1])
    np.testing.assert_array_equal(sim.p_b_final, sim.p_b[-1])
    assert sim.cylinder_names == arm.cylinder_names
    assert sim.end_stops and sim.end_stop_forces is sim.end_stop
    # The default start is the meter-in holding pressures at q0.
    hold = arm.hydraulic_inverse_dynamics(mid_travel(arm), np.zeros(n), np.zeros(n))
    np.testing.assert_array_equal(sim.p_a[0], hold["p_a"])
    np.testing.assert_array_equal(sim.p_b[0], hold["p_b"])
    # A constant spool runs without Python: the same as the callable.
    cal = arm.simulate(mid_travel(arm), np.zeros(n), 0.3, valves=lambda t, q, qd, pa, pb: [0.2, -0.1, 0.0], t_eval=te)
    np.testing.assert_array_equal(cal.q, sim.q)
    np.testing.assert_array_equal(cal.p_a, sim.p_a)


def test_p0_and_constant_slew_torque():
    arm = EXCAVATOR
    n = arm.n
    q0 = mid_travel(arm)
    hold = arm.hydraulic_inverse_dynamics(q0, np.zeros(n), np.zeros(n))
    p_a = hold["p_a"] * 1.1
    sim = arm.simulate(q0, np.zeros(n), 0.05, 300.0, valves=np.zeros(3), p0=(p_a, hold["p_b"]))
    np.testing.assert_array_equal(sim.p_a[0], p_a)
    # The slew torque's work is ∫τ θ̇ dt: with τ constant, τ (θ(t) − θ0).
    np.testing.assert_allclose(sim.energies["slew"], 300.0 * (sim.q[:, 0] - q0[0]), rtol=1e-6, atol=1e-9)
    with pytest.raises(hydroarm.InputError, match="p0"):
        arm.simulate(q0, np.zeros(n), 0.05, valves=np.zeros(3), p0=hold["p_a"])
    with pytest.raises(hydroarm.InputError, match=r"p0\[1\]"):
        arm.simulate(q0, np.zeros(n), 0.05, valves=np.zeros(3), p0=(hold["p_a"], hold["p_b"][:2]))


def test_valve_option_errors():
    arm = EXCAVATOR
    q0, z = mid_travel(arm), np.zeros(4)
    with pytest.raises(hydroarm.OptionError, match="method"):
        arm.simulate(q0, z, 0.1, valves=np.zeros(3), method="Radau")
    with pytest.raises(hydroarm.OptionError, match="fixed_step"):
        arm.simulate(q0, z, 0.1, valves=np.zeros(3), fixed_step=1e-3)
    with pytest.raises(hydroarm.OptionError, match="atol: unknown key 'x'"):
        arm.simulate(q0, z, 0.1, valves=np.zeros(3), atol={"x": 1.0})
    with pytest.raises(hydroarm.InputError, match=r"valves must have shape \(3,\)"):
        arm.simulate(q0, z, 0.1, valves=np.zeros(2))
    with pytest.raises(TypeError, match="slew torque only"):
        arm.simulate(q0, z, 0.1, "hold", valves=np.zeros(3))
    with pytest.raises(TypeError, match="tau"):
        arm.simulate(q0, z, 0.1)
    with pytest.raises(hydroarm.OptionError, match="rtol"):
        arm.simulate(q0, z, 0.1, rtol=-1.0, valves=np.zeros(3))
    # A callable returning the wrong thing, or raising: the exception propagates.
    with pytest.raises(hydroarm.InputError, match="3 spool positions"):
        arm.simulate(q0, z, 0.1, valves=lambda t, q, qd, pa, pb: [0.0, 0.0])
    with pytest.raises(hydroarm.OptionError, match="in one place"):
        arm.simulate(q0, z, 0.1, 5.0, valves=lambda t, q, qd, pa, pb: (np.zeros(3), 1.0))

    class Stop(Exception):
        pass

    def boom(t, q, qd, pa, pb):
        if t > 0.01:
            raise Stop("controller failed")
        return np.zeros(3)

    with pytest.raises(Stop, match="controller failed"):
        arm.simulate(q0, z, 0.1, valves=boom)


def test_paper_two_tuple_is_spools():
    # For a two-cylinder arm a 2-tuple of numbers is the spools, not (spool, slew torque).
    arm = PAPER
    q0 = start_of(arm)
    a = arm.simulate(q0, np.zeros(3), 0.1, valves=lambda t, q, qd, pa, pb: (0.1, 0.2), t_eval=[0.1])
    b = arm.simulate(q0, np.zeros(3), 0.1, valves=np.array([0.1, 0.2]), t_eval=[0.1])
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.spool, [[0.1, 0.2]])


# ---- events -----------------------------------------------------------------------


def test_valve_event_names():
    for arm in PRESET_ARMS.values():
        names = arm.valve_event_names
        tail = tuple(f"{c}_{side}_relief" for c in arm.cylinder_names for side in ("a", "b"))
        assert names == arm.limit_names + tail
    assert PAPER.valve_event_names[-4:] == (
        "cylinder1_a_relief", "cylinder1_b_relief", "cylinder2_a_relief", "cylinder2_b_relief",
    ) or len(PAPER.cylinder_names) == 2  # fmt: skip


def relief_run(terminal=None):
    """The boom's cap side starts 5 % over its relief pressure: its relief
    valve opens and the pressure falls through the setting."""
    arm = EXCAVATOR
    n = arm.n
    q0 = mid_travel(arm)
    hold = arm.hydraulic_inverse_dynamics(q0, np.zeros(n), np.zeros(n))
    p_a = hold["p_a"].copy()
    p_a[0] = 1.05 * arm.relief_pressures[0]
    return arm.simulate(q0, np.zeros(n), 0.2, valves=np.zeros(3), p0=(p_a, hold["p_b"]), terminal=terminal)


def test_relief_events_are_recorded_and_terminal():
    arm = EXCAVATOR
    name = f"{arm.cylinder_names[0]}_a_relief"
    free = relief_run()
    assert free.status == 0, free.message
    hits = free.crossings(name)
    assert hits and hits[0].direction == -1, free.events
    # The cap-side pressure at the crossing is the relief pressure: the
    # crossing's state is (q, qd) only, so look at the run stopped there.
    stopped = relief_run(terminal=[name])
    assert stopped.status == 1 and stopped.event == name, stopped.message
    assert stopped.t_event == pytest.approx(hits[0].t, rel=1e-9, abs=1e-12)
    assert stopped.p_a_final[0] == pytest.approx(arm.relief_pressures[0], rel=1e-6)
    # terminal=True stops at the first event of any kind but dead points.
    first = relief_run(terminal=True)
    assert first.status == 1 and first.event == free.events[0].name
    with pytest.raises(hydroarm.OptionError, match="no_such_event") as e:
        relief_run(terminal=["no_such_event"])
    assert name in str(e.value)
    with pytest.raises(hydroarm.OptionError, match="unknown event"):
        free.crossings("no_such_event")


# ---- documentation ------------------------------------------------------------------


def test_hydraulic_docstrings_state_units_and_shapes():
    import inspect

    for name in ("hydraulic_inverse_dynamics", "hydraulic_state", "hydraulic_rhs", "simulate"):
        doc = inspect.getdoc(getattr(hydroarm.Arm, name))
        assert "Pa" in doc and "(K,)" in doc and "Returns:" in doc, name
    doc = inspect.getdoc(hydroarm.Arm.hydraulic_inverse_dynamics)
    for unit in ("N·m", "m³/s", "W", "bool"):
        assert unit in doc, unit
    for prop in ("has_hydraulics", "hydraulic_layout", "valve_event_names", "relief_pressures"):
        assert inspect.getdoc(getattr(hydroarm.Arm, prop)), prop
    doc = inspect.getdoc(hydroarm.ValveSimulation)
    for key in ("p_a", "q_relief_a", "pump_flow", "energies", "(m, K)", "m³/s", "Pa"):
        assert key in doc, key
    assert inspect.getdoc(hydroarm.ReliefError)
