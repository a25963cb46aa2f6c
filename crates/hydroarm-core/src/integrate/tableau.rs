//! The Dormand–Prince 5(4) coefficients (Dormand & Prince 1980, Table 2;
//! Hairer–Nørsett–Wanner I, Table II.5.2) and the coefficients of its
//! continuous extension (HNW I, §II.6, the quartic interpolant of DOPRI5 as
//! scipy's `RK45.P` writes it).
//!
//! Written as exact rational numbers so that every constant is the nearest
//! double to the published fraction.

/// Stage nodes c_i.
pub(crate) const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];

/// Runge–Kutta matrix a_ij, row i (stages 2..=6; stage 7 is the FSAL stage
/// at (t + h, y_new), whose row equals `B`).
pub(crate) const A: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0],
];

/// Weights b_i of the fifth-order solution (local extrapolation: the step
/// advances with the fifth-order result). b_7 = 0.
pub(crate) const B: [f64; 6] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0];

/// e_i = b_i − b̂_i, the difference between the fifth- and the embedded
/// fourth-order weights (7 stages, the last one the FSAL stage): the local
/// error estimate is h Σ e_i k_i.
pub(crate) const E: [f64; 7] = [
    -71.0 / 57600.0,
    0.0,
    71.0 / 16695.0,
    -71.0 / 1920.0,
    17253.0 / 339200.0,
    -22.0 / 525.0,
    1.0 / 40.0,
];

/// Dense output: y(t_old + θh) = y_old + h Σ_i k_i Σ_m P[i][m] θ^(m+1),
/// θ ∈ [0, 1]. A quartic in θ, fourth-order accurate uniformly over the
/// step, equal to the fifth-order y_new at θ = 1 and C¹ across steps.
pub(crate) const P: [[f64; 4]; 7] = [
    [1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0, -12715105075.0 / 11282082432.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0, 87487479700.0 / 32700410799.0],
    [0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0, -10690763975.0 / 1880347072.0],
    [0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0, 701980252875.0 / 199316789632.0],
    [0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0, -1453857185.0 / 822651844.0],
    [0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0],
];

/// Order of the embedded error estimator (4): the controlled error scales
/// as h^5, so the step-size exponent is −1/5.
pub(crate) const ERROR_ESTIMATOR_ORDER: f64 = 4.0;

#[cfg(test)]
mod tests {
    use super::*;

    // Consistency conditions that any typo in a fraction breaks.
    #[test]
    fn row_sums_are_nodes() {
        for i in 1..6 {
            let s: f64 = A[i].iter().sum();
            assert!((s - C[i]).abs() < 1e-15, "row {i}: {s} vs {}", C[i]);
        }
        assert!((B.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!(E.iter().sum::<f64>().abs() < 1e-16);
    }

    #[test]
    fn dense_output_ends_at_fifth_order_weights() {
        for i in 0..7 {
            let s: f64 = P[i].iter().sum();
            let b = if i < 6 { B[i] } else { 0.0 };
            assert!((s - b).abs() < 1e-15, "stage {i}: {s} vs {b}");
        }
    }
}
