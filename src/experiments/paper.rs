//! The paper's two experiments on the Table 1 plant (section 6): the step pulse (Figs. 8–11)
//! and the circle (Fig. 12), each run with and without the boundary-layer stabilizer, and
//! the metrics the paper reports beside its own figures.

use super::ExperimentError;
use super::metrics::{
    base_peak, base_rms, normalized_base_rms, normalized_tip_error, normalized_tip_error_over,
    overshoot, reduction, steady_state_error,
};
use crate::control::{
    AddOnController, CompositeController, ControlOutput, Controller, Estimated, FilteredDifference,
    KalmanOptions, Stabilizer, SteadyStateKalman,
};
use crate::error::{ParameterError, check};
use crate::fuzzy::FuzzyTracking;
use crate::fuzzy::anfis::AnfisOptions;
use crate::model::{
    AppendixA, BaseJoint, BaseManipulator, BaseOrigin, Link, PlanarArmOnBase, PlanarBase,
    SeedPaper, State, TipPosition,
};
use crate::reference::Trajectory;
use crate::reference::{JointSweep, StepPulse};
use crate::sim::{
    Actuators, CarriedTrigRk4, Excitation, LoopOptions, PlantStepper, Rk4Stepper, Sample, Seen,
    Sensors, Testbed, simulate,
};
use nalgebra::{Matrix2, SVector, Vector2};

/// A sample of the paper's runs: the composite or add-on controller's diagnostics kept.
pub type PaperSample = Sample<2, 1, ControlOutput<2, 1>>;

/// Which controller structure to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Structure {
    /// The paper's composite controller: eq. (9) with `u = ū + u_f`.
    Composite,
    /// An existing tracking controller that ignores the base, with the stabilizer on top
    /// ([`AddOnController`]).
    AddOn,
}

/// Joint friction in the truth plant (the same on both joints): viscous plus smooth
/// Coulomb, `F_v q̇ + F_c tanh(k q̇)` ([`Link::with_friction`]). The controller's model has
/// none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFriction {
    /// Viscous coefficient `F_v` (N m s/rad).
    pub viscous: f64,
    /// Coulomb level `F_c` (N m).
    pub coulomb: f64,
    /// Sharpness `k` of the smooth sign (s/rad).
    pub sharpness: f64,
}

/// An unmodelled rocking of the base in the truth plant: besides translating, the base
/// rotates about a pivot below the shoulder on a rotational spring, so the truth plant
/// has two base DOF (translation, rocking) while the controller models the translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rocking {
    /// The rocking mode's frequency with the arm hanging (Hz); the spring is sized for it.
    pub frequency: f64,
    /// Depth of the pivot below the shoulder (m).
    pub pivot_depth: f64,
    /// The base's own rotational inertia about the pivot (kg m²).
    pub inertia: f64,
    /// Damping ratio of the rocking mode.
    pub damping_ratio: f64,
}

impl Default for Rocking {
    fn default() -> Self {
        Self {
            frequency: 4.0,
            pivot_depth: 0.1,
            inertia: 0.02,
            damping_ratio: 0.02,
        }
    }
}

/// Where the stabilizer's base rate comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaseRate {
    /// The loop's base rate sensor ([`Sensors::base_rate`] must be set).
    Measured,
    /// The base displacement sensor's filtered difference ([`FilteredDifference`]),
    /// cutoff in rad/s.
    FilteredDifference {
        /// Cutoff (rad/s).
        cutoff: f64,
    },
    /// A steady-state Kalman filter on the controller's base model
    /// ([`SteadyStateKalman`]), designed for the displacement sensor's noise (at least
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
            stabilizer: Stabilizer {
                relative_rate: true,
                ..Stabilizer::paper_damping(0.3)
            },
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

/// One metric of the paper, measured with and without the stabilizer.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricRow {
    /// What is measured (and its unit).
    pub name: &'static str,
    /// Without the stabilizer.
    pub without: f64,
    /// With the stabilizer.
    pub with: f64,
    /// The paper's figures: without, with, reduction (%); NaN where the paper gives none.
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
    pub without: Vec<PaperSample>,
    /// The run with it.
    pub with: Vec<PaperSample>,
    /// The metrics.
    pub rows: Vec<MetricRow>,
    /// Both runs with every DOF of the truth plant, where it has more base DOF than the
    /// controller's model (the unmodelled rocking): the runs above hold its translation.
    pub truth: Option<RockingRuns>,
}

/// A sample of the rocking truth plant: the translation and the rocking angle.
pub type RockingSample = Sample<2, 2, ControlOutput<2, 1>>;

/// Both runs on the rocking truth plant, every base DOF kept.
#[derive(Debug, Clone)]
pub struct RockingRuns {
    /// The run without the stabilizer.
    pub without: Vec<RockingSample>,
    /// The run with it.
    pub with: Vec<RockingSample>,
}

/// One run: its samples as the controller's model has them, and on a truth plant with more
/// base DOF, all of them.
type Run = (Vec<PaperSample>, Option<Vec<RockingSample>>);

impl Report {
    /// The metrics as a plain-text table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<46} {:>11} {:>11} {:>8}   {:>21}\n",
            "metric", "without", "with", "reduct.", "paper (w/o → with, %)"
        );
        // A metric that is not defined (a 0/0: a run with none of the quantity) prints as
        // a dash with the reason below the table, never as NaN.
        let value = |v: f64| {
            if v.is_finite() {
                format!("{v:>11.3e}")
            } else {
                format!("{:>11}", "—")
            }
        };
        let mut undefined = false;
        for r in &self.rows {
            let paper = if r.paper.0.is_nan() {
                "—".to_string()
            } else {
                format!("{:.3e} → {:.3e}, {:.1}%", r.paper.0, r.paper.1, r.paper.2)
            };
            let reduction = r.reduction();
            let reduction = if reduction.is_finite() {
                format!("{reduction:>7.1}%")
            } else {
                format!("{:>8}", "—")
            };
            undefined |= !(r.without.is_finite() && r.with.is_finite()) || reduction.ends_with('—');
            s += &format!(
                "{:<46} {} {} {reduction}   {paper}\n",
                r.name,
                value(r.without),
                value(r.with),
            );
        }
        if undefined {
            s += "—: not defined, a 0/0 (the run without the stabilizer has none of the quantity to \
                  compare with or normalize by)\n";
        }
        s
    }
}

impl PaperExperiment {
    /// The test-bed preset: 10 ms actuator lag on both joints plus a one-sample
    /// computation delay, joint friction (0.002 N m s/rad viscous, 0.005 N m Coulomb: 3% of
    /// link 2's largest gravity torque), the
    /// base rate estimated by the filtered difference (60 rad/s) of a base displacement
    /// sensor with 0.1 mm noise (no rate sensor), and 4096-count encoders. Either
    /// structure.
    pub fn with_testbed(self) -> Self {
        Self {
            actuators: Actuators {
                lag: SVector::repeat(0.01),
                delay: 1,
                ..self.actuators
            },
            friction: Some(JointFriction {
                viscous: 0.002,
                coulomb: 0.005,
                sharpness: 100.0,
            }),
            sensors: Sensors {
                base_noise: 1e-4,
                base_rate: None,
                encoder_resolution: Some(std::f64::consts::TAU / 4096.0),
                ..self.sensors
            },
            base_rate: BaseRate::FilteredDifference { cutoff: 60.0 },
            ..self
        }
    }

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

    /// The loop's options with `timing` and `excitation` on a base of `P` DOF.
    fn testbed<const P: usize>(
        &self,
        timing: LoopOptions,
        excitation: Excitation<P>,
    ) -> Testbed<2, P> {
        Testbed {
            timing,
            excitation,
            actuators: self.actuators,
            sensors: self.sensors,
        }
    }

    /// Which truth plant and stepper the runs simulate.
    pub fn truth_description(&self) -> &'static str {
        match (self.rocking, self.friction) {
            (Some(_), _) => {
                "general planar chain, base translating and rocking (2 base DOF), classical RK4"
            }
            (None, Some(_)) => {
                "closed form of Appendix A with joint friction, carried-trigonometry RK4"
            }
            (None, None) => "closed form of Appendix A, carried-trigonometry RK4",
        }
    }

    /// The truth plant's links: Table 1's point masses with the configured friction.
    fn truth_links(&self) -> Result<[Link; 2], ExperimentError> {
        Ok(*self.truth_paper().build()?.links())
    }

    /// The truth plant's parameters: Table 1 with the configured joint friction.
    pub fn truth_paper(&self) -> SeedPaper {
        let friction = self
            .friction
            .map_or(self.plant.friction, |f| (f.viscous, f.coulomb, f.sharpness));
        SeedPaper {
            friction,
            ..self.plant
        }
    }

    /// The truth plant with the base's unmodelled rocking: the translation of Table 1,
    /// then a rotation about a pivot `pivot_depth` below the shoulder, its spring sized so
    /// that the rocking mode (arm hanging, translation held) has the given frequency.
    pub fn rocking_plant(&self, r: &Rocking) -> Result<PlanarArmOnBase<2, 2>, ExperimentError> {
        let p = &self.plant;
        let pivot = Vector2::new(0.0, -r.pivot_depth);
        let links = self.truth_links()?;
        let probe = |stiffness: Matrix2<f64>, damping: Matrix2<f64>| {
            let base = PlanarBase {
                joints: [
                    BaseJoint::Translation {
                        direction: Vector2::new(0.0, 1.0),
                    },
                    BaseJoint::Rotation { pivot },
                ],
                inertia: Matrix2::new(p.mb, 0.0, 0.0, r.inertia),
                damping,
                stiffness,
                own_weight: SVector::<f64, 2>::new(p.mb * p.g, 0.0),
                mount: Vector2::zeros(),
            };
            PlanarArmOnBase::new(links, base, Vector2::new(0.0, -p.g))
        };
        let kb = p.kb;
        let cb = p.base_damping();
        // The rocking inertia with the arm hanging (the arm's share included).
        let unit = probe(Matrix2::new(kb, 0.0, 0.0, 1.0), Matrix2::zeros())?;
        let inertia = unit
            .mass_blocks(&SeedPaper::hanging(), &SVector::zeros())
            .m_bb[(1, 1)];
        let w = std::f64::consts::TAU * r.frequency;
        let k_rock = w * w * inertia;
        let c_rock = 2.0 * r.damping_ratio * w * inertia;
        let plant = probe(
            Matrix2::new(kb, 0.0, 0.0, k_rock),
            Matrix2::new(cb, 0.0, 0.0, c_rock),
        )?
        .with_origin(BaseOrigin::StaticEquilibrium {
            q: SeedPaper::hanging(),
        })?;
        Ok(plant)
    }

    /// Run one trajectory with or without the stabilizer, on the truth plant the options
    /// describe, with the controller on its own (closed-form) model.
    pub fn run<T: Trajectory<2>>(
        &self,
        tracking: &FuzzyTracking<2, 5>,
        trajectory: &T,
        x0: State<2, 1>,
        duration: f64,
        stabilized: bool,
    ) -> Result<Vec<PaperSample>, ExperimentError> {
        Ok(self
            .run_all(tracking, trajectory, x0, duration, stabilized)?
            .0)
    }

    /// [`run`](Self::run), and the samples with every truth DOF where the truth plant has
    /// more base DOF than the model.
    fn run_all<T: Trajectory<2>>(
        &self,
        tracking: &FuzzyTracking<2, 5>,
        trajectory: &T,
        x0: State<2, 1>,
        duration: f64,
        stabilized: bool,
    ) -> Result<Run, ExperimentError> {
        self.validate()?;
        let model = self.build_model()?;
        let stabilizer = if stabilized {
            self.stabilizer
        } else {
            Stabilizer::off()
        };
        match self.structure {
            Structure::Composite => self.run_with(
                CompositeController::new(&model, tracking, stabilizer),
                trajectory,
                x0,
                duration,
            ),
            Structure::AddOn => self.run_with(
                AddOnController::new(&model, tracking, stabilizer),
                trajectory,
                x0,
                duration,
            ),
        }
    }

    /// The Kalman filter of [`BaseRate::Kalman`] on the controller's model.
    pub fn kalman(
        &self,
        process_noise: f64,
    ) -> Result<SteadyStateKalman<AppendixA, 2, 1>, ExperimentError> {
        let options = KalmanOptions {
            sample_time: 1.0 / self.timing.sample_rate,
            measurement_noise: self.sensors.base_noise.max(1e-6),
            process_noise,
        };
        SteadyStateKalman::new(self.build_model()?, &SeedPaper::hanging(), &options)
            .map_err(ExperimentError::Estimator)
    }

    /// The controller fed by the configured base-rate source.
    fn run_with<C: Controller<2, 1, Diagnostics = ControlOutput<2, 1>>, T: Trajectory<2>>(
        &self,
        controller: C,
        trajectory: &T,
        x0: State<2, 1>,
        duration: f64,
    ) -> Result<Run, ExperimentError> {
        match self.base_rate {
            BaseRate::Measured => self.on_truth(controller, trajectory, x0, duration),
            BaseRate::FilteredDifference { cutoff } => {
                let estimator = FilteredDifference::new(cutoff)?;
                self.on_truth(
                    Estimated::new(controller, estimator),
                    trajectory,
                    x0,
                    duration,
                )
            }
            BaseRate::Kalman { process_noise } => self.on_truth(
                Estimated::new(controller, self.kalman(process_noise)?),
                trajectory,
                x0,
                duration,
            ),
        }
    }

    /// The loop on the configured truth plant; samples of a rocking truth plant are
    /// reported with its translation as `x_b`.
    fn on_truth<C: Controller<2, 1, Diagnostics = ControlOutput<2, 1>>, T: Trajectory<2>>(
        &self,
        mut controller: C,
        trajectory: &T,
        x0: State<2, 1>,
        duration: f64,
    ) -> Result<Run, ExperimentError> {
        let timing = LoopOptions {
            duration,
            ..self.timing
        };
        if let Some(r) = &self.rocking {
            let truth = self.rocking_plant(r)?;
            let x0 = State {
                q: x0.q,
                xb: SVector::<f64, 2>::new(x0.xb[0], 0.0),
                qd: x0.qd,
                xbd: SVector::<f64, 2>::new(x0.xbd[0], 0.0),
            };
            let run = loop_on(
                &truth,
                Rk4Stepper,
                &mut controller,
                trajectory,
                x0,
                &self.testbed(timing, self.excitation.embed()),
            )?;
            return Ok((run.iter().map(translation_only).collect(), Some(run)));
        }
        let testbed = self.testbed(timing, self.excitation.clone());
        let truth = self.truth_paper().closed_form()?;
        let run = loop_on(
            &truth,
            CarriedTrigRk4::new(),
            &mut controller,
            trajectory,
            x0,
            &testbed,
        )?;
        Ok((run, None))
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
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let (without, truth_without) = self.run_all(tracking, &traj, x0, 10.0, false)?;
        let (with, truth_with) = self.run_all(tracking, &traj, x0, 10.0, true)?;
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
            MetricRow {
                name: "link-1 overshoot, largest over the pulses (%)",
                without: overshoot(&without, 0, &switches),
                with: overshoot(&with, 0, &switches),
                paper: (f64::NAN, f64::NAN, f64::NAN),
            },
        ];
        Ok(Report {
            without,
            with,
            rows,
            truth: rocking_runs(truth_without, truth_with),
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
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let (without, truth_without) = self.run_all(tracking, &traj, x0, 4.0, false)?;
        let (with, truth_with) = self.run_all(tracking, &traj, x0, 4.0, true)?;
        let radius = self.plant.a1 + self.plant.a2;
        let travel = (0.0, traj.duration);
        let rows = vec![
            MetricRow {
                name: "normalized rms tip tracking error",
                without: normalized_tip_error(&without, radius),
                with: normalized_tip_error(&with, radius),
                paper: (0.447, 0.155, 65.3),
            },
            MetricRow {
                name: "the same over the travel, 0–3 s",
                without: normalized_tip_error_over(&without, radius, travel),
                with: normalized_tip_error_over(&with, radius, travel),
                paper: (f64::NAN, f64::NAN, f64::NAN),
            },
        ];
        Ok(Report {
            without,
            with,
            rows,
            truth: rocking_runs(truth_without, truth_with),
        })
    }
}

/// [`simulate`] with the experiment's error type.
fn loop_on<M, S, C, T, const P: usize>(
    truth: &M,
    mut stepper: S,
    controller: &mut C,
    trajectory: &T,
    x0: State<2, P>,
    testbed: &Testbed<2, P>,
) -> Result<Vec<Sample<2, P, C::Diagnostics>>, ExperimentError>
where
    M: BaseManipulator<2, P> + TipPosition<2, P>,
    S: PlantStepper<M, 2, P>,
    C: Controller<2, 1>,
    T: Trajectory<2>,
{
    Ok(simulate(
        truth,
        &mut stepper,
        controller,
        trajectory,
        x0,
        testbed,
    )?)
}

/// Both runs on the rocking truth plant, where there is one.
fn rocking_runs(
    without: Option<Vec<RockingSample>>,
    with: Option<Vec<RockingSample>>,
) -> Option<RockingRuns> {
    Some(RockingRuns {
        without: without?,
        with: with?,
    })
}

/// A sample of a 2-DOF-base run with only its translation.
fn translation_only<D: Copy>(s: &Sample<2, 2, D>) -> Sample<2, 1, D> {
    let one = |v: &SVector<f64, 2>| SVector::<f64, 1>::new(v[0]);
    Sample {
        t: s.t,
        state: State {
            q: s.state.q,
            xb: one(&s.state.xb),
            qd: s.state.qd,
            xbd: one(&s.state.xbd),
        },
        q_d: s.q_d,
        tau_command: s.tau_command,
        tau: s.tau,
        diagnostics: s.diagnostics,
        f_d: one(&s.f_d),
        tip: s.tip,
        tip_d: s.tip_d,
        seen: Seen {
            q: s.seen.q,
            qd: s.seen.qd,
            xb: one(&s.seen.xb),
            xbd: one(&s.seen.xbd),
        },
    }
}
