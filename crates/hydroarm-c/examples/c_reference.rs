//! Writes the reference values of the C test (tests/c) as a C header: for
//! each preset, a few states and what the core returns for them, and the
//! core's messages for the error cases — computed by calling the core
//! directly (`hydroarm::Arm`), never through the C ABI, so that the C test
//! compares the ABI's results with the core's, bit for bit.
//!
//! Usage: `cargo run -p hydroarm-c --example c_reference -- OUT.h`

use hydroarm::hydraulics::rhs::HCAP;
use hydroarm::{presets, Arm, Command, Coords, Error, FixedVec, Vector3, MAX_COORDS, MAX_DEPENDENT, MAX_LINKS};
use std::fmt::Write as _;

/// A C double literal that reads back to the same bits (Rust's `{:?}` is
/// the shortest round-trip form; C compilers round decimal literals
/// correctly).
fn lit(x: f64) -> String {
    if x.is_nan() {
        "NAN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "INFINITY".into() } else { "-INFINITY".into() }
    } else {
        format!("{x:?}")
    }
}

/// A C string literal: printable ASCII as is, every other byte in octal.
fn cstr(s: &str) -> String {
    let mut out = String::from("\"");
    for b in s.bytes() {
        match b {
            b'"' => out.push_str("\\\""),
            b'\\' => out.push_str("\\\\"),
            b'?' => out.push_str("\\?"), // no trigraphs
            0x20..=0x7e => out.push(b as char),
            _ => write!(out, "\\{b:03o}").unwrap(),
        }
    }
    out.push('"');
    out
}

fn arr(name: &str, v: &[f64]) -> String {
    if v.is_empty() {
        return format!(".{name} = {{0}}");
    }
    format!(".{name} = {{{}}}", v.iter().map(|&x| lit(x)).collect::<Vec<_>>().join(", "))
}

fn strs(name: &str, v: &[String]) -> String {
    format!(".{name} = {{{}}}", v.iter().map(|s| cstr(s)).collect::<Vec<_>>().join(", "))
}

/// States of an arm inside its limits, away from dead points: strokes at
/// fractions of their travel, the slew somewhere, small rates.
fn states(arm: &Arm) -> Vec<(Coords, Coords, Coords)> {
    let n = arm.n();
    let mut out = Vec::new();
    for (s, frac) in [0.3, 0.5, 0.7, 0.4, 0.6].iter().enumerate() {
        let (mut q, mut qd, mut qdd) = (Coords::zeros(n), Coords::zeros(n), Coords::zeros(n));
        for i in 0..n {
            let (lo, hi) = arm.coordinate_limits(i).unwrap();
            let (lo, hi) = if lo.is_finite() && hi.is_finite() { (lo, hi) } else { (-1.0, 1.0) };
            let f = (frac + 0.07 * i as f64).fract();
            q[i] = lo + (hi - lo) * f;
            qd[i] = 0.05 * ((s + i) as f64 - 1.5);
            qdd[i] = 0.1 * (1.0 - 0.4 * (s * i) as f64);
        }
        if arm.inverse_dynamics(&q, &qd, &qdd).is_ok() && arm.hydraulic_inverse_dynamics(&q, &qd, &qdd).is_ok() {
            out.push((q, qd, qdd));
        }
        if out.len() == 3 {
            break;
        }
    }
    assert!(!out.is_empty(), "no usable state");
    out
}

fn case(out: &mut String, name: &str, arm: &Arm, (q, qd, qdd): &(Coords, Coords, Coords)) {
    let n = arm.n();
    let k = arm.links();
    let mut f: Vec<String> = vec![format!(".preset = {}", cstr(name))];
    let cl = arm.closure(q).unwrap();
    let tau = arm.inverse_dynamics(q, qd, qdd).unwrap();
    let mut tau_fd = tau;
    for (i, t) in tau_fd.iter_mut().enumerate() {
        *t += 10.0 * (i as f64 + 1.0);
    }
    let qdd_fd = arm.forward_dynamics(q, qd, &tau_fd).unwrap();
    let e = arm.ee_position(q).unwrap();
    let jac = arm.ee_jacobian(q).unwrap();
    let mut j = vec![0.0; 3 * n];
    assert!(jac.write_row_major(&mut j));
    let mm = arm.mass_matrix(q).unwrap();
    let mut m = vec![0.0; n * n];
    assert!(mm.write_row_major(&mut m));
    let lambda = arm.constraint_forces(q, qd, qdd).unwrap();
    let pins: Vec<f64> = arm.pin_forces(q, qd, qdd).unwrap().iter().flat_map(|(_, p)| [p[0], p[1], p[2]]).collect();
    f.push(format!(".n = {n}, .k = {k}, .nz = {}, .npins = {}", cl.z.len(), arm.pin_names().len()));
    f.push(format!(".slews = {}, .has_hydraulics = {}", arm.slews() as i32, arm.has_hydraulics() as i32));
    f.push(strs("coordinate_names", arm.coordinate_names()));
    f.push(strs("pin_names", &arm.pin_names().map(str::to_owned).collect::<Vec<_>>()));
    for (nm, v) in [("q", &q[..]), ("qd", &qd[..]), ("qdd", &qdd[..]), ("z", &cl.z[..]), ("e", e.as_slice()), ("jac", &j), ("tau", &tau[..]), ("tau_fd", &tau_fd[..]), ("qdd_fd", &qdd_fd[..]), ("mass", &m), ("lambda", &lambda[..]), ("pins", &pins)] {
        f.push(arr(nm, v));
    }
    f.push(format!(".dead_point = {}", cl.dead_point.map_or(0, |(lp, _)| lp.number)));
    f.push(format!(".pitch = {}", lit(arm.tool_pitch(q).unwrap())));
    let mut lo = vec![0.0; n];
    let mut hi = vec![0.0; n];
    for i in 0..n {
        (lo[i], hi[i]) = arm.coordinate_limits(i).unwrap();
    }
    f.push(arr("lower", &lo));
    f.push(arr("upper", &hi));

    // Inverse kinematics a little off the state's tool point, from the state.
    let target = e + Vector3::new(0.01, 0.0, -0.01);
    let pitch = (k >= 3).then(|| arm.tool_pitch(q).unwrap() + 0.01);
    if let Ok(sol) = arm.ik_near(&target, pitch, q) {
        f.push(format!(".has_ik = 1, .ik_has_pitch = {}, .ik_pitch = {}", pitch.is_some() as i32, lit(pitch.unwrap_or(0.0))));
        f.push(arr("ik_target", target.as_slice()));
        f.push(arr("ik_q", &sol.q));
    }

    // Hydraulic inverse dynamics, and the valve-driven model at the state
    // with those pressures.
    let h = arm.hydraulic_inverse_dynamics(q, qd, qdd).unwrap();
    f.push(format!(".hid_slew_torque = {}, .hid_total_power = {}, .hid_pump_flow = {}, .hid_pump_pressure = {}, .hid_pump_power = {}",
        lit(h.slew_torque), lit(h.total_power), lit(h.pump_flow), lit(h.pump_pressure), lit(h.pump_power)));
    let (ri, rp) = h.over_relief.map_or((-1, f64::NAN), |(i, p)| (i as i32, p));
    f.push(format!(".hid_over_relief = {ri}, .hid_over_relief_pressure = {}", lit(rp)));
    for (nm, v) in [("hid_rigid", h.rigid()), ("hid_friction", h.friction()), ("hid_force", h.force()), ("hid_p_a", h.p_a()), ("hid_p_b", h.p_b()), ("hid_q_a", h.q_a()), ("hid_q_b", h.q_b()), ("hid_power", h.power())] {
        f.push(arr(nm, v));
    }
    let l = arm.hydraulic_layout().unwrap();
    f.push(format!(
        ".layout = {{{}, {}, {}, {}, {}, {}, {}}}",
        l.n, l.k, l.pa, l.pb, l.ps.map_or("(size_t)-1".to_string(), |p| p.to_string()), l.e, l.len
    ));
    // Pressures a little off the inverse dynamics' (positive).
    let pa: Vec<f64> = h.p_a().iter().map(|p| p * 1.01 + 1e5).collect();
    let pb: Vec<f64> = h.p_b().iter().map(|p| p * 0.99 + 2e5).collect();
    let y = arm.hydraulic_state(q, qd, &pa, &pb, None).unwrap();
    let spool: Vec<f64> = (0..k).map(|i| [0.3, -0.2, 0.6, -0.9, 0.1, 0.5][i]).collect();
    let slew_torque = 150.0;
    let cmd = Command { spool: FixedVec::from_slice(&spool).unwrap(), slew_torque };
    f.push(arr("p_a", &pa));
    f.push(arr("p_b", &pb));
    f.push(arr("y", &y.as_slice()[..l.len]));
    f.push(arr("spool", &spool));
    f.push(format!(".slew_torque = {}", lit(slew_torque)));
    match arm.hydraulic_rhs(&y, &cmd, true) {
        Ok((dy, a)) => {
            f.push(".has_rhs = 1".into());
            f.push(arr("dy", &dy.as_slice()[..l.len]));
            for (nm, v) in [("aux_q_a", &a.q_a), ("aux_q_b", &a.q_b), ("aux_q_relief_a", &a.q_relief_a), ("aux_q_relief_b", &a.q_relief_b), ("aux_force", &a.force), ("aux_friction", &a.friction), ("aux_end_stop", &a.end_stop), ("aux_power", &a.power), ("aux_spool", &a.spool)] {
                f.push(arr(nm, &v[..]));
            }
            f.push(format!(".aux_pump_flow = {}, .aux_p_supply = {}", lit(a.pump_flow), lit(a.p_supply)));
        }
        Err(e) => panic!("{name}: the valve-driven right-hand side fails at the reference state: {e}"),
    }
    writeln!(out, "    {{\n        {}\n    }},", f.join(",\n        ")).unwrap();
}

/// A message of the core, as a named C string.
fn message(out: &mut String, name: &str, e: Error) {
    let variant = format!("{e:?}");
    let variant = variant.split([' ', '(', '{']).next().unwrap_or("");
    writeln!(out, "/* the core's Error::{variant} */\nstatic const char *const {name} = {};", cstr(&e.to_string())).unwrap();
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: c_reference OUT.h");
    let mut out = String::new();
    writeln!(out, "/* Generated by crates/hydroarm-c/examples/c_reference.rs from the core (hydroarm {}); do not edit. */", env!("CARGO_PKG_VERSION")).unwrap();
    writeln!(out, "#include <math.h>\n#include <stddef.h>\n").unwrap();
    writeln!(out, "#define REF_MAX_COORDS {MAX_COORDS}\n#define REF_MAX_LINKS {MAX_LINKS}\n#define REF_MAX_DEPENDENT {MAX_DEPENDENT}\n#define REF_HCAP {HCAP}").unwrap();
    out.push_str(
        "typedef struct RefCase {
    const char *preset;
    size_t n, k, nz, npins;
    int slews, has_hydraulics;
    const char *coordinate_names[REF_MAX_COORDS];
    const char *pin_names[4 * REF_MAX_LINKS];
    double q[REF_MAX_COORDS], qd[REF_MAX_COORDS], qdd[REF_MAX_COORDS];
    double z[REF_MAX_DEPENDENT];
    size_t dead_point;
    double e[3], pitch, jac[3 * REF_MAX_COORDS];
    double tau[REF_MAX_COORDS], tau_fd[REF_MAX_COORDS], qdd_fd[REF_MAX_COORDS];
    double mass[REF_MAX_COORDS * REF_MAX_COORDS];
    double lambda[REF_MAX_DEPENDENT], pins[3 * 4 * REF_MAX_LINKS];
    double lower[REF_MAX_COORDS], upper[REF_MAX_COORDS];
    int has_ik, ik_has_pitch;
    double ik_pitch, ik_target[3], ik_q[REF_MAX_COORDS];
    double hid_slew_torque, hid_total_power, hid_pump_flow, hid_pump_pressure, hid_pump_power;
    int hid_over_relief;
    double hid_over_relief_pressure;
    double hid_rigid[REF_MAX_LINKS], hid_friction[REF_MAX_LINKS], hid_force[REF_MAX_LINKS];
    double hid_p_a[REF_MAX_LINKS], hid_p_b[REF_MAX_LINKS], hid_q_a[REF_MAX_LINKS], hid_q_b[REF_MAX_LINKS];
    double hid_power[REF_MAX_LINKS];
    size_t layout[7]; /* n, k, pa, pb, ps, e, len */
    double p_a[REF_MAX_LINKS], p_b[REF_MAX_LINKS], y[REF_HCAP], spool[REF_MAX_LINKS], slew_torque;
    int has_rhs;
    double dy[REF_HCAP];
    double aux_q_a[REF_MAX_LINKS], aux_q_b[REF_MAX_LINKS], aux_q_relief_a[REF_MAX_LINKS];
    double aux_q_relief_b[REF_MAX_LINKS], aux_force[REF_MAX_LINKS], aux_friction[REF_MAX_LINKS];
    double aux_end_stop[REF_MAX_LINKS], aux_power[REF_MAX_LINKS], aux_spool[REF_MAX_LINKS];
    double aux_pump_flow, aux_p_supply;
} RefCase;

static const RefCase REF_CASES[] = {
",
    );
    for name in presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        for s in states(&arm) {
            case(&mut out, name, &arm, &s);
        }
    }
    out.push_str("};\n#define REF_NCASES (sizeof REF_CASES / sizeof REF_CASES[0])\n\n");

    // The error cases, on the compact excavator: the inputs and the core's
    // messages for them.
    let arm = Arm::preset("compact-excavator").unwrap();
    let n = arm.n();
    let (q, qd, qdd) = states(&arm)[0];
    writeln!(out, "/* The error cases' state (compact-excavator). */").unwrap();
    writeln!(out, "static const double ERR_Q[] = {{{}}};", q.iter().map(|&x| lit(x)).collect::<Vec<_>>().join(", ")).unwrap();
    writeln!(out, "static const double ERR_QD[] = {{{}}};", qd.iter().map(|&x| lit(x)).collect::<Vec<_>>().join(", ")).unwrap();
    writeln!(out, "static const double ERR_QDD[] = {{{}}};", qdd.iter().map(|&x| lit(x)).collect::<Vec<_>>().join(", ")).unwrap();
    // A q one entry short.
    message(&mut out, "MSG_WRONG_LENGTH", arm.inverse_dynamics(&q[..n - 1], &qd, &qdd).unwrap_err());
    // NaN in q̇.
    let mut qd_nan = qd;
    qd_nan[1] = f64::NAN;
    message(&mut out, "MSG_NON_FINITE", arm.inverse_dynamics(&q, &qd_nan, &qdd).unwrap_err());
    // A stroke past where its loop can close (the bucket's four-bar: last).
    let s = arm.slews() as usize;
    let kk = arm.links() - 1;
    let (_, dmax) = arm.assembly_domain(kk).unwrap();
    let mut q_far = q;
    q_far[s + kk] = dmax + 0.25;
    let e = arm.inverse_dynamics(&q_far, &qd, &qdd).unwrap_err();
    assert!(matches!(e, Error::OutOfAssembly { .. }), "{e}");
    writeln!(out, "static const double ERR_Q_FAR[] = {{{}}};", q_far.iter().map(|&x| lit(x)).collect::<Vec<_>>().join(", ")).unwrap();
    message(&mut out, "MSG_OUT_OF_ASSEMBLY", e);
    // A dead point: scan the first loop's stroke from its assembly domain's
    // lower end, where the loop flattens, up.
    let (dmin, dmax) = arm.assembly_domain(0).unwrap();
    let dead = (0..=10_000)
        .map(|i| {
            let mut qq = q;
            qq[s] = dmin + (dmax - dmin) * i as f64 / 10_000.0;
            qq
        })
        .find_map(|qq| match arm.inverse_dynamics(&qq, &qd, &qdd) {
            Err(e @ Error::DeadPoint { .. }) => Some((qq, e)),
            _ => None,
        })
        .expect("a dead point inside the first loop's assembly domain");
    writeln!(out, "static const double ERR_Q_DEAD[] = {{{}}};", dead.0.iter().map(|&x| lit(x)).collect::<Vec<_>>().join(", ")).unwrap();
    message(&mut out, "MSG_DEAD_POINT", dead.1);
    // The closure is defined there, with the dead point flagged.
    let cl = arm.closure(&dead.0).unwrap();
    writeln!(out, "static const size_t ERR_DEAD_LOOP = {};", cl.dead_point.map_or(0, |(lp, _)| lp.number)).unwrap();
    // An unreachable target (with the pitch: the closed form of three links).
    let far = Vector3::new(100.0, 0.0, 0.0);
    let pitch = arm.tool_pitch(&q).unwrap();
    writeln!(out, "static const double ERR_FAR_TARGET[] = {{100.0, 0.0, 0.0}};\nstatic const double ERR_FAR_PITCH = {};", lit(pitch)).unwrap();
    message(&mut out, "MSG_UNREACHABLE", arm.ik_near(&far, Some(pitch), &q).unwrap_err());
    // A bad preset name, a missing file, a description that does not parse.
    message(&mut out, "MSG_UNKNOWN_PRESET", Arm::preset("no-such-arm").unwrap_err());
    message(&mut out, "MSG_MISSING_FILE", Arm::load("no-such-dir/arm.toml").unwrap_err());
    message(&mut out, "MSG_BAD_TOML", Arm::from_toml_str("this is not = = toml").unwrap_err());
    // The compact excavator as JSON (the C test builds it from the string and
    // compares its results with the preset's), and without hydraulic data.
    writeln!(out, "static const char *const EXCAVATOR_JSON = {};", cstr(&arm.description().to_json_string().unwrap())).unwrap();
    let mut d = arm.description().clone();
    d.hydraulics = None;
    for l in &mut d.links {
        l.cylinder.hydraulics = None;
    }
    let plain = Arm::from_description(d).unwrap();
    writeln!(out, "static const char *const EXCAVATOR_NO_HYDRAULICS_TOML = {};", cstr(&plain.description().to_toml_string().unwrap())).unwrap();
    message(&mut out, "MSG_NO_HYDRAULICS", plain.hydraulic_inverse_dynamics(&q, &qd, &qdd).unwrap_err());
    std::fs::write(&path, out).unwrap_or_else(|e| panic!("cannot write {path}: {e}"));
}
