//! "Are all its numbers finite?" for everything a result of the core can
//! be: one definition for the property tests (`tests/rust/properties.rs`)
//! and the fuzz checks (`fuzz/src/lib.rs`, which includes this file).

use hydroarm::nalgebra::{Dim, Matrix, RawStorage};
use hydroarm::{FixedMat, FixedVec};

/// Numbers a result can carry.
pub trait Finite {
    /// Whether all of them are finite.
    fn finite(&self) -> bool;
}
impl Finite for f64 {
    fn finite(&self) -> bool {
        self.is_finite()
    }
}
impl Finite for (f64, f64) {
    fn finite(&self) -> bool {
        self.0.is_finite() && self.1.is_finite()
    }
}
impl Finite for [f64] {
    fn finite(&self) -> bool {
        self.iter().all(|x| x.is_finite())
    }
}
impl Finite for Vec<f64> {
    fn finite(&self) -> bool {
        self.as_slice().finite()
    }
}
impl<const CAP: usize> Finite for FixedVec<CAP> {
    fn finite(&self) -> bool {
        self.as_slice().finite()
    }
}
impl<const R: usize, const C: usize> Finite for FixedMat<R, C> {
    fn finite(&self) -> bool {
        self.view().iter().all(|x| x.is_finite())
    }
}
/// Every nalgebra matrix and vector: static, dynamic, views.
impl<R: Dim, C: Dim, S: RawStorage<f64, R, C>> Finite for Matrix<f64, R, C, S> {
    fn finite(&self) -> bool {
        self.iter().all(|x| x.is_finite())
    }
}
impl Finite for hydroarm::Points {
    fn finite(&self) -> bool {
        self.iter().all(|p| p.finite())
    }
}
impl Finite for hydroarm::Closure {
    fn finite(&self) -> bool {
        self.q.finite() && self.z.finite() && self.mu.finite() && self.sin_mu.finite()
    }
}
impl Finite for hydroarm::NewtonSolve {
    fn finite(&self) -> bool {
        self.z.finite() && self.residual.is_finite()
    }
}
impl Finite for hydroarm::Energy {
    fn finite(&self) -> bool {
        self.kinetic.is_finite() && self.potential.is_finite() && self.total.is_finite()
    }
}
impl Finite for hydroarm::PinForces {
    fn finite(&self) -> bool {
        self.iter().all(|(_, f)| f.finite())
    }
}
impl Finite for hydroarm::Projected {
    fn finite(&self) -> bool {
        self.r.finite() && self.r_dot_qd.finite() && self.mass.finite() && self.coriolis.finite() && self.gravity.finite()
    }
}
impl Finite for hydroarm::IkSolution {
    fn finite(&self) -> bool {
        self.q.finite() && self.z.finite()
    }
}
impl Finite for hydroarm::IkSolutions {
    fn finite(&self) -> bool {
        self.iter().all(|s| s.finite())
    }
}
