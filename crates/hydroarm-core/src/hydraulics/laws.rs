//! The constitutive laws of the hydraulic layer (docs/model.md §10), each a
//! smooth function so that the valve-driven right-hand side stays smooth.

#[cfg(not(feature = "std"))]
use crate::prelude::Float;
use crate::model::hydraulics::Cyl;

impl Cyl {
    /// Chamber volumes (V_A, V_B) at stroke d, m³: the dead and hose volumes
    /// plus the swept part.
    #[inline]
    pub fn volumes(&self, d: f64) -> (f64, f64) {
        (self.va0 + self.area_a * (d - self.d_min), self.vb0 + self.area_b * (self.d_max - d))
    }

    /// Friction against the stroke rate v (N, same sign as v):
    /// c_v v + (F_c + (F_s − F_c) e^(−(v/v_s)²)) tanh(v/v_ε).
    #[inline]
    pub fn friction(&self, v: f64) -> f64 {
        // Bit for bit the formula; the transcendental calls are skipped
        // where their value is exact: tanh(x) rounds to ±1 for |x| ≥ 19
        // (1 − tanh 19 ≈ 6e-17, below half an ulp of 1), e^(−s²) underflows
        // to 0 for s² > 746, and a Stribeck term of zero height is zero.
        let x = v / self.v_smooth;
        let smooth = if x.abs() >= 19.0 { x.signum() } else { x.tanh() };
        let s = v / self.v_stribeck;
        let height = self.stiction - self.coulomb;
        let stribeck = if height == 0.0 || s * s > 746.0 { 0.0 } else { height * (-s * s).exp() };
        self.viscous * v + (self.coulomb + stribeck) * smooth
    }

    /// The end-stop force on the rod at stroke d, rate v (N, + extends): past
    /// an end by δ, k δ + c δ̇ back into the travel, never pulling.
    #[inline]
    pub fn end_stop(&self, d: f64, v: f64) -> f64 {
        if d < self.d_min {
            (self.stop_k * (self.d_min - d) - self.stop_c * v).max(0.0)
        } else if d > self.d_max {
            -(self.stop_k * (d - self.d_max) + self.stop_c * v).max(0.0)
        } else {
            0.0
        }
    }

    /// The orifice law of one inflow edge per unit opening: the flow
    /// K_v g(Δp) with g(Δp) = Δp / (Δp² + Δp_lam²)^¼ — √|Δp| sign Δp far
    /// from zero, linear (laminar) within about Δp_lam of it (m³/s).
    #[inline]
    pub fn orifice(&self, dp: f64) -> f64 {
        self.kv * self.g(dp)
    }

    /// The same for a return edge.
    #[inline]
    pub fn orifice_return(&self, dp: f64) -> f64 {
        self.kv_return * self.g(dp)
    }

    #[inline]
    fn g(&self, dp: f64) -> f64 {
        if self.dp_lam > 0.0 {
            dp / (dp * dp + self.dp_lam * self.dp_lam).sqrt().sqrt()
        } else {
            // Sharp-edged (Δp_lam = 0): √|Δp| sign Δp, 0 at Δp = 0 (where
            // the smooth form would be 0/0).
            dp.abs().sqrt().copysign(dp)
        }
    }

    /// The axial forces (F_min, F_max) the cylinder holds at rest (N,
    /// positive extends; docs/model.md §11.3): meter-in (§10.3), the loaded
    /// chamber at its relief pressure p_rel and the other at the back
    /// pressure p_r — F_max = p_rel A_A − p_r A_B pushing (cap side A
    /// loaded), F_min = p_r A_A − p_rel A_B pulling (rod side B loaded).
    #[inline]
    pub fn holding_range(&self, p_back: f64) -> (f64, f64) {
        (p_back * self.area_a - self.relief * self.area_b, self.relief * self.area_a - p_back * self.area_b)
    }

    /// A line's relief valve: the flow to tank at pressure p (m³/s),
    /// opening smoothly (softplus) over a 1 % band at the relief pressure.
    #[inline]
    pub fn relief_flow(&self, p: f64) -> f64 {
        relief(p, self.relief, self.relief_gain, self.relief_band)
    }

    /// The relief flows of lines A and B at their pressures (m³/s): 0 for
    /// a line without a relief valve (`relief_valves`).
    #[inline]
    pub fn relief_flows(&self, pa: f64, pb: f64) -> (f64, f64) {
        let q = |on: f64, p: f64| if on > 0.0 { self.relief_flow(p) } else { 0.0 };
        (q(self.relief_on_a, pa), q(self.relief_on_b, pb))
    }

    /// The make-up check valve's flow from tank into a line at pressure p
    /// (m³/s, ≥ 0; docs/model.md §10.2): (Q_m/Δp_m) w softplus((p_T − Δp_c
    /// − p)/w), w = 0.1 Δp_m — shut above p_T − Δp_c, then opening like an
    /// orifice of Q_m at Δp_m; 0 without the valve.
    #[inline]
    pub fn makeup_flow(&self, p: f64, p_tank: f64) -> f64 {
        if self.makeup_gain > 0.0 { relief(p_tank - self.makeup_crack - p, 0.0, self.makeup_gain, self.makeup_band) } else { 0.0 }
    }

    /// A chamber's effective bulk modulus (Pa) at pressure p and volume V
    /// (hose included), the oil's β(p) in series with the hose's and the
    /// tube wall's compliances (docs/model.md §10.2):
    /// 1/β_eff = 1/β(p) + (V_hose/V)/β_hose + ((V − V_hose)/V)/β_wall.
    /// With rigid hoses and tube, exactly β(p).
    #[inline]
    pub fn effective_bulk_modulus(&self, beta_p: f64, v: f64) -> f64 {
        if self.inv_beta_hose == 0.0 && self.inv_beta_wall == 0.0 {
            return beta_p;
        }
        if !(beta_p > 0.0) {
            return 0.0;
        }
        let h = self.hose / v;
        1.0 / (1.0 / beta_p + h * self.inv_beta_hose + (1.0 - h) * self.inv_beta_wall)
    }
}

/// Relief flow g·w·softplus((p − p_r)/w), m³/s.
#[inline]
pub(crate) fn relief(p: f64, p_relief: f64, gain: f64, band: f64) -> f64 {
    let x = (p - p_relief) / band;
    // softplus(x) = ln(1 + eˣ), written so that neither branch overflows.
    let sp = if x > 30.0 { x } else { x.exp().ln_1p() };
    gain * band * sp
}

/// The oil's stiffness at pressure p (Pa): β_e (1 − e^(−p/p_c)) — released
/// air makes it vanish smoothly as p → 0, so a chamber's pressure tends to
/// zero but never crosses it.
#[inline]
pub(crate) fn bulk_modulus(beta: f64, p_cav: f64, p: f64) -> f64 {
    if p > 0.0 { -beta * (-p / p_cav).exp_m1() } else { 0.0 }
}
