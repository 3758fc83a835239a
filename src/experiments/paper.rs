//! The paper's two experiments on the Table 1 plant (section 6): the step pulse (Figs. 8–11)
//! and the circle (Fig. 12), each run with and without the boundary-layer stabilizer, and
//! the metrics the paper reports beside its own figures.

use super::ExperimentError;
use super::closed_loop::{LoopOptions, Sample, simulate};
use super::metrics::{
    base_peak, base_rms, normalized_base_rms, normalized_tip_error, reduction, steady_state_error,
};
use super::trajectory::{JointSweep, StepPulse, Trajectory};
use crate::control::{AddOnController, CompositeController, Controller, Stabilizer};
use crate::fuzzy::FuzzyTracking;
use crate::fuzzy::anfis::AnfisOptions;
use crate::model::{AppendixA, SeedPaper, State};
use nalgebra::{SVector, Vector2};

/// Which controller structure to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Structure {
    /// The paper's composite controller: eq. (9) with `u = ū + u_f`.
    Composite,
    /// An existing tracking controller that ignores the base, with the stabilizer on top
    /// ([`AddOnController`]).
    AddOn,
}

/// The experimental setting, with defaults that reproduce the paper's (Table 1 plant, 1 kHz
/// control, the paper's trajectories). Its controller choices are the crate's: the fuzzy
/// controllers learn an 8 rad/s PD law (the pulses switch every second, so the joints must
/// settle within it, while the base's 15 rad/s leaves little room above), and the
/// stabilizer adds damping ratio 0.3 with the base rate taken relative to the slow
/// manifold ([`Stabilizer::relative_rate`]); see the README for why.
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
    /// Sampling, integration and measurement.
    pub loop_options: LoopOptions,
}

impl Default for PaperExperiment {
    fn default() -> Self {
        Self {
            plant: SeedPaper::default(),
            payload: 0.0,
            slow_omega: 8.0,
            slow_limit: 60.0,
            anfis_epochs: 50,
            stabilizer: Stabilizer {
                relative_rate: true,
                ..Stabilizer::damping(0.3)
            },
            structure: Structure::Composite,
            loop_options: LoopOptions::default(),
        }
    }
}

/// One metric of the paper, measured with and without the stabilizer.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricRow {
    /// What is measured (and its unit).
    pub name: &'static str,
    /// Without the stabilizer.
    pub without: f64,
    /// With the stabilizer.
    pub with: f64,
    /// The paper's figures: without, with, reduction (%).
    pub paper: (f64, f64, f64),
}

impl MetricRow {
    /// `1 − with/without` in percent.
    pub fn reduction(&self) -> f64 {
        reduction(self.without, self.with)
    }
}

/// Both runs of an experiment and its metrics.
#[derive(Debug, Clone)]
pub struct Report {
    /// The run without the stabilizer.
    pub without: Vec<Sample<2, 1>>,
    /// The run with it.
    pub with: Vec<Sample<2, 1>>,
    /// The metrics.
    pub rows: Vec<MetricRow>,
}

impl Report {
    /// The metrics as a plain-text table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<46} {:>11} {:>11} {:>8}   {:>21}\n",
            "metric", "without", "with", "reduct.", "paper (w/o → with, %)"
        );
        for r in &self.rows {
            s += &format!(
                "{:<46} {:>11.3e} {:>11.3e} {:>7.1}%   {:.3e} → {:.3e}, {:.1}%\n",
                r.name,
                r.without,
                r.with,
                r.reduction(),
                r.paper.0,
                r.paper.1,
                r.paper.2
            );
        }
        s
    }
}

impl PaperExperiment {
    /// The plant being simulated, in the closed form of Appendix A (the same dynamics as
    /// [`SeedPaper::build`]'s general chain, about three times cheaper to evaluate).
    pub fn build_plant(&self) -> Result<AppendixA, ExperimentError> {
        Ok(self.plant.closed_form()?)
    }

    /// The controller's model of the plant (with the payload mismatch), in closed form too.
    pub fn build_model(&self) -> Result<AppendixA, ExperimentError> {
        Ok(SeedPaper {
            m2: self.plant.m2 * (1.0 + self.payload),
            ..self.plant
        }
        .closed_form()?)
    }

    /// The two fuzzy tracking controllers (FLC₁, FLC₂, 25 rules each), trained by ANFIS on
    /// the saturated PD surface `ū = sat(ω² e + 2ω ė)` over `|e| ≤ 1.5 rad`, `|ė| ≤ 6 rad/s`.
    pub fn fuzzy_tracking(&self) -> Result<FuzzyTracking<2, 5>, ExperimentError> {
        let (w, lim) = (self.slow_omega, self.slow_limit);
        let law = |_: usize, e: f64, ed: f64| (w * w * e + 2.0 * w * ed).clamp(-lim, lim);
        let options = AnfisOptions {
            epochs: self.anfis_epochs,
            ..AnfisOptions::default()
        };
        let (ctrl, _) = FuzzyTracking::train_from_law(law, [1.5; 2], [6.0; 2], 21, &options)?;
        Ok(ctrl)
    }

    /// Run one trajectory with or without the stabilizer.
    pub fn run<T: Trajectory<2>>(
        &self,
        tracking: &FuzzyTracking<2, 5>,
        trajectory: &T,
        x0: State<2, 1>,
        duration: f64,
        stabilized: bool,
    ) -> Result<Vec<Sample<2, 1>>, ExperimentError> {
        let plant = self.build_plant()?;
        let model = self.build_model()?;
        let stabilizer = if stabilized {
            self.stabilizer
        } else {
            Stabilizer::off()
        };
        let options = LoopOptions {
            duration,
            ..self.loop_options
        };
        let run = |c: &dyn Controller<2, 1>| simulate(&plant, c, trajectory, x0, &options);
        Ok(match self.structure {
            Structure::Composite => run(&CompositeController::new(&model, tracking, stabilizer))?,
            Structure::AddOn => run(&AddOnController {
                model: &model,
                tracking,
                stabilizer,
            })?,
        })
    }

    /// The step-pulse experiment (Figs. 8–11): 1 rad pulses on both joints switching every
    /// 1 s over 10 s, from the horizontal arm.
    pub fn step(&self) -> Result<Report, ExperimentError> {
        let tracking = self.fuzzy_tracking()?;
        let traj = StepPulse::paper(SVector::zeros());
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let without = self.run(&tracking, &traj, x0, 10.0, false)?;
        let with = self.run(&tracking, &traj, x0, 10.0, true)?;
        let switches = traj.switch_times(10.0);
        let peak = base_peak(&without, 0);
        let rows = vec![
            MetricRow {
                name: "link-2 steady-state error, 5–8 s (rad)",
                without: steady_state_error(&without, 1, (5.0, 8.0), &switches, 0.5),
                with: steady_state_error(&with, 1, (5.0, 8.0), &switches, 0.5),
                paper: (1.3e-2, 5.4e-3, 58.5),
            },
            MetricRow {
                name: "steady-state base displacement, 6.25–7 s (m)",
                without: base_rms(&without, 0, (6.25, 7.0)),
                with: base_rms(&with, 0, (6.25, 7.0)),
                paper: (1.5e-1, 3.1e-2, 79.8),
            },
            MetricRow {
                name: "normalized rms base displacement",
                without: normalized_base_rms(&without, 0, peak),
                with: normalized_base_rms(&with, 0, peak),
                paper: (0.632, 0.382, 40.0),
            },
        ];
        Ok(Report {
            without,
            with,
            rows,
        })
    }

    /// The circle experiment (Fig. 12): joint 1 sweeps 2π in 3 s with joint 2 straight, so
    /// the tip draws a circle of radius `a₁ + a₂` = 30 cm; run for 4 s.
    pub fn circle(&self) -> Result<Report, ExperimentError> {
        let tracking = self.fuzzy_tracking()?;
        let traj = JointSweep {
            start: Vector2::zeros(),
            sweep: std::f64::consts::TAU,
            duration: 3.0,
        };
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let without = self.run(&tracking, &traj, x0, 4.0, false)?;
        let with = self.run(&tracking, &traj, x0, 4.0, true)?;
        let radius = self.plant.a1 + self.plant.a2;
        let rows = vec![MetricRow {
            name: "normalized rms tip tracking error",
            without: normalized_tip_error(&without, radius),
            with: normalized_tip_error(&with, radius),
            paper: (0.447, 0.155, 65.3),
        }];
        Ok(Report {
            without,
            with,
            rows,
        })
    }
}
