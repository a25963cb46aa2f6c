//! The hydraulic layer: hydraulic inverse dynamics, the valve-driven model,
//! end stops. The checks recompute areas, volumes and the oil's stiffness
//! from the description's numbers (docs/model.md §10), not from the crate.

use core::convert::Infallible;
use core::f64::consts::PI;
use hydroarm::description::{Circuit, Description};
use hydroarm::paper::force_law;
use hydroarm::simulate::{SimOptions, SimStatus};
use hydroarm::{paper, Arm, Command, Coords, ValveSimOptions};

/// (A_A, A_B, V_A(d), V_B(d)) of cylinder `k` of `arm`, from its description.
fn geometry(arm: &Arm, k: usize, d: f64) -> (f64, f64, f64, f64) {
    let c = &arm.description().links[k].cylinder;
    let h = c.hydraulics.as_ref().unwrap();
    let aa = PI * h.bore * h.bore / 4.0;
    let ab = PI * (h.bore * h.bore - h.rod_diameter * h.rod_diameter) / 4.0;
    let va = h.dead_volume_a + h.hose_volume + aa * (d - c.stroke[0]);
    let vb = h.dead_volume_b + h.hose_volume + ab * (c.stroke[1] - d);
    (aa, ab, va, vb)
}

fn circuit(arm: &Arm) -> Circuit {
    arm.description().hydraulics.clone().unwrap()
}

/// β(p) = β_e (1 − e^(−p/p_c)).
fn beta(c: &Circuit, p: f64) -> f64 {
    c.bulk_modulus * (1.0 - (-p / c.cavitation_pressure).exp())
}

/// Every preset has hydraulic data; its hydraulic inverse dynamics give
/// back the rigid-body forces plus friction as p_A A_A − p_B A_B, in the
/// meter-in arrangement, with the flows A ḋ and the power F ḋ.
#[test]
fn inverse_dynamics_is_meter_in() {
    for name in hydroarm::presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        assert!(arm.has_hydraulics(), "{name}");
        let (n, k, s) = (arm.n(), arm.links(), arm.slews() as usize);
        let c = circuit(&arm);
        let back = c.back_pressure.unwrap_or(c.tank_pressure);
        let mut q = vec![0.0; n];
        for i in 0..n {
            let (lo, hi) = arm.coordinate_limits(i).unwrap();
            q[i] = if lo.is_finite() { lo + 0.55 * (hi - lo) } else { 0.3 };
        }
        if name == "my-hoan-2019" {
            q = vec![0.3, 0.15, 0.2];
        }
        for sign in [-1.0, 1.0] {
            let qd: Vec<f64> = (0..n).map(|i| sign * 0.02 * (i as f64 + 1.0)).collect();
            let qdd: Vec<f64> = (0..n).map(|i| 0.05 * (i as f64 - 1.0)).collect();
            let h = arm.hydraulic_inverse_dynamics(&q, &qd, &qdd).unwrap();
            let tau = arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
            assert_eq!(h.len(), k);
            if s == 1 {
                assert_eq!(h.slew_torque, tau[0]);
            }
            for i in 0..k {
                let (aa, ab, _, _) = geometry(&arm, i, q[s + i]);
                let f = h.p_a()[i] * aa - h.p_b()[i] * ab;
                assert!((f - h.force()[i]).abs() <= 1e-9 * h.force()[i].abs().max(1.0), "{name} {i}");
                assert!((h.force()[i] - h.rigid()[i] - h.friction()[i]).abs() <= 1e-9 * h.force()[i].abs().max(1.0));
                assert_eq!(h.rigid()[i], tau[s + i]);
                // Friction opposes the motion.
                assert!(h.friction()[i] * qd[s + i] > 0.0);
                // Meter-in: one chamber at the back pressure.
                let at_back = (h.p_a()[i] - back).abs() < 1e-9 * back || (h.p_b()[i] - back).abs() < 1e-9 * back;
                assert!(at_back, "{name} {i}: {} {}", h.p_a()[i], h.p_b()[i]);
                assert!((h.q_a()[i] - aa * qd[s + i]).abs() <= 1e-15);
                assert!((h.q_b()[i] - ab * qd[s + i]).abs() <= 1e-15);
                let p = h.power()[i];
                assert!((p - h.force()[i] * qd[s + i]).abs() <= 1e-9 * p.abs().max(1e-6));
            }
            // The pump feeds the inflow chambers.
            let mut flow = 0.0;
            for i in 0..k {
                let (aa, ab, _, _) = geometry(&arm, i, q[s + i]);
                let v = qd[s + i];
                flow += if v > 0.0 { aa * v } else { -ab * v };
            }
            assert!((h.pump_flow - flow).abs() <= 1e-12 * flow);
            assert!((h.pump_power - h.pump_pressure * h.pump_flow).abs() <= 1e-9 * h.pump_power);
            assert!(h.over_relief.is_none(), "{name}: {:?}", h.over_relief);
        }
    }
}

/// A motion that needs more than a cylinder's relief pressure is flagged
/// with the cylinder and the pressure.
#[test]
fn over_relief_is_flagged() {
    let arm = Arm::preset("compact-excavator").unwrap().with_payload(hydroarm::Payload { mass: 5000.0, inertia: None }).unwrap();
    let q = [0.0, 0.3, 0.25, 0.2];
    let h = arm.hydraulic_inverse_dynamics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let (i, p) = h.over_relief.expect("5 t at the bucket tip needs more than 24 MPa");
    let relief = arm.description().links[i].cylinder.hydraulics.as_ref().unwrap().relief_pressure;
    assert!(p > relief);
    assert_eq!(p, h.p_a()[i].max(h.p_b()[i]));
}

/// An arm without hydraulic data says so.
#[test]
fn arm_without_hydraulics() {
    let mut d = hydroarm::presets::description("compact-excavator").unwrap();
    d.hydraulics = None;
    for l in &mut d.links {
        l.cylinder.hydraulics = None;
    }
    let arm = Arm::from_description(d).unwrap();
    assert!(!arm.has_hydraulics());
    let e = arm.hydraulic_inverse_dynamics(&[0.0, 0.2, 0.25, 0.2], &[0.0; 4], &[0.0; 4]).unwrap_err();
    assert!(e.to_string().contains("hydraulic"), "{e}");
    // Cylinder data without a circuit is refused, naming the field.
    let mut d = hydroarm::presets::description("compact-excavator").unwrap();
    d.hydraulics = None;
    match Arm::from_description(d) {
        Err(hydroarm::Error::InvalidDescription { field, .. }) => assert_eq!(field, "links[0].cylinder.hydraulics"),
        other => panic!("{other:?}"),
    }
}

/// The energy of a valve-driven run balances: the pump's work equals the
/// throttling losses, the energy carried to tank, the oil's compression,
/// leakage, friction, end stops and the arm's energy less the slew's work —
/// the last from the arm's energy function, independently of the
/// integrals. To 1e-6 relative (seen ~1e-9).
#[test]
fn energy_balances_over_a_valve_driven_run() {
    for name in hydroarm::presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        let (n, k) = (arm.n(), arm.links());
        let mut q = vec![0.0; n];
        for i in 0..n {
            let (lo, hi) = arm.coordinate_limits(i).unwrap();
            q[i] = if lo.is_finite() { lo + 0.5 * (hi - lo) } else { 0.0 };
        }
        if name == "my-hoan-2019" {
            q = vec![0.0, 0.15, 0.2];
        }
        let hold = arm.hydraulic_inverse_dynamics(&q, &vec![0.0; n], &vec![0.0; n]).unwrap();
        let y0 = arm.hydraulic_state(&q, &vec![0.0; n], hold.p_a(), hold.p_b(), None).unwrap();
        let slews = arm.slews();
        let ctrl = move |t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> {
            let mut c = Command::closed(k);
            for i in 0..k {
                c.spool[i] = 0.4 * (2.0 * t + i as f64).sin();
            }
            c.slew_torque = if slews { 50.0 * t.cos() } else { 0.0 };
            Ok(c)
        };
        let sim = arm.simulate_valves(ctrl, (0.0, 1.5), &y0, &ValveSimOptions::default()).unwrap();
        assert!(matches!(sim.status, SimStatus::Completed), "{name}: {}", sim.status);
        let e = sim.energies.last().unwrap();
        let arm_gain = sim.energy.last().unwrap().total - sim.energy[0].total;
        let pump = e[0];
        let rest = e[1] + e[2] + e[3] + e[4] + e[6] + e[7] + arm_gain - e[8];
        assert!(pump > 0.0);
        assert!((pump - rest).abs() <= 1e-6 * pump, "{name}: pump {pump} J vs {rest} J");
        // The hydraulic side alone: pump = throttling + tank + compression
        // + leakage + piston work.
        let hyd = e[1] + e[2] + e[3] + e[4] + e[5];
        assert!((pump - hyd).abs() <= 1e-6 * pump, "{name}");
    }
}

/// The flow balance of each chamber holds at every output point:
/// net inflow = A ḋ (cap side; − for the rod side) + V ṗ / β(p).
#[test]
fn flow_balance_at_every_output_point() {
    let arm = Arm::preset("compact-excavator").unwrap();
    let (n, k, s) = (arm.n(), arm.links(), 1);
    let c = circuit(&arm);
    let q = [0.0, 0.2, 0.25, 0.2];
    let hold = arm.hydraulic_inverse_dynamics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let y0 = arm.hydraulic_state(&q, &[0.0; 4], hold.p_a(), hold.p_b(), None).unwrap();
    let ctrl = |t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> {
        let mut cmd = Command::closed(3);
        cmd.spool[0] = 0.5 * (3.0 * t).sin();
        cmd.spool[1] = -0.3;
        cmd.spool[2] = 0.2 * (5.0 * t).cos();
        Ok(cmd)
    };
    let sim = arm.simulate_valves(ctrl, (0.0, 1.0), &y0, &ValveSimOptions::default()).unwrap();
    assert!(sim.t.len() > 50);
    let mut worst = 0.0f64;
    for j in 0..sim.t.len() {
        let (q, qd, aux) = (&sim.q[j], &sim.qd[j], &sim.aux[j]);
        for i in 0..k {
            let (aa, ab, va, vb) = geometry(&arm, i, q[s + i]);
            let h = arm.description().links[i].cylinder.hydraulics.as_ref().unwrap();
            let (pa, pb) = (sim.p_a[j][i], sim.p_b[j][i]);
            let leak = h.leakage * (pa - pb);
            let in_a = aux.q_a[i] - aux.q_relief_a[i] - leak;
            let in_b = aux.q_b[i] - aux.q_relief_b[i] + leak;
            let ra = in_a - (aa * qd[s + i] + va * sim.dp_a[j][i] / beta(&c, pa));
            let rb = in_b - (-ab * qd[s + i] + vb * sim.dp_b[j][i] / beta(&c, pb));
            let scale = aa * qd[s + i].abs() + in_a.abs() + in_b.abs() + 1e-9;
            worst = worst.max(ra.abs() / scale).max(rb.abs() / scale);
        }
    }
    assert!(worst <= 1e-9, "flow balance off by {worst:e} (relative)");
    let _ = n;
}

/// The right-hand side at a held `State` equals the one-call right-hand
/// side to the bit, at every output point of a driven run and for several
/// commands at one state; a state at another (q, q̇) is refused by name.
#[test]
fn rhs_at_a_state_equals_rhs() {
    let arm = Arm::preset("compact-excavator").unwrap();
    let n = arm.n();
    let q = [0.0, 0.2, 0.25, 0.2];
    let hold = arm.hydraulic_inverse_dynamics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let y0 = arm.hydraulic_state(&q, &[0.0; 4], hold.p_a(), hold.p_b(), None).unwrap();
    let command = |t: f64| {
        let mut cmd = Command::closed(3);
        cmd.spool[0] = 0.5 * (3.0 * t).sin();
        cmd.spool[1] = -0.3;
        cmd.spool[2] = 0.2 * (5.0 * t).cos();
        cmd.slew_torque = 100.0 * t;
        cmd
    };
    let ctrl = |t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> { Ok(command(t)) };
    let sim = arm.simulate_valves(ctrl, (0.0, 0.5), &y0, &ValveSimOptions::default()).unwrap();
    assert!(sim.t.len() > 20);
    let mut checked = 0;
    for j in 0..sim.t.len() {
        let y = arm.hydraulic_state(sim.q[j].as_slice(), sim.qd[j].as_slice(), &sim.p_a[j][..3], &sim.p_b[j][..3], None).unwrap();
        let st = arm.state(&y.as_slice()[..n], &y.as_slice()[n..2 * n]).unwrap();
        for t in [sim.t[j], 0.1, 0.37] {
            let (dy, aux) = arm.hydraulic_rhs(&y, &command(t), true).unwrap();
            let (dy_at, aux_at) = arm.hydraulic_rhs_at(&st, &y, &command(t), true).unwrap();
            assert_eq!(aux, aux_at);
            for (a, b) in dy.iter().zip(dy_at.iter()) {
                assert_eq!(a.to_bits(), b.to_bits(), "t = {}", sim.t[j]);
            }
            checked += 1;
        }
    }
    assert!(checked > 60);
    let other = arm.state(&[0.0, 0.21, 0.25, 0.2], &[0.0; 4]).unwrap();
    let err = arm.hydraulic_rhs_at(&other, &y0, &command(0.0), true).unwrap_err();
    assert!(err.to_string().contains("state"), "{err}");
}

/// A one-cylinder arm without gravity whose only load is its friction:
/// with the valve held open it settles to the speed its flow allows,
/// ḋ = Q_A / A_A, at the pressure the load needs (p_A A_A − p_B A_B equal
/// to the force of the hydraulic inverse dynamics of that motion), both to
/// 1e-6.
#[test]
fn steady_state_speed_and_pressure() {
    let text = r#"
        name = "test-jack"
        tool = "T"
        g = 0.0
        [base]
        points = { O = [0.0, 0.0], P = [-1.0, -2.0] }
        [[links]]
        name = "lever"
        pivot = "O"
        mass = 5.0
        length = 1.0
        points = { X = [0.5, 0.0], T = [1.0, 0.0] }
        [links.cylinder]
        name = "jack"
        from = "P"
        to = "X"
        closed_length = 1.9
        stroke = [0.0, 0.5]
        mode = "left"
        [links.cylinder.hydraulics]
        bore = 0.05
        rod_diameter = 0.025
        dead_volume_a = 5.0e-5
        dead_volume_b = 5.0e-5
        hose_volume = 5.0e-5
        relief_pressure = 20.0e6
        friction = { viscous = 3000.0, coulomb = 400.0, stiction = 500.0 }
        end_stop = { stiffness = 1.0e8, damping = 1.0e5 }
        valve = { nominal_flow = 5.0e-5, nominal_pressure_drop = 3.5e6 }
        [hydraulics]
        supply_pressure = 10.0e6
        tank_pressure = 1.0e5
        bulk_modulus = 1.4e9
    "#;
    let arm = Arm::from_description(Description::from_toml_str(text).unwrap()).unwrap();
    assert_eq!(arm.n(), 1);
    let c = circuit(&arm);
    let y0 = arm.hydraulic_state(&[0.1], &[0.0], &[c.tank_pressure], &[c.tank_pressure], None).unwrap();
    let ctrl = |_t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> {
        let mut cmd = Command::closed(1);
        cmd.spool[0] = 0.6;
        Ok(cmd)
    };
    let opts = ValveSimOptions { atol_p: 1e-6, t_eval: Some(vec![0.0, 0.5, 1.0, 1.5]), ..ValveSimOptions::with_tolerances(1e-10, 1e-12) };
    let sim = arm.simulate_valves(ctrl, (0.0, 1.5), &y0, &opts).unwrap();
    assert!(matches!(sim.status, SimStatus::Completed), "{}", sim.status);
    let j = sim.t.len() - 1;
    let (d, v) = (sim.q[j][0], sim.qd[j][0]);
    assert!(d < 0.5 && v > 0.0, "still inside its travel: d = {d}, v = {v}");
    let (aa, _, _, _) = geometry(&arm, 0, d);
    let speed = sim.aux[j].q_a[0] / aa;
    assert!((v - speed).abs() <= 1e-6 * v, "ḋ = {v} vs Q/A = {speed}");
    // The pressure the load needs, by hydraulic inverse dynamics of the
    // (steady) motion.
    let qdd = arm.forward_dynamics(&[d], &[v], &[sim.aux[j].force[0] - sim.aux[j].friction[0]]).unwrap();
    let h = arm.hydraulic_inverse_dynamics(&[d], &[v], &qdd).unwrap();
    let (aa, ab, _, _) = geometry(&arm, 0, d);
    let f = sim.p_a[j][0] * aa - sim.p_b[j][0] * ab;
    assert!((f - h.force()[0]).abs() <= 1e-6 * f.abs(), "p_A A_A − p_B A_B = {f} N vs {} N", h.force()[0]);
    // And the cap side's pressure is what the load needs on top of the
    // return side's.
    let pa = (h.force()[0] + sim.p_b[j][0] * ab) / aa;
    assert!((pa - sim.p_a[j][0]).abs() <= 1e-6 * pa);
}

/// A slow valve-driven motion's pressures equal the hydraulic inverse
/// dynamics of the same motion to 1e-3, for a meter-in valve (return edges
/// rated 1000 times the inflow edges, so that the return side stays at tank
/// pressure as the inverse dynamics' circuit assumes; with a symmetric
/// valve the return edge's drop is of the order of the inflow edge's, and
/// with return edges only 100 times larger the laminar region still leaves
/// 7 kPa of it at this slow flow).
#[test]
fn quasi_static_pressures_match_inverse_dynamics() {
    let mut d = hydroarm::presets::description("my-hoan-2019").unwrap();
    for l in &mut d.links {
        let v = &mut l.cylinder.hydraulics.as_mut().unwrap().valve;
        v.return_flow = Some(1000.0 * v.nominal_flow);
    }
    let arm = Arm::from_description(d).unwrap();
    let q = [0.0, 0.15, 0.2];
    let hold = arm.hydraulic_inverse_dynamics(&q, &[0.0; 3], &[0.0; 3]).unwrap();
    let y0 = arm.hydraulic_state(&q, &[0.0; 3], hold.p_a(), hold.p_b(), None).unwrap();
    let ctrl = |_t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> {
        let mut cmd = Command::closed(2);
        cmd.spool[0] = 0.02;
        cmd.spool[1] = 0.02;
        Ok(cmd)
    };
    let te: Vec<f64> = (0..=10).map(|i| 1.0 + 0.2 * i as f64).collect();
    let opts = ValveSimOptions::with_tolerances(1e-8, 1e-9).t_eval(te);
    let sim = arm.simulate_valves(ctrl, (0.0, 3.0), &y0, &opts).unwrap();
    assert!(matches!(sim.status, SimStatus::Completed), "{}", sim.status);
    let mut worst = 0.0f64;
    for j in 0..sim.t.len() {
        let (q, qd) = (&sim.q[j], &sim.qd[j]);
        let mut tau = Coords::zeros(3);
        for i in 0..2 {
            tau[1 + i] = sim.aux[j].force[i] - sim.aux[j].friction[i] + sim.aux[j].end_stop[i];
        }
        let qdd = arm.forward_dynamics(q, qd, &tau).unwrap();
        let h = arm.hydraulic_inverse_dynamics(q, qd, &qdd).unwrap();
        for i in 0..2 {
            assert!(qd[1 + i] > 0.0, "moving out");
            worst = worst.max((sim.p_a[j][i] - h.p_a()[i]).abs() / h.p_a()[i]);
        }
    }
    assert!(worst <= 1e-3, "quasi-static pressures differ by {worst:e}");
}

/// The paper's forward-dynamics case with end stops: the strokes stay in
/// their travel (up to the cushions' compression), both cylinders rest on
/// their lower stops while the forces are below the holding forces, and
/// cylinder 1 lifts off when 50(20 + t) N passes its holding force
/// 1194.2755 N, at t = 3.8855 s (the slew's motion shifts it a little).
/// Without end stops it falls into loop 2's dead point at 0.386 s as before.
#[test]
fn paper_case_with_end_stops() {
    let arm = Arm::default();
    let (q0, qd0) = paper::fd_initial_state();
    let free = arm.simulate(force_law, (0.0, 10.0), &q0, &qd0, &SimOptions { end_stops: false, ..SimOptions::default() }).unwrap();
    assert!(matches!(&free.status, SimStatus::Stopped { name, t, .. } if name == "loop2_dead_point" && (t - 0.386).abs() < 1e-3));
    let sim = arm.simulate(force_law, (0.0, 10.0), &q0, &qd0, &SimOptions::default()).unwrap();
    assert!(sim.status.is_success(), "{}", sim.status);
    // Cushion compression is force / stiffness: below 0.1 mm here.
    for q in &sim.q {
        assert!(q[1] >= 0.1 - 1e-4 && q[2] >= 0.1 - 1e-4, "{q:?}");
        assert!(q[1] <= 0.4 + 1e-4 && q[2] <= 0.4 + 1e-4);
    }
    let lift = sim.crossings_of("d4_min").find(|c| c.direction > 0).expect("cylinder 1 lifts off");
    let t_hold = 1194.2755312 / 50.0 - 20.0;
    assert!((lift.t - t_hold).abs() < 0.01, "lift-off at {} s, holding force passed at {t_hold} s", lift.t);
    // Until then both rest on their stops.
    for (t, q) in sim.t.iter().zip(&sim.q) {
        if *t < lift.t - 1e-6 {
            assert!((q[1] - 0.1).abs() < 1e-4 && (q[2] - 0.1).abs() < 1e-4, "t = {t}: {q:?}");
        }
    }
    let stops = sim.end_stop_forces(&arm);
    assert_eq!(stops.len(), sim.t.len());
    assert!(stops[stops.len() / 10][0] > 0.0 || stops[0][0] >= 0.0);
}

/// The integrator's error norm leaves the padding of a fixed-capacity
/// state out: the paper case takes the same steps as with a state of its
/// own size (398 evaluations, as scipy's RK45 takes).
#[test]
fn padding_does_not_change_steps() {
    let arm = Arm::default();
    let (q0, qd0) = paper::fd_initial_state();
    let sim = arm.simulate(force_law, (0.0, 1.0), &q0, &qd0, &SimOptions { end_stops: false, ..SimOptions::default() }).unwrap();
    assert_eq!(sim.nfev, 398);
}

/// A description's hydraulic data are checked field by field.
#[test]
fn hydraulic_validation_names_the_field() {
    let base = hydroarm::presets::description("compact-excavator").unwrap();
    let cases: Vec<(Box<dyn Fn(&mut Description)>, &str)> = vec![
        (Box::new(|d| d.links[0].cylinder.hydraulics.as_mut().unwrap().bore = -0.1), "links[0].cylinder.hydraulics.bore"),
        (Box::new(|d| d.links[1].cylinder.hydraulics.as_mut().unwrap().rod_diameter = 0.2), "links[1].cylinder.hydraulics.rod_diameter"),
        (Box::new(|d| d.links[2].cylinder.hydraulics.as_mut().unwrap().valve.nominal_flow = f64::NAN), "links[2].cylinder.hydraulics.valve.nominal_flow"),
        (Box::new(|d| d.links[0].cylinder.hydraulics.as_mut().unwrap().friction.stiction = Some(1.0)), "links[0].cylinder.hydraulics.friction.stiction"),
        (Box::new(|d| d.hydraulics.as_mut().unwrap().tank_pressure = 3.0e7), "hydraulics.tank_pressure"),
        (Box::new(|d| d.links[2].cylinder.hydraulics = None), "links[2].cylinder.hydraulics"),
    ];
    for (edit, field) in cases {
        let mut d = base.clone();
        edit(&mut d);
        match Arm::from_description(d) {
            Err(hydroarm::Error::InvalidDescription { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}

/// The annotated arm file of the README is a valid description (it is what
/// a new user copies first).
#[test]
fn readme_example_arm_is_valid() {
    let readme = include_str!("../../README.md");
    let start = readme.find("```toml\n").expect("the README has a TOML example") + 8;
    let end = start + readme[start..].find("```").unwrap();
    let arm = Arm::from_toml_str(&readme[start..end]).unwrap();
    assert!(arm.warnings().is_empty(), "{:?}", arm.warnings());
    assert_eq!(arm.limit_names().last().map(String::as_str), Some("jib_linkage_dead_point"));
}

/// The RODAS option solves a stiff linear system (eigenvalues −1 and −10⁶)
/// to its tolerance in a few dozen steps, where the explicit RK45 needs
/// about a million; and both methods give the same valve-driven run.
#[test]
fn rodas_on_stiff_problems_and_against_rk45() {
    use hydroarm::integrate::{Ivp, Method, Options};
    use hydroarm::nalgebra::Vector2;
    // y' = A y with y(0) = (1, 1): y1 = e^(−t) + (e^(−t) − e^(−10⁶ t))·10⁶/(10⁶ − 1)·0, exact below.
    let lam = 1e6;
    let rhs = |_t: f64, y: &Vector2<f64>| Ok::<_, ()>(Vector2::new(-y[0], -lam * (y[1] - y[0].cos())));
    let opts = Options { method: Method::Rodas4, ..Options::with_tolerances(1e-8, 1e-10) };
    let sol = Ivp::new(rhs, (0.0, 2.0), Vector2::new(1.0, 1.0)).options(opts).solve().unwrap();
    assert!(sol.success());
    // y1 = e^(−t); y2 follows cos(y1) within O(1/λ) after the transient.
    assert!((sol.y_final[0] - (-2f64).exp()).abs() < 1e-7, "{}", sol.y_final[0]);
    assert!((sol.y_final[1] - (-2f64).exp().cos()).abs() < 1e-5);
    assert!(sol.n_accepted < 200, "{} steps", sol.n_accepted);

    let arm = Arm::preset("compact-excavator").unwrap();
    let q = [0.0, 0.2, 0.25, 0.2];
    let hold = arm.hydraulic_inverse_dynamics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let y0 = arm.hydraulic_state(&q, &[0.0; 4], hold.p_a(), hold.p_b(), None).unwrap();
    let ctrl = |t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> {
        let mut cmd = Command::closed(3);
        cmd.spool[0] = 0.3 * (2.0 * t).sin();
        cmd.spool[2] = -0.2;
        Ok(cmd)
    };
    let te = vec![0.25, 0.5, 0.75, 1.0];
    let run = |method| {
        let o = ValveSimOptions { atol_p: 1e-4, t_eval: Some(te.clone()), ..ValveSimOptions::with_tolerances(1e-9, 1e-12).method(method) };
        arm.simulate_valves(ctrl, (0.0, 1.0), &y0, &o).unwrap()
    };
    let (a, b) = (run(Method::Rk45), run(Method::Rodas4));
    for j in 0..te.len() {
        for i in 0..4 {
            assert!((a.q[j][i] - b.q[j][i]).abs() <= 1e-6 * a.q[j][i].abs().max(0.1), "q[{i}] at {}: {} vs {}", te[j], a.q[j][i], b.q[j][i]);
        }
        for i in 0..3 {
            assert!((a.p_a[j][i] - b.p_a[j][i]).abs() <= 1e-6 * a.p_a[j][i], "p_A[{i}] at {}", te[j]);
        }
    }
}
