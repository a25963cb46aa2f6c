//! LQR holding the compact excavator's bucket at a pose under a payload
//! step, the control loop at 1 kHz (docs/model.md §13.1): the arm
//! linearised at the pose with its exact derivatives, the zero-order-hold
//! pair of the 1 ms period, augmented with the integral of the position
//! error z (z_{k+1} = z_k + h (q_k − q*)), the discrete Riccati equation
//! solved by iteration, then u = τ* − K (x − x*, z) on the nonlinear arm,
//! which picks up a 300 kg payload at t = 0.5 s that the controller does
//! not know of: the integral action takes the bucket back to its pose. The
//! actuator forces are the inputs (force-driven: the valve-driven
//! linearisation needs the hydraulic layer's Jacobian, not yet exposed).
//!
//!     cargo run --release -p hydroarm-core --example lqr_hold

use hydroarm::nalgebra::{DMatrix, DVector};
use hydroarm::{Arm, Coords, Payload};
use std::time::Instant;

fn main() -> Result<(), hydroarm::Error> {
    let arm = Arm::preset("compact-excavator")?;
    let n = arm.n();
    let q_star = Coords::from_slice(&[0.0, 0.2, 0.25, 0.2]).expect("4 coordinates");
    let zero = Coords::zeros(n);
    let tau_star = arm.gravity(&q_star)?;
    let dt = 1e-3;

    // The linearised arm and its 1 ms zero-order-hold pair.
    let t0 = Instant::now();
    let lin = arm.linearize(&q_star, &zero, &tau_star, dt)?;
    let t_lin = t0.elapsed();
    // x = (q − q*, q̇, z): the arm's pair and the integrator's rows.
    let m = 3 * n;
    let mut ad = DMatrix::zeros(m, m);
    let mut bd = DMatrix::zeros(m, n);
    for i in 0..2 * n {
        for j in 0..2 * n {
            ad[(i, j)] = lin.a_d[(i, j)];
        }
        for j in 0..n {
            bd[(i, j)] = lin.b_d[(i, j)];
        }
    }
    for i in 0..n {
        ad[(2 * n + i, i)] = dt;
        ad[(2 * n + i, 2 * n + i)] = 1.0;
    }

    // Bryson's rule: 1 mm of stroke (0.01 rad of slew), 1 cm/s, 0.2 mm·s
    // of integrated error, 20 kN (2 kN·m) of actuator force are worth the
    // same.
    let mut q_w = DMatrix::zeros(m, m);
    let mut r_w = DMatrix::zeros(n, n);
    for i in 0..n {
        let slew = arm.slews() && i == 0;
        let pos: f64 = if slew { 1e-2 } else { 1e-3 };
        q_w[(i, i)] = 1.0 / pos.powi(2);
        q_w[(n + i, n + i)] = 1.0 / 1e-2f64.powi(2);
        q_w[(2 * n + i, 2 * n + i)] = 1.0 / (0.2 * pos).powi(2);
        r_w[(i, i)] = 1.0 / if slew { 2e3f64 } else { 2e4 }.powi(2);
    }
    // The discrete Riccati equation by fixed-point iteration.
    let mut p = q_w.clone();
    let mut k = DMatrix::zeros(n, m);
    let mut iterations = 0;
    for it in 0..200_000 {
        let s = &r_w + bd.transpose() * &p * &bd;
        let Some(s_inv) = s.try_inverse() else { panic!("R + BᵀPB is singular") };
        k = &s_inv * bd.transpose() * &p * &ad;
        let next = &q_w + ad.transpose() * &p * (&ad - &bd * &k);
        let change = (&next - &p).abs().max() / next.abs().max();
        p = next;
        iterations = it + 1;
        if change < 1e-12 {
            break;
        }
    }
    let closed = &ad - &bd * &k;
    let radius = closed.clone().complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max);
    println!("linearised in {:.1} µs; Riccati: {iterations} iterations; closed-loop spectral radius {radius:.6} (< 1: stable)", t_lin.as_secs_f64() * 1e6);

    // The plant: the nonlinear arm, 300 kg heavier from t = 0.5 s on;
    // 10 RK4 substeps per control period.
    let heavy = arm.with_payload(Payload { mass: 300.0, inertia: None })?;
    let e_star = arm.ee_position(&q_star)?;
    let (mut q, mut qd) = (q_star, zero);
    let mut z = DVector::zeros(n);
    let (mut worst_before, mut worst_after, mut last) = (0.0f64, 0.0f64, 0.0f64);
    let mut control_ns = 0u128;
    let steps = 3000;
    for step in 0..steps {
        let t = step as f64 * dt;
        let t1 = Instant::now();
        let mut x = DVector::zeros(m);
        for i in 0..n {
            x[i] = q[i] - q_star[i];
            x[n + i] = qd[i];
            x[2 * n + i] = z[i];
        }
        for i in 0..n {
            z[i] += dt * (q[i] - q_star[i]);
        }
        let du = -(&k * x);
        let mut u = tau_star;
        for i in 0..n {
            u[i] += du[i];
        }
        control_ns += t1.elapsed().as_nanos();
        let plant = if t >= 0.5 { &heavy } else { &arm };
        let h = dt / 10.0;
        for _ in 0..10 {
            let f = |q: &Coords, qd: &Coords| plant.forward_dynamics(q, qd, &u);
            let add = |a: &Coords, b: &Coords, s: f64| {
                let mut c = *a;
                for i in 0..n {
                    c[i] += s * b[i];
                }
                c
            };
            let a1 = f(&q, &qd)?;
            let (q2, qd2) = (add(&q, &qd, h / 2.0), add(&qd, &a1, h / 2.0));
            let a2 = f(&q2, &qd2)?;
            let (q3, qd3) = (add(&q, &qd2, h / 2.0), add(&qd, &a2, h / 2.0));
            let a3 = f(&q3, &qd3)?;
            let (q4, qd4) = (add(&q, &qd3, h), add(&qd, &a3, h));
            let a4 = f(&q4, &qd4)?;
            for i in 0..n {
                q[i] += h / 6.0 * (qd[i] + 2.0 * qd2[i] + 2.0 * qd3[i] + qd4[i]);
                qd[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            }
        }
        let dev = (arm.ee_position(&q)? - e_star).norm();
        if t < 0.5 {
            worst_before = worst_before.max(dev);
        } else {
            worst_after = worst_after.max(dev);
        }
        last = dev;
    }
    println!("bucket tip off its pose: {:.3} mm before the payload step, {:.2} mm at most after it, {:.3} mm at t = {:.0} s", worst_before * 1e3, worst_after * 1e3, last * 1e3, steps as f64 * dt);
    println!("control law per 1 kHz step: {:.0} ns (heap matrix-vector product; the gains are computed once)", control_ns as f64 / steps as f64);
    Ok(())
}
