//! Events: sign changes of user functions g(t, y), found at step ends and
//! located on the dense output by a safeguarded bracketing root finder.
//!
//! The two sides of an event are g ≥ 0 and g < 0 (an exact zero counts as
//! the non-negative side; NaN as the negative side). An event happens when
//! the side changes between the ends of a step: *rising* from g < 0 to
//! g ≥ 0, *falling* from g ≥ 0 to g < 0. So a state that starts exactly on
//! g = 0 and moves to g < 0 has a falling event at the start, one that moves
//! to g > 0 has none, and a zero at a step end is never counted twice. A
//! sign change that comes and goes within one step is not seen (bound the
//! step with `max_step` if that matters).

use crate::prelude::*;
use super::step::Stepper;
use nalgebra::SVector;

/// Which crossings of an event count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Direction {
    /// Only rising crossings (g from < 0 to ≥ 0), scipy's `direction = +1`.
    Rising,
    /// Only falling crossings (g from ≥ 0 to < 0), scipy's `direction = -1`.
    Falling,
    /// Both, scipy's `direction = 0`.
    #[default]
    Either,
}

impl Direction {
    /// Whether a crossing with sign `sign` (+1 rising, −1 falling) counts.
    #[inline]
    pub fn admits(self, sign: i8) -> bool {
        match self {
            Direction::Rising => sign > 0,
            Direction::Falling => sign < 0,
            Direction::Either => true,
        }
    }
}

/// A boxed event function g(t, y).
type EventFn<'a, const N: usize> = Box<dyn FnMut(f64, &SVector<f64, N>) -> f64 + 'a>;

/// What an event watches.
pub(crate) enum Watch<'a, const N: usize> {
    /// A user function g(t, y).
    Function(EventFn<'a, N>),
    /// g = ±(y_index − value).
    Component { index: usize, value: f64, negate: bool },
}

/// An event function g(t, y) with its direction filter and whether it ends
/// the solve.
pub struct Event<'a, const N: usize> {
    pub(crate) watch: Watch<'a, N>,
    /// Which crossings count. Default [`Direction::Either`].
    pub direction: Direction,
    /// Whether the first counted crossing ends the solve. Default false.
    pub terminal: bool,
}

impl<'a, const N: usize> Event<'a, N> {
    /// An event on the sign of `g(t, y)`, non-terminal, either direction.
    pub fn new(g: impl FnMut(f64, &SVector<f64, N>) -> f64 + 'a) -> Self {
        Event { watch: Watch::Function(Box::new(g)), direction: Direction::Either, terminal: false }
    }

    /// The event g = y_index − value: component `index` of the state
    /// crossing `value` (rising when y_index increases through it).
    ///
    /// Unlike the same function given to [`Event::new`], it is evaluated
    /// inside a step as (y_old,index − value) + Δ(θ), the dense output's
    /// increment added to the offset, so no digits are lost to cancellation
    /// near the crossing. That matters for a state that leaves the value
    /// tangentially (y_index = value with zero rate, as a body released at
    /// rest on a limit): the crossing is then located at the start to
    /// rounding, not where the departure first shows in the digits of y.
    /// An `index >= N` makes the solve an [`crate::Error::InvalidOption`].
    pub fn component(index: usize, value: f64) -> Self {
        Event { watch: Watch::Component { index, value, negate: false }, direction: Direction::Either, terminal: false }
    }

    /// The event g = value − y_index (the mirror of [`Event::component`]:
    /// the non-negative side is y_index ≤ value).
    pub fn component_below(index: usize, value: f64) -> Self {
        Event { watch: Watch::Component { index, value, negate: true }, direction: Direction::Either, terminal: false }
    }

    /// Sets whether the event ends the solve.
    pub fn terminal(mut self, terminal: bool) -> Self {
        self.terminal = terminal;
        self
    }

    /// Sets which crossings count.
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// Checks a component event's index and value.
    pub(crate) fn validate(&self) -> crate::Result<()> {
        if let Watch::Component { index, value, .. } = self.watch {
            if index >= N {
                return Err(crate::Error::InvalidOption {
                    name: "event component",
                    value: index as f64,
                    requirement: "must be below the state dimension",
                });
            }
            if !value.is_finite() {
                return Err(crate::Error::InvalidOption { name: "event value", value, requirement: "must be finite" });
            }
        }
        Ok(())
    }

    /// Evaluates g(t, y).
    #[inline]
    pub fn eval(&mut self, t: f64, y: &SVector<f64, N>) -> f64 {
        match &mut self.watch {
            Watch::Function(f) => f(t, y),
            Watch::Component { index, value, negate } => {
                // An index out of range (refused by a solve) reads as NaN.
                let g = y.get(*index).map_or(f64::NAN, |yi| yi - *value);
                if *negate { -g } else { g }
            }
        }
    }

    /// Evaluates g at θ of the stepper's last step (exact at the ends,
    /// which are the stored states).
    pub(crate) fn eval_in_step<S: Stepper<N>>(&mut self, st: &S, theta: f64) -> f64 {
        match &mut self.watch {
            Watch::Function(f) => f(st.t_theta(theta), &st.dense_theta(theta)),
            Watch::Component { index, value, negate } => {
                let (i, v) = (*index, *value);
                let (y_old, _) = st.step_ends();
                let g = if theta == 0.0 {
                    y_old[i] - v
                } else if theta == 1.0 {
                    st.y()[i] - v
                } else {
                    (y_old[i] - v) + st.dense_increment(i, theta)
                };
                if *negate { -g } else { g }
            }
        }
    }
}

impl<const N: usize> core::fmt::Debug for Event<'_, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Event").field("direction", &self.direction).field("terminal", &self.terminal).finish_non_exhaustive()
    }
}

/// One located event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventHit<const N: usize> {
    /// Index of the event in the order it was given.
    pub index: usize,
    /// Time of the crossing (s): the last time on the old side, within the
    /// event tolerance of the sign change of g on the dense output.
    pub t: f64,
    /// State there (dense output).
    pub y: SVector<f64, N>,
    /// +1 rising, −1 falling.
    pub sign: i8,
}

/// The side of an event value: true for g ≥ 0.
#[inline]
pub(crate) fn side(g: f64) -> bool {
    g >= 0.0
}

/// Locates a side change of `g` on [0, 1] given g(0) = `g0` and
/// g(1) = `g1` on different sides: returns θ such that θ is on the old side
/// (that of 0) and some point within `tol` beyond it is on the new side.
///
/// Illinois false position (a modified regula falsi, superlinear) kept
/// safe by two rules: every trial point stays at least tol/2 inside the
/// bracket, and a bisection is forced whenever two iterations have not
/// halved the bracket; so the bracket shrinks geometrically whatever g does.
pub(crate) fn locate(mut g: impl FnMut(f64) -> f64, g0: f64, g1: f64, tol: f64) -> f64 {
    let old = side(g0);
    let (mut a, mut b) = (0.0f64, 1.0f64);
    // Values used for interpolation (Illinois halves the stale one).
    let (mut fa, mut fb) = (g0, g1);
    let mut last_moved_a: Option<bool> = None;
    let mut width_at_check = 1.0;
    let mut since_check = 0;
    for _ in 0..400 {
        let w = b - a;
        if w <= tol {
            break;
        }
        let mut x = if fa.is_finite() && fb.is_finite() && fa != fb { a + fa * w / (fa - fb) } else { 0.5 * (a + b) };
        if since_check >= 2 {
            if b - a > 0.5 * width_at_check {
                x = 0.5 * (a + b);
            }
            width_at_check = b - a;
            since_check = 0;
        }
        // Keep x inside the bracket by tol/2 (a NaN x becomes a + tol/2).
        let margin = 0.5 * tol;
        x = x.max(a + margin).min(b - margin);
        let fx = g(x);
        since_check += 1;
        if side(fx) == old {
            a = x;
            fa = if fx.is_nan() { -fb.signum() } else { fx };
            if last_moved_a == Some(true) {
                fb *= 0.5;
            }
            last_moved_a = Some(true);
        } else {
            b = x;
            fb = if fx.is_nan() { -fa.signum() } else { fx };
            if last_moved_a == Some(false) {
                fa *= 0.5;
            }
            last_moved_a = Some(false);
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_smooth_and_nasty_roots() {
        let mut n = 0;
        let x = locate(
            |x| {
                n += 1;
                (x - 0.3).powi(3) + 1e-3 * (x - 0.3)
            },
            -0.027 - 3e-4,
            0.343 + 7e-4,
            1e-14,
        );
        assert!((x - 0.3).abs() < 1e-14, "{x}");
        assert!(n < 60, "{n} evaluations");
        // A step function: only bisection works.
        let x = locate(|x| if x < 0.123456789 { 1.0 } else { -1.0 }, 1.0, -1.0, 1e-13);
        assert!((x - 0.123456789).abs() < 1e-13 && x < 0.123456789);
        // Zero at the start, moving to the negative side: the start.
        assert_eq!(locate(|x| -x, 0.0, -1.0, 1e-12), 0.0);
    }
}
