//! Why a tuning could not be done.

use crate::error::ParameterError;
use crate::model::DynamicsError;
use crate::study::StudyError;
use std::fmt;

/// Why a tuning (or one evaluation of its objective) failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum TuneError {
    /// A gain's search range is empty, not finite or not positive (the search is on the
    /// gains' logarithm).
    GainRange {
        /// The gain.
        gain: String,
        /// The range's low end.
        low: f64,
        /// The range's high end.
        high: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// The tuning set has no scenarios (zero seeds).
    NoScenarios,
    /// A budget or an option is invalid.
    Parameter(ParameterError),
    /// The undamped reference diverged in a scenario: the ratios the objective pools have
    /// no denominator there.
    UndampedDiverged {
        /// The run (scenario) index.
        run: usize,
        /// When (s).
        time: f64,
    },
    /// The undamped reference has a metric that is zero or not finite in a scenario (a
    /// base that does not move cannot be damped).
    UndampedDegenerate {
        /// The run (scenario) index.
        run: usize,
        /// The metric's column.
        metric: String,
    },
    /// A grid asks for a number of points per gain that does not match the family's gains,
    /// or for fewer than one.
    GridShape {
        /// The family's gains.
        gains: usize,
        /// The points per gain given.
        given: Vec<usize>,
    },
    /// The model cannot be evaluated at the posture (its base modes, for the default
    /// ranges).
    Dynamics(DynamicsError),
    /// The study refused the scenarios or a run.
    Study(StudyError),
    /// The optimizer failed (argmin's message).
    Optimizer(String),
}

impl fmt::Display for TuneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::GainRange {
                gain,
                low,
                high,
                reason,
            } => write!(f, "gain {gain}: range [{low}, {high}]: {reason}"),
            Self::NoScenarios => write!(f, "the tuning set has no scenarios (0 seeds)"),
            Self::Parameter(e) => write!(f, "{e}"),
            Self::UndampedDiverged { run, time } => write!(
                f,
                "the undamped reference diverged at {time} s in scenario {run}: no ratio to it"
            ),
            Self::UndampedDegenerate { run, metric } => write!(
                f,
                "the undamped reference's {metric} is zero or not finite in scenario {run}"
            ),
            Self::GridShape { gains, given } => write!(
                f,
                "a grid over {gains} gains needs {gains} point counts of at least 1, given {given:?}"
            ),
            Self::Dynamics(_) => write!(f, "the plant's base modes"),
            Self::Study(_) => write!(f, "the study failed"),
            Self::Optimizer(m) => write!(f, "the optimizer failed: {m}"),
        }
    }
}

impl std::error::Error for TuneError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Parameter(e) => e.source(),
            Self::Study(e) => Some(e),
            Self::Dynamics(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ParameterError> for TuneError {
    fn from(e: ParameterError) -> Self {
        Self::Parameter(e)
    }
}

impl From<StudyError> for TuneError {
    fn from(e: StudyError) -> Self {
        Self::Study(e)
    }
}

impl From<DynamicsError> for TuneError {
    fn from(e: DynamicsError) -> Self {
        Self::Dynamics(e)
    }
}
