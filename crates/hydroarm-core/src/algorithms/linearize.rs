//! The linearised model of the force-driven arm (docs/model.md §13.1): for
//! the state x = (q, q̇) and the input u = τ (the actuator forces),
//! ẋ = f(x, u) = (q̇, q̈(q, q̇, τ)) has the Jacobians
//!
//! ```text
//! A = ∂f/∂x = [ 0        I       ]      B = ∂f/∂u = [ 0   ]
//!             [ ∂q̈/∂q   ∂q̈/∂q̇  ]                  [ M̄⁻¹ ]
//! ```
//!
//! from the exact forward-dynamics derivatives, and the exact zero-order-hold
//! pair of a sampling period h (u held over the step): A_d = e^{A h},
//! B_d = ∫₀ʰ e^{A s} ds B, both blocks of exp([[A, B], [0, 0]] h) — what a
//! discrete LQR or MPC about an operating point designs with.

use crate::model::arm::Arm;
use crate::fixed::{AsCoords, FixedMat, MAX_COORDS};
use crate::error::{Error, Result};

/// Largest state dimension 2n.
pub const MAX_STATE: usize = 2 * MAX_COORDS;

/// A 2n × 2n matrix (A, A_d).
pub type StateMatrix = FixedMat<MAX_STATE, MAX_STATE>;
/// A 2n × n matrix (B, B_d).
pub type InputMatrix = FixedMat<MAX_STATE, MAX_COORDS>;

/// The linearised force-driven arm at (q, q̇, τ) (docs/model.md §13.1): x =
/// (q, q̇) (rad, m, rad/s, m/s), u = τ (N·m, N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearization {
    /// A = ∂f/∂x (2n × 2n).
    pub a: StateMatrix,
    /// B = ∂f/∂u (2n × n).
    pub b: InputMatrix,
    /// A_d = e^{A h}, the zero-order-hold pair's state matrix over the
    /// period h (s); h = 0 gives I.
    pub a_d: StateMatrix,
    /// B_d = ∫₀ʰ e^{A s} ds B, its input matrix; h = 0 gives 0.
    pub b_d: InputMatrix,
    /// h (s).
    pub dt: f64,
}

/// The augmented matrix's size: 2n + n ≤ 3 MAX_COORDS.
const AUG: usize = 3 * MAX_COORDS;
type Aug = [[f64; AUG]; AUG];

/// C = A B for the top-left `m` × `m` blocks.
fn mul(a: &Aug, b: &Aug, m: usize) -> Aug {
    let mut c = [[0.0; AUG]; AUG];
    for i in 0..m {
        for k in 0..m {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..m {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
    c
}

/// e^M for the top-left `m` × `m` block of `mat` (finite entries): scaling
/// and squaring (‖M/2^s‖₁ ≤ ½) with the Taylor series to order 20, whose
/// remainder is below 0.5²¹/21! ≈ 1e-26 of the scaled exponential.
fn expm(mat: &Aug, m: usize) -> Aug {
    let norm = (0..m).map(|j| (0..m).map(|i| mat[i][j].abs()).sum::<f64>()).fold(0.0, f64::max);
    let (mut s, mut scale) = (0, 1.0);
    while norm * scale > 0.5 && s < 200 {
        scale *= 0.5;
        s += 1;
    }
    let mut x = [[0.0; AUG]; AUG];
    for i in 0..m {
        for j in 0..m {
            x[i][j] = mat[i][j] * scale;
        }
    }
    // Horner: e^X ≈ I + X (I + X/2 (I + X/3 (… (I + X/20)))).
    let mut e = [[0.0; AUG]; AUG];
    for i in 0..m {
        e[i][i] = 1.0;
    }
    for k in (1..=20).rev() {
        let mut t = mul(&x, &e, m);
        for row in t.iter_mut().take(m) {
            for v in row.iter_mut().take(m) {
                *v /= f64::from(k);
            }
        }
        for (i, row) in t.iter_mut().enumerate().take(m) {
            row[i] += 1.0;
        }
        e = t;
    }
    for _ in 0..s {
        e = mul(&e, &e, m);
    }
    e
}

impl Arm {
    /// The linearised force-driven arm at (q, q̇, τ) (docs/model.md §13.1):
    /// A and B from [`Arm::forward_dynamics_derivatives`], and their exact
    /// zero-order-hold pair over the period `dt` (s, ≥ 0; 0 gives A_d = I,
    /// B_d = 0). Allocation-free.
    ///
    /// Errors: as [`Arm::forward_dynamics_derivatives`]; `dt` negative or
    /// not finite.
    pub fn linearize(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized), tau: &(impl AsCoords + ?Sized), dt: f64) -> Result<Linearization> {
        if !(dt >= 0.0 && dt.is_finite()) {
            return Err(Error::InvalidOption { name: "dt", value: dt, requirement: "the sampling period must be finite and ≥ 0 s" });
        }
        let f = self.forward_dynamics_derivatives(q, qd, tau)?;
        let n = self.m.n();
        let mut lin = Linearization { a: StateMatrix::zeros(2 * n, 2 * n), b: InputMatrix::zeros(2 * n, n), a_d: StateMatrix::zeros(2 * n, 2 * n), b_d: InputMatrix::zeros(2 * n, n), dt };
        let mut aug = [[0.0; AUG]; AUG];
        for i in 0..n {
            lin.a[(i, n + i)] = 1.0;
            aug[i][n + i] = dt;
            for j in 0..n {
                let (dq, dqd, dtau) = (f.dqdd_dq[(i, j)], f.dqdd_dqd[(i, j)], f.dqdd_dtau[(i, j)]);
                lin.a[(n + i, j)] = dq;
                lin.a[(n + i, n + j)] = dqd;
                lin.b[(n + i, j)] = dtau;
                aug[n + i][j] = dq * dt;
                aug[n + i][n + j] = dqd * dt;
                aug[n + i][2 * n + j] = dtau * dt;
            }
        }
        let e = expm(&aug, 3 * n);
        for i in 0..2 * n {
            for j in 0..2 * n {
                lin.a_d[(i, j)] = e[i][j];
            }
            for j in 0..n {
                lin.b_d[(i, j)] = e[i][2 * n + j];
            }
        }
        if !(lin.a_d.all_finite() && lin.b_d.all_finite()) {
            return Err(Error::NonFiniteResult { what: "discrete linearisation (dt too large for this arm's dynamics?)" });
        }
        Ok(lin)
    }
}
