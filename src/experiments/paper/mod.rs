//! The paper's two experiments on the Table 1 plant (section 6): the step pulse (Figs. 8–11)
//! and the circle (Fig. 12), each run with and without the boundary-layer stabilizer, and
//! the metrics the paper reports beside its own figures.

mod bench;
mod design;
mod plant;
mod report;

pub use plant::JointFriction;
pub use report::{MetricRow, Report, RockingRuns, RockingSample};

use report::rocking_runs;

use crate::control::{ControlOutput, FastGain, Stabilizer};
use crate::error::{ParameterError, check};
use crate::experiments::ExperimentError;
use crate::experiments::metrics::{
    base_peak, base_rms, normalized_base_rms, normalized_tip_error, normalized_tip_error_over,
    overshoot, steady_state_error,
};
use crate::fuzzy::FuzzyTracking;
use crate::model::{SeedPaper, State};
use crate::presets::Rocking;
use crate::reference::Trajectory;
use crate::reference::{JointSweep, StepPulse};
use crate::sim::{Actuators, Excitation, LoopOptions, Sample, Sensors};
use nalgebra::{SVector, Vector2};

/// A sample of the paper's runs: the composite or add-on controller's diagnostics kept.
pub type PaperSample = Sample<2, 1, ControlOutput<2, 1>>;

/// Which controller structure to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Structure {
    /// The paper's composite controller: eq. (9) with `u = ū + u_f`.
    Composite,
    /// An existing tracking controller that ignores the base, with the stabilizer on top
    /// ([`AddOnController`](crate::control::AddOnController)).
    AddOn,
}

/// Where the stabilizer's base rate comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaseRate {
    /// The loop's base rate sensor ([`Sensors::base_rate`] must be set).
    Measured,
    /// The base displacement sensor's filtered difference ([`FilteredDifference`](crate::control::FilteredDifference)),
    /// cutoff in rad/s.
    FilteredDifference {
        /// Cutoff (rad/s).
        cutoff: f64,
    },
    /// A steady-state Kalman filter on the controller's base model
    /// ([`SteadyStateKalman`](crate::control::SteadyStateKalman)), designed for the displacement sensor's noise (at least
    /// 1 µm) and this unknown base acceleration (m/s²).
    Kalman {
        /// Standard deviation of the unknown base acceleration (m/s²).
        process_noise: f64,
    },
}

/// The experimental setting, with defaults that reproduce the paper's (Table 1 plant, 1 kHz
/// control, the paper's trajectories). Its controller choices are the crate's: the fuzzy
/// controllers learn an 8 rad/s PD law (the pulses switch every second, so the joints must
/// settle within it, while the base's 15 rad/s leaves little room above), and the
/// stabilizer adds damping ratio 0.3 with the base rate taken relative to the slow
/// manifold ([`Stabilizer::with_relative_rate`]); see the README for why.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperExperiment {
    /// The plant (Table 1).
    pub plant: SeedPaper,
    /// Controller-model mismatch: the controller believes `m₂` is `(1 + payload) m₂`.
    pub payload: f64,
    /// Bandwidth (rad/s) of the saturated PD law the fuzzy controllers are trained on.
    pub slow_omega: f64,
    /// Saturation (rad/s²) of that law.
    pub slow_limit: f64,
    /// ANFIS epochs for each joint's controller.
    pub anfis_epochs: usize,
    /// The stabilizer of the stabilized runs.
    pub stabilizer: Stabilizer<2, 1>,
    /// Controller structure.
    pub structure: Structure,
    /// Sampling and integration (the duration is the experiment's own).
    pub timing: LoopOptions,
    /// Base excitation on the translation (N).
    pub excitation: Excitation<1>,
    /// The actuators.
    pub actuators: Actuators<2>,
    /// The sensors.
    pub sensors: Sensors,
    /// Where the stabilizer's base rate comes from.
    pub base_rate: BaseRate,
    /// Joint friction in the truth plant (the controller's model has none).
    pub friction: Option<JointFriction>,
    /// An unmodelled rocking DOF in the truth plant (then simulated as the general chain).
    pub rocking: Option<Rocking>,
}

impl Default for PaperExperiment {
    fn default() -> Self {
        Self {
            plant: SeedPaper::default(),
            payload: 0.0,
            slow_omega: 8.0,
            slow_limit: 60.0,
            anfis_epochs: 50,
            // The paper's law with the relative rate (not the safe variant's joint-motion
            // budget): the paper's experiments as configured (issue 23).
            stabilizer: Stabilizer::paper_law(FastGain::Damping { zeta: 0.3 })
                .with_relative_rate(true),
            structure: Structure::Composite,
            timing: LoopOptions::default(),
            excitation: Excitation::None,
            actuators: Actuators::default(),
            sensors: Sensors::default(),
            base_rate: BaseRate::Measured,
            friction: None,
            rocking: None,
        }
    }
}

impl PaperExperiment {
    /// Check every option that the loop does not check itself (typed error naming it).
    pub fn validate(&self) -> Result<(), ExperimentError> {
        check::finite("PaperExperiment::payload", self.payload)?;
        if self.payload <= -1.0 {
            return Err(ParameterError {
                name: "PaperExperiment::payload",
                value: self.payload,
                expected: "above -1 (a positive mass)",
            }
            .into());
        }
        check::positive("PaperExperiment::slow_omega (rad/s)", self.slow_omega)?;
        check::positive("PaperExperiment::slow_limit (rad/s²)", self.slow_limit)?;
        match self.base_rate {
            BaseRate::Measured => {}
            BaseRate::FilteredDifference { cutoff } => {
                check::positive("BaseRate::FilteredDifference cutoff (rad/s)", cutoff)?;
            }
            BaseRate::Kalman { process_noise } => {
                check::positive("BaseRate::Kalman process_noise (m/s²)", process_noise)?;
            }
        }
        if let Some(f) = self.friction {
            check::non_negative("JointFriction::viscous (N m s/rad)", f.viscous)?;
            check::non_negative("JointFriction::coulomb (N m)", f.coulomb)?;
            check::positive("JointFriction::sharpness (s/rad)", f.sharpness)?;
        }
        if let Some(r) = self.rocking {
            check::positive("Rocking::frequency (Hz)", r.frequency)?;
            check::non_negative("Rocking::pivot_depth (m)", r.pivot_depth)?;
            check::positive("Rocking::inertia (kg m²)", r.inertia)?;
            check::non_negative("Rocking::damping_ratio", r.damping_ratio)?;
        }
        self.testbed(self.timing, self.excitation.clone())
            .validate()?;
        Ok(())
    }

    /// The step-pulse experiment (Figs. 8–11): 1 rad pulses on both joints switching every
    /// 1 s over 10 s, from the horizontal arm.
    pub fn step(&self) -> Result<Report, ExperimentError> {
        self.step_with(&self.fuzzy_tracking()?)
    }

    /// [`step`](Self::step) with tracking controllers trained beforehand (to compare
    /// settings on the same controllers).
    pub fn step_with(&self, tracking: &FuzzyTracking<2, 5>) -> Result<Report, ExperimentError> {
        let traj = StepPulse::paper(SVector::zeros());
        let switches = traj.switch_times(10.0);
        self.both_runs(tracking, &traj, 10.0, |without, with| {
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
    /// the tip draws a circle of radius `a₁ + a₂` = 30 cm; run for 4 s.
    pub fn circle(&self) -> Result<Report, ExperimentError> {
        self.circle_with(&self.fuzzy_tracking()?)
    }

    /// [`circle`](Self::circle) with tracking controllers trained beforehand.
    pub fn circle_with(&self, tracking: &FuzzyTracking<2, 5>) -> Result<Report, ExperimentError> {
        let traj = JointSweep {
            start: Vector2::zeros(),
            sweep: std::f64::consts::TAU,
            duration: 3.0,
        };
        let radius = self.plant.a1 + self.plant.a2;
        let travel = (0.0, traj.duration);
        self.both_runs(tracking, &traj, 4.0, |without, with| {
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
        })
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
