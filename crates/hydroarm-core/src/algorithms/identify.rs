//! Identification of the inertial parameters from measured motions
//! (docs/model.md §12): least squares on the stacked regressor,
//! W τ = W Y π (W the per-coordinate weights), or, for a known arm with an
//! unknown payload, W (τ − τ_arm) = W ∂τ/∂m_p m_p.
//!
//! The full π is not identifiable: the columns of Y are linearly dependent
//! (bodies that turn together share their I_zz,O; a body's parameters that
//! the motions sampled never excite). The solve is therefore by a singular
//! value decomposition of the column-equilibrated stack Y D (D =
//! diag(1/|column|)): its rank r (singular values above `rank_tolerance`
//! times the largest), the identifiable combinations c_i·π (the directions
//! D⁻¹ v_i of the row space of Y, i < r, each scaled to |c_i| = 1) with
//! their estimates and standard errors, and the estimate of π closest to a
//! reference π_0 in the equilibrated norm (π_0 = 0: the minimum-norm
//! solution), π̂ = π_0 + D (Y D)⁺ W (τ − Y π_0). Every least-squares
//! solution has the same c_i·π̂; the rest of π̂ is the reference's.

use crate::prelude::*;
#[cfg(not(feature = "std"))]
use crate::prelude::Float;
use crate::error::{check_input, check_result, Error, Result};
use crate::model::arm::Arm;
use nalgebra::{DMatrix, DVector, SVD};

/// One measured motion: q, q̇, q̈ (the arm's n entries each) and the
/// actuator forces τq (N·m, N) that drove it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<'a> {
    /// q (rad, m).
    pub q: &'a [f64],
    /// q̇ (rad/s, m/s).
    pub qd: &'a [f64],
    /// q̈ (rad/s², m/s²).
    pub qdd: &'a [f64],
    /// τq (N·m, N).
    pub tau: &'a [f64],
}

/// What is identified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Unknowns {
    /// Every inertial parameter π ([`Arm::inertial_parameters`]).
    #[default]
    Inertial,
    /// The payload's mass m_p (kg) on top of the arm as built (its own
    /// payload included), a point mass at the tool point, with
    /// [`Arm::payload_derivative`] as the one regressor column.
    Payload,
}

/// Options of [`Arm::identify`] and [`Arm::identifier`].
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyOptions {
    /// What is identified. Default [`Unknowns::Inertial`].
    pub unknowns: Unknowns,
    /// The weight of each coordinate's rows (n entries, finite and > 0):
    /// 1/σ_i, σ_i the noise's standard deviation on τ_i (N·m, N), so that
    /// the weighted residuals have one variance. `None`: all 1.
    pub weights: Option<Vec<f64>>,
    /// The rank's relative tolerance: singular values of the equilibrated
    /// stack at or below `rank_tolerance` times the largest count as 0.
    /// In [0, 1); default 1e-10.
    pub rank_tolerance: f64,
    /// The reference π_0 whose closest least-squares solution π̂ is (P
    /// entries, [`Unknowns::Inertial`] only); `None`: 0, the minimum-norm
    /// solution. The arm's own [`Arm::inertial_parameters`] keep what the
    /// samples cannot tell.
    pub reference: Option<Vec<f64>>,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions { unknowns: Unknowns::Inertial, weights: None, rank_tolerance: 1e-10, reference: None }
    }
}

/// The relative distance from the row space of Y below which a parameter
/// (or combination) counts as identifiable in [`Identification::identifiable`].
pub const IDENTIFIABLE_TOLERANCE: f64 = 1e-6;

/// The result of an identification (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The unknowns' names: [`Arm::inertial_parameter_names`], or
    /// `["payload.m"]`.
    pub names: Vec<String>,
    /// π̂ (kg, kg·m, kg·m²), or `[m_p]`.
    pub estimate: Vec<f64>,
    /// r, the number of identifiable combinations.
    pub rank: usize,
    /// The identifiable combinations c_i (r × P, unit rows, the largest
    /// entry of each positive), in decreasing order of their singular value.
    pub combinations: DMatrix<f64>,
    /// c_i·π̂, the same for every least-squares solution.
    pub values: Vec<f64>,
    /// Their standard errors, σ̂ / (s_i |D⁻¹ v_i|): independent, from the
    /// residual's σ̂ (0 where no degree of freedom is left).
    pub standard_errors: Vec<f64>,
    /// Whether each unknown alone is identifiable: e_j in the row space of
    /// Y, to [`IDENTIFIABLE_TOLERANCE`].
    pub identifiable: Vec<bool>,
    /// Every singular value s_i of the equilibrated, weighted stack Y D,
    /// decreasing.
    pub singular_values: Vec<f64>,
    /// |W (τ − Y π̂)|, the weighted residual's 2-norm over every row.
    pub residual: f64,
    /// σ̂ = residual / √(rows − r), the weighted residuals' standard
    /// deviation (1 where the weights are the noise's 1/σ_i and the model
    /// fits); 0 where rows = r.
    pub sigma: f64,
    /// The number of samples.
    pub samples: usize,
    /// The number of rows, samples × n.
    pub rows: usize,
}

/// Samples collected one by one for an identification: each
/// [`Identifier::push`] checks its sample (the error is that sample's) and
/// appends its weighted rows; [`Identifier::solve`] solves.
#[derive(Debug, Clone)]
pub struct Identifier<'a> {
    arm: &'a Arm,
    options: IdentifyOptions,
    weights: Vec<f64>,
    /// The unknowns' count P.
    cols: usize,
    /// W Y (or W ∂τ/∂m_p), row-major, and W τ (or W (τ − τ_arm)).
    a: Vec<f64>,
    b: Vec<f64>,
    samples: usize,
}

impl Arm {
    /// An empty identification with `options` (module docs).
    ///
    /// Errors: weights of the wrong length, not finite or not > 0; a
    /// rank tolerance outside [0, 1); a reference of the wrong length or
    /// not finite, or one given for [`Unknowns::Payload`].
    pub fn identifier(&self, options: IdentifyOptions) -> Result<Identifier<'_>> {
        let n = self.n();
        let weights = match &options.weights {
            None => vec![1.0; n],
            Some(w) => {
                check_input("weights", w, n)?;
                if let Some(&bad) = w.iter().find(|&&x| !(x > 0.0)) {
                    return Err(Error::InvalidOption { name: "weights", value: bad, requirement: "every weight must be > 0 (1/sigma of its coordinate's tau)" });
                }
                w.clone()
            }
        };
        let t = options.rank_tolerance;
        if !(0.0..1.0).contains(&t) {
            return Err(Error::InvalidOption { name: "rank_tolerance", value: t, requirement: "must be in [0, 1) (relative to the largest singular value)" });
        }
        let cols = match options.unknowns {
            Unknowns::Inertial => self.inertial_parameters().len(),
            Unknowns::Payload => 1,
        };
        if let Some(r) = &options.reference {
            if options.unknowns == Unknowns::Payload {
                return Err(Error::InvalidOption { name: "reference", value: r.first().copied().unwrap_or(0.0), requirement: "a reference is for the inertial parameters only" });
            }
            check_input("reference", r, cols)?;
        }
        Ok(Identifier { arm: self, options, weights, cols, a: Vec::new(), b: Vec::new(), samples: 0 })
    }

    /// Identifies the unknowns of `options` from `samples` (module docs):
    /// [`Arm::identifier`], a [`Identifier::push`] per sample, then
    /// [`Identifier::solve`]. Allocates; not for a control loop.
    ///
    /// Errors: as those three (the first failing sample's error).
    pub fn identify(&self, samples: &[Sample<'_>], options: &IdentifyOptions) -> Result<Identification> {
        let mut id = self.identifier(options.clone())?;
        for s in samples {
            id.push(s)?;
        }
        id.solve()
    }
}

impl Identifier<'_> {
    /// Appends one sample's weighted rows.
    ///
    /// Errors: q, q̇, q̈ or τ of the wrong length or not finite (in that
    /// order); then those of [`Arm::inverse_dynamics`] at the state.
    pub fn push(&mut self, s: &Sample<'_>) -> Result<()> {
        let n = self.arm.n();
        for (name, v) in [("q", s.q), ("qd", s.qd), ("qdd", s.qdd), ("tau", s.tau)] {
            check_input(name, v, n)?;
        }
        match self.options.unknowns {
            Unknowns::Inertial => {
                let y = self.arm.regressor(s.q, s.qd, s.qdd)?.y;
                for i in 0..n {
                    let w = self.weights[i];
                    self.a.extend(y.row(i).iter().map(|v| w * v));
                    self.b.push(w * s.tau[i]);
                }
            }
            Unknowns::Payload => {
                let own = self.arm.inverse_dynamics(s.q, s.qd, s.qdd)?;
                let slope = self.arm.payload_derivative(s.q, s.qd, s.qdd)?;
                for i in 0..n {
                    let w = self.weights[i];
                    self.a.push(w * slope[i]);
                    self.b.push(w * (s.tau[i] - own[i]));
                }
            }
        }
        self.samples += 1;
        Ok(())
    }

    /// The number of samples pushed.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The least-squares solution (module docs).
    ///
    /// Errors: no samples ([`Error::InvalidOption`] `samples`); for the
    /// payload, samples that do not excite it (∂τ/∂m_p = 0 in every row:
    /// [`Error::NotPositiveDefinite`]); an SVD that does not converge
    /// ([`Error::NotConverged`]); a non-finite result.
    pub fn solve(&self) -> Result<Identification> {
        if self.samples == 0 {
            return Err(Error::InvalidOption { name: "samples", value: 0.0, requirement: "an identification needs at least one sample" });
        }
        let (rows, p) = (self.b.len(), self.cols);
        let a = DMatrix::from_row_slice(rows, p, &self.a);
        let reference = match &self.options.reference {
            Some(r) => DVector::from_column_slice(r),
            None => DVector::zeros(p),
        };
        let b = DVector::from_column_slice(&self.b) - &a * &reference;
        // Equilibration: unit columns; a column that is zero (or rounding
        // next to the largest) is scaled as the largest, so it stays below
        // the rank's tolerance.
        let norms: Vec<f64> = (0..p).map(|j| a.column(j).norm()).collect();
        let top = norms.iter().fold(0.0f64, |m, &x| m.max(x));
        let scale: Vec<f64> = norms
            .iter()
            .map(|&x| if x > 1e-12 * top && x > 0.0 { 1.0 / x } else if top > 0.0 { 1.0 / top } else { 1.0 })
            .collect();
        let mut scaled = a.clone();
        for (j, &d) in scale.iter().enumerate() {
            scaled.column_mut(j).scale_mut(d);
        }
        let max_iter = 100 * (rows + p);
        let svd = SVD::try_new(scaled, true, true, f64::EPSILON, max_iter).ok_or(Error::NotConverged { iterations: max_iter, residual: f64::NAN })?;
        let (u, vt) = match (&svd.u, &svd.v_t) {
            (Some(u), Some(vt)) => (u, vt),
            _ => return Err(Error::NonFiniteResult { what: "identification (SVD)" }),
        };
        let s: Vec<f64> = svd.singular_values.iter().copied().collect();
        let smax = s.first().copied().unwrap_or(0.0);
        let rank = s.iter().take_while(|&&x| x > self.options.rank_tolerance * smax && x > 0.0).count();
        if self.options.unknowns == Unknowns::Payload && rank == 0 {
            return Err(Error::NotPositiveDefinite { what: "payload regressor (the samples do not excite the payload mass: dtau/dm_p = 0)" });
        }
        // ŷ = Σ_{i<r} v_i (u_iᵀ b)/s_i; π̂ = π_0 + D ŷ.
        let mut yhat = DVector::zeros(p);
        let mut coeff = Vec::with_capacity(rank);
        for i in 0..rank {
            let c = u.column(i).dot(&b) / s[i];
            coeff.push(c);
            yhat += vt.row(i).transpose() * c;
        }
        let estimate: Vec<f64> = (0..p).map(|j| reference[j] + scale[j] * yhat[j]).collect();
        let fitted = &a * DVector::from_column_slice(&estimate);
        let residual = (DVector::from_column_slice(&self.b) - fitted).norm();
        let dof = rows - rank;
        let sigma = if dof > 0 { residual / (dof as f64).sqrt() } else { 0.0 };
        // The combinations D⁻¹ v_i, unit, largest entry positive.
        let mut combinations = DMatrix::zeros(rank, p);
        let (mut values, mut standard_errors) = (Vec::with_capacity(rank), Vec::with_capacity(rank));
        for i in 0..rank {
            let mut c: Vec<f64> = (0..p).map(|j| vt[(i, j)] / scale[j]).collect();
            let len = c.iter().map(|x| x * x).sum::<f64>().sqrt();
            let big = c.iter().copied().fold(0.0f64, |m, x| if x.abs() > m.abs() { x } else { m });
            let sign = if big < 0.0 { -1.0 } else { 1.0 };
            for x in &mut c {
                *x *= sign / len;
            }
            values.push(c.iter().zip(&estimate).map(|(a, b)| a * b).sum());
            standard_errors.push(sigma / (s[i] * len));
            for (j, x) in c.into_iter().enumerate() {
                combinations[(i, j)] = x;
            }
        }
        let identifiable = row_space_members(&combinations, p);
        let names = match self.options.unknowns {
            Unknowns::Inertial => self.arm.inertial_parameter_names(),
            Unknowns::Payload => vec!["payload.m".to_string()],
        };
        for v in [&estimate[..], &values, &standard_errors, &[residual, sigma]] {
            check_result("identification", v)?;
        }
        Ok(Identification { names, estimate, rank, combinations, values, standard_errors, identifiable, singular_values: s, residual, sigma, samples: self.samples, rows })
    }
}

impl Identification {
    /// Whether the combination c·π (P entries) is identifiable: c lies in
    /// the row space of Y (the span of [`Identification::combinations`]),
    /// |c − Q Qᵀ c| ≤ [`IDENTIFIABLE_TOLERANCE`] |c|; false for a c of the
    /// wrong length or c = 0.
    pub fn identifies(&self, c: &[f64]) -> bool {
        let basis = orthonormal_rows(&self.combinations);
        outside(&basis, &DVector::from_column_slice(c)).is_some_and(|d| d <= IDENTIFIABLE_TOLERANCE)
    }
}

/// An orthonormal basis of the rows of `c` (Gram–Schmidt, twice).
fn orthonormal_rows(c: &DMatrix<f64>) -> Vec<DVector<f64>> {
    let mut basis: Vec<DVector<f64>> = Vec::new();
    for i in 0..c.nrows() {
        let mut v = c.row(i).transpose();
        for _ in 0..2 {
            for q in &basis {
                let d = q.dot(&v);
                v -= q * d;
            }
        }
        let len = v.norm();
        if len > 1e-9 {
            basis.push(v / len);
        }
    }
    basis
}

/// |c − Q Qᵀ c| / |c|, or None for a c of another length or c = 0.
fn outside(basis: &[DVector<f64>], c: &DVector<f64>) -> Option<f64> {
    let len = c.norm();
    if basis.first().is_some_and(|q| q.len() != c.len()) || !(len > 0.0) {
        return None;
    }
    let mut r = c.clone();
    for _ in 0..2 {
        for q in basis {
            let d = q.dot(&r);
            r -= q * d;
        }
    }
    Some(r.norm() / len)
}

/// Whether each e_j lies in the span of the rows of `c` (r × p), to
/// [`IDENTIFIABLE_TOLERANCE`].
fn row_space_members(c: &DMatrix<f64>, p: usize) -> Vec<bool> {
    let basis = orthonormal_rows(c);
    (0..p)
        .map(|j| {
            let mut e = DVector::zeros(p);
            e[j] = 1.0;
            outside(&basis, &e).is_some_and(|d| d <= IDENTIFIABLE_TOLERANCE)
        })
        .collect()
}
