"""PEER, not part of hydroarm: the paper's arm (docs/model.md §6.2) as a Pinocchio
kinematic tree with the two loops cut at pins C and G, for `benches/peers.py`.

Needs Pinocchio (`pip install pin`). The tree, in the slewing frame (x = e_r,
z = up; an in-plane angle φ turns x towards z, i.e. about −y):

    universe ─ RZ θ1 ─ column (m1, no inertia about its axis)
      ├─ R(−y) θ2 at B ─ boom (m2)
      │    ├─ R(−y) θ5 at F ─ arm (m5)                    frame G_arm at l51
      │    └─ R(−y) θ6 at H ─ barrel 2 (m6) ─ P(x) d7 ─ rod 2 (m7)   frame G_cyl at l6
      │    frame C_boom at l22
      └─ R(−y) θ3 at A ─ barrel 1 (m3) ─ P(x) d4 ─ rod 1 (m4)   frame C_cyl at l3

Every rod has inertia diag(0, J, J), J = m len²/12, in a frame whose x is the
rod. Cutting the loops leaves C_boom − C_cyl = 0 and G_arm − G_cyl = 0 (two
in-plane rows each) as the closure constraints.

Inverse dynamics: z(q) in closed form (docs/model.md §3, plain `math`), the
constraint Jacobian Φ from Pinocchio's frame Jacobians, R = [I; −Φz⁻¹Φq],
the drift γ = Φ̇ṡ from its frame accelerations at s̈ = 0, s̈ = R q̈ − [0; Φz⁻¹γ],
then τq = Rᵀ rnea(s, ṡ, s̈). Forward dynamics, two ways: (1) M̄ = Rᵀ crba(s) R
and the bias Rᵀ rnea(s, ṡ, Ṙq̇), solved with numpy; (2) Pinocchio's own
constraint dynamics: `constraintDynamics` on the cut tree with the two loops
as 3-D point constraints (`RigidConstraintModel`, CONTACT_3D, between the
frames above), τ = (τ1, F4, F7) on the active joints and ṡ = R q̇. Each 3-D
constraint has one identically-zero (out-of-plane) row; the proximal solver
copes with that (`PROX_ITER` iterations; the agreement check of peers.py
verifies the result to 1e-9).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

# Proximal iterations of `constraintDynamics` (it reached 1e-15 agreement
# with 2 on the paper's arm; the count is fixed, not adaptive, at this mu).
PROX_ITER = 3


def loop_constraints(model, cut_frames, prox_iter):
    """Loop constraints for ``constraintDynamics``, one 3D contact per cut
    (a pair of frame ids that must meet): (constraint models, their datas,
    the Data they are initialised on, the proximal settings of prox_iter
    iterations)."""
    cmodels = pin.StdVec_RigidConstraintModel()
    for fa, fb in cut_frames:
        fra, frb = model.frames[fa], model.frames[fb]
        cmodels.append(pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D, model, fra.parentJoint, fra.placement, frb.parentJoint, frb.placement,
            pin.ReferenceFrame.LOCAL))
    cdatas = pin.StdVec_RigidConstraintData()
    for c in cmodels:
        cdatas.append(c.createData())
    cdata = model.createData()
    pin.initConstraintDynamics(model, cdata, cmodels, cdatas)
    return cmodels, cdatas, cdata, pin.ProximalSettings(1e-14, 1e-10, prox_iter)


class PinArm:
    def __init__(self, p: dict):
        self.p = p
        model = pin.Model()
        model.gravity.linear = np.array([0.0, 0.0, -p["g"]])
        ax = np.array([0.0, -1.0, 0.0])
        rod = lambda m, l, com: pin.Inertia(m, np.array([com, 0, 0]), np.diag([0.0, m * l * l / 12, m * l * l / 12]))  # noqa: E731
        X = lambda x, z: pin.SE3(np.eye(3), np.array([x, 0.0, z]))  # noqa: E731
        j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "theta1")
        model.appendBodyToJoint(j1, pin.Inertia(p["m1"], np.array([0, 0, p["l1"] / 2]), np.zeros((3, 3))), pin.SE3.Identity())
        j2 = model.addJoint(j1, pin.JointModelRevoluteUnaligned(ax), X(0, p["l1"]), "theta2")
        model.appendBodyToJoint(j2, rod(p["m2"], p["l2"], p["l2"] / 2), pin.SE3.Identity())
        j5 = model.addJoint(j2, pin.JointModelRevoluteUnaligned(ax), X(p["l2"], 0), "theta5")
        model.appendBodyToJoint(j5, rod(p["m5"], p["l5"], p["l5"] / 2), pin.SE3.Identity())
        j6 = model.addJoint(j2, pin.JointModelRevoluteUnaligned(ax), X(p["l23"], 0), "theta6")
        model.appendBodyToJoint(j6, rod(p["m6"], p["l6"], p["l6"] / 2), pin.SE3.Identity())
        j7 = model.addJoint(j6, pin.JointModelPX(), pin.SE3.Identity(), "d7")
        model.appendBodyToJoint(j7, rod(p["m7"], p["l7"], p["l6"] - p["l7"] / 2), pin.SE3.Identity())
        j3 = model.addJoint(j1, pin.JointModelRevoluteUnaligned(ax), X(0, p["l10"]), "theta3")
        model.appendBodyToJoint(j3, rod(p["m3"], p["l3"], p["l3"] / 2), pin.SE3.Identity())
        j4 = model.addJoint(j3, pin.JointModelPX(), pin.SE3.Identity(), "d4")
        model.appendBodyToJoint(j4, rod(p["m4"], p["l4"], p["l3"] - p["l4"] / 2), pin.SE3.Identity())
        frame = lambda name, j, x: model.addFrame(pin.Frame(name, j, X(x, 0), pin.FrameType.OP_FRAME))  # noqa: E731
        self.fC = (frame("C_boom", j2, p["l22"]), frame("C_cyl", j4, p["l3"]))
        self.fG = (frame("G_arm", j5, p["l51"]), frame("G_cyl", j7, p["l6"]))
        self.model = model
        self.data = model.createData()
        self.cmodels, self.cdatas, self.cdata, self.prox = loop_constraints(model, (self.fC, self.fG), PROX_ITER)
        # s index of each Pinocchio coordinate (all joints are 1-dof, nq = nv).
        names = {"theta1": 0, "d4": 1, "d7": 2, "theta2": 3, "theta3": 4, "theta5": 5, "theta6": 6}
        order = [None] * model.nv
        for jid in range(1, model.njoints):
            order[model.joints[jid].idx_v] = names[model.names[jid]]
        # v_pin = s[pin_to_s]; s = v_pin[s_to_pin].
        self.pin_to_s = np.array(order)
        self.s_to_pin = np.argsort(self.pin_to_s)

    def closure(self, q) -> np.ndarray:
        p = self.p
        L1, L2 = p["l3"] + q[1], p["l6"] + q[2]
        s2 = (L1 * L1 - p["l11"] ** 2 - p["l22"] ** 2) / (2 * p["l11"] * p["l22"])
        c2 = math.sqrt(1 - s2 * s2)
        c5 = (L2 * L2 - p["l51"] ** 2 - p["l21"] ** 2) / (2 * p["l51"] * p["l21"])
        s5 = math.sqrt(1 - c5 * c5)
        return np.array([
            q[0], q[1], q[2],
            math.atan2(s2, c2), math.atan2(p["l22"] * s2 + p["l11"], p["l22"] * c2),
            math.atan2(s5, c5), math.atan2(p["l51"] * s5, p["l51"] * c5 + p["l21"]),
        ])

    def _constraints(self, s_pin, v_pin):
        """Φ (4×7, pin order) and the drift γ = Φ̇ v (4) at (s, v)."""
        m, d = self.model, self.data
        pin.forwardKinematics(m, d, s_pin, v_pin, np.zeros(m.nv))
        pin.computeJointJacobians(m, d, s_pin)
        pin.updateFramePlacements(m, d)
        th1 = s_pin[self.s_to_pin[0]]
        c1, s1 = math.cos(th1), math.sin(th1)
        rows = np.array([[c1, s1, 0.0], [0.0, 0.0, 1.0]])  # e_r and z: the arm plane
        LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        Phi = np.empty((4, m.nv))
        gam = np.empty(4)
        for k, (fa, fb) in enumerate((self.fC, self.fG)):
            Ja = pin.getFrameJacobian(m, d, fa, LWA)[:3]
            Jb = pin.getFrameJacobian(m, d, fb, LWA)[:3]
            Phi[2 * k: 2 * k + 2] = rows @ (Ja - Jb)
            aa = pin.getFrameClassicalAcceleration(m, d, fa, LWA).linear
            ab = pin.getFrameClassicalAcceleration(m, d, fb, LWA).linear
            gam[2 * k: 2 * k + 2] = rows @ (aa - ab)
        return Phi, gam

    def _projection(self, q, qd):
        s = self.closure(q)
        s_pin = s[self.pin_to_s]
        # First pass at ṡ = 0 for Φ; then ṡ = R q̇ and the drift at ṡ.
        Phi, _ = self._constraints(s_pin, np.zeros(self.model.nv))
        Phi_s = Phi[:, self.s_to_pin]  # columns in s order
        Phiz = Phi_s[:, 3:]
        R = np.vstack([np.eye(3), -np.linalg.solve(Phiz, Phi_s[:, :3])])
        sd = R @ qd
        v_pin = sd[self.pin_to_s]
        _, gam = self._constraints(s_pin, v_pin)
        Rd_qd = np.concatenate([np.zeros(3), -np.linalg.solve(Phiz, gam)])
        return s_pin, v_pin, R, Rd_qd

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        q, qd, qdd = (np.asarray(a, dtype=float) for a in (q, qd, qdd))
        s_pin, v_pin, R, Rd_qd = self._projection(q, qd)
        sdd = R @ qdd + Rd_qd
        tau_pin = pin.rnea(self.model, self.data, s_pin, v_pin, sdd[self.pin_to_s])
        return R.T @ tau_pin[self.s_to_pin]

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        q, qd, tau = (np.asarray(a, dtype=float) for a in (q, qd, tau))
        s_pin, v_pin, R, Rd_qd = self._projection(q, qd)
        bias = pin.rnea(self.model, self.data, s_pin, v_pin, Rd_qd[self.pin_to_s])[self.s_to_pin]
        Mp = pin.crba(self.model, self.data, s_pin)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        M = Mp[np.ix_(self.s_to_pin, self.s_to_pin)]
        return np.linalg.solve(R.T @ M @ R, tau - R.T @ bias)

    def forward_dynamics_constrained(self, q, qd, tau) -> np.ndarray:
        """q̈ by Pinocchio's constraintDynamics on the cut tree."""
        q, qd, tau = (np.asarray(a, dtype=float) for a in (q, qd, tau))
        s = self.closure(q)
        s_pin = s[self.pin_to_s]
        Phi, _ = self._constraints(s_pin, np.zeros(self.model.nv))
        Phi_s = Phi[:, self.s_to_pin]
        R = np.vstack([np.eye(3), -np.linalg.solve(Phi_s[:, 3:], Phi_s[:, :3])])
        tau_s = np.zeros(7)
        tau_s[:3] = tau
        ddq = pin.constraintDynamics(self.model, self.cdata, s_pin, (R @ qd)[self.pin_to_s], tau_s[self.pin_to_s],
                                     self.cmodels, self.cdatas, self.prox)
        return ddq[self.s_to_pin][:3]
