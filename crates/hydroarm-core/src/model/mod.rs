//! The compiled arm (docs/model.md §2–4): what the algorithms read per call,
//! built once from a validated description. Plain fixed-size arrays of
//! joints, triangles and bodies with their derived constants; no names
//! except the inline ones that errors carry, nothing that allocates.

pub(crate) mod arm;
pub(crate) mod carrier;
pub(crate) mod compile;
pub(crate) mod hydraulics;

use crate::fixed::{MAX_COORDS, MAX_LINKS};
use crate::description::{Body, Inertia};
use crate::error::{LoopRef, Name};
use crate::planar::{Rot, V2};
use crate::scalar::Real;

/// Mass properties of one rigid body about its centre of mass, in its own
/// frame (docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MassProps {
    /// Mass, kg.
    pub m: f64,
    /// Centre of mass in the body frame, m.
    pub com: V2,
    /// Moments about the centre, body axes, kg·m²: across the plane (zz),
    /// about x, about y, and the tensor entry xy.
    pub izz: f64,
    pub ixx: f64,
    pub iyy: f64,
    pub ixy: f64,
    /// m = 0 and no inertia: the body adds nothing and is skipped.
    pub massless: bool,
    /// The slew's moment as a function of 2φ: (xx + yy)/2, (xx − yy)/2, xy
    /// (see [`MassProps::slew_moment`]).
    pub s0: f64,
    pub sa: f64,
    pub sb: f64,
    /// The centre lies on the frame's x axis (com.y = 0, as for every
    /// slender rod): lets the hot paths skip half of R·com.
    pub on_axis: bool,
    /// m = 0 (the body's translation adds nothing), and no moment of
    /// inertia at all (izz, xx, yy, xy zero: its rotation adds nothing).
    pub no_mass: bool,
    pub no_inertia: bool,
}

impl MassProps {
    pub const NONE: MassProps = MassProps {
        m: 0.0,
        com: V2::new(0.0, 0.0),
        izz: 0.0,
        ixx: 0.0,
        iyy: 0.0,
        ixy: 0.0,
        massless: true,
        s0: 0.0,
        sa: 0.0,
        sb: 0.0,
        on_axis: true,
        no_mass: true,
        no_inertia: true,
    };

    pub fn new(m: f64, com: V2, izz: f64, ixx: f64, iyy: f64, ixy: f64) -> MassProps {
        let no_inertia = izz == 0.0 && ixx == 0.0 && iyy == 0.0 && ixy == 0.0;
        let no_mass = m == 0.0;
        let massless = no_mass && no_inertia;
        let (s0, sa, sb) = (0.5 * (ixx + iyy), 0.5 * (ixx - iyy), ixy);
        MassProps { m, com, izz, ixx, iyy, ixy, massless, s0, sa, sb, on_axis: com.y == 0.0, no_mass, no_inertia }
    }

    /// From a description body: a slender rod along x, or a centre with an
    /// inertia (default zero), or nothing.
    pub fn from_body(b: &Body) -> MassProps {
        match (b.length, b.com) {
            (Some(len), _) => {
                let j = b.mass * len * len / 12.0;
                MassProps::new(b.mass, V2::new(0.5 * len, 0.0), j, 0.0, j, 0.0)
            }
            (None, Some(c)) => Self::with_inertia(b.mass, V2::new(c[0], c[1]), b.inertia.as_ref()),
            (None, None) => Self::with_inertia(b.mass, V2::zeros(), b.inertia.as_ref()),
        }
    }

    /// A centre and an inertia (None = zero; see [`Inertia`] for the
    /// defaults of xx and yy).
    pub fn with_inertia(m: f64, com: V2, i: Option<&Inertia>) -> MassProps {
        match i {
            None => MassProps::new(m, com, 0.0, 0.0, 0.0, 0.0),
            Some(i) => MassProps::new(m, com, i.zz, i.xx.unwrap_or(0.0), i.yy.unwrap_or(i.zz), i.xy),
        }
    }

    /// The moment about the vertical seen by the slew at body angle φ
    /// (cos, sin): I_s = xx s² + yy c² + 2 xy s c
    /// = (xx + yy)/2 − (xx − yy)/2 cos 2φ + xy sin 2φ, and dI_s/dφ.
    #[inline(always)]
    pub fn slew_moment<T: Real>(&self, r: &Rot<T>) -> (T, T) {
        let (c2, s2) = r.double();
        (T::cst(self.s0) - c2 * self.sa + s2 * self.sb, (s2 * self.sa + c2 * self.sb) * 2.0)
    }

    /// The two bodies as one (parallel-axis theorem): the same mass, first
    /// and second moments. `o` lies at `at` in this body's frame with its
    /// axes parallel to this body's.
    pub fn merged(&self, o: &MassProps, at: V2) -> MassProps {
        if o.massless {
            return *self;
        }
        let m = self.m + o.m;
        let oc = at + o.com;
        let com = if m > 0.0 { (self.com * self.m + oc * o.m) / m } else { self.com };
        // Tensor about `com`: each part's own plus m(|r|²1 − r rᵀ).
        let shift = |p: &MassProps, c: V2| {
            let r = c - com;
            (
                p.izz + p.m * r.norm_squared(),
                p.ixx + p.m * r[1] * r[1],
                p.iyy + p.m * r[0] * r[0],
                p.ixy - p.m * r[0] * r[1],
            )
        };
        let (a, b) = (shift(self, self.com), shift(o, oc));
        MassProps::new(m, com, a.0 + b.0, a.1 + b.1, a.2 + b.2, a.3 + b.3)
    }
}

/// Which frame a pin sits on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum On {
    /// Link j (0 = the base).
    Link(usize),
    /// The rocker of the joint being solved.
    Rocker,
}

/// One triangle of a loop (docs/model.md §3): the child body turns about the
/// pivot O (a point of link k−1) until its point X is at distance L from P.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tri {
    /// O in link k−1's frame, m.
    pub pivot: V2,
    /// Where P is.
    pub p_on: On,
    /// P in its frame, m.
    pub p: V2,
    /// X in the child's frame (origin at O), m.
    pub x: V2,
    /// |X − O| = |x|, m.
    pub a: f64,
    /// Direction of x in the child's frame.
    pub x_dir: Rot,
    /// +1: X left of the line O → P; −1: right.
    pub sigma: f64,
    /// P is on link k−1 itself, so the side O–P is fixed in that frame:
    /// then `w` = P − O there, `b` = |w|, `w_hat` = w / b, `inv_2ab` =
    /// 1/(2ab), and the triangle is solved in link k−1's frame.
    pub fixed: bool,
    pub w: V2,
    pub b: f64,
    pub w_hat: V2,
    pub inv_2ab: f64,
    /// Constants of the fixed triangle's solution, so that the hot paths
    /// do not recompute them: a + b, a − b, a², a² + b², a b, σ a b, −σ b,
    /// and σ J ŵ.
    pub a_plus_b: f64,
    pub a_minus_b: f64,
    pub aa: f64,
    pub a2b2: f64,
    pub ab: f64,
    pub sigma_ab: f64,
    pub neg_sigma_b: f64,
    pub sigma_jw: V2,
    /// x_dir is the identity (X on the child's positive x axis).
    pub x_dir_identity: bool,
    /// The pivot, P and X lie on their frames' x axes (y = 0): lets the
    /// hot paths skip half of a rotation.
    pub pivot_on_axis: bool,
    pub p_on_axis: bool,
    pub x_on_axis: bool,
}

impl Tri {
    pub const NONE: Tri = Tri {
        pivot: V2::new(0.0, 0.0),
        p_on: On::Link(0),
        p: V2::new(0.0, 0.0),
        x: V2::new(1.0, 0.0),
        a: 1.0,
        x_dir: Rot::IDENTITY,
        sigma: 1.0,
        fixed: false,
        w: V2::new(1.0, 0.0),
        b: 1.0,
        w_hat: V2::new(1.0, 0.0),
        inv_2ab: 0.5,
        a_plus_b: 2.0,
        a_minus_b: 0.0,
        aa: 1.0,
        a2b2: 2.0,
        ab: 1.0,
        sigma_ab: 1.0,
        neg_sigma_b: -1.0,
        sigma_jw: V2::new(0.0, 1.0),
        x_dir_identity: true,
        pivot_on_axis: true,
        p_on_axis: true,
        x_on_axis: true,
    };

    /// `parent` is the frame index of link k−1 (0 = base).
    pub fn new(pivot: V2, p_on: On, p: V2, x: V2, sigma: f64, parent: usize) -> Tri {
        let a = x.norm();
        let fixed = p_on == On::Link(parent);
        let w = p - pivot;
        let b = w.norm();
        let (w_hat, inv_2ab) = if fixed && b > 0.0 { (w / b, 0.5 / (a * b)) } else { (V2::new(1.0, 0.0), 0.5) };
        let x_dir = Rot { c: x[0] / a, s: x[1] / a };
        Tri {
            pivot,
            p_on,
            p,
            x,
            a,
            x_dir,
            sigma,
            fixed,
            w,
            b,
            w_hat,
            inv_2ab,
            // Each as the hot paths would compute it, operation by operation.
            a_plus_b: a + b,
            a_minus_b: a - b,
            aa: a * a,
            a2b2: a * a + b * b,
            ab: a * b,
            sigma_ab: sigma * a * b,
            neg_sigma_b: -sigma * b,
            sigma_jw: V2::new(-w_hat.y * sigma, w_hat.x * sigma),
            x_dir_identity: x_dir == Rot::IDENTITY,
            pivot_on_axis: pivot.y == 0.0,
            p_on_axis: p.y == 0.0,
            x_on_axis: x.y == 0.0,
        }
    }
}

/// How a joint is driven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Drive {
    /// The cylinder's rod pin is on link k: one triangle (pivot, barrel
    /// pin, rod pin).
    Direct(Tri),
    /// Through a four-bar: the cylinder turns the rocker (triangle rocker
    /// pivot, barrel pin, linkage pin), the coupler turns link k (triangle
    /// joint pivot, linkage pin, coupler pin).
    FourBar {
        rocker: Tri,
        coupler: Tri,
        /// Coupler length, m.
        coupler_len: f64,
        rocker_body: MassProps,
        coupler_body: MassProps,
        /// The strokes at which both triangles close, from the stroke scan
        /// at compile time (reported in errors), m.
        domain: (f64, f64),
    },
}

/// One joint k of the chain with its link, loop and cylinder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Joint {
    /// Link k's body (the payload merged in for the last link).
    pub body: MassProps,
    pub drive: Drive,
    /// The barrel's pin: on link `p_link` at `p`.
    pub p_link: usize,
    pub p: V2,
    /// Pin-to-pin length at zero stroke, m.
    pub l0: f64,
    /// The stroke's travel, m.
    pub stroke: (f64, f64),
    pub barrel: MassProps,
    pub rod: MassProps,
    /// For errors.
    pub loop_ref: LoopRef,
    pub coordinate: Name,
}

impl Joint {
    pub const NONE: Joint = Joint {
        body: MassProps::NONE,
        drive: Drive::Direct(Tri::NONE),
        p_link: 0,
        p: V2::new(0.0, 0.0),
        l0: 1.0,
        stroke: (0.0, 0.0),
        barrel: MassProps::NONE,
        rod: MassProps::NONE,
        loop_ref: LoopRef { number: 0, name: Name::EMPTY },
        coordinate: Name::EMPTY,
    };

    /// Link k's pivot in link k−1's frame.
    #[inline]
    pub fn pivot(&self) -> V2 {
        match &self.drive {
            Drive::Direct(t) => t.pivot,
            Drive::FourBar { coupler, .. } => coupler.pivot,
        }
    }
}

/// A named point: on which frame, where.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FrameRef {
    Base,
    Link(usize),
    Rocker(usize),
}

/// The compiled arm.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Mechanism {
    /// K, the number of links (1..=6).
    pub k: usize,
    /// Whether q starts with a slew angle.
    pub slew: bool,
    /// Slew limits, rad (±∞ if unlimited).
    pub slew_limits: (f64, f64),
    pub g: f64,
    pub margin: f64,
    /// The base frame's origin in the arm plane, m.
    pub base_origin: V2,
    /// The base's body (potential energy; its slew moment).
    pub base_body: MassProps,
    /// m ρ_c² + yy of the base: its moment about the slew axis, kg·m².
    pub base_slew_moment: f64,
    pub joints: [Joint; MAX_LINKS],
    /// The tool point in link K's frame, m.
    pub tool: V2,
    /// Names of q's entries, for errors.
    pub coordinate_names: [Name; MAX_COORDS],
    /// Every loop is local (see [`crate::algorithms::rnea`]): dynamics take the
    /// Newton–Euler route.
    pub local: bool,
}

impl Mechanism {
    /// n, the number of active coordinates.
    #[inline]
    pub fn n(&self) -> usize {
        self.k + self.slew as usize
    }

    /// Index in q of stroke k (0-based link index).
    #[inline]
    pub fn stroke_index(&self, k: usize) -> usize {
        k + self.slew as usize
    }

    /// The joints in use.
    #[inline]
    pub fn joints(&self) -> &[Joint] {
        &self.joints[..self.k]
    }
}

/// Whether every loop of `m` is local: each loop's fixed pins (barrel pin,
/// rocker pivot) sit on the link its joint hangs from (docs/model.md §5).
pub(crate) fn is_local(m: &Mechanism) -> bool {
    m.joints().iter().all(|j| match &j.drive {
        Drive::Direct(t) => t.fixed,
        Drive::FourBar { rocker, .. } => rocker.fixed,
    }) && m.k <= MAX_LINKS
}
