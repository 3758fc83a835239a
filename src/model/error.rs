//! The model layer's errors: a constructor's invalid parameter ([`ModelError`]) and dynamics
//! that cannot be evaluated at a state ([`DynamicsError`]).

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

/// Why the dynamics (or a decomposition built on them) cannot be evaluated at a state: an
/// input that is not finite, or a matrix that must be factored and cannot be.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum DynamicsError {
    /// An input is NaN or infinite.
    NotFinite {
        /// Which input, e.g. `"joint angle q"`.
        what: &'static str,
        /// Which component (0-based).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A matrix that must be factored or inverted is singular or not positive definite at
    /// this state.
    Singular {
        /// Which, e.g. `"mass matrix M"`.
        what: &'static str,
    },
}

impl fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite { what, index, value } => {
                write!(f, "{what} [{index}] = {value} is not finite")
            }
            Self::Singular { what } => write!(f, "the {what} is singular at this state"),
        }
    }
}

impl std::error::Error for DynamicsError {}

impl DynamicsError {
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
