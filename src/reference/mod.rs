//! Desired joint trajectories: what the loop asks of the controller at each sample. A
//! [`Reference`] sample, the [`Trajectory`] trait, the paper's step pulse and joint sweep,
//! and input shaping of any trajectory.

mod paper;
mod shaping;

pub use paper::{JointSweep, StepPulse};
pub use shaping::{MAX_IMPULSES, ShapedTrajectory, Shaper, ShaperKind};

use crate::model::DynamicsError;
use nalgebra::SVector;

/// A desired joint trajectory sample: `q_d`, `q̇_d`, `q̈_d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<const N: usize> {
    /// Desired joint angles.
    pub q: SVector<f64, N>,
    /// Desired joint rates.
    pub qd: SVector<f64, N>,
    /// Desired joint accelerations.
    pub qdd: SVector<f64, N>,
}

impl<const N: usize> Reference<N> {
    /// `Ok` if every entry is finite, else the first that is not.
    pub fn check(&self) -> Result<(), DynamicsError> {
        DynamicsError::check_finite("reference q_d", self.q.iter())?;
        DynamicsError::check_finite("reference q̇_d", self.qd.iter())?;
        DynamicsError::check_finite("reference q̈_d", self.qdd.iter())
    }

    /// Hold a constant posture.
    pub fn hold(q: SVector<f64, N>) -> Self {
        Self {
            q,
            qd: SVector::zeros(),
            qdd: SVector::zeros(),
        }
    }
}

/// A desired joint trajectory.
pub trait Trajectory<const N: usize> {
    /// The reference at time `t`.
    fn at(&self, t: f64) -> Reference<N>;
    /// Times at which the reference jumps, the start included (for windowing steady-state
    /// metrics).
    fn switch_times(&self, _until: f64) -> Vec<f64> {
        Vec::new()
    }
}

/// A constant posture.
impl<const N: usize> Trajectory<N> for Reference<N> {
    fn at(&self, _t: f64) -> Reference<N> {
        *self
    }
}
