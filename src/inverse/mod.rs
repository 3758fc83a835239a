//! Inverse system dynamics and input/output feedback linearization (eqs. 5–12).
//!
//! The blocks `H_ij` of the inverse mass matrix (eq. 5) follow from the block factorization
//! of `M` ([`MassFactor`]) without inverting the full `(N+P)×(N+P)` matrix. With
//! `S = M_r − M_rb M_bb⁻¹ M_rbᵀ` (the Schur complement of `M_bb`):
//!
//! ```text
//! H11 = S⁻¹                       H12 = −S⁻¹ M_rb M_bb⁻¹ = H21ᵀ
//! H22 = M_bb⁻¹ + M_bb⁻¹ M_rbᵀ S⁻¹ M_rb M_bb⁻¹
//! ```
//!
//! and the Schur complements of eq. (12) are simply
//!
//! ```text
//! H22^a = H22 − H21 H11⁻¹ H12 = M_bb⁻¹        H^a = H21 H11⁻¹ = −M_bb⁻¹ M_rbᵀ
//! ```
//!
//! so the linearizing torque of eq. (9) is `τ = c_arm − M_rb M_bb⁻¹ c_base + S u`, needing
//! only factorizations (LDLᵀ) of the SPD blocks `M_bb` and `S`.

use crate::linalg::{Ldlt, ldlt};
use crate::model::DynamicsError;
use crate::model::{Bias, MassBlocks, MassFactor, Terms};
use nalgebra::{SMatrix, SVector};

/// The blocks of the inverse mass matrix, eq. (5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseBlocks<const N: usize, const P: usize> {
    /// `H11` (N×N).
    pub h11: SMatrix<f64, N, N>,
    /// `H12` (N×P); `H21 = H12ᵀ`.
    pub h12: SMatrix<f64, N, P>,
    /// `H22` (P×P).
    pub h22: SMatrix<f64, P, P>,
}

impl<const N: usize, const P: usize> InverseBlocks<N, P> {
    /// The blocks from a mass factorization.
    pub fn new(f: &MassFactor<N, P>) -> Self {
        let h11 = f.ldl_schur.inverse();
        let h12 = -h11 * f.bb_inv_rbt.transpose();
        let h22 = f.ldl_bb.inverse() + f.bb_inv_rbt * h11 * f.bb_inv_rbt.transpose();
        Self { h11, h12, h22 }
    }

    /// `H21 = H12ᵀ`.
    pub fn h21(&self) -> SMatrix<f64, P, N> {
        self.h12.transpose()
    }
}

/// `H22^a = M_bb⁻¹`, the Schur complement of eq. (12).
pub fn h22a<const N: usize, const P: usize>(f: &MassFactor<N, P>) -> SMatrix<f64, P, P> {
    f.ldl_bb.inverse()
}

/// `H^a = −M_bb⁻¹ M_rbᵀ`, the input matrix of the base in eq. (12).
pub fn ha<const N: usize, const P: usize>(f: &MassFactor<N, P>) -> SMatrix<f64, P, N> {
    -f.bb_inv_rbt
}

/// The feedback linearization of eq. (9) at one state: `τ = τ₀ + S u` gives `q̈ = u`.
///
/// Only `M_bb` (P×P) is factored: `S u = M_r u − M_rb (M_bb⁻¹ M_rbᵀ u)` costs `O(N² + NP)`
/// and needs no factorization of `S`.
#[derive(Debug, Clone)]
pub struct FeedbackLinearization<const N: usize, const P: usize> {
    /// The mass blocks at this state.
    pub(crate) mass: MassBlocks<N, P>,
    /// LDLᵀ factorization of `M_bb`.
    pub(crate) ldl_bb: Ldlt<P>,
    /// `M_bb⁻¹ M_rbᵀ` (P×N), equal to `−H^a`.
    pub(crate) bb_inv_rbt: SMatrix<f64, P, N>,
    /// `τ₀ = c_arm − M_rb M_bb⁻¹ c_base`: the torque that cancels the drift.
    pub(crate) drift_torque: SVector<f64, N>,
    /// `M_bb⁻¹ c_base`; the base acceleration at `u = 0` is its negative.
    pub(crate) base_drift: SVector<f64, P>,
}

/// The error of a base mass block that cannot be factored.
pub(crate) const M_BB_SINGULAR: DynamicsError = DynamicsError::Singular {
    what: "base mass block M_bb",
};

impl<const N: usize, const P: usize> FeedbackLinearization<N, P> {
    /// The mass blocks at this state.
    pub fn mass(&self) -> &MassBlocks<N, P> {
        &self.mass
    }

    /// Build from the mass blocks and bias at a state. Errors with
    /// [`DynamicsError::Singular`] if `M_bb` cannot be factored (a non-finite state).
    pub fn new(mass: &MassBlocks<N, P>, bias: &Bias<N, P>) -> Result<Self, DynamicsError> {
        Self::from_parts(mass, &bias.arm.total(), &bias.base.total())
    }

    /// Build from [`Terms`].
    pub fn from_terms(terms: &Terms<N, P>) -> Result<Self, DynamicsError> {
        Self::from_parts(&terms.mass, &terms.arm, &terms.base.total())
    }

    fn from_parts(
        mass: &MassBlocks<N, P>,
        c_arm: &SVector<f64, N>,
        c_base: &SVector<f64, P>,
    ) -> Result<Self, DynamicsError> {
        let ldl_bb = ldlt(&mass.m_bb).ok_or(M_BB_SINGULAR)?;
        let bb_inv_rbt = ldl_bb.solve(&mass.m_rb.transpose());
        let base_drift = ldl_bb.solve(c_base);
        Ok(Self {
            mass: *mass,
            ldl_bb,
            bb_inv_rbt,
            drift_torque: c_arm - mass.m_rb * base_drift,
            base_drift,
        })
    }

    /// `S u = H11⁻¹ u`, the torque that produces joint acceleration `u` with the drift
    /// cancelled.
    pub fn schur_mul(&self, u: &SVector<f64, N>) -> SVector<f64, N> {
        self.mass.m_r * u - self.mass.m_rb * (self.bb_inv_rbt * u)
    }

    /// The torque of eq. (9) for auxiliary input `u`: the joints then obey `q̈ = u` (eq. 10).
    pub fn torque(&self, u: &SVector<f64, N>) -> SVector<f64, N> {
        self.drift_torque + self.schur_mul(u)
    }

    /// The reduced base dynamics of eq. (12) under that torque:
    /// `ẍ_b = −H22^a (C_b ẋ_b + C_br + K_b x_b) + H^a u`.
    pub fn base_acceleration(&self, u: &SVector<f64, N>) -> SVector<f64, P> {
        -self.base_drift - self.bb_inv_rbt * u
    }
}
