//! The runs on the test bed: its options, the controller structure and base-rate source,
//! and the loop on the truth plant.

use super::plant::JointFriction;
use super::report::RockingSample;
use super::{BaseRate, PaperExperiment, PaperSample, Structure};
use crate::control::{
    AddOnController, CompositeController, ControlOutput, Controller, DampingReport, Estimated,
    FilteredDifference, Stabilizer,
};
use crate::experiments::ExperimentError;
use crate::fuzzy::FuzzyTracking;
use crate::model::{BaseManipulator, State, TipPosition};
use crate::reference::Trajectory;
use crate::sim::{
    Actuators, CarriedTrigRk4, Excitation, LoopOptions, PlantStepper, Rk4Stepper, Sample, Seen,
    Sensors, Testbed, simulate,
};
use nalgebra::SVector;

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

    /// The loop's options with `timing` and `excitation` on a base of `P` DOF.
    pub(super) fn testbed<const P: usize>(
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
        let timing = LoopOptions {
            duration,
            ..self.timing
        };
        if let Some(r) = &self.rocking {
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
                &self.testbed(timing, self.excitation.embed()),
            )?;
            return Ok(Run {
                samples: run.iter().map(translation_only).collect(),
                truth: Some(run),
                damping: controller.damping_report(),
            });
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
