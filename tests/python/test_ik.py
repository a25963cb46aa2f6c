"""Inverse kinematics: round trips with fk, the paper's path, every error reason."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
from conftest import random_states


def valid_states(n, seed=0):
    # inside the stroke and slew limits, away from dead points
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-2.5, 2.5, n), rng.uniform(0.11, 0.28, n), rng.uniform(0.11, 0.39, n)])


def test_ik_of_fk_contains_q(arm):
    q = valid_states(50)
    targets = arm.fk(q)
    sols = arm.ik(targets)
    assert isinstance(sols, list) and len(sols) == len(q)
    for qi, ti, s in zip(q, targets, sols):
        assert s.ndim == 2 and s.shape[1] == 3 and 1 <= len(s) <= 4
        assert np.min(np.linalg.norm(s - qi, axis=1)) < 1e-9
        np.testing.assert_allclose(arm.fk(s), np.broadcast_to(ti, s.shape), atol=1e-12)
    one = arm.ik(targets[0])
    np.testing.assert_array_equal(one, sols[0])


def test_ik_near(arm):
    q = valid_states(50, seed=1)
    targets = arm.fk(q)
    near = q + 1e-3
    got = arm.ik_near(targets, near)
    np.testing.assert_allclose(got, q, atol=1e-9)
    np.testing.assert_array_equal(got[7], arm.ik_near(targets[7], near[7]))


def test_ik_path_of_paper(arm):
    # docs/model.md §6.2, §9: IK of the paper's E(t) gives back its θ1, d4, d7, also past
    # t = 9 s where θ1 > π/2 and the paper's own formula goes wrong.
    t = np.linspace(0.0, 10.0, 201)
    q = arm.ik_path(hydroarm.paper.ik_path(t))
    assert q.shape == (201, 3)
    np.testing.assert_allclose(q, hydroarm.paper.fk_inputs(t)[0], atol=1e-9)
    assert q[-1, 0] > np.pi / 2
    # z of the solution: θ2 = 0 and θ5 = 149.246° at t = 0
    np.testing.assert_allclose(np.degrees(arm.closure(q[0]))[[0, 2]], [0.0, 149.246], atol=5e-4)


def test_ik_path_with_q0(arm):
    t = np.linspace(2.0, 4.0, 21)
    q_true = hydroarm.paper.fk_inputs(t)[0]
    q = arm.ik_path(hydroarm.paper.ik_path(t), q0=q_true[0] + 1e-3)
    np.testing.assert_allclose(q, q_true, atol=1e-9)


@pytest.mark.parametrize(
    "make_arm, target, reason",
    [
        (dict(), [5.0, 0.0, 0.0], "out_of_reach"),
        (dict(), [1.7, 0.0, 0.7], "stroke_limits"),
        (dict(), "fk:2.8,0.15,0.25", "slew_range"),
        (dict(loop2_mode="flipped"), "fk:0.3,0.15,0.25", "assembly_mode"),
        (dict(), "axis", "on_slew_axis"),
    ],
)
def test_unreachable(arm, make_arm, target, reason):
    if target == "axis":
        # a height that E reaches on the slew axis (ρE = 0)
        d7 = np.linspace(0.1, 0.4, 3001)
        q = np.column_stack([0 * d7, np.full_like(d7, 0.15), d7])
        e = arm.fk(q)
        i = np.argmin(np.abs(e[:, 0]))
        target = [0.0, 0.0, e[i, 2]]
        # ik_near keeps the given θ1 there
        assert abs(arm.ik_near(target, [1.0, 0.15, 0.2])[0] - 1.0) < 1e-12
    elif isinstance(target, str):
        target = arm.fk([float(x) for x in target[3:].split(",")])
    with pytest.raises(hydroarm.ReachError) as info:
        hydroarm.paper.arm(**make_arm).ik(target)
    assert info.value.reason == reason
    assert "is unreachable" in str(info.value)
    np.testing.assert_allclose(info.value.target, target)


def test_ik_batch_error_names_the_target(arm):
    targets = arm.fk(valid_states(6, seed=2))
    targets[4] = [5.0, 0.0, 0.0]
    with pytest.raises(hydroarm.ReachError, match=r"^state 4: target E = \(5, 0, 0\) m is unreachable") as info:
        arm.ik(targets)
    assert info.value.index == 4


def test_ik_path_error_names_the_point(arm):
    t = np.linspace(0.0, 1.0, 11)
    path = hydroarm.paper.ik_path(t)
    path[6] = [0.0, 3.0, 0.0]
    with pytest.raises(hydroarm.ReachError, match=r"^point 6: ") as info:
        arm.ik_path(path)
    assert info.value.index == 6 and info.value.reason == "out_of_reach"


def test_ik_bad_input(arm):
    with pytest.raises(hydroarm.InputError, match=r"target\[1\] = NaN"):
        arm.ik([0.3, np.nan, 1.0])
    with pytest.raises(hydroarm.InputError, match=r"previous_q\[0\] = inf"):
        arm.ik_near([0.3, 0.0, 1.0], [np.inf, 0.1, 0.1])
    with pytest.raises(hydroarm.InputError, match="targets must have shape"):
        arm.ik_path([0.3, 0.0, 1.0])
    with pytest.raises(hydroarm.InputError, match=r"q0 must have shape \(3,\)"):
        arm.ik_path(np.zeros((2, 3)), q0=np.zeros((1, 3)))
    with pytest.raises(TypeError):
        arm.ik(["x", 0, 0])
    with pytest.raises(hydroarm.InputError, match=r"point 1: input target\[2\] = NaN"):
        arm.ik_path([arm.fk([0, 0.1, 0.1]), [0.1, 0.1, np.nan]])
    random_states(1)
