//! The paper's two experiments on the Table 1 plant (section 6): the step pulse (Figs. 8–11)
//! and the circle (Fig. 12), each run with and without the boundary-layer stabilizer, and
//! the metrics the paper reports beside its own figures.

mod bench;
mod design;
mod plant;
mod report;

pub use bench::{PaperBench, PaperTiming};
pub use design::{BaseRate, PaperDesign, Structure};
pub use plant::{JointFriction, PaperPlant};
pub use report::{MetricRow, Report, RockingRuns, RockingSample};

use bench::CIRCLE_TRAVEL;
use report::rocking_runs;

use crate::control::ControlOutput;
use crate::experiments::ExperimentError;
use crate::experiments::metrics::{
    base_peak, base_rms, normalized_base_rms, normalized_tip_error, normalized_tip_error_over,
    overshoot, steady_state_error,
};
use crate::fuzzy::FuzzyTracking;
use crate::model::State;
use crate::reference::Trajectory;
use crate::reference::{JointSweep, StepPulse};
use crate::sim::Sample;
use nalgebra::{SVector, Vector2};

/// A sample of the paper's runs: the composite or add-on controller's diagnostics kept.
pub type PaperSample = Sample<2, 1, ControlOutput<2, 1>>;

/// The experimental setting in three parts, with defaults that reproduce the paper's
/// (Table 1 plant, 1 kHz control, the paper's trajectories and run lengths): the plant
/// and how the truth differs from the controller's model, the controllers' design, and the
/// bench the runs use. Every field has an effect; [`validate`](Self::validate) refuses the
/// combinations where one cannot apply.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PaperExperiment {
    /// The plant, the controller's model of it and the truth plant.
    pub plant: PaperPlant,
    /// The controllers' design.
    pub design: PaperDesign,
    /// The bench: timing, excitation, actuators, sensors.
    pub bench: PaperBench,
}

impl PaperExperiment {
    /// Check every option that the loop does not check itself (typed error naming it), for
    /// both experiments' runs.
    ///
    /// Beside each part's own checks it refuses ([`ExperimentError::Inapplicable`]) a
    /// measured base rate ([`BaseRate::Measured`]) with no base rate sensor, and a base
    /// rate sensor when the rate is estimated (the estimate would replace its reading).
    pub fn validate(&self) -> Result<(), ExperimentError> {
        self.plant.validate()?;
        self.design.validate()?;
        let timing = &self.bench.timing;
        timing.validate()?;
        match (self.design.base_rate, self.bench.sensors.base_rate) {
            (BaseRate::Measured, None) => {
                return Err(ExperimentError::Inapplicable {
                    option: "BaseRate::Measured",
                    reason: "there is no base rate sensor (Sensors::base_rate is None)",
                });
            }
            (BaseRate::FilteredDifference { .. } | BaseRate::Kalman { .. }, Some(_)) => {
                return Err(ExperimentError::Inapplicable {
                    option: "Sensors::base_rate",
                    reason: "the stabilizer's base rate is estimated (BaseRate is not Measured)",
                });
            }
            _ => {}
        }
        for duration in [timing.step_duration, timing.circle_duration] {
            self.testbed(duration, self.bench.excitation.clone())
                .validate()?;
        }
        Ok(())
    }

    /// The step-pulse experiment (Figs. 8–11): 1 rad pulses on both joints switching every
    /// 1 s, from the horizontal arm, over [`PaperTiming::step_duration`] (the paper's 10 s).
    pub fn step(&self) -> Result<Report, ExperimentError> {
        self.step_with(&self.fuzzy_tracking()?)
    }

    /// [`step`](Self::step) with tracking controllers trained beforehand (to compare
    /// settings on the same controllers).
    pub fn step_with(&self, tracking: &FuzzyTracking<2, 5>) -> Result<Report, ExperimentError> {
        let traj = StepPulse::paper(SVector::zeros());
        let duration = self.bench.timing.step_duration;
        let switches = traj.switch_times(duration);
        self.both_runs(tracking, &traj, duration, |without, with| {
            let peak = base_peak(without, 0);
            vec![
                MetricRow {
                    name: "link-2 steady-state error, 5–8 s (rad)",
                    without: steady_state_error(without, 1, (5.0, 8.0), &switches, 0.5),
                    with: steady_state_error(with, 1, (5.0, 8.0), &switches, 0.5),
                    paper: (1.3e-2, 5.4e-3, 58.5),
                },
                MetricRow {
                    name: "steady-state base displacement, 6.25–7 s (m)",
                    without: base_rms(without, 0, (6.25, 7.0)),
                    with: base_rms(with, 0, (6.25, 7.0)),
                    paper: (1.5e-1, 3.1e-2, 79.8),
                },
                MetricRow {
                    name: "normalized rms base displacement",
                    without: normalized_base_rms(without, 0, peak),
                    with: normalized_base_rms(with, 0, peak),
                    paper: (0.632, 0.382, 40.0),
                },
                MetricRow {
                    name: "link-1 overshoot, largest over the pulses (%)",
                    without: overshoot(without, 0, &switches),
                    with: overshoot(with, 0, &switches),
                    paper: (f64::NAN, f64::NAN, f64::NAN),
                },
            ]
        })
    }

    /// The circle experiment (Fig. 12): joint 1 sweeps 2π in 3 s with joint 2 straight, so
    /// the tip draws a circle of radius `a₁ + a₂` = 30 cm; run for
    /// [`PaperTiming::circle_duration`] (the paper's 4 s).
    pub fn circle(&self) -> Result<Report, ExperimentError> {
        self.circle_with(&self.fuzzy_tracking()?)
    }

    /// [`circle`](Self::circle) with tracking controllers trained beforehand.
    pub fn circle_with(&self, tracking: &FuzzyTracking<2, 5>) -> Result<Report, ExperimentError> {
        let traj = JointSweep {
            start: Vector2::zeros(),
            sweep: std::f64::consts::TAU,
            duration: CIRCLE_TRAVEL,
        };
        let radius = self.plant.table1.a1 + self.plant.table1.a2;
        let travel = (0.0, traj.duration);
        self.both_runs(
            tracking,
            &traj,
            self.bench.timing.circle_duration,
            |without, with| {
                vec![
                    MetricRow {
                        name: "normalized rms tip tracking error",
                        without: normalized_tip_error(without, radius),
                        with: normalized_tip_error(with, radius),
                        paper: (0.447, 0.155, 65.3),
                    },
                    MetricRow {
                        name: "the same over the travel, 0–3 s",
                        without: normalized_tip_error_over(without, radius, travel),
                        with: normalized_tip_error_over(with, radius, travel),
                        paper: (f64::NAN, f64::NAN, f64::NAN),
                    },
                ]
            },
        )
    }

    /// Both runs of `trajectory` from rest at the horizontal arm, for `duration` (s),
    /// without and with the stabilizer, and the report of the metrics `rows` measures on
    /// them (without, with).
    fn both_runs<T: Trajectory<2>>(
        &self,
        tracking: &FuzzyTracking<2, 5>,
        trajectory: &T,
        duration: f64,
        rows: impl FnOnce(&[PaperSample], &[PaperSample]) -> Vec<MetricRow>,
    ) -> Result<Report, ExperimentError> {
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let off = self.run_all(tracking, trajectory, x0, duration, false)?;
        let on = self.run_all(tracking, trajectory, x0, duration, true)?;
        Ok(Report {
            rows: rows(&off.samples, &on.samples),
            without: off.samples,
            with: on.samples,
            truth: rocking_runs(off.truth, on.truth),
            damping: on.damping,
        })
    }
}
