//! The record of one controller sample: what the loop hands its observers.

#[cfg(doc)]
use crate::control::Controller;
use crate::control::{BaseEstimate, Measurement};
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
    /// What the controller saw: its sensors' readings and its estimate of the base.
    pub seen: Seen<N, P>,
}

/// What the controller saw at a sample, beside the truth: the measured joint angles and
/// rates, the base displacement and rate it acted on (measured, or its estimator's where it
/// has one). NaN marks what it did not see: the base DOF of the truth plant beyond those it
/// models, a base rate neither measured nor estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seen<const N: usize, const P: usize> {
    /// Measured joint angles (rad).
    pub q: SVector<f64, N>,
    /// Measured joint rates (rad/s).
    pub qd: SVector<f64, N>,
    /// The base displacement the controller acted on (m or rad).
    pub xb: SVector<f64, P>,
    /// The base rate the controller acted on (m/s or rad/s).
    pub xbd: SVector<f64, P>,
}

impl<const N: usize, const P: usize> Seen<N, P> {
    /// The truth seen exactly (what an ideal loop's controller sees).
    pub fn exact(state: &State<N, P>) -> Self {
        Self {
            q: state.q,
            qd: state.qd,
            xb: state.xb,
            xbd: state.xbd,
        }
    }

    /// What a controller of `PC ≤ P` base DOF saw: `measurement`, its base replaced by
    /// `estimate` where it has one; NaN on the other base DOF.
    pub fn of<const PC: usize>(
        measurement: &Measurement<N, PC>,
        estimate: Option<BaseEstimate<PC>>,
    ) -> Self {
        let (xb, xbd) = match estimate {
            Some(e) => (e.xb, Some(e.xbd)),
            None => (measurement.xb, measurement.xbd),
        };
        let lift = |v: Option<&SVector<f64, PC>>| {
            SVector::<f64, P>::from_fn(|i, _| v.and_then(|v| v.get(i).copied()).unwrap_or(f64::NAN))
        };
        Self {
            q: measurement.q,
            qd: measurement.qd,
            xb: lift(Some(&xb)),
            xbd: lift(xbd.as_ref()),
        }
    }
}

impl<const N: usize, const P: usize, D> Sample<N, P, D> {
    /// The joint error `e = q_d − q`.
    pub fn error(&self) -> SVector<f64, N> {
        self.q_d - self.state.q
    }
}
