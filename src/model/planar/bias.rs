//! The bias terms of eq. (4): forces at the centres of mass projected onto the joints
//! (`Jᵀ f`), velocity products, gravity, friction and the base springs.

use super::kinematics::{Axis, Kinematics, cross};
use super::{PlanarArmOnBase, Vec2};
use crate::model::State;
use nalgebra::SVector;

impl<const N: usize, const P: usize> PlanarArmOnBase<N, P> {
    /// Generalized forces `Jᵀ f` of forces `f[i]` applied at the link centres of mass.
    pub(super) fn project(
        &self,
        k: &Kinematics<N, P>,
        forces: &[Vec2; N],
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        let mut arm = SVector::<f64, N>::zeros();
        let mut base = SVector::<f64, P>::zeros();
        // Accumulate the wrench of the outboard links about the world origin.
        let (mut n, mut f) = (0.0, Vec2::zeros());
        for i in (0..N).rev() {
            f += forces[i];
            n += cross(k.coms[i], forces[i]);
            arm[i] = Axis::Revolute(k.pivots[i]).project(n, f);
        }
        for (j, axis) in k.base_axes.iter().enumerate() {
            base[j] = axis.project(n, f);
        }
        (arm, base)
    }

    pub(super) fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.links[i].friction(qd[i]))
    }

    /// Velocity-product (Coriolis and centripetal) generalized forces.
    pub(super) fn velocity_terms(
        &self,
        k: &Kinematics<N, P>,
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        let mut forces = [Vec2::zeros(); N];
        for (i, link) in self.links.iter().enumerate() {
            forces[i] = k.com_acc[i] * link.mass;
        }
        self.project(k, &forces)
    }

    pub(super) fn gravity_terms_at(
        &self,
        k: &Kinematics<N, P>,
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        let mut forces = [Vec2::zeros(); N];
        for (i, link) in self.links.iter().enumerate() {
            forces[i] = -self.gravity * link.mass;
        }
        let (arm, base) = self.project(k, &forces);
        (arm, base + self.base.own_weight)
    }

    /// Gravity generalized forces `∂V_g/∂X` (arm rows, base rows).
    pub(super) fn gravity_terms(
        &self,
        q: &SVector<f64, N>,
        xb: &SVector<f64, P>,
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        self.gravity_terms_at(&self.kinematics(&State::at_rest(*q, *xb)))
    }
}
