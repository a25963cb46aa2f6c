//! ∂τ/∂m_p (docs/model.md §4.4): inverse dynamics is affine in the payload
//! mass, so the arm rebuilt with one more kilogram at the tool point
//! (`with_payload`, merged into the last link by the parallel-axis theorem,
//! through the whole Newton–Euler route) differs by exactly the slope, to
//! rounding. Every preset, random states, with and without a payload
//! inertia.

use crate::common::{random_coords, Rng};
use hydroarm::description::Inertia;
use hydroarm::{presets, Arm, Coords, Payload};

#[test]
fn payload_derivative_is_the_slope_of_inverse_dynamics_in_the_payload_mass() {
    let mut worst: f64 = 0.0;
    for name in presets::NAMES {
        let base = Arm::preset(name).unwrap();
        for (m0, inertia) in [(0.0, None), (120.0, Some(Inertia { zz: 3.0, xx: Some(1.0), yy: Some(2.0), xy: 0.2 }))] {
            let arm = base.with_payload(Payload { mass: m0, inertia: inertia.clone() }).unwrap();
            let heavier = base.with_payload(Payload { mass: m0 + 50.0, inertia }).unwrap();
            let mut rng = Rng::new(21);
            for _ in 0..30 {
                let q = random_coords(&arm, &mut rng, 0.05);
                let mut qd = Coords::zeros(arm.n());
                let mut qdd = Coords::zeros(arm.n());
                for i in 0..arm.n() {
                    qd[i] = rng.uniform(-0.3, 0.3);
                    qdd[i] = rng.uniform(-1.0, 1.0);
                }
                let slope = arm.payload_derivative(&q, &qd, &qdd).unwrap();
                let (t0, t1) = (arm.inverse_dynamics(&q, &qd, &qdd).unwrap(), heavier.inverse_dynamics(&q, &qd, &qdd).unwrap());
                let scale = t0.norm().max(t1.norm());
                for i in 0..arm.n() {
                    let err = ((t1[i] - t0[i]) / 50.0 - slope[i]).abs() * 50.0 / scale;
                    worst = worst.max(err);
                    assert!(err <= 1e-12, "{name} m_p {m0}: coordinate {i}: {} vs {}", (t1[i] - t0[i]) / 50.0, slope[i]);
                }
            }
        }
    }
    eprintln!("payload derivative vs the difference of two payloads: worst {worst:.2e} of |tau|");
}
