//! The "add-on" structure the paper advertises: an existing tracking controller that
//! ignores the base (computed torque on the arm's own rigid-base model), with the
//! boundary-layer stabilizer's torque added on top.

use super::composite::fast_rate;
use super::{ControlOutput, Controller, Reference, Stabilizer, TrackingController};
use crate::inverse::FeedbackLinearization;
use crate::model::{BaseManipulator, State};
use crate::perturbation::SlowFast;

/// `τ = M_r(q) ū + V(q, q̇) + G(q) + F(q̇)` from the tracking law alone (the base treated as
/// rigid and at rest), plus `S(q) u_f`, the torque that realises the stabilizer's joint
/// acceleration through the Schur complement of eq. (9).
#[derive(Debug, Clone)]
pub struct AddOnController<M, T, const N: usize, const P: usize> {
    /// The controller's model of the plant.
    pub model: M,
    /// The existing tracking law (an acceleration command).
    pub tracking: T,
    /// The stabilizer added on top.
    pub stabilizer: Stabilizer<N, P>,
}

impl<M, T, const N: usize, const P: usize> Controller<N, P> for AddOnController<M, T, N, P>
where
    M: BaseManipulator<N, P>,
    T: TrackingController<N>,
{
    fn control(
        &self,
        state: &State<N, P>,
        reference: &Reference<N>,
    ) -> Option<ControlOutput<N, P>> {
        let e = reference.q - state.q;
        let e_dot = reference.qd - state.qd;
        let u_bar = self.tracking.slow_control(&e, &e_dot, reference);
        let terms = self.model.terms(state);
        let fl = FeedbackLinearization::from_terms(&terms)?;
        let sf = SlowFast::at(&self.model, state, &terms, &fl, &u_bar)?;
        let eta = state.xb - sf.slow_manifold;
        let eta_dot = fast_rate(
            &self.model,
            &self.tracking,
            &self.stabilizer,
            state,
            reference,
            &u_bar,
            &sf,
        )?;
        let u_f = self.stabilizer.command(&sf, &eta, &eta_dot);
        // The existing controller's view: the arm on a rigid base at rest.
        let rigid = State {
            xbd: nalgebra::SVector::zeros(),
            ..*state
        };
        let arm = self.model.bias(&rigid).arm;
        let tau_track = terms.mass.m_r * u_bar + arm.coriolis + arm.gravity + arm.friction;
        Some(ControlOutput {
            tau: tau_track + fl.schur_mul(&u_f),
            u_bar,
            u_f,
            slow_manifold: sf.slow_manifold,
            eta,
        })
    }
}
