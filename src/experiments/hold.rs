//! The hold experiment for reaction-null-space control
//! ([`crate::control::ReactionNullSpace`]) on the redundant arm
//! ([`RedundantArm`](crate::presets::RedundantArm)).
//!
//! The base starts at rest displaced by `x_b(0)` (5 mm); the tip holds, in the
//! world frame, the point it starts at; the posture is the one whose vertical centre of
//! mass sits mid-range along the self-motion that keeps the tip there (so that the arm has
//! room to push on the base both ways).

use super::ExperimentError;
use super::metrics::rms;
use crate::control::Controller;
use crate::error::{ParameterError, check};
use crate::model::{BaseManipulator, State, TipKinematics};
use crate::presets::RedundantArm;
use crate::reference::Reference;
use crate::sim::{PlantStepper, Sample, Testbed, simulate};
use nalgebra::{SVector, Vector2, Vector3};

/// The hold experiment (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct HoldExperiment {
    /// The arm.
    pub arm: RedundantArm,
    /// The posture the reference holds (the tip's world point is where it puts the tip on
    /// the base at rest at zero).
    pub posture: Vector3<f64>,
    /// The base's initial displacement (m).
    pub base_start: f64,
}

/// What the hold experiment measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldMetrics {
    /// RMS base displacement over the run (m).
    pub base_rms: f64,
    /// The largest `|x_b|` after 1 s over `|x_b(0)|`.
    pub amplitude_after_1s: f64,
    /// The largest world-frame tip error over the run (m).
    pub tip_error_max: f64,
    /// The largest `|τ_i|` over the run (N m).
    pub peak_torque: f64,
    /// The RMS of `|τ|` over the run (N m).
    pub rms_torque: f64,
}

impl HoldExperiment {
    /// The tip 0.25 m out from the shoulder at its height, the posture mid-range along the
    /// self-motion (elbow up), the base starting at `base_start` (m).
    pub fn new(arm: RedundantArm, base_start: f64) -> Result<Self, ExperimentError> {
        check::finite("HoldExperiment base_start (m)", base_start)?;
        let (posture, _) = arm.mid_range_posture(Vector2::new(0.25, 0.0), 1.0)?;
        Ok(Self {
            arm,
            posture,
            base_start,
        })
    }

    /// The reference: hold [`posture`](Self::posture).
    pub fn reference(&self) -> Reference<3> {
        Reference::hold(self.posture)
    }

    /// The initial state: the base at rest at `base_start`, the joints at rest where they
    /// put the tip on its world point (damped Newton steps from the posture).
    pub fn initial_state(&self) -> Result<State<3, 1>, ExperimentError> {
        let plant = self.arm.build()?;
        let xb = SVector::<f64, 1>::new(self.base_start);
        let target = plant
            .tip(&State::at_rest(self.posture, SVector::zeros()))
            .position;
        let mut q = self.posture;
        for _ in 0..20 {
            let j = crate::control::tip_jacobian(&plant, &q, &xb);
            let err = target - plant.tip(&State::at_rest(q, xb)).position;
            let jjt = j * j.transpose();
            let inv = jjt.try_inverse().ok_or(ParameterError {
                name: "HoldExperiment posture",
                value: f64::NAN,
                expected: "a posture where the tip Jacobian has full rank",
            })?;
            q += j.transpose() * (inv * err);
        }
        Ok(State::at_rest(q, xb))
    }

    /// Run `controller` on `plant` (stepped by `stepper`) in `testbed` (whose timing sets
    /// the duration).
    pub fn run<M, S, C>(
        &self,
        plant: &M,
        mut stepper: S,
        controller: &mut C,
        testbed: &Testbed<3, 1>,
    ) -> Result<Vec<Sample<3, 1, C::Diagnostics>>, ExperimentError>
    where
        M: BaseManipulator<3, 1> + TipKinematics<3, 1>,
        S: PlantStepper<M, 3, 1>,
        C: Controller<3, 1>,
    {
        let x0 = self.initial_state()?;
        Ok(simulate(
            plant,
            &mut stepper,
            controller,
            &self.reference(),
            x0,
            testbed,
        )?)
    }

    /// The metrics of a run.
    pub fn metrics<D>(&self, run: &[Sample<3, 1, D>]) -> HoldMetrics {
        let start = run.first().map_or(self.base_start, |s| s.state.xb[0]).abs();
        HoldMetrics {
            base_rms: rms(run.iter().map(|s| s.state.xb[0])),
            amplitude_after_1s: run
                .iter()
                .filter(|s| s.t >= 1.0 - 1e-12)
                .map(|s| s.state.xb[0].abs())
                .fold(0.0, f64::max)
                / start,
            tip_error_max: run
                .iter()
                .map(|s| (s.tip - s.tip_d).norm())
                .fold(0.0, f64::max),
            peak_torque: run.iter().map(|s| s.tau.amax()).fold(0.0, f64::max),
            rms_torque: rms(run.iter().map(|s| s.tau.norm())),
        }
    }
}
