//! The test bed's error.

use crate::control::ControlError;
use crate::error::ParameterError;
use crate::integrate::IntegrationError;
use crate::model::DynamicsError;
use std::fmt;

/// A simulation that could not go on, or not start.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SimulationError {
    /// The plant's integration failed: it diverged, or its step is unusable.
    Integration(IntegrationError),
    /// The run would take more samples than the loop counts (a sample rate far too high
    /// for the duration).
    TooManySamples {
        /// The samples it would take.
        samples: f64,
        /// The limit.
        limit: f64,
    },
    /// The run's record would not fit its limit in bytes (refused before the run; stream
    /// the run, or keep every k-th sample, instead).
    RecordTooLarge {
        /// The samples it would record.
        samples: usize,
        /// The bytes they would take.
        bytes: f64,
        /// The limit (bytes).
        limit: f64,
    },
    /// An option of the loop is invalid.
    Parameter(ParameterError),
    /// A component of the initial state is not finite.
    InitialState(DynamicsError),
    /// The controller (or its estimator) was designed for another sample rate than the
    /// loop's.
    SampleRateMismatch {
        /// The rate it was designed for (Hz).
        designed: f64,
        /// The loop's rate (Hz).
        sample_rate: f64,
    },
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
                "the run would take {samples:e} samples, more than the limit {limit:e}: lower the sample rate or the duration"
            ),
            Self::RecordTooLarge {
                samples,
                bytes,
                limit,
            } => write!(
                f,
                "the run's {samples} samples would take {:.3} GB, more than the record's limit of {:.3} GB: stream the run (sim::observe::CsvLog) or keep every k-th sample (sim::observe::Every)",
                bytes / 1e9,
                limit / 1e9
            ),
            Self::Parameter(e) => write!(f, "{e}"),
            Self::InitialState(_) => write!(f, "the initial state is invalid"),
            Self::SampleRateMismatch {
                designed,
                sample_rate,
            } => write!(
                f,
                "the controller was designed for {designed} Hz but the loop samples at {sample_rate} Hz (LoopOptions::sample_rate)"
            ),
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
            Self::InitialState(e) => Some(e),
            Self::SampleRateMismatch { .. } => None,
            Self::TooManySamples { .. } | Self::RecordTooLarge { .. } => None,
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
