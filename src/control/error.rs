//! The control layer's error.

use crate::error::ParameterError;
use crate::linalg::{MatrixError, RiccatiError};
use crate::model::DynamicsError;
use std::fmt;

/// Why a controller gave no command, or could not be designed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ControlError {
    /// The dynamics the control law is built on cannot be evaluated at the measured state
    /// (a reading that is not finite, a singular matrix).
    Dynamics(DynamicsError),
    /// The controller needs a measurement that the loop does not provide (and no estimator
    /// supplies it).
    Unmeasured {
        /// Which, e.g. `"base rate ẋ_b"`.
        what: &'static str,
    },
    /// A setting of the controller is invalid.
    Parameter(ParameterError),
    /// A Riccati equation of the controller's design has no acceptable solution.
    Riccati {
        /// Which design, e.g. `"full-state LQR"`.
        what: &'static str,
        /// The solver's reason.
        source: RiccatiError,
    },
    /// A matrix function of the design (a discretization) could not be computed.
    Matrix {
        /// Which, e.g. `"zero-order-hold discretization of the linear model"`.
        what: &'static str,
        /// The reason.
        source: MatrixError,
    },
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Dynamics(e) => write!(f, "{e}"),
            Self::Unmeasured { what } => write!(
                f,
                "the {what} is not measured: configure its sensor or give the controller an estimator"
            ),
            Self::Parameter(e) => write!(f, "{e}"),
            Self::Riccati { what, .. } => write!(f, "the {what} design failed"),
            Self::Matrix { what, .. } => write!(f, "the {what} failed"),
        }
    }
}

impl std::error::Error for ControlError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            // Transparent wrappers: their text is the inner error's, so is their cause.
            Self::Dynamics(e) => e.source(),
            Self::Parameter(e) => e.source(),
            Self::Unmeasured { .. } => None,
            Self::Riccati { source, .. } => Some(source),
            Self::Matrix { source, .. } => Some(source),
        }
    }
}

impl From<DynamicsError> for ControlError {
    fn from(e: DynamicsError) -> Self {
        Self::Dynamics(e)
    }
}

impl From<ParameterError> for ControlError {
    fn from(e: ParameterError) -> Self {
        Self::Parameter(e)
    }
}
