//! The mass blocks `M_r, M_rb, M_bb` of eq. (4) by the composite-rigid-body method.

use super::kinematics::{Axis, Kinematics};
use super::{PlanarArmOnBase, Vec2};
use crate::model::MassBlocks;
use nalgebra::{SMatrix, Vector3};

/// Composite inertia of a set of bodies about the world origin: mass, first moment, and
/// rotational inertia.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Composite {
    pub(super) m: f64,
    pub(super) h: Vec2,
    pub(super) j: f64,
}

impl Composite {
    /// The planar spatial inertia times a motion vector: the momentum wrench `[n, f]`.
    #[inline]
    pub(super) fn apply(&self, s: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.j * s.x - self.h.y * s.y + self.h.x * s.z,
            -self.h.y * s.x + self.m * s.y,
            self.h.x * s.x + self.m * s.z,
        )
    }
}

impl<const N: usize, const P: usize> PlanarArmOnBase<N, P> {
    /// The mass blocks by the composite-rigid-body method over one kinematic pass.
    pub(super) fn mass_from(&self, k: &Kinematics<N, P>) -> MassBlocks<N, P> {
        // Composite inertias of links i..N, accumulated from the tip inwards.
        let mut comp = [Composite::default(); N];
        let mut acc = Composite::default();
        for i in (0..N).rev() {
            let l = &self.links[i];
            let c = k.coms[i];
            acc.m += l.mass;
            acc.h += c * l.mass;
            acc.j += l.inertia + l.mass * c.norm_squared();
            comp[i] = acc;
        }
        let arm_s: [Vector3<f64>; N] =
            std::array::from_fn(|i| Axis::Revolute(k.pivots[i]).motion());
        let base_s: [Vector3<f64>; P] = std::array::from_fn(|j| k.base_axes[j].motion());

        let mut m_r = SMatrix::<f64, N, N>::zeros();
        let mut m_rb = SMatrix::<f64, N, P>::zeros();
        for j in 0..N {
            // M_ij = S_iᵀ I_c(j) S_j for i ≤ j: the composite outboard of the later joint.
            let w = comp[j].apply(&arm_s[j]);
            for i in 0..=j {
                m_r[(i, j)] = arm_s[i].dot(&w);
                m_r[(j, i)] = m_r[(i, j)];
            }
            for b in 0..P {
                m_rb[(j, b)] = base_s[b].dot(&w);
            }
        }
        let mut m_bb = self.base.inertia;
        for b in 0..P {
            let w = acc.apply(&base_s[b]);
            for a in 0..P {
                m_bb[(a, b)] += base_s[a].dot(&w);
            }
        }
        MassBlocks { m_r, m_rb, m_bb }
    }
}
