//! Position control of the compact excavator's bucket tip through its
//! valves, at 1 kHz: inverse kinematics (tip and bucket angle) gives the
//! strokes the path needs, hydraulic inverse dynamics the flows and
//! pressures, from which the spool feed-forward follows; a proportional
//! term on each stroke's error closes the loop. The plant is the
//! valve-driven model (docs/model.md §10), the spools held for each 1 ms
//! sample.
//!
//!     cargo run --release --example valve_control
//!
//! It prints the tracking error of the tip and each cylinder's peak
//! pressures.

use core::convert::Infallible;
use hydroarm::{Arm, Command, Coords, Vector3, ValveSimOptions};

/// A quintic 0 → 1 over [0, 1] with zero rate and acceleration at both
/// ends.
fn smooth(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// The bucket tip's path: from the start pose 0.8 m in and 0.4 m down
/// along a straight line over 4 s (a grading pass), the bucket angle
/// turning by 0.3 rad, then held.
fn path(t: f64, start: &Vector3, pitch0: f64) -> (Vector3, f64) {
    let s = smooth(t / 4.0);
    (Vector3::new(start[0] - 0.8 * s, start[1], start[2] - 0.4 * s), pitch0 + 0.3 * s)
}

fn main() -> Result<(), hydroarm::Error> {
    let arm = Arm::preset("compact-excavator")?;
    let (n, k) = (arm.n(), arm.links());
    let d = arm.description();
    let areas: Vec<(f64, f64, f64)> = d
        .links
        .iter()
        .map(|l| {
            let h = l.cylinder.hydraulics.as_ref().expect("the preset has hydraulic data");
            let aa = core::f64::consts::PI * h.bore * h.bore / 4.0;
            let ab = core::f64::consts::PI * (h.bore * h.bore - h.rod_diameter * h.rod_diameter) / 4.0;
            (aa, ab, h.valve.nominal_flow / h.valve.nominal_pressure_drop.sqrt())
        })
        .collect();
    let circuit = d.hydraulics.clone().expect("the preset has a circuit");
    let p_s = circuit.supply_pressure;

    let q0 = [0.0, 0.2, 0.25, 0.2];
    let start = arm.ee_position(&q0)?;
    let pitch0 = arm.tool_pitch(&q0)?;
    let hold = arm.hydraulic_inverse_dynamics(&q0, &[0.0; 4], &[0.0; 4])?;
    let mut y = arm.hydraulic_state(&q0, &[0.0; 4], hold.p_a(), hold.p_b(), None)?;
    let layout = arm.hydraulic_layout()?;

    // The strokes the path needs at t, continuing the branch of `prev`.
    let target = |t: f64, prev: &Coords| -> Result<Coords, hydroarm::Error> {
        let (e, p) = path(t, &start, pitch0);
        Ok(arm.ik_near(&e, Some(p), prev)?.q)
    };
    let dt: f64 = 1e-3;
    // Spool per metre of stroke error is gain / 0.05. Above about 1.5 the
    // proportional term excites the oil columns' modes (the pressures swing
    // towards relief and the error grows: 2 gives 47 mm, 4 gives 65 mm).
    let (t_end, gain): (f64, f64) = (6.0, 1.0);
    let opts = ValveSimOptions::with_tolerances(1e-6, 1e-9);
    let mut q_ref = Coords::from(q0);
    let mut worst = 0.0f64;
    let mut sum2 = 0.0;
    let mut peaks = vec![(0.0f64, 0.0f64); k];
    let steps = (t_end / dt).round() as usize;
    let clock = std::time::Instant::now();
    for i in 0..steps {
        let t = i as f64 * dt;
        // Reference strokes and their rates by central differences of the
        // inverse kinematics (the path is smooth).
        let q_now = target(t, &q_ref)?;
        let q_next = target(t + dt, &q_now)?;
        let q_prev = target((t - dt).max(0.0), &q_now)?;
        let mut qd_ref = Coords::zeros(n);
        let mut qdd_ref = Coords::zeros(n);
        for j in 0..n {
            qd_ref[j] = (q_next[j] - q_prev[j]) / (2.0 * dt);
            qdd_ref[j] = (q_next[j] - 2.0 * q_now[j] + q_prev[j]) / (dt * dt);
        }
        q_ref = q_now;
        // Feed-forward: the meter-in pressures of the reference motion and
        // the spool that passes its flow at them; feedback on the strokes.
        let ff = arm.hydraulic_inverse_dynamics(&q_ref, &qd_ref, &qdd_ref)?;
        let q_meas: Vec<f64> = (0..n).map(|j| y[j]).collect();
        let mut cmd = Command::closed(k);
        for c in 0..k {
            let (aa, ab, kv) = areas[c];
            let v = qd_ref[1 + c];
            let u_ff = if v >= 0.0 {
                aa * v / (kv * (p_s - ff.p_a()[c]).max(1e5).sqrt())
            } else {
                ab * v / (kv * (p_s - ff.p_b()[c]).max(1e5).sqrt())
            };
            let e = q_ref[1 + c] - q_meas[1 + c];
            cmd.spool[c] = (u_ff + gain * e / 0.05).clamp(-1.0, 1.0);
        }
        cmd.slew_torque = ff.slew_torque + 5e4 * (q_ref[0] - q_meas[0]) - 1e4 * y[n];
        let hold_cmd = move |_t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> { Ok(cmd) };
        let sim = arm.simulate_valves(hold_cmd, (t, t + dt), &y, &opts)?;
        if !sim.status.is_success() {
            eprintln!("the plant stopped at t = {t}: {}", sim.status);
            break;
        }
        y = sim.y_final;
        for c in 0..k {
            peaks[c].0 = peaks[c].0.max(y[layout.pa + c]);
            peaks[c].1 = peaks[c].1.max(y[layout.pb + c]);
        }
        let (e_ref, _) = path(t + dt, &start, pitch0);
        let tip = arm.ee_position(&y.as_slice()[..n])?;
        let err = (tip - e_ref).norm();
        worst = worst.max(err);
        sum2 += err * err;
    }
    println!("compact excavator, bucket tip through the valves at 1 kHz ({:.1} s of control in {:.2?}):", t_end, clock.elapsed());
    println!("  tip tracking error: max {:.2} mm, rms {:.2} mm", worst * 1e3, (sum2 / steps as f64).sqrt() * 1e3);
    for (c, name) in arm.cylinder_names().iter().enumerate() {
        println!("  {name}: peak p_A {:.2} MPa, peak p_B {:.2} MPa", peaks[c].0 / 1e6, peaks[c].1 / 1e6);
    }
    Ok(())
}
