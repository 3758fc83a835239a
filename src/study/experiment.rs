//! What a study runs: one scenario in, one run's metrics out.

use super::{Scenario, StudyError};

/// How one run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// It ran its whole duration: its metrics, in [`Experiment::metrics`]'s order; `None`
    /// for a metric the run has no value of (the achieved damping of a controller without
    /// base damping), which is not a divergence.
    Completed(Vec<Option<f64>>),
    /// Its state stopped being finite at this time (s); it has no metrics.
    Diverged {
        /// The time of divergence (s).
        time: f64,
    },
}

/// An experiment a study repeats over its scenarios. Each run must depend only on its
/// scenario (its levels and seed), never on which thread runs it or what ran before, so
/// that a study's results are the same for any thread count and any sharding.
pub trait Experiment: Sync {
    /// The metrics each run reports, as CSV column names with their units.
    fn metrics(&self) -> Vec<String>;

    /// Check that the experiment knows every axis of the space (an error names the one it
    /// does not), before any run.
    fn check_space(&self, space: &super::ScenarioSpace) -> Result<(), StudyError>;

    /// The plant steps the run of `scenario` would take, for the refusal of runs too long
    /// before any starts.
    fn plant_steps(&self, scenario: &Scenario<'_>) -> Result<f64, StudyError>;

    /// Run `scenario`. A divergence is an outcome; an error (a refused option, a
    /// controller that cannot be built) stops the study.
    fn run(&self, scenario: &Scenario<'_>) -> Result<Outcome, StudyError>;
}
