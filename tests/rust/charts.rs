//! Load charts and digging forces (docs/model.md §11), each checked against
//! an independent route:
//!
//! - the centre of mass: its height against the potential energy, its
//!   horizontal place against the potential energy of the same arm turned
//!   by −90° in its plane (the base's points rotated about the base origin:
//!   heights become horizontal distances), its mass against the sum of the
//!   description's bodies;
//! - the hydraulic capacity: the arm rebuilt with that payload, hydraulic
//!   inverse dynamics at rest puts the binding chamber at its relief
//!   pressure (1e-9 relative) and no other above its own; a bisection on
//!   the payload over the `over_relief`-style test agrees;
//! - the tipping load: an independent moment sum about the reported line
//!   (the line's normal computed here) is zero;
//! - digging forces: virtual work with ∂E/∂d_k from finite differences of
//!   the tool position (Richardson, ~1e-12), the holding forces from
//!   `gravity` (the Newton–Euler route), tipping and slipping sums;
//! - lift capacity at a point: the pose reaches the point, a brute-force
//!   scan over pitches does not beat it;
//! - the carrier's rules, each error naming its field.

use crate::common::Rng;
use hydroarm::description::{Carrier, TippingLine};
use hydroarm::{presets, Arm, Chamber, Coords, Description, DigLimit, Error, Payload, Vector3};

/// The description's total mass of the bodies that turn with the slew.
fn total_mass(d: &Description) -> f64 {
    let mut m = d.base.mass + d.payload.mass;
    for l in &d.links {
        m += l.mass + l.cylinder.barrel.mass + l.cylinder.rod.mass;
        if let Some(k) = &l.linkage {
            m += k.rocker.mass + k.coupler.mass;
        }
    }
    m
}

/// The same arm turned by −90° in its plane about the base origin: every
/// base point (x, y) → (y, −x). The chain follows rigidly (joint angles
/// are relative to the base's axes), so a height h' of the turned arm is
/// o_h − (ρ − o_ρ) of the original.
fn turned(d: &Description) -> Description {
    let mut t = d.clone();
    for p in t.base.points.values_mut() {
        *p = [p[1], -p[0]];
    }
    if let Some(c) = &mut t.base.com {
        *c = [c[1], -c[0]];
    }
    t
}

/// (mass, centre of mass in the world) of the slewing structure by the
/// potential energies of the arm and of its turned twin.
fn com_by_energy(arm: &Arm, turned: &Arm, q: &Coords) -> (f64, Vector3) {
    let m = total_mass(arm.description());
    let g = arm.g();
    let zero = Coords::zeros(arm.n());
    let v = arm.energy(q, &zero).unwrap().potential;
    let vt = turned.energy(q, &zero).unwrap().potential;
    let o = arm.description().base.origin;
    let s_rho = m * (o[1] + o[0]) - vt / g;
    let (rho, h) = (s_rho / m, v / (g * m));
    let th = if arm.slews() { q[0] } else { 0.0 };
    (m, Vector3::new(rho * th.cos(), rho * th.sin(), h))
}

/// The outward unit normal of a tipping line and a point on it, computed
/// here from the description.
fn line_geometry(l: &TippingLine) -> ([f64; 2], [f64; 2]) {
    let t = [l.b[0] - l.a[0], l.b[1] - l.a[1]];
    let len = (t[0] * t[0] + t[1] * t[1]).sqrt();
    let mut n = [-t[1] / len, t[0] / len];
    // The slew axis (0, 0) must be on the inside: (0 − a)·n < 0.
    if -(l.a[0] * n[0] + l.a[1] * n[1]) > 0.0 {
        n = [-n[0], -n[1]];
    }
    (l.a, n)
}

/// Overturning moment (N·m) of weights and of a tool force about a line.
fn moment(l: &TippingLine, g: f64, weights: &[(f64, Vector3)], force: Option<(Vector3, Vector3)>) -> f64 {
    let (a, n) = line_geometry(l);
    let mut o = 0.0;
    for (m, c) in weights {
        o += m * g * ((c[0] - a[0]) * n[0] + (c[1] - a[1]) * n[1]);
    }
    if let Some((f, at)) = force {
        // Moment about the line's axis z × n of f applied at `at`.
        let r = Vector3::new(at[0] - a[0], at[1] - a[1], at[2]);
        let axis = Vector3::new(-n[1], n[0], 0.0);
        o += r.cross(&f).dot(&axis);
    }
    o
}

/// Each cylinder's holding range (N) from the description: meter-in, the
/// loaded chamber at relief, the other at the back pressure.
fn ranges(d: &Description) -> Vec<(f64, f64)> {
    let c = d.hydraulics.as_ref().unwrap();
    let p_r = c.back_pressure.unwrap_or(c.tank_pressure);
    d.links
        .iter()
        .map(|l| {
            let h = l.cylinder.hydraulics.as_ref().unwrap();
            let aa = std::f64::consts::PI * h.bore * h.bore / 4.0;
            let ab = std::f64::consts::PI * (h.bore * h.bore - h.rod_diameter * h.rod_diameter) / 4.0;
            (p_r * aa - h.relief_pressure * ab, h.relief_pressure * aa - p_r * ab)
        })
        .collect()
}

/// Random poses inside the travel, away from dead points.
fn poses(arm: &Arm, n: usize, seed: u64) -> Vec<Coords> {
    let mut rng = Rng::new(seed);
    (0..n).map(|_| crate::common::random_coords(arm, &mut rng, 0.05)).collect()
}

fn with_extra_payload(arm: &Arm, m: f64) -> Arm {
    let p = &arm.description().payload;
    arm.with_payload(Payload { mass: p.mass + m, inertia: p.inertia.clone() }).unwrap()
}

/// Whether every cylinder holds the arm at rest at q within relief
/// (hydraulic inverse dynamics, loaded chamber by the force's sign).
fn holds(arm: &Arm, q: &Coords, tol: f64) -> bool {
    let zero = Coords::zeros(arm.n());
    let h = arm.hydraulic_inverse_dynamics(q, &zero, &zero).unwrap();
    let d = arm.description();
    (0..arm.links()).all(|i| {
        let relief = d.links[i].cylinder.hydraulics.as_ref().unwrap().relief_pressure;
        let loaded = if h.force()[i] >= 0.0 { h.p_a()[i] } else { h.p_b()[i] };
        loaded <= relief * (1.0 + tol)
    })
}

#[test]
fn center_of_mass_matches_the_potential_energies() {
    let mut worst: f64 = 0.0;
    for name in presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        let tw = Arm::from_description(turned(arm.description())).unwrap();
        for q in poses(&arm, 40, 11) {
            let c = arm.center_of_mass(&q).unwrap();
            let (m, com) = com_by_energy(&arm, &tw, &q);
            assert!((c.mass - m).abs() <= 1e-12 * m, "{name}: mass {} vs {m}", c.mass);
            let err = (c.com - com).norm() / (1.0 + com.norm());
            worst = worst.max(err);
            assert!(err <= 1e-12, "{name} at {q:?}: com {:?} vs {com:?}", c.com);
        }
    }
    eprintln!("centre of mass vs potential energies: worst {worst:.2e}");
}

#[test]
fn hydraulic_capacity_puts_the_binding_chamber_at_relief() {
    let mut worst: f64 = 0.0;
    let mut bound = 0;
    for name in presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        let zero = Coords::zeros(arm.n());
        for q in poses(&arm, 30, 12) {
            let c = arm.capacity_at_pose(&q).unwrap();
            assert!(c.hydraulic >= 0.0);
            let Some((i, chamber)) = c.cylinder else { continue };
            if c.hydraulic == 0.0 {
                // The arm cannot hold itself here: that cylinder is over
                // relief with no payload at all.
                assert!(!holds(&arm, &q, 0.0), "{name}: capacity 0 but the arm holds");
                continue;
            }
            bound += 1;
            let loaded = with_extra_payload(&arm, c.hydraulic);
            let h = loaded.hydraulic_inverse_dynamics(&q, &zero, &zero).unwrap();
            let relief = arm.description().links[i].cylinder.hydraulics.as_ref().unwrap().relief_pressure;
            let p = match chamber {
                Chamber::A => h.p_a()[i],
                Chamber::B => h.p_b()[i],
            };
            let err = (p - relief).abs() / relief;
            worst = worst.max(err);
            assert!(err <= 1e-9, "{name} at {q:?}: cylinder {i} {chamber:?} at {p} Pa, relief {relief}");
            assert!(holds(&loaded, &q, 1e-9), "{name}: another chamber above relief at the capacity");
            assert!(!holds(&with_extra_payload(&arm, c.hydraulic * (1.0 + 1e-6) + 1e-6), &q, 0.0), "{name}: a larger payload still holds");
            // The rated capacity, ISO 10567.
            assert_eq!(c.rated, (0.87 * c.hydraulic).min(0.75 * c.tipping));
        }
    }
    assert!(bound > 60, "only {bound} poses with a bound capacity");
    eprintln!("hydraulic capacity: binding chamber vs relief, worst {worst:.2e} over {bound} poses");
}

#[test]
fn bisection_on_the_payload_agrees_with_the_hydraulic_capacity() {
    for name in presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        for q in poses(&arm, 4, 13) {
            let c = arm.capacity_at_pose(&q).unwrap();
            if !(c.hydraulic > 0.0 && c.hydraulic.is_finite()) {
                continue;
            }
            let (mut lo, mut hi) = (0.0, 1e5);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if holds(&with_extra_payload(&arm, mid), &q, 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            assert!((lo - c.hydraulic).abs() <= 1e-6 * c.hydraulic, "{name}: bisection {lo} vs {}", c.hydraulic);
        }
    }
}

#[test]
fn tipping_load_zeroes_the_moment_about_the_reported_line() {
    let arm = Arm::preset("compact-excavator").unwrap();
    let tw = Arm::from_description(turned(arm.description())).unwrap();
    let carrier = arm.description().carrier.clone().unwrap();
    let cc = Vector3::new(carrier.com[0], carrier.com[1], carrier.com[2]);
    let g = arm.g();
    let mut rng = Rng::new(14);
    let mut worst: f64 = 0.0;
    let mut lines_seen = std::collections::BTreeSet::new();
    for mut q in poses(&arm, 60, 14) {
        q[0] = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let c = arm.capacity_at_pose(&q).unwrap();
        let Some(li) = c.line else { continue };
        let (m, com) = com_by_energy(&arm, &tw, &q);
        let tool = arm.ee_position(&q).unwrap();
        let weights = [(m, com), (carrier.mass, cc), (c.tipping, tool)];
        let scale = g * (m + carrier.mass);
        for (j, l) in carrier.tipping_lines.iter().enumerate() {
            let o = moment(l, g, &weights, None);
            if j == li && c.tipping > 0.0 {
                worst = worst.max(o.abs() / scale);
                assert!(o.abs() <= 1e-9 * scale, "line {}: moment {o} N·m at the tipping load", l.name);
            } else {
                assert!(o <= 1e-9 * scale, "line {} tips first ({o} N·m)", l.name);
            }
        }
        lines_seen.insert(li);
    }
    assert!(lines_seen.len() >= 3, "poses tipped over only {lines_seen:?}");
    eprintln!("tipping moment at the tipping load: worst {worst:.2e} of the weight × 1 m");
}

/// ∂E/∂d_k by Richardson-extrapolated central differences of the tool
/// position.
fn de_dd(arm: &Arm, q: &Coords, i: usize) -> Vector3 {
    let e = |h: f64| {
        let (mut a, mut b) = (*q, *q);
        a[i] += h;
        b[i] -= h;
        (arm.ee_position(&a).unwrap() - arm.ee_position(&b).unwrap()) / (2.0 * h)
    };
    let h = 1e-4;
    (e(h / 2.0) * 4.0 - e(h)) / 3.0
}

#[test]
fn digging_forces_balance_by_virtual_work_and_meet_their_limit() {
    let arm = Arm::preset("compact-excavator").unwrap();
    let tw = Arm::from_description(turned(arm.description())).unwrap();
    let d = arm.description().clone();
    let carrier = d.carrier.clone().unwrap();
    let cc = Vector3::new(carrier.com[0], carrier.com[1], carrier.com[2]);
    let rg = ranges(&d);
    let g = arm.g();
    let s = arm.slews() as usize;
    let mut seen = std::collections::BTreeSet::new();
    let (mut worst_vw, mut worst_lim): (f64, f64) = (0.0, 0.0);
    for q in poses(&arm, 40, 15) {
        for k in 1..arm.links() {
            for dir in [1, -1] {
                let r = arm.digging_force(&q, k, dir).unwrap();
                let u = de_dd(&arm, &q, s + k);
                let relief = if dir > 0 { rg[k].1 } else { -rg[k].0 };
                let vw = (r.hydraulic * u.norm() - relief).abs() / relief;
                worst_vw = worst_vw.max(vw);
                assert!(vw <= 1e-9, "virtual work: {} N × {} vs {relief} N", r.hydraulic, u.norm());
                assert!((r.direction - u * (dir as f64 / u.norm())).norm() <= 1e-9);
                // Every limit at the reported force, through the plain API.
                let f = r.force;
                let g0 = arm.gravity(&q).unwrap();
                let jac: Vec<Vector3> = (0..arm.links()).map(|i| de_dd(&arm, &q, s + i)).collect();
                let scale = rg.iter().map(|(lo, hi)| hi.abs().max(lo.abs())).fold(0.0, f64::max);
                for i in (0..arm.links()).filter(|&i| i != k) {
                    let fi = g0[s + i] + f * jac[i].dot(&r.direction);
                    assert!(fi <= rg[i].1 + 1e-9 * scale && fi >= rg[i].0 - 1e-9 * scale, "cylinder {i} {fi} N outside {:?}", rg[i]);
                    if r.limit == DigLimit::Holding(i) {
                        let gap = (fi - rg[i].1).abs().min((fi - rg[i].0).abs()) / scale;
                        worst_lim = worst_lim.max(gap);
                        assert!(gap <= 1e-9, "holding limit {i} not met: {fi}");
                    }
                }
                let (m, com) = com_by_energy(&arm, &tw, &q);
                let weights = [(m, com), (carrier.mass, cc)];
                let wscale = g * (m + carrier.mass);
                for (j, l) in carrier.tipping_lines.iter().enumerate() {
                    let o = moment(l, g, &weights, Some((-r.direction * f, r.tool)));
                    assert!(o <= 1e-9 * wscale, "tips about {} at the reported force", l.name);
                    if r.limit == DigLimit::Tipping(j) {
                        worst_lim = worst_lim.max(o.abs() / wscale);
                        assert!(o.abs() <= 1e-9 * wscale);
                    }
                }
                let mu = carrier.ground_friction.unwrap();
                let e = r.direction;
                let slip = f * (e[0] * e[0] + e[1] * e[1]).sqrt() - mu * (g * (m + carrier.mass) + f * e[2]);
                assert!(slip <= 1e-9 * wscale);
                if r.limit == DigLimit::Slipping {
                    assert!(slip.abs() <= 1e-9 * wscale);
                }
                if r.limit == DigLimit::Hydraulic {
                    assert_eq!(f, r.hydraulic);
                }
                assert!(f <= r.hydraulic);
                seen.insert(format!("{:?}", r.limit).split('(').next().unwrap().to_string());
            }
        }
    }
    assert!(seen.len() >= 3, "limits seen: {seen:?}");
    eprintln!("digging: virtual work worst {worst_vw:.2e}, binding limit worst {worst_lim:.2e}; limits {seen:?}");
}

#[test]
fn lift_capacity_at_a_point_reaches_it_and_no_pitch_beats_it() {
    for (name, points) in [
        ("compact-excavator", vec![(3.0, 0.0), (2.0, 1.0), (4.0, -0.5), (1.5, -1.5)]),
        ("patu-655-crane", vec![(3.0, 1.0), (4.0, 2.0)]),
        // The paper's arm works behind its slew axis: its points lie over
        // slew π (θ1 = 0).
        ("my-hoan-2019", vec![(0.75, 0.5), (0.3, 1.2), (0.5, 1.5)]),
    ] {
        let arm = Arm::preset(name).unwrap();
        let mut reached = 0;
        for (reach, height) in points {
            for slew in [0.0, 0.5, std::f64::consts::FRAC_PI_2, std::f64::consts::PI] {
                let c = match arm.lift_capacity(reach, height, slew, None) {
                    Ok(c) => c,
                    Err(Error::Unreachable { .. }) => continue,
                    Err(e) => panic!("{name}: {e}"),
                };
                reached += 1;
                let target = Vector3::new(reach * slew.cos(), reach * slew.sin(), height);
                let at = arm.ee_position(&c.q).unwrap();
                assert!((at - target).norm() <= 1e-9, "{name}: pose at {at:?}, not {target:?}");
                assert_eq!(arm.capacity_at_pose(&c.q).unwrap(), c);
                if arm.links() >= 3 {
                    let mut brute = f64::NEG_INFINITY;
                    for i in 0..720 {
                        let p = -std::f64::consts::PI + i as f64 * std::f64::consts::PI / 360.0;
                        if let Ok(sols) = arm.ik_with_pitch(&target, p) {
                            for s in sols.iter() {
                                brute = brute.max(arm.capacity_at_pose(&s.q).unwrap().rated);
                            }
                        }
                    }
                    assert!(brute <= c.rated * (1.0 + 1e-6), "{name} ({reach}, {height}, {slew}): a pitch gives {brute} > {}", c.rated);
                    // A fixed pitch: the pose has it.
                    let fixed = arm.lift_capacity(reach, height, slew, Some(c.pitch)).unwrap();
                    assert!((arm.tool_pitch(&fixed.q).unwrap() - c.pitch).abs() <= 1e-9);
                }
            }
        }
        assert!(reached >= 4, "{name}: only {reached} points reached");
    }
}

#[test]
fn capacity_needs_hydraulic_data_and_sane_inputs() {
    let mut d = presets::description("compact-excavator").unwrap();
    d.hydraulics = None;
    for l in &mut d.links {
        l.cylinder.hydraulics = None;
    }
    let bare = Arm::from_description(d).unwrap();
    let q = [0.0, 0.2, 0.25, 0.2];
    for e in [bare.capacity_at_pose(&q).unwrap_err(), bare.lift_capacity(3.0, 0.0, 0.0, None).unwrap_err(), bare.digging_force(&q, 2, 1).unwrap_err()] {
        assert!(matches!(e, Error::InvalidOption { name: "hydraulics", .. }), "{e}");
    }
    let arm = Arm::preset("compact-excavator").unwrap();
    assert!(matches!(arm.lift_capacity(0.0, 0.0, 0.0, None), Err(Error::InvalidOption { name: "reach", .. })));
    assert!(matches!(arm.lift_capacity(f64::NAN, 0.0, 0.0, None), Err(Error::NonFinite { .. })));
    assert!(matches!(arm.digging_force(&q, 3, 1), Err(Error::InvalidOption { name: "cylinder", .. })));
    assert!(matches!(arm.digging_force(&q, 2, 0), Err(Error::InvalidOption { name: "direction", .. })));
    assert!(matches!(arm.lift_capacity(20.0, 0.0, 0.0, None), Err(Error::Unreachable { .. })));
    let paper = Arm::default();
    assert!(matches!(paper.lift_capacity(0.4, 1.5, 0.0, Some(0.1)), Err(Error::InvalidOption { name: "pitch", .. })));
    // Without a carrier nothing tips.
    let c = paper.capacity_at_pose(&[2.5, 0.15, 0.25]).unwrap();
    assert_eq!((c.tipping, c.line), (f64::INFINITY, None));
}

#[test]
fn carrier_rules_name_the_field() {
    let base = presets::description("compact-excavator").unwrap();
    let good = base.carrier.clone().unwrap();
    let line = |name: &str, a: [f64; 2], b: [f64; 2]| TippingLine { name: name.into(), a, b };
    let cases: Vec<(Carrier, &str, &str)> = vec![
        (Carrier { mass: -1.0, ..good.clone() }, "carrier.mass", ">= 0"),
        (Carrier { com: [0.0, f64::INFINITY, 0.0], ..good.clone() }, "carrier.com[1]", "finite"),
        (Carrier { ground_friction: Some(-0.1), ..good.clone() }, "carrier.ground_friction", ">= 0"),
        (Carrier { tipping_lines: vec![], ..good.clone() }, "carrier.tipping_lines", "1 to 8"),
        (Carrier { tipping_lines: vec![line("front", [1.0, 0.0], [1.0, 0.0])], ..good.clone() }, "carrier.tipping_lines[0].b", "at least"),
        (Carrier { tipping_lines: vec![line("through", [-1.0, -1.0], [1.0, 1.0])], ..good.clone() }, "carrier.tipping_lines[0].a", "slew axis"),
        (Carrier { tipping_lines: vec![line("x", [1.0, 1.0], [1.0, -1.0]), line("x", [-1.0, 1.0], [-1.0, -1.0])], ..good.clone() }, "carrier.tipping_lines[1].name", "unique"),
        (Carrier { tipping_lines: vec![line("", [1.0, 1.0], [1.0, -1.0])], ..good.clone() }, "carrier.tipping_lines[0].name", "bytes"),
    ];
    for (c, field, says) in cases {
        let mut d = base.clone();
        d.carrier = Some(c);
        match Arm::from_description(d) {
            Err(Error::InvalidDescription { field: f, requirement, .. }) => {
                assert_eq!(f, field);
                assert!(requirement.contains(says), "{field}: {requirement}");
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    // A carrier survives a round trip through TOML and JSON.
    let arm = Arm::preset("compact-excavator").unwrap();
    let again = Arm::from_toml_str(&arm.description().to_toml_string().unwrap()).unwrap();
    assert_eq!(again.description().carrier, arm.description().carrier);
    let again = Arm::from_json_str(&arm.description().to_json_string().unwrap()).unwrap();
    assert_eq!(again.description().carrier, arm.description().carrier);
    assert_eq!(arm.tipping_line_names().collect::<Vec<_>>(), ["front", "rear", "left", "right"]);
}
