//! Random valid arms.
//!
//! Each candidate is built from a chosen *home pose*: random link lengths
//! and joint angles place every link; the pins are random points of their
//! links, so each cylinder's pin-to-pin length at home is known and its
//! stroke range is a small interval around the home stroke; each assembly
//! mode is the side its pin lies on at home. K is 1 to 4, the base slews or
//! not, each loop is direct or a four-bar, each barrel pin sits on the
//! parent link or (from the second link on) on an earlier link or the base
//! — the non-local case, which sends the dynamics through the
//! partial-velocity sweep instead of Newton–Euler. Masses, centres,
//! inertia tensors (a box's principal moments turned in the plane: always
//! a real body), slender rods, point masses, massless parts and payloads
//! are random. The description is written as JSON (so the generator does
//! not depend on the Rust struct layout) and kept only if
//! `Arm::from_description` accepts it.

use crate::arms::geometry::{add, cross, norm, rot, sin_at, sub, Frame2, P2};
use crate::arms::{Rng, Worst};
use hydroarm::{Arm, Coords, Description};
use serde_json::{json, Map, Value};
use std::f64::consts::PI;
use std::sync::OnceLock;

/// How many random arms the suite runs on.
pub const COUNT: usize = 240;

/// What the generator chose for one loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopKind {
    pub four_bar: bool,
    /// The barrel pin's frame (0 = base), and the parent's.
    pub barrel_frame: usize,
    pub parent: usize,
    /// Modes: direct or rocker, then coupler (four-bar only).
    pub mode: f64,
    pub coupler_mode: f64,
}

impl LoopKind {
    pub fn local(&self) -> bool {
        self.barrel_frame == self.parent
    }
}

/// One accepted random arm.
pub struct RandomArm {
    /// The generator's seed: `candidate(seed, k)` rebuilds this arm when a
    /// failure needs it under a debugger (the checks print the description).
    #[allow(dead_code)]
    pub seed: u64,
    pub desc: Description,
    pub arm: Arm,
    pub loops: Vec<LoopKind>,
    /// The home q (slew 0 or the middle of its range; the home strokes).
    pub home_q: Coords,
    /// The home joint angles of each link relative to its parent, and the
    /// four-bar rockers' angles relative to their parent (rad).
    pub home_theta: Vec<f64>,
    pub home_rocker: Vec<Option<f64>>,
    pub summary: String,
}

impl RandomArm {
    pub fn local(&self) -> bool {
        self.loops.iter().all(|l| l.local())
    }
}

fn pt(p: P2) -> Value {
    json!([p[0], p[1]])
}

fn side(s: f64) -> &'static str {
    if s > 0.0 { "left" } else { "right" }
}

/// A random rigid body's inertia about its centre: a box's principal
/// moments m(b² + c²)/12 …, turned by a random angle in the plane (so xy is
/// the tensor's off-diagonal entry of a real body).
fn inertia(rng: &mut Rng, m: f64, size: f64, full: bool) -> Value {
    let (a, b, c) = (rng.uniform(0.05, 1.0) * size, rng.uniform(0.05, 0.5) * size, rng.uniform(0.05, 0.5) * size);
    let (ixx, iyy, izz) = (m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0);
    if !full {
        return json!({ "zz": izz });
    }
    let al: f64 = rng.uniform(-PI, PI);
    let (s, co) = al.sin_cos();
    let xx = co * co * ixx + s * s * iyy;
    let yy = s * s * ixx + co * co * iyy;
    let xy = co * s * (ixx - iyy);
    json!({ "zz": izz, "xx": xx, "yy": yy, "xy": xy })
}

/// A link's, rocker's or coupler's body: slender rod of length `len`, a
/// centre with a full or zz-only inertia, a point mass, or nothing.
fn body(rng: &mut Rng, mass: f64, len: f64, massless_ok: bool) -> Value {
    let r = rng.unit();
    if massless_ok && r < 0.15 {
        return json!({});
    }
    if r < 0.35 {
        return json!({ "mass": mass, "length": len });
    }
    let com = [rng.uniform(0.1, 0.9) * len, rng.uniform(-0.2, 0.2) * len];
    if r < 0.45 {
        return json!({ "mass": mass, "com": pt(com) });
    }
    json!({ "mass": mass, "com": pt(com), "inertia": inertia(rng, mass, len, r > 0.6) })
}

/// A cylinder's barrel and rod: slender rods that fit the travel
/// (each ≤ the shortest pin-to-pin length, together ≥ the longest), bodies
/// with a centre, or massless.
fn cylinder_parts(rng: &mut Rng, lmin: f64, lmax: f64) -> (Value, Value) {
    let r = rng.unit();
    let (mb, mr) = (rng.uniform(2.0, 40.0), rng.uniform(1.0, 20.0));
    if r < 0.45 {
        let lb = lmin * rng.uniform(0.7, 1.0);
        let lr_lo = (lmax - lb).max(0.6 * lmin) * (1.0 + 1e-9);
        let lr = rng.uniform(lr_lo.min(lmin), lmin);
        (json!({ "mass": mb, "length": lb }), json!({ "mass": mr, "length": lr }))
    } else if r < 0.75 {
        let cb = [rng.uniform(0.1, 0.5) * lmin, rng.uniform(-0.03, 0.03)];
        let cr = [rng.uniform(0.1, 0.5) * lmin, 0.0];
        let full = rng.chance(0.5);
        let ib = inertia(rng, mb, lmin, full);
        (json!({ "mass": mb, "com": pt(cb), "inertia": ib }), json!({ "mass": mr, "com": pt(cr) }))
    } else {
        (json!({}), json!({}))
    }
}

/// One candidate from a seed: the description as JSON, with what the
/// generator chose.
fn candidate(seed: u64, k: usize) -> Option<(Value, Vec<LoopKind>, Vec<f64>, Vec<f64>, Vec<Option<f64>>)> {
    let mut rng = Rng::new(seed);
    let slews = rng.chance(0.5);
    let base_origin = [rng.uniform(-0.5, 0.5), rng.uniform(0.0, 1.5)];
    // Frame 0 is the base; frame i + 1 is link i.
    let mut frames = vec![Frame2 { o: base_origin, phi: 0.0 }];
    let mut sizes = vec![1.0];
    let mut points: Vec<Map<String, Value>> = vec![Map::new()];
    let mut links = Vec::new();
    let mut kinds = Vec::new();
    let (mut home_d, mut home_theta, mut home_rocker) = (Vec::new(), Vec::new(), Vec::new());
    let add_point = |points: &mut Vec<Map<String, Value>>, frame: usize, name: String, p: P2| {
        points[frame].insert(name, pt(p));
    };
    let rvec = |rng: &mut Rng, len: f64| rot(rng.uniform(-PI, PI), [len, 0.0]);
    for i in 0..k {
        let parent = i;
        let size = rng.uniform(0.5, 2.5);
        // The pivot: a point of the base, or the far end of the previous link.
        let pivot = if i == 0 {
            [rng.uniform(-0.3, 0.3), rng.uniform(0.2, 1.0)]
        } else {
            let s = sizes[parent];
            [s, rng.uniform(-0.1, 0.1) * s]
        };
        add_point(&mut points, parent, format!("O{i}"), pivot);
        let theta = rng.uniform(-PI, PI);
        let o = frames[parent].at(pivot);
        let me = Frame2 { o, phi: frames[parent].phi + theta };
        frames.push(me);
        sizes.push(size);
        points.push(Map::new());
        // The barrel pin: on the parent near the pivot, or anywhere on an
        // earlier frame.
        let barrel_frame = if i >= 1 && rng.chance(0.45) { rng.below(parent) } else { parent };
        let ps = sizes[barrel_frame];
        let p_local = if barrel_frame == parent {
            add(pivot, { let l = rng.uniform(0.15, 0.6) * sizes[parent]; rvec(&mut rng, l) })
        } else if barrel_frame == 0 {
            [rng.uniform(-0.5, 0.5), rng.uniform(0.0, 1.2)]
        } else {
            [rng.uniform(0.1, 0.9) * ps, rng.uniform(-0.3, 0.3) * ps]
        };
        let p = frames[barrel_frame].at(p_local);
        add_point(&mut points, barrel_frame, format!("P{i}"), p_local);
        let four_bar = rng.chance(0.35);
        let cyl_name = format!("cyl{i}");
        let mut cylinder = Map::new();
        cylinder.insert("name".into(), json!(cyl_name));
        if rng.chance(0.5) {
            cylinder.insert("coordinate".into(), json!(format!("d{i}")));
        }
        if rng.chance(0.3) {
            cylinder.insert("loop".into(), json!(format!("loop_{i}")));
        }
        cylinder.insert("from".into(), json!(format!("P{i}")));
        let (len, kind, linkage) = if !four_bar {
            let x_local = [rng.uniform(0.15, 0.7) * size, rng.uniform(-0.25, 0.25) * size];
            let x = me.at(x_local);
            let len = norm(sub(x, p));
            if len < 0.1 || sin_at(x, p, o) < 0.3 {
                return None;
            }
            let mode = cross(sub(p, o), sub(x, o)).signum();
            add_point(&mut points, i + 1, format!("X{i}"), x_local);
            cylinder.insert("to".into(), json!(format!("X{i}")));
            cylinder.insert("mode".into(), json!(side(mode)));
            home_rocker.push(None);
            (len, LoopKind { four_bar, barrel_frame, parent, mode, coupler_mode: 0.0 }, None)
        } else {
            let sp = sizes[parent];
            let j_local = add(pivot, { let l = rng.uniform(0.15, 0.5) * sp; rvec(&mut rng, l) });
            let j = frames[parent].at(j_local);
            let r = rng.uniform(0.1, 0.35) * sp;
            let alpha = rng.uniform(-PI, PI);
            let h = add(j, rot(alpha, [r, 0.0]));
            let k_local = { let l = rng.uniform(0.08, 0.3) * size; rvec(&mut rng, l) };
            let kp = me.at(k_local);
            let c = norm(sub(kp, h));
            let len = norm(sub(h, p));
            if len < 0.1 || c < 0.05 || sin_at(h, p, j) < 0.3 || sin_at(kp, h, o) < 0.3 || norm(sub(j, o)) < 0.02 {
                return None;
            }
            let mode = cross(sub(p, j), sub(h, j)).signum();
            let coupler_mode = cross(sub(h, o), sub(kp, o)).signum();
            add_point(&mut points, parent, format!("J{i}"), j_local);
            add_point(&mut points, i + 1, format!("K{i}"), k_local);
            cylinder.insert("to".into(), json!(format!("H{i}")));
            let (rm, cm) = (rng.uniform(1.0, 30.0), rng.uniform(1.0, 20.0));
            let rocker_body = body(&mut rng, rm, r, true);
            let coupler_body = body(&mut rng, cm, c, true);
            let lk = json!({
                "name": format!("fb{i}"),
                "rocker_pivot": format!("J{i}"),
                "pin": format!("H{i}"),
                "coupler_pin": format!("K{i}"),
                "rocker_length": r,
                "coupler_length": c,
                "rocker_mode": side(mode),
                "coupler_mode": side(coupler_mode),
                "rocker": rocker_body,
                "coupler": coupler_body,
            });
            home_rocker.push(Some(crate::arms::wrap(alpha - frames[parent].phi)));
            (len, LoopKind { four_bar, barrel_frame, parent, mode, coupler_mode }, Some(lk))
        };
        let l0 = len * rng.uniform(0.55, 0.85);
        let s_home = len - l0;
        let (lo, hi) = (s_home - rng.uniform(0.02, 0.1) * len, s_home + rng.uniform(0.02, 0.1) * len);
        cylinder.insert("closed_length".into(), json!(l0));
        cylinder.insert("stroke".into(), json!([lo, hi]));
        let (barrel, rod) = cylinder_parts(&mut rng, l0 + lo, l0 + hi);
        cylinder.insert("barrel".into(), barrel);
        cylinder.insert("rod".into(), rod);
        let mass = rng.uniform(5.0, 300.0);
        let mut link = match body(&mut rng, mass, size, false) {
            Value::Object(m) => m,
            _ => unreachable!(),
        };
        link.insert("name".into(), json!(format!("L{i}")));
        link.insert("pivot".into(), json!(format!("O{i}")));
        link.insert("cylinder".into(), Value::Object(cylinder));
        if let Some(lk) = linkage {
            link.insert("linkage".into(), lk);
        }
        if rng.chance(0.3) {
            let q = [rng.uniform(0.0, 1.0) * size, rng.uniform(-0.3, 0.3) * size];
            add_point(&mut points, i + 1, format!("Q{i}"), q);
        }
        links.push(link);
        kinds.push(kind);
        home_d.push(s_home);
        home_theta.push(crate::arms::wrap(theta));
    }
    let last = k;
    add_point(&mut points, last, "T".into(), [sizes[last], rng.uniform(-0.2, 0.2) * sizes[last]]);
    for (i, link) in links.iter_mut().enumerate() {
        link.insert("points".into(), Value::Object(points[i + 1].clone()));
    }
    let mut desc = Map::new();
    desc.insert("name".into(), json!(format!("random-{seed}")));
    desc.insert("tool".into(), json!("T"));
    if rng.chance(0.3) {
        desc.insert("g".into(), json!(rng.uniform(1.0, 20.0)));
    }
    if rng.chance(0.3) {
        desc.insert("dead_point_margin".into(), json!(rng.uniform(0.003, 0.05)));
    }
    let mut slew_mid = 0.0;
    if slews {
        let mut s = Map::new();
        if rng.chance(0.5) {
            s.insert("name".into(), json!("swing"));
        }
        if rng.chance(0.6) {
            let (lo, hi) = (-rng.uniform(0.5, 3.4), rng.uniform(0.5, 3.4));
            s.insert("min".into(), json!(lo));
            s.insert("max".into(), json!(hi));
            slew_mid = 0.5 * (lo + hi);
        }
        desc.insert("slew".into(), Value::Object(s));
    }
    let mut base = Map::new();
    base.insert("origin".into(), pt(base_origin));
    if rng.chance(0.7) {
        let m = rng.uniform(10.0, 2000.0);
        base.insert("mass".into(), json!(m));
        base.insert("com".into(), pt([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)]));
        if rng.chance(0.5) {
            base.insert("inertia".into(), inertia(&mut rng, m, 1.0, true));
        }
    }
    base.insert("points".into(), Value::Object(points[0].clone()));
    desc.insert("base".into(), Value::Object(base));
    desc.insert("links".into(), Value::Array(links.into_iter().map(Value::Object).collect()));
    if rng.chance(0.6) {
        let m = rng.uniform(0.0, 400.0);
        let mut p = Map::new();
        p.insert("mass".into(), json!(m));
        if rng.chance(0.4) {
            p.insert("inertia".into(), { let full = rng.chance(0.5); inertia(&mut rng, m, 0.5, full) });
        }
        desc.insert("payload".into(), Value::Object(p));
    }
    let mut q = vec![];
    if slews {
        q.push(slew_mid);
    }
    q.extend(home_d);
    Some((Value::Object(desc), kinds, q, home_theta, home_rocker))
}

/// Generation statistics.
#[derive(Debug, Default)]
pub struct Stats {
    pub tried: usize,
    pub geometry_rejected: usize,
    pub arm_rejected: usize,
    pub reasons: std::collections::BTreeMap<String, usize>,
}

static ARMS: OnceLock<(Vec<RandomArm>, Stats)> = OnceLock::new();

fn generate() -> (Vec<RandomArm>, Stats) {
    let mut out = Vec::new();
    let mut stats = Stats::default();
    let mut seed = 0u64;
    // A quarter of the arms for each K = 1 … 4.
    let mut per_k = [0usize; 5];
    while out.len() < COUNT {
        seed += 1;
        let k = 1 + (seed % 4) as usize;
        if per_k[k] >= COUNT / 4 {
            continue;
        }
        stats.tried += 1;
        assert!(seed < 400 * COUNT as u64, "the generator accepts too few arms: {stats:?}");
        let Some((v, loops, q, home_theta, home_rocker)) = candidate(seed, k) else {
            stats.geometry_rejected += 1;
            continue;
        };
        let desc: Description = serde_json::from_value(v).unwrap_or_else(|e| panic!("seed {seed}: the generated JSON is not a description: {e}"));
        match Arm::from_description(desc.clone()) {
            Ok(arm) => {
                per_k[k] += 1;
                let kinds: String = loops.iter().map(|l| match (l.four_bar, l.local()) {
                    (false, true) => 'd',
                    (false, false) => 'D',
                    (true, true) => 'f',
                    (true, false) => 'F',
                }).collect();
                let summary = format!("seed {seed}, K = {}, {}, loops {kinds}", loops.len(), if arm.slews() { "slewing" } else { "fixed" });
                out.push(RandomArm { seed, desc, arm, loops, home_q: Coords::from_slice(&q).unwrap(), home_theta, home_rocker, summary });
            }
            Err(e) => {
                stats.arm_rejected += 1;
                let key = match &e {
                    hydroarm::Error::InvalidDescription { field, requirement, .. } => {
                        let f: String = field.chars().filter(|c| !c.is_ascii_digit()).collect();
                        let r: String = requirement.chars().take_while(|c| !c.is_ascii_digit() && *c != '[').collect();
                        format!("{f}: {r}")
                    }
                    other => format!("{other}"),
                };
                *stats.reasons.entry(key).or_default() += 1;
            }
        }
    }
    (out, stats)
}

/// The random arms, generated once per test binary.
pub fn random_arms() -> &'static [RandomArm] {
    &ARMS.get_or_init(generate).0
}

/// The generator covers what the issue asks for: K = 1 … 4, slewing and
/// fixed bases, both loop kinds, barrel pins on the parent and on an
/// earlier link (both dynamics routes), both assembly modes of every
/// triangle kind, payloads; and at least [`COUNT`] accepted arms.
#[test]
fn generator_covers_the_class() {
    let arms = random_arms();
    let stats = &ARMS.get().unwrap().1;
    println!(
        "[general] random arms: {} accepted of {} candidates ({} rejected by the generator's own geometry checks, {} by Arm::from_description)",
        arms.len(),
        stats.tried,
        stats.geometry_rejected,
        stats.arm_rejected
    );
    for (r, c) in &stats.reasons {
        println!("[general]   rejected by the core: {c:4} × {r}");
    }
    assert!(arms.len() >= 200);
    let count = |f: &dyn Fn(&RandomArm) -> bool| arms.iter().filter(|a| f(a)).count();
    let loops = || arms.iter().flat_map(|a| a.loops.iter());
    let mut table = Vec::new();
    for k in 1..=4 {
        table.push((format!("K = {k}"), count(&|a| a.loops.len() == k)));
    }
    table.push(("slewing".into(), count(&|a| a.arm.slews())));
    table.push(("fixed base".into(), count(&|a| !a.arm.slews())));
    table.push(("all loops local (Newton-Euler route)".into(), count(&|a| a.local())));
    table.push(("some loop non-local (partial-velocity route)".into(), count(&|a| !a.local())));
    table.push(("non-local, barrel on the base".into(), count(&|a| a.loops.iter().any(|l| !l.local() && l.barrel_frame == 0))));
    table.push(("non-local, barrel on an earlier link".into(), count(&|a| a.loops.iter().any(|l| !l.local() && l.barrel_frame > 0))));
    table.push(("with payload".into(), count(&|a| a.desc.payload.mass > 0.0)));
    table.push(("direct loops, left".into(), loops().filter(|l| !l.four_bar && l.mode > 0.0).count()));
    table.push(("direct loops, right".into(), loops().filter(|l| !l.four_bar && l.mode < 0.0).count()));
    table.push(("four-bars, rocker left".into(), loops().filter(|l| l.four_bar && l.mode > 0.0).count()));
    table.push(("four-bars, rocker right".into(), loops().filter(|l| l.four_bar && l.mode < 0.0).count()));
    table.push(("four-bars, coupler left".into(), loops().filter(|l| l.four_bar && l.coupler_mode > 0.0).count()));
    table.push(("four-bars, coupler right".into(), loops().filter(|l| l.four_bar && l.coupler_mode < 0.0).count()));
    table.push(("non-local direct loops".into(), loops().filter(|l| !l.four_bar && !l.local()).count()));
    table.push(("non-local four-bars".into(), loops().filter(|l| l.four_bar && !l.local()).count()));
    for (what, n) in &table {
        println!("[general]   {what:<48} {n:4}");
        assert!(*n >= 5, "the random arms have only {n} of: {what}");
    }
}

/// Closing the loops at the home strokes gives back the home pose the
/// generator built the arm from (its own geometry, independent of the core):
/// every joint angle and every rocker angle, to 1e-12 rad.
#[test]
fn closure_at_home_is_the_home_pose() {
    let mut w = Worst::new("closure at the home strokes = home pose (rad)", 1e-12);
    for r in random_arms() {
        let cl = r.arm.closure(&r.home_q).unwrap_or_else(|e| panic!("{}: {e}", r.summary));
        let mut at = 0;
        for (i, l) in r.loops.iter().enumerate() {
            w.add(crate::arms::wrap(cl.z[at] - r.home_theta[i]).abs(), || format!("{} loop {i} joint", r.summary));
            if l.four_bar {
                let rk = r.home_rocker[i].unwrap();
                w.add(crate::arms::wrap(cl.z[at + 2] - rk).abs(), || format!("{} loop {i} rocker", r.summary));
                at += 4;
            } else {
                at += 2;
            }
        }
    }
    w.finish();
}
