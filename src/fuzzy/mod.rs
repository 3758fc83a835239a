//! The fuzzy tracking controller of section 4.1: first-order TSK systems with bell
//! membership functions (eq. 27), ANFIS hybrid learning, MATLAB `.fis` interchange, and
//! the decomposed parallel controller (one system per joint from `(eᵢ, ėᵢ)` to `ūᵢ`).
//!
//! The bells' powers `|(x − c)/a|^(2b)` take [`pow_abs_grid`], a table-driven power with a
//! tested relative error below `2e-15 + 6e-16 |2b ln|t||` (integer slopes take exact `powi`).

pub mod anfis;
mod controller;
pub mod fis;
mod grid;
mod membership;
mod power;
mod tsk;

pub use controller::FuzzyTracking;
pub use membership::MembershipFn;
pub use power::{pow_abs, pow_abs_grid};
pub use tsk::{Input, Linear, PAPER_LABELS, Rule, Tsk};

use std::fmt;

/// What went wrong building, reading or training a fuzzy system.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum FuzzyError {
    /// Invalid membership function parameters.
    InvalidMembership {
        /// The function type (`gbellmf`, …).
        kind: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// The system's structure is inconsistent or does not fit the requested layout.
    Structure(String),
    /// A `.fis` file could not be read.
    Parse {
        /// 1-based line number (0 when the problem is not on one line).
        line: usize,
        /// What the reader expected.
        expected: String,
        /// What it found.
        found: String,
    },
    /// Training data that cannot be used.
    Data {
        /// 1-based row (line) number, or 0 for the whole set.
        row: usize,
        /// What is wrong.
        reason: String,
    },
}

impl fmt::Display for FuzzyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidMembership { kind, reason } => write!(f, "invalid {kind}: {reason}"),
            Self::Structure(s) => write!(f, "fuzzy system structure: {s}"),
            Self::Parse {
                line,
                expected,
                found,
            } => {
                write!(f, "line {line}: expected {expected}, found '{found}'")
            }
            Self::Data { row, reason } if *row > 0 => write!(f, "data row {row}: {reason}"),
            Self::Data { reason, .. } => write!(f, "data: {reason}"),
        }
    }
}

impl std::error::Error for FuzzyError {}
