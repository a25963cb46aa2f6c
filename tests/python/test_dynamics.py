"""Dynamics against the check values of docs/model.md §6.2 and an independent numpy
Lagrangian (tests/python/reference.py)."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
import reference as ref
from conftest import Q0

HOLDING = [0.0, 1194.2755, 1029.2349]


def test_holding_forces(arm):
    zero = np.zeros(3)
    tau = arm.inverse_dynamics(Q0, zero, zero)
    assert tau.shape == (3,)
    np.testing.assert_allclose(tau, HOLDING, atol=1e-4)
    np.testing.assert_allclose(arm.gravity(Q0), tau, atol=1e-9)


def test_paper_forces_cannot_hold_the_arm(arm):
    # docs/model.md §6.2, §9: q̈(0) ≈ (0, −1.243, −2.123) under the paper's forces.
    q0, qd0 = hydroarm.paper.fd_initial_state()
    qdd = arm.forward_dynamics(q0, qd0, hydroarm.paper.forces(0.0))
    np.testing.assert_allclose(qdd, [0.0, -1.243, -2.123], atol=1e-3)


def test_mass_matrix_against_numpy_kinetic_energy(arm, params, states):
    q = states[0]
    M = arm.mass_matrix(q)
    assert M.shape == (len(q), 3, 3)
    np.testing.assert_allclose(M, np.swapaxes(M, 1, 2), atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    for i in range(4):
        np.testing.assert_allclose(M[i], ref.mass_matrix(params, q[i]), rtol=1e-7, atol=1e-7)


def test_energy_against_numpy(arm, params, states):
    q, qd, _ = states
    e = arm.energy(q, qd)
    assert set(e) == {"kinetic", "potential", "total"}
    np.testing.assert_allclose(e["potential"], ref.potential(params, q), rtol=1e-12)
    np.testing.assert_allclose(e["kinetic"], ref.kinetic(params, q, qd), rtol=1e-6)
    np.testing.assert_allclose(e["kinetic"], 0.5 * np.einsum("ni,nij,nj->n", qd, arm.mass_matrix(q), qd), rtol=1e-12)
    np.testing.assert_allclose(e["total"], e["kinetic"] + e["potential"], rtol=1e-15)
    one = arm.energy(q[0], qd[0])
    assert isinstance(one["total"], float)


def test_gravity_is_gradient_of_potential(arm, params, states):
    q = states[0]
    h = 1e-6
    grad = np.column_stack(
        [(ref.potential(params, q + h * e) - ref.potential(params, q - h * e)) / (2 * h) for e in np.eye(3)]
    )
    np.testing.assert_allclose(arm.gravity(q), grad, rtol=1e-6, atol=1e-6)


def test_inverse_dynamics_against_numpy_lagrange(arm, params, states):
    q, qd, qdd = states
    tau = arm.inverse_dynamics(q, qd, qdd)
    for i in range(3):
        np.testing.assert_allclose(tau[i], ref.inverse_dynamics(params, q[i], qd[i], qdd[i]), rtol=1e-6, atol=1e-5)


def test_inverse_dynamics_is_mass_coriolis_gravity(arm, states):
    q, qd, qdd = states
    tau = arm.inverse_dynamics(q, qd, qdd)
    split = np.einsum("nij,nj->ni", arm.mass_matrix(q), qdd) + arm.coriolis(q, qd) + arm.gravity(q)
    np.testing.assert_allclose(tau, split, rtol=1e-10, atol=1e-8)


def test_power_balance(arm, states):
    # d/dt (T + Π) = τ · q̇ along q(t) = q + t q̇ + t²/2 q̈.
    q, qd, qdd = states
    h = 1e-5
    E = lambda t: arm.energy(q + t * qd + t**2 / 2 * qdd, qd + t * qdd)["total"]  # noqa: E731
    tau = arm.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose((E(h) - E(-h)) / (2 * h), np.sum(tau * qd, axis=1), rtol=1e-6, atol=1e-6)


def test_forward_inverse_round_trip(arm, states):
    q, qd, qdd = states
    tau = arm.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(arm.forward_dynamics(q, qd, tau), qdd, rtol=1e-9, atol=1e-9)
    back = arm.inverse_dynamics(q, qd, arm.forward_dynamics(q, qd, -tau))
    np.testing.assert_allclose(back, -tau, rtol=1e-9, atol=1e-7)


def test_pin_forces_of_massless_cylinders_are_axial(states):
    # A massless cylinder is a two-force member: it pushes on its upper pin
    # along its own axis with its own force F4 (F7).
    arm = hydroarm.paper.arm(m3=0.0, m4=0.0, m6=0.0, m7=0.0)
    q, qd, qdd = states
    tau = arm.inverse_dynamics(q, qd, qdd)
    pins = arm.pin_forces(q, qd, qdd)
    pts = arm.points(q)
    unit = lambda a, b: (pts[b] - pts[a]) / np.linalg.norm(pts[b] - pts[a], axis=1, keepdims=True)  # noqa: E731
    np.testing.assert_allclose(pins["C"], tau[:, 1:2] * unit("A", "C"), rtol=1e-9, atol=1e-8)
    np.testing.assert_allclose(pins["G"], tau[:, 2:3] * unit("H", "G"), rtol=1e-9, atol=1e-8)


def test_constraint_forces_are_pin_forces(arm, states):
    # docs/model.md §5.5: (λ1, λ2) is, up to sign, the force at C in (ρ, h) axes;
    # (λ3, λ4) the force at G in the boom's (along, across) axes.
    q, qd, qdd = states
    lam = arm.constraint_forces(q, qd, qdd)
    assert lam.shape == (len(q), 4)
    pins = arm.pin_forces(q, qd, qdd)
    c1, s1 = np.cos(q[:, 0]), np.sin(q[:, 0])
    t2 = arm.closure(q)[:, 0]
    rho = lambda v: v[:, 0] * c1 + v[:, 1] * s1  # noqa: E731
    np.testing.assert_allclose(np.column_stack([rho(pins["C"]), pins["C"][:, 2]]), -lam[:, :2], rtol=1e-12, atol=1e-9)
    fg = np.column_stack([rho(pins["G"]), pins["G"][:, 2]])
    along = fg[:, 0] * np.cos(t2) + fg[:, 1] * np.sin(t2)
    across = -fg[:, 0] * np.sin(t2) + fg[:, 1] * np.cos(t2)
    np.testing.assert_allclose(np.column_stack([along, across]), -lam[:, 2:], rtol=1e-12, atol=1e-9)


def test_massless_cylinders_case(states):
    # The paper's first inverse-dynamics case differs from the second only by
    # the cylinders' masses.
    a0 = hydroarm.paper.arm(m3=0.0, m4=0.0, m6=0.0, m7=0.0)
    q, qd, qdd = states
    assert not np.allclose(a0.inverse_dynamics(q, qd, qdd), hydroarm.Arm().inverse_dynamics(q, qd, qdd))


@pytest.mark.parametrize("g", [0.0, 9.80665])
def test_gravity_scales_with_g(g):
    arm = hydroarm.paper.arm(g=g)
    np.testing.assert_allclose(arm.gravity(Q0), np.array(HOLDING) * g / 9.81, atol=1e-4)
