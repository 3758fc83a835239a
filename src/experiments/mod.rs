//! The paper's experiments: trajectories, the sampled closed loop, metrics, and output
//! (CSV and SVG) for plotting.

mod hold;
pub mod metrics;
pub mod output;
mod paper;
pub mod vessel;

pub use hold::{HoldExperiment, HoldMetrics};
pub use paper::{
    BaseRate, JointFriction, MetricRow, PaperBench, PaperDesign, PaperExperiment, PaperPlant,
    PaperSample, PaperTiming, Report, RockingRuns, RockingSample, Structure,
};

use crate::control::EstimatorError;
use crate::error::ParameterError;
use crate::fuzzy::FuzzyError;
use crate::model::ModelError;
use crate::sim::SimulationError;
use std::fmt;

/// Why an experiment could not run.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ExperimentError {
    /// The plant or model parameters are invalid.
    Model(ModelError),
    /// The fuzzy controllers could not be trained.
    Fuzzy(FuzzyError),
    /// The simulation diverged or its steps are unusable.
    Simulation(SimulationError),
    /// An option is invalid.
    Parameter(ParameterError),
    /// The base-state estimator could not be designed.
    Estimator(EstimatorError),
    /// An option that cannot apply to the rest of the setting (a measured base rate with no
    /// rate sensor, say).
    Inapplicable {
        /// The option.
        option: &'static str,
        /// Why it cannot apply.
        reason: &'static str,
    },
}

impl fmt::Display for ExperimentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Model(_) => write!(f, "the plant or model parameters are invalid"),
            Self::Fuzzy(_) => write!(f, "the fuzzy controllers could not be trained"),
            Self::Simulation(_) => write!(f, "the simulation failed"),
            Self::Parameter(e) => write!(f, "{e}"),
            Self::Estimator(_) => write!(f, "the base-state estimator could not be designed"),
            Self::Inapplicable { option, reason } => write!(f, "{option} cannot apply: {reason}"),
        }
    }
}

impl std::error::Error for ExperimentError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Model(e) => Some(e),
            Self::Fuzzy(e) => Some(e),
            Self::Simulation(e) => Some(e),
            Self::Parameter(e) => e.source(),
            Self::Estimator(e) => Some(e),
            Self::Inapplicable { .. } => None,
        }
    }
}

impl From<ModelError> for ExperimentError {
    fn from(e: ModelError) -> Self {
        Self::Model(e)
    }
}

impl From<FuzzyError> for ExperimentError {
    fn from(e: FuzzyError) -> Self {
        Self::Fuzzy(e)
    }
}

impl From<SimulationError> for ExperimentError {
    fn from(e: SimulationError) -> Self {
        Self::Simulation(e)
    }
}

impl From<ParameterError> for ExperimentError {
    fn from(e: ParameterError) -> Self {
        Self::Parameter(e)
    }
}
