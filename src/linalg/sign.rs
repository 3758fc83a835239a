//! The matrix sign function.

use super::{MatrixError, check_square_finite};
use nalgebra::DMatrix;

/// The matrix sign function of `z` (eigenvalues `λ` mapped to `sign(Re λ)`, same invariant
/// subspaces) by the determinant-scaled Newton iteration `Z ← (Z/c + c Z⁻¹)/2`,
/// `c = |det Z|^(1/n)` (Roberts 1971, Byers 1987). It needs no eigenvalue ordering, which is
/// why the Riccati solvers use it for their stable invariant subspaces.
///
/// Errors: `z` not square or not finite; [`MatrixError::Singular`] when an iterate is
/// singular or the iteration does not converge (an eigenvalue on, or within rounding of, the
/// imaginary axis).
pub fn matrix_sign(z: &DMatrix<f64>) -> Result<DMatrix<f64>, MatrixError> {
    check_square_finite("Z", z)?;
    let singular = MatrixError::Singular {
        what: "the matrix sign function (an eigenvalue on the imaginary axis)",
    };
    let n = z.nrows() as f64;
    let mut z = z.clone();
    let mut change = f64::INFINITY;
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let inv = lu.try_inverse().ok_or(singular.clone())?;
        let c = if det.is_finite() && det != 0.0 {
            det.abs().powf(1.0 / n)
        } else {
            1.0
        };
        let next = (&z / c + inv * c) * 0.5;
        change = (&next - &z).norm() / next.norm().max(f64::MIN_POSITIVE);
        z = next;
        if change < 1e-12 {
            break;
        }
    }
    // Quadratic convergence ends well before 100 iterations unless an eigenvalue sits on
    // (or extremely near) the imaginary axis; a rounding-level stall is refined by the
    // callers' Newton steps.
    if change < 1e-6 && z.iter().all(|v| v.is_finite()) {
        Ok(z)
    } else {
        Err(singular)
    }
}
