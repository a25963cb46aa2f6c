//! Arm descriptions decoded from fuzz bytes: the paper's flat parameters
//! edited field by field, structurally valid random arms (1 to 6 links,
//! direct drives and four-bars, barrel pins on earlier links), malformed
//! descriptions (bad numbers, wrong references, empty and duplicate names,
//! broken structure) and malformed TOML/JSON text; and the check that a
//! validation error names a field of its input.

use crate::bytes::Bytes;
use hydroarm::description::{Base, Body, Circuit, Cylinder, CylinderHydraulics, Description, EndStop, Friction, Inertia, Link, Linkage, Payload, Side, Slew, Valve};
use hydroarm::{AssemblyMode, Params};
use std::collections::BTreeMap;
use std::f64::consts::PI;

// ---------------------------------------------------------------------
// The paper's flat parameters.

/// A parameter set: the paper's, with a few fields edited (scaled, or set
/// to a decoded value), geometry kept consistent or not, modes chosen.
pub fn params(b: &mut Bytes) -> Params {
    let mut p = Params::default();
    let edits = b.u8() % 6;
    for _ in 0..edits {
        let field = b.below(28);
        let old = p.numeric()[field].1;
        let value = match b.u8() % 4 {
            // A factor near 1: mostly a valid arm of another size.
            0 | 1 => old * (0.5 + b.unit()),
            2 => b.f64(-1.0, 2.0),
            _ => b.f64(-1e3, 1e3),
        };
        set_param(&mut p, field, value);
    }
    // Keep l10 + l11 = l1 and l23 + l21 = l2 most of the time.
    if !b.one_in(4) {
        p.l1 = p.l10 + p.l11;
        p.l2 = p.l23 + p.l21;
    }
    let mode = |f: bool| if f { AssemblyMode::Flipped } else { AssemblyMode::Reference };
    let flags = b.u8();
    p.loop1_mode = mode(flags & 1 == 1);
    p.loop2_mode = mode(flags & 2 == 2);
    p
}

/// Sets numeric parameter `i` in the order of [`Params::numeric`].
pub fn set_param(p: &mut Params, i: usize, v: f64) {
    let fields: [&mut f64; 28] = [
        &mut p.l1,
        &mut p.l10,
        &mut p.l11,
        &mut p.l2,
        &mut p.l21,
        &mut p.l22,
        &mut p.l23,
        &mut p.l3,
        &mut p.l4,
        &mut p.l5,
        &mut p.l51,
        &mut p.l6,
        &mut p.l7,
        &mut p.m1,
        &mut p.m2,
        &mut p.m3,
        &mut p.m4,
        &mut p.m5,
        &mut p.m6,
        &mut p.m7,
        &mut p.g,
        &mut p.theta1_min,
        &mut p.theta1_max,
        &mut p.d4_min,
        &mut p.d4_max,
        &mut p.d7_min,
        &mut p.d7_max,
        &mut p.dead_point_margin,
    ];
    if let Some(slot) = fields.into_iter().nth(i) {
        *slot = v;
    }
}

// ---------------------------------------------------------------------
// Structurally valid random arms.

/// Numbers of a random arm: uniform in their range, or (with probability
/// `fuzz`/256 each) a fuzzed value that may be out of range or not finite.
struct Gen<'b, 'a> {
    b: &'b mut Bytes<'a>,
    fuzz: u8,
}

impl Gen<'_, '_> {
    fn x(&mut self, lo: f64, hi: f64) -> f64 {
        self.b.fuzzed(lo, hi, self.fuzz)
    }
    fn angle(&mut self) -> f64 {
        self.x(-PI, PI)
    }
    fn side(&mut self) -> Side {
        if self.b.bool() { Side::Left } else { Side::Right }
    }
    fn polar(&mut self, r: f64) -> [f64; 2] {
        let a = self.angle();
        [r * a.cos(), r * a.sin()]
    }
    /// A body of mass `m` and size `len`: a slender rod, or a centre of
    /// mass with an inertia (zz only, or a full in-plane tensor).
    fn body(&mut self, m: f64, len: f64) -> Body {
        match self.b.u8() % 4 {
            0 | 1 => Body::rod(m, len),
            2 => Body { mass: m, length: None, com: Some([self.x(0.2, 0.8) * len, self.x(-0.2, 0.2) * len]), inertia: Some(self.inertia(m * len * len)) },
            _ => Body { mass: m, length: None, com: Some([self.x(0.0, 1.0) * len, self.x(-0.3, 0.3) * len]), inertia: None },
        }
    }
    fn inertia(&mut self, scale: f64) -> Inertia {
        let zz = self.x(0.01, 0.2) * scale;
        if self.b.bool() {
            Inertia { zz, xx: None, yy: None, xy: 0.0 }
        } else {
            // A real body: xx + yy >= zz etc. A thin plate in the plane
            // has zz = xx + yy; scaling xx, yy up keeps the inequalities.
            let f = self.x(0.0, 1.0);
            let (xx, yy) = (zz * f * self.x(1.0, 1.3), zz * (1.0 - f) * self.x(1.0, 1.3));
            let xy = self.x(-0.9, 0.9) * (xx * yy).sqrt();
            Inertia { zz, xx: Some(xx), yy: Some(yy), xy }
        }
    }
}

/// The third side of a triangle whose sides a and b meet at the included
/// angle γ (the cosine law).
fn side(a: f64, b: f64, gamma: f64) -> f64 {
    (a * a + b * b - 2.0 * a * b * gamma.cos()).max(0.0).sqrt()
}

fn norm(p: [f64; 2]) -> f64 {
    p[0].hypot(p[1])
}

fn add(p: [f64; 2], q: [f64; 2]) -> [f64; 2] {
    [p[0] + q[0], p[1] + q[1]]
}

/// A cylinder spanning pin-to-pin lengths [l1, l2]: closed length and
/// stroke, with barrel and rod bodies that fit the travel where they are
/// slender rods.
fn cylinder(g: &mut Gen, name: String, from: String, to: String, l1: f64, l2: f64, mode: Option<Side>) -> Cylinder {
    let l0 = l1 * g.x(0.5, 0.95);
    let stroke = [l1 - l0, l2 - l0];
    let (barrel, rod) = match g.b.u8() % 4 {
        // Slender rods: each at most l1 long, together at least l2.
        0 | 1 if 2.0 * l1 >= l2 => {
            let len = l1 * g.x(0.5 * l2 / l1, 1.0);
            (Body::rod(g.x(0.0, 60.0), len), Body::rod(g.x(0.0, 30.0), len))
        }
        2 => {
            let barrel = Body { mass: g.x(0.0, 60.0), length: None, com: Some([0.3 * l1, 0.0]), inertia: Some(Inertia { zz: g.x(0.0, 2.0), xx: None, yy: None, xy: 0.0 }) };
            (barrel, Body::default())
        }
        _ => (Body::default(), Body::default()),
    };
    let coordinate = if g.b.one_in(3) { Some(format!("{name}_stroke")) } else { None };
    Cylinder { name, coordinate, loop_name: None, from, to, closed_length: l0, stroke, mode, barrel, rod, hydraulics: None }
}

/// A hydraulic circuit (constant pressure or constant flow).
fn circuit(g: &mut Gen) -> Circuit {
    let pump = g.b.one_in(3);
    Circuit {
        supply_pressure: g.x(5e6, 3e7),
        tank_pressure: g.x(0.0, 5e5),
        back_pressure: if g.b.one_in(4) { Some(g.x(0.0, 1e6)) } else { None },
        bulk_modulus: g.x(5e8, 2e9),
        cavitation_pressure: g.x(1e4, 2e5),
        pump_flow: if pump { Some(g.x(1e-4, 2e-3)) } else { None },
        supply_volume: if pump && g.b.bool() { Some(g.x(1e-4, 1e-2)) } else { None },
    }
}

/// One cylinder's hydraulic data.
fn cylinder_hydraulics(g: &mut Gen) -> CylinderHydraulics {
    let bore = g.x(0.03, 0.2);
    let coulomb = g.x(0.0, 500.0);
    CylinderHydraulics {
        bore,
        rod_diameter: bore * g.x(0.3, 0.8),
        dead_volume_a: g.x(1e-6, 1e-3),
        dead_volume_b: g.x(1e-6, 1e-3),
        hose_volume: g.x(0.0, 1e-3),
        leakage: if g.b.bool() { g.x(0.0, 1e-12) } else { 0.0 },
        relief_pressure: g.x(1e7, 4e7),
        relief_valves: Default::default(),
        hose_bulk_modulus: if g.b.one_in(4) { Some(g.x(2e8, 2e9)) } else { None },
        wall_bulk_modulus: None,
        anti_cavitation: None,
        friction: if g.b.bool() {
            Friction {
                viscous: g.x(0.0, 5e3),
                coulomb,
                stiction: if g.b.bool() { Some(coulomb * g.x(1.0, 2.0)) } else { None },
                stribeck_velocity: if g.b.bool() { Some(g.x(1e-3, 0.1)) } else { None },
                smoothing_velocity: if g.b.bool() { Some(g.x(1e-4, 1e-2)) } else { None },
            }
        } else {
            Friction::default()
        },
        end_stop: EndStop { stiffness: g.x(0.0, 1e8), damping: g.x(0.0, 1e5) },
        valve: Valve { nominal_flow: g.x(1e-4, 2e-3), nominal_pressure_drop: g.x(1e5, 1e7), laminar_pressure_drop: if g.b.bool() { Some(g.x(1e3, 1e6)) } else { None }, return_flow: if g.b.one_in(4) { Some(g.x(1e-4, 2e-3)) } else { None } },
    }
}

/// A random arm of the class: 1 to 6 links, each driven directly or by a
/// four-bar, barrel pins on the previous link or (placed where the
/// distance to the pivot stays nearly fixed) on the link before it,
/// optional slew, base mass, payload, points of interest. Its stroke
/// ranges are chosen inside the strokes at which each loop closes away
/// from its dead points, so most such arms build; with `fuzz` > 0 some
/// numbers are fuzzed (out of range, not finite, extreme).
pub fn random(b: &mut Bytes) -> Description {
    let fuzz = match b.u8() % 8 {
        0..=4 => 0,
        5 | 6 => 4,
        _ => 64,
    };
    let mut g = Gen { b, fuzz };
    let k = 1 + g.b.below(6);
    let scale = g.x(0.2, 5.0);
    let slew = match g.b.u8() % 3 {
        0 => None,
        1 => Some(Slew { name: "slew".into(), min: None, max: None }),
        _ => {
            let lo = -g.x(0.2, 3.0);
            Some(Slew { name: "theta1".into(), min: Some(lo), max: Some(g.x(0.2, 3.0)) })
        }
    };
    // frames[0]: the base; frames[j]: link j (1-based). Points by name.
    let mut frames: Vec<BTreeMap<String, [f64; 2]>> = vec![BTreeMap::new(); k + 1];
    let pivot0 = [g.x(-0.3, 0.3) * scale, g.x(0.0, 0.8) * scale];
    frames[0].insert("O1".into(), pivot0);
    let mut lens = Vec::with_capacity(k);
    let mut partial = g.b.one_in(4);
    let mut links = Vec::with_capacity(k);
    for i in 0..k {
        let len = scale * g.x(0.3, 1.5);
        lens.push(len);
        let parent = i; // frame index of the parent
        let pivot_name = format!("O{}", i + 1);
        let pivot = frames[parent][&pivot_name];
        // The link's own points: the next pivot (or the tool), points of
        // interest.
        let tip = [len, g.x(-0.2, 0.2) * len];
        if i + 1 < k {
            frames[i + 1].insert(format!("O{}", i + 2), tip);
        } else {
            frames[i + 1].insert("T".into(), tip);
        }
        for j in 0..g.b.u8() % 3 {
            let p = [g.x(-0.5, 1.2) * len, g.x(-0.5, 0.5) * len];
            frames[i + 1].insert(format!("Q{}_{j}", i + 1), p);
        }
        // A barrel pin on the link before the parent, at the parent's own
        // pivot (plus a little): its distance from this pivot then stays
        // the parent's length (within the offset) whatever the joints do.
        let earlier = i >= 1 && g.b.one_in(4);
        if earlier {
            partial = true;
        }
        let four_bar = g.b.one_in(3);
        let lname = format!("link{}", i + 1);
        let cname = format!("cyl{}", i + 1);
        let (cyl, linkage) = if !four_bar {
            // Triangle: pivot O, barrel pin P, rod pin X on this link.
            let (from, b_side) = if earlier {
                let o_prev = frames[i - 1][&format!("O{i}")];
                let p = add(o_prev, g.polar(0.02 * lens[i - 1]));
                frames[i - 1].insert(format!("P{}", i + 1), p);
                (format!("P{}", i + 1), norm(pivot))
            } else {
                let bb = len * g.x(0.15, 0.8);
                let p = add(pivot, g.polar(bb));
                frames[parent].insert(format!("P{}", i + 1), p);
                (format!("P{}", i + 1), bb)
            };
            let a = b_side * g.x(0.4, 2.5);
            let x = g.polar(a);
            frames[i + 1].insert(format!("X{}", i + 1), x);
            let g1 = g.x(0.3, 1.2);
            let g2 = (g1 + g.x(0.3, 1.6)).min(2.85);
            let (l1, l2) = (side(a, b_side, g1), side(a, b_side, g2));
            let mode = Some(g.side());
            (cylinder(&mut g, cname, from, format!("X{}", i + 1), l1, l2, mode), None)
        } else {
            // Four-bar: rocker pivot R on the parent at distance e from O,
            // barrel pin G, rocker length r, coupler pin K on this link at
            // kk from O, coupler length c: with r <= e/2, kk = f r
            // (f in [1.3, 2]) and c = e + (f - 1) r u (|u| <= 1/2) the
            // coupler triangle closes at every rocker angle.
            let e = len * g.x(0.2, 0.6);
            let rp = add(pivot, g.polar(e));
            frames[parent].insert(format!("R{}", i + 1), rp);
            let r = e * g.x(0.25, 0.5);
            let (from, b_side) = if earlier {
                let o_prev = frames[i - 1][&format!("O{i}")];
                let p = add(o_prev, g.polar(0.02 * lens[i - 1]));
                frames[i - 1].insert(format!("G{}", i + 1), p);
                (format!("G{}", i + 1), norm(rp))
            } else {
                let bb = r * g.x(1.0, 3.0);
                let p = add(rp, g.polar(bb));
                frames[parent].insert(format!("G{}", i + 1), p);
                (format!("G{}", i + 1), bb)
            };
            let f = g.x(1.3, 2.0);
            let kk = f * r;
            let c = e + (f - 1.0) * r * g.x(-0.5, 0.5);
            let kp = g.polar(kk);
            frames[i + 1].insert(format!("K{}", i + 1), kp);
            let g1 = g.x(0.3, 1.2);
            let g2 = (g1 + g.x(0.3, 1.6)).min(2.85);
            let (l1, l2) = (side(r, b_side, g1), side(r, b_side, g2));
            let pin = format!("H{}", i + 1);
            let cyl = cylinder(&mut g, cname, from, pin.clone(), l1, l2, None);
            let rocker = if g.b.bool() { Body::rod(g.x(0.0, 10.0), r) } else { Body::default() };
            let coupler = if g.b.bool() { Body::rod(g.x(0.0, 10.0), c) } else { Body::default() };
            let lk = Linkage {
                name: format!("linkage{}", i + 1),
                rocker_pivot: format!("R{}", i + 1),
                pin,
                coupler_pin: format!("K{}", i + 1),
                rocker_length: r,
                coupler_length: c,
                rocker_mode: g.side(),
                coupler_mode: g.side(),
                rocker,
                coupler,
            };
            (cyl, Some(lk))
        };
        let mass = g.x(1.0, 400.0) * scale;
        let body = g.body(mass, len);
        let mut cyl = cyl;
        if g.b.one_in(4) {
            cyl.loop_name = Some(format!("loop{}", i + 1));
        }
        links.push(Link {
            name: lname,
            pivot: pivot_name,
            mass: body.mass,
            length: body.length,
            com: body.com,
            inertia: body.inertia,
            points: BTreeMap::new(),
            cylinder: cyl,
            linkage,
        });
    }
    for (i, l) in links.iter_mut().enumerate() {
        l.points = std::mem::take(&mut frames[i + 1]);
    }
    let base = {
        let mass = if g.b.bool() { g.x(0.0, 2000.0) } else { 0.0 };
        let com = if mass > 0.0 || g.b.one_in(4) { Some([g.x(-0.5, 0.5) * scale, g.x(0.0, 0.5) * scale]) } else { None };
        let inertia = if com.is_some() && g.b.bool() { Some(g.inertia(mass.max(1.0) * scale * scale)) } else { None };
        let origin = if g.b.bool() { [g.x(-0.5, 0.5) * scale, g.x(0.0, 1.0) * scale] } else { [0.0, 0.0] };
        Base { origin, mass, com, inertia, points: std::mem::take(&mut frames[0]) }
    };
    let payload = match g.b.u8() % 4 {
        0 => Payload { mass: g.x(0.0, 500.0), inertia: None },
        1 => Payload { mass: g.x(0.0, 500.0), inertia: Some(g.inertia(10.0)) },
        _ => Payload::default(),
    };
    let hydraulics = if g.b.one_in(4) {
        for l in &mut links {
            l.cylinder.hydraulics = Some(cylinder_hydraulics(&mut g));
        }
        Some(circuit(&mut g))
    } else {
        None
    };
    Description {
        name: format!("random-{k}"),
        source: String::new(),
        g: if g.b.bool() { 9.81 } else { g.x(0.0, 20.0) },
        dead_point_margin: if g.b.bool() { 0.01 } else { g.x(1e-4, 0.05) },
        tool: "T".into(),
        allow_partial_assembly: partial,
        slew,
        base,
        links,
        payload,
        hydraulics,
        carrier: None,
    }
}

// ---------------------------------------------------------------------
// Malformed descriptions.

/// Calls `f` on every number of `d` that is there (optional ones only if
/// set).
fn visit_numbers(d: &mut Description, f: &mut dyn FnMut(&mut f64)) {
    fn inertia(i: &mut Inertia, f: &mut dyn FnMut(&mut f64)) {
        f(&mut i.zz);
        if let Some(v) = &mut i.xx {
            f(v);
        }
        if let Some(v) = &mut i.yy {
            f(v);
        }
        f(&mut i.xy);
    }
    fn body(b: &mut Body, f: &mut dyn FnMut(&mut f64)) {
        f(&mut b.mass);
        if let Some(v) = &mut b.length {
            f(v);
        }
        if let Some(c) = &mut b.com {
            c.iter_mut().for_each(&mut *f);
        }
        if let Some(i) = &mut b.inertia {
            inertia(i, f);
        }
    }
    f(&mut d.g);
    f(&mut d.dead_point_margin);
    if let Some(s) = &mut d.slew {
        if let Some(v) = &mut s.min {
            f(v);
        }
        if let Some(v) = &mut s.max {
            f(v);
        }
    }
    d.base.origin.iter_mut().for_each(&mut *f);
    f(&mut d.base.mass);
    if let Some(c) = &mut d.base.com {
        c.iter_mut().for_each(&mut *f);
    }
    if let Some(i) = &mut d.base.inertia {
        inertia(i, f);
    }
    d.base.points.values_mut().flatten().for_each(&mut *f);
    for l in &mut d.links {
        f(&mut l.mass);
        if let Some(v) = &mut l.length {
            f(v);
        }
        if let Some(c) = &mut l.com {
            c.iter_mut().for_each(&mut *f);
        }
        if let Some(i) = &mut l.inertia {
            inertia(i, f);
        }
        l.points.values_mut().flatten().for_each(&mut *f);
        let c = &mut l.cylinder;
        f(&mut c.closed_length);
        c.stroke.iter_mut().for_each(&mut *f);
        body(&mut c.barrel, f);
        body(&mut c.rod, f);
        if let Some(h) = &mut c.hydraulics {
            for v in [&mut h.bore, &mut h.rod_diameter, &mut h.dead_volume_a, &mut h.dead_volume_b, &mut h.hose_volume, &mut h.leakage, &mut h.relief_pressure] {
                f(v);
            }
            f(&mut h.friction.viscous);
            f(&mut h.friction.coulomb);
            for v in [&mut h.friction.stiction, &mut h.friction.stribeck_velocity, &mut h.friction.smoothing_velocity, &mut h.valve.laminar_pressure_drop, &mut h.valve.return_flow].into_iter().flatten() {
                f(v);
            }
            f(&mut h.end_stop.stiffness);
            f(&mut h.end_stop.damping);
            f(&mut h.valve.nominal_flow);
            f(&mut h.valve.nominal_pressure_drop);
        }
        if let Some(lk) = &mut l.linkage {
            f(&mut lk.rocker_length);
            f(&mut lk.coupler_length);
            body(&mut lk.rocker, f);
            body(&mut lk.coupler, f);
        }
    }
    f(&mut d.payload.mass);
    if let Some(i) = &mut d.payload.inertia {
        inertia(i, f);
    }
    if let Some(h) = &mut d.hydraulics {
        f(&mut h.supply_pressure);
        f(&mut h.tank_pressure);
        f(&mut h.bulk_modulus);
        f(&mut h.cavitation_pressure);
        for v in [&mut h.back_pressure, &mut h.pump_flow, &mut h.supply_volume].into_iter().flatten() {
            f(v);
        }
    }
}

/// Calls `f` on every reference to a point by name.
fn visit_refs(d: &mut Description, f: &mut dyn FnMut(&mut String)) {
    f(&mut d.tool);
    for l in &mut d.links {
        f(&mut l.pivot);
        f(&mut l.cylinder.from);
        f(&mut l.cylinder.to);
        if let Some(lk) = &mut l.linkage {
            f(&mut lk.rocker_pivot);
            f(&mut lk.pin);
            f(&mut lk.coupler_pin);
        }
    }
}

/// Calls `f` on every name that must be an identifier (and most of them
/// unique): slew, links, cylinders, coordinates, loops, linkages.
fn visit_names(d: &mut Description, f: &mut dyn FnMut(&mut String)) {
    if let Some(s) = &mut d.slew {
        f(&mut s.name);
    }
    for l in &mut d.links {
        f(&mut l.name);
        f(&mut l.cylinder.name);
        if let Some(c) = &mut l.cylinder.coordinate {
            f(c);
        }
        if let Some(c) = &mut l.cylinder.loop_name {
            f(c);
        }
        if let Some(lk) = &mut l.linkage {
            f(&mut lk.name);
        }
    }
}

fn count_numbers(d: &mut Description) -> usize {
    let mut n = 0;
    visit_numbers(d, &mut |_| n += 1);
    n
}

/// Every point name of `d` (base, links, linkage pins).
pub fn point_names(d: &Description) -> Vec<String> {
    let mut v: Vec<String> = d.base.points.keys().cloned().collect();
    for l in &d.links {
        v.extend(l.points.keys().cloned());
        if let Some(lk) = &l.linkage {
            v.push(lk.pin.clone());
        }
    }
    v
}

/// A name that breaks the identifier rule, or an empty one.
fn bad_name(b: &mut Bytes) -> String {
    const BAD: [&str; 10] = ["", " ", "1abc", "a b", "a.b", "a-b", "é", "x\"y", "[0]", "links[0].name"];
    match b.u8() % 3 {
        0 => "".into(),
        1 => BAD[b.below(BAD.len())].into(),
        // Longer than the 32 characters an identifier may have.
        _ => "n".repeat(33 + b.below(40)),
    }
}

/// One mutation of `d`: a number set to a value that breaks it, a
/// reference to a point that does not exist or sits on the wrong link, an
/// empty, invalid or duplicate name, or a broken structure.
pub fn mutate(b: &mut Bytes, d: &mut Description) {
    let names = point_names(d);
    match b.u8() % 12 {
        // A number: NaN, an infinity, huge, subnormal, zero, negative, ...
        0..=2 => {
            let n = count_numbers(d);
            let target = b.below(n);
            let value = if b.bool() { b.special() } else { b.f64(-10.0, 10.0) };
            let mut i = 0;
            visit_numbers(d, &mut |x| {
                if i == target {
                    *x = value;
                }
                i += 1;
            });
        }
        // A reference to a point: unknown, empty, another frame's, a link's
        // name.
        3 | 4 => {
            let mut n = 0;
            visit_refs(d, &mut |_| n += 1);
            let target = b.below(n);
            let value = match b.u8() % 4 {
                0 => "nope".to_string(),
                1 => String::new(),
                2 => d.links.first().map(|l| l.name.clone()).unwrap_or_default(),
                _ => names.get(b.below(names.len())).cloned().unwrap_or_default(),
            };
            let mut i = 0;
            visit_refs(d, &mut |s| {
                if i == target {
                    *s = value.clone();
                }
                i += 1;
            });
        }
        // A name: empty, not an identifier, too long, or a duplicate.
        5 | 6 => {
            let mut all = Vec::new();
            visit_names(d, &mut |s| all.push(s.clone()));
            let target = b.below(all.len());
            let value = if b.bool() { bad_name(b) } else { all.get(b.below(all.len())).cloned().unwrap_or_default() };
            let mut i = 0;
            visit_names(d, &mut |s| {
                if i == target {
                    *s = value.clone();
                }
                i += 1;
            });
            // A coordinate or loop name given where it was defaulted.
            let li = b.below(d.links.len().max(1));
            if let Some(l) = d.links.get_mut(li) {
                match b.u8() % 4 {
                    0 => l.cylinder.coordinate = Some(value),
                    1 => l.cylinder.loop_name = Some(value),
                    _ => {}
                }
            }
        }
        // A point: renamed to a bad name, or a duplicate of another
        // frame's point.
        7 => {
            let frame = b.below(d.links.len() + 1);
            let map = if frame == 0 { &mut d.base.points } else { &mut d.links[frame - 1].points };
            let name = if b.bool() { bad_name(b) } else { names.get(b.below(names.len())).cloned().unwrap_or_default() };
            let at = [b.f64(-2.0, 2.0), b.f64(-2.0, 2.0)];
            if b.bool()
                && let Some(old) = map.keys().nth(b.below(map.len())).cloned()
            {
                let p = map.remove(&old).unwrap_or(at);
                map.insert(name, p);
            } else {
                map.insert(name, at);
            }
        }
        // The chain: no links, too many, one removed, two swapped.
        8 => match b.u8() % 4 {
            0 => d.links.clear(),
            1 => {
                while d.links.len() < 7 + b.below(3) {
                    let Some(last) = d.links.last().cloned() else { break };
                    d.links.push(last);
                }
            }
            2 if !d.links.is_empty() => {
                let i = b.below(d.links.len());
                d.links.remove(i);
            }
            _ if d.links.len() >= 2 => {
                let (i, j) = (b.below(d.links.len()), b.below(d.links.len()));
                d.links.swap(i, j);
            }
            _ => d.links.clear(),
        },
        // A loop: linkage removed or added, mode set or missing, stroke
        // reversed, a barrel pin on a later link, the tool on an earlier
        // link.
        9 => {
            if d.links.is_empty() {
                return;
            }
            let i = b.below(d.links.len());
            let later = d.links.get(i + 1).and_then(|l| l.points.keys().next().cloned());
            let first_point = d.links[i].points.keys().next().cloned().unwrap_or_default();
            let l = &mut d.links[i];
            match b.u8() % 8 {
                0 => l.linkage = None,
                1 => {
                    if l.linkage.is_none() {
                        l.linkage = Some(Linkage {
                            name: "added".into(),
                            rocker_pivot: l.pivot.clone(),
                            pin: l.cylinder.to.clone(),
                            coupler_pin: first_point,
                            rocker_length: 0.3,
                            coupler_length: 0.3,
                            rocker_mode: Side::Left,
                            coupler_mode: Side::Right,
                            rocker: Body::default(),
                            coupler: Body::default(),
                        });
                    }
                }
                2 => l.cylinder.mode = if l.cylinder.mode.is_some() { None } else { Some(Side::Left) },
                3 => l.cylinder.stroke.swap(0, 1),
                4 => {
                    if let Some(p) = later {
                        l.cylinder.from = p;
                    }
                }
                5 => d.tool = first_point,
                6 => {
                    l.cylinder.stroke[1] = l.cylinder.stroke[0];
                }
                _ => {
                    if let Some(lk) = &mut l.linkage {
                        lk.pin = l.cylinder.from.clone();
                    }
                }
            }
        }
        // A body: length and com both, mass without either, an inertia no
        // body has, a huge mass.
        10 => {
            let i = b.below(d.links.len() + 2);
            let which = b.u8() % 5;
            let body: Option<&mut Body> = match d.links.get_mut(i) {
                Some(l) => Some(match b.u8() % 3 {
                    0 => &mut l.cylinder.barrel,
                    1 => &mut l.cylinder.rod,
                    _ => match &mut l.linkage {
                        Some(lk) => &mut lk.rocker,
                        None => &mut l.cylinder.rod,
                    },
                }),
                None => None,
            };
            match (body, which) {
                (Some(body), 0) => {
                    body.length = Some(0.5);
                    body.com = Some([0.1, 0.0]);
                }
                (Some(body), 1) => *body = Body { mass: 5.0, length: None, com: None, inertia: None },
                (Some(body), 2) => *body = Body { mass: 5.0, length: None, com: Some([0.0, 0.0]), inertia: Some(Inertia { zz: 10.0, xx: Some(1.0), yy: Some(1.0), xy: 0.0 }) },
                (Some(body), 3) => *body = Body { mass: 5.0, length: None, com: Some([0.0, 0.0]), inertia: Some(Inertia { zz: 2.0, xx: Some(1.0), yy: Some(1.0), xy: 5.0 }) },
                (Some(body), _) => {
                    body.mass = 1e99;
                    if body.length.is_none() && body.com.is_none() {
                        body.length = Some(1e59);
                    }
                }
                (None, 0) => {
                    d.base.mass = 10.0;
                    d.base.com = None;
                }
                (None, 1) => d.payload = Payload { mass: b.f64(-1.0, 1e3), inertia: Some(Inertia { zz: b.f64(-1.0, 10.0), xx: Some(b.f64(-1.0, 10.0)), yy: None, xy: b.f64(-1.0, 1.0) }) },
                (None, _) => {
                    d.links.iter_mut().for_each(|l| {
                        l.mass = 0.0;
                        l.length = None;
                        l.com = None;
                        l.inertia = None;
                    });
                    d.links.iter_mut().for_each(|l| {
                        l.cylinder.barrel = Body::default();
                        l.cylinder.rod = Body::default();
                    });
                    d.payload = Payload::default();
                }
            }
        }
        // The arm as a whole: too many points, slew limits reversed, slew
        // name taken by a stroke, partial assembly toggled.
        _ => match b.u8() % 6 {
            4 => {
                // Hydraulic data: the circuit or one cylinder's removed, or
                // a cylinder's given without a circuit.
                let i = b.below(d.links.len().max(1));
                match (b.u8() % 3, d.links.get_mut(i)) {
                    (0, _) => d.hydraulics = None,
                    (1, Some(l)) => l.cylinder.hydraulics = None,
                    (_, Some(l)) => l.cylinder.hydraulics = Some(cylinder_hydraulics(&mut Gen { b, fuzz: 16 })),
                    _ => {}
                }
            }
            5 => {
                // A circuit for an arm whose cylinders have no data.
                d.hydraulics = Some(circuit(&mut Gen { b, fuzz: 16 }));
            }
            0 => {
                for j in 0..(60 + b.below(20)) {
                    d.base.points.insert(format!("extra{j}"), [0.1 * j as f64, 1.0]);
                }
            }
            1 => d.slew = Some(Slew { name: "slew".into(), min: Some(1.0), max: Some(if b.bool() { 1.0 } else { -1.0 }) }),
            2 => {
                let name = d.links.first().map(|l| l.coordinate_name().to_string()).unwrap_or_default();
                d.slew = Some(Slew { name, min: None, max: None });
            }
            _ => d.allow_partial_assembly = !d.allow_partial_assembly,
        },
    }
}

// ---------------------------------------------------------------------
// Malformed text.

/// Tokens that a value of a TOML or JSON file may be replaced with.
const WORDS: [&str; 28] = [
    "nan", "inf", "-inf", "+inf", "NaN", "1e400", "-1e400", "1e-400", "1e-310", "-0.0", "0", "-1", "\"0.7\"", "true", "[0.7]", "[]", "[1, 2, 3]", "{}",
    "null", "0x10", "1_000.5", ".5", "", "\"left\"", "\"sideways\"", "left", "\"\"", "\"nope\"",
];

/// Text of an arm file (TOML or JSON; a description or flat parameters),
/// mutated: a value replaced, a line deleted (a missing field), duplicated
/// (a duplicate key) or inserted, the text cut short, bytes replaced, or
/// the raw input bytes. Returns the text and whether it is JSON.
pub fn text(b: &mut Bytes, base: &Description) -> (String, bool) {
    let json = b.bool();
    let kind = b.u8() % 8;
    if kind == 0 {
        return (b.rest_text(), json);
    }
    let original = match b.u8() % 4 {
        0 if !json => hydroarm::presets::text(hydroarm::presets::NAMES[b.below(3)]).unwrap_or_default().to_string(),
        1 => {
            let p = params(b);
            if json { p.to_json_string() } else { p.to_toml_string() }.unwrap_or_default()
        }
        _ => if json { base.to_json_string() } else { base.to_toml_string() }.unwrap_or_default(),
    };
    let mut lines: Vec<String> = original.lines().map(str::to_string).collect();
    let edits = 1 + b.u8() % 3;
    for _ in 0..edits {
        if lines.is_empty() {
            break;
        }
        let i = b.below(lines.len());
        match b.u8() % 8 {
            // A value replaced.
            0..=2 => {
                let sep = if json { ':' } else { '=' };
                let with_value: Vec<usize> = (0..lines.len()).filter(|&j| lines[j].contains(sep)).collect();
                if with_value.is_empty() {
                    continue;
                }
                let j = with_value[b.below(with_value.len())];
                let key = lines[j].split(sep).next().unwrap_or("").to_string();
                let comma = if json && lines[j].trim_end().ends_with(',') { "," } else { "" };
                let token = match b.u8() % 4 {
                    0 | 1 => WORDS[b.below(WORDS.len())].to_string(),
                    2 => format!("{:?}", b.f64(-1.0, 2.0)),
                    _ => format!("{:e}", b.f64(-1e3, 1e3)),
                };
                lines[j] = format!("{key}{sep} {token}{comma}");
            }
            // A line deleted: a field missing (or a table header).
            3 | 4 => {
                lines.remove(i);
            }
            // A line duplicated: a duplicate key.
            5 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            // A line inserted.
            6 => {
                const EXTRA: [&str; 8] = ["unknown = 1", "\"unknown\": 1,", "[[links]]", "[links.linkage]", "mode = \"left\"", "links = []", "[slew]", "points = { A = [0.0, 0.0] }"];
                lines.insert(i, EXTRA[b.below(EXTRA.len())].to_string());
            }
            // Cut short.
            _ => lines.truncate(i),
        }
    }
    let mut text = lines.join("\n");
    if b.one_in(8) && !text.is_empty() {
        // A byte replaced (on a character boundary).
        let mut at = b.below(text.len());
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        let c = (b.u8() % 95 + 32) as char;
        text.replace_range(at..at + text[at..].chars().next().map_or(0, char::len_utf8), &c.to_string());
    }
    (text, json)
}

// ---------------------------------------------------------------------
// Field paths.

/// Whether `field` names a field of `d`: a path such as `g`, `slew.min`,
/// `base.points.A`, `links[1].cylinder.stroke[0]`,
/// `links[2].linkage.rocker.mass`, `payload.inertia.zz`. Indices must be
/// in range, optional parents (slew, linkage) present, point names keys
/// of their frame; an optional leaf (e.g. a missing `mode`) may be absent.
pub fn names_a_field(d: &Description, field: &str) -> bool {
    fn inertia(rest: &str) -> bool {
        matches!(rest, "" | ".zz" | ".xx" | ".yy" | ".xy")
    }
    fn body(rest: &str) -> bool {
        match rest {
            "" | ".mass" | ".length" | ".com" => true,
            _ => rest.strip_prefix(".inertia").is_some_and(inertia),
        }
    }
    fn point(map: &BTreeMap<String, [f64; 2]>, rest: &str) -> bool {
        rest.strip_prefix(".points.").is_some_and(|name| map.contains_key(name))
    }
    match field {
        "name" | "source" | "g" | "dead_point_margin" | "tool" | "allow_partial_assembly" | "links" | "base" | "payload" | "hydraulics" => return true,
        _ => {}
    }
    if let Some(rest) = field.strip_prefix("slew") {
        return d.slew.is_some() && matches!(rest, "" | ".name" | ".min" | ".max");
    }
    if let Some(rest) = field.strip_prefix("base") {
        return match rest {
            ".origin" | ".mass" | ".com" | ".points" => true,
            _ => rest.strip_prefix(".inertia").is_some_and(inertia) || point(&d.base.points, rest),
        };
    }
    if let Some(rest) = field.strip_prefix("payload") {
        return rest == ".mass" || rest.strip_prefix(".inertia").is_some_and(inertia);
    }
    if let Some(rest) = field.strip_prefix("hydraulics") {
        return d.hydraulics.is_some()
            && matches!(rest, "" | ".supply_pressure" | ".tank_pressure" | ".back_pressure" | ".bulk_modulus" | ".cavitation_pressure" | ".pump_flow" | ".supply_volume");
    }
    let Some(rest) = field.strip_prefix("links[") else { return false };
    let Some((index, rest)) = rest.split_once(']') else { return false };
    let Ok(i) = index.parse::<usize>() else { return false };
    let Some(l) = d.links.get(i) else { return false };
    match rest {
        "" | ".name" | ".pivot" | ".mass" | ".length" | ".com" | ".points" | ".cylinder" | ".linkage" => return true,
        _ => {}
    }
    if let Some(r) = rest.strip_prefix(".inertia") {
        return inertia(r);
    }
    if rest.starts_with(".points.") {
        return point(&l.points, rest);
    }
    if let Some(r) = rest.strip_prefix(".cylinder.") {
        return match r {
            "name" | "coordinate" | "loop" | "from" | "to" | "closed_length" | "stroke" | "stroke[0]" | "stroke[1]" | "mode" => true,
            "hydraulics" => true,
            _ => {
                if let Some(h) = r.strip_prefix("hydraulics.") {
                    return l.cylinder.hydraulics.is_some()
                        && matches!(
                            h,
                            "bore" | "rod_diameter" | "dead_volume_a" | "dead_volume_b" | "hose_volume" | "leakage" | "relief_pressure" | "friction"
                                | "friction.viscous" | "friction.coulomb" | "friction.stiction" | "friction.stribeck_velocity"
                                | "friction.smoothing_velocity" | "end_stop" | "end_stop.stiffness" | "end_stop.damping" | "valve"
                                | "valve.nominal_flow" | "valve.nominal_pressure_drop" | "valve.laminar_pressure_drop" | "valve.return_flow"
                        );
                }
                r.strip_prefix("barrel").or_else(|| r.strip_prefix("rod")).is_some_and(body)
            }
        };
    }
    if let Some(r) = rest.strip_prefix(".linkage.") {
        return l.linkage.is_some()
            && match r {
                "name" | "rocker_pivot" | "pin" | "coupler_pin" | "rocker_length" | "coupler_length" | "rocker_mode" | "coupler_mode" => true,
                _ => r.strip_prefix("rocker").or_else(|| r.strip_prefix("coupler")).is_some_and(body),
            };
    }
    false
}

/// Whether `name` is a field of the flat parameter files.
pub fn names_a_param(name: &str) -> bool {
    Params::default().numeric().iter().any(|(n, _)| *n == name) || matches!(name, "loop1_mode" | "loop2_mode")
}
