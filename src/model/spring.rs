//! The spring of eq. (1), shared by the planar and spatial bases: `K_b` factored once, its
//! compliance, and the rest position that fixes where `x_b = 0` lies.

use super::ModelError;
use super::validate::finite;
use crate::linalg::{Ldlt, ldlt};
use nalgebra::{SMatrix, SVector};

/// Where `x_b = 0` lies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaseOrigin<const N: usize> {
    /// `x_b = 0` where the base spring is unstretched: under gravity the base then sags to
    /// `x_b = −K_b⁻¹ g_b`, with `g_b` the gravity force on the base coordinates.
    UnstretchedSpring,
    /// `x_b = 0` at the static equilibrium under the total weight (base and arm) with the
    /// arm at joint angles `q` (for a translational base the equilibrium does not depend on
    /// `q`). The spring is preloaded accordingly: its rest position is `K_b⁻¹ g_b(q, 0)`.
    StaticEquilibrium {
        /// The arm posture at which the equilibrium is taken.
        q: SVector<f64, N>,
    },
}

/// The base spring `K_b` of a chain: factored once at construction, with its rest position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Spring<const P: usize> {
    /// The rest position `x_rest` in the chosen origin convention.
    pub(crate) rest: SVector<f64, P>,
    pub(crate) ldl: Ldlt<P>,
    /// `K_b⁻¹`.
    pub(crate) compliance: SMatrix<f64, P, P>,
}

impl<const P: usize> Spring<P> {
    /// The spring of stiffness `K_b` (already checked symmetric), at rest at `x_b = 0`.
    pub(crate) fn new(stiffness: &SMatrix<f64, P, P>) -> Result<Self, ModelError> {
        let ldl = ldlt(stiffness).ok_or(ModelError::NotPositiveDefinite {
            what: "base stiffness K_b",
            min_eigenvalue: 0.0,
        })?;
        Ok(Self {
            rest: SVector::zeros(),
            compliance: ldl.inverse(),
            ldl,
        })
    }

    /// Place `x_b = 0` by `origin`; `gravity_on_base(q)` is the gravity force on the base
    /// rows with the arm at rest at `q` and `x_b = 0`. Errors if the posture is not finite.
    pub(crate) fn set_origin<const N: usize>(
        &mut self,
        origin: BaseOrigin<N>,
        gravity_on_base: impl FnOnce(&SVector<f64, N>) -> SVector<f64, P>,
    ) -> Result<(), ModelError> {
        self.rest = match origin {
            BaseOrigin::UnstretchedSpring => SVector::zeros(),
            BaseOrigin::StaticEquilibrium { q } => {
                for (i, v) in q.iter().enumerate() {
                    finite("equilibrium posture", i, *v)?;
                }
                self.ldl.solve(&gravity_on_base(&q))
            }
        };
        Ok(())
    }
}
