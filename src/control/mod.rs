//! Controllers: the slow tracking part `ū` (a trait, with a PD law here and the fuzzy
//! controller in `crate::fuzzy`), the boundary-layer stabilizer `u_f` (eq. 28), and the
//! composite control `u = ū + u_f` through the linearizing torque of eq. (9) (eq. 19).

mod addon;
mod composite;
mod pd;
pub mod riccati;
mod stabilizer;

pub use addon::AddOnController;
pub use composite::{CompositeController, ControlOutput};
pub use pd::Pd;
pub use riccati::RiccatiError;
pub use stabilizer::{FastGain, LqrWeights, Stabilizer};

use crate::model::State;
use nalgebra::SVector;

/// A joint-torque controller of the arm on its base: what a sampled or continuous loop
/// calls. `None` when the state is not finite.
pub trait Controller<const N: usize, const P: usize> {
    /// The control at a (measured) state for a reference sample.
    fn control(&self, state: &State<N, P>, reference: &Reference<N>)
    -> Option<ControlOutput<N, P>>;
}

impl<const N: usize, const P: usize, C: Controller<N, P> + ?Sized> Controller<N, P> for &C {
    fn control(
        &self,
        state: &State<N, P>,
        reference: &Reference<N>,
    ) -> Option<ControlOutput<N, P>> {
        (**self).control(state, reference)
    }
}

/// A desired joint trajectory sample: `q_d`, `q̇_d`, `q̈_d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<const N: usize> {
    /// Desired joint angles.
    pub q: SVector<f64, N>,
    /// Desired joint rates.
    pub qd: SVector<f64, N>,
    /// Desired joint accelerations.
    pub qdd: SVector<f64, N>,
}

impl<const N: usize> Reference<N> {
    /// Hold a constant posture.
    pub fn hold(q: SVector<f64, N>) -> Self {
        Self {
            q,
            qd: SVector::zeros(),
            qdd: SVector::zeros(),
        }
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
    /// stabilizer's relative rate ([`Stabilizer::relative_rate`]) needs it for the slow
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
