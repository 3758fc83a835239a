//! Typed errors. Each variant carries the data that says what is wrong.

use std::fmt;

/// An invalid parameter given to a model constructor.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    /// A quantity that must be strictly positive (a mass, a length) is not.
    NotPositive {
        /// What the quantity is, e.g. `"link mass"`.
        what: &'static str,
        /// Which link or base DOF (0-based).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A quantity that must be non-negative (an inertia, a friction coefficient) is negative.
    Negative {
        /// What the quantity is.
        what: &'static str,
        /// Which link or base DOF (0-based).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A parameter is NaN or infinite.
    NotFinite {
        /// What the parameter is.
        what: &'static str,
        /// Which link, DOF or matrix entry (row-major for matrices).
        index: usize,
    },
    /// A matrix that must be symmetric is not.
    NotSymmetric {
        /// Which matrix, e.g. `"base stiffness K_b"`.
        what: &'static str,
        /// The largest |A_ij - A_ji|.
        asymmetry: f64,
    },
    /// A matrix that must be positive definite (or semidefinite) is not.
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// A translational base DOF was given a zero-length direction.
    ZeroDirection {
        /// Which base DOF (0-based).
        index: usize,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotPositive { what, index, value } => {
                write!(f, "{what} [{index}] must be positive, got {value}")
            }
            Self::Negative { what, index, value } => {
                write!(f, "{what} [{index}] must be non-negative, got {value}")
            }
            Self::NotFinite { what, index } => {
                write!(f, "{what} [{index}] is not a finite number")
            }
            Self::NotSymmetric { what, asymmetry } => {
                write!(
                    f,
                    "{what} is not symmetric (max |A_ij - A_ji| = {asymmetry:e})"
                )
            }
            Self::NotPositiveDefinite {
                what,
                min_eigenvalue,
            } => write!(
                f,
                "{what} is not positive definite (smallest eigenvalue {min_eigenvalue:e})"
            ),
            Self::ZeroDirection { index } => {
                write!(
                    f,
                    "translational base DOF {index} has a zero-length direction"
                )
            }
        }
    }
}

impl std::error::Error for ModelError {}

/// A simulation that could not go on.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SimulationError {
    /// The state became NaN or infinite: the simulation diverged.
    Diverged {
        /// The time of the first non-finite state.
        time: f64,
        /// The last finite state, as a flat list of its components.
        last_finite_state: Vec<f64>,
        /// The non-finite state that stopped the run.
        state: Vec<f64>,
    },
    /// The step size or interval is not usable.
    BadStep {
        /// The step size given.
        step: f64,
        /// The interval length given.
        span: f64,
    },
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Diverged {
                time,
                last_finite_state,
                state,
            } => write!(
                f,
                "simulation diverged at t = {time} s: state {state:?} (last finite state {last_finite_state:?})"
            ),
            Self::BadStep { step, span } => write!(
                f,
                "step size {step} must be positive and finite over a finite non-negative interval of length {span}"
            ),
        }
    }
}

impl std::error::Error for SimulationError {}
