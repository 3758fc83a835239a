//! The test bed's error.

use crate::control::ControlError;
use crate::error::ParameterError;
use crate::integrate::IntegrationError;
use std::fmt;

/// A simulation that could not go on, or not start.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SimulationError {
    /// The plant's integration failed: it diverged, or its step is unusable.
    Integration(IntegrationError),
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
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Integration(e) => write!(f, "{e}"),
            Self::TooManySamples { samples, limit } => write!(
                f,
                "the run would record {samples:e} samples, more than the limit {limit:e}: lower the sample rate or the duration"
            ),
            Self::Parameter(e) => write!(f, "{e}"),
            Self::Control { time, .. } => {
                write!(f, "the controller gave no command at t = {time} s")
            }
        }
    }
}

impl std::error::Error for SimulationError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Integration(e) => e.source(),
            Self::Parameter(e) => e.source(),
            Self::TooManySamples { .. } => None,
            Self::Control { error, .. } => Some(error),
        }
    }
}

impl From<ParameterError> for SimulationError {
    fn from(e: ParameterError) -> Self {
        Self::Parameter(e)
    }
}

impl From<IntegrationError> for SimulationError {
    fn from(e: IntegrationError) -> Self {
        Self::Integration(e)
    }
}
