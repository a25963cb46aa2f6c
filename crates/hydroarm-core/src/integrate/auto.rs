//! The `auto` method ([`super::Method::Auto`]): Dormand–Prince 5(4) until
//! its stiffness test finds the problem stiff, then RODAS 4(3) from that
//! point to the end of the solve.

use super::dopri5::Dopri5;
use super::options::Options;
use super::rodas::Rodas4;
use super::step::{StepError, StepInfo, Stats, Stepper, Trajectory};
use crate::error::Result;
use nalgebra::SVector;

/// The switching stepper. The switch happens between steps, at the last
/// accepted point of RK45, so the solution, the events' values there and
/// the output so far are RK45's, unchanged.
pub(crate) struct Auto<const N: usize> {
    explicit: Dopri5<N>,
    implicit: Option<Rodas4<N>>,
    options: Options<N>,
    switched_at: Option<f64>,
}

impl<const N: usize> Auto<N> {
    pub(crate) fn new(t0: f64, y0: SVector<f64, N>, t_bound: f64, options: &Options<N>) -> Result<Self> {
        Ok(Auto { explicit: Dopri5::new(t0, y0, t_bound, options)?, implicit: None, options: *options, switched_at: None })
    }

    /// RODAS at RK45's last point: its first step RK45's proposal (a warm
    /// start it grows from), the step budget what RK45 left of it.
    fn switch(&mut self, t: f64) -> Result<&mut Rodas4<N>> {
        let mut options = self.options;
        options.first_step = self.explicit.step_size().or(options.first_step);
        options.max_steps = options.max_steps.saturating_sub(self.explicit.stats().n_accepted).max(1);
        let rodas = Rodas4::new(t, *self.explicit.y(), self.explicit.t_bound(), &options)?;
        self.switched_at = Some(t);
        Ok(self.implicit.insert(rodas))
    }
}

impl<const N: usize> Stepper<N> for Auto<N> {
    fn trajectory(&self) -> &Trajectory<N> {
        match &self.implicit {
            Some(r) => r.trajectory(),
            None => self.explicit.trajectory(),
        }
    }

    /// Both methods' counts together.
    fn stats(&self) -> Stats {
        let a = self.explicit.stats();
        let b = self.implicit.as_ref().map(Stepper::stats).unwrap_or_default();
        Stats { nfev: a.nfev + b.nfev, n_accepted: a.n_accepted + b.n_accepted, n_rejected: a.n_rejected + b.n_rejected }
    }

    fn dense_theta(&self, theta: f64) -> SVector<f64, N> {
        match &self.implicit {
            Some(r) => r.dense_theta(theta),
            None => self.explicit.dense_theta(theta),
        }
    }

    fn dense_increment(&self, i: usize, theta: f64) -> f64 {
        match &self.implicit {
            Some(r) => r.dense_increment(i, theta),
            None => self.explicit.dense_increment(i, theta),
        }
    }

    fn switched_at(&self) -> Option<f64> {
        self.switched_at
    }

    fn step_with<F, Er, R>(&mut self, rhs: &mut F, recoverable: &mut R) -> core::result::Result<StepInfo, StepError<Er>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> core::result::Result<SVector<f64, N>, Er>,
        R: FnMut(&Er) -> bool,
    {
        if let Some(r) = &mut self.implicit {
            return r.step_with(rhs, recoverable);
        }
        match self.explicit.step_with(rhs, recoverable) {
            Err(StepError::Stiff { t, h_lambda }) => match self.switch(t) {
                Ok(r) => r.step_with(rhs, recoverable),
                // (t, y) were valid for RK45: RODAS refuses nothing there;
                // should it, the stiffness is what the caller learns.
                Err(_) => Err(StepError::Stiff { t, h_lambda }),
            },
            other => other,
        }
    }
}
