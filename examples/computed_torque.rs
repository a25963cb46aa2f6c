//! Computed-torque tracking of the paper's forward-kinematics path
//! (MODEL.md §6: θ1 = πt/18, d4 = 0.1 + 0.005t, d7 = 0.1 + 0.02t).
//!
//! A digital controller at a fixed 1 kHz rate reads (q, q̇) at each tick
//! t_k = k·1 ms and applies, held constant until the next tick (zero-order
//! hold),
//!
//!     τq = M̄(q) (q̈_d + Kp (q_d − q) + Kd (q̇_d − q̇)) + C̄(q, q̇) q̇ + Ḡ(q)
//!        = inverse_dynamics(q, q̇, q̈_d + Kp e + Kd ė),
//!
//! inverse-dynamics feedforward with PD feedback, which makes the error obey
//! ë + Kd ė + Kp e = 0 between samples. The plant is the arm's forward
//! dynamics, integrated by the Dormand–Prince 5(4) stepper from tick to
//! tick (restarted at each tick, since τq jumps there). The arm starts off
//! the path, at rest; the error decays with the chosen ωn = 20 rad/s,
//! critically damped, down to the floor that the zero-order hold leaves.
//!
//! For contrast, the same start under the feedforward alone (open loop)
//! never finds the path.
//!
//! Run: `cargo run --release --example computed_torque`

use hydroarm::integrate::{Dopri5, Options};
use hydroarm::simulate::{split, state, SimOptions, SimStatus, State};
use hydroarm::{paper, Arm, Vector3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = Arm::default();
    let dt = 1e-3; // control period, s (1 kHz)
    let ticks = 10_000; // 10 s
    let wn: f64 = 20.0; // closed-loop natural frequency, rad/s
    let (kp, kd) = (wn * wn, 2.0 * wn); // critically damped

    let (q_path0, _, _) = paper::fk_inputs(0.0);
    let offset = Vector3::new(0.05, 0.02, 0.03); // rad, m, m
    let q0 = q_path0 + offset;
    let qd0 = Vector3::zeros();

    let opts = Options::with_tolerances(1e-10, 1e-12);
    let mut plant = Dopri5::new(0.0, state(&q0, &qd0), dt, &opts)?;
    let mut err = Vec::with_capacity(ticks + 1);
    let mut tau_max = Vector3::zeros();
    for k in 0..ticks {
        let t = k as f64 * dt;
        let (q, qd) = split(plant.y());
        let (q_d, qd_d, qdd_d) = paper::fk_inputs(t);
        let (e, ed) = (q_d - q, qd_d - qd);
        err.push(e.amax());
        let tau = arm.inverse_dynamics(&q, &qd, &(qdd_d + e * kp + ed * kd))?;
        tau_max = tau_max.sup(&tau.abs());

        // Hold τq over [t_k, t_k+1]: the right-hand side changes here.
        let y = *plant.y();
        plant.restart(t, y, (k + 1) as f64 * dt)?;
        let mut rhs = |_t: f64, y: &State| {
            let (q, qd) = split(y);
            arm.forward_dynamics(&q, &qd, &tau).map(|qdd| state(&qd, &qdd))
        };
        while !plant.is_finished() {
            plant.step(&mut rhs)?;
        }
    }
    let (q, _) = split(plant.y());
    let final_err = (paper::fk_inputs(plant.t()).0 - q).amax();
    err.push(final_err);

    let stats = plant.stats();
    // From this tick on the error stays below 1e-6.
    let settle = err.iter().rposition(|&e| e >= 1e-6).map_or(0.0, |k| (k + 1) as f64 * dt);
    let after_1s = err[1000..].iter().copied().fold(0.0, f64::max);
    println!("computed-torque tracking of the paper's path, 1 kHz zero-order hold, Kp = {kp}, Kd = {kd}");
    println!("  initial error        {:.3e} (rad or m, max over θ1, d4, d7)", err[0]);
    println!("  error stays below 1e-6 from t = {settle:.3} s");
    println!("  max error over [1, 10] s  {after_1s:.3e}");
    println!("  final error at t = 10 s   {final_err:.3e}");
    println!("  peak |τq| = ({:.1} N·m, {:.1} N, {:.1} N)", tau_max[0], tau_max[1], tau_max[2]);
    println!("  plant: {} steps, {} rejected, {} evaluations", stats.n_accepted, stats.n_rejected, stats.nfev);

    // Open loop: the path's feedforward forces alone, from the same start.
    let feedforward = |t: f64, _q: &Vector3, _qd: &Vector3| {
        let (q, qd, qdd) = paper::fk_inputs(t);
        arm.inverse_dynamics(&q, &qd, &qdd)
    };
    let ts: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.01).collect();
    let open = arm.simulate(feedforward, (0.0, 10.0), q0, qd0, &SimOptions::default().t_eval(ts))?;
    let open_err = open.t.iter().zip(&open.q).map(|(&t, q)| (paper::fk_inputs(t).0 - q).amax()).fold(0.0, f64::max);
    let how = match &open.status {
        SimStatus::Completed => "ran to 10 s".to_string(),
        other => format!("ended: {other}"),
    };
    println!("open loop (feedforward only) from the same start: max error {open_err:.3e}, {how}");
    Ok(())
}
