//! The spring–damper suspension of eq. (1), one type for every chain (planar, spatial, the
//! closed form): `K_b` factored once, `C_b`, the compliance, the rest position that fixes
//! where `x_b = 0` lies, and the base rows' spring and damper terms built from them.

use super::validate::{finite, symmetric_definite};
use super::{BaseBias, ModelError};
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

/// The springs `K_b` and dampers `C_b` of a base of `P` DOF (eq. 1), validated and with
/// `K_b` factored once, and the springs' rest position `x_rest` in the chosen
/// [`BaseOrigin`]: what [`BaseManipulator::spring_base`](super::BaseManipulator::spring_base)
/// gives the controllers, and the one place the base rows' spring and damper forces
/// `K_b (x_b − x_rest)`, `C_b ẋ_b` and the elastic energy are computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringBase<const P: usize> {
    stiffness: SMatrix<f64, P, P>,
    damping: SMatrix<f64, P, P>,
    rest: SVector<f64, P>,
    ldl: Ldlt<P>,
    compliance: SMatrix<f64, P, P>,
}

impl<const P: usize> SpringBase<P> {
    /// The springs `stiffness` (`K_b`, symmetric positive definite) and dampers `damping`
    /// (`C_b`, symmetric positive semidefinite), at rest at `x_b = 0`.
    ///
    /// Errors ([`ModelError`] naming `K_b` or `C_b`): a non-finite entry, an asymmetric
    /// matrix, `K_b` not positive definite or `C_b` not positive semidefinite.
    pub fn new(
        stiffness: &SMatrix<f64, P, P>,
        damping: &SMatrix<f64, P, P>,
    ) -> Result<Self, ModelError> {
        symmetric_definite("base stiffness K_b", stiffness, true)?;
        symmetric_definite("base damping C_b", damping, false)?;
        let ldl = ldlt(stiffness).ok_or(ModelError::NotPositiveDefinite {
            what: "base stiffness K_b",
            min_eigenvalue: 0.0,
        })?;
        Ok(Self {
            stiffness: *stiffness,
            damping: *damping,
            rest: SVector::zeros(),
            compliance: ldl.inverse(),
            ldl,
        })
    }

    /// The stiffness `K_b`.
    pub fn stiffness(&self) -> &SMatrix<f64, P, P> {
        &self.stiffness
    }

    /// The damping `C_b`.
    pub fn damping(&self) -> &SMatrix<f64, P, P> {
        &self.damping
    }

    /// The compliance `K_b⁻¹`.
    pub fn compliance(&self) -> &SMatrix<f64, P, P> {
        &self.compliance
    }

    /// The springs' rest position `x_rest` in the chosen origin convention.
    pub fn rest(&self) -> &SVector<f64, P> {
        &self.rest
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

    /// The deflection `x_b` at which the springs carry the force `load` on the base rows:
    /// `x_rest − K_b⁻¹ load`.
    pub(crate) fn deflection(&self, load: &SVector<f64, P>) -> SVector<f64, P> {
        self.rest - self.ldl.solve(load)
    }

    /// The damper and spring forces on the base rows, `(C_b ẋ_b, K_b (x_b − x_rest))`.
    #[inline]
    pub fn forces(
        &self,
        xb: &SVector<f64, P>,
        xbd: &SVector<f64, P>,
    ) -> (SVector<f64, P>, SVector<f64, P>) {
        (self.damping * xbd, self.stiffness * (xb - self.rest))
    }

    /// The base rows of eq. (4) at base coordinates `xb` and rates `xbd`: these springs and
    /// dampers with the arm's velocity-product `coupling` and the `gravity` on the base.
    #[inline]
    pub(crate) fn bias(
        &self,
        coupling: SVector<f64, P>,
        gravity: SVector<f64, P>,
        xb: &SVector<f64, P>,
        xbd: &SVector<f64, P>,
    ) -> BaseBias<P> {
        let (damping, stiffness) = self.forces(xb, xbd);
        BaseBias {
            coupling,
            damping,
            stiffness,
            gravity,
        }
    }

    /// The springs' elastic energy `½ (x_b − x_rest)ᵀ K_b (x_b − x_rest)`.
    pub fn energy(&self, xb: &SVector<f64, P>) -> f64 {
        let stretch = xb - self.rest;
        0.5 * stretch.dot(&(self.stiffness * stretch))
    }
}
