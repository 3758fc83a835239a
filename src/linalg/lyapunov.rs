//! Continuous and discrete Lyapunov equations through their Kronecker forms.
//!
//! The Kronecker matrix is n² × n²: dense O(n⁶) work, cheap at the sizes of the crate's
//! subsystems and linearizations (n ≤ 20) and exact to rounding without eigenvalue ordering.

use super::{MatrixError, check_finite, check_square_finite, symmetrize};
use nalgebra::DMatrix;

/// Solve `Aᵀ X + X A + Q = 0` (the observability-Gramian form; pass `Aᵀ` for `A X + X Aᵀ +
/// Q = 0`). Unique when no two eigenvalues of `A` sum to zero, for instance for `A`
/// Hurwitz; a symmetric `Q` gives a symmetric `X` (symmetrized against rounding).
///
/// Errors: non-square, mismatched or non-finite arguments; [`MatrixError::Singular`] when
/// the equation has no unique solution.
pub fn lyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, MatrixError> {
    check_args(a, q)?;
    let n = a.nrows();
    let at = a.transpose();
    let ident = DMatrix::<f64>::identity(n, n);
    let k = ident.kronecker(&at) + at.kronecker(&ident);
    solve_kronecker(k, q, "lyap (eigenvalues with λᵢ + λⱼ = 0)")
}

/// Solve `Aᵀ X A − X + Q = 0` (pass `Aᵀ` for `A X Aᵀ − X + Q = 0`). Unique when no two
/// eigenvalues of `A` have `λᵢ λⱼ = 1`, for instance for `A` Schur stable (`|λ| < 1`).
///
/// Errors as [`lyap`].
pub fn dlyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, MatrixError> {
    check_args(a, q)?;
    let n = a.nrows();
    let at = a.transpose();
    // vec(Aᵀ X A) = (Aᵀ ⊗ Aᵀ) vec X (column-major vec).
    let k = at.kronecker(&at) - DMatrix::<f64>::identity(n * n, n * n);
    solve_kronecker(k, q, "dlyap (eigenvalues with λᵢ λⱼ = 1)")
}

fn check_args(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<(), MatrixError> {
    check_square_finite("A", a)?;
    if q.shape() != a.shape() {
        return Err(MatrixError::DimensionMismatch {
            what: "Q",
            expected: a.shape(),
            found: q.shape(),
        });
    }
    check_finite("Q", q)
}

/// Solve `K vec X = −vec Q`.
fn solve_kronecker(
    k: DMatrix<f64>,
    q: &DMatrix<f64>,
    what: &'static str,
) -> Result<DMatrix<f64>, MatrixError> {
    let n = q.nrows();
    let rhs = DMatrix::from_column_slice(n * n, 1, q.as_slice()) * -1.0;
    let v = k
        .lu()
        .solve(&rhs)
        .filter(|v| v.iter().all(|x| x.is_finite()))
        .ok_or(MatrixError::Singular { what })?;
    let x = DMatrix::from_column_slice(n, n, v.as_slice());
    let q_symmetric = (q - q.transpose()).amax() <= 1e-12 * q.amax();
    Ok(if q_symmetric { symmetrize(&x) } else { x })
}
