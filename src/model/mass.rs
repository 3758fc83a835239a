//! The mass matrix of eq. (4) kept as its blocks, and its block (Schur) factorization.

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
            schur,
            bb_inv_rbt,
        })
    }
}

/// Block factorization of the mass matrix, from which both forward dynamics and the
/// inverse-mass blocks `H_ij` of eq. (5) follow without inverting the full matrix.
#[derive(Debug, Clone)]
pub struct MassFactor<const N: usize, const P: usize> {
    /// LDLᵀ factorization of `M_bb`.
    pub ldl_bb: Ldlt<P>,
    /// LDLᵀ factorization of the Schur complement `S`.
    pub ldl_schur: Ldlt<N>,
    /// The Schur complement `S = M_r − M_rb M_bb⁻¹ M_rbᵀ` (equal to `H11⁻¹`).
    pub schur: SMatrix<f64, N, N>,
    /// `M_bb⁻¹ M_rbᵀ` (P×N), equal to `−H^a` of eq. (12).
    pub bb_inv_rbt: SMatrix<f64, P, N>,
}

impl<const N: usize, const P: usize> MassFactor<N, P> {
    /// Solve `M [a; b] = [r_arm; r_base]`.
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

/// The factorization `A = L D Lᵀ` (unit lower-triangular `L`, diagonal `D > 0`) of a small
/// symmetric positive definite matrix, with the reciprocals of `D` kept so that solves
/// multiply instead of divide.
///
/// No square roots: each pivot costs one division, and the pivots form a serial chain, so
/// for the 1×1 to 6×6 blocks of the hot paths that chain's latency is most of the cost.
/// Written as plain fixed-size loops, several times faster than nalgebra's general
/// column-operation `Cholesky` (tested against it in `tests/inverse.rs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ldlt<const D: usize> {
    /// The strict lower triangle of `L` (its unit diagonal and upper triangle are not stored
    /// as such: those entries are zero here).
    l: SMatrix<f64, D, D>,
    d: SVector<f64, D>,
    inv_d: SVector<f64, D>,
}

/// Factor `a` (its lower triangle is read). `None` unless every pivot is positive (so also
/// for NaN entries): `a` is then not positive definite.
#[inline]
pub fn ldlt<const D: usize>(a: &SMatrix<f64, D, D>) -> Option<Ldlt<D>> {
    let mut l = SMatrix::<f64, D, D>::zeros();
    let mut d = SVector::<f64, D>::zeros();
    let mut inv_d = SVector::<f64, D>::zeros();
    // `w[(i, k)] = L_ik d_k`, kept to save a multiplication per term.
    let mut w = SMatrix::<f64, D, D>::zeros();
    for j in 0..D {
        let mut dj = a[(j, j)];
        for k in 0..j {
            dj -= w[(j, k)] * l[(j, k)];
        }
        if dj.is_nan() || dj <= 0.0 {
            return None;
        }
        d[j] = dj;
        inv_d[j] = 1.0 / dj;
        for i in j + 1..D {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= w[(i, k)] * l[(j, k)];
            }
            w[(i, j)] = s;
            l[(i, j)] = s * inv_d[j];
        }
    }
    Some(Ldlt { l, d, inv_d })
}

impl<const D: usize> Ldlt<D> {
    /// The Cholesky factor `L D^½` (lower triangular), for comparison and display; the
    /// solves do not use it.
    pub fn cholesky_factor(&self) -> SMatrix<f64, D, D> {
        SMatrix::from_fn(|i, j| {
            let unit = if i == j { 1.0 } else { self.l[(i, j)] };
            unit * self.d[j].sqrt()
        })
    }

    /// The pivots `D`.
    pub fn pivots(&self) -> SVector<f64, D> {
        self.d
    }

    /// Solve `A X = B` in place, column by column (`L y = b`, `z = D⁻¹ y`, `Lᵀ x = z`).
    #[inline]
    pub fn solve_mut<const C: usize>(&self, b: &mut SMatrix<f64, D, C>) {
        for c in 0..C {
            for i in 0..D {
                let mut s = b[(i, c)];
                for k in 0..i {
                    s -= self.l[(i, k)] * b[(k, c)];
                }
                b[(i, c)] = s;
            }
            for i in (0..D).rev() {
                let mut s = b[(i, c)] * self.inv_d[i];
                for k in i + 1..D {
                    s -= self.l[(k, i)] * b[(k, c)];
                }
                b[(i, c)] = s;
            }
        }
    }

    /// `A⁻¹ B`.
    #[inline]
    pub fn solve<const C: usize>(&self, b: &SMatrix<f64, D, C>) -> SMatrix<f64, D, C> {
        let mut x = *b;
        self.solve_mut(&mut x);
        x
    }

    /// `A⁻¹`.
    #[inline]
    pub fn inverse(&self) -> SMatrix<f64, D, D> {
        self.solve(&SMatrix::identity())
    }
}
