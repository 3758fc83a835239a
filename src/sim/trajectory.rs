//! Desired joint trajectories: what the loop asks of the controller at each sample.

use crate::control::Reference;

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
