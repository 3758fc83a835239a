//! Controllers: the slow tracking part `ū` (a trait, with a PD law here and the fuzzy
//! controller in `crate::fuzzy`), the boundary-layer stabilizer `u_f` (eq. 28), and the
//! composite control `u = ū + u_f` through the linearizing torque of eq. (9) (eq. 19).

mod addon;
mod compensation;
mod composite;
mod error;
mod estimate;
mod lqr;
mod pd;
mod predict;
mod report;
mod rns;
mod stabilizer;
mod world;

pub use addon::AddOnController;
pub use compensation::{CompensationOptions, CompensationOutput, MotionCompensation, ToolTask};
pub use composite::{CompositeController, ControlOutput};
pub use error::ControlError;
pub use estimate::{
    BaseEstimator, Estimated, EstimatorError, FilteredDifference, KalmanOptions, SteadyStateKalman,
};
pub use lqr::{FullStateGain, FullStateLqr, FullStateWeights};
pub use pd::Pd;
pub use predict::{DeckPredictor, PredictionError, PredictorOptions};
pub use report::{DampingReport, DampingWarning};
pub use rns::{NullSpaceDamping, NullSpaceLaw, ReactionNullSpace, RnsOptions, RnsOutput};
pub use stabilizer::{
    DEFAULT_AUTHORITY_FLOOR, DEFAULT_MOTION_BUDGET, FastGain, LqrWeights, Stabilizer,
};
pub use world::{
    DEFAULT_CORRECTION_BUDGET, DampedInverse, DampedLeastSquares, WorldTipTracking, tip_jacobian,
};

use crate::model::State;
use crate::reference::Reference;
use nalgebra::SVector;

/// What a sampled controller sees: the sensors' readings, not the plant's state.
///
/// The joint angles and rates come from the encoders; the base displacement from a base
/// sensor (for a truth plant with more base DOF than the controller models, its first
/// coordinates). The base rate and acceleration are there only when a sensor measures
/// them; a controller that needs a rate the loop does not measure carries an estimator
/// ([`Estimated`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<const N: usize, const P: usize> {
    /// Joint angles `q` (rad).
    pub q: SVector<f64, N>,
    /// Joint rates `q̇` (rad/s).
    pub qd: SVector<f64, N>,
    /// Base displacement `x_b` (m or rad).
    pub xb: SVector<f64, P>,
    /// Base rate `ẋ_b`, if measured.
    pub xbd: Option<SVector<f64, P>>,
    /// Base acceleration `ẍ_b`, if an accelerometer measures it.
    pub xbdd: Option<SVector<f64, P>>,
}

impl<const N: usize, const P: usize> Measurement<N, P> {
    /// A perfect measurement of the whole state (base rate included, no accelerometer).
    pub fn exact(state: &State<N, P>) -> Self {
        Self {
            q: state.q,
            qd: state.qd,
            xb: state.xb,
            xbd: Some(state.xbd),
            xbdd: None,
        }
    }

    /// The measured state. Errors if the base rate is not measured or a reading is not
    /// finite.
    pub fn state(&self) -> Result<State<N, P>, ControlError> {
        let state = self.assembled()?;
        state.check()?;
        Ok(state)
    }

    /// The measured state, not yet checked for finite readings: for the controllers whose
    /// step checks its state itself (once).
    pub(crate) fn assembled(&self) -> Result<State<N, P>, ControlError> {
        let xbd = self.xbd.ok_or(ControlError::Unmeasured {
            what: "base rate ẋ_b",
        })?;
        Ok(State {
            q: self.q,
            xb: self.xb,
            qd: self.qd,
            xbd,
        })
    }
}

/// What a controller reports besides its torque, for the run's record and its log: the
/// composite controller's `ū`, `u_f`, `η` ([`ControlOutput`]); nothing (`()`) for most.
pub trait Diagnostics: Copy + std::fmt::Debug + PartialEq {
    /// The log's columns, `(name, count, unit)`: columns `name1 … name{count}`.
    const COLUMNS: &'static [(&'static str, usize, &'static str)];

    /// The values of [`COLUMNS`](Self::COLUMNS), in order.
    fn values(&self) -> impl Iterator<Item = f64> + '_;
}

impl Diagnostics for () {
    const COLUMNS: &'static [(&'static str, usize, &'static str)] = &[];

    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::empty()
    }
}

/// Diagnostics of a controller that commands a joint acceleration through the linearizing
/// torque of eq. (9): the arm's motion a base-state estimator takes as known input
/// ([`Estimated`]).
pub trait JointAcceleration<const N: usize> {
    /// The commanded joint acceleration `q̈` (rad/s²).
    fn joint_acceleration(&self) -> SVector<f64, N>;
}

/// A controller's output at one sample: the joint torque and what it reports besides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command<const N: usize, D = ()> {
    /// The commanded joint torques `τ_cmd` (N m).
    pub tau: SVector<f64, N>,
    /// What the controller reports besides ([`Controller::Diagnostics`]).
    pub diagnostics: D,
}

impl<const N: usize> Command<N> {
    /// A torque with nothing reported besides.
    pub fn torque(tau: SVector<f64, N>) -> Self {
        Self {
            tau,
            diagnostics: (),
        }
    }
}

/// A sampled joint-torque controller of the arm on its base: what the test-bed loop calls
/// once per sample. It may hold state (estimators, filters, integral action), which
/// [`reset`](Self::reset) clears before a new run.
pub trait Controller<const N: usize, const P: usize> {
    /// What it reports besides its torque (kept in the run's samples and logs); `()` for
    /// nothing.
    type Diagnostics: Diagnostics;

    /// The command at sample time `t` (s) from the measurement and the reference sample.
    /// Errors say why no command can be given (a non-finite reading, an unmeasured rate, a
    /// singular model).
    fn control(
        &mut self,
        t: f64,
        measurement: &Measurement<N, P>,
        reference: &Reference<N>,
    ) -> Result<Command<N, Self::Diagnostics>, ControlError>;

    /// Forget what earlier samples taught (the default holds no state).
    fn reset(&mut self) {}

    /// The sample time (s) the controller (or its estimator) was designed for, if it was
    /// designed for one: the loop refuses to run it at another rate. `None` (the default)
    /// for laws that work at any rate.
    fn designed_sample_time(&self) -> Option<f64> {
        None
    }

    /// The base displacement and rate the controller acted on at its last sample, where it
    /// estimates them ([`Estimated`]); `None` (the default) where it takes the measurement
    /// as it is. The loop logs it beside the truth.
    fn base_estimate(&self) -> Option<BaseEstimate<P>> {
        None
    }

    /// The damping a base-damping controller achieved since its last reset, against what
    /// was asked, with its warnings ([`DampingReport::warnings`]); `None` (the default) for a
    /// controller that does not damp the base. Called once a run, at its end (it may
    /// allocate).
    fn damping_report(&self) -> Option<DampingReport> {
        None
    }
}

/// The base state a controller's estimator gave it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseEstimate<const P: usize> {
    /// Base displacement `x̂_b` (m or rad).
    pub xb: SVector<f64, P>,
    /// Base rate `x̂̇_b` (m/s or rad/s).
    pub xbd: SVector<f64, P>,
}

impl<const N: usize, const P: usize, C: Controller<N, P> + ?Sized> Controller<N, P> for &mut C {
    type Diagnostics = C::Diagnostics;

    fn control(
        &mut self,
        t: f64,
        measurement: &Measurement<N, P>,
        reference: &Reference<N>,
    ) -> Result<Command<N, C::Diagnostics>, ControlError> {
        (**self).control(t, measurement, reference)
    }

    fn reset(&mut self) {
        (**self).reset()
    }

    fn designed_sample_time(&self) -> Option<f64> {
        (**self).designed_sample_time()
    }

    fn base_estimate(&self) -> Option<BaseEstimate<P>> {
        (**self).base_estimate()
    }

    fn damping_report(&self) -> Option<DampingReport> {
        (**self).damping_report()
    }
}

/// The commanded joint acceleration alone, as diagnostics: what [`Erased`] keeps of a
/// controller's (nothing of it goes to the log).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Acceleration<const N: usize>(pub SVector<f64, N>);

impl<const N: usize> Diagnostics for Acceleration<N> {
    const COLUMNS: &'static [(&'static str, usize, &'static str)] = &[];

    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::empty()
    }
}

impl<const N: usize> JointAcceleration<N> for Acceleration<N> {
    fn joint_acceleration(&self) -> SVector<f64, N> {
        self.0
    }
}

/// A controller whose diagnostics are reduced to its commanded joint acceleration: for
/// holding controllers of different kinds behind one
/// `dyn Controller<N, P, Diagnostics = Acceleration<N>>` (an estimator still gets the
/// arm's motion from it).
#[derive(Debug, Clone)]
pub struct Erased<C>(pub C);

impl<const N: usize, const P: usize, C> Controller<N, P> for Erased<C>
where
    C: Controller<N, P>,
    C::Diagnostics: JointAcceleration<N>,
{
    type Diagnostics = Acceleration<N>;

    fn control(
        &mut self,
        t: f64,
        measurement: &Measurement<N, P>,
        reference: &Reference<N>,
    ) -> Result<Command<N, Acceleration<N>>, ControlError> {
        let out = self.0.control(t, measurement, reference)?;
        Ok(Command {
            tau: out.tau,
            diagnostics: Acceleration(out.diagnostics.joint_acceleration()),
        })
    }

    fn reset(&mut self) {
        self.0.reset()
    }

    fn designed_sample_time(&self) -> Option<f64> {
        self.0.designed_sample_time()
    }

    fn base_estimate(&self) -> Option<BaseEstimate<P>> {
        self.0.base_estimate()
    }

    fn damping_report(&self) -> Option<DampingReport> {
        self.0.damping_report()
    }
}

/// The slow (tracking) controller of eq. (20): from the joint error `e = q_d − q`, its rate
/// `ė` and the reference, the slow auxiliary input `ū` (a joint acceleration command).
///
/// Implementations are pure functions of their inputs, so a controller can be evaluated
/// inside an ODE right-hand side as well as at a sample rate.
pub trait TrackingController<const N: usize> {
    /// The slow control `ū`.
    fn slow_control(
        &self,
        e: &SVector<f64, N>,
        e_dot: &SVector<f64, N>,
        reference: &Reference<N>,
    ) -> SVector<f64, N>;

    /// `ū` and its rate `dū/dt` along the slow subsystem's own motion: the joints follow
    /// `q̈ = ū` (so `ë = q̈_d − ū`) and the reference moves with constant `q̈_d`. The
    /// stabilizer's relative rate ([`Stabilizer::with_relative_rate`]) needs it for the slow
    /// manifold's rate.
    ///
    /// The default differences [`slow_control`](Self::slow_control) forward along that
    /// motion over `δ = 1e-4 s` (one more evaluation); the crate's controllers override it
    /// with the exact rate.
    fn slow_control_with_rate(
        &self,
        e: &SVector<f64, N>,
        e_dot: &SVector<f64, N>,
        reference: &Reference<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        const DELTA: f64 = 1e-4;
        let u = self.slow_control(e, e_dot, reference);
        let e_ddot = reference.qdd - u;
        let ahead = Reference {
            q: reference.q + reference.qd * DELTA + reference.qdd * (0.5 * DELTA * DELTA),
            qd: reference.qd + reference.qdd * DELTA,
            qdd: reference.qdd,
        };
        let u_ahead = self.slow_control(
            &(e + e_dot * DELTA + e_ddot * (0.5 * DELTA * DELTA)),
            &(e_dot + e_ddot * DELTA),
            &ahead,
        );
        (u, (u_ahead - u) / DELTA)
    }
}

impl<const N: usize, T: TrackingController<N> + ?Sized> TrackingController<N> for &T {
    fn slow_control(
        &self,
        e: &SVector<f64, N>,
        e_dot: &SVector<f64, N>,
        reference: &Reference<N>,
    ) -> SVector<f64, N> {
        (**self).slow_control(e, e_dot, reference)
    }

    fn slow_control_with_rate(
        &self,
        e: &SVector<f64, N>,
        e_dot: &SVector<f64, N>,
        reference: &Reference<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        (**self).slow_control_with_rate(e, e_dot, reference)
    }
}
