//! Bugs found by the fuzz soak over random and malformed arm descriptions
//! (docs/testing.md §2), each pinned at the input that showed it; all are
//! fixed and these run by default as regression tests.
use hydroarm::description::{Circuit, Description};
use hydroarm::integrate::{Dopri5, Options};
use hydroarm::nalgebra::SVector;
use hydroarm::{Arm, Error, Params};

fn excavator() -> Description {
    hydroarm::presets::description("compact-excavator").unwrap()
}

fn field_of(r: Result<Arm, Error>) -> String {
    match r {
        Err(Error::InvalidDescription { field, .. }) => field,
        other => panic!("expected a description error, got {other:?}"),
    }
}

/// Soak bug 1: the check route handed out NaN or ±inf as `Ok` for huge
/// but finite s or ṡ.
#[test]
fn check_route_refuses_overflow() {
    let arm = Arm::default();
    let s = arm.closure(&[0.0, 0.1, 0.1]).unwrap().s().to_vec();
    let huge = vec![1e200; s.len()];
    let mut big = s.clone();
    big[1] = 1e200;
    let nonfinite = |r: &Result<(), Error>| matches!(r, Err(Error::NonFiniteResult { .. }));
    assert!(nonfinite(&arm.phi_s_dot_sd(&s, &huge).map(|_| ())));
    assert!(nonfinite(&arm.mass_matrix_full(&big).map(|_| ())));
    assert!(nonfinite(&arm.coriolis_full(&s, &huge).map(|_| ())));
    assert!(nonfinite(&arm.gravity_full(&big).map(|_| ())));
    // Where the numbers stay finite the result is Ok and finite.
    let f = arm.residual(&big).unwrap();
    assert!(f.iter().all(|x| x.is_finite()));
}

/// Soak bug 3: more than 64 points was refused naming the field `points`,
/// which no description has; now the first point too many is named.
#[test]
fn too_many_points_names_the_point() {
    let mut d = excavator();
    for j in 0..70 {
        d.base.points.insert(format!("p{j:02}"), [0.1 * j as f64, 1.0]);
    }
    let f = field_of(Arm::from_description(d.clone()));
    let name = f.strip_prefix("base.points.").expect(&f);
    assert!(d.base.points.contains_key(name), "{f}");
}

/// Soak bug 4: a cylinder without hydraulic data in an arm with a circuit
/// was refused naming `links[i].cylinder.hydraulics.` (a trailing dot).
#[test]
fn missing_cylinder_hydraulics_names_the_field() {
    let mut d = excavator();
    d.hydraulics = Some(Circuit {
        supply_pressure: 2e7,
        tank_pressure: 1e5,
        back_pressure: None,
        bulk_modulus: 1.4e9,
        cavitation_pressure: 1e5,
        pump_flow: None,
        supply_volume: None,
    });
    for l in &mut d.links {
        l.cylinder.hydraulics = None;
    }
    assert_eq!(field_of(Arm::from_description(d)), "links[0].cylinder.hydraulics");
}

/// Soak bug 5: flat parameters whose arm does not build were refused
/// naming a field of the description they stand for, not a parameter.
#[test]
fn flat_parameters_name_a_parameter() {
    for (p, want) in [
        (Params { d4_min: 2.0, d4_max: 2.1, ..Params::default() }, "l4"),
        (Params { d7_min: 1.5, d7_max: 1.6, ..Params::default() }, "l7"),
        (Params { l22: 0.2, ..Params::default() }, "d4_max"),
        // A mass matrix singular at mid-travel: the parameter furthest from
        // the paper's (the soak's case).
        (
            Params {
                l5: 4.129359084305601e21,
                l51: 0.8,
                l2: 0.6000000000000001,
                l23: 0.2,
                l21: 0.4,
                l22: 0.4,
                theta1_max: -0.9197435725945979,
                loop1_mode: hydroarm::AssemblyMode::Flipped,
                ..Params::default()
            },
            "l5",
        ),
    ] {
        match hydroarm::paper::arm(&p) {
            Err(Error::InvalidDescription { field, requirement, .. }) => {
                assert_eq!(field, want, "{requirement}");
                assert!(requirement.contains("(field links"), "{requirement}");
            }
            other => panic!("{want}: {other:?}"),
        }
    }
}

/// Soak bug 6: `ik_near` kept a previous slew angle so large that 2π is
/// below its rounding, and its solution put the tool centimetres to metres
/// off the target, as `Ok`.
#[test]
fn ik_near_refuses_a_huge_previous_slew() {
    let arm = Arm::preset("compact-excavator").unwrap();
    let q = [0.5, 0.2, 0.25, 0.2];
    let e = arm.ee_position(&q).unwrap();
    for slew in [1e15, 1e17, -1e61] {
        let r = arm.ik_near(&e, None, &[slew, 0.2, 0.25, 0.2]);
        assert!(matches!(r, Err(Error::InvalidOption { name: "previous_q[0]", .. })), "{slew}: {r:?}");
    }
    // Up to the bound the tool lands on the target (1e6 rad: 159 155 turns).
    for slew in [1e6, -1e6 + 0.5] {
        let s = arm.ik_near(&e, None, &[slew, 0.2, 0.25, 0.2]).unwrap();
        let miss = (arm.ee_position(&s.q).unwrap() - e).amax();
        assert!(miss < 1e-8, "{slew}: misses by {miss} m");
        assert!((s.q[0] - slew).abs() <= std::f64::consts::PI + 1e-9, "{:?}", s.q);
    }
}

/// Soak bug 7: a four-bar whose barrel pin is at its rocker pivot was
/// refused naming `links[i].linkage.rocker_pivot.from`, a subfield of a
/// string.
#[test]
fn barrel_pin_at_the_rocker_pivot_names_the_cylinder() {
    let mut d = excavator();
    d.links[2].cylinder.from = "J".into();
    assert_eq!(field_of(Arm::from_description(d)), "links[2].cylinder.from");
}

/// Soak bug 8: at the edge of a four-bar's assembly domain, within an ulp,
/// `closure` closed (flagging the dead point) where `inverse_dynamics`
/// said the loop cannot close, with a domain that excluded the stroke.
#[test]
fn domain_edge_is_a_dead_point_for_both_routes() {
    let arm = Arm::preset("compact-excavator").unwrap();
    let (lo, _) = arm.assembly_domain(2).unwrap();
    let mut checked = 0;
    for q in [[-6.0, 0.01, 0.0, -0.01661389745477143], [-6.0, 0.02, 0.0, -0.01661389745477153], [0.0, 0.2, 0.25, lo]] {
        if let Ok(c) = arm.closure(&q) {
            assert!(c.dead_point.is_some(), "{q:?}");
            let id = arm.inverse_dynamics(&q, &[0.0; 4], &[0.0; 4]);
            assert!(matches!(id, Err(Error::DeadPoint { .. })), "{q:?}: {id:?}");
            checked += 1;
        }
    }
    assert!(checked >= 1);
}

/// Soak bug 9: g had no upper bound; a huge g made building fail with
/// `NonFiniteResult`, naming no field.
#[test]
fn huge_g_names_g() {
    for g in [1e7, 1e300, f64::MAX] {
        let mut d = excavator();
        d.g = g;
        assert_eq!(field_of(Arm::from_description(d)), "g");
        assert!(matches!(hydroarm::paper::arm(&Params { g, ..Params::default() }), Err(Error::InvalidParameter { name: "g", .. })));
    }
    let mut d = excavator();
    d.g = 1e6;
    assert!(Arm::from_description(d).is_ok());
}

/// Soak bug 10: the RK45 stepper accepted a step whose ends are finite but
/// whose dense output overflows inside (a fixed-step blow-up near
/// f64::MAX); now such a step is refused as non-finite.
#[test]
fn dense_output_is_finite_inside_every_accepted_step() {
    let k = 64383.60215872526;
    let mut f = |_t: f64, y: &SVector<f64, 2>| -> Result<SVector<f64, 2>, ()> { Ok(SVector::<f64, 2>::new(y[1], -k * y[0])) };
    let mut accepted = 0;
    for j in 0..200 {
        let h = 400.0 * (1.0 + 0.01 * j as f64);
        let mut st = Dopri5::new(0.0, SVector::<f64, 2>::new(2.4867316149175167, 7.319950433447957), f64::MAX, &Options::fixed(h)).unwrap();
        for _ in 0..400 {
            if st.step(&mut f).is_err() {
                break;
            }
            accepted += 1;
            let (a, c) = st.last_step().unwrap();
            for th in [0.1, 0.25, 0.5, 0.75, 0.9] {
                let y = st.dense(a + th * (c - a)).unwrap();
                assert!(y.iter().all(|x| x.is_finite()), "h = {h}, step ({a}, {c}), θ = {th}: {y:?}");
            }
        }
    }
    assert!(accepted > 200);
}

/// Soak bug 2: `assembly_domain(k)` was (NaN, NaN) for a loop whose barrel
/// pin is on a link before its parent when a loop in between cannot close
/// at mid-travel (a partial assembly domain): the earlier strokes are now
/// placed where their loops close.
#[test]
fn assembly_domain_of_an_earlier_link_pin_is_finite() {
    let arm = Arm::from_toml_str(ARM_BUG2).unwrap();
    for k in 0..arm.links() {
        let (lo, hi) = arm.assembly_domain(k).unwrap();
        assert!(lo.is_finite() && hi.is_finite() && lo < hi, "loop {k}: ({lo}, {hi})");
    }
    // The domain is where the loop closes: at its middle, with the strokes
    // before it where they close, loop 3 closes (the closure succeeds).
    let (lo, hi) = arm.assembly_domain(2).unwrap();
    let (a, b) = arm.coordinate_limits(3).unwrap();
    let x = 0.5 * (lo.max(a) + hi.min(b));
    let (lo1, hi1) = arm.assembly_domain(1).unwrap();
    let (a1, b1) = arm.coordinate_limits(2).unwrap();
    let x1 = 0.5 * (lo1.max(a1) + hi1.min(b1));
    let (a0, b0) = arm.coordinate_limits(1).unwrap();
    let r = arm.closure(&[0.0, 0.5 * (a0 + b0), x1, x]);
    assert!(r.is_ok() || matches!(r, Err(Error::DeadPoint { .. })), "{r:?}");
}

const ARM_BUG2: &str = r#"
name = "random-3"
g = 11.390189961530268
dead_point_margin = 0.01
tool = "T"
allow_partial_assembly = true

[slew]
name = "slew"

[base]
origin = [-0.5774913955485974, 0.18017644431331423]
mass = 170.6244987435639
com = [-0.42385950426364255, 0.26511928364757587]

[base.points]
O1 = [-0.31038470522825373, 0.49412278065623444]
P1 = [-0.6671526234571659, 0.6512122832532268]

[[links]]
name = "link1"
pivot = "O1"

[links.points]
O2 = [0.7943057870136612, -0.05462414344790582]
P2 = [0.4284751215339696, 0.31389664865811173]
P3 = [0.8155362712279018, -0.06881079906640011]
Q1_0 = [0.42041512493098115, 0.016259695128876428]
Q1_1 = [0.17762834552801263, -0.32817032236503224]
X1 = [0.3870865136969822, -0.23090919892888737]

[links.cylinder]
name = "cyl1"
from = "P1"
to = "X1"
closed_length = 0.22730500175593538
stroke = [0.1184771897398833, 0.3853465198837318]
mode = "right"

[[links]]
name = "link2"
pivot = "O2"

[links.points]
O3 = [1.276709302865064, 0.033762841079392904]
Q2_0 = [0.5696984862112251, 0.5968885915513995]
Q2_1 = [1.2563869391554972, -0.1150401677706201]
X2 = [-1.0102821956221621, -0.4259371689810041]

[links.cylinder]
name = "cyl2"
coordinate = "cyl2_stroke"
from = "P2"
to = "X2"
closed_length = 0.7655323854324326
stroke = [0.18659438374028914, 2.7291022101417184]
mode = "left"

[[links]]
name = "link3"
pivot = "O3"

[links.points]
T = [1.4784915215161696, -0.016305893207353598]
X3 = [2.5171197179381712, -1.6832386021719459]

[links.cylinder]
name = "cyl3"
coordinate = "cyl3_stroke"
from = "P3"
to = "X3"
closed_length = 1.8782764568921433
stroke = [0.19982545111185246, 1.2419790302005924]
mode = "right"
"#;
