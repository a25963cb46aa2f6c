"""PEER, not part of hydroarm: an arm of hydroarm's class (docs/model.md §2)
as a Pinocchio kinematic tree built from its description dict alone, for
`benches/peers.py --arm compact-excavator`.

Needs Pinocchio (`pip install pin`). Nothing of hydroarm's model code is used:
only the description (``hydroarm.Arm.preset(name).description``, the
structure of the preset's TOML file), with the defaults of docs/model.md
§2.2-§2.4 filled in here. hydroarm's results are compared with this model's
by `check_agreement` (and `peers.py`), never fed into it.

The tree. The world's z is up; the slew joint (if the arm slews) turns about
it. Every frame of the arm plane is a Pinocchio frame with x, y in the plane
(x = the plane's ρ direction for the base) and z = the plane's normal
n = e_r × z (so an in-plane angle that grows is a positive turn about the
frame's z, docs/model.md §1.1): the base frame is the slew frame turned by
+90° about its x axis and moved to `base.origin`; every in-plane joint below
is a revolute about its frame's z (`JointModelRZ`):

    universe ─ RZ slew ─ base (its point frames)
      for each link k, its joint at its pivot on link k−1:
      ├─ RZ θ_k ─ link k (its point frames; the payload at the tool point)
      ├─ RZ ψ'_k at the barrel pin P (on whichever link carries it) ─ barrel
      │    └─ PX d_k (frame at ℓ0 along the barrel) ─ rod (its body turned
      │         half round: the rod frame's x points back to P)
      └─ four-bar: RZ ρ_k at the rocker pivot J ─ rocker, with the point H
           at (ℓ_r, 0); and the coupler hangs from link k:
           RZ β_k at the coupler pin K on link k ─ coupler, frame at K with
           x towards H (its body, given in the coupler frame at H with x
           towards K, is placed at (ℓ_c, 0) turned half round)

Each loop is cut at one pin per closed chain, so that Φz is square: a direct
loop at the rod pin X (X on link k = the rod's end), a four-bar at the
linkage pin H twice (H on the rocker = the rod's end, H on the rocker = the
coupler's end). (hydroarm's own check route cuts a four-bar at H and at K,
with the coupler on the rocker; this tree is deliberately another one.) Each
cut gives its two in-plane rows (e_r and z) of the gap between the two
points, as 3-D world vectors from Pinocchio's frame placements.

Bodies (docs/model.md §2.4) become rigid bodies of the 3-D tree with the
inertia tensor, about the centre of mass in the body's axes (x, y in the
plane, z across it), [[xx, xy, 0], [xy, yy, 0], [0, 0, zz]] (xy is the
tensor entry, −∫xy dm), the three ways of giving a body (slender rod, com
with optional inertia, nothing) with their defaults; the payload is one more
rigid body at the tool point (mass, inertia about it in the last link's
axes) appended to the last link's joint, so Pinocchio does the merging.

The closure is this module's own: a geometric first guess (each triangle
solved as the intersection of two circles on the side the description's
mode names: `left` is the counter-clockwise side of the line O → P), then
Newton-Raphson on the tree's cut residuals f(s) with Φz from Pinocchio's
frame Jacobians until |f|∞ ≤ 1e-14 m per metre of arm (`NEWTON_TOL`; the
guess is already there to rounding, so Newton costs one evaluation of f and
Φ, which the dynamics need anyway), and (in the check) a test that the
converged tree is on the configured side of every triangle.

Joint order. Pinocchio's `crba` and `constraintDynamics` take every joint's
subtree to be contiguous in the joint order, so the tree is first built as
nodes and then added depth first (added in description order, the coupler
hanging from the bucket would split the bucket's subtree, and `crba`
returned a wrong mass matrix: M̄_33 off by the rocker's 8 kg, while `rnea`,
which needs only the parent of each joint, was right).

Dynamics, as `pin_model.py` does for the paper's arm: Φ = the cut rows of
the frame Jacobians (LOCAL_WORLD_ALIGNED), R = [I; −Φz⁻¹Φq] on the active
coordinates (slew, strokes), the drift γ = Φ̇ṡ from the frames' classical
accelerations at s̈ = 0, s̈ = R q̈ + [0; −Φz⁻¹γ];
inverse dynamics τq = Rᵀ rnea(s, ṡ, s̈); forward dynamics (1) from
M̄ = Rᵀ crba(s) R and the bias Rᵀ rnea(s, ṡ, Ṙq̇) solved with numpy, (2) by
Pinocchio's `constraintDynamics` on the cut tree with the cuts as 3-D point
constraints (CONTACT_3D; each has one identically-zero row across the
plane, which the proximal solver copes with).

The `*_fast` methods compute the same with fewer Python → C++ calls
(Pinocchio's constraint models for Φ and the residual, Φz inverted once);
both sets are checked against hydroarm, and `peers.py` times both.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Dict, Optional, Tuple

import numpy as np
import pinocchio as pin

from arm_states import random_states, rel, rel_components
from pin_model import loop_constraints

# Proximal iterations of `constraintDynamics` (a fixed count; on the
# excavator 1 iteration left 8e-6, 2 or more 1.2e-12 relative to hydroarm;
# `check_agreement` verifies the result to 1e-9 whatever the arm).
PROX_ITER = 3
# Newton on the cut residuals: converged at |f|∞ ≤ NEWTON_TOL times the
# arm's size (m; at least 1 m): a few ulps of the pins' coordinates.
NEWTON_TOL = 1e-14
NEWTON_MAX = 8

# The base frame in the slew frame: x = e_r, y = up, z = n = e_r × up.
_R_PLANE = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _X(x: float, y: float, angle: float = 0.0) -> pin.SE3:
    """An in-plane placement: origin (x, y), turned by `angle` about z."""
    return pin.SE3(_rz(angle), np.array([x, y, 0.0]))


def _tensor(inertia: Optional[Dict[str, float]]) -> np.ndarray:
    """docs/model.md §2.4: zz required, xx = 0, yy = zz, xy = 0 by default."""
    if inertia is None:
        return np.zeros((3, 3))
    zz = float(inertia["zz"])
    xx = float(inertia.get("xx", 0.0))
    yy = float(inertia.get("yy", zz))
    xy = float(inertia.get("xy", 0.0))
    return np.array([[xx, xy, 0.0], [xy, yy, 0.0], [0.0, 0.0, zz]])


def body_inertia(spec: Optional[Dict[str, Any]]) -> Optional[pin.Inertia]:
    """A body of docs/model.md §2.4 in its own frame, or None if massless."""
    if not spec:
        return None
    m = float(spec.get("mass", 0.0))
    if "length" in spec:
        ln = float(spec["length"])
        j = m * ln * ln / 12.0
        return pin.Inertia(m, np.array([ln / 2.0, 0.0, 0.0]), np.diag([0.0, j, j]))
    if "com" in spec:
        c = spec["com"]
        return pin.Inertia(m, np.array([float(c[0]), float(c[1]), 0.0]), _tensor(spec.get("inertia")))
    if "inertia" in spec:
        return pin.Inertia(0.0, np.zeros(3), _tensor(spec["inertia"]))
    if m != 0.0:
        raise ValueError(f"body {spec!r}: a mass needs a length or a com")
    return None


def _wrap(a: float) -> float:
    """Into (−π, π]."""
    r = math.remainder(a, 2.0 * math.pi)
    return math.pi if r == -math.pi else r


def _circle_point(O, P, a: float, L: float, sigma: float, what: str) -> Tuple[float, float]:
    """The point X with |X − O| = a and |X − P| = L on side `sigma` (+1: the
    counter-clockwise side) of the line O → P (plane coordinates, floats)."""
    wx, wy = P[0] - O[0], P[1] - O[1]
    b = math.hypot(wx, wy)
    ux, uy = wx / b, wy / b
    t = (a * a + b * b - L * L) / (2.0 * b)
    h2 = a * a - t * t
    if h2 < 0.0:
        raise ValueError(f"{what}: the loop does not close (a = {a}, b = {b}, L = {L})")
    h = sigma * math.sqrt(h2)
    return O[0] + t * ux - h * uy, O[1] + t * uy + h * ux


def _angle_to(A, B) -> float:
    """Direction of B − A."""
    return math.atan2(B[1] - A[1], B[0] - A[0])


class PinDescriptionArm:
    """The arm of a hydroarm description (dict) as a Pinocchio cut tree."""

    def __init__(self, desc: Dict[str, Any]):
        self.desc = desc
        g = float(desc.get("g", 9.81))
        self.slews = desc.get("slew") is not None
        base = desc["base"]
        o = base.get("origin", [0.0, 0.0])
        self.base_origin = np.array([float(o[0]), float(o[1])])
        base_place = pin.SE3(_R_PLANE, np.array([self.base_origin[0], 0.0, self.base_origin[1]]))

        # First the tree as nodes (one per joint; None is the universe), then
        # the joints added depth first: Pinocchio's crba and
        # constraintDynamics take every joint's subtree to be contiguous in
        # the joint order.
        nodes: Dict[str, Dict[str, Any]] = {}

        def node(name, parent, joint, place):
            nodes[name] = {"parent": parent, "joint": joint, "place": place, "bodies": [], "order": len(nodes)}
            return name

        def add_body(nd, inertia, place=None):
            if inertia is not None:
                nodes[nd]["bodies"].append((inertia, place or pin.SE3.Identity()))

        frames = []  # (frame name, node, placement)
        if self.slews:
            jb = node(desc["slew"].get("name", "slew"), None, pin.JointModelRZ(), pin.SE3.Identity())
            add_body(jb, body_inertia(base), base_place)
        else:
            jb = None  # a fixed base: the plane is the world's x-z plane and nothing of the base moves
        # Every named point: (owner, local (x, y)); owner "base", ("link", k) or ("rocker", k).
        self.points: Dict[str, Tuple[Any, np.ndarray]] = {}
        owner_frame: Dict[Any, Tuple[Optional[str], pin.SE3]] = {"base": (jb, base_place)}
        for name, p in base.get("points", {}).items():
            self.points[name] = ("base", np.array(p, dtype=float))

        def point_frame(name: str):
            owner, p = self.points[name]
            nd, place = owner_frame[owner]
            return nd, place * _X(p[0], p[1])

        def frame(name, nd, place):
            frames.append((name, nd, place))
            return name

        self.links = []  # per link: what the closure and the cuts need (node names)
        cuts = []  # (frame a, frame b, label)
        active = [jb] if self.slews else []
        for k, ln in enumerate(desc["links"]):
            lk: Dict[str, Any] = {"name": ln["name"], "parent": "base" if k == 0 else ("link", k - 1),
                                  "pivot": ln["pivot"]}
            pn, pplace = point_frame(ln["pivot"])
            lk["joint"] = jl = node(ln["name"], pn, pin.JointModelRZ(), pplace)
            owner_frame[("link", k)] = (jl, pin.SE3.Identity())
            add_body(jl, body_inertia(ln))
            for name, p in ln.get("points", {}).items():
                self.points[name] = (("link", k), np.array(p, dtype=float))
            cyl = ln["cylinder"]
            lk["l0"] = float(cyl["closed_length"])
            lk["from"] = cyl["from"]
            cn, cplace = point_frame(cyl["from"])
            lk["barrel_joint"] = jbar = node(cyl["name"] + "_barrel", cn, pin.JointModelRZ(), cplace)
            lk["barrel_owner"] = self.points[cyl["from"]][0]
            add_body(jbar, body_inertia(cyl.get("barrel")))
            # The stroke d slides the rod's frame out from ℓ0 along the barrel's x.
            lk["rod_joint"] = jrod = node(cyl.get("coordinate", cyl["name"]), jbar, pin.JointModelPX(),
                                          _X(lk["l0"], 0.0))
            active.append(jrod)
            add_body(jrod, body_inertia(cyl.get("rod")), _X(0.0, 0.0, math.pi))
            lk["rod_end"] = rod_end = frame(cyl["name"] + "_rod_end", jrod, pin.SE3.Identity())
            lnk = ln.get("linkage")
            lk["linkage"] = lnk is not None
            if lnk is None:
                lk["to"] = cyl["to"]
                lk["mode"] = 1.0 if cyl["mode"] == "left" else -1.0
                cuts.append((frame(cyl["to"] + "_on_" + ln["name"], *point_frame(cyl["to"])), rod_end, cyl["name"]))
            else:
                lr, lc = float(lnk["rocker_length"]), float(lnk["coupler_length"])
                lk.update(rocker_pivot=lnk["rocker_pivot"], coupler_pin=lnk["coupler_pin"], lr=lr, lc=lc,
                          rocker_mode=1.0 if lnk["rocker_mode"] == "left" else -1.0,
                          coupler_mode=1.0 if lnk["coupler_mode"] == "left" else -1.0)
                rn, rplace = point_frame(lnk["rocker_pivot"])
                lk["rocker_joint"] = jrk = node(lnk["name"] + "_rocker", rn, pin.JointModelRZ(), rplace)
                owner_frame[("rocker", k)] = (jrk, pin.SE3.Identity())
                self.points[lnk["pin"]] = (("rocker", k), np.array([lr, 0.0]))
                add_body(jrk, body_inertia(lnk.get("rocker")))
                kn, kplace = point_frame(lnk["coupler_pin"])
                lk["coupler_joint"] = jc = node(lnk["name"] + "_coupler", kn, pin.JointModelRZ(), kplace)
                add_body(jc, body_inertia(lnk.get("coupler")), _X(lc, 0.0, math.pi))
                h_rocker = frame(lnk["pin"] + "_on_rocker", jrk, _X(lr, 0.0))
                h_coupler = frame(lnk["pin"] + "_on_coupler", jc, _X(lc, 0.0))
                cuts.append((h_rocker, rod_end, cyl["name"]))
                cuts.append((h_rocker, h_coupler, lnk["name"] + "_coupler"))
            self.links.append(lk)
        pay = desc.get("payload")
        if pay and (float(pay.get("mass", 0.0)) != 0.0 or pay.get("inertia")):
            tn, tplace = point_frame(desc["tool"])
            add_body(tn, pin.Inertia(float(pay.get("mass", 0.0)), np.zeros(3), _tensor(pay.get("inertia"))), tplace)
        frame("tool", *point_frame(desc["tool"]))

        model = pin.Model()
        model.gravity.linear = np.array([0.0, 0.0, -g])
        jid: Dict[Optional[str], int] = {None: 0}
        children: Dict[Optional[str], list] = {}
        for name, nd in nodes.items():
            children.setdefault(nd["parent"], []).append(name)
        stack = list(reversed(children.get(None, [])))
        while stack:  # depth first, children in the order they were made
            name = stack.pop()
            nd = nodes[name]
            j = model.addJoint(jid[nd["parent"]], nd["joint"], nd["place"], name)
            jid[name] = j
            for inertia, place in nd["bodies"]:
                model.appendBodyToJoint(j, inertia, place)
            stack.extend(reversed(children.get(name, [])))
        fid = {name: model.addFrame(pin.Frame(name, jid[nd], place, pin.FrameType.OP_FRAME))
               for name, nd, place in frames}
        for lk in self.links:
            for key in ("joint", "barrel_joint", "rod_joint", "rocker_joint", "coupler_joint"):
                if key in lk:
                    lk[key] = jid[lk[key]]
            lk["rod_end"] = fid[lk["rod_end"]]
            for key in ("joint", "barrel_joint", "rod_joint", "rocker_joint", "coupler_joint"):
                if key in lk:  # the velocity index of each joint, for the closure's guess
                    lk["iv_" + key.replace("_joint", "")] = model.joints[lk[key]].idx_v
            # The moving pin in link k's frame (the rod pin, or the coupler pin K): |x| and its angle.
            x = self.points[lk["coupler_pin"] if lk["linkage"] else lk["to"]][1]
            lk.update(a=math.hypot(x[0], x[1]), x_angle=math.atan2(x[1], x[0]))
        self._base_pose = (float(self.base_origin[0]), float(self.base_origin[1]), 0.0)
        self.tool_frame = fid["tool"]
        self.model = model
        self.data = model.createData()
        self.cuts = [(fid[a], fid[b], label) for a, b, label in cuts]
        self.cut_frames = [(a, b) for a, b, _ in self.cuts]
        self.active_joints = [jid[a] for a in active]
        nv = model.nv
        assert model.nq == nv, "every joint is one-dof"
        self.act = np.array([model.joints[j].idx_v for j in self.active_joints])
        self.dep = np.array([i for i in range(nv) if i not in set(self.act.tolist())])
        self.n = len(self.act)
        self._iv_slew = int(self.act[0]) if self.slews else None
        size = float(np.hypot(*self.base_origin)) + sum(
            max([0.0] + [float(np.hypot(*p)) for p in ln.get("points", {}).values()]) for ln in desc["links"])
        self._tol = NEWTON_TOL * max(1.0, size)
        self._rows_fast = np.array([3 * k + i for k in range(len(cuts)) for i in (0, 1)])
        self._zero_nv = np.zeros(nv)
        self._LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        assert len(self.dep) == 2 * len(cuts), "one pair of rows per cut: Φz square"
        # Loop constraints for constraintDynamics (its own Data).
        self.cmodels, self.cdatas, self.cdata, self.prox = loop_constraints(model, self.cut_frames, PROX_ITER)
        # The same constraint models and datas as a Python list: indexing a
        # StdVec from Python costs microseconds per element.
        self._constraints = list(zip(self.cmodels, self.cdatas))

    # ------------------------------------------------------------------
    # Closure

    def _guess(self, q) -> np.ndarray:
        """Pinocchio coordinates s at q from plane geometry (a first guess;
        plain floats: this is most of the closure's cost from Python)."""
        s = [0.0] * self.model.nq
        strokes = q[1:] if self.slews else q
        if self.slews:
            s[self._iv_slew] = float(q[0])
        pose: Dict[Any, Tuple[float, float, float]] = {"base": self._base_pose}
        pts = self.points

        def world(name):
            owner, p = pts[name]
            ox, oy, phi = pose[owner]
            c, sn = math.cos(phi), math.sin(phi)
            return ox + c * p[0] - sn * p[1], oy + sn * p[0] + c * p[1]

        for k, lk in enumerate(self.links):
            phi_prev = pose[lk["parent"]][2]
            O = world(lk["pivot"])
            P = world(lk["from"])
            L = lk["l0"] + strokes[k]
            if not lk["linkage"]:
                Xend = _circle_point(O, P, lk["a"], L, lk["mode"], lk["name"])
                phi = _angle_to(O, Xend) - lk["x_angle"]
            else:
                J = world(lk["rocker_pivot"])
                Xend = _circle_point(J, P, lk["lr"], L, lk["rocker_mode"], lk["name"] + " rocker")
                rho = _angle_to(J, Xend)
                K = _circle_point(O, Xend, lk["a"], lk["lc"], lk["coupler_mode"], lk["name"] + " coupler")
                phi = _angle_to(O, K) - lk["x_angle"]
                s[lk["iv_rocker"]] = _wrap(rho - phi_prev)
                s[lk["iv_coupler"]] = _wrap(_angle_to(K, Xend) - phi)
                pose[("rocker", k)] = (J[0], J[1], rho)
            pose[("link", k)] = (O[0], O[1], phi)
            s[lk["iv_joint"]] = _wrap(phi - phi_prev)
            s[lk["iv_barrel"]] = _wrap(_angle_to(P, Xend) - pose[lk["barrel_owner"]][2])
            s[lk["iv_rod"]] = float(strokes[k])
        return np.array(s)

    def _rows(self, s) -> np.ndarray:
        """The plane's e_r and up as rows (2×3)."""
        if not self.slews:
            return np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        th1 = s[self.act[0]]
        return np.array([[math.cos(th1), math.sin(th1), 0.0], [0.0, 0.0, 1.0]])

    def _kinematics(self, s):
        """Placements and joint Jacobians at s; the cut residual f and Φ."""
        m, d = self.model, self.data
        pin.computeJointJacobians(m, d, s)
        pin.updateFramePlacements(m, d)
        rows = self._rows(s)
        LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        nc = len(self.cut_frames)
        f = np.empty(2 * nc)
        Phi = np.empty((2 * nc, m.nv))
        for k, (fa, fb) in enumerate(self.cut_frames):
            f[2 * k: 2 * k + 2] = rows @ (d.oMf[fa].translation - d.oMf[fb].translation)
            Phi[2 * k: 2 * k + 2] = rows @ (pin.getFrameJacobian(m, d, fa, LWA)[:3] - pin.getFrameJacobian(m, d, fb, LWA)[:3])
        return f, Phi

    def closure(self, q) -> Tuple[np.ndarray, np.ndarray]:
        """s (Pinocchio coordinates) with the cuts closed at q, and Φ there.

        Newton on f(s) = 0 over the dependent coordinates from the geometric
        guess; raises if it does not reach |f|∞ ≤ NEWTON_TOL × the arm's size."""
        q = np.asarray(q, dtype=float)
        s = self._guess(q)
        for _ in range(NEWTON_MAX):
            f, Phi = self._kinematics(s)
            if np.max(np.abs(f)) <= self._tol:
                return s, Phi
            s[self.dep] -= np.linalg.solve(Phi[:, self.dep], f)
        raise ValueError(f"Newton closure did not converge at q = {q}: |f| = {np.max(np.abs(f)):.3g}")

    def check_modes(self, s) -> None:
        """Raises unless every triangle of the closed tree at s is on the
        side its description's mode names."""
        m, d = self.model, self.data
        pin.framesForwardKinematics(m, d, s)
        rows = self._rows(s)

        def plane(place):
            return rows @ place.translation

        def joint_origin(j):
            return rows @ d.oMi[j].translation

        cross = lambda a, b: a[0] * b[1] - a[1] * b[0]  # noqa: E731
        for lk in self.links:
            O = joint_origin(lk["joint"])
            P = joint_origin(lk["barrel_joint"])
            X = plane(d.oMf[lk["rod_end"]])
            if not lk["linkage"]:
                tri = [(O, P, X, lk["mode"], lk["name"])]
            else:
                J = joint_origin(lk["rocker_joint"])
                K = joint_origin(lk["coupler_joint"])
                tri = [(J, P, X, lk["rocker_mode"], lk["name"] + " rocker"),
                       (O, X, K, lk["coupler_mode"], lk["name"] + " coupler")]
            for O_, P_, X_, sigma, what in tri:
                if sigma * cross(P_ - O_, X_ - O_) <= 0.0:
                    raise ValueError(f"{what}: closed on the wrong side of its line O -> P")

    def hydroarm_z(self, s) -> np.ndarray:
        """This tree's coordinates s as hydroarm's z (docs/model.md §1.2):
        per loop θ_k, ψ_k (relative to link k−1), and for a four-bar ρ_k,
        χ_k (the coupler's direction H → K relative to link k−1)."""
        iv = lambda j: self.model.joints[j].idx_v  # noqa: E731
        phi = {"base": 0.0}
        z = []
        for k, lk in enumerate(self.links):
            th = s[iv(lk["joint"])]
            phi[("link", k)] = phi[lk["parent"]] + th
            psi = s[iv(lk["barrel_joint"])] + phi[lk["barrel_owner"]] - phi[lk["parent"]]
            z += [th, psi]
            if lk["linkage"]:
                chi = s[iv(lk["coupler_joint"])] + math.pi + th
                z += [s[iv(lk["rocker_joint"])], chi]
                phi[("rocker", k)] = phi[lk["parent"]] + s[iv(lk["rocker_joint"])]
        return np.array([_wrap(a) for a in z])

    # ------------------------------------------------------------------
    # Dynamics

    def _drift(self, s, v) -> np.ndarray:
        """γ = Φ̇ ṡ: the cuts' in-plane relative classical acceleration at s̈ = 0."""
        m, d = self.model, self.data
        pin.forwardKinematics(m, d, s, v, np.zeros(m.nv))
        rows = self._rows(s)
        LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        gam = np.empty(2 * len(self.cut_frames))
        for k, (fa, fb) in enumerate(self.cut_frames):
            aa = pin.getFrameClassicalAcceleration(m, d, fa, LWA).linear
            ab = pin.getFrameClassicalAcceleration(m, d, fb, LWA).linear
            gam[2 * k: 2 * k + 2] = rows @ (aa - ab)
        return gam

    def projection(self, q, qd):
        """s, ṡ, R (nv × n) and Ṙq̇ (nv) at (q, q̇), Pinocchio order."""
        s, Phi = self.closure(q)
        Phiz = Phi[:, self.dep]
        R = np.zeros((self.model.nv, self.n))
        R[self.act] = np.eye(self.n)
        R[self.dep] = -np.linalg.solve(Phiz, Phi[:, self.act])
        v = R @ np.asarray(qd, dtype=float)
        gam = self._drift(s, v)
        Rd_qd = np.zeros(self.model.nv)
        Rd_qd[self.dep] = -np.linalg.solve(Phiz, gam)
        return s, v, R, Rd_qd

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """τq = Rᵀ rnea(s, ṡ, s̈): slew torque (N·m), cylinder forces (N)."""
        s, v, R, Rd_qd = self.projection(q, qd)
        a = R @ np.asarray(qdd, dtype=float) + Rd_qd
        return R.T @ pin.rnea(self.model, self.data, s, v, a)

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        """q̈ from M̄ = Rᵀ crba R and the bias Rᵀ rnea(s, ṡ, Ṙq̇)."""
        s, v, R, Rd_qd = self.projection(q, qd)
        bias = pin.rnea(self.model, self.data, s, v, Rd_qd)
        M = pin.crba(self.model, self.data, s)
        M = np.triu(M) + np.triu(M, 1).T
        return np.linalg.solve(R.T @ M @ R, np.asarray(tau, dtype=float) - R.T @ bias)

    def forward_dynamics_constrained(self, q, qd, tau) -> np.ndarray:
        """q̈ by Pinocchio's `constraintDynamics` on the cut tree, ṡ = R q̇."""
        s, Phi = self.closure(q)
        R = np.zeros((self.model.nv, self.n))
        R[self.act] = np.eye(self.n)
        R[self.dep] = -np.linalg.solve(Phi[:, self.dep], Phi[:, self.act])
        tau_s = np.zeros(self.model.nv)
        tau_s[self.act] = tau
        ddq = pin.constraintDynamics(self.model, self.cdata, s, R @ np.asarray(qd, dtype=float), tau_s,
                                     self.cmodels, self.cdatas, self.prox)
        return ddq[self.act]

    # ------------------------------------------------------------------
    # The fast route: the same equations with fewer Python -> C++ calls.
    # Φ and the residual come from Pinocchio's own constraint models (one
    # `calc` per cut and one `getConstraintsJacobian`, rows in the first
    # frame's axes, whose z is the plane's normal, so rows x, y of each cut
    # are the in-plane ones), Φz is inverted once, and the drift is taken in
    # the same rows: R1ᵀ(a1 − a2) at s̈ = 0 (on an admissible ṡ the gap and
    # its rate are zero, so the frame's own turning adds nothing).

    def _closure_fast(self, q):
        m, d = self.model, self.data
        s = self._guess(q)
        for _ in range(NEWTON_MAX):
            pin.computeJointJacobians(m, d, s)
            for c, cd in self._constraints:
                c.calc(m, d, cd)
            Phi = pin.getConstraintsJacobian(m, d, self.cmodels, self.cdatas)[self._rows_fast]
            f = np.concatenate([cd.c1Mc2.translation[:2] for _, cd in self._constraints])  # −R1ᵀ(p1 − p2)
            if np.max(np.abs(f)) <= self._tol:
                return s, Phi
            s[self.dep] += np.linalg.solve(Phi[:, self.dep], f)
        raise ValueError(f"Newton closure did not converge at q = {q}: |f| = {np.max(np.abs(f)):.3g}")

    def _projection_fast(self, q, qd):
        """s, ṡ, X = Φz⁻¹Φq (R = [I; −X]) and c = Φz⁻¹γ (Ṙq̇ = [0; −c])."""
        m, d = self.model, self.data
        s, Phi = self._closure_fast(q)
        Phizi = np.linalg.inv(Phi[:, self.dep])
        X = Phizi @ Phi[:, self.act]
        v = np.empty(m.nv)
        v[self.act] = qd
        v[self.dep] = -(X @ qd)
        pin.forwardKinematics(m, d, s, v, self._zero_nv)
        gam = np.concatenate([
            (cd.oMc1.rotation.T @ (pin.getFrameClassicalAcceleration(m, d, fa, self._LWA).linear
                                   - pin.getFrameClassicalAcceleration(m, d, fb, self._LWA).linear))[:2]
            for (fa, fb), (_, cd) in zip(self.cut_frames, self._constraints)])
        return s, v, X, Phizi @ gam

    def inverse_dynamics_fast(self, q, qd, qdd) -> np.ndarray:
        """As `inverse_dynamics`, fewer calls: τq = τ_q − Xᵀ τ_z of rnea."""
        s, v, X, c = self._projection_fast(q, qd)
        a = np.empty(self.model.nv)
        a[self.act] = qdd
        a[self.dep] = -(X @ qdd) - c
        tau = pin.rnea(self.model, self.data, s, v, a)
        return tau[self.act] - X.T @ tau[self.dep]

    def forward_dynamics_fast(self, q, qd, tau) -> np.ndarray:
        """As `forward_dynamics` (Rᵀ crba R), fewer calls."""
        s, v, X, c = self._projection_fast(q, qd)
        a = np.zeros(self.model.nv)
        a[self.dep] = -c
        bias = pin.rnea(self.model, self.data, s, v, a)
        M = pin.crba(self.model, self.data, s)
        M = np.triu(M) + np.triu(M, 1).T
        R = np.empty((self.model.nv, self.n))
        R[self.act] = np.eye(self.n)
        R[self.dep] = -X
        return np.linalg.solve(R.T @ M @ R, tau - (bias[self.act] - X.T @ bias[self.dep]))

    def forward_dynamics_constrained_fast(self, q, qd, tau) -> np.ndarray:
        """As `forward_dynamics_constrained`, fewer calls."""
        s, Phi = self._closure_fast(q)
        v = np.empty(self.model.nv)
        v[self.act] = qd
        v[self.dep] = -np.linalg.solve(Phi[:, self.dep], Phi[:, self.act] @ qd)
        tau_s = np.zeros(self.model.nv)
        tau_s[self.act] = tau
        ddq = pin.constraintDynamics(self.model, self.cdata, s, v, tau_s, self.cmodels, self.cdatas, self.prox)
        return ddq[self.act]

    def tool_position(self, s) -> np.ndarray:
        """The tool point in the world (m) at the closed s."""
        pin.framesForwardKinematics(self.model, self.data, s)
        return self.data.oMf[self.tool_frame].translation.copy()


# ----------------------------------------------------------------------
# The agreement check (used by peers.py and by running this file)


def check_agreement(arm, pa: PinDescriptionArm, n: int = 200, seed: int = 1, tol: float = 1e-9, out=print,
                    label: Optional[str] = None):
    """Compare the peer with hydroarm at n random states: closure z, tool
    point, inverse dynamics, forward dynamics (both routes). Returns
    (ok, dict of worst norm-wise relative errors)."""
    q, qd, qdd, tau = random_states(arm, n, seed)
    ref_z = arm.closure(q)
    ref_e = arm.fk(q)
    ref_id = arm.inverse_dynamics(q, qd, qdd)
    ref_fd = arm.forward_dynamics(q, qd, tau)
    z, e = [], []
    for qi in q:
        s, _ = pa.closure(qi)
        pa.check_modes(s)
        z.append(pa.hydroarm_z(s))
        e.append(pa.tool_position(s))
    dz = np.array(z) - ref_z
    dz = np.abs((dz + np.pi) % (2 * np.pi) - np.pi)  # angles modulo 2π
    pid = np.array([pa.inverse_dynamics(*x) for x in zip(q, qd, qdd)])
    pfd = np.array([pa.forward_dynamics(*x) for x in zip(q, qd, tau)])
    pcd = np.array([pa.forward_dynamics_constrained(*x) for x in zip(q, qd, tau)])
    fid = np.array([pa.inverse_dynamics_fast(*x) for x in zip(q, qd, qdd)])
    ffd = np.array([pa.forward_dynamics_fast(*x) for x in zip(q, qd, tau)])
    fcd = np.array([pa.forward_dynamics_constrained_fast(*x) for x in zip(q, qd, tau)])
    err = {
        "closure z (rad, abs)": float(dz.max()),
        "tool point (m, abs)": float(np.abs(np.array(e) - ref_e).max()),
        "inverse dynamics (rnea + Rᵀ)": rel(pid, ref_id),
        "forward dynamics (Rᵀ crba R)": rel(pfd, ref_fd),
        "forward dynamics (constraintDynamics)": rel(pcd, ref_fd),
        "fast: inverse dynamics": rel(fid, ref_id),
        "fast: forward dynamics": rel(ffd, ref_fd),
        "fast: forward dynamics (constraintDyn.)": rel(fcd, ref_fd),
    }
    comp = {
        "inverse dynamics (rnea + Rᵀ)": rel_components(pid, ref_id),
        "forward dynamics (Rᵀ crba R)": rel_components(pfd, ref_fd),
        "forward dynamics (constraintDynamics)": rel_components(pcd, ref_fd),
        "fast: inverse dynamics": rel_components(fid, ref_id),
        "fast: forward dynamics": rel_components(ffd, ref_fd),
        "fast: forward dynamics (constraintDyn.)": rel_components(fcd, ref_fd),
    }
    ok = all(v <= tol for v in err.values())
    out(f"Agreement of the Pinocchio peer with hydroarm ({label or arm.name}, {n} random states, "
        f"tolerance {tol:g}):")
    for k, v in err.items():
        extra = ""
        if k in comp:
            extra = "   per component " + " ".join(f"{c:.1e}" for c in comp[k])
        out(f"  {k:<40} {v:8.1e}   {'ok' if v <= tol else 'DISAGREE'}{extra}")
    return ok, err


def non_local_excavator(desc: Dict[str, Any]) -> Dict[str, Any]:
    """A variant of the compact-excavator description with the stick
    cylinder's barrel pinned on the base (a non-local loop: hydroarm's
    partial-velocity route instead of its Newton-Euler one). The new pin Q
    and the closed length are chosen from this peer's own closure at a home
    pose; the boom's stroke is narrowed so that the loop stays assembled."""
    d = copy.deepcopy(desc)
    home = np.array([0.0, 0.2, 0.25, 0.2])
    pa = PinDescriptionArm(d)
    s, _ = pa.closure(home)
    pin.framesForwardKinematics(pa.model, pa.data, s)
    F = pa.data.oMf[pa.model.getFrameId("F_on_stick")].translation
    A = pa.data.oMi[pa.links[1]["joint"]].translation
    q_base = np.array([0.6, 0.5])  # in the base frame
    P = pa.base_origin + q_base
    L = math.hypot(F[0] - P[0], F[2] - P[1])
    d["base"]["points"]["Q"] = q_base.tolist()
    cyl = d["links"][1]["cylinder"]
    cyl.update({"from": "Q", "closed_length": L - 0.1, "stroke": [0.0, 0.2],
                "barrel": {"mass": 28.0, "length": L - 0.1}, "rod": {"mass": 14.0, "length": L - 0.1}})
    side = (P[0] - A[0]) * (F[2] - A[2]) - (P[1] - A[2]) * (F[0] - A[0])
    cyl["mode"] = "left" if side > 0 else "right"
    d["links"][0]["cylinder"]["stroke"] = [0.15, 0.25]
    return d


if __name__ == "__main__":  # pragma: no cover - a manual check
    import sys

    import hydroarm

    names = sys.argv[1:] or list(hydroarm.PRESETS)
    good = True
    for name in names:
        a = hydroarm.Arm.preset(name)
        ok, _ = check_agreement(a, PinDescriptionArm(a.description))
        good &= ok
        pay = a.with_payload(150.0, {"zz": 4.0, "xx": 1.0, "yy": 3.5, "xy": 0.5})
        ok, _ = check_agreement(pay, PinDescriptionArm(pay.description), n=100, seed=4,
                                label=f"{name} + 150 kg payload with xx, yy, xy")
        good &= ok
        if name == "compact-excavator":
            d = non_local_excavator(a.description)
            ok, _ = check_agreement(hydroarm.Arm.from_dict(d), PinDescriptionArm(d), n=200, seed=3,
                                    label=f"{name}, stick cylinder's barrel on the base (non-local)")
            good &= ok
    sys.exit(0 if good else 1)
