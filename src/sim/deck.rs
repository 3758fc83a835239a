//! The sampled closed loop of an arm on a deck whose motion is given (the rigid limit of a
//! base on a moving support): the deck moves by itself, the arm's reaction does not move it.
//!
//! ```text
//!  support motion x_s(t) ─► MRU (latency, noise, bias drift) ─► controller ─► actuators
//!        │                           encoders (q, q̇) ──────────────▲            │ (delay)
//!        └──────────► truth arm on the rigid deck  M_r q̈ = τ − h_r − M_rb ẍ_s ◄─┘
//! ```
//!
//! The controller sees the encoders exactly and the deck through the [`Mru`] (its position
//! as the base displacement, its rate, its acceleration as the accelerometer reading); the
//! actuators' transport delay is [`Actuators::delay`]. The truth arm is stepped by RK4 with
//! the deck's motion evaluated at the stages' times, its base part set to the deck's state.

use super::actuator::{ActuatorState, Actuators};
use super::mru::{Mru, MruReader};
use super::{LoopOptions, SimulationError};
use crate::control::{Controller, Measurement};
use crate::integrate::{IntegrationError, OdeState, Rk4, System};
use crate::model::{
    BaseManipulator, State, SupportMotion, SupportState, TipFrameKinematics, rigid_forward_dynamics,
};
use crate::reference::Reference;
use nalgebra::{Isometry3, SVector};

/// The loop's options but the plant, the deck motion and the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeckLoop<const N: usize, const P: usize> {
    /// Sampling and integration.
    pub timing: LoopOptions,
    /// The motion reference unit.
    pub mru: Mru<P>,
    /// The actuators (their delay is the actuator latency, in samples).
    pub actuators: Actuators<N>,
}

impl<const N: usize, const P: usize> Default for DeckLoop<N, P> {
    fn default() -> Self {
        Self {
            timing: LoopOptions::default(),
            mru: Mru::default(),
            actuators: Actuators::default(),
        }
    }
}

/// One sample of a run on a deck.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeckSample<const N: usize, const P: usize, D> {
    /// Time (s).
    pub t: f64,
    /// The truth state: the arm's joints and the deck's position and velocity.
    pub state: State<N, P>,
    /// The deck's true acceleration.
    pub deck_acceleration: SVector<f64, P>,
    /// The MRU's reading.
    pub mru: SupportState<P>,
    /// The controller's command (N m).
    pub tau_command: SVector<f64, N>,
    /// The torque applied over the next sample (N m).
    pub tau: SVector<f64, N>,
    /// The tool frame's world pose.
    pub tool: Isometry3<f64>,
    /// What the controller reported.
    pub diagnostics: D,
}

/// The arm on the rigid deck as an ODE: joint torques held, the deck's motion given.
struct RigidDeck<'a, M: ?Sized, S: ?Sized, const N: usize> {
    plant: &'a M,
    support: &'a S,
    tau: SVector<f64, N>,
}

impl<M, S, const N: usize, const P: usize> System<State<N, P>> for RigidDeck<'_, M, S, N>
where
    M: BaseManipulator<N, P> + ?Sized,
    S: SupportMotion<P> + ?Sized,
{
    fn derivative(&self, t: f64, x: &State<N, P>, dx: &mut State<N, P>) {
        let deck = self.support.at(t);
        let on_deck = State {
            xb: deck.position,
            xbd: deck.velocity,
            ..*x
        };
        *dx = State {
            q: x.qd,
            xb: deck.velocity,
            qd: rigid_forward_dynamics(self.plant, &on_deck, &deck.acceleration, &self.tau),
            xbd: deck.acceleration,
        };
    }
}

/// Run `controller` on the truth `plant` riding the deck `support` from the joint state
/// `(q0, q̇0)`, handing each sample to `observe`. The controller is reset first; the
/// reference it is given is the hold of `q0` (a world-frame controller ignores it).
///
/// Errors: an option or the MRU named ([`SimulationError::Parameter`]); a non-finite start
/// ([`SimulationError::InitialState`]); a controller designed at another rate; the
/// controller's refusal ([`SimulationError::Control`]); divergence
/// ([`IntegrationError::Diverged`]). Allocates the delay lines once, nothing per step.
pub fn simulate_on_deck<M, S, C, F, const N: usize, const P: usize>(
    plant: &M,
    support: &S,
    controller: &mut C,
    (q0, qd0): (SVector<f64, N>, SVector<f64, N>),
    options: &DeckLoop<N, P>,
    mut observe: F,
) -> Result<State<N, P>, SimulationError>
where
    M: BaseManipulator<N, P> + TipFrameKinematics<N, P> + ?Sized,
    S: SupportMotion<P> + ?Sized,
    C: Controller<N, P> + ?Sized,
    F: FnMut(&DeckSample<N, P, C::Diagnostics>),
{
    let (n_samples, substeps, h) = options.timing.plan()?;
    options.actuators.validate()?;
    if options.actuators.dynamic() {
        return Err(crate::error::ParameterError {
            name: "DeckLoop::actuators (lag, rate limit)",
            value: f64::NAN,
            expected: "a delay and saturation only: the deck loop holds the torque over a sample",
        }
        .into());
    }
    let period = 1.0 / options.timing.sample_rate;
    if let Some(t) = controller.designed_sample_time()
        && ((1.0 / t) - options.timing.sample_rate).abs() > 1e-9 * options.timing.sample_rate
    {
        return Err(SimulationError::SampleRateMismatch {
            designed: 1.0 / t,
            sample_rate: options.timing.sample_rate,
        });
    }
    let mut mru = MruReader::new(&options.mru, period)?;
    let mut actuators = ActuatorState::new(&options.actuators, h);
    controller.reset();
    let deck0 = support.at(0.0);
    let mut x = State {
        q: q0,
        xb: deck0.position,
        qd: qd0,
        xbd: deck0.velocity,
    };
    x.check().map_err(SimulationError::InitialState)?;
    let hold = Reference::hold(q0);
    let rk = Rk4::new(h);
    for k in 0..=n_samples {
        let t = k as f64 * period;
        let deck = support.at(t);
        let reading = mru.read(&deck);
        let measured = Measurement {
            q: x.q,
            qd: x.qd,
            xb: reading.position,
            xbd: Some(reading.velocity),
            xbdd: Some(reading.acceleration),
        };
        let out = controller
            .control(t, &measured, &hold)
            .map_err(|error| SimulationError::Control { time: t, error })?;
        let tau = actuators.command(&out.tau);
        observe(&DeckSample {
            t,
            state: x,
            deck_acceleration: deck.acceleration,
            mru: reading,
            tau_command: out.tau,
            tau,
            tool: plant.tip_frame(&x).pose,
            diagnostics: out.diagnostics,
        });
        if k == n_samples {
            break;
        }
        let system = RigidDeck {
            plant,
            support,
            tau,
        };
        for i in 0..substeps {
            let t0 = t + i as f64 * h;
            let last = x;
            rk.step(&system, t0, &mut x, h);
            let deck = support.at(t0 + h);
            x.xb = deck.position;
            x.xbd = deck.velocity;
            if !x.is_finite() {
                return Err(IntegrationError::Diverged {
                    time: t0 + h,
                    last_finite_state: last.to_vec(),
                    state: x.to_vec(),
                }
                .into());
            }
        }
    }
    Ok(x)
}
