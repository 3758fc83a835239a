//! The seakeeping inputs' errors: which file, row and column, and what is wrong there.

use super::Dof;
use crate::error::ParameterError;
use std::fmt;

/// A seakeeping input that cannot be used.
#[derive(Debug)]
#[non_exhaustive]
pub enum SeaError {
    /// The file could not be read.
    Read {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// A value in a file is invalid.
    Data(DataError),
    /// The response operator has no entry for a DOF the deck motion asks for.
    MissingDof {
        /// The operator (a table's file, or `ParametricRao`).
        rao: String,
        /// The DOF.
        dof: Dof,
    },
    /// The record has no column for a DOF the deck motion asks for.
    MissingChannel {
        /// The record's file.
        file: String,
        /// The DOF.
        dof: Dof,
    },
    /// An argument is invalid.
    Parameter(ParameterError),
}

/// Where a file is wrong: its name, the row (the line, from 1) and the column (its
/// header's name), and the problem.
#[derive(Debug, Clone, PartialEq)]
pub struct DataError {
    /// The file (as given to the reader).
    pub file: String,
    /// The line, from 1 (comments and blank lines counted).
    pub row: usize,
    /// The column's name in the header.
    pub column: String,
    /// What is wrong.
    pub problem: Problem,
}

/// What is wrong with a value in a file.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Problem {
    /// The field is empty or the row too short.
    MissingValue,
    /// The field is not a number.
    NotANumber(String),
    /// The number is NaN or infinite.
    NotFinite(f64),
    /// The number is negative where it may not be.
    Negative(f64),
    /// The value does not increase from the previous row's (frequencies of one DOF and
    /// heading; times).
    NotIncreasing {
        /// The previous value.
        previous: f64,
        /// This row's.
        value: f64,
    },
    /// A heading of a DOF lacks a frequency that another heading of it has (every heading
    /// must list the same frequencies).
    MissingFrequency {
        /// The heading that lacks it (as in the file).
        heading: f64,
        /// The frequency (as in the file).
        frequency: f64,
    },
    /// A heading outside `[0°, 360°)`.
    HeadingOutOfRange(f64),
    /// A DOF name that is none of surge, sway, heave, roll, pitch, yaw.
    UnknownDof(String),
    /// A header name the format does not know.
    UnknownColumn(String),
    /// A unit the column cannot be in (or none where one is needed).
    UnknownUnit(String),
    /// A column the format needs is absent (the row is the header's).
    MissingColumn,
    /// Two columns of the same name.
    DuplicateColumn,
    /// A time step longer than 1.5 times the record's median step: samples are missing.
    Gap {
        /// The step (s).
        step: f64,
        /// The median step (s).
        median: f64,
    },
    /// Fewer data rows than the format needs.
    TooFewRows {
        /// The rows found.
        rows: usize,
        /// The rows needed.
        needed: usize,
    },
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::MissingValue => write!(f, "no value"),
            Self::NotANumber(s) => write!(f, "{s:?} is not a number"),
            Self::NotFinite(v) => write!(f, "{v} is not finite"),
            Self::Negative(v) => write!(f, "{v} is negative"),
            Self::NotIncreasing { previous, value } => {
                write!(f, "{value} does not increase from the previous {previous}")
            }
            Self::MissingFrequency { heading, frequency } => write!(
                f,
                "heading {heading} lacks frequency {frequency}, which another heading of the DOF has"
            ),
            Self::HeadingOutOfRange(h) => write!(f, "heading {h} is outside [0, 360) degrees"),
            Self::UnknownDof(s) => write!(
                f,
                "{s:?} is not a DOF (surge, sway, heave, roll, pitch, yaw)"
            ),
            Self::UnknownColumn(s) => write!(f, "unknown column {s:?}"),
            Self::UnknownUnit(s) => write!(f, "unit {s:?} is not one this column can be in"),
            Self::MissingColumn => write!(f, "the column is missing"),
            Self::DuplicateColumn => write!(f, "the column appears twice"),
            Self::Gap { step, median } => write!(
                f,
                "a gap: a time step of {step} s against the median {median} s"
            ),
            Self::TooFewRows { rows, needed } => {
                write!(f, "{rows} data rows, at least {needed} needed")
            }
        }
    }
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}, row {}, column {:?}: {}",
            self.file, self.row, self.column, self.problem
        )
    }
}

impl std::error::Error for DataError {}

impl fmt::Display for SeaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Read { file, .. } => write!(f, "cannot read {file}"),
            Self::Data(e) => write!(f, "{e}"),
            Self::MissingDof { rao, dof } => write!(f, "{rao} has no response for {dof}"),
            Self::MissingChannel { file, dof } => write!(f, "{file} has no column for {dof}"),
            Self::Parameter(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SeaError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Read { source, .. } => Some(source),
            Self::Data(e) => e.source(),
            Self::Parameter(e) => e.source(),
            Self::MissingDof { .. } | Self::MissingChannel { .. } => None,
        }
    }
}

impl From<DataError> for SeaError {
    fn from(e: DataError) -> Self {
        Self::Data(e)
    }
}

impl From<ParameterError> for SeaError {
    fn from(e: ParameterError) -> Self {
        Self::Parameter(e)
    }
}
