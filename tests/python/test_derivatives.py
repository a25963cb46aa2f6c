"""Exact derivatives of the dynamics from Python (docs/model.md §13): against
numpy central differences (Richardson at two steps, 1e-6 of each matrix's
largest entry),
against the arm's own mass matrix and its inverse (1e-12), forward against
inverse (-M̄⁻¹ ∂τ at the solved q̈, 1e-12), in batches of any leading shape,
with the dynamics' own errors."""

import numpy as np
import pytest

import hydroarm
from hydroarm.errors import HydroarmError

PRESETS = ["my-hoan-2019", "compact-excavator", "patu-655-crane"]


def states(arm, count, seed):
    """Random states near the middle of every coordinate's travel."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        q = np.empty(arm.n)
        for i in range(arm.n):
            lo, hi = arm.coordinate_limits[i]
            lo, hi = (lo, hi) if np.isfinite(lo) else (-1.0, 1.0)
            q[i] = lo + (hi - lo) * rng.uniform(0.3, 0.7)
        qd, qdd = rng.uniform(-0.2, 0.2, arm.n), rng.uniform(-0.5, 0.5, arm.n)
        try:
            arm.inverse_dynamics(q, qd, qdd)
        except HydroarmError:
            continue
        out.append((q, qd, qdd))
    return out


def richardson(f, x, h=1e-4):
    """∂f/∂x (columns) by central differences refined once (O(h⁴))."""
    cols = []
    for j in range(len(x)):
        e = np.zeros(len(x))
        e[j] = 1.0

        def d(s):
            return (f(x + s * e) - f(x - s * e)) / (2 * s)

        cols.append((4 * d(h / 2) - d(h)) / 3)
    return np.array(cols).T


def rel(a, b, floor=1.0):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), floor)


def fd_rel(exact, f, x, floor=1.0):
    """The error against Richardson differences at two steps (truncation
    falls as h⁴, rounding grows as 1/h; the smaller is the differences' own)."""
    return min(rel(exact, richardson(f, x, h), floor) for h in (1e-4, 1e-5))


@pytest.mark.parametrize("name", PRESETS)
def test_inverse_dynamics_derivatives_against_differences_and_the_mass_matrix(name):
    arm = hydroarm.Arm.preset(name)
    for q, qd, qdd in states(arm, 20, 1):
        d = arm.inverse_dynamics_derivatives(q, qd, qdd)
        assert set(d) == {"tau", "dtau_dq", "dtau_dqd", "dtau_dqdd"}
        np.testing.assert_array_equal(d["tau"], arm.inverse_dynamics(q, qd, qdd))
        assert fd_rel(d["dtau_dq"], lambda x: arm.inverse_dynamics(x, qd, qdd), q) < 1e-6
        assert fd_rel(d["dtau_dqd"], lambda x: arm.inverse_dynamics(q, x, qdd), qd, 1e-3) < 1e-6
        assert rel(d["dtau_dqdd"], arm.mass_matrix(q)) < 1e-14


@pytest.mark.parametrize("name", PRESETS)
def test_forward_dynamics_derivatives_against_differences_and_inverse_dynamics(name):
    arm = hydroarm.Arm.preset(name)
    for q, qd, qdd in states(arm, 20, 2):
        tau = arm.inverse_dynamics(q, qd, qdd)
        f = arm.forward_dynamics_derivatives(q, qd, tau)
        np.testing.assert_array_equal(f["qdd"], arm.forward_dynamics(q, qd, tau))
        assert fd_rel(f["dqdd_dq"], lambda x: arm.forward_dynamics(x, qd, tau), q) < 1e-6
        assert fd_rel(f["dqdd_dqd"], lambda x: arm.forward_dynamics(q, x, tau), qd) < 1e-6
        m_inv = np.linalg.inv(arm.mass_matrix(q))
        assert rel(f["dqdd_dtau"], m_inv) < 1e-12
        i = arm.inverse_dynamics_derivatives(q, qd, f["qdd"])
        for key, ikey in (("dqdd_dq", "dtau_dq"), ("dqdd_dqd", "dtau_dqd")):
            scale = np.max(np.abs(m_inv) @ np.abs(i[ikey]))
            assert np.max(np.abs(f[key] + m_inv @ i[ikey])) / scale < 1e-12


def test_batches_of_any_leading_shape_equal_single_calls():
    arm = hydroarm.Arm.preset("compact-excavator")
    s = states(arm, 6, 3)
    q = np.array([x[0] for x in s]).reshape(2, 3, arm.n)
    qd = np.array([x[1] for x in s]).reshape(2, 3, arm.n)
    qdd = np.array([x[2] for x in s]).reshape(2, 3, arm.n)
    d = arm.inverse_dynamics_derivatives(q, qd, qdd)
    assert d["tau"].shape == (2, 3, arm.n) and d["dtau_dq"].shape == (2, 3, arm.n, arm.n)
    tau = arm.inverse_dynamics(q.reshape(-1, arm.n), qd.reshape(-1, arm.n), qdd.reshape(-1, arm.n)).reshape(2, 3, arm.n)
    f = arm.forward_dynamics_derivatives(q, qd[0, 0], tau)  # one qd for every state
    for a in range(2):
        for b in range(3):
            one = arm.inverse_dynamics_derivatives(q[a, b], qd[a, b], qdd[a, b])
            for k in one:
                np.testing.assert_array_equal(d[k][a, b], one[k])
            fone = arm.forward_dynamics_derivatives(q[a, b], qd[0, 0], tau[a, b])
            for k in fone:
                np.testing.assert_array_equal(f[k][a, b], fone[k])


def test_errors_are_the_dynamics_errors():
    arm = hydroarm.Arm()
    dead = [0.0, 0.3, 0.2]
    z = [0.0, 0.0, 0.0]
    with pytest.raises(HydroarmError) as want:
        arm.inverse_dynamics(dead, z, z)
    with pytest.raises(HydroarmError) as got:
        arm.inverse_dynamics_derivatives(dead, z, z)
    assert type(got.value) is type(want.value) and str(got.value) == str(want.value)
    assert isinstance(got.value, ValueError)
    with pytest.raises(ValueError, match="qd"):
        arm.forward_dynamics_derivatives([0.0, 0.1, 0.1], [0.0, 0.0], z)
    values, status = arm.inverse_dynamics_derivatives([[0.0, 0.1, 0.1], dead], z, z, errors="nan")
    assert status[0] == "" and status[1] == type(want.value).__name__
    assert np.isfinite(values["dtau_dq"][0]).all() and np.isnan(values["dtau_dq"][1]).all()


@pytest.mark.parametrize("name", PRESETS)
def test_linearize_against_differences_and_scipy_expm(name):
    scipy_linalg = pytest.importorskip("scipy.linalg")
    arm = hydroarm.Arm.preset(name)
    n = arm.n
    for q, qd, qdd in states(arm, 5, 4):
        tau = arm.inverse_dynamics(q, qd, qdd)
        lin = arm.linearize(q, qd, tau, dt=0.01)
        assert lin["A"].shape == (2 * n, 2 * n) and lin["B"].shape == (2 * n, n)

        def f(x, u):
            return np.concatenate([x[n:], arm.forward_dynamics(x[:n], x[n:], u)])

        x = np.concatenate([q, qd])
        assert fd_rel(lin["A"], lambda y: f(y, tau), x) < 1e-6
        scale = np.max(np.abs(tau))
        assert fd_rel(lin["B"] * scale, lambda u: f(x, u * scale), tau / scale, 1e-9) < 1e-6
        aug = np.zeros((3 * n, 3 * n))
        aug[: 2 * n, : 2 * n] = lin["A"] * 0.01
        aug[: 2 * n, 2 * n :] = lin["B"] * 0.01
        e = scipy_linalg.expm(aug)
        assert rel(lin["A_d"], e[: 2 * n, : 2 * n]) < 1e-12
        assert rel(lin["B_d"], e[: 2 * n, 2 * n :], 1e-12) < 1e-12
    with pytest.raises(ValueError, match="dt"):
        arm.linearize(q, qd, tau, dt=-1.0)


@pytest.mark.parametrize("name", PRESETS)
def test_pitch_jacobian_and_its_rate(name):
    arm = hydroarm.Arm.preset(name)
    for q, qd, qdd in states(arm, 10, 5):
        jp = arm.pitch_jacobian(q)
        assert fd_rel(jp[None, :], lambda x: np.array([arm.tool_pitch(x)]), q, 1e-3) < 1e-6

        # d/dt J_p along q̇ = (∂J_p/∂q q̇): the directional derivative.
        h = 1e-5
        num = (arm.pitch_jacobian(q + h * qd) - arm.pitch_jacobian(q - h * qd)) / (2 * h)
        assert rel(arm.pitch_jacobian_dot(q, qd), num, 1e-3) < 1e-6
    batch = arm.pitch_jacobian(np.array([s[0] for s in states(arm, 3, 6)]))
    assert batch.shape == (3, arm.n)
