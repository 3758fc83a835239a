//! The sampled-data closed loop as on a real test bed: the controller sampled at a rate
//! and seeing only the sensors' readings, its command passed through the actuators and
//! held, the truth plant (which may differ from the controller's model) stepped by its
//! stepper at a finer step under the base excitation.

use super::actuator::{ActuatorState, Actuators};
use super::excitation::Excitation;
use super::observe::{Observer, Record};
use super::sample::{Sample, Seen};
use super::sensor::{SensorState, Sensors};
use super::stepper::{NonFiniteStep, PlantStepper};
use super::synthesis::SineSynthesis;
use crate::control::{Controller, DampingReport};
use crate::error::{ParameterError, check};
use crate::integrate::Flow;
use crate::integrate::{IntegrationError, MAX_STEPS, OdeState};
use crate::model::{BaseManipulator, State, TipPosition};
use crate::reference::Trajectory;
use crate::sim::SimulationError;
use nalgebra::{SVector, Vector3};

/// Sampling and integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopOptions {
    /// Controller sample rate (Hz); the command is held between samples.
    pub sample_rate: f64,
    /// Largest plant integration step (s); shortened to divide the sample period.
    pub plant_step: f64,
    /// Length of the run (s).
    pub duration: f64,
}

impl Default for LoopOptions {
    fn default() -> Self {
        Self {
            sample_rate: 1000.0,
            plant_step: 1e-4,
            duration: 10.0,
        }
    }
}

impl LoopOptions {
    /// Check the fields and size the run: `(samples, plant steps per sample, plant step)`.
    /// Errors name the field; a run of more than [`MAX_STEPS`] samples or plant steps is
    /// refused (what a run keeps in memory is its observer's to check, e.g. [`Record`]'s
    /// limit in bytes).
    pub fn plan(&self) -> Result<(usize, usize, f64), SimulationError> {
        check::positive("LoopOptions::sample_rate (Hz)", self.sample_rate)?;
        check::positive("LoopOptions::plant_step (s)", self.plant_step)?;
        check::positive("LoopOptions::duration (s)", self.duration)?;
        let period = 1.0 / self.sample_rate;
        let samples = (self.duration * self.sample_rate).round();
        if samples > MAX_STEPS {
            return Err(SimulationError::TooManySamples {
                samples,
                limit: MAX_STEPS,
            });
        }
        if samples < 1.0 {
            return Err(ParameterError {
                name: "LoopOptions::duration (s)",
                value: self.duration,
                expected: "at least one sample period",
            }
            .into());
        }
        let substeps = (period / self.plant_step).ceil().max(1.0);
        if samples * substeps > MAX_STEPS {
            return Err(IntegrationError::TooManySteps {
                steps: samples * substeps,
                limit: MAX_STEPS,
            }
            .into());
        }
        Ok((samples as usize, substeps as usize, period / substeps))
    }
}

/// Everything about the loop but the plant, the controller and the reference.
#[derive(Debug, Clone, Default)]
pub struct Testbed<const N: usize, const P: usize> {
    /// Sampling and integration.
    pub timing: LoopOptions,
    /// The base excitation `f_d(t)` on the truth plant's base DOF.
    pub excitation: Excitation<P>,
    /// The actuators.
    pub actuators: Actuators<N>,
    /// The sensors.
    pub sensors: Sensors,
}

impl<const N: usize, const P: usize> Testbed<N, P> {
    /// The ideal loop with the given timing.
    pub fn ideal(timing: LoopOptions) -> Self {
        Self {
            timing,
            ..Self::default()
        }
    }

    /// Check every option (typed error naming it and the value).
    pub fn validate(&self) -> Result<(), SimulationError> {
        self.timing.plan()?;
        self.excitation.validate()?;
        // An excitation the plant step cannot resolve is meaningless work: refused at the
        // step's Nyquist rate (the step used is at most `plant_step`).
        if let Some(hz) = self.excitation.highest_frequency()
            && hz >= 0.5 / self.timing.plant_step
        {
            return Err(ParameterError {
                name: "Excitation frequency (Hz)",
                value: hz,
                expected: "below the plant step's Nyquist rate 1/(2 LoopOptions::plant_step)",
            }
            .into());
        }
        self.actuators.validate()?;
        self.sensors.validate()?;
        Ok(())
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunEnd<const N: usize, const P: usize> {
    /// The samples the observer saw (the initial one included).
    pub samples: usize,
    /// Whether the observer stopped the run before its duration.
    pub stopped_early: bool,
    /// The time of the last sample (s).
    pub t: f64,
    /// The truth plant's state at the last sample.
    pub state: State<N, P>,
    /// What a base-damping controller achieved, against what it was asked, with its
    /// warnings ([`DampingReport::warnings`]); `None` for a controller that does not damp the
    /// base.
    pub damping: Option<DampingReport>,
}

/// Run `controller` (which models `PC ≤ PT` base DOF and sees the first `PC` base
/// coordinates) on the truth `plant` (stepped by `stepper`) along `trajectory` from `x0`,
/// in the loop `testbed` describes, and keep every sample: [`simulate_with`] and a
/// [`Record`] with its default limit in bytes. The controller is reset first.
///
/// Errors: those of [`simulate_with`], and [`SimulationError::RecordTooLarge`] before the
/// run when its samples would not fit the record's limit.
pub fn simulate<M, S, C, T, const N: usize, const PT: usize, const PC: usize>(
    plant: &M,
    stepper: &mut S,
    controller: &mut C,
    trajectory: &T,
    x0: State<N, PT>,
    testbed: &Testbed<N, PT>,
) -> Result<Vec<Sample<N, PT, C::Diagnostics>>, SimulationError>
where
    M: BaseManipulator<N, PT> + TipPosition<N, PT>,
    S: PlantStepper<M, N, PT>,
    C: Controller<N, PC> + ?Sized,
    T: Trajectory<N> + ?Sized,
{
    let mut record = Record::new();
    simulate_with(
        plant,
        stepper,
        controller,
        trajectory,
        x0,
        testbed,
        &mut record,
    )?;
    Ok(record.into_samples())
}

/// The loop of [`simulate`], each sample handed to `observer` as it is taken (which may
/// keep it, stream it, or stop the run: see [`crate::sim::observe`]). The controller is
/// reset first.
///
/// Errors: a [`SimulationError::Parameter`] naming an invalid option, an
/// [`SimulationError::InitialState`] naming a non-finite component of `x0`, a
/// [`SimulationError::SampleRateMismatch`] for a controller designed at another rate, all
/// before anything runs; the observer's refusal before the run; [`IntegrationError::TooManySteps`] for a
/// run too long for its steps; [`SimulationError::Control`] when the controller gives no
/// command; [`IntegrationError::Diverged`] naming the time and state when the state stops
/// being finite (both of these inside [`SimulationError::Integration`]). Allocates the
/// delay line once, nothing per step (what the observer does is its own).
pub fn simulate_with<M, S, C, T, O, const N: usize, const PT: usize, const PC: usize>(
    plant: &M,
    stepper: &mut S,
    controller: &mut C,
    trajectory: &T,
    x0: State<N, PT>,
    testbed: &Testbed<N, PT>,
    observer: &mut O,
) -> Result<RunEnd<N, PT>, SimulationError>
where
    M: BaseManipulator<N, PT> + TipPosition<N, PT>,
    S: PlantStepper<M, N, PT>,
    C: Controller<N, PC> + ?Sized,
    T: Trajectory<N> + ?Sized,
    O: Observer<N, PT, C::Diagnostics> + ?Sized,
{
    const {
        assert!(
            PC <= PT,
            "the controller models more base DOF than the plant has"
        )
    };
    testbed.validate()?;
    x0.check().map_err(SimulationError::InitialState)?;
    check_rate(
        controller.designed_sample_time(),
        testbed.timing.sample_rate,
    )?;
    let parts = Loop {
        plant,
        controller,
        trajectory,
        testbed,
    };
    // Without excitation the stepper integrates the zero force, which the compiler folds
    // away (evaluating the enum at every RK4 stage costs 12% of an ideal run). A sum of
    // sines is streamed on the RK4 stage grid (one synthesis per run, allocated here), at a
    // cost per stage that does not grow with its number of sines.
    match &testbed.excitation {
        Excitation::None => run(parts, stepper, x0, observer, |_t| SVector::zeros()),
        Excitation::Sines(sines) => {
            let (_, _, h) = testbed.timing.plan()?;
            let synthesis = SineSynthesis::from_sines(sines).with_stage_grid(0.5 * h)?;
            run(parts, stepper, x0, observer, |t| synthesis.at(t)[0])
        }
        excitation => run(parts, stepper, x0, observer, |t| excitation.force(t)),
    }
}

/// A controller designed for a sample time runs only at its rate (to a part in 10⁹: the
/// rates are typed as numbers, and `1/T` need not round back exactly).
fn check_rate(designed: Option<f64>, sample_rate: f64) -> Result<(), SimulationError> {
    match designed {
        Some(t) if ((1.0 / t) - sample_rate).abs() > 1e-9 * sample_rate => {
            Err(SimulationError::SampleRateMismatch {
                designed: 1.0 / t,
                sample_rate,
            })
        }
        _ => Ok(()),
    }
}

/// What a run is made of, but the stepper and the observer.
struct Loop<'a, M: ?Sized, C: ?Sized, T: ?Sized, const N: usize, const PT: usize> {
    plant: &'a M,
    controller: &'a mut C,
    trajectory: &'a T,
    testbed: &'a Testbed<N, PT>,
}

/// The loop of [`simulate_with`] under the base force `f_d(t)`.
fn run<M, S, C, T, O, F, const N: usize, const PT: usize, const PC: usize>(
    parts: Loop<'_, M, C, T, N, PT>,
    stepper: &mut S,
    x0: State<N, PT>,
    observer: &mut O,
    f_d: F,
) -> Result<RunEnd<N, PT>, SimulationError>
where
    M: BaseManipulator<N, PT> + TipPosition<N, PT>,
    S: PlantStepper<M, N, PT>,
    C: Controller<N, PC> + ?Sized,
    T: Trajectory<N> + ?Sized,
    O: Observer<N, PT, C::Diagnostics> + ?Sized,
    F: Fn(f64) -> SVector<f64, PT>,
{
    let Loop {
        plant,
        controller,
        trajectory,
        testbed,
    } = parts;
    let (n_samples, substeps, h) = testbed.timing.plan()?;
    let period = 1.0 / testbed.timing.sample_rate;
    observer.start(n_samples + 1)?;
    let mut actuators = ActuatorState::new(&testbed.actuators, h);
    let dynamic = actuators.dynamic();
    let mut sensors = SensorState::new(&testbed.sensors);
    controller.reset();
    let mut x = x0;
    // The desired tip is redone only when the desired angles change, bit for bit (between
    // the switches of a step reference they do not).
    let mut desired: Option<(SVector<f64, N>, Vector3<f64>)> = None;
    for k in 0..=n_samples {
        let t = k as f64 * period;
        let force = f_d(t);
        let measured = sensors.measure::<N, PT, PC>(&x, || {
            stepper
                .accelerations(plant, t, &x, &actuators.applied(), &force)
                .xbdd
        });
        let reference = trajectory.at(t);
        let out = controller
            .control(t, &measured, &reference)
            .map_err(|error| SimulationError::Control { time: t, error })?;
        let target = actuators.command(&out.tau);
        let tip_d = match desired {
            Some((q_d, tip)) if crate::linalg::same_bits(&q_d, &reference.q) => tip,
            _ => {
                let tip = plant.tip_position(&State::at_rest(reference.q, SVector::zeros()));
                desired = Some((reference.q, tip));
                tip
            }
        };
        let applied = if dynamic { actuators.advance() } else { target };
        let sample = Sample {
            t,
            state: x,
            q_d: reference.q,
            tau_command: out.tau,
            tau: applied,
            diagnostics: out.diagnostics,
            f_d: force,
            tip: plant.tip_position(&x),
            tip_d,
            seen: Seen::of(&measured, controller.base_estimate()),
        };
        let stop = observer.observe(&sample) == Flow::Stop;
        if stop || k == n_samples {
            return Ok(RunEnd {
                samples: k + 1,
                stopped_early: k < n_samples,
                t,
                state: x,
                damping: controller.damping_report(),
            });
        }
        let step = |x: &mut State<N, PT>, stepper: &mut S, t0: f64, tau: &SVector<f64, N>, n| {
            stepper
                .steps(plant, x, t0, tau, &f_d, h, n)
                .map_err(|stop: NonFiniteStep<N, PT>| {
                    diverged(t0 + (stop.step + 1) as f64 * h, &stop.last_finite, x)
                })
        };
        if dynamic {
            step(&mut x, stepper, t, &applied, 1)?;
            for i in 1..substeps {
                let tau = actuators.advance();
                step(&mut x, stepper, t + i as f64 * h, &tau, 1)?;
            }
        } else {
            step(&mut x, stepper, t, &applied, substeps)?;
        }
    }
    unreachable!("the last sample returns")
}

fn diverged<const N: usize, const P: usize>(
    t: f64,
    last: &State<N, P>,
    x: &State<N, P>,
) -> SimulationError {
    IntegrationError::Diverged {
        time: t,
        last_finite_state: last.to_vec(),
        state: x.to_vec(),
    }
    .into()
}
