"""BASELINE, not part of hydroarm: the arm's inverse and forward dynamics in
plain numpy, written the way a Python user would write them from the paper
(My & Hoan 2019) and docs/model.md §6.2, for `benches/peers.py` to compare with.

It is the *matrix route* of paper eq. (22): close the loops (docs/model.md §3),
form the constraint Jacobian Φs and R = [I₃; −Φz⁻¹Φq] (np.linalg.solve on the
4×4 Φz), Ṙq̇ from Φ̇s ṡ, the 7×7 mass matrix M(s) of the bodies of docs/model.md §6.2,
C(s, ṡ)ṡ and g(s) from Lagrange's equations of the same bodies, and then

    τq = Rᵀ (M (R q̈ + Ṙ q̇) + C ṡ + g)            (inverse dynamics)
    M̄ q̈ = τq − Rᵀ(M Ṙ q̇ + C ṡ + g),  M̄ = RᵀMR    (forward dynamics)

Two versions of each: `inverse_dynamics(p, q, qd, qdd)` for one state (what a
user writes first), and `inverse_dynamics_batch(p, Q, QD, QDD)` vectorised
over a leading axis of N states (what a user writes for throughput). No
hydroarm code is used. Only the reference assembly mode; no dead-point
checks beyond what numpy's solve raises.

Body i is a rod: centre x_i(s) = Σ_k r_k(s) u(ψ_k(s)) in the arm plane (ρ, h),
rod angle φ_i(s) linear in s, mass m_i, J_i = m_i len_i²/12 about the
perpendicular axes and 0 about its own axis. With P = ∂x/∂s and p_φ = ∂φ/∂s,

    T_i = ½ m (ṡᵀPᵀPṡ + ρ² θ̇1²) + ½ J ((p_φ·ṡ)² + θ̇1² cos² φ),

so M(s) = Σ m PᵀP + J p_φ p_φᵀ + e₀e₀ᵀ (m ρ² + J cos² φ), and Lagrange's
equations give C ṡ = Σ [m Pᵀ(Ṗṡ) + e₀ İ θ̇1 − θ̇1² (m ρ P_ρ − J cos φ sin φ p_φ)]
with I = m ρ² + J cos² φ, and g(s) = Σ m g P_h.
"""

from __future__ import annotations

import numpy as np

# The paper's parameters (docs/model.md §6.2).
PAPER = dict(
    l1=0.7, l10=0.4, l11=0.3, l2=0.6, l21=0.4, l22=0.4, l23=0.2, l3=0.4, l4=0.4,
    l5=1.2, l51=0.8, l6=0.4, l7=0.4,
    m1=80.0, m2=60.0, m3=20.0, m4=10.0, m5=50.0, m6=20.0, m7=10.0, g=9.81,
)

# s = (θ1, d4, d7, θ2, θ3, θ5, θ6)
T1, D4, D7, T2, T3, T5, T6 = range(7)


def _e(*idx: int) -> np.ndarray:
    v = np.zeros(7)
    for i in idx:
        v[i] += 1.0
    return v


def bodies(p: dict) -> list:
    """The six moving bodies (2..7) of docs/model.md §6.2 as (m, J, terms, p_φ).

    terms: a list of (r0, r_stroke_index or None, ψ coefficients): the centre
    is a fixed offset (0, h0) plus Σ (r0 + s[idx]) u(ψ·s). The fixed offset
    does not move and is kept apart (B or A).
    """
    J = lambda m, l: m * l * l / 12.0  # noqa: E731
    return [
        # 2: boom, B + (l2/2) u(θ2)
        (p["m2"], J(p["m2"], p["l2"]), p["l1"], [(p["l2"] / 2, None, _e(T2))], _e(T2)),
        # 3: barrel 1, A + (l3/2) u(θ3)
        (p["m3"], J(p["m3"], p["l3"]), p["l10"], [(p["l3"] / 2, None, _e(T3))], _e(T3)),
        # 4: rod 1, A + (l3 + d4 − l4/2) u(θ3)
        (p["m4"], J(p["m4"], p["l4"]), p["l10"], [(p["l3"] - p["l4"] / 2, D4, _e(T3))], _e(T3)),
        # 5: arm, B + l2 u(θ2) + (l5/2) u(θ2+θ5)
        (p["m5"], J(p["m5"], p["l5"]), p["l1"],
         [(p["l2"], None, _e(T2)), (p["l5"] / 2, None, _e(T2, T5))], _e(T2, T5)),
        # 6: barrel 2, B + l23 u(θ2) + (l6/2) u(θ2+θ6)
        (p["m6"], J(p["m6"], p["l6"]), p["l1"],
         [(p["l23"], None, _e(T2)), (p["l6"] / 2, None, _e(T2, T6))], _e(T2, T6)),
        # 7: rod 2, B + l23 u(θ2) + (l6 + d7 − l7/2) u(θ2+θ6)
        (p["m7"], J(p["m7"], p["l7"]), p["l1"],
         [(p["l23"], None, _e(T2)), (p["l6"] - p["l7"] / 2, D7, _e(T2, T6))], _e(T2, T6)),
    ]


# ---------------------------------------------------------------- one state


def closure(p: dict, q: np.ndarray) -> np.ndarray:
    """z = (θ2, θ3, θ5, θ6) in the reference assembly mode (docs/model.md §3)."""
    L1, L2 = p["l3"] + q[1], p["l6"] + q[2]
    s2 = (L1**2 - p["l11"] ** 2 - p["l22"] ** 2) / (2 * p["l11"] * p["l22"])
    c2 = np.sqrt(1 - s2**2)
    c3, s3 = p["l22"] * c2 / L1, (p["l22"] * s2 + p["l11"]) / L1
    c5 = (L2**2 - p["l51"] ** 2 - p["l21"] ** 2) / (2 * p["l51"] * p["l21"])
    s5 = np.sqrt(1 - c5**2)
    c6, s6 = (p["l51"] * c5 + p["l21"]) / L2, p["l51"] * s5 / L2
    return np.array([np.arctan2(s2, c2), np.arctan2(s3, c3), np.arctan2(s5, c5), np.arctan2(s6, c6)])


def phi_s(p: dict, s: np.ndarray) -> np.ndarray:
    """Φs = ∂f/∂s (4×7) of paper eqs. (4), (6)."""
    d4, d7, t2, t3, t5, t6 = s[1:]
    L1, L2 = p["l3"] + d4, p["l6"] + d7
    J = np.zeros((4, 7))
    J[0, D4], J[0, T2], J[0, T3] = -np.cos(t3), -p["l22"] * np.sin(t2), L1 * np.sin(t3)
    J[1, D4], J[1, T2], J[1, T3] = -np.sin(t3), p["l22"] * np.cos(t2), -L1 * np.cos(t3)
    J[2, D7], J[2, T5], J[2, T6] = -np.cos(t6), -p["l51"] * np.sin(t5), L2 * np.sin(t6)
    J[3, D7], J[3, T5], J[3, T6] = -np.sin(t6), p["l51"] * np.cos(t5), -L2 * np.cos(t6)
    return J


def phi_s_dot_sd(p: dict, s: np.ndarray, sd: np.ndarray) -> np.ndarray:
    """Φ̇s ṡ (4)."""
    d4, d7, t2, t3, t5, t6 = s[1:]
    v4, v7, w2, w3, w5, w6 = sd[1:]
    L1, L2 = p["l3"] + d4, p["l6"] + d7
    return np.array([
        -p["l22"] * np.cos(t2) * w2**2 + 2 * v4 * np.sin(t3) * w3 + L1 * np.cos(t3) * w3**2,
        -p["l22"] * np.sin(t2) * w2**2 - 2 * v4 * np.cos(t3) * w3 + L1 * np.sin(t3) * w3**2,
        -p["l51"] * np.cos(t5) * w5**2 + 2 * v7 * np.sin(t6) * w6 + L2 * np.cos(t6) * w6**2,
        -p["l51"] * np.sin(t5) * w5**2 - 2 * v7 * np.cos(t6) * w6 + L2 * np.sin(t6) * w6**2,
    ])


def model_terms(p: dict, s: np.ndarray, sd: np.ndarray):
    """M(s) (7×7), C(s, ṡ)ṡ (7) and g(s) (7)."""
    M = np.zeros((7, 7))
    c = np.zeros(7)
    g = np.zeros(7)
    w1 = sd[T1]
    for m, J, h0, terms, pphi in bodies(p):
        x = np.array([0.0, h0])
        P = np.zeros((2, 7))
        Pd_sd = np.zeros(2)  # Ṗ ṡ
        for r0, ri, psi in terms:
            ang = psi @ s
            u = np.array([np.cos(ang), np.sin(ang)])
            n = np.array([-u[1], u[0]])
            r = r0 + (s[ri] if ri is not None else 0.0)
            rd = sd[ri] if ri is not None else 0.0
            psid = psi @ sd
            x += r * u
            P += r * np.outer(n, psi)
            if ri is not None:
                P[:, ri] += u
            Pd_sd += 2 * rd * psid * n - r * psid**2 * u
        phi = pphi @ s
        cp, sp = np.cos(phi), np.sin(phi)
        rho = x[0]
        M += m * P.T @ P + J * np.outer(pphi, pphi)
        M[T1, T1] += m * rho**2 + J * cp**2
        rho_d = P[0] @ sd
        c += m * P.T @ Pd_sd - w1**2 * (m * rho * P[0] - J * cp * sp * pphi)
        c[T1] += 2 * (m * rho * rho_d - J * cp * sp * (pphi @ sd)) * w1
        g += m * p["g"] * P[1]
    return M, c, g


def projection(p: dict, q: np.ndarray, qd: np.ndarray):
    """s, ṡ, R (7×3) and Ṙq̇ (7) at (q, q̇)."""
    s = np.concatenate([q, closure(p, q)])
    Phi = phi_s(p, s)
    R = np.vstack([np.eye(3), -np.linalg.solve(Phi[:, 3:], Phi[:, :3])])
    sd = R @ qd
    Rd_qd = np.concatenate([np.zeros(3), -np.linalg.solve(Phi[:, 3:], phi_s_dot_sd(p, s, sd))])
    return s, sd, R, Rd_qd


def inverse_dynamics(p: dict, q, qd, qdd) -> np.ndarray:
    """τq = (τ1, F4, F7) by paper eq. (22), one state."""
    q, qd, qdd = (np.asarray(a, dtype=float) for a in (q, qd, qdd))
    s, sd, R, Rd_qd = projection(p, q, qd)
    M, c, g = model_terms(p, s, sd)
    return R.T @ (M @ (R @ qdd + Rd_qd) + c + g)


def forward_dynamics(p: dict, q, qd, tau) -> np.ndarray:
    """q̈ from M̄ q̈ = τq − C̄q̇ − Ḡ, one state."""
    q, qd, tau = (np.asarray(a, dtype=float) for a in (q, qd, tau))
    s, sd, R, Rd_qd = projection(p, q, qd)
    M, c, g = model_terms(p, s, sd)
    return np.linalg.solve(R.T @ M @ R, tau - R.T @ (M @ Rd_qd + c + g))


# ------------------------------------------------------- batch of N states


def closure_batch(p: dict, Q: np.ndarray) -> np.ndarray:
    L1, L2 = p["l3"] + Q[:, 1], p["l6"] + Q[:, 2]
    s2 = (L1**2 - p["l11"] ** 2 - p["l22"] ** 2) / (2 * p["l11"] * p["l22"])
    c2 = np.sqrt(1 - s2**2)
    c3, s3 = p["l22"] * c2 / L1, (p["l22"] * s2 + p["l11"]) / L1
    c5 = (L2**2 - p["l51"] ** 2 - p["l21"] ** 2) / (2 * p["l51"] * p["l21"])
    s5 = np.sqrt(1 - c5**2)
    c6, s6 = (p["l51"] * c5 + p["l21"]) / L2, p["l51"] * s5 / L2
    return np.stack([np.arctan2(s2, c2), np.arctan2(s3, c3), np.arctan2(s5, c5), np.arctan2(s6, c6)], axis=1)


def phi_s_batch(p: dict, S: np.ndarray) -> np.ndarray:
    N = len(S)
    d4, d7, t2, t3, t5, t6 = S[:, 1:].T
    L1, L2 = p["l3"] + d4, p["l6"] + d7
    J = np.zeros((N, 4, 7))
    J[:, 0, D4], J[:, 0, T2], J[:, 0, T3] = -np.cos(t3), -p["l22"] * np.sin(t2), L1 * np.sin(t3)
    J[:, 1, D4], J[:, 1, T2], J[:, 1, T3] = -np.sin(t3), p["l22"] * np.cos(t2), -L1 * np.cos(t3)
    J[:, 2, D7], J[:, 2, T5], J[:, 2, T6] = -np.cos(t6), -p["l51"] * np.sin(t5), L2 * np.sin(t6)
    J[:, 3, D7], J[:, 3, T5], J[:, 3, T6] = -np.sin(t6), p["l51"] * np.cos(t5), -L2 * np.cos(t6)
    return J


def phi_s_dot_sd_batch(p: dict, S: np.ndarray, SD: np.ndarray) -> np.ndarray:
    d4, d7, t2, t3, t5, t6 = S[:, 1:].T
    v4, v7, w2, w3, w5, w6 = SD[:, 1:].T
    L1, L2 = p["l3"] + d4, p["l6"] + d7
    return np.stack([
        -p["l22"] * np.cos(t2) * w2**2 + 2 * v4 * np.sin(t3) * w3 + L1 * np.cos(t3) * w3**2,
        -p["l22"] * np.sin(t2) * w2**2 - 2 * v4 * np.cos(t3) * w3 + L1 * np.sin(t3) * w3**2,
        -p["l51"] * np.cos(t5) * w5**2 + 2 * v7 * np.sin(t6) * w6 + L2 * np.cos(t6) * w6**2,
        -p["l51"] * np.sin(t5) * w5**2 - 2 * v7 * np.cos(t6) * w6 + L2 * np.sin(t6) * w6**2,
    ], axis=1)


def model_terms_batch(p: dict, S: np.ndarray, SD: np.ndarray):
    N = len(S)
    M = np.zeros((N, 7, 7))
    c = np.zeros((N, 7))
    g = np.zeros((N, 7))
    w1 = SD[:, T1]
    for m, J, h0, terms, pphi in bodies(p):
        x = np.zeros((N, 2))
        x[:, 1] = h0
        P = np.zeros((N, 2, 7))
        Pd_sd = np.zeros((N, 2))
        for r0, ri, psi in terms:
            ang = S @ psi
            u = np.stack([np.cos(ang), np.sin(ang)], axis=1)
            n = np.stack([-u[:, 1], u[:, 0]], axis=1)
            r = r0 + (S[:, ri] if ri is not None else 0.0)
            rd = SD[:, ri] if ri is not None else 0.0
            psid = SD @ psi
            x += r[:, None] * u if ri is not None else r * u
            P += (r[:, None, None] if ri is not None else r) * n[:, :, None] * psi[None, None, :]
            if ri is not None:
                P[:, :, ri] += u
            Pd_sd += (2 * rd * psid)[:, None] * n - (r * psid**2)[:, None] * u
        phi = S @ pphi
        cp, sp = np.cos(phi), np.sin(phi)
        rho = x[:, 0]
        M += m * np.einsum("nki,nkj->nij", P, P) + J * np.outer(pphi, pphi)[None]
        M[:, T1, T1] += m * rho**2 + J * cp**2
        rho_d = np.einsum("ni,ni->n", P[:, 0], SD)
        c += m * np.einsum("nki,nk->ni", P, Pd_sd) - (w1**2)[:, None] * (
            m * rho[:, None] * P[:, 0] - (J * cp * sp)[:, None] * pphi[None]
        )
        c[:, T1] += 2 * (m * rho * rho_d - J * cp * sp * (SD @ pphi)) * w1
        g += m * p["g"] * P[:, 1]
    return M, c, g


def projection_batch(p: dict, Q: np.ndarray, QD: np.ndarray):
    N = len(Q)
    S = np.concatenate([Q, closure_batch(p, Q)], axis=1)
    Phi = phi_s_batch(p, S)
    R = np.zeros((N, 7, 3))
    R[:, :3, :] = np.eye(3)
    R[:, 3:, :] = -np.linalg.solve(Phi[:, :, 3:], Phi[:, :, :3])
    SD = np.einsum("nij,nj->ni", R, QD)
    Rd_qd = np.zeros((N, 7))
    Rd_qd[:, 3:] = -np.linalg.solve(Phi[:, :, 3:], phi_s_dot_sd_batch(p, S, SD)[:, :, None])[:, :, 0]
    return S, SD, R, Rd_qd


def inverse_dynamics_batch(p: dict, Q, QD, QDD) -> np.ndarray:
    """τq for N states (N×3 each), vectorised."""
    S, SD, R, Rd_qd = projection_batch(p, Q, QD)
    M, c, g = model_terms_batch(p, S, SD)
    sdd = np.einsum("nij,nj->ni", R, QDD) + Rd_qd
    return np.einsum("nij,ni->nj", R, np.einsum("nij,nj->ni", M, sdd) + c + g)


def forward_dynamics_batch(p: dict, Q, QD, TAU) -> np.ndarray:
    """q̈ for N states, vectorised."""
    S, SD, R, Rd_qd = projection_batch(p, Q, QD)
    M, c, g = model_terms_batch(p, S, SD)
    Mbar = np.einsum("nki,nkl,nlj->nij", R, M, R)
    bias = np.einsum("nij,ni->nj", R, np.einsum("nij,nj->ni", M, Rd_qd) + c + g)
    return np.linalg.solve(Mbar, (TAU - bias)[:, :, None])[:, :, 0]


if __name__ == "__main__":
    # docs/model.md §6.2 check value: holding forces at q = (0, 0.1, 0.1).
    print(inverse_dynamics(PAPER, [0, 0.1, 0.1], [0, 0, 0], [0, 0, 0]), "expected (0, 1194.2755, 1029.2349)")
