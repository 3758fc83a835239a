//! The record of one controller sample: what the loop hands its observers.

#[cfg(doc)]
use crate::control::Controller;
use crate::model::State;
use nalgebra::{SVector, Vector3};

/// One controller sample of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize, const P: usize, D = ()> {
    /// Time (s).
    pub t: f64,
    /// The truth plant's state.
    pub state: State<N, P>,
    /// Desired joint angles.
    pub q_d: SVector<f64, N>,
    /// The controller's command `τ_cmd` (N m).
    pub tau_command: SVector<f64, N>,
    /// The torque the actuators apply over the next plant step (N m).
    pub tau: SVector<f64, N>,
    /// What the controller reported besides its torque ([`Controller::Diagnostics`]).
    pub diagnostics: D,
    /// The base excitation `f_d(t)`.
    pub f_d: SVector<f64, P>,
    /// Tip position (world frame, base motion included; m; `z = 0` for planar arms).
    pub tip: Vector3<f64>,
    /// Desired tip position (desired angles on a base at rest at `x_b = 0`; m).
    pub tip_d: Vector3<f64>,
}

impl<const N: usize, const P: usize, D> Sample<N, P, D> {
    /// The joint error `e = q_d − q`.
    pub fn error(&self) -> SVector<f64, N> {
        self.q_d - self.state.q
    }
}
