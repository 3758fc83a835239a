//! The "add-on" structure the paper advertises: an existing tracking controller that
//! ignores the base (computed torque on the arm's own rigid-base model), with the
//! boundary-layer stabilizer's torque added on top.

use super::composite::two_time_scale_parts;
use super::report::DampingMonitor;
use super::{
    Command, ControlOutput, Controller, DampingReport, Measurement, Stabilizer, TrackingController,
};
use crate::control::ControlError;
use crate::model::{BaseManipulator, State};
use crate::perturbation::SlowFast;
use crate::reference::Reference;

/// `τ = M_r(q) ū + V(q, q̇) + G(q) + F(q̇)` from the tracking law alone (the base treated as
/// rigid and at rest), plus `S(q) u_f`, the torque that realises the stabilizer's joint
/// acceleration through the Schur complement of eq. (9).
#[derive(Debug, Clone)]
pub struct AddOnController<M, T, const N: usize, const P: usize> {
    /// The controller's model of the plant.
    model: M,
    /// The existing tracking law (an acceleration command).
    tracking: T,
    /// The stabilizer added on top.
    stabilizer: Stabilizer<N, P>,
    /// What the run taught about the damping achieved.
    monitor: DampingMonitor<N, P>,
}

impl<M, T, const N: usize, const P: usize> AddOnController<M, T, N, P>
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

    /// One step at a (measured or estimated) state. Errors as
    /// [`CompositeController::step`](super::CompositeController::step). Allocates nothing.
    pub fn step(
        &self,
        state: &State<N, P>,
        reference: &Reference<N>,
    ) -> Result<ControlOutput<N, P>, ControlError> {
        self.step_parts(state, reference).map(|(out, _)| out)
    }

    /// The step's output and what the damping monitor takes of it.
    fn step_parts(
        &self,
        state: &State<N, P>,
        reference: &Reference<N>,
    ) -> Result<(ControlOutput<N, P>, (SlowFast<N, P>, f64, f64)), ControlError> {
        let p = two_time_scale_parts(
            &self.model,
            &self.tracking,
            &self.stabilizer,
            state,
            reference,
        )?;
        // The existing controller's view: the arm on a rigid base at rest.
        let rigid = State {
            xbd: nalgebra::SVector::zeros(),
            ..*state
        };
        // With ẋ_b = 0 the arm-row bias is V + G + F exactly (the coupling C_b/r vanishes).
        // A translational base leaves the bias independent of x_b and ẋ_b altogether, so the
        // terms at the state serve.
        let arm = if self.model.base_translational() {
            p.terms.arm
        } else {
            self.model.terms(&rigid).arm
        };
        let tau_track = p.terms.mass.m_r * p.u_bar + arm;
        Ok((
            p.output(tau_track + p.linearization.schur_mul(&p.u_f)),
            (p.slow_fast, p.authority, p.share),
        ))
    }
}

impl<M, T, const N: usize, const P: usize> Controller<N, P> for AddOnController<M, T, N, P>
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
        let (out, (sf, authority, share)) =
            self.step_parts(&measurement.assembled()?, reference)?;
        self.monitor.observe(&sf, authority, share);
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
