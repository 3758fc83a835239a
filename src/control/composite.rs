//! The composite controller `u = ū + u_f` (eq. 19) realised by the torque of eq. (9).

use super::{Reference, Stabilizer, TrackingController};
use crate::inverse::FeedbackLinearization;
use crate::model::{BaseManipulator, State};
use crate::perturbation::SlowFast;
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

/// The paper's composite controller: a slow tracking law, the boundary-layer stabilizer,
/// and input/output feedback linearization on a model of the plant (which may differ from
/// the plant being controlled).
#[derive(Debug, Clone)]
pub struct CompositeController<M, T, const N: usize, const P: usize> {
    /// The controller's model of the plant.
    pub model: M,
    /// The slow tracking controller.
    pub tracking: T,
    /// The boundary-layer stabilizer.
    pub stabilizer: Stabilizer<N, P>,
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
        }
    }

    /// One step: `ū` from the joint error, the slow manifold and `η`, `u_f` from the
    /// stabilizer, then `τ` from eq. (9). `None` if the state is not finite (the model's
    /// mass matrix cannot be factored). Allocates nothing.
    pub fn step(
        &self,
        state: &State<N, P>,
        reference: &Reference<N>,
    ) -> Option<ControlOutput<N, P>> {
        let e = reference.q - state.q;
        let e_dot = reference.qd - state.qd;
        let u_bar = self.tracking.slow_control(&e, &e_dot, reference);
        let sf = SlowFast::new(&self.model, &state.q, &state.qd, &u_bar)?;
        let eta = state.xb - sf.slow_manifold;
        let u_f = self.stabilizer.command(&sf, &eta, &state.xbd);
        let mass = self.model.mass_blocks(&state.q, &state.xb);
        let fl = FeedbackLinearization::new(&mass, &self.model.bias(state))?;
        Some(ControlOutput {
            tau: fl.torque(&(u_bar + u_f)),
            u_bar,
            u_f,
            slow_manifold: sf.slow_manifold,
            eta,
        })
    }
}
