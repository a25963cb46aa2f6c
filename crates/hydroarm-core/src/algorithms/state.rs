//! The per-call state of an arm (Pinocchio's `Data`, RigidBodyDynamics.jl's
//! `MechanismState`): what one evaluation at (q, q̇) knows — the closed
//! loops and their frames, the energies, the projected mass matrix M̄ and
//! the bias forces C̄q̇ + Ḡ of paper eq. (22) — so that the calls that read
//! it (forward dynamics for several τ, the points, the energy, M̄) do not
//! close the loops or sweep the bodies again.
//!
//! Fixed-size and on the stack or wherever the caller keeps it; filling it
//! ([`Arm::state`], [`Arm::update_state`]) takes two passes (a velocity
//! pass for the closure and the energies, a mass pass for M̄ and the bias)
//! and never allocates.

use crate::algorithms::closure::{with_links, Closure};
use crate::algorithms::dynamics::{solve_projected, Energy};
use crate::error::{check_input, check_result, Error, Result};
use crate::fixed::{AsCoords, CoordMatrix, Coords};
use crate::model::arm::Arm;

/// The state of an arm at (q, q̇) (module docs). Build with [`Arm::state`];
/// refill in place with [`Arm::update_state`].
///
/// ```
/// use hydroarm::Arm;
/// let arm = Arm::preset("compact-excavator").unwrap();
/// let (q, qd) = ([0.1, 0.2, 0.25, 0.2], [0.1, 0.01, -0.02, 0.0]);
/// let st = arm.state(&q, &qd).unwrap();
/// let tau = arm.inverse_dynamics(&q, &qd, &[0.0, 0.5, 0.0, -0.3]).unwrap();
/// let qdd = st.forward_dynamics(&tau).unwrap();        // no pass: M̄ and the bias are held
/// assert!(qdd.max_abs_diff(&[0.0, 0.5, 0.0, -0.3]) < 1e-9);
/// assert_eq!(st.energy(), arm.energy(&q, &qd).unwrap());
/// ```
#[derive(Debug, Clone, Copy)]
pub struct State {
    closure: Closure,
    qd: Coords,
    energy: Energy,
    /// M̄ (n × n), the slew's block and the strokes' block.
    mass: CoordMatrix,
    /// C̄q̇ + Ḡ: the actuator forces of the motion (q, q̇, q̈ = 0).
    bias: Coords,
    slews: bool,
}

impl State {
    /// The active coordinates q (rad, m).
    #[inline]
    pub fn q(&self) -> &Coords {
        &self.closure.q
    }

    /// Their rates q̇ (rad/s, m/s).
    #[inline]
    pub fn qd(&self) -> &Coords {
        &self.qd
    }

    /// The loops closed at q (z, transmission angles, dead-point flag).
    #[inline]
    pub fn closure(&self) -> &Closure {
        &self.closure
    }

    /// Kinetic, potential and total energy (J), docs/model.md §4.
    #[inline]
    pub fn energy(&self) -> Energy {
        self.energy
    }

    /// The projected mass matrix M̄ = RᵀMR (n × n), paper eq. (22).
    #[inline]
    pub fn mass_matrix(&self) -> &CoordMatrix {
        &self.mass
    }

    /// The bias forces C̄q̇ + Ḡ (N·m, N): inverse dynamics at q̈ = 0.
    #[inline]
    pub fn bias(&self) -> &Coords {
        &self.bias
    }

    /// Forward dynamics at this state: solves M̄ q̈ = τ − C̄q̇ − Ḡ (paper
    /// eq. (22)) with the held M̄ and bias; the slew decouples, the strokes'
    /// block is solved by Cholesky. Equal to [`Arm::forward_dynamics`] at
    /// the same (q, q̇, τ) to the last bit.
    ///
    /// Errors: τ of the wrong length or not finite;
    /// [`Error::NotPositiveDefinite`] where M̄ is not positive definite.
    pub fn forward_dynamics(&self, tau: &(impl AsCoords + ?Sized)) -> Result<Coords> {
        let tau = tau.coords();
        let n = self.bias.len();
        check_input("tau", tau, n)?;
        let s = self.slews as usize;
        let k = n - s;
        with_links!(k, K => {
            let mut mbar = [[0.0; K]; K];
            let mut bias = [0.0; K];
            for i in 0..K {
                bias[i] = self.bias[s + i];
                for j in i..K {
                    mbar[i][j] = self.mass[(s + i, s + j)];
                }
            }
            let (tau1, m11) = if self.slews { (self.bias[0], self.mass[(0, 0)]) } else { (0.0, 0.0) };
            solve_projected(tau, self.slews, tau1, &bias, m11, &mbar)
        })
    }
}

impl Arm {
    /// The state at (q, q̇) (module docs): closure, energies, M̄ and the
    /// bias forces, from two passes.
    ///
    /// Errors: as [`Arm::forward_dynamics`] at (q, q̇) — inputs of the
    /// wrong length or not finite, a stroke outside its loop's assembly
    /// domain, a loop inside its dead-point margin, a non-finite result.
    pub fn state(&self, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<State> {
        let (q, qd) = (q.coords(), qd.coords());
        let (energy, swept) = self.energy_pass(q, qd)?;
        let closure = self.closure_of(q, swept);
        let n = self.n();
        let s = self.m.slew as usize;
        let mut mass = CoordMatrix::zeros(n, n);
        let mut bias = Coords::zeros(n);
        with_links!(self.m.k, K => {
            let (tau1, f, m11, mbar) = self.bias_and_mass::<K>(q, qd)?;
            if self.m.slew {
                mass[(0, 0)] = m11;
                bias[0] = tau1;
            }
            for i in 0..K {
                bias[s + i] = f[i];
                for j in i..K {
                    mass[(s + i, s + j)] = mbar[i][j];
                    mass[(s + j, s + i)] = mbar[i][j];
                }
            }
        });
        check_result("bias forces", &bias)?;
        if !mass.all_finite() {
            return Err(Error::NonFiniteResult { what: "projected mass matrix" });
        }
        Ok(State { closure, qd: Coords::from_slice(qd).unwrap_or(Coords::zeros(0)), energy, mass, bias, slews: self.m.slew })
    }

    /// The energies and the closed loops at (q, q̇), from one velocity pass
    /// (a dead point is an error, as for rates).
    pub fn energy_and_closure(&self, q: &[f64], qd: &[f64]) -> Result<(Energy, Closure)> {
        let (energy, swept) = self.energy_pass(q, qd)?;
        Ok((energy, self.closure_of(q, swept)))
    }

    /// Refills `state` at (q, q̇) in place (as [`Arm::state`]); on an error
    /// `state` keeps what it held.
    pub fn update_state(&self, state: &mut State, q: &(impl AsCoords + ?Sized), qd: &(impl AsCoords + ?Sized)) -> Result<()> {
        *state = self.state(q, qd)?;
        Ok(())
    }
}
