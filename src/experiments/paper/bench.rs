//! The bench part of the setting (timing, excitation, actuators, sensors), and the loop on
//! the truth plant.

use super::plant::JointFriction;
use super::report::RockingSample;
use super::{BaseRate, PaperExperiment, PaperSample, Structure};
use crate::control::{
    AddOnController, CompositeController, ControlOutput, Controller, DampingReport, Estimated,
    FilteredDifference, Stabilizer,
};
use crate::error::{ParameterError, check};
use crate::experiments::ExperimentError;
use crate::fuzzy::FuzzyTracking;
use crate::model::{BaseManipulator, State, TipPosition};
use crate::reference::Trajectory;
use crate::sim::{
    Actuators, CarriedTrigRk4, Excitation, LoopOptions, PlantStepper, Rk4Stepper, Sample, Seen,
    Sensors, Testbed, simulate,
};
use nalgebra::SVector;

/// Sampling, integration and the length of each experiment's runs. The defaults are the
/// paper's: 1 kHz control, a 0.1 ms plant step, the step pulse over 10 s and the circle
/// over 4 s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTiming {
    /// Controller sample rate (Hz).
    pub sample_rate: f64,
    /// Largest plant integration step (s).
    pub plant_step: f64,
    /// Length of the step-pulse runs (s); at least 8 s, where the step's metrics windows
    /// end.
    pub step_duration: f64,
    /// Length of the circle runs (s); at least 3 s, the sweep's own length.
    pub circle_duration: f64,
}

/// Where the step experiment's metric windows end (s): its runs must reach it.
const STEP_WINDOWS_END: f64 = 8.0;

/// How long the circle's sweep takes (s): its runs must cover it.
pub(super) const CIRCLE_TRAVEL: f64 = 3.0;

impl Default for PaperTiming {
    fn default() -> Self {
        let timing = LoopOptions::default();
        Self {
            sample_rate: timing.sample_rate,
            plant_step: timing.plant_step,
            step_duration: 10.0,
            circle_duration: 4.0,
        }
    }
}

impl PaperTiming {
    /// The loop's options for a run of `duration` (s).
    pub fn loop_options(&self, duration: f64) -> LoopOptions {
        LoopOptions {
            sample_rate: self.sample_rate,
            plant_step: self.plant_step,
            duration,
        }
    }

    /// Check both durations against what their experiments measure (the sample rate and
    /// the step are the loop's to check).
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let at_least = |name, value: f64, least: f64, expected| -> Result<(), ParameterError> {
            check::finite(name, value)?;
            if value < least {
                return Err(ParameterError {
                    name,
                    value,
                    expected,
                });
            }
            Ok(())
        };
        at_least(
            "PaperTiming::step_duration (s)",
            self.step_duration,
            STEP_WINDOWS_END,
            "at least 8 s, where the step's metrics windows end",
        )?;
        at_least(
            "PaperTiming::circle_duration (s)",
            self.circle_duration,
            CIRCLE_TRAVEL,
            "at least 3 s, the sweep's length",
        )?;
        Ok(())
    }
}

/// The bench the runs use: the loop's timing, the base excitation, the actuators and the
/// sensors. The default is the paper's ideal bench (perfect actuators and sensors, a rate
/// sensor on the base, no excitation).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PaperBench {
    /// Sampling, integration and the runs' lengths.
    pub timing: PaperTiming,
    /// Base excitation on the translation (N).
    pub excitation: Excitation<1>,
    /// The actuators.
    pub actuators: Actuators<2>,
    /// The sensors.
    pub sensors: Sensors,
}

/// One run: its samples as the controller's model has them, on a truth plant with more
/// base DOF all of them, and the damping its controller reported.
pub(super) struct Run {
    pub samples: Vec<PaperSample>,
    pub truth: Option<Vec<RockingSample>>,
    pub damping: Option<DampingReport>,
}

impl PaperExperiment {
    /// The test-bed preset: 10 ms actuator lag on both joints plus a one-sample
    /// computation delay, joint friction (0.002 N m s/rad viscous, 0.005 N m Coulomb: 3% of
    /// link 2's largest gravity torque), the
    /// base rate estimated by the filtered difference (60 rad/s) of a base displacement
    /// sensor with 0.1 mm noise (no rate sensor), and 4096-count encoders. Either
    /// structure.
    pub fn with_testbed(mut self) -> Self {
        let bench = &mut self.bench;
        bench.actuators = Actuators {
            lag: SVector::repeat(0.01),
            delay: 1,
            ..bench.actuators
        };
        bench.sensors = Sensors {
            base_noise: 1e-4,
            base_rate: None,
            encoder_resolution: Some(std::f64::consts::TAU / 4096.0),
            ..bench.sensors
        };
        self.plant.friction = Some(JointFriction {
            viscous: 0.002,
            coulomb: 0.005,
            sharpness: 100.0,
        });
        self.design.base_rate = BaseRate::FilteredDifference { cutoff: 60.0 };
        self
    }

    /// The loop's options for a run of `duration` (s), `excitation` on a base of `P` DOF.
    pub(super) fn testbed<const P: usize>(
        &self,
        duration: f64,
        excitation: Excitation<P>,
    ) -> Testbed<2, P> {
        Testbed {
            timing: self.bench.timing.loop_options(duration),
            excitation,
            actuators: self.bench.actuators,
            sensors: self.bench.sensors,
        }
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
            .samples)
    }

    /// [`run`](Self::run), and the samples with every truth DOF where the truth plant has
    /// more base DOF than the model.
    pub(super) fn run_all<T: Trajectory<2>>(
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
            self.design.stabilizer
        } else {
            Stabilizer::off()
        };
        match self.design.structure {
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

    /// The controller fed by the configured base-rate source.
    pub(super) fn run_with<
        C: Controller<2, 1, Diagnostics = ControlOutput<2, 1>>,
        T: Trajectory<2>,
    >(
        &self,
        controller: C,
        trajectory: &T,
        x0: State<2, 1>,
        duration: f64,
    ) -> Result<Run, ExperimentError> {
        match self.design.base_rate {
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
    pub(super) fn on_truth<
        C: Controller<2, 1, Diagnostics = ControlOutput<2, 1>>,
        T: Trajectory<2>,
    >(
        &self,
        mut controller: C,
        trajectory: &T,
        x0: State<2, 1>,
        duration: f64,
    ) -> Result<Run, ExperimentError> {
        if let Some(r) = &self.plant.rocking {
            let truth = r.plant(&self.truth_paper())?;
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
                &self.testbed(duration, self.bench.excitation.embed()),
            )?;
            return Ok(Run {
                samples: run.iter().map(translation_only).collect(),
                truth: Some(run),
                damping: controller.damping_report(),
            });
        }
        let testbed = self.testbed(duration, self.bench.excitation.clone());
        let truth = self.truth_paper().closed_form()?;
        let run = loop_on(
            &truth,
            CarriedTrigRk4::new(),
            &mut controller,
            trajectory,
            x0,
            &testbed,
        )?;
        Ok(Run {
            samples: run,
            truth: None,
            damping: controller.damping_report(),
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
