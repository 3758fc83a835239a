//! The LDLᵀ factorization of small fixed-size symmetric positive definite matrices (the mass
//! blocks, the base stiffness, the stabilizer's regularized Gram matrix).

use nalgebra::{SMatrix, SVector};

/// The factorization `A = L D Lᵀ` (unit lower-triangular `L`, diagonal `D > 0`) of a small
/// symmetric positive definite matrix, with the reciprocals of `D` kept so that solves
/// multiply instead of divide.
///
/// No square roots: each pivot costs one division, and the pivots form a serial chain, so
/// for the 1×1 to 6×6 blocks of the hot paths that chain's latency is most of the cost.
/// Written as plain fixed-size loops, several times faster than nalgebra's general
/// column-operation `Cholesky` (tested against it in `tests/suite/inverse.rs`).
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
#[must_use]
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
    #[must_use]
    pub fn cholesky_factor(&self) -> SMatrix<f64, D, D> {
        SMatrix::from_fn(|i, j| {
            let unit = if i == j { 1.0 } else { self.l[(i, j)] };
            unit * self.d[j].sqrt()
        })
    }

    /// The pivots `D`.
    #[must_use]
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
    #[must_use]
    pub fn solve<const C: usize>(&self, b: &SMatrix<f64, D, C>) -> SMatrix<f64, D, C> {
        let mut x = *b;
        self.solve_mut(&mut x);
        x
    }

    /// `A⁻¹`.
    #[inline]
    #[must_use]
    pub fn inverse(&self) -> SMatrix<f64, D, D> {
        self.solve(&SMatrix::identity())
    }
}
