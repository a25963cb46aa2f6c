//! Forward kinematics (docs/model.md §2, paper eq. (1)): every named point,
//! the tool's pose and pitch, the tool point's velocity, Jacobian ∂E/∂q,
//! its rate and the tool's acceleration.
//!
//! A point (ρ, h) of the arm plane sits in the world at
//! (ρ cos θ1, ρ sin θ1, h) for a slewing arm and at (ρ, 0, h) for a fixed
//! base (the plane is then the world's x–z plane).

use crate::prelude::*;
use crate::model::arm::Arm;
use crate::algorithms::closure::{with_links, Closure};
use crate::fixed::{AsCoords, Coords, PointJacobian, MAX_COORDS, MAX_LINKS};
use crate::error::{check_input, check_result, Error, Result};
use crate::model::FrameRef;
use crate::planar::V2;
use crate::pass::kane::{sweep, Frame, NoBodies, Pt, Swept};
use crate::{Matrix4, Vector3};

pub use crate::fixed::MAX_POINTS;

/// The named points of an arm in world coordinates (m), in the order of
/// [`Arm::point_names`]. Dereferences to `[Vector3]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Points {
    items: [Vector3; MAX_POINTS],
    len: usize,
}

impl Points {
    /// The points as a slice.
    pub fn as_slice(&self) -> &[Vector3] {
        &self.items[..self.len]
    }
}

impl core::ops::Deref for Points {
    type Target = [Vector3];
    fn deref(&self) -> &[Vector3] {
        self.as_slice()
    }
}

impl Arm {
    /// An arm-plane point in the world at slew angle θ1 (cos, sin).
    #[inline(always)]
    pub(crate) fn world(&self, p: &V2, c1: f64, s1: f64) -> Vector3 {
        if self.m.slew { Vector3::new(p[0] * c1, p[0] * s1, p[1]) } else { Vector3::new(p[0], 0.0, p[1]) }
    }

    /// (cos θ1, sin θ1), (1, 0) for a fixed base.
    #[inline(always)]
    pub(crate) fn slew_cs(&self, q: &[f64]) -> (f64, f64) {
        if self.m.slew {
            let (s, c) = q[0].sin_cos();
            (c, s)
        } else {
            (1.0, 0.0)
        }
    }

    /// A frame of a positions-only sweep.
    fn frame_of<const L: usize>(&self, s: &Swept<0, L>, f: FrameRef) -> Frame<0> {
        let base = Frame::<0>::fixed(self.m.base_origin);
        match f {
            FrameRef::Base => base,
            FrameRef::Link(j) => s.link(&base, j),
            FrameRef::Rocker(j) => s.rockers[j - 1],
        }
    }

    /// Every named point at a closed configuration, world, m.
    pub fn points_at(&self, cl: &Closure) -> Points {
        let (c1, s1) = self.slew_cs(&cl.q);
        let mut out = Points { items: [Vector3::zeros(); MAX_POINTS], len: 0 };
        for (slot, (_, f, at)) in out.items.iter_mut().zip(&self.names.points) {
            *slot = self.world(&self.frame_of(&cl.swept, *f).position(at), c1, s1);
            out.len += 1;
        }
        out
    }

    /// Every named point at q, world, m ([`Arm::point_names`] order).
    pub fn points(&self, q: &(impl AsCoords + ?Sized)) -> Result<Points> {
        Ok(self.points_at(&self.closure(q)?))
    }

    /// One named point at q, world, m. Errors: an unknown name
    /// ([`Error::UnknownName`]), and as [`Arm::closure`].
    pub fn point(&self, q: &(impl AsCoords + ?Sized), name: &str) -> Result<Vector3> {
        let (f, at) = self
            .point_ref(name)
            .ok_or_else(|| Error::UnknownName { kind: "point", name: name.to_string(), known: self.point_names().collect::<Vec<_>>().join(", ") })?;
        let cl = self.closure(q)?;
        let (c1, s1) = self.slew_cs(&cl.q);
        Ok(self.world(&self.frame_of(&cl.swept, f).position(&at), c1, s1))
    }

    /// The tool point E at q, world, m (docs/model.md §2).
    pub fn ee_position(&self, q: &(impl AsCoords + ?Sized)) -> Result<Vector3> {
        let q = q.coords();
        let d = self.strokes("q", q)?;
        let s = sweep::<0, MAX_LINKS, false, _, _>(&self.m, d, &[], &[], &mut NoBodies)?;
        let (c1, s1) = self.slew_cs(q);
        Ok(self.world(&s.links[self.m.k - 1].position(&self.m.tool), c1, s1))
    }

    /// The tool's pitch at q: the angle of the last link's x axis above the
    /// horizontal in the arm plane, rad in (−π, π] (for an excavator, the
    /// bucket angle; ρ forward, h up).
    pub fn tool_pitch(&self, q: &(impl AsCoords + ?Sized)) -> Result<f64> {
        let d = self.strokes("q", q.coords())?;
        let s = sweep::<0, MAX_LINKS, false, _, _>(&self.m, d, &[], &[], &mut NoBodies)?;
        Ok(s.links[self.m.k - 1].rot.angle())
    }

    /// The tool pose H0E (4×4 homogeneous, paper eq. (1)): rotation columns
    /// x_E (the last link's x axis), y_E (its in-plane normal), z_E (the
    /// plane's normal (sin θ1, −cos θ1, 0)), translation E.
    pub fn pose(&self, q: &(impl AsCoords + ?Sized)) -> Result<Matrix4> {
        let q = q.coords();
        let d = self.strokes("q", q)?;
        let s = sweep::<0, MAX_LINKS, false, _, _>(&self.m, d, &[], &[], &mut NoBodies)?;
        let f = &s.links[self.m.k - 1];
        let (c1, s1) = self.slew_cs(q);
        let e = self.world(&f.position(&self.m.tool), c1, s1);
        let (ck, sk) = (f.rot.c, f.rot.s);
        Ok(Matrix4::new(
            c1 * ck, -c1 * sk, s1, e[0],
            s1 * ck, -s1 * sk, -c1, e[1],
            sk, ck, 0.0, e[2],
            0.0, 0.0, 0.0, 1.0,
        ))
    }

    /// The tool point in the plane with its partials, velocity and
    /// acceleration (rates sweep, K partials).
    pub(crate) fn tool_state<const K: usize>(&self, d: &[f64], dd: &[f64], ddd: &[f64]) -> Result<(Pt<K>, Frame<K>)> {
        let s = sweep::<K, K, true, _, _>(&self.m, d, dd, ddd, &mut NoBodies)?;
        let f = s.links[K - 1];
        Ok((f.point(&self.m.tool), f))
    }

    /// J = ∂E/∂q (3 × n; columns per rad of slew, per m of stroke).
    /// Errors at a dead point.
    pub fn ee_jacobian(&self, q: &(impl AsCoords + ?Sized)) -> Result<PointJacobian> {
        let q = q.coords();
        let d = self.strokes("q", q)?;
        let (c1, s1) = self.slew_cs(q);
        let off = self.m.slew as usize;
        let mut j = PointJacobian::zeros(3, self.m.n());
        with_links!(self.m.k, K => {
            let zero = [0.0; K];
            let (t, _) = self.tool_state::<K>(d, &zero, &zero)?;
            if self.m.slew {
                j[(0, 0)] = -t.x[0] * s1;
                j[(1, 0)] = t.x[0] * c1;
            }
            for i in 0..K {
                let c = self.world(&t.d[i], c1, s1);
                for r in 0..3 {
                    j[(r, off + i)] = c[r];
                }
            }
        });
        if !j.all_finite() {
            return Err(Error::NonFiniteResult { what: "end-effector Jacobian" });
        }
        Ok(j)
    }

    /// The tool's velocity Ė = J q̇ (m/s).
    pub fn ee_velocity(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<Vector3> {
        let zero = [0.0; MAX_COORDS];
        let (v, _) = self.ee_motion(q.coords(), qd.coords(), &zero[..q.coords().len().min(MAX_COORDS)])?;
        Ok(v)
    }

    /// The tool's acceleration Ë = J q̈ + J̇ q̇ (m/s²).
    pub fn ee_acceleration(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<Vector3> {
        let (_, a) = self.ee_motion(q.coords(), qd.coords(), qdd.coords())?;
        Ok(a)
    }

    /// (Ė, Ë) in the world from the plane's motion and the slew's.
    fn ee_motion(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(Vector3, Vector3)> {
        let d = self.strokes("q", q)?;
        let dd = self.strokes("qd", qd)?;
        let ddd = self.strokes("qdd", qdd)?;
        let (p, v, a) = with_links!(self.m.k, K => {
            let (t, _) = self.tool_state::<K>(d, dd, ddd)?;
            (t.x, t.v, t.a)
        });
        let (c1, s1) = self.slew_cs(q);
        let (w, al) = if self.m.slew { (qd[0], qdd[0]) } else { (0.0, 0.0) };
        let (rho, rd, rdd) = (p[0], v[0], a[0]);
        let ed = Vector3::new(rd * c1 - rho * s1 * w, rd * s1 + rho * c1 * w, v[1]);
        let edd = Vector3::new(
            rdd * c1 - 2.0 * rd * s1 * w - rho * c1 * w * w - rho * s1 * al,
            rdd * s1 + 2.0 * rd * c1 * w - rho * s1 * w * w + rho * c1 * al,
            a[1],
        );
        let edd = if self.m.slew { edd } else { Vector3::new(a[0], 0.0, a[1]) };
        let ed = if self.m.slew { ed } else { Vector3::new(v[0], 0.0, v[1]) };
        check_result("end-effector velocity", ed.as_slice())?;
        check_result("end-effector acceleration", edd.as_slice())?;
        Ok((ed, edd))
    }

    /// J̇ (3 × n), the Jacobian's rate along q̇, so that Ë = J q̈ + J̇ q̇.
    /// The in-plane part comes from the tool's velocity-product
    /// acceleration B(ḋ) (quadratic in ḋ) by polarisation:
    /// column i = (B(ḋ + σ e_i) − B(ḋ − σ e_i)) / 4σ, exact for a quadratic.
    pub fn ee_jacobian_dot(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<PointJacobian> {
        let q = q.coords();
        let qd = qd.coords();
        let (c1, s1) = self.slew_cs(q);
        let off = self.m.slew as usize;
        let w = if self.m.slew { qd[0] } else { 0.0 };
        let mut jd = PointJacobian::zeros(3, self.m.n());
        let (t, cols) = self.tool_rate_columns(q, qd)?;
        for (i, (pd, _)) in cols.iter().take(self.m.k).enumerate() {
            let p = t.d[i];
            let col = if self.m.slew {
                Vector3::new(c1 * pd[0] - s1 * w * p[0], s1 * pd[0] + c1 * w * p[0], pd[1])
            } else {
                Vector3::new(pd[0], 0.0, pd[1])
            };
            for r in 0..3 {
                jd[(r, off + i)] = col[r];
            }
        }
        if self.m.slew {
            let (rho, rd) = (t.x[0], t.v[0]);
            jd[(0, 0)] = -rd * s1 - rho * c1 * w;
            jd[(1, 0)] = rd * c1 - rho * s1 * w;
        }
        if !jd.all_finite() {
            return Err(Error::NonFiniteResult { what: "Jacobian rate" });
        }
        Ok(jd)
    }

    /// J_p = ∂pitch/∂q (rad per rad of slew, rad per m of stroke): the
    /// tool pitch's row of the task-space Jacobian (its slew entry is 0:
    /// the pitch is measured in the arm plane). Errors at a dead point.
    pub fn pitch_jacobian(&self, q: &(impl AsCoords + ?Sized)) -> Result<Coords> {
        let q = q.coords();
        let d = self.strokes("q", q)?;
        let (_, _, jac) = self.plane_tool_jacobian(d)?;
        let off = self.m.slew as usize;
        let mut out = Coords::zeros(self.m.n());
        for i in 0..self.m.k {
            out[off + i] = jac[2][i];
        }
        check_result("pitch Jacobian", &out)?;
        Ok(out)
    }

    /// J̇_p, the pitch row's rate along q̇, so that the pitch's acceleration
    /// is J_p q̈ + J̇_p q̇: by polarisation of the pitch's velocity-product
    /// acceleration, as [`Arm::ee_jacobian_dot`].
    pub fn pitch_jacobian_dot(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<Coords> {
        let (q, qd) = (q.coords(), qd.coords());
        let (_, cols) = self.tool_rate_columns(q, qd)?;
        let off = self.m.slew as usize;
        let mut out = Coords::zeros(self.m.n());
        for (i, (_, pitch)) in cols.iter().take(self.m.k).enumerate() {
            out[off + i] = *pitch;
        }
        check_result("pitch Jacobian rate", &out)?;
        Ok(out)
    }

    /// The tool point's state at (q, q̇, 0) and, per stroke i, the
    /// polarised rates of its in-plane partial and of the pitch's:
    /// (B(ḋ + σ e_i) − B(ḋ − σ e_i)) / 4σ of the velocity-product
    /// accelerations (quadratic in ḋ, so exact), σ = max |ḋ| (≥ 1e-3).
    #[allow(clippy::type_complexity)]
    fn tool_rate_columns(&self, q: &[f64], qd: &[f64]) -> Result<(Pt<MAX_LINKS>, [(V2, f64); MAX_LINKS])> {
        let d = self.strokes("q", q)?;
        let dd = self.strokes("qd", qd)?;
        let mut cols = [(V2::zeros(), 0.0); MAX_LINKS];
        let t = with_links!(self.m.k, K => {
            let zero = [0.0; K];
            let (t, _) = self.tool_state::<K>(d, &dd[..K], &zero)?;
            let sigma = dd.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-3);
            for (i, col) in cols.iter_mut().enumerate().take(K) {
                let mut plus = [0.0; K];
                let mut minus = [0.0; K];
                plus.copy_from_slice(&dd[..K]);
                minus.copy_from_slice(&dd[..K]);
                plus[i] += sigma;
                minus[i] -= sigma;
                let (tp, fp) = self.tool_state::<K>(d, &plus, &zero)?;
                let (tm, fm) = self.tool_state::<K>(d, &minus, &zero)?;
                *col = ((tp.a - tm.a) / (4.0 * sigma), (fp.al - fm.al) / (4.0 * sigma));
            }
            let mut full = Pt::<MAX_LINKS> { x: t.x, d: [V2::zeros(); MAX_LINKS], v: t.v, a: t.a };
            full.d[..K].copy_from_slice(&t.d);
            full
        });
        Ok((t, cols))
    }

    /// ∂(E_plane, pitch)/∂d in the plane (3 × K as rows ρ, h, pitch), with
    /// the tool point and pitch: for inverse kinematics.
    pub(crate) fn plane_tool_jacobian(&self, d: &[f64]) -> Result<(V2, f64, [[f64; MAX_LINKS]; 3])> {
        check_input("q", d, self.m.k)?;
        let mut jac = [[0.0; MAX_LINKS]; 3];
        let (x, pitch) = with_links!(self.m.k, K => {
            let zero = [0.0; K];
            let (t, f) = self.tool_state::<K>(d, &zero, &zero)?;
            for i in 0..K {
                jac[0][i] = t.d[i][0];
                jac[1][i] = t.d[i][1];
                jac[2][i] = f.d_phi[i];
            }
            (t.x, f.rot.angle())
        });
        Ok((x, pitch, jac))
    }
}
