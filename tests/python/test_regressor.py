"""The Python face of the regressor and identification (docs/model.md §12):
shapes over leading axes, names, the payload mode, errors. The deep checks
(every preset and random arm, columns against a rebuilt arm, the
identifiable combinations) are tests/rust/regressor.rs."""

import numpy as np
import pytest

import hydroarm
from hydroarm import DeadPointError, InputError, OptionError

from conftest import random_states


@pytest.fixture(scope="module")
def excavator():
    return hydroarm.Arm.preset("compact-excavator")


def excavator_states(arm, n, seed):
    """n states of the excavator inside its strokes (away from the ends), its rates small."""
    rng = np.random.default_rng(seed)
    lim = arm.coordinate_limits.copy()
    lim[0] = (-3.0, 3.0)  # the slew
    lo, hi = lim[:, 0], lim[:, 1]
    q = lo + (hi - lo) * rng.uniform(0.2, 0.8, (n, arm.n))
    return q, rng.uniform(-0.2, 0.2, (n, arm.n)), rng.uniform(-0.5, 0.5, (n, arm.n))


def test_y_pi_is_inverse_dynamics_in_batches(arm):
    q, qd, qdd = random_states(40, seed=3)
    names, pi = arm.inertial_parameters()
    r = arm.regressor(q, qd, qdd)
    assert r["names"] == names and r["Y"].shape == (40, 3, len(pi))
    tau = arm.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(r["Y"] @ pi, tau, rtol=0, atol=1e-12 * np.abs(tau).max())
    # Leading axes (4, 10): the same numbers; one state: (n, P).
    r2 = arm.regressor(q.reshape(4, 10, 3), qd.reshape(4, 10, 3), qdd.reshape(4, 10, 3))
    assert r2["Y"].shape == (4, 10, 3, len(pi))
    np.testing.assert_array_equal(r2["Y"].reshape(40, 3, -1), r["Y"])
    one = arm.regressor(q[0], qd[0], qdd[0])["Y"]
    assert one.shape == (3, len(pi))
    np.testing.assert_array_equal(one, r["Y"][0])


def test_names(arm, excavator):
    names = arm.inertial_parameter_names()
    assert len(names) == 43 and names[-1] == "base.slew_moment"
    assert all(n.count(".") >= 1 for n in names)
    assert any(n.endswith(".rocker.izz_o") for n in excavator.inertial_parameter_names())


def test_identify_payload_on_a_preset(excavator):
    q, qd, qdd = excavator_states(excavator, 200, seed=11)
    loaded = excavator.with_payload(180.0)
    tau = loaded.inverse_dynamics(q, qd, qdd)
    sigma = 0.01 * np.sqrt((tau**2).mean(axis=0))
    noisy = tau + sigma * np.random.default_rng(5).standard_normal(tau.shape)
    r = excavator.identify(q, qd, qdd, noisy, payload=True, weights=1.0 / sigma)
    assert r["names"] == ["payload.m"] and r["rank"] == 1
    # Within 4 standard errors of the least-squares estimate's own.
    assert abs(r["m_p"] - 180.0) <= 4.0 * r["m_p_standard_error"]
    assert 0.9 < r["sigma"] < 1.1
    # Noise-free: exact to rounding.
    exact = excavator.identify(q, qd, qdd, tau, payload=True)
    assert abs(exact["m_p"] - 180.0) < 1e-9 * 180.0


def test_identify_inertial_parameters(arm):
    q, qd, qdd = random_states(100, seed=8)
    tau = arm.inverse_dynamics(q, qd, qdd)
    names, pi = arm.inertial_parameters()
    r = arm.identify(q, qd, qdd, tau, reference=pi)
    assert 0 < r["rank"] < len(pi) and r["combinations"].shape == (r["rank"], len(pi))
    # The arm's own π reproduces every identifiable combination.
    np.testing.assert_allclose(r["combinations"] @ pi, r["values"], rtol=1e-8, atol=1e-8)
    assert r["identifiable"].dtype == bool and r["identifiable"].shape == (len(pi),)
    assert r["residual"] <= 1e-8 * np.abs(tau).max()


def test_errors_are_value_errors(arm):
    q, qd, qdd = random_states(5, seed=1)
    dead = np.array([0.0, 0.3, 0.2])
    with pytest.raises(DeadPointError) as e:
        arm.regressor(dead, qd[0], qdd[0])
    assert isinstance(e.value, ValueError)
    bad = q.copy()
    bad[3] = dead
    with pytest.raises(DeadPointError, match="state 3") as e:
        arm.identify(bad, qd, qdd, np.zeros((5, 3)))
    assert e.value.index == 3
    with pytest.raises(InputError):
        arm.regressor(q[:, :2], qd, qdd)
    tau = np.zeros((5, 3))
    tau[2, 1] = np.nan
    with pytest.raises(InputError, match="tau") as e:
        arm.identify(q, qd, qdd, tau)
    assert isinstance(e.value, ValueError) and e.value.index == 2
    with pytest.raises(OptionError, match="weights"):
        arm.identify(q, qd, qdd, np.zeros((5, 3)), weights=[1.0, -1.0, 1.0])
    # errors="nan": the dead state's rows are NaN, its status names the class.
    y, status = arm.regressor(np.stack([q[0], dead]), qd[:2], qdd[:2], errors="nan")
    assert np.isnan(y["Y"][1]).all() and list(status) == ["", "DeadPointError"]
