//! Lift capacity (docs/model.md §11.3; ISO 10567): the largest extra point
//! mass at the tool point that the arm holds still at a pose, limited by
//! each cylinder's relief pressure and, with a carrier, by tipping; and the
//! same at a point of the arm plane, over the poses that reach it.

#[cfg(not(feature = "std"))]
use crate::prelude::Float;
use crate::charts::limits::{hydraulic_data, hydraulic_max, tipping_max, weight_moment, Chamber};
use crate::error::{check_finite, Error, Result, Unreachable};
use crate::fixed::{AsCoords, Coords, MAX_LINKS};
use crate::ik::{Elbow, IkSolution, IkSolutions, Reach};
use crate::model::arm::Arm;
use crate::Vector3;
use core::f64::consts::PI;

/// ISO 10567's rated lift capacity: the lesser of this share of the
/// hydraulic capacity …
pub const RATED_HYDRAULIC_SHARE: f64 = 0.87;
/// … and this share of the tipping load.
pub const RATED_TIPPING_SHARE: f64 = 0.75;

/// What a lift capacity says to an arm without hydraulic data.
const NEEDS_HYDRAULICS: &str = "a lift capacity needs each cylinder's relief pressure and areas: add a [hydraulics] circuit and each cylinder's hydraulics to the description";

/// Pitches sampled over a full turn before the best is refined, for a free
/// tool pitch (`Arm::lift_capacity`).
const PITCH_SAMPLES: usize = 24;
/// Golden-section steps refining the best sampled pitch: the bracket of
/// two samples (30°) shrinks by 0.618²⁰, to about 3.4e-5 rad.
const PITCH_REFINE_STEPS: usize = 20;
/// Where no sampled pitch reaches a point, the steps on both sides of each
/// sample that came near are scanned again at this many finer pitches
/// (3.75°).
const FINE_PER_STEP: usize = 4;

/// Which limit sets the rated capacity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RatedBy {
    /// 87 % of the hydraulic capacity is the lesser.
    Hydraulic,
    /// 75 % of the tipping load is the lesser.
    Tipping,
}

impl RatedBy {
    /// `"hydraulic"` or `"tipping"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            RatedBy::Hydraulic => "hydraulic",
            RatedBy::Tipping => "tipping",
        }
    }
}

/// The lift capacity at one pose (docs/model.md §11.3). Masses in kg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capacity {
    /// The pose q (rad, m).
    pub q: Coords,
    /// The tool pitch at q (rad, [`Arm::tool_pitch`]).
    pub pitch: f64,
    /// The tool point (m, world).
    pub tool: Vector3,
    /// The hydraulic capacity m_H: the largest extra point mass at the tool
    /// point that every cylinder holds at rest within its relief pressure
    /// (0 where the arm cannot hold even itself; ∞ where no cylinder limits
    /// it).
    pub hydraulic: f64,
    /// The cylinder (0-based) and chamber whose relief binds m_H.
    pub cylinder: Option<(usize, Chamber)>,
    /// The tipping load m_T: the point mass at the tool point at which the
    /// machine is on the point of tipping (∞ without a carrier, or where no
    /// line tips).
    pub tipping: f64,
    /// The tipping line (index into [`Arm::tipping_line_names`]) that binds
    /// m_T.
    pub line: Option<usize>,
    /// The rated capacity, ISO 10567: min(0.87 m_H, 0.75 m_T).
    pub rated: f64,
    /// Which of the two is the lesser.
    pub rated_by: RatedBy,
}

impl Arm {
    /// The lift capacity at the pose q (docs/model.md §11.3): holding at
    /// rest, the cylinder forces are F(m) = Ḡ(q) + m g ∂z_E/∂d, affine in
    /// the extra point mass m at the tool point E; each cylinder's holding
    /// range (cap side A at its relief pushing, rod side B pulling, the
    /// other chamber at the back pressure) and, with a carrier, each
    /// tipping line's overturning moment are solved for the largest m.
    ///
    /// Errors: as [`Arm::gravity`]; [`Error::InvalidOption`] named
    /// `"hydraulics"` for an arm without hydraulic data.
    pub fn capacity_at_pose(&self, q: &(impl AsCoords + ?Sized)) -> Result<Capacity> {
        let h = hydraulic_data(self, NEEDS_HYDRAULICS)?;
        let q = q.coords();
        let d = self.strokes("q", q)?;
        let w = self.holding(d)?;
        let (c1, s1) = self.slew_cs(q);
        let tool = self.world(&w.tool, c1, s1);
        let k = self.m.k;
        let mut f1 = [0.0; MAX_LINKS];
        for i in 0..k {
            f1[i] = self.m.g * w.tool_d[i][1];
        }
        let f0 = w.gravity;
        let pitch = w.pitch;
        let (hydraulic, cylinder) = hydraulic_max(h, &f0[..k], &f1[..k], None);
        let (tipping, line) = match &self.carrier {
            None => (f64::INFINITY, None),
            Some(c) => {
                let up = self.world(&w.com, c1, s1);
                let cc = Vector3::new(c.com[0], c.com[1], c.com[2]);
                tipping_max(c, |l| (weight_moment(l, self.m.g, w.mass, &up) + weight_moment(l, self.m.g, c.mass, &cc), weight_moment(l, self.m.g, 1.0, &tool)))
            }
        };
        let (hr, tr) = (RATED_HYDRAULIC_SHARE * hydraulic, RATED_TIPPING_SHARE * tipping);
        let (rated, rated_by) = if tr < hr { (tr, RatedBy::Tipping) } else { (hr, RatedBy::Hydraulic) };
        let mut qc = Coords::zeros(q.len());
        qc.as_mut_slice().copy_from_slice(q);
        Ok(Capacity { q: qc, pitch, tool, hydraulic, cylinder, tipping, line, rated, rated_by })
    }

    /// The lift capacity at the point (`reach`, `height`) of the arm plane
    /// turned to `slew` (docs/model.md §11.3): reach > 0 from the slew
    /// axis, height above the ground (m), slew the plane's angle in the
    /// carrier frame (rad; 0 over the front; a fixed-base arm takes only 0).
    /// Over every inverse-kinematics solution (§7; in front of the slew
    /// axis or, turned by π, behind it: the load is at the same world
    /// point), the pose with the largest rated capacity; with `pitch` the tool pitch is
    /// fixed, without it an arm of three or more links is free to pick it:
    /// 24 pitches over a turn, the best refined by golden section to about
    /// 3.4e-5 rad on its branch.
    ///
    /// Errors: non-finite inputs, reach ≤ 0, a slew for a fixed base
    /// ([`Error::InvalidOption`]); [`Error::Unreachable`] where no pose
    /// reaches the point (the reason of the pose nearest to one); as
    /// [`Arm::capacity_at_pose`].
    pub fn lift_capacity(&self, reach: f64, height: f64, slew: f64, pitch: Option<f64>) -> Result<Capacity> {
        hydraulic_data(self, NEEDS_HYDRAULICS)?;
        check_finite("reach, height, slew", &[reach, height, slew])?;
        if !(reach > 0.0) {
            return Err(Error::InvalidOption { name: "reach", value: reach, requirement: "must be > 0 m (the tool point's distance from the slew axis)" });
        }
        if !self.m.slew && slew != 0.0 {
            return Err(Error::InvalidOption { name: "slew", value: slew, requirement: "must be 0 for a fixed-base arm (its plane is the world's x-z plane)" });
        }
        let (s1, c1) = slew.sin_cos();
        let target = if self.m.slew { Vector3::new(reach * c1, reach * s1, height) } else { Vector3::new(reach, 0.0, height) };
        let mut search = Search { best: None, why: None };
        match pitch {
            Some(p) => {
                search.solutions(self, self.ik_with_pitch(&target, p), None);
            }
            None if self.m.k < 3 => {
                search.solutions(self, self.ik(&target), None);
            }
            None => {
                let step = 2.0 * PI / PITCH_SAMPLES as f64;
                // How near each sampled pitch came (5: it reached).
                let mut near = [0u8; PITCH_SAMPLES];
                for (i, n) in near.iter_mut().enumerate() {
                    let sols = self.ik_with_pitch(&target, -PI + step * i as f64);
                    *n = sols.as_ref().map_or_else(nearness, |_| 5);
                    search.solutions(self, sols, None);
                }
                // Near the edge of the workspace the pitches that reach a
                // point may span less than one step: where no sample
                // reached it, scan finer on both sides of each sample that
                // came near (only the strokes or the assembly refused it).
                if search.best.is_none() {
                    const FINE: usize = PITCH_SAMPLES * FINE_PER_STEP;
                    let fine = step / FINE_PER_STEP as f64;
                    let mut done = [false; FINE];
                    for (i, _) in near.iter().enumerate().filter(|(_, n)| **n >= 3) {
                        for off in 1..FINE_PER_STEP {
                            for j in [(i * FINE_PER_STEP + off) % FINE, (i * FINE_PER_STEP + FINE - off) % FINE] {
                                if !done[j] {
                                    done[j] = true;
                                    search.solutions(self, self.ik_with_pitch(&target, -PI + fine * j as f64), None);
                                }
                            }
                        }
                    }
                }
                if let Some((p0, branch)) = search.best.as_ref().map(|(c, b)| (c.pitch, *b)) {
                    search.refine(self, &target, p0 - step, p0 + step, branch);
                }
            }
        }
        match search.best {
            Some((c, _)) => Ok(c),
            None => Err(search.why.unwrap_or(Error::Unreachable { x: target[0], y: target[1], z: target[2], why: Unreachable::OutOfReach })),
        }
    }
}

/// The best pose found so far (its capacity, ranked by the rated
/// capacity, and its branch), and the most telling error.
struct Search {
    best: Option<(Capacity, Branch)>,
    why: Option<Error>,
}

/// How near to a solution an unreachable reason says the target came:
/// later in §7.3's order is nearer.
fn nearness(e: &Error) -> u8 {
    match e {
        Error::Unreachable { why, .. } => match why {
            Unreachable::OutOfReach | Unreachable::NotConverged | Unreachable::OffPlane => 0,
            Unreachable::OnSlewAxis => 1,
            Unreachable::SlewRange => 2,
            Unreachable::StrokeLimits => 3,
            Unreachable::AssemblyMode => 4,
        },
        _ => 5,
    }
}

impl Search {
    fn keep_error(&mut self, e: Error) {
        if self.why.as_ref().is_none_or(|w| nearness(&e) > nearness(w)) {
            self.why = Some(e);
        }
    }

    /// Ranks every solution (of `branch` only, if given); the
    /// best rated capacity of them, or −∞.
    fn solutions(&mut self, arm: &Arm, sols: Result<IkSolutions>, branch: Option<Branch>) -> f64 {
        let mut top = f64::NEG_INFINITY;
        match sols {
            Err(e) => self.keep_error(e),
            Ok(sols) => {
                for s in sols.iter() {
                    let b = branch_of(s);
                    if branch.is_some_and(|want| want != b) {
                        continue;
                    }
                    match arm.capacity_at_pose(&s.q) {
                        Err(e) => self.keep_error(e),
                        Ok(c) => {
                            top = top.max(c.rated);
                            if self.best.as_ref().is_none_or(|(b, _)| c.rated > b.rated) {
                                self.best = Some((c, b));
                            }
                        }
                    }
                }
            }
        }
        top
    }

    /// Golden-section search for the pitch in [lo, hi] with the largest
    /// rated capacity on one branch; every pose it visits competes for the
    /// best.
    fn refine(&mut self, arm: &Arm, target: &Vector3, mut lo: f64, mut hi: f64, branch: Branch) {
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let eval = |s: &mut Search, p: f64| s.solutions(arm, arm.ik_with_pitch(target, p), Some(branch));
        let (mut x1, mut x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        let (mut f1, mut f2) = (eval(self, x1), eval(self, x2));
        for _ in 0..PITCH_REFINE_STEPS {
            if f1 >= f2 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - r * (hi - lo);
                f1 = eval(self, x1);
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + r * (hi - lo);
                f2 = eval(self, x2);
            }
        }
    }
}

/// A solution's branch: its side of the slew axis, its elbow and its
/// linkage-pin points.
type Branch = (Reach, Option<Elbow>, u32);

fn branch_of(s: &IkSolution) -> Branch {
    (s.reach, s.elbow, s.linkage_branch)
}
