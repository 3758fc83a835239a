//! Fixed-step integration: the classical fourth-order Runge–Kutta method behind a small
//! right-hand-side trait, and a driver with a per-step observer that can stop early.
//!
//! A plain ODE layer: it knows vectors and right-hand sides, not plants (the plant as an
//! ODE, its steppers and the closed loop are in `crate::sim`).

mod error;
mod rk4;

pub use error::IntegrationError;
pub use rk4::{MAX_STEPS, Rk4, StageRate, classical_step, integrate};

use nalgebra::SVector;

/// A state an integrator can advance: a vector space with a finiteness check.
///
/// Implemented for `SVector<f64, D>` (any dimension); `crate::sim` implements it for the
/// plant's state.
pub trait OdeState: Copy {
    /// `self += a · x`.
    fn axpy(&mut self, a: f64, x: &Self);
    /// Whether every component is finite.
    fn is_finite(&self) -> bool;
    /// The components as a flat list (for error reports; allocates).
    fn to_vec(&self) -> Vec<f64>;
}

impl<const D: usize> OdeState for SVector<f64, D> {
    fn axpy(&mut self, a: f64, x: &Self) {
        nalgebra::Matrix::axpy(self, a, x, 1.0);
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
    fn to_vec(&self) -> Vec<f64> {
        self.as_slice().to_vec()
    }
}

/// A right-hand side `ẋ = f(t, x)`, written into a caller-provided output.
pub trait System<S: OdeState> {
    /// Write `f(t, x)` into `dx`.
    fn derivative(&self, t: f64, x: &S, dx: &mut S);
}

impl<S: OdeState, F: Fn(f64, &S, &mut S)> System<S> for F {
    fn derivative(&self, t: f64, x: &S, dx: &mut S) {
        self(t, x, dx)
    }
}

/// What an observer tells the driver after each step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// Stop here.
    Stop,
}

/// Called at the initial point and after every step.
pub trait Observer<S> {
    /// Look at `(t, x)`; return [`Flow::Stop`] to end the run early.
    fn observe(&mut self, t: f64, x: &S) -> Flow;
}

impl<S, F: FnMut(f64, &S) -> Flow> Observer<S> for F {
    fn observe(&mut self, t: f64, x: &S) -> Flow {
        self(t, x)
    }
}

/// How an integration run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome<S> {
    /// The final time.
    pub t: f64,
    /// The final state.
    pub x: S,
    /// Steps taken.
    pub steps: usize,
    /// Whether the observer stopped the run before the end of the interval.
    pub stopped_early: bool,
}
