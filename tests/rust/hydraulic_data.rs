//! Hydraulic data as users specify them (docs/model.md §10.1–10.2): each
//! chamber's effective bulk modulus from the oil's, the hose's and the
//! tube wall's, a sharp-edged orifice (no laminar region), relief valves
//! per line, and the warnings for implausible values. Each law is checked
//! against its formula written here, through `hydraulic_rhs`' flows.

use core::convert::Infallible;
use hydroarm::description::{Description, ReliefValves};
use hydroarm::simulate::SimStatus;
use hydroarm::{presets, Arm, Command, Coords, ValveSimOptions};

fn excavator() -> Description {
    presets::description("compact-excavator").unwrap()
}

const Q: [f64; 4] = [0.0, 0.2, 0.25, 0.2];

/// The oil's β(p) of the preset's circuit, written independently.
fn beta_oil(d: &Description, p: f64) -> f64 {
    let c = d.hydraulics.as_ref().unwrap();
    c.bulk_modulus * (1.0 - (-p / c.cavitation_pressure).exp())
}

/// (V_A, V_B, hose) of cylinder i at stroke x, from the description.
fn volumes(d: &Description, i: usize, x: f64) -> (f64, f64, f64) {
    let l = &d.links[i];
    let h = l.cylinder.hydraulics.as_ref().unwrap();
    let aa = std::f64::consts::PI * h.bore * h.bore / 4.0;
    let ab = std::f64::consts::PI * (h.bore * h.bore - h.rod_diameter * h.rod_diameter) / 4.0;
    let [lo, hi] = l.cylinder.stroke;
    (h.dead_volume_a + h.hose_volume + aa * (x - lo), h.dead_volume_b + h.hose_volume + ab * (hi - x), h.hose_volume)
}

/// ṗ of both chambers of cylinder 0 at rest with the valves closed and
/// the pressures (pa, pb), with the flows of the step (`aux`).
fn rates(arm: &Arm, pa: f64, pb: f64, qd: &[f64]) -> (f64, f64, hydroarm::hydraulics::rhs::Aux) {
    let k = arm.links();
    let mut p_a = vec![5e6; k];
    let mut p_b = vec![3e6; k];
    p_a[0] = pa;
    p_b[0] = pb;
    let y = arm.hydraulic_state(&Q, qd, &p_a, &p_b, None).unwrap();
    let (dy, aux) = arm.hydraulic_rhs(&y, &Command::closed(k), true).unwrap();
    let l = arm.hydraulic_layout().unwrap();
    (dy[l.pa], dy[l.pb], aux)
}

#[test]
fn effective_bulk_modulus_adds_the_hose_and_wall_compliances() {
    let mut d = excavator();
    let (b_hose, b_wall) = (4e8, 2e10);
    for l in &mut d.links {
        let h = l.cylinder.hydraulics.as_mut().unwrap();
        h.hose_bulk_modulus = Some(b_hose);
        h.wall_bulk_modulus = Some(b_wall);
    }
    let arm = Arm::from_description(d.clone()).unwrap();
    let rigid = Arm::preset("compact-excavator").unwrap();
    let qd = [0.0, 0.03, 0.0, 0.0];
    let h = d.links[0].cylinder.hydraulics.as_ref().unwrap();
    let aa = std::f64::consts::PI * h.bore * h.bore / 4.0;
    let ab = std::f64::consts::PI * (h.bore * h.bore - h.rod_diameter * h.rod_diameter) / 4.0;
    for (pa, pb) in [(8e6, 2e6), (2e5, 1.5e5), (2.3e7, 1e6)] {
        let (dpa, dpb, aux) = rates(&arm, pa, pb, &qd);
        let (va, vb, hose) = volumes(&d, 0, Q[1]);
        let eff = |p: f64, v: f64| 1.0 / (1.0 / beta_oil(&d, p) + hose / v / b_hose + (v - hose) / v / b_wall);
        // Net inflow: closed valve, the relief's flow, the piston's.
        let want_a = eff(pa, va) / va * (-aux.q_relief_a[0] - aa * qd[1]);
        let want_b = eff(pb, vb) / vb * (-aux.q_relief_b[0] + ab * qd[1]);
        assert!((dpa - want_a).abs() <= 1e-12 * want_a.abs(), "{dpa} vs {want_a}");
        assert!((dpb - want_b).abs() <= 1e-12 * want_b.abs(), "{dpb} vs {want_b}");
        // Softer than the oil alone.
        let (ra, _, _) = rates(&rigid, pa, pb, &qd);
        assert!(dpa.abs() < ra.abs());
    }
    // Rigid hoses and tube: exactly the oil's (the preset's numbers, bit
    // for bit).
    let mut d2 = excavator();
    d2.links[0].cylinder.hydraulics.as_mut().unwrap().hose_bulk_modulus = None;
    let same = Arm::from_description(d2).unwrap();
    assert_eq!(rates(&same, 8e6, 2e6, &qd).0, rates(&rigid, 8e6, 2e6, &qd).0);
}

#[test]
fn energy_ledger_closes_with_compliant_hoses() {
    let mut d = excavator();
    for l in &mut d.links {
        l.cylinder.hydraulics.as_mut().unwrap().hose_bulk_modulus = Some(3e8);
    }
    let arm = Arm::from_description(d).unwrap();
    let hold = arm.hydraulic_inverse_dynamics(&Q, &[0.0; 4], &[0.0; 4]).unwrap();
    let y0 = arm.hydraulic_state(&Q, &[0.0; 4], hold.p_a(), hold.p_b(), None).unwrap();
    let ctrl = |t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> {
        let mut c = Command::closed(3);
        for i in 0..3 {
            c.spool[i] = 0.4 * (2.0 * t + i as f64).sin();
        }
        Ok(c)
    };
    let sim = arm.simulate_valves(ctrl, (0.0, 1.0), &y0, &ValveSimOptions::default()).unwrap();
    assert!(matches!(sim.status, SimStatus::Completed), "{}", sim.status);
    let e = sim.energies.last().unwrap();
    let pump = e[0];
    let hyd = e[1] + e[2] + e[3] + e[4] + e[5];
    assert!((pump - hyd).abs() <= 1e-6 * pump, "pump {pump} J vs {hyd} J");
    let arm_gain = sim.energy.last().unwrap().total - sim.energy[0].total;
    let rest = e[1] + e[2] + e[3] + e[4] + e[6] + e[7] + arm_gain - e[8];
    assert!((pump - rest).abs() <= 1e-6 * pump, "pump {pump} J vs {rest} J");
}

#[test]
fn a_sharp_edged_orifice_has_no_laminar_region_and_no_nan() {
    let mut d = excavator();
    d.links[0].cylinder.hydraulics.as_mut().unwrap().valve.laminar_pressure_drop = Some(0.0);
    let arm = Arm::from_description(d.clone()).unwrap();
    let h = d.links[0].cylinder.hydraulics.as_ref().unwrap();
    let kv = h.valve.nominal_flow / h.valve.nominal_pressure_drop.sqrt();
    let p_s = d.hydraulics.as_ref().unwrap().supply_pressure;
    let k = arm.links();
    for pa in [p_s, p_s - 1.0, p_s - 1e5, 1e6] {
        let mut p_a = vec![5e6; k];
        p_a[0] = pa;
        let y = arm.hydraulic_state(&Q, &[0.0; 4], &p_a, &vec![3e6; k], None).unwrap();
        let mut cmd = Command::closed(k);
        cmd.spool[0] = 1.0;
        let (dy, aux) = arm.hydraulic_rhs(&y, &cmd, true).unwrap();
        assert!(dy.as_slice().iter().all(|x| x.is_finite()), "NaN at p_A = {pa}");
        let dp: f64 = p_s - pa;
        let want = kv * dp.abs().sqrt() * dp.signum();
        assert!((aux.q_a[0] - want).abs() <= 1e-15 + 1e-13 * want.abs(), "Q_A {} vs {want} at Δp = {dp}", aux.q_a[0]);
    }
}

#[test]
fn relief_valves_only_on_the_lines_that_have_them() {
    for (which, on_a, on_b) in [(ReliefValves::Both, true, true), (ReliefValves::A, true, false), (ReliefValves::B, false, true), (ReliefValves::None, false, false)] {
        let mut d = excavator();
        d.links[0].cylinder.hydraulics.as_mut().unwrap().relief_valves = which;
        let arm = Arm::from_description(d.clone()).unwrap();
        // Both lines 5 % over the relief setting.
        let (_, _, aux) = rates(&arm, 24e6 * 1.05, 24e6 * 1.05, &[0.0; 4]);
        assert_eq!(aux.q_relief_a[0] > 0.0, on_a, "{which:?}");
        assert_eq!(aux.q_relief_b[0] > 0.0, on_b, "{which:?}");
        // A round trip keeps the choice.
        let again = Arm::from_toml_str(&arm.description().to_toml_string().unwrap()).unwrap();
        assert_eq!(again.description().links[0].cylinder.hydraulics.as_ref().unwrap().relief_valves, which);
    }
}

#[test]
fn implausible_values_load_with_a_warning_naming_the_field() {
    assert!(Arm::preset("compact-excavator").unwrap().warnings().is_empty());
    let cases: [(&str, fn(&mut Description)); 4] = [
        ("hydraulics.bulk_modulus", |d| d.hydraulics.as_mut().unwrap().bulk_modulus = 1.4e15),
        ("links[1].cylinder.hydraulics.friction.viscous", |d| d.links[1].cylinder.hydraulics.as_mut().unwrap().friction.viscous = 2e9),
        ("links[2].cylinder.hydraulics.dead_volume_b", |d| d.links[2].cylinder.hydraulics.as_mut().unwrap().dead_volume_b = 1e-9),
        ("links[0].cylinder.hydraulics.hose_bulk_modulus", |d| d.links[0].cylinder.hydraulics.as_mut().unwrap().hose_bulk_modulus = Some(4e14)),
    ];
    for (field, spoil) in cases {
        let mut d = excavator();
        spoil(&mut d);
        let arm = Arm::from_description(d).unwrap();
        let w = arm.warnings();
        assert_eq!(w.len(), 1, "{field}: {w:?}");
        assert_eq!(w[0].field, field);
        assert!(w[0].message.contains("implausibly") && w[0].message.contains("usual"), "{}", w[0].message);
    }
    // A negative modulus is an error, not a warning.
    let mut d = excavator();
    d.links[0].cylinder.hydraulics.as_mut().unwrap().wall_bulk_modulus = Some(-1.0);
    let e = Arm::from_description(d).unwrap_err().to_string();
    assert!(e.contains("links[0].cylinder.hydraulics.wall_bulk_modulus"), "{e}");
}

/// The boom cylinder retracting at 0.1 m/s when its valve is shut: the
/// rod side, expanding with no oil to fill it, falls towards zero pressure
/// (the oil's stiffness vanishing there, §10.2: cavitation) unless a
/// make-up check valve feeds it from tank. (min p_B over the run, Pa; the
/// make-up flows and the energy ledger.)
fn boom_stopped_while_lowering(makeup: bool) -> (f64, f64, f64, f64) {
    let mut d = excavator();
    if makeup {
        d.links[0].cylinder.hydraulics.as_mut().unwrap().anti_cavitation = Some(hydroarm::description::AntiCavitation { cracking_pressure: None, nominal_flow: None, nominal_pressure_drop: None });
    }
    let arm = Arm::from_description(d).unwrap();
    let hold = arm.hydraulic_inverse_dynamics(&Q, &[0.0; 4], &[0.0; 4]).unwrap();
    let qd = [0.0, -0.1, 0.0, 0.0];
    let y0 = arm.hydraulic_state(&Q, &qd, hold.p_a(), hold.p_b(), None).unwrap();
    let closed = |_t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]| -> Result<Command, Infallible> { Ok(Command::closed(3)) };
    let opts = ValveSimOptions::default().t_eval((0..=200).map(|i| 0.0005 * i as f64).collect());
    let sim = arm.simulate_valves(closed, (0.0, 0.1), &y0, &opts).unwrap();
    assert!(matches!(sim.status, SimStatus::Completed), "{}", sim.status);
    let min_pb = sim.p_b.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let makeup_max = sim.aux.iter().map(|a| a.q_makeup_b[0]).fold(0.0, f64::max);
    let e = sim.energies.last().unwrap();
    (min_pb, makeup_max, e[0], e[1] + e[2] + e[3] + e[4] + e[5])
}

#[test]
fn a_make_up_valve_keeps_a_stopped_cylinder_from_cavitating() {
    let (bare, q0, _, _) = boom_stopped_while_lowering(false);
    let (fed, q1, pump, hyd) = boom_stopped_while_lowering(true);
    let p_t = 1e5;
    eprintln!("boom stopped while lowering: min p_B {bare:.3e} Pa without make-up, {fed:.3e} Pa with (peak make-up flow {q1:.3e} m^3/s)");
    assert_eq!(q0, 0.0);
    assert!(bare < 0.05 * p_t, "without the valve the rod side should cavitate: min p_B = {bare} Pa");
    // With it the line stays within a few cracking pressures of the tank's.
    assert!(fed > p_t - 3e4 - 0.5e5, "min p_B = {fed} Pa");
    assert!(q1 > 0.0);
    // The law, written here: (Q_m/Δp_m) w ln(1 + e^((p_T − Δp_c − p)/w))
    // (ln_1p: far shut the flow is tiny and ln(1 + x) would round it),
    // w = 0.1 Δp_m, Q_m the valve's nominal flow, Δp_c 3e4, Δp_m 1e5.
    let mut d = excavator();
    d.links[0].cylinder.hydraulics.as_mut().unwrap().anti_cavitation = Some(hydroarm::description::AntiCavitation { cracking_pressure: Some(5e4), nominal_flow: Some(2e-3), nominal_pressure_drop: None });
    let arm = Arm::from_description(d).unwrap();
    for pb in [2e3, 2e4, 5e4, 2e5] {
        let (_, _, aux) = rates(&arm, 5e6, pb, &[0.0; 4]);
        let w = 0.1 * 1e5;
        let want = 2e-3 / 1e5 * w * ((p_t - 5e4 - pb) / w).exp().ln_1p();
        assert!((aux.q_makeup_b[0] - want).abs() <= 1e-12 * want.max(1e-12), "p_B {pb}: {} vs {want}", aux.q_makeup_b[0]);
        assert_eq!(aux.q_makeup_a[1], 0.0);
    }
    // The hydraulic side of the ledger still closes (pump work 0: valves shut).
    assert!((pump - hyd).abs() <= 1e-6 * hyd.abs().max(1.0), "pump {pump} vs {hyd}");
}
