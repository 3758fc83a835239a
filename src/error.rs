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
        /// The offending value.
        value: f64,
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
            Self::NotFinite { what, index, value } => {
                write!(f, "{what} [{index}] = {value} is not a finite number")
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
    /// The run would take more steps than the limit (a step far too small for its interval).
    TooManySteps {
        /// The steps it would take.
        steps: f64,
        /// The limit.
        limit: f64,
    },
    /// The run would record more samples than the limit (they are kept in memory).
    TooManySamples {
        /// The samples it would record.
        samples: f64,
        /// The limit.
        limit: f64,
    },
    /// An option of the loop is invalid.
    Parameter(ParameterError),
    /// The controller could not give a command.
    Control {
        /// The sample time (s).
        time: f64,
        /// Why.
        error: ControlError,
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
            Self::TooManySteps { steps, limit } => write!(
                f,
                "the run would take {steps:e} steps, more than the limit {limit:e}: the step is too small for the interval"
            ),
            Self::TooManySamples { samples, limit } => write!(
                f,
                "the run would record {samples:e} samples, more than the limit {limit:e}: lower the sample rate or the duration"
            ),
            Self::Parameter(e) => write!(f, "{e}"),
            Self::Control { time, error } => {
                write!(f, "the controller gave no command at t = {time} s: {error}")
            }
            Self::BadStep { step, span } => write!(
                f,
                "step size {step} must be positive and finite over a finite non-negative interval of length {span}"
            ),
        }
    }
}

impl std::error::Error for SimulationError {}

impl From<ParameterError> for SimulationError {
    fn from(e: ParameterError) -> Self {
        Self::Parameter(e)
    }
}

/// An option or argument outside its domain: which one, its value, and what it must be.
///
/// The common error of the crate's options structs and controller constructors
/// (loop options, stabilizer settings, estimator and actuator parameters).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ParameterError {
    /// The option or argument, as the user wrote it (e.g. `"LoopOptions::plant_step"`).
    pub name: &'static str,
    /// The value given (the first offending entry for vectors).
    pub value: f64,
    /// What it must be (e.g. `"positive and finite"`).
    pub expected: &'static str,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is invalid: it must be {}",
            self.name, self.value, self.expected
        )
    }
}

impl std::error::Error for ParameterError {}

/// Checks that return [`ParameterError`]s naming the argument.
#[allow(dead_code)] // until every options struct uses it
pub(crate) mod check {
    use super::ParameterError;

    fn fail(name: &'static str, value: f64, expected: &'static str) -> ParameterError {
        ParameterError {
            name,
            value,
            expected,
        }
    }

    /// `value` is finite.
    pub fn finite(name: &'static str, value: f64) -> Result<f64, ParameterError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(fail(name, value, "finite"))
        }
    }

    /// `value` is finite and `> 0`.
    pub fn positive(name: &'static str, value: f64) -> Result<f64, ParameterError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(fail(name, value, "positive and finite"))
        }
    }

    /// `value` is finite and `≥ 0`.
    pub fn non_negative(name: &'static str, value: f64) -> Result<f64, ParameterError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(fail(name, value, "non-negative and finite"))
        }
    }

    /// `value` is `> 0`, possibly `+∞` (a bound that may be absent), never NaN.
    pub fn positive_or_infinite(name: &'static str, value: f64) -> Result<f64, ParameterError> {
        if value > 0.0 {
            Ok(value)
        } else {
            Err(fail(name, value, "positive (or +inf for none)"))
        }
    }

    /// Every entry of `values` is finite.
    pub fn all_finite<'a>(
        name: &'static str,
        values: impl IntoIterator<Item = &'a f64>,
    ) -> Result<(), ParameterError> {
        for v in values {
            finite(name, *v)?;
        }
        Ok(())
    }
}

/// Why a controller (or one of the decompositions it is built on) gave no command.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ControlError {
    /// An input is NaN or infinite.
    NotFinite {
        /// Which input, e.g. `"measured base rate"`.
        what: &'static str,
        /// Which component (0-based).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The controller needs a measurement that the loop does not provide (and no estimator
    /// supplies it).
    Unmeasured {
        /// Which, e.g. `"base rate ẋ_b"`.
        what: &'static str,
    },
    /// A matrix the control law must factor or invert is singular or not positive definite
    /// at this state.
    Singular {
        /// Which, e.g. `"mass matrix M"`.
        what: &'static str,
    },
    /// A setting of the controller is invalid (its fields are public, so it is checked
    /// when it is used).
    Parameter(ParameterError),
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite { what, index, value } => {
                write!(f, "{what} [{index}] = {value} is not finite")
            }
            Self::Unmeasured { what } => write!(
                f,
                "the {what} is not measured: configure its sensor or give the controller an estimator"
            ),
            Self::Singular { what } => write!(f, "the {what} is singular at this state"),
            Self::Parameter(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ControlError {}

impl ControlError {
    /// `Ok` if every entry of `values` is finite, else the first that is not.
    pub(crate) fn check_finite<'a>(
        what: &'static str,
        values: impl IntoIterator<Item = &'a f64>,
    ) -> Result<(), Self> {
        for (index, v) in values.into_iter().enumerate() {
            if !v.is_finite() {
                return Err(Self::NotFinite {
                    what,
                    index,
                    value: *v,
                });
            }
        }
        Ok(())
    }
}
