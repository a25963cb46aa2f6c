"""Arm.simulate on the paper's arm: the paper's case, force laws, events,
statuses, errors, end stops.

The paper's model has no end stops: its cases run with ``end_stops=False``
(the strokes start on their lower limits and fall through them). The
default, end stops on, is checked at the end."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import hydroarm

Q0, QD0 = np.array([0.0, 0.1, 0.1]), np.zeros(3)


@pytest.fixture(scope="module")
def paper_run():
    return hydroarm.Arm().simulate(Q0, QD0, 10.0, "paper", end_stops=False)


def test_paper_case_falls_into_loop2_dead_point(paper_run):
    # docs/model.md §6.2, §9: both strokes fall at once from their lower limit, and
    # |sin μ2| reaches the 0.01 margin at t ≈ 0.386 s; the run stops there.
    s = paper_run
    assert s.event == "loop2_dead_point" and s.reason == "stopped"
    assert s.status == 1 and s.success
    assert s.t_event == pytest.approx(0.386, abs=1e-3)
    assert s.t_final == s.t_event and s.t[-1] == pytest.approx(s.t_event)
    assert [(c.name, c.t, c.direction) for c in s.events[:2]] == [("d4_min", 0.0, -1), ("d7_min", 0.0, -1)]
    assert s.events[-1].name == "loop2_dead_point" and s.events[-1].direction == -1
    assert s.crossings("d7_min")[0].t == 0.0
    mu2 = hydroarm.Arm().transmission_angles(s.q_final)[1]
    assert abs(np.sin(mu2)) == pytest.approx(0.01, abs=1e-6)
    assert "loop2_dead_point" in s.message
    assert s.nfev > 0 and s.n_accepted > 0 and s.n_rejected >= 0
    n = len(s.t)
    assert s.q.shape == (n, 3) and s.qd.shape == (n, 3) and s.residual.shape == (n,)
    assert np.all(s.residual < 1e-12)
    np.testing.assert_allclose(s.q[0], Q0)
    # initial acceleration of docs/model.md §6.2, §9
    np.testing.assert_allclose((s.qd[1] - s.qd[0]) / (s.t[1] - s.t[0]), [0, -1.243, -2.123], atol=2e-2)


def test_callable_equals_profile(paper_run):
    calls = []

    def tau(t, q, qd):
        calls.append(t)
        assert q.shape == (3,) and qd.shape == (3,) and q.dtype == np.float64
        return hydroarm.paper.forces(t)

    s = hydroarm.Arm().simulate(Q0, QD0, 10.0, tau, end_stops=False)
    np.testing.assert_array_equal(s.t, paper_run.t)
    np.testing.assert_array_equal(s.q, paper_run.q)
    assert s.event == paper_run.event and len(calls) == s.nfev
    # lists and tuples are fine too
    s2 = hydroarm.Arm().simulate(Q0, QD0, 0.1, lambda t, q, qd: tuple(hydroarm.paper.forces(t)))
    s3 = hydroarm.Arm().simulate(Q0, QD0, 0.1, "paper")
    assert s2.reason == "completed"
    np.testing.assert_array_equal(s2.q, s3.q)
    # non-contiguous or float32 arrays and ints are converted
    wide = lambda t, q, qd: np.repeat(hydroarm.paper.forces(t), 2)[::2]  # noqa: E731
    np.testing.assert_array_equal(hydroarm.Arm().simulate(Q0, QD0, 0.1, wide).q, s3.q)
    s4 = hydroarm.Arm().simulate(Q0, QD0, 0.1, lambda t, q, qd: np.array([0, 1000, 600], dtype=np.int32))
    s5 = hydroarm.Arm().simulate(Q0, QD0, 0.1, lambda t, q, qd: np.array([0, 1000, 600], dtype=np.float32))
    np.testing.assert_array_equal(s4.q, s5.q)


def test_exception_in_tau_comes_out_unchanged():
    class Boom(Exception):
        pass

    err = Boom("force sensor failed")

    def tau(t, q, qd):
        if t > 0.05:
            raise err
        return [0.0, 1200.0, 1100.0]

    with pytest.raises(Boom) as info:
        hydroarm.Arm().simulate(Q0, QD0, 1.0, tau)
    assert info.value is err
    with pytest.raises(KeyError, match="x"):
        hydroarm.Arm().simulate(Q0, QD0, 1.0, lambda t, q, qd: {}["x"])


def test_nan_force_is_a_named_status():
    s = hydroarm.Arm().simulate(Q0, QD0, 1.0, lambda t, q, qd: [0.0, np.nan if t > 0.1 else 1200.0, 1100.0])
    assert s.reason == "non_finite_force" and s.status == -1 and not s.success
    assert s.event is None and s.t_event is None
    assert 0.0 < s.t[-1] <= 0.1 + 1e-9 and len(s.t) > 1
    assert "tau_q[1] = NaN" in s.message


@pytest.mark.parametrize(
    "ret, exc, match",
    [([1.0, 2.0], hydroarm.InputError, "must return 3 numbers"), ("abc", TypeError, "got a str"), (None, TypeError, "NoneType")],
)
def test_tau_returning_garbage(ret, exc, match):
    with pytest.raises(exc, match=match):
        hydroarm.Arm().simulate(Q0, QD0, 1.0, lambda t, q, qd: ret)


def test_bad_tau():
    with pytest.raises(TypeError, match="callable"):
        hydroarm.Arm().simulate(Q0, QD0, 1.0, 42)
    with pytest.raises(hydroarm.OptionError, match='unknown force profile "papr"'):
        hydroarm.Arm().simulate(Q0, QD0, 1.0, "papr")
    assert hydroarm.FORCE_PROFILES == ("paper", "zero", "hold")
    with pytest.raises(TypeError, match="callable"):
        hydroarm.Arm().simulate(Q0, QD0, 1.0, None)
    with pytest.raises(hydroarm.InputError, match=r"tau must have shape \(3,\)"):
        hydroarm.Arm().simulate(Q0, QD0, 1.0, [1.0, 2.0])


def test_terminal_limit_and_energy_conservation():
    # No forces: the arm falls; gravity is in the potential, so T + Π is kept.
    arm = hydroarm.Arm()
    q0 = [0.0, 0.2, 0.25]
    free = arm.simulate(q0, [0.3, 0.0, 0.0], 5.0, "zero", end_stops=False)
    assert free.event in ("loop1_dead_point", "loop2_dead_point")
    first = free.events[0]
    s = arm.simulate(q0, [0.3, 0.0, 0.0], 5.0, "zero", terminal=[first.name], end_stops=False)
    assert s.event == first.name and s.t_event == pytest.approx(first.t, abs=1e-9)
    assert s.status == 1
    e = s.energy["total"]
    assert np.max(np.abs(e - e[0])) < 1e-6 * np.max(np.abs(s.energy["potential"]))
    assert arm.simulate(q0, [0.3, 0.0, 0.0], 5.0, "zero", terminal=True, end_stops=False).event == s.event


def test_t_eval_and_dynamics_round_trip():
    arm = hydroarm.Arm()
    te = np.linspace(0.0, 0.3, 31)
    s = arm.simulate(Q0, QD0, 0.3, "paper", t_eval=te, rtol=1e-10, atol=1e-12, end_stops=False)
    assert s.reason == "completed" and s.status == 0
    np.testing.assert_array_equal(s.t, te)
    # the motion obeys the dynamics: q̈ from the solution = forward dynamics
    dense = arm.simulate(Q0, QD0, 0.3, "paper", t_eval=[0.2 - 1e-4, 0.2, 0.2 + 1e-4], rtol=1e-12, atol=1e-14, end_stops=False)
    qdd_fd = (dense.qd[2] - dense.qd[0]) / 2e-4
    qdd = arm.forward_dynamics(dense.q[1], dense.qd[1], hydroarm.paper.forces(0.2))
    np.testing.assert_allclose(qdd_fd, qdd, rtol=1e-5, atol=1e-5)


def test_failure_statuses_keep_the_motion_so_far():
    arm = hydroarm.Arm()
    s = arm.simulate(Q0, QD0, 1.0, "paper", max_steps=3, end_stops=False)
    assert s.reason == "max_steps_exceeded" and s.status == -1 and len(s.t) >= 1
    s = arm.simulate(Q0, QD0, 1.0, "paper", rtol=1e-13, atol=1e-16, min_step=0.01, end_stops=False)
    assert s.reason == "step_underflow" and not s.success


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(rtol=-1.0), hydroarm.OptionError, "rtol = -1"),
        (dict(atol=[1e-6, 1e-6]), hydroarm.InputError, "atol must be a number or 6 numbers"),
        (dict(terminal=["d5_min"]), hydroarm.OptionError, "unknown limit \"d5_min\""),
        (dict(max_step=0.0), hydroarm.OptionError, "max_step"),
        (dict(t_eval=[[0.0]]), hydroarm.InputError, "t_eval must be a 1-D"),
    ],
)
def test_bad_options(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        hydroarm.Arm().simulate(Q0, QD0, 1.0, "paper", **kwargs)


def test_bad_initial_state():
    arm = hydroarm.Arm()
    with pytest.raises(hydroarm.InputError, match=r"q0\[1\] = NaN"):
        arm.simulate([0.0, np.nan, 0.1], QD0, 1.0, "paper")
    with pytest.raises(hydroarm.InputError, match=r"q0 must have shape \(3,\)"):
        arm.simulate(np.zeros((2, 3)), QD0, 1.0, "paper")
    with pytest.raises(hydroarm.ClosureError):
        arm.simulate([0.0, 0.5, 0.1], QD0, 1.0, "paper")
    with pytest.raises(hydroarm.DeadPointError):
        arm.simulate([0.0, 0.1, 1e-6], QD0, 1.0, "paper")
    with pytest.raises(hydroarm.InputError, match="t_span"):
        arm.simulate(Q0, QD0, np.inf, "paper")


def test_unknown_limit_name_in_crossings(paper_run):
    with pytest.raises(hydroarm.OptionError):
        paper_run.crossings("d5_min")
    assert set(hydroarm.paper.STROKE_LIMITS) < set(hydroarm.paper.LIMIT_NAMES)


def test_simulations_in_threads_match_serial(paper_run):
    arm = hydroarm.Arm()
    with ThreadPoolExecutor(max_workers=4) as pool:
        runs = list(pool.map(lambda _: arm.simulate(Q0, QD0, 10.0, "paper", end_stops=False), range(4)))
    for r in runs:
        np.testing.assert_array_equal(r.q, paper_run.q)


def test_hold_keeps_the_paper_arm_still():
    arm = hydroarm.Arm()
    q0 = [0.4, 0.2, 0.25]
    s = arm.simulate(q0, QD0, 2.0, "hold")
    assert s.reason == "completed" and s.events == []
    np.testing.assert_allclose(s.q, np.broadcast_to(q0, s.q.shape), atol=1e-10)
    # the same run as the holding forces given as numbers
    np.testing.assert_array_equal(arm.simulate(q0, QD0, 2.0, arm.gravity(q0)).q, s.q)
    with pytest.raises(hydroarm.InputError, match=r"q0\[1\] = NaN"):
        arm.simulate([0.0, np.nan, 0.1], QD0, 1.0, "hold")


def test_end_stops_catch_the_paper_case():
    # With end stops (the default) the paper's forces leave the strokes on
    # their lower end stops instead of falling into loop 2's dead point; the
    # cushions' forces are what the run added to the force law: the motion
    # obeys the dynamics under tau + end-stop forces.
    arm = hydroarm.Arm()
    te = np.linspace(0.5, 0.5 + 2e-4, 3)
    s = arm.simulate(Q0, QD0, 1.0, "paper", t_eval=te, rtol=1e-12, atol=1e-14)
    assert s.reason == "completed" and s.end_stops
    assert not any(c.name.endswith("_dead_point") for c in s.events)
    f = s.end_stop_forces
    assert f.shape == (3, 2) and np.all(f[:, :] > 0)  # pushing the strokes out
    np.testing.assert_allclose(s.q[:, 1:], 0.1, atol=1e-3)  # on the stops, within their compression
    tau = hydroarm.paper.forces(te[1]) + np.concatenate([[0.0], f[1]])
    qdd_fd = (s.qd[2] - s.qd[0]) / 2e-4
    np.testing.assert_allclose(qdd_fd, arm.forward_dynamics(s.q[1], s.qd[1], tau), rtol=1e-4, atol=1e-4)
    free = arm.simulate(Q0, QD0, 1.0, "paper", end_stops=False)
    assert free.event == "loop2_dead_point" and free.end_stop_forces is None and not free.end_stops
