"""Closure, forward kinematics, pose, points, Jacobian and rates against
the check values of docs/model.md §6.2 and independent numpy computations."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
import reference as ref
from conftest import Q0, random_states


def test_closure_check_values(arm):
    # docs/model.md §6.2: at d4 = d7 = 0.1, θ2 = 0, θ3 = 36.870°, θ5 = 149.246°, θ6 = 125.100°.
    z = np.degrees(arm.closure(Q0))
    assert z.shape == (4,)
    np.testing.assert_allclose(z, [0.0, 36.870, 149.246, 125.100], atol=5e-4)


def test_fk_check_value(arm):
    # docs/model.md §6.2, §9: E(0) = (−0.43125, 0, 1.3136151) m.
    np.testing.assert_allclose(arm.fk(Q0), [-0.43125, 0.0, 1.3136151], atol=1e-7)


def test_closure_and_points_against_numpy(arm, params, states):
    q = states[0]
    np.testing.assert_allclose(arm.closure(q), ref.closure(params, q), atol=1e-12)
    got = arm.points(q)
    want = ref.points(params, q)
    # the core's order: base first, then link by link, alphabetical within a frame
    assert list(got) == list(hydroarm.paper.POINT_NAMES) == list(arm.point_names) == ["A", "B", "C", "F", "H", "E", "G"]
    for name in got:
        assert got[name].shape == (len(q), 3)
        np.testing.assert_allclose(got[name], want[name], atol=1e-12, err_msg=name)
    np.testing.assert_allclose(arm.fk(q), want["E"], atol=1e-12)


def test_points_close_the_loops(arm, params, states):
    q = states[0]
    pts = arm.points(q)
    dist = lambda a, b: np.linalg.norm(pts[a] - pts[b], axis=-1)  # noqa: E731
    np.testing.assert_allclose(dist("A", "C"), params["l3"] + q[:, 1], atol=1e-12)
    np.testing.assert_allclose(dist("H", "G"), params["l6"] + q[:, 2], atol=1e-12)
    np.testing.assert_allclose(dist("B", "F"), params["l2"], atol=1e-12)
    np.testing.assert_allclose(dist("F", "E"), params["l5"], atol=1e-12)


def test_transmission_angles(arm, states):
    q = states[0]
    z = arm.closure(q)
    mu = arm.transmission_angles(q)
    wrap = lambda a: np.arctan2(np.sin(a), np.cos(a))  # noqa: E731
    np.testing.assert_allclose(mu, wrap(np.stack([z[:, 0] - z[:, 1], z[:, 2] - z[:, 3]], -1)), atol=1e-12)


def test_pose(arm, states):
    q = states[0]
    H = arm.pose(q)
    assert H.shape == (len(q), 4, 4)
    R = H[:, :3, :3]
    np.testing.assert_allclose(R @ np.swapaxes(R, 1, 2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    np.testing.assert_allclose(H[:, :3, 3], arm.fk(q), atol=1e-15)
    np.testing.assert_array_equal(H[:, 3], np.broadcast_to([0, 0, 0, 1], (len(q), 4)))
    # x_E along the arm F→E, z_E = (sin θ1, −cos θ1, 0) (docs/model.md §2.7).
    pts = arm.points(q)
    fe = pts["E"] - pts["F"]
    np.testing.assert_allclose(R[:, :, 0], fe / np.linalg.norm(fe, axis=1, keepdims=True), atol=1e-12)
    np.testing.assert_allclose(R[:, :, 2], np.column_stack([np.sin(q[:, 0]), -np.cos(q[:, 0]), 0 * q[:, 0]]), atol=1e-12)


def test_jacobian_against_finite_differences(arm, states):
    q = states[0]
    J = arm.jacobian(q)
    assert J.shape == (len(q), 3, 3)
    h = 1e-6
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = h
        col = (arm.fk(q + dq) - arm.fk(q - dq)) / (2 * h)
        np.testing.assert_allclose(J[:, :, k], col, atol=1e-7, err_msg=f"column {k}")


def test_ee_velocity_is_J_qd(arm, states):
    q, qd, _ = states
    np.testing.assert_allclose(arm.ee_velocity(q, qd), np.einsum("nij,nj->ni", arm.jacobian(q), qd), atol=1e-14)


def test_jacobian_dot_and_ee_acceleration(arm, states):
    q, qd, qdd = states
    h = 1e-6
    Jd = arm.jacobian_dot(q, qd)
    np.testing.assert_allclose(Jd, (arm.jacobian(q + h * qd) - arm.jacobian(q - h * qd)) / (2 * h), atol=1e-7)
    # Ë = d/dt (J q̇) along q(t) = q + t q̇ + t²/2 q̈.
    v = lambda t: arm.ee_velocity(q + t * qd + t**2 / 2 * qdd, qd + t * qdd)  # noqa: E731
    np.testing.assert_allclose(arm.ee_acceleration(q, qd, qdd), (v(h) - v(-h)) / (2 * h), atol=1e-7)


def test_paper_path_is_fk_of_paper_inputs(arm):
    # docs/model.md §6.2, §9: the closed-form E(t) of paper §2.3 is the FK of the inputs.
    t = np.linspace(0.0, 10.0, 101)
    q, qd, qdd = hydroarm.paper.fk_inputs(t)
    np.testing.assert_allclose(arm.fk(q), hydroarm.paper.ik_path(t), atol=1e-9)
    np.testing.assert_allclose(q[0], Q0)
    np.testing.assert_allclose(qd, np.broadcast_to([np.pi / 18, 0.005, 0.02], (101, 3)))
    np.testing.assert_array_equal(qdd, 0.0)


def test_tool_pitch_is_the_arms_angle(arm, states):
    # The paper's tool is the arm F→E: its pitch is θ2 + θ5 (docs/model.md §2.7).
    q = states[0]
    z = arm.closure(q)
    wrap = lambda a: np.arctan2(np.sin(a), np.cos(a))  # noqa: E731
    np.testing.assert_allclose(wrap(arm.tool_pitch(q) - (z[:, 0] + z[:, 2])), 0.0, atol=1e-12)
    assert isinstance(arm.tool_pitch(q[0]), float)


def test_closure_defined_at_dead_point_but_rates_refused(arm):
    lo, hi = arm.assembly_domain[0]
    q = [0.0, hi, 0.1]  # loop 1 at the edge of its domain: a dead point
    arm.closure(q)
    arm.fk(q)
    with pytest.raises(hydroarm.DeadPointError):
        arm.jacobian(q)
    random_states(1)
