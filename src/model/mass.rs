//! The mass matrix of eq. (4) kept as its blocks, and its block (Schur) factorization.

use crate::linalg::{Ldlt, ldlt};
use nalgebra::{SMatrix, SVector};

/// The blocks of the mass matrix `M(X) = [M_r M_rb; M_rbᵀ M_bb]` of eq. (4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassBlocks<const N: usize, const P: usize> {
    /// `M_r(q)`: the arm's own inertia (N×N).
    pub m_r: SMatrix<f64, N, N>,
    /// `M_rb(X)`: arm/base inertial coupling (N×P).
    pub m_rb: SMatrix<f64, N, P>,
    /// `M_b + M_b/r(X)`: the base inertia plus the arm's contribution (P×P).
    pub m_bb: SMatrix<f64, P, P>,
}

impl<const N: usize, const P: usize> MassBlocks<N, P> {
    /// `M ẍ` for a generalized acceleration split as `(q̈, ẍ_b)`.
    pub fn mul(
        &self,
        qdd: &SVector<f64, N>,
        xbdd: &SVector<f64, P>,
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        (
            self.m_r * qdd + self.m_rb * xbdd,
            self.m_rb.transpose() * qdd + self.m_bb * xbdd,
        )
    }

    /// Factor by block elimination: LDLᵀ of `M_bb`, then of the Schur complement
    /// `S = M_r − M_rb M_bb⁻¹ M_rbᵀ`. Returns `None` when either block is not positive
    /// definite (which for a valid model only happens at non-finite states).
    pub fn factor(&self) -> Option<MassFactor<N, P>> {
        let ldl_bb = ldlt(&self.m_bb)?;
        let bb_inv_rbt = ldl_bb.solve(&self.m_rb.transpose());
        let schur = self.m_r - self.m_rb * bb_inv_rbt;
        // Symmetrize: rounding leaves a 1-ulp asymmetry that the factorization would ignore.
        let schur = (schur + schur.transpose()) * 0.5;
        let ldl_schur = ldlt(&schur)?;
        Some(MassFactor {
            ldl_bb,
            ldl_schur,
            bb_inv_rbt,
        })
    }
}

/// Block factorization of the mass matrix, from which both forward dynamics and the
/// inverse-mass blocks `H_ij` of eq. (5) follow without inverting the full matrix.
#[derive(Debug, Clone)]
pub struct MassFactor<const N: usize, const P: usize> {
    /// LDLᵀ factorization of `M_bb`.
    pub(crate) ldl_bb: Ldlt<P>,
    /// LDLᵀ factorization of the Schur complement `S`.
    pub(crate) ldl_schur: Ldlt<N>,
    /// `M_bb⁻¹ M_rbᵀ` (P×N), equal to `−H^a` of eq. (12).
    pub(crate) bb_inv_rbt: SMatrix<f64, P, N>,
}

impl<const N: usize, const P: usize> MassFactor<N, P> {
    /// Solve `M [a; b] = [r_arm; r_base]`.
    #[must_use]
    pub fn solve(
        &self,
        r_arm: &SVector<f64, N>,
        r_base: &SVector<f64, P>,
    ) -> (SVector<f64, N>, SVector<f64, P>) {
        // Eliminate the base rows: S a = r_arm − M_rb M_bb⁻¹ r_base.
        let bb_inv_rb = self.ldl_bb.solve(r_base);
        let a = self
            .ldl_schur
            .solve(&(r_arm - self.bb_inv_rbt.transpose() * r_base));
        let b = bb_inv_rb - self.bb_inv_rbt * a;
        (a, b)
    }
}
