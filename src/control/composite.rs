//! The composite controller `u = ū + u_f` (eq. 19) realised by the torque of eq. (9).

use super::report::DampingMonitor;
use super::{
    Command, Controller, DampingReport, Diagnostics, JointAcceleration, Measurement, Stabilizer,
    TrackingController,
};
use crate::control::ControlError;
use crate::inverse::FeedbackLinearization;
use crate::model::DynamicsError;
use crate::model::{BaseManipulator, State, Terms};
use crate::perturbation::SlowFast;
use crate::reference::Reference;
use nalgebra::SVector;

/// What one controller step computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput<const N: usize, const P: usize> {
    /// The joint torques `τ` of eq. (9).
    pub tau: SVector<f64, N>,
    /// The slow control `ū`.
    pub u_bar: SVector<f64, N>,
    /// The fast control `u_f`.
    pub u_f: SVector<f64, N>,
    /// The slow manifold `x̄_b` (physical units) for this `ū`.
    pub slow_manifold: SVector<f64, P>,
    /// The base's offset from it, `η = x_b − x̄_b`.
    pub eta: SVector<f64, P>,
}

/// The composite (and add-on) controller's log: the stabilizer's `u_f`.
impl<const N: usize, const P: usize> Diagnostics for ControlOutput<N, P> {
    const COLUMNS: &'static [(&'static str, usize, &'static str)] = &[("u_f", N, "rad/s^2")];

    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.u_f.iter().copied()
    }
}

impl<const N: usize, const P: usize> JointAcceleration<N> for ControlOutput<N, P> {
    /// `ū + u_f`.
    fn joint_acceleration(&self) -> SVector<f64, N> {
        self.u_bar + self.u_f
    }
}

/// The paper's composite controller: a slow tracking law, the boundary-layer stabilizer,
/// and input/output feedback linearization on a model of the plant (which may differ from
/// the plant being controlled).
#[derive(Debug, Clone)]
pub struct CompositeController<M, T, const N: usize, const P: usize> {
    /// The controller's model of the plant.
    pub(super) model: M,
    /// The slow tracking controller.
    pub(super) tracking: T,
    /// The boundary-layer stabilizer.
    pub(super) stabilizer: Stabilizer<N, P>,
    /// What the run taught about the damping achieved.
    monitor: DampingMonitor<N, P>,
}

impl<M, T, const N: usize, const P: usize> CompositeController<M, T, N, P>
where
    M: BaseManipulator<N, P>,
    T: TrackingController<N>,
{
    /// A controller from its parts.
    pub fn new(model: M, tracking: T, stabilizer: Stabilizer<N, P>) -> Self {
        Self {
            model,
            tracking,
            stabilizer,
            monitor: DampingMonitor::default(),
        }
    }

    /// [`step`](Self::step), keeping what the damping report needs. Allocates nothing.
    pub(crate) fn step_monitored(
        &mut self,
        state: &State<N, P>,
        reference: &Reference<N>,
    ) -> Result<ControlOutput<N, P>, ControlError> {
        let p = two_time_scale_parts(
            &self.model,
            &self.tracking,
            &self.stabilizer,
            state,
            reference,
        )?;
        self.monitor.observe(&p.slow_fast, p.authority, p.share);
        Ok(p.output(p.linearization.torque(&(p.u_bar + p.u_f))))
    }

    /// One step at a (measured or estimated) state: `ū` from the joint error, the slow
    /// manifold and `η`, `u_f` from the stabilizer, then `τ` from eq. (9). Errors if the
    /// state or the reference is not finite, or the model's mass matrix cannot be
    /// factored. Allocates nothing.
    pub fn step(
        &self,
        state: &State<N, P>,
        reference: &Reference<N>,
    ) -> Result<ControlOutput<N, P>, ControlError> {
        let p = two_time_scale_parts(
            &self.model,
            &self.tracking,
            &self.stabilizer,
            state,
            reference,
        )?;
        Ok(p.output(p.linearization.torque(&(p.u_bar + p.u_f))))
    }
}

/// What both controller structures compute before they form their torque.
pub(crate) struct TwoTimeScaleParts<const N: usize, const P: usize> {
    /// The dynamics terms at the state.
    pub terms: Terms<N, P>,
    /// Eq. (9)'s linearization at the state.
    pub linearization: FeedbackLinearization<N, P>,
    /// The slow/fast decomposition for `u_bar`.
    pub slow_fast: SlowFast<N, P>,
    /// The slow control `ū`.
    pub u_bar: SVector<f64, N>,
    /// `η = x_b − x̄_b`.
    pub eta: SVector<f64, P>,
    /// The fast control `u_f`.
    pub u_f: SVector<f64, N>,
    /// The authority the stabilizer's pseudo-inverse kept (`FastCommand`).
    pub authority: f64,
    /// The share of the stabilizer's command its bounds let through.
    pub share: f64,
}

impl<const N: usize, const P: usize> TwoTimeScaleParts<N, P> {
    /// The step's output with torque `tau`.
    pub fn output(&self, tau: SVector<f64, N>) -> ControlOutput<N, P> {
        ControlOutput {
            tau,
            u_bar: self.u_bar,
            u_f: self.u_f,
            slow_manifold: self.slow_fast.slow_manifold,
            eta: self.eta,
        }
    }
}

/// `ū` from the joint error, the terms and linearization at the state, the slow manifold
/// and `η`, and the stabilizer's `u_f` (eqs. 19–28). Checks the state and the reference
/// first, so that a non-finite reading is reported rather than turned into a torque.
/// Inlined into the step, which would otherwise receive its large result by a copy.
#[inline(always)]
pub(crate) fn two_time_scale_parts<M, T, const N: usize, const P: usize>(
    model: &M,
    tracking: &T,
    stabilizer: &Stabilizer<N, P>,
    state: &State<N, P>,
    reference: &Reference<N>,
) -> Result<TwoTimeScaleParts<N, P>, ControlError>
where
    M: BaseManipulator<N, P>,
    T: TrackingController<N>,
{
    state.check()?;
    reference.check()?;
    let e = reference.q - state.q;
    let e_dot = reference.qd - state.qd;
    let (u_bar, u_rate) = if stabilizer.relative_rate() {
        let (u, rate) = tracking.slow_control_with_rate(&e, &e_dot, reference);
        (u, Some(rate))
    } else {
        (tracking.slow_control(&e, &e_dot, reference), None)
    };
    let terms = model.terms(state);
    let linearization = FeedbackLinearization::from_terms(&terms)?;
    let slow_fast = SlowFast::at(model, state, &terms, &linearization, &u_bar)?;
    let eta = state.xb - slow_fast.slow_manifold;
    let eta_dot = match u_rate {
        Some(rate) => state.xbd - manifold_rate(model, state, &u_bar, &rate, &slow_fast),
        None => state.xbd,
    };
    let fast = stabilizer.command_with_share(&slow_fast, &eta, &eta_dot);
    let u_f = fast.command;
    DynamicsError::check_finite("slow control ū", u_bar.iter())?;
    DynamicsError::check_finite("fast control u_f", u_f.iter())?;
    Ok(TwoTimeScaleParts {
        terms,
        linearization,
        slow_fast,
        u_bar,
        eta,
        u_f,
        authority: fast.authority,
        share: fast.share,
    })
}

impl<M, T, const N: usize, const P: usize> Controller<N, P> for CompositeController<M, T, N, P>
where
    M: BaseManipulator<N, P>,
    T: TrackingController<N>,
{
    type Diagnostics = ControlOutput<N, P>;

    fn control(
        &mut self,
        _t: f64,
        measurement: &Measurement<N, P>,
        reference: &Reference<N>,
    ) -> Result<Command<N, ControlOutput<N, P>>, ControlError> {
        // `step` checks the state.
        let out = self.step_monitored(&measurement.assembled()?, reference)?;
        Ok(Command {
            tau: out.tau,
            diagnostics: out,
        })
    }

    fn reset(&mut self) {
        self.monitor.reset();
    }

    /// The stabilizer's achieved damping where its authority was least during the run.
    fn damping_report(&self) -> Option<DampingReport> {
        self.monitor.report(&self.stabilizer)
    }
}

/// The slow manifold's rate `dx̄_b/dt` for [`Stabilizer::with_relative_rate`]: a forward
/// difference over `δ = 1e-4 s` along the predicted slow motion (`q̈ = ū`, and `ū` moving
/// at `dū/dt` from [`TrackingController::slow_control_with_rate`]).
fn manifold_rate<M, const N: usize, const P: usize>(
    model: &M,
    state: &State<N, P>,
    u_bar: &SVector<f64, N>,
    u_rate: &SVector<f64, N>,
    sf: &SlowFast<N, P>,
) -> SVector<f64, P>
where
    M: BaseManipulator<N, P>,
{
    const DELTA: f64 = 1e-4;
    let q = state.q + state.qd * DELTA + u_bar * (0.5 * DELTA * DELTA);
    let qd = state.qd + u_bar * DELTA;
    let next = SlowFast::manifold(model, &q, &qd, &(u_bar + u_rate * DELTA));
    (next - sf.slow_manifold) / DELTA
}
