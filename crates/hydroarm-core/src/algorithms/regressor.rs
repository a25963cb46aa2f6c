//! The regressor form of inverse dynamics (docs/model.md §12): τq is linear
//! in the bodies' inertial parameters about their frames' origins,
//! τq = Y(q, q̇, q̈) π.
//!
//! Per body b (in its own frame, docs/model.md §1.4): the mass m (kg), the
//! first moments m c_x, m c_y (kg·m), the moment across the plane about the
//! frame's origin I_zz,O = izz + m|c|² (kg·m²), and, for an arm with a slew,
//! the slew's second moments about the origin (kg·m²)
//!
//! ```text
//! S0 = s0 + ½ m|c|²,   SA = sa − ½ m (c_x² − c_y²),   SB = sb − m c_x c_y
//! ```
//!
//! (s0 = (xx + yy)/2, sa = (xx − yy)/2, sb = xy, `MassProps::slew_moment`),
//! so that the slew sees m ρ_c² + I_s(φ) = m ρ_O² + 2 ρ_O (R m c)_x + S0 −
//! SA cos 2φ + SB sin 2φ; and for a slewing arm the base's moment about the
//! slew axis. Each column of Y is computed from the arm's own inverse
//! dynamics route (Newton–Euler for local loops, Kane otherwise) on a copy
//! of the compiled model in which one body carries a unit parameter and
//! every other is massless: exact by linearity, not a finite difference.

use crate::prelude::*;
use crate::algorithms::closure::with_links;
use crate::algorithms::dynamics::Kane;
use crate::algorithms::rnea::rnea;
use crate::error::{check_input, check_result, Result};
use crate::fixed::{AsCoords, MAX_LINKS};
use crate::model::arm::Arm;
use crate::model::{Drive, MassProps, Mechanism};
use crate::pass::kane::sweep;
use crate::planar::V2;
use nalgebra::DMatrix;

/// The parameters of one body, in [`Arm::inertial_parameters`]'s order,
/// and the suffixes of their names.
const SUFFIXES: [&str; 7] = ["m", "mcx", "mcy", "izz_o", "s0_o", "sa_o", "sb_o"];

/// The name of the base's one parameter (slewing arms only): its moment
/// about the slew axis, m_0 ρ_0² + yy_0 (kg·m²).
pub const BASE_SLEW_MOMENT: &str = "base.slew_moment";

/// Which body of the compiled model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Part {
    Link,
    Barrel,
    Rod,
    Rocker,
    Coupler,
}

/// One body: the loop (link) index k and the part.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Slot {
    k: usize,
    part: Part,
}

/// The mass properties of a slot, if the model has that body.
fn props(m: &Mechanism, s: Slot) -> Option<&MassProps> {
    let j = m.joints.get(s.k)?;
    match (s.part, &j.drive) {
        (Part::Link, _) => Some(&j.body),
        (Part::Barrel, _) => Some(&j.barrel),
        (Part::Rod, _) => Some(&j.rod),
        (Part::Rocker, Drive::FourBar { rocker_body, .. }) => Some(rocker_body),
        (Part::Coupler, Drive::FourBar { coupler_body, .. }) => Some(coupler_body),
        _ => None,
    }
}

/// As [`props`], to change.
fn props_mut(m: &mut Mechanism, s: Slot) -> Option<&mut MassProps> {
    let j = m.joints.get_mut(s.k)?;
    match (s.part, &mut j.drive) {
        (Part::Link, _) => Some(&mut j.body),
        (Part::Barrel, _) => Some(&mut j.barrel),
        (Part::Rod, _) => Some(&mut j.rod),
        (Part::Rocker, Drive::FourBar { rocker_body, .. }) => Some(rocker_body),
        (Part::Coupler, Drive::FourBar { coupler_body, .. }) => Some(coupler_body),
        _ => None,
    }
}

/// Every body of `m`, loop by loop: the link, the cylinder's barrel and
/// rod, and a four-bar's rocker and coupler.
fn slots(m: &Mechanism) -> Vec<Slot> {
    let mut out = Vec::with_capacity(5 * m.k);
    for (k, j) in m.joints().iter().enumerate() {
        out.extend([Part::Link, Part::Barrel, Part::Rod].map(|part| Slot { k, part }));
        if let Drive::FourBar { .. } = j.drive {
            out.extend([Part::Rocker, Part::Coupler].map(|part| Slot { k, part }));
        }
    }
    out
}

/// A body's parameters about its frame's origin (module docs): m, m c_x,
/// m c_y, I_zz,O, S0, SA, SB.
pub(crate) fn origin_parameters(p: &MassProps) -> [f64; 7] {
    let (m, c) = (p.m, p.com);
    let cc = c.norm_squared();
    [m, m * c.x, m * c.y, p.izz + m * cc, p.s0 + 0.5 * m * cc, p.sa - 0.5 * m * (c.x * c.x - c.y * c.y), p.sb - m * c.x * c.y]
}

/// The body of parameters `pi` about the origin (the inverse of
/// [`origin_parameters`]; moments may come out negative, which the
/// arithmetic of the passes does not mind). With m = 0 the first moments
/// must be 0 (no body has them without mass): the centre is then the origin.
pub(crate) fn from_origin_parameters(pi: &[f64; 7]) -> MassProps {
    let [m, mcx, mcy, izz_o, s0_o, sa_o, sb_o] = *pi;
    let c = if m != 0.0 { V2::new(mcx / m, mcy / m) } else { V2::zeros() };
    let cc = c.norm_squared();
    let (s0, sa, sb) = (s0_o - 0.5 * m * cc, sa_o + 0.5 * m * (c.x * c.x - c.y * c.y), sb_o + m * c.x * c.y);
    MassProps::new(m, c, izz_o - m * cc, s0 + sa, s0 - sa, sb)
}

/// Y(q, q̇, q̈): n rows (τ1 in N·m if the arm slews, then F_1 … F_K in N),
/// one column per inertial parameter ([`Arm::inertial_parameter_names`]),
/// in N·m or N per unit of the parameter (kg, kg·m, kg·m²).
#[derive(Debug, Clone, PartialEq)]
pub struct Regressor {
    /// Y, n × P.
    pub y: DMatrix<f64>,
}

impl Regressor {
    /// Y π: the actuator forces of parameters `pi` (P entries).
    ///
    /// Errors: `pi` of the wrong length or not finite.
    pub fn forces(&self, pi: &(impl AsCoords + ?Sized)) -> Result<Vec<f64>> {
        let pi = pi.coords();
        check_input("pi", pi, self.y.ncols())?;
        Ok((0..self.y.nrows()).map(|i| self.y.row(i).iter().zip(pi).map(|(a, b)| a * b).sum()).collect())
    }
}

impl Arm {
    /// Parameters per body: 7 for a slewing arm, 4 for a fixed base.
    fn per_body(&self) -> usize {
        if self.m.slew { 7 } else { 4 }
    }

    /// The names of π's entries (docs/model.md §12), loop by loop: per body
    /// `{body}.m` (kg), `.mcx`, `.mcy` (kg·m), `.izz_o` (kg·m²) and, for a
    /// slewing arm, `.s0_o`, `.sa_o`, `.sb_o` (kg·m²); a body is named
    /// `{link}` (its payload merged in, for the last link),
    /// `{cylinder}.barrel`, `{cylinder}.rod`, `{loop}.rocker`,
    /// `{loop}.coupler`. A slewing arm ends with `base.slew_moment` (kg·m²).
    /// Every body is listed, massless ones too.
    pub fn inertial_parameter_names(&self) -> Vec<String> {
        let per = self.per_body();
        let mut out = Vec::new();
        for s in slots(&self.m) {
            let body = match s.part {
                Part::Link => self.names.links.get(s.k).cloned().unwrap_or_default(),
                Part::Barrel => format!("{}.barrel", self.names.cylinders.get(s.k).map_or("", |c| c.as_str())),
                Part::Rod => format!("{}.rod", self.names.cylinders.get(s.k).map_or("", |c| c.as_str())),
                Part::Rocker => format!("{}.rocker", self.names.loops.get(s.k).map_or("", |c| c.as_str())),
                Part::Coupler => format!("{}.coupler", self.names.loops.get(s.k).map_or("", |c| c.as_str())),
            };
            out.extend(SUFFIXES[..per].iter().map(|x| format!("{body}.{x}")));
        }
        if self.m.slew {
            out.push(BASE_SLEW_MOMENT.to_string());
        }
        out
    }

    /// π, the arm's own inertial parameters about each body's frame origin
    /// (module docs of [`crate::algorithms::regressor`], names
    /// [`Arm::inertial_parameter_names`]): τq = Y π for every state.
    pub fn inertial_parameters(&self) -> Vec<f64> {
        let per = self.per_body();
        let mut out = Vec::new();
        for s in slots(&self.m) {
            let p = props(&self.m, s).copied().unwrap_or(MassProps::NONE);
            out.extend_from_slice(&origin_parameters(&p)[..per]);
        }
        if self.m.slew {
            out.push(self.m.base_slew_moment);
        }
        out
    }

    /// The regressor Y(q, q̇, q̈) of inverse dynamics, τq = Y π
    /// (docs/model.md §12; π and its names: [`Arm::inertial_parameters`],
    /// [`Arm::inertial_parameter_names`]). Exact by linearity: column j is
    /// τq of the arm with every body massless except one, which carries a
    /// unit of parameter j (a mass or first-moment column: a unit mass at
    /// the origin plus e_j, less the unit mass alone), on the arm's own
    /// dynamics route (Newton–Euler for local loops, Kane otherwise), the
    /// links past the body's loop left out (they carry nothing; their rows
    /// are 0). One pass per column, plus one inverse-dynamics pass of the
    /// arm for the checks.
    ///
    /// Allocates (Y is a heap matrix): not for a control loop.
    ///
    /// Errors: those of [`Arm::inverse_dynamics`] at the same state.
    pub fn regressor(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), qdd: &(impl AsCoords + ?Sized)) -> Result<Regressor> {
        let (q, qd, qdd) = (q.coords(), qd.coords(), qdd.coords());
        // The checks and the errors of inverse dynamics, exactly.
        self.inverse_dynamics(q, qd, qdd)?;
        let s = self.m.slew as usize;
        let (d, dd, ddd) = (&q[s..], &qd[s..], &qdd[s..]);
        let (w1, al1) = if self.m.slew { (qd[0], qdd[0]) } else { (0.0, 0.0) };
        let (n, per) = (self.m.n(), self.per_body());
        let bodies = slots(&self.m);
        let cols = bodies.len() * per + s;
        let mut y = DMatrix::zeros(n, cols);
        // The arm with nothing in it.
        let mut empty = self.m.clone();
        empty.base_slew_moment = 0.0;
        for &b in &bodies {
            if let Some(p) = props_mut(&mut empty, b) {
                *p = MassProps::NONE;
            }
        }
        let put = |y: &mut DMatrix<f64>, col: usize, links: usize, tau1: f64, tau: &[f64; MAX_LINKS]| {
            if s == 1 {
                y[(0, col)] = tau1;
            }
            for i in 0..links {
                y[(s + i, col)] = tau[i];
            }
        };
        for (i, &b) in bodies.iter().enumerate() {
            let links = b.k + 1;
            empty.k = links;
            let mut unit = [0.0; 7];
            unit[0] = 1.0;
            let mut reference = (0.0, [0.0; MAX_LINKS]);
            for j in 0..per {
                // Mass and first moments: a unit mass plus e_j (the mass
                // column is the unit mass itself); the rest: e_j alone.
                let mut pi = if j < 3 { unit } else { [0.0; 7] };
                if j > 0 {
                    pi[j] += 1.0;
                }
                if let Some(p) = props_mut(&mut empty, b) {
                    *p = from_origin_parameters(&pi);
                }
                let (tau1, mut tau) = self.forces_of(&empty, links, d, dd, ddd, w1, al1)?;
                let mut t1 = tau1;
                if j == 0 {
                    reference = (tau1, tau);
                } else if j < 3 {
                    t1 -= reference.0;
                    for (t, r) in tau.iter_mut().zip(&reference.1) {
                        *t -= r;
                    }
                }
                put(&mut y, i * per + j, links, t1, &tau);
            }
            if let Some(p) = props_mut(&mut empty, b) {
                *p = MassProps::NONE;
            }
        }
        if self.m.slew {
            empty.k = 1;
            empty.base_slew_moment = 1.0;
            let (tau1, tau) = self.forces_of(&empty, 1, d, dd, ddd, w1, al1)?;
            put(&mut y, cols - 1, 1, tau1, &tau);
        }
        check_result("regressor", y.as_slice())?;
        Ok(Regressor { y })
    }

    /// τq of model `m` (its first `links` loops) at strokes d, rates ḋ, d̈
    /// and slew rates (θ̇1, θ̈1), on this arm's route: (τ1, F).
    #[allow(clippy::too_many_arguments)]
    fn forces_of(&self, m: &Mechanism, links: usize, d: &[f64], dd: &[f64], ddd: &[f64], w1: f64, al1: f64) -> Result<(f64, [f64; MAX_LINKS])> {
        let mut out = [0.0; MAX_LINKS];
        let tau1 = with_links!(links, K => {
            if self.m.local {
                let r = rnea::<K, false, f64>(m, d, dd, ddd, w1, al1, m.g)?;
                out[..K].copy_from_slice(&r.tau);
                r.tau1
            } else {
                let mut acc = Kane::<K, false>::new(m, w1, al1, m.g);
                sweep::<K, K, true, _, _>(m, d, dd, ddd, &mut acc)?;
                out[..K].copy_from_slice(&acc.tau);
                acc.tau1
            }
        });
        Ok((tau1, out))
    }
}
