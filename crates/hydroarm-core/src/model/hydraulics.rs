//! The compiled hydraulic data of an arm (docs/model.md §10): per cylinder
//! its areas, volumes, friction, end stops, relief and valve, and the
//! circuit's supply — checked and compiled once from the description's
//! `hydraulics` tables. The laws that use them are in `crate::hydraulics`.

use crate::prelude::*;
use crate::fixed::MAX_LINKS;
use crate::description::{Circuit, CylinderHydraulics, Description, ReliefValves, Warning};
use crate::model::compile::bad;
use crate::error::Result;
use core::f64::consts::PI;

/// One cylinder's compiled hydraulic data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cyl {
    /// Cap-side and rod-side areas A_A, A_B, m².
    pub area_a: f64,
    pub area_b: f64,
    /// Chamber volumes at the stroke ends plus hoses: V_A = va0 + A_A (d −
    /// d_min), V_B = vb0 + A_B (d_max − d), m³.
    pub va0: f64,
    pub vb0: f64,
    /// The stroke's travel, m.
    pub d_min: f64,
    pub d_max: f64,
    pub leakage: f64,
    pub relief: f64,
    /// Relief valve: full nominal flow at 10 % over the relief pressure,
    /// opening smoothly over a 1 % band.
    pub relief_gain: f64,
    pub relief_band: f64,
    /// 1 where line A (B) has a relief valve, 0 where it has none.
    pub relief_on_a: f64,
    pub relief_on_b: f64,
    /// The hose volume of each line (m³) and the hose's and the tube
    /// wall's compliances 1/β (1/Pa; 0: rigid).
    pub hose: f64,
    pub inv_beta_hose: f64,
    pub inv_beta_wall: f64,
    /// Make-up check valves from tank (both lines): the flow
    /// (Q_m/Δp_m) w softplus((p_T − Δp_c − p)/w), w = 0.1 Δp_m; gain 0:
    /// none.
    pub makeup_gain: f64,
    pub makeup_crack: f64,
    pub makeup_band: f64,
    pub viscous: f64,
    pub coulomb: f64,
    pub stiction: f64,
    pub v_stribeck: f64,
    pub v_smooth: f64,
    pub stop_k: f64,
    pub stop_c: f64,
    /// Flow gain K_v = Q_n / √Δp_n of the inflow and of the return edges,
    /// m³/(s·√Pa), and the laminar drop, Pa.
    pub kv: f64,
    pub kv_return: f64,
    pub dp_lam: f64,
}

impl Cyl {
    const NONE: Cyl = Cyl {
        area_a: 1.0,
        area_b: 1.0,
        va0: 1.0,
        vb0: 1.0,
        d_min: 0.0,
        d_max: 1.0,
        leakage: 0.0,
        relief: 1.0,
        relief_gain: 0.0,
        relief_band: 1.0,
        relief_on_a: 0.0,
        relief_on_b: 0.0,
        hose: 0.0,
        inv_beta_hose: 0.0,
        inv_beta_wall: 0.0,
        makeup_gain: 0.0,
        makeup_crack: 0.0,
        makeup_band: 1.0,
        viscous: 0.0,
        coulomb: 0.0,
        stiction: 0.0,
        v_stribeck: 1.0,
        v_smooth: 1.0,
        stop_k: 0.0,
        stop_c: 0.0,
        kv: 0.0,
        kv_return: 0.0,
        dp_lam: 1.0,
    };
}

/// The compiled circuit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Hydraulics {
    pub cyl: [Cyl; MAX_LINKS],
    pub p_supply: f64,
    pub p_tank: f64,
    pub p_back: f64,
    pub beta: f64,
    pub p_cav: f64,
    /// A constant-flow pump's flow (m³/s), its line volume (m³) and relief
    /// valve (as a cylinder's); `None`: constant pressure.
    pub pump: Option<(f64, f64, f64, f64)>,
}

fn positive(field: String, v: f64, what: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 && v < 1e30 {
        Ok(())
    } else {
        Err(bad(field, v, format!("must be finite and > 0 ({what})")))
    }
}

fn non_negative(field: String, v: f64, what: &str) -> Result<()> {
    if v.is_finite() && v >= 0.0 && v < 1e30 {
        Ok(())
    } else {
        Err(bad(field, v, format!("must be finite and >= 0 ({what})")))
    }
}

impl Hydraulics {
    /// Checks and compiles the hydraulic data of a description: `None` if
    /// it has none. With a circuit, every cylinder needs its data.
    pub(crate) fn compile(d: &Description) -> Result<Option<Hydraulics>> {
        let Some(c) = &d.hydraulics else {
            for (i, l) in d.links.iter().enumerate() {
                if l.cylinder.hydraulics.is_some() {
                    return Err(bad(
                        format!("links[{i}].cylinder.hydraulics"),
                        "(set)",
                        "cylinder hydraulic data need the arm's [hydraulics] circuit (supply and tank pressures, oil)",
                    ));
                }
            }
            return Ok(None);
        };
        let Circuit { supply_pressure, tank_pressure, back_pressure, bulk_modulus, cavitation_pressure, pump_flow, supply_volume } = c;
        positive("hydraulics.supply_pressure".into(), *supply_pressure, "Pa, absolute")?;
        non_negative("hydraulics.tank_pressure".into(), *tank_pressure, "Pa, absolute")?;
        if tank_pressure >= supply_pressure {
            return Err(bad("hydraulics.tank_pressure", tank_pressure, format!("must be below the supply pressure {supply_pressure} Pa")));
        }
        let p_back = back_pressure.unwrap_or(*tank_pressure);
        non_negative("hydraulics.back_pressure".into(), p_back, "Pa, absolute")?;
        positive("hydraulics.bulk_modulus".into(), *bulk_modulus, "Pa")?;
        positive("hydraulics.cavitation_pressure".into(), *cavitation_pressure, "Pa")?;
        let mut cyl = [Cyl::NONE; MAX_LINKS];
        for (i, l) in d.links.iter().enumerate() {
            let f = |s: &str| format!("links[{i}].cylinder.hydraulics.{s}");
            let Some(h) = &l.cylinder.hydraulics else {
                return Err(bad(format!("links[{i}].cylinder.hydraulics"), "(missing)", format!("every cylinder needs hydraulic data when the arm has a [hydraulics] circuit ({} has none)", l.cylinder.name)));
            };
            cyl[i] = compile_cylinder(h, l.cylinder.stroke, *supply_pressure, &f)?;
        }
        let pump = match pump_flow {
            None => None,
            Some(q) => {
                positive("hydraulics.pump_flow".into(), *q, "m^3/s")?;
                let v = supply_volume.unwrap_or(1e-3);
                positive("hydraulics.supply_volume".into(), v, "m^3")?;
                // The pump's relief: its whole flow at 10 % over the
                // setting, over a 1 % band.
                Some((*q, v, *q / (0.1 * supply_pressure), 0.01 * supply_pressure))
            }
        };
        Ok(Some(Hydraulics {
            cyl,
            p_supply: *supply_pressure,
            p_tank: *tank_pressure,
            p_back,
            beta: *bulk_modulus,
            p_cav: *cavitation_pressure,
            pump,
        }))
    }
}

fn compile_cylinder(h: &CylinderHydraulics, stroke: [f64; 2], p_supply: f64, f: &dyn Fn(&str) -> String) -> Result<Cyl> {
    positive(f("bore"), h.bore, "m")?;
    positive(f("rod_diameter"), h.rod_diameter, "m")?;
    if h.rod_diameter >= h.bore {
        return Err(bad(f("rod_diameter"), h.rod_diameter, format!("must be below the bore {} m", h.bore)));
    }
    positive(f("dead_volume_a"), h.dead_volume_a, "m^3")?;
    positive(f("dead_volume_b"), h.dead_volume_b, "m^3")?;
    non_negative(f("hose_volume"), h.hose_volume, "m^3")?;
    non_negative(f("leakage"), h.leakage, "m^3/(s Pa)")?;
    positive(f("relief_pressure"), h.relief_pressure, "Pa")?;
    let fr = &h.friction;
    non_negative(f("friction.viscous"), fr.viscous, "N s/m")?;
    non_negative(f("friction.coulomb"), fr.coulomb, "N")?;
    let stiction = fr.stiction.unwrap_or(fr.coulomb);
    non_negative(f("friction.stiction"), stiction, "N")?;
    if stiction < fr.coulomb {
        return Err(bad(f("friction.stiction"), stiction, format!("must be >= the Coulomb force {} N", fr.coulomb)));
    }
    let v_s = fr.stribeck_velocity.unwrap_or(0.01);
    positive(f("friction.stribeck_velocity"), v_s, "m/s")?;
    let v_e = fr.smoothing_velocity.unwrap_or(1e-3);
    positive(f("friction.smoothing_velocity"), v_e, "m/s")?;
    non_negative(f("end_stop.stiffness"), h.end_stop.stiffness, "N/m")?;
    non_negative(f("end_stop.damping"), h.end_stop.damping, "N s/m")?;
    let v = &h.valve;
    positive(f("valve.nominal_flow"), v.nominal_flow, "m^3/s")?;
    positive(f("valve.nominal_pressure_drop"), v.nominal_pressure_drop, "Pa")?;
    let dp_lam = v.laminar_pressure_drop.unwrap_or(1e5);
    non_negative(f("valve.laminar_pressure_drop"), dp_lam, "Pa; 0: a sharp-edged orifice, with no laminar region")?;
    let inv_beta = |name: &str, b: Option<f64>| -> Result<f64> {
        match b {
            None => Ok(0.0),
            Some(b) => {
                positive(f(name), b, "Pa")?;
                Ok(1.0 / b)
            }
        }
    };
    let inv_beta_hose = inv_beta("hose_bulk_modulus", h.hose_bulk_modulus)?;
    let inv_beta_wall = inv_beta("wall_bulk_modulus", h.wall_bulk_modulus)?;
    let (makeup_gain, makeup_crack, makeup_band) = match &h.anti_cavitation {
        None => (0.0, 0.0, 1.0),
        Some(a) => {
            let crack = a.cracking_pressure.unwrap_or(3e4);
            non_negative(f("anti_cavitation.cracking_pressure"), crack, "Pa")?;
            let q = a.nominal_flow.unwrap_or(v.nominal_flow);
            positive(f("anti_cavitation.nominal_flow"), q, "m^3/s")?;
            let dp = a.nominal_pressure_drop.unwrap_or(1e5);
            positive(f("anti_cavitation.nominal_pressure_drop"), dp, "Pa")?;
            (q / dp, crack, 0.1 * dp)
        }
    };
    let (relief_on_a, relief_on_b) = match h.relief_valves {
        ReliefValves::Both => (1.0, 1.0),
        ReliefValves::A => (1.0, 0.0),
        ReliefValves::B => (0.0, 1.0),
        ReliefValves::None => (0.0, 0.0),
    };
    let q_return = v.return_flow.unwrap_or(v.nominal_flow);
    positive(f("valve.return_flow"), q_return, "m^3/s")?;
    let area_a = PI * h.bore * h.bore / 4.0;
    let area_b = PI * (h.bore * h.bore - h.rod_diameter * h.rod_diameter) / 4.0;
    let _ = p_supply;
    Ok(Cyl {
        area_a,
        area_b,
        va0: h.dead_volume_a + h.hose_volume,
        vb0: h.dead_volume_b + h.hose_volume,
        d_min: stroke[0],
        d_max: stroke[1],
        leakage: h.leakage,
        relief: h.relief_pressure,
        relief_gain: v.nominal_flow / (0.1 * h.relief_pressure),
        relief_band: 0.01 * h.relief_pressure,
        relief_on_a,
        relief_on_b,
        hose: h.hose_volume,
        inv_beta_hose,
        inv_beta_wall,
        makeup_gain,
        makeup_crack,
        makeup_band,
        viscous: fr.viscous,
        coulomb: fr.coulomb,
        stiction,
        v_stribeck: v_s,
        v_smooth: v_e,
        stop_k: h.end_stop.stiffness,
        stop_c: h.end_stop.damping,
        kv: v.nominal_flow / v.nominal_pressure_drop.sqrt(),
        kv_return: q_return / v.nominal_pressure_drop.sqrt(),
        dp_lam,
    })
}

/// Hydraulic data that load but are physically implausible (docs/model.md
/// §10.1): each a warning naming the field and the usual range — a typo
/// (an exponent off by a few) that would make the model stiff or meaningless
/// loads, and says so.
pub(crate) fn plausibility(d: &Description) -> Vec<Warning> {
    let mut out = Vec::new();
    let over = |out: &mut Vec<Warning>, field: String, v: f64, limit: f64, usual: &str| {
        if v > limit {
            out.push(Warning { field, message: format!("{v:e} is implausibly large (above {limit:e}; usual: {usual})") });
        }
    };
    if let Some(c) = &d.hydraulics {
        over(&mut out, "hydraulics.bulk_modulus".into(), c.bulk_modulus, 1e10, "1e9 to 1.8e9 Pa for mineral oil, less with hoses and air");
    }
    for (i, l) in d.links.iter().enumerate() {
        let Some(h) = &l.cylinder.hydraulics else { continue };
        let f = |s: &str| format!("links[{i}].cylinder.hydraulics.{s}");
        over(&mut out, f("friction.viscous"), h.friction.viscous, 1e7, "1e2 to 1e5 N s/m");
        for (name, b) in [("hose_bulk_modulus", h.hose_bulk_modulus), ("wall_bulk_modulus", h.wall_bulk_modulus)] {
            over(&mut out, f(name), b.unwrap_or(0.0), 1e12, "2e8 to 2e9 Pa for hoses, 1e10 to 1e11 Pa for steel tubes");
        }
        for (name, v) in [("dead_volume_a", h.dead_volume_a), ("dead_volume_b", h.dead_volume_b)] {
            if v < 1e-7 {
                out.push(Warning { field: f(name), message: format!("{v:e} m^3 is implausibly small (below 1e-7 m^3; usual: 1e-5 to 1e-3 m^3): a stiff chamber") });
            }
        }
    }
    out
}

