//! Why a study could not be set up or run.

use crate::control::{ControlError, EstimatorError};
use crate::error::ParameterError;
use crate::model::ModelError;
use crate::sim::SimulationError;
use std::fmt;

/// Why a study could not be set up, run, merged or summarized. Every variant about an
/// input names it (the axis, the shard, the line of a CSV).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum StudyError {
    /// An option or value is out of its domain.
    Parameter(ParameterError),
    /// An axis is malformed (no levels, a repeated name, a non-finite value, a label a CSV
    /// field cannot hold), or an experiment does not know it.
    Axis {
        /// The axis.
        axis: String,
        /// What is wrong.
        reason: String,
    },
    /// The scenario space has more runs than can be counted.
    TooManyRuns,
    /// `--shard K/N` is not two whole numbers with `1 ≤ K ≤ N`.
    Shard {
        /// What was given.
        given: String,
    },
    /// The study's results would take more memory than its limit: refused before any run.
    TooLarge {
        /// The runs of the shard.
        runs: usize,
        /// The bytes they would take.
        bytes: f64,
        /// The limit in bytes.
        limit: f64,
    },
    /// One run would take more plant steps than the limit: refused before any run.
    RunTooLong {
        /// The run's index.
        run: usize,
        /// Its plant steps.
        steps: f64,
        /// The limit.
        limit: f64,
    },
    /// A run could not be set up or failed other than by diverging.
    Run {
        /// The run's index.
        run: usize,
        /// Why.
        source: Box<StudyError>,
    },
    /// The plant or the controller's model could not be built.
    Model(ModelError),
    /// A spatial plant could not be built.
    Spatial(crate::model::spatial::SpatialError),
    /// The estimator could not be designed.
    Estimator(EstimatorError),
    /// A controller could not be designed.
    Control(ControlError),
    /// The simulation was refused or failed.
    Simulation(SimulationError),
    /// A per-run CSV is malformed, or the CSVs to merge do not fit together.
    Csv {
        /// The line (1-based) in the file, 0 for the file as a whole.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// The rayon thread pool could not be built.
    ThreadPool(String),
    /// A controller family cannot act on the study's plant.
    Unsupported {
        /// The family.
        family: &'static str,
        /// Why not.
        reason: &'static str,
    },
}

impl fmt::Display for StudyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Parameter(e) => write!(f, "{e}"),
            Self::Axis { axis, reason } => write!(f, "axis '{axis}': {reason}"),
            Self::TooManyRuns => write!(f, "the scenario space has more runs than can be counted"),
            Self::Shard { given } => {
                write!(f, "shard '{given}' is not K/N with whole numbers 1 ≤ K ≤ N")
            }
            Self::TooLarge { runs, bytes, limit } => write!(
                f,
                "{runs} runs would keep {bytes:.3e} bytes of results, above the limit of \
                 {limit:.3e} bytes: refused before any run (split it into shards)"
            ),
            Self::RunTooLong { run, steps, limit } => write!(
                f,
                "run {run} would take {steps:.3e} plant steps, above the limit of {limit:.3e}: \
                 refused before any run"
            ),
            Self::Run { run, .. } => write!(f, "run {run} failed"),
            Self::Model(_) => write!(f, "the plant or the controller's model is invalid"),
            Self::Spatial(_) => write!(f, "the spatial plant is invalid"),
            Self::Estimator(_) => write!(f, "the base-state estimator could not be designed"),
            Self::Control(_) => write!(f, "the controller could not be designed"),
            Self::Simulation(_) => write!(f, "the simulation failed"),
            Self::Csv { line: 0, reason } => write!(f, "CSV: {reason}"),
            Self::Csv { line, reason } => write!(f, "CSV line {line}: {reason}"),
            Self::ThreadPool(e) => write!(f, "the thread pool could not be built: {e}"),
            Self::Unsupported { family, reason } => {
                write!(f, "{family} cannot act on this plant: {reason}")
            }
        }
    }
}

impl std::error::Error for StudyError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Run { source, .. } => Some(source.as_ref()),
            Self::Model(e) => Some(e),
            Self::Spatial(e) => Some(e),
            Self::Estimator(e) => Some(e),
            Self::Control(e) => Some(e),
            Self::Simulation(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ParameterError> for StudyError {
    fn from(e: ParameterError) -> Self {
        Self::Parameter(e)
    }
}

impl From<ModelError> for StudyError {
    fn from(e: ModelError) -> Self {
        Self::Model(e)
    }
}

impl From<crate::model::spatial::SpatialError> for StudyError {
    fn from(e: crate::model::spatial::SpatialError) -> Self {
        Self::Spatial(e)
    }
}

impl From<EstimatorError> for StudyError {
    fn from(e: EstimatorError) -> Self {
        Self::Estimator(e)
    }
}

impl From<ControlError> for StudyError {
    fn from(e: ControlError) -> Self {
        Self::Control(e)
    }
}

impl From<SimulationError> for StudyError {
    fn from(e: SimulationError) -> Self {
        Self::Simulation(e)
    }
}
