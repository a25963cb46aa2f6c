//! An independent planar model of an arm, written from the file format's
//! documentation alone (no model code of the crate): frames from the
//! strokes by the law of cosines, every body's centre of mass, the
//! potential energy Π(d) = g Σ m h and the tool point. Used to check the
//! core's holding forces by virtual work and its forward kinematics.
//!
//! Conventions (from `hydroarm::description`): the arm plane has axes
//! (ρ forward, h up); the base frame sits at `base.origin`, unrotated; link
//! k's frame at its pivot (a point of link k−1). A direct cylinder's
//! triangle is (pivot O, barrel pin P, rod pin X on link k), `mode` the side
//! of the line O → P that X lies on (left = counter-clockwise). A four-bar:
//! the rocker turns about J (link k−1) with the linkage pin H at
//! (rocker_length, 0) of its frame, |H − P| = closed_length + d and
//! `rocker_mode` the side of J → P that H lies on; the coupler H → K
//! (K on link k) has `coupler_length`, `coupler_mode` the side of O → H
//! that K lies on. Barrel: frame at P, x towards the rod's pin; rod: frame
//! at the rod's pin, x towards P; rocker: frame at J, x towards H;
//! coupler: frame at H, x towards K. A body's centre: `length`/2 on its x
//! axis (slender rod), else `com`, else its origin.
#![allow(dead_code)]

use hydroarm::description::{Body, Side};
use hydroarm::Description;
use std::collections::BTreeMap;

pub type P2 = [f64; 2];

pub fn add(a: P2, b: P2) -> P2 {
    [a[0] + b[0], a[1] + b[1]]
}
pub fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}
pub fn mul(a: P2, s: f64) -> P2 {
    [a[0] * s, a[1] * s]
}
pub fn cross(a: P2, b: P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
pub fn norm(a: P2) -> f64 {
    a[0].hypot(a[1])
}
pub fn angle(a: P2) -> f64 {
    a[1].atan2(a[0])
}
/// `p` turned by φ.
pub fn rot(phi: f64, p: P2) -> P2 {
    let (s, c) = phi.sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}
pub fn sign(s: Side) -> f64 {
    match s {
        Side::Left => 1.0,
        Side::Right => -1.0,
    }
}

/// A frame of the plane: origin and angle of its x axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame2 {
    pub o: P2,
    pub phi: f64,
}

impl Frame2 {
    pub fn at(&self, local: P2) -> P2 {
        add(self.o, rot(self.phi, local))
    }
}

/// The direction from O of a triangle's moving pin at distance `a` from O
/// and `l` from P, on side σ of O → P; `None` where the triangle cannot
/// close.
pub fn triangle(o: P2, p: P2, a: f64, l: f64, sigma: f64) -> Option<P2> {
    let w = sub(p, o);
    let b = norm(w);
    let c = (a * a + b * b - l * l) / (2.0 * a * b);
    if !(c.abs() <= 1.0) {
        return None;
    }
    let gamma = c.acos();
    Some(rot(sigma * gamma, mul(w, 1.0 / b)))
}

/// |sin| of the angle at X between X − P and X − O.
pub fn sin_at(x: P2, p: P2, o: P2) -> f64 {
    let (u, v) = (sub(x, p), sub(x, o));
    (cross(u, v) / (norm(u) * norm(v))).abs()
}

/// One loop solved in the plane.
#[derive(Debug, Clone, Copy)]
pub struct LoopPose {
    /// Barrel pin P and rod pin (X, or the linkage pin H), world.
    pub p: P2,
    pub rod_pin: P2,
    /// Four-bar: the rocker's frame and the coupler pin K.
    pub rocker: Option<Frame2>,
    pub k: Option<P2>,
    /// |sin| of the transmission angles (cylinder's triangle, coupler's).
    pub sin_mu: [f64; 2],
}

/// The arm solved at strokes d.
#[derive(Debug, Clone)]
pub struct Pose {
    /// Frame 0 the base, frame k link k.
    pub frames: Vec<Frame2>,
    pub loops: Vec<LoopPose>,
}

/// name → (frame, local point) of every named point of the links and base.
pub fn point_table(d: &Description) -> BTreeMap<String, (usize, P2)> {
    let mut t = BTreeMap::new();
    for (n, p) in &d.base.points {
        t.insert(n.clone(), (0, *p));
    }
    for (i, l) in d.links.iter().enumerate() {
        for (n, p) in &l.points {
            t.insert(n.clone(), (i + 1, *p));
        }
    }
    t
}

/// Closes every loop at strokes `d` by the law of cosines; `None` where a
/// triangle cannot close.
pub fn solve(desc: &Description, d: &[f64]) -> Option<Pose> {
    let pts = point_table(desc);
    let mut frames = vec![Frame2 { o: desc.base.origin, phi: 0.0 }];
    let mut loops = Vec::new();
    for (i, l) in desc.links.iter().enumerate() {
        let parent = frames[i];
        let (pf, pl) = pts[&l.pivot];
        assert_eq!(pf, i, "pivot of link {i} is not on its parent");
        let o = parent.at(pl);
        let (bf, bl) = pts[&l.cylinder.from];
        let p = frames[bf].at(bl);
        let len = l.cylinder.closed_length + d[i];
        match &l.linkage {
            None => {
                let (_, xl) = pts[&l.cylinder.to];
                let sigma = sign(l.cylinder.mode.expect("direct cylinder mode"));
                let u = triangle(o, p, norm(xl), len, sigma)?;
                let x = add(o, mul(u, norm(xl)));
                let phi = angle(u) - angle(xl);
                frames.push(Frame2 { o, phi });
                loops.push(LoopPose { p, rod_pin: x, rocker: None, k: None, sin_mu: [sin_at(x, p, o), 1.0] });
            }
            Some(lk) => {
                let (jf, jl) = pts[&lk.rocker_pivot];
                assert_eq!(jf, i);
                let j = parent.at(jl);
                let ur = triangle(j, p, lk.rocker_length, len, sign(lk.rocker_mode))?;
                let h = add(j, mul(ur, lk.rocker_length));
                let (_, kl) = pts[&lk.coupler_pin];
                let uk = triangle(o, h, norm(kl), lk.coupler_length, sign(lk.coupler_mode))?;
                let k = add(o, mul(uk, norm(kl)));
                let phi = angle(uk) - angle(kl);
                frames.push(Frame2 { o, phi });
                loops.push(LoopPose {
                    p,
                    rod_pin: h,
                    rocker: Some(Frame2 { o: j, phi: angle(ur) }),
                    k: Some(k),
                    sin_mu: [sin_at(h, p, j), sin_at(k, h, o)],
                });
            }
        }
    }
    Some(Pose { frames, loops })
}

/// A body's centre in its own frame, and its mass.
fn centre(b: &Body) -> (f64, P2) {
    let c = match (b.length, b.com) {
        (Some(len), _) => [0.5 * len, 0.0],
        (None, Some(c)) => c,
        (None, None) => [0.0, 0.0],
    };
    (b.mass, c)
}

/// Every body's (mass, centre in the plane) at a pose: base, links (the
/// payload as a point mass at the tool), barrels, rods, rockers, couplers.
pub fn bodies(desc: &Description, pose: &Pose) -> Vec<(f64, P2)> {
    let pts = point_table(desc);
    let mut v = Vec::new();
    v.push((desc.base.mass, add(desc.base.origin, desc.base.com.unwrap_or([0.0, 0.0]))));
    for (i, l) in desc.links.iter().enumerate() {
        let f = pose.frames[i + 1];
        let (m, c) = centre(&Body { mass: l.mass, length: l.length, com: l.com, inertia: None });
        v.push((m, f.at(c)));
        let lp = &pose.loops[i];
        let to_rod = angle(sub(lp.rod_pin, lp.p));
        let (m, c) = centre(&l.cylinder.barrel);
        v.push((m, add(lp.p, rot(to_rod, c))));
        let (m, c) = centre(&l.cylinder.rod);
        v.push((m, add(lp.rod_pin, rot(to_rod + std::f64::consts::PI, c))));
        if let (Some(lk), Some(r), Some(k)) = (&l.linkage, lp.rocker, lp.k) {
            let (m, c) = centre(&lk.rocker);
            v.push((m, r.at(c)));
            let (m, c) = centre(&lk.coupler);
            v.push((m, add(lp.rod_pin, rot(angle(sub(k, lp.rod_pin)), c))));
        }
    }
    let last = desc.links.len();
    let (tf, tl) = pts[&desc.tool];
    assert_eq!(tf, last);
    v.push((desc.payload.mass, pose.frames[last].at(tl)));
    v
}

/// Π(d) = g Σ m h, J.
pub fn potential(desc: &Description, d: &[f64]) -> Option<f64> {
    let pose = solve(desc, d)?;
    Some(desc.g * bodies(desc, &pose).iter().map(|(m, c)| m * c[1]).sum::<f64>())
}

/// The tool point in the plane, and the last link's angle (the pitch).
pub fn tool(desc: &Description, d: &[f64]) -> Option<(P2, f64)> {
    let pose = solve(desc, d)?;
    let pts = point_table(desc);
    let (tf, tl) = pts[&desc.tool];
    Some((pose.frames[tf].at(tl), pose.frames[tf].phi))
}
