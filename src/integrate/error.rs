//! The ODE layer's error.

use std::fmt;

/// An integration that could not go on, or not start.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum IntegrationError {
    /// The state became NaN or infinite: the solution diverged.
    Diverged {
        /// The time of the first non-finite state.
        time: f64,
        /// The last finite state, as a flat list of its components.
        last_finite_state: Vec<f64>,
        /// The non-finite state that stopped the run.
        state: Vec<f64>,
    },
    /// The run would take more steps than the limit (a step far too small for its interval).
    TooManySteps {
        /// The steps it would take.
        steps: f64,
        /// The limit.
        limit: f64,
    },
    /// The step size or interval is not usable.
    BadStep {
        /// The step size given.
        step: f64,
        /// The interval length given.
        span: f64,
    },
}

impl fmt::Display for IntegrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Diverged {
                time,
                last_finite_state,
                state,
            } => write!(
                f,
                "the solution diverged at t = {time} s: state {state:?} (last finite state {last_finite_state:?})"
            ),
            Self::TooManySteps { steps, limit } => write!(
                f,
                "the run would take {steps:e} steps, more than the limit {limit:e}: the step is too small for the interval"
            ),
            Self::BadStep { step, span } => write!(
                f,
                "step size {step} must be positive and finite over a finite non-negative interval of length {span}"
            ),
        }
    }
}

impl std::error::Error for IntegrationError {}
